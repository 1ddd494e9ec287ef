"""Point location by walking through NEXT, and the spatial (Hilbert) insertion order."""

from __future__ import annotations

import threading

import numpy as np

from ._jit import jit
from .predicates import orient2d
from .topology import nxt


@jit(internal=True)
def walk(P, T, N, C, t0, x, y, limit, stop_at_constraint):
    """Walk from triangle ``t0`` towards the point (x, y) through NEXT.

    Returns ``(t, code)``: ``code`` = 0 when (x, y) lies inside or on triangle ``t``; 1 when the walk left
    the triangulation (or, with ``stop_at_constraint``, met a constrained side) while leaving ``t``; 2
    when the step bound ``limit`` was exceeded.

    Notes
    -----
    A visibility walk: from the current triangle cross any side that has the point strictly on its right.
    The side tested first rotates with the step count, which rules out the cycles a fixed order can fall
    into on a non-Delaunay triangulation. Exact ``orient2d`` makes the result independent of scale.
    """
    t = t0
    for step in range(limit):
        moved = False
        for r in range(3):
            i = (step + r) % 3
            a = T[t, i]
            b = T[t, nxt(i)]
            if orient2d(P[a, 0], P[a, 1], P[b, 0], P[b, 1], x, y) < 0.0:
                u = N[t, i]
                if u < 0 or (stop_at_constraint and C[t, i] != 0):
                    return t, 1
                t = u
                moved = True
                break
        if not moved:
            return t, 0
    return t, 2


def _hilbert_level(state, bx, by):
    """One level of the Hilbert rule: the two index bits of the quadrant (bx, by) (the coordinates' bits at
    that level) and the state for the levels below. The mirrors and transpositions of the levels above
    compose to one of four states, ``2 * transposed + complemented``: the quadrant is read through them;
    when its ry = 0 the rest of the curve is transposed, and also mirrored (both coordinates complemented)
    when its rx = 1."""
    swap, comp = state >> 1, state & 1
    if swap:
        bx, by = by, bx
    rx, ry = bx ^ comp, by ^ comp
    if ry == 0:
        comp ^= rx
        swap ^= 1
    return (3 * rx) ^ ry, 2 * swap + comp


def _hilbert_d(n, x, y):
    """Index of cell (x, y) on the Hilbert curve filling an n x n grid (n a power of two), one level at a
    time from the top bit down (plain Python; the kernel uses :data:`_HILBERT_TABLE`, built from the same
    rule)."""
    d = 0
    state = 0
    s = n >> 1
    while s > 0:
        digit, state = _hilbert_level(state, int((x & s) != 0), int((y & s) != 0))
        d = 4 * d + digit
        s >>= 1
    return d


def _hilbert_table() -> np.ndarray:
    """:func:`_hilbert_level` four levels at a time: entry ``state * 256 + 16 x4 + y4`` (x4, y4: the next
    four bits of each coordinate) holds the eight bits of the index those levels give, times 4, plus the
    state after them."""
    table = np.empty(4 * 256, dtype=np.int64)
    for start in range(4):
        for x4 in range(16):
            for y4 in range(16):
                d, state = 0, start
                for level in range(3, -1, -1):
                    digit, state = _hilbert_level(state, (x4 >> level) & 1, (y4 >> level) & 1)
                    d = 4 * d + digit
                table[start * 256 + 16 * x4 + y4] = 4 * d + state
    return table


_HILBERT_TABLE = _hilbert_table()


@jit(internal=True)
def _hilbert_d16(x, y):
    """:func:`_hilbert_d` on the 65536 x 65536 grid, four levels per step of :data:`_HILBERT_TABLE`
    (:func:`hilbert_keys` of 170k points in 4.2 ms, against 16.1 ms with the rule compiled level by
    level)."""
    d = 0
    state = 0
    for shift in range(12, -4, -4):
        e = _HILBERT_TABLE[state * 256 + 16 * ((x >> shift) & 15) + ((y >> shift) & 15)]
        d = 256 * d + (e >> 2)
        state = e & 3
    return d


@jit(internal=True)
def bounding_box(P, n):
    """(xmin, ymin, xmax, ymax) of the first ``n`` points."""
    xmin = P[0, 0]
    xmax = P[0, 0]
    ymin = P[0, 1]
    ymax = P[0, 1]
    for i in range(n):
        xmin = min(xmin, P[i, 0])
        xmax = max(xmax, P[i, 0])
        ymin = min(ymin, P[i, 1])
        ymax = max(ymax, P[i, 1])
    return xmin, ymin, xmax, ymax


@jit(allocates=True)
def hilbert_keys(P, n):
    """Hilbert-curve keys (65536 x 65536 grid over the bounding box) of the first ``n`` points."""
    xmin, ymin, xmax, ymax = bounding_box(P, n)
    span = max(xmax - xmin, ymax - ymin)
    if span <= 0.0:
        span = 1.0
    g = 65536
    keys = np.empty(n, dtype=np.int64)
    for i in range(n):
        ix = min(g - 1, int((P[i, 0] - xmin) / span * (g - 1)))
        iy = min(g - 1, int((P[i, 1] - ymin) / span * (g - 1)))
        keys[i] = _hilbert_d16(ix, iy)
    return keys


@jit(allocates=True)
def radix_argsort32(keys):
    """Stable argsort of keys in [0, 2**32) (the Hilbert keys): four counting passes of 8 bits over (key,
    index) pairs, the same order as ``np.argsort(keys, kind="stable")`` in a fraction of a comparison
    sort's time."""
    n = keys.shape[0]
    order = np.arange(n)
    key = keys.copy()
    order2 = np.empty(n, dtype=np.int64)
    key2 = np.empty(n, dtype=np.int64)
    count = np.empty(257, dtype=np.int64)
    for shift in range(0, 32, 8):
        count[:] = 0
        for i in range(n):
            count[((key[i] >> shift) & 255) + 1] += 1
        for b in range(256):
            count[b + 1] += count[b]
        for i in range(n):
            b = (key[i] >> shift) & 255
            j = count[b]
            count[b] = j + 1
            order2[j] = order[i]
            key2[j] = key[i]
        order, order2 = order2, order
        key, key2 = key2, key
    return order


_GENERATORS = threading.local()
#: permutations of up to this many points are kept (per thread, by seed and length, at most
#: ``_KEEP_COUNT`` of them: 2 MiB at most): a CAD model meshes many small faces whose boundaries repeat a
#: few node counts, and resetting the generator costs a small face more than its permutation
_KEEP_UP_TO = 1024
_KEEP_COUNT = 256


def _permutation(seed: int, n: int) -> np.ndarray:
    """``np.random.default_rng(seed).permutation(n)`` (read-only), from a generator of this thread reset to
    the seed's initial state (seeding one costs more than the permutation of a small face's boundary)."""
    local = _GENERATORS
    kept = getattr(local, "kept", None)
    if kept is None:
        kept = local.kept = {}
        local.by_seed = {}
    perm = kept.get((seed, n))
    if perm is not None:
        return perm
    cache = local.by_seed
    entry = cache.get(seed)
    if entry is None:
        if len(cache) >= 16:
            cache.clear()
        bits = np.random.PCG64(seed)  # what default_rng(seed) builds
        entry = cache[seed] = (bits, bits.state, np.random.Generator(bits))
    bits, state, generator = entry
    bits.state = state
    perm = generator.permutation(n)
    perm.flags.writeable = False
    if n <= _KEEP_UP_TO:
        if len(kept) >= _KEEP_COUNT:
            kept.clear()
        kept[(seed, n)] = perm
    return perm


def insertion_order(points: np.ndarray, seed: int = 0) -> np.ndarray:
    """Biased randomized insertion order (BRIO): rounds of doubling size, each sorted along a Hilbert curve.

    Deterministic for a given ``seed`` (same input, same mesh). Amenta, Choi and Rote (2003).
    """
    n = len(points)
    keys = hilbert_keys(np.ascontiguousarray(points, dtype=np.float64), n)
    perm = _permutation(seed, n)
    order = []
    lo = 0
    size = 64
    # last round holds about half of the points, the one before a quarter, ...
    bounds = [n]
    while bounds[-1] > size:
        bounds.append(bounds[-1] // 2)
    bounds = bounds[::-1]
    for hi in bounds:
        chunk = perm[lo:hi]
        order.append(chunk[np.argsort(keys[chunk], kind="stable")])
        lo = hi
    if len(order) == 1:  # a single round (up to 64 points): nothing to join
        return order[0]
    return np.concatenate(order) if order else perm


@jit(allocates=True)
def spatial_renumber(P, T, N, C, VT, H, first, n_points, high, cnt):
    """Renumber nodes ``first`` .. ``n_points - 1`` along a Hilbert curve and the live elements by their
    smallest new corner, in place: neighbouring nodes and elements end up near each other in memory,
    which is what the sweeps after refinement (smoothing, flips, compaction) need at a million elements.

    Dead slots are dropped (the elements become 0 .. m - 1, the free stack empty); NEXT, VT and the
    constraint flags follow. Returns the number of live elements (-1, and nothing changed, past 2**31 - 1
    nodes or element slots).

    Not in the paper: element numbers there only order the refinement sweep, which is over here.
    """
    if n_points >= 2**31 - 1 or high >= 2**31 - 1:
        return -1  # beyond the int32 renumbering tables: left in creation order (a valid mesh still)
    m_nodes = n_points - first
    new_of = np.arange(n_points).astype(np.int32)  # int32: half the footprint of the random reads below
    if m_nodes > 1:
        keys = hilbert_keys(P[first:n_points], m_nodes)
        order = radix_argsort32(keys)
        Pc = P[first:n_points].copy()
        Hc = H[first:n_points].copy()
        for k in range(m_nodes):
            old = first + order[k]
            new_of[old] = first + k
            P[first + k, 0] = Pc[order[k], 0]
            P[first + k, 1] = Pc[order[k], 1]
            H[first + k] = Hc[order[k]]
    # elements: a counting sort on the smallest new corner keeps them in node order
    start = np.zeros(n_points + 1, dtype=np.int64)
    new_t = np.full(high, -1, dtype=np.int32)  # first the key of each live element, then its new number
    for t in range(high):
        if T[t, 0] >= 0:
            key = min(new_of[T[t, 0]], min(new_of[T[t, 1]], new_of[T[t, 2]]))
            new_t[t] = key
            start[key + 1] += 1
    for v in range(n_points):
        start[v + 1] += start[v]
    m = start[n_points]
    for t in range(high):
        key = new_t[t]
        if key >= 0:
            new_t[t] = start[key]
            start[key] += 1
    # the old KLM and NEXT side by side in one buffer, copied row by row (T and N are views of one array's
    # halves: a strided copy of each costs several times this loop)
    TNc = np.empty((high, 6), dtype=T.dtype)
    for t in range(high):
        for i in range(3):
            TNc[t, i] = T[t, i]
            TNc[t, 3 + i] = N[t, i]
    Cc = C[:high].copy()
    # written in new order, the old rows gathered (reads that miss the cache overlap better than
    # scattered writes: the kernel 134 -> 124 ms at 1M elements)
    old_of = np.empty(m, dtype=np.int32)
    for t in range(high):
        j = new_t[t]
        if j >= 0:
            old_of[j] = t
    for j in range(m):
        t = old_of[j]
        for i in range(3):
            T[j, i] = new_of[TNc[t, i]]
            u = TNc[t, 3 + i]
            N[j, i] = new_t[u] if u >= 0 else -1
            C[j, i] = Cc[t, i]
    for j in range(m, high):
        for i in range(3):
            T[j, i] = -1
            N[j, i] = -1
            C[j, i] = 0
    for j in range(m):
        for i in range(3):
            VT[T[j, i]] = j
    cnt[1] = m  # high-water mark
    cnt[2] = 0  # free stack
    cnt[4] = m  # live elements
    return m
