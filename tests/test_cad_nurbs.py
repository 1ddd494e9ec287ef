"""B-spline and Bezier edges evaluated on arrays (``delvor.cad._nurbs``) against OCCT's own evaluation, one
parameter per call (runs in both CAD environments)."""

from __future__ import annotations

import math
from itertools import pairwise

import numpy as np
import pytest

OCP = pytest.importorskip("OCP")

from OCP.BRepAdaptor import BRepAdaptor_Curve
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeEdge
from OCP.GCPnts import GCPnts_AbscissaPoint
from OCP.Geom import Geom_BezierCurve, Geom_BSplineCurve, Geom_Circle, Geom_TrimmedCurve
from OCP.GeomAPI import GeomAPI_Interpolate
from OCP.GeomConvert import GeomConvert
from OCP.gp import gp_Ax1, gp_Ax2, gp_Dir, gp_Pnt, gp_Trsf, gp_Vec
from OCP.TopLoc import TopLoc_Location

from delvor.cad import occ
from delvor.cad._nurbs import Nurbs

try:  # OCP 7
    from OCP.TColgp import TColgp_Array1OfPnt as Array1OfPnt
    from OCP.TColgp import TColgp_HArray1OfPnt as HArray1OfPnt
    from OCP.TColStd import TColStd_Array1OfInteger as Array1OfInteger
    from OCP.TColStd import TColStd_Array1OfReal as Array1OfReal
except ImportError:  # OCP 8 names the collections by their templates
    from OCP.collections import Array1_double as Array1OfReal
    from OCP.collections import Array1_gp_Pnt as Array1OfPnt
    from OCP.collections import Array1_int as Array1OfInteger
    from OCP.collections import HArray1_gp_Pnt as HArray1OfPnt


def _points(pts, cls=Array1OfPnt):
    arr = cls(1, len(pts))
    for i, p in enumerate(pts):
        arr.SetValue(i + 1, gp_Pnt(*p))
    return arr


def _reals(vals, cls=Array1OfReal):
    arr = cls(1, len(vals))
    for i, v in enumerate(vals):
        arr.SetValue(i + 1, v)
    return arr


def interpolated(periodic=False):
    pts = [(0, 0, 0), (1, 0.5, 0), (2, -0.3, 0), (3.5, 0.2, 0), (4, 1.5, 0), (3, 2.5, 0), (1.5, 2, 0)]
    interp = GeomAPI_Interpolate(_points(pts, HArray1OfPnt), periodic, 1e-9)
    interp.Perform()
    return interp.Curve()


def rational_arc():
    circle = Geom_Circle(gp_Ax2(gp_Pnt(1, 2, 0), gp_Dir(0, 0, 1)), 3.0)
    return GeomConvert.CurveToBSplineCurve_s(Geom_TrimmedCurve(circle, 0.3, 2.8))


def kinked():
    """Degree 2 with an interior knot of multiplicity 2: the tangent turns there (C0)."""
    poles = [(0, 0, 0), (1, 1, 0), (2, 0, 0), (3, 1, 0), (4, 0, 0)]
    return Geom_BSplineCurve(_points(poles), _reals([0.0, 1.0, 2.0]), _reals([3, 2, 3], Array1OfInteger), 2)


def bezier():
    return Geom_BezierCurve(_points([(0, 0, 0), (1, 2, 0), (3, 2, 0), (4, -1, 0), (5, 0, 0)]))


def edge_of(curve, moved=False):
    edge = BRepBuilderAPI_MakeEdge(curve).Edge()
    if moved:  # a located edge: the adaptor (and the curve read from it) carries the placement
        trsf = gp_Trsf()
        trsf.SetRotation(gp_Ax1(gp_Pnt(0, 0, 0), gp_Dir(1, 1, 0)), 0.7)
        trsf.SetTranslationPart(gp_Vec(10, -3, 2))
        edge = occ.as_edge(edge.Moved(TopLoc_Location(trsf)))
    return edge


def occt_reference(edge, u):
    adaptor = BRepAdaptor_Curve(edge)
    p, v1, v2 = gp_Pnt(), gp_Vec(), gp_Vec()
    rows = []
    for t in u.tolist():
        adaptor.D2(t, p, v1, v2)
        rows.append(p.Coord() + v1.Coord() + v2.Coord())
    rows = np.array(rows)
    lengths = np.array([GCPnts_AbscissaPoint.Length_s(adaptor, a, b, 1e-12) for a, b in pairwise(u)])
    return rows[:, :3], rows[:, 3:6], rows[:, 6:], lengths, adaptor


CURVES = {
    "interpolated": (interpolated, False),
    "interpolated-moved": (interpolated, True),
    "rational-arc": (rational_arc, False),
    "kinked": (kinked, False),
    "bezier": (bezier, True),
}


@pytest.mark.parametrize("name", sorted(CURVES))
def test_array_evaluation_matches_occt(name):
    make, moved = CURVES[name]
    edge = edge_of(make(), moved)
    curve = occ.Curve(edge)
    assert curve.nurbs is not None
    u = np.linspace(curve.u0, curve.u1, 97)
    p, d1, d2, lengths, adaptor = occt_reference(edge, u)
    size = float(np.abs(p).max())
    q, e1, e2 = curve.derivatives(u)
    assert np.abs(q - p).max() <= 1e-13 * size
    assert np.abs(curve.points(u) - p).max() <= 1e-13 * size
    assert np.abs(e1 - d1).max() <= 1e-12 * np.abs(d1).max()
    assert np.abs(e2 - d2).max() <= 1e-11 * np.abs(d2).max()
    got = curve.interval_lengths(u)
    assert np.abs(got - lengths).max() <= 1e-10 * lengths.sum()
    # parameters at arc lengths: 0, 37 % and all of each interval
    for f in (0.0, 0.37, 1.0):
        ds = f * lengths
        par = curve.parameters_at_lengths(u[:-1], u[1:], ds, u[:-1] + f * np.diff(u))
        back = np.array([GCPnts_AbscissaPoint.Length_s(adaptor, a, b, 1e-12) for a, b in zip(u[:-1], par)])
        assert np.abs(back - ds).max() <= 1e-10 * lengths.sum()


def test_kinked_curve_intervals_across_the_knot_are_cut_there():
    """One quadrature across the C0 knot is off by far more than the tolerance; the interval is cut at the
    knot and measured to it, with no interval left to OCCT."""
    curve = occ.Curve(edge_of(kinked()))
    nurbs = curve.nurbs
    u = np.linspace(0.3, 1.55, 12)  # the knot 1.0 inside the sixth interval
    lengths, bad = nurbs.lengths(u, 1e-10)
    assert not bad.any()
    adaptor = BRepAdaptor_Curve(curve.edge)
    ref = np.array([GCPnts_AbscissaPoint.Length_s(adaptor, a, b, 1e-13) for a, b in pairwise(u)])
    assert np.abs(lengths - ref).max() <= 1e-12 * ref.sum()
    k = int(np.searchsorted(u, 1.0)) - 1
    assert u[k] < 1.0 < u[k + 1]
    x, w = np.polynomial.legendre.leggauss(5)  # one 5-point rule over the whole interval
    h = u[k + 1] - u[k]
    _, d1, _ = curve.derivatives(u[k] + 0.5 * h * (x + 1.0))
    single = 0.5 * h * float(w @ np.linalg.norm(d1, axis=1))
    assert abs(single - ref[k]) > 1e-6 * ref[k]
    # a parameter wanted inside an interval across the knot is left to OCCT (reported, not guessed)
    _, todo = nurbs.parameters_at(u[k : k + 1], u[k + 1 : k + 2], 0.5 * ref[k : k + 1], u[k : k + 1])
    assert todo[0]


def test_periodic_curves_stay_with_occt():
    edge = edge_of(interpolated(periodic=True))
    curve = occ.Curve(edge)
    assert curve.kind == "bspline" and curve.nurbs is None
    u = np.linspace(curve.u0, curve.u1, 9)
    p, _, _, lengths, _ = occt_reference(edge, u)
    assert np.abs(curve.points(u) - p).max() <= 1e-12
    assert np.allclose(curve.interval_lengths(u), lengths, rtol=1e-9)


def test_circle_points_match_occt_on_a_located_edge():
    circle = Geom_Circle(gp_Ax2(gp_Pnt(1, 2, 3), gp_Dir(0.2, 0.3, 1)), 2.5)
    edge = edge_of(Geom_TrimmedCurve(circle, 0.4, 5.0), moved=True)
    curve = occ.Curve(edge)
    assert curve.kind == "circle"
    u = np.linspace(curve.u0, curve.u1, 33)
    p, *_ = occt_reference(edge, u)
    assert np.abs(curve.points(u) - p).max() <= 1e-13 * np.abs(p).max()


def test_degree_above_the_polynomial_pieces_uses_the_basis_functions():
    """A degree-12 Bezier (one span) is evaluated by A2.3 at every point, not in the power basis."""
    rng = np.random.default_rng(3)
    poles = np.column_stack([np.linspace(0, 12, 13), rng.uniform(-1, 1, 13), np.zeros(13)])
    edge = edge_of(Geom_BezierCurve(_points(poles.tolist())))
    curve = occ.Curve(edge)
    assert curve.nurbs is not None and curve.nurbs.degree == 12 > Nurbs.PIECES_MAX_DEGREE
    u = np.linspace(curve.u0, curve.u1, 41)
    p, d1, _, lengths, _ = occt_reference(edge, u)
    q, e1, _ = curve.derivatives(u)
    assert np.abs(q - p).max() <= 1e-12 * np.abs(p).max()
    assert np.abs(e1 - d1).max() <= 1e-11 * np.abs(d1).max()
    assert np.allclose(curve.interval_lengths(u), lengths, rtol=1e-9)
    assert math.isclose(curve.interval_lengths(u).sum(), lengths.sum(), rel_tol=1e-10)
