"""The invariant checker accepts valid KLM / NEXT meshes and names the first violation of each kind."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from delvor.errors import KernelFailure
from delvor.kernel.checks import check_mesh, edge_map, neighbors_from_triangles

scipy_spatial = pytest.importorskip("scipy.spatial")


# ----------------------------------------------------------------------------------------------------------
# mesh builders


def ccw_from_vertex_opposite(points, triangles, opposite):
    """Triangles made counter-clockwise, and a 'neighbour opposite corner i' array turned into NEXT.

    scipy and Triangle store the neighbour opposite corner i; in NEXT side i runs from corner i to i + 1,
    which is opposite corner i + 2, so ``next[:, i] = opposite[:, (i + 2) % 3]``.
    """
    p = np.asarray(points, dtype=np.float64)
    t = np.asarray(triangles, dtype=np.int64).copy()
    opp = np.asarray(opposite, dtype=np.int64).copy()
    a, b, c = p[t[:, 0]], p[t[:, 1]], p[t[:, 2]]
    cw = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]) < 0
    t[cw] = t[cw][:, [0, 2, 1]]
    opp[cw] = opp[cw][:, [0, 2, 1]]
    return t, opp[:, [2, 0, 1]]


def hull_segments(triangles, neighbors):
    """The sides without neighbour, as directed segments (the triangle on their left)."""
    j, i = np.nonzero(neighbors < 0)
    return np.stack([triangles[j, i], triangles[j, (i + 1) % 3]], axis=1)


def disc_mesh(n_interior=300, n_rim=40, seed=0):
    """Delaunay mesh (scipy) of a regular polygon of rim nodes plus random interior nodes."""
    rng = np.random.default_rng(seed)
    ang = 2 * np.pi * np.arange(n_rim) / n_rim
    rim = np.c_[np.cos(ang), np.sin(ang)]
    r = 0.92 * np.sqrt(rng.random(n_interior))
    th = 2 * np.pi * rng.random(n_interior)
    pts = np.vstack([rim, np.c_[r * np.cos(th), r * np.sin(th)]])
    d = scipy_spatial.Delaunay(pts)
    t, nb = ccw_from_vertex_opposite(pts, d.simplices, d.neighbors)
    area = 0.5 * n_rim * math.sin(2 * math.pi / n_rim)
    return pts, t, nb, area


def plate_mesh(h=0.1):
    """A unit square with a centred circular hole, meshed by Triangle with the boundary nodes kept."""
    triangle = pytest.importorskip("triangle")
    k = int(round(1 / h))
    s = np.arange(k) / k
    outer = np.concatenate([np.c_[s, 0 * s], np.c_[1 + 0 * s, s], np.c_[1 - s, 1 + 0 * s], np.c_[0 * s, 1 - s]])
    m = 16
    th = -2 * np.pi * np.arange(m) / m  # clockwise
    hole = np.c_[0.5 + 0.2 * np.cos(th), 0.5 + 0.2 * np.sin(th)]
    pts = np.vstack([outer, hole])
    no = len(outer)
    seg = np.concatenate(
        [np.c_[np.arange(no), (np.arange(no) + 1) % no], no + np.c_[np.arange(m), (np.arange(m) + 1) % m]]
    )
    r = triangle.triangulate(
        dict(vertices=pts, segments=seg, holes=[[0.5, 0.5]]), f"pq30a{math.sqrt(3) / 4 * h * h:.8f}YYn"
    )
    assert len(r["vertices"]) > len(pts)
    t, nb = ccw_from_vertex_opposite(r["vertices"], r["triangles"], r["neighbors"])
    area = shoelace(outer) + shoelace(hole)
    return r["vertices"], t, nb, seg, area


def shoelace(q):
    return 0.5 * np.sum(q[:, 0] * np.roll(q[:, 1], -1) - np.roll(q[:, 0], -1) * q[:, 1])


def flip(t, j, i):
    """Flip side i of triangle j (its quad must be convex); returns new triangles and NEXT."""
    nb = neighbors_from_triangles(t)
    k = nb[j, i]
    a, b, c = t[j, i], t[j, (i + 1) % 3], t[j, (i + 2) % 3]
    d = next(int(x) for x in t[k] if x != a and x != b)
    out = t.copy()
    out[j] = [a, d, c]
    out[k] = [d, b, c]
    return out, neighbors_from_triangles(out)


def orient(p, a, b, c):
    return (p[b, 0] - p[a, 0]) * (p[c, 1] - p[a, 1]) - (p[b, 1] - p[a, 1]) * (p[c, 0] - p[a, 0])


def flippable_side(p, t, nb):
    """An interior side whose quad is clearly convex (the flip gives two counter-clockwise triangles)."""
    for j in range(len(t)):
        for i in range(3):
            k = nb[j, i]
            if k < 0:
                continue
            a, b, c = t[j, i], t[j, (i + 1) % 3], t[j, (i + 2) % 3]
            d = next(int(x) for x in t[k] if x != a and x != b)
            if orient(p, a, d, c) > 1e-3 and orient(p, d, b, c) > 1e-3:
                return j, i
    raise AssertionError("no flippable side")


def grid_mesh(nx, ny):
    """Structured mesh of an nx by ny grid of integer nodes, two triangles per cell (all quads cocircular)."""
    x, y = np.meshgrid(np.arange(nx + 1, dtype=np.float64), np.arange(ny + 1, dtype=np.float64))
    pts = np.c_[x.ravel(), y.ravel()]
    v = (np.arange(ny)[:, None] * (nx + 1) + np.arange(nx)[None, :]).ravel()
    lower = np.c_[v, v + 1, v + nx + 2]
    upper = np.c_[v, v + nx + 2, v + nx + 1]
    t = np.concatenate([lower, upper])
    return pts, t, neighbors_from_triangles(t)


def remove_triangle(t, nb, r):
    """Drop triangle r and renumber NEXT consistently (its neighbours get -1)."""
    keep = np.ones(len(t), dtype=bool)
    keep[r] = False
    new_index = np.cumsum(keep) - 1
    nb2 = nb[keep].copy()
    nb2 = np.where(nb2 == r, -1, np.where(nb2 >= 0, new_index[np.maximum(nb2, 0)], -1))
    return t[keep], nb2


@pytest.fixture(scope="module")
def disc():
    return disc_mesh()


@pytest.fixture(scope="module")
def plate():
    return plate_mesh()


def interior_triangle(nb):
    return int(np.flatnonzero((nb >= 0).all(axis=1))[0])


# ----------------------------------------------------------------------------------------------------------
# valid meshes pass


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("n", [5, 60, 2000])
def test_checker_accepts_scipy_delaunay_of_random_points(n, seed):
    rng = np.random.default_rng(seed)
    pts = rng.random((n, 2))
    d = scipy_spatial.Delaunay(pts)
    t, nb = ccw_from_vertex_opposite(pts, d.simplices, d.neighbors)
    check_mesh(pts, t, nb, hull_segments(t, nb), delaunay=True, n_holes=0)


def test_checker_accepts_disc_with_boundary_area_and_euler(disc):
    pts, t, nb, area = disc
    seg = np.c_[np.arange(40), (np.arange(40) + 1) % 40]
    check_mesh(pts, t, nb, seg, delaunay=True, area=area, n_holes=0)


def test_checker_accepts_triangle_mesh_of_plate_with_hole(plate):
    pts, t, nb, seg, area = plate
    check_mesh(pts, t, nb, seg, delaunay=True, area=area, n_holes=1, rtol=1e-12)


def test_mesh2d_check_runs_the_checker(plate):
    from delvor.mesh2d import Mesh2D

    pts, t, nb, seg, _ = plate
    n = len(pts)
    m = Mesh2D(pts, t, nb, seg, np.zeros(len(seg), dtype=np.int64), int(seg.max()) + 1, np.full(n, 0.1))
    m.check()
    bad = Mesh2D(pts, t, nb, seg[1:], np.zeros(len(seg) - 1, dtype=np.int64), int(seg.max()) + 1, np.full(n, 0.1))
    with pytest.raises(KernelFailure, match="not a boundary segment"):
        bad.check()


def test_checker_accepts_cocircular_grid_as_delaunay():
    # every quad of the grid is cocircular: incircle == 0 exactly, which is locally Delaunay
    pts, t, nb = grid_mesh(7, 5)
    check_mesh(pts, t, nb, hull_segments(t, nb), delaunay=True, area=35.0, n_holes=0)


def test_checker_accepts_empty_mesh():
    check_mesh(np.zeros((0, 2)), np.zeros((0, 3), dtype=np.int64), np.zeros((0, 3), dtype=np.int64))


# ----------------------------------------------------------------------------------------------------------
# helpers


def test_neighbors_from_triangles_matches_scipy(disc):
    _, t, nb, _ = disc
    np.testing.assert_array_equal(neighbors_from_triangles(t), nb)


def test_edge_map_lists_each_edge_once_and_maps_every_side(disc):
    pts, t, nb, _ = disc
    edges, side_edge = edge_map(t)
    assert (edges[:, 0] < edges[:, 1]).all()
    assert len(np.unique(edges, axis=0)) == len(edges)
    assert len(pts) - len(edges) + len(t) == 1  # Euler, simply connected
    for i in range(3):
        e = edges[side_edge[:, i]]
        a, b = t[:, i], t[:, (i + 1) % 3]
        np.testing.assert_array_equal(e, np.sort(np.c_[a, b], axis=1))
    # interior edges are hit by two sides, hull edges by one
    counts = np.bincount(side_edge.ravel(), minlength=len(edges))
    assert set(counts.tolist()) == {1, 2}
    assert (counts == 1).sum() == (nb < 0).sum()


def test_neighbors_from_triangles_rejects_overlapping_triangles():
    t = np.array([[0, 1, 2], [0, 1, 3]])
    with pytest.raises(KernelFailure, match=r"directed edge \(0, 1\) is used twice"):
        neighbors_from_triangles(t)


# ----------------------------------------------------------------------------------------------------------
# shapes, dtypes, ranges


def test_checker_rejects_bad_shapes_and_dtypes(disc):
    pts, t, nb, _ = disc
    with pytest.raises(KernelFailure, match=r"points has shape"):
        check_mesh(np.c_[pts, pts[:, :1]], t, nb)
    with pytest.raises(KernelFailure, match=r"points has dtype"):
        check_mesh(pts.astype(np.int64), t, nb)
    with pytest.raises(KernelFailure, match=r"triangles has dtype"):
        check_mesh(pts, t.astype(np.float64), nb)
    with pytest.raises(KernelFailure, match=r"neighbors has shape"):
        check_mesh(pts, t, nb[:, :2])
    with pytest.raises(KernelFailure, match=r"neighbors has 3 rows"):
        check_mesh(pts, t, nb[:3])
    with pytest.raises(KernelFailure, match=r"boundary has shape"):
        check_mesh(pts, t, nb, np.zeros((2, 3), dtype=np.int64))


def test_checker_rejects_out_of_range_indices(disc):
    pts, t, nb, _ = disc
    t2 = t.copy()
    t2[7, 1] = len(pts)
    with pytest.raises(KernelFailure, match=r"triangle 7 has a node index out of range"):
        check_mesh(pts, t2, nb)
    nb2 = nb.copy()
    nb2[9, 2] = -2
    with pytest.raises(KernelFailure, match=r"triangle 9 has a neighbour index out of range"):
        check_mesh(pts, t, nb2)
    with pytest.raises(KernelFailure, match=r"boundary segment 1 has a node index out of range"):
        check_mesh(pts, t, nb, np.array([[0, 1], [1, len(pts) + 3]]))


def test_checker_rejects_non_finite_point(disc):
    pts, t, nb, _ = disc
    p2 = pts.copy()
    p2[12, 0] = np.nan
    with pytest.raises(KernelFailure, match=r"point 12 is not finite"):
        check_mesh(p2, t, nb)


# ----------------------------------------------------------------------------------------------------------
# orientation


def test_checker_rejects_clockwise_triangle(disc):
    pts, t, nb, _ = disc
    t2 = t.copy()
    t2[17] = t2[17, [0, 2, 1]]
    with pytest.raises(KernelFailure, match=r"triangle 17 \(nodes .*\) is not counter-clockwise: clockwise"):
        check_mesh(pts, t2, nb)


def test_checker_rejects_zero_area_triangle(disc):
    pts, t, nb, _ = disc
    t2 = t.copy()
    t2[20, 2] = t2[20, 0]  # repeated corner: exactly collinear
    with pytest.raises(KernelFailure, match=r"triangle 20 \(nodes .*\) is not counter-clockwise: collinear"):
        check_mesh(pts, t2, nb)


# ----------------------------------------------------------------------------------------------------------
# NEXT and conformity


def test_checker_rejects_broken_next_entry(disc):
    pts, t, nb, _ = disc
    j = interior_triangle(nb)
    # point side 0 of j at a triangle that is not across it
    other = next(k for k in range(len(t)) if k not in (j, *nb[j]))
    nb2 = nb.copy()
    nb2[j, 0] = other
    with pytest.raises(KernelFailure, match=rf"NEXT: side 0 of triangle {j} .* has neighbour {other}, but triangle {other}"):
        check_mesh(pts, t, nb2)


def test_checker_rejects_asymmetric_next(disc):
    pts, t, nb, _ = disc
    j = interior_triangle(nb)
    k = nb[j, 1]
    m = int(np.flatnonzero(nb[k] == j)[0])
    nb2 = nb.copy()
    nb2[k, m] = -1  # j still points at k, k no longer points back at j
    with pytest.raises(KernelFailure, match=rf"NEXT not symmetric: side 1 of triangle {j} has neighbour {k}, but side {m} of triangle {k} has neighbour -1"):
        check_mesh(pts, t, nb2)


def test_checker_rejects_shared_side_marked_without_neighbour(disc):
    pts, t, nb, _ = disc
    j = interior_triangle(nb)
    nb2 = nb.copy()
    k = nb2[j, 2]
    nb2[j, 2] = -1
    nb2[k, nb2[k] == j] = -1
    with pytest.raises(KernelFailure, match=rf"side 2 of triangle {j} .* has neighbour -1 but is shared with triangle {k}"):
        check_mesh(pts, t, nb2)


@settings(max_examples=60, deadline=None)
@given(st.data())
def test_checker_catches_any_single_corrupted_next_entry(disc, data):
    pts, t, nb, _ = disc
    j = data.draw(st.integers(0, len(t) - 1))
    i = data.draw(st.integers(0, 2))
    v = data.draw(st.integers(-1, len(t) - 1).filter(lambda x: x != nb[j, i]))
    nb2 = nb.copy()
    nb2[j, i] = v
    with pytest.raises(KernelFailure):
        check_mesh(pts, t, nb2)


def test_checker_rejects_duplicated_triangle(disc):
    pts, t, nb, _ = disc
    j = interior_triangle(nb)
    t2 = np.vstack([t, t[j]])
    nb2 = np.vstack([nb, nb[j]])
    m = len(t)
    with pytest.raises(KernelFailure, match=rf"is a side of 3 triangles \(.*\b{m}\)"):
        check_mesh(pts, t2, nb2)


def test_checker_rejects_overlapping_triangles_on_one_side_of_an_edge():
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.5, 0.5]])
    t = np.array([[0, 1, 2], [0, 1, 3]])
    nb = -np.ones((2, 3), dtype=np.int64)
    with pytest.raises(KernelFailure, match=r"directed edge \(0, 1\) is used twice: side 0 of triangle 0 and side 0 of triangle 1"):
        check_mesh(pts, t, nb)


def test_checker_rejects_removed_triangle_with_naive_next(disc):
    pts, t, nb, _ = disc
    r = interior_triangle(nb)
    with pytest.raises(KernelFailure):
        check_mesh(pts, np.delete(t, r, axis=0), np.delete(nb, r, axis=0))


def test_checker_rejects_removed_triangle_against_boundary(disc):
    pts, t, nb, area = disc
    seg = np.c_[np.arange(40), (np.arange(40) + 1) % 40]
    r = interior_triangle(nb)
    t2, nb2 = remove_triangle(t, nb, r)
    check_mesh(pts, t2, nb2)  # still a valid mesh on its own (with a hole)
    with pytest.raises(KernelFailure, match=r"has no neighbour but is not a boundary segment"):
        check_mesh(pts, t2, nb2, seg)
    with pytest.raises(KernelFailure, match=r"Euler characteristic .* = 0, expected 1"):
        check_mesh(pts, t2, nb2, n_holes=0)
    with pytest.raises(KernelFailure, match=r"total triangle area"):
        check_mesh(pts, t2, nb2, area=area)


# ----------------------------------------------------------------------------------------------------------
# boundary segments


def test_checker_rejects_missing_boundary_segment(disc):
    pts, t, nb, _ = disc
    seg = np.c_[np.arange(40), (np.arange(40) + 1) % 40]
    # segments (4, 5), (5, 6) replaced by (4, 6): node 5 now sits on a boundary segment
    seg2 = np.vstack([seg[:4], [[4, 6]], seg[6:]])
    with pytest.raises(KernelFailure, match=r"boundary segment 4 \(4, 6\) is missing"):
        check_mesh(pts, t, nb, seg2)


def test_checker_rejects_steiner_node_on_boundary(plate):
    pts, t, nb, seg, _ = plate
    # without the Y switches Triangle splits boundary segments to meet the quality bound
    triangle = pytest.importorskip("triangle")
    n0 = int(seg.max()) + 1
    r = triangle.triangulate(dict(vertices=np.array(pts[:n0]), segments=seg, holes=[[0.5, 0.5]]), "pq30a0.0002n")
    t2, nb2 = ccw_from_vertex_opposite(r["vertices"], r["triangles"], r["neighbors"])
    assert len(hull_segments(t2, nb2)) > len(seg)
    with pytest.raises(KernelFailure, match=r"boundary segment \d+ \(\d+, \d+\) is missing"):
        check_mesh(r["vertices"], t2, nb2, seg)


def test_checker_rejects_reversed_boundary_segment(disc):
    pts, t, nb, _ = disc
    seg = np.c_[np.arange(40), (np.arange(40) + 1) % 40]
    seg[3] = seg[3, ::-1]
    with pytest.raises(KernelFailure, match=r"boundary segment 3 \(4, 3\) has no triangle on its left"):
        check_mesh(pts, t, nb, seg)


def test_checker_rejects_boundary_side_not_in_the_segment_list(disc):
    pts, t, nb, _ = disc
    seg = np.c_[np.arange(40), (np.arange(40) + 1) % 40]
    with pytest.raises(KernelFailure, match=r"\(nodes 39, 0\) has no neighbour but is not a boundary segment"):
        check_mesh(pts, t, nb, seg[:-1])


def test_checker_rejects_interior_side_given_as_boundary_segment(disc):
    pts, t, nb, _ = disc
    seg = np.c_[np.arange(40), (np.arange(40) + 1) % 40]
    j = interior_triangle(nb)
    a, b = t[j, 0], t[j, 1]
    with pytest.raises(KernelFailure, match=rf"boundary segment 40 \({a}, {b}\) is an interior side"):
        check_mesh(pts, t, nb, np.vstack([seg, [[a, b]]]))


def test_checker_rejects_repeated_boundary_segment(disc):
    pts, t, nb, _ = disc
    seg = np.c_[np.arange(40), (np.arange(40) + 1) % 40]
    with pytest.raises(KernelFailure, match=r"boundary segment 40 \(7, 8\) repeats segment 7"):
        check_mesh(pts, t, nb, np.vstack([seg, seg[7:8]]))


# ----------------------------------------------------------------------------------------------------------
# nodes, Euler, area


def test_checker_rejects_extra_node(disc):
    pts, t, nb, _ = disc
    p2 = np.vstack([pts, [[0.1, 0.2]]])
    with pytest.raises(KernelFailure, match=rf"node {len(pts)} .* is used by no triangle"):
        check_mesh(p2, t, nb)


def test_checker_rejects_wrong_hole_count(plate):
    pts, t, nb, seg, area = plate
    with pytest.raises(KernelFailure, match=r"Euler characteristic .* = 0, expected 1 for a domain with 0 hole"):
        check_mesh(pts, t, nb, seg, n_holes=0)


def test_checker_rejects_wrong_area(disc):
    pts, t, nb, area = disc
    check_mesh(pts, t, nb, area=area * (1 + 1e-14))
    with pytest.raises(KernelFailure, match=r"total triangle area"):
        check_mesh(pts, t, nb, area=area * (1 + 1e-9))
    check_mesh(pts, t, nb, area=area * (1 + 1e-9), rtol=1e-8)


# ----------------------------------------------------------------------------------------------------------
# Delaunay


def test_checker_rejects_non_delaunay_edge_flip(disc):
    pts, t, nb, _ = disc
    j, i = flippable_side(pts, t, nb)
    t2, nb2 = flip(t, j, i)
    check_mesh(pts, t2, nb2)  # a valid mesh ...
    with pytest.raises(KernelFailure, match=rf"not locally Delaunay: side \d of triangle \d+ .*inside the circumcircle"):
        check_mesh(pts, t2, nb2, delaunay=True)  # ... but not Delaunay


def test_checker_skips_constrained_segments_in_delaunay_test(disc):
    pts, t, nb, _ = disc
    j, i = flippable_side(pts, t, nb)
    t2, nb2 = flip(t, j, i)
    new_edge = [t2[j, 1], t2[j, 2]]  # flip() writes j = (a, d, c): the new diagonal is (d, c)
    check_mesh(pts, t2, nb2, delaunay=True, constrained=np.array([new_edge]))
    check_mesh(pts, t2, nb2, delaunay=True, constrained=np.array([new_edge[::-1]]))


def test_checker_names_the_first_non_delaunay_triangle():
    pts, t, nb = grid_mesh(4, 4)
    p2 = pts.copy()
    p2[6] += [0.45, 0.45]  # interior node pulled towards a cell centre: some quads become non-Delaunay
    check_mesh(p2, t, nb)
    offending = []
    for j in range(len(t)):
        a, b, c = p2[t[j]]
        for k in nb[j][nb[j] >= 0]:
            d = p2[next(x for x in t[k] if x not in t[j])]
            rows = [[*(v - d), np.dot(v - d, v - d)] for v in (a, b, c)]
            if np.linalg.det(np.array(rows)) > 1e-9:
                offending.append(j)
    assert offending
    with pytest.raises(KernelFailure, match=rf"not locally Delaunay: side \d of triangle {min(offending)} "):
        check_mesh(p2, t, nb, delaunay=True)


# ----------------------------------------------------------------------------------------------------------
# size


@pytest.mark.slow
def test_checker_handles_a_million_triangles_in_seconds():
    pts, t, nb = grid_mesh(1000, 500)
    assert len(t) == 10**6
    check_mesh(*grid_mesh(2, 2), delaunay=True)  # compile or load the sign loops outside the timing
    start = time.perf_counter()
    check_mesh(pts, t, nb, hull_segments(t, nb), delaunay=True, area=500000.0, n_holes=0)
    assert time.perf_counter() - start < 20.0
