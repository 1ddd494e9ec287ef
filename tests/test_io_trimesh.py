"""Triangle-soup formats through trimesh, and the in-memory conversions."""

from __future__ import annotations

import numpy as np
import pytest

import delvor
from delvor.io._samples import cube_surface, plate_with_hole

trimesh = pytest.importorskip("trimesh")


def test_to_trimesh_keeps_node_ids_and_face_ids():
    sm = cube_surface(3)
    tm = sm.to_trimesh()
    np.testing.assert_array_equal(tm.vertices, sm.points)
    np.testing.assert_array_equal(tm.faces, sm.triangles)
    np.testing.assert_array_equal(tm.face_attributes["face_id"], sm.face_ids)
    assert tm.is_watertight and tm.is_winding_consistent
    assert tm.volume == pytest.approx(1.0)


@pytest.mark.parametrize("ext", [".stl", ".obj", ".ply", ".glb", ".off"])
def test_trimesh_reads_back_watertight(tmp_path, ext):
    sm = cube_surface(3, size=2.0)
    path = tmp_path / f"cube{ext}"
    sm.write(path)
    tm = trimesh.load(path, force="mesh")
    assert len(tm.faces) == sm.n_triangles
    assert tm.is_watertight and tm.is_winding_consistent
    assert tm.volume == pytest.approx(8.0, rel=1e-6)


def test_ply_keeps_face_id_and_ascii_stl_is_text(tmp_path):
    sm = cube_surface(2)
    sm.write(tmp_path / "c.ply")
    back = delvor.read(tmp_path / "c.ply")
    np.testing.assert_array_equal(back.face_ids, sm.face_ids)
    sm.write(tmp_path / "c.stl", ascii=True)
    text = (tmp_path / "c.stl").read_text()
    assert text.startswith("solid") and "np." not in text
    sm.write(tmp_path / "a.ply", ascii=True)
    assert "np." not in (tmp_path / "a.ply").read_text()
    sm.write(tmp_path / "c.obj")
    assert "np." not in (tmp_path / "c.obj").read_text()


def test_mesh2d_stl_is_flat_and_open(tmp_path):
    m = plate_with_hole(2)
    m.write(tmp_path / "p.stl")
    tm = trimesh.load(tmp_path / "p.stl")
    assert np.allclose(tm.vertices[:, 2], 0) and not tm.is_watertight
    assert tm.area == pytest.approx(m.area())


def test_to_pyvista_has_face_id_per_triangle():
    pytest.importorskip("pyvista")
    sm = cube_surface(2)
    poly = sm.to_pyvista()
    assert poly.n_cells == sm.n_triangles
    np.testing.assert_array_equal(poly.cell_data["face_id"], sm.face_ids)
    with_edges = sm.to_pyvista(edges=True)
    assert with_edges.n_lines == len(sm.edges)
    fid = np.asarray(with_edges.cell_data["face_id"])
    np.testing.assert_array_equal(fid[len(sm.edges) :], sm.face_ids)
    m = plate_with_hole(2).to_pyvista()
    assert m.n_points == 48 and np.all(m.points[:, 2] == 0)


def test_to_meshio_blocks_and_tags():
    pytest.importorskip("meshio")
    sm = cube_surface(2)
    mm = sm.to_meshio()
    assert [c.type for c in mm.cells] == ["triangle", "line"]
    assert mm.cell_data["face_id"][0].dtype == np.int32
    np.testing.assert_array_equal(mm.cell_data["edge_id"][1], sm.edge_ids)
    m2 = plate_with_hole(2).to_meshio()
    assert m2.points.shape[1] == 3
    np.testing.assert_array_equal(m2.cell_data["loop"][1], plate_with_hole(2).boundary_loop)
    only = sm.to_meshio(lines=False)
    assert [c.type for c in only.cells] == ["triangle"] and "edge_id" not in only.cell_data
