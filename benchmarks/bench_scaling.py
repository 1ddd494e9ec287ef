"""Scaling of delvor.triangulate: time per triangle from 10k to 1M triangles on the unit square.

    python benchmarks/bench_scaling.py [--sizes 10000,100000,1000000] [--repeat 3]

The unit square with boundary nodes h apart and a uniform size h, h chosen for about the given number of
equilateral triangles. For each size: the median wall and CPU time of ``--repeat`` calls in this process
(after a warm-up call that compiles or loads the kernels), the time per triangle, the split reported in
``Mesh2D.info["timings"]``, and the ratio of the CPU time per triangle to the smallest size's. CPU time
is the steadier figure on a shared machine. One thread (``threads=1``): the scaling of the algorithm, not
of the smoothing sweeps' threads, which only the larger sizes use.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

from bench_refine import boundary  # the unit square's boundary nodes h apart

import delvor


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="10000,100000,1000000")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    delvor.triangulate([boundary(0.25)], 0.25)  # warm-up: compile or load the kernels
    print("| triangles | wall (s) | CPU (s) | CPU ns / triangle | ratio | boundary / refine / smooth (s) |")
    print("|---:|---:|---:|---:|---:|---|")
    first = None
    for n in (int(x) for x in args.sizes.split(",")):
        h = math.sqrt(4.0 / (math.sqrt(3.0) * n))
        loops = [boundary(h)]
        walls, cpus, mesh = [], [], None
        for _ in range(args.repeat):
            t, c = time.perf_counter(), time.process_time()
            mesh = delvor.triangulate(loops, h, threads=1)
            walls.append(time.perf_counter() - t)
            cpus.append(time.process_time() - c)
        cpu = statistics.median(cpus)
        per = 1e9 * cpu / mesh.n_triangles
        first = first or per
        tm = mesh.info["timings"]
        split = " / ".join(f"{tm.get(k, 0.0):.3f}" for k in ("boundary", "refine", "smooth"))
        print(f"| {mesh.n_triangles:,} | {statistics.median(walls):.3f} | {cpu:.3f} | {per:.0f} | {per / first:.2f} "
              f"| {split} |")


if __name__ == "__main__":
    main()
