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
    "apply_feature_limits",
    "CrossFace",
    "loop_nodes",
    "signed_area",
    "where",
]


def where(xyz) -> str:
    p = np.asarray(xyz, dtype=np.float64)
    # Python floats format as numpy's do, without numpy's per-scalar overhead
    return "(" + ", ".join(f"{c:.6g}" for c in (p.tolist() if p.ndim == 1 else p)) + ")"


@dataclass
class FaceLoops:
    """The boundary of one planar face: its frame and its loops of ``(edge id, reversed)``."""

    index: int
    frame: occ.FaceFrame
    loops: list[list[tuple[int, bool]]]
    dropped: list[int]  # edges left out (collapsed or degenerated)


def face_loops(
    index: int,
    face,
    maps: occ.ShapeMaps,
    vertex_of: np.ndarray,
    collapsed: set[int],
    degenerated: set[int] | None = None,
) -> FaceLoops:
    """Loops of face ``index``; ``vertex_of`` maps a vertex id to its node (merged vertices share one). The
    edges in ``collapsed`` and the degenerated ones (those in ``degenerated`` when it is given, else each
    edge is asked) are left out.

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
            if e in collapsed or (
                e in degenerated if degenerated is not None else occ.is_degenerated(maps.edges[e])
            ):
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
    which itself faces back. Only distances below ``reach`` (the largest size in play) divided by the
    feature factor, when that is below 1, are looked at (a larger one never limits a size).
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
    _sizing.feature_distances(p, nrm, off, edge, verts, close, float(reach), float(opts.feature), best)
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


def apply_feature_limits(
    face_loops: list[FaceLoops],
    geoms: dict[int, EdgeGeometry],
    sampling,
    vertex_of: np.ndarray,
    opts: SizingOptions,
    targets: dict[int, float],
) -> None:
    """:func:`feature_limits` of every face in ``face_loops`` (``reach`` the largest target of its edges),
    each limit lowering the raw size of its edge in ``sampling`` (:meth:`EdgeSampling.limit`), with the
    same operations; the faces' samples and distances in two compiled calls instead of some thirty numpy
    calls a face. (Only the loops' orientations come from a plain sum instead of ``np.dot``: they are
    signs and a largest area, the same but for degenerate loops.)"""
    rec_edge: list[int] = []
    rec_rev: list[bool] = []
    rec_loop: list[int] = []
    step: list[float] = []
    reach: list[float] = []
    face_off = [0]
    used: list[FaceLoops] = []
    for fl in face_loops:
        recs = [(e, rev, li) for li, loop in enumerate(fl.loops) for e, rev in loop]
        if len(recs) < 2:
            continue
        r = max(targets[e] for e, _, _ in recs)
        st = max(opts.min_size, 0.125 * r)
        for e, rev, li in recs:
            rec_edge.append(e)
            rec_rev.append(rev)
            rec_loop.append(li)
            step.append(st)
        reach.append(r)
        face_off.append(len(rec_edge))
        used.append(fl)
    if not used:
        return
    edge = np.array(rec_edge, dtype=np.int64)
    slot = np.array([sampling.slot[e] for e in rec_edge], dtype=np.int64)
    off, s_all, xyz = _sizing.feature_samples(
        slot, np.array(step), sampling.length, sampling.gs, sampling.gxyz, sampling.goff
    )
    # each face's samples into its plane frame (numpy's own projection, as feature_limits does it)
    p = np.empty((len(s_all), 2))
    bounds = off.tolist()
    for k, fl in enumerate(used):
        a, b = bounds[face_off[k]], bounds[face_off[k + 1]]
        p[a:b] = fl.frame.to_2d(xyz[a:b].copy())
    verts = np.full((len(rec_edge), 2), -1, dtype=np.int64)
    for c, name in enumerate(("v0", "v1")):
        v = np.array([getattr(geoms[e], name) for e in rec_edge], dtype=np.int64)
        verts[:, c] = np.where(v >= 0, vertex_of[np.maximum(v, 0)], -1)
    _sizing.feature_apply(
        p,
        s_all,
        off,
        np.array(face_off, dtype=np.int64),
        np.array(rec_rev, dtype=np.bool_),
        np.array(rec_loop, dtype=np.int64),
        edge,
        verts,
        slot,
        np.array(reach),
        float(opts.feature),
        sampling.s,
        sampling.off,
        sampling.raw,
    )


class CrossFace:
    """Size limits on the edges of faces from the sizes elsewhere on their boundaries, across each face:
    ``h(p) <= h(q) + alpha |p - q|`` for boundary points p, q of a face (a long edge near a refined hole
    gets the hole's grading, as the face's interior will). Sources and probes every half size (the cones
    change by at most alpha / 2 of the size in between: the limits come out as with every quarter, in half
    the time), on the chords of the edges' geometric grids; the exact envelope there. One compiled call a
    pass (:func:`delvor.cad._sizing.cross_face_all`): each edge's sources are placed once for the faces on
    both sides of it; the faces' chords are projected once, here."""

    def __init__(self, face_loops: list[FaceLoops], sampling) -> None:
        self.edges = [sorted({e for lp in fl.loops for e, _ in lp}) for fl in face_loops]
        flat = [e for edges in self.edges for e in edges]
        self.flat = flat
        self.fp_off = np.zeros(len(face_loops) + 1, dtype=np.int64)
        np.cumsum([len(edges) for edges in self.edges], out=self.fp_off[1:])
        self.slots = np.array([sampling.slot[e] for e in flat], dtype=np.int64).reshape(-1)
        self.pair_face = np.repeat(np.arange(len(face_loops)), np.diff(self.fp_off))
        gi, self.goff = sampling.pieces(flat, geometric=True)
        self.gs = sampling.gs[gi]
        gxyz = sampling.gxyz[gi]
        self.g2d = np.empty((len(gi), 2))
        bounds = self.goff.tolist()
        for k, fl in enumerate(face_loops):
            a, b = bounds[self.fp_off[k]], bounds[self.fp_off[k + 1]]
            if b > a:
                self.g2d[a:b] = fl.frame.to_2d(gxyz[a:b])

    def limits(self, faces: list[int], sampling, opts: SizingOptions) -> list[tuple[int, int, np.ndarray]]:
        """``(face, edge, limit on the edge's grid)`` for the faces ``faces`` (their positions in the list
        given), each edge where the limit is lower than the current size somewhere, face by face in the
        order of ``faces``."""
        if not faces:
            return []
        lowered, pa, pb, qs, env = _sizing.cross_face_all(
            np.array(faces, dtype=np.int64), self.fp_off, self.slots, sampling.s, sampling.sizes,
            sampling.off, self.gs, self.g2d, self.goff, opts.alpha, opts.min_size,
        )
        rank = {f: i for i, f in enumerate(faces)}
        hits = sorted(np.flatnonzero(lowered).tolist(), key=lambda p: (rank[int(self.pair_face[p])], p))
        out = []
        for p in hits:
            e = self.flat[p]
            a, b = int(pa[p]), int(pb[p])
            out.append((int(self.pair_face[p]), e, np.interp(sampling.grid[e], qs[a:b], env[a:b])))
        return out
