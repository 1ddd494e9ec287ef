"""Start-up cost of delvor: compiling the kernel from an empty numba cache, and a fresh process that imports
delvor and meshes a small square with the cache warm (the start-up targets of issue 5).

    python benchmarks/bench_startup.py                 # 1 cold run, 7 warm runs, 7 import-only runs
    python benchmarks/bench_startup.py --repeat 11 --cold 2

Every run is a fresh ``python -c`` subprocess with ``NUMBA_CACHE_DIR`` set to a new temporary directory
(removed at the end), so neither the kernel's ``__pycache__`` nor any other cache is used:

- cold: ``import delvor`` and ``delvor.triangulate(square, size=0.1)`` with the directory empty (with
  ``--cold N`` > 1 the directory is emptied before each run);
- warm: the same in a new process once the directory holds the cache;
- import: ``import delvor`` alone;
- ahead: with the directory empty, ``delvor.precompile.compile_kernels(0)`` (what ``delvor compile`` runs:
  every kernel signature the mesher uses, 2D and, with OCP installed, CAD, in one process per CPU), then
  the square; the first call's column is the square alone.

The machine's speed is probed before and after (``bench_2d.machine_probe``: a fixed sort, in ms), as in the
other benchmarks' tables, since a shared machine's speed changes in spells of minutes.

Python's bytecode cache (``__pycache__``) is written and used as in a normal installation:
``PYTHONDONTWRITEBYTECODE``, where set, is removed from the children's environment. It is not emptied for
the cold runs (compiling delvor's sources to bytecode takes about 0.1 s of the 30).

Wall time is taken around the subprocess (interpreter start-up and exit included); CPU time is the
child's user + system time (``getrusage(RUSAGE_CHILDREN)``), which a busy machine inflates less. The child
reports its own split (import, first call) and every kernel dispatcher that holds a compiled signature:
compiled in the process (a cache miss) or loaded from the cache (a hit). Not part of the test suite.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_2d import machine_probe

CHILD = r"""
import json, sys, time
t0 = time.perf_counter()
import delvor
t1 = time.perf_counter()
ahead = {}
if sys.argv[1] == "ahead":
    from delvor.precompile import compile_kernels
    report = compile_kernels(0)
    ahead = dict(processes=report.processes, compiled=report.compiled, seconds=report.seconds)
    t1 = time.perf_counter()
if sys.argv[1] in ("mesh", "ahead"):
    m = delvor.triangulate([[(0, 0), (1, 0), (1, 1), (0, 1)]], size=0.1)
    n_tri = len(m.triangles)
else:
    n_tri = 0
t2 = time.perf_counter()
from delvor._diagnostics import kernel_dispatchers
kernels = kernel_dispatchers()
print(json.dumps(dict(file=delvor.__file__, numba="numba" in sys.modules, t_import=t1 - t0,
                      t_call=t2 - t1, triangles=n_tri, kernels=kernels, ahead=ahead)))
"""


def run(mode: str, env: dict) -> dict:
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    proc = subprocess.run([sys.executable, "-c", CHILD, mode], env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        sys.exit(f"{mode} run failed:\n{proc.stderr}")
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    out["wall"] = wall
    out["cpu"] = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return out


def fmt(values, digits=2):
    return f"{statistics.median(values):.{digits}f}"


def spread(values, digits=2):
    return f"{min(values):.{digits}f} - {max(values):.{digits}f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=7, help="warm and import-only runs (median reported)")
    ap.add_argument("--cold", type=int, default=1, help="runs from an empty cache (each about 30 s)")
    ap.add_argument("--ahead", type=int, default=1, help="runs of delvor compile from an empty cache, then the square")
    args = ap.parse_args()

    cache = tempfile.mkdtemp(prefix="delvor-numba-cache-")
    # Python's own bytecode cache is written as in a normal installation, also where the environment
    # says otherwise (compiling delvor's sources afresh in every run costs about 0.1 s)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env["NUMBA_CACHE_DIR"] = cache
    load0 = os.getloadavg()
    probe0 = machine_probe()
    try:
        cold = []
        for _ in range(args.cold):
            shutil.rmtree(cache)
            os.mkdir(cache)
            cold.append(run("mesh", env))
        warm = [run("mesh", env) for _ in range(args.repeat)]
        imp = [run("import", env) for _ in range(args.repeat)]
        ahead = []
        for _ in range(args.ahead):
            shutil.rmtree(cache)
            os.mkdir(cache)
            ahead.append(run("ahead", env))
    finally:
        shutil.rmtree(cache, ignore_errors=True)
    load1 = os.getloadavg()
    probe1 = machine_probe()

    print(f"delvor from {os.path.dirname(cold[0]['file'])}; Python {platform.python_version()}, "
          f"{os.cpu_count()} CPUs, load average {load0[0]:.2f} at start, {load1[0]:.2f} at end; probe (the"
          f" sort of bench_2d.machine_probe) {probe0 * 1e3:.1f} ms at start, {probe1 * 1e3:.1f} ms at end\n")
    print("| run | runs | wall median (s) | wall range (s) | CPU median (s) | in process: import / first call (s) | target |")
    print("|---|---:|---:|---:|---:|---:|---|")
    rows = [
        ("cold: import + mesh, empty cache", cold, "< 30 s"),
        ("warm: import + mesh", warm, "< 1.5 s"),
        ("import delvor only", imp, ""),
    ]
    if ahead:
        a = ahead[0]["ahead"]
        rows.append((f"ahead: delvor compile ({a['compiled']} signatures, {a['processes']} processes) + import + mesh, "
                     "empty cache", ahead, ""))
    for label, runs, target in rows:
        w = [r["wall"] for r in runs]
        c = [r["cpu"] for r in runs]
        ti = [r["t_import"] for r in runs]
        tc = [r["t_call"] for r in runs]
        split = f"{fmt(ti)} / {fmt(tc)}" if label != "import delvor only" else f"{fmt(ti)} / -"
        if label.startswith("ahead"):
            split = f"compile {fmt([r['ahead']['seconds'] for r in runs])} / {fmt(tc)}"
        print(f"| {label} | {len(runs)} | {fmt(w)} | {spread(w)} | {fmt(c)} | {split} | {target} |")

    compiled = cold[0]["kernels"]
    n_sig = sum(v[0] for v in compiled.values())
    print(f"\ncold: {len(compiled)} kernel dispatchers compiled, {n_sig} signatures"
          f" ({sum(v[2] for v in compiled.values())} cache misses, {sum(v[1] for v in compiled.values())} hits)")
    multi = {k: v[0] for k, v in compiled.items() if v[0] > 1}
    if multi:
        print("  compiled more than once: " + ", ".join(f"{k} x{n}" for k, n in sorted(multi.items())))
    loaded = warm[-1]["kernels"]
    misses = {k: v[2] for k, v in loaded.items() if v[2]}
    print(f"warm: {len(loaded)} dispatchers loaded from the cache, {sum(misses.values())} compiled"
          + (f" ({', '.join(sorted(misses))})" if misses else ""))
    print("  " + ", ".join(sorted(loaded)))
    k_imp = imp[-1]["kernels"]
    print(f"import only: {len(k_imp)} dispatchers compiled or loaded; numba imported: {imp[-1]['numba']}")


if __name__ == "__main__":
    main()
