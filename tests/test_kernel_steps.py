"""Each step of the seed paper, checked on its own (see docs/paper_map.md)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import delvor
from delvor.kernel import insert, locate
from delvor.kernel import refine as kernel_refine
from delvor.kernel import topology as topo
from delvor.kernel._jit import python_callable
from delvor.kernel.checks import check_mesh, neighbors_from_triangles
from delvor.kernel.insert import boundary_triangulation
from delvor.kernel.locate import hilbert_keys, insertion_order, spatial_renumber
from delvor.kernel.predicates import incircle
from delvor.kernel.state import Workspace

# helpers that only other kernels call have no Python entry point: compiled here with one
boundary_chain = python_callable(insert.boundary_chain)
fan = python_callable(insert.fan)
remeshing_block = python_callable(insert.remeshing_block)
walk = python_callable(locate.walk)
frontal_node = python_callable(kernel_refine.frontal_node)
prospective_node = python_callable(kernel_refine.prospective_node)

# Fig. 9 / Table 1 of the paper, with coordinates chosen so that every element is counter-clockwise.
TABLE1_XY = np.array([(0, 0), (2, 0), (1, 1), (3, 1), (2, 2), (4, 2)], dtype=float)
TABLE1_KLM = np.array([(4, 6, 5), (4, 5, 3), (2, 4, 3), (1, 2, 3)])  # 1-based, as printed
TABLE1_NEXT = np.array([(0, 0, 2), (1, 0, 3), (0, 2, 4), (0, 3, 0)])  # 0 = no neighbour


def table1_workspace():
    ws = Workspace(6, 16)
    ws.P[:6] = TABLE1_XY
    T = TABLE1_KLM - 1
    ws.T[:4] = T
    ws.N[:4] = neighbors_from_triangles(T)
    ws.cnt[:] = 0
    ws.cnt[0], ws.cnt[1], ws.cnt[4] = 6, 4, 4
    for j, tri in enumerate(T):
        ws.VT[tri] = j
    return ws


def test_next_array_follows_table_1_side_numbering():
    # side i of element j runs from KLM(i, j) to KLM(i + 1, j); NEXT(i, j) is the element across it
    nxt = neighbors_from_triangles(TABLE1_KLM - 1) + 1
    assert np.array_equal(nxt, TABLE1_NEXT)


def test_boundary_chain_walks_the_block_contour_as_in_section_5_4():
    ws = table1_workspace()
    ws.cnt[3] = 7
    stamp = 7
    block = np.array([0, 1, 2])
    ws.MARK[block] = stamp
    ws.BLK[:3] = block
    m = boundary_chain(ws.T, ws.N, ws.C, ws.MARK, ws.BLK, 3, stamp, ws.CA, ws.CB, ws.CO, ws.CC)
    assert m == 5  # rho = n + 2
    assert list(ws.CA[:m] + 1) == [4, 6, 5, 3, 2]  # S: start nodes, counter-clockwise
    assert list(ws.CB[:m] + 1) == [6, 5, 3, 2, 4]
    assert list(ws.CO[:m]) == [-1, -1, -1, 3, -1]  # element 4 lies outside across side 3 -> 2


def test_fan_regenerates_n_plus_2_elements_around_the_new_node():
    ws = table1_workspace()
    ws.P[6] = (2.0, 1.2)
    nb = remeshing_block(ws.P, ws.T, ws.N, ws.C, ws.MARK, ws.BLK, ws.cnt, 2, 2.0, 1.2, 100)
    m = boundary_chain(ws.T, ws.N, ws.C, ws.MARK, ws.BLK, nb, ws.cnt[3], ws.CA, ws.CB, ws.CO, ws.CC)
    assert m == nb + 2
    status = fan(ws.P, ws.T, ws.N, ws.C, ws.VT, ws.FREE, ws.cnt, 6, ws.BLK, nb, ws.CA, ws.CB, ws.CO, ws.CC, m,
                 ws.NEWT)
    assert status == topo.OK
    live = ws.live_triangles()
    assert len(live) == 4 - nb + m
    tri = ws.T[live]
    tmap = {int(t): k for k, t in enumerate(live)}
    nbr = np.vectorize(lambda v: tmap.get(int(v), -1))(ws.N[live])
    check_mesh(ws.P[:7], tri, nbr, delaunay=True)
    assert np.sum(np.any(tri == 6, axis=1)) == m
    # the removed elements' slots were reused first
    assert set(ws.BLK[:nb]) <= set(live)


def test_remeshing_block_holds_exactly_the_circumcircles_containing_the_node():
    rng = np.random.default_rng(3)
    pts = rng.random((400, 2))
    ws = Workspace(400, 500)
    ws.P[:400] = pts
    status, _ = boundary_triangulation(*ws.insert_args, 400, insertion_order(pts), 10**6)
    assert status == topo.OK
    live = ws.live_triangles()
    for x, y in rng.random((50, 2)):
        t0, code = walk(ws.P, ws.T, ws.N, ws.C, int(live[0]), x, y, 10**5, False)
        assert code == 0
        n = remeshing_block(ws.P, ws.T, ws.N, ws.C, ws.MARK, ws.BLK, ws.cnt, t0, x, y, 10**5)
        block = set(ws.BLK[:n].tolist())
        brute = {int(t) for t in live if incircle(*ws.P[ws.T[t, 0]], *ws.P[ws.T[t, 1]], *ws.P[ws.T[t, 2]], x, y) > 0}
        assert block == brute


def test_the_block_stamps_start_again_before_they_leave_int32_and_nothing_else_changes():
    rng = np.random.default_rng(11)
    pts = rng.random((300, 2))
    meshes = []
    for stamp in (0, insert._MAX_STAMP - 40):
        ws = Workspace(300, 400)
        ws.P[:300] = pts
        # the state of a long run: the counter near the end of int32, old stamps all over MARK
        ws.cnt[insert.CNT_STAMP] = stamp
        ws.MARK[:] = stamp if stamp else 0
        status, _ = boundary_triangulation(*ws.insert_args, 300, insertion_order(pts), 10**6)
        assert status == topo.OK
        assert 0 < ws.cnt[insert.CNT_STAMP] <= insert._MAX_STAMP
        meshes.append(ws.T[ws.live_triangles()].copy())
    # 300 blocks from 40 below the limit: the stamps wrapped once, and the triangulation is the same
    assert ws.cnt[insert.CNT_STAMP] < 300
    assert np.array_equal(meshes[0], meshes[1])


def test_klm_and_next_share_one_int32_row_and_grow_together():
    ws = Workspace(3, 8)
    assert ws.T.dtype == ws.N.dtype == ws.VT.dtype == ws.MARK.dtype == ws.Q.dtype == np.int32
    assert ws.T.base is ws.N.base and ws.T.base.shape == (ws.T.shape[0], 6)
    ws.T[:2] = [[0, 1, 2], [2, 1, 3]]
    ws.N[:2] = [[-1, 1, -1], [0, -1, -1]]
    cap = ws.T.shape[0]
    ws.grow_triangles()
    assert ws.T.shape[0] > cap and ws.T.base is ws.N.base
    assert ws.T[:2].tolist() == [[0, 1, 2], [2, 1, 3]] and ws.N[:2].tolist() == [[-1, 1, -1], [0, -1, -1]]
    assert (ws.T[2:] == -1).all() and (ws.N[2:] == -1).all()


def test_a_mesh_beyond_int32_numbering_is_refused_before_anything_is_allocated():
    with pytest.raises(delvor.TooManyPoints, match="int32"):
        Workspace(0, 2**30)


def test_boundary_triangulation_of_random_points_matches_scipy_delaunay():
    scipy_spatial = pytest.importorskip("scipy.spatial")
    rng = np.random.default_rng(5)
    n = 3000
    pts = rng.random((n, 2))
    ws = Workspace(n, n + 10)
    ws.P[:n] = pts
    status, _ = boundary_triangulation(*ws.insert_args, n, insertion_order(pts), 10**6)
    assert status == topo.OK
    tri = ws.T[ws.live_triangles()]
    ours = {tuple(sorted(t)) for t in tri.tolist() if max(t) < n}
    ref = {tuple(sorted(t)) for t in scipy_spatial.Delaunay(pts).simplices.tolist()}
    # triangles free of fictitious nodes are Delaunay triangles of the points themselves
    assert ours <= ref
    assert len(ours) > 0.98 * len(ref)
    # and the whole triangulation, fictitious rectangle included, passes the empty-circle test
    check_mesh(ws.P[: n + 4], tri, neighbors_from_triangles(tri), delaunay=True)


def test_prospective_node_of_eq_4_weights_incentre_and_circumcentre():
    # equilateral: incentre, circumcentre and x_j coincide
    x, y, rc, ri = prospective_node(0.0, 0.0, 1.0, 0.0, 0.5, math.sqrt(3) / 2)
    assert (x, y) == pytest.approx((0.5, math.sqrt(3) / 6))
    assert 2 * ri / rc == pytest.approx(1.0)
    # right isosceles triangle: w = 2 r_I / R_C, x_j = (1 - w) x_I + w x_C
    x, y, rc, ri = prospective_node(0.0, 0.0, 2.0, 0.0, 0.0, 2.0)
    w = 2 * ri / rc
    r_in = 2.0 - math.sqrt(2.0)
    assert (x, y) == pytest.approx(((1 - w) * r_in + w * 1.0, (1 - w) * r_in + w * 1.0))


def test_frontal_node_makes_an_equilateral_triangle_on_the_shortest_side():
    x, y = frontal_node(0.0, 0.0, 1.0, 0.0, 0.5, 5.0, 1.0)
    assert (x, y) == pytest.approx((0.5, math.sqrt(3) / 2))
    # never beyond the circumcentre
    x, y = frontal_node(0.0, 0.0, 1.0, 0.0, 0.5, 0.9, 10.0)
    cy = (0.9**2 - 0.25) / (2 * 0.9)
    assert y == pytest.approx(cy)


def test_shape_test_lower_limit_on_rho_reduces_insertions():
    sq = np.array([(0, 0), (1, 0), (1, 1), (0, 1)], float)
    loose = delvor.triangulate([sq], 0.05, rho_min=3, smooth=False)
    strict = delvor.triangulate([sq], 0.05, rho_min=7, smooth=False)
    assert strict.info["rejected_shape"] > loose.info["rejected_shape"]
    assert strict.n_points < loose.n_points


def test_refinement_ends_when_no_element_is_picked():
    # section 5.5: the sweep ends when the ring of untested elements is empty. The mesher's shape-repair
    # sweep starts from the badly shaped elements only, so a fresh size sweep over a finished mesh may
    # still fill a few elements whose neighbours changed after their test; a second one picks none.
    from delvor.kernel.refine import refine, seed_queue

    from test_triangulate import square

    m = delvor.triangulate([square(0.1)], 0.1, smooth=False)
    n = m.n_points
    ws = Workspace(n, n + 100)
    ws.P[:n] = m.points
    ws.T[: m.n_triangles] = m.triangles
    ws.N[: m.n_triangles] = m.neighbors
    ws.C[: m.n_triangles] = (m.neighbors < 0).astype(np.uint8)
    ws.cnt[0], ws.cnt[1], ws.cnt[4] = n, m.n_triangles, m.n_triangles
    ws.VT[m.triangles.ravel()] = np.repeat(np.arange(m.n_triangles), 3)
    ws.H[:n] = m.node_size
    G = np.array([[0.1]])
    # the size criterion alone
    params = np.array([1.0, 0.0, 5, 10**6, 10**6, 2**-0.5, 2, 0.5, 0.0])
    inserted = []
    for _ in range(2):
        ws.RS[:] = 0
        live = int(ws.cnt[4])
        seed_queue(ws.T, ws.Q, ws.INQ, ws.qs, int(ws.cnt[1]))
        status = refine(ws.P, ws.T, ws.N, ws.C, ws.VT, ws.H, ws.MARK, ws.BLK, ws.CA, ws.CB, ws.CO, ws.CC,
                        ws.FREE, ws.NEWT, ws.cnt, ws.Q, ws.INQ, ws.qs, G, np.zeros(4), ws.BT, ws.BN, ws.BH,
                        ws.BGT, ws.BAD, params, ws.RS)
        assert status == topo.OK
        inserted.append(int(ws.RS[1]))
    assert inserted[0] <= 0.03 * m.n_triangles, inserted
    assert inserted[1] == 0 and ws.cnt[0] == n + inserted[0]
    assert ws.RS[0] == live  # every element took the location test once, and none was picked


def _workspace_of(m, spare):
    n, k = m.n_points, m.n_triangles
    ws = Workspace(n, n + spare)
    ws.P[:n] = m.points
    ws.T[:k] = m.triangles
    ws.N[:k] = m.neighbors
    ws.C[:k] = (m.neighbors < 0).astype(np.uint8)
    ws.cnt[0], ws.cnt[1], ws.cnt[4] = n, k, k
    ws.VT[m.triangles.ravel()] = np.repeat(np.arange(k), 3)
    return ws


@pytest.mark.parametrize("size", [0.3, 0.08, 0.03])
def test_the_repair_sweep_starts_from_every_badly_shaped_element(size):
    """The shape repair is seeded from the elements the first sweep flagged: the same elements, in the same
    order, as a scan of every live element for a smallest angle below the limit."""
    from delvor.kernel.refine import min_angle_sin2, refine, seed_bad_shapes, seed_queue

    a = np.linspace(0, 2 * np.pi, 23, endpoint=False)
    outer = np.c_[np.cos(a) * (1 + 0.3 * np.sin(5 * a)), np.sin(a) * (1 + 0.3 * np.sin(5 * a))]
    hole = 0.2 * np.c_[np.cos(a[::-3]), np.sin(a[::-3])]
    m = delvor.triangulate([outer, hole], size, refine=False)
    ws = _workspace_of(m, 200_000)
    ws.H[: m.n_points] = size
    sin2 = np.sin(np.radians(30.0)) ** 2
    params = np.array([1.0, sin2, 5, 10**6, 10**6, 2**-0.5, 2, 0.5, 0.0])
    seed_queue(ws.T, ws.Q, ws.INQ, ws.qs, int(ws.cnt[1]))
    status = refine(ws.P, ws.T, ws.N, ws.C, ws.VT, ws.H, ws.MARK, ws.BLK, ws.CA, ws.CB, ws.CO, ws.CC, ws.FREE,
                    ws.NEWT, ws.cnt, ws.Q, ws.INQ, ws.qs, np.array([[size]]), np.zeros(4), ws.BT, ws.BN, ws.BH,
                    ws.BGT, ws.BAD, params, ws.RS)
    assert status == topo.OK and ws.qs[2] == 0
    angle = python_callable(min_angle_sin2)
    high = int(ws.cnt[1])
    P, T = ws.P, ws.T
    bad = [t for t in range(high) if T[t, 0] >= 0 and angle(*P[T[t, 0]], *P[T[t, 1]], *P[T[t, 2]]) < sin2]
    assert bad, "the first sweep left no badly shaped element: the check would be empty"
    seed_bad_shapes(ws.P, ws.T, ws.Q, ws.INQ, ws.qs, high, sin2, ws.BAD)
    assert ws.Q[: ws.qs[2]].tolist() == bad
    assert not ws.BAD.any()  # the flags are cleared for the next sweep


def test_relaxation_factor_zero_leaves_nodes_where_refinement_put_them():
    sq = np.array([(0, 0), (1, 0), (1, 1), (0, 1)], float)
    raw = delvor.triangulate([sq], 0.1, smooth=False)
    still = delvor.triangulate([sq], 0.1, relaxation=0.0)
    assert np.array_equal(raw.points, still.points)


# ---- hypothesis: random polygons with holes ---------------------------------------------------------


@st.composite
def polygon_with_holes(draw):
    """A star-shaped outer loop (angular gaps < pi, so it is simple) and up to two polygonal holes."""
    n = draw(st.integers(6, 40))
    jitter = np.array(draw(st.lists(st.floats(0.0, 0.8), min_size=n, max_size=n)))
    angles = 2 * math.pi * (np.arange(n) + jitter) / n
    radii = np.array(draw(st.lists(st.floats(0.6, 1.0), min_size=n, max_size=n)))
    outer = np.c_[radii * np.cos(angles), radii * np.sin(angles)]
    # every outer edge stays farther than 0.35 from the origin; the holes stay within 0.27 of it
    holes = []
    for k in range(draw(st.integers(0, 2))):
        cx = -0.15 + 0.3 * k
        r = draw(st.floats(0.03, 0.12))
        m = draw(st.integers(3, 12))
        t = np.linspace(0, 2 * math.pi, m, endpoint=False) + draw(st.floats(0, 1))
        holes.append(np.c_[cx + r * np.cos(t), r * np.sin(t)])
    scale = draw(st.sampled_from([1e-3, 1.0, 1e3]))
    shift = draw(st.sampled_from([0.0, 1e5]))
    return [lp * scale + shift * scale for lp in [outer, *holes]], scale


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(polygon_with_holes(), st.floats(0.05, 0.3))
def test_random_polygons_with_holes_always_mesh_validly(case, h):
    from delvor.domain import prepare_domain

    loops, scale = case
    m = delvor.triangulate(loops, h * scale)
    dom = prepare_domain(loops)
    check_mesh(m.points, m.triangles, m.neighbors, m.boundary, delaunay=True, area=dom.area,
               n_holes=len(loops) - 1, rtol=1e-9)
    assert np.array_equal(m.points[: len(dom.points)], dom.points)


def test_spatial_renumbering_keeps_the_mesh_and_orders_nodes_along_the_hilbert_curve():
    import sys

    ref = sys.modules["delvor.refine"]
    m = delvor.triangulate([[(0, 0), (1, 0), (1, 1), (0, 1)], [(0.3, 0.3), (0.3, 0.6), (0.6, 0.6), (0.6, 0.3)]], 0.05)
    ws = ref._workspace(m.points, m.triangles, m.neighbors, m.node_size, background=False)
    # dead slots after the live ones, as refinement leaves them
    first, n, high = m.n_boundary_nodes, m.n_points, int(ws.cnt[1])
    ws.T[high : high + 5] = -1
    ws.cnt[1] = high + 5
    before = {tuple(sorted(map(tuple, m.points[t].round(12)))) for t in m.triangles}
    count = spatial_renumber(ws.P, ws.T, ws.N, ws.C, ws.VT, ws.H, first, n, int(ws.cnt[1]), ws.cnt)
    assert count == m.n_triangles and ws.cnt[1] == count and ws.cnt[2] == 0
    T, N, P = ws.T[:count], ws.N[:count], ws.P[:n]
    check_mesh(P, T, N, m.boundary, delaunay=True, area=m.area(), n_holes=1)
    assert np.array_equal(np.sort(N.ravel() < 0), np.sort(m.neighbors.ravel() < 0))
    after = {tuple(sorted(map(tuple, P[t].round(12)))) for t in T}
    assert after == before, "the same elements, renumbered"
    assert np.array_equal(P[:first], m.points[:first]), "the boundary nodes keep their numbers"
    assert np.all(np.diff(hilbert_keys(np.ascontiguousarray(P[first:]), n - first)) >= 0)
    assert np.all(np.diff(T.min(axis=1)) >= 0)
    assert all(v in T[ws.VT[v]] for v in range(n))
    assert np.array_equal(ws.H[:n][np.lexsort(P.T)], m.node_size[np.lexsort(m.points.T)])


def test_the_insertion_order_is_numpys_seeded_permutation_however_often_it_is_asked():
    """The random part of the insertion order is ``np.random.default_rng(seed).permutation(n)``, the same
    at every call (the permutations of small boundaries are kept, read-only), for kept and larger n and
    in another thread; a kept one cannot be changed by a caller; no more than ``_KEEP_COUNT`` are kept."""
    import threading

    from delvor.kernel import locate as loc
    from delvor.kernel.locate import _KEEP_COUNT, _KEEP_UP_TO, _permutation

    cases = [(0, 14), (0, 15), (7, 14), (0, 1), (0, 0), (3, _KEEP_UP_TO), (3, _KEEP_UP_TO + 1), (0, 14)]
    for _ in range(3):
        for seed, n in cases:
            got = _permutation(seed, n)
            assert np.array_equal(got, np.random.default_rng(seed).permutation(n)) and not got.flags.writeable
    with pytest.raises(ValueError):
        _permutation(0, 14)[0] = 1
    other = []
    worker = threading.Thread(target=lambda: other.append(_permutation(7, 14)))
    worker.start()
    worker.join()
    assert np.array_equal(other[0], np.random.default_rng(7).permutation(14))
    for n in range(2 * _KEEP_COUNT):  # the kept ones stay few
        _permutation(1, n)
        assert len(loc._GENERATORS.kept) <= _KEEP_COUNT
    pts = np.random.default_rng(2).random((100, 2))
    assert np.array_equal(insertion_order(pts, 5), insertion_order(pts.copy(), 5))
    assert sorted(insertion_order(pts, 5).tolist()) == list(range(100))


def test_hilbert_keys_four_levels_at_a_time_follow_the_level_by_level_rule():
    """The kernel's table-driven Hilbert index equals the rule applied one level at a time, on random cells,
    the grid's corners and edges, and the cells where each level's quadrant changes; and it is a Hilbert
    curve: consecutive indices are neighbouring cells."""
    from delvor.kernel.locate import _hilbert_d, _hilbert_d16

    d16 = python_callable(_hilbert_d16)
    rng = np.random.default_rng(7)
    cells = [(int(x), int(y)) for x, y in rng.integers(0, 65536, (4000, 2))]
    edge = [0, 1, 2, 3, 15, 16, 255, 256, 4095, 4096, 32767, 32768, 65534, 65535]
    cells += [(x, y) for x in edge for y in edge]
    cells += [(2**k - 1 + dx, y) for k in range(1, 16) for dx in (0, 1) for y in (0, 21845, 65535)]
    for x, y in cells:
        assert d16(x, y) == _hilbert_d(65536, x, y), (x, y)
    # the rule itself: on a 16 x 16 grid every index is used once and consecutive ones are neighbours
    where = {_hilbert_d(16, x, y): (x, y) for x in range(16) for y in range(16)}
    assert sorted(where) == list(range(256))
    assert all(abs(where[i][0] - where[i + 1][0]) + abs(where[i][1] - where[i + 1][1]) == 1 for i in range(255))


def test_radix_argsort32_is_numpy_stable_argsort():
    from delvor.kernel.locate import radix_argsort32

    rng = np.random.default_rng(7)
    for keys in (
        rng.integers(0, 2**32, 5000),
        rng.integers(0, 40, 5000),  # many ties: the order among equal keys is the input order
        np.array([2**32 - 1, 0, 2**31, 2**32 - 1, 0], dtype=np.int64),
        np.zeros(0, dtype=np.int64),
    ):
        keys = keys.astype(np.int64)
        assert np.array_equal(radix_argsort32(keys), np.argsort(keys, kind="stable"))


def test_smoothing_pass_keeps_the_shape_cache_exact():
    """A smoothing pass updates the cached gamma and smallest-angle values of every triangle around a
    moved node; they must equal, to the bit, what a fresh ``cache_shapes`` computes (the sweep recomputes
    the cache only after flips)."""
    import sys

    from delvor.kernel.smooth import cache_shapes, smooth_pass

    ref = sys.modules["delvor.refine"]
    m = delvor.triangulate([[(0, 0), (1, 0), (1, 1), (0, 1)], [(0.3, 0.3), (0.3, 0.6), (0.6, 0.6), (0.6, 0.3)]],
                           0.05, smooth=False)
    ws = ref._workspace(m.points, m.triangles, m.neighbors, m.node_size, background=False)
    high = int(ws.cnt[1])
    TG, TS = np.zeros(ws.T.shape[0]), np.zeros(ws.T.shape[0])
    none = np.empty(0, np.int64)
    cache_shapes(ws.P, ws.T, high, TG, TS, none, -1)
    ring, scratch = np.empty(256, np.int64), np.empty((8, 256))
    sin2 = math.sin(math.radians(30.0)) ** 2
    total = 0
    for _ in range(2):
        status, moved, _, _ = smooth_pass(ws.P, ws.T, ws.N, ws.VT, m.n_boundary_nodes, m.n_points, none, -1, 0.7, sin2,
                                          0.8, ring, 256, ws.STK, TG, TS, scratch)
        assert status == 0
        total += moved
    assert total > 50
    TG2, TS2 = np.zeros_like(TG), np.zeros_like(TS)
    cache_shapes(ws.P, ws.T, high, TG2, TS2, none, -1)
    assert np.array_equal(TG[:high], TG2[:high]) and np.array_equal(TS[:high], TS2[:high])


def test_the_shapes_of_the_flipped_triangles_refresh_the_cache_exactly():
    """After the Delaunay flips that follow a smoothing sweep, only the triangles the flips list are
    recomputed; the cache must then equal a fresh ``cache_shapes`` of every triangle, to the bit (and a
    list too short for the flips holds only the first ones)."""
    import sys

    from delvor.kernel.smooth import cache_shapes, smooth_pass

    ref = sys.modules["delvor.refine"]
    tri = sys.modules["delvor.triangulate"]
    m = delvor.triangulate([[(0, 0), (1, 0), (1, 1), (0, 1)]], 0.04, smooth=False)
    none = np.empty(0, np.int64)
    sin2 = math.sin(math.radians(30.0)) ** 2

    def smoothed():
        """A workspace after one strongly over-relaxed sweep (many sides no longer Delaunay), its cache."""
        ws = ref._workspace(m.points, m.triangles, m.neighbors, m.node_size, background=False)
        TG, TS = np.zeros(ws.T.shape[0]), np.zeros(ws.T.shape[0])
        cache_shapes(ws.P, ws.T, int(ws.cnt[1]), TG, TS, none, -1)
        ring, scratch = np.empty(256, np.int64), np.empty((8, 256))
        smooth_pass(ws.P, ws.T, ws.N, ws.VT, m.n_boundary_nodes, m.n_points, none, -1, 1.6, sin2, 0.8, ring, 256,
                    ws.STK, TG, TS, scratch)
        return ws, TG, TS

    ws, TG, TS = smoothed()
    high = int(ws.cnt[1])
    before = ws.T.copy()
    record = np.full(ws.T.shape[0], -1, dtype=np.int64)
    flips = tri._lawson_all(ws, record)
    assert flips > 5
    changed = np.flatnonzero((ws.T != before).any(axis=1))
    assert len(changed) and set(changed.tolist()) <= set(record[: 2 * flips].tolist())
    cache_shapes(ws.P, ws.T, high, TG, TS, record, 2 * flips)
    TG2, TS2 = np.zeros_like(TG), np.zeros_like(TS)
    cache_shapes(ws.P, ws.T, high, TG2, TS2, none, -1)
    assert np.array_equal(TG[:high], TG2[:high]) and np.array_equal(TS[:high], TS2[:high])

    ws, _, _ = smoothed()
    short = np.full(5, -7, dtype=np.int64)  # room for 2 flips
    assert tri._lawson_all(ws, short) == flips
    assert short[:4].tolist() == record[:4].tolist() and short[4] == -7


def _smoothing_state(h=0.04):
    """A refined, unsmoothed mesh of a square with a hole in a workspace, with its shape cache."""
    import sys

    from delvor.kernel.smooth import cache_shapes

    ref = sys.modules["delvor.refine"]
    m = delvor.triangulate([[(0, 0), (1, 0), (1, 1), (0, 1)], [(0.3, 0.3), (0.3, 0.6), (0.6, 0.6), (0.6, 0.3)]],
                           h, smooth=False)
    ws = ref._workspace(m.points, m.triangles, m.neighbors, m.node_size, background=False)
    TG, TS = np.zeros(ws.T.shape[0]), np.zeros(ws.T.shape[0])
    cache_shapes(ws.P, ws.T, int(ws.cnt[1]), TG, TS, np.empty(0, np.int64), -1)
    return m, ws, TG, TS


@pytest.mark.parametrize("gamma_floor", [1.0, 0.8])
def test_a_smoothing_move_keeps_the_worst_shape_around_its_node_above_the_floor(gamma_floor):
    """The acceptance test of eq. (10), node by node: a sweep over a list of single nodes gives the sweep
    over the range bit for bit, and every move it takes leaves each triangle around the node with gamma
    at least min(the worst gamma there before, ``gamma_floor``) and smallest angle at least min(the
    worst before, 30 degrees). With the floor at 1 no move lowers the worst gamma around its node; at 0.8
    some do (the relaxed rule is in effect)."""
    from delvor.kernel.smooth import smooth_pass, star

    star = python_callable(star)
    sin2 = math.sin(math.radians(30.0)) ** 2
    none = np.empty(0, np.int64)
    ring, scratch = np.empty(256, np.int64), np.empty((8, 256))
    m, ws, TG, TS = _smoothing_state()
    P_ref = ws.P.copy()
    ws_ref_TG, ws_ref_TS = TG.copy(), TS.copy()
    smooth_pass(P_ref, ws.T, ws.N, ws.VT, m.n_boundary_nodes, m.n_points, none, -1, 0.9, sin2, gamma_floor, ring,
                256, ws.STK, ws_ref_TG, ws_ref_TS, scratch)
    lowered = moved = 0
    node = np.empty(1, np.int64)
    for v in range(m.n_boundary_nodes, m.n_points):
        n = star(ws.T, ws.N, ws.VT, v, ring, 256)
        tris = (ring[:n] >> 2).copy()
        worst_g, worst_s = TG[tris].min(), TS[tris].min()
        before = ws.P[v].copy()
        node[0] = v
        _, k, _, _ = smooth_pass(ws.P, ws.T, ws.N, ws.VT, m.n_boundary_nodes, m.n_points, node, 1, 0.9, sin2,
                                 gamma_floor, ring, 256, ws.STK, TG, TS, scratch)
        if k:
            assert not np.array_equal(before, ws.P[v])
            assert TG[tris].min() >= min(worst_g, gamma_floor) and TS[tris].min() >= min(worst_s, sin2)
            moved += 1
            lowered += TG[tris].min() < worst_g
    assert np.array_equal(ws.P, P_ref) and np.array_equal(TG, ws_ref_TG)
    assert moved > 100
    assert (lowered == 0) if gamma_floor == 1.0 else (lowered > 10)


def test_the_repair_sweep_takes_the_nodes_of_the_badly_shaped_triangles():
    """``repair_nodes`` against numpy: the nodes from ``n_fixed`` on of the live triangles with cached
    gamma or sin^2(smallest angle) below the limits, ascending, each once; its marks cleared."""
    from delvor.kernel.smooth import repair_nodes

    m, ws, TG, TS = _smoothing_state()
    high = int(ws.cnt[1])
    mark = np.zeros(ws.P.shape[0], np.uint8)
    out = np.empty(m.n_points, np.int64)
    for g_lim, s_lim, n_fixed in [(0.7, math.sin(math.radians(35.0)) ** 2, m.n_boundary_nodes), (0.9, 0.0, 0),
                                  (0.0, 0.0, 0), (2.0, 0.0, m.n_points - 5)]:
        live = ws.T[:high, 0] >= 0
        bad = live & ((TG[:high] < g_lim) | (TS[:high] < s_lim))
        want = np.unique(ws.T[:high][bad])
        want = want[(want >= n_fixed) & (want < m.n_points)]
        n = repair_nodes(ws.T, high, TG, TS, n_fixed, m.n_points, g_lim, s_lim, mark, out)
        assert out[:n].tolist() == want.tolist() and not mark.any()
        if g_lim == 0.7:
            assert 0 < n < m.n_points - m.n_boundary_nodes


def test_the_repair_sweep_lifts_the_worst_shapes_the_global_sweeps_leave():
    """After the global sweeps, the repair sweep over the nodes of the triangles still badly shaped never
    lowers the smallest gamma or angle of the mesh, moves only those nodes, and leaves the mesh
    constrained Delaunay; on a plate with two holes it leaves fewer of them badly shaped."""
    import sys

    tri = sys.modules["delvor.triangulate"]
    h = 0.01
    side = np.linspace(0.0, 1.0, 101)[:-1]
    square = np.concatenate([np.c_[side, 0 * side], np.c_[1 + 0 * side, side], np.c_[1 - side, 1 + 0 * side],
                             np.c_[0 * side, 1 - side]])
    loops = [square] + [
        [(c[0] + r * math.cos(a), c[1] - r * math.sin(a))
         for a in np.linspace(0, 2 * math.pi, int(2 * math.pi * r / h), endpoint=False)]
        for c, r in (((0.3, 0.3), 0.12), ((0.7, 0.6), 0.2))
    ]
    calls = []
    original = tri._repair_sweep

    def spy(ws, n_fixed, n_points, *args):
        before = ws.P[:n_points].copy()
        q_before = _shape_extremes(ws)
        original(ws, n_fixed, n_points, *args)
        changed = np.flatnonzero((ws.P[:n_points] != before).any(axis=1))
        calls.append((q_before, _shape_extremes(ws), changed, n_fixed))

    tri._repair_sweep = spy
    try:
        m = delvor.triangulate(loops, h, debug=True)
    finally:
        tri._repair_sweep = original
    (g0, a0, bad0), (g1, a1, bad1), changed, n_fixed = calls[0]
    assert g1 >= g0 and a1 >= a0 and bad1 < bad0
    assert 0 < len(changed) < 0.05 * m.n_points and changed.min() >= n_fixed
    check_mesh(m.points, m.triangles, m.neighbors)


def _shape_extremes(ws):
    """The smallest gamma and the smallest sin^2(angle) over the live triangles of a workspace, and how
    many of them the repair sweep counts as badly shaped (the defaults' limits at 30 degrees)."""
    from delvor.kernel.smooth import cache_shapes

    high = int(ws.cnt[1])
    TG, TS = np.zeros(high), np.zeros(high)
    cache_shapes(ws.P, ws.T, high, TG, TS, np.empty(0, np.int64), -1)
    import sys

    tri = sys.modules["delvor.triangulate"]
    live = ws.T[:high, 0] >= 0
    sin2 = math.sin(math.radians(30.0 + tri.REPAIR_ANGLE_MARGIN)) ** 2
    bad = (TG[live] < tri.REPAIR_GAMMA) | (TS[live] < sin2)
    return TG[live].min(), TS[live].min(), int(bad.sum())


def test_flips_after_smoothing_start_from_the_triangles_not_surely_acute_and_decide_the_same():
    """After an over-relaxed sweep (many sides no longer Delaunay), the flips started from the triangles
    whose cached gamma does not prove every angle acute give the same mesh as the flips started from every
    triangle, and the result is Delaunay; the bound is right: a triangle above it has no angle of 90
    degrees or more (checked on random right, near-right and obtuse triangles)."""
    import sys

    from delvor.kernel.smooth import cache_shapes, shape_measures, smooth_pass

    tri = sys.modules["delvor.triangulate"]
    shape = python_callable(shape_measures)
    rng = np.random.default_rng(3)
    for _ in range(4000):
        a = rng.uniform(0.0, 0.5 * math.pi)  # a right or obtuse angle at the origin, the rest random
        near = rng.random() < 0.5
        apex = rng.uniform(0.5 * math.pi, 0.5 * math.pi + (0.02 if near else 0.5 * math.pi))
        r1, r2 = rng.uniform(0.1, 10.0, 2)
        p = (0.0, 0.0, r1 * math.cos(a), r1 * math.sin(a), r2 * math.cos(a + apex), r2 * math.sin(a + apex))
        assert shape(*p)[0] <= tri.SURELY_ACUTE_GAMMA
    m = delvor.triangulate([[(0, 0), (1, 0), (1, 1), (0, 1)]], 0.04, smooth=False)
    ref = sys.modules["delvor.refine"]
    sin2 = math.sin(math.radians(30.0)) ** 2
    results = []
    for shaped in (False, True):
        ws = ref._workspace(m.points, m.triangles, m.neighbors, m.node_size, background=False)
        TG, TS = np.zeros(ws.T.shape[0]), np.zeros(ws.T.shape[0])
        cache_shapes(ws.P, ws.T, int(ws.cnt[1]), TG, TS, np.empty(0, np.int64), -1)
        smooth_pass(ws.P, ws.T, ws.N, ws.VT, m.n_boundary_nodes, m.n_points, np.empty(0, np.int64), -1, 1.6, sin2,
                    0.8, np.empty(256, np.int64), 256, ws.STK, TG, TS, np.empty((8, 256)))
        high = int(ws.cnt[1])
        if shaped:
            start = int(((ws.T[:high, 0] >= 0) & (TG[:high] <= tri.SURELY_ACUTE_GAMMA)).sum())
            assert start < 0.5 * m.n_triangles
            flips = tri._lawson_shaped(ws, TG)
        else:
            flips = tri._lawson_all(ws)
        results.append((flips, ws.T[:high].copy(), ws.N[:high].copy(), ws))
    (f0, t0, n0, _), (f1, t1, n1, ws) = results
    assert f0 > 5 and f0 == f1 and np.array_equal(t0, t1) and np.array_equal(n0, n1)
    assert tri._lawson_all(ws) == 0  # flips from every triangle find nothing left to flip


def _near_flat_triangles(rng, n):
    """Triangles at many scales whose third corner is on, or a few ulps off, the line of the other two, in
    both orders; and fat ones, for which the certain answer must come."""
    out = []
    for _ in range(n):
        scale = 10.0 ** rng.integers(-150, 150)
        ax, ay, bx, by = (rng.uniform(-1, 1, 4) * scale).tolist()
        s = rng.uniform(-2, 3)
        cx, cy = ax + s * (bx - ax), ay + s * (by - ay)
        for _ in range(int(rng.integers(0, 4))):
            cx = math.nextafter(cx, math.inf if rng.random() < 0.5 else -math.inf)
            cy = math.nextafter(cy, math.inf if rng.random() < 0.5 else -math.inf)
        out += [(ax, ay, bx, by, cx, cy), (bx, by, ax, ay, cx, cy)]
        if scale > 1e-140:  # fat, counter-clockwise, its determinant far from underflow
            out.append((ax, ay, bx, by, (ax + bx) / 2 - (by - ay), (ay + by) / 2 + (bx - ax)))
    return out


def test_smoothing_skips_the_exact_orientation_only_when_the_float_one_is_certain():
    """``shape_measures`` says "certainly positive" only for triangles whose exact orientation (a
    ``Fraction`` oracle) is positive; the smoothing pass relies on it to skip ``orient2d``."""
    from fractions import Fraction

    from delvor.kernel import smooth

    shape_measures = python_callable(smooth.shape_measures)
    rng = np.random.default_rng(7)
    certain_fat = fat = 0
    for p in _near_flat_triangles(rng, 3000):
        ax, ay, bx, by, cx, cy = map(Fraction, p)
        exact = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
        gamma, _, certain = shape_measures(*p)
        if certain:
            assert exact > 0, p
        if gamma > 0.5:
            fat += 1
            certain_fat += bool(certain)
    assert fat > 1000 and certain_fat == fat


def test_implicit_spacing_behind_a_hole_comes_from_the_element_holding_the_point():
    """Eq. (6) over a background with a hole (local remeshing uses the mesh being refined): a walk from a
    node below the hole towards a point above it stops at the hole's bottom side; the size must still be
    interpolated in the element that holds the point, not extrapolated from the one where the walk stopped.
    A linear H is reproduced exactly by area coordinates, so the answer is known everywhere."""
    from delvor.kernel.sizing_kernel import size_at

    outer = [(0, 0), (1, 0), (1, 1), (0, 1)]
    hole = [(0.3, 0.3), (0.3, 0.7), (0.7, 0.7), (0.7, 0.3)]
    mesh = delvor.triangulate([outer, hole], 0.05)
    P = np.ascontiguousarray(mesh.points, dtype=np.float64)
    BT = np.ascontiguousarray(mesh.triangles, dtype=np.int64)
    BN = np.ascontiguousarray(mesh.neighbors, dtype=np.int64)
    C = np.zeros(BT.shape, dtype=np.uint8)

    def f(x, y):
        return 0.01 + 0.1 * x + 0.05 * y

    BH = f(P[:, 0], P[:, 1])
    BGT = np.full(len(P), -1, dtype=np.int64)
    BGT[BT.ravel()] = np.repeat(np.arange(len(BT)), 3)
    G = np.zeros((0, 0))
    GP = np.zeros(4)
    call = python_callable(size_at)
    for (hx, hy), (x, y) in [((0.5, 0.2), (0.5, 0.8)), ((0.2, 0.5), (0.8, 0.5)), ((0.5, 0.8), (0.52, 0.15))]:
        hint = int(np.argmin(np.hypot(P[:, 0] - hx, P[:, 1] - hy)))
        d, t = call(G, GP, P, C, BT, BN, BH, BGT, hint, x, y)
        assert d == pytest.approx(f(x, y), rel=1e-12)
        a, b, c = P[BT[t]]
        assert all(topo_orient(p, q, (x, y)) >= 0 for p, q in ((a, b), (b, c), (c, a)))


def topo_orient(p, q, r) -> float:
    return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
