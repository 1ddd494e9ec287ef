"""The 2D mesh value returned by :func:`delvor.triangulate`."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["Mesh2D", "Quality", "triangle_quality"]


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a)
    a.setflags(write=False)
    return a


def triangle_quality(points: np.ndarray, triangles: np.ndarray) -> dict[str, np.ndarray]:
    """Per-triangle measures: angles (degrees, (M, 3)), gamma = 2 r_in / R, area, edge lengths (M, 3).

    Edge ``k`` of triangle ``j`` runs from corner ``k`` to corner ``k + 1`` (the paper's side numbering).
    """
    p = np.asarray(points, dtype=np.float64)
    t = np.asarray(triangles, dtype=np.int64)
    # measure at unit scale (an exact power-of-two scaling): products of lengths stay in range
    e = 0
    if len(p):
        span = float(np.max(np.ptp(p, axis=0))) if len(p) > 1 else 0.0
        if span > 0 and np.isfinite(span):
            e = int(np.frexp(span)[1])
            p = np.ldexp(p, -e)
    a, b, c = p[t[:, 0]], p[t[:, 1]], p[t[:, 2]]
    e0 = np.hypot(*(b - a).T)  # side 0: corner 0 -> 1
    e1 = np.hypot(*(c - b).T)  # side 1: corner 1 -> 2
    e2 = np.hypot(*(a - c).T)  # side 2: corner 2 -> 0
    area = 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))
    s = 0.5 * (e0 + e1 + e2)
    with np.errstate(divide="ignore", invalid="ignore"):
        r_in = area / s
        r_out = e0 * e1 * e2 / (4.0 * area)
        gamma = np.where(area > 0, 2.0 * r_in / r_out, 0.0)

        # angle at corner k is opposite the side that does not touch it
        def ang(opp, x, y):
            return np.degrees(np.arccos(np.clip((x * x + y * y - opp * opp) / (2 * x * y), -1.0, 1.0)))

        angles = np.stack([ang(e1, e0, e2), ang(e2, e0, e1), ang(e0, e1, e2)], axis=1)
    edges = np.stack([e0, e1, e2], axis=1)
    if e:
        area, edges = np.ldexp(area, 2 * e), np.ldexp(edges, e)
    return dict(angles=angles, gamma=gamma, area=area, edges=edges)


@dataclass(frozen=True)
class Quality:
    """Summary of mesh quality (see :meth:`Mesh2D.quality`)."""

    n_points: int
    n_triangles: int
    min_angle: float
    max_angle: float
    gamma_mean: float
    gamma_p05: float
    gamma_min: float
    gamma_histogram: tuple[np.ndarray, np.ndarray]
    edge_ratio_in_band: float | None = None
    edge_ratio_mean: float | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        d = {k: getattr(self, k) for k in self.__dataclass_fields__ if k not in ("gamma_histogram", "extra")}
        d.update(self.extra)
        return d

    def __str__(self) -> str:
        rows = [
            ("nodes", f"{self.n_points}"),
            ("triangles", f"{self.n_triangles}"),
            ("min angle", f"{self.min_angle:.2f} deg"),
            ("max angle", f"{self.max_angle:.2f} deg"),
            ("gamma mean", f"{self.gamma_mean:.4f}"),
            ("gamma 5th pct", f"{self.gamma_p05:.4f}"),
            ("gamma min", f"{self.gamma_min:.4f}"),
        ]
        if self.edge_ratio_in_band is not None:
            rows.append(("edges in [h/sqrt2, h*sqrt2]", f"{100 * self.edge_ratio_in_band:.1f} %"))
        w = max(len(r[0]) for r in rows)
        return "\n".join(f"{k:<{w}}  {v}" for k, v in rows)


def summarize_quality(points, triangles, node_size=None) -> Quality:
    """Quality summary of any triangle mesh in 2D or 3D (3D points are measured in their own planes)."""
    p = np.asarray(points, dtype=np.float64)
    t = np.asarray(triangles, dtype=np.int64)
    if p.shape[1] == 3:
        p, t = _flatten_3d(p, t)
    q = triangle_quality(p, t)
    g = q["gamma"]
    hist = np.histogram(g, bins=20, range=(0.0, 1.0))
    ratio_band = ratio_mean = None
    if node_size is not None and len(t):
        h = np.asarray(node_size, dtype=np.float64)
        tt = np.asarray(triangles, dtype=np.int64)
        edges = np.concatenate([tt[:, [0, 1]], tt[:, [1, 2]], tt[:, [2, 0]]])
        edges = np.unique(np.sort(edges, axis=1), axis=0)
        pp = np.asarray(points, dtype=np.float64)
        length = np.linalg.norm(pp[edges[:, 0]] - pp[edges[:, 1]], axis=1)
        target = 0.5 * (h[edges[:, 0]] + h[edges[:, 1]])
        r = length / target
        ratio_band = float(np.mean((r >= 2**-0.5) & (r <= 2**0.5)))
        ratio_mean = float(r.mean())
    return Quality(
        n_points=int(len(points)),
        n_triangles=int(len(t)),
        min_angle=float(q["angles"].min()) if len(t) else float("nan"),
        max_angle=float(q["angles"].max()) if len(t) else float("nan"),
        gamma_mean=float(g.mean()) if len(t) else float("nan"),
        gamma_p05=float(np.percentile(g, 5)) if len(t) else float("nan"),
        gamma_min=float(g.min()) if len(t) else float("nan"),
        gamma_histogram=hist,
        edge_ratio_in_band=ratio_band,
        edge_ratio_mean=ratio_mean,
    )


def _flatten_3d(p: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each 3D triangle laid flat (its own corners in its own plane), for shape measures only."""
    a, b, c = p[t[:, 0]], p[t[:, 1]], p[t[:, 2]]
    u = b - a
    lu = np.linalg.norm(u, axis=1)
    ex = u / np.where(lu > 0, lu, 1.0)[:, None]
    w = c - a
    x2 = np.einsum("ij,ij->i", w, ex)
    y2 = np.linalg.norm(w - x2[:, None] * ex, axis=1)
    flat = np.zeros((3 * len(t), 2))
    flat[1::3, 0] = lu
    flat[2::3, 0] = x2
    flat[2::3, 1] = y2
    return flat, np.arange(3 * len(t)).reshape(-1, 3)


class MeshConversions:
    """Conversions and output shared by Mesh2D and SurfaceMesh; delvor.io is imported lazily."""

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


@dataclass(frozen=True, eq=False)
class Mesh2D(MeshConversions):
    """An immutable 2D triangle mesh.

    Attributes
    ----------
    points : (N, 2) float64
        Node coordinates. The input boundary nodes come first, in input order, unmoved.
    triangles : (M, 3) int64
        Corners of each triangle, counter-clockwise (the paper's KLM, one row per element).
    neighbors : (M, 3) int64
        ``neighbors[j, i]`` is the triangle across side ``i`` of triangle ``j`` (the paper's NEXT); side
        ``i`` runs from corner ``i`` to corner ``i + 1``; -1 on the boundary.
    boundary : (K, 2) int64
        The boundary segments, each with the domain on its left (outer loop counter-clockwise, holes
        clockwise), in input order.
    boundary_loop : (K,) int64
        Which input loop each boundary segment belongs to (0 = outer).
    n_boundary_nodes : int
        Number of input boundary nodes (the first rows of ``points``).
    node_size : (N,) float64
        The target edge length at each node (the size field the mesh was made for).
    """

    points: np.ndarray
    triangles: np.ndarray
    neighbors: np.ndarray
    boundary: np.ndarray
    boundary_loop: np.ndarray
    n_boundary_nodes: int
    node_size: np.ndarray
    info: dict = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        for name in ("points", "triangles", "neighbors", "boundary", "boundary_loop", "node_size"):
            object.__setattr__(self, name, _readonly(getattr(self, name)))

    @property
    def n_points(self) -> int:
        return int(self.points.shape[0])

    @property
    def n_triangles(self) -> int:
        return int(self.triangles.shape[0])

    def area(self) -> float:
        """Total area of the triangles."""
        return float(triangle_quality(self.points, self.triangles)["area"].sum())

    def quality(self) -> Quality:
        """Min / max angle, gamma = 2 r_in / R (mean, 5th percentile, histogram), edge length over size."""
        return summarize_quality(self.points, self.triangles, self.node_size)

    def check(self) -> None:
        """Run the invariant checker (raises :class:`delvor.KernelFailure` on a violation)."""
        from .kernel.checks import check_mesh

        check_mesh(self.points, self.triangles, self.neighbors, self.boundary, delaunay=False)

    def __repr__(self) -> str:
        return f"Mesh2D(n_points={self.n_points}, n_triangles={self.n_triangles})"
