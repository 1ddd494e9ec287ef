"""The compiled, all-at-once forms of the CAD glue give what the per-edge / per-face numpy forms give."""

from __future__ import annotations

import functools
import math
import pickle

import numpy as np
import pytest

pytest.importorskip("OCP")

from OCP.BRepAlgoAPI import BRepAlgoAPI_Cut
from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox, BRepPrimAPI_MakeCylinder
from OCP.gp import gp_Ax2, gp_Dir, gp_Pnt

from delvor.cad import _sizing, occ
from delvor.cad.edges import EdgeSampling, SizingOptions, curvature_size, edge_geometry, fine_grid
from delvor.cad.faces import apply_feature_limits, face_loops, feature_limits
from delvor.surface import LazyShapes


def _plate_with_holes():
    """A 40 x 30 x 4 plate with two holes, one close to an edge (narrow wall: feature limits)."""
    shape = BRepPrimAPI_MakeBox(40.0, 30.0, 4.0).Shape()
    for x, y, r in ((10.0, 15.0, 4.0), (33.0, 15.0, 5.5)):
        cyl = BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(x, y, -1.0), gp_Dir(0, 0, 1)), r, 6.0).Shape()
        shape = BRepAlgoAPI_Cut(shape, cyl).Shape()
    return shape


def _pipeline(shape, opts):
    maps = occ.ShapeMaps(shape)
    planar = [i for i, f in enumerate(maps.faces) if occ.surface_type(f) == "plane"]
    used = sorted({e for f in planar for e in maps.face_edges(f) if not occ.is_degenerated(maps.edges[e])})
    vxyz = np.array([occ.vertex_point(v) for v in maps.vertices])
    geoms = {}
    for e in used:
        v0, v1 = (int(x) for x in maps.edge_vertices[e])
        geoms[e] = edge_geometry(e, maps.edges[e], v0, v1, vxyz[v0], vxyz[v1])
    vertex_of = np.arange(len(maps.vertices))
    loops = [face_loops(f, maps.faces[f], maps, vertex_of, set()) for f in planar]
    targets = {e: opts.size for e in geoms}
    return geoms, vertex_of, loops, targets


@pytest.mark.parametrize("curvature", [15.0, {"deviation": 0.05}, {"angle": 10.0, "deviation": 0.2}, None])
def test_fine_grids_and_raw_sizes_are_the_per_edge_ones(curvature):
    opts = SizingOptions.make(2.0, curvature=curvature)
    geoms, _, _, targets = _pipeline(_plate_with_holes(), opts)
    sampling = EdgeSampling(geoms, targets, opts)
    assert any(g.kind == "circle" for g in geoms.values())
    for e, g in geoms.items():
        grid = fine_grid(g, opts)
        assert np.array_equal(sampling.grid[e], grid)
        raw = np.full(len(grid), targets[e]) if g.kind == "line" else np.minimum(
            targets[e], curvature_size(g, grid, opts)
        )
        assert np.array_equal(sampling.h[e], raw)


def test_feature_limits_of_all_faces_are_those_face_by_face():
    opts = SizingOptions.make(2.0)
    geoms, vertex_of, loops, targets = _pipeline(_plate_with_holes(), opts)
    ref = EdgeSampling(geoms, targets, opts)
    lowered = 0
    for fl in loops:
        reach = max(targets[e] for lp in fl.loops for e, _ in lp)
        for e, lim in feature_limits(fl, geoms, ref, vertex_of, opts, reach).items():
            lowered += int(np.any(lim < ref.h[e]))
            ref.limit(e, lim)
    assert lowered > 0  # the wall next to the second hole is narrow
    got = EdgeSampling(geoms, targets, opts)
    apply_feature_limits(loops, geoms, got, vertex_of, opts, targets)
    assert np.array_equal(got.raw, ref.raw)


def test_loop_node_sizes_are_the_numpy_expression():
    rng = np.random.default_rng(3)
    loops = [rng.normal(size=(n, 2)) for n in (3, 17, 5)]
    xy = np.concatenate(loops)
    off = np.array([0, 3, 20, 25], dtype=np.int64)
    got = np.empty(len(xy))
    _sizing.loop_node_sizes(xy, off, got)
    ref = []
    for p in loops:
        seg = np.hypot(*(np.concatenate((p[1:], p[:1])) - p).T)
        ref.append(0.5 * (seg + np.concatenate((seg[-1:], seg[:-1]))))
    assert np.array_equal(got, np.concatenate(ref))


def test_lazy_shapes_wrap_each_value_once_and_behave_as_a_dict():
    calls = []

    def wrap(v):
        calls.append(v)
        return ("wrapped", v)

    d = LazyShapes({1: "a", 2: "b", 3: "c"}, wrap)
    assert len(d) == 3 and 2 in d and list(d) == [1, 2, 3]
    assert calls == []
    assert d[2] == ("wrapped", "b") and d[2] is d[2] and calls == ["b"]
    assert d.get(1) == ("wrapped", "a") and d.get(9, "x") == "x"
    assert dict(d) == {1: ("wrapped", "a"), 2: ("wrapped", "b"), 3: ("wrapped", "c")}
    assert sorted(calls) == ["a", "b", "c"]
    e = LazyShapes({1: "a"}, wrap)
    assert list(e.values()) == [("wrapped", "a")] and e == {1: ("wrapped", "a")}
    f = LazyShapes({1: "a", 2: "b"}, wrap)
    f[2] = "mine"
    assert f[2] == "mine" and f[1] == ("wrapped", "a")
    g = pickle.loads(pickle.dumps(LazyShapes({1: "z"}, wrap)))
    assert type(g) is dict and g == {1: ("wrapped", "z")}
    assert {**LazyShapes({1: "q"}, wrap)} == {1: ("wrapped", "q")}


def test_plate_features_change_sizes_smoothly():
    # the narrow wall next to the large hole gets smaller boundary sizes than the free edges
    opts = SizingOptions.make(2.0)
    geoms, vertex_of, loops, targets = _pipeline(_plate_with_holes(), opts)
    sampling = EdgeSampling(geoms, targets, opts)
    apply_feature_limits(loops, geoms, sampling, vertex_of, opts, targets)
    assert math.isfinite(sampling.raw.min()) and sampling.raw.min() < opts.size


def test_a_face_whose_boundary_sizes_are_within_one_grading_step_gets_its_size_throughout():
    """Boundary segments a little shorter than the face's size (an edge of length L gets ceil(L / h)
    segments) would each lower the size next to them by less than one grading step; such a face is meshed
    at its size, uniformly (the kernel's constant-size path, no field). Shorter ones keep the graded field."""
    from delvor.cad.parallel import FaceTask, mesh_face_task

    alpha = math.log(1.25)

    def square(n):  # a 10 x 10 square, n segments a side
        t = np.linspace(0.0, 10.0, n + 1)[:-1]
        z, f = np.zeros_like(t), np.full_like(t, 10.0)
        return np.concatenate([np.c_[t, z], np.c_[f, t], np.c_[10.0 - t, f], np.c_[z, 10.0 - t]])

    for n, kind in ((9, "uniform"), (11, "uniform"), (13, "callable")):  # 10 / n: 1.11, 0.91 and 0.77
        loop = square(n)
        h_b = np.full(len(loop), min(10.0 / n, 1.0))
        out = mesh_face_task(FaceTask(0, (loop,), h_b, 1.0, alpha, 0.05, {}, (0.0, 0.0, 0.0)))
        assert out["info"]["size_kind"] == kind
        if kind == "uniform":
            assert np.all(out["node_size"] == 1.0)
        else:  # graded up from the boundary
            assert out["node_size"].min() == pytest.approx(10.0 / n) and out["node_size"].max() == 1.0
        tri = out["triangles"]
        edges = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
        length = np.linalg.norm(out["points"][edges[:, 0]] - out["points"][edges[:, 1]], axis=1)
        assert 0.8 < np.median(length) < 1.1


def _looked_at(edge, verts, close):
    """Which polylines each one compares with in :func:`delvor.cad._sizing.feature_distances`: another one,
    close, of another edge, with no vertex in common."""
    ends = verts[:, None, :, None]
    shared = ((ends >= 0) & (ends == verts[None, :, None, :])).any(axis=(2, 3))
    looks = close & (edge[:, None] != edge[None, :]) & ~shared
    np.fill_diagonal(looks, False)
    return looks


def _feature_oracle(p, nrm, off, edge, verts, close, radius):
    """:func:`delvor.cad._sizing.feature_distances` in numpy, every pair of points at once."""
    m = len(off) - 1
    owner = np.repeat(np.arange(m), np.diff(off))
    looks = _looked_at(edge, verts, close)
    dx = p[None, :, 0] - p[:, None, 0]  # [a, b]: from a to b
    dy = p[None, :, 1] - p[:, None, 1]
    dist = np.hypot(dx, dy)
    ok = looks[owner[:, None], owner[None, :]]
    ok &= dx * nrm[:, None, 0] + dy * nrm[:, None, 1] >= 0.5 * dist
    ok &= -dx * nrm[None, :, 0] + -dy * nrm[None, :, 1] >= 0.0
    ok &= dist < radius
    return np.where(ok, dist, np.inf).min(axis=1)


def _ring_and_holes(rng, n_holes, n_outer):
    """Polylines of a disc's rim (four quarter arcs, outward normals turned in) and small circular holes
    near it, sampled as the feature pass samples edges: ``p``, ``nrm``, ``off``, ``edge``, ``verts``."""
    pts, nrms, off, edge, verts = [], [], [0], [], []
    t = np.linspace(0.0, 2.0 * np.pi, 4 * n_outer + 1)
    for q in range(4):
        s = t[q * n_outer : (q + 1) * n_outer + 1]
        pts.append(np.c_[10 * np.cos(s), 10 * np.sin(s)])
        nrms.append(-np.c_[np.cos(s), np.sin(s)])
        verts.append((q, (q + 1) % 4))
    for k in range(n_holes):
        ang = 2 * np.pi * k / n_holes + rng.uniform(0, 0.1)
        c = (10 - rng.uniform(1.2, 2.5)) * np.array([np.cos(ang), np.sin(ang)])
        r = rng.uniform(0.4, 1.0)
        s = np.linspace(0.0, 2.0 * np.pi, int(rng.integers(20, 60)))
        pts.append(c + r * np.c_[np.cos(s), np.sin(s)])
        nrms.append(np.c_[np.cos(s), np.sin(s)])  # the face is outside the hole
        verts.append((4 + k, 4 + k))
    for q in pts:
        off.append(off[-1] + len(q))
    edge = np.arange(len(pts), dtype=np.int64)
    return (np.concatenate(pts), np.concatenate(nrms), np.array(off, dtype=np.int64), edge,
            np.array(verts, dtype=np.int64))


@functools.cache
def _feature_searches():
    """The two searches of :func:`delvor.cad._sizing.feature_distances`, callable from Python (compiled
    once)."""
    from delvor.kernel._jit import python_callable

    pairs = python_callable(_sizing._feature_distances_pairs)
    return pairs, python_callable(_sizing._feature_distances_cells)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_feature_distances_by_cells_are_those_of_every_pair(seed):
    """A rim around holes: every hole's box is inside the rim's, so the pairs to compare hold far more point
    pairs than there are points and the points are sorted into cells at least the radius wide; the
    distances are those of the search over every pair, to the bit, and of a plain oracle (only those below
    the radius)."""
    pairs_search, cells_search = _feature_searches()
    rng = np.random.default_rng(seed)
    p, nrm, off, edge, verts = _ring_and_holes(rng, n_holes=8, n_outer=400)
    m = len(off) - 1
    close = np.ones((m, m), dtype=np.bool_)
    allowed = _looked_at(edge, verts, close)
    for radius in (0.9, 2.0, 3.5):
        pairs = sum(
            (off[i + 1] - off[i]) * (off[j + 1] - off[j]) for i in range(m) for j in range(m) if i != j
        )
        assert pairs > _sizing._GRID_PAIRS_PER_POINT * len(p)  # the cells are used
        got = np.full(len(p), np.inf)
        _sizing.feature_distances(p, nrm, off, edge, verts, close, radius, 1.0, got)
        ref = np.full(len(p), np.inf)
        pairs_search(p, nrm, off, allowed, radius, ref)
        assert np.array_equal(got, ref)
        half = np.full(len(p), np.inf)  # a feature factor below 1 widens the search by its inverse
        _sizing.feature_distances(p, nrm, off, edge, verts, close, radius / 2, 0.5, half)
        assert np.array_equal(half, got)
        oracle = _feature_oracle(p, nrm, off, edge, verts, close, radius)  # numpy's hypot: the last bit apart
        assert np.array_equal(np.isfinite(got), np.isfinite(oracle))
        assert np.allclose(got[np.isfinite(got)], oracle[np.isfinite(oracle)], rtol=1e-15, atol=0.0)
        assert np.isfinite(got).sum() > 50 and (got[np.isfinite(got)] < radius).all()
        # a point's own rim and the quarter arcs sharing its vertices never count
        cells = np.full(len(p), np.inf)
        cells_search(p, nrm, off, allowed, radius, cells)
        assert np.array_equal(cells, got)


def _graded_pieces(seed: int):
    """Edges of random lengths, grids and sizes (a fine grid each, sizes 0.05 to 2), flat with offsets."""
    rng = np.random.default_rng(seed)
    s_all, h_all, off = [], [], [0]
    for _ in range(12):
        n = int(rng.integers(2, 400))
        s = np.sort(rng.uniform(0.0, rng.uniform(0.1, 50.0), n))
        s[0] = 0.0
        s = np.unique(s)
        h = np.exp(rng.uniform(np.log(0.05), np.log(2.0), len(s)))
        s_all.append(s)
        h_all.append(h)
        off.append(off[-1] + len(s))
    return np.concatenate(s_all), np.concatenate(h_all), np.array(off, dtype=np.int64), s_all, h_all


@pytest.mark.parametrize("seed", range(4))
def test_the_nodes_of_all_edges_at_once_are_place_nodes_of_each(seed):
    from delvor.cad.edges import place_nodes
    from delvor.kernel._jit import python_callable

    s, h, off, s_each, h_each = _graded_pieces(seed)
    n_min = np.array([1, 3] * 6, dtype=np.int64)
    start, nodes = _sizing.place_pieces(s, h, off, n_min)
    for k in range(len(s_each)):
        want = place_nodes(s_each[k], h_each[k], int(n_min[k]))
        assert np.array_equal(nodes[start[k] : start[k + 1]], want)
    # every half size: the nodes place_nodes gives for h / 2 (to rounding: the walk interpolates on its own)
    begin, qs, qh = python_callable(_sizing.half_size_sources)(s, h, off)
    for k in range(len(s_each)):
        want = place_nodes(s_each[k], h_each[k] / 2)
        got = qs[begin[k] : begin[k + 1]]
        assert len(got) == len(want) and np.allclose(got, want, rtol=0, atol=1e-9 * s_each[k][-1])
        assert np.allclose(qh[begin[k] : begin[k + 1]], np.interp(got, s_each[k], h_each[k]), rtol=1e-12)


@pytest.mark.parametrize("seed", range(3))
def test_finishing_again_after_a_few_limits_is_finishing_afresh(seed):
    """``refinish`` (only the limited edges graded again, the sizes recomputed where they or their vertices
    changed) gives the sizes, vertex sizes and moved edges of a whole ``finish``."""
    rng = np.random.default_rng(seed)
    opts = SizingOptions.make(2.0)
    geoms, vertex_of, _, targets = _pipeline(_plate_with_holes(), opts)
    a, b = EdgeSampling(geoms, targets, opts), EdgeSampling(geoms, targets, opts)
    a.finish(vertex_of)
    b.finish(vertex_of)
    edges = sorted(geoms)
    vertices_moved = 0
    for _ in range(4):
        sizes_at_vertices = dict(a.vertex_size)
        changed = {int(e) for e in rng.choice(edges, size=3, replace=False)}
        for e in changed:  # a dip somewhere along the edge, deep enough to reach its vertices at times
            grid = a.grid[e]
            at = rng.uniform(0.0, grid[-1])
            lim = rng.uniform(0.1, 1.0) + 0.05 * np.abs(grid - at)
            a.limit(e, lim)
            b.limit(e, lim)
        before = a.sizes.copy()
        a.finish(vertex_of)
        want = a.edges_where(a.sizes < before * (1.0 - 1e-3))
        got = b.refinish(changed)
        assert np.array_equal(a.sizes, b.sizes) and a.vertex_size == b.vertex_size
        assert got == want and want
        vertices_moved += a.vertex_size != sizes_at_vertices
    assert vertices_moved  # the edges ending at a vertex whose size changed were recomputed too


def _cross_face_one(fl, sampling, opts):
    """One face's pass across it, face by face from the compiled pieces: its edges' sizes, the sources
    every half size, put on the edges' chords in its frame, the exact cone envelope there at least the
    smallest size; ``{edge: limit on its grid}`` where that is lower than the size by more than 1e-3."""
    from delvor.kernel._jit import python_callable

    edges = sorted({e for lp in fl.loops for e, _ in lp})
    index, off = sampling.pieces(edges)
    h = sampling.sizes[index]
    if not len(h) or h.min() >= h.max() * (1.0 - 1e-3):
        return {}
    start, qs, qh = python_callable(_sizing.half_size_sources)(sampling.s[index], h, off)
    gi, goff = sampling.pieces(edges, geometric=True)
    qxy = np.empty((len(qs), 2))
    _sizing.interp_pieces(qs, start, sampling.gs[gi], fl.frame.to_2d(sampling.gxyz[gi]), goff, qxy)
    env = np.maximum(_sizing.cone_envelope(qxy[:, 0].copy(), qxy[:, 1].copy(), qh, opts.alpha), opts.min_size)
    out = {}
    for k, e in enumerate(edges):
        a, b = start[k], start[k + 1]
        if (env[a:b] < qh[a:b] * (1.0 - 1e-3)).any():
            out[e] = np.interp(sampling.grid[e], qs[a:b], env[a:b])
    return out


def test_the_pass_across_all_faces_at_once_is_the_pass_face_by_face():
    from delvor.cad.faces import CrossFace

    opts = SizingOptions.make(2.0)
    geoms, vertex_of, loops, targets = _pipeline(_plate_with_holes(), opts)
    sampling = EdgeSampling(geoms, targets, opts)
    apply_feature_limits(loops, geoms, sampling, vertex_of, opts, targets)
    sampling.finish(vertex_of)
    cross = CrossFace(loops, sampling)
    for faces in (list(range(len(loops))), [3, 0], []):
        got = cross.limits(faces, sampling, opts)
        want = [(f, e, lim) for f in faces for e, lim in _cross_face_one(loops[f], sampling, opts).items()]
        assert [(f, e) for f, e, _ in got] == [(f, e) for f, e, _ in want]
        assert all(np.array_equal(a[2], b[2]) for a, b in zip(got, want))
        if len(faces) == len(loops):
            assert len(got) >= 2  # the walls beside the holes lower the plate's long edges
