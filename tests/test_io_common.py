"""Writing is atomic, errors are ExportError / MeshFileError, and nothing is left behind on failure."""

from __future__ import annotations

import os
import stat

import numpy as np
import pytest

import delvor
from delvor.io import MeshFileError, formats, write
from delvor.io._common import atomic_output
from delvor.io._samples import cube_surface, plate_with_hole
from delvor.surface import SurfaceMesh


def test_every_known_extension_writes_one_file(tmp_path):
    sm = cube_surface(1)
    for ext in formats():
        if ext in (".xdmf", ".xmf", ".med"):
            pytest.importorskip("h5py")
        write(sm, tmp_path / f"x{ext}")
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == sorted([f"x{e}" for e in formats()] + ["x.h5"])  # xdmf and xmf share x.h5


def test_unknown_extension_and_option_are_export_errors(tmp_path):
    sm = cube_surface(1)
    with pytest.raises(delvor.ExportError, match="unknown extension '.xyz'"):
        sm.write(tmp_path / "a.xyz")
    with pytest.raises(delvor.ExportError, match="no extension"):
        sm.write(tmp_path / "a")
    with pytest.raises(delvor.ExportError, match="unknown option for .msh files: colour"):
        sm.write(tmp_path / "a.msh", colour="red")
    with pytest.raises(delvor.ExportError):
        sm.write(tmp_path / "a.vtu", colour="red")  # refused by meshio's writer
    sm.write(tmp_path / "a.dat", file_format="msh")
    assert (tmp_path / "a.dat").read_text().startswith("$MeshFormat\n4.1")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.dat"]


def test_missing_folder_is_an_export_error(tmp_path):
    with pytest.raises(delvor.ExportError, match="does not exist"):
        cube_surface(1).write(tmp_path / "nope" / "a.msh")
    assert list(tmp_path.iterdir()) == []


def test_failure_leaves_nothing_and_keeps_the_old_file(tmp_path):
    target = tmp_path / "a.msh"
    target.write_text("old contents")
    with pytest.raises(delvor.ExportError, match="boom"), atomic_output(target) as tmp:
        tmp.write_text("half a file")
        raise RuntimeError("boom")
    assert target.read_text() == "old contents"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.msh"]
    # a companion file written before the failure is removed too
    with pytest.raises(delvor.ExportError), atomic_output(tmp_path / "b.xdmf") as tmp:
        (tmp.parent / "b.h5").write_bytes(b"x")
        raise ValueError("late failure")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.msh"]


def test_success_replaces_the_old_file_with_normal_permissions(tmp_path):
    target = tmp_path / "a.msh"
    target.write_text("old")
    cube_surface(1).write(target)
    assert target.read_text().startswith("$MeshFormat")
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(os.stat(target).st_mode) == 0o666 & ~umask  # not a private 0600 temp file


def test_invalid_mesh_is_refused_before_any_file(tmp_path):
    sm = cube_surface(1)
    bad = SurfaceMesh(
        points=sm.points,
        triangles=np.vstack([sm.triangles, [[0, 1, 99]]]),
        face_ids=np.append(sm.face_ids, 0),
        edges=sm.edges,
        edge_ids=sm.edge_ids,
        node_size=sm.node_size,
    )
    for ext in (".msh", ".vtu", ".stl", ".inp"):
        with pytest.raises(delvor.ExportError, match="node 99"):
            bad.write(tmp_path / f"bad{ext}")
    nan = SurfaceMesh(
        points=np.where(np.arange(8)[:, None] == 3, np.nan, sm.points),
        triangles=sm.triangles,
        face_ids=sm.face_ids,
        edges=sm.edges,
        edge_ids=sm.edge_ids,
        node_size=sm.node_size,
    )
    with pytest.raises(delvor.ExportError, match="node 3"):
        nan.write(tmp_path / "nan.msh")
    with pytest.raises(delvor.ExportError, match="cannot export a dict"):
        write({}, tmp_path / "x.msh")
    assert list(tmp_path.iterdir()) == []


def test_read_errors_are_mesh_file_errors(tmp_path):
    with pytest.raises(MeshFileError, match="no such mesh file"):
        delvor.read(tmp_path / "missing.vtu")
    (tmp_path / "junk.vtu").write_text("<not really xml")
    with pytest.raises(MeshFileError, match="cannot read"):
        delvor.read(tmp_path / "junk.vtu")
    (tmp_path / "junk.msh").write_text("hello\n")
    with pytest.raises(delvor.MeshError):
        delvor.read(tmp_path / "junk.msh")
    assert issubclass(MeshFileError, delvor.MeshError)


def test_numpy_int32_inputs_export_everywhere(tmp_path):
    sm = cube_surface(2)
    small = SurfaceMesh(
        points=sm.points.astype(np.float32),
        triangles=sm.triangles.astype(np.int32),
        face_ids=sm.face_ids.astype(np.int32),
        edges=sm.edges.astype(np.uint32),
        edge_ids=sm.edge_ids.astype(np.int16),
        node_size=sm.node_size,
    )
    for ext in (".msh", ".inp", ".vtu", ".obj"):
        small.write(tmp_path / f"s{ext}")
        back = delvor.read(tmp_path / f"s{ext}")
        np.testing.assert_array_equal(back.triangles, sm.triangles)
    text = (tmp_path / "s.msh").read_text() + (tmp_path / "s.inp").read_text()
    assert "np." not in text


def test_methods_on_the_values_delegate_to_delvor_io(tmp_path):
    m = plate_with_hole(2)
    m.write(tmp_path / "p.msh", version="2.2")
    assert (tmp_path / "p.msh").read_text().startswith("$MeshFormat\n2.2")
