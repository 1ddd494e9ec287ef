"""Gmsh .msh export: Gmsh's own reader lists the named physical groups, with the right entity counts."""

from __future__ import annotations

import numpy as np
import pytest

import delvor
from delvor.io._common import tagged
from delvor.io._samples import cube_surface, plate_with_hole
from delvor.io.gmsh import classify_nodes

gmsh = pytest.importorskip("gmsh")


def _gmsh_groups(path):
    """{name: (dim, entity tags, number of elements, number of nodes)} as Gmsh reads the file."""
    gmsh.initialize(interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(str(path))
        out = {}
        for dim, tag in gmsh.model.getPhysicalGroups():
            name = gmsh.model.getPhysicalName(dim, tag)
            ents = [int(e) for e in gmsh.model.getEntitiesForPhysicalGroup(dim, tag)]
            n_el = 0
            for e in ents:
                _, el_tags, _ = gmsh.model.mesh.getElements(dim, e)
                n_el += sum(len(x) for x in el_tags)
            nodes, _ = gmsh.model.mesh.getNodesForPhysicalGroup(dim, tag)
            out[name] = (dim, ents, n_el, len(nodes))
        node_tags, coords, _ = gmsh.model.mesh.getNodes()
        order = np.argsort(node_tags)
        xyz = np.asarray(coords).reshape(-1, 3)[order]
        counts = {d: len(gmsh.model.getEntities(d)) for d in range(4)}
        return out, xyz, counts
    finally:
        gmsh.finalize()


@pytest.mark.parametrize("version", ["4.1", "2.2"])
def test_gmsh_reads_one_named_group_per_face_and_edge(tmp_path, version):
    sm = cube_surface(3)
    path = tmp_path / "cube.msh"
    sm.write(path, version=version)
    groups, xyz, counts = _gmsh_groups(path)
    assert sorted(groups) == sorted([f"face_{i}" for i in range(6)] + [f"edge_{e}" for e in range(12)])
    for i in range(6):
        dim, ents, n_el, n_nodes = groups[f"face_{i}"]
        assert dim == 2 and ents == [i + 1]  # surface tag = face id + 1, as Gmsh numbers a BREP's faces
        assert n_el == 18 and n_nodes == 16
    for e in range(12):
        dim, ents, n_el, n_nodes = groups[f"edge_{e}"]
        assert dim == 1 and ents == [e + 1] and n_el == 3 and n_nodes == 4
    np.testing.assert_array_equal(xyz, sm.points)  # node tag i + 1 is delvor node i, coordinates exact
    assert counts[2] == 6 and counts[1] == 12
    if version == "4.1":
        assert counts[0] == 8  # the cube's corners are point entities


def test_msh41_entities_bound_each_other(tmp_path):
    sm = cube_surface(2)
    path = tmp_path / "cube.msh"
    delvor.io.write(sm, path)
    gmsh.initialize(interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(str(path))
        # face 0 is x = 0: bounded by the 4 CAD edges with x = 0 at both ends
        bnd = sorted(abs(t) for _, t in gmsh.model.getBoundary([(2, 1)], oriented=False))
        assert bnd == [5, 7, 9, 11]
        ends = sorted(abs(t) for _, t in gmsh.model.getBoundary([(1, 1)], oriented=False))
        assert len(ends) == 2
        # nodes are classified like Gmsh's own meshes: corner, edge interior, face interior
        assert len(gmsh.model.mesh.getNodes(0, 1)[0]) == 1
        assert len(gmsh.model.mesh.getNodes(1, 1)[0]) == 1
        assert len(gmsh.model.mesh.getNodes(2, 1)[0]) == 1
    finally:
        gmsh.finalize()


def test_mesh2d_msh_has_face_and_loop_groups(tmp_path):
    m = plate_with_hole(2)
    path = tmp_path / "plate.msh"
    m.write(path)
    groups, xyz, _ = _gmsh_groups(path)
    assert groups["face_0"][0] == 2 and groups["face_0"][2] == m.n_triangles
    assert groups["loop_0"][2] == int((m.boundary_loop == 0).sum())
    assert groups["loop_1"][2] == int((m.boundary_loop == 1).sum())
    np.testing.assert_array_equal(xyz[:, :2], m.points)
    assert np.all(xyz[:, 2] == 0)


@pytest.mark.parametrize("version", ["4.1", "2.2"])
def test_msh_round_trip_keeps_numbering_and_tags(tmp_path, version):
    sm = cube_surface(3)
    path = tmp_path / "cube.msh"
    sm.write(path, version=version)
    back = delvor.read(path)
    assert isinstance(back, delvor.SurfaceMesh)
    np.testing.assert_array_equal(back.points, sm.points)
    np.testing.assert_array_equal(back.triangles, sm.triangles)
    np.testing.assert_array_equal(back.face_ids, sm.face_ids)
    np.testing.assert_array_equal(back.edges, sm.edges)
    np.testing.assert_array_equal(back.edge_ids, sm.edge_ids)
    m = plate_with_hole(2)
    m.write(tmp_path / "plate.msh", version=version)
    back2 = delvor.read(tmp_path / "plate.msh")
    assert isinstance(back2, delvor.Mesh2D)
    np.testing.assert_array_equal(back2.boundary_loop, m.boundary_loop)
    np.testing.assert_array_equal(back2.neighbors, m.neighbors)


def test_meshio_reads_msh41_with_physical_names(tmp_path):
    meshio = pytest.importorskip("meshio")
    sm = cube_surface(2)
    sm.write(tmp_path / "c.msh")
    mm = meshio.read(tmp_path / "c.msh")
    np.testing.assert_array_equal(mm.points, sm.points)
    assert set(mm.field_data) == {f"face_{i}" for i in range(6)} | {f"edge_{e}" for e in range(12)}


def test_classify_nodes_of_a_lone_closed_edge_has_no_vertex():
    # the plate's two loops are closed chains that meet nothing: curves without bounding points
    m = plate_with_hole(2)
    c = classify_nodes(tagged(m))
    # loop 0 and loop 1 are closed chains meeting nothing: no point entities
    assert len(c["vertices"]) == 0
    assert set(np.unique(c["dim"])) == {1, 2}


def test_msh_has_no_numpy_scalar_reprs(tmp_path):
    # numpy-2 integers as ids and sizes must never reach the text (meshio issue 1499)
    sm = cube_surface(np.int64(2), size=np.float64(2.0))
    for version in ("4.1", "2.2"):
        path = tmp_path / f"c{version}.msh"
        sm.write(path, version=version)
        text = path.read_text()
        assert "np." not in text and "int64" not in text and "float64" not in text


def test_bad_msh_version_is_an_export_error(tmp_path):
    with pytest.raises(delvor.ExportError, match="version"):
        cube_surface(1).write(tmp_path / "c.msh", version="3.0")
    assert list(tmp_path.iterdir()) == []
