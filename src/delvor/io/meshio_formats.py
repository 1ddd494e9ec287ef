"""Formats written through meshio: VTK XML (``.vtu``), legacy VTK (``.vtk``), XDMF (``.xdmf``), MED (``.med``).

Cells: one ``triangle`` block and one ``line`` block (the segments on CAD edges, or the boundary segments
of a 2D mesh). Cell data, int32, on both blocks:

* ``face_id``: the CAD face of each triangle (-1 on lines);
* ``edge_id``: the CAD edge of each line (-1 on triangles) — for a 2D mesh this array is ``loop``.

Point data ``node_size`` (the target edge length at each node) where the mesh has it. ParaView colours by
``face_id`` directly. MED stores the same groups as families (``face_<id>``, ``edge_<id>``) in
``cell_tags``, which Salome and code_aster read as named groups.

XDMF keeps its arrays in a companion ``.h5`` file by default (``data_format="HDF"``; h5py is needed even for
``data_format="XML"``). Both files are written atomically.
"""

from __future__ import annotations

import numpy as np

from ._common import Tagged, atomic_output, require, tagged

__all__ = ["to_meshio", "write_meshio"]


def to_meshio(mesh, *, lines: bool = True, point_data: bool = True):
    """A :class:`meshio.Mesh` of ``mesh``: triangles (+ line cells) with ``face_id`` / ``edge_id`` cell data.

    A :class:`delvor.Mesh2D` gets z = 0 and its boundary segments tagged by loop (cell data ``loop``).
    """
    meshio = require("meshio")
    t = tagged(mesh)
    return _build(meshio, t, lines=lines, point_data=point_data)


def _build(meshio, t: Tagged, *, lines: bool = True, point_data: bool = True, med: bool = False):
    cells = [("triangle", t.triangles)]
    m, k = len(t.triangles), len(t.segments)
    fid = t.face_ids.astype(np.int32)
    sid = t.segment_ids.astype(np.int32)
    with_lines = lines and k > 0
    if with_lines:
        cells.append(("line", t.segments))
    if med:
        # MED families: negative numbers for cells; faces -1 - id, segments after all faces
        base = (int(t.face_ids.max()) + 1) if m else 0
        data = {"cell_tags": [(-1 - fid).astype(np.int32)]}
        names = {-1 - i: [t.face_name(i)] for i in t.face_list}
        if with_lines:
            data["cell_tags"].append((-1 - base - sid).astype(np.int32))
            names.update({-1 - base - e: [t.segment_name(e)] for e in t.segment_list})
    else:
        data = {"face_id": [fid], t.segment_data_name: [np.full(m, -1, dtype=np.int32)]}
        if with_lines:
            data["face_id"].append(np.full(k, -1, dtype=np.int32))
            data[t.segment_data_name].append(sid)
        else:
            del data[t.segment_data_name]
    pdata = {}
    if point_data and t.node_size is not None:
        pdata["node_size"] = np.asarray(t.node_size, dtype=np.float64)
    out = meshio.Mesh(np.ascontiguousarray(t.points), cells, point_data=pdata, cell_data=data)
    if med:
        out.cell_tags = {int(key): [str(v) for v in val] for key, val in names.items()}
        out.point_tags = {}
    return out


def write_meshio(mesh, path, *, file_format: str, **options) -> None:
    """Write through meshio (``file_format``: ``"vtu"``, ``"vtk"``, ``"xdmf"``, ``"med"``), atomically.

    Options go to meshio's writer: ``binary`` (vtk), ``compression`` (vtu), ``data_format`` (xdmf).
    """
    meshio = require("meshio")
    if file_format in ("xdmf", "med"):
        require("h5py")
    t = tagged(mesh)
    # the MED writer needs a mesh with no point data of its own (families only)
    mm = _build(meshio, t, med=file_format == "med", point_data=file_format != "med")
    with atomic_output(path) as tmp:
        meshio.write(str(tmp), mm, file_format=file_format, **options)
