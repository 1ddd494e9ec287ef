"""What every format module shares: one tagged view of a mesh, atomic writing, optional imports.

A :class:`Tagged` is the export view of either result type:

================  ==========================================  ==========================================
                  :class:`delvor.SurfaceMesh`                 :class:`delvor.Mesh2D`
================  ==========================================  ==========================================
points            (N, 3) as is                                (N, 2) padded with z = 0
triangles         one CAD face id each (``face_ids``)          all face 0
segments          the mesh segments on CAD edges               the boundary segments
segment ids       CAD edge ids (``edge_ids``)                  input loop ids (``boundary_loop``)
group names       ``face_<id>``, ``edge_<id>``                 ``face_0``, ``loop_<id>``
================  ==========================================  ==========================================

Ids are the 0-based ids delvor uses; formats that need positive tags (Gmsh) add one.
"""

from __future__ import annotations

import contextlib
import importlib
import os
import shutil
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ExportError

__all__ = ["Tagged", "as_path", "atomic_output", "require", "tagged"]


@dataclass(frozen=True)
class Tagged:
    """A triangle mesh with a face id per triangle and tagged line segments, ready for any format."""

    points: np.ndarray  # (N, 3) float64
    triangles: np.ndarray  # (M, 3) int64
    face_ids: np.ndarray  # (M,) int64
    segments: np.ndarray  # (K, 2) int64
    segment_ids: np.ndarray  # (K,) int64
    node_size: np.ndarray | None  # (N,) float64
    is_2d: bool  # came from a Mesh2D: segment ids are loops, z is 0

    @property
    def segment_kind(self) -> str:
        """``"loop"`` for a 2D mesh (segments tagged by input loop), else ``"edge"`` (CAD edges)."""
        return "loop" if self.is_2d else "edge"

    @property
    def segment_data_name(self) -> str:
        """Cell-data name of the segment tag: ``"loop"`` (2D) or ``"edge_id"`` (surface)."""
        return "loop" if self.is_2d else "edge_id"

    def face_name(self, i: int) -> str:
        return f"face_{int(i)}"

    def segment_name(self, i: int) -> str:
        return f"{self.segment_kind}_{int(i)}"

    @property
    def face_list(self) -> list[int]:
        return [int(i) for i in np.unique(self.face_ids)]

    @property
    def segment_list(self) -> list[int]:
        return [int(i) for i in np.unique(self.segment_ids)]


def tagged(mesh) -> Tagged:
    """The export view of a :class:`delvor.SurfaceMesh` or :class:`delvor.Mesh2D` (validated)."""
    from ..mesh2d import Mesh2D
    from ..surface import SurfaceMesh

    if isinstance(mesh, Tagged):
        return mesh
    if isinstance(mesh, SurfaceMesh):
        pts = np.asarray(mesh.points, dtype=np.float64).reshape(-1, 3)
        t = Tagged(
            points=pts,
            triangles=np.asarray(mesh.triangles, dtype=np.int64).reshape(-1, 3),
            face_ids=np.asarray(mesh.face_ids, dtype=np.int64).reshape(-1),
            segments=np.asarray(mesh.edges, dtype=np.int64).reshape(-1, 2),
            segment_ids=np.asarray(mesh.edge_ids, dtype=np.int64).reshape(-1),
            node_size=_node_size(mesh, len(pts)),
            is_2d=False,
        )
    elif isinstance(mesh, Mesh2D):
        p2 = np.asarray(mesh.points, dtype=np.float64).reshape(-1, 2)
        pts = np.zeros((len(p2), 3))
        pts[:, :2] = p2
        tri = np.asarray(mesh.triangles, dtype=np.int64).reshape(-1, 3)
        t = Tagged(
            points=pts,
            triangles=tri,
            face_ids=np.zeros(len(tri), dtype=np.int64),
            segments=np.asarray(mesh.boundary, dtype=np.int64).reshape(-1, 2),
            segment_ids=np.asarray(mesh.boundary_loop, dtype=np.int64).reshape(-1),
            node_size=_node_size(mesh, len(pts)),
            is_2d=True,
        )
    else:
        raise ExportError(f"cannot export a {type(mesh).__name__}: expected a delvor SurfaceMesh or Mesh2D")
    _validate(t)
    return t


def _node_size(mesh, n: int) -> np.ndarray | None:
    ns = getattr(mesh, "node_size", None)
    if ns is None:
        return None
    ns = np.asarray(ns, dtype=np.float64).reshape(-1)
    return ns if len(ns) == n else None


def _validate(t: Tagged) -> None:
    n = len(t.points)
    if len(t.face_ids) != len(t.triangles):
        raise ExportError(f"{len(t.face_ids)} face ids for {len(t.triangles)} triangles")
    if len(t.segment_ids) != len(t.segments):
        raise ExportError(f"{len(t.segment_ids)} segment ids for {len(t.segments)} segments")
    for name, a in (("triangles", t.triangles), ("segments", t.segments)):
        if a.size and (a.min() < 0 or a.max() >= n):
            raise ExportError(
                f"{name} refer to node {int(a.max() if a.max() >= n else a.min())}, but the mesh has {n} nodes"
            )
    if not np.all(np.isfinite(t.points)):
        bad = int(np.flatnonzero(~np.all(np.isfinite(t.points), axis=1))[0])
        raise ExportError(f"node {bad} has a non-finite coordinate {t.points[bad].tolist()}")
    for name, a in (("face ids", t.face_ids), ("segment ids", t.segment_ids)):
        if a.size and a.min() < 0:
            raise ExportError(f"negative {name} ({int(a.min())}) cannot be exported")


def require(module: str, extra: str = "io"):
    """Import an optional dependency, or raise :class:`ExportError` naming the extra that installs it."""
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise ExportError(
            f"{module.split('.')[0]} is needed for this (pip install 'delvor[{extra}]'): {exc}"
        ) from None


def as_path(path) -> Path:
    try:
        return Path(os.fspath(path))
    except TypeError:
        raise ExportError(f"not a file path: {path!r}") from None


@contextlib.contextmanager
def atomic_output(path) -> Iterator[Path]:
    """Yield a temporary path with the same file name in a private folder beside ``path``.

    The writer writes there (and may add companion files, e.g. the ``.h5`` of an XDMF file, next to it).
    On success every file written is moved beside ``path`` with :func:`os.replace`, the main file last, so a
    reader never sees a half-written file. On any failure nothing new is left behind and the error becomes a
    :class:`delvor.ExportError` (a ``MeshError`` raised inside passes through unchanged).
    """
    target = as_path(path)
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        raise ExportError(f"cannot write {target}: folder {folder} does not exist")
    if target.is_dir():
        raise ExportError(f"cannot write {target}: it is a folder")
    try:
        tmpdir = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".tmp", dir=folder))
    except OSError as exc:
        raise ExportError(f"cannot write {target}: {exc.strerror or exc}") from None
    moved: list[Path] = []
    try:
        tmp = tmpdir / target.name
        try:
            yield tmp
        except ExportError:
            raise
        except Exception as exc:
            from ..errors import MeshError

            if isinstance(exc, MeshError):
                raise
            raise ExportError(f"cannot write {target}: {type(exc).__name__}: {exc}") from exc
        if not tmp.is_file():
            raise ExportError(f"cannot write {target}: the writer produced no file")
        companions = [p for p in tmpdir.iterdir() if p.name != target.name]
        try:
            for p in companions:
                dest = folder / p.name
                os.replace(p, dest)
                moved.append(dest)
            os.replace(tmp, target)
        except OSError as exc:
            for dest in moved:
                with contextlib.suppress(OSError):
                    dest.unlink()
            raise ExportError(f"cannot write {target}: {exc.strerror or exc}") from None
    finally:
        shutil.rmtree(tmpdir, ignore_errors=True)


def runs(keys: np.ndarray) -> list[tuple[int, int]]:
    """Half-open index ranges ``[start, stop)`` of consecutive equal entries of ``keys`` (1D or rows)."""
    k = np.asarray(keys)
    n = len(k)
    if n == 0:
        return []
    diff = k[1:] != k[:-1]
    if diff.ndim > 1:
        diff = diff.any(axis=1)
    starts = np.concatenate([[0], np.flatnonzero(diff) + 1])
    stops = np.concatenate([starts[1:], [n]])
    return [(int(a), int(b)) for a, b in zip(starts, stops)]


def triangle_neighbors(triangles: np.ndarray) -> np.ndarray:
    """``neighbors[j, i]``: the triangle across side ``i`` (corner ``i`` to ``i + 1``) of triangle ``j``, or -1.

    A side shared by more than two triangles (non-manifold) is given no neighbour.
    """
    tri = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    m = len(tri)
    nb = np.full((m, 3), -1, dtype=np.int64)
    if m == 0:
        return nb
    a = tri.reshape(-1)
    b = tri[:, [1, 2, 0]].reshape(-1)
    n = int(tri.max()) + 1
    key = np.minimum(a, b) * n + np.maximum(a, b)
    order = np.argsort(key, kind="stable")
    k = key[order]
    same = k[1:] == k[:-1]
    # exactly two sides share a key: not three
    pair = same.copy()
    if len(same) > 1:
        pair[1:] &= ~same[:-1]
        pair[:-1] &= ~same[1:]
    i0 = order[:-1][pair]
    i1 = order[1:][pair]
    nb.reshape(-1)[i0] = i1 // 3
    nb.reshape(-1)[i1] = i0 // 3
    return nb


def write_rows(f, rows: np.ndarray, row_format: str, chunk: int = 65536) -> None:
    """Write the rows of a 2D array with a %-format for one row (e.g. ``"%d %d %d\\n"``).

    Values go through ``tolist()`` first, so only plain Python numbers are formatted: never the ``repr`` of
    a numpy scalar (``np.int64(7)``, meshio issue 1499). About five times faster than ``numpy.savetxt``.
    """
    a = np.asarray(rows)
    if a.ndim == 1:
        a = a[:, None]
    for start in range(0, len(a), chunk):
        block = a[start : start + chunk]
        f.write((row_format * len(block)) % tuple(block.ravel().tolist()))
