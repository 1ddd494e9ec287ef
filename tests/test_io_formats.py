"""vtu / vtk / xdmf / med / inp export, read back with meshio, pyvista and delvor.read."""

from __future__ import annotations

import numpy as np
import pytest

import delvor
from delvor.io._samples import cube_surface, plate_with_hole

meshio = pytest.importorskip("meshio")


@pytest.mark.parametrize("ext", [".vtu", ".vtk", ".xdmf"])
def test_meshio_reads_face_id_cell_data(tmp_path, ext):
    if ext == ".xdmf":
        pytest.importorskip("h5py")
    sm = cube_surface(3)
    path = tmp_path / f"cube{ext}"
    sm.write(path)
    mm = meshio.read(path)
    types = [c.type for c in mm.cells]
    assert types == ["triangle", "line"]
    np.testing.assert_array_equal(mm.points, sm.points)
    np.testing.assert_array_equal(mm.cells[0].data, sm.triangles)
    np.testing.assert_array_equal(mm.cell_data["face_id"][0], sm.face_ids)
    np.testing.assert_array_equal(mm.cell_data["edge_id"][1], sm.edge_ids)
    assert np.all(mm.cell_data["face_id"][1] == -1)
    np.testing.assert_allclose(mm.point_data["node_size"], sm.node_size)
    back = delvor.read(path)
    np.testing.assert_array_equal(back.face_ids, sm.face_ids)
    np.testing.assert_array_equal(back.edges, sm.edges)
    assert not back.info["node_size_estimated"]


def test_xdmf_writes_its_h5_companion_atomically(tmp_path):
    pytest.importorskip("h5py")
    cube_surface(2).write(tmp_path / "c.xdmf")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.h5", "c.xdmf"]
    assert b"c.h5" in (tmp_path / "c.xdmf").read_bytes()


def test_pyvista_reads_vtu_face_id(tmp_path):
    pv = pytest.importorskip("pyvista")
    sm = cube_surface(2)
    sm.write(tmp_path / "c.vtu")
    grid = pv.read(tmp_path / "c.vtu")
    assert grid.n_points == sm.n_points
    fid = np.asarray(grid.cell_data["face_id"])
    assert sorted(np.unique(fid[fid >= 0])) == list(range(6))
    assert (fid >= 0).sum() == sm.n_triangles


@pytest.mark.parametrize(
    "name, options",
    [("c.vtk", {"binary": False}), ("c.vtu", {"binary": False}), ("c.xdmf", {"data_format": "XML"})],
)
def test_ascii_meshio_formats_have_no_numpy_reprs(tmp_path, name, options):
    if name.endswith(".xdmf"):
        pytest.importorskip("h5py")
    sm = cube_surface(2)
    sm.write(tmp_path / name, **options)
    assert [p.name for p in tmp_path.iterdir()] == [name]  # XML data: no .h5 companion
    assert "np." not in (tmp_path / name).read_text()
    mm = meshio.read(tmp_path / name)
    np.testing.assert_array_equal(mm.cell_data["face_id"][0], sm.face_ids)


def test_mesh2d_vtu_is_padded_and_tagged_by_loop(tmp_path):
    m = plate_with_hole(2)
    m.write(tmp_path / "p.vtu")
    mm = meshio.read(tmp_path / "p.vtu")
    assert mm.points.shape == (m.n_points, 3) and np.all(mm.points[:, 2] == 0)
    np.testing.assert_array_equal(mm.cells[1].data, m.boundary)
    np.testing.assert_array_equal(mm.cell_data["loop"][1], m.boundary_loop)
    back = delvor.read(tmp_path / "p.vtu")
    assert isinstance(back, delvor.Mesh2D)
    np.testing.assert_array_equal(back.points, m.points)
    np.testing.assert_array_equal(back.neighbors, m.neighbors)


def test_med_has_named_face_and_edge_families(tmp_path):
    pytest.importorskip("h5py")
    sm = cube_surface(2)
    sm.write(tmp_path / "c.med")
    mm = meshio.read(tmp_path / "c.med")
    names = {n for v in mm.cell_tags.values() for n in v}
    assert names == {f"face_{i}" for i in range(6)} | {f"edge_{e}" for e in range(12)}
    back = delvor.read(tmp_path / "c.med")
    np.testing.assert_array_equal(back.face_ids, sm.face_ids)
    assert sorted(set(back.edge_ids.tolist())) == list(range(12))


def test_abaqus_inp_has_an_elset_per_face_and_an_nset_per_edge(tmp_path):
    sm = cube_surface(3)
    path = tmp_path / "c.inp"
    sm.write(path)
    text = path.read_text()
    assert "*ELEMENT, TYPE=S3, ELSET=all_faces" in text
    assert "np." not in text
    for line in text.splitlines():
        if line[:1].isdigit() and not line.count("."):
            assert len(line.split(",")) <= 16
    mm = meshio.read(path)
    for i in range(6):
        cells = np.concatenate([np.asarray(c) for c in mm.cell_sets[f"face_{i}"] if c is not None and len(c)])
        assert len(cells) == int((sm.face_ids == i).sum())
        np.testing.assert_array_equal(np.sort(cells), np.flatnonzero(sm.face_ids == i))
    for e in range(12):
        np.testing.assert_array_equal(
            np.sort(mm.point_sets[f"edge_{e}"]), np.unique(sm.edges[sm.edge_ids == e])
        )
    back = delvor.read(path)
    # the edges are rebuilt from the node sets
    got = {(e, tuple(sorted(s))) for e, s in zip(back.edge_ids.tolist(), back.edges.tolist())}
    want = {(e, tuple(sorted(s))) for e, s in zip(sm.edge_ids.tolist(), sm.edges.tolist())}
    assert got == want


def test_abaqus_2d_uses_plane_elements_and_two_coordinates(tmp_path):
    m = plate_with_hole(2)
    m.write(tmp_path / "p.inp")
    text = (tmp_path / "p.inp").read_text()
    assert "TYPE=CPS3" in text and "*NSET, NSET=loop_1" in text
    first_node = text.split("*NODE\n")[1].splitlines()[0]
    assert len(first_node.split(",")) == 3
    m.write(tmp_path / "q.inp", element_type="cpe3")
    assert "TYPE=CPE3" in (tmp_path / "q.inp").read_text()
    back = delvor.read(tmp_path / "p.inp")
    assert isinstance(back, delvor.Mesh2D)
    assert len(back.boundary) == len(m.boundary)
