"""The OCP compatibility layer: everything delvor asks of OpenCASCADE goes through here.

OCP 7.9 (CadQuery 2.8) and OCP 8 (build123d 0.13) spell a few things differently:

- indexed map of shapes: OCP 7.9 ``TopTools.TopTools_IndexedMapOfShape``, OCP 8
  ``collections.IndexedMap_TopoDS_Shape_TopTools_ShapeMapHasher``;
- indexed map shape -> list of shapes: OCP 7.9 ``TopTools.TopTools_IndexedDataMapOfShapeListOfShape``, OCP 8
  ``collections.IndexedDataMap_TopoDS_Shape_List_TopoDS_Shape_TopTools_ShapeMapHasher``;
- downcasts: OCP 7.9 ``TopoDS.Face_s(shape)`` (``Edge_s``, ``Wire_s``, ...), OCP 8 ``TopoDS.Face(shape)``;
- iterating an OCP list from Python is slow in both (about a millisecond a list): use ``First`` / ``Last``;
- ``GCPnts_AbscissaPoint`` without a tolerance integrates with a fixed Gauss rule (tenths of a percent off
  on ordinary B-splines): always pass one.

Everything else used here (``TopExp.MapShapes_s``, ``BRepAdaptor_*``, ``GCPnts_AbscissaPoint``,
``BRepTools``, ``STEPControl_Reader``) is spelled the same in both.

Indices: OCCT numbers the shapes of a map from 1; delvor's ids are those numbers minus one, so face ``i`` of a
:class:`delvor.SurfaceMesh` is ``MapShapes(shape, TopAbs_FACE).FindKey(i + 1)``.
"""

from __future__ import annotations

import functools
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import CADError, CADFileError, InvalidInput

try:  # the import itself is the availability check of the CAD layer
    from OCP.BRep import BRep_Builder, BRep_Tool
    from OCP.BRepAdaptor import BRepAdaptor_Curve, BRepAdaptor_Surface
    from OCP.BRepTools import BRepTools, BRepTools_WireExplorer
    from OCP.GCPnts import GCPnts_AbscissaPoint
    from OCP.GeomAbs import GeomAbs_CurveType, GeomAbs_SurfaceType
    from OCP.gp import gp_Pnt, gp_Vec
    from OCP.TopAbs import (
        TopAbs_COMPOUND,
        TopAbs_EDGE,
        TopAbs_FACE,
        TopAbs_FORWARD,
        TopAbs_REVERSED,
        TopAbs_SHELL,
        TopAbs_SOLID,
        TopAbs_VERTEX,
        TopAbs_WIRE,
    )
    from OCP.TopExp import TopExp, TopExp_Explorer
    from OCP.TopoDS import TopoDS, TopoDS_Compound, TopoDS_Shape
except ImportError as exc:  # pragma: no cover - exercised only without OCP
    raise ImportError(
        "delvor.mesh needs OCP (OpenCASCADE for Python): install build123d (pip install 'delvor[build123d]') "
        "or CadQuery (pip install 'delvor[cadquery]')"
    ) from exc

try:  # OCP 8
    from OCP.collections import (
        IndexedDataMap_TopoDS_Shape_List_TopoDS_Shape_TopTools_ShapeMapHasher as _IndexedDataMap,
    )
    from OCP.collections import IndexedMap_TopoDS_Shape_TopTools_ShapeMapHasher as _IndexedMap
except ImportError:  # OCP 7.x
    from OCP.TopTools import TopTools_IndexedDataMapOfShapeListOfShape as _IndexedDataMap
    from OCP.TopTools import TopTools_IndexedMapOfShape as _IndexedMap

__all__ = [
    "TopoDS_Shape",
    "TopAbs_VERTEX",
    "TopAbs_EDGE",
    "TopAbs_WIRE",
    "TopAbs_FACE",
    "TopAbs_FORWARD",
    "TopAbs_REVERSED",
    "ShapeMaps",
    "FaceFrame",
    "as_face",
    "as_edge",
    "as_wire",
    "as_vertex",
    "make_compound",
    "read_shape",
    "surface_type",
    "curve_type",
    "face_frame",
    "wires_of",
    "wire_edges",
    "Curve",
    "is_degenerated",
    "vertex_point",
    "ocp_version",
]


def _downcast(name: str):
    # OCP 7: TopoDS.Face_s; OCP 8: TopoDS.Face
    return getattr(TopoDS, name + "_s", None) or getattr(TopoDS, name)


as_face = _downcast("Face")
as_edge = _downcast("Edge")
as_wire = _downcast("Wire")
as_vertex = _downcast("Vertex")


@functools.cache
def ocp_version() -> str:
    """The OCP (OCCT) version string (looked up once: the package metadata takes about a millisecond)."""
    try:
        from OCP import Standard_Version  # type: ignore[attr-defined]

        return str(Standard_Version.String_s())  # pragma: no cover - not present in all builds
    except Exception:
        pass
    try:
        from importlib.metadata import version

        for dist in ("cadquery-ocp-novtk", "cadquery-ocp"):
            try:
                return version(dist)
            except Exception:
                continue
    except Exception:  # pragma: no cover
        pass
    return "unknown"


# ---------------------------------------------------------------------------------------------------------
# shape maps: stable indices
# ---------------------------------------------------------------------------------------------------------


def _map_shapes(shape: TopoDS_Shape, kind) -> list:
    m = _IndexedMap()
    TopExp.MapShapes_s(shape, kind, m)
    return [m.FindKey(i) for i in range(1, m.Size() + 1)]


def _keys(m) -> list:
    return [m.FindKey(i) for i in range(1, m.Size() + 1)]


def _ancestors(shape: TopoDS_Shape, kind, parent_kind) -> list:
    m = _IndexedDataMap()
    TopExp.MapShapesAndAncestors_s(shape, kind, parent_kind, m)
    return [(m.FindKey(i), _items(m.FindFromIndex(i))) for i in range(1, m.Size() + 1)]


def _items(lst) -> list:
    # iterating an OCP list from Python costs about a millisecond; First / Last cost microseconds
    n = lst.Size()
    if n == 0:
        return []
    if n == 1:
        return [lst.First()]
    if n == 2:
        return [lst.First(), lst.Last()]
    return list(lst)


class ShapeMaps:
    """Faces, edges and vertices of a shape with OCCT's stable indices (0-based), and who uses whom.

    Attributes
    ----------
    faces, edges, vertices : list
        Downcast OCP shapes; ``faces[i]`` is ``MapShapes(shape, TopAbs_FACE).FindKey(i + 1)`` with the
        orientation it has in the shape.
    edge_faces : list of list of int
        The distinct faces using each edge (a seam edge lists its face once).
    edge_vertices : (n_edges, 2) int64
        First and last vertex of each FORWARD-oriented edge (-1 for an edge without vertices).
    """

    def __init__(self, shape: TopoDS_Shape) -> None:
        self.shape = shape
        # one map per kind serves both the list of shapes and the index lookups
        self._face_map = self._index(shape, TopAbs_FACE)
        self._edge_map = self._index(shape, TopAbs_EDGE)
        self._vertex_map = self._index(shape, TopAbs_VERTEX)
        self.faces = [as_face(s) for s in _keys(self._face_map)]
        self.edges = [as_edge(s) for s in _keys(self._edge_map)]
        self.vertices = [as_vertex(s) for s in _keys(self._vertex_map)]

        self.edge_faces: list[list[int]] = [[] for _ in self.edges]
        face_index = self._face_map.FindIndex
        for key, parents in _ancestors(shape, TopAbs_EDGE, TopAbs_FACE):
            seen = self.edge_faces[self.edge_index(key)]
            for p in parents:
                f = face_index(p) - 1
                if f >= 0 and f not in seen:  # a seam edge lists its face twice
                    seen.append(f)

        # first and last vertex of the FORWARD edge: TopExp.FirstVertex / LastVertex without cumulated
        # orientation read the vertices' own orientations in the edge, whatever the edge's orientation
        ev = []
        vertex_index = self._vertex_map.FindIndex
        first, last = TopExp.FirstVertex_s, TopExp.LastVertex_s
        for e in self.edges:
            v0 = first(e)
            v1 = last(e)
            ev.append(vertex_index(v0) - 1 if not v0.IsNull() else -1)
            ev.append(vertex_index(v1) - 1 if not v1.IsNull() else -1)
        self.edge_vertices = np.array(ev, dtype=np.int64).reshape(len(self.edges), 2)

    @staticmethod
    def _index(shape, kind):
        m = _IndexedMap()
        TopExp.MapShapes_s(shape, kind, m)
        return m

    def face_index(self, face) -> int:
        return int(self._face_map.FindIndex(face)) - 1

    def edge_index(self, edge) -> int:
        return int(self._edge_map.FindIndex(edge)) - 1

    def vertex_index(self, vertex) -> int:
        return int(self._vertex_map.FindIndex(vertex)) - 1

    def face_edges(self, i: int) -> list[int]:
        """The distinct edges of face ``i`` (any order)."""
        out: list[int] = []
        ex = TopExp_Explorer(self.faces[i], TopAbs_EDGE)
        while ex.More():
            e = self.edge_index(ex.Current())
            if e not in out:
                out.append(e)
            ex.Next()
        return out


# ---------------------------------------------------------------------------------------------------------
# geometry queries
# ---------------------------------------------------------------------------------------------------------

_SURFACE_NAMES = {
    GeomAbs_SurfaceType.GeomAbs_Plane: "plane",
    GeomAbs_SurfaceType.GeomAbs_Cylinder: "cylinder",
    GeomAbs_SurfaceType.GeomAbs_Cone: "cone",
    GeomAbs_SurfaceType.GeomAbs_Sphere: "sphere",
    GeomAbs_SurfaceType.GeomAbs_Torus: "torus",
    GeomAbs_SurfaceType.GeomAbs_BezierSurface: "bezier",
    GeomAbs_SurfaceType.GeomAbs_BSplineSurface: "bspline",
    GeomAbs_SurfaceType.GeomAbs_SurfaceOfRevolution: "revolution",
    GeomAbs_SurfaceType.GeomAbs_SurfaceOfExtrusion: "extrusion",
    GeomAbs_SurfaceType.GeomAbs_OffsetSurface: "offset",
    GeomAbs_SurfaceType.GeomAbs_OtherSurface: "other",
}

_CURVE_NAMES = {
    GeomAbs_CurveType.GeomAbs_Line: "line",
    GeomAbs_CurveType.GeomAbs_Circle: "circle",
    GeomAbs_CurveType.GeomAbs_Ellipse: "ellipse",
    GeomAbs_CurveType.GeomAbs_Hyperbola: "hyperbola",
    GeomAbs_CurveType.GeomAbs_Parabola: "parabola",
    GeomAbs_CurveType.GeomAbs_BezierCurve: "bezier",
    GeomAbs_CurveType.GeomAbs_BSplineCurve: "bspline",
    GeomAbs_CurveType.GeomAbs_OffsetCurve: "offset",
    GeomAbs_CurveType.GeomAbs_OtherCurve: "other",
}


# looked up by the enums' integer values: hashing a pybind11 enum costs about 2.5 us, reading its ``value`` 0.4
_SURFACE_BY_VALUE = {k.value: name for k, name in _SURFACE_NAMES.items()}
_CURVE_BY_VALUE = {k.value: name for k, name in _CURVE_NAMES.items()}


def surface_type(face) -> str:
    """``"plane"``, ``"cylinder"``, ``"bspline"``, ... (a B-spline or Bezier surface that is flat counts as
    ``"plane"`` only if OCCT says so: delvor never guesses planarity from a tolerance). The adaptor is made
    without the face's UV bounds: the type does not depend on them."""
    return _SURFACE_BY_VALUE.get(BRepAdaptor_Surface(face, False).GetType().value, "other")


def curve_type(adaptor) -> str:
    return _CURVE_BY_VALUE.get(adaptor.GetType().value, "other")


def is_degenerated(edge) -> bool:
    return bool(BRep_Tool.Degenerated_s(edge))


def vertex_point(vertex) -> np.ndarray:
    return np.array(BRep_Tool.Pnt_s(vertex).Coord())


def _xyz(v) -> np.ndarray:
    return np.array([v.X(), v.Y(), v.Z()], dtype=np.float64)


@dataclass(frozen=True)
class FaceFrame:
    """A right-handed frame of a planar face whose ``normal`` is the face's outward normal.

    ``to_2d(p) = ((p - origin) . x_dir, (p - origin) . y_dir)`` and ``to_3d(q) = origin + x x_dir + y y_dir``;
    a counter-clockwise triangle in 2D is counter-clockwise seen from outside in 3D.
    """

    origin: np.ndarray
    x_dir: np.ndarray
    y_dir: np.ndarray
    normal: np.ndarray

    def to_2d(self, p: np.ndarray) -> np.ndarray:
        d = np.asarray(p, dtype=np.float64) - self.origin
        out = np.empty(d.shape[:-1] + (2,))
        out[..., 0] = d @ self.x_dir
        out[..., 1] = d @ self.y_dir
        return out

    def to_3d(self, q: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """``origin + x x_dir + y y_dir`` for the rows ``(x, y)`` of ``q``, written into ``out`` (n, 3) when
        given (a coordinate at a time, the same operations in the same order)."""
        q = np.asarray(q, dtype=np.float64)
        if out is None:
            return self.origin + q[..., :1] * self.x_dir + q[..., 1:2] * self.y_dir
        for c in range(3):
            col = out[:, c]
            np.multiply(q[:, 0], self.x_dir[c], out=col)
            col += self.origin[c]
            col += q[:, 1] * self.y_dir[c]
        return out

    def as_tuple(self) -> tuple:
        return (self.origin, self.x_dir, self.y_dir, self.normal)


def face_frame(face) -> FaceFrame:
    """The frame of a planar face: origin and x axis of its plane, z along the outward normal.

    The plane's own normal is ``XDirection x YDirection`` (its axis may be left-handed); a REVERSED face has
    the opposite outward normal, and then the y axis is flipped to keep the frame right-handed.
    """
    # without the restriction to the face's UV bounds (the plane is the same, and OCCT skips scanning the
    # wires' pcurves for their box)
    pos = BRepAdaptor_Surface(face, False).Plane().Position()
    origin = _xyz(pos.Location())
    x = _xyz(pos.XDirection())
    y = _xyz(pos.YDirection())
    # x cross y, the operations of np.cross without its overhead (a tenth of a millisecond a face)
    n = np.array([x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0]])
    if face.Orientation() == TopAbs_REVERSED:
        n = -n
        y = -y
    return FaceFrame(origin, x, y, n)


def wires_of(face) -> list:
    """The wires of a face (outer first, as ``BRepTools.OuterWire`` names it, then the others)."""
    outer = BRepTools.OuterWire_s(face)
    wires = []
    ex = TopExp_Explorer(face, TopAbs_WIRE)
    while ex.More():
        w = as_wire(ex.Current())
        if not any(w.IsSame(o) for o in wires):
            wires.append(w)
        ex.Next()
    if not outer.IsNull():
        wires.sort(key=lambda w: 0 if w.IsSame(outer) else 1)
    return wires


def wire_edges(wire, face) -> list:
    """The edges of a wire in connection order (``BRepTools_WireExplorer``), each as a TopoDS_Edge."""
    out = []
    ex = BRepTools_WireExplorer(wire, face)
    while ex.More():
        out.append(as_edge(ex.Current()))
        ex.Next()
    if not out:  # the explorer refuses some wires: fall back to plain exploration order
        e = TopExp_Explorer(wire, TopAbs_EDGE)
        while e.More():
            out.append(as_edge(e.Current()))
            e.Next()
    return out


# ---------------------------------------------------------------------------------------------------------
# curves
# ---------------------------------------------------------------------------------------------------------


class Curve:
    """The 3D curve of a FORWARD-oriented edge: points, derivatives and arc length by parameter."""

    def __init__(self, edge) -> None:
        self.edge = as_edge(edge.Oriented(TopAbs_FORWARD))
        self.adaptor = BRepAdaptor_Curve(self.edge)
        self.u0 = float(self.adaptor.FirstParameter())
        self.u1 = float(self.adaptor.LastParameter())
        self.kind = curve_type(self.adaptor)

    #: relative tolerance of arc lengths (without one, OCCT integrates with a fixed Gauss rule, which is off
    #: by tenths of a percent on ordinary B-splines)
    TOL = 1e-10

    def length(self, u0: float | None = None, u1: float | None = None) -> float:
        a = self.u0 if u0 is None else u0
        b = self.u1 if u1 is None else u1
        return float(GCPnts_AbscissaPoint.Length_s(self.adaptor, a, b, self.TOL))

    @functools.cached_property
    def nurbs(self):
        """The curve as a :class:`delvor.cad._nurbs.Nurbs` (evaluated on arrays) for a non-periodic
        B-spline or Bezier edge, else None."""
        if self.kind not in ("bspline", "bezier"):
            return None
        from ._nurbs import from_occ

        try:
            return from_occ(self.adaptor.BSpline() if self.kind == "bspline" else self.adaptor.Bezier())
        except Exception:  # noqa: BLE001  # pragma: no cover - an edge without a 3D curve: stay with OCCT
            return None

    @functools.cached_property
    def _circle(self):
        """Centre, x and y axes and radius of a circle edge, in the edge's placement."""
        c = self.adaptor.Circle()
        ax = c.Position()
        return _xyz(ax.Location()), _xyz(ax.XDirection()), _xyz(ax.YDirection()), c.Radius()

    # for the other curves the loops below are the cost of sampling: one OCCT call per point and one
    # ``Coord()`` (a tuple) per vector, collected in a list and converted once

    def points(self, u: np.ndarray) -> np.ndarray:
        u = np.asarray(u, dtype=np.float64).reshape(-1)
        if self.kind == "circle":  # P(u) = O + R (cos u X + sin u Y), as OCCT's ElCLib evaluates it
            o, xd, yd, r = self._circle
            return o + r * (np.cos(u)[:, None] * xd + np.sin(u)[:, None] * yd)
        if self.nurbs is not None:
            return self.nurbs.points(u)
        p = gp_Pnt()
        d0 = self.adaptor.D0
        out = []
        for t in np.asarray(u, dtype=np.float64).tolist():
            d0(t, p)
            out.append(p.Coord())
        return np.array(out, dtype=np.float64).reshape(-1, 3)

    def derivatives(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Points, first and second derivatives at parameters ``u``."""
        if self.nurbs is not None:
            return self.nurbs.derivatives(u)
        p, v1, v2 = gp_Pnt(), gp_Vec(), gp_Vec()
        d2 = self.adaptor.D2
        out = []
        for t in np.asarray(u, dtype=np.float64).tolist():
            d2(t, p, v1, v2)
            out.append(p.Coord() + v1.Coord() + v2.Coord())
        a = np.array(out, dtype=np.float64).reshape(-1, 9)
        return a[:, 0:3].copy(), a[:, 3:6].copy(), a[:, 6:9].copy()

    def interval_lengths(self, u: np.ndarray) -> np.ndarray:
        """Arc lengths of the intervals ``[u[i], u[i+1]]`` (to ``TOL``)."""
        u = np.asarray(u, dtype=np.float64)
        if self.nurbs is None:
            return np.array([self.length(a, b) for a, b in zip(u[:-1].tolist(), u[1:].tolist())])
        ds, bad = self.nurbs.lengths(u, self.TOL)
        for i in np.flatnonzero(bad).tolist():  # e.g. across a kink: OCCT's adaptive integration
            ds[i] = self.length(float(u[i]), float(u[i + 1]))
        return ds

    def parameters_at_lengths(self, start: np.ndarray, stop: np.ndarray, ds: np.ndarray,
                              guess: np.ndarray) -> np.ndarray:
        """The parameters at arc lengths ``ds`` from ``start``, each known to lie in ``[start, stop]``
        (``guess``: close first estimates)."""
        start = np.asarray(start, dtype=np.float64)
        guess = np.asarray(guess, dtype=np.float64)
        if self.nurbs is not None:
            u, bad = self.nurbs.parameters_at(start, stop, ds, guess)
        else:
            u, bad = guess.copy(), np.ones(len(guess), dtype=bool)
        for i in np.flatnonzero(bad).tolist():
            u[i] = self.parameter_at_length(float(ds[i]), float(start[i]), float(guess[i]))
        return u

    def parameter_at_length(self, s: float, u_start: float, guess: float | None = None) -> float:
        """The parameter at arc length ``s`` from parameter ``u_start`` (``guess``: a close first estimate,
        which saves OCCT most of its iterations)."""
        if guess is None:
            a = GCPnts_AbscissaPoint(self.TOL, self.adaptor, float(s), float(u_start))
        else:
            a = GCPnts_AbscissaPoint(self.adaptor, float(s), float(u_start), float(guess), self.TOL)
        if not a.IsDone():  # pragma: no cover - OCCT gives up only on broken curves
            raise CADError("arc-length parametrisation failed")
        return float(a.Parameter())


# ---------------------------------------------------------------------------------------------------------
# input
# ---------------------------------------------------------------------------------------------------------


def make_compound(shapes) -> TopoDS_Compound:
    comp = TopoDS_Compound()
    b = BRep_Builder()
    b.MakeCompound(comp)
    for s in shapes:
        b.Add(comp, s)
    return comp


def read_shape(path) -> TopoDS_Shape:
    """Read a STEP (``.step``, ``.stp``) or BREP (``.brep``, ``.brp``) file into one OCP shape.

    Raises :class:`delvor.CADFileError` for a missing, unreadable or empty file.
    """
    p = Path(os.fspath(path))
    if not p.is_file():
        raise CADFileError(f"CAD file not found: {str(p)!r}")
    ext = p.suffix.lower()
    if ext in (".step", ".stp"):
        from OCP.IFSelect import IFSelect_ReturnStatus
        from OCP.STEPControl import STEPControl_Reader

        reader = STEPControl_Reader()
        status = reader.ReadFile(str(p))
        if status != IFSelect_ReturnStatus.IFSelect_RetDone:
            raise CADFileError(f"cannot read STEP file {str(p)!r} ({status.name})")
        reader.TransferRoots()
        shape = reader.OneShape()
    elif ext in (".brep", ".brp"):
        shape = TopoDS_Shape()
        ok = BRepTools.Read_s(shape, str(p), BRep_Builder())
        if not ok:
            raise CADFileError(f"cannot read BREP file {str(p)!r}")
    else:
        raise CADFileError(f"unknown CAD file type {ext!r} (expected .step, .stp, .brep or .brp): {str(p)!r}")
    if shape is None or shape.IsNull():
        raise CADFileError(f"CAD file {str(p)!r} holds no shape")
    if not _map_shapes(shape, TopAbs_FACE):
        raise CADFileError(f"CAD file {str(p)!r} holds no face")
    return shape


def is_topods(obj) -> bool:
    return isinstance(obj, TopoDS_Shape)


def check_shape(shape) -> None:
    if shape.IsNull():
        raise InvalidInput("the shape is empty (a null TopoDS_Shape)")


SHAPE_KINDS = {
    TopAbs_COMPOUND: "compound",
    TopAbs_SOLID: "solid",
    TopAbs_SHELL: "shell",
    TopAbs_FACE: "face",
    TopAbs_WIRE: "wire",
    TopAbs_EDGE: "edge",
    TopAbs_VERTEX: "vertex",
}
