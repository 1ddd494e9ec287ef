"""Export and import of delvor meshes: in-memory conversions and files chosen by extension.

===================  ===============  ========================================================================
extension            written by       what survives
===================  ===============  ========================================================================
``.msh``             delvor           MSH 4.1 (``version="2.2"`` on request): a named physical group per CAD
                                      face (2D) and per CAD edge (1D line elements), with entities
``.inp``             delvor           Abaqus / CalculiX: ``*ELSET`` per face, ``*NSET`` per edge
``.vtu`` ``.vtk``    meshio           cell data ``face_id`` / ``edge_id``, point data ``node_size``
``.xdmf``            meshio + h5py    the same (arrays in a companion ``.h5`` file)
``.med``             meshio + h5py    named families per face and per edge
``.stl`` ``.obj``    trimesh          nodes and triangles (PLY also ``face_id``); a closed surface stays
``.ply`` ``.glb``                     watertight
``.off``
===================  ===============  ========================================================================

A :class:`delvor.Mesh2D` is written with z = 0 and its boundary segments tagged by input loop
(``loop_<id>`` groups, ``loop`` cell data). Every file is written atomically: to a private temporary folder
beside the target, then moved in place with :func:`os.replace`; on any failure nothing is left behind and
:class:`delvor.ExportError` is raised.

Heavy dependencies (meshio, trimesh, pyvista, h5py) are imported only by the function that needs them.
"""

from __future__ import annotations

import contextlib
import inspect
import io
from pathlib import Path

import numpy as np

from ..errors import ExportError, MeshError, MeshFileError
from ._common import as_path, require, triangle_neighbors

__all__ = [
    "MeshFileError",
    "formats",
    "read",
    "read_meshio",
    "to_meshio",
    "to_pyvista",
    "to_trimesh",
    "write",
]


# extension -> (format family, file format passed on)
_WRITERS = {
    ".msh": ("gmsh", "msh"),
    ".inp": ("abaqus", "inp"),
    ".vtu": ("meshio", "vtu"),
    ".vtk": ("meshio", "vtk"),
    ".xdmf": ("meshio", "xdmf"),
    ".xmf": ("meshio", "xdmf"),
    ".med": ("meshio", "med"),
    ".stl": ("trimesh", "stl"),
    ".obj": ("trimesh", "obj"),
    ".ply": ("trimesh", "ply"),
    ".glb": ("trimesh", "glb"),
    ".off": ("trimesh", "off"),
}


def formats() -> list[str]:
    """The file extensions :func:`write` knows."""
    return sorted(_WRITERS)


def to_meshio(mesh, **kwargs):
    """A :class:`meshio.Mesh` with ``face_id`` / ``edge_id`` (``loop``) cell data; see :mod:`.meshio_formats`."""
    from .meshio_formats import to_meshio as _f

    return _f(mesh, **kwargs)


def to_trimesh(mesh, **kwargs):
    """A :class:`trimesh.Trimesh` (``process=False``, ``face_attributes={"face_id": ...}``)."""
    from .trimesh_formats import to_trimesh as _f

    return _f(mesh, **kwargs)


def to_pyvista(mesh, **kwargs):
    """A :class:`pyvista.PolyData` with cell data ``face_id``; ``edges=True`` adds the CAD edges as lines."""
    from ._pyvista import to_pyvista as _f

    return _f(mesh, **kwargs)


def _format_of(path: Path, file_format: str | None) -> tuple[str, str, str]:
    ext = ("." + file_format.lower().lstrip(".")) if file_format else path.suffix.lower()
    if ext not in _WRITERS:
        known = ", ".join(formats())
        what = (
            f"format {file_format!r}"
            if file_format
            else f"extension {path.suffix!r}"
            if path.suffix
            else "no extension"
        )
        raise ExportError(f"cannot write {path}: unknown {what} (known: {known})")
    family, fmt = _WRITERS[ext]
    return ext, family, fmt


def write(mesh, path, *, file_format: str | None = None, **options) -> None:
    """Write ``mesh`` (SurfaceMesh or Mesh2D) to ``path``, the format chosen by its extension.

    ``file_format`` overrides the extension (``"msh"``, ``"vtu"``, ...). Options by format:
    ``.msh``: ``version="4.1"`` | ``"2.2"``; ``.inp``: ``element_type``, ``heading``; ``.vtk``:
    ``binary``; ``.vtu``: ``compression``; ``.xdmf``: ``data_format``; ``.stl`` / ``.ply``: ``ascii``.
    Raises :class:`delvor.ExportError` (nothing is left behind).
    """
    p = as_path(path)
    _, family, fmt = _format_of(p, file_format)
    if family == "gmsh":
        from .gmsh import write_msh as writer
    elif family == "abaqus":
        from .abaqus import write_inp as writer
    elif family == "meshio":
        from .meshio_formats import write_meshio

        return write_meshio(mesh, p, file_format=fmt, **options)
    else:
        from .trimesh_formats import write_trimesh

        return write_trimesh(mesh, p, file_format=fmt, **options)
    try:
        inspect.signature(writer).bind(mesh, p, **options)
    except TypeError:
        allowed = [k for k, v in inspect.signature(writer).parameters.items() if v.kind == v.KEYWORD_ONLY]
        bad = ", ".join(sorted(set(options) - set(allowed)))
        raise ExportError(
            f"unknown option for {p.suffix or fmt} files: {bad} (allowed: {', '.join(allowed)})"
        ) from None
    writer(mesh, p, **options)


# ------------------------------------------------------------------------------------------------------
# reading


def read(path):
    """Read a mesh file back as a :class:`delvor.SurfaceMesh`, or a :class:`delvor.Mesh2D` where it was one.

    Face ids come from ``face_id`` cell data (vtu, vtk, xdmf), from ``face_<id>`` groups (msh, med, inp)
    or from PLY's ``face_id``; CAD edges from ``edge_id`` cell data, ``edge_<id>`` groups or, in ``.inp``,
    from the node sets. A file whose groups are ``loop_<id>`` (written from a Mesh2D) gives a Mesh2D.
    Where the file has no ``node_size``, it is estimated as the mean length of the sides at each node.
    Formats without tags (stl, obj, ...) give one face 0 and no edges.
    """
    p = as_path(path)
    if not p.is_file():
        raise MeshFileError(f"no such mesh file: {p}")
    ext = p.suffix.lower()
    try:
        if ext == ".msh":
            return _from_msh(p)
        if ext in (".stl", ".obj", ".ply", ".glb", ".off"):
            return _from_trimesh(p)
        return _from_meshio(read_meshio(p), p)
    except MeshError:
        raise
    except Exception as exc:  # noqa: BLE001 - a reader's own error: corrupt or foreign file
        raise MeshFileError(f"cannot read {p}: {type(exc).__name__}: {exc}") from None


def read_meshio(path):
    """Any file meshio reads, as a :class:`meshio.Mesh` (errors become :class:`MeshFileError`)."""
    meshio = require("meshio")
    p = as_path(path)
    if not p.is_file():
        raise MeshFileError(f"no such mesh file: {p}")
    # meshio prints its own messages and calls sys.exit(1) when no reader accepts a file
    said = io.StringIO()
    try:
        with contextlib.redirect_stdout(said), contextlib.redirect_stderr(said):
            return meshio.read(str(p))
    except (Exception, SystemExit) as exc:  # noqa: BLE001 - any meshio failure means an unreadable file
        why = f"{type(exc).__name__}: {exc}" if not isinstance(exc, SystemExit) else ""
        why = (
            why or " ".join(said.getvalue().split()).removeprefix("Error: ") or "not a mesh file meshio reads"
        )
        raise MeshFileError(f"cannot read {p}: {why}") from None


def _name_id(name: str, prefixes: tuple[str, ...]) -> tuple[str, int] | None:
    for pre in prefixes:
        if name.lower().startswith(pre + "_") and name[len(pre) + 1 :].isdigit():
            return pre, int(name[len(pre) + 1 :])
    return None


def _from_msh(p: Path):
    from .gmsh import _NotHandled, read_msh

    try:
        d = read_msh(p)
    except _NotHandled:
        return _from_meshio(read_meshio(p), p)
    names = d["names"]
    face_map = {tag: _name_id(nm, ("face",)) for (dim, tag), nm in names.items() if dim == 2}
    seg_map = {tag: _name_id(nm, ("edge", "loop")) for (dim, tag), nm in names.items() if dim == 1}

    def ids(tags, mapping):
        out = np.asarray(tags, dtype=np.int64) - 1
        for tag, got in mapping.items():
            if got is not None:
                out[np.asarray(tags) == tag] = got[1]
        return np.maximum(out, 0)

    is_2d = any(v is not None and v[0] == "loop" for v in seg_map.values())
    return _assemble(
        p,
        d["points"],
        d["triangles"],
        ids(d["triangle_physical"], face_map),
        d["segments"],
        ids(d["segment_physical"], seg_map),
        None,
        is_2d,
    )


def _from_trimesh(p: Path):
    trimesh = require("trimesh")
    ext = p.suffix.lower()
    tm = trimesh.load(str(p), force="mesh", process=False)
    if ext == ".stl":
        tm.merge_vertices()
    fid = tm.face_attributes.get("face_id") if hasattr(tm, "face_attributes") else None
    raw = (tm.metadata or {}).get("_ply_raw", {}).get("face", {}).get("data")
    if (
        fid is None
        and raw is not None
        and "face_id" in (getattr(raw, "dtype", None) and raw.dtype.names or ())
    ):
        fid = np.asarray(raw["face_id"]).reshape(-1)
    if fid is None or len(fid) != len(tm.faces):
        fid = np.zeros(len(tm.faces), dtype=np.int64)
    return _assemble(
        p, np.asarray(tm.vertices), np.asarray(tm.faces), fid, np.zeros((0, 2)), np.zeros(0), None, False
    )


def _from_meshio(mm, p: Path):
    pts = np.asarray(mm.points, dtype=np.float64)
    tri_parts, tri_ids, seg_parts, seg_ids = [], [], [], []
    cd = mm.cell_data
    field = {str(k): v for k, v in (mm.field_data or {}).items()}
    phys_names = {}
    for nm, v in field.items():
        v = np.asarray(v).reshape(-1)
        if len(v) >= 2:
            phys_names[(int(v[1]), int(v[0]))] = nm
    cell_tags = getattr(mm, "cell_tags", {}) or {}
    group_names = list(field) + list(mm.cell_sets or {}) + list(getattr(mm, "point_sets", {}) or {})
    group_names += [str(n) for names in cell_tags.values() for n in names]
    is_2d = "loop" in cd or any(_name_id(str(n), ("loop",)) for n in group_names)
    for b, block in enumerate(mm.cells):
        if block.type not in ("triangle", "line"):
            continue
        data = np.asarray(block.data, dtype=np.int64)
        n = len(data)
        tag = None
        if block.type == "triangle" and "face_id" in cd:
            tag = np.asarray(cd["face_id"][b], dtype=np.int64)
        elif block.type == "line" and ("edge_id" in cd or "loop" in cd):
            tag = np.asarray(cd["edge_id" if "edge_id" in cd else "loop"][b], dtype=np.int64)
        elif "gmsh:physical" in cd:
            dim = 2 if block.type == "triangle" else 1
            raw = np.asarray(cd["gmsh:physical"][b], dtype=np.int64)
            tag = raw - 1
            for v in np.unique(raw):
                got = _name_id(phys_names.get((dim, int(v)), ""), ("face", "edge", "loop"))
                if got:
                    tag[raw == v] = got[1]
        elif "cell_tags" in cd:
            raw = np.asarray(cd["cell_tags"][b], dtype=np.int64)
            tag = np.zeros(n, dtype=np.int64)
            for v in np.unique(raw):
                for nm in cell_tags.get(int(v), []):
                    got = _name_id(str(nm), ("face", "edge", "loop"))
                    if got:
                        tag[raw == v] = got[1]
        if tag is None:
            tag = np.zeros(n, dtype=np.int64)
            for nm, sets in (mm.cell_sets or {}).items():
                got = _name_id(str(nm), ("face",))
                if got and b < len(sets) and sets[b] is not None and len(sets[b]):
                    tag[np.asarray(sets[b], dtype=np.int64)] = got[1]
        if block.type == "triangle":
            tri_parts.append(data)
            tri_ids.append(tag)
        else:
            seg_parts.append(data)
            seg_ids.append(tag)
    if not tri_parts:
        raise MeshFileError(
            f"{p} holds no triangles (cells: {', '.join(c.type for c in mm.cells) or 'none'})"
        )
    tri = np.concatenate(tri_parts)
    fid = np.maximum(np.concatenate(tri_ids), 0)
    if seg_parts:
        seg = np.concatenate(seg_parts)
        sid = np.maximum(np.concatenate(seg_ids), 0)
    else:
        seg, sid = _segments_from_point_sets(mm, tri, fid, is_2d)
    ns = mm.point_data.get("node_size") if mm.point_data else None
    return _assemble(p, pts, tri, fid, seg, sid, ns, is_2d)


def _segments_from_point_sets(mm, tri, fid, is_2d):
    """Rebuild the segments of each ``edge_<id>`` / ``loop_<id>`` node set (Abaqus files have no lines).

    A segment is a triangle side with both nodes in the set that lies on the mesh boundary or between two
    faces (a side inside one face is not on a CAD edge).
    """
    sets = {}
    for nm, nodes in (getattr(mm, "point_sets", {}) or {}).items():
        got = _name_id(str(nm), ("edge", "loop"))
        if got:
            sets[got[1]] = np.asarray(nodes, dtype=np.int64)
    if not sets:
        return np.zeros((0, 2), dtype=np.int64), np.zeros(0, dtype=np.int64)
    sides = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
    side_face = np.tile(fid, 3)
    key = np.sort(sides, axis=1)
    uniq, inv, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    inv = inv.reshape(-1)
    fmin = np.full(len(uniq), np.iinfo(np.int64).max)
    fmax = np.full(len(uniq), -1)
    np.minimum.at(fmin, inv, side_face)
    np.maximum.at(fmax, inv, side_face)
    on_cad = (counts == 1) | (fmin != fmax)
    first = np.full(len(uniq), -1)
    first[inv[::-1]] = np.arange(len(sides))[::-1]
    segs, ids = [], []
    n = int(max(tri.max(), max(s.max() for s in sets.values() if len(s)) if sets else 0)) + 1
    for e in sorted(sets):
        member = np.zeros(n, dtype=bool)
        member[sets[e]] = True
        pick = on_cad & member[uniq[:, 0]] & member[uniq[:, 1]]
        s = sides[first[pick]]  # keep the orientation of the first triangle side
        segs.append(s)
        ids.append(np.full(len(s), e))
    return np.concatenate(segs), np.concatenate(ids)


def _estimate_node_size(points, triangles) -> np.ndarray:
    n = len(points)
    sides = np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    length = np.linalg.norm(points[sides[:, 0]] - points[sides[:, 1]], axis=1)
    total = np.bincount(sides.reshape(-1), weights=np.repeat(length, 2), minlength=n)
    count = np.bincount(sides.reshape(-1), minlength=n)
    return np.where(count > 0, total / np.maximum(count, 1), np.nan)


def _assemble(p, points, tri, fid, seg, sid, node_size, is_2d):
    from ..mesh2d import Mesh2D
    from ..surface import SurfaceMesh

    points = np.asarray(points, dtype=np.float64)
    if points.ndim == 2 and points.shape[1] == 2:
        points = np.column_stack([points, np.zeros(len(points))])
    points = points.reshape(-1, 3)
    tri = np.asarray(tri, dtype=np.int64).reshape(-1, 3)
    seg = np.asarray(seg, dtype=np.int64).reshape(-1, 2)
    fid = np.asarray(fid, dtype=np.int64).reshape(-1)
    sid = np.asarray(sid, dtype=np.int64).reshape(-1)
    estimated = node_size is None
    ns = (
        _estimate_node_size(points, tri) if estimated else np.asarray(node_size, dtype=np.float64).reshape(-1)
    )
    info = {"source": str(p), "node_size_estimated": estimated}
    if is_2d and np.all(points[:, 2] == 0):
        # a 2D mesh: boundary nodes first is the writer's order; count them
        nb = len(np.unique(seg)) if len(seg) else 0
        return Mesh2D(
            points=points[:, :2].copy(),
            triangles=tri,
            neighbors=triangle_neighbors(tri),
            boundary=seg,
            boundary_loop=sid,
            n_boundary_nodes=nb,
            node_size=ns,
            info=info,
        )
    return SurfaceMesh(
        points=points, triangles=tri, face_ids=fid, edges=seg, edge_ids=sid, node_size=ns, info=info
    )
