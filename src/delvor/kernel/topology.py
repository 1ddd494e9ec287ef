"""KLM / NEXT helpers: side numbering, back-links, rotation around a node, edge flips.

Conventions (see ``kernel/__init__.py`` for the picture): ``T[j, k]`` is corner ``k`` of triangle ``j``
(the paper's KLM(k, j)), counter-clockwise; ``N[j, i]`` is the triangle across side ``i`` of ``j`` (the
paper's NEXT(i, j)), side ``i`` running from corner ``i`` to corner ``i + 1``; -1 = no neighbour.
``C[j, i]`` is 1 when side ``i`` of ``j`` is a constrained (input boundary) segment. A dead slot has
``T[j, 0] == -1``. ``VT[v]`` is some live triangle having node ``v`` as a corner.
"""

from __future__ import annotations

import numpy as np

from ._jit import jit
from .status import (  # noqa: F401 - the status codes, re-exported for the kernel modules
    CHAIN_FAILED,
    DUPLICATE,
    FLIP_FAILED,
    FULL_POINTS,
    FULL_TRIANGLES,
    INVALID_STATE,
    MAX_POINTS,
    OK,
    OUTSIDE,
    RECOVER_FAILED,
    ROTATE_FAILED,
    WALK_FAILED,
)


@jit(internal=True)
def nxt(i):
    """Side / corner after ``i`` (i + 1 mod 3)."""
    return i + 1 if i < 2 else 0


@jit(internal=True)
def prv(i):
    """Side / corner before ``i`` (i + 2 mod 3)."""
    return i - 1 if i > 0 else 2


@jit(internal=True)
def side_to(N, t, u):
    """Index of the side of ``t`` across which ``u`` lies, or -1."""
    for i in range(3):
        if N[t, i] == u:
            return i
    return -1


@jit(internal=True)
def side_with(T, t, a, b):
    """Index of the side of ``t`` running from node ``a`` to node ``b``, or -1."""
    for i in range(3):
        if T[t, i] == a and T[t, nxt(i)] == b:
            return i
    return -1


@jit(internal=True)
def corner_of(T, t, v):
    """Index of corner ``v`` in triangle ``t``, or -1."""
    for k in range(3):
        if T[t, k] == v:
            return k
    return -1


@jit(internal=True)
def relink(N, outer, old, new):
    """Make the side of ``outer`` that faced ``old`` face ``new`` (no-op for ``outer == -1``)."""
    if outer >= 0:
        for i in range(3):
            if N[outer, i] == old:
                N[outer, i] = new
                return


@jit
def find_edge(T, N, VT, a, b, limit):
    """Triangle having the directed side a -> b, searched by rotating around ``a``; -1 if absent.

    Returns (triangle, side) or (-1, -1). ``limit`` bounds the rotation (the node degree bound).

    Notes
    -----
    Rotation around a node through NEXT: the counter-clockwise neighbour of ``t`` around corner ``k`` is
    ``N[t, prv(k)]``; at a boundary (-1) the search turns around and goes clockwise.
    """
    t0 = VT[a]
    if t0 < 0:
        return -1, -1
    t = t0
    # counter-clockwise sweep
    for _ in range(limit):
        k = corner_of(T, t, a)
        if k < 0:
            return -1, -1
        if T[t, nxt(k)] == b:
            return t, k
        t = N[t, prv(k)]
        if t == t0:
            return -1, -1
        if t < 0:
            break
    # clockwise sweep from the start (only reached when the node is on the boundary)
    t = t0
    for _ in range(limit):
        k = corner_of(T, t, a)
        if k < 0:
            return -1, -1
        if T[t, nxt(k)] == b:
            return t, k
        t = N[t, k]
        if t < 0 or t == t0:
            return -1, -1
    return -1, -1


@jit(inline="always")
def flip(T, N, C, VT, t, i):
    """Flip side ``i`` of triangle ``t`` with its neighbour ``u``; returns ``u``.

    Before: t = (p0, p1, p2) with side i = p0 -> p1, u holds p1 -> p0 and apex q.
    After:  t = (p2, p0, q), u = (q, p1, p2); the new diagonal is p2 - q (side 2 of t, side 2 of u).

    Notes
    -----
    The quadrilateral must be strictly convex (checked by the caller). Used by segment recovery and by
    the Lawson pass that restores the (constrained) Delaunay property.
    """
    u = N[t, i]
    p0 = T[t, i]
    p1 = T[t, nxt(i)]
    p2 = T[t, prv(i)]
    j = side_with(T, u, p1, p0)
    q = T[u, prv(j)]
    nt1 = N[t, nxt(i)]  # across p1 -> p2
    ct1 = C[t, nxt(i)]
    nt2 = N[t, prv(i)]  # across p2 -> p0
    ct2 = C[t, prv(i)]
    nu1 = N[u, nxt(j)]  # across p0 -> q
    cu1 = C[u, nxt(j)]
    nu2 = N[u, prv(j)]  # across q -> p1
    cu2 = C[u, prv(j)]
    T[t, 0] = p2
    T[t, 1] = p0
    T[t, 2] = q
    N[t, 0] = nt2
    C[t, 0] = ct2
    N[t, 1] = nu1
    C[t, 1] = cu1
    N[t, 2] = u
    C[t, 2] = 0
    T[u, 0] = q
    T[u, 1] = p1
    T[u, 2] = p2
    N[u, 0] = nu2
    C[u, 0] = cu2
    N[u, 1] = nt1
    C[u, 1] = ct1
    N[u, 2] = t
    C[u, 2] = 0
    relink(N, nu1, u, t)
    relink(N, nt1, t, u)
    VT[p0] = t
    VT[p2] = t
    VT[q] = u
    VT[p1] = u
    return u


#: the kernel's index type (element and node numbers in KLM, NEXT, the node -> element map, the ring and the
#: block stamps): int32, half the memory traffic of int64 in the insertion and smoothing loops, which
#: wait on memory more than on arithmetic (the 300k plate 7 % faster, the 1M one 5 %, the meshes the same)
INDEX = np.int32
#: the most element slots (and nodes) an int32 index can number
MAX_SLOTS = 2**31 - 2


def klm_next(cap_triangles: int):
    """KLM and NEXT of ``cap_triangles`` elements, all -1: the two halves of one (n, 6) array, so that an
    element's corners and its neighbours lie side by side in memory (one cache line, where separate
    arrays cost two)."""
    TN = np.empty((cap_triangles, 6), dtype=INDEX)
    TN.fill(-1)  # np.full without its overhead (a face of a CAD model is often a few elements)
    return TN[:, :3], TN[:, 3:]


def new_state_arrays(cap_points: int, cap_triangles: int):
    """Allocate the kernel arrays (points, KLM, NEXT, constraint flags, node->triangle, node sizes)."""
    P = np.zeros((cap_points, 2), dtype=np.float64)
    T, N = klm_next(cap_triangles)
    VT = np.empty(cap_points, dtype=INDEX)
    VT.fill(-1)
    C = np.zeros((cap_triangles, 3), dtype=np.uint8)
    H = np.zeros(cap_points, dtype=np.float64)
    return P, T, N, C, VT, H


@jit(allocates=True)
def compact_elements(T, N, high, first_dropped, n_dropped):
    """The live elements (T[j, 0] >= 0) renumbered 0, 1, ... in slot order: (KLM, NEXT) as new arrays.

    The nodes ``first_dropped .. first_dropped + n_dropped - 1`` (the fictitious rectangle's corners, which
    no live element uses) are dropped from the numbering: the nodes after them move down by ``n_dropped``.
    """
    shift_from = first_dropped + n_dropped
    new_id = np.full(high, -1, dtype=np.int32)
    m = 0
    for t in range(high):
        if T[t, 0] >= 0:
            new_id[t] = m
            m += 1
    tri = np.empty((m, 3), dtype=np.int64)
    nbr = np.empty((m, 3), dtype=np.int64)
    # no dead slot (as after spatial_renumber): the numbering stays, and NEXT is copied without the
    # random reads of new_id (a third of the time at a million elements)
    dense = m == high
    for t in range(high):
        j = new_id[t]
        if j < 0:
            continue
        for i in range(3):
            v = T[t, i]
            tri[j, i] = v - n_dropped if v >= shift_from else v
            u = N[t, i]
            nbr[j, i] = u if dense or u < 0 else new_id[u]
    return tri, nbr


@jit
def append_mesh(Ph, Hh, Th, Nh, VTh, n_nodes, m, g, pos, t_off, P, H, T, N, C, VT, LINK, side):
    """A compact mesh (``m`` elements, no dead slot, ``n_nodes`` nodes) written into larger arrays: node
    ``i`` becomes ``g[i]`` (-1: not copied), element ``t`` becomes ``t_off + t``. KLM, NEXT and VT follow;
    a side without a neighbour is flagged as a segment in ``C``.

    The sides without a neighbour whose two ends are consecutive nodes of a path (``pos[v]``: the
    position of node ``v`` on it, -1 off it) are listed: ``LINK[k, side]`` = 3 * element + side for the
    side between path positions k and k + 1. Returns how many were listed (-1 when one was met twice).
    Used to join the two halves of a split domain along their chord (``delvor._split``)."""
    for i in range(n_nodes):
        v = g[i]
        if v >= 0:
            P[v, 0] = Ph[i, 0]
            P[v, 1] = Ph[i, 1]
            H[v] = Hh[i]
            VT[v] = VTh[i] + t_off
    listed = 0
    for t in range(m):
        j = t_off + t
        for i in range(3):
            T[j, i] = g[Th[t, i]]
        for i in range(3):
            u = Nh[t, i]
            if u >= 0:
                N[j, i] = u + t_off
                C[j, i] = 0
                continue
            N[j, i] = -1
            C[j, i] = 1
            pa = pos[T[j, i]]
            pb = pos[T[j, nxt(i)]]
            if pa >= 0 and pb >= 0 and (pa - pb == 1 or pb - pa == 1):
                k = min(pa, pb)
                if LINK[k, side] >= 0:
                    return -1
                LINK[k, side] = 3 * j + i
                listed += 1
    return listed
