"""Abaqus / CalculiX input files (``.inp``), written directly.

* ``*NODE``: node ``i`` of delvor is node ``i + 1``; a :class:`delvor.Mesh2D` writes x, y only.
* ``*ELEMENT``: every triangle, element ``j + 1`` for triangle ``j``; type ``S3`` (3-node shell) for a
  surface mesh, ``CPS3`` (plane stress) for a 2D mesh, or what ``element_type`` says (``M3D3``, ``CPE3``,
  ``CAX3``, ...).
* ``*ELSET, ELSET=face_<id>``: the elements of each CAD face; ``*ELSET, ELSET=all_faces`` all of them.
* ``*NSET, NSET=edge_<id>``: the nodes of each CAD edge (``loop_<id>`` for the loops of a 2D mesh), so
  loads and boundary conditions can be put on edges. No line elements are written: they would become
  structural elements in the solver.

Lists hold at most 16 numbers a line, as Abaqus requires.
"""

from __future__ import annotations

import numpy as np

from .. import __version__
from ..errors import ExportError
from ._common import atomic_output, tagged, write_rows

__all__ = ["write_inp"]


def _id_lines(f, ids: np.ndarray) -> None:
    """A set's members, 16 a line."""
    ids = np.asarray(ids, dtype=np.int64).reshape(-1)
    full = len(ids) // 16 * 16
    write_rows(f, ids[:full].reshape(-1, 16), ", ".join(["%d"] * 16) + "\n")
    if full < len(ids):
        f.write(", ".join(str(int(x)) for x in ids[full:]) + "\n")


def write_inp(mesh, path, *, element_type: str | None = None, heading: str | None = None) -> None:
    """Write ``mesh`` as an Abaqus / CalculiX ``.inp`` file with an element set per face, a node set per edge."""
    t = tagged(mesh)
    etype = (element_type or ("CPS3" if t.is_2d else "S3")).upper()
    if not etype.isalnum():
        raise ExportError(f"invalid Abaqus element type {element_type!r}")
    n, m = len(t.points), len(t.triangles)
    with atomic_output(path) as tmp, open(tmp, "w", encoding="ascii", newline="\n") as f:
        f.write("*HEADING\n")
        f.write((heading or f"delvor {__version__}: {n} nodes, {m} triangles").replace("\n", " ") + "\n")
        f.write(f"** faces: {len(t.face_list)}, {t.segment_kind}s: {len(t.segment_list)}\n")
        f.write("*NODE\n")
        if n:
            ids = np.arange(1, n + 1)
            if t.is_2d:
                write_rows(f, np.column_stack([ids, t.points[:, :2]]), "%d, %.17g, %.17g\n")
            else:
                write_rows(f, np.column_stack([ids, t.points]), "%d, %.17g, %.17g, %.17g\n")
        f.write(f"*ELEMENT, TYPE={etype}, ELSET=all_faces\n")
        if m:
            write_rows(f, np.column_stack([np.arange(1, m + 1), t.triangles + 1]), "%d, %d, %d, %d\n")
        order = np.argsort(t.face_ids, kind="stable")
        fid_sorted = t.face_ids[order]
        for i in t.face_list:
            a, b = np.searchsorted(fid_sorted, [i, i + 1])
            f.write(f"*ELSET, ELSET={t.face_name(i)}\n")
            _id_lines(f, np.sort(order[a:b]) + 1)
        for e in t.segment_list:
            nodes = np.unique(t.segments[t.segment_ids == e])
            f.write(f"*NSET, NSET={t.segment_name(e)}\n")
            _id_lines(f, nodes + 1)
