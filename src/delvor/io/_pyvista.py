"""pyvista views of a mesh: what :mod:`delvor.io.plot` draws, and what ``to_pyvista`` returns."""

from __future__ import annotations

import numpy as np

from ._common import require, tagged

__all__ = ["cad_edge_lines", "to_pyvista"]


def to_pyvista(mesh, *, edges: bool = False):
    """A :class:`pyvista.PolyData` of the triangles with cell data ``face_id`` (one value per triangle).

    With ``edges=True`` the segments on CAD edges are added as line cells. VTK orders a PolyData's cells
    lines first, so then cell ``k < K`` is segment ``k`` and cell ``K + j`` is triangle ``j``; ``face_id``
    is -1 on lines and ``edge_id`` (``loop`` for a 2D mesh) is -1 on triangles.
    """
    pv = require("pyvista", extra="viz")
    t = tagged(mesh)
    m, k = len(t.triangles), len(t.segments)
    faces = np.column_stack([np.full(m, 3, dtype=np.int64), t.triangles]).reshape(-1)
    if edges and k:
        lines = np.column_stack([np.full(k, 2, dtype=np.int64), t.segments]).reshape(-1)
        poly = pv.PolyData(t.points.copy(), faces=faces, lines=lines)
        poly.cell_data["face_id"] = np.concatenate([np.full(k, -1), t.face_ids]).astype(np.int32)
        poly.cell_data[t.segment_data_name] = np.concatenate([t.segment_ids, np.full(m, -1)]).astype(np.int32)
    else:
        poly = pv.PolyData(t.points.copy(), faces=faces)
        poly.cell_data["face_id"] = t.face_ids.astype(np.int32)
    if t.node_size is not None:
        poly.point_data["node_size"] = t.node_size
    return poly


def cad_edge_lines(mesh):
    """The segments on CAD edges (boundary segments of a 2D mesh) as a line-only :class:`pyvista.PolyData`."""
    pv = require("pyvista", extra="viz")
    t = tagged(mesh)
    k = len(t.segments)
    lines = np.column_stack([np.full(k, 2, dtype=np.int64), t.segments]).reshape(-1)
    poly = pv.PolyData(t.points.copy(), lines=lines if k else None)
    if k:
        poly.cell_data[t.segment_data_name] = t.segment_ids.astype(np.int32)
    return poly
