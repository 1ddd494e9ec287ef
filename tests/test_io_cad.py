"""Export of real build123d parts meshed by delvor.mesh, read back with Gmsh, trimesh and meshio."""

from __future__ import annotations

import numpy as np
import pytest

import delvor

b3d = pytest.importorskip("build123d")


@pytest.fixture(scope="module")
def pocket_box():
    """A closed all-planar solid: a 40 x 30 x 10 box with a 20 x 10 x 4 rectangular pocket."""
    part = b3d.Box(40, 30, 10) - b3d.Pos(0, 0, 3) * b3d.Box(20, 10, 4)
    return part, delvor.mesh(part, 3.0)


@pytest.fixture(scope="module")
def bracket():
    from delvor.cli import demo_part

    part = demo_part()
    return part, delvor.mesh(part, 4.0)


@pytest.mark.parametrize("ext", [".stl", ".obj", ".ply", ".glb"])
def test_closed_part_is_watertight_with_the_cad_volume(tmp_path, pocket_box, ext):
    trimesh = pytest.importorskip("trimesh")
    part, sm = pocket_box
    sm.write(tmp_path / f"p{ext}")
    tm = trimesh.load(tmp_path / f"p{ext}", force="mesh")
    assert tm.is_watertight and tm.is_winding_consistent
    assert tm.volume == pytest.approx(part.volume, rel=1e-5)  # float32 coordinates in PLY / GLB


def test_gmsh_groups_match_the_cad_faces_and_areas(tmp_path, bracket):
    gmsh = pytest.importorskip("gmsh")
    _, sm = bracket
    sm.write(tmp_path / "b.msh")
    cad_area = {i: sm.faces[i].area for i in sm.face_id_list}
    gmsh.initialize(interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(str(tmp_path / "b.msh"))
        groups = {gmsh.model.getPhysicalName(d, t): (d, t) for d, t in gmsh.model.getPhysicalGroups()}
        faces = {n for n in groups if n.startswith("face_")}
        edges = {n for n in groups if n.startswith("edge_")}
        assert faces == {f"face_{i}" for i in sm.face_id_list}
        assert edges == {f"edge_{e}" for e in set(sm.edge_ids.tolist())}
        for i in sm.face_id_list:
            (ent,) = gmsh.model.getEntitiesForPhysicalGroup(2, groups[f"face_{i}"][1])
            assert int(ent) == i + 1
            _, _, nodes = gmsh.model.mesh.getElements(2, int(ent))
            tri = np.asarray(nodes[0], dtype=np.int64).reshape(-1, 3) - 1
            p = sm.points
            area = 0.5 * np.linalg.norm(
                np.cross(p[tri[:, 1]] - p[tri[:, 0]], p[tri[:, 2]] - p[tri[:, 0]]), axis=1
            )
            assert area.sum() == pytest.approx(cad_area[i], rel=2e-2)  # arcs become chords
            # every surface is bounded by the curves of its CAD edges
            assert gmsh.model.getBoundary([(2, int(ent))], oriented=False)
    finally:
        gmsh.finalize()


def test_bracket_round_trips_through_every_tagged_format(tmp_path, bracket):
    _, sm = bracket
    for ext in (".msh", ".vtu", ".inp", ".med"):
        if ext == ".med":
            pytest.importorskip("h5py")
        sm.write(tmp_path / f"b{ext}")
        back = delvor.read(tmp_path / f"b{ext}")
        np.testing.assert_array_equal(back.triangles, sm.triangles)
        np.testing.assert_array_equal(back.face_ids, sm.face_ids)
        got = sorted(zip(back.edge_ids.tolist(), map(tuple, np.sort(back.edges, axis=1).tolist())))
        want = sorted(zip(sm.edge_ids.tolist(), map(tuple, np.sort(sm.edges, axis=1).tolist())))
        assert got == want, ext


def test_sketch_mesh_exports_as_2d(tmp_path):
    with b3d.BuildSketch() as s:
        b3d.Rectangle(20, 10)
        b3d.Circle(2, mode=b3d.Mode.SUBTRACT)
    m2d = delvor.mesh(s.sketch, 1.0).to_2d()
    m2d.write(tmp_path / "s.msh")
    m2d.write(tmp_path / "s.inp")
    back = delvor.read(tmp_path / "s.msh")
    assert isinstance(back, delvor.Mesh2D)
    assert set(back.boundary_loop.tolist()) == {0, 1}
    assert "TYPE=CPS3" in (tmp_path / "s.inp").read_text()
    assert back.area() == pytest.approx(200 - np.pi * 4, rel=1e-2)


def test_many_faces_part_from_bd_warehouse(tmp_path):
    bdw = pytest.importorskip("bd_warehouse.gear")
    gear = bdw.SpurGear(module=2, tooth_count=12, pressure_angle=20, root_fillet=0.5, thickness=5)
    sm = delvor.mesh(gear, 1.5)
    sm.write(tmp_path / "g.msh")
    sm.write(tmp_path / "g.vtu")
    back = delvor.read(tmp_path / "g.msh")
    assert back.n_triangles == sm.n_triangles
    assert sorted(set(back.edge_ids.tolist())) == sorted(set(sm.edge_ids.tolist()))
