"""Valid 2D input always meshes, the same way every time.

Random polygons with random holes at every scale, rotation and distance from the origin, and the inputs
that break meshers: long collinear runs of boundary nodes, nodes off a line by 1e-13, cocircular nodes
(regular polygons, lattices), holes nearly touching each other or the outer loop, domains 1000 times
longer than thick, boundary spacing jumping 1:100 between neighbouring segments, angles of 1 degree.

Every case runs in a worker process with a time limit and a memory cap: a crash, a hang or a runaway
allocation is a test failure naming the input, never a dead test run. The worker checks each mesh:

* ``check_mesh`` with the input segments and the domain's number of holes (orientation, NEXT, every input
  segment a side and no other side without neighbour, Euler characteristic), and the triangles' area
  against the domain's exact (rational) area within 1e-9 plus a bound on the rounding of the sum (a
  domain whose holes fill all but 1e-14 of it has no meaningful relative tolerance);
* the input nodes come first, in input order, bit for bit unmoved;
* a second run gives the same arrays, bit for bit.

Run as a script this file *is* the worker (``python tests/test_robustness.py --serve``);
``benchmarks/fuzz_2d.py`` drives the same worker with the same generators for longer runs. Every failing
input found becomes a JSON file in ``tests/fixtures/`` that :func:`test_fixture_replays` runs again.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import selectors
import subprocess
import sys
import tempfile
import time
import traceback
from fractions import Fraction
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve()
FIXTURES = HERE.parent / "fixtures"

# ----------------------------------------------------------------------------------------------------------
# building blocks
# ----------------------------------------------------------------------------------------------------------


def polyline(corners, h=None, counts=None):
    """The closed polyline through ``corners``, each side cut into ``ceil(length / h)`` equal segments (or
    ``counts[i]`` segments); the last node is not repeated."""
    c = np.asarray(corners, dtype=float)
    out = []
    for i in range(len(c)):
        a, b = c[i], c[(i + 1) % len(c)]
        k = counts[i] if counts is not None else max(1, math.ceil(np.hypot(*(b - a)) / h))
        out.extend(a + (b - a) * (s / k) for s in range(k))
    return np.array(out)


def regular(n, r=1.0, centre=(0.0, 0.0), phase=0.0):
    """The n corners of a regular polygon (all on one circle), counter-clockwise."""
    t = phase + 2 * np.pi * np.arange(n) / n
    return np.c_[centre[0] + r * np.cos(t), centre[1] + r * np.sin(t)]


def star(rng, n, radius, centre=(0.0, 0.0), rmin=0.5, max_gap=None):
    """A star-shaped polygon around ``centre``: n sorted angles, radii in [rmin, 1] * radius."""
    while True:
        gaps = rng.uniform(0.6, 1.0, n)
        gaps *= 2 * np.pi / gaps.sum()
        if max_gap is None or gaps.max() <= max_gap:
            break
    t = rng.uniform(0, 2 * np.pi) + np.cumsum(gaps)
    r = radius * rng.uniform(rmin, 1.0, n)
    return np.c_[centre[0] + r * np.cos(t), centre[1] + r * np.sin(t)]


def refine_loop(loop, h):
    """Every side of a closed loop cut into pieces of at most h (``h = inf``: the loop as it is)."""
    return loop if not np.isfinite(h) else polyline(loop, h)


def transform(loops, scale=1.0, angle=0.0, offset=(0.0, 0.0)):
    """``scale * R(angle) p + offset`` for every node."""
    c, s = math.cos(angle), math.sin(angle)
    rot = np.array([[c, -s], [s, c]]) * scale
    return [np.asarray(lp, float) @ rot.T + np.asarray(offset, float) for lp in loops]


def random_domain(rng, *, max_holes=5):
    """A random star-shaped outer loop of radius about 1 with up to ``max_holes`` disjoint star-shaped holes,
    its sides cut at a random boundary spacing, and a target size; returns ``(loops, h)``.

    The outer loop's angular gaps stay below pi / 2 and its radii above 0.5, so it contains the disk of
    radius 0.5 cos(pi / 4) > 0.35; holes live in disjoint disks inside that one, each with a random
    clearance, so every domain made here is valid.
    """
    h = 1.0 / rng.uniform(8.0, 30.0)
    outer = star(rng, int(rng.integers(8, 25)), 1.0, max_gap=np.pi / 2)
    disks = []
    for _ in range(int(rng.integers(0, max_holes + 1))):
        for _attempt in range(30):
            r = rng.uniform(0.03, 0.15)
            gap = 10.0 ** rng.uniform(-3, -1)
            rho = 0.35 - r - gap
            if rho <= 0:
                continue
            c = rng.uniform(-rho, rho, 2)
            if np.hypot(*c) > rho:
                continue
            if all(np.hypot(*(c - c2)) > r + r2 + gap for c2, r2 in disks):
                disks.append((c, r))
                break
    holes = [star(rng, int(rng.integers(3, 13)), r, centre=c, rmin=0.4) for c, r in disks]
    spacing = [h * rng.choice([0.5, 1.0, 1.0, 2.0, np.inf]) for _ in range(1 + len(holes))]
    loops = [refine_loop(lp, hb) for lp, hb in zip([outer] + holes, spacing)]
    if rng.random() < 0.3:  # either orientation, any start node
        k = int(rng.integers(0, len(loops)))
        loops[k] = np.roll(loops[k][::-1], int(rng.integers(0, len(loops[k]))), axis=0)
    return loops, h


# ----------------------------------------------------------------------------------------------------------
# the near-degenerate catalogue: name -> (loops, size, transforms allowed) at unit scale
# ----------------------------------------------------------------------------------------------------------


def _off_line(rng_seed=1, eps=1e-13):
    rng = np.random.default_rng(rng_seed)
    sq = polyline([(0, 0), (1, 0), (1, 1), (0, 1)], 0.02)
    on_bottom = (sq[:, 1] == 0) & (sq[:, 0] > 0) & (sq[:, 0] < 1)
    on_top = (sq[:, 1] == 1) & (sq[:, 0] > 0) & (sq[:, 0] < 1)
    sq[on_bottom, 1] = eps * np.where(np.arange(on_bottom.sum()) % 2, 1.0, -1.0)
    sq[on_top, 1] = 1.0 + eps * rng.choice([-1.0, 1.0], on_top.sum())
    hole = polyline([(0.3, 0.3), (0.3, 0.7), (0.7, 0.7), (0.7, 0.3)], 0.02)
    inner = (hole[:, 0] == 0.3) & (hole[:, 1] > 0.3) & (hole[:, 1] < 0.7)
    hole[inner, 0] = 0.3 + eps * rng.choice([-1.0, 1.0], inner.sum())
    return [sq, hole]


def _alternating_side(a, b, short, long):
    """Nodes from a towards b (b excluded) with segment lengths alternating short, long."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    length = np.hypot(*(b - a))
    s, out, k = 0.0, [], 0
    while s < length - 1e-12:
        out.append(a + (b - a) * (s / length))
        s += short if k % 2 == 0 else long
        k += 1
    return out


def _spacing_jump_alternating():
    """A unit square whose bottom side has segments of 0.001 and 0.1 in turn; the others 0.05."""
    side = _alternating_side((0, 0), (1, 0), 0.001, 0.1)
    return [np.concatenate([np.array(side), _open_chain([(1, 0), (1, 1), (0, 1), (0, 0)], 0.05)])]


def _open_chain(corners, h):
    """Nodes along an open chain of corners, the last corner excluded."""
    c = np.asarray(corners, float)
    out = []
    for i in range(len(c) - 1):
        a, b = c[i], c[i + 1]
        k = max(1, math.ceil(np.hypot(*(b - a)) / h))
        out.extend(a + (b - a) * (s / k) for s in range(k))
    return np.array(out)


def _wedge(angle_deg, h):
    half = math.radians(angle_deg) / 2
    return [polyline([(0, 0), (math.cos(half), -math.sin(half)), (math.cos(half), math.sin(half))], h)]


def _notch(angle_deg, h):
    w = 0.5 * math.tan(math.radians(angle_deg) / 2)
    return [polyline([(0, 0), (1, 0), (1, 1), (0.5 + w, 1), (0.5, 0.5), (0.5 - w, 1), (0, 1)], h)]


def _spikes(angle_deg, n, h):
    """A star of n thin spikes: each a tip at radius 1 between two base nodes at radius 0.4, the angle at
    the tip being angle_deg."""
    def tip_angle(d):  # angle at the tip (1, 0) of the spike with base nodes at angles -d, +d
        b = 0.4 * np.array([math.cos(d), math.sin(d)]) - (1.0, 0.0)
        return 2 * math.atan2(b[1], -b[0])

    lo, hi = 0.0, math.pi / n
    for _ in range(100):  # bisection: tip_angle grows with d
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if tip_angle(mid) < math.radians(angle_deg) else (lo, mid)
    d = 0.5 * (lo + hi)
    pts = []
    for k in range(n):
        t = 2 * np.pi * k / n
        pts += [0.4 * np.array([math.cos(t - d), math.sin(t - d)]), np.array([math.cos(t), math.sin(t)]),
                0.4 * np.array([math.cos(t + d), math.sin(t + d)])]
    return [refine_loop(np.array(pts), h)]


def _grid_holes():
    outer = polyline([(0, 0), (10, 0), (10, 10), (0, 10)], 1.0)
    holes = [polyline([(x, y), (x, y + 1), (x + 1, y + 1), (x + 1, y)], 1.0) for x, y in ((2, 2), (6, 3), (3, 6))]
    return [outer] + holes


def _staircase(n=8):
    pts = [(0, 0), (n, 0)]
    for k in range(n, 0, -1):
        pts += [(k, n - k + 1), (k - 1, n - k + 1)]
    return [polyline(pts, 1.0)]


def _spiral(turns=3.0, width=0.04, h=0.02):
    """A corridor of constant width winding ``turns`` times around the origin (an Archimedean spiral of
    pitch 3 * width, offset by width / 2 on each side): long walks for point location."""
    pitch = 3 * width
    t = np.linspace(0.6 * 2 * np.pi, turns * 2 * np.pi, int(turns * 2 * np.pi * pitch * turns / h) + 2)
    c = np.c_[pitch * t / (2 * np.pi) * np.cos(t), pitch * t / (2 * np.pi) * np.sin(t)]
    d = np.gradient(c, axis=0)
    nrm = np.c_[-d[:, 1], d[:, 0]] / np.hypot(d[:, 0], d[:, 1])[:, None]
    outer = c - 0.5 * width * nrm
    inner = c + 0.5 * width * nrm
    return [np.concatenate([outer, inner[::-1]])]


def _comb(teeth=40, length=1.0, gap=0.004, h=0.02):
    """A comb of ``teeth`` long teeth ``gap`` wide and ``gap`` apart on a base: many nearly touching
    parallel sides."""
    w = 2 * teeth * gap
    pts = [(0.0, -0.1), (w, -0.1)]
    for k in range(teeth - 1, -1, -1):  # right to left: the notch floor, then up, across and down the tooth
        right, left = (2 * k + 1) * gap, 2 * k * gap
        pts += [((2 * k + 2) * gap, 0.0), (right, 0.0), (right, length), (left, length)]
    pts.append((0.0, 0.0))
    return [polyline(pts, h)]


def _hole_grid(k=3, gap=1e-10, h=0.05):
    """k x k square holes filling a unit square but for gaps of ``gap`` between them and to the outer loop."""
    cell = (1.0 - (k + 1) * gap) / k
    holes = []
    for i in range(k):
        for j in range(k):
            x0, y0 = gap + i * (cell + gap), gap + j * (cell + gap)
            holes.append(polyline([(x0, y0), (x0, y0 + cell), (x0 + cell, y0 + cell), (x0 + cell, y0)], h))
    return [polyline([(0, 0), (1, 0), (1, 1), (0, 1)], h)] + holes


def catalogue():
    """The near-degenerate cases: ``name -> (loops, sizes, transformable)`` at unit scale.

    ``sizes`` are the size arguments to run with (numbers scale with the domain, None is the implicit
    spacing); a case is ``transformable`` when its feature survives rounding after scaling, rotating and
    moving it 1e5 times its size away (a gap of 1e-9 does, one of 1e-13 does not).
    """
    g9 = 1e-9
    cases = {
        # long collinear runs of boundary nodes
        "collinear_runs": ([polyline([(0, 0), (4, 0), (4, 0.5), (0, 0.5)], 0.005)], [0.05], True),
        "collinear_runs_implicit": ([polyline([(0, 0), (1, 0), (1, 0.25), (0, 0.25)], 0.01)], [None], True),
        "collinear_run_beside_coarse_sides": (
            [polyline([(0, 0), (1, 0), (1, 1), (0, 1)], counts=[1000, 3, 2, 1])], [0.05, None], True),
        # nodes off a line by 1e-13
        "off_line_1e-13": (_off_line(), [0.05], False),
        "off_line_1e-13_implicit": (_off_line(2), [None], False),
        "off_line_1e-9": (_off_line(3, 1e-9), [0.05], True),
        # cocircular nodes
        "regular_128": ([regular(128)], [2 * np.pi / 128, None], True),
        "concentric_regular": ([regular(96), regular(48, 0.5)[::-1]], [None, 0.08], True),
        "lattice_square_with_holes": (_grid_holes(), [1.0, None], True),
        "lattice_staircase": (_staircase(), [1.0, 0.5], True),
        # holes nearly touching each other or the outer loop
        "holes_gap_1e-9": (
            [polyline([(0, 0), (2, 0), (2, 1), (0, 1)], 0.05),
             polyline([(0.3, 0.3), (1 - g9 / 2, 0.3), (1 - g9 / 2, 0.7), (0.3, 0.7)], 0.05),
             polyline([(1 + g9 / 2, 0.2), (1.7, 0.2), (1.7, 0.8), (1 + g9 / 2, 0.8)], 0.05)],
            [0.05, None], True),
        "hole_gap_1e-9_to_outer_side": (
            [polyline([(0, 0), (1, 0), (1, 1), (0, 1)], 0.05),
             polyline([(g9, 0.25), (0.5, 0.25), (0.5, 0.75), (g9, 0.75)], 0.05)], [0.05], True),
        "hole_gap_1e-9_to_outer_corner": (
            [polyline([(0, 0), (1, 0), (1, 1), (0, 1)], 0.05),
             polyline([(g9, g9), (0.4, 0.1), (0.3, 0.3), (0.1, 0.4)], 0.05)], [0.05], True),
        "holes_gap_1e-13": (
            [polyline([(0, 0), (2, 0), (2, 1), (0, 1)], 0.1),
             polyline([(0.3, 0.3), (1.0, 0.3), (1.0, 0.7), (0.3, 0.7)], 0.1),
             polyline([(1.0 + 1e-13, 0.2), (1.7, 0.2), (1.7, 0.8), (1.0 + 1e-13, 0.8)], 0.1)], [0.1], False),
        "hole_vertex_1e-13_from_outer_side": (
            [polyline([(0, 0), (1, 0), (1, 1), (0, 1)], 0.1), np.array([(1e-13, 0.5), (0.5, 0.3), (0.5, 0.7)])],
            [0.1], False),
        "hole_grid_gaps_1e-10": (_hole_grid(), [0.05], False),
        "hole_grid_gaps_1e-10_mixed_spacing": (_hole_grid(h=0.1)[:1] + _hole_grid(h=0.03)[1:], [0.05], False),
        # very thin domains (aspect 1000)
        "thin_fine": ([polyline([(0, 0), (1, 0), (1, 1e-3), (0, 1e-3)], 1e-3)], [1e-3, None], True),
        "thin_coarse": ([np.array([(0, 0), (1, 0), (1, 1e-3), (0, 1e-3)])], [1e-3, None, 0.1], True),
        "thin_medium": ([polyline([(0, 0), (1, 0), (1, 1e-3), (0, 1e-3)], 1e-2)], [1e-3, None], True),
        "thin_annulus": ([regular(256), regular(256, 0.999, phase=np.pi / 256)[::-1]], [None, 0.01], True),
        # boundary spacing jumping 1:100 between neighbouring segments
        "spacing_jump_alternating": (_spacing_jump_alternating(), [0.05, None], True),
        "spacing_jump_at_corners": (
            [polyline([(0, 0), (1, 0), (1, 1), (0, 1)], counts=[100, 1, 10, 100])], [0.05, None], True),
        "spacing_jump_hole": (
            [polyline([(0, 0), (1, 0), (1, 1), (0, 1)], 0.1), regular(628, 0.1, (0.5, 0.5))], [0.1, None], True),
        # input angles down to 1 degree
        "wedge_1deg": (_wedge(1.0, 0.02), [0.02, None], True),
        "wedge_1deg_coarse": (_wedge(1.0, np.inf), [None, 0.05], True),
        "notch_1deg": (_notch(1.0, 0.02), [0.02, None], True),
        "spikes_1deg": (_spikes(1.0, 6, 0.05), [0.05, None], True),
        # long winding corridors and many thin parallel teeth
        "spiral_corridor": (_spiral(), [0.02, None], True),
        "comb_teeth": (_comb(), [0.02, None], True),
        "hole_with_1deg_tip": (
            [polyline([(0, 0), (1, 0), (1, 1), (0, 1)], 0.05), _wedge(1.0, 0.02)[0] * 0.8 + (0.1, 0.5)],
            [0.05], True),
    }
    return cases


#: transforms applied to the transformable cases: (name, scale, angle, offset direction * distance / size)
VARIANTS = [
    ("unit", 1.0, 0.0, 0.0),
    ("small", 1e-3, 0.0, 0.0),
    ("large", 1e3, 0.5, 0.0),
    ("far", 1.0, 0.3, 1e5),
    ("far_small", 1e-3, 1.1, 1e5),
]


def variant(loops, size, name):
    """A catalogue case under the transform ``name`` (see :data:`VARIANTS`)."""
    _, scale, angle, far = next(v for v in VARIANTS if v[0] == name)
    extent = max(float(np.ptp(np.concatenate(loops), axis=0).max()), 1e-300)
    offset = far * scale * extent * np.array([0.6, 0.8])
    return transform(loops, scale, angle, offset), (None if size is None else size * scale)


# ----------------------------------------------------------------------------------------------------------
# the worker: runs and checks cases
# ----------------------------------------------------------------------------------------------------------


def make_size(spec):
    """The size argument from its JSON form: null, a number, or ``{"radial": [cx, cy, h0, h1, r]}`` (h0 at the
    centre growing linearly to h1 at distance r)."""
    if spec is None or isinstance(spec, (int, float)):
        return spec
    if "radial" in spec:
        cx, cy, h0, h1, r = (float(v) for v in spec["radial"])
        return lambda x, y: h0 + (h1 - h0) * np.minimum(1.0, np.hypot(x - cx, y - cy) / r)
    raise ValueError(f"unknown size spec {spec!r}")


def case_json(loops, size, options=None, **extra):
    """A case as a JSON-ready dict (floats round-trip exactly through ``json``)."""
    d = {"loops": [np.asarray(lp, float).tolist() for lp in loops], "size": size, "options": dict(options or {})}
    d.update(extra)
    return d


def _digest(m) -> str:
    h = hashlib.sha1()
    for a in (m.points, m.triangles, m.neighbors, m.boundary, m.node_size):
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


def mesh_problem(m, loops) -> str | None:
    """What is wrong with mesh ``m`` of ``loops`` (None if nothing)."""
    from delvor.domain import prepare_domain
    from delvor.errors import KernelFailure
    from delvor.kernel.checks import check_mesh

    dom = prepare_domain(loops)
    given = np.concatenate([np.asarray(lp, float) for lp in loops])
    nb = len(dom.points)
    if m.n_boundary_nodes != nb:
        return f"n_boundary_nodes is {m.n_boundary_nodes}, the input has {nb} nodes"
    if len(given) == nb and given.tobytes() != np.ascontiguousarray(m.points[:nb]).tobytes():
        k = int(np.flatnonzero((given != m.points[:nb]).any(axis=1))[0])
        return f"input node {k} moved from {given[k].tolist()} to {m.points[k].tolist()}"
    if dom.points.tobytes() != np.ascontiguousarray(m.points[:nb]).tobytes():
        return "the boundary nodes are not the first points, unmoved"
    if not np.array_equal(m.boundary, dom.segments):
        return "mesh.boundary differs from the input segments"
    try:
        check_mesh(m.points, m.triangles, m.neighbors, m.boundary, n_holes=dom.n_loops - 1)
    except KernelFailure as exc:
        return f"check_mesh: {exc}"
    total, err = _triangle_area(m)
    exact = float(exact_area(dom))
    if not abs(total - exact) <= 1e-9 * abs(exact) + err:
        return (f"total triangle area {total!r} differs from the domain's exact area {exact!r} by "
                f"{abs(total - exact):.3g}, more than 1e-9 of it plus the rounding bound {err:.3g}")
    return None


def exact_area(dom) -> Fraction:
    """The domain's area in exact rational arithmetic (outer loop minus holes)."""
    total = Fraction(0)
    for k in range(dom.n_loops):
        p = dom.loop_points(k)
        x = [Fraction(float(v)) for v in p[:, 0]]
        y = [Fraction(float(v)) for v in p[:, 1]]
        n = len(x)
        twice = sum(x[i] * y[(i + 1) % n] - x[(i + 1) % n] * y[i] for i in range(n))
        total += abs(twice) / 2 if k == 0 else -abs(twice) / 2
    return total


def _triangle_area(m) -> tuple[float, float]:
    """The sum of the triangle areas and a bound on its rounding error (each cross product of two rounded
    differences is off by at most a few units in the last place of its two terms)."""
    P, t = np.asarray(m.points), np.asarray(m.triangles)
    u = P[t[:, 1]] - P[t[:, 0]]
    v = P[t[:, 2]] - P[t[:, 0]]
    a, b = u[:, 0] * v[:, 1], u[:, 1] * v[:, 0]
    total = 0.5 * math.fsum(a - b)
    err = 0.5 * 8 * np.finfo(float).eps * math.fsum(np.abs(a) + np.abs(b)) + 1e-300
    return total, err


def near_segment_nodes(m, rel: float = 1e-9) -> list[tuple[int, int, float]]:
    """Interior nodes lying within ``rel`` times a boundary segment's length of that segment, as
    ``(segment, node, parameter along the segment)``.

    Such a node is the apex of the triangle on the segment (any node that close to the segment's interior
    would lie inside that triangle otherwise), so only those apexes are measured: height over length.
    """
    t, nbr = np.asarray(m.triangles), np.asarray(m.neighbors)
    j, i = np.nonzero(nbr < 0)  # sides without neighbour: the boundary segments
    a, b, c = t[j, i], t[j, (i + 1) % 3], t[j, (i + 2) % 3]
    inner = c >= m.n_boundary_nodes
    a, b, c = a[inner], b[inner], c[inner]
    P = np.asarray(m.points)
    d, w = P[b] - P[a], P[c] - P[a]
    L2 = (d * d).sum(axis=1)
    height = np.abs(d[:, 0] * w[:, 1] - d[:, 1] * w[:, 0]) / L2  # over the length
    along = (w * d).sum(axis=1) / L2
    hit = np.flatnonzero((height < rel) & (along > 0) & (along < 1))
    seg_of = {(int(x), int(y)): k for k, (x, y) in enumerate(np.asarray(m.boundary))}
    return [(seg_of.get((int(a[h]), int(b[h])), -1), int(c[h]), float(along[h])) for h in hit]


def _is_delaunay(m) -> bool:
    """Whether every side that is not an input segment is locally Delaunay (exact incircle)."""
    from delvor.errors import KernelFailure
    from delvor.kernel.checks import check_mesh

    try:
        check_mesh(m.points, m.triangles, m.neighbors, m.boundary, delaunay=True)
    except KernelFailure:
        return False
    return True


def evaluate(case: dict) -> dict:
    """Mesh one case (twice unless ``repeat`` is false) and report what happened."""
    import delvor

    if "_probe" in case:  # the harness's own test: stall or allocate on request
        if case["_probe"] == "sleep":
            time.sleep(3600)
        np.ones(int(case["_bytes"]) // 8)
        return {"status": "ok"}
    loops = [np.asarray(lp, dtype=float).reshape(-1, 2) for lp in case["loops"]]
    options = dict(case.get("options") or {})
    t0 = time.perf_counter()
    try:
        m = delvor.triangulate(loops, make_size(case.get("size")), **options)
    except delvor.MeshError as exc:
        return {"status": "error", "error": type(exc).__name__, "message": str(exc),
                "time": time.perf_counter() - t0}
    except Exception as exc:  # noqa: BLE001 - reported, not raised: the worker keeps serving
        return {"status": "exception", "error": type(exc).__name__, "message": str(exc),
                "traceback": traceback.format_exc(limit=8)}
    elapsed = time.perf_counter() - t0
    out = {"status": "ok", "n_points": m.n_points, "n_triangles": m.n_triangles, "time": elapsed,
           "digest": _digest(m)}
    problem = mesh_problem(m, loops)
    if problem:
        return dict(out, status="invalid", message=problem)
    if m.n_triangles:
        out["min_angle"] = float(delvor.mesh2d.triangle_quality(m.points, m.triangles)["angles"].min())
    out["delaunay"] = _is_delaunay(m)
    on = near_segment_nodes(m)
    if on:
        out["on_segment"] = len(on)
        out["on_segment_example"] = on[0]
    if case.get("repeat", True):
        again = delvor.triangulate(loops, make_size(case.get("size")), **options)
        if _digest(again) != out["digest"]:
            return dict(out, status="nondeterministic",
                        message=f"second run: {again.n_points} nodes, {again.n_triangles} triangles")
    return out


def _serve(memory_bytes: int) -> None:
    """Worker loop: one JSON case per line on stdin, one JSON result per line on the original stdout."""
    import resource

    if memory_bytes > 0:
        resource.setrlimit(resource.RLIMIT_AS, (memory_bytes, memory_bytes))
    out = os.fdopen(os.dup(1), "w")
    os.dup2(2, 1)  # anything else printed goes to stderr, not into the replies
    for line in sys.stdin:
        if not line.strip():
            continue
        try:
            reply = evaluate(json.loads(line))
        except MemoryError:
            reply = {"status": "exception", "error": "MemoryError", "message": "memory cap reached"}
        out.write(json.dumps(reply) + "\n")
        out.flush()


class Worker:
    """A worker process that meshes cases under a time limit and a memory cap (restarted after a crash or a
    hang). ``run(case)`` returns the worker's reply, or ``{"status": "hang"}`` / ``{"status": "crash"}``."""

    def __init__(self, memory_bytes: int = 4 * 2**30, startup_timeout: float = 900.0):
        self.memory_bytes = int(memory_bytes)
        self.startup_timeout = startup_timeout
        self.proc = None
        self.starts = 0

    def _start(self) -> None:
        self._stderr = tempfile.TemporaryFile(mode="w+")  # noqa: SIM115 - open as long as the worker runs
        env = dict(os.environ, PYTHONFAULTHANDLER="1")
        self.proc = subprocess.Popen(
            [sys.executable, str(HERE), "--serve", str(self.memory_bytes)],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self._stderr, text=True, bufsize=1, env=env,
        )
        self.starts += 1
        # warm up (loading or compiling the kernel) under its own, longer limit, so that no timed case pays
        # for a compilation: a square; a notch whose boundary triangulation misses a segment (the recovery
        # kernels are compiled only when one is missing); a square with a hole, size from the boundary
        # (the nesting checks, the implicit spacing)
        square = [(0, 0), (1, 0), (1, 1), (0, 1)]
        hole = [(0.4, 0.4), (0.4, 0.6), (0.6, 0.6), (0.6, 0.4)]
        notch = [(0, 0), (4, 0), (4, 1), (2, 0.05), (0, 1)]
        for loops, size in (([square], 0.25), ([notch], 0.25), ([square, hole], None)):
            warm = self._ask(case_json(loops, size, repeat=False), self.startup_timeout)
            if warm.get("status") != "ok":
                raise RuntimeError(f"the worker did not start: {warm}")

    def _stderr_tail(self, n=2000) -> str:
        self._stderr.flush()
        self._stderr.seek(0)
        return self._stderr.read()[-n:]

    def _ask(self, case: dict, timeout: float) -> dict:
        assert self.proc is not None and self.proc.stdin is not None and self.proc.stdout is not None
        try:
            self.proc.stdin.write(json.dumps(case) + "\n")
            self.proc.stdin.flush()
        except BrokenPipeError:
            pass
        sel = selectors.DefaultSelector()
        sel.register(self.proc.stdout, selectors.EVENT_READ)
        t0 = time.perf_counter()
        ready = sel.select(timeout)
        sel.close()
        if not ready:
            self.close()
            return {"status": "hang", "message": f"no answer within {timeout:g} s", "time": time.perf_counter() - t0}
        line = self.proc.stdout.readline()
        if not line:
            rc = self.proc.wait()
            tail = self._stderr_tail()
            self.proc = None
            return {"status": "crash", "returncode": rc, "message": f"worker died (exit status {rc})",
                    "stderr": tail}
        return json.loads(line)

    def run(self, case: dict, timeout: float = 60.0) -> dict:
        if self.proc is None or self.proc.poll() is not None:
            self._start()
        return self._ask(case, timeout)

    def close(self) -> None:
        if self.proc is not None:
            if self.proc.poll() is None:
                self.proc.kill()
            self.proc.wait()
            self.proc = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def save_fixture(case: dict, reply: dict, name: str, folder: Path = FIXTURES) -> Path:
    """Write a failing case as ``folder/name.json`` (with what happened) for :func:`test_fixture_replays`."""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{name}.json"
    data = dict(case, found={k: reply[k] for k in ("status", "error", "message", "returncode") if k in reply})
    path.write_text(json.dumps(data, indent=None) + "\n")
    return path


def failure_text(case: dict, reply: dict) -> str:
    brief = {k: v for k, v in reply.items() if k not in ("digest",)}
    loops = case["loops"]
    return (f"{reply.get('status')}: {reply.get('message', '')}\n  reply: {json.dumps(brief)[:1500]}\n"
            f"  input: {len(loops)} loops, {sum(len(lp) for lp in loops)} nodes, size {case.get('size')!r}, "
            f"options {case.get('options')}\n  case: {json.dumps(case)[:3000]}")


if __name__ == "__main__" and len(sys.argv) >= 2 and sys.argv[1] == "--serve":
    sys.path.insert(0, str(HERE.parent))
    _serve(int(sys.argv[2]) if len(sys.argv) > 2 else 0)
    sys.exit(0)


# ----------------------------------------------------------------------------------------------------------
# the tests
# ----------------------------------------------------------------------------------------------------------

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

CASE_TIMEOUT = 60.0  # seconds per case (typical cases take well under one)


@pytest.fixture(scope="module")
def worker():
    with Worker() as w:
        yield w


def _ok(worker, case, timeout=CASE_TIMEOUT):
    reply = worker.run(case, timeout)
    assert reply["status"] == "ok", failure_text(case, reply)
    return reply


CATALOGUE = catalogue()
CATALOGUE_RUNS = [
    (name, k, v)
    for name, (loops, sizes, movable) in CATALOGUE.items()
    for k in range(len(sizes))
    for v in ([v[0] for v in VARIANTS] if movable else ["unit"])
    if v == "unit" or k == 0  # every size at unit scale, the first size under every transform
]


@pytest.mark.parametrize("name, k, var", CATALOGUE_RUNS,
                         ids=[f"{n}-{'implicit' if CATALOGUE[n][1][k] is None else f'h{k}'}-{v}"
                              for n, k, v in CATALOGUE_RUNS])
def test_near_degenerate_input_meshes(worker, name, k, var):
    loops, sizes, _ = CATALOGUE[name]
    tl, size = variant(loops, sizes[k], var)
    _ok(worker, case_json(tl, size, repeat=var == "unit"))


@st.composite
def random_cases(draw):
    """A random domain (see :func:`random_domain`), scaled 1e-3..1e3, rotated, moved up to 1e5 times its size
    away, with a uniform, implicit or graded size and random options."""
    seed = draw(st.integers(0, 2**32 - 1))
    loops, h = random_domain(np.random.default_rng(seed))
    scale = 10.0 ** draw(st.floats(-3.0, 3.0))
    angle = draw(st.floats(0.0, 2 * np.pi))
    far = draw(st.sampled_from([0.0, 0.0, 10.0, 1e3, 1e5]))
    direction = draw(st.floats(0.0, 2 * np.pi))
    offset = far * 2.0 * scale * np.array([math.cos(direction), math.sin(direction)])
    loops = transform(loops, scale, angle, offset)
    kind = draw(st.sampled_from(["uniform", "uniform", "implicit", "graded"]))
    if kind == "uniform":
        size = h * scale
    elif kind == "implicit":
        size = None
    else:
        size = {"radial": [float(offset[0]), float(offset[1]), h * scale / 3, 2 * h * scale, scale]}
    options = {}
    if draw(st.booleans()):
        options["smooth"] = draw(st.booleans())
        options["placement"] = draw(st.sampled_from(["eq4", "frontal", "auto"]))
        options["seed"] = draw(st.integers(0, 1000))
    return case_json(loops, size, options, seed=seed)


@settings(max_examples=150, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(random_cases())
def test_random_polygons_with_holes_mesh_at_any_scale_and_position(worker, case):
    _ok(worker, case)


@settings(max_examples=40, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**32 - 1), st.sampled_from([0.0, 1e-13, 1e-9]), st.integers(0, 3))
def test_random_collinear_and_cocircular_boundaries_mesh(worker, seed, eps, shape):
    """Boundary nodes on few lines or circles (a random polygon's sides cut into many pieces, a regular
    polygon), optionally pushed off them by eps, at a random size."""
    rng = np.random.default_rng(seed)
    if shape == 0:  # a random polygon's sides in long collinear runs
        outer = refine_loop(star(rng, 6, 1.0, max_gap=np.pi / 2), rng.uniform(0.005, 0.05))
    elif shape == 1:  # all nodes on one circle
        outer = regular(int(rng.integers(3, 200)), 1.0, phase=rng.uniform(0, np.pi))
    elif shape == 2:  # a lattice rectangle
        a, b = (int(v) for v in rng.integers(1, 20, 2))
        outer = polyline([(0, 0), (a, 0), (a, b), (0, b)], 1.0) / max(a, b)
    else:  # concentric regular polygons
        outer = regular(int(rng.integers(8, 120)), 1.0)
    loops = [outer]
    if shape == 3:
        loops.append(regular(int(rng.integers(3, 60)), rng.uniform(0.2, 0.8), phase=rng.uniform(0, 1))[::-1])
    if eps:
        loops = [lp * (1.0 + eps * rng.choice([-1.0, 1.0], (len(lp), 1))) for lp in loops]
    size = [None, float(rng.uniform(0.03, 0.2))][int(rng.integers(0, 2))]
    _ok(worker, case_json(loops, size, seed=seed))


@st.composite
def option_sets(draw):
    """Any options within the ranges triangulate accepts."""
    opts = {}
    for name, strategy in (
        ("min_angle", st.floats(0.0, 34.0)), ("size_ratio", st.floats(0.5, 100.0)), ("rho_min", st.integers(3, 12)),
        ("spacing_factor", st.floats(0.3, 1.0)), ("shape_spacing_factor", st.floats(0.25, 1.0)),
        ("relaxation", st.floats(0.0, 2.0)), ("smooth_iterations", st.integers(0, 20)), ("smooth", st.booleans()),
        ("placement", st.sampled_from(["eq4", "frontal", "auto"])), ("refine", st.booleans()),
        ("seed", st.integers(0, 2**31 - 1)),
    ):
        if draw(st.booleans()):
            opts[name] = draw(strategy)
    return opts


@settings(max_examples=40, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**32 - 1), option_sets(), st.sampled_from(["uniform", "implicit"]))
def test_any_options_in_range_mesh(worker, seed, options, kind):
    loops, h = random_domain(np.random.default_rng(seed))
    _ok(worker, case_json(loops, h if kind == "uniform" else None, options, seed=seed))


FIXTURE_FILES = sorted(FIXTURES.glob("robust_2d_*.json")) if FIXTURES.is_dir() else []


def _fixture_param(path):
    data = json.loads(path.read_text())
    marks = [pytest.mark.xfail(strict=True, reason=data["xfail"])] if data.get("xfail") else []
    return pytest.param(path, id=path.stem, marks=marks)


@pytest.mark.parametrize("path", [_fixture_param(p) for p in FIXTURE_FILES])
def test_fixture_replays(worker, path):
    """Every failing input found so far (``tests/fixtures/robust_2d_*.json``) gives what it should now: a
    valid, repeatable mesh, or the named error for the invalid ones."""
    case = json.loads(path.read_text())
    reply = worker.run(case, case.get("timeout", CASE_TIMEOUT))
    expect = case.get("expect", "mesh")
    expect = [expect] if isinstance(expect, str) else list(expect)  # one outcome, or any of several
    got = "mesh" if reply["status"] == "ok" else reply.get("error") if reply["status"] == "error" else None
    assert got in expect, failure_text(case, reply)
    checks = case.get("checks", {})
    if "max_seconds" in checks:
        assert reply["time"] <= checks["max_seconds"], f"{got} after {reply['time']:.2f} s"
    if "no_node_on_segment" in checks:
        assert "on_segment" not in reply, (
            f"{reply['on_segment']} interior node(s) within 1e-9 of a boundary segment, e.g. (segment, node, "
            f"parameter) = {reply['on_segment_example']}")
    if "min_nodes" in checks:
        assert reply["n_points"] >= checks["min_nodes"], f"{reply['n_points']} nodes, the size asks for about " \
            f"{checks['min_nodes'] * 2}"


def test_worker_reports_hangs_crashes_and_the_memory_cap_instead_of_dying():
    """The harness itself: a case that does not end is a hang, a dead worker a crash, an allocation past the
    cap a MemoryError; the worker restarts for the next case."""
    square = case_json([[(0, 0), (1, 0), (0, 1)]], 0.5)
    with Worker(memory_bytes=3 * 2**30) as w:
        assert w.run(square)["status"] == "ok"
        reply = w.run({"_probe": "sleep"}, timeout=1.0)
        assert reply["status"] == "hang"
        assert w.run(square)["status"] == "ok"
        w.proc.send_signal(9)
        w.proc.wait()
        assert w._ask(square, 30)["status"] == "crash"
        assert w.run({"_probe": "allocate", "_bytes": 8 * 2**30})["error"] == "MemoryError"
        assert w.run(square)["status"] == "ok"
        assert w.starts == 3
