"""Node insertion by logic (3): remeshing block, boundary chain, new elements fanned from the node.

    T_{k+1} = (T_k - B_{k+1}) U {x_{k+1}, S_j}                                  (logic (3))

``remeshing_block`` collects B_{k+1} level by level through NEXT (section 5.4), ``boundary_chain`` walks
its contour S_j with the paper's algorithm (section 5.4), ``fan`` makes the triangles [x_{k+1}, S_j]
(section 5.5). ``boundary_triangulation`` inserts the boundary nodes into the fictitious rectangle
(section 4).

Bookkeeping counters (``cnt``, int64): cnt[0] = live nodes, cnt[1] = triangle slots ever used (high water
mark), cnt[2] = free slots on the stack ``FREE``, cnt[3] = stamp for ``MARK``, cnt[4] = live triangles.
The regenerated elements reuse the slots of the removed ones (the paper's stack-down renumbering is O(n)
per insertion; slot reuse keeps the same meaning in O(1), see ``refine.py``).
"""

from __future__ import annotations

import numpy as np

from ._jit import jit
from .locate import bounding_box, walk
from .predicates import incircle, orient2d
from .topology import CHAIN_FAILED, FULL_TRIANGLES, INVALID_STATE, OK, OUTSIDE, WALK_FAILED, nxt

CNT_POINTS = 0
CNT_HIGH = 1
CNT_FREE = 2
CNT_STAMP = 3
CNT_LIVE = 4
CNT_SIZE = 8
# MARK holds +-stamp in int32
_MAX_STAMP = 2**31 - 2


@jit(internal=True)
def in_circumcircle(P, T, t, x, y):
    """incircle of triangle ``t`` (counter-clockwise) against (x, y): > 0 strictly inside."""
    a = T[t, 0]
    b = T[t, 1]
    c = T[t, 2]
    return incircle(P[a, 0], P[a, 1], P[b, 0], P[b, 1], P[c, 0], P[c, 1], x, y)


@jit(internal=True)
def remeshing_block(P, T, N, C, MARK, BLK, cnt, t0, x, y, max_block):
    """Remeshing block B: the triangles whose circumcircle holds (x, y), screened level by level.

    Starts from the core triangle ``t0`` (level 1), then screens NEXT(k, T) (level 2), NEXT(m, T_k)
    (level 3), ... A level adds the screened neighbours whose circumcircle contains the node; when a level
    adds nothing the block is complete. Constrained sides are never crossed (constrained Delaunay).
    Members get ``MARK == stamp``, screened non-members ``MARK == -stamp``.

    Returns the number of members (in ``BLK[:n]``, level order), or -1 when more than ``max_block``.

    Notes
    -----
    Section 5.4, construction of the remeshing block through the adjacent element array NEXT.
    """
    if cnt[CNT_STAMP] >= _MAX_STAMP:  # the stamps start again (once per two billion blocks)
        MARK[:] = 0
        cnt[CNT_STAMP] = 0
    cnt[CNT_STAMP] += 1
    stamp = cnt[CNT_STAMP]
    BLK[0] = t0
    MARK[t0] = stamp
    n = 1
    head = 0
    while head < n:  # one pass = one level of adjacency
        level_end = n
        while head < level_end:
            t = BLK[head]
            head += 1
            for i in range(3):
                if C[t, i] != 0:
                    continue
                u = N[t, i]
                if u < 0:
                    continue
                m = MARK[u]
                if m == stamp or m == -stamp:
                    continue
                if in_circumcircle(P, T, u, x, y) > 0.0:
                    if n >= max_block:
                        return -1
                    MARK[u] = stamp
                    BLK[n] = u
                    n += 1
                else:
                    MARK[u] = -stamp
    return n


@jit(internal=True)
def boundary_chain(T, N, C, MARK, BLK, n_block, stamp, CA, CB, CO, CC):
    """The chain S of the block's boundary sides, counter-clockwise (section 5.4 algorithm).

    Writes side j of the chain as CA[j] -> CB[j] (its start node is the paper's S entry KLM(j, IB)),
    CO[j] = the element outside the block across it (-1 at the domain boundary), CC[j] = its constraint
    flag. Returns the chain length M, or -1 if the walk does not close within its bound.

    Notes
    -----
    Section 5.4, boundary chain of the remeshing block: from element IB inspect side j; if the element
    IN = NEXT(j, IB) is not in B, record side j and go on with side j + 1; if it is, move to IN and go on
    with the side after the one through which IN sees IB. It stops on coming back to the first side.
    """
    # (Initialize) pick IB from B with a side on the block boundary
    ib0 = -1
    j0 = -1
    for q in range(n_block):
        t = BLK[q]
        for j in range(3):
            u = N[t, j]
            if C[t, j] != 0 or u < 0 or MARK[u] != stamp:
                ib0 = t
                j0 = j
                break
        if ib0 >= 0:
            break
    if ib0 < 0:
        return -1
    ib = ib0
    j = j0
    m = 0
    for _ in range(3 * n_block + 6):
        inn = N[ib, j]
        if C[ib, j] != 0 or inn < 0 or MARK[inn] != stamp:
            CA[m] = T[ib, j]
            CB[m] = T[ib, nxt(j)]
            CO[m] = inn
            CC[m] = C[ib, j]
            m += 1
            j = nxt(j)
        else:
            k = -1
            for s in range(3):
                if N[inn, s] == ib:
                    k = s
                    break
            if k < 0:
                return -1
            ib = inn
            j = nxt(k)
        if ib == ib0 and j == j0:
            return m
    return -1


@jit(internal=True)
def alloc_triangle(T, FREE, cnt):
    """A free triangle slot (reused first, else the next never-used one), or -1 when full."""
    if cnt[CNT_FREE] > 0:
        cnt[CNT_FREE] -= 1
        return FREE[cnt[CNT_FREE]]
    if cnt[CNT_HIGH] < T.shape[0]:
        t = cnt[CNT_HIGH]
        cnt[CNT_HIGH] += 1
        return t
    return -1


@jit(internal=True)
def release_triangle(T, N, FREE, cnt, t):
    """Put slot ``t`` back on the free stack."""
    T[t, 0] = -1
    T[t, 1] = -1
    T[t, 2] = -1
    N[t, 0] = -1
    N[t, 1] = -1
    N[t, 2] = -1
    FREE[cnt[CNT_FREE]] = t
    cnt[CNT_FREE] += 1


@jit(internal=True)
def chain_is_star(P, CA, CB, m, x, y):
    """True when every new triangle [x, S_j] would be strictly counter-clockwise."""
    for j in range(m):
        a = CA[j]
        b = CB[j]
        if orient2d(P[a, 0], P[a, 1], P[b, 0], P[b, 1], x, y) <= 0.0:
            return False
    return True


@jit(internal=True)
def fan(P, T, N, C, VT, FREE, cnt, v, BLK, n_block, CA, CB, CO, CC, m, NEWT):
    """Replace the block by the elements [x_v, S_j], j = 1..M, counter-clockwise around node ``v``.

    New element j is (S_j start, S_j end, v): its side 0 is the chain side (NEXT = the outside element),
    side 1 runs to v and meets element j + 1, side 2 comes from v and meets element j - 1. The first
    ``n_block`` new elements take the slots of the removed ones; ids are written to ``NEWT[:m]``.

    Notes
    -----
    Section 5.5, generation of triangles: M new elements for n removed ones (M = n + 2 for a block with
    no interior node), the shape indicator rho = M.
    """
    extra = m - n_block
    if extra > 0 and cnt[CNT_FREE] + (T.shape[0] - cnt[CNT_HIGH]) < extra:
        return FULL_TRIANGLES
    for j in range(m):
        if j < n_block:
            NEWT[j] = BLK[j]
        else:
            NEWT[j] = alloc_triangle(T, FREE, cnt)
    for j in range(m, n_block):  # (never for a star-shaped block) give back unused slots
        release_triangle(T, N, FREE, cnt, np.int64(BLK[j]))
    for j in range(m):
        t = NEWT[j]
        T[t, 0] = CA[j]
        T[t, 1] = CB[j]
        T[t, 2] = v
        N[t, 0] = CO[j]
        C[t, 0] = CC[j]
        N[t, 1] = NEWT[j + 1] if j + 1 < m else NEWT[0]
        C[t, 1] = 0
        N[t, 2] = NEWT[j - 1] if j > 0 else NEWT[m - 1]
        C[t, 2] = 0
        VT[CA[j]] = t
    for j in range(m):
        o = CO[j]
        if o >= 0:
            # the outside element saw a removed block element across this side: point it to the new one
            a = CA[j]
            b = CB[j]
            for s in range(3):
                if T[o, s] == b and T[o, nxt(s)] == a:
                    N[o, s] = NEWT[j]
                    break
    VT[v] = NEWT[0]
    cnt[CNT_LIVE] += m - n_block
    return OK


@jit(internal=True)
def insert_node(P, T, N, C, VT, MARK, BLK, CA, CB, CO, CC, FREE, NEWT, cnt, v, t_start, walk_limit):
    """Insert node ``v`` (coordinates already in ``P[v]``) by logic (3), locating it from ``t_start``.

    Returns (status, core triangle, number of new elements).
    """
    x = P[v, 0]
    y = P[v, 1]
    t0, code = walk(P, T, N, C, t_start, x, y, max(walk_limit, T.shape[0] + 16), np.bool_(False))
    if code == 2:
        return WALK_FAILED, t0, 0
    if code == 1:
        return OUTSIDE, t0, 0
    nb = remeshing_block(P, T, N, C, MARK, BLK, cnt, t0, x, y, BLK.shape[0] - 2)
    if nb < 0:
        return INVALID_STATE, t0, 0
    m = boundary_chain(T, N, C, MARK, BLK, nb, cnt[CNT_STAMP], CA, CB, CO, CC)
    if m < 0:
        return CHAIN_FAILED, t0, 0
    if not chain_is_star(P, CA, CB, m, x, y):
        return INVALID_STATE, t0, 0
    status = fan(P, T, N, C, VT, FREE, cnt, v, BLK, nb, CA, CB, CO, CC, m, NEWT)
    return status, t0, m


@jit
def boundary_triangulation(P, T, N, C, VT, MARK, BLK, CA, CB, CO, CC, FREE, NEWT, cnt, n_nodes, order, walk_limit):
    """Triangulate the boundary nodes inside a fictitious rectangle (section 4).

    The four fictitious nodes X1..X4 go to ``P[n_nodes : n_nodes + 4]``; T_4 = (X1, X2, X3), (X1, X3, X4);
    then x_1 .. x_P are inserted by logic (3) in the given ``order``. Returns (status, failing node).

    Notes
    -----
    Section 4, construction of the boundary triangulation with fictitious nodes.
    """
    xmin, ymin, xmax, ymax = bounding_box(P, n_nodes)
    span = max(xmax - xmin, ymax - ymin)
    cx = 0.5 * (xmin + xmax)
    cy = 0.5 * (ymin + ymax)
    r = 4.0 * span
    f = n_nodes
    P[f, 0] = cx - r
    P[f, 1] = cy - r
    P[f + 1, 0] = cx + r
    P[f + 1, 1] = cy - r
    P[f + 2, 0] = cx + r
    P[f + 2, 1] = cy + r
    P[f + 3, 0] = cx - r
    P[f + 3, 1] = cy + r
    cnt[CNT_POINTS] = n_nodes + 4
    cnt[CNT_HIGH] = 2
    cnt[CNT_FREE] = 0
    cnt[CNT_LIVE] = 2
    T[0, 0] = f
    T[0, 1] = f + 1
    T[0, 2] = f + 2
    T[1, 0] = f
    T[1, 1] = f + 2
    T[1, 2] = f + 3
    for k in range(3):
        N[0, k] = -1
        N[1, k] = -1
        C[0, k] = 0
        C[1, k] = 0
    N[0, 2] = 1  # side X3 -> X1 of element 1 meets side X1 -> X3 of element 2
    N[1, 0] = 0
    VT[f] = 0
    VT[f + 1] = 0
    VT[f + 2] = 0
    VT[f + 3] = 1
    t = np.int64(0)  # typed, not Literal[int](0): no second compilation of insert_node (see _jit.py)
    for q in range(n_nodes):
        v = order[q]
        status, t0, m = insert_node(P, T, N, C, VT, MARK, BLK, CA, CB, CO, CC, FREE, NEWT, cnt, v, t, walk_limit)
        if status != OK:
            return status, v
        t = VT[v]
    return OK, -1


def work_arrays(cap_triangles: int):
    """Scratch arrays for insertion: MARK, BLK, chain (CA, CB, CO, CC), FREE, NEWT."""
    # element and node numbers in the kernel's index type (int32): each of these is as long as the element
    # capacity, and seven int64 ones were half of a million-element workspace
    MARK = np.zeros(cap_triangles, dtype=np.int32)  # stamps (remeshing_block wraps them within int32)
    BLK = np.empty(cap_triangles + 8, dtype=np.int32)
    CA = np.empty(cap_triangles + 8, dtype=np.int32)
    CB = np.empty(cap_triangles + 8, dtype=np.int32)
    CO = np.empty(cap_triangles + 8, dtype=np.int32)
    CC = np.empty(cap_triangles + 8, dtype=np.uint8)
    FREE = np.empty(cap_triangles, dtype=np.int32)
    NEWT = np.empty(cap_triangles + 8, dtype=np.int32)
    return MARK, BLK, CA, CB, CO, CC, FREE, NEWT
