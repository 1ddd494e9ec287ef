"""Local remeshing of an existing mesh: nodes on boundary segments, and the workspace from a mesh.

The paper's point (sections 1 and 7) is local remeshing for adaptive analysis: a new node regenerates
only the elements of its remeshing block. Interior nodes go in with the refinement sweep of
``refine.py``; a node on a boundary segment goes in here by logic (3) with an *open* chain: the block's
contour minus the split side, fanned from the node, the two halves of the split side becoming boundary
segments.
"""

from __future__ import annotations

from ._jit import jit
from .insert import CNT_POINTS, CNT_STAMP, alloc_triangle, boundary_chain, remeshing_block
from .predicates import orient2d
from .sizing_kernel import grid_size
from .topology import CHAIN_FAILED, FULL_POINTS, FULL_TRIANGLES, INVALID_STATE, OK, nxt


@jit
def split_boundary_side(P, T, N, C, VT, H, MARK, BLK, CA, CB, CO, CC, FREE, NEWT, cnt, t, i, x, y, h,
                        check_only=False):
    """Insert node (x, y), on or near boundary side ``i`` of triangle ``t``, and split that side in two.

    The node may lie off the side (a point of the true curve a chord stands for), on either side of it:
    the split is made only if every new element is counter-clockwise. With ``check_only`` nothing is
    changed (only the scratch arrays and the block stamp): the status says whether the split would be made.

    Returns (status, new node, number of new elements in NEWT).

    Notes
    -----
    Logic (3) with the block of section 5.4; the chain is opened at the split side a -> b, and the
    elements [v, S_j] are made for the other chain sides, from b round to a.
    """
    a = T[t, i]
    b = T[t, nxt(i)]
    v = cnt[CNT_POINTS]
    if v >= P.shape[0]:
        return FULL_POINTS, -1, 0
    nb = remeshing_block(P, T, N, C, MARK, BLK, cnt, t, x, y, BLK.shape[0] - 8)
    if nb < 0:
        return FULL_TRIANGLES, -1, 0
    m = boundary_chain(T, N, C, MARK, BLK, nb, cnt[CNT_STAMP], CA, CB, CO, CC)
    if m < 0:
        return CHAIN_FAILED, -1, 0
    k0 = -1
    for k in range(m):
        if CA[k] == a and CB[k] == b:
            k0 = k
    if k0 < 0:
        return INVALID_STATE, -1, 0
    # the open chain: sides k0+1 .. k0+m-1 (mod m); every new element must be counter-clockwise
    for r in range(1, m):
        k = (k0 + r) % m
        p = CA[k]
        q = CB[k]
        if orient2d(P[p, 0], P[p, 1], P[q, 0], P[q, 1], x, y) <= 0.0:
            return INVALID_STATE, -1, 0
    n_new = m - 1
    if check_only:
        return OK, -1, 0
    if n_new - nb > 0 and cnt[2] + (T.shape[0] - cnt[1]) < n_new - nb:
        return FULL_TRIANGLES, -1, 0
    P[v, 0] = x
    P[v, 1] = y
    H[v] = h
    for r in range(n_new):
        NEWT[r] = BLK[r] if r < nb else alloc_triangle(T, FREE, cnt)
    for r in range(n_new):
        k = (k0 + 1 + r) % m
        e = NEWT[r]
        T[e, 0] = CA[k]
        T[e, 1] = CB[k]
        T[e, 2] = v
        N[e, 0] = CO[k]
        C[e, 0] = CC[k]
        if r + 1 < n_new:
            N[e, 1] = NEWT[r + 1]
            C[e, 1] = 0
        else:  # a -> v: the first half of the split side
            N[e, 1] = -1
            C[e, 1] = 1
        if r > 0:
            N[e, 2] = NEWT[r - 1]
            C[e, 2] = 0
        else:  # v -> b: the second half
            N[e, 2] = -1
            C[e, 2] = 1
        VT[CA[k]] = e
        o = CO[k]
        if o >= 0:
            p = CA[k]
            q = CB[k]
            for s in range(3):
                if T[o, s] == q and T[o, nxt(s)] == p:
                    N[o, s] = e
                    break
    VT[b] = NEWT[0]
    VT[v] = NEWT[0]
    VT[a] = NEWT[n_new - 1]  # a starts no side of the open chain: its element is the last one, [S, a, v]
    for r in range(n_new, nb):  # unused slots of the block go back to the free stack
        e = BLK[r]
        for s in range(3):
            T[e, s] = -1
            N[e, s] = -1
        FREE[cnt[2]] = e
        cnt[2] += 1
    cnt[4] += n_new - nb
    cnt[CNT_POINTS] = v + 1
    return OK, v, n_new


@jit
def refine_candidates(P, T, H, H_old, high, n_old, G, GP, Q, INQ, qs, sizes):
    """Put in the ring the elements touching a new node (>= ``n_old``) and, if ``sizes``, those too large
    for the new size; their count.

    Too large: circumradius R > D / sqrt(3), D the new size at the element (the mean of its corners' ``H``
    for the implicit spacing, empty ``G``; else the background grid at its centroid), and either D below
    the size the element was made for (the mean of ``H_old``, +inf when unknown) or R > sqrt(2) D /
    sqrt(3). An element made for a size D_old <= D has passed the spacing and shape tests at D already: it
    is not tested again, so the sweep's work grows with the region whose size went down.
    """
    count = 0
    explicit = G.shape[0] != 0
    for t in range(high):
        a = T[t, 0]
        if a < 0:
            continue
        b = T[t, 1]
        c = T[t, 2]
        pick = a >= n_old or b >= n_old or c >= n_old
        if sizes and not pick:
            ax, ay = P[a, 0], P[a, 1]
            bx, by = P[b, 0], P[b, 1]
            cx, cy = P[c, 0], P[c, 1]
            if explicit:
                d = grid_size(G, GP, (ax + bx + cx) / 3.0, (ay + by + cy) / 3.0)
            else:
                d = (H[a] + H[b] + H[c]) / 3.0
            d_old = (H_old[a] + H_old[b] + H_old[c]) / 3.0
            l0 = (bx - ax) ** 2 + (by - ay) ** 2
            l1 = (cx - bx) ** 2 + (cy - by) ** 2
            l2 = (ax - cx) ** 2 + (ay - cy) ** 2
            two_area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
            # R^2 = l0 l1 l2 / (4 A)^2 = l0 l1 l2 / (2 * two_area)^2, compared with D^2 / 3
            lhs = 3.0 * l0 * l1 * l2
            rhs = d * d * 4.0 * two_area * two_area
            if lhs > rhs and (d < d_old * (1.0 - 1e-9) or lhs > 2.0 * rhs):
                pick = True
        if pick:
            Q[count] = t
            INQ[t] = 1
            count += 1
    qs[0] = 0
    qs[1] = count
    qs[2] = count
    return count
