#!/usr/bin/env python
"""How much a thread that runs Python all the time slows ``delvor.mesh`` down (the GIL hand-offs).

The kernels release the GIL, and each of a face's kernel calls takes it back when it returns: with another
thread running Python, every return waits until that thread lets the GIL go (``sys.getswitchinterval()``,
5 ms by default). This meshes a CAD part (the router spindle mount, 115 planar faces) alone, then with a
thread beside it that counts in a loop, and prints both medians and their ratio; ``--switch-interval``
sets ``sys.setswitchinterval`` first (a shorter one makes each wait shorter).

    python benchmarks/bench_gil.py
    python benchmarks/bench_gil.py --switch-interval 0.0001

Not part of the test suite. See benchmarks/README.md.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import threading
import time


def _timed(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=3, help="timed calls each way (median reported)")
    ap.add_argument("--size", type=float, default=2.0, help="target edge length (default 2, as bench_cad.py)")
    ap.add_argument("--switch-interval", type=float, default=None,
                    help="sys.setswitchinterval(S) first (seconds; Python's default is 0.005)")
    args = ap.parse_args(argv)
    if args.switch_interval is not None:
        sys.setswitchinterval(args.switch_interval)

    from bd_warehouse.open_builds import RouterSpindleMount

    import delvor

    part = RouterSpindleMount()
    delvor.mesh(part, args.size)  # the kernels loaded

    def run():
        delvor.mesh(part, args.size)

    alone = _timed(run, args.repeat)
    stop = threading.Event()

    def count():
        n = 0
        while not stop.is_set():
            n += 1

    spinner = threading.Thread(target=count, daemon=True)
    spinner.start()
    try:
        beside = _timed(run, args.repeat)
    finally:
        stop.set()
        spinner.join()
    print(f"delvor.mesh(router spindle mount, {args.size:g}): {1e3 * alone:.0f} ms alone, "
          f"{1e3 * beside:.0f} ms beside a thread counting in a loop ({beside / alone:.1f} times); "
          f"switch interval {1e3 * sys.getswitchinterval():g} ms")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
