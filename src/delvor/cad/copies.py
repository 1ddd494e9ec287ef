"""Faces that are translated copies of another: one mesh, moved.

Parts repeat their features: a row of bolt holes in a flange, identical pockets, ribs and fins. In a face's
plane frame such faces have the same boundary nodes up to a translation (the edges are sampled by one rule,
so equal edges get equal nodes), the same node sizes and the same kernel options, so the kernel would be
given the same problem at another place. :func:`find_copies` finds them among the face tasks of one model;
:func:`translated` moves the earlier face's mesh onto the later one: the later face's own boundary nodes
(unmoved, to the bit, so that it conforms to its neighbours), the earlier face's interior nodes shifted by
the translation, the same triangles. The copy is checked before it is used: every triangle keeps its
orientation with a margin, or the face is meshed on its own.

What counts as a copy: the same number of loops with the same node counts, the same start node (the first
node of the outer loop), every boundary node within ``TOLERANCE`` times the face's smallest size of its
translated counterpart, node sizes equal to a relative ``TOLERANCE``, and the same face size, grading slope,
smallest size and kernel options. Faces that are rotated or mirrored copies in their plane frames, or whose
loops start at another node, are meshed on their own.
"""

from __future__ import annotations

import numpy as np

__all__ = ["TOLERANCE", "find_copies", "translated"]

#: largest offset of a boundary node from its translated counterpart, as a fraction of the face's smallest
#: size (and the relative tolerance of the node sizes): far below anything that could turn a triangle over
TOLERANCE = 1e-9
#: a copied triangle's doubled signed area must stay above this fraction of the source triangle's
_AREA_MARGIN = 0.5


def _key(task, rel: np.ndarray) -> tuple:
    """A coarse key that copies share (candidates are then compared node by node)."""
    ext = rel.max(axis=0) - rel.min(axis=0) if len(rel) else np.zeros(2)
    scale = max(float(task.h_min), 1e-300)
    return (
        tuple(len(lp) for lp in task.loops),
        float(task.h_face),
        float(task.alpha),
        float(task.h_min),
        tuple(round(float(v) / (1e-6 * scale)) for v in ext),
    )


def _same(a, rel_a: np.ndarray, b, rel_b: np.ndarray) -> bool:
    if a.kernel_options != b.kernel_options:
        return False
    tol = TOLERANCE * float(a.h_min)
    if not bool((np.abs(rel_a - rel_b) <= tol).all()):
        return False
    ha = np.asarray(a.boundary_size)
    hb = np.asarray(b.boundary_size)
    return ha.shape == hb.shape and bool((np.abs(ha - hb) <= TOLERANCE * np.abs(ha)).all())


def find_copies(tasks) -> list[int]:
    """For each face task, the index of the earlier task it is a translated copy of, or -1.

    A source is always a task that is itself no copy (the first of its kind)."""
    source = [-1] * len(tasks)
    seen: dict[tuple, list[tuple[int, np.ndarray]]] = {}
    for k, task in enumerate(tasks):
        xy = np.concatenate(task.loops) if task.loops else np.zeros((0, 2))
        if not len(xy):
            continue
        rel = xy - xy[0]
        key = _key(task, rel)
        bucket = seen.setdefault(key, [])
        for s, rel_s in bucket:
            if _same(tasks[s], rel_s, task, rel):
                source[k] = s
                break
        else:
            bucket.append((k, rel))
    return source


def _doubled_areas(p: np.ndarray, tri: np.ndarray) -> np.ndarray:
    a, b, c = p[tri[:, 0]], p[tri[:, 1]], p[tri[:, 2]]
    return (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])


def translated(mesh, src, dst):
    """The mesh of task ``src`` moved onto task ``dst`` (a copy found by :func:`find_copies`), or None when a
    triangle would lose more than half its area (then ``dst`` is meshed on its own).

    ``mesh`` is the :class:`delvor.Mesh2D` of ``src``; the result's first points are ``dst``'s boundary
    nodes as given, its interior nodes ``src``'s shifted by the translation of the two first nodes."""
    from ..mesh2d import Mesh2D

    xs = np.concatenate(src.loops)
    xd = np.concatenate(dst.loops)
    nb = len(xd)
    if mesh.n_boundary_nodes != nb or len(xs) != nb:
        return None
    shift = xd[0] - xs[0]
    points = np.empty_like(mesh.points)
    points[:nb] = xd
    points[nb:] = mesh.points[nb:] + shift
    tri = mesh.triangles
    if len(tri) and not bool(
        (_doubled_areas(points, tri) > _AREA_MARGIN * _doubled_areas(mesh.points, tri)).all()
    ):
        return None
    info = dict(mesh.info)
    info["copy_of"] = int(src.index)
    if isinstance(info.get("timings"), dict):
        info["timings"] = dict(info["timings"])
    return Mesh2D(
        points=points,
        triangles=tri,
        neighbors=mesh.neighbors,
        boundary=mesh.boundary,
        boundary_loop=mesh.boundary_loop,
        n_boundary_nodes=mesh.n_boundary_nodes,
        node_size=mesh.node_size,
        info=info,
    )
