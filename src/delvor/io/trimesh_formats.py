"""Triangle-soup formats written through trimesh: ``.stl``, ``.obj``, ``.ply``, ``.glb`` (also ``.off``).

These formats keep the triangles and nodes; only PLY keeps the face id (as a face property ``face_id``, type
``int``). trimesh writes PLY coordinates as 32-bit floats: use it for viewing, not for analysis.
Nodes are written once each and shared, so a closed surface reads back watertight (STL stores corners per
triangle; readers weld them by position).
"""

from __future__ import annotations

import numpy as np

from ._common import atomic_output, require, tagged

__all__ = ["to_trimesh", "write_trimesh"]


def to_trimesh(mesh, **kwargs):
    """A :class:`trimesh.Trimesh` with delvor's nodes and triangles unchanged (``process=False``).

    The CAD face of each triangle is ``face_attributes["face_id"]``; a 2D mesh gets z = 0.
    """
    trimesh = require("trimesh")
    t = tagged(mesh)
    kwargs.setdefault("process", False)
    attrs = dict(kwargs.pop("face_attributes", {}) or {})
    attrs.setdefault("face_id", t.face_ids.astype(np.int64))
    return trimesh.Trimesh(
        vertices=t.points.copy(), faces=t.triangles.copy(), face_attributes=attrs, **kwargs
    )


def write_trimesh(mesh, path, *, file_format: str, **options) -> None:
    """Write through trimesh's exporters, atomically. ``ascii=True`` asks for ASCII STL / PLY."""
    tm = to_trimesh(mesh)
    # PLY has no int64 property type: store the face id as "int"
    tm.face_attributes["face_id"] = np.asarray(tm.face_attributes["face_id"], dtype=np.int32)
    ascii_ = bool(options.pop("ascii", False))
    if file_format == "stl" and ascii_:
        file_format = "stl_ascii"
    if file_format == "ply":
        options.setdefault("encoding", "ascii" if ascii_ else "binary")
    if file_format == "obj":
        options.setdefault("include_normals", False)
        options.setdefault("include_texture", False)
    data = tm.export(file_type=file_format, **options)
    with atomic_output(path) as tmp, open(tmp, "wb") as f:
        f.write(data.encode("ascii") if isinstance(data, str) else data)
