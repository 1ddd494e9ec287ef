"""The 2D input layer: boundary loops in, a validated :class:`Domain` out.

:func:`prepare_domain` accepts

* a sequence of ``(n_i, 2)`` array-likes: the first loop is the outer boundary, the others are holes;
* a single ``(n, 2)`` array-like (one loop, no holes);
* a polygon object with ``.exterior.coords`` and ``.interiors`` (a shapely ``Polygon``, for example).

Either orientation is accepted for every loop. A loop whose last node equals its first (the closed-ring
convention) loses that repeated node. Nodes are never moved or reordered: a loop with the wrong
orientation keeps its node order and gets its segments reversed instead.

Validation raises a :class:`~delvor.errors.MeshError` subclass whose message names the loop, the
segment or node (index within the loop and global index) and the coordinates involved:

* :class:`~delvor.errors.InvalidInput`: wrong type, shape or dtype, no loop, fewer than 3 nodes in a
  loop, NaN / infinite or masked coordinates, coordinates too large for exact arithmetic, a domain too
  small for float64 areas;
* :class:`~delvor.errors.DuplicateNodes`: two nodes with equal coordinates (within or across loops);
* :class:`~delvor.errors.InvalidGeometry`: a loop with zero area, a hole outside the outer loop or
  inside another hole, the outer loop inside a hole;
* :class:`~delvor.errors.SelfIntersection`: two segments crossing, touching or overlapping, within a
  loop or between loops (adjacent segments may share only their common node).

All geometric decisions use exact sign tests. Loop orientation is decided exactly at each loop's lowest
node (a convex corner); :func:`loop_area` gives the same sign whenever its rounding allows.

A :class:`Domain` passed to :func:`prepare_domain` is returned as is.
"""

from __future__ import annotations

import itertools
import math
import numbers
from collections.abc import Mapping, Set
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from .errors import DuplicateNodes, InvalidGeometry, InvalidInput, SelfIntersection

# the compiled checks (kernel/intersect.py, numba) are imported by the functions that call them, on
# first use: ``import delvor`` stays free of numba

__all__ = ["MAX_COORDINATE", "MIN_EXTENT", "Domain", "loop_area", "prepare_domain"]

#: Largest accepted coordinate magnitude: products of coordinate differences must stay finite for the
#: exact predicates.
MAX_COORDINATE = 1e150

#: Smallest accepted extent of a domain (the longer side of its bounding box): below it areas and squared
#: lengths underflow float64 (a unit square scaled by 1e-162 has the area 0.0).
MIN_EXTENT = 1e-150


@dataclass(frozen=True, eq=False)
class Domain:
    """A validated planar domain: one outer loop and its holes, as nodes and oriented segments.

    ``points`` holds all loops' nodes concatenated in input order (unmoved). Loop ``k`` owns the nodes
    ``loop_offsets[k]:loop_offsets[k + 1]`` and the segments with the same index range; its segment ``t``
    joins its nodes ``t`` and ``t + 1`` (cyclically), oriented so that the domain lies on the left
    (outer loop counter-clockwise, holes clockwise).
    """

    points: np.ndarray
    segments: np.ndarray
    segment_loop: np.ndarray
    loop_offsets: np.ndarray
    area: float
    bbox: tuple

    @property
    def n_loops(self) -> int:
        return int(self.loop_offsets.shape[0] - 1)

    def loop_points(self, k: int) -> np.ndarray:
        """The nodes of loop ``k`` (a view of :attr:`points`)."""
        return self.points[self.loop_offsets[k] : self.loop_offsets[k + 1]]

    def __repr__(self) -> str:
        return (
            f"Domain(nodes={self.points.shape[0]}, loops={self.n_loops}, area={self.area!r}, "
            f"bbox={self.bbox!r})"
        )


def loop_area(points) -> float:
    """Signed (shoelace) area of the closed loop through ``points``: > 0 if counter-clockwise."""
    from .kernel import intersect as _k

    p = np.ascontiguousarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 2:
        raise InvalidInput(f"loop_area expects an (n, 2) array, got shape {p.shape}")
    if p.shape[0] < 3:
        return 0.0
    return float(_k.loop_areas(p, np.array([0, p.shape[0]], dtype=np.int64))[0])


# --------------------------------------------------------------------------------------------------
# Reading the input
# --------------------------------------------------------------------------------------------------


def _is_polygon(obj) -> bool:
    return hasattr(obj, "exterior") and hasattr(obj, "interiors")


def _nesting(obj) -> int:
    """How deep ``obj`` nests sequences (0 for a scalar), following first elements."""
    depth = 0
    while True:
        if isinstance(obj, np.ndarray):
            return depth + obj.ndim
        if (isinstance(obj, (str, bytes, Mapping, Set)) or not hasattr(obj, "__len__")
                or not hasattr(obj, "__getitem__")):
            return depth
        depth += 1
        if len(obj) == 0:
            return depth
        obj = obj[0]


def _raw_loops(loops) -> list:
    if loops is None:
        raise InvalidInput("no boundary given (got None); expected loops of (n, 2) coordinates")
    if _is_polygon(loops):
        exterior = loops.exterior
        coords = getattr(exterior, "coords", None)
        if coords is None:
            raise InvalidInput("polygon exterior has no coordinates")
        rings = [coords]
        for h, ring in enumerate(loops.interiors):
            rc = getattr(ring, "coords", None)
            if rc is None:
                raise InvalidInput(f"polygon interior {h} (loop {h + 1}) has no coordinates")
            rings.append(rc)
        if len(np.asarray(rings[0])) == 0:
            raise InvalidInput("polygon is empty")
        return rings
    if isinstance(loops, np.ndarray):
        if loops.ndim == 2:
            return [loops]
        if loops.ndim == 3:
            return list(loops)
        raise InvalidInput(
            f"expected an (n, 2) array (one loop) or a sequence of (n_i, 2) loops, got an array of shape "
            f"{loops.shape}"
        )
    if isinstance(loops, (str, bytes, Mapping, Set)):
        raise InvalidInput(
            f"expected a sequence of (n_i, 2) loops, an (n, 2) array or a polygon, got {type(loops).__name__}"
        )
    try:
        items = list(loops)
    except TypeError:
        raise InvalidInput(
            f"expected a sequence of (n_i, 2) loops, an (n, 2) array or a polygon, got {type(loops).__name__}"
        ) from None
    if not items:
        raise InvalidInput("no boundary given: the sequence of loops is empty")
    first = items[0]
    if _is_polygon(first):
        raise InvalidInput("a sequence of polygons is not supported: pass one polygon or a list of loops")
    if hasattr(first, "coords") and not isinstance(first, np.ndarray):
        return items  # rings (objects with .coords)
    if _nesting(first) == 1:
        return [items]  # a single loop given as a list of (x, y) pairs
    return items


def _plain_loops(loops) -> bool:
    """Loops that :func:`_loop_array` would return unchanged: a list or tuple of C-contiguous (n, 2)
    float64 arrays with n >= 3 whose last node is not the first again (values are checked later anyway)."""
    if type(loops) not in (list, tuple) or not loops:
        return False
    for a in loops:
        if type(a) is not np.ndarray or a.dtype != np.float64 or a.ndim != 2 or a.shape[1] != 2:
            return False
        if a.shape[0] < 3 or not a.flags.c_contiguous or (a[-1, 0] == a[0, 0] and a[-1, 1] == a[0, 1]):
            return False
    return True


def _loop_array(k: int, raw) -> np.ndarray:
    """Loop ``k`` as a C-contiguous (n, 2) float64 array, closing node dropped. Values are checked
    afterwards, on all loops at once (:func:`_check_values`)."""
    if hasattr(raw, "coords") and not isinstance(raw, np.ndarray):
        raw = raw.coords
    if isinstance(raw, (str, bytes, Mapping, Set)) or raw is None:
        raise InvalidInput(f"loop {k}: expected an (n, 2) array of coordinates, got {type(raw).__name__}")
    if isinstance(raw, np.ma.MaskedArray) and np.ma.getmaskarray(raw).any():
        mask = np.ma.getmaskarray(raw)
        idx = int(np.flatnonzero(mask.reshape(mask.shape[0], -1).any(axis=1))[0]) if mask.ndim else 0
        raise InvalidInput(f"loop {k} node {idx} has a masked coordinate; drop or fill masked nodes first")
    try:
        arr = np.asarray(raw)
    except (ValueError, TypeError) as exc:
        raise InvalidInput(f"loop {k}: cannot be read as an (n, 2) array of numbers ({exc})") from None
    if arr.dtype.kind == "O":
        flat = arr.ravel()
        for idx, v in enumerate(flat):
            if not isinstance(v, numbers.Real) or isinstance(v, (bool, np.bool_)):
                where = f" (node {idx // 2})" if arr.ndim == 2 and arr.shape[-1] == 2 else ""
                raise InvalidInput(
                    f"loop {k}: coordinates must be real numbers, got {type(v).__name__} {v!r}{where}"
                )
        try:
            arr = arr.astype(np.float64)
        except (OverflowError, ValueError, TypeError) as exc:
            raise InvalidInput(f"loop {k}: coordinates cannot be converted to float64 ({exc})") from None
    elif arr.dtype.kind not in "iuf":
        raise InvalidInput(f"loop {k}: coordinates must be real numbers, got dtype {arr.dtype}")
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise InvalidInput(f"loop {k}: expected an (n, 2) array of x, y coordinates, got shape {arr.shape}")
    arr = np.ascontiguousarray(arr, dtype=np.float64)
    n = arr.shape[0]
    closed = n >= 2 and arr[-1, 0] == arr[0, 0] and arr[-1, 1] == arr[0, 1]
    if closed:
        arr = arr[:-1]
        n -= 1
    if n < 3:
        note = " once its repeated closing node is dropped" if closed else ""
        raise InvalidInput(f"loop {k} has {n} node{'s' if n != 1 else ''}{note}; a loop needs at least 3")
    return arr


def _check_values(points, offsets, lo_xy, hi_xy) -> None:
    """NaN, infinite and too large coordinates, reported at the first offending node (``lo_xy``, ``hi_xy``:
    the per-axis minima and maxima of ``points``, NaN wherever a NaN is)."""
    lo = float(lo_xy.min()) if points.size else 0.0
    hi = float(hi_xy.max()) if points.size else 0.0
    if math.isfinite(lo) and math.isfinite(hi) and max(-lo, hi) <= MAX_COORDINATE:
        return  # the common case: one pass, no per-node work
    finite = np.isfinite(points).all(axis=1)
    if not finite.all():
        g = int(np.argmin(finite))
        k = int(np.searchsorted(offsets, g, side="right") - 1)
        raise InvalidInput(
            f"loop {k} node {g - int(offsets[k])} (global node {g}) has a non-finite coordinate "
            f"{_xy(points[g])}"
        )
    g = int(np.argmax((np.abs(points) > MAX_COORDINATE).any(axis=1)))
    k = int(np.searchsorted(offsets, g, side="right") - 1)
    raise InvalidInput(
        f"loop {k} node {g - int(offsets[k])} (global node {g}) has a coordinate larger than "
        f"{MAX_COORDINATE:g} in magnitude {_xy(points[g])}"
    )


def _check_extent(lo, hi) -> None:
    """A domain smaller than :data:`MIN_EXTENT` (its areas would underflow float64); ``lo``, ``hi``: the
    corners of its bounding box."""
    span = float(max(hi[0] - lo[0], hi[1] - lo[1]))
    if span < MIN_EXTENT:
        raise InvalidInput(
            f"the domain is too small for float64 arithmetic: its bounding box from {_xy(lo)} to {_xy(hi)} "
            f"spans {span!r}, less than {MIN_EXTENT:g} (areas would underflow); scale the coordinates up"
        )


# --------------------------------------------------------------------------------------------------
# Messages
# --------------------------------------------------------------------------------------------------


def _fmt(v) -> str:
    return repr(float(v))


def _xy(p) -> str:
    return f"({_fmt(p[0])}, {_fmt(p[1])})"


class _Where:
    """Maps global node / segment indices to (loop, index within the loop) and describes them."""

    def __init__(self, points, segments, offsets):
        self.points = points
        self.segments = segments
        self.offsets = offsets

    def loop_of(self, g: int) -> int:
        return int(np.searchsorted(self.offsets, g, side="right") - 1)

    def node(self, g: int) -> str:
        k = self.loop_of(g)
        return f"loop {k} node {g - int(self.offsets[k])} (global node {g}) at {_xy(self.points[g])}"

    def segment(self, s: int) -> str:
        k = self.loop_of(s)
        o = int(self.offsets[k])
        a, b = (int(v) for v in self.segments[s])
        return (
            f"loop {k} segment {s - o} (global segment {s}, loop nodes {a - o}->{b - o}, global nodes "
            f"{a}->{b}, from {_xy(self.points[a])} to {_xy(self.points[b])})"
        )


def _crossing_point(points, segments, i, j):
    """The crossing point of segments i and j, computed exactly and rounded."""
    a, b = (points[int(v)] for v in segments[i])
    c, d = (points[int(v)] for v in segments[j])
    ax, ay, bx, by = (Fraction(float(v)) for v in (a[0], a[1], b[0], b[1]))
    cx, cy, dx, dy = (Fraction(float(v)) for v in (c[0], c[1], d[0], d[1]))
    den = (bx - ax) * (dy - cy) - (by - ay) * (dx - cx)
    t = ((cx - ax) * (dy - cy) - (cy - ay) * (dx - cx)) / den
    return (float(ax + t * (bx - ax)), float(ay + t * (by - ay)))


def _intersection_error(points, segments, offsets, i, j) -> SelfIntersection:
    from .kernel import intersect as _k

    where = _Where(points, segments, offsets)
    rel, node = _k.segment_relation(points, segments, i, j)
    first, second = where.segment(i), where.segment(j)
    if rel == _k.REL_CROSS:
        p = _crossing_point(points, segments, i, j)
        text = f"{first} and {second} cross at {_xy(p)}"
    elif rel == _k.REL_TOUCH:
        p = tuple(points[node])
        text = f"{first} and {second} touch: {where.node(node)} lies on the other segment"
    elif rel == _k.REL_OVERLAP:
        p = tuple(points[node])
        text = (f"{first} and {second} are collinear and overlap: {where.node(node)} lies on the other "
                "segment")
    elif rel == _k.REL_FOLD:
        p = tuple(points[node])
        text = (f"{first} and {second} fold back onto each other: {where.node(node)} lies on the other "
                "segment")
    elif rel == _k.REL_SAME:
        p = tuple(points[int(segments[i, 0])])
        text = f"{first} and {second} join the same two nodes"
    else:  # pragma: no cover - zero-length segments are caught as duplicate nodes first
        p = tuple(points[int(segments[i, 0])])
        text = f"{first} and {second} meet (degenerate segment)"
    exc = SelfIntersection(text)
    exc.segments = ((where.loop_of(i), i - int(offsets[where.loop_of(i)])),
                    (where.loop_of(j), j - int(offsets[where.loop_of(j)])))
    exc.point = (float(p[0]), float(p[1]))
    return exc


# --------------------------------------------------------------------------------------------------
# prepare_domain
# --------------------------------------------------------------------------------------------------


def prepare_domain(loops) -> Domain:
    """Validate boundary loops and return the :class:`Domain` they describe (see the module docs)."""
    from .kernel import intersect as _k

    if isinstance(loops, Domain):
        return loops
    if _plain_loops(loops):  # a list of (n, 2) float64 arrays, open (what the CAD faces pass): as given
        arrays = list(loops)
    else:
        arrays = [_loop_array(k, r) for k, r in enumerate(_raw_loops(loops))]
    nloops = len(arrays)
    sizes = [a.shape[0] for a in arrays]
    offsets = np.array([0, *itertools.accumulate(sizes)], dtype=np.int64)
    points = np.ascontiguousarray(np.concatenate(arrays, axis=0), dtype=np.float64)
    n = points.shape[0]
    # Coordinates, bounding box and segments in one compiled pass: segment t of loop k joins its nodes t
    # and t + 1 (cyclically), in input direction. Only a failure computes what its message needs.
    segments = np.empty((n, 2), dtype=np.int64)
    segment_loop = np.empty(n, dtype=np.int64)
    box = np.empty(4)
    spans = _k.check_coordinates(points, offsets, MAX_COORDINATE, MIN_EXTENT, segments, segment_loop, box)
    if not spans:  # a bad coordinate (raised here) or too small an extent (raised below, after duplicates)
        _check_values(points, offsets, points.min(axis=0), points.max(axis=0))
    where = _Where(points, segments, offsets)

    # few nodes / segments: the pairwise checks (faster there, and far cheaper to compile)
    small = n <= _k.PAIRWISE_MAX
    i, j = (_k.find_duplicate_pairwise if small else _k.find_duplicate)(points)
    if i >= 0:
        exc = DuplicateNodes(f"{where.node(i)} and {where.node(j)} coincide")
        exc.nodes = (int(i), int(j))
        raise exc
    if not spans:
        _check_extent(box[:2], box[2:])

    k = _k.first_collinear_loop(points, offsets)
    if k >= 0:
        raise InvalidGeometry(
            f"loop {k} has zero area: all its {sizes[k]} nodes (global nodes {int(offsets[k])}.."
            f"{int(offsets[k + 1]) - 1}) lie on one line"
        )

    i, j = (_k.find_intersection_pairwise if small else _k.find_intersection)(points, segments)
    if i >= 0:
        raise _intersection_error(points, segments, offsets, int(i), int(j))

    # Orientation: outer loop counter-clockwise, holes clockwise; reverse segments, never nodes.
    orient = _k.loop_orientations(points, offsets)
    if orient[0] != 1 or (nloops > 1 and bool((orient[1:] != -1).any())):
        wanted = np.full(nloops, -1, dtype=np.int64)
        wanted[0] = 1
        flip = np.repeat(orient != wanted, np.array(sizes, dtype=np.int64))
        segments[flip] = segments[flip][:, ::-1]

    if nloops > 1:
        # The loops no longer meet, so one node of each loop tells where the whole loop lies.
        q = offsets[:-1]
        qx = np.ascontiguousarray(points[q, 0])
        qy = np.ascontiguousarray(points[q, 1])
        in_outer, in_others = _k.locate_points(points, segments, segment_loop, qx, qy, segment_loop[q])
        if in_others.any() or not in_outer[1:].all():
            _nesting_error(points, segments, segment_loop, nloops, qx, qy, in_outer, in_others, where)

    areas = np.abs(_k.loop_areas(points, offsets))
    area = float(areas[0] - areas[1:].sum())
    if not (area > 0.0) or not np.isfinite(area):
        raise InvalidGeometry(f"the domain area (outer loop 0 minus holes) is not positive: {area!r}")
    return Domain(
        points=points,
        segments=segments,
        segment_loop=segment_loop,
        loop_offsets=offsets,
        area=area,
        bbox=tuple(box.tolist()),
    )


def _nesting_error(points, segments, segment_loop, nloops, qx, qy, in_outer, in_others, where) -> None:
    """Raise the error of loops that do not nest as one outer loop around disjoint holes (``in_outer``,
    ``in_others``: :func:`delvor.kernel.intersect.locate_points` of each loop's first node ``qx, qy``)."""
    from .kernel import intersect as _k

    q = where.offsets[:-1]

    def container(k):  # the lowest hole other than k containing loop k's first node
        par = _k.loop_parities(points, segments, segment_loop, nloops, qx[k], qy[k])
        par[0] = 0
        par[k] = 0
        return int(np.argmax(par))

    if in_others[0]:
        c = container(0)
        raise InvalidGeometry(
            f"the outer loop 0 lies inside hole loop {c}: its {where.node(0)} is inside loop {c} "
            "(the first loop must be the outer boundary)"
        )
    outside = np.flatnonzero(in_outer[1:] == 0)
    if outside.size:
        k = int(outside[0]) + 1
        raise InvalidGeometry(
            f"hole loop {k} lies outside the outer loop 0: its {where.node(int(q[k]))} is not inside loop 0"
        )
    k = int(np.flatnonzero(in_others[1:])[0]) + 1
    c = container(k)
    raise InvalidGeometry(f"hole loop {k} lies inside hole loop {c}: its {where.node(int(q[k]))} is inside loop {c}")
