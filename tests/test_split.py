"""Refinement of a large domain in two halves joined along a chord (delvor._split)."""

from __future__ import annotations

import numpy as np
import pytest
from test_triangulate import circle, plate_with_holes, polyline

import delvor
from delvor import _split
from delvor.domain import prepare_domain
from delvor.kernel.checks import check_mesh
from delvor.sizing import make_size_field

H = 0.0055  # about 64,000 nodes on the 2 x 1 plate with two holes: above _split.MIN_NODES


@pytest.fixture(scope="module")
def plate():
    return plate_with_holes(H)


@pytest.fixture(scope="module")
def meshes(plate):
    return {k: delvor.triangulate(plate, H, threads=k) for k in (1, 2, 3)}


def test_a_large_domain_is_refined_in_two_halves_the_same_with_two_or_three_threads(plate, meshes):
    m1, m2 = meshes[2], meshes[3]
    assert m1.info["timings"].get("halves") == 2
    assert m1.info["timings"]["pieces"] == 2  # each half below MIN_NODES: not cut again
    assert np.array_equal(m1.points, m2.points) and np.array_equal(m1.triangles, m2.triangles)
    nb = sum(len(loop) for loop in plate)
    assert np.array_equal(m1.points[:nb], np.concatenate(plate))  # the boundary nodes first, as given
    check_mesh(m1.points, m1.triangles, m1.neighbors, m1.boundary, delaunay=True)
    q = m1.quality()
    assert q.gamma_mean >= 0.95 and q.min_angle >= 30.0
    # the two halves' elements cover the domain, no more and no less
    e1 = m1.points[m1.triangles[:, 1]] - m1.points[m1.triangles[:, 0]]
    e2 = m1.points[m1.triangles[:, 2]] - m1.points[m1.triangles[:, 0]]
    area = 0.5 * (e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]).sum()
    assert area == pytest.approx(2.0 - np.pi * (0.2**2 + 0.25**2), rel=2e-3)


def test_one_thread_refines_the_domain_in_one_piece_as_good(meshes):
    whole, halves = meshes[1], meshes[2]
    assert "halves" not in whole.info["timings"]
    check_mesh(whole.points, whole.triangles, whole.neighbors, whole.boundary, delaunay=True)
    qw, qh = whole.quality(), halves.quality()
    assert abs(qw.gamma_mean - qh.gamma_mean) < 0.003 and qh.min_angle >= 30.0
    assert abs(whole.n_triangles - halves.n_triangles) < 0.01 * whole.n_triangles


def test_the_chord_joins_the_halves_with_every_side_linked_and_the_holes_on_their_sides(plate):
    dom = prepare_domain(plate)
    field = make_size_field(H, dom.bbox)
    split = _split.plan(dom, field, 1e6, len(dom.points) + 4)
    assert split is not None
    a, b = dom.points[split.path[0]], dom.points[split.path[-1]]
    # across the longer (x) side, near its middle; the circles' first nodes on the sides of their halves
    assert abs(a[0] - 1.0) < 0.25 and abs(b[0] - 1.0) < 0.25 and {a[1], b[1]} == {0.0, 1.0}
    holes = [len(loops) - 1 for loops in split.loops]
    assert holes == [1, 1]
    # every boundary node of the domain in exactly one half but the chord's ends, in both
    n0, n1 = (set(ids.tolist()) for ids in split.ids)
    both = n0 & n1
    assert both == set(split.path.tolist())
    assert (n0 | n1) >= set(range(len(dom.points)))


def _assert_one_good_mesh(m, dom):
    """The pieces' mesh is one constrained Delaunay mesh of the domain (its area, its holes), the boundary
    nodes first as given, at the quality floor."""
    check_mesh(m.points, m.triangles, m.neighbors, m.boundary, delaunay=True, area=dom.area,
               n_holes=dom.n_loops - 1, rtol=1e-9)
    assert np.array_equal(m.points[: len(dom.points)], dom.points)
    q = m.quality()
    assert q.gamma_mean >= 0.95 and q.min_angle >= 30.0


def _loop_area(loop):
    x, y = np.asarray(loop).T
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


@pytest.mark.parametrize("turn", [(1, 1), (1, -1), (-1, 1), (-1, -1)], ids=["ccw-ccw", "ccw-cw", "cw-ccw", "cw-cw"])
def test_the_halves_cover_the_domain_whichever_way_its_loops_turn(turn):
    h = 0.004
    loops = [polyline([(0, 0), (1, 0), (1, 1), (0, 1)], h)[::turn[0]], circle(0.5, 0.5, 0.15, h)[::turn[1]],
             circle(0.2, 0.5, 0.05, h)[::turn[1]], circle(0.8, 0.8, 0.05, h)[::-turn[1]]]
    dom = prepare_domain(loops)
    split = _split.plan(dom, make_size_field(h, dom.bbox), 1e6, len(dom.points) + 4)
    assert split is not None
    area = [abs(_loop_area(half[0])) - sum(abs(_loop_area(hole)) for hole in half[1:]) for half in split.loops]
    assert sum(area) == pytest.approx(dom.area, rel=1e-12)
    assert abs(area[0] - area[1]) < 0.01 * dom.area
    assert sorted(len(half) for half in split.loops) == [2, 2]  # the small holes, one on each side


def test_a_hole_across_the_middle_is_cut_through_and_its_arcs_go_to_either_half():
    h = 0.004
    loops = [polyline([(0, 0), (1, 0), (1, 1), (0, 1)], h), circle(0.5, 0.5, 0.15, h)]
    dom = prepare_domain(loops)
    split = _split.plan(dom, make_size_field(h, dom.bbox), 1e6, len(dom.points) + 4)
    assert split is not None
    # two pieces, from the outer loop to the hole and from the hole to the outer loop, at the middle
    assert np.count_nonzero(split.path == -1) == 1
    ends = dom.points[split.path[[0, -1]]]
    assert np.allclose(ends[:, 0], 0.5, atol=h) and set(ends[:, 1]) == {0.0, 1.0}
    # neither half has a hole left; their areas are even and sum to the domain's
    assert [len(half) for half in split.loops] == [1, 1]
    areas = [abs(_loop_area(half[0])) for half in split.loops]
    assert sum(areas) == pytest.approx(dom.area, rel=1e-12)
    assert abs(areas[0] - areas[1]) < 0.01 * dom.area
    # every hole node in one half or both (the two where the chord meets it)
    n0, n1 = (set(ids.tolist()) for ids in split.ids)
    hole = set(range(dom.loop_offsets[1], dom.loop_offsets[2]))
    assert hole <= n0 | n1 and len(hole & n0 & n1) == 2
    meshes = [delvor.triangulate(loops, h, threads=k) for k in (2, 3)]
    m = meshes[0]
    assert m.info["timings"].get("halves") == 2
    assert np.array_equal(m.points, meshes[1].points) and np.array_equal(m.triangles, meshes[1].triangles)
    _assert_one_good_mesh(m, dom)


def test_a_half_large_enough_is_cut_again_and_the_four_pieces_join_into_one_mesh():
    h = 0.0028  # about 137,000 nodes: each half above MIN_NODES
    loops = [polyline([(0, 0), (1, 0), (1, 1), (0, 1)], h), circle(0.5, 0.5, 0.15, h)]
    dom = prepare_domain(loops)
    split = _split.plan(dom, make_size_field(h, dom.bbox), 1e6, len(dom.points) + 4)
    subs = _split.second_level(split, h)
    assert all(sub is not None for sub in subs)
    # each half's pieces cover it: their areas sum to the half's
    for half, sub in zip(split.loops, subs):
        area = [abs(_loop_area(p[0])) - sum(abs(_loop_area(q)) for q in p[1:]) for p in sub.loops]
        assert sum(area) == pytest.approx(abs(_loop_area(half[0])) - sum(abs(_loop_area(q)) for q in half[1:]),
                                          rel=1e-12)
    meshes = [delvor.triangulate(loops, h, threads=k) for k in (2, 3)]
    m = meshes[0]
    assert m.info["timings"]["pieces"] == 4
    assert np.array_equal(m.points, meshes[1].points) and np.array_equal(m.triangles, meshes[1].triangles)
    _assert_one_good_mesh(m, dom)


def test_a_domain_without_a_line_across_it_that_meets_each_loop_at_most_twice_is_refined_in_one_piece():
    # a C-shaped hole: every line across the middle 40 % of either side meets it four times
    c_hole = [(0.2, 0.2), (0.8, 0.2), (0.8, 0.72), (0.75, 0.72), (0.75, 0.25), (0.25, 0.25), (0.25, 0.75),
              (0.75, 0.75), (0.75, 0.78), (0.8, 0.78), (0.8, 0.8), (0.2, 0.8)]
    outer = polyline([(0, 0), (1, 0), (1, 1), (0, 1)], 0.004)
    hole = polyline(c_hole, 0.004)
    dom = prepare_domain([outer, hole])
    assert _split.plan(dom, make_size_field(0.0035, dom.bbox), 1e6, len(dom.points) + 4) is None
    m = delvor.triangulate([outer, hole], 0.0035, threads=2)
    assert "halves" not in m.info["timings"]
    check_mesh(m.points, m.triangles, m.neighbors, m.boundary, delaunay=True)


def test_the_implicit_spacing_and_small_domains_are_not_split(plate):
    dom = prepare_domain(plate)
    assert _split.plan(dom, make_size_field(None, dom.bbox), 1e6, 0) is None
    assert _split.plan(dom, make_size_field(H, dom.bbox), _split.MIN_NODES - 1, 0) is None


def test_a_half_that_fails_leaves_the_domain_to_be_refined_in_one_piece(plate, meshes, monkeypatch):
    def fail(*args, **kwargs):
        raise delvor.InvalidGeometry("a half that does not mesh")

    monkeypatch.setattr(_split, "mesh_halves", fail)
    m = delvor.triangulate(plate, H, threads=2)
    assert "halves" not in m.info["timings"]
    check_mesh(m.points, m.triangles, m.neighbors, m.boundary, delaunay=True)
    assert m.quality().gamma_mean >= 0.95


def _wavy(rng, cx, cy, r, h, waves, amp, clockwise):
    n = max(12, int(2 * np.pi * r / h))
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    rr = r * (1 + amp * np.sin(waves * t + rng.uniform(0, 2 * np.pi)))
    pts = np.c_[cx + rr * np.cos(t), cy + rr * np.sin(t)]
    return pts[::-1] if clockwise else pts


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_wavy_domains_with_wavy_holes_split_into_pieces_mesh_as_one(seed):
    # a wavy outer loop and up to four wavy holes, either orientation, at about 300k triangles: the lines
    # across them meet the loops at any angle, cross holes or pass between them
    rng = np.random.default_rng(seed)
    h = 0.005
    loops = [_wavy(rng, 0, 0, 1.0, h, int(rng.integers(2, 6)), rng.uniform(0, 0.25), rng.random() < 0.5)]
    centres = []
    for _ in range(int(rng.integers(1, 5))):
        cx, cy, r = rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(0.03, 0.2)
        if all(np.hypot(cx - x, cy - y) > r + s + 0.05 for x, y, s in centres):
            centres.append((cx, cy, r))
            loops.append(_wavy(rng, cx, cy, r, h, 3, 0.1, rng.random() < 0.5))
    dom = prepare_domain(loops)
    m = delvor.triangulate(loops, h, threads=2)
    assert m.info["timings"]["pieces"] >= 2
    _assert_one_good_mesh(m, dom)
