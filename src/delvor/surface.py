"""The surface mesh value returned by :func:`delvor.mesh` (planar CAD faces, shared edge nodes)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .mesh2d import Quality, _readonly, summarize_quality

__all__ = ["SurfaceMesh", "SkippedFace"]


@dataclass(frozen=True)
class SkippedFace:
    """A CAD face that was not meshed, and why (e.g. ``"not planar (BSplineSurface)"``)."""

    face_id: int
    reason: str
    surface_type: str = ""


@dataclass(frozen=True, eq=False)
class SurfaceMesh:
    """An immutable conforming triangle mesh of the planar faces of a CAD model.

    Attributes
    ----------
    points : (N, 3) float64
        Node coordinates; nodes on a CAD edge are shared by every face that uses the edge.
    triangles : (M, 3) int64
        Triangle corners, counter-clockwise seen from outside (along the face's outward normal).
    face_ids : (M,) int64
        The CAD face of each triangle: its index in ``TopExp.MapShapes(shape, TopAbs_FACE)``, from 0.
    edges : (K, 2) int64
        The mesh segments lying on CAD edges.
    edge_ids : (K,) int64
        The CAD edge of each segment: its index in ``TopExp.MapShapes(shape, TopAbs_EDGE)``, from 0.
    faces : dict
        id -> CAD face object (the wrapped library object where one was given, else the OCP face).
    cad_edges : dict
        id -> CAD edge object.
    skipped_faces : tuple of SkippedFace
        Faces that were not meshed (non-planar ones), with the reason.
    node_size : (N,) float64
        Target edge length at each node.
    """

    points: np.ndarray
    triangles: np.ndarray
    face_ids: np.ndarray
    edges: np.ndarray
    edge_ids: np.ndarray
    node_size: np.ndarray
    faces: dict = field(default_factory=dict)
    cad_edges: dict = field(default_factory=dict)
    skipped_faces: tuple = ()
    face_meshes: dict = field(default_factory=dict)
    info: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name in ("points", "triangles", "face_ids", "edges", "edge_ids", "node_size"):
            object.__setattr__(self, name, _readonly(getattr(self, name)))

    @property
    def n_points(self) -> int:
        return int(self.points.shape[0])

    @property
    def n_triangles(self) -> int:
        return int(self.triangles.shape[0])

    @property
    def face_id_list(self) -> list[int]:
        return sorted(int(i) for i in np.unique(self.face_ids))

    def quality(self) -> Quality:
        return summarize_quality(self.points, self.triangles, self.node_size)

    def face(self, i: int):
        """The 2D mesh (:class:`delvor.Mesh2D`, in the face's own plane frame) of CAD face ``i``."""
        try:
            return self.face_meshes[i]
        except KeyError:
            from .errors import MeshError

            raise MeshError(f"face {i} was not meshed (meshed faces: {self.face_id_list[:20]})") from None

    def area(self) -> float:
        p = self.points
        t = self.triangles
        return float(0.5 * np.linalg.norm(np.cross(p[t[:, 1]] - p[t[:, 0]], p[t[:, 2]] - p[t[:, 0]]), axis=1).sum())

    def to_meshio(self, **kwargs):
        from .io import to_meshio

        return to_meshio(self, **kwargs)

    def to_trimesh(self, **kwargs):
        from .io import to_trimesh

        return to_trimesh(self, **kwargs)

    def to_pyvista(self, **kwargs):
        from .io import to_pyvista

        return to_pyvista(self, **kwargs)

    def write(self, path, **options) -> None:
        from .io import write

        write(self, path, **options)

    def plot(self, **kwargs):
        from .io.plot import plot

        return plot(self, **kwargs)

    def screenshot(self, path, **kwargs) -> None:
        from .io.plot import screenshot

        screenshot(self, path, **kwargs)

    def __repr__(self) -> str:
        return (
            f"SurfaceMesh(n_points={self.n_points}, n_triangles={self.n_triangles}, "
            f"faces={len(self.face_id_list)}, skipped={len(self.skipped_faces)})"
        )
