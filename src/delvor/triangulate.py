"""delvor.triangulate: quality triangle meshes of 2D domains with holes (Song's Delaunay-Voronoi method).

The pipeline, each step a kernel function (see ``kernel/__init__.py`` for the paper <-> code table):

1. validate the loops (``domain.prepare_domain``);
2. boundary triangulation: the boundary nodes inserted by logic (3) into a fictitious rectangle, in a
   biased randomized Hilbert order (``kernel.insert.boundary_triangulation``);
3. boundary segments recovered by flips, constrained Delaunay restored, exterior and holes removed
   (``kernel.constrain``);
4. refinement by the location, spacing and shape tests in the element sweep (``kernel.refine``);
5. regularization by relaxed barycentric smoothing, each sweep followed by Delaunay flips
   (``kernel.smooth``, ``kernel.constrain.lawson``).
"""

from __future__ import annotations

import functools
import inspect
import math
import time
import types
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from . import _split
from ._sweeps import MIN_NODES as SWEEP_MIN_NODES
from ._sweeps import SweepPlan, usable_cpus
from .domain import prepare_domain
from .errors import InvalidInput, KernelFailure, MeshError, TooManyPoints
from .kernel import status as st
from .kernel.status import RS_INSERTED, RS_REJECT_LOCATION, RS_REJECT_SHAPE, RS_REJECT_SPACING, RS_TESTED
from .mesh2d import Mesh2D
from .sizing import make_size_field

if TYPE_CHECKING:
    from .kernel.state import Workspace

# The compiled kernel (numba) is imported on the first mesh (:func:`_kernel`): ``import delvor`` stays free
# of numba.

__all__ = ["triangulate"]

_STATUS = {
    st.WALK_FAILED: "point location did not terminate",
    st.CHAIN_FAILED: "the boundary chain of a remeshing block did not close",
    st.RECOVER_FAILED: "a boundary segment could not be recovered",
    st.OUTSIDE: "a node fell outside the fictitious rectangle",
    st.ROTATE_FAILED: "rotation around a node did not close",
    st.FLIP_FAILED: "the flip loop exceeded its bound",
    st.DUPLICATE: "a node coincides with an existing node",
    st.INVALID_STATE: "an inconsistent remeshing block was met",
}


_PLACEMENTS = {"eq4": 0, "frontal": 1, "auto": 2}

#: the default bound on a mesh's node count (``max_points``)
MAX_POINTS = 20_000_000
#: the default smoothing (eqs. 9-10): global sweeps and relaxation factor, the floor of good shape in the
#: acceptance test, and the repair sweep's choice of badly shaped triangles (gamma below
#: ``REPAIR_GAMMA`` or smallest angle below ``min_angle + REPAIR_ANGLE_MARGIN`` degrees). The paper finds
#: no noticeable change after 3 or 4 sweeps. A move may lower the worst gamma around its node as long as
#: it stays above 0.8: on the plate with holes two sweeps then give a higher gamma mean than three that
#: never lower it (300k triangles: 0.9546 for 0.9519; 1M: 0.9536 for 0.9506), and the repair sweep over
#: the nodes of the few triangles still bad (0.2 to 0.7 % of the nodes) brings the worst ones back (1M:
#: gamma min 0.626 for 0.623, smallest angle 30.4 degrees for 30.0), in two thirds of the time.
#: Over-relaxation (above 1) lowers the quality.
SMOOTH_ITERATIONS = 2
RELAXATION = 0.9
SMOOTH_GAMMA_FLOOR = 0.8
REPAIR_GAMMA = 0.7
REPAIR_ANGLE_MARGIN = 5.0


@functools.cache
def _kernel() -> types.SimpleNamespace:
    """The kernel functions this module calls, imported once (each import statement in a function costs
    a few microseconds at every call, and a CAD model meshes hundreds of small faces)."""
    from .kernel import constrain, insert, locate, refine, smooth, state, topology

    return types.SimpleNamespace(
        flag_segments=constrain.flag_segments, lawson=constrain.lawson,
        recover_segments=constrain.recover_segments, remove_exterior=constrain.remove_exterior,
        boundary_triangulation=insert.boundary_triangulation, insertion_order=locate.insertion_order,
        spatial_renumber=locate.spatial_renumber, refine=refine.refine, seed_bad_shapes=refine.seed_bad_shapes,
        seed_queue=refine.seed_queue, cache_shapes=smooth.cache_shapes, smooth_pass=smooth.smooth_pass,
        repair_nodes=smooth.repair_nodes, block_adjacency=smooth.block_adjacency,
        Workspace=state.Workspace, compact_elements=topology.compact_elements,
    )


def _fail(status: int, where: str) -> KernelFailure:
    return KernelFailure(f"{where}: {_STATUS.get(status, f'status {status}')}")


def _option(value, name: str, lo: float, hi: float) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InvalidInput(f"option {name} must be a number, got {type(value).__name__}") from None
    if not (lo <= v <= hi) or math.isnan(v):
        raise InvalidInput(f"option {name} must be in [{lo}, {hi}], got {value!r}")
    return v


def triangulate(
    loops: Any,
    size: float | Callable | None = None,
    *,
    min_angle: float = 30.0,
    size_ratio: float = 1.0,
    rho_min: int = 5,
    spacing_factor: float = 2**-0.5,
    shape_spacing_factor: float = 0.5,
    placement: str = "auto",
    smooth: bool = True,
    smooth_iterations: int = SMOOTH_ITERATIONS,
    relaxation: float = RELAXATION,
    max_points: int = MAX_POINTS,
    refine: bool = True,
    debug: bool = False,
    seed: int = 0,
    threads: int | None = None,
) -> Mesh2D:
    """Mesh a 2D domain given by closed boundary loops with quality triangles.

    Parameters
    ----------
    loops
        A sequence of closed polylines, each an (n, 2) array-like of boundary nodes (last node not
        repeated): the first is the outer boundary, the others holes; either orientation. A shapely
        ``Polygon`` is accepted too. The nodes are used as given: they come first in ``mesh.points``, in
        input order, unmoved, and no node is ever added on a boundary segment.
    size
        ``None``: the implicit spacing function (eq. 5) from the boundary spacing. A number: the target
        edge length. A callable ``f(x, y)`` taking and returning arrays: a size field.
    min_angle
        Triangles with a smaller angle (degrees) are refined; 0 disables the shape criterion.
    size_ratio
        A triangle is refined when its circumradius exceeds ``size_ratio * h / sqrt(3)`` (an equilateral
        triangle of side h has R = h / sqrt(3)).
    rho_min
        Lower limit of the shape indicator rho = number of triangles meeting at a new node (section 5.3).
    placement
        Where a picked element's prospective node goes: ``"eq4"``, the paper's weighted average of
        incentre and circumcentre (eq. 4); ``"frontal"``, on the perpendicular bisector of the element's
        shortest side at the distance that makes the new triangle there equilateral of the target size
        (never beyond the circumcentre); ``"auto"`` (default), frontal for elements picked for their size
        and eq. (4) for those picked for their shape.
    spacing_factor
        Spacing test: a prospective node j is accepted when d_j >= spacing_factor * D_j; the paper's
        eq. (8) uses 1 / sqrt(2).
    shape_spacing_factor
        The spacing factor for elements refined only for their shape (a smaller factor lets a bad element
        be split next to a close node).
    smooth, smooth_iterations, relaxation
        Barycentric smoothing (eqs. 9-10): on/off, global sweeps (after them, one more over the nodes of
        the triangles still badly shaped), relaxation factor gamma.
    max_points
        Guard: a size that would need more nodes fails fast with :class:`delvor.TooManyPoints`.
    refine
        False stops after the boundary triangulation (the constrained Delaunay triangulation of the
        boundary nodes, no interior node).
    debug
        Run the invariant checker after each stage.
    seed
        Seed of the randomized insertion order (same input and seed, same mesh, bit for bit).
    threads
        Threads for a large mesh; None (default) uses every core the process may run on. From 20,000
        interior nodes on the smoothing sweeps go by coloured blocks of nodes across the threads
        (``delvor._sweeps``), the mesh the same whatever the number. With two threads or more, a domain
        of 60,000 expected nodes or more (with an explicit size) is refined in two halves at the same time,
        joined along a chord of nodes (``delvor._split``): the mesh is then the same for any number from
        two on, and ``threads=1`` refines it in one piece (another mesh, as good). A half of 60,000
        expected nodes or more is cut again: four pieces, which the threads take as they come free.
    """
    K = _kernel()
    t_start = time.perf_counter()
    dom = prepare_domain(loops)
    (min_angle, size_ratio, rho_min, spacing_factor, shape_spacing_factor, relaxation, smooth_iterations, max_points,
     threads) = _checked(min_angle, size_ratio, rho_min, placement, spacing_factor, shape_spacing_factor, relaxation,
                         smooth_iterations, max_points, threads)
    nb = len(dom.points)
    if nb > max_points:
        raise TooManyPoints(f"the boundary alone has {nb} nodes, more than max_points={max_points}")
    # work at unit scale: a power-of-two scaling is exact, so every predicate keeps its sign, and lengths,
    # areas and circumradii can neither overflow nor underflow (the result is scaled back exactly)
    user_dom, exp = dom, _scale_exponent(dom)
    if exp:
        dom, size = _scaled(dom, size, -exp)
    field = make_size_field(size, dom.bbox)
    estimate = field.estimate_nodes(dom.area, dom.bbox) if refine else 0.0
    if not math.isfinite(estimate) or nb + estimate > max_points:
        what = f"size {_describe(size, exp)}"
        need = f"about {int(nb + estimate):,}" if math.isfinite(estimate) else "more than 10^308"
        raise TooManyPoints(f"{what} would need {need} nodes, more than max_points={max_points:,}")

    sin2_min = math.sin(math.radians(min_angle)) ** 2
    timings = {}
    # a large domain: its two halves refined at the same time, joined along a chord (delvor._split)
    ws = None
    n_threads = usable_cpus() if threads is None else threads
    options = {"min_angle": min_angle, "size_ratio": size_ratio, "rho_min": rho_min, "spacing_factor": spacing_factor,
               "shape_spacing_factor": shape_spacing_factor, "placement": placement, "max_points": max_points,
               "seed": seed}
    split = _split.plan(dom, field, estimate, nb + 4) if refine and n_threads >= 2 else None
    if split is not None:
        ws = _joined(K, split, size, timings, debug, dom, options)
    if ws is None:
        ws = _refined_whole(K, dom, field, estimate, options, refine, sin2_min, t_start, timings, debug)

    # 5. regularization (section 6), each sweep followed by Delaunay flips
    if smooth and refine and smooth_iterations > 0:
        t0 = time.perf_counter()
        ring = np.empty(256, dtype=np.int64)
        scratch = np.empty((8, 256))
        TG = np.zeros(ws.T.shape[0])
        TS = np.zeros(ws.T.shape[0])
        n_points = int(ws.cnt[0])
        # TG / TS hold every triangle's shape (a pass keeps them current); after flips only the flipped
        # triangles are recomputed (a few hundred of 340k on the 300k plate), listed by the flips in CA
        # (insertion scratch, free while smoothing)
        # a large mesh sweeps by coloured blocks of nodes, across threads (the same mesh for any count)
        plan = None
        if n_points - (nb + 4) >= SWEEP_MIN_NODES:
            plan = SweepPlan(K, ws, nb + 4, n_points, n_threads)
        try:
            if plan is None:
                K.cache_shapes(ws.P, ws.T, int(ws.cnt[1]), TG, TS, ws.CA, -1)
            else:
                plan.cache_shapes(ws, TG, TS)
            for it in range(smooth_iterations):
                if plan is None:
                    _, moved, _, _ = K.smooth_pass(ws.P, ws.T, ws.N, ws.VT, nb + 4, n_points, _EVERY_NODE, -1,
                                                   relaxation, sin2_min, SMOOTH_GAMMA_FLOOR, ring, 256, ws.STK, TG,
                                                   TS, scratch)
                else:
                    moved = plan.sweep(ws, relaxation, sin2_min, SMOOTH_GAMMA_FLOOR, TG, TS)
                if it % 2 == 1 or it == smooth_iterations - 1 or moved == 0:
                    flips = _lawson_shaped(ws, TG, ws.CA)
                    if flips > 0:  # the flipped triangles' shapes, for the next sweep or the repair sweep
                        listed = 2 * flips if 2 * flips < ws.CA.shape[0] else -1  # all, if the list overflowed
                        K.cache_shapes(ws.P, ws.T, int(ws.cnt[1]), TG, TS, ws.CA, listed)
                        if plan is not None and it < smooth_iterations - 1:
                            plan.update(ws)  # a flip may have joined two blocks of one colour
                if moved == 0:
                    break
        finally:
            if plan is not None:
                plan.close()
        _repair_sweep(ws, nb + 4, n_points, relaxation, sin2_min, min_angle, TG, TS, ring, scratch)
        timings["smooth"] = time.perf_counter() - t0
        if debug:
            _check(ws, dom, delaunay=True, stage="smoothing")

    mesh = _compact(ws, user_dom, field, timings, exp)
    rs = ws.RS.tolist()
    mesh.info.update(
        tested=rs[RS_TESTED], inserted=rs[RS_INSERTED], rejected_location=rs[RS_REJECT_LOCATION],
        rejected_spacing=rs[RS_REJECT_SPACING], rejected_shape=rs[RS_REJECT_SHAPE], size_kind=field.kind,
    )
    mesh.info["time"] = time.perf_counter() - t_start
    return mesh


def _checked(min_angle, size_ratio, rho_min, placement, spacing_factor, shape_spacing_factor, relaxation,
             smooth_iterations, max_points, threads) -> tuple:
    """:func:`triangulate`'s numeric options as numbers, each checked (InvalidInput naming the option)."""
    min_angle = _option(min_angle, "min_angle", 0.0, 34.0)
    size_ratio = _option(size_ratio, "size_ratio", 0.5, 100.0)
    rho_min = int(_option(rho_min, "rho_min", 3, 12))
    if not isinstance(placement, str) or placement not in _PLACEMENTS:
        raise InvalidInput(f"option placement must be one of {sorted(_PLACEMENTS)}, got {placement!r}")
    spacing_factor = _option(spacing_factor, "spacing_factor", 0.3, 1.0)
    shape_spacing_factor = _option(shape_spacing_factor, "shape_spacing_factor", 0.25, 1.0)
    relaxation = _option(relaxation, "relaxation", 0.0, 2.0)
    smooth_iterations = int(_option(smooth_iterations, "smooth_iterations", 0, 1000))
    max_points = int(_option(max_points, "max_points", 3, 2**62))
    if threads is not None:
        threads = int(_option(threads, "threads", 1, 1024))
    return (min_angle, size_ratio, rho_min, spacing_factor, shape_spacing_factor, relaxation, smooth_iterations,
            max_points, threads)


def check_options(**options) -> None:
    """Raise what :func:`triangulate` would for these keyword options before meshing anything: TypeError for
    a name it does not take, :class:`delvor.InvalidInput` (naming the option) for a bad value. For callers
    that pass the same options to many domains (the faces of a CAD model)."""
    params = inspect.signature(triangulate).parameters
    for name in options:
        if name in ("loops", "size") or name not in params:
            raise TypeError(f"triangulate() got an unexpected keyword argument {name!r}")
    value = {name: options.get(name, params[name].default) for name in params if name not in ("loops", "size")}
    _checked(value["min_angle"], value["size_ratio"], value["rho_min"], value["placement"], value["spacing_factor"],
             value["shape_spacing_factor"], value["relaxation"], value["smooth_iterations"], value["max_points"],
             value["threads"])


def _scale_exponent(dom) -> int:
    """e such that the domain's extent times 2**-e is about 1; 0 when it is within 2**+-30 already."""
    xmin, ymin, xmax, ymax = dom.bbox
    span = max(xmax - xmin, ymax - ymin)
    e = math.frexp(span)[1]
    return e if abs(e) > 30 else 0


def _scaled(dom, size, e: int):
    """The domain and the size scaled by 2**e (exact)."""
    import dataclasses

    xmin, ymin, xmax, ymax = dom.bbox
    pts = np.ldexp(dom.points, e)
    bbox = tuple(float(np.ldexp(v, e)) for v in (xmin, ymin, xmax, ymax))
    dom = dataclasses.replace(dom, points=pts, area=float(np.ldexp(dom.area, 2 * e)), bbox=bbox)
    if size is None or isinstance(size, (bool, np.bool_)):
        return dom, size
    if callable(size):
        f = size
        return dom, lambda x, y: np.ldexp(np.asarray(f(np.ldexp(x, -e), np.ldexp(y, -e)), dtype=np.float64), e)
    try:
        return dom, float(np.ldexp(float(size), e))
    except (TypeError, ValueError):
        return dom, size  # make_size_field names the bad value


def _refined_whole(K, dom, field, estimate: float, options: dict, refine: bool, sin2_min: float, t_start: float,
                   timings: dict, debug: bool) -> Workspace:
    """Steps 2 to 4 on the whole domain: the workspace after the boundary triangulation, the segments'
    recovery, the exterior's removal and (with ``refine``) the refinement."""
    nb = len(dom.points)
    seed, max_points = options["seed"], options["max_points"]
    size_ratio, rho_min, placement = options["size_ratio"], options["rho_min"], options["placement"]
    spacing_factor, shape_spacing_factor = options["spacing_factor"], options["shape_spacing_factor"]
    ws = K.Workspace(nb, nb + 4 + int(1.25 * estimate) + 64)
    ws.P[:nb] = dom.points
    walk_limit = 4 * (nb + int(estimate)) + 1000

    # 2. boundary triangulation in the fictitious rectangle (section 4)
    order = K.insertion_order(dom.points, seed)
    status, node = K.boundary_triangulation(*ws.insert_args, nb, order, walk_limit)
    if status != st.OK:
        raise _fail(status, f"boundary triangulation, inserting node {node}")

    # 3. recover segments, restore constrained Delaunay, remove the outside
    EL = np.empty(nb + 16, dtype=np.int64)
    ER = np.empty(nb + 16, dtype=np.int64)
    seg = np.ascontiguousarray(dom.segments, dtype=np.int64)
    # the boundary triangulation is Delaunay: when it holds every segment there is nothing to recover or
    # flip (and the recovery kernels are not compiled for such domains)
    if K.flag_segments(ws.T, ws.N, ws.C, ws.VT, seg, walk_limit) >= 0:
        status, k, node = K.recover_segments(ws.P, ws.T, ws.N, ws.C, ws.VT, EL, ER, seg, walk_limit)
        if status != st.OK:
            raise _fail(status, f"segment {k} {tuple(seg[k])}" + (f" (node {node} lies on it)" if node >= 0 else ""))
        _lawson_all(ws)
    if field.implicit:
        # the background of eq. (6) is the whole boundary triangulation in the fictitious rectangle, kept
        # before the outside goes: it is convex, so the walk that locates a point in it never has to cross
        # a hole (in the domain's triangulation alone it stops at the hole's boundary, in an element of the
        # hole's spacing, however far from the hole the point is)
        whole = ws.live_triangles()
        background = ws.T[whole], ws.N[whole], whole
    status, _ = K.remove_exterior(ws.T, ws.N, ws.C, seg, ws.FREE, ws.cnt, ws.VT, ws.STK, nb, walk_limit)
    if status != st.OK:
        raise _fail(status, "exterior removal")
    timings["boundary"] = time.perf_counter() - t_start
    if debug:
        _check(ws, dom, delaunay=True, stage="boundary triangulation")

    # node spacings at the boundary nodes: eq. (5) on the boundary triangulation, or the size field
    if field.implicit:
        tri = ws.T[ws.live_triangles()]
        ws.H[:nb] = _min_incident_edge(ws.P, tri, nb)
        # nodes that the implicit spacing asks for: 2 / (sqrt(3) h^2) integrated over the background
        estimate = 2.0 / math.sqrt(3.0) * float(_integral_inverse_square(ws.P, tri, ws.H).sum())
        if refine and (not math.isfinite(estimate) or nb + estimate > max_points):
            k = int(np.argmin(ws.H[:nb]))
            raise TooManyPoints(
                f"the spacing implied by the boundary (eq. 5) would need about {nb + estimate:,.0f} nodes, more "
                f"than max_points={max_points:,}: node {k} at ({ws.P[k, 0]:.6g}, {ws.P[k, 1]:.6g}) is "
                f"{ws.H[k]:.3g} from its nearest neighbour; give an explicit size or a larger max_points"
            )
        # the boundary triangulation is the background mesh of eq. (6); a point of the domain lies in one
        # of its inside elements, the outside ones (the rectangle's corners among their nodes) are only
        # walked through
        bt, bn, whole = background
        ws.H[nb:nb + 4] = ws.H[:nb].max()  # the rectangle's corners: never interpolated, kept finite
        tmap = np.full(ws.T.shape[0], -1, dtype=np.int64)
        tmap[whole] = np.arange(len(whole))
        ws.set_background(bt, np.where(bn >= 0, tmap[np.maximum(bn, 0)], -1), ws.H[: ws.P.shape[0]])
    else:
        ws.H[:nb] = field.at(dom.points)
    # every loop has a bound: refinement may not run past a generous multiple of the expected node count
    # (closer spacing factors admit proportionally more nodes: 8 x at the paper's 1/sqrt(2))
    f2 = 2.0 * min(spacing_factor, shape_spacing_factor) ** 2
    node_bound = min(max_points, int(nb + 8 * estimate / f2 + 10_000))

    # 4. refinement (section 5)
    if refine:
        t0 = time.perf_counter()
        K.seed_queue(ws.T, ws.Q, ws.INQ, ws.qs, int(ws.cnt[1]))
        params = np.array(
            [size_ratio, sin2_min, rho_min, node_bound + 4, walk_limit, spacing_factor,
             _PLACEMENTS[placement], shape_spacing_factor, 0.0]
        )
        for repair in (0.0, 1.0):
            params[8] = repair
            if repair:
                K.seed_bad_shapes(ws.P, ws.T, ws.Q, ws.INQ, ws.qs, int(ws.cnt[1]), sin2_min, ws.BAD)
            _run_refine(ws, field, params, max_points, node_bound)
        # the nodes and elements in space-filling-curve order, for the sweeps that follow
        K.spatial_renumber(ws.P, ws.T, ws.N, ws.C, ws.VT, ws.H, nb + 4, int(ws.cnt[0]), int(ws.cnt[1]), ws.cnt)
        timings["refine"] = time.perf_counter() - t0
        if debug:
            _check(ws, dom, delaunay=True, stage="refinement")
    return ws


def _joined(K, split, size, timings: dict, debug: bool, dom, options: dict):
    """The workspace of a domain refined in two halves (:mod:`delvor._split`), as after step 4: the halves'
    workspaces (or, for a half cut again, its two pieces' joined) joined, the sides along the chord flipped
    to constrained Delaunay. None when the halves could not be joined (the domain is then refined in one
    piece)."""
    t0 = time.perf_counter()
    refine_piece = functools.partial(_refined_piece, K, size, options)
    join_pieces = functools.partial(_join_pieces, K)
    try:
        halves, n_pieces = _split.mesh_halves(split, size, refine_piece, join_pieces)
        ws, t = _join_pieces(K, split, halves)
    except MeshError:  # a piece the whole would not fail on (its own limits): the whole in one piece decides
        return None
    timings["boundary"] = t["boundary"]
    timings["refine"] = time.perf_counter() - t0 - timings["boundary"]
    timings["halves"] = 2
    timings["pieces"] = n_pieces
    if debug:
        _check(ws, dom, delaunay=True, stage="joining the two halves")
    return ws


def _join_pieces(K, split, pieces: list) -> tuple[Workspace, dict]:
    """Two pieces ``(workspace, timings)`` of ``split`` joined into one workspace (the split domain's
    numbering, as :func:`_refined_piece` would give for it whole), the sides along the chord flipped to
    constrained Delaunay. Raises KernelFailure when a chord side is not found once in each piece."""
    halves = [ws for ws, _ in pieces]
    boundary = sum(t["boundary"] for _, t in pieces)
    del pieces
    nb = split.n_nodes
    n, m = _split.sizes(split, halves, nb, 4)
    rs = sum(h.RS for h in halves)
    ws = K.Workspace(nb, max(n, (m + 1) // 2) + 64)
    along = _split.join(split, halves, nb, 4, ws)
    del halves  # copied into ws, and emptied by the join
    if along is None:
        raise KernelFailure("the pieces of a split domain could not be joined along their chord")
    ws.cnt[0] = n
    ws.cnt[1] = m
    ws.cnt[4] = m
    ws.RS[:] = rs
    # each piece is constrained Delaunay; across the chord a side may not be: flips from the elements on it
    ws.STK[: len(along)] = along
    _lawson(ws, len(along))
    return ws, {"boundary": boundary}


def _refined_piece(K, size, options: dict, loops) -> tuple[Workspace, dict]:
    """Steps 1 to 4 on one piece of a split domain (its loops at unit scale): the workspace after
    refinement, renumbered, and the steps' timings."""
    t_start = time.perf_counter()
    dom = prepare_domain(loops)
    field = make_size_field(size, dom.bbox)
    estimate = field.estimate_nodes(dom.area, dom.bbox)
    sin2_min = math.sin(math.radians(options["min_angle"])) ** 2
    timings = {}
    ws = _refined_whole(K, dom, field, estimate, options, True, sin2_min, t_start, timings, False)
    return ws, timings


def _describe(size, exp: int) -> str:
    if size is None:
        return "from the boundary spacing"
    if callable(size):
        return "field"
    return f"{float(np.ldexp(float(size), exp)):g}" if exp else f"{size!r}"


def _run_refine(ws: Workspace, field, params: np.ndarray, max_points: int, node_bound: int) -> None:
    """Run the refinement sweep, growing the arrays whenever the kernel asks for room."""
    while True:
        status = _kernel().refine(ws.P, ws.T, ws.N, ws.C, ws.VT, ws.H, ws.MARK, ws.BLK, ws.CA, ws.CB, ws.CO, ws.CC,
                         ws.FREE, ws.NEWT, ws.cnt, ws.Q, ws.INQ, ws.qs, field.G, field.GP, ws.BT, ws.BN, ws.BH,
                         ws.BGT, ws.BAD, params, ws.RS)
        if status == st.FULL_POINTS:
            ws.grow_points()
        elif status == st.FULL_TRIANGLES:
            ws.grow_triangles()
        elif status == st.MAX_POINTS and node_bound >= max_points:
            raise TooManyPoints(f"refinement reached max_points={max_points:,} nodes; use a larger size")
        elif status == st.MAX_POINTS:
            raise KernelFailure(f"refinement did not end within {node_bound:,} nodes (8 times the expected count)")
        elif status != st.OK:
            raise _fail(status, "refinement")
        else:
            return


_NO_RECORD = np.empty(0, dtype=np.int32)  # lawson's list of flipped elements, when none is kept
_EVERY_NODE = np.empty(0, dtype=np.int64)  # smooth_pass's node list (with a count of -1) for a sweep over them all


def _repair_sweep(ws: Workspace, n_fixed: int, n_points: int, relaxation: float, sin2_min: float, min_angle: float,
                  TG: np.ndarray, TS: np.ndarray, ring: np.ndarray, scratch: np.ndarray) -> None:
    """After the global sweeps: one more sweep over the nodes (from ``n_fixed`` on) of the triangles still
    badly shaped (``REPAIR_GAMMA``, ``REPAIR_ANGLE_MARGIN``; ``TG`` / ``TS`` current), then Delaunay flips
    around the moved ones."""
    K = _kernel()
    sin2_repair = math.sin(math.radians(min(60.0, min_angle + REPAIR_ANGLE_MARGIN))) ** 2
    nodes = np.empty(n_points, dtype=np.int64)
    mark = np.zeros(ws.P.shape[0], dtype=np.uint8)
    count = K.repair_nodes(ws.T, int(ws.cnt[1]), TG, TS, n_fixed, n_points, REPAIR_GAMMA, sin2_repair, mark, nodes)
    if count == 0:
        return
    _, moved, _, n_stack = K.smooth_pass(ws.P, ws.T, ws.N, ws.VT, n_fixed, n_points, nodes, count, relaxation,
                                         sin2_min, SMOOTH_GAMMA_FLOOR, ring, 256, ws.STK, TG, TS, scratch)
    if moved > 0:
        _lawson_around_moves(ws, n_stack)


def _lawson_around_moves(ws: Workspace, n_stack: int) -> int:
    """Delaunay flips from the triangles a smoothing pass listed around its moved nodes (``ws.STK``), or from
    every triangle when they did not all fit on the stack."""
    if n_stack >= ws.STK.shape[0]:
        return _lawson_all(ws)
    return _lawson(ws, n_stack)


#: a triangle with gamma above this has every angle below 90 degrees (gamma = 8 sin(A/2) sin(B/2) sin(C/2)
#: is at most 0.8285 once an angle reaches 90, at 90-45-45): a side between two such triangles faces two
#: acute angles, whose sum is below 180 degrees, so it is locally Delaunay
SURELY_ACUTE_GAMMA = 0.85


def _lawson_shaped(ws: Workspace, TG: np.ndarray, flipped: np.ndarray = _NO_RECORD) -> int:
    """``_lawson_all`` when ``TG`` holds every live triangle's gamma (the smoothing's cache): the flips start
    from the triangles that are not surely acute only. Every side that may fail the empty-circle test has
    such a triangle on one side, which tests it; a side between two surely acute ones passes (the flips
    decide the same as from every triangle)."""
    high = int(ws.cnt[1])
    start = np.flatnonzero((ws.T[:high, 0] >= 0) & (TG[:high] <= SURELY_ACUTE_GAMMA))
    ws.STK[: len(start)] = start
    return _lawson(ws, len(start), flipped)


def _lawson_all(ws: Workspace, flipped: np.ndarray = _NO_RECORD) -> int:
    live = ws.live_triangles()
    ws.STK[: len(live)] = live
    return _lawson(ws, len(live), flipped)


def _lawson(ws: Workspace, n_stack: int, flipped: np.ndarray = _NO_RECORD) -> int:
    """Delaunay flips starting from the triangles in ``ws.STK[:n_stack]``; returns the number of flips.
    The triangles of each flip go to ``flipped`` while there is room (see ``kernel.constrain.lawson``)."""
    ws.INQ[:] = 0
    status, flips = _kernel().lawson(ws.P, ws.T, ws.N, ws.C, ws.VT, ws.STK, ws.INQ, n_stack,
                                     64 * (int(ws.cnt[4]) + 16), flipped)
    if status != st.OK:
        raise _fail(status, "Delaunay flips")
    return int(flips)


def _integral_inverse_square(P: np.ndarray, tri: np.ndarray, H: np.ndarray) -> np.ndarray:
    """Integral of 1 / h^2 over each triangle for h linear between its corner values (exact).

    With F(h) = -ln h (F'' = 1 / h^2), the integral is 2 A F[h0, h1, h2], the second divided difference,
    evaluated with its limits where corner values coincide. ``P`` holds 2D or 3D points.
    """
    a, b, c = P[tri[:, 0]], P[tri[:, 1]], P[tri[:, 2]]
    e1, e2 = b - a, c - a
    if P.shape[1] == 2:
        area = 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    else:
        area = 0.5 * np.linalg.norm(np.cross(e1, e2), axis=1)
    h = np.sort(H[tri], axis=1)
    x0, x1, x2 = h[:, 0], h[:, 1], h[:, 2]

    def first(u, v):
        d = v - u
        with np.errstate(divide="ignore", invalid="ignore"):
            r = -np.log(v / u) / d
        return np.where(np.abs(d) <= 1e-7 * u, -1.0 / u + d / (2.0 * u * u), r)

    with np.errstate(divide="ignore", invalid="ignore"):
        second = (first(x1, x2) - first(x0, x1)) / (x2 - x0)
    second = np.where(x2 - x0 <= 1e-6 * x0, 1.0 / (2.0 * x1 * x1), second)
    return 2.0 * area * second


def _min_incident_edge(P: np.ndarray, tri: np.ndarray, n: int) -> np.ndarray:
    """Eq. (5): d_P = min length of the sides meeting at node P (nodes 0..n-1)."""
    e = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
    length = np.hypot(*(P[e[:, 0]] - P[e[:, 1]]).T)
    d = np.full(P.shape[0], np.inf)
    np.minimum.at(d, e[:, 0], length)
    np.minimum.at(d, e[:, 1], length)
    return d[:n]


def _arrays(ws: Workspace):
    """Live triangles, NEXT and points with dead slots and the four fictitious nodes dropped."""
    nb = ws.n_fixed
    n = int(ws.cnt[0])
    tri, nbr = _kernel().compact_elements(ws.T, ws.N, int(ws.cnt[1]), nb, 4)
    points = np.concatenate([ws.P[:nb], ws.P[nb + 4 : n]])
    H = np.concatenate([ws.H[:nb], ws.H[nb + 4 : n]])
    return points, tri, nbr, H


def _compact(ws: Workspace, dom, field, timings, exp: int = 0) -> Mesh2D:
    """The result value: dead slots and fictitious nodes dropped, KLM and NEXT renumbered, scaled back."""
    points, tri, nbr, H = _arrays(ws)
    if not field.implicit:
        H = field.at(points)
    if exp:
        points = np.ldexp(points, exp)
        points[: ws.n_fixed] = dom.points  # identical already (exact scaling); the input, to the bit
        H = np.ldexp(H, exp)
    return Mesh2D(
        points=points,
        triangles=tri,
        neighbors=nbr,
        boundary=dom.segments.astype(np.int64),
        boundary_loop=dom.segment_loop.astype(np.int64),
        n_boundary_nodes=ws.n_fixed,
        node_size=H,
        info={"timings": timings, "n_holes": len(dom.loop_offsets) - 2, "domain_area": dom.area},
    )


def _check(ws: Workspace, dom, *, delaunay: bool, stage: str) -> None:
    from .kernel.checks import check_mesh

    points, tri, nbr, _ = _arrays(ws)
    try:
        check_mesh(points, tri, nbr, dom.segments, delaunay=delaunay, area=dom.area,
                   n_holes=len(dom.loop_offsets) - 2)
    except KernelFailure as exc:
        raise KernelFailure(f"after {stage}: {exc}") from exc
