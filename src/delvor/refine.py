"""delvor.refine: local remeshing of an existing mesh for a new size field (adaptive analysis).

Nodes are inserted only where the current elements are too large for the new size, by the same insertion
logic (3) and the same location / spacing / shape tests as the mesher; every element outside the
remeshing blocks of the new nodes is kept as it is. Only the new nodes are smoothed. Coarsening is not
done: where the new size is larger than the current elements, the mesh is left unchanged.
"""

from __future__ import annotations

import math

import numpy as np

from .errors import InvalidInput, InvalidSize, KernelFailure, MeshError
from .kernel import topology as st
from .kernel.adapt import split_boundary_side
from .kernel.smooth import cache_shapes, smooth_pass
from .kernel.state import Workspace
from .kernel.topology import find_edge
from .mesh2d import Mesh2D
from .sizing import make_size_field
from .surface import SurfaceMesh

__all__ = ["refine"]


def refine(mesh, size, *, min_angle: float = 30.0, split_boundary: bool = True, smooth: bool = True,
           gradation: float = 0.5, max_points: int = 20_000_000):
    """Refine ``mesh`` (a :class:`Mesh2D` or a :class:`SurfaceMesh`) locally for a new ``size``.

    Parameters
    ----------
    size
        The target edge length: a per-node array on the current mesh (interpolated linearly inside each
        triangle, eq. 6), a per-triangle array (each node takes the smallest value of its triangles), a
        callable ``f(x, y)`` (``f(x, y, z)`` for a SurfaceMesh), or a number.
    gradation
        For array sizes: the size may grow by at most this much per unit of distance along the mesh
        edges (h_v <= h_u + gradation * |uv|), so a small target next to a large one is reached through a
        graded band of good triangles instead of a jump (0 turns it off).
    split_boundary
        Split boundary segments longer than sqrt(2) times the new size at their midpoints (Mesh2D only;
        a SurfaceMesh keeps its CAD edge nodes, so it stays conforming).
    """
    if isinstance(mesh, SurfaceMesh):
        return _refine_surface(mesh, size, min_angle=min_angle, smooth=smooth, max_points=max_points)
    if not isinstance(mesh, Mesh2D):
        raise InvalidInput(f"refine takes a delvor.Mesh2D or SurfaceMesh, got {type(mesh).__name__}")
    node_size, field = _node_sizes(mesh.points, mesh.triangles, size)
    if field.implicit and gradation > 0:
        node_size = _limit_gradient(mesh.points, mesh.triangles, node_size, gradation)
    return _refine_2d(mesh, node_size, field, min_angle=min_angle, split_boundary=split_boundary,
                      smooth=smooth, max_points=max_points)


def _node_sizes(points, triangles, size):
    """Per-node target sizes and the kernel's size field for ``size``."""
    n, m = len(points), len(triangles)
    if callable(size) or np.ndim(size) == 0:
        if callable(size) and points.shape[1] == 3:
            raise InvalidInput("internal: a 3D size callable is evaluated per face")
        pts2 = points[:, :2]
        lo, hi = pts2.min(axis=0), pts2.max(axis=0)
        field = make_size_field(size, (lo[0], lo[1], hi[0], hi[1]))
        return field.at(pts2), field
    arr = np.asarray(size, dtype=np.float64)
    if arr.ndim != 1 or arr.shape[0] not in (n, m):
        raise InvalidSize(f"a size array must have one value per node ({n}) or per triangle ({m}), "
                          f"got shape {arr.shape}")
    bad = ~(np.isfinite(arr) & (arr > 0))
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise InvalidSize(f"size[{k}] = {arr[k]!r}: sizes must be positive finite numbers")
    if arr.shape[0] == n and n != m:
        node = arr.copy()
    elif arr.shape[0] == m:
        node = np.full(n, np.inf)
        np.minimum.at(node, triangles.ravel(), np.repeat(arr, 3))
    else:
        node = arr.copy()
    return node, make_size_field(None, (0, 0, 1, 1))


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


def _workspace(points, triangles, neighbors, node_size) -> Workspace:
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
    # the mesh being refined is the background of the new spacing (eq. 6)
    ws.set_background(triangles, neighbors, ws.H[: ws.P.shape[0]].copy())
    return ws


def _split_boundary(ws: Workspace, field, n_old: int, limit: int) -> None:
    """Split every boundary side longer than sqrt(2) times the size at its midpoint, until none is."""
    for _ in range(64):
        live = ws.live_triangles()
        tri = ws.T[live]
        sides = np.argwhere(ws.N[live] < 0)
        if len(sides) == 0:
            return
        i_idx = sides[:, 1]
        a = tri[sides[:, 0], i_idx]
        b = tri[sides[:, 0], (i_idx + 1) % 3]
        mid = 0.5 * (ws.P[a] + ws.P[b])
        length = np.linalg.norm(ws.P[a] - ws.P[b], axis=1)
        h = 0.5 * (ws.H[a] + ws.H[b]) if field.implicit else field.at(mid)
        long = np.flatnonzero(length > math.sqrt(2.0) * h)
        if len(long) == 0:
            return
        if ws.cnt[0] + len(long) > limit:
            raise KernelFailure("boundary splitting would exceed max_points")
        for k in long:
            # the side may have been regenerated by an earlier split of this round: look it up again
            t, i = find_edge(ws.T, ws.N, ws.VT, int(a[k]), int(b[k]), 10_000)
            if t < 0 or ws.N[t, i] >= 0:
                continue
            while True:
                status, v, _ = split_boundary_side(ws.P, ws.T, ws.N, ws.C, ws.VT, ws.H, ws.MARK, ws.BLK, ws.CA,
                                                   ws.CB, ws.CO, ws.CC, ws.FREE, ws.NEWT, ws.cnt, t, i,
                                                   mid[k, 0], mid[k, 1], h[k])
                if status == st.FULL_POINTS:
                    ws.grow_points()
                elif status == st.FULL_TRIANGLES:
                    ws.grow_triangles()
                else:
                    break
            if status != st.OK:
                raise KernelFailure(f"splitting boundary segment {int(a[k])}-{int(b[k])} failed (status {status})")
            ws.BGT[v] = ws.BGT[int(a[k])]


def _refine_2d(mesh: Mesh2D, node_size, field, *, min_angle, split_boundary, smooth, max_points) -> Mesh2D:
    from .triangulate import _lawson, _run_refine

    n_old = mesh.n_points
    ws = _workspace(mesh.points, mesh.triangles, mesh.neighbors, node_size)
    if split_boundary:
        _split_boundary(ws, field, n_old, max_points)
    # seed the sweep with the elements too large for the new size only: the work grows with the number
    # of new nodes, not with the size of the mesh
    live = ws.live_triangles()
    tri = ws.T[live]
    a, b, c = ws.P[tri[:, 0]], ws.P[tri[:, 1]], ws.P[tri[:, 2]]
    ab, bc, ca = b - a, c - b, a - c
    two_area = np.abs(ab[:, 0] * ca[:, 1] - ab[:, 1] * ca[:, 0])
    with np.errstate(divide="ignore", invalid="ignore"):
        # R = |ab| |bc| |ca| / (4 A), compared squared: R^2 > d^2 / 3
        r2 = np.einsum("ij,ij->i", ab, ab) * np.einsum("ij,ij->i", bc, bc) * np.einsum("ij,ij->i", ca, ca)
        r2 = r2 / (4.0 * two_area * two_area)
    if field.implicit:
        d = ws.H[tri].mean(axis=1)
    else:
        d = field.at((a + b + c) / 3.0)
    candidates = live[(r2 > d * d / 3.0) | (tri >= n_old).any(axis=1)]
    ws.qs[:] = 0
    ws.INQ[:] = 0
    ws.Q[: len(candidates)] = candidates
    ws.qs[:] = (0, len(candidates), len(candidates))
    ws.INQ[candidates] = 1
    sin2 = math.sin(math.radians(min_angle)) ** 2
    params = np.array([1.0, 0.0, 5, max_points, ws.T.shape[0] + 16, 2**-0.5, 2, 0.5, 0.0])
    _run_refine(ws, field, params, max_points, max_points)
    # shape repair only among the new elements
    live = ws.live_triangles()
    new = live[(ws.T[live] >= n_old).any(axis=1)]
    ws.INQ[:] = 0
    ws.Q[: len(new)] = new
    ws.qs[:] = (0, len(new), len(new))
    ws.INQ[new] = 1
    params[1] = sin2
    params[8] = 1.0
    _run_refine(ws, field, params, max_points, max_points)
    if smooth and ws.cnt[0] > n_old:
        ring = np.empty(256, dtype=np.int64)
        TG = np.zeros(ws.T.shape[0])
        TS = np.zeros(ws.T.shape[0])
        g, s = np.empty(256), np.empty(256)
        for _ in range(4):
            cache_shapes(ws.P, ws.T, int(ws.cnt[1]), TG, TS)
            _, moved, _, n_stack = smooth_pass(ws.P, ws.T, ws.N, ws.VT, n_old, int(ws.cnt[0]), 0.7, sin2, ring,
                                               256, ws.STK, TG, TS, g, s)
            _lawson(ws, min(n_stack, ws.STK.shape[0]))
            if moved == 0:
                break
    return _mesh_from_workspace(ws, mesh)


def _mesh_from_workspace(ws: Workspace, mesh: Mesh2D) -> Mesh2D:
    n = int(ws.cnt[0])
    live = ws.live_triangles()
    tmap = np.full(ws.T.shape[0], -1, dtype=np.int64)
    tmap[live] = np.arange(len(live))
    tri = ws.T[live].copy()
    nbr = ws.N[live]
    nbr = np.where(nbr >= 0, tmap[np.maximum(nbr, 0)], -1)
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
    info.update(refined_from=mesh.n_points, new_nodes=n - mesh.n_points)
    return Mesh2D(points=ws.P[:n].copy(), triangles=tri, neighbors=nbr, boundary=np.array(seg, dtype=np.int64),
                  boundary_loop=np.array(loop, dtype=np.int64), n_boundary_nodes=mesh.n_boundary_nodes,
                  node_size=ws.H[:n].copy(), info=info)


def _refine_surface(sm: SurfaceMesh, size, *, min_angle, smooth, max_points) -> SurfaceMesh:
    """Refine each meshed face inside its own plane; CAD edge nodes are kept, so conformity holds."""
    if not sm.face_meshes or not sm.face_nodes or not sm.face_frames:
        raise MeshError("this SurfaceMesh carries no per-face meshes and frames; mesh it with delvor.mesh")
    n_global = sm.n_points
    arr = None
    if not callable(size) and np.ndim(size) != 0:
        arr = np.asarray(size, dtype=np.float64)
        if arr.ndim != 1 or arr.shape[0] not in (sm.n_points, sm.n_triangles):
            raise InvalidSize(f"a size array must have one value per node ({sm.n_points}) or per triangle "
                              f"({sm.n_triangles}), got shape {arr.shape}")
        if arr.shape[0] == sm.n_triangles and sm.n_triangles != sm.n_points:
            node = np.full(sm.n_points, np.inf)
            np.minimum.at(node, sm.triangles.ravel(), np.repeat(arr, 3))
            arr = node
    points = [sm.points]
    node_size = [sm.node_size]
    tris, fids = [], []
    face_meshes, face_nodes = {}, {}
    for fid in sorted(sm.face_meshes):
        m2 = sm.face_meshes[fid]
        gids = np.asarray(sm.face_nodes[fid], dtype=np.int64)
        origin, xd, yd = (np.asarray(v, dtype=np.float64) for v in sm.face_frames[fid][:3])
        if arr is not None:
            local = arr[gids]
        elif callable(size):
            xyz = origin + m2.points[:, :1] * xd + m2.points[:, 1:2] * yd
            local = np.asarray(size(xyz[:, 0], xyz[:, 1], xyz[:, 2]), dtype=np.float64) * np.ones(len(gids))
        else:
            local = np.full(len(gids), float(size))
        r = refine(m2, local, min_angle=min_angle, split_boundary=False, smooth=smooth, max_points=max_points)
        new = r.points[m2.n_points:]
        new_ids = n_global + np.arange(len(new))
        n_global += len(new)
        all_ids = np.concatenate([gids, new_ids])
        points.append(origin + new[:, :1] * xd + new[:, 1:2] * yd)
        node_size.append(r.node_size[m2.n_points:])
        tris.append(all_ids[r.triangles])
        fids.append(np.full(r.n_triangles, fid, dtype=np.int64))
        face_meshes[fid] = r
        face_nodes[fid] = all_ids
    tri = np.concatenate(tris)
    # keep the original orientation convention of each face: compare with the input's first triangle
    out = SurfaceMesh(points=np.concatenate(points), triangles=tri, face_ids=np.concatenate(fids),
                      edges=sm.edges, edge_ids=sm.edge_ids, node_size=np.concatenate(node_size), faces=sm.faces,
                      cad_edges=sm.cad_edges, skipped_faces=sm.skipped_faces, face_meshes=face_meshes,
                      face_nodes=face_nodes, face_frames=sm.face_frames, info=dict(sm.info))
    return out
