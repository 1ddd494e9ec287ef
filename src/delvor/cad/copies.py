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

from ..kernel._jit import jit

__all__ = ["TOLERANCE", "doubled_areas", "find_copies", "translated"]

#: largest offset of a boundary node from its translated counterpart, as a fraction of the face's smallest
#: size (and the relative tolerance of the node sizes): far below anything that could turn a triangle over
TOLERANCE = 1e-9
#: a copied triangle's doubled signed area must stay above this fraction of the source triangle's
_AREA_MARGIN = 0.5


def _key(task, x0: np.ndarray) -> tuple:
    """A coarse key that copies share (candidates are then compared node by node): the loops' node counts,
    the face's size parameters and each loop's last node relative to the first node, rounded."""
    q = 1e-6 * max(float(task.h_min), 1e-300)
    return (
        tuple(len(lp) for lp in task.loops),
        float(task.h_face),
        float(task.alpha),
        float(task.h_min),
        tuple(round(v / q) for lp in task.loops for v in (lp[-1] - x0).tolist()),
    )


def _relative(task) -> np.ndarray:
    xy = np.concatenate(task.loops)
    return xy - xy[0]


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
    seen: dict[tuple, list[int]] = {}
    rel: dict[int, np.ndarray] = {}  # relative nodes, computed for the tasks that meet a candidate
    for k, task in enumerate(tasks):
        if not task.loops or not len(task.loops[0]):
            continue
        bucket = seen.setdefault(_key(task, task.loops[0][0]), [])
        for s in bucket:
            if s not in rel:
                rel[s] = _relative(tasks[s])
            if k not in rel:
                rel[k] = _relative(task)
            if _same(tasks[s], rel[s], task, rel[k]):
                source[k] = s
                break
        else:
            bucket.append(k)
    return source


def doubled_areas(p: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """Twice the signed area of each triangle ``tri`` of the points ``p``:
    ``(b - a).x (c - a).y - (b - a).y (c - a).x`` (in one compiled loop)."""
    out = np.empty(len(tri))
    _doubled_areas(p, tri, out)
    return out


@jit(inline="always")
def _doubled_area(p, tri, t):
    a = tri[t, 0]
    b = tri[t, 1]
    c = tri[t, 2]
    return (p[b, 0] - p[a, 0]) * (p[c, 1] - p[a, 1]) - (p[b, 1] - p[a, 1]) * (p[c, 0] - p[a, 0])


@jit
def _doubled_areas(p, tri, out):
    for t in range(tri.shape[0]):
        out[t] = _doubled_area(p, tri, t)


@jit
def _keeps_areas(p, tri, areas, margin):
    """Whether every triangle's doubled area (:func:`doubled_areas`) is above ``margin`` times its
    ``areas``; stops at the first that is not."""
    for t in range(tri.shape[0]):
        if not _doubled_area(p, tri, t) > margin * areas[t]:
            return False
    return True


def translated(mesh, src, dst, areas: np.ndarray | None = None):
    """The mesh of task ``src`` moved onto task ``dst`` (a copy found by :func:`find_copies`), or None when a
    triangle would lose more than half its area (then ``dst`` is meshed on its own).

    ``mesh`` is the :class:`delvor.Mesh2D` of ``src`` and ``areas`` its :func:`doubled_areas` (computed when
    not given: a source of many copies gives them once); the result's first points are ``dst``'s boundary
    nodes as given, its interior nodes ``src``'s shifted by the translation of the two first nodes."""
    from ..mesh2d import Mesh2D

    nb = mesh.n_boundary_nodes
    if sum(len(lp) for lp in dst.loops) != nb or sum(len(lp) for lp in src.loops) != nb:
        return None
    shift = dst.loops[0][0] - src.loops[0][0]
    points = np.empty_like(mesh.points)
    np.concatenate(dst.loops, out=points[:nb])
    np.add(mesh.points[nb:], shift, out=points[nb:])
    tri = mesh.triangles
    if areas is None:
        areas = doubled_areas(mesh.points, tri)
    if len(tri) and not _keeps_areas(points, tri, areas, _AREA_MARGIN):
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
