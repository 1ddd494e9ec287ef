"""Refinement of a large domain in two halves at the same time, joined along a chord of nodes.

A straight line across the domain cuts it in two halves of about equal area: the line is one of the
lines across the bounding box's longer or shorter side between 30 and 70 % of it, the most even one for
which a chord can be laid. The chord runs between two nodes of the outer loop, where the line crosses it
(exactly twice); where the line crosses a hole (exactly twice) the chord is broken there, the hole's
boundary between the two crossings going to each half (so a hole in the middle of a part does not keep
the cut off the middle). Each piece of the chord runs between two boundary nodes, meets their loops at
30 degrees or more, touches no segment and passes no other boundary node closer than the size. Nodes are
placed along each piece at the target size; each half (its part of the outer loop, the chord's pieces
and the crossed holes' arcs, the holes inside it) is then meshed by :func:`delvor.triangulate`'s steps
up to the end of refinement and renumbered along its own Hilbert curve, the two halves at the same time
(the kernels release the GIL), and the halves' workspaces are joined along the chord: its nodes become
interior nodes and its sides ordinary ones, which the Delaunay flips and the smoothing of the whole then
treat as any other. Each half is the paper's algorithm on its own (boundary triangulation, the element
sweep). A half with ``MIN_NODES`` expected nodes or more is cut the same way again, and its two pieces
joined into it the same way: the two threads then share four pieces, each taking the next as it comes
free, so that a thread that runs slower (a shared machine's cores are not always equal) refines fewer. A
domain is split only when ``delvor.triangulate`` has two threads or more: the pieces depend on the domain
and the size only, so the mesh is the same for any such number; with one thread the domain is refined in
one piece (meshing the halves one after the other would cost about a tenth more than that).

Only a domain with an explicit size (a number or a field; not the implicit spacing of eq. 5, whose
background is the whole boundary triangulation) and at least ``MIN_NODES`` expected nodes is split, and
only where such a chord exists; any other is refined in one piece. The halves are balanced by area, not
by the size field's node count: under a strongly graded field they may differ more.
"""

from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

#: expected nodes from which a domain is refined in two halves
MIN_NODES = 60_000
# every chord piece keeps every boundary node (other than its ends and their neighbours) this many sizes away
_CLEARANCE = 1.0
# the lines tried: across each side of the bounding box, from 30 to 70 % of it in steps of 0.5 %
_CUTS = np.linspace(0.3, 0.7, 81)
# a line across the bounding box's shorter side is taken only when this much more even (share of the area)
_SHORTER_SIDE = 0.02


@dataclass
class Split:
    """Two halves: their loops (as arrays) and, for each half, the global node of each of its boundary nodes
    (the domain's own nodes keep their numbers, chord node ``j`` gets ``chord_base + j``)."""

    loops: tuple  # (loops of half 0, loops of half 1)
    ids: tuple  # (global ids of half 0's boundary nodes, same for half 1)
    chord: np.ndarray  # the chord's interior nodes, (n, 2), piece after piece from a to b
    path: np.ndarray  # global ids along the chord from a to b, -1 where it is broken by a hole
    n_nodes: int = 0  # the boundary nodes of the domain split


def plan(dom, field, estimate: float, chord_base: int) -> Split | None:
    """The two halves of ``dom`` (a :class:`delvor.domain.Domain`, at unit scale), or None.

    The lines are tried from the most even split of the area on; one across the shorter side of the
    bounding box has to be ``_SHORTER_SIDE`` more even to come first."""
    if field.implicit or estimate < MIN_NODES:
        return None
    xmin, ymin, xmax, ymax = dom.bbox
    lo, hi = np.array([xmin, ymin]), np.array([xmax, ymax])
    longer = 0 if xmax - xmin >= ymax - ymin else 1
    P = dom.points[dom.segments[:, 0]]
    Q = dom.points[dom.segments[:, 1]]
    tries = []
    for axis in (0, 1):
        cuts = lo[axis] + _CUTS * (hi[axis] - lo[axis])
        share = _area_below(P, Q, axis, cuts) / dom.area
        penalty = 0.0 if axis == longer else _SHORTER_SIDE
        tries += [(abs(f - 0.5) + penalty, axis, c) for f, c in zip(share.tolist(), cuts.tolist())]
    tries.sort()
    for _, axis, cut in tries:
        found = _plan_at(dom, field, axis, cut, chord_base)
        if found is not None:
            return found
    return None


def _area_below(P, Q, axis: int, cuts: np.ndarray) -> np.ndarray:
    """The domain's area where coordinate ``axis`` < each cut, by Green's theorem: the integral of
    min(coordinate, cut) along the oriented segments ``P -> Q``, by the trapezoid rule (exact but for the
    segments that the line crosses), as sum(w * min(u, cut)) over the segments' ends u with prefix sums."""
    dv = Q[:, 1 - axis] - P[:, 1 - axis]
    u = np.concatenate([P[:, axis], Q[:, axis]])
    w = 0.5 * np.concatenate([dv, dv])
    order = np.argsort(u)
    u, w = u[order], w[order]
    below_wu = np.concatenate([[0.0], np.cumsum(w * u)])
    below_w = np.concatenate([[0.0], np.cumsum(w)])
    k = np.searchsorted(u, cuts)  # ends below each cut
    total = (below_wu[k] + cuts * (below_w[-1] - below_w[k]))
    return total if axis == 0 else -total


def _crossings(pts, ring, axis: int, cut: float):
    """Where the closed ring (node ids in order) crosses the line ``coordinate axis = cut``: for each
    crossing, the ring position of the nearer of the two nodes and the other coordinate there."""
    c = pts[ring, axis] - cut
    nxt = np.roll(np.arange(len(ring)), -1)
    at = np.flatnonzero((c < 0) != (c[nxt] < 0))
    near, along = [], []
    for k in at.tolist():
        j = int(nxt[k])
        near.append(k if abs(c[k]) <= abs(c[j]) else j)
        w = c[k] / (c[k] - c[j])
        along.append(float(pts[ring[k], 1 - axis] + w * (pts[ring[j], 1 - axis] - pts[ring[k], 1 - axis])))
    return near, along


def _run(ring: np.ndarray, i_from: int, i_to: int) -> np.ndarray:
    """The ring's nodes from position ``i_from`` forward to ``i_to``, both included (around the end)."""
    return ring[np.arange(i_from, i_to + (len(ring) if i_to < i_from else 0) + 1) % len(ring)]


def _plan_at(dom, field, axis: int, cut: float, chord_base: int) -> Split | None:
    """The halves of a chord along the line ``coordinate axis = cut``, or None."""
    pts = dom.points
    off = dom.loop_offsets
    seg = dom.segments
    # each loop's nodes in the order of its segments (outer loop counter-clockwise, holes clockwise): a loop
    # given the other way round keeps its nodes, its segments run backwards (t + 1 -> t)
    rings = []
    for k in range(len(off) - 1):
        nodes = np.arange(off[k], off[k + 1])
        rings.append(nodes if seg[off[k], 0] == off[k] else nodes[::-1])
    near, along = _crossings(pts, rings[0], axis, cut)
    if len(near) != 2 or near[0] == near[1]:  # the outer loop meets the line more than twice (or not at all)
        return None
    if along[0] > along[1]:
        near, along = near[::-1], along[::-1]
    # the ring positions of the chord's ends on their loops, from a to b: (loop, entry, exit) per crossed
    # hole, in the order the line meets them
    crossed = []
    for k in range(1, len(rings)):
        hn, ha = _crossings(pts, rings[k], axis, cut)
        if len(hn) == 0:
            continue
        if len(hn) != 2 or hn[0] == hn[1] or not (along[0] < min(ha) and max(ha) < along[1]):
            return None
        crossed.append((min(ha), k, hn[int(ha[1] < ha[0])], hn[int(ha[1] >= ha[0])]))
    crossed.sort()
    ends = [(0, near[0])]  # (loop, ring position) of each piece's ends, in order from a to b
    for _, k, entry, leave in crossed:
        ends += [(k, entry), (k, leave)]
    ends.append((0, near[1]))
    # the pieces: ends 0-1, 2-3, ... each with nodes at about the size along it
    pieces = []
    for e0, e1 in zip(ends[0::2], ends[1::2]):
        (k0, i0), (k1, i1) = e0, e1
        a, b = int(rings[k0][i0]), int(rings[k1][i1])
        pa, pb = pts[a], pts[b]
        s = np.linspace(0.0, 1.0, 65)
        h = field.at(pa + s[:, None] * (pb - pa))
        if not np.all(np.isfinite(h)) or np.any(h <= 0):
            return None
        length = float(np.hypot(*(pb - pa)))
        n = max(2, round(length * float(np.trapezoid(1.0 / h, s))))
        nodes = pa + np.linspace(0.0, 1.0, n + 1)[1:-1, None] * (pb - pa)
        ring0, ring1 = rings[k0], rings[k1]
        beside = [int(ring0[(i0 + d) % len(ring0)]) for d in (-1, 1)] + [int(ring1[(i1 + d) % len(ring1)]) for d in (-1, 1)]
        if not _clear(pts, seg, a, b, beside, _CLEARANCE * float(h.min())):
            return None
        pieces.append((a, b, nodes))
    chord = np.concatenate([nodes for _, _, nodes in pieces])
    # global ids of each piece's interior nodes, and the path from a to b (-1 across each hole)
    first = chord_base + np.cumsum([0] + [len(nodes) for _, _, nodes in pieces])
    cid = [np.arange(first[j], first[j + 1]) for j in range(len(pieces))]
    path = []
    for j, (a, b, _) in enumerate(pieces):
        path += ([-1] if j else []) + [a, *cid[j].tolist(), b]
    coords = np.concatenate([pts, np.zeros((chord_base - len(pts), 2)), chord])

    # half 0 lies to the right of the direction a -> b: the outer loop from a to b (counter-clockwise), then
    # back along the chord, around each crossed hole on its side; half 1 the outer loop from b to a, then
    # forward along the chord. Either way a crossed hole's arc runs forward along its ring (clockwise).
    ia, ib = ends[0][1], ends[-1][1]
    part0 = _run(rings[0], ia, ib)
    part1 = _run(rings[0], ib, ia)
    ids0 = [part0]
    for j in range(len(pieces) - 1, -1, -1):
        ids0.append(cid[j][::-1])
        if j:
            (k, i_entry), (_, i_leave) = ends[2 * j - 1], ends[2 * j]
            ids0.append(_run(rings[k], i_leave, i_entry))
    ids1 = [part1]
    for j in range(len(pieces)):
        ids1.append(cid[j])
        if j < len(pieces) - 1:
            (k, i_entry), (_, i_leave) = ends[2 * j + 1], ends[2 * j + 2]
            ids1.append(_run(rings[k], i_entry, i_leave))
    loops0 = [np.concatenate(ids0)]
    loops1 = [np.concatenate(ids1)]
    # a hole the line does not cross lies wholly on one side of it: half 0's side is that of part0's far node
    off_cut = pts[part0, axis] - cut
    side0 = np.sign(off_cut[np.argmax(np.abs(off_cut))])
    cut_holes = {k for _, k, _, _ in crossed}
    for k in range(1, len(rings)):
        if k in cut_holes:
            continue
        hole = np.arange(off[k], off[k + 1])  # in input order
        (loops0 if np.sign(pts[hole[0], axis] - cut) == side0 else loops1).append(hole)
    ids = (np.concatenate(loops0), np.concatenate(loops1))
    loops = ([coords[ids_] for ids_ in loops0], [coords[ids_] for ids_ in loops1])
    return Split(loops, ids, chord, np.array(path, dtype=np.int64), len(pts))


def _clear(pts, seg, a, b, near, clearance: float) -> bool:
    """Whether the chord piece a - b crosses no segment, meets the loops at a and b at 30 degrees or more
    (``near``: the loop's nodes before and after a, then those of b) and passes every other node at
    ``clearance`` or more."""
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


def second_level(split: Split, size) -> list:
    """Each half's own split (:func:`plan` on the half, at the same size), or None for a half below
    ``MIN_NODES`` or without a line across it."""
    from .domain import prepare_domain
    from .sizing import make_size_field

    out = []
    for loops in split.loops:
        half = prepare_domain(loops)
        field = make_size_field(size, half.bbox)
        out.append(plan(half, field, field.estimate_nodes(half.area, half.bbox), len(half.points) + 4))
    return out


def mesh_halves(split: Split, size, refine, join_pieces):
    """The two halves refined at the same time: ``refine(loops)`` gives a piece's workspace after refinement,
    renumbered (``delvor.triangulate``'s steps 1 to 4 on it). A half large enough is cut again
    (:func:`second_level`) and its two pieces joined by ``join_pieces(its split, [piece 0, piece 1])``, so
    that two threads share up to four pieces, each thread taking the next as it comes free: a thread that
    runs slower (a shared machine's cores are not always equal) refines fewer. The pieces are the same for
    any thread count from two on, so the mesh is too."""
    subs = second_level(split, size)
    tasks = []  # (half, loops)
    for k in (0, 1):
        tasks += [(k, loops) for loops in (subs[k].loops if subs[k] is not None else (split.loops[k],))]
    with ThreadPoolExecutor(2, thread_name_prefix="delvor-half") as pool:
        futures = [pool.submit(refine, loops) for _, loops in tasks]
        halves = []
        for k in (0, 1):
            mine = [f.result() for (kk, _), f in zip(tasks, futures) if kk == k]
            # half 0's pieces are joined here while the threads refine half 1's
            halves.append(mine[0] if subs[k] is None else join_pieces(subs[k], mine))
        return halves, sum(len(sub.loops) if sub is not None else 1 for sub in subs)


def sizes(split: Split, halves, nb: int, n_dummy: int) -> tuple[int, int]:
    """The nodes and elements of the joined mesh (see :func:`join`)."""
    interior = sum(int(h.cnt[0]) - len(ids) - n_dummy for h, ids in zip(halves, split.ids))
    return nb + n_dummy + len(split.chord) + interior, sum(int(h.cnt[1]) for h in halves)


def join(split: Split, halves: list, nb: int, n_dummy: int, ws) -> np.ndarray | None:
    """The halves' workspaces (each renumbered, without dead slots) as one mesh in the workspace ``ws``
    (rows from 0; :func:`sizes` tells how many), in the kernel's numbering: the domain's ``nb`` boundary
    nodes, ``n_dummy`` unused ones (the fictitious rectangle's place), the chord's nodes, then half 0's
    interior nodes and half 1's, each half in its own order; half 0's elements, then half 1's. The sides
    along the chord are linked; the others without a neighbour are the domain's segments (``C``). The
    halves are emptied from the list as they are copied. Returns the elements on either side of the chord
    (the Delaunay flips start from them), or None when a chord side is not found once in each half (not
    expected; the domain is then refined whole)."""
    from .kernel.topology import INDEX, append_mesh

    path = split.path
    on = np.flatnonzero(path >= 0)
    pos = np.full(ws.P.shape[0], -1, dtype=INDEX)
    pos[path[on]] = on  # a hole between two pieces leaves a gap of one position
    LINK = np.full((len(path) - 1, 2), -1, dtype=np.int64)
    sides = int(np.count_nonzero((path[:-1] >= 0) & (path[1:] >= 0)))
    start = nb + n_dummy + len(split.chord)
    t_off = 0
    for k, ids in enumerate(split.ids):
        h = halves[k]
        halves[k] = None  # its arrays are freed once copied
        n_k, m_k, nbk = int(h.cnt[0]), int(h.cnt[1]), len(ids)
        g = np.empty(n_k, dtype=INDEX)
        g[:nbk] = ids
        g[nbk:nbk + n_dummy] = -1  # the half's own fictitious nodes: no live element uses them
        g[nbk + n_dummy:] = start + np.arange(n_k - nbk - n_dummy)
        listed = append_mesh(h.P, h.H, h.T, h.N, h.VT, n_k, m_k, g, pos, t_off, ws.P, ws.H, ws.T, ws.N, ws.C,
                             ws.VT, LINK, k)
        if listed != sides:
            return None
        t_off += m_k
        start += n_k - nbk - n_dummy
    LINK = LINK[LINK[:, 0] >= 0]
    if len(LINK) != sides or np.any(LINK[:, 1] < 0):
        return None
    t0, i0 = np.divmod(LINK[:, 0], 3)
    t1, i1 = np.divmod(LINK[:, 1], 3)
    ws.N[t0, i0] = t1
    ws.N[t1, i1] = t0
    ws.C[t0, i0] = 0
    ws.C[t1, i1] = 0
    return np.concatenate([t0, t1])

