"""Refinement of a large domain in two halves at the same time, joined along a chord of nodes.

A straight chord between two nodes of the outer loop cuts the domain in two: it crosses the bounding
box's longer side at its middle or up to a fifth off it (the shorter side if no such chord exists), meets
the outer loop at 30 degrees or more, touches no segment and passes no other boundary node closer than
the size. Nodes are placed along it at the target size; each half (its part of the outer loop, the chord, the holes inside
it) is then meshed by :func:`delvor.triangulate` up to the end of refinement, the two halves at the same
time (the kernels release the GIL), and the halves are joined along the chord: its nodes become interior
nodes and its sides ordinary ones, which the Delaunay flips and the smoothing of the whole then treat as
any other. Each half is the paper's algorithm on its own (boundary triangulation, the element sweep). A
domain is split only when ``delvor.triangulate`` has two threads or more: the halves are always two, so
the mesh is the same for any such number; with one thread the domain is refined in one piece (meshing
the halves one after the other would cost about a tenth more than that).

Only a domain with an explicit size (a number or a field; not the implicit spacing of eq. 5, whose
background is the whole boundary triangulation) and at least ``MIN_NODES`` expected nodes is split, and
only where such a chord exists; any other is refined in one piece.
"""

from __future__ import annotations

import math
import threading
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

#: expected nodes from which a domain is refined in two halves
MIN_NODES = 60_000
# the chord keeps every boundary node (other than its ends) at least this many sizes away
_CLEARANCE = 1.0
# set in a thread while it meshes a half: a half is never split again
_IN_HALF = threading.local()


@dataclass
class Split:
    """Two halves: their loops (as arrays) and, for each half, the global node of each of its boundary nodes
    (the domain's own nodes keep their numbers, chord node ``j`` gets ``chord_base + j``)."""

    loops: tuple  # (loops of half 0, loops of half 1)
    ids: tuple  # (global ids of half 0's boundary nodes, same for half 1)
    chord: np.ndarray  # the chord's interior nodes, (n, 2), from a to b
    path: np.ndarray  # global ids along the chord: a, chord nodes, b


def in_half() -> bool:
    """Whether this thread is meshing a half (which is refined only: renumbered and smoothed once joined)."""
    return getattr(_IN_HALF, "active", False)


def plan(dom, field, estimate: float, chord_base: int) -> Split | None:
    """The two halves of ``dom`` (a :class:`delvor.domain.Domain`, at unit scale), or None.

    The chord is looked for across the longer side of the bounding box first, at its middle, then ever
    further from it (in steps of 1 % of the side, up to 20 %), then across the shorter side."""
    if field.implicit or estimate < MIN_NODES or in_half():
        return None
    xmin, ymin, xmax, ymax = dom.bbox
    lo, hi = (xmin, ymin), (xmax, ymax)
    axes = (0, 1) if xmax - xmin >= ymax - ymin else (1, 0)
    for axis in axes:
        for k in range(41):
            f = 0.5 + (k + 1) // 2 * 0.01 * (1 if k % 2 else -1)
            found = _plan_at(dom, field, axis, lo[axis] + f * (hi[axis] - lo[axis]), chord_base)
            if found is not None:
                return found
    return None


def _plan_at(dom, field, axis: int, cut: float, chord_base: int) -> Split | None:
    """The halves of a chord that crosses the line ``coordinate axis = cut``, or None."""
    pts = dom.points
    off = dom.loop_offsets
    seg = dom.segments
    # the outer loop counter-clockwise: its segments (oriented by prepare_domain) give the order
    ring = seg[off[0]:off[1], 0]
    c = pts[ring, axis] - cut
    nxt = np.roll(np.arange(len(ring)), -1)
    crossing = np.flatnonzero((c < 0) != (c[nxt] < 0))
    if len(crossing) != 2:  # the outer loop meets the line more than twice (or not at all): no chord
        return None
    ends = []
    for k in crossing.tolist():
        j = nxt[k]
        ends.append(k if abs(c[k]) <= abs(c[j]) else j)
    ia, ib = ends
    if ia == ib:
        return None
    a, b = int(ring[ia]), int(ring[ib])
    pa, pb = pts[a], pts[b]
    length = float(np.hypot(*(pb - pa)))
    # nodes along the chord: equal steps of about the size there
    s = np.linspace(0.0, 1.0, 65)
    h = field.at(pa + s[:, None] * (pb - pa))
    if not np.all(np.isfinite(h)) or np.any(h <= 0):
        return None
    n = max(2, round(length * float(np.trapezoid(1.0 / h, s))))
    t = np.linspace(0.0, 1.0, n + 1)[1:-1]
    chord = pa + t[:, None] * (pb - pa)
    near = [int(ring[(i + d) % len(ring)]) for i in (ia, ib) for d in (-1, 1)]
    if not _clear(pts, seg, a, b, near, _CLEARANCE * float(h.min())):
        return None
    # the two halves of the outer loop: a .. b and b .. a, counter-clockwise
    if ia < ib:
        part0 = ring[ia:ib + 1]
        part1 = np.concatenate([ring[ib:], ring[:ia + 1]])
    else:
        part0 = np.concatenate([ring[ia:], ring[:ib + 1]])
        part1 = ring[ib:ia + 1]
    cid = chord_base + np.arange(len(chord))
    loops0 = [np.concatenate([pts[part0], chord[::-1]])]
    ids0 = [part0, cid[::-1]]
    loops1 = [np.concatenate([pts[part1], chord])]
    ids1 = [part1, cid]
    # each hole lies wholly on one side of the chord (no segment meets it): by its first node
    for k in range(1, len(off) - 1):
        hole = np.arange(off[k], off[k + 1])
        if _side(pa, pb, pts[hole[0]]) < 0:  # to the right of a -> b: inside the part a .. b (counter-clockwise)
            loops0.append(pts[hole])
            ids0.append(hole)
        else:
            loops1.append(pts[hole])
            ids1.append(hole)
    path = np.concatenate([[a], cid, [b]])
    return Split((loops0, loops1), (np.concatenate(ids0), np.concatenate(ids1)), chord, path)


def _side(pa, pb, p) -> float:
    """> 0 when p is to the left of a -> b (the side of the outer loop's part a .. b)."""
    return float((pb[0] - pa[0]) * (p[1] - pa[1]) - (pb[1] - pa[1]) * (p[0] - pa[0]))


def _clear(pts, seg, a, b, near, clearance: float) -> bool:
    """Whether the chord a - b crosses no segment, meets the outer loop at a and b at 30 degrees or more
    (``near``: the loop's nodes before and after a, then b) and passes every other node at ``clearance``
    or more."""
    pa, pb = pts[a], pts[b]
    d = pb - pa
    L2 = float(d @ d)
    for end, (p, q) in ((pa, near[:2]), (pb, near[2:])):
        towards = (pb - pa) if end is pa else (pa - pb)
        for v in (p, q):
            e = pts[v] - end
            cos = float(e @ towards) / math.sqrt(float(e @ e) * L2)
            if cos > math.cos(math.radians(30.0)):
                return False
    other = np.ones(len(pts), dtype=bool)
    other[[a, b, *near]] = False
    q = pts[other] - pa
    s = np.clip((q @ d) / L2, 0.0, 1.0)
    dist = np.hypot(*(q - s[:, None] * d).T)
    if len(dist) and dist.min() < clearance:
        return False
    # a segment not at a or b crosses the chord when its ends are on both sides of the chord's line and
    # the chord's ends on both sides of its own (nodes are clear of the chord, so no end lies on it)
    keep = (seg[:, 0] != a) & (seg[:, 0] != b) & (seg[:, 1] != a) & (seg[:, 1] != b)
    p, r = pts[seg[keep, 0]], pts[seg[keep, 1]]

    def orient(o, u, v):
        return (u[..., 0] - o[..., 0]) * (v[..., 1] - o[..., 1]) - (u[..., 1] - o[..., 1]) * (v[..., 0] - o[..., 0])

    s1 = orient(pa, pb, p)
    s2 = orient(pa, pb, r)
    s3 = orient(p, r, pa)
    s4 = orient(p, r, pb)
    return not bool(np.any((s1 * s2 < 0) & (s3 * s4 < 0)))


def mesh_halves(split: Split, size, options: dict):
    """The two halves meshed up to the end of refinement (``delvor.triangulate`` without smoothing), each
    in its own thread."""
    from .triangulate import triangulate

    def one(k):
        _IN_HALF.active = True
        try:
            return triangulate(split.loops[k], size, smooth=False, threads=1, **options)
        finally:
            _IN_HALF.active = False

    with ThreadPoolExecutor(2, thread_name_prefix="delvor-half") as pool:
        futures = [pool.submit(one, k) for k in (0, 1)]
        return [f.result() for f in futures]


def sizes(split: Split, halves, nb: int, n_dummy: int) -> tuple[int, int]:
    """The nodes and elements of the joined mesh (see :func:`join`)."""
    n = nb + n_dummy + len(split.chord) + sum(m.n_points - len(ids) for m, ids in zip(halves, split.ids))
    return n, sum(m.n_triangles for m in halves)


def join(split: Split, halves, nb: int, n_dummy: int, P, H, T, N, C) -> bool:
    """The halves as one mesh, written into the kernel's arrays ``P``, ``H``, ``T``, ``N``, ``C`` (rows
    from 0; :func:`sizes` tells how many) in the kernel's numbering: the domain's ``nb`` boundary nodes,
    ``n_dummy`` unused ones (the fictitious rectangle's place), the chord's nodes, then each half's interior
    nodes. Sides along the chord are joined; the others without a neighbour are the domain's segments
    (``C``). False when a chord side is not found twice (not expected; the domain is then refined whole)."""
    start = nb + n_dummy + len(split.chord)
    t_off = 0
    for m, ids in zip(halves, split.ids):
        nbk = len(ids)
        g = np.concatenate([ids, start + np.arange(m.n_points - nbk)])
        P[g] = m.points  # the halves give the chord's and the domain's nodes the same coordinates
        if len(m.node_size) == m.n_points:
            H[g] = m.node_size
        rows = slice(t_off, t_off + m.n_triangles)
        T[rows] = g[m.triangles]
        N[rows] = np.where(m.neighbors >= 0, m.neighbors + t_off, -1)
        t_off += m.n_triangles
        start += m.n_points - nbk
    # join the chord: a side without a neighbour whose ends are consecutive chord-path nodes
    path = split.path
    pos = np.full(len(P), -1, dtype=np.int64)
    pos[path] = np.arange(len(path))
    free_t, free_i = np.nonzero(N[:t_off] < 0)
    u = pos[T[free_t, free_i]]
    v = pos[T[free_t, (free_i + 1) % 3]]
    on = (u >= 0) & (v >= 0) & (np.abs(u - v) == 1)
    ft, fi = free_t[on], free_i[on]
    key = np.minimum(u[on], v[on])
    order = np.argsort(key, kind="stable")
    ft, fi, key = ft[order], fi[order], key[order]
    if len(key) != 2 * (len(path) - 1) or np.any(key[0::2] != key[1::2]):
        return False
    N[ft[0::2], fi[0::2]] = ft[1::2]
    N[ft[1::2], fi[1::2]] = ft[0::2]
    C[:t_off] = N[:t_off] < 0
    return True
