"""delvor.triangulate: validity, the paper's steps, quality floor, determinism, errors."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import delvor
from delvor.kernel.checks import check_mesh

CASES = Path(__file__).resolve().parents[2] / "shared" / "bench" / "cases"


def polyline(corners, h):
    out = []
    n = len(corners)
    for i in range(n):
        a = np.asarray(corners[i], float)
        b = np.asarray(corners[(i + 1) % n], float)
        k = max(1, math.ceil(np.linalg.norm(b - a) / h))
        out.extend(a + (b - a) * s / k for s in range(k))
    return np.array(out)


def circle(cx, cy, r, h):
    k = max(8, math.ceil(2 * math.pi * r / h))
    t = np.linspace(0, 2 * math.pi, k, endpoint=False)
    return np.c_[cx + r * np.cos(t), cy + r * np.sin(t)]


def square(h=0.1):
    return polyline([(0, 0), (1, 0), (1, 1), (0, 1)], h)


def plate_with_holes(h):
    return [polyline([(0, 0), (2, 0), (2, 1), (0, 1)], h), circle(0.5, 0.5, 0.2, h), circle(1.4, 0.5, 0.25, h)]


def assert_valid(mesh, loops, delaunay=False):
    from delvor.domain import prepare_domain

    dom = prepare_domain(loops)
    check_mesh(mesh.points, mesh.triangles, mesh.neighbors, mesh.boundary, delaunay=delaunay, area=dom.area,
               n_holes=dom.n_loops - 1, rtol=1e-9)
    nb = len(dom.points)
    assert np.array_equal(mesh.points[:nb], dom.points), "boundary nodes must come first, unmoved"


def test_boundary_nodes_first_unmoved_and_no_steiner_node_on_boundary():
    loops = plate_with_holes(0.05)
    m = delvor.triangulate(loops, 0.05)
    assert_valid(m, loops)
    assert m.n_boundary_nodes == sum(len(lp) for lp in loops)
    # every side without a neighbour is an input segment: checked by check_mesh(boundary=...)


def test_area_of_triangles_equals_domain_area():
    loops = plate_with_holes(0.04)
    m = delvor.triangulate(loops, 0.04)
    from delvor.domain import prepare_domain

    assert m.area() == pytest.approx(prepare_domain(loops).area, rel=1e-12)


def test_mesh_is_constrained_delaunay_before_smoothing():
    loops = plate_with_holes(0.05)
    m = delvor.triangulate(loops, 0.05, smooth=False)
    assert_valid(m, loops, delaunay=True)


def test_mesh_is_constrained_delaunay_after_smoothing_and_flips():
    loops = plate_with_holes(0.05)
    m = delvor.triangulate(loops, 0.05)
    assert_valid(m, loops, delaunay=True)


def test_boundary_triangulation_only_uses_boundary_nodes():
    loops = plate_with_holes(0.1)
    m = delvor.triangulate(loops, 0.1, refine=False)
    assert m.n_points == m.n_boundary_nodes
    assert_valid(m, loops, delaunay=True)


def test_hole_triangles_are_removed():
    loops = plate_with_holes(0.05)
    m = delvor.triangulate(loops, 0.05)
    c = m.points[m.triangles].mean(axis=1)
    assert not np.any(np.hypot(c[:, 0] - 0.5, c[:, 1] - 0.5) < 0.2 - 0.01)
    assert not np.any(np.hypot(c[:, 0] - 1.4, c[:, 1] - 0.5) < 0.25 - 0.01)


def test_same_input_gives_the_same_mesh_bit_for_bit():
    loops = plate_with_holes(0.05)
    a = delvor.triangulate(loops, 0.05)
    b = delvor.triangulate(loops, 0.05)
    assert np.array_equal(a.points, b.points) and np.array_equal(a.triangles, b.triangles)
    assert a.points.tobytes() == b.points.tobytes()


def test_either_orientation_is_accepted():
    loops = plate_with_holes(0.1)
    flipped = [lp[::-1] for lp in loops]
    m = delvor.triangulate(flipped, 0.1)
    assert_valid(m, flipped)


def test_shapely_polygon_is_accepted():
    shapely = pytest.importorskip("shapely")
    loops = plate_with_holes(0.1)
    poly = shapely.Polygon(loops[0], [loops[1], loops[2]])
    m = delvor.triangulate(poly, 0.1)
    assert m.area() == pytest.approx(poly.area, rel=1e-12)


def test_size_callable_grades_the_mesh():
    loops = [square(0.02)]
    m = delvor.triangulate(loops, lambda x, y: 0.02 + 0.1 * x)
    c = m.points[m.triangles].mean(axis=1)
    area = delvor.mesh2d.triangle_quality(m.points, m.triangles)["area"]
    left = area[c[:, 0] < 0.2].mean()
    right = area[c[:, 0] > 0.8].mean()
    assert right > 5 * left


def test_implicit_spacing_follows_the_boundary_spacing():
    case = json.loads((CASES / "graded_implicit.json").read_text()) if CASES.exists() else None
    if case is None:
        pytest.skip("shared benchmark cases not present")
    m = delvor.triangulate(case["loops"], None)
    c = m.points[m.triangles].mean(axis=1)
    e = np.linalg.norm(m.points[m.triangles[:, 0]] - m.points[m.triangles[:, 1]], axis=1)
    assert e[c[:, 0] > 0.8].mean() > 3 * e[c[:, 0] < 0.1].mean()
    q = m.quality()
    assert q.min_angle > 25 and q.gamma_mean > 0.95


@pytest.mark.parametrize("offset", [0.0, 6e4, -3e3])
def test_implicit_spacing_far_from_a_finely_divided_hole_is_the_outer_spacing(offset):
    """Eq. (6) is interpolated over the boundary triangulation. A point is located in it by a walk; over the
    domain's elements alone the walk stops at the hole's boundary whenever the hole lies between its start
    and the point, and the hole's spacing (1:100 here) then spread outwards from element to element (at one
    placement refinement did not end). The walk goes through the whole triangulation in the fictitious
    rectangle, so the spacing away from the hole follows the outer boundary, wherever the domain lies."""
    outer = polyline([(0, 0), (1, 0), (1, 1), (0, 1)], 0.1)
    hole = circle(0.5, 0.5, 0.1, 0.001)[::-1]
    rot = np.array([[math.cos(0.3), -math.sin(0.3)], [math.sin(0.3), math.cos(0.3)]])
    m = delvor.triangulate([outer @ rot.T + offset, hole @ rot.T + offset], None)
    p = (m.points - offset) @ rot  # back in the square's frame
    c = p[m.triangles].mean(axis=1)
    e = np.linalg.norm(p[m.triangles[:, 0]] - p[m.triangles[:, 1]], axis=1)
    corners = np.linalg.norm(c - 0.5, axis=1) > 0.55  # the square's corners, at least 0.45 from the hole
    assert e[corners].mean() > 0.05, e[corners].mean()
    assert 7_000 < len(m.triangles) < 9_500, len(m.triangles)
    q = m.quality()
    assert q.min_angle > 25 and q.gamma_mean > 0.9


def test_spacing_test_keeps_new_nodes_apart():
    # eq. (8): no node is accepted closer than D / sqrt(2) to a node it would be joined to
    h = 0.05
    m = delvor.triangulate([square(h)], h, smooth=False)
    t = m.triangles
    e = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    e = e[(e >= m.n_boundary_nodes).any(axis=1)]
    length = np.linalg.norm(m.points[e[:, 0]] - m.points[e[:, 1]], axis=1)
    assert length.min() >= h / math.sqrt(2) * (1 - 1e-9)
    assert m.info["rejected_spacing"] > 0


def test_smoothing_keeps_boundary_fixed_and_improves_quality():
    loops = plate_with_holes(0.05)
    raw = delvor.triangulate(loops, 0.05, smooth=False)
    smooth = delvor.triangulate(loops, 0.05)
    nb = raw.n_boundary_nodes
    assert np.array_equal(raw.points[:nb], smooth.points[:nb])
    assert smooth.quality().gamma_mean > raw.quality().gamma_mean
    assert smooth.quality().min_angle >= raw.quality().min_angle - 1e-9


@pytest.mark.parametrize("placement", ["eq4", "frontal", "auto"])
def test_both_placements_give_valid_meshes(placement):
    loops = plate_with_holes(0.05)
    m = delvor.triangulate(loops, 0.05, placement=placement)
    assert_valid(m, loops, delaunay=True)
    assert m.quality().min_angle > 25


BENCH = sorted(CASES.glob("*.json")) if CASES.exists() else []


@pytest.mark.parametrize("path", BENCH, ids=[p.stem for p in BENCH])
def test_quality_floor_on_the_benchmark_cases(path):
    case = json.loads(path.read_text())
    m = delvor.triangulate(case["loops"], case["size"])
    q = m.quality()
    assert_valid(m, case["loops"])
    # graded_implicit's boundary spacing jumps (0.015 against 0.05 at two corners): the 30 degree floor
    # is for even boundary spacing, this case gets a lower one
    assert q.min_angle >= (25.0 if path.stem == "graded_implicit" else 30.0)
    assert q.gamma_mean >= 0.95
    assert q.gamma_p05 >= 0.85
    assert q.edge_ratio_in_band >= 0.85


def test_far_from_origin_and_scaled_domains_mesh_alike():
    base = plate_with_holes(0.05)
    ref = delvor.triangulate(base, 0.05)
    for scale, shift in [(1e-3, 0.0), (1e3, 0.0), (1.0, 1e5)]:
        loops = [lp * scale + shift for lp in base]
        m = delvor.triangulate(loops, 0.05 * scale)
        assert_valid(m, loops)
        assert abs(m.n_triangles - ref.n_triangles) < 0.05 * ref.n_triangles
        assert m.quality().min_angle > 28


# ---- errors -----------------------------------------------------------------------------------------


@pytest.mark.parametrize("size", [0.0, -1.0, float("nan"), float("inf"), "big", True])
def test_bad_size_is_rejected(size):
    with pytest.raises(delvor.InvalidSize):
        delvor.triangulate([square()], size)


def test_bad_size_callable_is_rejected():
    with pytest.raises(delvor.InvalidSize, match="positive"):
        delvor.triangulate([square()], lambda x, y: x - 0.5)
    with pytest.raises(delvor.InvalidSize, match="raised"):
        delvor.triangulate([square()], lambda x, y: 1 / 0)


def test_max_points_guard_fails_fast():
    import time

    t = time.perf_counter()
    with pytest.raises(delvor.TooManyPoints, match="max_points"):
        delvor.triangulate([square()], 1e-6, max_points=1_000_000)
    assert time.perf_counter() - t < 1.0


def test_bad_option_is_rejected():
    with pytest.raises(delvor.InvalidInput, match="min_angle"):
        delvor.triangulate([square()], 0.1, min_angle=80)
