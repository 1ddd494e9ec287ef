"""delvor.mesh and the registered methods on real CadQuery models (CadQuery environment: OCP 7.9)."""

from __future__ import annotations

import math

import numpy as np
import pytest

cq = pytest.importorskip("cadquery")

import delvor  # noqa: E402
import delvor.cadquery  # noqa: E402 - registers the methods


def conforming(sm, *, watertight=False):
    sm.check(watertight=watertight)
    scale = float(np.ptp(sm.points, axis=0).max())
    q = np.round(sm.points / (1e-9 * scale)).astype(np.int64)
    assert len(np.unique(q, axis=0)) == sm.n_points
    # orientation and closure without trimesh: each undirected edge twice, in opposite directions
    t = sm.triangles
    he = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    directed = {tuple(x) for x in he}
    assert len(directed) == len(he)
    if watertight:
        assert all((b, a) in directed for a, b in directed)
        assert sm.volume() > 0


def pocketed_block():
    return (
        cq.Workplane("XY")
        .box(40, 30, 10)
        .faces(">Z")
        .workplane()
        .center(-8, 0)
        .rect(12, 8)
        .cutBlind(-4)
        .faces("<Z")
        .workplane(centerOption="CenterOfBoundBox")
        .center(0, 9)
        .polygon(6, 8)
        .cutThruAll()
    )


def filleted_plate():
    return (
        cq.Workplane("XY")
        .box(60, 40, 8)
        .edges("|Z")
        .fillet(5)
        .faces(">Z")
        .workplane()
        .rarray(30, 20, 2, 2)
        .hole(5)
        .faces(">Z")
        .workplane()
        .slot2D(20, 6)
        .cutBlind(-3)
    )


def test_methods_are_registered():
    for cls, names in (
        (cq.Workplane, ("delvorMesh", "delvorExport")),
        (cq.Sketch, ("delvorMesh",)),
        (cq.Assembly, ("delvorMesh", "delvorExport")),
    ):
        for name in names:
            assert callable(getattr(cls, name))


def test_all_planar_workplane_is_watertight_with_its_volume():
    wp = pocketed_block()
    sm = wp.delvorMesh(2.5)
    conforming(sm, watertight=True)
    assert sm.skipped_faces == ()
    assert sm.volume() == pytest.approx(wp.val().Volume(), rel=1e-9)
    for i, a in sm.face_areas().items():
        assert a == pytest.approx(sm.faces[i].Area(), rel=1e-9)
    assert sm.quality().gamma_mean >= 0.9
    assert all(isinstance(f, cq.Face) for f in sm.faces.values())


def test_triangles_face_along_cadquery_outward_normals():
    wp = pocketed_block()
    sm = delvor.mesh(wp, 3.0)
    p, t = sm.points, sm.triangles
    n = np.cross(p[t[:, 1]] - p[t[:, 0]], p[t[:, 2]] - p[t[:, 0]])
    for i, f in sm.faces.items():
        normal = np.array(f.normalAt().toTuple())
        mine = n[sm.face_ids == i]
        assert np.all(mine @ normal > 0)


def test_filleted_plate_skips_curved_faces_and_shares_their_edges():
    wp = filleted_plate()
    sm = wp.delvorMesh(2.0)
    conforming(sm)
    kinds = {s.surface_type for s in sm.skipped_faces}
    assert kinds == {"cylinder"}
    planar = [i for i, f in sm.faces.items() if f.geomType() == "PLANE"]
    assert sorted(sm.face_meshes) == sorted(planar)
    assert sm.quality().gamma_mean >= 0.9
    # the circle edges of the holes: on the circle, at most 15 degrees per segment
    for e, edge in sm.cad_edges.items():
        if edge.geomType() != "CIRCLE":
            continue
        p = sm.points[sm.edge_nodes(e)]
        d = np.diff(p, axis=0)
        d /= np.linalg.norm(d, axis=1)[:, None]
        turn = np.arccos(np.clip(np.einsum("ij,ij->i", d[1:], d[:-1]), -1, 1))
        assert turn.max() <= math.radians(15) * 1.001
        r = edge.radius()
        c = np.array(edge.arcCenter().toTuple())
        assert np.allclose(np.linalg.norm(p - c, axis=1), r, atol=1e-7)


def test_sketch_mesh_and_its_2d_view():
    sk = cq.Sketch().rect(30, 16).push([(-8, 0)]).circle(3, mode="s").push([(7, 0)]).rect(6, 6, mode="s")
    sm = sk.delvorMesh(1.5)
    m = sm.to_2d()
    assert isinstance(m, delvor.Mesh2D)
    m.check()
    assert m.area() == pytest.approx(30 * 16 - 36 - math.pi * 9, rel=0.01)
    assert np.allclose(m.points, sm.points[m.info["nodes"]][:, :2])
    assert len(np.unique(m.boundary_loop)) == 3
    assert m.quality().gamma_mean >= 0.9


def test_workplane_with_several_solids_on_the_stack():
    wp = cq.Workplane("XY").rarray(20, 1, 3, 1).box(8, 8, 8)
    sm = wp.delvorMesh(2.0)
    conforming(sm, watertight=True)
    assert sm.volume() == pytest.approx(3 * 512.0)


def test_assembly_export_writes_one_mesh(tmp_path):
    assy = (
        cq.Assembly()
        .add(pocketed_block(), name="block")
        .add(filleted_plate(), name="plate", loc=cq.Location(cq.Vector(0, 0, 30)))
    )
    path = tmp_path / "assembly.msh"
    sm = assy.delvorExport(path, 3.0)
    assert path.is_file() and path.stat().st_size > 0
    conforming(sm)
    assert sm.info["library"] == "cadquery"
    assert sm.points[:, 2].max() > 30  # the located part is where the assembly puts it
    again = assy.delvorMesh(3.0)
    assert again.face_id_list == sm.face_id_list


def test_shape_and_raw_ocp_inputs():
    wp = pocketed_block()
    a = delvor.mesh(wp.val(), 3.0)
    b = delvor.mesh(wp.val().wrapped, 3.0)
    assert a.face_id_list == b.face_id_list
    assert a.volume() == pytest.approx(b.volume(), rel=1e-12)
    assert not any(isinstance(f, cq.Face) for f in b.faces.values())  # raw OCP in, OCP faces out


def test_errors_are_mesh_errors():
    with pytest.raises(delvor.NoPlanarFaces, match="sphere"):
        cq.Workplane().sphere(4).delvorMesh(1.0)
    with pytest.raises(delvor.InvalidInput):
        cq.Workplane().delvorMesh(1.0)  # an empty stack


def test_a_row_of_identical_pockets_meshes_once_and_is_copied():
    """A CadQuery block with a 4 x 2 array of equal pockets (rarray): the pockets' floors and walls are
    translated copies of the first one's, each gets its mesh moved onto its own boundary nodes, and the
    whole is watertight and the same with every face meshed on its own, up to the copies' interiors."""
    part = (
        cq.Workplane("XY").box(60, 30, 8).faces(">Z").workplane().rarray(14, 12, 4, 2).rect(8, 6).cutBlind(-3)
    )
    sm = delvor.mesh(part, 0.8)
    alone = delvor.mesh(part, 0.8, copies=False)
    copied = sm.info["copied_faces"]
    assert len(copied) >= 7 * 5 and alone.info["copied_faces"] == {}  # 7 of 8 floors and their 4 walls
    conforming(sm, watertight=True)
    assert abs(sm.volume() - alone.volume()) < 1e-9 * alone.volume()
    for f, s in copied.items():
        mf, ms = sm.face_meshes[f], sm.face_meshes[s]
        nb = mf.n_boundary_nodes
        assert np.array_equal(mf.triangles, ms.triangles)
        assert np.array_equal(mf.points[:nb], alone.face_meshes[f].points[:nb])
    assert sm.quality().min_angle >= 30.0 - 1e-9
