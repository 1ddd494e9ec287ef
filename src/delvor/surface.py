"""The surface mesh value returned by :func:`delvor.mesh` (planar CAD faces, shared edge nodes)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .mesh2d import MeshConversions, Quality, _readonly, summarize_quality

__all__ = ["SurfaceMesh", "SkippedFace", "LazyShapes"]


class LazyShapes(dict):
    """A dict of CAD objects whose values are wrapped on first use: ``wrap(value)`` (an OCP shape into a
    build123d / CadQuery object, some tens of microseconds each) when a value is first read, once.

    Reading an item (``[]``, ``get``) wraps that item alone; anything that sees every value (``values``,
    ``items``, comparison, copying, pickling, ``repr``) or changes the dict wraps them all first, so the
    dict behaves as one whose values were wrapped from the start.
    """

    def __init__(self, raw: dict, wrap) -> None:
        super().__init__(raw)
        self._wrap = wrap
        self._raw = set(raw)  # keys whose values are not wrapped yet

    def _one(self, key):
        value = dict.__getitem__(self, key)
        if key in self._raw:
            value = self._wrap(value)
            dict.__setitem__(self, key, value)
            self._raw.discard(key)
        return value

    def _all(self) -> None:
        for key in list(self._raw):
            self._one(key)

    def __getitem__(self, key):
        return self._one(key)

    def get(self, key, default=None):
        return self._one(key) if key in self else default

    def __iter__(self):  # defined here so that dict(x) and {**x} go through __getitem__
        return dict.__iter__(self)

    def values(self):
        self._all()
        return dict.values(self)

    def items(self):
        self._all()
        return dict.items(self)

    def __eq__(self, other):
        self._all()
        return dict.__eq__(self, other)

    def __ne__(self, other):
        self._all()
        return dict.__ne__(self, other)

    __hash__ = None

    def __repr__(self) -> str:
        self._all()
        return dict.__repr__(self)

    def copy(self) -> dict:
        self._all()
        return dict(dict.items(self))

    def __reduce__(self):
        self._all()
        return (dict, (dict(dict.items(self)),))

    def _mutating(name):  # a helper run while the class body is built
        def method(self, *args, **kwargs):
            self._all()
            return getattr(dict, name)(self, *args, **kwargs)

        method.__name__ = name
        return method

    for _name in ("__setitem__", "__delitem__", "pop", "popitem", "setdefault", "update", "clear", "__ior__",
                  "__or__", "__ror__"):
        locals()[_name] = _mutating(_name)
    del _name, _mutating


@dataclass(frozen=True)
class SkippedFace:
    """A CAD face that was not meshed, and why (e.g. ``"not planar (BSplineSurface)"``)."""

    face_id: int
    reason: str
    surface_type: str = ""


@dataclass(frozen=True, eq=False)
class SurfaceMesh(MeshConversions):
    """An immutable conforming triangle mesh of the planar faces of a CAD model.

    Attributes
    ----------
    points : (N, 3) float64
        Node coordinates; nodes on a CAD edge are shared by every face that uses the edge.
    triangles : (M, 3) int64
        Triangle corners, counter-clockwise seen from outside (along the face's outward normal).
    face_ids : (M,) int64
        The CAD face of each triangle: its index in ``TopExp.MapShapes(shape, TopAbs_FACE)``, from 0.
    edges : (K, 2) int64
        The mesh segments lying on CAD edges.
    edge_ids : (K,) int64
        The CAD edge of each segment: its index in ``TopExp.MapShapes(shape, TopAbs_EDGE)``, from 0.
    faces : dict
        id -> CAD face object (the wrapped library object where one was given, else the OCP face; made on
        first use, see :class:`LazyShapes`).
    cad_edges : dict
        id -> CAD edge object (likewise).
    skipped_faces : tuple of SkippedFace
        Faces that were not meshed (non-planar ones), with the reason.
    node_size : (N,) float64
        Target edge length at each node.
    face_meshes : dict
        face id -> :class:`delvor.Mesh2D` of that face in its own plane frame (see :meth:`face`).
    face_nodes : dict
        face id -> (n,) int64: the global node id of each point of ``face_meshes[id]``.
    face_frames : dict
        face id -> ``(origin, x_dir, y_dir, normal)``, the face's right-handed plane frame with ``normal``
        its outward normal: ``points[face_nodes[i]] == origin + x * x_dir + y * y_dir`` for the 2D points.
    info : dict
        Options used, timings, collapsed edges, warnings, ``edge_nodes`` (edge id -> node ids along the
        FORWARD edge), ``edge_s`` (edge id -> arc length of each of those nodes from the edge's start).
    """

    points: np.ndarray
    triangles: np.ndarray
    face_ids: np.ndarray
    edges: np.ndarray
    edge_ids: np.ndarray
    node_size: np.ndarray
    faces: dict = field(default_factory=dict)
    cad_edges: dict = field(default_factory=dict)
    skipped_faces: tuple = ()
    face_meshes: dict = field(default_factory=dict)
    face_nodes: dict = field(default_factory=dict)
    face_frames: dict = field(default_factory=dict)
    info: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name in ("points", "triangles", "face_ids", "edges", "edge_ids", "node_size"):
            object.__setattr__(self, name, _readonly(getattr(self, name)))

    @property
    def n_points(self) -> int:
        return int(self.points.shape[0])

    @property
    def n_triangles(self) -> int:
        return int(self.triangles.shape[0])

    @property
    def face_id_list(self) -> list[int]:
        return sorted(int(i) for i in np.unique(self.face_ids))

    def quality(self) -> Quality:
        return summarize_quality(self.points, self.triangles, self.node_size)

    def face(self, i: int):
        """The 2D mesh (:class:`delvor.Mesh2D`, in the face's own plane frame) of CAD face ``i``."""
        try:
            return self.face_meshes[i]
        except KeyError:
            from .errors import MeshError

            raise MeshError(f"face {i} was not meshed (meshed faces: {self.face_id_list[:20]})") from None

    def triangle_areas(self) -> np.ndarray:
        """(M,) area of each triangle."""
        p = self.points
        t = self.triangles
        return 0.5 * np.linalg.norm(np.cross(p[t[:, 1]] - p[t[:, 0]], p[t[:, 2]] - p[t[:, 0]]), axis=1)

    def area(self, face: int | None = None) -> float:
        """Total area of the triangles (of one CAD face if ``face`` is given)."""
        a = self.triangle_areas()
        if face is not None:
            a = a[self.face_ids == face]
        return float(a.sum())

    def face_areas(self) -> dict[int, float]:
        """CAD face id -> area of its triangles."""
        ids, inv = np.unique(self.face_ids, return_inverse=True)
        sums = np.bincount(inv, weights=self.triangle_areas(), minlength=len(ids))
        return {int(i): float(a) for i, a in zip(ids, sums)}

    def volume(self) -> float:
        """Signed volume enclosed by the triangles (divergence theorem); positive for a closed mesh whose
        triangles face outwards."""
        p = self.points
        t = self.triangles
        return float(np.einsum("ij,ij->i", p[t[:, 0]], np.cross(p[t[:, 1]], p[t[:, 2]])).sum() / 6.0)

    def edge_nodes(self, e: int) -> np.ndarray:
        """Node ids along CAD edge ``e`` (FORWARD orientation, end vertices included)."""
        try:
            return self.info["edge_nodes"][e]
        except KeyError:
            from .errors import MeshError

            raise MeshError(f"edge {e} was not sampled") from None

    def to_2d(self, plane=None):
        """The mesh as one :class:`delvor.Mesh2D` in the plane of its faces (for a sketch or a flat part).

        ``plane``: ``(origin, x_dir, normal)`` or an object with ``origin``, ``x_dir`` and ``z_dir`` (a
        build123d ``Plane``). By default the plane of the meshed faces, with its normal along their common
        outward normal, its origin at the projection of the global origin and its x axis along the global x
        axis projected on it (so a sketch on ``Plane.XY`` keeps its x and y coordinates).

        The result has the boundary nodes first (segments with the domain on their left, loop 0 the outer
        loop of largest area), the CAD face of each triangle in ``info["face_ids"]`` and the 3D node of each
        2D point in ``info["nodes"]``. Raises :class:`delvor.MeshError` if the faces are not coplanar.
        """
        from .errors import MeshError
        from .mesh2d import Mesh2D

        if not self.face_frames:
            raise MeshError("no meshed face")
        frames = list(self.face_frames.values())
        normals = np.array([fr[3] for fr in frames], dtype=np.float64)
        if plane is None:
            n = normals[0] / np.linalg.norm(normals[0])
            origin = np.zeros(3)
            x = None
        elif hasattr(plane, "z_dir"):
            origin = np.array(tuple(plane.origin), dtype=np.float64)
            x = np.array(tuple(plane.x_dir), dtype=np.float64)
            n = np.array(tuple(plane.z_dir), dtype=np.float64)
        else:
            origin, x, n = (np.asarray(v, dtype=np.float64) for v in plane)
        n = n / np.linalg.norm(n)
        if np.any(np.abs(normals @ n) < 1 - 1e-9):
            raise MeshError("the meshed faces are not parallel: to_2d needs faces in one plane")
        scale = float(np.ptp(self.points, axis=0).max()) or 1.0
        d = (self.points - origin) @ n
        if np.ptp(d) > 1e-7 * scale:
            raise MeshError(f"the meshed faces are not coplanar (offsets differ by {np.ptp(d):.3g})")
        if plane is None:
            origin = origin + float(np.mean(d)) * n
            for cand in (np.array([1.0, 0, 0]), np.array([0, 1.0, 0]), np.array([0, 0, 1.0])):
                x = cand - (cand @ n) * n
                if np.linalg.norm(x) > 1e-6:
                    break
        x = x - (x @ n) * n
        x = x / np.linalg.norm(x)
        y = np.cross(n, x)
        tri = np.asarray(self.triangles)
        flip = normals @ n < 0  # faces seen from behind keep counter-clockwise corners in 2D
        fid = np.asarray(self.face_ids)
        if flip.any():
            flipped_ids = np.array(list(self.face_frames))[flip]
            bad = np.isin(fid, flipped_ids)
            tri = tri.copy()
            tri[bad] = tri[bad][:, ::-1]
        used = np.unique(tri)
        bnd = _boundary_segments(tri)
        loops, _ = _boundary_loops(bnd)
        xy_all = np.stack([(self.points - origin) @ x, (self.points - origin) @ y], axis=1)
        # loop 0: the loop of largest area; boundary nodes first in loop order
        areas = [abs(_ring_area(xy_all[lp[:, 0]])) for lp in loops]
        order = np.argsort(-np.asarray(areas), kind="stable")
        loops = [loops[i] for i in order]
        bnodes = np.concatenate([lp[:, 0] for lp in loops]) if loops else np.empty(0, dtype=np.int64)
        rest = np.setdiff1d(used, bnodes)
        old = np.concatenate([bnodes, rest])
        new_of = np.full(self.n_points, -1, dtype=np.int64)
        new_of[old] = np.arange(len(old))
        t2 = new_of[tri]
        segs = new_of[np.concatenate(loops)] if loops else np.empty((0, 2), dtype=np.int64)
        seg_loop = (
            np.concatenate([np.full(len(lp), k) for k, lp in enumerate(loops)]) if loops else np.empty(0)
        )
        return Mesh2D(
            points=xy_all[old],
            triangles=t2,
            neighbors=_neighbors(t2),
            boundary=segs,
            boundary_loop=seg_loop.astype(np.int64),
            n_boundary_nodes=int(len(bnodes)),
            node_size=np.asarray(self.node_size)[old],
            info=dict(face_ids=fid.copy(), nodes=old, plane=(origin, x, y, n)),
        )

    def check(self, *, watertight: bool = False) -> None:
        """Check the invariants and raise :class:`delvor.MeshError` on the first violation.

        - corners in range, no triangle repeating a node, no zero-area triangle;
        - consistent orientation: no directed triangle edge used twice;
        - conformity: every segment of a CAD edge is a triangle edge of every meshed face on that edge
          (``info["edge_faces"]``), and no triangle edge is used by more than two triangles unless it lies
          on a CAD edge;
        - with ``watertight=True``: every triangle edge is used exactly twice (a closed surface).
        """
        from .errors import MeshError

        t = np.asarray(self.triangles, dtype=np.int64)
        n = max(self.n_points, 1)
        if len(t) and (t.min() < 0 or t.max() >= self.n_points):
            raise MeshError("triangle corner out of range")
        if np.any((t[:, 0] == t[:, 1]) | (t[:, 1] == t[:, 2]) | (t[:, 2] == t[:, 0])):
            raise MeshError("a triangle repeats a node")
        area = self.triangle_areas()
        if len(area) and area.min() <= 0:
            raise MeshError(f"{int(np.sum(area <= 0))} triangles have zero area")
        he = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
        und = np.sort(he, axis=1)
        ukey, ucount = np.unique(und[:, 0] * n + und[:, 1], return_counts=True)
        seg = np.sort(np.asarray(self.edges, dtype=np.int64), axis=1)
        skey = seg[:, 0] * n + seg[:, 1] if len(seg) else np.empty(0, dtype=np.int64)
        # directed duplicates: an orientation conflict, except on a CAD edge of more than two faces
        directed, dcount = np.unique(he[:, 0] * n + he[:, 1], return_counts=True)
        dup = directed[dcount > 1]
        if len(dup):
            a, b = dup // n, dup % n
            dkey = np.minimum(a, b) * n + np.maximum(a, b)
            many = ukey[ucount > 2]
            conflict = ~(np.isin(dkey, skey) & np.isin(dkey, many))
            if conflict.any():
                raise MeshError(
                    f"{int(conflict.sum())} directed triangle edges are used twice (inconsistent orientation)"
                )
        over = ukey[(ucount > 2) & ~np.isin(ukey, skey)]
        if len(over):
            raise MeshError(f"{len(over)} triangle edges inside faces are used by more than two triangles")
        if watertight:
            bad = int(np.sum(ucount != 2))
            if bad:
                raise MeshError(f"not watertight: {bad} triangle edges are not used by exactly two triangles")
        edge_faces = self.info.get("edge_faces", {})
        if edge_faces and len(seg):
            fid = np.tile(np.asarray(self.face_ids, dtype=np.int64), 3)
            nf = int(max(fid.max(initial=0), max((max(v) for v in edge_faces.values() if v), default=0))) + 1
            have = (und[:, 0] * n + und[:, 1]) * nf + fid
            meshed = np.zeros(nf, dtype=bool)
            meshed[list(self.face_meshes)] = True
            need = []
            eids = np.asarray(self.edge_ids, dtype=np.int64)
            for e, fs in edge_faces.items():
                fs = [f for f in fs if f < nf and meshed[f]]
                if not fs:
                    continue
                k = skey[eids == e]
                need.append((k[:, None] * nf + np.asarray(fs)[None, :]).ravel())
            if need:
                need = np.concatenate(need)
                missing = ~np.isin(need, have)
                if missing.any():
                    key = int(need[np.flatnonzero(missing)[0]])
                    f, ab = key % nf, key // nf
                    raise MeshError(
                        f"not conforming: the segment ({ab // n}, {ab % n}) of a CAD edge is not a triangle "
                        f"edge of face {f} ({int(missing.sum())} such segments)"
                    )

    def __repr__(self) -> str:
        return (
            f"SurfaceMesh(n_points={self.n_points}, n_triangles={self.n_triangles}, "
            f"faces={len(self.face_id_list)}, skipped={len(self.skipped_faces)})"
        )


def _boundary_segments(tri: np.ndarray) -> np.ndarray:
    """Directed triangle edges whose reverse is not a triangle edge (the boundary, domain on the left)."""
    he = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]]).astype(np.int64)
    n = int(he.max()) + 1 if len(he) else 1
    key = he[:, 0] * n + he[:, 1]
    rev = he[:, 1] * n + he[:, 0]
    return he[~np.isin(key, rev)]


def _boundary_loops(seg: np.ndarray) -> tuple[list[np.ndarray], np.ndarray]:
    """Chain directed boundary segments into closed loops (each an (k, 2) array in order)."""
    if len(seg) == 0:
        return [], np.empty(0, dtype=np.int64)
    nxt_of_node = {int(a): i for i, a in enumerate(seg[:, 0])}
    succ = np.array([nxt_of_node.get(int(b), -1) for b in seg[:, 1]], dtype=np.int64)
    seen = np.zeros(len(seg), dtype=bool)
    loops = []
    loop_of = np.full(len(seg), -1, dtype=np.int64)
    for start in range(len(seg)):
        if seen[start]:
            continue
        chain = []
        i = start
        while i >= 0 and not seen[i]:
            seen[i] = True
            loop_of[i] = len(loops)
            chain.append(i)
            i = int(succ[i])
        loops.append(seg[chain])
    return loops, loop_of


def _ring_area(p: np.ndarray) -> float:
    x, y = p[:, 0], p[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def _neighbors(tri: np.ndarray) -> np.ndarray:
    """NEXT array: ``out[j, i]`` is the triangle across side i (corner i -> i + 1) of triangle j, or -1."""
    m = len(tri)
    out = np.full((m, 3), -1, dtype=np.int64)
    if m == 0:
        return out
    a = np.concatenate([tri[:, 0], tri[:, 1], tri[:, 2]]).astype(np.int64)
    b = np.concatenate([tri[:, 1], tri[:, 2], tri[:, 0]]).astype(np.int64)
    owner = np.tile(np.arange(m), 3)
    side = np.repeat(np.arange(3), m)
    n = int(max(a.max(), b.max())) + 1
    key = a * n + b
    order = np.argsort(key)
    skey = key[order]
    want = b * n + a
    pos = np.searchsorted(skey, want)
    pos = np.clip(pos, 0, len(skey) - 1)
    hit = skey[pos] == want
    out[owner[hit], side[hit]] = owner[order[pos[hit]]]
    return out
