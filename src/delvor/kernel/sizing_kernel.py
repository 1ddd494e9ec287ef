"""Size fields inside the kernel: the implicit spacing function (eqs. 5-6) or a sampled background grid.

``G`` is a (ny, nx) grid of target edge lengths over the rectangle starting at (GP[0], GP[1]) with cell
steps (GP[2], GP[3]); a constant size is a 1 x 1 grid. An empty grid (size 0) selects the implicit
spacing function: node values ``H`` interpolated with area coordinates (eq. 6).
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import jit
from .locate import walk
from .predicates import orient2d


@jit(inline="always")
def grid_size(G, GP, x, y):
    """Bilinear interpolation of the background grid at (x, y), clamped to the grid."""
    ny, nx = G.shape
    if nx == 1 and ny == 1:
        return G[0, 0]
    fx = (x - GP[0]) / GP[2] if GP[2] > 0.0 else 0.0
    fy = (y - GP[1]) / GP[3] if GP[3] > 0.0 else 0.0
    fx = min(max(fx, 0.0), nx - 1.0)
    fy = min(max(fy, 0.0), ny - 1.0)
    i = min(int(math.floor(fx)), nx - 2) if nx > 1 else 0
    j = min(int(math.floor(fy)), ny - 2) if ny > 1 else 0
    u = fx - i if nx > 1 else 0.0
    w = fy - j if ny > 1 else 0.0
    i1 = i + 1 if nx > 1 else i
    j1 = j + 1 if ny > 1 else j
    return (1 - u) * (1 - w) * G[j, i] + u * (1 - w) * G[j, i1] + (1 - u) * w * G[j1, i] + u * w * G[j1, i1]


@jit(internal=True)
def area_coordinates(P, a, b, c, x, y):
    """Area coordinates L_a, L_b, L_c of (x, y) in the triangle (a, b, c)."""
    ax, ay = P[a, 0], P[a, 1]
    bx, by = P[b, 0], P[b, 1]
    cx, cy = P[c, 0], P[c, 1]
    det = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    if det == 0.0:
        return 1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0
    lb = ((x - ax) * (cy - ay) - (y - ay) * (cx - ax)) / det
    lc = ((bx - ax) * (y - ay) - (by - ay) * (x - ax)) / det
    return 1.0 - lb - lc, lb, lc


@jit(internal=True)
def search_background(P, BT, x, y):
    """The first background element holding (x, y) (on its sides included), by a scan of them all; -1 if
    there is none.

    For the points a visibility walk cannot reach: the background of local remeshing is the mesh being
    refined, and a straight walk from a nearby node's element stops at a hole or a notch in between (the
    whole boundary triangulation, the background of a new mesh, is convex, so there it always arrives).
    That takes a point next to a hole's boundary and a node across it, which is rare (refining a square
    around a 200-node hole to per-node sizes, 6,464 triangles, gives the same mesh to the bit with and
    without this fallback); a scan costs no memory, and compiles in a fraction of an allocating search's
    time.
    """
    for t in range(BT.shape[0]):
        inside = True
        for i in range(3):
            a = BT[t, i]
            b = BT[t, (i + 1) % 3]
            if orient2d(P[a, 0], P[a, 1], P[b, 0], P[b, 1], x, y) < 0.0:
                inside = False
                break
        if inside:
            return t
    return -1


@jit(internal=True)
def size_at(G, GP, P, C, BT, BN, BH, BGT, hint, x, y):
    """Target spacing D at (x, y) and the background element holding it (-1 for a grid size).

    Implicit mode (empty grid): D = d_k L_k (eq. 6) over the *background* elements, as the paper says:
    the boundary triangulation (or, for local remeshing, the mesh being refined) with the node spacings
    d_k of eq. (5) in ``BH``. The background element is found by a walk through its NEXT array ``BN``
    from ``BGT[hint]``, the background element of a nearby node (:func:`search_background` where a hole
    or notch of the background stops the walk). Interpolating over the background,
    not over the current mesh, keeps the spacing from drifting down generation by generation.
    Explicit mode: the background grid. ``C`` is the mesh's constraint flags, passed on to the walk
    (which does not read them when it is not to stop at constraints) so that ``walk`` is compiled for one
    signature only.
    """
    if G.shape[0] != 0:
        return grid_size(G, GP, x, y), -1
    t0 = BGT[hint]
    if t0 < 0:
        t0 = 0
    tb, code = walk(P, BT, BN, C, t0, x, y, BT.shape[0] + 16, np.bool_(False))
    if code != 0:  # stopped at a side of a non-convex background (a hole or notch lies in between)
        t = search_background(P, BT, x, y)
        if t >= 0:
            tb = t
    a, b, c = BT[tb, 0], BT[tb, 1], BT[tb, 2]
    la, lb, lc = area_coordinates(P, a, b, c, x, y)
    d = la * BH[a] + lb * BH[b] + lc * BH[c]  # eq. (6)
    lo = min(BH[a], min(BH[b], BH[c]))
    hi = max(BH[a], max(BH[b], BH[c]))
    return min(max(d, lo), hi), tb


@jit(inline="always")
def target_size(G, GP, P, C, BT, BN, BH, BGT, hint, x, y):
    """:func:`size_at`, with a constant size (a 1 x 1 grid) read in place.

    The insertion loop asks for the size twice per element tested; a call to ``size_at`` passes eight
    arrays, which costs more than reading the one value most meshes have. ``size_at`` itself stays a
    call: inlined at both places it lengthened the compilation from an empty cache by 2 s.
    """
    if G.shape[0] == 1 and G.shape[1] == 1:
        return G[0, 0], np.int64(-1)
    return size_at(G, GP, P, C, BT, BN, BH, BGT, hint, x, y)


@jit
def grid_sizes(G, GP, XY, out):
    """``grid_size`` at every point of XY (n, 2), into ``out``."""
    for k in range(XY.shape[0]):
        out[k] = grid_size(G, GP, XY[k, 0], XY[k, 1])
