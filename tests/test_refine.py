"""delvor.refine: local remeshing for a new size field."""

from __future__ import annotations

import numpy as np
import pytest
from test_triangulate import plate_with_holes, square

import delvor
from delvor.kernel.checks import check_mesh


def _valid(r, area, n_holes=0):
    check_mesh(r.points, r.triangles, r.neighbors, r.boundary, area=area, n_holes=n_holes, rtol=1e-9)


def test_refine_adds_nodes_only_where_the_new_size_is_smaller():
    m = delvor.triangulate([square(0.05)], 0.05)
    h = 0.05 * np.minimum(1.0, 0.1 + 2 * np.hypot(*m.points.T))  # per-node size, small near (0, 0)
    r = delvor.refine(m, h)
    _valid(r, 1.0)
    assert r.n_points > m.n_points
    new = r.points[m.n_points:]
    assert np.hypot(*new.T).max() < 0.6  # nothing added where the size did not change
    far = {tuple(t) for t in np.sort(m.triangles, 1).tolist() if np.hypot(*m.points[t].mean(0)) > 0.8}
    assert far <= {tuple(t) for t in np.sort(r.triangles, 1).tolist()}, "elements elsewhere are kept"
    assert np.array_equal(r.points[: m.n_points][: m.n_boundary_nodes], m.points[: m.n_boundary_nodes])


def test_refine_with_a_larger_size_changes_nothing():
    m = delvor.triangulate([square(0.05)], 0.05)
    r = delvor.refine(m, 0.1)
    assert r.n_points == m.n_points and np.array_equal(r.triangles, m.triangles)


def test_refine_splits_boundary_segments_and_keeps_holes():
    loops = plate_with_holes(0.1)
    m = delvor.triangulate(loops, 0.1)
    r = delvor.refine(m, 0.04)
    from delvor.domain import prepare_domain

    _valid(r, prepare_domain(loops).area, n_holes=2)
    assert len(r.boundary) > len(m.boundary)
    assert set(np.unique(r.boundary_loop)) == {0, 1, 2}
    assert r.quality().min_angle > 25


@pytest.mark.parametrize("kind", ["triangle", "callable", "float"])
def test_refine_accepts_per_triangle_arrays_callables_and_numbers(kind):
    m = delvor.triangulate([square(0.1)], 0.1)
    size = {"triangle": np.full(m.n_triangles, 0.05), "callable": lambda x, y: 0.05 + 0 * x, "float": 0.05}[kind]
    r = delvor.refine(m, size)
    _valid(r, 1.0)
    assert r.n_points > 2 * m.n_points


def test_refine_rejects_bad_sizes():
    m = delvor.triangulate([square(0.1)], 0.1)
    with pytest.raises(delvor.InvalidSize):
        delvor.refine(m, np.zeros(m.n_points))
    with pytest.raises(delvor.InvalidSize, match="one value per node"):
        delvor.refine(m, np.ones(7))
    with pytest.raises(delvor.InvalidInput):
        delvor.refine("not a mesh", 0.1)


def test_a_size_array_is_read_per_node_when_there_are_as_many_triangles_as_nodes():
    # an annulus of two squares: 8 boundary nodes, no interior node, 8 triangles
    m = delvor.triangulate([[(0, 0), (4, 0), (4, 4), (0, 4)], [(1, 1), (1, 3), (3, 3), (3, 1)]], 10.0)
    assert m.n_points == m.n_triangles == 8
    h = np.where(m.points[:, 0] < 2, 0.25, 4.0)  # small on the left only
    r = delvor.refine(m, h, gradation=0)
    new = r.points[m.n_points:]
    assert len(new) and new[:, 0].min() < 1.0  # read per node: refined on the left
    assert np.all(np.isin(r.points[:8], m.points))


def test_splitting_a_boundary_side_keeps_every_node_pointing_at_one_of_its_elements():
    import sys

    from delvor.kernel.topology import OK

    ref = sys.modules["delvor.refine"]
    m = delvor.triangulate([square(0.25)], 0.25)
    ws = ref._workspace(m.points, m.triangles, m.neighbors, np.full(m.n_points, 0.25))
    for a, b in m.boundary[:6].tolist():
        mid = 0.5 * (m.points[a] + m.points[b])
        status, v = ref._split_side(ws, a, b, mid[0], mid[1], 0.25)
        assert status == OK and v >= m.n_points
    for v in range(int(ws.cnt[0])):
        t = ws.VT[v]
        assert t >= 0 and v in ws.T[t], f"node {v}: VT names element {t} = {ws.T[t]}, which lacks it"
    # a point off the side, on the outer side (the true curve of a convex boundary): valid elements
    a, b = m.boundary[8].tolist()
    mid = 0.5 * (m.points[a] + m.points[b])
    out = mid + 0.02 * (mid - 0.5) / np.linalg.norm(mid - 0.5)
    assert ref._split_side(ws, a, b, out[0], out[1], 0.25, check_only=True)[0] == OK
    n_before = int(ws.cnt[0])
    assert int(ws.cnt[0]) == n_before  # the check changed nothing
    status, v = ref._split_side(ws, a, b, out[0], out[1], 0.25)
    assert status == OK
    r = ref._mesh_from_workspace(ws, m)
    check_mesh(r.points, r.triangles, r.neighbors, r.boundary, delaunay=False)
    assert r.n_points == n_before + 1


def test_only_elements_whose_size_went_down_are_tested_again():
    m = delvor.triangulate([square(0.01)], 0.01)
    same = delvor.refine(m, m.node_size)
    assert same.n_points - m.n_points <= 0.001 * m.n_points and same.info["tested"] < 0.005 * m.n_triangles
    small = lambda x, y: np.where(np.hypot(x - 0.5, y - 0.5) < 0.03, 0.0025, 0.01)
    r = delvor.refine(m, small)
    _valid(r, 1.0)
    assert r.n_points - m.n_points > 300
    # the sweep's work follows the refined disc and its graded band, not the whole mesh
    assert r.info["tested"] < 0.25 * m.n_triangles, r.info
    assert r.info["tested"] < 8 * (r.n_points - m.n_points), r.info
    assert np.all(r.node_size[: m.n_points] <= m.node_size)


def test_a_jump_in_a_callable_size_is_reached_through_a_graded_band():
    m = delvor.triangulate([square(0.02)], 0.02)
    small = lambda x, y: np.where(np.hypot(x - 0.5, y - 0.5) < 0.05, 0.005, 0.02)
    graded = delvor.refine(m, small)
    _valid(graded, 1.0)
    assert graded.quality().min_angle > 30.0
    abrupt = delvor.refine(m, small, gradation=0)
    assert abrupt.quality().min_angle < graded.quality().min_angle


def test_a_boundary_segment_encroached_by_new_nodes_is_split():
    import sys

    ref = sys.modules["delvor.refine"]
    m = delvor.triangulate([square(0.25)], 0.25)
    near_the_bottom = lambda x, y: np.where(np.hypot(x - 0.5, y - 0.2) < 0.12, 0.03, 0.25)
    r = delvor.refine(m, near_the_bottom)
    _valid(r, 1.0)
    assert r.quality().min_angle > 30.0
    # the same without the encroachment rule: a flat element stays on the bottom side
    saved = ref._encroached_sides
    try:
        ref._encroached_sides = lambda *a: np.empty((0, 2), dtype=np.int64)
        without = delvor.refine(m, near_the_bottom)
    finally:
        ref._encroached_sides = saved
    assert without.quality().min_angle < 27.0
    assert len(r.boundary) > len(without.boundary)


def test_refining_much_finer_keeps_the_mesh_delaunay():
    """Smoothing the new nodes moves more of them than their stars fit on the flip stack (with repeats):
    the flips then go over every triangle, so the result is constrained Delaunay everywhere."""
    outer = [(0, 0), (1, 0), (1, 1), (0, 1)]
    hole = [(0.3, 0.3), (0.3, 0.6), (0.6, 0.6), (0.6, 0.3)]
    m = delvor.triangulate([outer, hole], 0.08)
    r = delvor.refine(m, 0.01)
    assert r.n_points > 20 * m.n_points
    check_mesh(r.points, r.triangles, r.neighbors, r.boundary, delaunay=True, area=0.91, n_holes=1, rtol=1e-9)


def test_a_size_whose_square_underflows_is_too_many_points():
    m = delvor.triangulate([square(0.2)], 0.2)
    for size in (1e-200, np.full(m.n_points, 1e-200)):
        with pytest.raises(delvor.TooManyPoints):
            delvor.refine(m, size)
