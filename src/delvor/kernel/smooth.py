"""Regularization: barycentric smoothing with relaxation (section 6, eqs. 9-10).

Eq. (9) moves an interior node P to the barycentre of the polygon formed by its triangles P-Delta^i:
x_P = sum_i (a_i / A) PX^i, with a_i the area and PX^i the area centre of triangle i, A = sum a_i. (The
printed eq. (9) carries an extra factor 1/N; with the weights a_i / A already summing to one it would
pull every node towards the origin, so it is read as a typesetting slip.) Eq. (10) relaxes the move:
x^(m+1) = (1 - gamma) x^(m) + gamma * x_bar. Boundary nodes are fixed. What the paper leaves to "special
attention" is made a rule: a move is taken only if no triangle around the node inverts (so the node
cannot leave the domain, convex or not) and the worst shape around the node does not drop below the
lower of its old value and a floor of good shape (gamma and smallest angle alike: a move that keeps
every triangle around the node well shaped is taken even if it lowers the best of them). After the
global sweeps a repair sweep moves only the nodes of the triangles still badly shaped
(``repair_nodes``).
"""

from __future__ import annotations

import math

from ._jit import jit
from .predicates import orient2d
from .refine import min_angle_sin2
from .topology import OK, corner_of, nxt, prv


@jit(inline="always")
def star(T, N, VT, v, RING, limit):
    """The triangles around interior node ``v`` in counter-clockwise order, in RING as ``4 t + k`` (``k``
    the corner of triangle ``t`` at ``v``); their count, or -1 when ``v`` is on the boundary (the rotation
    meets -1) or the rotation does not close."""
    t0 = VT[v]
    if t0 < 0:
        return -1
    t = t0
    n = 0
    for _ in range(limit):
        if n >= RING.shape[0]:
            return -1
        k = corner_of(T, t, v)
        if k < 0:
            return -1
        RING[n] = 4 * t + k
        n += 1
        t = N[t, prv(k)]
        if t < 0:
            return -1
        if t == t0:
            return n
    return -1


# Shewchuk's bound on the rounding error of the orientation determinant, (3 + 16 eps) eps times
# |t1| + |t2| for its two products, with room for the rounding of |b - a| |c - a|, which bounds that sum
# (Cauchy-Schwarz)
_ORIENT_ERROR = 1e-15


@jit(internal=True)
def shape_measures(ax, ay, bx, by, cx, cy):
    """(gamma, sin^2 of the smallest angle, certainly positive) of a triangle; gamma and sin^2 are 0 for a
    flat or inverted one. The third value is True when the floating-point determinant exceeds its rounding
    error bound, so the exact orientation (``orient2d``) is positive; False says nothing."""
    l0 = (bx - ax) ** 2 + (by - ay) ** 2
    l1 = (cx - bx) ** 2 + (cy - by) ** 2
    l2 = (ax - cx) ** 2 + (ay - cy) ** 2
    d = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    if d <= 0.0:
        return 0.0, 0.0, False
    s0 = math.sqrt(l0)
    s1 = math.sqrt(l1)
    s2 = math.sqrt(l2)
    gamma = 4.0 * d * d / ((s0 + s1 + s2) * s0 * s1 * s2)
    certain = d > _ORIENT_ERROR * (s0 * s2) and d > 1e-290  # and no underflow in the products
    return gamma, min_angle_sin2(ax, ay, bx, by, cx, cy), certain


@jit
def cache_shapes(P, T, high, TG, TS, LIST, n_list):
    """gamma and sin^2(smallest angle) of every live triangle, into TG and TS; with ``n_list >= 0``, of
    the triangles ``LIST[:n_list]`` only (the ones that Delaunay flips changed)."""
    if n_list >= 0:
        for q in range(n_list):
            _cache_shape(P, T, LIST[q], TG, TS)
        return
    for t in range(high):
        if T[t, 0] >= 0:
            _cache_shape(P, T, t, TG, TS)


@jit(inline="always")
def _cache_shape(P, T, t, TG, TS):
    a = T[t, 0]
    b = T[t, 1]
    c = T[t, 2]
    g, sa, _ = shape_measures(P[a, 0], P[a, 1], P[b, 0], P[b, 1], P[c, 0], P[c, 1])
    TG[t] = g
    TS[t] = sa


@jit
def smooth_pass(P, T, N, VT, n_fixed, n_points, NODES, n_nodes, relax, sin2_floor, gamma_floor, RING, limit, STK,
                TG, TS, W):
    """One sweep of eq. (10) over the interior nodes ``n_fixed .. n_points - 1`` (with ``n_nodes >= 0``,
    over ``NODES[:n_nodes]`` only, in that order); returns (status, nodes moved, max move, stack).

    A move is kept when no triangle around the node inverts, its worst gamma does not drop below
    min(its old value, ``gamma_floor``), and its smallest angle does not drop below min(its old value,
    the angle whose sin^2 is ``sin2_floor``); ``gamma_floor = 1`` keeps the worst gamma from dropping at
    all. ``TG`` / ``TS`` hold every triangle's gamma and sin^2(smallest angle) (see ``cache_shapes``)
    and are kept current as nodes move (to the bit: a pass leaves them as ``cache_shapes`` would compute
    them). ``W`` (8 rows, as long as ``RING``) is scratch: the corners of the triangles around the node,
    in each triangle's own order, then their gamma and sin^2 at the trial position.

    The triangles around the moved nodes are written to ``STK`` (with repeats), for the Delaunay flips
    that follow; their count is the fourth value returned.
    """
    n_stack = 0
    moved = 0
    max_move = 0.0
    count = n_points - n_fixed if n_nodes < 0 else n_nodes
    for i in range(count):
        v = n_fixed + i if n_nodes < 0 else NODES[i]
        n = star(T, N, VT, v, RING, limit)
        if n < 0:
            continue
        x0 = P[v, 0]
        y0 = P[v, 1]
        area = 0.0
        sx = 0.0
        sy = 0.0
        worst = 1.0
        worst_angle = 1.0
        for q in range(n):
            t = RING[q] >> 2
            a, b, c = T[t, 0], T[t, 1], T[t, 2]
            ax, ay = P[a, 0], P[a, 1]
            bx, by = P[b, 0], P[b, 1]
            cx, cy = P[c, 0], P[c, 1]
            W[0, q], W[1, q], W[2, q], W[3, q], W[4, q], W[5, q] = ax, ay, bx, by, cx, cy
            ai = 0.5 * ((bx - ax) * (cy - ay) - (by - ay) * (cx - ax))  # a_i
            area += ai
            sx += ai * (ax + bx + cx)  # 3 a_i PX^i (the 3 divided out once, below)
            sy += ai * (ay + by + cy)
            worst = min(worst, TG[t])
            worst_angle = min(worst_angle, TS[t])
        if area <= 0.0:
            continue
        xb = sx / (3.0 * area)  # eq. (9)
        yb = sy / (3.0 * area)
        xn = (1.0 - relax) * x0 + relax * xb  # eq. (10)
        yn = (1.0 - relax) * y0 + relax * yb
        # accept only if no triangle inverts and the worst shape around v stays above both limits. Every
        # triangle is measured at the trial position (no early exit: the loop has no branch to mispredict,
        # and a move is taken more often than not); the exact orientation is asked only for a triangle
        # whose floating-point one is not certain: rarely, as a triangle that keeps gamma above the limit
        # is far from flat
        gamma_limit = min(worst, gamma_floor)
        angle_limit = min(worst_angle, sin2_floor)
        for q in range(n):
            k = RING[q] & 3
            W[2 * k, q] = xn
            W[2 * k + 1, q] = yn
        low = False
        uncertain = False
        for q in range(n):
            g, sa, certain = shape_measures(W[0, q], W[1, q], W[2, q], W[3, q], W[4, q], W[5, q])
            W[6, q] = g
            W[7, q] = sa
            low |= (g < gamma_limit) | (sa < angle_limit)
            uncertain |= not certain
        if low:
            continue
        if uncertain and _inverts(P, T, RING, n, xn, yn, W):
            continue
        d = math.sqrt((xn - x0) ** 2 + (yn - y0) ** 2)
        if d > max_move:
            max_move = d
        P[v, 0] = xn
        P[v, 1] = yn
        moved += 1
        for q in range(n):
            t = RING[q] >> 2
            TG[t] = W[6, q]
            TS[t] = W[7, q]
            if n_stack < STK.shape[0]:
                STK[n_stack] = t
                n_stack += 1
    return OK, moved, max_move, n_stack


@jit(internal=True)
def _inverts(P, T, RING, n, x, y, W):
    """Whether a triangle around the node, its corners in ``W``, inverts with the node at (x, y): the exact
    ``orient2d`` for each one whose floating-point orientation is not certainly positive."""
    for q in range(n):
        _, _, certain = shape_measures(W[0, q], W[1, q], W[2, q], W[3, q], W[4, q], W[5, q])
        if certain:
            continue
        t = RING[q] >> 2
        k = RING[q] & 3
        a = T[t, nxt(k)]
        b = T[t, prv(k)]
        if orient2d(x, y, P[a, 0], P[a, 1], P[b, 0], P[b, 1]) <= 0.0:
            return True
    return False


@jit
def cache_star_shapes(P, T, N, VT, first, n_points, RING, limit, TG, TS):
    """``cache_shapes`` for the triangles around the interior nodes ``first`` .. ``n_points - 1`` only (the
    ones ``smooth_pass`` over those nodes reads), so local smoothing costs what its nodes do."""
    for v in range(first, n_points):
        n = star(T, N, VT, v, RING, limit)
        for q in range(max(n, 0)):
            _cache_shape(P, T, RING[q] >> 2, TG, TS)


@jit
def repair_nodes(T, high, TG, TS, n_fixed, n_points, gamma_limit, sin2_limit, MARK, OUT):
    """The nodes ``n_fixed .. n_points - 1`` of the live triangles whose cached gamma is below
    ``gamma_limit`` or whose sin^2(smallest angle) is below ``sin2_limit`` (``TG`` / ``TS``, see
    ``cache_shapes``), in ascending order, into ``OUT``; returns their count. ``MARK`` (a byte per node,
    all zero) is zero again on return."""
    for t in range(high):
        if T[t, 0] < 0 or (TG[t] >= gamma_limit and TS[t] >= sin2_limit):
            continue
        for k in range(3):
            MARK[T[t, k]] = 1
    n = 0
    for v in range(n_fixed, n_points):
        if MARK[v] != 0:
            OUT[n] = v
            n += 1
    MARK[:] = 0
    return n


@jit
def block_adjacency(T, high, first, n_points, shift, ADJ):
    """``ADJ[a, b] = ADJ[b, a] = 1`` for node blocks ``a != b`` that a live element joins: it has movable
    corners (``first .. n_points - 1``) in both, block ``k`` holding the nodes ``first + (k << shift)`` ..
    ``first + ((k + 1) << shift) - 1``. Two blocks not joined can be smoothed at the same time
    (:mod:`delvor._sweeps`)."""
    for t in range(high):
        if T[t, 0] < 0:
            continue
        for i in range(3):
            u = T[t, i]
            if u < first or u >= n_points:
                continue
            bu = (u - first) >> shift
            for j in range(i + 1, 3):
                w = T[t, j]
                if w < first or w >= n_points:
                    continue
                bw = (w - first) >> shift
                if bu != bw:
                    ADJ[bu, bw] = 1
                    ADJ[bw, bu] = 1
