"""Planar faces: their wires as loops of shared edges, in the face's own plane frame, meshed in 2D.

A face's boundary is a list of loops; a loop is a list of ``(edge id, reversed)`` in traversal order,
built from the wire's edge order (``BRepTools_WireExplorer``) and the edges' vertex ids alone, so the
OCCT orientation flags of the wire's edges are never trusted for connectivity. The loop's direction does
not matter to :func:`delvor.triangulate` (it accepts either); what matters is the frame: its z axis is
the face's outward normal (see :func:`delvor.cad.occ.face_frame`), so the kernel's counter-clockwise
triangles face outwards in 3D.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import (
    InvalidFace,
)
from . import _sizing, occ
from . import edges as edges_mod
from .edges import EdgeGeometry, SizingOptions

__all__ = [
    "FaceLoops",
    "face_loops",
    "feature_limits",
    "cross_face_limits",
    "loop_nodes",
    "signed_area",
    "cone_size",
    "where",
]


def where(xyz) -> str:
    p = np.asarray(xyz, dtype=np.float64)
    return "(" + ", ".join(f"{c:.6g}" for c in p) + ")"


@dataclass
class FaceLoops:
    """The boundary of one planar face: its frame and its loops of ``(edge id, reversed)``."""

    index: int
    frame: occ.FaceFrame
    loops: list[list[tuple[int, bool]]]
    dropped: list[int]  # edges left out (collapsed or degenerated)


def face_loops(
    index: int, face, maps: occ.ShapeMaps, vertex_of: np.ndarray, collapsed: set[int]
) -> FaceLoops:
    """Loops of face ``index``; ``vertex_of`` maps a vertex id to its node (merged vertices share one).

    Raises :class:`delvor.InvalidFace` when a wire does not close.
    """
    frame = occ.face_frame(face)
    loops: list[list[tuple[int, bool]]] = []
    dropped: list[int] = []
    for w, wire in enumerate(occ.wires_of(face)):
        ids = []
        for edge in occ.wire_edges(wire, face):
            e = maps.edge_index(edge)
            if e < 0:  # pragma: no cover - an edge of the face is always in the shape's map
                raise InvalidFace(f"face {index}: an edge of wire {w} is not in the shape")
            if e in collapsed or occ.is_degenerated(maps.edges[e]):
                dropped.append(e)
                continue
            ids.append(e)
        if not ids:
            continue
        ends = [
            (int(vertex_of[maps.edge_vertices[e, 0]]), int(vertex_of[maps.edge_vertices[e, 1]])) for e in ids
        ]
        loop = _chain(ids, ends)
        if loop is None:
            pos = where(occ.vertex_point(maps.vertices[maps.edge_vertices[ids[0], 0]]))
            raise InvalidFace(
                f"face {index}: wire {w} is open (its edges {ids[:12]} do not close a loop; "
                f"first edge at {pos})"
            )
        loops.append(loop)
    return FaceLoops(index, frame, loops, dropped)


def _chain(ids: list[int], ends: list[tuple[int, int]]) -> list[tuple[int, bool]] | None:
    """Order and orient edges into one closed loop; None if they do not close.

    Tries the given order first (the wire explorer's); if that fails, walks the vertex graph.
    """
    n = len(ids)
    if n == 1:
        a, b = ends[0]
        return [(ids[0], False)] if a == b else None
    # the given order: the first edge's direction is the one that meets the second edge
    for first_rev in (False, True):
        a, b = ends[0]
        start, cur = (b, a) if first_rev else (a, b)
        out = [(ids[0], first_rev)]
        ok = True
        for k in range(1, n):
            a, b = ends[k]
            if a == cur:
                out.append((ids[k], False))
                cur = b
            elif b == cur:
                out.append((ids[k], True))
                cur = a
            else:
                ok = False
                break
        if ok and cur == start:
            return out
    # a graph walk (for wires whose edges come out of order)
    unused = set(range(1, n))
    a, b = ends[0]
    start, cur = a, b
    out = [(ids[0], False)]
    while unused:
        nxt = next((j for j in unused if cur in ends[j]), None)
        if nxt is None:
            return None
        unused.discard(nxt)
        a, b = ends[nxt]
        rev = a != cur
        out.append((ids[nxt], rev))
        cur = a if rev else b
    return out if cur == start else None


def signed_area(p: np.ndarray) -> float:
    """The signed area of the closed polygon ``p`` (n, 2), positive when counter-clockwise (shoelace)."""
    x, y = p[:, 0], p[:, 1]
    x_next = np.concatenate((x[1:], x[:1]))  # np.roll(x, -1), without its overhead
    y_next = np.concatenate((y[1:], y[:1]))
    return 0.5 * float(np.dot(x, y_next) - np.dot(x_next, y))


def loop_nodes(loop: list[tuple[int, bool]], edge_nodes: dict[int, np.ndarray]) -> np.ndarray:
    """Global node ids around one loop (the closing node not repeated)."""
    parts = []
    for e, rev in loop:
        nodes = edge_nodes[e]
        parts.append((nodes[::-1] if rev else nodes)[:-1])
    return np.concatenate(parts)


# ---------------------------------------------------------------------------------------------------------
# local feature size: the distance across a face to an unrelated part of its boundary
# ---------------------------------------------------------------------------------------------------------


def feature_limits(
    fl: FaceLoops,
    geoms: dict[int, EdgeGeometry],
    sampling,
    vertex_of: np.ndarray,
    opts: SizingOptions,
    reach: float,
) -> dict[int, np.ndarray]:
    """Size limits on the edges of one face from narrow parts of the face (slots, thin strips, holes close
    to the boundary): ``h <= feature * d``, where ``d`` is the distance from a boundary point, into the face
    (within 60 degrees of the inward normal), to a boundary point of an edge that shares no vertex with it,
    which itself faces back. Only distances below ``reach`` (the largest size in play) are looked at.
    ``sampling`` is the :class:`delvor.cad.edges.EdgeSampling` of the edges (their grids). Returns
    ``{edge id: limit on the edge's grid}`` for the edges that got one.
    """
    step = max(opts.min_size, 0.125 * reach)
    recs = [(e, rev, li) for li, loop in enumerate(fl.loops) for e, rev in loop]  # the oriented edges
    if len(recs) < 2:
        return {}
    # each edge at m equal steps (np.linspace) on the chords of its geometric grid (EdgeGeometry.approx_points)
    length = np.array([geoms[e].length for e, _, _ in recs])
    m = np.minimum(4097, np.maximum(3, np.ceil(length / step) + 1)).astype(np.int64)
    off = np.zeros(len(recs) + 1, dtype=np.int64)
    np.cumsum(m, out=off[1:])
    s_all = (np.arange(off[-1]) - np.repeat(off[:-1], m)) * np.repeat(length / (m - 1), m)
    s_all[off[1:] - 1] = length
    gi, goff = sampling.pieces([e for e, _, _ in recs], geometric=True)
    gs, gxyz = sampling.gs[gi], sampling.gxyz[gi]
    xyz = np.empty((len(s_all), 3))
    _sizing.interp_pieces(s_all, off, gs, gxyz, goff, xyz)
    p = np.ascontiguousarray(fl.frame.to_2d(xyz))
    # interior on the left of each loop: outer loop counter-clockwise, holes clockwise
    areas = {}
    for li in range(len(fl.loops)):
        ring = np.concatenate(
            [
                (p[off[k] : off[k + 1]][::-1] if r[1] else p[off[k] : off[k + 1]])
                for k, r in enumerate(recs)
                if r[2] == li
            ]
        )
        areas[li] = signed_area(ring)
    outer = max(areas, key=lambda k: abs(areas[k]))
    flip = np.empty(len(recs))
    verts = np.full((len(recs), 2), -1, dtype=np.int64)
    for k, (e, rev, li) in enumerate(recs):
        left = (areas[li] > 0) if li == outer else (areas[li] < 0)
        flip[k] = (-1.0 if rev else 1.0) * (1.0 if left else -1.0)
        g = geoms[e]
        for c, v in enumerate((g.v0, g.v1)):
            if v >= 0:
                verts[k, c] = vertex_of[v]
    nrm = np.empty_like(p)
    _sizing.boundary_normals(p, off, flip, nrm)
    lo = np.minimum.reduceat(p, off[:-1], axis=0)
    hi = np.maximum.reduceat(p, off[:-1], axis=0)
    # pairs of edges whose boxes are within reach
    gap = np.maximum(0.0, np.maximum(lo[:, None, :] - hi[None, :, :], lo[None, :, :] - hi[:, None, :]))
    close = np.hypot(gap[..., 0], gap[..., 1]) < reach
    edge = np.array([r[0] for r in recs], dtype=np.int64)
    best = np.full(len(p), np.inf)
    _sizing.feature_distances(p, nrm, off, edge, verts, close, best)
    out: dict[int, np.ndarray] = {}
    lim = opts.feature * best
    finite = np.isfinite(lim)
    hit = np.flatnonzero(np.logical_or.reduceat(finite, off[:-1]))
    if not len(hit):
        return out
    # the limits on the fine grids of the edges that got one, all at once (np.interp's rule); inf stays inf
    xi, xoff = sampling.pieces([recs[k][0] for k in hit])
    pi, poff = edges_mod.piece_index(off, hit)
    vals = np.empty((len(xi), 1))
    fp = np.where(finite, lim, 1e300)[pi].reshape(-1, 1)
    _sizing.interp_pieces(sampling.s[xi], xoff, s_all[pi], fp, poff, vals)
    vals = vals[:, 0]
    vals[vals > 1e299] = np.inf
    for j, k in enumerate(hit.tolist()):
        e = recs[k][0]
        out[e] = np.minimum(out.get(e, np.inf), vals[xoff[j] : xoff[j + 1]])
    return out


def cross_face_limits(fl: FaceLoops, sampling, opts: SizingOptions, cache: dict) -> dict[int, np.ndarray]:
    """Size limits on the edges of one face from the sizes elsewhere on its boundary, across the face:
    ``h(p) <= h(q) + alpha |p - q|`` for boundary points p, q of the face (a long edge near a refined hole
    gets the hole's grading, as the face's interior will). Returns ``{edge id: limit on the edge's grid}``
    where the limit is lower than the current size somewhere. ``cache`` keeps the face's 2D grid points
    between calls."""
    edges = cache.get("edges")
    if edges is None:
        edges = cache["edges"] = sorted({e for lp in fl.loops for e, _ in lp})
        if edges:
            index, off = sampling.pieces(edges)
            cache["index"] = index
            cache["grid"] = sampling.s[index]
            cache["off"] = off
            gi, goff = sampling.pieces(edges, geometric=True)
            cache["chords"] = (sampling.gs[gi], np.ascontiguousarray(fl.frame.to_2d(sampling.gxyz[gi])), goff)
    if not edges:
        return {}
    h = sampling.sizes[cache["index"]]
    if h.min() >= h.max() * (1.0 - 1e-3):
        return {}  # nothing can come out lower by the margin below
    # sources and probes every quarter size (the cones change little in between), on the chords of the
    # edges' geometric grids; the exact envelope there
    start, qs, qh = _sizing.quarter_sources(cache["grid"], h, cache["off"])
    gs, g2d, goff = cache["chords"]
    qxy = np.empty((len(qs), 2))
    _sizing.interp_pieces(qs, start, gs, g2d, goff, qxy)
    env = _sizing.cone_envelope(qxy[:, 0].copy(), qxy[:, 1].copy(), qh, opts.alpha)
    lim_all = np.maximum(env, opts.min_size)
    out = {}
    lowered = np.logical_or.reduceat(lim_all < qh * (1.0 - 1e-3), start[:-1])
    for k in np.flatnonzero(lowered):
        a, b = start[k], start[k + 1]
        out[edges[k]] = np.interp(sampling.grid[edges[k]], qs[a:b], lim_all[a:b])
    return out


# ---------------------------------------------------------------------------------------------------------
# the 2D size field of a face and the call into the kernel
# ---------------------------------------------------------------------------------------------------------


def cone_size(bxy: np.ndarray, bh: np.ndarray, h_face: float, alpha: float, h_min: float):
    """``f(x, y) = max(h_min, min(h_face, min_i (bh_i + alpha |(x, y) - bxy_i|)))``: the face's target,
    graded from the sizes at its boundary nodes with slope ``alpha = ln(grading)``
    (see :class:`delvor.cad._field.ConeField`)."""
    from ._field import ConeField

    return ConeField(bxy, bh, h_face, alpha, h_min)
