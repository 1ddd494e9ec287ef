"""Small hand-made meshes with known topology, for the I/O tests, examples and documentation.

They do not depend on the mesher: a structured cube surface (every CAD face split into an ``n`` x ``n``
grid, nodes shared along the 12 CAD edges) and a square plate with a square hole as a :class:`Mesh2D`.
"""

from __future__ import annotations

import numpy as np

from ..mesh2d import Mesh2D
from ..surface import SurfaceMesh
from ._common import triangle_neighbors

__all__ = ["CUBE_EDGES", "cube_surface", "plate_with_hole"]

# The cube's 12 CAD edges as pairs of corner indices (corner c has coordinates (c & 1, c >> 1 & 1, c >> 2)).
CUBE_EDGES = ((0, 1), (2, 3), (4, 5), (6, 7), (0, 2), (1, 3), (4, 6), (5, 7), (0, 4), (1, 5), (2, 6), (3, 7))
# Faces: outward normal axis and side; face id = position.
_FACES = ((0, 0), (0, 1), (1, 0), (1, 1), (2, 0), (2, 1))


def cube_surface(n: int = 2, size: float = 1.0, origin=(0.0, 0.0, 0.0)) -> SurfaceMesh:
    """A closed, outward-oriented cube surface: 6 faces (ids 0..5), 12 edges (ids 0..11), n x n cells a face.

    Face ``2 a + s`` is the face normal to axis ``a`` at side ``s`` (0: low, 1: high). Nodes on CAD edges are
    shared by both faces; ``n = 1`` gives the 8-node, 12-triangle cube.
    """
    if n < 1:
        raise ValueError("n must be >= 1")
    keys: dict[tuple[int, int, int], int] = {}
    pts: list[tuple[int, int, int]] = []

    def node(ijk):
        if ijk not in keys:
            keys[ijk] = len(pts)
            pts.append(ijk)
        return keys[ijk]

    # edge nodes first, edge by edge (as a CAD mesher samples the edges first), then face interiors
    for c0, c1 in CUBE_EDGES:
        a = np.array([(c0 >> b) & 1 for b in range(3)]) * n
        b = np.array([(c1 >> b) & 1 for b in range(3)]) * n
        for k in range(n + 1):
            node(tuple(int(x) for x in a + (b - a) * k // n))
    tris, fids = [], []
    for fid, (axis, side) in enumerate(_FACES):
        u, v = [d for d in range(3) if d != axis]
        normal = np.zeros(3)
        normal[axis] = 1.0 if side else -1.0
        for i in range(n):
            for j in range(n):
                quad = []
                for di, dj in ((0, 0), (1, 0), (1, 1), (0, 1)):
                    ijk = [0, 0, 0]
                    ijk[axis] = side * n
                    ijk[u] = i + di
                    ijk[v] = j + dj
                    quad.append(node(tuple(ijk)))
                for t in ((quad[0], quad[1], quad[2]), (quad[0], quad[2], quad[3])):
                    p = [np.array(pts[q], dtype=float) for q in t]
                    if np.dot(np.cross(p[1] - p[0], p[2] - p[0]), normal) < 0:
                        t = (t[0], t[2], t[1])
                    tris.append(t)
                    fids.append(fid)
    edges, eids = [], []
    for eid, (c0, c1) in enumerate(CUBE_EDGES):
        a = np.array([(c0 >> b) & 1 for b in range(3)]) * n
        b = np.array([(c1 >> b) & 1 for b in range(3)]) * n
        chain = [keys[tuple(int(x) for x in a + (b - a) * k // n)] for k in range(n + 1)]
        for k in range(n):
            edges.append((chain[k], chain[k + 1]))
            eids.append(eid)
    points = np.asarray(pts, dtype=np.float64) * (size / n) + np.asarray(origin, dtype=np.float64)
    return SurfaceMesh(
        points=points,
        triangles=np.asarray(tris, dtype=np.int64),
        face_ids=np.asarray(fids, dtype=np.int64),
        edges=np.asarray(edges, dtype=np.int64),
        edge_ids=np.asarray(eids, dtype=np.int64),
        node_size=np.full(len(points), size / n),
        info={"sample": f"cube n={n}"},
    )


def plate_with_hole(n: int = 3, size: float = 3.0) -> Mesh2D:
    """A square plate ``[0, size]^2`` with a square hole: the middle cell of a (3n) x (3n) grid block removed.

    Loop 0 is the outer square (counter-clockwise), loop 1 the hole (clockwise); the boundary nodes come
    first, loop by loop, as :func:`delvor.triangulate` orders them.
    """
    m = 3 * n
    h = size / m
    keys: dict[tuple[int, int], int] = {}
    pts: list[tuple[int, int]] = []

    def node(ij):
        if ij not in keys:
            keys[ij] = len(pts)
            pts.append(ij)
        return keys[ij]

    def square(lo, hi, ccw=True):
        ring = [(i, lo) for i in range(lo, hi)] + [(hi, j) for j in range(lo, hi)]
        ring += [(i, hi) for i in range(hi, lo, -1)] + [(lo, j) for j in range(hi, lo, -1)]
        return ring if ccw else [ring[0]] + ring[:0:-1]

    loops = [square(0, m, True), square(n, 2 * n, False)]
    boundary, loop_of = [], []
    for li, ring in enumerate(loops):
        ids = [node(ij) for ij in ring]
        for k in range(len(ids)):
            boundary.append((ids[k], ids[(k + 1) % len(ids)]))
            loop_of.append(li)
    n_boundary = len(pts)
    tris = []
    for i in range(m):
        for j in range(m):
            if n <= i < 2 * n and n <= j < 2 * n:
                continue
            a, b, c, d = node((i, j)), node((i + 1, j)), node((i + 1, j + 1)), node((i, j + 1))
            if (i + j) % 2:
                tris += [(a, b, c), (a, c, d)]
            else:
                tris += [(a, b, d), (b, c, d)]
    points = np.asarray(pts, dtype=np.float64) * h
    triangles = np.asarray(tris, dtype=np.int64)
    return Mesh2D(
        points=points,
        triangles=triangles,
        neighbors=triangle_neighbors(triangles),
        boundary=np.asarray(boundary, dtype=np.int64),
        boundary_loop=np.asarray(loop_of, dtype=np.int64),
        n_boundary_nodes=n_boundary,
        node_size=np.full(len(points), h),
        info={"sample": f"plate with hole n={n}"},
    )
