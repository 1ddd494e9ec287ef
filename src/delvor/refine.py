"""delvor.refine: local remeshing of an existing mesh for a new size field (adaptive analysis).

Nodes are inserted only where the current elements are too large for the new size, by the same insertion
logic (3) and the same location / spacing / shape tests as the mesher; every element outside the
remeshing blocks of the new nodes is kept as it is. Only the new nodes are smoothed. Coarsening is not
done: where the new size is larger than the current elements, the mesh is left unchanged.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .errors import InvalidInput, InvalidSize, KernelFailure, TooManyPoints
from .kernel import status as st
from .kernel.status import RS_INSERTED, RS_TESTED
from .mesh2d import Mesh2D
from .sizing import make_size_field
from .surface import SurfaceMesh
from .triangulate import MAX_POINTS, RELAXATION, SMOOTH_GAMMA_FLOOR, SMOOTH_ITERATIONS

if TYPE_CHECKING:
    from .kernel.state import Workspace

# The compiled kernel (numba) is imported by the functions that call it, on first use.

__all__ = ["refine"]


def refine(mesh, size, *, min_angle: float = 30.0, split_boundary: bool = True, smooth: bool = True,
           gradation: float = 0.5, max_points: int = MAX_POINTS):
    """Refine ``mesh`` (a :class:`Mesh2D` or a :class:`SurfaceMesh`) locally for a new ``size``.

    Parameters
    ----------
    size
        The target edge length: a per-node array on the current mesh (interpolated linearly inside each
        triangle, eq. 6), a per-triangle array (each node takes the smallest value of its triangles; an
        array is read per node when the mesh has as many triangles as nodes), a
        callable ``f(x, y)`` (``f(x, y, z)`` for a SurfaceMesh), or a number.
    gradation
        For arrays and callables (a callable's background grid, or on a SurfaceMesh its values at the
        nodes): the size may grow by at most this much per unit of distance along the mesh
        edges (h_v <= h_u + gradation * |uv|), so a small target next to a large one is reached through a
        graded band of good triangles instead of a jump (0 turns it off).
    split_boundary
        Split boundary segments longer than sqrt(2) times the new size at their midpoints. In a
        SurfaceMesh each new node of a CAD edge is put on the CAD curve (at the arc-length midpoint of its
        segment) and shared by every meshed face on that edge, so the mesh stays conforming (and
        watertight where it was); a segment whose split would invert an element in one of its faces is
        left whole in all of them and reported in ``info["warnings"]``.
    """
    if isinstance(mesh, SurfaceMesh):
        from .cad.refine import refine_surface

        return refine_surface(mesh, size, min_angle=min_angle, split_boundary=split_boundary, smooth=smooth,
                              gradation=gradation, max_points=max_points)
    if not isinstance(mesh, Mesh2D):
        raise InvalidInput(f"refine takes a delvor.Mesh2D or SurfaceMesh, got {type(mesh).__name__}")
    node_size, field = _node_sizes(mesh.points, mesh.triangles, size)
    if field.implicit and gradation > 0:
        node_size = _limit_gradient(mesh.points, mesh.triangles, node_size, gradation)
    elif field.kind == "callable" and gradation > 0:
        field = _graded_grid(field, gradation)
        node_size = field.at(mesh.points)
    check_node_estimate(mesh.points, mesh.triangles, node_size, max_points)
    return _refine_2d(mesh, node_size, field, min_angle=min_angle, split_boundary=split_boundary,
                      smooth=smooth, max_points=max_points)


def check_node_estimate(points, triangles, node_size, max_points: int) -> None:
    """Raise TooManyPoints at once when the new sizes would need more than ``max_points`` nodes: 2 / sqrt(3)
    times the integral of 1 / h^2 over the triangles (h linear in each), before any node is made."""
    from .triangulate import _integral_inverse_square

    h = np.asarray(node_size, dtype=np.float64)
    points = np.asarray(points, dtype=np.float64)
    # h >= min(h) everywhere, so the integral is at most the area over min(h)^2: when that bound fits, the
    # exact integral (a pass over every triangle, 0.25 s at a million) is not needed
    h_min = np.float64(h.min()) if h.size else np.float64(0.0)
    with np.errstate(over="ignore", invalid="ignore", divide="ignore", under="ignore"):
        if h_min * h_min > 0.0 and np.isfinite(h_min * h_min):
            if points.shape[1] == 2:
                extent = points.max(axis=0) - points.min(axis=0)
                area_bound = extent[0] * extent[1]  # the bounding box holds the mesh
            else:
                tri = np.asarray(triangles, dtype=np.int64)
                e1 = points[tri[:, 1]] - points[tri[:, 0]]
                e2 = points[tri[:, 2]] - points[tri[:, 0]]
                area_bound = 0.5 * np.linalg.norm(np.cross(e1, e2), axis=1).sum()
            if 2.0 / math.sqrt(3.0) * area_bound / (h_min * h_min) <= max_points:
                return
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        per_triangle = _integral_inverse_square(points, np.asarray(triangles, dtype=np.int64), h)
        estimate = float(2.0 / math.sqrt(3.0) * np.sum(per_triangle))
    if not estimate <= max_points:
        k = int(np.argmin(h))
        need = ("more than 10^308" if not math.isfinite(estimate)
                else f"about {estimate:,.0f}" if estimate < 1e12 else f"about {estimate:.3g}")
        raise TooManyPoints(f"the new size (down to {float(h[k]):.3g} at node {k}) would need {need} nodes, "
                            f"more than max_points={max_points:,}; use a larger size")


def _node_sizes(points, triangles, size):
    """Per-node target sizes and the kernel's size field for ``size``."""
    if callable(size) or np.ndim(size) == 0:
        if callable(size) and points.shape[1] == 3:
            raise InvalidInput("internal: a 3D size callable is evaluated per face")
        pts2 = points[:, :2]
        lo, hi = pts2.min(axis=0), pts2.max(axis=0)
        field = make_size_field(size, (lo[0], lo[1], hi[0], hi[1]))
        return field.at(pts2), field
    node = _node_array(len(points), triangles, size)
    return node, make_size_field(None, (0, 0, 1, 1))


def _node_array(n: int, triangles, size) -> np.ndarray:
    """A per-node (n,) or per-triangle (m,) size array as per-node sizes (a node takes the smallest of its
    triangles'); read per node when n == m."""
    m = len(triangles)
    arr = np.asarray(size, dtype=np.float64)
    if arr.ndim != 1 or arr.shape[0] not in (n, m):
        raise InvalidSize(f"a size array must have one value per node ({n}) or per triangle ({m}), "
                          f"got shape {arr.shape}")
    bad = ~(np.isfinite(arr) & (arr > 0))
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise InvalidSize(f"size[{k}] = {arr[k]!r}: sizes must be positive finite numbers")
    if arr.shape[0] == n:  # per node (also when the mesh has as many triangles as nodes)
        return arr.copy()
    node = np.full(n, np.inf)
    np.minimum.at(node, np.asarray(triangles).ravel(), np.repeat(arr, 3))
    return node


def _limit_gradient(points, triangles, h, beta):
    """Smallest sizes with h_v <= h_u + beta |uv| along every edge, not above the given ones."""
    e = np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    length = np.linalg.norm(points[e[:, 0]] - points[e[:, 1]], axis=1)
    h = h.copy()
    for _ in range(200):
        cand = h[e[:, 0]] + beta * length
        new = h.copy()
        np.minimum.at(new, e[:, 1], cand)
        if np.array_equal(new, h):
            break
        h = new
    return h


def _graded_grid(field, beta: float):
    """The background grid of a callable size with the same gradation limit (h_v <= h_u + beta |uv|
    between neighbouring grid points, diagonals included)."""
    from dataclasses import replace

    G = field.G.copy()
    dx, dy = float(field.GP[2]), float(field.GP[3])
    dd = math.hypot(dx, dy)
    steps = [((0, 1), dx), ((1, 0), dy), ((1, 1), dd), ((1, -1), dd)]
    ny, nx = G.shape

    def span(n, j):  # destination and source index ranges of a shift by j along an axis of length n
        return slice(max(j, 0), n + min(j, 0)), slice(max(-j, 0), n + min(-j, 0))

    for _ in range(4 * (nx + ny)):
        before = G.copy()
        for (sy, sx), step in steps:
            for sgn in (1, -1):
                (dy_, sy_), (dx_, sx_) = span(ny, sgn * sy), span(nx, sgn * sx)
                np.minimum(G[dy_, dx_], G[sy_, sx_] + beta * step, out=G[dy_, dx_])
        if np.array_equal(G, before):
            break
    return replace(field, G=np.ascontiguousarray(G))


def _workspace(points, triangles, neighbors, node_size, background: bool = True) -> Workspace:
    from .kernel.state import Workspace

    n, m = len(points), len(triangles)
    ws = Workspace(0, n + n // 8 + 1024)  # spare room for the new nodes; it grows when more are needed
    while ws.T.shape[0] < m + m // 8 + 2048:
        ws.grow_triangles()
    ws.n_fixed = n
    ws.P[:n] = points
    ws.T[:m] = triangles
    ws.N[:m] = neighbors
    ws.C[:m] = (neighbors < 0).astype(np.uint8)
    ws.VT[triangles.ravel()] = np.repeat(np.arange(m), 3)
    ws.H[:n] = node_size
    ws.cnt[0], ws.cnt[1], ws.cnt[4] = n, m, m
    if background:  # the mesh being refined is the background of the new spacing (eq. 6)
        ws.set_background(triangles, neighbors, ws.H[: ws.P.shape[0]].copy())
    return ws


def _split_boundary(ws: Workspace, field, segments: np.ndarray, limit: int) -> None:
    """Split every boundary segment longer than sqrt(2) times the size at its midpoint, until none is.
    ``segments``: the boundary segments a -> b (domain on the left); the work is proportional to them."""
    segs = np.asarray(segments, dtype=np.int64).reshape(-1, 2)
    for _ in range(64):
        a, b = segs[:, 0], segs[:, 1]
        mid = 0.5 * (ws.P[a] + ws.P[b])
        length = np.linalg.norm(ws.P[a] - ws.P[b], axis=1)
        h = 0.5 * (ws.H[a] + ws.H[b]) if field.implicit else field.at(mid)
        long = np.flatnonzero(length > math.sqrt(2.0) * h)
        if len(long) == 0:
            return
        if ws.cnt[0] + len(long) > limit:
            raise KernelFailure("boundary splitting would exceed max_points")
        new = np.empty(len(long), dtype=np.int64)
        for r, k in enumerate(long.tolist()):
            status, v = _split_side(ws, int(a[k]), int(b[k]), mid[k, 0], mid[k, 1], h[k])
            if status != st.OK:
                raise KernelFailure(f"splitting boundary segment {int(a[k])}-{int(b[k])} failed (status {status})")
            new[r] = v
        # a -> b becomes a -> v, v -> b
        out = np.insert(segs, long + 1, np.stack([new, b[long]], axis=1), axis=0)
        out[long + np.arange(len(long)), 1] = new
        segs = out


def _split_side(ws: Workspace, a: int, b: int, x: float, y: float, h: float, check_only: bool = False):
    """Split the boundary side a -> b of the workspace at (x, y) (on or near it). Returns (status, node);
    node -2 when the side is not a boundary side of the mesh."""
    from .kernel.adapt import split_boundary_side
    from .kernel.topology import find_edge

    t, i = find_edge(ws.T, ws.N, ws.VT, a, b, 10_000)
    if t < 0 or ws.N[t, i] >= 0:
        return st.INVALID_STATE, -2
    while True:
        status, v, _ = split_boundary_side(ws.P, ws.T, ws.N, ws.C, ws.VT, ws.H, ws.MARK, ws.BLK, ws.CA, ws.CB,
                                           ws.CO, ws.CC, ws.FREE, ws.NEWT, ws.cnt, t, i, x, y, h, check_only)
        if status == st.FULL_POINTS:
            ws.grow_points()
        elif status == st.FULL_TRIANGLES:
            ws.grow_triangles()
        else:
            break
    if status == st.OK and not check_only:
        ws.BGT[v] = ws.BGT[a]
    return status, v


def _refine_2d(mesh: Mesh2D, node_size, field, *, min_angle, split_boundary, smooth, max_points) -> Mesh2D:
    n_old = mesh.n_points
    ws = _workspace(mesh.points, mesh.triangles, mesh.neighbors, node_size, background=field.implicit)
    if split_boundary:
        _split_boundary(ws, field, mesh.boundary, max_points)
    _refine_workspace(ws, field, n_old, _made_for(mesh), min_angle=min_angle, smooth=smooth,
                      max_points=max_points, split_encroached=4 if split_boundary else 0)
    return _mesh_from_workspace(ws, mesh)


def _made_for(mesh: Mesh2D) -> np.ndarray:
    """The size each node of ``mesh`` was made for (+inf where unknown)."""
    h = np.asarray(mesh.node_size, dtype=np.float64)
    if h.shape != (mesh.n_points,):
        return np.full(mesh.n_points, np.inf)
    return np.where(np.isfinite(h) & (h > 0), h, np.inf)


def _refine_workspace(ws: Workspace, field, n_old: int, made_for: np.ndarray, *, min_angle, smooth,
                      max_points, split_encroached: int = 0) -> None:
    """The refinement sweep, the shape repair (with encroached boundary sides split, up to
    ``split_encroached`` rounds) and the smoothing of the new nodes, in place."""
    run = _Refinement(ws, field, n_old, made_for, min_angle, max_points)
    run.sweep()
    for _ in range(split_encroached):
        sides = run.encroached()
        if len(sides) == 0:
            break
        for a, b in sides.tolist():
            mid = 0.5 * (ws.P[a] + ws.P[b])
            status, v = _split_side(ws, a, b, mid[0], mid[1], run.size_at(a, b, mid))
            if status != st.OK and v != -2:
                raise KernelFailure(f"splitting boundary segment {a}-{b} failed (status {status})")
        run.repair()
    if smooth:
        run.smooth()


class _Refinement:
    """The phases of refining one workspace: the sweep for the new size, the shape repair of the new
    elements, the encroached boundary sides (Ruppert's rule: a bad element whose circumcentre lies beyond
    its boundary side cannot be repaired inside, the side is split instead), the smoothing."""

    def __init__(self, ws: Workspace, field, n_old: int, made_for: np.ndarray, min_angle: float,
                 max_points: int):
        self.ws, self.field, self.n_old, self.max_points = ws, field, n_old, max_points
        self.h_old = np.full(ws.P.shape[0], np.inf)
        self.h_old[:n_old] = made_for
        self.min_angle = min_angle
        self.sin2 = math.sin(math.radians(min_angle)) ** 2
        self.params = np.array([1.0, 0.0, 5, max_points, ws.T.shape[0] + 16, 2**-0.5, 2, 0.5, 0.0])

    def _queue(self, sizes: bool) -> int:
        from .kernel.adapt import refine_candidates

        ws = self.ws
        if self.h_old.shape[0] < ws.P.shape[0]:
            self.h_old = np.concatenate([self.h_old, np.full(ws.P.shape[0] - self.h_old.shape[0], np.inf)])
        ws.INQ[:] = 0
        return int(refine_candidates(ws.P, ws.T, ws.H, self.h_old, int(ws.cnt[1]), self.n_old, self.field.G,
                                     self.field.GP, ws.Q, ws.INQ, ws.qs, sizes))

    def sweep(self) -> None:
        """Elements too large for the new size (and those touching new nodes), then the shape repair."""
        from .triangulate import _run_refine

        self._queue(True)
        self.params[1], self.params[8] = 0.0, 0.0
        _run_refine(self.ws, self.field, self.params, self.max_points, self.max_points)
        self.repair()

    def repair(self) -> None:
        """The shape repair sweep over the elements touching a new node."""
        from .triangulate import _run_refine

        self._queue(False)
        self.params[1], self.params[8] = self.sin2, 1.0
        _run_refine(self.ws, self.field, self.params, self.max_points, self.max_points)

    def size_at(self, a: int, b: int, mid: np.ndarray) -> float:
        ws = self.ws
        return 0.5 * (ws.H[a] + ws.H[b]) if self.field.implicit else float(self.field.at(mid[None])[0])

    def encroached(self) -> np.ndarray:
        count = self._queue(False)
        ws = self.ws
        ws.INQ[ws.Q[:count]] = 0
        ws.qs[:] = 0
        return _encroached_sides(ws, self.field, ws.Q[:count].copy(), self.sin2)

    def smooth(self) -> None:
        """Eqs. (9)-(10) over the new nodes, each pass followed by Delaunay flips around the moved ones, then
        the repair sweep over those of them around triangles still badly shaped."""
        from .kernel.smooth import cache_star_shapes, smooth_pass
        from .triangulate import _EVERY_NODE, _lawson_around_moves, _repair_sweep

        ws, n_old = self.ws, self.n_old
        if ws.cnt[0] <= n_old:
            return
        ring = np.empty(256, dtype=np.int64)
        TG = np.zeros(ws.T.shape[0])
        TS = np.zeros(ws.T.shape[0])
        scratch = np.empty((8, 256))
        for _ in range(SMOOTH_ITERATIONS):
            cache_star_shapes(ws.P, ws.T, ws.N, ws.VT, n_old, int(ws.cnt[0]), ring, 256, TG, TS)
            _, moved, _, n_stack = smooth_pass(ws.P, ws.T, ws.N, ws.VT, n_old, int(ws.cnt[0]), _EVERY_NODE, -1,
                                               RELAXATION, self.sin2, SMOOTH_GAMMA_FLOOR, ring, 256, ws.STK, TG, TS,
                                               scratch)
            _lawson_around_moves(ws, n_stack)
            if moved == 0:
                return
        # the repair sweep reads the shapes of the triangles around the new nodes only (the others' corners
        # are old nodes, which it leaves where they are)
        cache_star_shapes(ws.P, ws.T, ws.N, ws.VT, n_old, int(ws.cnt[0]), ring, 256, TG, TS)
        _repair_sweep(ws, n_old, int(ws.cnt[0]), RELAXATION, self.sin2, self.min_angle, TG, TS, ring, scratch)


def _encroached_sides(ws: Workspace, field, elems: np.ndarray, sin2: float) -> np.ndarray:
    """Boundary sides (a, b) of the bad elements among ``elems`` whose angle opposite the side is obtuse
    (their circumcentre lies outside, beyond the side), when the side is longer than half the size there."""
    out = []
    for i in range(3):
        on_bnd = elems[ws.N[elems, i] < 0]
        if len(on_bnd) == 0:
            continue
        a, b, c = ws.T[on_bnd, i], ws.T[on_bnd, (i + 1) % 3], ws.T[on_bnd, (i + 2) % 3]
        pa, pb, pc = ws.P[a], ws.P[b], ws.P[c]
        ab, ac, bc = pb - pa, pc - pa, pc - pb
        l_ab = np.einsum("ij,ij->i", ab, ab)
        l_ac = np.einsum("ij,ij->i", ac, ac)
        l_bc = np.einsum("ij,ij->i", bc, bc)
        cross = ab[:, 0] * ac[:, 1] - ab[:, 1] * ac[:, 0]
        # sin^2 of the smallest angle: 4 A^2 / (product of the two sides at its corner)
        smallest = np.minimum(np.minimum(cross**2 / (l_ab * l_ac), cross**2 / (l_ab * l_bc)), cross**2 / (l_ac * l_bc))
        obtuse = l_ab > l_ac + l_bc  # the angle at c, opposite a -> b
        mid = 0.5 * (pa + pb)
        h = 0.5 * (ws.H[a] + ws.H[b]) if field.implicit else field.at(mid)
        pick = (smallest < sin2) & obtuse & (l_ab > 0.25 * h * h)
        out.append(np.stack([a[pick], b[pick]], axis=1))
    if not out:
        return np.empty((0, 2), dtype=np.int64)
    sides = np.concatenate(out)
    return np.unique(sides, axis=0) if len(sides) else sides


def _mesh_from_workspace(ws: Workspace, mesh: Mesh2D) -> Mesh2D:
    from .kernel.topology import compact_elements

    n = int(ws.cnt[0])
    tri, nbr = compact_elements(ws.T, ws.N, int(ws.cnt[1]), n, 0)
    # boundary segments in the input order, each original segment followed along its new pieces
    sides = np.argwhere(nbr < 0)
    a = tri[sides[:, 0], sides[:, 1]]
    b = tri[sides[:, 0], (sides[:, 1] + 1) % 3]
    succ = np.full(n, -1, dtype=np.int64)
    succ[a] = b
    seg, loop = [], []
    for (p, q), lp in zip(mesh.boundary.tolist(), mesh.boundary_loop.tolist()):
        v = p
        for _ in range(n):
            w = int(succ[v])
            if w < 0:
                raise KernelFailure(f"boundary segment {p}-{q} was lost during refinement")
            seg.append((v, w))
            loop.append(lp)
            v = w
            if v == q:
                break
    info = dict(mesh.info)
    info.update(refined_from=mesh.n_points, new_nodes=n - mesh.n_points, tested=int(ws.RS[RS_TESTED]),
                inserted=int(ws.RS[RS_INSERTED]))
    # an old node is made for the smaller of its old size and the new one (there is no coarsening)
    node_size = ws.H[:n].copy()
    node_size[: mesh.n_points] = np.minimum(node_size[: mesh.n_points], _made_for(mesh))
    return Mesh2D(points=ws.P[:n].copy(), triangles=tri, neighbors=nbr, boundary=np.array(seg, dtype=np.int64),
                  boundary_loop=np.array(loop, dtype=np.int64), n_boundary_nodes=mesh.n_boundary_nodes,
                  node_size=node_size, info=info)
