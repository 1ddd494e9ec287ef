"""delvor.mesh on real build123d models: pocketed blocks, brackets with fillets and slots, sketches and
bd_warehouse parts with dozens to hundreds of faces (build123d environment: OCP 8)."""

from __future__ import annotations

import math

import numpy as np
import pytest

bd = pytest.importorskip("build123d")

from build123d import (  # noqa: E402
    Axis,
    Box,
    BuildLine,
    BuildPart,
    BuildSketch,
    Circle,
    Cylinder,
    Hole,
    Locations,
    Mode,
    Plane,
    Polyline,
    Pos,
    Rectangle,
    RegularPolygon,
    SlotOverall,
    extrude,
    fillet,
    make_face,
)

import delvor  # noqa: E402
import delvor.build123d as dvb  # noqa: E402
from delvor.mesh2d import triangle_quality  # noqa: E402


def conforming(sm, *, watertight=False):
    sm.check(watertight=watertight)
    scale = float(np.ptp(sm.points, axis=0).max())
    q = np.round(sm.points / (1e-9 * scale)).astype(np.int64)
    assert len(np.unique(q, axis=0)) == sm.n_points  # nodes are never duplicated (nor merged afterwards)
    trimesh = pytest.importorskip("trimesh")
    tm = trimesh.Trimesh(sm.points, sm.triangles, process=False)
    assert tm.is_winding_consistent
    if watertight:
        assert tm.is_watertight
        assert tm.volume > 0
    return tm


def planar_area_ok(sm, *, chord_tol=0.015):
    """Each meshed face's triangles add up to the CAD face's area: exactly when its edges are straight,
    within the polygon-in-arc tolerance otherwise."""
    areas = sm.face_areas()
    for i, a in areas.items():
        f = sm.faces[i]
        straight = all(e.geom_type.name == "LINE" for e in f.edges())
        assert a == pytest.approx(f.area, rel=1e-9 if straight else chord_tol)


# ---------------------------------------------------------------------------------------------------------
# closed all-planar parts
# ---------------------------------------------------------------------------------------------------------


def pocketed_box():
    with BuildPart() as p:
        Box(60, 40, 12)
        with Locations((-15, 0, 6)):
            Box(16, 12, 5, mode=Mode.SUBTRACT)  # a blind rectangular pocket
        with BuildSketch(Plane.XY.offset(-6)), Locations((15, 5)):
            RegularPolygon(5, 6)
        extrude(amount=12, mode=Mode.SUBTRACT)  # a hexagonal through hole
        with Locations((15, -12, 6)):
            Box(20, 4, 8, mode=Mode.SUBTRACT)  # a slot-like groove
    return p.part


@pytest.fixture(scope="module")
def pocketed():
    part = pocketed_box()
    return part, delvor.mesh(part, 3.0)


def test_pocketed_box_is_watertight_with_the_part_volume(pocketed):
    part, sm = pocketed
    conforming(sm, watertight=True)
    assert sm.skipped_faces == ()
    assert len(sm.face_meshes) == len(part.faces())
    assert sm.volume() == pytest.approx(part.volume, rel=1e-9)
    planar_area_ok(sm)
    assert sm.quality().gamma_mean >= 0.9


def test_faces_and_edges_are_build123d_objects(pocketed):
    part, sm = pocketed
    assert all(isinstance(f, bd.Face) for f in sm.faces.values())
    assert all(isinstance(e, bd.Edge) for e in sm.cad_edges.values())
    assert sum(f.area for f in sm.faces.values()) == pytest.approx(part.area)
    # face i is the i-th face of TopExp.MapShapes: its triangles lie on it
    for i, f in sm.faces.items():
        pts = sm.points[np.unique(sm.triangles[sm.face_ids == i])]
        plane = bd.Plane(f)
        assert np.abs((pts - np.array(tuple(plane.origin))) @ np.array(tuple(plane.z_dir))).max() < 1e-9


def test_shared_edges_carry_identical_node_ids(pocketed):
    _, sm = pocketed
    for e, faces in sm.info["edge_faces"].items():
        nodes = sm.edge_nodes(e)
        segs = set(map(tuple, np.sort(np.stack([nodes[:-1], nodes[1:]], axis=1), axis=1)))
        for f in faces:
            t = sm.triangles[sm.face_ids == f]
            he = np.sort(np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), axis=1)
            assert segs <= set(map(tuple, he))


def test_face_mesh_in_its_own_frame(pocketed):
    _, sm = pocketed
    top = max(
        sm.faces, key=lambda i: sm.faces[i].center().Z + (0 if sm.faces[i].normal_at().Z > 0.5 else -1e9)
    )
    m = sm.face(top)
    assert isinstance(m, delvor.Mesh2D)
    assert m.area() == pytest.approx(sm.faces[top].area, rel=1e-9)
    assert np.allclose(sm.face_frames[top][3], (0, 0, 1))


# ---------------------------------------------------------------------------------------------------------
# parts with curved faces: holes, fillets, slots
# ---------------------------------------------------------------------------------------------------------


def block_with_holes():
    with BuildPart() as p:
        Box(50, 30, 10)
        with Locations((-12, 0, 5)):
            Box(12, 10, 4, mode=Mode.SUBTRACT)
        with Locations((12, 6), (12, -6)):
            Hole(3)
    return p.part


def bracket():
    """An L bracket with a filleted inner corner, a slot in the base and a hole in the upright."""
    with BuildPart() as p:
        with BuildSketch(Plane.XZ):
            with BuildLine():
                Polyline((0, 0), (60, 0), (60, 5), (5, 5), (5, 40), (0, 40), (0, 0))
            make_face()
        extrude(amount=-30)
        inner = p.edges().filter_by(Axis.Y).filter_by_position(Axis.X, 4, 6).filter_by_position(Axis.Z, 4, 6)
        fillet(inner, radius=3)
        with BuildSketch(Plane.XY.offset(5)), Locations((38, 15)):
            SlotOverall(18, 6)
        extrude(amount=-5, mode=Mode.SUBTRACT)
        with BuildSketch(Plane.YZ.offset(5)), Locations((15, 26)):
            Circle(4)
        extrude(amount=-5, mode=Mode.SUBTRACT)
    return p.part


@pytest.mark.parametrize("make", [block_with_holes, bracket])
def test_curved_faces_are_skipped_and_their_edges_shared(make):
    part = make()
    sm = delvor.mesh(part, 2.0)
    conforming(sm)
    planar = [i for i, f in enumerate(part.faces()) if f.geom_type == bd.GeomType.PLANE]
    assert sorted(sm.face_meshes) == sorted(
        i for i, f in sm.faces.items() if f.geom_type == bd.GeomType.PLANE
    )
    assert len(sm.face_meshes) == len(planar)
    assert {s.surface_type for s in sm.skipped_faces} == {"cylinder"}
    assert all(s.reason == "not planar (cylinder)" for s in sm.skipped_faces)
    # the edges between a planar and a curved face are sampled: a later mesher can use the same nodes
    for s in sm.skipped_faces:
        for e in sm.faces[s.face_id].edges():
            i = [k for k, v in sm.cad_edges.items() if v.wrapped.IsSame(e.wrapped)]
            if i:
                assert len(sm.edge_nodes(i[0])) >= 2
    planar_area_ok(sm)
    assert sm.quality().gamma_mean >= 0.9


def test_fillet_and_hole_edges_follow_the_curvature_criterion():
    part = bracket()
    sm = delvor.mesh(part, 4.0, curvature=12.0)
    for e, edge in sm.cad_edges.items():
        if edge.geom_type != bd.GeomType.CIRCLE:
            continue
        p = sm.points[sm.edge_nodes(e)]
        d = np.diff(p, axis=0)
        d /= np.linalg.norm(d, axis=1)[:, None]
        turn = np.arccos(np.clip(np.einsum("ij,ij->i", d[1:], d[:-1]), -1, 1))
        assert turn.max() <= math.radians(12) * 1.001
        # and the nodes are on the arc
        assert np.allclose([edge.distance_to(bd.Vector(*q)) for q in p[:: max(1, len(p) // 5)]], 0, atol=1e-7)


# ---------------------------------------------------------------------------------------------------------
# sketches: 2D meshes
# ---------------------------------------------------------------------------------------------------------


def plate_sketch():
    with BuildSketch() as s:
        Rectangle(60, 30)
        with Locations((-18, 0)):
            Circle(6, mode=Mode.SUBTRACT)
        with Locations((12, 6)):
            SlotOverall(20, 6, mode=Mode.SUBTRACT)
        with Locations((12, -8)):
            Rectangle(14, 5, mode=Mode.SUBTRACT)
    return s.sketch


def test_sketch_gives_a_2d_mesh_in_its_plane():
    sk = plate_sketch()
    sm = delvor.mesh(sk, 2.0)
    m = sm.to_2d()
    assert isinstance(m, delvor.Mesh2D)
    assert m.n_points == sm.n_points and m.n_triangles == sm.n_triangles
    m.check()  # the kernel's invariant checker: orientation, NEXT symmetry, boundary, Euler
    # Plane.XY: the 2D coordinates are the sketch's x and y
    assert np.allclose(m.points, sm.points[m.info["nodes"]][:, :2])
    assert m.area() == pytest.approx(sk.area, rel=0.01)
    assert len(np.unique(m.boundary_loop)) == 4  # the outline and three holes
    q = triangle_quality(m.points, m.triangles)
    assert np.all(q["area"] > 0)  # counter-clockwise
    assert m.quality().gamma_mean >= 0.9
    # boundary nodes first; NEXT symmetric
    assert np.all(m.boundary < m.n_boundary_nodes)
    j, i = np.nonzero(m.neighbors >= 0)
    k = m.neighbors[j, i]
    assert np.all((m.neighbors[k] == j[:, None]).any(axis=1))
    assert np.sum(m.neighbors < 0) == len(m.boundary)


def test_mesh_sketch_on_another_plane():
    sk = plate_sketch()
    located = bd.Plane.XZ.offset(7) * sk
    m = dvb.mesh_sketch(located, 2.0, plane=bd.Plane.XZ.offset(7))
    ref = dvb.mesh_sketch(sk, 2.0)
    assert m.area() == pytest.approx(ref.area(), rel=1e-9)
    assert np.allclose(
        np.sort(m.points[: m.n_boundary_nodes], axis=0),
        np.sort(ref.points[: ref.n_boundary_nodes], axis=0),
        atol=1e-9,
    )


def test_to_2d_refuses_faces_in_several_planes(pocketed):
    _, sm = pocketed
    with pytest.raises(delvor.MeshError, match="parallel|coplanar"):
        sm.to_2d()


# ---------------------------------------------------------------------------------------------------------
# bd_warehouse parts with dozens to hundreds of faces
# ---------------------------------------------------------------------------------------------------------


def test_router_spindle_mount_with_115_planar_faces():
    ob = pytest.importorskip("bd_warehouse.open_builds")
    part = ob.RouterSpindleMount()
    sm = delvor.mesh(part, 5.0, min_size=0.1)
    assert len(sm.face_meshes) == 115
    assert len(sm.skipped_faces) == 52
    conforming(sm)
    assert sm.quality().gamma_mean >= 0.9
    planar_area_ok(sm)


def test_spur_gear_with_involute_spline_edges():
    gear = pytest.importorskip("bd_warehouse.gear")
    g = gear.SpurGear(module=2, tooth_count=14, pressure_angle=20, root_fillet=0.5, thickness=6)
    sm = delvor.mesh(g, 2.0)
    assert len(sm.face_meshes) >= 2
    conforming(sm)
    assert sm.quality().gamma_mean >= 0.9
    # the involute flanks are B-splines: sampled on the curve, refined by curvature
    splines = [e for e, edge in sm.cad_edges.items() if edge.geom_type == bd.GeomType.BSPLINE]
    assert splines
    for e in splines[:6]:
        p = sm.points[sm.edge_nodes(e)]
        edge = sm.cad_edges[e]
        assert max(edge.distance_to(bd.Vector(*q)) for q in p) < 1e-6
    planar_area_ok(sm, chord_tol=0.02)


# ---------------------------------------------------------------------------------------------------------
# inputs
# ---------------------------------------------------------------------------------------------------------


def test_every_kind_of_build123d_input(tmp_path):
    part = pocketed_box()
    ref = delvor.mesh(part, 4.0)
    with BuildPart() as builder:
        Box(10, 10, 10)
    assert delvor.mesh(builder, 4.0).face_id_list == list(range(6))
    with BuildSketch() as sb:
        Rectangle(10, 5)
    assert len(delvor.mesh(sb, 2.0).face_meshes) == 1
    top = part.faces().sort_by(Axis.Z)[-1]
    assert len(delvor.mesh(top, 4.0).face_meshes) == 1
    sl = part.faces().filter_by(Axis.Z)
    assert len(delvor.mesh(sl, 4.0).face_meshes) == len(sl)
    two = bd.Compound([Box(5, 5, 5), Pos(20, 0, 0) * Box(5, 5, 5)])
    sm2 = delvor.mesh(two, 2.0)
    conforming(sm2, watertight=True)
    assert sm2.volume() == pytest.approx(250.0)
    step = tmp_path / "part.step"
    bd.export_step(part, str(step))
    from_file = delvor.mesh(step, 4.0)
    assert from_file.face_id_list == ref.face_id_list
    assert from_file.volume() == pytest.approx(part.volume, rel=1e-7)
    brep = tmp_path / "part.brep"
    bd.export_brep(part, str(brep))
    assert delvor.mesh(str(brep), 4.0).volume() == pytest.approx(part.volume, rel=1e-9)
    assert delvor.mesh(part.wrapped, 4.0).n_triangles == pytest.approx(ref.n_triangles, rel=0.02)


def test_export_writes_a_mesh_file(tmp_path):
    pytest.importorskip("delvor.io")
    part = Box(20, 10, 5) - Pos(0, 0, 0) * Cylinder(2, 10)
    path = tmp_path / "part.msh"
    sm = dvb.export(part, path, 2.0)
    assert path.is_file() and path.stat().st_size > 0
    assert sm.n_triangles > 0


@pytest.mark.parametrize("transform", ["mirror", "rotate", "copies", "tiny", "huge"])
def test_located_mirrored_and_scaled_parts_stay_closed(transform):
    with BuildPart() as p:
        Box(30, 20, 8)
        with Locations((5, 0, 4)):
            Box(10, 6, 4, mode=Mode.SUBTRACT)
    part = p.part
    size = 3.0
    if transform == "mirror":
        obj = part.mirror(Plane.YZ)
    elif transform == "rotate":
        obj = bd.Rot(30, 20, 10) * Pos(3, 4, 5) * part
    elif transform == "copies":  # one solid placed three times: three located copies, three closed meshes
        obj = bd.Compound([part, Pos(50, 0, 0) * part, bd.Rot(0, 0, 90) * Pos(0, 60, 0) * part])
    else:
        k = 1e-3 if transform == "tiny" else 1e3
        obj, size = bd.scale(part, k), size * k
    sm = delvor.mesh(obj, size)
    conforming(sm, watertight=True)
    assert sm.volume() == pytest.approx(obj.volume, rel=1e-9)
    assert sm.quality().gamma_mean >= 0.9


def test_ellipse_edges_are_refined_where_they_bend_most():
    with BuildPart() as p:
        Box(40, 20, 5)
        with BuildSketch(Plane.XY.offset(-2.5)):
            bd.Ellipse(12, 4)
        extrude(amount=5, mode=Mode.SUBTRACT)
    sm = delvor.mesh(p.part, 3.0, curvature=10.0)
    conforming(sm)
    (e,) = [e for e, edge in sm.cad_edges.items() if edge.geom_type == bd.GeomType.ELLIPSE][:1]
    pts = sm.points[sm.edge_nodes(e)]
    assert np.allclose((pts[:, 0] / 12) ** 2 + (pts[:, 1] / 4) ** 2, 1.0, atol=1e-9)
    d = np.diff(pts, axis=0)
    seg = np.linalg.norm(d, axis=1)
    d /= seg[:, None]
    turn = np.arccos(np.clip(np.einsum("ij,ij->i", d[1:], d[:-1]), -1, 1))
    assert turn.max() <= math.radians(10) * 1.1
    mid = 0.5 * (pts[1:] + pts[:-1])
    # short segments at the pointed ends (radius 4^2/12 = 1.3), longer on the flat sides (radius 36)
    assert seg[np.abs(mid[:, 0]) > 11].max() < 0.5 * seg[np.abs(mid[:, 0]) < 3].min()
