"""Fuzz the 2D mesher: many random and near-degenerate domains, each in a worker process with a time limit
and a memory cap; prints a summary and saves every failing input as a JSON fixture.

Not part of the test suite (``tests/test_robustness.py`` runs a short version of the same on every test
run). Run it by hand from the repository root::

    python benchmarks/fuzz_2d.py                       # 500 random domains + the near-degenerate catalogue
    python benchmarks/fuzz_2d.py --cases 5000 --seed 7 --timeout 120
    python benchmarks/fuzz_2d.py --catalogue-only
    python benchmarks/fuzz_2d.py --save tests/fixtures # failing inputs as robust_2d_fuzz_*.json

A case is a *failure* when triangulate raises on it (every generated domain is valid), crashes or hangs the
worker, or returns a mesh that fails the checks of ``tests/test_robustness.py:mesh_problem`` (check_mesh
with the input segments and hole count; the domain's exact area; input nodes first and unmoved) or differs
on a second run; ``TooManyPoints`` for an implicit size (``None``) whose spacing asks for more than
``max_points`` nodes before refinement starts is counted as *refused* (the right answer: holes 1e-12 apart
imply a spacing of 1e-12), not as a failure. Modes: ``random`` (star-shaped domains with holes at any scale
and position), ``lattice`` (orthogonal polygons on an integer lattice), ``holes`` (20 to 300 small holes),
``gaps`` (square holes 1e-12 to 1e-4 apart), ``graded`` (sizes varying 1:90), ``options`` (extreme options),
``mixed`` (all in turn). The summary also counts meshes with an interior node within 1e-9 of a boundary segment.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

import test_robustness as R


def random_case(rng: np.random.Generator) -> dict:
    """A random domain of :func:`test_robustness.random_domain`, scaled 1e-3..1e3, rotated, moved up to 1e5
    times its size away, with a uniform, implicit or graded size and random options."""
    seed = int(rng.integers(0, 2**32))
    loops, h = R.random_domain(np.random.default_rng(seed))
    scale = 10.0 ** rng.uniform(-3, 3)
    angle = rng.uniform(0, 2 * np.pi)
    far = [0.0, 10.0, 1e3, 1e5][int(rng.integers(0, 4))] * (10.0 ** rng.uniform(-1, 0))
    direction = rng.uniform(0, 2 * np.pi)
    offset = far * 2.0 * scale * np.array([math.cos(direction), math.sin(direction)])
    loops = R.transform(loops, scale, angle, offset)
    kind = ["uniform", "uniform", "implicit", "graded"][int(rng.integers(0, 4))]
    size = {"uniform": h * scale, "implicit": None}.get(
        kind, {"radial": [float(offset[0]), float(offset[1]), h * scale / 3, 2 * h * scale, scale]})
    options = {}
    if rng.random() < 0.5:
        options = {"smooth": bool(rng.random() < 0.7), "placement": ["eq4", "frontal", "auto"][int(rng.integers(0, 3))],
                   "seed": int(rng.integers(0, 1000))}
    return R.case_json(loops, size, options, seed=seed, generator="random", kind=kind, scale=scale, far=far)


def lattice_domain(rng: np.random.Generator):
    """A random orthogonal polygon on an integer lattice (a union of lattice cells, its boundary traced
    cell by cell) with lattice-square holes: every node collinear with many others and cocircular with
    its neighbours."""
    n = int(rng.integers(4, 14))
    grid = np.zeros((n + 2, n + 2), bool)
    grid[1 + n // 2, 1 + n // 2] = True
    for _ in range(int(rng.integers(n, n * n))):  # grow a 4-connected blob without holes
        cand = np.argwhere(~grid[1:-1, 1:-1]) + 1
        nb = grid[cand[:, 0] - 1, cand[:, 1]] | grid[cand[:, 0] + 1, cand[:, 1]] | \
            grid[cand[:, 0], cand[:, 1] - 1] | grid[cand[:, 0], cand[:, 1] + 1]
        cand = cand[nb]
        i, j = cand[int(rng.integers(0, len(cand)))]
        trial = grid.copy()
        trial[i, j] = True
        if _simply_connected(trial):
            grid = trial
    outer = _trace(grid)
    holes = []
    for i, j in np.argwhere(grid[1:-1, 1:-1]) + 1:  # holes: quarter cells inside cells surrounded by cells
        if grid[i - 1:i + 2, j - 1:j + 2].all() and rng.random() < 0.3:
            holes.append(np.array([(i + 0.25, j + 0.25), (i + 0.25, j + 0.75), (i + 0.75, j + 0.75),
                                   (i + 0.75, j + 0.25)]))
    return [outer] + holes


def _simply_connected(grid) -> bool:
    from scipy import ndimage

    return ndimage.label(grid)[1] == 1 and ndimage.label(~grid)[1] == 1


def _trace(grid) -> np.ndarray:
    """The boundary of a simply connected set of lattice cells, as unit steps, counter-clockwise."""
    edges = {}
    for i, j in np.argwhere(grid):
        for a, b in (((i, j), (i + 1, j)), ((i + 1, j), (i + 1, j + 1)), ((i + 1, j + 1), (i, j + 1)),
                     ((i, j + 1), (i, j))):
            if (b, a) in edges:
                del edges[(b, a)]
            else:
                edges[(a, b)] = True
    nxt = {a: b for a, b in edges}
    start = min(nxt)
    loop, p = [start], nxt[start]
    while p != start:
        loop.append(p)
        p = nxt[p]
    return np.array(loop, float)


def many_holes_domain(rng: np.random.Generator):
    """A square with 20..300 small holes on a jittered grid."""
    k = int(rng.integers(5, 18))
    outer = R.polyline([(0, 0), (1, 0), (1, 1), (0, 1)], 1.0 / (k * 2))
    holes = []
    cell = 1.0 / k
    for i in range(k):
        for j in range(k):
            if rng.random() < 0.8:
                r = cell * rng.uniform(0.05, 0.3)
                c = ((i + 0.5) * cell + rng.uniform(-0.1, 0.1) * cell, (j + 0.5) * cell + rng.uniform(-0.1, 0.1) * cell)
                holes.append(R.regular(int(rng.integers(3, 9)), r, c, rng.uniform(0, 1))[::-1])
    return [outer] + holes


def gaps_domain(rng: np.random.Generator):
    """Rectangular holes in rows and columns separated from each other and from the outer square by tiny
    gaps (1e-12 .. 1e-4 of the square), their sides cut at a random spacing."""
    k = int(rng.integers(1, 6))
    gap = 10.0 ** rng.uniform(-12, -4)
    h = 1.0 / rng.uniform(10, 40)
    outer = R.polyline([(0, 0), (1, 0), (1, 1), (0, 1)], h)
    cell = (1.0 - (k + 1) * gap) / k
    holes = []
    for i in range(k):
        for j in range(k):
            if rng.random() < 0.7:
                x0, y0 = gap + i * (cell + gap), gap + j * (cell + gap)
                holes.append(R.polyline([(x0, y0), (x0, y0 + cell), (x0 + cell, y0 + cell), (x0 + cell, y0)],
                                        h * rng.choice([0.5, 1.0, 3.0])))
    return [outer] + holes, h


EXTREME_OPTIONS = {
    "min_angle": [0.0, 20.0, 34.0], "size_ratio": [0.5, 1.0, 3.0, 100.0], "rho_min": [3, 5, 12],
    "spacing_factor": [0.3, 0.7071, 1.0], "shape_spacing_factor": [0.25, 0.5, 1.0],
    "placement": ["eq4", "frontal", "auto"], "smooth": [True, False], "smooth_iterations": [1, 4, 50],
    "relaxation": [0.0, 0.7, 2.0], "refine": [True, True, True, False],
}


def adversarial_case(rng: np.random.Generator, mode: str) -> dict:
    """A case of one of the harder kinds: lattice polygons, many holes, steep size fields, extreme options."""
    seed = int(rng.integers(0, 2**32))
    g = np.random.default_rng(seed)
    if mode == "lattice":
        loops = lattice_domain(g)
        h = float(g.choice([0.25, 0.5, 1.0]))
    elif mode == "holes":
        loops = many_holes_domain(g)
        h = float(g.uniform(0.01, 0.05))
    elif mode == "gaps":
        loops, h = gaps_domain(g)
    else:
        loops, h = R.random_domain(g)
    size = h
    if mode == "graded":  # a size from h / 30 to 3 h within the domain
        c = np.concatenate(loops)[int(g.integers(0, sum(len(lp) for lp in loops)))]
        size = {"radial": [float(c[0]), float(c[1]), h / 30, 3 * h, float(g.uniform(0.05, 1.0))]}
    elif g.random() < 0.3:
        size = None
    options = {}
    if mode == "options":
        options = {k: v[int(g.integers(0, len(v)))] for k, v in EXTREME_OPTIONS.items() if g.random() < 0.6}
    scale = 10.0 ** g.uniform(-3, 3) if g.random() < 0.5 else 1.0
    far = [0.0, 1e5][int(g.integers(0, 2))]
    if mode == "gaps":  # only exact transforms: rounding would close the gaps
        scale, far = 2.0 ** int(g.integers(-10, 11)), 0.0
    offset = far * scale * np.array([0.6, 0.8])
    loops = R.transform(loops, scale, g.uniform(0, 6.3) if g.random() < 0.5 and mode != "gaps" else 0.0, offset)
    if isinstance(size, float):
        size *= scale
    elif isinstance(size, dict):
        cx, cy, h0, h1, r = size["radial"]
        p = R.transform([np.array([[cx, cy]])], scale, 0.0, offset)[0][0]
        size = {"radial": [float(p[0]), float(p[1]), h0 * scale, h1 * scale, r * scale]}
    return R.case_json(loops, size, options, seed=seed, generator=mode)


def catalogue_cases() -> list[tuple[str, dict]]:
    out = []
    for name, (loops, sizes, movable) in R.catalogue().items():
        for k, size in enumerate(sizes):
            for var in [v[0] for v in R.VARIANTS] if movable else ["unit"]:
                tl, ts = R.variant(loops, size, var)
                label = f"{name}-{'implicit' if size is None else f'h{k}'}-{var}"
                out.append((label, R.case_json(tl, ts, generator="catalogue", label=label)))
    return out


def refused(case: dict, reply: dict) -> bool:
    """A domain whose implicit spacing (size None, eq. 5) asks for more nodes than ``max_points`` allows:
    ``TooManyPoints`` before refinement is the answer, not a failure (holes 1e-12 apart make boundary
    triangulation sides 1e-12 long, and the spacing that follows from them needs billions of nodes)."""
    return (
        case.get("size") is None
        and reply.get("status") == "error"
        and reply.get("error") == "TooManyPoints"
        and "the spacing implied by the boundary" in reply.get("message", "")
    )


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--cases", type=int, default=500, help="random cases (default 500)")
    p.add_argument("--seed", type=int, default=0, help="seed of the random cases")
    p.add_argument("--timeout", type=float, default=60.0, help="seconds per case before it counts as a hang")
    p.add_argument("--memory", type=float, default=4.0, help="memory cap of the worker in GiB")
    p.add_argument("--catalogue-only", action="store_true", help="only the near-degenerate catalogue")
    p.add_argument("--no-catalogue", action="store_true", help="only random cases")
    p.add_argument("--mode", default="random", choices=["random", "lattice", "holes", "gaps", "graded", "options", "mixed"],
                   help="kind of generated case (mixed: all kinds in turn)")
    p.add_argument("--save", type=Path, help="folder for failing inputs (robust_2d_fuzz_*.json)")
    p.add_argument("--quiet", action="store_true")
    args = p.parse_args(argv)

    cases: list[tuple[str, dict]] = []
    if not args.no_catalogue:
        cases += catalogue_cases()
    if not args.catalogue_only:
        rng = np.random.default_rng(args.seed)
        modes = ["random", "lattice", "holes", "gaps", "graded", "options"] if args.mode == "mixed" else [args.mode]
        for i in range(args.cases):
            mode = modes[i % len(modes)]
            case = random_case(rng) if mode == "random" else adversarial_case(rng, mode)
            cases.append((f"{mode}-{args.seed}-{i}", case))

    statuses: Counter = Counter()
    failures = []
    times, tris, angles, not_delaunay, on_segment = [], [], [], [], []
    t_start = time.perf_counter()
    with R.Worker(memory_bytes=int(args.memory * 2**30)) as w:
        for i, (label, case) in enumerate(cases):
            reply = w.run(case, args.timeout)
            if refused(case, reply):
                reply = dict(reply, status="refused")
            statuses[reply["status"]] += 1
            if reply["status"] == "ok":
                times.append((reply["time"], label))
                tris.append(reply["n_triangles"])
                if "min_angle" in reply:
                    angles.append((reply["min_angle"], label))
                if not reply.get("delaunay", True):
                    not_delaunay.append(label)
                if reply.get("on_segment"):
                    on_segment.append((label, reply["on_segment"], reply["on_segment_example"]))
            elif reply["status"] != "refused":
                failures.append((label, case, reply))
                if not args.quiet:
                    print(f"FAIL {label}: {reply['status']} {reply.get('error', '')} {reply.get('message', '')[:300]}",
                          flush=True)
                if args.save:
                    path = R.save_fixture(case, reply, f"robust_2d_fuzz_{label}", args.save)
                    print(f"     saved {path}", flush=True)
            if not args.quiet and (i + 1) % 100 == 0:
                print(f"  {i + 1}/{len(cases)} cases, {len(failures)} failures, "
                      f"{time.perf_counter() - t_start:.0f} s", flush=True)
        starts = w.starts
    wall = time.perf_counter() - t_start

    print("\ndelvor 2D fuzz summary")
    print(f"  cases run        {len(cases)} ({sum(1 for c in cases if c[1]['generator'] == 'catalogue')} catalogue, "
          f"{sum(1 for c in cases if c[1]['generator'] != 'catalogue')} generated ({args.mode}), seed {args.seed})")
    print(f"  outcomes         {dict(statuses)}")
    print(f"  failures         {len(failures)}")
    if times:
        t = np.array([v for v, _ in times])
        slow = max(times)
        print(f"  mesh time        median {np.median(t) * 1e3:.1f} ms, max {slow[0]:.2f} s ({slow[1]}; "
              f"timeout {args.timeout:g} s)")
        print(f"  triangles        median {int(np.median(tris))}, max {max(tris)}")
    if angles:
        a = np.array([v for v, _ in angles])
        low = min(angles)
        print(f"  min angle        median {np.median(a):.1f} deg, 5th pct {np.percentile(a, 5):.2f}, "
              f"lowest {low[0]:.3g} ({low[1]})")
    print(f"  not Delaunay     {len(not_delaunay)} of the meshes (sides other than input segments failing incircle)"
          + (f", e.g. {not_delaunay[:3]}" if not_delaunay else ""))
    print(f"  on a segment     {len(on_segment)} of the meshes have interior nodes within 1e-9 of a boundary segment "
          f"(the apex of a flat triangle)" + (f", e.g. {on_segment[:3]}" if on_segment else ""))
    print(f"  worker starts    {starts}")
    print(f"  wall time        {wall:.0f} s")
    for label, case, reply in failures[:50]:
        print(f"  - {label}: {reply['status']} {reply.get('error', '')}: {reply.get('message', '')[:200]}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
