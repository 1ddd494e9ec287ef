"""What the paper leaves out: boundary segments recovered as edges, constrained Delaunay, exterior removal.

``recover_segments`` makes every input segment an edge of the triangulation by edge flips only (Sloan
1993), so no Steiner node is ever put on a boundary segment; ``lawson`` then restores the constrained
Delaunay property by flipping every non-constrained side that fails the empty-circle test; and
``remove_exterior`` keeps only the triangles reached from the inner side of some segment without crossing
a segment, which removes the fictitious rectangle's triangles, the exterior of a non-convex domain and the
holes in one flood (section 4, "triangles which lie exterior of the domain should also be removed").
"""

from __future__ import annotations

import numpy as np

from ._jit import jit
from .insert import CNT_HIGH, CNT_LIVE, release_triangle
from .predicates import incircle, orient2d
from .topology import FLIP_FAILED, OK, RECOVER_FAILED, corner_of, find_edge, flip, nxt, prv, side_to


@jit(internal=True)
def _first_crossing(P, T, N, VT, a, b, limit):
    """Around node ``a``, the triangle whose interior the segment a -> b enters, as (t, left, right).

    ``left`` / ``right`` are the ends of the first crossed side, left / right of a -> b. Returns
    (-1, v, -2) when a node v lies on the open segment (invalid input), (-1, -1, -1) on failure.
    """
    ax, ay = P[a, 0], P[a, 1]
    bx, by = P[b, 0], P[b, 1]
    t0 = VT[a]
    t = t0
    for _ in range(limit):
        k = corner_of(T, t, a)
        c1 = T[t, nxt(k)]
        c2 = T[t, prv(k)]
        o1 = orient2d(ax, ay, bx, by, P[c1, 0], P[c1, 1])
        o2 = orient2d(ax, ay, bx, by, P[c2, 0], P[c2, 1])
        if o1 == 0.0 and (P[c1, 0] - ax) * (bx - ax) + (P[c1, 1] - ay) * (by - ay) > 0.0:
            return -1, c1, -2
        if o1 < 0.0 and o2 > 0.0:
            return t, c2, c1
        t = N[t, prv(k)]
        if t < 0 or t == t0:
            break
    return -1, -1, -1


@jit(internal=True)
def _enqueue(EL, ER, head, n, left, right):
    """Append the side (left, right) to the queue EL/ER[head:n], moving the live part to the front when
    the arrays are full. Returns the new (head, n)."""
    if n >= EL.shape[0]:
        k = 0
        for q in range(head, n):
            EL[k] = EL[q]
            ER[k] = ER[q]
            k += 1
        n = k
        head = 0
    EL[n] = left
    ER[n] = right
    return head, n + 1


@jit(internal=True)
def recover_segment(P, T, N, C, VT, EL, ER, a, b, limit):
    """Make a -> b an edge by flipping the sides it crosses (Sloan's algorithm). Returns (status, node).

    ``node`` >= 0 names a node found on the open segment (the input is invalid there).

    Notes
    -----
    Not in the paper (it assumes the boundary triangulation holds every boundary side). Flips only, so the
    segment is never split.
    """
    t, _ = find_edge(T, N, VT, a, b, limit)
    if t >= 0:
        return OK, -1
    t, left, right = _first_crossing(P, T, N, VT, a, b, limit)
    if t < 0:
        if right == -2:
            return RECOVER_FAILED, left
        return RECOVER_FAILED, -1
    ax, ay = P[a, 0], P[a, 1]
    bx, by = P[b, 0], P[b, 1]
    # collect the crossed sides, walking from a to b
    n = 0
    cap = EL.shape[0]
    for _ in range(limit):
        EL[n] = left
        ER[n] = right
        n += 1
        if n >= cap:
            return RECOVER_FAILED, -1
        u, s = find_edge(T, N, VT, left, right, limit)  # the triangle beyond the side, seen from a
        if u < 0:
            return RECOVER_FAILED, -1
        q = T[u, prv(s)]
        if q == b:
            break
        o = orient2d(ax, ay, bx, by, P[q, 0], P[q, 1])
        if o == 0.0:
            return RECOVER_FAILED, q
        if o > 0.0:
            left = q
        else:
            right = q
    # flip until no side crosses the segment; a side that cannot be flipped yet goes to the back
    head = 0
    for _ in range(limit * 64 + 1024):
        if head == n:
            return OK, -1
        l = EL[head]
        r = ER[head]
        head += 1
        t, i = find_edge(T, N, VT, l, r, limit)
        if t < 0:
            return RECOVER_FAILED, -1
        u = N[t, i]
        x = T[t, prv(i)]
        j = side_to(N, u, t)
        y = T[u, prv(j)]
        ox_l = orient2d(P[x, 0], P[x, 1], P[y, 0], P[y, 1], P[l, 0], P[l, 1])
        ox_r = orient2d(P[x, 0], P[x, 1], P[y, 0], P[y, 1], P[r, 0], P[r, 1])
        if (ox_l > 0.0 and ox_r < 0.0) or (ox_l < 0.0 and ox_r > 0.0):
            flip(T, N, C, VT, t, i)
            # the new diagonal x - y still crosses a -> b when x and y are strictly on opposite sides
            if x != a and x != b and y != a and y != b:
                sx = orient2d(ax, ay, bx, by, P[x, 0], P[x, 1])
                sy = orient2d(ax, ay, bx, by, P[y, 0], P[y, 1])
                if (sx > 0.0 and sy < 0.0) or (sx < 0.0 and sy > 0.0):
                    if sx > 0.0:
                        head, n = _enqueue(EL, ER, head, n, x, y)
                    else:
                        head, n = _enqueue(EL, ER, head, n, y, x)
        else:
            head, n = _enqueue(EL, ER, head, n, l, r)
    return RECOVER_FAILED, -1


@jit
def flag_segments(T, N, C, VT, SEG, limit):
    """Flag both sides of every segment SEG[k] = (a, b) as constrained; -1 when every segment is a side of
    the triangulation, else the first missing one (the segments before it are flagged already, which
    segment recovery leaves as they are: a valid segment is never crossed by another).

    The boundary triangulation often holds every segment already: then ``recover_segments`` is not
    needed, and not compiled either.
    """
    for k in range(SEG.shape[0]):
        t, i = find_edge(T, N, VT, SEG[k, 0], SEG[k, 1], limit)
        if t < 0:
            return k
        C[t, i] = 1
        u = N[t, i]
        if u >= 0:
            C[u, side_to(N, u, t)] = 1
    return -1


@jit
def recover_segments(P, T, N, C, VT, EL, ER, SEG, limit):
    """Recover every segment SEG[k] = (a, b), then flag both sides of each as constrained.

    Returns (status, segment index, node on the segment or -1).
    """
    for k in range(SEG.shape[0]):
        status, node = recover_segment(P, T, N, C, VT, EL, ER, SEG[k, 0], SEG[k, 1], limit)
        if status != OK:
            return status, k, node
    k = flag_segments(T, N, C, VT, SEG, limit)
    if k >= 0:
        return RECOVER_FAILED, k, -1
    return OK, -1, -1


@jit(inline="always")
def is_locally_delaunay(P, T, N, t, i):
    """True when side ``i`` of ``t`` passes the empty-circle test against the apex of its neighbour.

    A side whose quadrilateral is not strictly convex counts as Delaunay (it cannot be flipped; with
    exact predicates a failing side always has a convex quadrilateral, this is a guard).
    """
    u = N[t, i]
    if u < 0:
        return True
    j = side_to(N, u, np.int64(t))  # (int64, as at the other calls: side_to compiles once)
    q = T[u, prv(j)]
    a, b, c = T[t, 0], T[t, 1], T[t, 2]
    if incircle(P[a, 0], P[a, 1], P[b, 0], P[b, 1], P[c, 0], P[c, 1], P[q, 0], P[q, 1]) <= 0.0:
        return True
    p0 = T[t, i]
    p1 = T[t, nxt(i)]
    p2 = T[t, prv(i)]
    if orient2d(P[p2, 0], P[p2, 1], P[p0, 0], P[p0, 1], P[q, 0], P[q, 1]) <= 0.0:
        return True
    if orient2d(P[q, 0], P[q, 1], P[p1, 0], P[p1, 1], P[p2, 0], P[p2, 1]) <= 0.0:
        return True
    return False


@jit
def lawson(P, T, N, C, VT, STK, ONSTK, n_stack, max_flips, FLIPPED):
    """Flip non-constrained sides that fail the empty-circle test until none does (Lawson 1977).

    ``STK[:n_stack]`` holds the triangles to start from (all three sides of each are examined);
    ``ONSTK`` flags the triangles on the stack, so the stack never holds a triangle twice, and a side
    between two triangles on the stack is tested once (by the one that comes off last).
    The two triangles of flip ``f`` are written to ``FLIPPED[2 f]`` and ``FLIPPED[2 f + 1]`` while there
    is room (an empty array records nothing). Returns (status, number of flips).

    Notes
    -----
    Restores the constrained Delaunay property after segment recovery and after smoothing (section 6
    leaves the mesh non-Delaunay; we flip back).
    """
    flips = 0
    sp = 0
    for q in range(n_stack):  # drop repeats
        t = STK[q]
        if ONSTK[t] == 0:
            ONSTK[t] = 1
            STK[sp] = t
            sp += 1
    while sp > 0:
        sp -= 1
        t = STK[sp]
        ONSTK[t] = 0
        if T[t, 0] < 0:
            continue
        for i in range(3):
            # a side whose other triangle is still on the stack is tested when that one comes off it
            if C[t, i] != 0 or N[t, i] < 0 or ONSTK[N[t, i]] != 0:
                continue
            if not is_locally_delaunay(P, T, N, t, i):
                u = flip(T, N, C, VT, t, i)
                if 2 * flips + 1 < FLIPPED.shape[0]:
                    FLIPPED[2 * flips] = t
                    FLIPPED[2 * flips + 1] = u
                flips += 1
                if flips > max_flips:
                    return FLIP_FAILED, flips
                if ONSTK[t] == 0:
                    ONSTK[t] = 1
                    STK[sp] = t
                    sp += 1
                if ONSTK[u] == 0:
                    ONSTK[u] = 1
                    STK[sp] = u
                    sp += 1
                break
    return OK, flips


@jit
def remove_exterior(T, N, C, SEG, FREE, cnt, VT, STK, n_fict_start, limit):
    """Keep the triangles on the inner (left) side of the segments and all reachable from them without
    crossing a segment; release every other triangle (fictitious rectangle, exterior, holes).

    Returns (status, number of kept triangles).
    """
    high = cnt[CNT_HIGH]
    keep = STK  # reuse as flag array: 1 = inside
    for t in range(high):
        keep[t] = 0
    sp = 0
    stack = FREE  # FREE is empty at this point of the pipeline; use its storage as the flood stack
    for k in range(SEG.shape[0]):
        t, i = find_edge(T, N, VT, SEG[k, 0], SEG[k, 1], limit)
        if t < 0:
            return RECOVER_FAILED, k
        if keep[t] == 0:
            keep[t] = 1
            stack[sp] = t
            sp += 1
    while sp > 0:
        sp -= 1
        t = stack[sp]
        for i in range(3):
            if C[t, i] != 0:
                continue
            u = N[t, i]
            if u >= 0 and keep[u] == 0:
                keep[u] = 1
                stack[sp] = u
                sp += 1
    kept = 0
    for t in range(high):
        if T[t, 0] < 0:
            keep[t] = 0
            continue
        if keep[t] == 1:
            kept += 1
            for k in range(3):
                if T[t, k] >= n_fict_start and T[t, k] < n_fict_start + 4:
                    return RECOVER_FAILED, -1  # a fictitious node inside the domain: never expected
    # unlink, then release (FREE becomes a real free stack again)
    cnt[2] = 0
    for t in range(high):
        if T[t, 0] < 0 or keep[t] == 1:
            continue
        for i in range(3):
            u = N[t, i]
            if u >= 0 and keep[u] == 1:
                N[u, side_to(N, u, t)] = -1
        release_triangle(T, N, FREE, cnt, t)
    cnt[CNT_LIVE] = kept
    for v in range(VT.shape[0]):
        VT[v] = -1
    for t in range(high):
        if keep[t] == 1:
            for k in range(3):
                VT[T[t, k]] = t
    return OK, kept
