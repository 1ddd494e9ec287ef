"""Graded sampling of CAD edges: each edge once, on its FORWARD orientation, shared by every face on it.

The size along an edge is a function ``h(s)`` of arc length ``s``, built in three steps:

1. *raw*: the edge's target size, lowered on curved parts by the curvature criterion (at most ``angle``
   radians of turning per segment, at most ``deviation`` between a segment and its arc: for a radius ``R``,
   ``h <= angle R`` and ``h <= 2 sqrt(deviation (2R - deviation))``) and by the local feature size of the
   faces using the edge (the distance across the face to an unrelated part of its boundary);
2. *graded*: ``h(s) <= h(t) + alpha |s - t|`` with ``alpha = ln(grading)``, done as two running minima over
   a fine grid (forward and backward, so the result does not depend on the edge's direction);
3. *matched at vertices*: every vertex takes the smallest size that its edges ask for at it (and the length
   of a short edge ending there); each edge is then capped by the cones ``h_v + alpha s`` from both ends.

Nodes are then placed at equal steps of ``N(s) = integral ds / h`` with ``n = ceil(N(L))`` segments; with
``h`` ``alpha``-Lipschitz the ratio of neighbouring segment lengths is at most ``exp(alpha) = grading``.
A curved edge gets at least two segments and at most 45 degrees of turning per segment; a closed edge
(one vertex, e.g. a full circle) at least three. An edge shorter than ``collapse`` (far below ``min_size``)
is not sampled: its two vertices become one node.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import CADError, InvalidSize
from . import _sizing, occ

__all__ = ["SizingOptions", "EdgeGeometry", "edge_geometry", "grade", "place_nodes", "EdgeSampling"]

#: the largest turning per segment of a curved edge whatever the sizes say (radians)
MAX_TURNING = math.pi / 4


@dataclass(frozen=True)
class SizingOptions:
    """The validated sizing options of :func:`delvor.mesh`."""

    size: float
    min_size: float
    grading: float
    angle: float | None  # radians of turning per segment
    deviation: float | None  # chord deviation (length)
    collapse: float  # edges shorter than this are collapsed to a point
    feature: float = 1.0  # h <= feature * (distance across a narrow part of a face)

    @property
    def alpha(self) -> float:
        return math.log(self.grading)

    @classmethod
    def make(cls, size, min_size=None, grading=1.25, curvature=15.0, feature=1.0) -> SizingOptions:
        size = _positive("size", size)
        min_size = size / 20.0 if min_size is None else _positive("min_size", min_size)
        if min_size > size:
            raise InvalidSize(f"min_size ({min_size}) is larger than size ({size})")
        grading = float(grading)
        if not (math.isfinite(grading) and grading > 1.0):
            raise InvalidSize(f"grading must be a finite number > 1 (got {grading!r})")
        angle, deviation = _curvature(curvature)
        return cls(size, min_size, grading, angle, deviation, 1e-3 * min_size, float(feature))


def _positive(name, x) -> float:
    try:
        v = float(x)
    except (TypeError, ValueError):
        raise InvalidSize(f"{name} must be a positive number (got {x!r})") from None
    if not (math.isfinite(v) and v > 0):
        raise InvalidSize(f"{name} must be a positive finite number (got {x!r})")
    return v


def _curvature(c) -> tuple[float | None, float | None]:
    """``curvature``: degrees of turning per segment (a number), a dict with ``angle`` (degrees) and / or
    ``deviation`` (chord deviation, a length), or None / False / 0 for no curvature refinement."""
    if c is None or c is False or (isinstance(c, (int, float)) and c == 0):
        return None, None
    if isinstance(c, dict):
        unknown = set(c) - {"angle", "deviation"}
        if unknown:
            raise InvalidSize(
                f"unknown curvature criteria {sorted(unknown)} (use 'angle' and / or 'deviation')"
            )
        a = c.get("angle")
        d = c.get("deviation")
        return (
            None if a is None else math.radians(_positive("curvature angle", a)),
            None if d is None else _positive("curvature deviation", d),
        )
    a = _positive("curvature (degrees per segment)", c)
    if a >= 180:
        raise InvalidSize(f"curvature angle must be below 180 degrees (got {a})")
    return math.radians(a), None


# ---------------------------------------------------------------------------------------------------------
# geometry of one edge
# ---------------------------------------------------------------------------------------------------------


@dataclass
class EdgeGeometry:
    """One CAD edge on a grid of parameters: arc length, points and curvature (FORWARD orientation)."""

    index: int
    kind: str
    length: float
    closed: bool  # first vertex == last vertex
    v0: int
    v1: int
    s: np.ndarray  # (m,) arc length of the grid points
    u: np.ndarray  # (m,) curve parameter of the grid points
    xyz: np.ndarray  # (m, 3) grid points
    kappa: np.ndarray  # (m,) curvature at the grid points
    curve: occ.Curve | None = None

    @property
    def turning(self) -> float:
        """Total turning angle (integral of curvature over arc length)."""
        if len(self.s) < 2:
            return 0.0
        return (
            float(np.trapezoid(self.kappa, self.s))
            if hasattr(np, "trapezoid")
            else float(
                np.trapz(self.kappa, self.s)  # numpy < 2
            )
        )

    def points_at(self, s: np.ndarray) -> np.ndarray:
        """Points at arc lengths ``s`` (on the curve itself, not on the grid's chords)."""
        s = np.asarray(s, dtype=np.float64)
        if self.kind == "line" or self.curve is None:
            return _interp_rows(s, self.s, self.xyz)
        if self.kind == "circle":
            u = np.interp(s, self.s, self.u)  # a circle's parameter is proportional to arc length
            return self.curve.points(u)
        # general curves: exact arc length from the nearest grid point below, starting from the parameter
        # interpolated on the grid
        j = np.clip(np.searchsorted(self.s, s, side="right") - 1, 0, len(self.s) - 1)
        j1 = np.minimum(j + 1, len(self.s) - 1)
        guess = np.interp(s, self.s, self.u)
        ds = np.clip(s - self.s[j], 0.0, self.s[j1] - self.s[j])
        return self.curve.points(self.curve.parameters_at_lengths(self.u[j], self.u[j1], ds, guess))

    def approx_points(self, s: np.ndarray) -> np.ndarray:
        """Points at arc lengths ``s`` interpolated along the grid (chords), for distance estimates."""
        return _interp_rows(np.asarray(s, dtype=np.float64), self.s, self.xyz)


def _interp_rows(x, xp, fp) -> np.ndarray:
    return np.stack([np.interp(x, xp, fp[:, k]) for k in range(fp.shape[1])], axis=-1)


def edge_geometry(index: int, edge, v0: int, v1: int, v0_xyz: np.ndarray, v1_xyz: np.ndarray) -> EdgeGeometry:
    """Grid, length and curvature of CAD edge ``index`` (any orientation given; the FORWARD one is used)."""
    curve = occ.Curve(edge)
    kind = curve.kind
    u0, u1 = curve.u0, curve.u1
    closed = v0 == v1 and v0 >= 0
    if kind == "line":
        u = np.array([u0, u1])
        xyz = np.array([v0_xyz, v1_xyz], dtype=np.float64)
        d = xyz[1] - xyz[0]
        length = math.sqrt(float(d.dot(d)))  # np.linalg.norm's operations
        if length == 0.0:
            length = curve.length()
        return EdgeGeometry(
            index, kind, length, closed, v0, v1, np.array([0.0, length]), u, xyz, np.zeros(2), curve
        )
    if kind == "circle":
        radius = float(curve.adaptor.Circle().Radius())
        m = max(3, int(math.ceil(abs(u1 - u0) / (math.pi / 64))) + 1)
        u = np.linspace(u0, u1, m)
        s = radius * (u - u0)
        kappa = np.full(m, 1.0 / radius)
        xyz = curve.points(u)
    else:
        nk = 1
        try:
            if kind in ("bspline", "bezier"):
                nk = max(1, int(curve.adaptor.NbKnots()) - 1) if kind == "bspline" else 4
        except Exception:  # pragma: no cover - depends on the curve
            nk = 4
        m = int(min(2049, max(65, 16 * nk + 1)))
        u = np.linspace(u0, u1, m)
        xyz, d1, d2 = curve.derivatives(u)
        speed = np.linalg.norm(d1, axis=1)
        # |d1 x d2| / |d1|^3, the cross product's components written out (np.cross's operations, without
        # its overhead of about 0.2 ms on the 2049-point grid)
        cx = d1[:, 1] * d2[:, 2] - d1[:, 2] * d2[:, 1]
        cy = d1[:, 2] * d2[:, 0] - d1[:, 0] * d2[:, 2]
        cz = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
        with np.errstate(divide="ignore", invalid="ignore"):
            kappa = np.sqrt(cx * cx + cy * cy + cz * cz) / speed**3
        kappa = np.where(np.isfinite(kappa), kappa, 0.0)
        ds = curve.interval_lengths(u)
        s = np.concatenate([[0.0], np.cumsum(ds)])
    # the grid's end points are the vertices (so shared vertices have one position)
    if v0 >= 0:
        xyz[0] = v0_xyz
    if v1 >= 0:
        xyz[-1] = v1_xyz
    length = float(s[-1])
    return EdgeGeometry(index, kind, length, closed, v0, v1, s, u, xyz, kappa, curve)


# ---------------------------------------------------------------------------------------------------------
# 1D size functions
# ---------------------------------------------------------------------------------------------------------


def grade(s: np.ndarray, h: np.ndarray, alpha: float) -> np.ndarray:
    """The largest function ``g <= h`` on the grid ``s`` with ``|g(s_i) - g(s_j)| <= alpha |s_i - s_j|``.

    Two running minima: ``g_i = min_j (h_j + alpha |s_i - s_j|)`` split into ``j <= i`` and ``j >= i``.
    """
    fwd = np.minimum.accumulate(h - alpha * s) + alpha * s
    bwd = (np.minimum.accumulate((h + alpha * s)[::-1]))[::-1] - alpha * s
    return np.minimum(fwd, bwd)


def place_nodes(s: np.ndarray, h: np.ndarray, n_min: int = 1) -> np.ndarray:
    """Arc lengths of the nodes (end points included) at equal steps of ``N(s) = integral ds / h``.

    The count is ``max(n_min, ceil(N(L)))`` segments, so no segment is longer than ``h`` asks for. The
    placement is symmetric: reversing ``s`` and ``h`` gives the mirrored nodes.
    """
    inv = 1.0 / h
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (inv[1:] + inv[:-1]) * np.diff(s))])
    total = cum[-1]
    n = max(int(n_min), int(math.ceil(total * (1.0 - 1e-9))), 1)
    targets = np.linspace(0.0, total, n + 1)
    out = np.interp(targets, cum, s)
    out[0], out[-1] = s[0], s[-1]
    return out


def fine_grid(geom: EdgeGeometry, opts: SizingOptions) -> np.ndarray:
    """Arc-length grid for the size function of one edge: the geometric grid refined to ``min_size / 4``."""
    step = 0.25 * opts.min_size
    m = int(min(8193, max(9, math.ceil(geom.length / step) + 1)))
    grid = np.linspace(0.0, geom.length, m)
    if geom.kind == "line":  # its geometric grid is its two ends, which the linspace has already
        return grid
    return np.union1d(grid, geom.s)


def curvature_size(geom: EdgeGeometry, s: np.ndarray, opts: SizingOptions) -> np.ndarray:
    """The curvature limit on the size along an edge (``inf`` where it is straight)."""
    h = np.full(len(s), np.inf)
    if geom.kind == "line":
        return h
    kappa = np.interp(s, geom.s, geom.kappa)
    with np.errstate(divide="ignore"):
        radius = np.where(kappa > 0, 1.0 / kappa, np.inf)
    if opts.angle is not None:
        h = np.minimum(h, opts.angle * radius)
    if opts.deviation is not None:
        d = np.minimum(opts.deviation, radius)
        h = np.minimum(h, 2.0 * np.sqrt(d * (2.0 * radius - d)))
    return h


# ---------------------------------------------------------------------------------------------------------
# all edges together
# ---------------------------------------------------------------------------------------------------------


def piece_index(off: np.ndarray, k: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Flat indices of the pieces ``k`` of a flat array whose piece ``i`` is ``[off[i], off[i + 1])``, in the
    order of ``k``, and the offsets of the pieces in the gathered array."""
    counts = off[k + 1] - off[k]
    new_off = np.zeros(len(k) + 1, dtype=np.int64)
    np.cumsum(counts, out=new_off[1:])
    index = np.arange(new_off[-1], dtype=np.int64) + np.repeat(off[k] - new_off[:-1], counts)
    return index, new_off


class EdgeSampling:
    """Sizes and nodes of a set of edges, with matched sizes at shared vertices.

    Use: construct, add limits with :meth:`limit` (e.g. local feature size), then :meth:`finish` and
    :meth:`sample`. The grids and sizes of all edges are kept in flat arrays (``s``, ``raw``, ``sizes``;
    edge ``edges[k]`` owns ``[off[k], off[k + 1])``); ``grid``, ``h`` and ``final`` are per-edge views of them.
    """

    def __init__(self, geoms: dict[int, EdgeGeometry], targets: dict[int, float], opts: SizingOptions):
        self.geoms = geoms
        self.opts = opts
        self.targets = targets
        self.edges = sorted(geoms)
        self.slot = {e: k for k, e in enumerate(self.edges)}
        gl = [geoms[e] for e in self.edges]
        self.length = np.array([g.length for g in gl], dtype=np.float64)
        # the geometric grids of all edges, flat (arc lengths, points; edges[k] owns [goff[k], goff[k + 1]))
        self.goff = np.zeros(len(gl) + 1, dtype=np.int64)
        np.cumsum([len(g.s) for g in gl], out=self.goff[1:])
        self.gs = np.concatenate([g.s for g in gl]) if gl else np.empty(0)
        self.gxyz = np.concatenate([g.xyz for g in gl]) if gl else np.empty((0, 3))
        gkappa = np.concatenate([g.kappa for g in gl]) if gl else np.empty(0)
        # the fine grids (fine_grid) and the raw sizes on them (the target and curvature_size), in one pass
        self.off, self.s, self.raw = _sizing.fine_edge_grids(
            self.length,
            np.array([g.kind == "line" for g in gl], dtype=np.bool_).reshape(-1),
            self.gs,
            gkappa,
            self.goff,
            0.25 * opts.min_size,
            np.array([targets[e] for e in self.edges], dtype=np.float64).reshape(-1),
            -1.0 if opts.angle is None else float(opts.angle),
            -1.0 if opts.deviation is None else float(opts.deviation),
        )
        self.sizes = np.empty_like(self.s)
        self.grid: dict[int, np.ndarray] = {}
        self.h: dict[int, np.ndarray] = {}
        self.final: dict[int, np.ndarray] = {}
        bounds = self.off.tolist()
        for k, e in enumerate(self.edges):
            a, b = bounds[k], bounds[k + 1]
            self.grid[e] = self.s[a:b]
            self.h[e] = self.raw[a:b]
            self.final[e] = self.sizes[a:b]
        self._ends_cache = None

    def pieces(self, edges, geometric: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """Flat indices of the grids of ``edges`` (in that order, repeats allowed) and their offsets: the fine
        grids (into ``s``, ``raw``, ``sizes``), or with ``geometric`` the geometric ones (into ``gs``,
        ``gxyz``)."""
        k = np.array([self.slot[e] for e in edges], dtype=np.int64)
        return piece_index(self.goff if geometric else self.off, k)

    def limit(self, e: int, h: np.ndarray) -> None:
        """Lower the size of edge ``e`` on its grid (``h`` has the grid's length)."""
        np.minimum(self.h[e], h, out=self.h[e])

    def finish(self, vertex_merge: np.ndarray | None = None) -> dict[int, np.ndarray]:
        """Grade every edge, match sizes at vertices, and return the final size on each grid."""
        alpha = self.opts.alpha
        hmin = self.opts.min_size
        v0, v1, closed = self._end_arrays(vertex_merge)
        graded = np.empty_like(self.s)
        _sizing.grade_edges(self.s, self.raw, self.off, alpha, hmin, graded)
        # size at each vertex: the smallest asked by its edges there, and the length of a short edge
        nv = int(max(v0.max(initial=-1), v1.max(initial=-1))) + 1
        hv = np.full(nv, np.inf)
        _sizing.match_vertices(
            self.s, graded, self.off, v0, v1, self.length, closed, alpha, hmin, hv, self.sizes
        )
        self._finished = (vertex_merge, graded, hv)
        self._set_vertex_sizes(v0, v1, hv)
        return self.final

    def refinish(self, changed) -> list[int]:
        """:meth:`finish` again, with the last one's vertex merge, after :meth:`limit` lowered only the edges
        ``changed``: those edges graded again, every vertex size taken again from the graded ends, and the
        sizes recomputed on the edges graded again and on those ending at a vertex whose size changed (the
        others' are what a whole :meth:`finish` would give them: the same values from the same inputs).
        Returns the edges whose size came out lower somewhere by a relative 1e-3, in id order."""
        merge, graded, hv_old = self._finished
        alpha = self.opts.alpha
        hmin = self.opts.min_size
        v0, v1, closed = self._end_arrays(merge)
        ks = np.array(sorted(self.slot[e] for e in changed), dtype=np.int64)
        _sizing.grade_edges_at(self.s, self.raw, self.off, ks, alpha, hmin, graded)
        hv = np.full(len(hv_old), np.inf)
        _sizing.vertex_sizes(graded, self.off, v0, v1, self.length, closed, hmin, hv)
        touched = hv != hv_old
        redo = np.zeros(len(self.edges), dtype=np.bool_)
        redo[ks] = True
        redo |= (v0 >= 0) & touched[np.maximum(v0, 0)]
        redo |= (v1 >= 0) & touched[np.maximum(v1, 0)]
        ks = np.flatnonzero(redo)
        moved = np.zeros(len(ks), dtype=np.bool_)
        _sizing.cap_edges_at(self.s, graded, self.off, ks, v0, v1, self.length, alpha, hv, self.sizes, moved)
        self._finished = (merge, graded, hv)
        self._set_vertex_sizes(v0, v1, hv)
        return [self.edges[k] for k in ks[moved & (np.diff(self.off)[ks] > 0)].tolist()]

    def _set_vertex_sizes(self, v0: np.ndarray, v1: np.ndarray, hv: np.ndarray) -> None:
        self._nodes = None  # placed again from these sizes when asked
        used = np.unique(np.concatenate([v0[v0 >= 0], v1[v1 >= 0]]))
        self.vertex_size = dict(zip(used.tolist(), hv[used].tolist()))

    def edges_where(self, mask: np.ndarray) -> list[int]:
        """The edges with ``mask`` (over the flat grid arrays) true somewhere, in id order."""
        if not len(mask):
            return []
        hits = np.logical_or.reduceat(mask, self.off[:-1]) & (np.diff(self.off) > 0)
        return [self.edges[k] for k in np.flatnonzero(hits)]

    def _end_arrays(self, merge) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """First and last vertex (merged) of every edge and whether it is closed; kept for the next
        :meth:`finish` with the same ``merge`` (the passes across faces call it again)."""
        key = (id(merge), tuple(self.geoms[e].closed for e in self.edges))
        if self._ends_cache is not None and self._ends_cache[0] == key and self._ends_cache[1] is merge:
            return self._ends_cache[2]
        ends = [self._ends(self.geoms[e], merge) for e in self.edges]
        v0 = np.array([a for a, _ in ends], dtype=np.int64).reshape(-1)
        v1 = np.array([b for _, b in ends], dtype=np.int64).reshape(-1)
        closed = np.array([self.geoms[e].closed for e in self.edges], dtype=np.bool_).reshape(-1)
        self._ends_cache = (key, merge, (v0, v1, closed))
        return v0, v1, closed

    @staticmethod
    def _ends(g: EdgeGeometry, merge) -> tuple[int, int]:
        if merge is None:
            return g.v0, g.v1
        return (int(merge[g.v0]) if g.v0 >= 0 else -1, int(merge[g.v1]) if g.v1 >= 0 else -1)

    def sample(self, e: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Nodes of edge ``e``: arc lengths (ends included), interior points (n - 1, 3), sizes at nodes.

        The first call places the nodes of every edge at once (:func:`place_nodes` on each, in one
        compiled loop) from the sizes of the last :meth:`finish`."""
        if getattr(self, "_nodes", None) is None:
            self._place_all()
        k = self.slot[e]
        a, b = self._nodes[0][k], self._nodes[0][k + 1]
        sk, hk = self._nodes[1][a:b], self._nodes[2][a:b]
        g = self.geoms[e]
        if g.kind == "line" or g.curve is None:
            inner = self._nodes[3][a:b][1:-1]
        else:
            inner = g.points_at(sk[1:-1]) if len(sk) > 2 else np.empty((0, 3))
        if not np.all(np.isfinite(inner)):
            raise CADError(f"edge {e}: the curve gave non-finite points")
        return sk, inner, hk

    def sample_all(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The nodes of every edge at once, what :meth:`sample` gives edge by edge: ``(start, s, xyz, h, ok)``
        with edge ``edges[k]`` owning ``[start[k], start[k + 1])`` of the flat arc lengths ``s``, points
        ``xyz`` (ends included: the chords' ends; the interior of a curved edge on its curve) and sizes ``h``,
        and ``ok[k]`` whether its interior points are all finite."""
        if getattr(self, "_nodes", None) is None:
            self._place_all()
        start, sk, hk, chords = self._nodes
        xyz = chords.copy()
        bounds = start.tolist()
        for k, e in enumerate(self.edges):
            g = self.geoms[e]
            a, b = bounds[k], bounds[k + 1]
            if g.kind != "line" and g.curve is not None and b - a > 2:
                xyz[a + 1 : b - 1] = g.points_at(sk[a + 1 : b - 1])
        bad = ~np.isfinite(xyz).all(axis=1)
        bad[start[:-1]] = False  # the ends are the vertices, not checked here
        bad[start[1:] - 1] = False
        ok = ~np.logical_or.reduceat(bad, start[:-1]) if len(bad) else np.ones(len(self.edges), dtype=bool)
        return start, sk, xyz, hk, ok

    def _place_all(self) -> None:
        n_min = np.ones(len(self.edges), dtype=np.int64)
        for k, e in enumerate(self.edges):
            g = self.geoms[e]
            if g.kind != "line":
                n_min[k] = max(2, int(math.ceil(g.turning / MAX_TURNING - 1e-9)))
            if g.closed:
                n_min[k] = max(n_min[k], 3)
        start, sk = _sizing.place_pieces(self.s, self.sizes, self.off, n_min)
        hk = np.empty((len(sk), 1))
        _sizing.interp_pieces(sk, start, self.s, self.sizes.reshape(-1, 1), self.off, hk)
        # points on the chords of the geometric grids (exact for lines; curves are evaluated in sample)
        xyz = np.empty((len(sk), 3))
        _sizing.interp_pieces(sk, start, self.gs, self.gxyz, self.goff, xyz)
        self._nodes = (start, sk, hk[:, 0], xyz)
