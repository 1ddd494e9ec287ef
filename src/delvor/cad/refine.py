"""delvor.refine for a CAD surface mesh: CAD edges split on their true curves, then each face in its plane.

Each segment of a CAD edge that is too long for the new size gets a node at the arc-length midpoint of
its two nodes on the OCCT curve of the edge, inserted by the open-chain split (``kernel.adapt``) in every
meshed face of the edge, or in none when one of them would get an inverted element; then every face is
refined as a :class:`delvor.Mesh2D` is (``delvor.refine``). Face and edge tags carry over and the faces
keep sharing their edge nodes.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InvalidSize, KernelFailure, MeshError
from ..kernel import topology as st
from ..kernel.topology import find_edge
from ..refine import (
    _limit_gradient,
    _made_for,
    _mesh_from_workspace,
    _node_array,
    _node_sizes,
    _Refinement,
    _split_side,
    _workspace,
    check_node_estimate,
)
from ..surface import SurfaceMesh

__all__ = ["refine_surface"]


def refine_surface(sm: SurfaceMesh, size, *, min_angle, split_boundary, smooth, gradation,
                   max_points) -> SurfaceMesh:
    """Refine a CAD surface mesh: CAD edges first, on their true curves and shared by their faces, then
    each face inside its own plane. Face and edge tags carry over; the mesh stays conforming."""
    if not sm.face_meshes or not sm.face_nodes or not sm.face_frames:
        raise MeshError("this SurfaceMesh carries no per-face meshes and frames; mesh it with delvor.mesh")
    global_h = _surface_node_sizes(sm, size)
    if gradation > 0:  # across faces too: the triangles of all faces share the edge nodes
        global_h = _limit_gradient(np.asarray(sm.points), np.asarray(sm.triangles), global_h, gradation)
    check_node_estimate(sm.points, sm.triangles, global_h, max_points)
    faces = {}
    for fid in sorted(sm.face_meshes):
        m2 = sm.face_meshes[fid]
        gids = np.asarray(sm.face_nodes[fid], dtype=np.int64)
        node_size, field = _node_sizes(m2.points, m2.triangles, global_h[gids])
        faces[fid] = _FaceState(m2, gids, sm.face_frames[fid], field,
                                _workspace(m2.points, m2.triangles, m2.neighbors, node_size))
    points = [np.asarray(sm.points)]
    sizes = [np.minimum(np.asarray(sm.node_size), global_h) if sm.node_size.shape == global_h.shape else global_h]
    info = dict(sm.info)
    edge_nodes = dict(info.get("edge_nodes", {}))
    warnings = list(info.get("warnings", []))
    splitter = _EdgeSplitter(sm, faces, global_h, max_points) if split_boundary and edge_nodes else None
    if splitter is not None:
        splitter.run()
    runs = {fid: _Refinement(fs.ws, fs.field, fs.mesh.n_points, _made_for(fs.mesh), min_angle, max_points)
            for fid, fs in faces.items()}
    for run in runs.values():
        run.sweep()
    if smooth:
        for run in runs.values():
            run.smooth()
    n_global = sm.n_points
    if splitter is not None:
        edge_nodes, edge_s, new_pts, new_h, unsplit = splitter.result()
        points.append(new_pts)
        sizes.append(new_h)
        n_global += len(new_pts)
        info["edge_nodes"], info["edge_s"] = edge_nodes, edge_s
        if unsplit:
            warnings.append(f"refine: {len(unsplit)} CAD edges keep segments longer than the new size asks "
                            f"(no valid split on the curve): edges {sorted(unsplit)[:10]}")
    tris, fids = [], []
    face_meshes, face_nodes = {}, {}
    for fid, fs in faces.items():
        r = _mesh_from_workspace(fs.ws, fs.mesh)
        l2g = np.full(r.n_points, -1, dtype=np.int64)
        l2g[: fs.mesh.n_points] = fs.gids
        for k, g in fs.global_of.items():
            l2g[k] = g
        inner = np.flatnonzero(l2g < 0)
        l2g[inner] = n_global + np.arange(len(inner))
        n_global += len(inner)
        origin, xd, yd = (np.asarray(v, dtype=np.float64) for v in fs.frame[:3])
        points.append(origin + r.points[inner, :1] * xd + r.points[inner, 1:2] * yd)
        sizes.append(r.node_size[inner])
        tris.append(l2g[r.triangles])
        fids.append(np.full(r.n_triangles, fid, dtype=np.int64))
        face_meshes[fid] = r
        face_nodes[fid] = l2g
    seg = [np.stack([v[:-1], v[1:]], axis=1) for _, v in sorted(edge_nodes.items())]
    eid = [np.full(len(v) - 1, e, dtype=np.int64) for e, v in sorted(edge_nodes.items())]
    edges = np.concatenate(seg).astype(np.int64) if seg else np.asarray(sm.edges)
    edge_ids = np.concatenate(eid) if eid else np.asarray(sm.edge_ids)
    info.update(warnings=warnings, refined_from=sm.n_points, new_nodes=n_global - sm.n_points)
    return SurfaceMesh(points=np.concatenate(points), triangles=np.concatenate(tris),
                       face_ids=np.concatenate(fids), edges=edges, edge_ids=edge_ids,
                       node_size=np.concatenate(sizes), faces=sm.faces, cad_edges=sm.cad_edges,
                       skipped_faces=sm.skipped_faces, face_meshes=face_meshes, face_nodes=face_nodes,
                       face_frames=sm.face_frames, info=info)


def _surface_node_sizes(sm: SurfaceMesh, size) -> np.ndarray:
    """Per-node target sizes of a SurfaceMesh for ``size`` (a callable is evaluated at the nodes)."""
    if callable(size):
        xyz = np.asarray(sm.points)
        try:
            h = np.asarray(size(xyz[:, 0], xyz[:, 1], xyz[:, 2]), dtype=np.float64) * np.ones(len(xyz))
        except Exception as exc:  # the user's function failed: say so, keep the cause
            raise InvalidSize(f"the size callable raised {type(exc).__name__}: {exc}") from exc
        bad = ~(np.isfinite(h) & (h > 0))
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            raise InvalidSize(f"size{tuple(xyz[k])} = {h[k]!r}: sizes must be positive finite numbers")
        return h
    if np.ndim(size) == 0:
        h = float(size)
        if not (math.isfinite(h) and h > 0):
            raise InvalidSize(f"size = {size!r}: sizes must be positive finite numbers")
        return np.full(sm.n_points, h)
    return _node_array(sm.n_points, sm.triangles, size)


class _FaceState:
    """One face being refined: its mesh, global ids, frame, size field, workspace, and the two ways between
    global and local ids of the nodes on its CAD edges (the boundary nodes, old and new)."""

    def __init__(self, mesh, gids, frame, field, ws):
        self.mesh, self.gids, self.frame, self.field, self.ws = mesh, gids, frame, field, ws
        nb = mesh.n_boundary_nodes
        self.local = {int(g): k for k, g in enumerate(gids[:nb])}  # CAD edge nodes are the boundary nodes
        self.global_of: dict[int, int] = {}  # local id -> global id of the nodes put on CAD edges

    def to_2d(self, p):
        origin, xd, yd = (np.asarray(v, dtype=np.float64) for v in self.frame[:3])
        d = np.asarray(p, dtype=np.float64) - origin
        return float(d @ xd), float(d @ yd)

    def side(self, a: int, b: int):
        """The boundary side joining global nodes a and b in this face, as local (p, q), or None."""
        p, q = self.local.get(a), self.local.get(b)
        if p is None or q is None:
            return None
        found = []
        for u, v in ((p, q), (q, p)):
            t, i = find_edge(self.ws.T, self.ws.N, self.ws.VT, u, v, 10_000)
            if t >= 0 and self.ws.N[t, i] < 0:
                found.append((u, v))
        # both directions: the edge bounds this face on both sides (a slit); it is left as it is
        return found[0] if len(found) == 1 else None


class _EdgeSplitter:
    """Split the segments of CAD edges that are too long for the new size: each new node at the arc-length
    midpoint of its segment on the CAD curve, inserted in every meshed face of the edge (or in none)."""

    def __init__(self, sm: SurfaceMesh, faces: dict, node_h: np.ndarray, max_points: int):
        self.sm, self.faces, self.h = sm, faces, node_h
        self.max_points = max_points
        info = sm.info
        self.edge_nodes = {e: [int(x) for x in v] for e, v in info.get("edge_nodes", {}).items()}
        s_known = info.get("edge_s", {})
        self.edge_s = {e: [float(x) for x in s_known[e]] for e in self.edge_nodes if e in s_known}
        self.edge_faces = {e: [f for f in info.get("edge_faces", {}).get(e, []) if f in faces]
                           for e in self.edge_nodes}
        self.points = np.asarray(sm.points)
        self.new_pts: list[np.ndarray] = []
        self.new_h: list[float] = []
        self.curves: dict = {}
        self.stuck: set[tuple[int, int]] = set()  # segments whose split would invert an element
        self.unsplit: set[int] = set()  # edges with a segment too long that could not be split

    def _xyz(self, g: int) -> np.ndarray:
        n = len(self.points)
        return self.points[g] if g < n else self.new_pts[g - n]

    def _size(self, g: int) -> float:
        n = len(self.points)
        return float(self.h[g]) if g < n else self.new_h[g - n]

    def _curve(self, e: int):
        if e not in self.curves:
            from . import occ

            edge = self.sm.cad_edges.get(e)
            curve = None if edge is None else occ.Curve(getattr(edge, "wrapped", edge))
            self.curves[e] = curve
        return self.curves[e]

    def _point_at(self, e: int, s: float, a: int, b: int, sa: float, sb: float) -> np.ndarray:
        """The point of edge ``e`` at arc length ``s`` (between nodes a and b)."""
        curve = self._curve(e)
        if curve is None:
            raise MeshError(f"edge {e}: its CAD edge is not known, so its new nodes cannot be put on the curve")
        if curve.kind == "line":
            w = (s - sa) / (sb - sa)
            return (1.0 - w) * self._xyz(a) + w * self._xyz(b)
        u = curve.parameter_at_length(s, curve.u0)
        return curve.points(np.array([u]))[0]

    def run(self) -> None:
        """Split until no segment of a meshed face's CAD edge is longer than sqrt(2) times its size."""
        for _ in range(64):
            changed = False
            for e in sorted(self.edge_nodes):
                faces = self.edge_faces.get(e)
                if not faces or e not in self.edge_s:
                    continue
                changed |= self._split_edge(e, faces, self.stuck, self.unsplit)
            if not changed:
                break

    def result(self):
        """(edge id -> node ids, edge id -> arc lengths, new points (k, 3), their sizes, edges left unsplit)."""
        new_pts = np.array(self.new_pts, dtype=np.float64).reshape(-1, 3)
        edge_nodes = {e: np.asarray(v, dtype=np.int64) for e, v in self.edge_nodes.items()}
        edge_s = {e: np.asarray(v, dtype=np.float64) for e, v in self.edge_s.items()}
        return edge_nodes, edge_s, new_pts, np.asarray(self.new_h, dtype=np.float64), self.unsplit

    def _split_edge(self, e: int, faces: list, stuck: set, unsplit: set) -> bool:
        """One pass along edge ``e``: split its segments that are too long."""
        nodes, s = self.edge_nodes[e], self.edge_s[e]
        out_n, out_s = [nodes[0]], [s[0]]
        changed = False
        for k in range(len(nodes) - 1):
            a, b = nodes[k], nodes[k + 1]
            length = float(np.linalg.norm(self._xyz(b) - self._xyz(a)))
            h = 0.5 * (self._size(a) + self._size(b))
            if length > math.sqrt(2.0) * h and (a, b) not in stuck:
                sm_ = 0.5 * (s[k] + s[k + 1])
                p = self._point_at(e, sm_, a, b, s[k], s[k + 1])
                g = self._split_segment(a, b, p, h, faces)
                if g >= 0:
                    out_n.append(g)
                    out_s.append(sm_)
                    changed = True
                else:
                    stuck.add((a, b))
                    unsplit.add(e)
            out_n.append(b)
            out_s.append(s[k + 1])
        self.edge_nodes[e], self.edge_s[e] = out_n, out_s
        return changed

    def _split_segment(self, a: int, b: int, p: np.ndarray, h: float, faces: list) -> int:
        """Insert the node p on the segment a-b in every face, or in none; its global id, or -1."""
        sides = []
        for f in faces:
            fs = self.faces[f]
            side = fs.side(a, b)
            if side is None:
                return -1
            x, y = fs.to_2d(p)
            status, _ = _split_side(fs.ws, side[0], side[1], x, y, h, check_only=True)
            if status != st.OK:
                return -1
            sides.append((fs, side, x, y))
        g = len(self.points) + len(self.new_pts)
        if g >= self.max_points:
            raise KernelFailure("splitting CAD edges would exceed max_points")
        for fs, (u, v), x, y in sides:
            status, local = _split_side(fs.ws, u, v, x, y, h)
            if status != st.OK:  # pragma: no cover - the check above made the same split
                raise KernelFailure(f"splitting the segment {a}-{b} failed after its check (status {status})")
            fs.local[g] = local
            fs.global_of[local] = g
        self.new_pts.append(np.asarray(p, dtype=np.float64))
        self.new_h.append(h)
        return g
