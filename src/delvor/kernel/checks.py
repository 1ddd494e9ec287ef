"""Invariant checker for triangle meshes in the kernel's representation (KLM / NEXT).

``triangles[j, k]`` are the corners of triangle ``j``, counter-clockwise. ``neighbors[j, i]`` is the
triangle across side ``i`` of triangle ``j`` (side ``i`` runs from corner ``i`` to corner ``i + 1``), -1 when
there is none. A side is addressed by its flat index ``s = 3 * j + i``.

:func:`check_mesh` is used by the tests and by ``triangulate(..., debug=True)``. All work is vectorised
with numpy (one sort of the 3 M sides); the geometric signs come from the exact predicates, called from
small compiled loops. A violation raises :class:`delvor.errors.KernelFailure` naming the first offending
triangle, side or segment.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import KernelFailure
from ._jit import jit
from .predicates import incircle, orient2d

__all__ = ["check_mesh", "edge_map", "neighbors_from_triangles"]

# Corner at which side i ends (side i runs from corner i to corner _NEXT[i]).
_NEXT = np.array([1, 2, 0])


# ----------------------------------------------------------------------------------------------------------
# compiled sign loops


@jit(allocates=True)
def _orient_signs(p, t):
    m = t.shape[0]
    out = np.empty(m, dtype=np.int8)
    for j in range(m):
        a = t[j, 0]
        b = t[j, 1]
        c = t[j, 2]
        d = orient2d(p[a, 0], p[a, 1], p[b, 0], p[b, 1], p[c, 0], p[c, 1])
        out[j] = 1 if d > 0 else (-1 if d < 0 else 0)
    return out


@jit(allocates=True)
def _incircle_signs(p, t, tri, opp):
    n = tri.shape[0]
    out = np.empty(n, dtype=np.int8)
    for q in range(n):
        j = tri[q]
        a = t[j, 0]
        b = t[j, 1]
        c = t[j, 2]
        d = opp[q]
        r = incircle(p[a, 0], p[a, 1], p[b, 0], p[b, 1], p[c, 0], p[c, 1], p[d, 0], p[d, 1])
        out[q] = 1 if r > 0 else (-1 if r < 0 else 0)
    return out


# ----------------------------------------------------------------------------------------------------------
# side grouping (shared by the checker and the helpers)


class _Sides:
    """The 3 M sides of a triangle array grouped by undirected edge (one stable sort)."""

    def __init__(self, t: np.ndarray, n_nodes: int) -> None:
        m = t.shape[0]
        self.start = t.ravel()  # start node of side s = 3 j + i
        self.end = t[:, _NEXT].ravel()  # end node
        lo = np.minimum(self.start, self.end)
        hi = np.maximum(self.start, self.end)
        self.n = max(int(n_nodes), 1)
        self.ukey = lo * self.n + hi
        self.order = np.argsort(self.ukey, kind="stable")
        self.sorted_key = self.ukey[self.order]
        ns = 3 * m
        if ns:
            first = np.empty(ns, dtype=bool)
            first[0] = True
            np.not_equal(self.sorted_key[1:], self.sorted_key[:-1], out=first[1:])
            self.group_start = np.flatnonzero(first)
            self.group_of_sorted = np.cumsum(first) - 1  # edge number of each side, in sorted order
        else:
            self.group_start = np.zeros(0, dtype=np.int64)
            self.group_of_sorted = np.zeros(0, dtype=np.int64)
        self.group_count = np.diff(np.append(self.group_start, ns))

    @property
    def n_edges(self) -> int:
        return int(self.group_start.shape[0])

    def edges(self) -> np.ndarray:
        s = self.order[self.group_start]
        return np.stack([np.minimum(self.start[s], self.end[s]), np.maximum(self.start[s], self.end[s])], axis=1)

    def edge_of_side(self) -> np.ndarray:
        out = np.empty(self.order.shape[0], dtype=np.int64)
        out[self.order] = self.group_of_sorted
        return out

    def pairs(self) -> tuple[np.ndarray, np.ndarray]:
        """The two sides of every edge that is shared by exactly two sides."""
        g = self.group_start[self.group_count == 2]
        return self.order[g], self.order[g + 1]

    def find(self, a: int, b: int) -> list[int]:
        """Sides on the undirected edge {a, b} (either direction)."""
        key = min(a, b) * self.n + max(a, b)
        i = int(np.searchsorted(self.sorted_key, key))
        out = []
        while i < self.sorted_key.shape[0] and self.sorted_key[i] == key:
            out.append(int(self.order[i]))
            i += 1
        return out


def _fail(msg: str) -> None:
    raise KernelFailure(msg)


def _side(s: int) -> str:
    return f"side {s % 3} of triangle {s // 3}"


def _as_index_array(name: str, a, cols: int) -> np.ndarray:
    a = np.asarray(a)
    if a.ndim != 2 or a.shape[1] != cols:
        _fail(f"{name} has shape {a.shape}, expected (n, {cols})")
    if a.dtype.kind not in "iu":
        _fail(f"{name} has dtype {a.dtype}, expected an integer dtype")
    return np.ascontiguousarray(a, dtype=np.int64)


# ----------------------------------------------------------------------------------------------------------
# public helpers


def edge_map(triangles) -> tuple[np.ndarray, np.ndarray]:
    """Unique undirected edges of a triangle array and the edge of every side.

    Returns ``edges`` (E, 2) int64, each row ``(lo, hi)`` with ``lo < hi``, sorted lexicographically, and
    ``side_edge`` (M, 3) int64: ``edges[side_edge[j, i]]`` is side ``i`` of triangle ``j``.
    """
    t = _as_index_array("triangles", triangles, 3)
    n = int(t.max()) + 1 if t.size else 1
    sides = _Sides(t, n)
    return sides.edges(), sides.edge_of_side().reshape(-1, 3)


def neighbors_from_triangles(triangles) -> np.ndarray:
    """The adjacency NEXT of a counter-clockwise triangle array: ``neighbors[j, i]`` across side ``i``.

    Two triangles are neighbours across a side when they use its two nodes in opposite directions; -1
    where no triangle does. Raises :class:`KernelFailure` if an edge is used by more than two sides or
    twice in the same direction (the triangles overlap or are not consistently oriented).
    """
    t = _as_index_array("triangles", triangles, 3)
    n = int(t.max()) + 1 if t.size else 1
    sides = _Sides(t, n)
    _check_multiplicity(sides)
    twin = _twins(sides, t.shape[0])
    return np.where(twin >= 0, twin // 3, -1).reshape(-1, 3)


def _twins(sides: _Sides, m: int) -> np.ndarray:
    """Flat index of the opposite side of every side (-1 when unmatched), shape (3 M,)."""
    twin = np.full(3 * m, -1, dtype=np.int64)
    s1, s2 = sides.pairs()
    twin[s1] = s2
    twin[s2] = s1
    return twin


def _check_multiplicity(sides: _Sides) -> None:
    """No undirected edge in more than two triangles; no directed edge used twice."""
    if sides.n_edges == 0:
        return
    over = np.flatnonzero(sides.group_count > 2)
    if over.size:
        # group whose lowest side comes first (stable sort: the first member is the lowest side)
        g = over[np.argmin(sides.order[sides.group_start[over]])]
        members = np.sort(sides.order[sides.group_start[g] : sides.group_start[g] + sides.group_count[g]])
        s = int(members[0])
        tris = ", ".join(str(int(x) // 3) for x in members)
        _fail(
            f"edge ({sides.start[s]}, {sides.end[s]}) is a side of {members.size} triangles ({tris}); "
            "at most two may share an edge"
        )
    s1, s2 = sides.pairs()
    same = np.flatnonzero(sides.start[s1] == sides.start[s2])
    if same.size:
        q = same[np.argmin(s2[same])]
        a, b = int(s1[q]), int(s2[q])
        _fail(
            f"directed edge ({sides.start[b]}, {sides.end[b]}) is used twice: {_side(a)} and {_side(b)} "
            "(overlapping triangles on the same side of the edge)"
        )


# ----------------------------------------------------------------------------------------------------------
# the checker


def check_mesh(
    points,
    triangles,
    neighbors,
    boundary=None,
    *,
    delaunay: bool = False,
    constrained=None,
    area: float | None = None,
    n_holes: int | None = None,
    rtol: float = 1e-12,
) -> None:
    """Check the invariants of a mesh in KLM / NEXT form; raise :class:`KernelFailure` on the first violation.

    Parameters
    ----------
    points : (N, 2) float
    triangles : (M, 3) int
        Corners, each triangle strictly counter-clockwise.
    neighbors : (M, 3) int
        ``neighbors[j, i]`` is the triangle across side ``i`` (corner ``i`` to ``i + 1``) of ``j``, or -1.
    boundary : (K, 2) int, optional
        Boundary segments with the domain on their left. When given, each must be a side of a triangle
        lying on its left, and the sides without a neighbour must be exactly these segments (so no node was
        inserted on the boundary).
    delaunay : bool
        Also require every interior side that is not a boundary or constrained segment to be locally
        Delaunay: ``incircle(a, b, c, d) <= 0`` for triangle ``abc`` and the opposite node ``d`` across it.
    constrained : (S, 2) int, optional
        Further segments exempt from the Delaunay test (in either direction).
    area : float, optional
        Expected total area (relative tolerance ``rtol``).
    n_holes : int, optional
        Expected number of holes: the Euler characteristic ``V - E + F`` must be ``1 - n_holes``.

    Checked in this order: shapes, dtypes and index ranges; strict counter-clockwise orientation (exact
    ``orient2d``); edge multiplicity (no directed edge twice, no edge in more than two triangles); NEXT
    symmetry; a side has neighbour -1 exactly when no other triangle shares it; the boundary segments;
    no unused node; Euler characteristic; area; local Delaunay property (exact ``incircle``).
    """
    # --- shapes, dtypes, ranges ---------------------------------------------------------------------------
    p = np.asarray(points)
    if p.ndim != 2 or p.shape[1] != 2:
        _fail(f"points has shape {p.shape}, expected (n, 2)")
    if p.dtype.kind != "f":
        _fail(f"points has dtype {p.dtype}, expected a floating dtype")
    p = np.ascontiguousarray(p, dtype=np.float64)
    finite = np.isfinite(p).all(axis=1)
    if not finite.all():
        _fail(f"point {int(np.argmin(finite))} is not finite: {p[np.argmin(finite)].tolist()}")
    n = p.shape[0]
    t = _as_index_array("triangles", triangles, 3)
    nb = _as_index_array("neighbors", neighbors, 3)
    m = t.shape[0]
    if nb.shape[0] != m:
        _fail(f"neighbors has {nb.shape[0]} rows but there are {m} triangles")
    bad = np.flatnonzero(((t < 0) | (t >= n)).any(axis=1))
    if bad.size:
        j = int(bad[0])
        _fail(f"triangle {j} has a node index out of range [0, {n}): {t[j].tolist()}")
    bad = np.flatnonzero(((nb < -1) | (nb >= m)).any(axis=1))
    if bad.size:
        j = int(bad[0])
        _fail(f"triangle {j} has a neighbour index out of range [-1, {m}): {nb[j].tolist()}")
    seg = None
    if boundary is not None:
        seg = _as_index_array("boundary", boundary, 2)
        bad = np.flatnonzero(((seg < 0) | (seg >= n)).any(axis=1))
        if bad.size:
            k = int(bad[0])
            _fail(f"boundary segment {k} has a node index out of range [0, {n}): {seg[k].tolist()}")
        bad = np.flatnonzero(seg[:, 0] == seg[:, 1])
        if bad.size:
            k = int(bad[0])
            _fail(f"boundary segment {k} joins node {seg[k, 0]} to itself")
    con = None
    if constrained is not None:
        con = _as_index_array("constrained", constrained, 2)
        bad = np.flatnonzero(((con < 0) | (con >= n)).any(axis=1))
        if bad.size:
            k = int(bad[0])
            _fail(f"constrained segment {k} has a node index out of range [0, {n}): {con[k].tolist()}")

    # --- orientation (exact) ------------------------------------------------------------------------------
    if m:
        sign = _orient_signs(p, t)
        bad = np.flatnonzero(sign <= 0)
        if bad.size:
            j = int(bad[0])
            how = "collinear (zero area)" if sign[j] == 0 else "clockwise"
            _fail(f"triangle {j} (nodes {t[j].tolist()}) is not counter-clockwise: {how}")

    # --- conformity: edge multiplicity --------------------------------------------------------------------
    sides = _Sides(t, n)
    _check_multiplicity(sides)
    twin = _twins(sides, m)

    # --- NEXT symmetry ------------------------------------------------------------------------------------
    nbf = nb.ravel()
    s_in = np.flatnonzero(nbf >= 0)
    if s_in.size:
        k = nbf[s_in]
        a = sides.start[s_in]
        b = sides.end[s_in]
        tk = t[k]
        match = (tk == b[:, None]) & (tk[:, _NEXT] == a[:, None])
        has = match.any(axis=1)
        if not has.all():
            q = int(np.argmin(has))
            s = int(s_in[q])
            _fail(
                f"NEXT: {_side(s)} (nodes {a[q]}, {b[q]}) has neighbour {k[q]}, "
                f"but triangle {k[q]} (nodes {t[k[q]].tolist()}) has no side ({b[q]}, {a[q]})"
            )
        back = nbf[3 * k + np.argmax(match, axis=1)]
        ok = back == s_in // 3
        if not ok.all():
            q = int(np.argmin(ok))
            s = int(s_in[q])
            mside = int(np.argmax(match[q]))
            _fail(
                f"NEXT not symmetric: {_side(s)} has neighbour {k[q]}, but side {mside} of triangle {k[q]} "
                f"has neighbour {back[q]}"
            )

    # --- conformity: a side has no neighbour exactly when it is unmatched ---------------------------------
    expect = np.where(twin >= 0, twin // 3, -1)
    bad = np.flatnonzero(nbf != expect)
    if bad.size:
        s = int(bad[0])
        if nbf[s] == -1:
            _fail(
                f"{_side(s)} (nodes {sides.start[s]}, {sides.end[s]}) has neighbour -1 but is shared with "
                f"triangle {expect[s]}"
            )
        _fail(
            f"{_side(s)} (nodes {sides.start[s]}, {sides.end[s]}) has neighbour {nbf[s]} but "
            + ("no triangle shares it" if expect[s] < 0 else f"is shared with triangle {expect[s]}")
        )

    # --- boundary segments --------------------------------------------------------------------------------
    hull = np.flatnonzero(twin < 0)  # sides without a neighbour
    if seg is not None:
        _check_boundary(seg, sides, hull, nbf)

    # --- every node used ----------------------------------------------------------------------------------
    used = np.bincount(t.ravel(), minlength=n) > 0
    if not used.all():
        i = int(np.argmin(used))
        _fail(f"node {i} (at {p[i].tolist()}) is used by no triangle (dangling node)")

    # --- Euler characteristic -----------------------------------------------------------------------------
    if n_holes is not None:
        chi = n - sides.n_edges + m
        if chi != 1 - int(n_holes):
            _fail(
                f"Euler characteristic V - E + F = {n} - {sides.n_edges} + {m} = {chi}, expected "
                f"{1 - int(n_holes)} for a domain with {int(n_holes)} hole(s)"
            )

    # --- area ---------------------------------------------------------------------------------------------
    if area is not None:
        pa, pb, pc = p[t[:, 0]], p[t[:, 1]], p[t[:, 2]]
        u = pb - pa
        v = pc - pa
        total = 0.5 * math.fsum(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0])
        if not abs(total - area) <= rtol * abs(area):
            _fail(f"total triangle area {total!r} differs from the expected {area!r} (rtol {rtol:g})")

    # --- local Delaunay property (exact) ------------------------------------------------------------------
    if delaunay and m:
        s1, s2 = sides.pairs()
        # each interior edge once, from its lower side; s1 < s2 from the stable sort
        if seg is not None or con is not None:
            lists = [x for x in (seg, con) if x is not None]
            fixed = np.concatenate(lists)
            fk = np.unique(np.minimum(fixed[:, 0], fixed[:, 1]) * sides.n + np.maximum(fixed[:, 0], fixed[:, 1]))
            free = ~np.isin(sides.ukey[s1], fk, assume_unique=False)
            s1, s2 = s1[free], s2[free]
        if s1.size:
            opp = t.ravel()[3 * (s2 // 3) + (s2 % 3 + 2) % 3]
            tri = s1 // 3
            sgn = _incircle_signs(p, t, np.ascontiguousarray(tri), np.ascontiguousarray(opp))
            bad = np.flatnonzero(sgn > 0)
            if bad.size:
                q = bad[np.argmin(s1[bad])]
                s = int(s1[q])
                _fail(
                    f"not locally Delaunay: {_side(s)} (nodes {sides.start[s]}, {sides.end[s]}): node {opp[q]} "
                    f"of neighbour {s2[q] // 3} lies inside the circumcircle of triangle {s // 3} "
                    f"(nodes {t[s // 3].tolist()})"
                )


def _check_boundary(seg: np.ndarray, sides: _Sides, hull: np.ndarray, nbf: np.ndarray) -> None:
    n = sides.n
    dkey = seg[:, 0] * n + seg[:, 1]
    order = np.argsort(dkey, kind="stable")
    sk = dkey[order]
    dup = np.flatnonzero(sk[1:] == sk[:-1])
    if dup.size:
        q = dup[np.argmin(order[dup + 1])]
        _fail(
            f"boundary segment {order[q + 1]} ({seg[order[q + 1], 0]}, {seg[order[q + 1], 1]}) repeats "
            f"segment {order[q]}"
        )
    # every boundary segment is a side without neighbour, with its triangle on the left
    hkey = np.sort(sides.start[hull] * n + sides.end[hull])
    pos = np.minimum(np.searchsorted(hkey, dkey), max(hkey.size - 1, 0))
    found = (hkey[pos] == dkey) if hkey.size else np.zeros(dkey.shape, dtype=bool)
    if not found.all():
        k = int(np.argmin(found))
        a, b = int(seg[k, 0]), int(seg[k, 1])
        on = sides.find(a, b)
        fwd = [s for s in on if sides.start[s] == a]
        if fwd:
            s = fwd[0]
            _fail(
                f"boundary segment {k} ({a}, {b}) is an interior side: {_side(s)} has neighbour {nbf[s]}"
            )
        if on:
            _fail(
                f"boundary segment {k} ({a}, {b}) has no triangle on its left: triangle {on[0] // 3} "
                "lies on its right (segment reversed?)"
            )
        _fail(f"boundary segment {k} ({a}, {b}) is missing: no triangle has it as a side (split or not recovered)")
    # every side without neighbour is a boundary segment (no node inserted on the boundary)
    hk = sides.start[hull] * n + sides.end[hull]
    pos = np.minimum(np.searchsorted(sk, hk), max(sk.size - 1, 0))
    found = (sk[pos] == hk) if sk.size else np.zeros(hk.shape, dtype=bool)
    if not found.all():
        s = int(hull[np.argmin(found)])
        _fail(
            f"{_side(s)} (nodes {sides.start[s]}, {sides.end[s]}) has no neighbour but is not a boundary segment "
            "(a node inserted on the boundary, or a missing triangle)"
        )
