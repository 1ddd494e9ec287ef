"""Compiled loops of the edge sizing, over flat arrays (every edge's grid concatenated, ``off`` its bounds).

The edges of a model are sized on fine grids (a few thousand points for a long edge); grading them, matching
them at their vertices, the local feature size and the grading across faces are loops over those grids
and over pairs of boundary points. Here they run over flat arrays, one call for all edges (or for all
edges of one face), instead of many small numpy calls per edge. Every loop does the same floating-point
operations as the numpy expression named in its docstring, in the same order, so the sizes are the same
to the bit.
"""

from __future__ import annotations

import math

import numpy as np

from ..kernel._jit import jit


@jit
def grade_edges(s, h, off, alpha, h_min, out):
    """``out[a:b] = grade(s[a:b], maximum(h[a:b], h_min), alpha)`` for every edge ``[a, b)`` of ``off``
    (:func:`delvor.cad.edges.grade`: two running minima of ``h -+ alpha s``)."""
    for k in range(off.shape[0] - 1):
        _grade_piece(s, h, off[k], off[k + 1], alpha, h_min, out)


@jit
def grade_edges_at(s, h, off, ks, alpha, h_min, out):
    """:func:`grade_edges` of the edges ``ks`` only (the others' ``out`` left as it is)."""
    for q in range(ks.shape[0]):
        _grade_piece(s, h, off[ks[q]], off[ks[q] + 1], alpha, h_min, out)


@jit(inline="always")
def _grade_piece(s, h, a, b, alpha, h_min, out):
    run = np.inf
    for i in range(a, b):
        run = min(run, max(h[i], h_min) - alpha * s[i])
        out[i] = run + alpha * s[i]
    run = np.inf
    for i in range(b - 1, a - 1, -1):
        run = min(run, max(h[i], h_min) + alpha * s[i])
        back = run - alpha * s[i]
        if back < out[i]:
            out[i] = back


@jit
def match_vertices(s, graded, off, v0, v1, length, closed, alpha, h_min, hv, out):
    """The size at each vertex, the smallest its edges ask for there (their graded end values, and the
    length of an open edge, at least ``h_min``), into ``hv`` (``inf`` where no edge ends); then each edge
    capped by the cones ``hv[v0] + alpha s`` and ``hv[v1] + alpha (length - s)`` from its ends."""
    vertex_sizes(graded, off, v0, v1, length, closed, h_min, hv)
    for k in range(off.shape[0] - 1):
        _cap_piece(s, graded, off, k, v0, v1, length, alpha, hv, out)


@jit
def vertex_sizes(graded, off, v0, v1, length, closed, h_min, hv):
    """The first half of :func:`match_vertices`: the size at each vertex into ``hv`` (pre-set to ``inf``)."""
    for k in range(off.shape[0] - 1):
        a = off[k]
        b = off[k + 1]
        ends = (v0[k], v1[k])
        values = (graded[a], graded[b - 1])
        for m in range(2):
            v = ends[m]
            if v >= 0:
                hv[v] = min(hv[v], values[m])
                if not closed[k]:
                    hv[v] = min(hv[v], max(length[k], h_min))


@jit
def cap_edges_at(s, graded, off, ks, v0, v1, length, alpha, hv, out, moved):
    """The second half of :func:`match_vertices` for the edges ``ks`` only: each capped by the cones from its
    ends; ``moved[q]`` whether edge ``ks[q]`` came out lower than before somewhere (by a relative 1e-3)."""
    for q in range(ks.shape[0]):
        moved[q] = _cap_piece(s, graded, off, ks[q], v0, v1, length, alpha, hv, out)


@jit(inline="always")
def _cap_piece(s, graded, off, k, v0, v1, length, alpha, hv, out):
    """Edge ``k`` capped by the cones from its ends into ``out``; whether it came out lower than ``out`` held
    somewhere (by a relative 1e-3)."""
    low = False
    for i in range(off[k], off[k + 1]):
        x = graded[i]
        if v0[k] >= 0:
            x = min(x, hv[v0[k]] + alpha * s[i])
        if v1[k] >= 0:
            x = min(x, hv[v1[k]] + alpha * (length[k] - s[i]))
        if x < out[i] * (1.0 - 1e-3):
            low = True
        out[i] = x
    return low


@jit
def boundary_normals(p, off, flip, nrm):
    """Unit normals of polylines ``p[a:b]``: ``np.gradient`` along each, turned a quarter to the left
    (``flip[k] = -1`` for the right), normalised (lengths below 1e-300 left as they are)."""
    for k in range(off.shape[0] - 1):
        a = off[k]
        b = off[k + 1]
        for i in range(a, b):
            if i == a:
                tx = p[a + 1, 0] - p[a, 0]
                ty = p[a + 1, 1] - p[a, 1]
            elif i == b - 1:
                tx = p[i, 0] - p[i - 1, 0]
                ty = p[i, 1] - p[i - 1, 1]
            else:
                tx = (p[i + 1, 0] - p[i - 1, 0]) / 2.0
                ty = (p[i + 1, 1] - p[i - 1, 1]) / 2.0
            nx = -ty * flip[k]
            ny = tx * flip[k]
            r = max(math.sqrt(nx * nx + ny * ny), 1e-300)
            nrm[i, 0] = nx / r
            nrm[i, 1] = ny / r


#: above this many point pairs per point, :func:`feature_distances` sorts the points into cells first
_GRID_PAIRS_PER_POINT = 256


@jit(inline="always")
def _compared(i, j, close, edge, verts):
    """Whether polyline ``j`` is looked at from polyline ``i``: another one, close, of another edge, with
    no vertex in common."""
    if j == i or not close[i, j] or edge[j] == edge[i]:
        return False
    for x in range(2):
        for y in range(2):
            if verts[i, x] >= 0 and verts[i, x] == verts[j, y]:
                return False
    return True


@jit(inline="always")
def _nearer(p, nrm, a, b, d_best):
    """``|b - a|`` if ``b`` is nearer than ``d_best``, within 60 degrees of ``a``'s inward normal and ``a``
    on ``b``'s inner side; else ``d_best``. (A point whose squared distance exceeds ``d_best`` squared by a
    relative 1e-9 is turned down before the square root: it is farther by far more than the rounding of
    either, so the comparison of the distances would turn it down too; only where the squares are normal
    numbers, whose rounding is relative.)"""
    dx = p[b, 0] - p[a, 0]
    dy = p[b, 1] - p[a, 1]
    if 1e-100 < d_best < 1e100 and dx * dx + dy * dy > d_best * d_best * (1.0 + 1e-9):
        return d_best
    dist = math.hypot(dx, dy)
    if (
        dist < d_best
        and dx * nrm[a, 0] + dy * nrm[a, 1] >= 0.5 * dist
        and -dx * nrm[b, 0] + -dy * nrm[b, 1] >= 0.0
    ):
        return dist
    return d_best


@jit(allocates=True)
def feature_distances(p, nrm, off, edge, verts, close, reach, feature, best):
    """Local feature size of one face: for each boundary point ``a`` (of polyline ``i``), the distance to
    the nearest point ``b`` of another polyline ``j`` with ``close[i, j]``, of another edge sharing no
    vertex with it, such that ``b`` lies within 60 degrees of ``a``'s inward normal (``d . n_a >= |d| / 2``)
    and ``a`` lies on ``b``'s inner side (``-d . n_b >= 0``); ``best`` (pre-set to ``inf``) is lowered.
    Only distances that can limit a size count: below ``reach`` (the largest size in play) divided by the
    ``feature`` factor when that is below 1.

    When the pairs of polylines to compare hold many more point pairs than there are points (long edges
    whose boxes overlap, as a large circle's does every hole inside it), the points are sorted into square
    cells at least that radius wide and each point looks at the points of the 3 x 3 cells around its own
    only (:func:`_feature_distances_cells`); otherwise every pair is compared
    (:func:`_feature_distances_pairs`). Both give the same distances."""
    radius = reach / min(feature, 1.0) if feature > 0.0 else reach
    m = off.shape[0] - 1
    n = off[m] - off[0]
    allowed = np.zeros((m, m), dtype=np.bool_)
    pairs = 0
    for i in range(m):
        for j in range(m):
            if _compared(i, j, close, edge, verts):
                allowed[i, j] = True
                pairs += (off[i + 1] - off[i]) * (off[j + 1] - off[j])
    if pairs <= _GRID_PAIRS_PER_POINT * n or not (radius > 0.0 and math.isfinite(radius)):
        _feature_distances_pairs(p, nrm, off, allowed, radius, best)
    else:
        _feature_distances_cells(p, nrm, off, allowed, radius, best)


@jit(internal=True)
def _feature_distances_pairs(p, nrm, off, allowed, radius, best):
    """:func:`feature_distances`, every point against every point of the polylines it looks at
    (``allowed[i, j]``)."""
    m = off.shape[0] - 1
    for i in range(m):
        for j in range(m):
            if not allowed[i, j]:
                continue
            for a in range(off[i], off[i + 1]):
                d_best = min(best[a], radius)
                for b in range(off[j], off[j + 1]):
                    d_best = _nearer(p, nrm, a, b, d_best)
                if d_best < best[a] and d_best < radius:
                    best[a] = d_best


@jit(allocates=True, internal=True)
def _feature_distances_cells(p, nrm, off, allowed, radius, best):
    """:func:`feature_distances`, the points sorted into square cells (:func:`_buckets`) and each point
    compared with the points of the 3 x 3 cells around its own. The cells are at least ``radius`` wide, so
    those hold every point within the radius; wider where the box is large for its points, so that there
    are at most about four cells per point."""
    m = off.shape[0] - 1
    a0 = off[0]
    n = off[m] - a0
    if n == 0:
        return
    owner = np.empty(n, dtype=np.int64)
    for i in range(m):
        for k in range(off[i], off[i + 1]):
            owner[k - a0] = i
    x = p[a0 : a0 + n, 0].copy()
    y = p[a0 : a0 + n, 1].copy()
    x0 = x.min()
    y0 = y.min()
    w = x.max() - x0
    h = y.max() - y0
    if not (math.isfinite(w) and math.isfinite(h)):  # no cell of a non-finite point
        _feature_distances_pairs(p, nrm, off, allowed, radius, best)
        return
    cell = max(radius, math.sqrt(w * h / (4.0 * n)), max(w, h) / (4.0 * n))
    nx = int(w / cell) + 1
    ny = int(h / cell) + 1
    of, start, members = _buckets(x, y, x0, y0, cell, nx, ny)
    for k in range(n):
        a = a0 + k
        i = owner[k]
        row = of[k] // nx
        col = of[k] % nx
        d_best = min(best[a], radius)
        for r in range(max(row - 1, 0), min(row + 2, ny)):
            for c in range(max(col - 1, 0), min(col + 2, nx)):
                for q in range(start[r * nx + c], start[r * nx + c + 1]):
                    kb = members[q]
                    if allowed[i, owner[kb]]:
                        d_best = _nearer(p, nrm, a, a0 + kb, d_best)
        if d_best < best[a] and d_best < radius:
            best[a] = d_best


@jit(allocates=True, internal=True)
def _buckets(x, y, x0, y0, c, nx, ny):
    """Points ``(x, y)`` sorted into the ``nx`` x ``ny`` square cells of side ``c`` from ``(x0, y0)`` (the
    last column and row also take what lies beyond): each point's cell ``row * nx + column``, and the
    points of cell ``k`` as ``members[start[k]:start[k + 1]]``, in index order (a counting sort)."""
    n = x.shape[0]
    cell = np.empty(n, dtype=np.int64)
    start = np.zeros(nx * ny + 1, dtype=np.int64)
    for i in range(n):
        ci = min(int((x[i] - x0) / c), nx - 1)
        cj = min(int((y[i] - y0) / c), ny - 1)
        cell[i] = cj * nx + ci
        start[cell[i] + 1] += 1
    for k in range(nx * ny):
        start[k + 1] += start[k]
    fill = start[:-1].copy()
    members = np.empty(n, dtype=np.int64)
    for i in range(n):
        members[fill[cell[i]]] = i
        fill[cell[i]] += 1
    return cell, start, members


@jit(allocates=True)
def cone_envelope(x, y, h, alpha):
    """``min_j (h_j + alpha |p_i - p_j|)`` at every point ``p_i`` of the set itself (exact).

    The points go into square buckets (about four points each); each point starts from its own cone
    (``h_i``) and visits the buckets in rings around its own, skipping a bucket whose smallest ``h`` plus
    ``alpha`` times its distance cannot go below the minimum so far, and stopping at the first ring that no
    point of the set could improve on.
    """
    n = x.shape[0]
    out = h.copy()
    if n < 2:
        return out
    x0, x1, y0, y1 = x.min(), x.max(), y.min(), y.max()
    h_low = h.min()
    span = max(x1 - x0, y1 - y0)
    if span <= 0.0:
        return out
    c = max(2.0 * math.sqrt(max((x1 - x0) * (y1 - y0), span * span * 1e-4) / n), span / 4096.0)
    nx = int((x1 - x0) / c) + 1
    ny = int((y1 - y0) / c) + 1
    cell, start, members = _buckets(x, y, x0, y0, c, nx, ny)
    cell_low = np.full(nx * ny, np.inf)
    for i in range(n):
        cell_low[cell[i]] = min(cell_low[cell[i]], h[i])
    for i in range(n):
        best = h[i]
        if best <= h_low:
            continue
        xi = x[i]
        yi = y[i]
        ci = cell[i] % nx
        cj = cell[i] // nx
        r = 0
        while True:
            if h_low + alpha * (r - 1) * c >= best or (r > ci and r > cj and r >= nx - ci and r >= ny - cj):
                break
            for jj in range(max(cj - r, 0), min(cj + r, ny - 1) + 1):
                ring_row = jj == cj - r or jj == cj + r
                step = 1 if ring_row else 2 * r
                ii = ci - r
                while ii <= ci + r:
                    if 0 <= ii < nx:
                        k = jj * nx + ii
                        low = cell_low[k]
                        if low < best:
                            gx = max(x0 + ii * c - xi, xi - (x0 + (ii + 1) * c), 0.0)
                            gy = max(y0 + jj * c - yi, yi - (y0 + (jj + 1) * c), 0.0)
                            if low + alpha * math.sqrt(gx * gx + gy * gy) < best:
                                for m in range(start[k], start[k + 1]):
                                    j = members[m]
                                    if h[j] < best:
                                        dx = x[j] - xi
                                        dy = y[j] - yi
                                        v = h[j] + alpha * math.sqrt(dx * dx + dy * dy)
                                        if v < best:
                                            best = v
                    ii += step if r > 0 else 1
            r += 1
        out[i] = best
    return out


@jit(allocates=True, internal=True)
def half_size_sources(s, h, off):
    """Points every half of the size along each edge ``[a, b)`` of ``off`` (arc lengths ``s`` and sizes
    ``h`` on its grid): the nodes :func:`delvor.cad.edges.place_nodes` would place for ``h / 2``, found in
    one walk along the grid. Returns their offsets per edge, their arc lengths and their sizes (linear
    along the grid). The sources of :func:`cross_face_all`, edge by edge (it places them with the same two
    helpers)."""
    n_e = off.shape[0] - 1
    start = np.zeros(n_e + 1, dtype=np.int64)
    total = np.empty(n_e)
    count = np.empty(n_e, dtype=np.int64)
    # the integral's piece over each grid interval (to i), each 2 / h once: the walk adds the same pieces in
    # the same order
    piece = np.empty(s.shape[0])
    for k in range(n_e):
        total[k], count[k] = _half_size_count(s, h, off[k], off[k + 1], piece)
        start[k + 1] = start[k] + count[k] + 1
    qs = np.empty(start[n_e])
    qh = np.empty(start[n_e])
    for k in range(n_e):
        _half_size_walk(s, h, off[k], off[k + 1], piece, total[k], count[k], qs, qh, start[k])
    return start, qs, qh


@jit(inline="always")
def _half_size_count(s, h, a, b, piece):
    """The integral of 2 / h over the grid ``[a, b)`` (its pieces into ``piece``) and the count of segments
    of half the size, ``max(ceil(integral), 1)``."""
    t = 0.0
    if b > a:
        g0 = 2.0 / h[a]
        for i in range(a + 1, b):
            g1 = 2.0 / h[i]
            piece[i] = 0.5 * (g1 + g0) * (s[i] - s[i - 1])
            t += piece[i]
            g0 = g1
    return t, max(int(math.ceil(t * (1.0 - 1e-9))), 1)


@jit(inline="always")
def _half_size_walk(s, h, a, b, piece, total, n, qs, qh, c):
    """The ``n + 1`` points at equal steps of the integral along ``[a, b)`` into ``qs[c:]``, ``qh[c:]``."""
    qs[c], qh[c] = s[a], h[a]
    i = a + 1
    lo = 0.0  # the integral up to grid point i - 1
    hi = piece[a + 1] if n > 1 else 0.0
    for q in range(1, n):
        target = total * q / n
        while hi < target and i < b - 1:
            i += 1
            lo = hi
            hi = lo + piece[i]
        f = (target - lo) / (hi - lo) if hi > lo else 0.0
        f = min(max(f, 0.0), 1.0)
        qs[c + q] = s[i - 1] + f * (s[i] - s[i - 1])
        qh[c + q] = h[i - 1] + f * (h[i] - h[i - 1])
    qs[c + n], qh[c + n] = s[b - 1], h[b - 1]


@jit
def interp_pieces(x, xoff, xp, fp, poff, out):
    """``out[a:b] = np.interp(x[a:b], xp[c:d], fp[c:d])`` (each column of ``fp``) for every piece ``k``,
    ``[a, b) = xoff[k:k + 2]``, ``[c, d) = poff[k:k + 2]``, with ``x`` within ``xp``'s range: numpy's own
    rule (exact at a node, ``slope * (x - xp[j]) + fp[j]`` inside an interval)."""
    for k in range(xoff.shape[0] - 1):
        _interp_piece(x, xoff[k], xoff[k + 1], xp, fp, poff[k], poff[k + 1], out)


@jit(inline="always")
def _interp_piece(x, a, b, xp, fp, c, d, out):
    """``out[a:b] = np.interp(x[a:b], xp[c:d], fp[c:d])`` for each column of ``fp`` (see ``interp_pieces``)."""
    j = c
    for i in range(a, b):
        v = x[i]
        while j < d - 1 and xp[j + 1] <= v:
            j += 1
        for col in range(fp.shape[1]):
            if j == d - 1 or xp[j] == v:
                out[i, col] = fp[j, col]
            else:
                slope = (fp[j + 1, col] - fp[j, col]) / (xp[j + 1] - xp[j])
                out[i, col] = slope * (v - xp[j]) + fp[j, col]


@jit(allocates=True)
def place_pieces(s, h, off, n_min):
    """:func:`delvor.cad.edges.place_nodes` for every edge ``[a, b)`` of ``off`` at once, with the same
    operations: ``N(s)`` by the trapezoidal rule, ``max(n_min, ceil(N(L)))`` segments, the nodes at
    ``np.linspace(0, N(L), n + 1)`` interpolated back (np.interp's rule), the ends exact. Returns the
    offsets of each edge's nodes and their arc lengths."""
    n_e = off.shape[0] - 1
    cum = np.empty(s.shape[0])
    start = np.zeros(n_e + 1, dtype=np.int64)
    for k in range(n_e):
        a = off[k]
        cum[a] = 0.0
        run = 0.0
        if off[k + 1] > a:
            g0 = 1.0 / h[a]  # each 1 / h once
            for i in range(a + 1, off[k + 1]):
                g1 = 1.0 / h[i]
                run = run + (0.5 * (g1 + g0)) * (s[i] - s[i - 1])
                cum[i] = run
                g0 = g1
        n = max(n_min[k], max(int(math.ceil(run * (1.0 - 1e-9))), 1))
        start[k + 1] = start[k] + n + 1
    out = np.empty(start[n_e])
    for k in range(n_e):
        a = off[k]
        b = off[k + 1]
        c = start[k]
        n = start[k + 1] - c - 1
        total = cum[b - 1]
        step = total / n
        j = a
        for q in range(n + 1):
            t = q * step if q < n else total
            while j < b - 1 and cum[j + 1] <= t:
                j += 1
            if j == b - 1 or cum[j] == t:
                out[c + q] = s[j]
            else:
                slope = (s[j + 1] - s[j]) / (cum[j + 1] - cum[j])
                out[c + q] = slope * (t - cum[j]) + s[j]
        out[c] = s[a]
        out[c + n] = s[b - 1]
    return start, out


@jit(internal=True)
def _linspace_into(stop, num, out, at):
    """``out[at:at + num] = np.linspace(0.0, stop, num)`` with numpy's operations (``i * step + 0.0``, the
    last point ``stop`` itself; ``(i / div) * delta`` when the step underflows to zero)."""
    div = num - 1
    delta = stop - 0.0
    if div > 0:
        step = delta / div
        for i in range(num):
            if step == 0.0:
                out[at + i] = (i / div) * delta + 0.0
            else:
                out[at + i] = i * step + 0.0
        out[at + num - 1] = stop
    else:
        for i in range(num):
            out[at + i] = i * delta + 0.0


@jit(allocates=True)
def fine_edge_grids(length, line, gs, gkappa, goff, step, target, angle, deviation):
    """The fine grids of all edges and their raw sizes (:func:`delvor.cad.edges.fine_grid` and
    :func:`delvor.cad.edges.curvature_size` edge by edge, with the same operations): ``np.linspace(0, L, m)``
    with ``m = min(8193, max(9, ceil(L / step) + 1))``, merged with the edge's geometric grid
    ``gs[goff[k]:goff[k + 1]]`` (``np.union1d``) unless it is a line; the size there is the edge's
    ``target``, lowered on a curved edge by ``angle * R`` (``angle > 0``) and
    ``2 sqrt(d (2 R - d))``, ``d = min(deviation, R)`` (``deviation > 0``), with the curvature ``1 / R``
    interpolated on the geometric grid (np.interp's rule). Returns the offsets, the grids and the sizes."""
    n_e = length.shape[0]
    m = np.empty(n_e, dtype=np.int64)
    cap = 0
    for k in range(n_e):
        m[k] = min(8193, max(9, math.ceil(length[k] / step) + 1))
        cap += m[k]
        if not line[k]:
            cap += goff[k + 1] - goff[k]
    s = np.empty(cap)
    off = np.zeros(n_e + 1, dtype=np.int64)
    lin = np.empty(8193)
    at = 0
    for k in range(n_e):
        num = m[k]
        if line[k]:
            _linspace_into(length[k], num, s, at)
            at += num
            off[k + 1] = at
            continue
        _linspace_into(length[k], num, lin, np.int64(0))
        a = goff[k]
        b = goff[k + 1]
        ordered = True
        for j in range(a + 1, b):
            if gs[j] < gs[j - 1]:
                ordered = False
        if ordered:  # merge two sorted runs, keeping the first of equal values (np.unique's rule)
            i = 0
            j = a
            start = at
            while i < num or j < b:
                if j >= b or (i < num and lin[i] <= gs[j]):
                    v = lin[i]
                    i += 1
                else:
                    v = gs[j]
                    j += 1
                if at == start or v != s[at - 1]:
                    s[at] = v
                    at += 1
        else:  # pragma: no cover - geometric grids are increasing
            both = np.sort(np.concatenate((lin[:num], gs[a:b])))
            start = at
            for v in both:
                if at == start or v != s[at - 1]:
                    s[at] = v
                    at += 1
        off[k + 1] = at
    s = s[:at].copy()
    h = np.empty(at)
    for k in range(n_e):
        a = off[k]
        b = off[k + 1]
        if line[k]:
            for i in range(a, b):
                h[i] = target[k]
            continue
        c = goff[k]
        d = goff[k + 1]
        j = c
        for i in range(a, b):
            v = s[i]
            while j < d - 1 and gs[j + 1] <= v:
                j += 1
            if j == d - 1 or gs[j] == v:
                kappa = gkappa[j]
            else:
                slope = (gkappa[j + 1] - gkappa[j]) / (gs[j + 1] - gs[j])
                kappa = slope * (v - gs[j]) + gkappa[j]
            radius = 1.0 / kappa if kappa > 0 else np.inf
            x = np.inf
            if angle > 0:
                x = min(x, angle * radius)
            if deviation > 0:
                dd = min(deviation, radius)
                x = min(x, 2.0 * math.sqrt(dd * (2.0 * radius - dd)))
            h[i] = min(target[k], x)
    return off, s, h


@jit(allocates=True)
def feature_samples(slot, step, length, gs, gxyz, goff):
    """The boundary samples of :func:`delvor.cad.faces.feature_limits` for many oriented edges at once:
    edge ``slot[r]`` (of length ``length[slot[r]]``) at ``m = min(4097, max(3, ceil(L / step[r]) + 1))``
    equal steps (np.linspace's points, ``j * (L / (m - 1))``, the last ``L``), placed on the chords of its
    geometric grid (np.interp's rule). Returns the offsets of each record's samples, their arc lengths and
    their points."""
    n = slot.shape[0]
    off = np.zeros(n + 1, dtype=np.int64)
    for r in range(n):
        x = math.ceil(length[slot[r]] / step[r]) + 1.0
        off[r + 1] = off[r] + int(min(4097.0, max(3.0, x)))
    s = np.empty(off[n])
    xyz = np.empty((off[n], 3))
    for r in range(n):
        a = off[r]
        b = off[r + 1]
        total = length[slot[r]]
        d = total / (b - a - 1)
        for j in range(b - a):
            s[a + j] = j * d
        s[b - 1] = total
        _interp_piece(s, a, b, gs, gxyz, goff[slot[r]], goff[slot[r] + 1], xyz)
    return off, s, xyz


@jit(allocates=True)
def feature_apply(p, s, off, face_off, rev, loop, edge, verts, slot, reach, feature, fine_s, fine_off, raw):
    """The rest of :func:`delvor.cad.faces.feature_limits` for the faces ``[face_off[f], face_off[f + 1])`` of
    records (oriented edges: ``rev``, ``loop`` within the face, CAD ``edge``, merged end vertices ``verts``,
    fine-grid ``slot``), sampled at ``p[off[r]:off[r + 1]]`` (2D, in the face's frame; arc lengths ``s``):
    each loop's orientation from its signed area, inward normals, pairs of records within ``reach[f]``,
    the distances across the face, and ``feature * d`` interpolated on the fine grid of each edge that got a
    finite one (np.interp's rule) lowering ``raw`` there."""
    nrm = np.empty_like(p)
    best = np.full(p.shape[0], np.inf)  # every sample belongs to one face: one array serves them all
    for f in range(face_off.shape[0] - 1):
        r0 = face_off[f]
        r1 = face_off[f + 1]
        nr = r1 - r0
        n_loops = 0
        for r in range(r0, r1):
            n_loops = max(n_loops, loop[r] + 1)
        # the signed area of each loop (shoelace over its records' samples in traversal order)
        area = np.zeros(n_loops)
        for li in range(n_loops):
            cnt = 0
            for r in range(r0, r1):
                if loop[r] == li:
                    cnt += off[r + 1] - off[r]
            ring = np.empty((cnt, 2))
            c = 0
            for r in range(r0, r1):
                if loop[r] != li:
                    continue
                for q in range(off[r + 1] - off[r]):
                    i = off[r + 1] - 1 - q if rev[r] else off[r] + q
                    ring[c, 0] = p[i, 0]
                    ring[c, 1] = p[i, 1]
                    c += 1
            s1 = 0.0
            s2 = 0.0
            for i in range(cnt):
                j = i + 1 if i + 1 < cnt else 0
                s1 += ring[i, 0] * ring[j, 1]
                s2 += ring[j, 0] * ring[i, 1]
            area[li] = 0.5 * (s1 - s2)
        outer = 0
        for li in range(1, n_loops):
            if abs(area[li]) > abs(area[outer]):
                outer = li
        flip = np.empty(nr)
        for k in range(nr):
            r = r0 + k
            li = loop[r]
            left = (area[li] > 0) if li == outer else (area[li] < 0)
            flip[k] = (-1.0 if rev[r] else 1.0) * (1.0 if left else -1.0)
        loff = off[r0 : r1 + 1]
        boundary_normals(p, loff, flip, nrm)
        lo = np.empty((nr, 2))
        hi = np.empty((nr, 2))
        for k in range(nr):
            for col in range(2):
                a = p[loff[k], col]
                b = a
                for i in range(loff[k] + 1, loff[k + 1]):
                    a = min(a, p[i, col])
                    b = max(b, p[i, col])
                lo[k, col] = a
                hi[k, col] = b
        close = np.empty((nr, nr), dtype=np.bool_)
        for i in range(nr):
            for j in range(nr):
                gx = max(0.0, max(lo[i, 0] - hi[j, 0], lo[j, 0] - hi[i, 0]))
                gy = max(0.0, max(lo[i, 1] - hi[j, 1], lo[j, 1] - hi[i, 1]))
                close[i, j] = math.hypot(gx, gy) < reach[f]
        feature_distances(p, nrm, loff, edge[r0:r1], verts[r0:r1], close, reach[f], feature, best)
        for k in range(nr):
            r = r0 + k
            a = off[r]
            b = off[r + 1]
            hit = False
            for i in range(a, b):
                if np.isfinite(feature * best[i]):
                    hit = True
            if not hit:
                continue
            c = fine_off[slot[r]]
            d = fine_off[slot[r] + 1]
            j = a
            for i in range(c, d):
                v = fine_s[i]
                while j < b - 1 and s[j + 1] <= v:
                    j += 1
                fj = feature * best[j]
                if not np.isfinite(fj):
                    fj = 1e300
                if j == b - 1 or s[j] == v:
                    val = fj
                else:
                    fk = feature * best[j + 1]
                    if not np.isfinite(fk):
                        fk = 1e300
                    slope = (fk - fj) / (s[j + 1] - s[j])
                    val = slope * (v - s[j]) + fj
                if val > 1e299:
                    val = np.inf
                raw[i] = min(raw[i], val)


@jit(allocates=True)
def cross_face_all(faces, fp_off, slots, s, sizes, off, gs, g2d, goff, alpha, h_min):
    """The pass across faces of :class:`delvor.cad.faces.CrossFace` for the faces ``faces``. Face ``f`` has
    the (face, edge) pairs ``[fp_off[f], fp_off[f + 1])``, pair ``p`` the edge of fine-grid slot ``slots[p]``
    (``s``, ``sizes``, pieces ``off``) and the chords ``[goff[p], goff[p + 1])`` of ``gs`` / ``g2d`` in its
    face's frame. Unless a face's sizes are all within the margin of each other: sources every half size
    along its edges (:func:`half_size_sources`, placed once per edge for all its faces), put on the chords
    (np.interp's rule), the exact cone envelope there (:func:`cone_envelope`) at least ``h_min``, and an
    edge is lowered where that is below its size by more than the margin. Returns, per pair, whether it is
    lowered and where its sources' arc lengths and limits lie in the two flat arrays returned with them."""
    n_slots = off.shape[0] - 1
    need = np.zeros(n_slots, dtype=np.bool_)
    for q in range(faces.shape[0]):
        for p in range(fp_off[faces[q]], fp_off[faces[q] + 1]):
            need[slots[p]] = True
    # each edge needed: its smallest and largest size, its sources every half size
    lo_e = np.full(n_slots, np.inf)
    hi_e = np.full(n_slots, -np.inf)
    total = np.zeros(n_slots)
    count = np.zeros(n_slots, dtype=np.int64)
    sstart = np.zeros(n_slots + 1, dtype=np.int64)
    piece = np.empty(s.shape[0])
    for k in range(n_slots):
        m = 0
        if need[k]:
            for i in range(off[k], off[k + 1]):
                lo_e[k] = min(lo_e[k], sizes[i])
                hi_e[k] = max(hi_e[k], sizes[i])
            total[k], count[k] = _half_size_count(s, sizes, off[k], off[k + 1], piece)
            m = count[k] + 1
        sstart[k + 1] = sstart[k] + m
    qs_e = np.empty(sstart[n_slots])
    qh_e = np.empty(sstart[n_slots])
    for k in range(n_slots):
        if need[k]:
            _half_size_walk(s, sizes, off[k], off[k + 1], piece, total[k], count[k], qs_e, qh_e, sstart[k])
    # the faces whose sizes differ, and where their pairs' sources go
    n_pairs = fp_off[fp_off.shape[0] - 1]
    pa = np.zeros(n_pairs, dtype=np.int64)
    pb = np.zeros(n_pairs, dtype=np.int64)
    lowered = np.zeros(n_pairs, dtype=np.bool_)
    keep = np.zeros(faces.shape[0], dtype=np.bool_)
    used = 0
    for q in range(faces.shape[0]):
        f = faces[q]
        lo = np.inf
        hi = -np.inf
        n = 0
        for p in range(fp_off[f], fp_off[f + 1]):
            k = slots[p]
            lo = min(lo, lo_e[k])
            hi = max(hi, hi_e[k])
            n += off[k + 1] - off[k]
        if n == 0 or lo >= hi * (1.0 - 1e-3):
            continue
        keep[q] = True
        for p in range(fp_off[f], fp_off[f + 1]):
            pa[p] = used
            used += count[slots[p]] + 1
            pb[p] = used
    qs_out = np.empty(used)
    env_out = np.empty(used)
    for q in range(faces.shape[0]):
        if not keep[q]:
            continue
        f = faces[q]
        p0 = fp_off[f]
        p1 = fp_off[f + 1]
        base = pa[p0]
        m = pb[p1 - 1] - base
        start = np.empty(p1 - p0 + 1, dtype=np.int64)
        qh = np.empty(m)
        for p in range(p0, p1):
            k = slots[p]
            start[p - p0] = pa[p] - base
            for j in range(pb[p] - pa[p]):
                qs_out[pa[p] + j] = qs_e[sstart[k] + j]
                qh[pa[p] - base + j] = qh_e[sstart[k] + j]
        start[p1 - p0] = m
        qs = qs_out[base : base + m]
        qxy = np.empty((m, 2))
        interp_pieces(qs, start, gs, g2d, goff[p0 : p1 + 1], qxy)
        env = cone_envelope(qxy[:, 0].copy(), qxy[:, 1].copy(), qh, alpha)
        for p in range(p0, p1):
            for i in range(start[p - p0], start[p - p0 + 1]):
                env[i] = max(env[i], h_min)
                if env[i] < qh[i] * (1.0 - 1e-3):
                    lowered[p] = True
                env_out[base + i] = env[i]
    return lowered, pa, pb, qs_out, env_out


@jit
def loop_node_sizes(xy, off, out):
    """The size at each boundary node of closed loops ``xy[off[k]:off[k + 1]]``: the mean of its two
    segments, ``0.5 * (seg_i + seg_(i-1))`` with ``seg_i = hypot(p_(i+1) - p_i)`` (cyclic), as the numpy
    expression of :func:`delvor.cad.assemble._face_task`."""
    for k in range(off.shape[0] - 1):
        a = off[k]
        b = off[k + 1]
        if b <= a:
            continue
        last = math.hypot(xy[a, 0] - xy[b - 1, 0], xy[a, 1] - xy[b - 1, 1])  # the segment into node a
        prev = last
        for i in range(a, b):
            j = i + 1 if i + 1 < b else a
            seg = math.hypot(xy[j, 0] - xy[i, 0], xy[j, 1] - xy[i, 1])
            out[i] = 0.5 * (seg + prev)
            prev = seg
