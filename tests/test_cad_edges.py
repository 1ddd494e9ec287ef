"""Edge sizing and sampling, and the face size field, checked against slow obvious references."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("OCP")

from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeEdge
from OCP.GC import GC_MakeArcOfCircle
from OCP.gp import gp_Pnt

from delvor import InvalidSize
from delvor.cad import occ
from delvor.cad._field import ConeField
from delvor.cad.edges import SizingOptions, edge_geometry, grade, place_nodes


def grade_reference(s, h, alpha):
    return np.array([np.min(h + alpha * np.abs(si - s)) for si in s])


@pytest.mark.parametrize("seed", range(5))
def test_grade_is_the_largest_lipschitz_minorant(seed):
    rng = np.random.default_rng(seed)
    s = np.sort(np.concatenate([[0.0], rng.uniform(0, 50, 300), [50.0]]))
    h = rng.uniform(0.1, 5, len(s))
    g = grade(s, h, 0.2)
    assert np.allclose(g, grade_reference(s, h, 0.2))
    assert np.all(g <= h + 1e-12)
    slope = np.abs(np.diff(g)) / np.maximum(np.diff(s), 1e-300)
    assert np.all(slope[np.diff(s) > 1e-9] <= 0.2 + 1e-9)


def test_place_nodes_is_symmetric_and_respects_grading():
    s = np.linspace(0, 30, 3001)
    alpha = math.log(1.3)
    h = grade(s, np.where(np.abs(s - 7) < 0.5, 0.2, 4.0), alpha)
    nodes = place_nodes(s, h)
    seg = np.diff(nodes)
    assert nodes[0] == 0 and nodes[-1] == 30
    assert np.all(seg <= np.interp(0.5 * (nodes[1:] + nodes[:-1]), s, h) * 1.05)
    r = seg[1:] / seg[:-1]
    assert np.all((r <= 1.3 * 1.01) & (r >= 1 / (1.3 * 1.01)))
    # the mirrored size gives the mirrored nodes: orientation independence
    back = place_nodes(s, h[::-1].copy())
    assert np.allclose(30 - back[::-1], nodes, atol=1e-9)


def test_place_nodes_count():
    s = np.linspace(0, 10, 11)
    assert len(place_nodes(s, np.full(11, 2.0))) - 1 == 5
    assert len(place_nodes(s, np.full(11, 2.1))) - 1 == 5  # ceil(4.76)
    assert len(place_nodes(s, np.full(11, 20.0), n_min=3)) - 1 == 3


def test_sizing_options_validation():
    o = SizingOptions.make(2.0)
    assert o.min_size == pytest.approx(0.1) and o.angle == pytest.approx(math.radians(15))
    assert SizingOptions.make(2.0, curvature=None).angle is None
    d = SizingOptions.make(2.0, curvature={"deviation": 0.01, "angle": 10})
    assert d.deviation == 0.01 and d.angle == pytest.approx(math.radians(10))
    for bad in (
        dict(size=0),
        dict(size="x"),
        dict(size=1, grading=0.9),
        dict(size=1, min_size=3),
        dict(size=1, curvature={"foo": 1}),
        dict(size=1, curvature=-5),
    ):
        with pytest.raises(InvalidSize):
            SizingOptions.make(**bad)


def test_arc_geometry_and_curvature():
    arc = GC_MakeArcOfCircle(gp_Pnt(5, 0, 0), gp_Pnt(0, 5, 0), gp_Pnt(-5, 0, 0)).Value()
    edge = BRepBuilderAPI_MakeEdge(arc).Edge()
    v0, v1 = np.array([5.0, 0, 0]), np.array([-5.0, 0, 0])
    g = edge_geometry(0, edge, 0, 1, v0, v1)
    assert g.kind == "circle"
    assert g.length == pytest.approx(5 * math.pi)
    assert g.turning == pytest.approx(math.pi)
    assert np.allclose(g.kappa, 0.2)
    p = g.points_at(np.linspace(0, g.length, 7))
    assert np.allclose(np.linalg.norm(p, axis=1), 5.0)
    assert np.allclose(p[[0, -1]], [v0, v1])


def test_spline_arc_length_positions():
    from OCP.GeomAPI import GeomAPI_PointsToBSpline

    try:  # OCP 7
        from OCP.TColgp import TColgp_Array1OfPnt as Array1OfPnt
    except ImportError:  # OCP 8
        from OCP.collections import Array1_gp_Pnt as Array1OfPnt

    pts = Array1OfPnt(1, 5)
    for i, (x, y) in enumerate([(0, 0), (3, 2), (6, -1), (9, 3), (12, 0)], start=1):
        pts.SetValue(i, gp_Pnt(x, y, 0))
    curve = GeomAPI_PointsToBSpline(pts).Curve()
    edge = BRepBuilderAPI_MakeEdge(curve).Edge()
    a = occ.Curve(edge)
    v0 = a.points(np.array([a.u0]))[0]
    v1 = a.points(np.array([a.u1]))[0]
    g = edge_geometry(0, edge, 0, 1, v0, v1)
    assert g.kind == "bspline"
    assert g.length == pytest.approx(a.length(), rel=1e-9)
    s = np.linspace(0, g.length, 9)
    p = g.points_at(s)
    # equal arc-length steps: each piece of curve between two points is 1/8 of the length
    u = [a.parameter_at_length(si, a.u0) for si in s]
    assert np.allclose([a.length(u[i], u[i + 1]) for i in range(8)], g.length / 8, rtol=1e-6)
    assert np.allclose(p, a.points(np.array(u)), atol=1e-9)


@pytest.mark.parametrize("seed", range(3))
def test_cone_field_equals_the_brute_force_envelope(seed):
    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(0, 2 * np.pi, 300))
    b = np.c_[40 * np.cos(t), 25 * np.sin(t)]
    h = rng.uniform(0.1, 3.0, len(b))
    f = ConeField(b, h, 2.5, math.log(1.25), 0.05)
    q = rng.uniform([-40, -25], [40, 25], (20000, 2))
    got = f(q[:, 0], q[:, 1])
    ref = f.exact(q[:, 0], q[:, 1])
    assert np.all(got >= ref - 1e-12)  # never below the envelope
    assert np.mean(np.isclose(got, ref, rtol=1e-12)) > 0.999
    assert np.max(got - ref) < 0.05 * 2.5
    # shapes are kept
    assert f(q[:6, 0].reshape(2, 3), q[:6, 1].reshape(2, 3)).shape == (2, 3)


def test_cone_field_without_small_boundary_sizes_is_the_target():
    b = np.array([[0.0, 0], [1, 0], [1, 1], [0, 1]])
    f = ConeField(b, np.full(4, 3.0), 2.0, 0.2, 0.1)
    assert np.all(f(np.array([0.5, 2.0]), np.array([0.5, 0.0])) == 2.0)


@pytest.mark.parametrize("seed", range(3))
def test_cone_envelope_equals_the_brute_force_envelope(seed):
    from delvor.cad import _sizing

    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(0, 2 * np.pi, 2000))
    x, y = 40 * np.cos(t), 25 * np.sin(t)
    h = rng.uniform(0.1, 3.0, len(t))
    alpha = math.log(1.25)
    ref = (h[None] + alpha * np.sqrt((x[:, None] - x[None]) ** 2 + (y[:, None] - y[None]) ** 2)).min(axis=1)
    assert np.array_equal(_sizing.cone_envelope(x, y, h, alpha), ref)


def test_flat_edge_loops_match_the_numpy_expressions():
    from delvor.cad import _sizing

    rng = np.random.default_rng(7)
    pieces = [
        np.sort(np.concatenate([[0.0], rng.uniform(0, L, n), [L]]))
        for L, n in ((5.0, 30), (12.0, 7), (1.0, 1))
    ]
    off = np.concatenate([[0], np.cumsum([len(p) for p in pieces])]).astype(np.int64)
    s = np.concatenate(pieces)
    h = rng.uniform(0.05, 3.0, len(s))
    out = np.empty_like(s)
    _sizing.grade_edges(s, h, off, 0.2, 0.1, out)
    assert np.array_equal(
        out, np.concatenate([grade(p, np.maximum(h[a:b], 0.1), 0.2) for p, a, b in zip(pieces, off, off[1:])])
    )
    # interpolation on each piece, as np.interp does it
    x = [np.sort(rng.uniform(0, p[-1], 50)) for p in pieces]
    fp = rng.normal(size=(len(s), 3))
    got = np.empty((150, 3))
    _sizing.interp_pieces(np.concatenate(x), np.arange(0, 151, 50), s, fp, off, got)
    ref = np.concatenate(
        [
            np.stack([np.interp(xi, p, fp[a:b, c]) for c in range(3)], axis=1)
            for xi, p, a, b in zip(x, pieces, off, off[1:])
        ]
    )
    assert np.array_equal(got, ref)


def test_cone_field_is_sampled_at_the_resolution_of_its_smallest_size():
    from delvor.sizing import make_size_field

    b = np.array([[0.0, 0], [10, 0], [10, 5], [0, 5]])
    f = ConeField(b, np.full(4, 1.0), 2.0, 0.2, 0.1)
    assert f.grid_cells == math.ceil(10 / (ConeField.GRID_STEP * 1.0))
    sf = make_size_field(f, (0.0, 0.0, 10.0, 5.0))
    assert sf.G.shape == (f.grid_cells // 2 + 1, f.grid_cells)
    # a plain callable keeps the 256-point grid; the kernel never samples more finely than that
    assert make_size_field(lambda x, y: f(x, y), (0.0, 0.0, 10.0, 5.0)).G.shape == (129, 256)
    fine = ConeField(b, np.full(4, 1e-3), 2.0, 0.2, 1e-3)
    assert make_size_field(fine, (0.0, 0.0, 10.0, 5.0)).G.shape == (129, 256)


def test_cone_field_on_a_grid_is_the_envelope_at_the_grids_points():
    """Propagated over the sampling grid itself (uniform) or queried point by point (any other grid):
    never below the exact envelope, equal to it at nearly every node."""
    rng = np.random.default_rng(5)
    t = np.sort(rng.uniform(0, 2 * np.pi, 200))
    b = np.c_[30 * np.cos(t), 12 * np.sin(t)]
    f = ConeField(b, rng.uniform(0.2, 3.0, len(b)), 2.5, math.log(1.25), 0.05)
    uniform = (np.linspace(-30, 30, 177), np.linspace(-12, 12, 71))
    uneven = (np.sort(rng.uniform(-30, 30, 177)), np.sort(rng.uniform(-12, 12, 71)))
    for xs, ys in (uniform, uneven):
        X, Y = np.meshgrid(xs, ys)
        got = f.on_grid(xs, ys)
        ref = np.minimum(f.exact(X.ravel(), Y.ravel()).reshape(got.shape), 2.5)
        assert got.shape == (71, 177)
        assert np.all(got >= ref - 1e-12)
        assert np.mean(np.isclose(got, ref, rtol=1e-12)) > 0.995
        assert np.max(got / ref) < 1.05
    assert np.array_equal(f.on_grid(*uneven), f(*np.meshgrid(*uneven)))
    flat = ConeField(b, np.full(len(b), 3.0), 2.5, 0.2, 0.05)  # no boundary size below the target
    assert np.array_equal(flat.on_grid(*uniform), np.full((71, 177), 2.5))


def _one_raster_sweep(lab, val, bx, by, bh, alpha, x0, y0, dx, dy, nx, ny):
    """A forward and a backward pass of the cone propagation, written plainly (every neighbour swept
    before a node offered, then the row in reverse); whether any label changed."""
    changed = False

    def offer(j, i, s):
        nonlocal changed
        if s < 0:
            return
        x, y = x0 + i * dx, y0 + j * dy  # the kernel's operations, so that equal cones compare equal
        v = bh[s] + alpha * math.sqrt((x - bx[s]) ** 2 + (y - by[s]) ** 2)
        if v < val[j, i]:
            val[j, i], lab[j, i] = v, s
            changed = True

    for sgn in (1, -1):
        for j in range(ny) if sgn == 1 else range(ny - 1, -1, -1):
            for i in range(nx) if sgn == 1 else range(nx - 1, -1, -1):
                if 0 <= i - sgn < nx:
                    offer(j, i, lab[j, i - sgn])
                if 0 <= j - sgn < ny:
                    for di in (-sgn, 0, sgn):
                        if 0 <= i + di < nx:
                            offer(j, i, lab[j - sgn, i + di])
            for i in range(nx - 2, -1, -1) if sgn == 1 else range(1, nx):
                offer(j, i, lab[j, i + sgn])
    return changed


def test_cone_propagation_stops_at_labels_that_a_whole_further_sweep_leaves_unchanged():
    """The raster sweeps stop after the first pass (other than the very first) that changes nothing; the
    labels must then be those of the rule "sweep until a whole sweep changes nothing": one more forward and
    backward sweep over them (written plainly here) changes no label."""
    from delvor.cad import _field

    rng = np.random.default_rng(11)
    for n, nx, ny in ((60, 90, 40), (40, 64, 64), (7, 30, 5)):
        t = np.sort(rng.uniform(0, 2 * np.pi, n))
        bx, by = np.ascontiguousarray(30 * np.cos(t)), np.ascontiguousarray(12 * np.sin(t) + rng.normal(0, 2, n))
        bh = rng.uniform(0.2, 3.0, n)
        x0, y0, dx, dy = -31.0, -19.0, 62.0 / (nx - 1), 38.0 / (ny - 1)
        lab, val = _field._propagate(bx, by, bh, 0.22, x0, y0, dx, dy, nx, ny, 2.5)
        lab2, val2 = lab.copy(), val.copy()
        assert not _one_raster_sweep(lab2, val2, bx, by, bh, 0.22, x0, y0, dx, dy, nx, ny)
        assert (lab >= 0).mean() > 0.2
