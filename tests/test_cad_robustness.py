"""CAD input that breaks meshers: tiny edges, sliver faces, a hole touching the outer wire at one vertex,
curved faces with seam and degenerate edges next to planar ones, compounds with coincident faces.

Each case gives a valid mesh (conforming, every planar face meshed or reported as skipped, each face mesh
passing ``check_mesh`` with its segments, straight-edged faces with exactly their CAD area), or a
:class:`delvor.MeshError` subclass whose message names the face or edge and its position.
"""

from __future__ import annotations

import faulthandler
import math
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

pytest.importorskip("build123d")

from OCP.BRep import BRep_Builder
from OCP.BRepAlgoAPI import BRepAlgoAPI_Cut
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace, BRepBuilderAPI_MakePolygon, BRepBuilderAPI_Transform
from OCP.BRepGProp import BRepGProp
from OCP.BRepPrimAPI import (
    BRepPrimAPI_MakeBox,
    BRepPrimAPI_MakeCone,
    BRepPrimAPI_MakeCylinder,
    BRepPrimAPI_MakePrism,
    BRepPrimAPI_MakeSphere,
)
from OCP.gp import gp_Ax2, gp_Dir, gp_Pnt, gp_Trsf, gp_Vec
from OCP.GProp import GProp_GProps
from OCP.TopoDS import TopoDS_Compound

import delvor
from delvor.cad import occ
from delvor.kernel.checks import check_mesh

NAMED = re.compile(r"\b(face|edge) \d+ at \(")


#: A test still running after this long has hung: the run stops with every thread's traceback.
WATCHDOG_SECONDS = 600


@pytest.fixture(autouse=True)
def _watchdog():
    faulthandler.dump_traceback_later(WATCHDOG_SECONDS, exit=True)
    yield
    faulthandler.cancel_dump_traceback_later()


# ---------------------------------------------------------------------------------------------------------
# shapes
# ---------------------------------------------------------------------------------------------------------


def wire(points, z=0.0):
    poly = BRepBuilderAPI_MakePolygon()
    for x, y in points:
        poly.Add(gp_Pnt(x, y, z))
    poly.Close()
    return poly.Wire()


def planar_face(outer, *holes):
    mk = BRepBuilderAPI_MakeFace(wire(outer), True)
    for h in holes:
        w = wire(h)
        w.Reverse()
        mk.Add(w)
    return mk.Face()


def prism(points, height):
    return BRepPrimAPI_MakePrism(planar_face(points), gp_Vec(0, 0, height)).Shape()


def cut(a, *tools):
    for b in tools:
        op = BRepAlgoAPI_Cut(a, b)
        op.Build()
        a = op.Shape()
    return a


def compound(*shapes):
    comp = TopoDS_Compound()
    b = BRep_Builder()
    b.MakeCompound(comp)
    for s in shapes:
        b.Add(comp, s)
    return comp


def moved(shape, dx, dy, dz):
    t = gp_Trsf()
    t.SetTranslation(gp_Vec(dx, dy, dz))
    return BRepBuilderAPI_Transform(shape, t, True).Shape()


def area_of(face) -> float:
    g = GProp_GProps()
    BRepGProp.SurfaceProperties_s(face, g)
    return g.Mass()


def volume_of(shape) -> float:
    g = GProp_GProps()
    BRepGProp.VolumeProperties_s(shape, g)
    return g.Mass()


# ---------------------------------------------------------------------------------------------------------
# checks
# ---------------------------------------------------------------------------------------------------------


def check_valid(sm, shape, *, watertight=False):
    """The surface mesh conforms, each face mesh is valid, every planar face is meshed or skipped with a
    reason, and straight-edged faces have exactly their CAD area."""
    sm.check(watertight=watertight)
    assert np.isfinite(sm.points).all()
    maps = occ.ShapeMaps(shape)
    planar = {i for i, f in enumerate(maps.faces) if occ.surface_type(f) == "plane"}
    skipped = {s.face_id for s in sm.skipped_faces}
    meshed = set(sm.face_meshes)
    assert planar <= meshed | skipped, f"planar faces neither meshed nor skipped: {planar - meshed - skipped}"
    for f, m in sm.face_meshes.items():
        check_mesh(m.points, m.triangles, m.neighbors, m.boundary)
        # the face mesh in its frame is the surface mesh's part of that face (a vertex merged with the far end
        # of a collapsed edge moves by up to the collapse distance, min_size / 1000)
        origin, xd, yd, normal = (np.asarray(v, float) for v in sm.face_frames[f])
        placed = origin + np.asarray(m.points)[:, :1] * xd + np.asarray(m.points)[:, 1:] * yd
        scale = float(np.ptp(sm.points, axis=0).max()) or 1.0
        tol = 1e-9 * scale + (sm.info["min_size"] / 1000 if sm.info["collapsed_edges"] else 0.0)
        assert np.allclose(placed, sm.points[sm.face_nodes[f]], rtol=0.0, atol=tol)
        # and no triangle folds over: every one faces along the face's outward normal
        tri = sm.points[sm.triangles[sm.face_ids == f]]
        facing = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]) @ normal
        assert (facing > 0).all(), f"face {f}: {int((facing <= 0).sum())} triangles fold over"
        straight = all(occ.Curve(e).kind == "line" for e in occ.ShapeMaps(maps.faces[f]).edges)
        if straight and f not in skipped and not sm.info["collapsed_edges"]:
            assert sm.area(f) == pytest.approx(area_of(maps.faces[f]), rel=1e-9)
    return sm


def mesh_or_named_error(shape, size, **options):
    """A valid mesh, or a MeshError whose message names a face or an edge with its position."""
    try:
        sm = delvor.mesh(shape, size, **options)
    except delvor.MeshError as exc:
        assert NAMED.search(str(exc)), f"{type(exc).__name__} does not name a face or edge: {exc}"
        return exc
    return check_valid(sm, shape)


# ---------------------------------------------------------------------------------------------------------
# tiny edges
# ---------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("tiny", [1e-6, 1e-5, 1e-3, 2e-2])
def test_tiny_edge_relative_to_the_model(tiny):
    # an L-shaped prism 20 long with one edge tiny * 20 long on its top outline
    L = 20.0
    e = tiny * L
    pts = [(0, 0), (L, 0), (L, 10), (10, 10), (10 - e, 10 + e), (0, 10 + e)]
    shape = prism(pts, 5.0)
    sm = delvor.mesh(shape, 2.0)
    check_valid(sm, shape, watertight=True)
    assert sm.volume() == pytest.approx(volume_of(shape), rel=1e-6)


def test_tiny_edge_relative_to_the_size():
    # size 2: an edge of 2e-6 next to edges of 10 and 20
    shape = prism([(0, 0), (20, 0), (20, 10), (10, 10), (10 - 2e-6, 10), (0, 10)], 5.0)
    sm = delvor.mesh(shape, 2.0)
    check_valid(sm, shape, watertight=True)


def test_tiny_edges_on_a_hole():
    hole = [(5, 5), (8, 5), (8, 8), (8 - 1e-5, 8 + 1e-5), (5, 8)]
    outer = [(0, 0), (20, 0), (20, 15), (0, 15)]
    shape = BRepPrimAPI_MakePrism(planar_face(outer, hole), gp_Vec(0, 0, 3)).Shape()
    sm = delvor.mesh(shape, 1.5)
    check_valid(sm, shape, watertight=True)
    assert sm.volume() == pytest.approx(volume_of(shape), rel=1e-6)


def test_many_tiny_edges_in_a_row():
    # a side made of 50 edges of 1e-4 each, then ordinary sides
    run = [(10 - 1e-4 * k, 10) for k in range(51)]
    pts = [(0, 0), (10, 0)] + run + [(0, 10)]
    shape = prism(pts, 2.0)
    sm = delvor.mesh(shape, 1.0)
    check_valid(sm, shape, watertight=True)


# ---------------------------------------------------------------------------------------------------------
# sliver faces
# ---------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("width", [1e-6, 1e-4, 1e-2])
def test_sliver_face_alone(width):
    face = planar_face([(0, 0), (10, 0), (10, width), (0, width)])
    out = mesh_or_named_error(face, 1.0)
    if not isinstance(out, Exception):
        m = out.face_meshes.get(0)
        if m is not None:
            # collapsing the short edges (below min_size / 1000) moves their ends by up to that distance
            tol = 0.0 if not out.info["collapsed_edges"] else out.info["min_size"] / 1000 * 2 * (10 + width)
            assert abs(out.area(0) - 10 * width) <= max(tol, 1e-9 * 10 * width)
        else:
            assert out.skipped_faces and "sliver" in out.skipped_faces[0].reason


@pytest.mark.parametrize("step", [1e-5, 1e-3])
def test_sliver_side_faces_of_a_stepped_block(step):
    # the side face along the step is 10 x step
    pts = [(0, 0), (20, 0), (20, 10 + step), (10, 10 + step), (10, 10), (0, 10)]
    shape = prism(pts, 10.0)
    out = mesh_or_named_error(shape, 2.0)
    if not isinstance(out, Exception):
        check_valid(out, shape, watertight=True)
        assert out.volume() == pytest.approx(volume_of(shape), rel=1e-6)


def test_sliver_faces_between_nearly_coincident_boxes():
    # two boxes whose faces are 1e-6 apart: the cut leaves slivers 1e-6 thick
    shape = cut(BRepPrimAPI_MakeBox(10.0, 10.0, 10.0).Shape(),
                BRepPrimAPI_MakeBox(gp_Pnt(1e-6, 1e-6, 5.0), 20.0, 20.0, 20.0).Shape())
    mesh_or_named_error(shape, 1.0)


# ---------------------------------------------------------------------------------------------------------
# a hole touching the outer wire
# ---------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("where", ["outer_vertex", "outer_edge"])
def test_hole_touching_the_outer_wire_at_one_vertex(where):
    outer = [(0, 0), (10, 0), (10, 10), (0, 10)]
    tip = (0.0, 0.0) if where == "outer_vertex" else (5.0, 0.0)
    hole = [tip, (6, 4), (4, 4)] if where == "outer_edge" else [tip, (4, 2), (2, 4)]
    face = planar_face(outer, hole)
    out = mesh_or_named_error(face, 1.0)
    if isinstance(out, Exception):
        assert isinstance(out, delvor.InvalidFace) and "face 0" in str(out)


# ---------------------------------------------------------------------------------------------------------
# seam and degenerate edges next to planar faces
# ---------------------------------------------------------------------------------------------------------


def _cylinder():
    return BRepPrimAPI_MakeCylinder(3.0, 5.0).Shape()


def _cone():
    return BRepPrimAPI_MakeCone(3.0, 0.0, 5.0).Shape()  # apex: a degenerate edge


def _hemisphere():
    return cut(BRepPrimAPI_MakeSphere(4.0).Shape(), BRepPrimAPI_MakeBox(gp_Pnt(-5, -5, -5), 10, 10, 5).Shape())


def _box_with_hole():
    return cut(BRepPrimAPI_MakeBox(gp_Pnt(-5, -5, 0), 10, 10, 4).Shape(), _cylinder())


def _box_with_spherical_pocket():
    return cut(BRepPrimAPI_MakeBox(gp_Pnt(-5, -5, -4), 10, 10, 4).Shape(), BRepPrimAPI_MakeSphere(2.0).Shape())


def _counterbored_plate():
    from build123d import Box, CounterBoreHole, Locations

    part = Box(30, 20, 6)
    with Locations((0, 0, 3)):
        part -= CounterBoreHole(radius=2, counter_bore_radius=4, counter_bore_depth=2, depth=6)
    return part.wrapped


def _revolved_profile():
    from build123d import Axis, Plane, Polyline, make_face, revolve

    profile = make_face(Polyline((1, 0), (4, 0), (4, 1), (2, 1), (2, 3), (1, 3), close=True))
    return revolve(Plane.XZ * profile, Axis.Z).wrapped


@pytest.mark.parametrize("make", [_cylinder, _cone, _hemisphere, _box_with_hole, _box_with_spherical_pocket,
                                  _counterbored_plate, _revolved_profile], ids=lambda f: f.__name__[1:])
def test_seam_and_degenerate_edges_next_to_planar_faces(make):
    shape = make()
    sm = delvor.mesh(shape, 0.8)
    check_valid(sm, shape)
    kinds = {occ.surface_type(f) for f in occ.ShapeMaps(shape).faces}
    assert kinds - {"plane"}, "the model has curved faces"
    assert all(s.reason.startswith("not planar") for s in sm.skipped_faces)
    # the planar faces' areas come within the discretisation of the circles
    for f in sm.face_meshes:
        assert sm.area(f) == pytest.approx(area_of(occ.ShapeMaps(shape).faces[f]), rel=0.03)


# ---------------------------------------------------------------------------------------------------------
# compounds with coincident faces
# ---------------------------------------------------------------------------------------------------------


def test_compound_of_two_coincident_copies_of_a_face():
    face = planar_face([(0, 0), (10, 0), (10, 5), (0, 5)], [(2, 2), (4, 2), (4, 3), (2, 3)])
    copy = moved(face, 0, 0, 0)  # a new face with the same geometry
    out = mesh_or_named_error(compound(face, copy), 1.0)
    if not isinstance(out, Exception):
        assert len(out.face_meshes) == 2
        assert out.area() == pytest.approx(2 * (50 - 2), rel=1e-9)


def test_compound_holding_the_same_face_twice():
    face = planar_face([(0, 0), (10, 0), (10, 5), (0, 5)])
    rev = face.Reversed()
    sm = delvor.mesh(compound(face, face, rev), 1.0)
    check_valid(sm, compound(face))
    assert len(sm.face_meshes) == 1 and sm.area() == pytest.approx(50, rel=1e-12)


def test_compound_of_boxes_sharing_a_face_position():
    a = BRepPrimAPI_MakeBox(10.0, 10.0, 10.0).Shape()
    b = BRepPrimAPI_MakeBox(gp_Pnt(10, 0, 0), 10.0, 10.0, 10.0).Shape()  # face x=10 coincides with a's
    c = BRepPrimAPI_MakeBox(gp_Pnt(10, 2, 2), 10.0, 5.0, 5.0).Shape()  # a smaller coincident face inside it
    for shape in (compound(a, b), compound(a, c)):
        out = mesh_or_named_error(shape, 2.0)
        if not isinstance(out, Exception):
            assert len(out.face_meshes) == 12
            assert out.area() == pytest.approx(sum(area_of(f) for f in occ.ShapeMaps(shape).faces), rel=1e-9)


def test_compound_of_overlapping_solids():
    a = BRepPrimAPI_MakeBox(10.0, 10.0, 10.0).Shape()
    b = BRepPrimAPI_MakeBox(gp_Pnt(5, 5, 0), 10.0, 10.0, 10.0).Shape()  # overlaps a; bottoms coplanar
    out = mesh_or_named_error(compound(a, b), 2.0)
    if not isinstance(out, Exception):
        assert len(out.face_meshes) == 12


# ---------------------------------------------------------------------------------------------------------
# random prisms: star-shaped outlines with star-shaped holes, at any scale
# ---------------------------------------------------------------------------------------------------------


def _star(rng, n, radius, centre=(0.0, 0.0), rmin=0.5):
    gaps = rng.uniform(0.6, 1.0, n)
    t = rng.uniform(0, 2 * np.pi) + np.cumsum(gaps * 2 * np.pi / gaps.sum())
    r = radius * rng.uniform(rmin, 1.0, n)
    return [(centre[0] + a * math.cos(b), centre[1] + a * math.sin(b)) for a, b in zip(r, t)]


@settings(max_examples=20, deadline=None, derandomize=True)
@given(st.integers(0, 2**32 - 1), st.floats(-2.0, 2.0))
def test_random_prisms_with_holes_are_watertight_with_their_volume(seed, log_scale):
    rng = np.random.default_rng(seed)
    s = 10.0**log_scale
    outer = _star(rng, int(rng.integers(8, 16)), s)  # angular gaps < pi / 2: contains the disk of radius 0.35 s
    holes, disks = [], []
    for _ in range(int(rng.integers(0, 4))):
        r = s * rng.uniform(0.04, 0.1)
        c = rng.uniform(-0.2, 0.2, 2) * s
        if all(np.hypot(*(c - c2)) > r + r2 + 0.02 * s for c2, r2 in disks):
            disks.append((c, r))
            holes.append(_star(rng, int(rng.integers(3, 9)), r, c, rmin=0.4))
    shape = BRepPrimAPI_MakePrism(planar_face(outer, *holes), gp_Vec(0, 0, 0.3 * s)).Shape()
    sm = delvor.mesh(shape, s * rng.uniform(0.05, 0.2))
    check_valid(sm, shape, watertight=True)
    assert sm.volume() == pytest.approx(volume_of(shape), rel=1e-9)


# ---------------------------------------------------------------------------------------------------------
# the same model, twice: bit-identical meshes
# ---------------------------------------------------------------------------------------------------------


def test_cad_mesh_is_repeatable_bit_for_bit():
    shape = _counterbored_plate()
    a = delvor.mesh(shape, 1.0)
    b = delvor.mesh(shape, 1.0)
    assert a.points.tobytes() == b.points.tobytes()
    assert a.triangles.tobytes() == b.triangles.tobytes()
    assert np.array_equal(a.face_ids, b.face_ids)


def test_axis_of_the_degenerate_apex_is_not_a_face_edge():
    # the cone's apex edge is degenerate: it is neither sampled nor part of the base face's loop
    shape = _cone()
    sm = delvor.mesh(shape, 0.5)
    maps = occ.ShapeMaps(shape)
    degenerate = [i for i, e in enumerate(maps.edges) if occ.is_degenerated(e)]
    assert degenerate
    assert not set(degenerate) & set(sm.info["edge_nodes"])
    (base,) = sm.face_meshes
    assert sm.area(base) == pytest.approx(math.pi * 9, rel=0.01)
    assert np.isfinite(sm.points).all() and sm.n_points == len(np.unique(sm.points.round(9), axis=0))


_ = gp_Ax2, gp_Dir  # kept for building rotated variants by hand
