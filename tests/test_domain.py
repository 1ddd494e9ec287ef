"""Tests of the 2D input layer (delvor.domain) and its kernel (delvor.kernel.intersect)."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from delvor.domain import Domain, loop_area, prepare_domain
from delvor.errors import DuplicateNodes, InvalidGeometry, InvalidInput, MeshError, SelfIntersection
from delvor.kernel import intersect as K

shapely = pytest.importorskip("shapely")

SQUARE = [(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (0.0, 4.0)]  # counter-clockwise
TRIANGLE_HOLE = [(1.0, 1.0), (1.0, 2.0), (2.0, 1.0)]  # clockwise


def _mentions_segment(msg, loop, seg):
    return re.search(rf"\bloop {loop} segment {seg} \(", msg) is not None


def _mentions_node(msg, loop, node, glob):
    return f"loop {loop} node {node} (global node {glob})" in msg


# ------------------------------------------------------------------------------------------------
# valid input, orientation and layout
# ------------------------------------------------------------------------------------------------


def test_square_with_hole_layout():
    d = prepare_domain([SQUARE, TRIANGLE_HOLE])
    assert isinstance(d, Domain)
    assert d.points.dtype == np.float64 and d.points.flags.c_contiguous and d.points.shape == (7, 2)
    assert d.segments.dtype == np.int64 and d.segments.shape == (7, 2)
    assert d.segment_loop.dtype == np.int64 and d.loop_offsets.dtype == np.int64
    np.testing.assert_array_equal(d.points, np.array(SQUARE + TRIANGLE_HOLE))
    np.testing.assert_array_equal(d.segments, [[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6], [6, 4]])
    np.testing.assert_array_equal(d.segment_loop, [0, 0, 0, 0, 1, 1, 1])
    np.testing.assert_array_equal(d.loop_offsets, [0, 4, 7])
    assert d.area == pytest.approx(16.0 - 0.5)
    assert d.bbox == (0.0, 0.0, 4.0, 4.0)
    assert d.n_loops == 2
    np.testing.assert_array_equal(d.loop_points(1), np.array(TRIANGLE_HOLE))


def _left_side_area(d):
    """Sum over segments of the signed shoelace terms: the area when the domain is on the left."""
    a = d.points[d.segments[:, 0]]
    b = d.points[d.segments[:, 1]]
    return 0.5 * float(np.sum(a[:, 0] * b[:, 1] - b[:, 0] * a[:, 1]))


def test_orientation_is_normalised_by_reversing_segments_only():
    outer_cw = SQUARE[::-1]
    hole_ccw = TRIANGLE_HOLE[::-1]
    d = prepare_domain([outer_cw, hole_ccw])
    np.testing.assert_array_equal(d.points, np.array(outer_cw + hole_ccw))  # unchanged, input order
    np.testing.assert_array_equal(d.segments, [[1, 0], [2, 1], [3, 2], [0, 3], [5, 4], [6, 5], [4, 6]])
    assert _left_side_area(d) == pytest.approx(d.area)
    # already well oriented input keeps its segments
    d2 = prepare_domain([SQUARE, TRIANGLE_HOLE])
    np.testing.assert_array_equal(d2.segments[:, 1], np.r_[1, 2, 3, 0, 5, 6, 4])
    assert _left_side_area(d2) == pytest.approx(d2.area)


def test_each_segment_direction_follows_its_own_loop():
    holes = [[(1, 1), (2, 1), (2, 2)], [(3, 3), (3, 3.5), (3.5, 3)]]  # one CCW, one CW
    d = prepare_domain([SQUARE[::-1]] + holes)
    np.testing.assert_array_equal(d.segments[4:7], [[5, 4], [6, 5], [4, 6]])
    np.testing.assert_array_equal(d.segments[7:10], [[7, 8], [8, 9], [9, 7]])
    assert _left_side_area(d) == pytest.approx(16 - 0.5 - 0.125)


def test_loop_area_signed():
    assert loop_area(SQUARE) == 16.0
    assert loop_area(SQUARE[::-1]) == -16.0
    assert loop_area(np.array(TRIANGLE_HOLE)) == -0.5


def test_single_array_and_3d_array_and_generator_inputs():
    d = prepare_domain(np.array(SQUARE))
    assert d.n_loops == 1 and d.area == 16.0
    d = prepare_domain(SQUARE)  # a plain list of pairs is one loop
    assert d.n_loops == 1
    d = prepare_domain(np.array([SQUARE, [(1, 1), (1, 2), (2, 2), (2, 1)]]))  # (L, n, 2)
    assert d.n_loops == 2 and d.area == 15.0
    d = prepare_domain(iter([SQUARE, TRIANGLE_HOLE]))
    assert d.n_loops == 2
    assert prepare_domain(d) is d
    d = prepare_domain([np.array(SQUARE, dtype=np.int32), TRIANGLE_HOLE])
    assert d.points.dtype == np.float64


def test_closing_duplicate_dropped():
    closed = SQUARE + [SQUARE[0]]
    hole = TRIANGLE_HOLE + [TRIANGLE_HOLE[0]]
    d = prepare_domain([closed, np.array(hole)])
    np.testing.assert_array_equal(d.points, np.array(SQUARE + TRIANGLE_HOLE))
    np.testing.assert_array_equal(d.loop_offsets, [0, 4, 7])
    assert d.area == 15.5


def test_shapely_polygon_with_holes():
    holes = [[(1, 1), (2, 1), (2, 2), (1, 2)], [(3, 3), (3.5, 3), (3.5, 3.5)]]
    poly = shapely.Polygon(SQUARE, holes)
    d = prepare_domain(poly)
    assert d.n_loops == 3
    assert d.points.shape == (4 + 4 + 3, 2)  # closing coordinates dropped
    np.testing.assert_array_equal(d.loop_offsets, [0, 4, 8, 11])
    assert d.area == pytest.approx(poly.area)
    assert _left_side_area(d) == pytest.approx(poly.area)
    # shapely's orientation normalisation does not change the outcome
    d2 = prepare_domain(shapely.geometry.polygon.orient(poly, -1.0))
    assert d2.area == pytest.approx(poly.area)


def test_polygon_duck_typing():
    class Ring:
        def __init__(self, coords):
            self.coords = coords

    class Poly:
        exterior = Ring(SQUARE + [SQUARE[0]])
        interiors = [Ring(TRIANGLE_HOLE)]

    d = prepare_domain(Poly())
    assert d.n_loops == 2 and d.area == 15.5


def test_near_touching_loops_accepted():
    eps = 1e-13
    hole_a = [(2.0, eps), (2.5, 1.0), (1.5, 1.0)]  # vertex 1e-13 above the outer bottom edge
    hole_b = [(1.5, 1.0 + eps), (2.5, 1.0 + eps), (2.0, 2.0)]  # 1e-13 above hole_a's top edge
    hole_c = [(4.0 - eps, 3.0), (3.0, 3.5), (3.0, 2.5)]  # 1e-13 left of the outer right edge
    d = prepare_domain([SQUARE, hole_a, hole_b, hole_c])
    assert d.n_loops == 4
    # the same configurations at distance 0 are rejected
    with pytest.raises(SelfIntersection):
        prepare_domain([SQUARE, [(2.0, 0.0), (2.5, 1.0), (1.5, 1.0)]])
    with pytest.raises(SelfIntersection):
        prepare_domain([SQUARE, hole_a, [(1.6, 1.0), (2.4, 1.0 + eps), (2.0, 2.0)]])


def test_errors_are_mesh_errors():
    for bad in (None, [], [SQUARE, SQUARE]):
        with pytest.raises(MeshError):
            prepare_domain(bad)


# ------------------------------------------------------------------------------------------------
# InvalidInput
# ------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("bad", [None, 42, 3.5, "square", b"xy", {"outer": SQUARE}, {1, 2, 3}, object()])
def test_wrong_type(bad):
    with pytest.raises(InvalidInput, match="expected|no boundary"):
        prepare_domain(bad)


def test_non_numeric_data():
    with pytest.raises(InvalidInput, match=r"loop 0: coordinates must be real numbers"):
        prepare_domain([["a", "b"], ["c", "d"], ["e", "f"]])
    with pytest.raises(InvalidInput, match=r"loop 1: coordinates must be real numbers, got NoneType None \(node 1\)"):
        prepare_domain([SQUARE, [(1, 1), (2, None), (1, 2)]])
    with pytest.raises(InvalidInput, match=r"loop 0: coordinates must be real numbers, got dtype complex"):
        prepare_domain(np.array(SQUARE, dtype=complex))
    with pytest.raises(InvalidInput, match=r"loop 0: coordinates must be real numbers, got dtype bool"):
        prepare_domain(np.ones((4, 2), dtype=bool))
    with pytest.raises(InvalidInput, match=r"loop 1: cannot be read"):
        prepare_domain([SQUARE, [(1, 1), (2, 1, 5), (1, 2)]])  # ragged


def test_wrong_shapes():
    with pytest.raises(InvalidInput, match=r"loop 1: expected an \(n, 2\) array .* got shape \(3, 3\)"):
        prepare_domain([SQUARE, [(1, 1, 0), (2, 1, 0), (1, 2, 0)]])
    with pytest.raises(InvalidInput, match=r"got shape \(8,\)"):
        prepare_domain([SQUARE, np.arange(8.0)])
    with pytest.raises(InvalidInput, match=r"array of shape \(2, 2, 2, 2\)"):
        prepare_domain(np.zeros((2, 2, 2, 2)))


def test_empty_input():
    with pytest.raises(InvalidInput, match="empty"):
        prepare_domain([])
    with pytest.raises(InvalidInput, match="loop 0 has 0 nodes"):
        prepare_domain(np.empty((0, 2)))
    with pytest.raises(InvalidInput, match="empty"):
        prepare_domain(shapely.Polygon())


def test_fewer_than_three_nodes():
    with pytest.raises(InvalidInput, match="loop 0 has 2 nodes"):
        prepare_domain([(0, 0), (1, 0)])
    with pytest.raises(InvalidInput, match="loop 1 has 2 nodes"):
        prepare_domain([SQUARE, [(1, 1), (2, 1), (1, 1)]])  # closing node dropped leaves 2


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_coordinates(bad):
    hole = [(1.0, 1.0), (2.0, 1.0), (bad, 2.0)]
    with pytest.raises(InvalidInput) as info:
        prepare_domain([SQUARE, hole])
    msg = str(info.value)
    assert "non-finite" in msg
    assert _mentions_node(msg, 1, 2, 6)
    assert repr(float(bad)) in msg


def test_too_large_coordinates():
    with pytest.raises(InvalidInput, match=r"loop 0 node 1 \(global node 1\) has a coordinate larger"):
        prepare_domain([(0, 0), (1e200, 0), (0, 1)])


# ------------------------------------------------------------------------------------------------
# DuplicateNodes
# ------------------------------------------------------------------------------------------------


def test_duplicate_nodes_within_a_loop():
    loop = [(0, 0), (4, 0), (4, 4), (4, 0.0), (0, 4)]
    with pytest.raises(DuplicateNodes) as info:
        prepare_domain(loop)
    msg = str(info.value)
    assert _mentions_node(msg, 0, 1, 1) and _mentions_node(msg, 0, 3, 3)
    assert "(4.0, 0.0)" in msg
    assert info.value.nodes == (1, 3)


def test_duplicate_nodes_across_loops():
    with pytest.raises(DuplicateNodes) as info:
        prepare_domain([SQUARE, [(1, 1), (2, 1), (4, 4)]])
    msg = str(info.value)
    assert _mentions_node(msg, 0, 2, 2) and _mentions_node(msg, 1, 2, 6)


def test_duplicate_with_signed_zero():
    with pytest.raises(DuplicateNodes):
        prepare_domain([SQUARE, [(1, 1), (2, 1), (1, 2)], [(-0.0, 0.0), (3, 3), (3, 3.5)]])


def test_adjacent_duplicate_nodes_are_duplicates_not_zero_length_segments():
    with pytest.raises(DuplicateNodes):
        prepare_domain([(0, 0), (4, 0), (4, 0), (4, 4)])


# ------------------------------------------------------------------------------------------------
# SelfIntersection
# ------------------------------------------------------------------------------------------------


def _intersection(loops):
    with pytest.raises(SelfIntersection) as info:
        prepare_domain(loops)
    return info.value, str(info.value)


def test_proper_crossing_within_a_loop():
    exc, msg = _intersection([(0, 0), (4, 0), (0, 4), (4, 4)])  # bow tie
    assert _mentions_segment(msg, 0, 1) and _mentions_segment(msg, 0, 3)
    assert "cross at (2.0, 2.0)" in msg
    assert exc.segments == ((0, 1), (0, 3)) and exc.point == (2.0, 2.0)


def test_node_on_another_segment_within_a_loop():
    exc, msg = _intersection([(0, 0), (4, 0), (4, 4), (2, 0)])
    assert _mentions_segment(msg, 0, 0) and _mentions_segment(msg, 0, 2)
    assert "touch" in msg and _mentions_node(msg, 0, 3, 3) and "(2.0, 0.0)" in msg


def test_node_on_another_loop():
    exc, msg = _intersection([SQUARE, [(2, 0), (3, 1), (1, 1)]])
    assert _mentions_segment(msg, 0, 0) and _mentions_segment(msg, 1, 0)
    assert _mentions_node(msg, 1, 0, 4) and "(2.0, 0.0)" in msg


def test_collinear_overlap_between_loops():
    exc, msg = _intersection([SQUARE, [(1, 0), (3, 0), (2, 1)]])
    assert _mentions_segment(msg, 0, 0) and _mentions_segment(msg, 1, 0)
    assert "collinear and overlap" in msg


def test_collinear_overlap_within_a_loop():
    # segment 0 runs along y=0 from 0 to 4; segment 3 from (3, 0) to (1, 0) lies on it
    exc, msg = _intersection([(0, 0), (4, 0), (4, 4), (3, 0), (1, 0), (0, 4)])
    assert _mentions_segment(msg, 0, 0)
    assert "collinear and overlap" in msg or "touch" in msg


def test_adjacent_segments_folding_back():
    exc, msg = _intersection([(0, 0), (2, 0), (1, 0), (1, 1)])
    assert _mentions_segment(msg, 0, 0) and _mentions_segment(msg, 0, 1)
    assert "fold back" in msg and _mentions_node(msg, 0, 2, 2) and "(1.0, 0.0)" in msg
    # also when the fold-back reaches past the start of the previous segment
    exc, msg = _intersection([(1, 0), (2, 0), (0, 0), (1, 1)])
    assert "fold back" in msg and _mentions_node(msg, 0, 0, 0)
    # adjacent collinear segments continuing straight on are fine
    d = prepare_domain([(0, 0), (1, 0), (2, 0), (1, 1)])
    assert d.area == pytest.approx(1.0)


def test_hole_crossing_outer():
    exc, msg = _intersection([SQUARE, [(1, 1), (5, 1), (1, 2)]])
    assert _mentions_segment(msg, 0, 1) and _mentions_segment(msg, 1, 0)
    assert "cross at (4.0, 1.0)" in msg


def test_holes_crossing_each_other_are_invalid_geometry():
    loops = [SQUARE, [(1, 1), (2, 1), (1, 2)], [(1.5, 1.2), (3, 1.2), (1.5, 3)]]
    with pytest.raises(InvalidGeometry) as info:  # overlapping holes: SelfIntersection is InvalidGeometry
        prepare_domain(loops)
    assert isinstance(info.value, SelfIntersection)
    msg = str(info.value)
    assert _mentions_segment(msg, 1, 1) and _mentions_segment(msg, 2, 0)
    assert "cross at" in msg


def test_touch_on_long_diagonal_segment():
    # A long diagonal outer edge among many short hole segments exercises the cutting of long
    # segments into cell-sized pieces.
    t = np.linspace(0, 2 * np.pi, 2000, endpoint=False)
    hole = np.c_[400 + 50 * np.cos(t), 400 + 50 * np.sin(t)]
    outer = [(0.0, 0.0), (1000.0, 0.0), (0.0, 1000.0)]
    assert prepare_domain([outer, hole]).n_loops == 2
    hole2 = np.c_[480 + 20 * np.cos(t), 480 + 20 * np.sin(t)]
    hole2[0] = (500.0, 500.0)  # on the diagonal x + y == 1000, exactly
    exc, msg = _intersection([outer, hole2])
    assert _mentions_segment(msg, 0, 1) and "touch" in msg and "(500.0, 500.0)" in msg


# ------------------------------------------------------------------------------------------------
# InvalidGeometry
# ------------------------------------------------------------------------------------------------


def test_zero_area_outer():
    with pytest.raises(InvalidGeometry, match=r"loop 0 has zero area") as info:
        prepare_domain([(0, 0), (1, 1), (2, 2), (3, 3)])
    assert not isinstance(info.value, SelfIntersection)


def test_zero_area_hole():
    with pytest.raises(InvalidGeometry, match=r"loop 1 has zero area: all its 3 nodes \(global nodes 4..6\)"):
        prepare_domain([SQUARE, [(1, 1), (2, 2), (3, 3)]])


def test_hole_outside_outer():
    with pytest.raises(InvalidGeometry) as info:
        prepare_domain([SQUARE, TRIANGLE_HOLE, [(5, 5), (6, 5), (6, 6)]])
    msg = str(info.value)
    assert "hole loop 2 lies outside the outer loop 0" in msg and _mentions_node(msg, 2, 0, 7)
    assert "(5.0, 5.0)" in msg


def test_hole_containing_another_hole():
    big = [(1, 1), (3, 1), (3, 3), (1, 3)]
    small = [(1.5, 1.5), (2, 1.5), (2, 2)]
    with pytest.raises(InvalidGeometry, match=r"hole loop 2 lies inside hole loop 1") as info:
        prepare_domain([SQUARE, big, small])
    assert _mentions_node(str(info.value), 2, 0, 8)
    with pytest.raises(InvalidGeometry, match=r"hole loop 1 lies inside hole loop 2"):
        prepare_domain([SQUARE, small, big])


def test_outer_inside_hole():
    with pytest.raises(InvalidGeometry, match=r"outer loop 0 lies inside hole loop 1"):
        prepare_domain([[(1, 1), (2, 1), (2, 2)], SQUARE])


def test_hole_nested_in_outer_notch():
    # a hole in the notch of a U-shaped outer loop is outside even though it is inside the bbox
    u_shape = [(0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)]
    with pytest.raises(InvalidGeometry, match="hole loop 1 lies outside"):
        prepare_domain([u_shape, [(1.2, 2), (1.8, 2), (1.5, 2.5)]])
    assert prepare_domain([u_shape, [(0.2, 0.2), (0.8, 0.2), (0.5, 0.8)]]).area == pytest.approx(7 - 0.18)


# ------------------------------------------------------------------------------------------------
# property-based tests
# ------------------------------------------------------------------------------------------------

N_ANGLES = 720


@st.composite
def star_polygons(draw, max_gap=N_ANGLES // 2 - 1):
    """Star-shaped polygons around the origin: distinct sorted angles (gaps < pi), random radii."""
    n = draw(st.integers(3, 60))
    ks = sorted(draw(st.lists(st.integers(0, N_ANGLES - 1), min_size=n, max_size=n, unique=True)))
    gaps = np.diff(ks + [ks[0] + N_ANGLES])
    assume(gaps.max() <= max_gap)
    radii = draw(st.lists(st.floats(0.1, 10.0), min_size=n, max_size=n))
    theta = 2 * np.pi * np.array(ks) / N_ANGLES
    pts = np.c_[np.array(radii) * np.cos(theta), np.array(radii) * np.sin(theta)]
    if draw(st.booleans()):
        pts = pts[::-1]
    shift = draw(st.integers(0, n - 1))
    return np.roll(pts, shift, axis=0)


def _distance_to_origin(pts):
    a = pts
    b = np.roll(pts, -1, axis=0)
    d = b - a
    t = np.clip(-(a * d).sum(axis=1) / (d * d).sum(axis=1), 0.0, 1.0)
    closest = a + t[:, None] * d
    return float(np.hypot(closest[:, 0], closest[:, 1]).min())


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(star_polygons(), st.booleans())
def test_random_star_polygons_are_accepted(pts, with_hole):
    loops = [pts]
    if with_hole:
        r = 0.5 * _distance_to_origin(pts)
        assume(r > 1e-6)
        loops.append(r * np.array([(1.0, 0.0), (-0.5, 0.8), (-0.5, -0.8)]))
    d = prepare_domain(loops)
    poly = shapely.Polygon(loops[0], loops[1:])
    assert poly.is_valid
    assert d.area == pytest.approx(poly.area, rel=1e-9)
    assert _left_side_area(d) == pytest.approx(poly.area, rel=1e-9)
    np.testing.assert_array_equal(d.points, np.concatenate(loops))


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(star_polygons(), st.integers(0, N_ANGLES - 1), st.integers(1, N_ANGLES // 2 - 1))
def test_hole_crossing_random_star_is_detected(pts, k1, dk):
    # a hole with a node at the (interior) origin and two nodes outside must cross the outer loop
    a1 = 2 * np.pi * k1 / N_ANGLES
    a2 = 2 * np.pi * (k1 + dk) / N_ANGLES
    hole = [(0.0, 0.0), (20 * np.cos(a1), 20 * np.sin(a1)), (20 * np.cos(a2), 20 * np.sin(a2))]
    with pytest.raises(SelfIntersection) as info:
        prepare_domain([pts, hole])
    exc = info.value
    (l1, s1), (l2, s2) = exc.segments
    assert (l1, l2) == (0, 1)
    msg = str(exc)
    assert _mentions_segment(msg, 0, s1) and _mentions_segment(msg, 1, s2)
    n = len(pts)
    seg_a = shapely.LineString([pts[s1], pts[(s1 + 1) % n]])
    seg_b = shapely.LineString([hole[s2], hole[(s2 + 1) % 3]])
    assert seg_a.intersects(seg_b)
    assert shapely.Point(exc.point).distance(seg_a) < 1e-9
    assert shapely.Point(exc.point).distance(seg_b) < 1e-9


@settings(max_examples=150, deadline=None)
@given(st.integers(6, 80), st.data())
def test_two_opt_crossing_in_convex_loop_is_detected(n, data):
    # Reversing the run i+1..j of a convex polygon makes exactly one crossing: new edges i and j.
    ks = sorted(data.draw(st.lists(st.integers(0, N_ANGLES - 1), min_size=n, max_size=n, unique=True)))
    theta = 2 * np.pi * np.array(ks) / N_ANGLES
    radius = data.draw(st.floats(1.0, 100.0))
    pts = radius * np.c_[np.cos(theta), np.sin(theta)]
    i = data.draw(st.integers(0, n - 3))
    j = data.draw(st.integers(i + 2, n - 1 if i > 0 else n - 2))
    crossed = np.concatenate([pts[: i + 1], pts[i + 1 : j + 1][::-1], pts[j + 1 :]])
    with pytest.raises(SelfIntersection) as info:
        prepare_domain(crossed)
    assert info.value.segments == ((0, i), (0, j))
    assert "cross at" in str(info.value)


# ------------------------------------------------------------------------------------------------
# the intersection kernel against a brute-force exact reference
# ------------------------------------------------------------------------------------------------


def _orient(a, b, c):
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])


def _reference_meets(P, S, i, j):
    """Closed segments i and j meet (beyond their shared node, if they share one); exact in integers."""
    a, b = (tuple(P[v]) for v in S[i])
    c, d = (tuple(P[v]) for v in S[j])
    shared = len(set(S[i]) & set(S[j]))
    if shared == 2:
        return True
    if _orient(a, b, c) == 0 and _orient(a, b, d) == 0:
        axis = 0 if a[0] != b[0] else 1
        lo = max(min(a[axis], b[axis]), min(c[axis], d[axis]))
        hi = min(max(a[axis], b[axis]), max(c[axis], d[axis]))
        return hi > lo if shared else hi >= lo
    if shared:
        return False

    def between(p, q, r):  # r collinear with p, q: on the closed segment?
        return min(p[0], q[0]) <= r[0] <= max(p[0], q[0]) and min(p[1], q[1]) <= r[1] <= max(p[1], q[1])

    o1, o2, o3, o4 = _orient(a, b, c), _orient(a, b, d), _orient(c, d, a), _orient(c, d, b)
    if ((o1 > 0 and o2 < 0) or (o1 < 0 and o2 > 0)) and ((o3 > 0 and o4 < 0) or (o3 < 0 and o4 > 0)):
        return True
    return (
        (o1 == 0 and between(a, b, c))
        or (o2 == 0 and between(a, b, d))
        or (o3 == 0 and between(c, d, a))
        or (o4 == 0 and between(c, d, b))
    )


@st.composite
def segment_soups(draw):
    """Integer segments of lengths over several scales (several grid levels), some sharing node
    indices; no zero-length segment."""
    coords = []
    segs = []
    nseg = draw(st.integers(2, 40))
    span = draw(st.sampled_from([6, 40, 1000, 2**20]))
    for _ in range(nseg):
        if coords and draw(st.integers(0, 3)) == 0:
            a = draw(st.integers(0, len(coords) - 1))  # reuse an existing node
        else:
            coords.append((draw(st.integers(0, span)), draw(st.integers(0, span))))
            a = len(coords) - 1
        ax, ay = coords[a]
        if draw(st.integers(0, 4)) == 0:
            bx, by = draw(st.integers(0, span)), draw(st.integers(0, span))
        else:
            reach = draw(st.sampled_from([1, 3, 17, 300]))
            bx, by = ax + draw(st.integers(-reach, reach)), ay + draw(st.integers(-reach, reach))
        assume((bx, by) != (ax, ay))
        coords.append((bx, by))
        segs.append((a, len(coords) - 1))
    return coords, segs


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(segment_soups(), st.sampled_from([(1.0, 0.0), (2.0**-30, 0.0), (2.0**-20, 2.0**10), (2.0**40, -(2.0**52))]))
def test_find_intersection_matches_brute_force(soup, transform):
    coords, segs = soup
    scale, offset = transform  # exact in binary floating point for these values
    P = np.array(coords, dtype=np.float64) * scale + offset
    S = np.array(segs, dtype=np.int64)
    expected = (-1, -1)
    for i in range(len(segs)):
        found = [j for j in range(i + 1, len(segs)) if _reference_meets(coords, segs, i, j)]
        if found:
            expected = (i, found[0])
            break
    assert tuple(K.find_intersection(P, S)) == expected
    assert tuple(K.find_intersection_pairwise(P, S)) == expected


def test_find_intersection_large_loop():
    n = 200_000
    t = 2 * np.pi * np.arange(n) / n
    r = 1 + 0.1 * np.sin(7 * t)
    P = np.ascontiguousarray(np.c_[r * np.cos(t), r * np.sin(t)])
    S = np.c_[np.arange(n), (np.arange(n) + 1) % n].astype(np.int64)
    assert tuple(K.find_intersection(P, S)) == (-1, -1)
    k = n // 3
    P2 = P.copy()
    P2[[k, k + 1]] = P[[k + 1, k]]  # swapped nodes: chords k-1 -> k+1 and k -> k+2 cross
    i, j = K.find_intersection(P2, S)
    assert k - 1 <= i < j <= k + 1
    a = shapely.LineString(P2[S[i]])
    b = shapely.LineString(P2[S[j]])
    assert a.intersection(b).geom_type == "Point"


def test_find_duplicate_kernel():
    P = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [1.0, 0.0], [-0.0, 0.0]])
    assert tuple(K.find_duplicate(P)) == (1, 3)
    assert tuple(K.find_duplicate(P[:3])) == (-1, -1)
    rng = np.random.default_rng(1)
    Q = rng.random((10_000, 2))
    assert tuple(K.find_duplicate(Q)) == (-1, -1)
    Q[7777] = Q[123]
    assert tuple(K.find_duplicate(Q)) == (123, 7777)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.integers(-3, 3), st.integers(-3, 3)), min_size=0, max_size=70),
       st.sampled_from([1.0, 2.0**-40, -(2.0**60)]))
def test_find_duplicate_pairwise_and_hashed_agree_with_the_first_repeat(coords, scale):
    """Both kernels give the lowest j whose node repeats an earlier one, and that earlier node (signed
    zeros are one coordinate)."""
    P = np.array(coords, dtype=np.float64).reshape(-1, 2) * scale
    expected = (-1, -1)
    for j in range(len(coords)):
        earlier = [i for i in range(j) if coords[i] == coords[j]]
        if earlier:
            expected = (earlier[0], j)
            break
    assert tuple(K.find_duplicate(P)) == expected
    assert tuple(K.find_duplicate_pairwise(P)) == expected
