"""``delvor.mesh``: the planar faces of a CAD model to one conforming surface mesh.

The pipeline (each step is vectorised over nodes and triangles; the Python loops run over CAD entities):

1. the input (build123d, CadQuery, OCP, a STEP / BREP file) becomes one OCP shape; faces, edges and
   vertices get OCCT's stable indices (:class:`delvor.cad.occ.ShapeMaps`);
2. planar faces are selected, the others recorded as skipped; edges far shorter than ``min_size`` are
   collapsed (their vertices become one node);
3. each planar face's wires become loops of ``(edge, reversed)`` (:mod:`delvor.cad.faces`);
4. every edge of a planar face is sized and sampled once (:mod:`delvor.cad.edges`): target size,
   curvature, local feature size of its faces, grading, matched sizes at vertices;
5. each face is meshed in its own plane frame by :func:`delvor.triangulate` with the shared boundary nodes
   and a size field graded from them (in this process, or through an executor: :mod:`delvor.cad.parallel`),
   and mapped back to 3D;
6. nodes are numbered vertices first, then edge nodes edge by edge, then face interiors face by face, in the
   order of the faces whatever order they were meshed in.

Before step 3 a size far too small for the model fails at once: the nodes an equilateral mesh of each
planar face's area would need at its target size, ``2 A / (sqrt(3) h^2)``, are summed and compared with
``max_points``.
"""

from __future__ import annotations

import math
import os
import time

import numpy as np

from ..errors import CADError, InvalidFace, InvalidInput, InvalidSize, NonManifold, NoPlanarFaces, TooManyPoints
from ..surface import LazyShapes, SkippedFace, SurfaceMesh
from ..triangulate import MAX_POINTS, check_options
from . import _sizing, occ
from .edges import EdgeSampling, SizingOptions, edge_geometry
from .faces import (
    CrossFace,
    apply_feature_limits,
    face_loops,
    loop_nodes,
    signed_area,
    where,
)
from .parallel import FaceTask, check_executor, check_progress, run_faces

__all__ = ["mesh", "to_shape", "NonManifold"]


# ---------------------------------------------------------------------------------------------------------
# input
# ---------------------------------------------------------------------------------------------------------


def to_shape(obj) -> tuple[occ.TopoDS_Shape, str]:
    """``(OCP shape, library)`` of any accepted input; library is ``"build123d"``, ``"cadquery"``,
    ``"ocp"`` or ``"file"``."""
    if isinstance(obj, (str, os.PathLike)):
        return occ.read_shape(obj), "file"
    if occ.is_topods(obj):
        occ.check_shape(obj)
        return obj, "ocp"
    from . import build123d as b3d
    from . import cadquery as cq

    lib = None
    shape = None
    if cq.is_cadquery(obj):
        lib, shape = "cadquery", cq.to_topods(obj)
    elif b3d.is_build123d(obj):
        lib, shape = "build123d", b3d.to_topods(obj)
    elif hasattr(obj, "wrapped") and occ.is_topods(obj.wrapped):
        lib, shape = "ocp", obj.wrapped
    elif isinstance(obj, (list, tuple)) and obj:
        parts = [to_shape(o) for o in obj]
        libs = {p[1] for p in parts}
        lib = libs.pop() if len(libs) == 1 else "ocp"
        shape = occ.make_compound([p[0] for p in parts])
    if shape is None or not occ.is_topods(shape):
        raise InvalidInput(
            f"cannot mesh a {type(obj).__module__}.{type(obj).__name__}: expected a build123d or CadQuery "
            "object, an OCP TopoDS_Shape, or a path to a STEP / BREP file"
        )
    occ.check_shape(shape)
    return shape, lib


def _wrapper(lib: str):
    if lib == "build123d":
        from .build123d import wrap

        return wrap
    if lib == "cadquery":
        from .cadquery import wrap

        return wrap
    return lambda s: s


def _wrapped(shapes: dict, lib: str) -> dict:
    """``shapes`` as the library's objects, each wrapped when first used (:class:`delvor.LazyShapes`)."""
    if lib in ("build123d", "cadquery"):
        return LazyShapes(shapes, _wrapper(lib))
    return shapes


# ---------------------------------------------------------------------------------------------------------
# options
# ---------------------------------------------------------------------------------------------------------


def _select(selection, maps: occ.ShapeMaps) -> list[int] | None:
    """Face indices the user asked for (None = all)."""
    if selection is None or (isinstance(selection, str) and selection in ("planar", "all")):
        return None
    if isinstance(selection, str):
        raise InvalidInput(
            f"faces must be 'planar' or a list of face indices / face objects (got {selection!r})"
        )
    out = []
    for item in selection if isinstance(selection, (list, tuple, set, range, np.ndarray)) else [selection]:
        out.append(_face_id(item, maps))
    return sorted(set(out))


def _face_id(item, maps: occ.ShapeMaps) -> int:
    if isinstance(item, (int, np.integer)):
        i = int(item)
        if not 0 <= i < len(maps.faces):
            raise InvalidInput(f"face index {i} out of range (the shape has {len(maps.faces)} faces)")
        return i
    s = item if occ.is_topods(item) else getattr(item, "wrapped", None)
    if s is None:
        raise InvalidInput(f"not a face index or face: {item!r}")
    i = maps.face_index(s)
    if i < 0:
        raise InvalidInput("a face given in faces= / sizes= is not a face of the shape")
    return i


def _edge_id(item, maps: occ.ShapeMaps) -> int:
    if isinstance(item, (int, np.integer)):
        i = int(item)
        if not 0 <= i < len(maps.edges):
            raise InvalidInput(f"edge index {i} out of range (the shape has {len(maps.edges)} edges)")
        return i
    s = item if occ.is_topods(item) else getattr(item, "wrapped", None)
    i = -1 if s is None else maps.edge_index(s)
    if i < 0:
        raise InvalidInput("an edge given in sizes= is not an edge of the shape")
    return i


def _sizes(sizes, maps: occ.ShapeMaps) -> tuple[dict[int, float], dict[int, float]]:
    """``sizes``: ``{"faces": {face: h}, "edges": {edge: h}}`` or ``{key: h}`` with keys ``("face", i)``,
    ``("edge", i)``, ``"face:i"``, ``"edge:i"`` or CAD face / edge objects of the shape."""
    face_h: dict[int, float] = {}
    edge_h: dict[int, float] = {}
    if not sizes:
        return face_h, edge_h
    if not isinstance(sizes, dict):
        raise InvalidSize("sizes must be a dict (see delvor.mesh)")

    def value(v):
        try:
            h = float(v)
        except (TypeError, ValueError):
            raise InvalidSize(f"a size in sizes= is not a number: {v!r}") from None
        if not (np.isfinite(h) and h > 0):
            raise InvalidSize(f"a size in sizes= is not a positive finite number: {v!r}")
        return h

    for key, v in sizes.items():
        if key in ("faces", "edges") and isinstance(v, dict):
            target = face_h if key == "faces" else edge_h
            fn = _face_id if key == "faces" else _edge_id
            for k2, v2 in v.items():
                target[fn(k2, maps)] = value(v2)
            continue
        if isinstance(key, str) and ":" in key:
            kind, _, idx = key.partition(":")
            key = (kind.strip(), int(idx))
        if isinstance(key, tuple) and len(key) == 2 and key[0] in ("face", "edge"):
            if key[0] == "face":
                face_h[_face_id(int(key[1]), maps)] = value(v)
            else:
                edge_h[_edge_id(int(key[1]), maps)] = value(v)
            continue
        s = key if occ.is_topods(key) else getattr(key, "wrapped", None)
        if s is None:
            raise InvalidSize(f"unknown key in sizes=: {key!r}")
        if s.ShapeType() == occ.TopAbs_FACE:
            face_h[_face_id(s, maps)] = value(v)
        elif s.ShapeType() == occ.TopAbs_EDGE:
            edge_h[_edge_id(s, maps)] = value(v)
        else:
            raise InvalidSize("sizes= keys must be faces or edges")
    return face_h, edge_h


def _find(parent: np.ndarray, i: int) -> int:
    while parent[i] != i:
        parent[i] = parent[parent[i]]
        i = parent[i]
    return i


# ---------------------------------------------------------------------------------------------------------
# the pipeline
# ---------------------------------------------------------------------------------------------------------


def mesh(
    shape,
    size,
    *,
    min_size=None,
    grading=1.25,
    curvature=15.0,
    sizes=None,
    faces="planar",
    feature=1.0,
    non_manifold="error",
    min_angle=None,
    smooth=None,
    max_points=None,
    executor=None,
    progress=None,
    copies=True,
    **kernel_options,
) -> SurfaceMesh:
    """Mesh the planar faces of a CAD model into one conforming surface mesh.

    Parameters
    ----------
    shape
        A build123d object (Part, Solid, Compound, Face, Sketch, ShapeList, a builder), a CadQuery object
        (Workplane, Shape, Sketch, Assembly), an OCP ``TopoDS_Shape`` or the path of a STEP / BREP file.
    size : float
        Target edge length.
    min_size : float, optional
        Smallest size the grading, curvature and feature rules may ask for (default ``size / 20``). A CAD edge
        shorter than that still gives one segment; one shorter than ``min_size / 1000`` is collapsed.
    grading : float
        Largest ratio between the lengths of neighbouring segments along an edge, and the growth rate of the
        size from the boundary into a face (default 1.25).
    curvature : float, dict or None
        Refinement of curved edges: degrees of turning per segment (default 15), or
        ``{"angle": degrees, "deviation": chord deviation}``; None turns it off (a curved edge still gets at
        least 45 degrees per segment).
    sizes : dict, optional
        Per-face and per-edge target sizes: ``{"faces": {face: h}, "edges": {edge: h}}`` or ``{("face", 3): h,
        "edge:7": h, face_object: h}``. A face's size applies to its interior and, unless an edge has its
        own, to its edges (an edge takes the smallest size of its faces).
    faces : "planar" or sequence
        Which faces to mesh: every planar face, or the given face indices / face objects (non-planar ones
        among them are skipped and recorded).
    feature : float
        Local feature size factor: an edge facing another part of its face's boundary at distance ``d``
        gets ``h <= feature * d`` (0 turns it off).
    non_manifold : "error" or "allow"
        What to do with an edge shared by more than two faces.
    min_angle, smooth, max_points, **kernel_options
        Passed to :func:`delvor.triangulate` for every face (``threads`` too, which also bounds the threads
        that mesh the larger faces, below). ``max_points`` (default the kernel's) also
        bounds the whole model: when the planar faces' areas at their target sizes would need more nodes
        than that (``2 A / (sqrt(3) h^2)`` summed over the faces), :class:`delvor.TooManyPoints` is raised
        before any edge is sampled.
    executor : concurrent.futures.Executor, optional
        Mesh the faces in parallel: a ``ThreadPoolExecutor`` (no worker start-up), a
        ``ProcessPoolExecutor``, ``dask.distributed.Client.get_executor()``, ... The edges are sampled once
        here; each face goes out as plain arrays (never an OCP shape) and the result is the serial one, bit
        for bit. A face's error comes back as the same :class:`delvor.MeshError` subclass, naming the face.
        None (default): the larger faces (from about 1,200 expected nodes to the 60,000 from which a face
        is refined in pieces on several threads by itself) go, largest first, to threads beside this one
        (one fewer than the usable CPUs), while this thread meshes the others, and a larger face no thread
        has started when nothing else is left; each face gets the mesh it gets alone
        (``face_meshes[f].info["side_by_side"]`` says which were meshed beside). ``threads=1`` in the
        kernel options meshes one face after the other (and, as in :func:`delvor.triangulate`, refines a
        face of 60,000 expected nodes or more in one piece: another mesh of that face). The kernels
        release the GIL, but a face is some thirty
        kernel calls with Python between them, each taking the GIL back: on parts of many small faces
        neither threads nor processes gain much (on two cores, the ``delvor-threads`` and
        ``delvor-processes`` rows of ``benchmarks/bench_cad.py``: 0.7 to 1.07 and 0.8 to 1.24 times the
        serial speed on three parts of 49 to 115 faces of a few hundred triangles), larger faces more
        (threads 1.56 times on a 94-face block at 3,600 triangles a face, ``--scale 0.3333``). For the same
        reason meshing beside a thread that runs Python all the time is slow: each kernel call waits for
        the GIL when it returns (``benchmarks/bench_gil.py``: the router spindle mount in 0.24 to 0.33 s
        alone, 11.7 to 13.0 s beside a thread counting in a loop, 0.68 to 0.95 s after
        ``sys.setswitchinterval(0.0001)``).
    progress : callable, optional
        ``progress(done, total)``, called in the calling thread with ``total`` the number of planar faces:
        once before the first face is meshed, then as faces finish (or are skipped as degenerate).
    copies : bool
        A face that is a translated copy of an earlier one in its plane frame (a hole of a row, one of
        identical pockets: the same boundary nodes up to a translation, the same sizes) gets that face's
        mesh, moved: its own boundary nodes, the other's interior nodes shifted, the same triangles
        (:mod:`delvor.cad.copies`; ``info["copied_faces"]`` maps each such face to its source). False
        meshes every face on its own.

    Returns
    -------
    SurfaceMesh
        Triangles counter-clockwise seen from outside, ``face_ids`` / ``edge_ids`` from ``TopExp.MapShapes``
        (0-based), one Mesh2D per face in ``face_meshes``.
    """
    t_start = time.perf_counter()
    timings: dict[str, float] = {}
    topo, lib = to_shape(shape)
    maps = occ.ShapeMaps(topo)
    n_faces = len(maps.faces)
    if n_faces == 0:
        raise NoPlanarFaces(f"the {occ.SHAPE_KINDS.get(topo.ShapeType(), 'shape')} has no face at all")
    if non_manifold not in ("error", "allow"):
        raise InvalidInput(f"non_manifold must be 'error' or 'allow' (got {non_manifold!r})")

    # -- 2. select planar faces ------------------------------------------------------------------------
    wanted = _select(faces, maps)
    candidates = range(n_faces) if wanted is None else wanted
    kinds = {i: occ.surface_type(maps.faces[i]) for i in range(n_faces)}
    planar = [i for i in candidates if kinds[i] == "plane"]
    skipped = [
        SkippedFace(i, f"not planar ({kinds[i]})", kinds[i]) for i in candidates if kinds[i] != "plane"
    ]
    if not planar:
        counts: dict[str, int] = {}
        for i in candidates:
            counts[kinds[i]] = counts.get(kinds[i], 0) + 1
        desc = ", ".join(f"{n} {k}" for k, n in sorted(counts.items()))
        raise NoPlanarFaces(f"no planar face to mesh among {len(list(candidates))} selected faces ({desc})")

    check_executor(executor)
    check_progress(progress)
    kopts = dict(kernel_options)
    for k, v in (("min_angle", min_angle), ("smooth", smooth), ("max_points", max_points)):
        if v is not None:
            kopts[k] = v
    check_options(**kopts)  # a bad option is the call's error, not a face's
    face_h, edge_h = _sizes(sizes, maps)
    smallest = min([float(size)] + list(face_h.values()) + list(edge_h.values())) if _finite(size) else size
    opts = SizingOptions.make(size, min_size, grading, curvature, feature)
    if smallest < opts.min_size:
        opts = SizingOptions.make(size, smallest, grading, curvature, feature)
    _check_node_estimate(maps, planar, face_h, opts.size, max_points)

    face_edges = {f: maps.face_edges(f) for f in planar}
    face_edge_ids = {e for f in planar for e in face_edges[f]}
    degenerated = {e for e in face_edge_ids if occ.is_degenerated(maps.edges[e])}
    used_edges = sorted(face_edge_ids - degenerated)
    if non_manifold == "error":
        for e in used_edges:
            if len(maps.edge_faces[e]) > 2:
                g = occ.Curve(maps.edges[e])
                mid = g.points(np.array([0.5 * (g.u0 + g.u1)]))[0]
                raise NonManifold(
                    f"edge {e} at {where(mid)} is shared by {len(maps.edge_faces[e])} faces "
                    f"{maps.edge_faces[e][:8]}: the model is not a 2-manifold (pass non_manifold='allow' to "
                    "mesh it anyway)"
                )
    timings["topology"] = time.perf_counter() - t_start

    # -- edge geometry and tiny-edge collapse --------------------------------------------------------------
    t0 = time.perf_counter()
    nv = len(maps.vertices)
    vxyz = np.array([occ.vertex_point(v) for v in maps.vertices]).reshape(nv, 3)
    geoms = {}
    for e in used_edges:
        v0, v1 = (int(x) for x in maps.edge_vertices[e])
        geoms[e] = edge_geometry(
            e, maps.edges[e], v0, v1, vxyz[v0] if v0 >= 0 else None, vxyz[v1] if v1 >= 0 else None
        )
    parent = np.arange(nv)
    collapsed: set[int] = set()
    for e, g in geoms.items():
        if g.length < opts.collapse and not g.closed and g.v0 >= 0 and g.v1 >= 0:
            collapsed.add(e)
            a, b = _find(parent, g.v0), _find(parent, g.v1)
            parent[max(a, b)] = min(a, b)
    vertex_of = np.array([_find(parent, i) for i in range(nv)], dtype=np.int64)
    for e in collapsed:
        del geoms[e]
    for g in geoms.values():
        if g.v0 >= 0 and g.v1 >= 0 and vertex_of[g.v0] == vertex_of[g.v1]:
            g.closed = True
        if g.length <= 0.0:
            raise InvalidFace(f"edge {g.index} at {where(g.xyz[0])} has zero length")
    timings["edge_geometry"] = time.perf_counter() - t0

    # -- 3. loops --------------------------------------------------------------------------------------
    t0 = time.perf_counter()
    loops = {f: face_loops(f, maps.faces[f], maps, vertex_of, collapsed, degenerated) for f in planar}
    timings["loops"] = time.perf_counter() - t0

    # -- 4. sizes and samples --------------------------------------------------------------------------
    t0 = time.perf_counter()
    targets = {}
    for e in geoms:
        if e in edge_h:
            targets[e] = edge_h[e]
        else:
            targets[e] = min([face_h.get(f, opts.size) for f in maps.edge_faces[e]] or [opts.size])
    sampling = EdgeSampling(geoms, targets, opts)
    if opts.feature > 0:
        apply_feature_limits(list(loops.values()), geoms, sampling, vertex_of, opts, targets)
    sampling.finish(vertex_of)
    # grade the boundary sizes across each face too (and so from face to face over shared edges)
    passes = 0
    cross = CrossFace(list(loops.values()), sampling)
    position = {f: k for k, f in enumerate(loops)}
    dirty = set(loops)  # faces whose boundary sizes may have changed
    for passes in range(1, 6):  # noqa: B007 - the count is reported in info
        changed: set[int] = set()
        for _, e, lim in cross.limits([position[f] for f in sorted(dirty)], sampling, opts):
            sampling.limit(e, lim)
            changed.add(e)
        if not changed:
            break
        moved = sampling.refinish(changed)
        dirty = {f for e in moved for f in maps.edge_faces[e] if f in loops}
        if not dirty:
            break
    timings["edge_sizing"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    reps = sorted({int(vertex_of[v]) for g in geoms.values() for v in (g.v0, g.v1) if v >= 0})
    vnode = np.full(nv, -1, dtype=np.int64)
    vnode[reps] = np.arange(len(reps))
    pts = [vxyz[reps]]
    hs = [np.array([sampling.vertex_size.get(v, opts.size) for v in reps])]
    n_next = len(reps)
    # every edge's nodes at once: its end vertices' nodes, then its interior nodes numbered edge after edge
    start, s_flat, xyz_flat, h_flat, ok = sampling.sample_all()
    seg_ids = sampling.edges  # sorted(geoms)
    gl = [geoms[e] for e in seg_ids]
    ends = np.array([(g.v0, g.v1) for g in gl], dtype=np.int64).reshape(-1, 2)
    end_nodes = np.where(ends >= 0, vnode[vertex_of[np.maximum(ends, 0)]], -1)
    if not ok.all() or (end_nodes < 0).any():
        for k, e in enumerate(seg_ids):
            if not ok[k]:
                raise CADError(f"edge {e}: the curve gave non-finite points")
            if end_nodes[k, 0] < 0 or end_nodes[k, 1] < 0:  # an edge without vertices (rare)
                raise InvalidFace(f"edge {e} at {where(gl[k].xyz[0])} has no vertices")
    interior = np.ones(len(s_flat), dtype=bool)
    interior[start[:-1]] = False
    interior[start[1:] - 1] = False
    nodes_flat = np.empty(len(s_flat), dtype=np.int64)
    n_inner = int(np.count_nonzero(interior))
    nodes_flat[interior] = np.arange(n_next, n_next + n_inner)
    nodes_flat[start[:-1]] = end_nodes[:, 0]
    nodes_flat[start[1:] - 1] = end_nodes[:, 1]
    n_next += n_inner
    pts.append(xyz_flat[interior])
    hs.append(h_flat[interior])
    bounds = start.tolist()
    edge_nodes: dict[int, np.ndarray] = {}
    edge_s: dict[int, np.ndarray] = {}
    for k, e in enumerate(seg_ids):
        a, b = bounds[k], bounds[k + 1]
        edge_nodes[e] = nodes_flat[a:b]
        edge_s[e] = s_flat[a:b]
    timings["edge_sampling"] = time.perf_counter() - t0

    # -- 5. faces --------------------------------------------------------------------------------------
    t0 = time.perf_counter()
    points_so_far = np.concatenate(pts)
    warnings: list[str] = []
    # every planar face in order: a skip, or a task (its face id, its loops of global node ids, its 2D xy)
    plan: list = []
    tasks: list[FaceTask] = []
    for f in planar:
        fl = loops[f]
        rings = [loop_nodes(lp, edge_nodes) for lp in fl.loops]
        if not rings:
            plan.append(SkippedFace(f, "degenerate (no usable wire)", "plane"))
            continue
        xy = [fl.frame.to_2d(points_so_far[r]) for r in rings]
        areas = np.array([signed_area(p) for p in xy])
        order = np.argsort(-np.abs(areas), kind="stable")
        rings = [rings[i] for i in order]
        if len(rings[0]) < 3:
            plan.append(SkippedFace(f, "degenerate (its outer wire collapses at this min_size)", "plane"))
            continue
        kept = []
        for i, r in enumerate(rings):
            if i and len(r) < 3:
                warnings.append(f"face {f}: a hole with fewer than 3 nodes was left out")
                continue
            kept.append(r)
        h_face = face_h.get(f, opts.size)
        tasks.append(_face_task(f, fl.frame, kept, points_so_far, h_face, opts, kopts, abs(areas).max()))
        plan.append((f, kept, xy, h_face))

    meshed: list[tuple] = []  # (face, its Mesh2D, its boundary node count, its size), in face order
    face_meshes, face_nodes, frames = {}, {}, {}
    n_skipped = sum(isinstance(p, SkippedFace) for p in plan)
    results = run_faces(tasks, executor, progress, total=len(planar), done=n_skipped, copies=bool(copies))
    try:
        for item in plan:
            if isinstance(item, SkippedFace):
                skipped.append(item)
                continue
            f, kept, xy, h_face = item
            m, exc = next(results)
            if exc is not None:
                if isinstance(exc, InvalidFace):
                    # a sliver: all of its boundary within the collapse distance of one line
                    allxy = np.concatenate(xy)
                    centred = allxy - allxy.mean(axis=0)
                    thickness = 2.0 * float(
                        np.abs(centred @ np.linalg.svd(centred, full_matrices=False)[2][-1]).max()
                    )
                    if thickness <= opts.collapse:
                        skipped.append(
                            SkippedFace(f, f"degenerate (sliver face {thickness:.3g} thick)", "plane")
                        )
                        continue
                raise exc
            nb = sum(len(r) for r in kept)
            l2g = np.empty(m.n_points, dtype=np.int64)  # the face's nodes: its boundary's, then new ones
            np.concatenate(kept, out=l2g[:nb])
            l2g[nb:] = np.arange(n_next, n_next + m.n_points - nb)
            n_next += m.n_points - nb
            meshed.append((f, m, nb, h_face))
            face_meshes[f] = m
            face_nodes[f] = l2g
            frames[f] = loops[f].frame
    finally:
        results.close()
    kernel_time = sum(float(m.info.get("task_time", 0.0)) for m in face_meshes.values())
    timings["faces"] = time.perf_counter() - t0
    timings["kernel"] = kernel_time
    if not face_meshes:
        raise NoPlanarFaces("every planar face is degenerate at this size (nothing was meshed)")

    # the whole mesh's arrays, each filled in place, face after face (the boundary nodes first)
    n_base = len(points_so_far)
    points = np.empty((n_next, 3))
    points[:n_base] = points_so_far
    node_size = np.empty(n_next)
    np.concatenate(hs, out=node_size[:n_base])
    n_tri = sum(m.n_triangles for _, m, _, _ in meshed)
    triangles = np.empty((n_tri, 3), dtype=np.int64)
    face_ids = np.empty(n_tri, dtype=np.int64)
    t = 0
    for f, m, nb, h_face in meshed:
        l2g = face_nodes[f]
        a, b = (int(l2g[nb]), int(l2g[-1]) + 1) if m.n_points > nb else (0, 0)
        frames[f].to_3d(m.points[nb:], out=points[a:b])
        if len(m.node_size) == m.n_points:
            node_size[a:b] = m.node_size[nb:]
        else:
            node_size[a:b] = h_face
        np.take(l2g, m.triangles, out=triangles[t : t + m.n_triangles])
        face_ids[t : t + m.n_triangles] = f
        t += m.n_triangles
    edges, edge_ids = _flat_segments(nodes_flat, start, seg_ids)
    timings["total"] = time.perf_counter() - t_start
    info = dict(
        library=lib,
        ocp=occ.ocp_version(),
        size=opts.size,
        min_size=opts.min_size,
        grading=opts.grading,
        curvature=dict(
            angle=None if opts.angle is None else float(np.degrees(opts.angle)), deviation=opts.deviation
        ),
        n_cad_faces=n_faces,
        n_cad_edges=len(maps.edges),
        surface_types=kinds,
        collapsed_edges=sorted(collapsed),
        sizing_passes=passes,
        warnings=warnings,
        edge_nodes=edge_nodes,
        edge_s=edge_s,
        edge_faces={e: list(maps.edge_faces[e]) for e in geoms},
        timings=timings,
        executor=None if executor is None else type(executor).__name__,
        copied_faces={f: int(m.info["copy_of"]) for f, m in face_meshes.items() if "copy_of" in m.info},
    )
    skipped.sort(key=lambda s: s.face_id)
    return SurfaceMesh(
        points=points,
        triangles=triangles,
        face_ids=face_ids,
        edges=edges,
        edge_ids=edge_ids,
        node_size=node_size,
        faces=_wrapped(dict(enumerate(maps.faces)), lib),
        cad_edges=_wrapped({e: maps.edges[e] for e in used_edges}, lib),
        skipped_faces=tuple(skipped),
        face_meshes=face_meshes,
        face_nodes=face_nodes,
        face_frames={f: fr.as_tuple() for f, fr in frames.items()},
        info=info,
    )


def _segments(chains: list[np.ndarray], ids: list[int]) -> tuple[np.ndarray, np.ndarray]:
    """The segments ``(n, 2)`` of the node chains, chain after chain, and the id of each one's chain."""
    if not chains:
        return np.empty((0, 2), dtype=np.int64), np.empty(0, dtype=np.int64)
    counts = np.array([len(c) for c in chains], dtype=np.int64)
    flat = np.concatenate(chains).astype(np.int64)
    keep = np.ones(len(flat) - 1, dtype=bool)
    keep[np.cumsum(counts)[:-1] - 1] = False  # the pairs joining one chain's end to the next one's start
    edges = np.stack([flat[:-1], flat[1:]], axis=1)[keep]
    return edges, np.repeat(np.array(ids, dtype=np.int64), counts - 1)


def _flat_segments(flat: np.ndarray, start: np.ndarray, ids: list[int]) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_segments` of the chains ``flat[start[k]:start[k + 1]]``, chain ``k`` of id ``ids[k]``."""
    if not len(ids):
        return np.empty((0, 2), dtype=np.int64), np.empty(0, dtype=np.int64)
    keep = np.ones(len(flat) - 1, dtype=bool)
    keep[start[1:-1] - 1] = False  # the pairs joining one chain's end to the next one's start
    edges = np.stack([flat[:-1], flat[1:]], axis=1)[keep]
    return edges, np.repeat(np.array(ids, dtype=np.int64), np.diff(start) - 1)


def _face_task(f, frame, kept, points3, h_face, opts, kopts, area) -> FaceTask:
    """The plain data of one face's kernel call: its loops in its plane frame and its size field."""
    ids = np.concatenate(kept)
    p3 = points3[ids]
    xy = frame.to_2d(p3)
    # the size at a boundary node: the mean of its two segments (what the kernel has to match there)
    bounds = [0]
    for lp in kept:
        bounds.append(bounds[-1] + len(lp))
    hb = np.empty(len(ids))
    _sizing.loop_node_sizes(xy, np.array(bounds, dtype=np.int64), hb)
    loops2d = [xy[bounds[k] : bounds[k + 1]] for k in range(len(kept))]
    return FaceTask(
        index=int(f),
        loops=tuple(loops2d),
        boundary_size=hb,
        h_face=float(h_face),
        alpha=float(opts.alpha),
        h_min=float(opts.min_size),
        kernel_options=dict(kopts),
        where=tuple((np.add.reduce(p3, axis=0) / len(ids)).tolist()),  # the operations of p3.mean(axis=0)
        cost=float(len(ids) + _equilateral_nodes(area, h_face)),
    )


def _equilateral_nodes(area: float, h: float) -> float:
    """Nodes of an equilateral mesh of edge ``h`` over ``area``: ``2 A / (sqrt(3) h^2)``."""
    return 2.0 * float(area) / (math.sqrt(3.0) * float(h) ** 2)


def _check_node_estimate(
    maps: occ.ShapeMaps, planar: list[int], face_h: dict, size: float, max_points
) -> None:
    """Raise TooManyPoints when the planar faces at their target sizes clearly need more than
    ``max_points`` nodes (a lower bound: the size field never exceeds a face's target)."""
    try:
        limit = MAX_POINTS if max_points is None else float(max_points)
    except (TypeError, ValueError):
        return  # the kernel reports a bad max_points itself
    # first a bound from the shape's box alone (a plane section of a box of sides a, b, c has an area of at
    # most sqrt(a^2 b^2 + b^2 c^2 + c^2 a^2), its projections being within the box's faces): when even that
    # fits, the faces' areas (OCCT's surface integrals, a few milliseconds) are not needed
    h_low = min(face_h.get(f, size) for f in planar)
    if len(planar) * _equilateral_nodes(_largest_section(maps.shape), h_low) <= limit:
        return
    total = 0.0
    worst, worst_n = -1, 0.0
    for f in planar:
        n = _equilateral_nodes(_face_area(maps.faces[f]), face_h.get(f, size))
        total += n
        if n > worst_n:
            worst, worst_n = f, n
    if total > limit:
        raise TooManyPoints(
            f"size {size:g} would need about {total:.3g} nodes on {len(planar)} planar faces "
            f"(2 A / (sqrt(3) h^2); face {worst} alone about {worst_n:.3g}), more than max_points="
            f"{int(limit):,}: use a larger size or raise max_points"
        )


def _largest_section(shape) -> float:
    """An upper bound on the area of any planar face of ``shape``: the largest plane section of its box
    (OCCT's geometric bounding box, never smaller than the shape)."""
    from OCP.Bnd import Bnd_Box
    from OCP.BRepBndLib import BRepBndLib

    box = Bnd_Box()
    (getattr(BRepBndLib, "Add_s", None) or BRepBndLib.Add)(shape, box, False)
    if box.IsVoid():
        return math.inf
    lo, hi = box.CornerMin().Coord(), box.CornerMax().Coord()
    a, b, c = (float(hi[k] - lo[k]) for k in range(3))
    bound = math.sqrt((a * b) ** 2 + (b * c) ** 2 + (c * a) ** 2)
    return bound if math.isfinite(bound) else math.inf


def _face_area(face) -> float:
    """The area of a CAD face (OCCT's surface properties)."""
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps

    props = GProp_GProps()
    (getattr(BRepGProp, "SurfaceProperties_s", None) or BRepGProp.SurfaceProperties)(face, props)
    return abs(float(props.Mass()))


def _finite(x) -> bool:
    try:
        return bool(np.isfinite(float(x)) and float(x) > 0)
    except (TypeError, ValueError):
        return False
