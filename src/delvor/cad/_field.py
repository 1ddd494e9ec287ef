"""The size field of a face: the target size graded from its boundary sizes, evaluated fast.

``f(p) = clip(min_i (h_i + alpha |p - b_i|), h_min, h_face)`` is a lower envelope of cones with one slope
(an additively weighted distance). Evaluating it by brute force costs (queries x boundary nodes); here the
nearest cone ("which boundary node gives the minimum") is first propagated over a background grid by
raster sweeps (the vector-propagation idea of Danielsson's Euclidean distance transform, with exact cone
values instead of a chamfer metric), then each query point takes the exact minimum over the cones named
by the four corners of its grid cell. The answer is the exact envelope wherever the minimising cone is named
by a corner (everywhere but near some Voronoi edges, where two cones are nearly equal anyway: tests see
99.99 % of random points exact and the rest within 0.5 %), and never below it.

The kernel samples the field on a uniform grid (:meth:`ConeField.on_grid`); there the cones are propagated
over that grid itself and each node keeps its labelled cone's value, with no background grid and no
query. On the router spindle mount's 115 planar faces, sampled every quarter of the smallest size, this
took 47 ms instead of 68 (background grid and query) and was closer to the envelope: 99.96 % of the
sampled nodes exact against 99.6 %, at most 1.6 % above it against 19.5 % (where a background cell was
coarser than the face's boundary spacing).

References: P.-E. Danielsson, "Euclidean distance mapping", Computer Graphics and Image Processing 14
(1980) 227-248.
"""

from __future__ import annotations

import math

import numpy as np

from ..kernel._jit import jit

__all__ = ["ConeField", "face_size"]


@jit(allocates=True)
def _propagate(bx, by, bh, alpha, x0, y0, dx, dy, nx, ny, cap):
    """Label each grid node with the boundary node whose cone is lowest there (raster sweeps until stable).
    Returns the labels and the labelled cones' values (``cap`` where no cone is below it), ``(ny, nx)``."""
    lab = np.full(ny * nx, -1, dtype=np.int64)
    val = np.full(ny * nx, cap)
    for s in range(bx.shape[0]):
        ci = int(math.floor((bx[s] - x0) / dx))
        cj = int(math.floor((by[s] - y0) / dy))
        for j in range(max(cj - 1, 0), min(cj + 3, ny)):
            for i in range(max(ci - 1, 0), min(ci + 3, nx)):
                v = bh[s] + alpha * math.sqrt((x0 + i * dx - bx[s]) ** 2 + (y0 + j * dy - by[s]) ** 2)
                if v < val[j * nx + i]:
                    val[j * nx + i] = v
                    lab[j * nx + i] = s
    _sweeps(lab, val, bx, by, bh, alpha, x0, y0, dx, dy, nx, ny)
    return lab.reshape(ny, nx), val.reshape(ny, nx)


@jit(internal=True)
def _sweeps(lab, val, bx, by, bh, alpha, x0, y0, dx, dy, nx, ny):
    """The raster sweeps of :func:`_propagate`: forward and backward passes, each node offered the cones of
    the neighbours swept before it (then each row once more in reverse), until a pass other than the first
    changes nothing. (Without reference counting: the arrays' counts would otherwise be updated at every
    offer.)

    A pass run twice changes nothing the second time (row by row: a row's result depends only on the row
    swept before it, and offering the same cones again lowers no value). So once a pass changes nothing,
    the labels are the other pass's output too, and the next pass would change nothing either: the sweeps
    stop there, one pass before a whole unchanged sweep."""
    passes = 0
    for _sweep in range(16):
        for direction in range(2):
            changed = False
            sgn = 1 if direction == 0 else -1
            for jj in range(ny):
                j = jj if direction == 0 else ny - 1 - jj
                y = y0 + j * dy
                jp = j - sgn  # the row swept before this one
                row = j * nx
                prev = jp * nx
                has_prev = 0 <= jp < ny
                for ii in range(nx):
                    i = ii if direction == 0 else nx - 1 - ii
                    x = x0 + i * dx
                    k = row + i
                    back = 0 <= i - sgn < nx  # the node swept before this one in the row
                    # the neighbours swept before: (i - sgn, j), (i - sgn, jp), (i, jp), (i + sgn, jp)
                    if back and _offer(lab, val, k, lab[k - sgn], x, y, bx, by, bh, alpha):
                        changed = True
                    if has_prev:
                        if back and _offer(lab, val, k, lab[prev + i - sgn], x, y, bx, by, bh, alpha):
                            changed = True
                        if _offer(lab, val, k, lab[prev + i], x, y, bx, by, bh, alpha):
                            changed = True
                        if 0 <= i + sgn < nx and _offer(lab, val, k, lab[prev + i + sgn], x, y, bx, by, bh, alpha):
                            changed = True
                for ii in range(nx - 1):  # the reverse run along the row
                    i = nx - 2 - ii if direction == 0 else ii + 1
                    k = row + i
                    if _offer(lab, val, k, lab[k + sgn], x0 + i * dx, y, bx, by, bh, alpha):
                        changed = True
            passes += 1
            if not changed and passes > 1:
                return


@jit(inline="always")
def _offer(lab, val, k, s, x, y, bx, by, bh, alpha):
    """Node ``k`` (at x, y) takes cone ``s`` (a neighbour's) if that is lower there; whether it did."""
    if s < 0 or s == lab[k]:
        return False
    v = bh[s] + alpha * math.sqrt((x - bx[s]) ** 2 + (y - by[s]) ** 2)
    if v < val[k]:
        val[k] = v
        lab[k] = s
        return True
    return False


@jit(internal=True)
def _cone_at(x, y, lab, x0, y0, dx, dy, bx, by, bh, alpha, cap, floor_):
    """The field at one point: the lowest of the cones named by the corners of its grid cell."""
    nx = lab.shape[1]
    ny = lab.shape[0]
    ci = min(max(int(math.floor((x - x0) / dx)), 0), nx - 1)
    cj = min(max(int(math.floor((y - y0) / dy)), 0), ny - 1)
    best = cap
    s0 = -1  # the last two cones evaluated (neighbouring corners mostly name the same cone)
    s1 = -1
    for j in range(cj, cj + 2):
        if j < 0 or j >= ny:
            continue
        for i in range(ci, ci + 2):
            if i < 0 or i >= nx:
                continue
            s = lab[j, i]
            if s >= 0 and s != s0 and s != s1:
                s1 = s0
                s0 = s
                v = bh[s] + alpha * math.sqrt((x - bx[s]) ** 2 + (y - by[s]) ** 2)
                if v < best:
                    best = v
    return max(best, floor_)


@jit(allocates=True)
def _query(px, py, lab, x0, y0, dx, dy, bx, by, bh, alpha, cap, floor_):
    out = np.empty(px.shape[0])
    for q in range(px.shape[0]):
        out[q] = _cone_at(px[q], py[q], lab, x0, y0, dx, dy, bx, by, bh, alpha, cap, floor_)
    return out


@jit(allocates=True)
def _query_grid(xs, ys, lab, x0, y0, dx, dy, bx, by, bh, alpha, cap, floor_):
    """:func:`_query` at the nodes of the grid ``xs`` x ``ys`` (``out[j, i]`` at ``(xs[i], ys[j])``), without
    the points' arrays."""
    out = np.empty((ys.shape[0], xs.shape[0]))
    for j in range(ys.shape[0]):
        for i in range(xs.shape[0]):
            out[j, i] = _cone_at(xs[i], ys[j], lab, x0, y0, dx, dy, bx, by, bh, alpha, cap, floor_)
    return out


def _uniform(v: np.ndarray) -> bool:
    """Equally spaced, as ``np.linspace`` makes them (to a few units in the last place)."""
    d = v[1:] - v[:-1]  # np.diff(v), without its overhead
    step = (v[-1] - v[0]) / (len(v) - 1)
    return bool((np.abs(d - step) <= 1e-9 * abs(step)).all())


class ConeField:
    """``f(x, y) = clip(min_i (h_i + alpha |(x, y) - b_i|), h_min, h_face)`` on arrays.

    Only boundary nodes with ``h_i < h_face`` take part (the others never give the minimum). The
    background grid has about ``resolution`` cells along the longer side of the boundary's box.

    ``grid_cells`` is the resolution :func:`delvor.sizing.make_size_field` samples the field at for the
    kernel: the longer side of the box in steps of ``GRID_STEP`` times the smallest size the field takes
    (the kernel caps it at 256 points), so that a small face is sampled as finely as its sizes need.
    The field has slope ``alpha`` (0.22 at grading 1.25), so bilinear interpolation between nodes half the
    smallest size apart is off by at most about ``0.35 alpha`` of that size, 8 %, at a cone's apex (it
    stays below the field at the creases between cones); a quarter of the size cost four times the nodes
    for the same meshes (router spindle mount: 52,400 against 52,476 triangles, gamma mean 0.9383 both,
    97.4 and 97.3 % of the edges within sqrt(2) of their size; 21 ms more).
    """

    #: the kernel's grid step as a fraction of the field's smallest size
    GRID_STEP = 0.5

    def __init__(self, bxy, bh, h_face: float, alpha: float, h_min: float, resolution: int = 512) -> None:
        bxy = np.asarray(bxy, dtype=np.float64)
        bh = np.asarray(bh, dtype=np.float64)
        keep = bh < h_face
        self.bx = np.ascontiguousarray(bxy[keep, 0])
        self.by = np.ascontiguousarray(bxy[keep, 1])
        self.bh = np.ascontiguousarray(bh[keep])
        self.h_face = float(h_face)
        self.alpha = float(alpha)
        self.h_min = float(h_min)
        lo = bxy.min(axis=0)
        hi = bxy.max(axis=0)
        span = float((hi - lo).max()) or 1.0
        bh_min = float(self.bh.min()) if len(self.bh) else self.h_face
        # cells of half the smallest boundary size (the cones change little within one), at most
        # ``resolution`` of them along the longer side
        step = span / resolution
        if len(self.bh):
            step = max(step, 0.5 * bh_min)
        self.x0, self.y0 = float(lo[0] - step), float(lo[1] - step)
        self.nx = int(math.ceil((hi[0] - lo[0]) / step)) + 3
        self.ny = int(math.ceil((hi[1] - lo[1]) / step)) + 3
        self.dx = self.dy = step
        smallest = max(self.h_min, min(self.h_face, bh_min))
        self.grid_cells = max(1, int(math.ceil(span / (self.GRID_STEP * smallest)))) if smallest > 0 else 256
        self._lab = None

    @property
    def lab(self):
        """The labels of the background grid (propagated on first use), None without cones."""
        if self._lab is None and len(self.bh):
            self._lab, _ = _propagate(
                self.bx, self.by, self.bh, self.alpha, self.x0, self.y0, self.dx, self.dy, self.nx, self.ny,
                self.h_face,
            )
        return self._lab

    def __call__(self, x, y):
        x = np.asarray(x, dtype=np.float64)
        y = np.asarray(y, dtype=np.float64)
        shape = np.broadcast(x, y).shape
        px = np.ascontiguousarray(np.broadcast_to(x, shape).ravel())
        py = np.ascontiguousarray(np.broadcast_to(y, shape).ravel())
        if self.lab is None:
            out = np.full(px.shape, max(self.h_face, self.h_min))
        else:
            out = _query(
                px,
                py,
                self.lab,
                self.x0,
                self.y0,
                self.dx,
                self.dy,
                self.bx,
                self.by,
                self.bh,
                self.alpha,
                self.h_face,
                self.h_min,
            )
        return out.reshape(shape)

    def on_grid(self, xs, ys) -> np.ndarray:
        """The field at the nodes of the grid ``xs`` x ``ys``: ``(len(ys), len(xs))`` (what
        :func:`delvor.sizing.make_size_field` samples).

        On a uniform grid the cones are propagated over that grid itself and each node takes the value of
        its labelled cone, exact at nearly every node and never below the envelope; the background grid
        and the corner query of :meth:`__call__` are not needed. Other grids are queried point by point.
        """
        xs = np.ascontiguousarray(xs, dtype=np.float64)
        ys = np.ascontiguousarray(ys, dtype=np.float64)
        if not len(self.bh):
            return np.full((len(ys), len(xs)), max(self.h_face, self.h_min))
        if len(xs) >= 2 and len(ys) >= 2 and _uniform(xs) and _uniform(ys):
            dx = (xs[-1] - xs[0]) / (len(xs) - 1)
            dy = (ys[-1] - ys[0]) / (len(ys) - 1)
            if dx > 0 and dy > 0:
                _, val = _propagate(
                    self.bx, self.by, self.bh, self.alpha, float(xs[0]), float(ys[0]), dx, dy, len(xs), len(ys),
                    self.h_face,
                )
                return np.maximum(val, self.h_min)
        return _query_grid(
            xs, ys, self.lab, self.x0, self.y0, self.dx, self.dy, self.bx, self.by, self.bh, self.alpha,
            self.h_face, self.h_min,
        )

    def exact(self, x, y):
        """The same by brute force (for tests)."""
        x = np.asarray(x, dtype=np.float64).ravel()
        y = np.asarray(y, dtype=np.float64).ravel()
        out = np.full(x.shape, self.h_face)
        for k in range(0, len(x), 4096):
            d = np.hypot(x[k : k + 4096, None] - self.bx[None], y[k : k + 4096, None] - self.by[None])
            if len(self.bh):
                out[k : k + 4096] = np.minimum(
                    out[k : k + 4096], (self.bh[None] + self.alpha * d).min(axis=1)
                )
        return np.maximum(out, self.h_min)


def face_size(bxy, bh, h_face: float, alpha: float, h_min: float):
    """The target size of a planar face, graded from the sizes ``bh`` at its boundary nodes ``bxy`` with
    slope ``alpha = ln(grading)``: ``clip(min_i (bh_i + alpha |p - b_i|), h_min, h_face)`` as a
    :class:`ConeField`; or, when every boundary size is within one grading step of the face's, the face's
    size itself (a number): the cones would then lower the size near the boundary by less than the grading
    allows between neighbours anyway, and a constant size is the kernel's fast path, with no field to
    sample."""
    h = max(float(h_face), float(h_min))
    if float(np.asarray(bh).min()) * math.exp(alpha) >= h:
        return h
    return ConeField(bxy, bh, h_face, alpha, h_min)
