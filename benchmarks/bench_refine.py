"""Local remeshing cost: refining a small region of a large mesh against meshing it.

    python benchmarks/bench_refine.py [--triangles 1000000] [--radius 0.05] [--repeat 3]

Meshes the unit square at the size that gives about ``--triangles`` triangles, then asks
``delvor.refine`` for a quarter of that size inside a disc of ``--radius`` around the centre. Prints the
meshing time, the refinement time (median of ``--repeat``), the new nodes and the ratio. The first call
of each function is a warm-up (numba compile or cache load) and is not timed.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np

import delvor


def boundary(h: float) -> np.ndarray:
    k = max(1, math.ceil(1.0 / h))
    s = np.arange(k) / k
    corners = np.array([(0, 0), (1, 0), (1, 1), (0, 1)], float)
    return np.concatenate([a + s[:, None] * (b - a) for a, b in zip(corners, np.roll(corners, -1, axis=0))])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--triangles", type=int, default=1_000_000)
    ap.add_argument("--radius", type=float, default=0.05)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    h = math.sqrt(4.0 / (math.sqrt(3.0) * args.triangles))  # equilateral triangles of side h
    small = delvor.triangulate([boundary(0.25)], 0.25)
    delvor.refine(small, 0.1)  # warm-up: compile or load the kernels
    t = time.perf_counter()
    mesh = delvor.triangulate([boundary(h)], h)
    t_mesh = time.perf_counter() - t

    def size(x, y):
        return np.where(np.hypot(x - 0.5, y - 0.5) < args.radius, h / 4, h)

    times, out = [], None
    for _ in range(args.repeat):
        t = time.perf_counter()
        out = delvor.refine(mesh, size)
        times.append(time.perf_counter() - t)
    t_ref = statistics.median(times)
    new = out.n_points - mesh.n_points
    print(f"mesh:   {mesh.n_triangles:,} triangles in {t_mesh:.2f} s (h = {h:.5f})")
    print(f"refine: {new:,} new nodes in a disc of radius {args.radius} in {t_ref:.3f} s (median of {args.repeat})")
    print(f"ratio refine / mesh: {t_ref / t_mesh:.3f}; per new node {1e6 * t_ref / max(new, 1):.1f} us")


if __name__ == "__main__":
    main()
