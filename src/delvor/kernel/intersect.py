"""Boundary checks on plain arrays: duplicate nodes, segment intersections, loop orientation and nesting.

Every function here takes and returns plain numpy arrays and scalars. Points are an ``(n, 2)`` float64
array, segments an ``(m, 2)`` int64 array of node indices. All geometric decisions are exact sign tests
(:func:`orient2d` and coordinate comparisons); floating point arithmetic is used only to choose buckets,
and the buckets are built so that a rounding error can add candidates but never lose one.

Intersection search
-------------------
A hierarchical uniform grid. Level ``l`` holds the segments whose (Chebyshev) length lies in
``(h0 2^(l-1), h0 2^l]`` (``h0``: the shortest length) in square cells of side ``2 h0 2^l``, so every
segment is registered in at most 2 x 2 cells of its own level and memory stays linear in the number of
segments, whatever the spread of lengths (a long outer edge next to a finely divided hole costs
nothing). Cells of all levels are hashed (Z-order key modulo a prime) into one table of about as many
buckets as entries; neighbouring cells mostly land in neighbouring buckets, which keeps the walk along
a boundary cache friendly. Each segment is then tested against the segments of its own level (higher
index only) and of every coarser occupied level in the cells its box covers there; boxes that overlap
share a cell on every level because the cell of a coordinate is a monotone function of it, so no pair
is missed. The lowest meeting pair found is kept, which makes the answer the lexicographically lowest
meeting pair.

The cost is linear for boundaries whose segments are short compared with their distances to the
non-adjacent ones; it degrades towards quadratic when many segments share one small region with
overlapping boxes (for instance many long spikes converging on one point, or thousands of long parallel
teeth of a comb closer together than their length). Once a meeting pair is known, every bucket scan stops at
the first member that cannot give a lower pair, so an input with very many crossings (a zigzag across its
whole extent) is reported as fast as its first crossing segment is scanned.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import jit
from .predicates import orient2d

# Pair relations returned by ``segment_relation``.
REL_NONE = 0
REL_CROSS = 1  # the interiors cross at a single point
REL_TOUCH = 2  # an end node of one segment lies on the other (not collinear)
REL_OVERLAP = 3  # collinear segments sharing at least one point
REL_FOLD = 4  # segments sharing one node fold back onto each other
REL_SAME = 5  # both segments join the same two nodes
REL_DEGENERATE = 6  # a segment has zero length

_CELL_FACTOR = 2.0  # grid cell size / longest segment length of a level
_GOLDEN = 0x9E3779B97F4A7C15
_MIX = 0xBF58476D1CE4E5B9


@jit(internal=True)
def _on_box(ax, ay, bx, by, px, py):
    """Whether p lies in the closed bounding box of a and b (for p collinear with a, b: on the segment)."""
    return min(ax, bx) <= px <= max(ax, bx) and min(ay, by) <= py <= max(ay, by)


@jit(internal=True)
def _sgn(v):
    if v > 0.0:
        return 1
    if v < 0.0:
        return -1
    return 0


@jit
def segment_relation(pts, seg, i, j):
    """How segments ``i`` and ``j`` meet: ``(relation, node)``.

    ``relation`` is one of the ``REL_*`` codes (``REL_NONE`` when they are disjoint). ``node`` is the
    index of a node of one segment that lies on the other one (for touching, overlapping and folding
    segments), else -1. Segments sharing one node index are adjacent: they may meet only at that node.
    """
    a0 = seg[i, 0]
    a1 = seg[i, 1]
    b0 = seg[j, 0]
    b1 = seg[j, 1]
    if (pts[a0, 0] == pts[a1, 0] and pts[a0, 1] == pts[a1, 1]) or (
        pts[b0, 0] == pts[b1, 0] and pts[b0, 1] == pts[b1, 1]
    ):
        return REL_DEGENERATE, -1
    if (a0 == b0 and a1 == b1) or (a0 == b1 and a1 == b0):
        return REL_SAME, -1
    shared = -1
    u = -1
    w = -1
    if a0 == b0:
        shared, u, w = a0, a1, b1
    elif a0 == b1:
        shared, u, w = a0, a1, b0
    elif a1 == b0:
        shared, u, w = a1, a0, b1
    elif a1 == b1:
        shared, u, w = a1, a0, b0
    if shared >= 0:
        sx = pts[shared, 0]
        sy = pts[shared, 1]
        ux = pts[u, 0]
        uy = pts[u, 1]
        wx = pts[w, 0]
        wy = pts[w, 1]
        if orient2d(ux, uy, sx, sy, wx, wy) != 0.0:
            return REL_NONE, -1
        # Collinear: they overlap iff u and w lie on the same side of the shared node.
        if ux != sx:
            if (ux > sx) != (wx > sx):
                return REL_NONE, -1
            w_nearer = (wx <= ux) if ux > sx else (wx >= ux)
        else:
            if (uy > sy) != (wy > sy):
                return REL_NONE, -1
            w_nearer = (wy <= uy) if uy > sy else (wy >= uy)
        return REL_FOLD, (w if w_nearer else u)

    ax = pts[a0, 0]
    ay = pts[a0, 1]
    bx = pts[a1, 0]
    by = pts[a1, 1]
    cx = pts[b0, 0]
    cy = pts[b0, 1]
    dx = pts[b1, 0]
    dy = pts[b1, 1]
    d1 = _sgn(orient2d(ax, ay, bx, by, cx, cy))
    d2 = _sgn(orient2d(ax, ay, bx, by, dx, dy))
    d3 = _sgn(orient2d(cx, cy, dx, dy, ax, ay))
    d4 = _sgn(orient2d(cx, cy, dx, dy, bx, by))
    if d1 * d2 < 0 and d3 * d4 < 0:
        return REL_CROSS, -1
    collinear = d1 == 0 and d2 == 0
    rel = REL_OVERLAP if collinear else REL_TOUCH
    if d1 == 0 and _on_box(ax, ay, bx, by, cx, cy):
        return rel, b0
    if d2 == 0 and _on_box(ax, ay, bx, by, dx, dy):
        return rel, b1
    if d3 == 0 and _on_box(cx, cy, dx, dy, ax, ay):
        return rel, a0
    if d4 == 0 and _on_box(cx, cy, dx, dy, bx, by):
        return rel, a1
    return REL_NONE, -1


# Up to this many segments (or nodes) the pairwise tests are the faster ones (16 segments: 1.8 against
# 4.2 µs; 64: about even), and the ones to compile: 0.6 s against about 4.5 s for the grid of
# find_intersection.
PAIRWISE_MAX = 64


@jit
def find_intersection_pairwise(pts, seg):
    """:func:`find_intersection` by testing every pair whose bounding boxes meet, for few segments.

    The same answer (the lexicographically lowest meeting pair, or ``(-1, -1)``) in ``O(m**2)`` box tests;
    :data:`PAIRWISE_MAX` says where the grid becomes the faster one.
    """
    m = seg.shape[0]
    for i in range(m):
        ax = pts[seg[i, 0], 0]
        ay = pts[seg[i, 0], 1]
        bx = pts[seg[i, 1], 0]
        by = pts[seg[i, 1], 1]
        x0 = min(ax, bx)
        x1 = max(ax, bx)
        y0 = min(ay, by)
        y1 = max(ay, by)
        for j in range(i + 1, m):
            cx = pts[seg[j, 0], 0]
            cy = pts[seg[j, 0], 1]
            dx = pts[seg[j, 1], 0]
            dy = pts[seg[j, 1], 1]
            if min(cx, dx) > x1 or max(cx, dx) < x0 or min(cy, dy) > y1 or max(cy, dy) < y0:
                continue
            if segment_relation(pts, seg, i, j)[0] != REL_NONE:
                return i, j
    return -1, -1


@jit(internal=True)
def _cell(v, vmin, h, nmax):
    """Grid column (or row) of coordinate v: monotone non-decreasing in v, clipped to [0, nmax - 1]."""
    c = math.floor((v - vmin) / h)
    if c < 0.0:
        return 0
    if c > nmax - 1:
        return nmax - 1
    return int(c)


@jit(internal=True)
def _spread_bits(v):
    """The low 32 bits of v moved to the even bit positions."""
    v = np.uint64(v) & np.uint64(0xFFFFFFFF)
    v = (v | (v << np.uint64(16))) & np.uint64(0x0000FFFF0000FFFF)
    v = (v | (v << np.uint64(8))) & np.uint64(0x00FF00FF00FF00FF)
    v = (v | (v << np.uint64(4))) & np.uint64(0x0F0F0F0F0F0F0F0F)
    v = (v | (v << np.uint64(2))) & np.uint64(0x3333333333333333)
    v = (v | (v << np.uint64(1))) & np.uint64(0x5555555555555555)
    return v


@jit(internal=True)
def _bucket(cx, cy, lv, size):
    """Bucket of cell (cx, cy) of grid level lv: its Z-order (Morton) key, offset by level, modulo the
    prime table size.

    Cells close to each other mostly get close keys, hence close buckets: walking along a boundary
    touches memory locally. The prime modulus keeps rows, columns and diagonals of cells from
    colliding periodically.
    """
    key = _spread_bits(cx) | (_spread_bits(cy) << np.uint64(1))
    key = key + np.uint64(lv) * np.uint64(_GOLDEN)
    return np.int64(key % np.uint64(size))


@jit(internal=True)
def _prime_at_least(v):
    p = max(v, 17) | 1
    while True:
        d = 3
        prime = True
        while d * d <= p:
            if p % d == 0:
                prime = False
                break
            d += 2
        if prime:
            return p
        p += 2


@jit(allocates=True)
def find_intersection(pts, seg):
    """The lexicographically lowest pair ``(i, j)``, ``i < j``, of segments that meet, or ``(-1, -1)``.

    Segments sharing one node index may meet only at that node (see :func:`segment_relation`); all
    other pairs must be disjoint. Coordinates must be finite. For at most :data:`PAIRWISE_MAX` segments
    :func:`find_intersection_pairwise` gives the same answer faster.
    """
    m = seg.shape[0]
    if m < 2:
        return -1, -1
    sx0 = np.empty(m)
    sx1 = np.empty(m)
    sy0 = np.empty(m)
    sy1 = np.empty(m)
    xmin = np.inf
    ymin = np.inf
    xmax = -np.inf
    ymax = -np.inf
    lmin = np.inf
    for s in range(m):
        ax = pts[seg[s, 0], 0]
        ay = pts[seg[s, 0], 1]
        bx = pts[seg[s, 1], 0]
        by = pts[seg[s, 1], 1]
        sx0[s] = min(ax, bx)
        sx1[s] = max(ax, bx)
        sy0[s] = min(ay, by)
        sy1[s] = max(ay, by)
        xmin = min(xmin, sx0[s])
        xmax = max(xmax, sx1[s])
        ymin = min(ymin, sy0[s])
        ymax = max(ymax, sy1[s])
        length = max(sx1[s] - sx0[s], sy1[s] - sy0[s])
        if length > 0.0:
            lmin = min(lmin, length)
    width = xmax - xmin
    height = ymax - ymin
    span = max(width, height)
    if not (span > 0.0):
        span = 1.0
    # Level l holds the segments of (Chebyshev) length in (h0 2^(l-1), h0 2^l], in cells of size
    # _CELL_FACTOR h0 2^l; so a segment's box covers at most 2 x 2 cells of its level. h0 is the
    # shortest length, but at most 2^30 cells along an axis.
    h0 = lmin if lmin < np.inf else span
    h0 = max(h0, span / 2.0**30)
    level = np.zeros(m, np.int64)
    maxlevel = 0
    for s in range(m):
        length = max(sx1[s] - sx0[s], sy1[s] - sy0[s])
        lv = 0
        hl = h0
        while length > hl:
            hl *= 2.0
            lv += 1
        level[s] = lv
        maxlevel = max(maxlevel, lv)
    cellsize = np.empty(maxlevel + 1)
    nx = np.empty(maxlevel + 1, np.int64)
    ny = np.empty(maxlevel + 1, np.int64)
    used = np.zeros(maxlevel + 1, np.bool_)
    hl = _CELL_FACTOR * h0
    for lv in range(maxlevel + 1):
        cellsize[lv] = hl
        nx[lv] = int(width / hl) + 1
        ny[lv] = int(height / hl) + 1
        hl *= 2.0
    for s in range(m):
        used[level[s]] = True
    nused = 0
    for lv in range(maxlevel + 1):
        if used[lv]:
            nused += 1
    levels = np.empty(nused, np.int64)
    t = 0
    for lv in range(maxlevel + 1):
        if used[lv]:
            levels[t] = lv
            t += 1

    # Entries: every segment in the cells of its level that its box covers.
    cstart = np.empty(m + 1, np.int64)
    cstart[0] = 0
    for s in range(m):
        lv = level[s]
        h = cellsize[lv]
        c0 = _cell(sx0[s], xmin, h, nx[lv])
        c1 = _cell(sx1[s], xmin, h, nx[lv])
        r0 = _cell(sy0[s], ymin, h, ny[lv])
        r1 = _cell(sy1[s], ymin, h, ny[lv])
        cstart[s + 1] = cstart[s] + (c1 - c0 + 1) * (r1 - r0 + 1)
    nent = cstart[m]
    size = _prime_at_least(nent + nent // 4)
    cells = np.empty(nent, np.int32)
    bstart = np.zeros(size + 1, np.int64)
    e = 0
    for s in range(m):
        lv = level[s]
        h = cellsize[lv]
        c0 = _cell(sx0[s], xmin, h, nx[lv])
        c1 = _cell(sx1[s], xmin, h, nx[lv])
        r0 = _cell(sy0[s], ymin, h, ny[lv])
        r1 = _cell(sy1[s], ymin, h, ny[lv])
        for r in range(r0, r1 + 1):
            for c in range(c0, c1 + 1):
                b = _bucket(c, r, lv, size)
                cells[e] = b
                bstart[b + 1] += 1
                e += 1
    for b in range(size):
        bstart[b + 1] += bstart[b]
    fill = bstart[:size].copy()
    members = np.empty(nent, np.int32)
    for s in range(m):
        for e in range(cstart[s], cstart[s + 1]):
            b = cells[e]
            members[fill[b]] = s
            fill[b] += 1

    # Scan: segment i meets every segment j of its own or a coarser level in the cells of that level
    # covered by its box. A pair on one level is tested from its lower index, a pair on two levels
    # from its finer segment; the lowest meeting pair is kept.
    best_i = m
    best_j = m
    stamp = np.full(m, -1, np.int64)
    c0 = c1 = r0 = r1 = 0
    for i in range(m):
        li = level[i]
        for t in range(nused):
            lv = levels[t]
            if lv < li:
                continue
            if lv == li:
                e0 = cstart[i]  # the cells of its own level: where i itself is registered
                e1 = cstart[i + 1]
            else:
                h = cellsize[lv]
                c0 = _cell(sx0[i], xmin, h, nx[lv])
                c1 = _cell(sx1[i], xmin, h, nx[lv])
                r0 = _cell(sy0[i], ymin, h, ny[lv])
                r1 = _cell(sy1[i], ymin, h, ny[lv])
                e0 = 0
                e1 = (c1 - c0 + 1) * (r1 - r0 + 1)
            for e in range(e0, e1):
                if lv == li:
                    b = cells[e]
                else:
                    b = _bucket(c0 + e % (c1 - c0 + 1), r0 + e // (c1 - c0 + 1), lv, size)
                for q in range(bstart[b], bstart[b + 1]):
                    j = members[q]
                    lo = min(i, j)
                    hi = max(i, j)
                    if lo > best_i or (lo == best_i and hi >= best_j):
                        # A bucket lists its segments in increasing order, and the pair (min(i, j),
                        # max(i, j)) grows lexicographically with j: no later member can give a lower pair.
                        break
                    lj = level[j]
                    if lj < li or (lj == li and j <= i):
                        continue  # tested from j
                    if stamp[j] == i:
                        continue
                    stamp[j] = i
                    if sx0[j] > sx1[i] or sx0[i] > sx1[j] or sy0[j] > sy1[i] or sy0[i] > sy1[j]:
                        continue
                    rel, node = segment_relation(pts, seg, i, j)
                    if rel != REL_NONE:
                        best_i = lo
                        best_j = hi
    if best_i < m:
        return best_i, best_j
    return -1, -1


@jit
def find_duplicate_pairwise(pts):
    """:func:`find_duplicate` by comparing every pair, for few nodes (:data:`PAIRWISE_MAX`): the same answer,
    and 0.1 s to compile against about 1 s for the hash table."""
    for j in range(pts.shape[0]):
        for i in range(j):
            if pts[i, 0] == pts[j, 0] and pts[i, 1] == pts[j, 1]:
                return i, j
    return -1, -1


@jit(allocates=True)
def find_duplicate(pts):
    """The pair ``(i, j)``, ``i < j``, of nodes with equal coordinates and the lowest ``j``, or (-1, -1).

    With the lowest ``j``, ``i`` is the one node before it at the same place (two would be a pair with a
    lower ``j``). For at most :data:`PAIRWISE_MAX` nodes :func:`find_duplicate_pairwise` is faster.
    """
    n = pts.shape[0]
    size = 16
    bits = 4
    while size < 2 * n:
        size *= 2
        bits += 1
    shift = np.uint64(64 - bits)
    mask = size - 1
    table = np.full(size, -1, np.int64)
    flat = np.empty(2 * n, np.float64)
    for i in range(n):
        flat[2 * i] = pts[i, 0] + 0.0  # -0.0 + 0.0 == +0.0: equal values get equal bits
        flat[2 * i + 1] = pts[i, 1] + 0.0
    raw = flat.view(np.uint64)
    for i in range(n):
        hv = raw[2 * i] * np.uint64(_GOLDEN)
        hv = (hv ^ raw[2 * i + 1]) * np.uint64(_MIX)
        hv = hv ^ (hv >> np.uint64(29))
        hv = hv * np.uint64(_GOLDEN)
        slot = np.int64(hv >> shift)
        while True:
            other = table[slot]
            if other < 0:
                table[slot] = i
                break
            if pts[other, 0] == pts[i, 0] and pts[other, 1] == pts[i, 1]:
                return other, i
            slot = (slot + 1) & mask
    return -1, -1


@jit
def first_collinear_loop(pts, loop_offsets):
    """Index of the first loop whose nodes all lie on one line (zero area), or -1.

    Nodes must be pairwise distinct.
    """
    nloops = loop_offsets.shape[0] - 1
    for k in range(nloops):
        start = loop_offsets[k]
        stop = loop_offsets[k + 1]
        if stop - start < 3:
            return k
        ax = pts[start, 0]
        ay = pts[start, 1]
        bx = pts[start + 1, 0]
        by = pts[start + 1, 1]
        flat = True
        for t in range(start + 2, stop):
            if orient2d(ax, ay, bx, by, pts[t, 0], pts[t, 1]) != 0.0:
                flat = False
                break
        if flat:
            return k
    return -1


@jit(allocates=True)
def loop_orientations(pts, loop_offsets):
    """+1 for every counter-clockwise loop, -1 for clockwise ones (loops must be simple).

    Decided exactly at the lowest (then leftmost) node, which is a convex corner of a simple loop.
    """
    nloops = loop_offsets.shape[0] - 1
    out = np.zeros(nloops, np.int64)
    for k in range(nloops):
        start = loop_offsets[k]
        stop = loop_offsets[k + 1]
        n = stop - start
        best = start
        for t in range(start + 1, stop):
            if pts[t, 1] < pts[best, 1] or (pts[t, 1] == pts[best, 1] and pts[t, 0] < pts[best, 0]):
                best = t
        prv = start + (best - start - 1) % n
        nxt = start + (best - start + 1) % n
        out[k] = _sgn(orient2d(pts[prv, 0], pts[prv, 1], pts[best, 0], pts[best, 1], pts[nxt, 0], pts[nxt, 1]))
    return out


@jit(internal=True)
def _crosses_ray(ax, ay, bx, by, px, py):
    """Whether segment a-b crosses the ray from p towards +x (half-open rule, exact).

    p must not lie on the segment.
    """
    if (ay > py) == (by > py):
        return False
    o = orient2d(ax, ay, bx, by, px, py)
    return (by > ay and o > 0.0) or (by < ay and o < 0.0)


@jit(allocates=True)
def locate_points(pts, seg, seg_loop, qx, qy, qloop):
    """Even-odd location of query points: ``(in_first, in_others)``, two int64 arrays of 0 / 1.

    Query ``q`` at ``(qx[q], qy[q])`` belongs to loop ``qloop[q]`` and must not lie on any other loop.
    ``in_first[q]`` is the parity of the crossings of its ray with loop 0, ``in_others[q]`` the parity of
    its crossings with all loops other than 0 and its own. Segments of the query's own loop are skipped.

    When loops do not meet, ``in_first[q]`` says whether ``q`` is inside loop 0; and some hole lies
    inside another hole iff some hole's query has an odd ``in_others`` (a hole inside exactly one other
    hole always exists then). Segments are bucketed in horizontal strips; rays run towards +x.
    """
    m = seg.shape[0]
    nq = qx.shape[0]
    in_first = np.zeros(nq, np.int64)
    in_others = np.zeros(nq, np.int64)
    if m == 0 or nq == 0:
        return in_first, in_others
    ymin = np.inf
    ymax = -np.inf
    sumdy = 0.0
    for s in range(m):
        ya = pts[seg[s, 0], 1]
        yb = pts[seg[s, 1], 1]
        ymin = min(ymin, min(ya, yb))
        ymax = max(ymax, max(ya, yb))
        sumdy += abs(yb - ya)
    height = ymax - ymin
    hs = sumdy / m  # strip height: about one strip per segment's vertical extent
    if not (hs > 0.0) or not math.isfinite(hs):
        hs = height if height > 0.0 else 1.0
    hs = max(hs, height / (4.0 * m + 1.0), height / 2.0**30)
    ns = int(height / hs) + 1
    count = np.zeros(ns + 1, np.int64)
    for s in range(m):
        ya = pts[seg[s, 0], 1]
        yb = pts[seg[s, 1], 1]
        r0 = _cell(min(ya, yb), ymin, hs, ns)
        r1 = _cell(max(ya, yb), ymin, hs, ns)
        for r in range(r0, r1 + 1):
            count[r + 1] += 1
    for r in range(ns):
        count[r + 1] += count[r]
    nent = count[ns]
    fill = count[:ns].copy()
    # Strip entries carry a copy of their segment (scanned sequentially).
    ex0 = np.empty(nent)
    ey0 = np.empty(nent)
    ex1 = np.empty(nent)
    ey1 = np.empty(nent)
    eloop = np.empty(nent, np.int64)
    for s in range(m):
        ya = pts[seg[s, 0], 1]
        yb = pts[seg[s, 1], 1]
        r0 = _cell(min(ya, yb), ymin, hs, ns)
        r1 = _cell(max(ya, yb), ymin, hs, ns)
        for r in range(r0, r1 + 1):
            e = fill[r]
            ex0[e] = pts[seg[s, 0], 0]
            ey0[e] = ya
            ex1[e] = pts[seg[s, 1], 0]
            ey1[e] = yb
            eloop[e] = seg_loop[s]
            fill[r] += 1
    for q in range(nq):
        px = qx[q]
        py = qy[q]
        own = qloop[q]
        first = 0
        others = 0
        r = _cell(py, ymin, hs, ns)
        for e in range(count[r], count[r + 1]):
            if (ey0[e] > py) == (ey1[e] > py):
                continue
            lp = eloop[e]
            if lp == own:
                continue
            if _crosses_ray(ex0[e], ey0[e], ex1[e], ey1[e], px, py):
                if lp == 0:
                    first ^= 1
                else:
                    others ^= 1
        in_first[q] = first
        in_others[q] = others
    return in_first, in_others


@jit(allocates=True)
def loop_parities(pts, seg, seg_loop, nloops, px, py):
    """Parity of the crossings of the ray from (px, py) towards +x with every loop (int64 array).

    A plain scan over all segments, for reporting: p must not lie on any segment counted.
    """
    out = np.zeros(nloops, np.int64)
    for s in range(seg.shape[0]):
        if _crosses_ray(pts[seg[s, 0], 0], pts[seg[s, 0], 1], pts[seg[s, 1], 0], pts[seg[s, 1], 1], px, py):
            out[seg_loop[s]] ^= 1
    return out


@jit(allocates=True)
def loop_areas(pts, loop_offsets):
    """Signed shoelace area of every loop (> 0 counter-clockwise), relative to each loop's first node."""
    nloops = loop_offsets.shape[0] - 1
    out = np.zeros(nloops)
    for k in range(nloops):
        start = loop_offsets[k]
        stop = loop_offsets[k + 1]
        x0 = pts[start, 0]
        y0 = pts[start, 1]
        acc = 0.0
        for t in range(start + 1, stop - 1):
            acc += (pts[t, 0] - x0) * (pts[t + 1, 1] - y0) - (pts[t + 1, 0] - x0) * (pts[t, 1] - y0)
        out[k] = 0.5 * acc
    return out


@jit
def check_coordinates(pts, loop_offsets, max_coordinate, min_extent, seg, seg_loop, bbox):
    """The first checks of :func:`delvor.domain.prepare_domain` in one pass, for the common case: True
    when every coordinate is finite and at most ``max_coordinate`` in magnitude and the bounding box spans
    at least ``min_extent``. Fills ``bbox`` (xmin, ymin, xmax, ymax), and the segments ``seg`` (input
    direction: segment t of loop k joins its nodes t and t + 1, cyclically) with their loops ``seg_loop``.
    """
    xmin = np.inf
    ymin = np.inf
    xmax = -np.inf
    ymax = -np.inf
    for i in range(pts.shape[0]):
        x = pts[i, 0]
        y = pts[i, 1]
        if not (abs(x) <= max_coordinate and abs(y) <= max_coordinate):  # also NaN and inf
            return False
        xmin = min(xmin, x)
        xmax = max(xmax, x)
        ymin = min(ymin, y)
        ymax = max(ymax, y)
    bbox[0] = xmin
    bbox[1] = ymin
    bbox[2] = xmax
    bbox[3] = ymax
    for k in range(loop_offsets.shape[0] - 1):
        a = loop_offsets[k]
        b = loop_offsets[k + 1]
        for t in range(a, b):
            seg[t, 0] = t
            seg[t, 1] = t + 1 if t + 1 < b else a
            seg_loop[t] = k
    return max(xmax - xmin, ymax - ymin) >= min_extent
