"""Size fields: the paper's implicit spacing function, a uniform size, or a user callable f(x, y).

The kernel sees every explicit size field as a background grid of target edge lengths (bilinear
interpolation; a uniform size is a 1 x 1 grid). ``None`` selects the implicit spacing function of
eqs. (5)-(6): node spacings from the boundary triangulation, interpolated with area coordinates.

A callable is sampled on a grid of 256 points along the longer side of the domain's box. Two optional
attributes of the callable, which the CAD face size field has (:class:`delvor.cad._field.ConeField`):
``grid_cells``, an integer, the grid points it needs along the longer side (at most 256 are used), so that
a small face is not sampled at 256 x 256 points; and ``on_grid(xs, ys)``, the ``(len(ys), len(xs))`` values
at the nodes of the grid, asked for instead of the call on ``np.meshgrid(xs, ys)`` (the same values).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import InvalidSize

__all__ = ["SizeField", "make_size_field"]

_GRID_MAX = 256  # grid points along the longer side of the bounding box for a callable size


@dataclass(frozen=True)
class SizeField:
    """A size field in the kernel's form: grid G (ny, nx) over origin/steps GP; empty G = implicit."""

    G: np.ndarray
    GP: np.ndarray
    kind: str  # "implicit", "uniform" or "callable"

    @property
    def implicit(self) -> bool:
        return self.G.size == 0

    def at(self, xy: np.ndarray) -> np.ndarray:
        """Size at points (n, 2) (explicit fields only)."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        if self.G.shape == (1, 1):  # a uniform size: nothing to interpolate (and no kernel to compile)
            out = np.empty(len(xy))
            out.fill(self.G[0, 0])
            return out
        # writable as well as contiguous: numba types a read-only array apart and would compile the
        # kernel a second time for one (a Mesh2D's arrays are read-only); the flags read in a fraction of
        # np.require's time, which a CAD face pays twice
        if not (xy.flags.c_contiguous and xy.flags.writeable):
            xy = np.array(xy, dtype=np.float64, order="C")
        from .kernel.sizing_kernel import grid_sizes

        out = np.empty(len(xy))
        grid_sizes(self.G, self.GP, xy, out)
        return out

    def estimate_nodes(self, area: float, bbox) -> float:
        """Nodes an ideal mesh of equilateral triangles would need: 2 A / (sqrt(3) h^2) integrated."""
        if self.implicit:
            return 0.0
        if self.G.shape == (1, 1):  # a uniform size (the same value as the mean below, without numpy)
            h2 = float(self.G[0, 0]) ** 2 if abs(float(self.G[0, 0])) < 1e154 else math.inf
            return 2.0 * area * (1.0 / h2 if h2 > 0.0 else math.inf) / math.sqrt(3.0)
        with np.errstate(divide="ignore", over="ignore"):  # a size whose square underflows: infinitely many
            inv = (1.0 / self.G**2).sum() / self.G.size  # np.mean, to the bit, without its overhead
        return 2.0 * area * inv / math.sqrt(3.0)


def _linspace(start: float, stop: float, num: int) -> np.ndarray:
    """``np.linspace(start, stop, num)`` for floats and ``num >= 2``, to the bit (the same operations),
    without its generality (a tenth of its time: a face mesh samples its size field on two of them)."""
    y = np.arange(num, dtype=np.float64) * ((stop - start) / (num - 1))
    y += start
    y[-1] = stop
    return y


def _grid_cells(size) -> int:
    """Grid points along the longer side for a callable: its ``grid_cells`` (at most 256) if it has one, else
    256."""
    cells = getattr(size, "grid_cells", None)
    if isinstance(cells, (int, np.integer)) and not isinstance(cells, (bool, np.bool_)) and cells >= 1:
        return min(_GRID_MAX, int(cells))
    return _GRID_MAX


def _all_positive(values: np.ndarray) -> bool:
    """All values positive and finite (two reductions, no mask: the common case)."""
    return bool(values.size and float(values.min()) > 0 and float(values.max()) < math.inf)


def _check_positive(values: np.ndarray, what: str, at: tuple | None = None) -> None:
    """Raise InvalidSize at the first value that is not a positive finite number (``at``: the x and y
    arrays of the points, named in the message)."""
    if _all_positive(values):
        return
    bad = ~(np.isfinite(values) & (values > 0))
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        where = f" at ({at[0][k]:.6g}, {at[1][k]:.6g})" if at is not None else ""
        raise InvalidSize(f"{what} must be a positive finite number, got {float(values.ravel()[k])!r}{where}")


def make_size_field(size, bbox) -> SizeField:
    """Turn the user's ``size`` (None, a number or a callable) into a :class:`SizeField`."""
    if size is None:
        return SizeField(np.zeros((0, 0)), np.zeros(4), "implicit")
    if callable(size):
        xmin, ymin, xmax, ymax = bbox
        span = max(xmax - xmin, ymax - ymin)
        cells = _grid_cells(size)
        nx = max(2, min(cells, int(math.ceil(cells * (xmax - xmin) / span)) + 1))
        ny = max(2, min(cells, int(math.ceil(cells * (ymax - ymin) / span)) + 1))
        xs = _linspace(xmin, xmax, nx)
        ys = _linspace(ymin, ymax, ny)
        on_grid = getattr(size, "on_grid", None)
        try:
            if callable(on_grid):  # the grid's values directly, without the points' arrays
                values = np.asarray(on_grid(xs, ys), dtype=np.float64).reshape(-1)
            else:
                X, Y = np.meshgrid(xs, ys)
                values = np.asarray(size(X.ravel(), Y.ravel()), dtype=np.float64)
        except Exception as exc:  # the user's function failed: say so, keep the cause
            raise InvalidSize(f"the size callable raised {type(exc).__name__}: {exc}") from exc
        if values.ndim == 0:
            values = np.full(nx * ny, float(values))
        if values.shape != (nx * ny,):
            raise InvalidSize(f"the size callable must return one value per point, got shape {values.shape}")
        if not _all_positive(values):
            X, Y = np.meshgrid(xs, ys)
            _check_positive(values, "the size callable's value", (X.ravel(), Y.ravel()))
        GP = np.array([xmin, ymin, (xmax - xmin) / (nx - 1), (ymax - ymin) / (ny - 1)])
        return SizeField(np.ascontiguousarray(values.reshape(ny, nx)), GP, "callable")
    if isinstance(size, (bool, np.bool_)):
        raise InvalidSize("size must be None, a positive number or a callable f(x, y), got a bool")
    try:
        h = float(size)
    except (TypeError, ValueError):
        raise InvalidSize(
            f"size must be None, a positive number or a callable f(x, y), got {type(size).__name__}"
        ) from None
    if not (0.0 < h < math.inf):  # (the array check only to name the bad value)
        _check_positive(np.array([h]), "size")
    return SizeField(np.array([[h]]), np.zeros(4), "uniform")
