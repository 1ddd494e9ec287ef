"""B-spline and NURBS curves evaluated on arrays of parameters (compiled loops, no OCCT call per point).

OCCT evaluates a curve one parameter per call; sampling, measuring and placing nodes on the B-spline
edges of a CAD part that way costs about a millisecond per edge in call overhead alone. Here the curve is
read once (knot sequence, poles, weights) and evaluated for all parameters at once:

- points and derivatives from polynomial pieces: on each knot span the curve is a polynomial whose
  Taylor coefficients at the span's start come from the basis functions' derivatives there (A2.3); above
  degree 9, where the power basis loses accuracy, A2.3 at every parameter. Rational curves through their
  homogeneous form (``C = A / w``, ``C' = (A' - w' C) / w``, ``C'' = (A'' - 2 w' C' - w'' C) / w``);
- arc lengths by Gauss-Legendre quadrature of the speed, split at the knots (where the speed need not be
  smooth) and checked piece by piece against the same rule on the two halves (an interval where they
  disagree is reported, so that the caller measures it another way);
- the parameter at an arc length by safeguarded Newton iteration on that quadrature (an interval across a
  knot is reported instead).

Lengths and parameters above degree 9, and periodic curves altogether (``from_occ`` returns None), are
left to OCCT by the caller (:class:`delvor.cad.occ.Curve`).

References: L. Piegl and W. Tiller, *The NURBS Book*, 2nd ed., Springer 1997, algorithm A2.3 (basis functions
and their derivatives) and section 4.3 (derivatives of a NURBS curve).
"""

from __future__ import annotations

import math

import numpy as np

from ..kernel._jit import jit

__all__ = ["Nurbs", "from_occ"]

#: Gauss-Legendre nodes and weights on [0, 1]
_GX, _GW = np.polynomial.legendre.leggauss(5)
_GX = np.ascontiguousarray(0.5 * (_GX + 1.0))
_GW = np.ascontiguousarray(0.5 * _GW)


@jit(allocates=True)
def _derivatives(t, c, p, u, nd):
    """Derivatives 0..nd (``(nd + 1, len(u), dim)``) of the B-spline with knots ``t``, control points
    ``c`` and degree ``p`` at the parameters ``u``: the basis functions and their derivatives of each
    point's span by Piegl and Tiller's algorithm A2.3, summed over the span's control points."""
    m = u.shape[0]
    n = c.shape[0]
    dim = c.shape[1]
    out = np.zeros((nd + 1, m, dim))
    top = min(nd, p)
    ndu = np.empty((p + 1, p + 1))
    a = np.empty((2, p + 1))
    ders = np.empty((top + 1, p + 1))
    left = np.empty(p + 1)
    right = np.empty(p + 1)
    first = p  # the first and last non-empty spans
    while first < n - 1 and t[first + 1] <= t[first]:
        first += 1
    last = n - 1
    while last > p and t[last + 1] <= t[last]:
        last -= 1
    for q in range(m):
        x = u[q]
        if x >= t[last]:
            k = last
        elif x < t[first + 1]:
            k = first
        else:  # t[k] <= x < t[k + 1]
            k = _bisect(t, first, last, x)
        ndu[0, 0] = 1.0
        for j in range(1, p + 1):
            left[j] = x - t[k + 1 - j]
            right[j] = t[k + j] - x
            saved = 0.0
            for r in range(j):
                ndu[j, r] = right[r + 1] + left[j - r]
                temp = ndu[r, j - 1] / ndu[j, r]
                ndu[r, j] = saved + right[r + 1] * temp
                saved = left[j - r] * temp
            ndu[j, j] = saved
        for j in range(p + 1):
            ders[0, j] = ndu[j, p]
        for r in range(p + 1):
            s1 = 0
            s2 = 1
            a[0, 0] = 1.0
            for kk in range(1, top + 1):
                d = 0.0
                rk = r - kk
                pk = p - kk
                if r >= kk:
                    a[s2, 0] = a[s1, 0] / ndu[pk + 1, rk]
                    d = a[s2, 0] * ndu[rk, pk]
                j1 = 1 if rk >= -1 else -rk
                j2 = kk - 1 if r - 1 <= pk else p - r
                for j in range(j1, j2 + 1):
                    a[s2, j] = (a[s1, j] - a[s1, j - 1]) / ndu[pk + 1, rk + j]
                    d += a[s2, j] * ndu[rk + j, pk]
                if r <= pk:
                    a[s2, kk] = -a[s1, kk - 1] / ndu[pk + 1, r]
                    d += a[s2, kk] * ndu[r, pk]
                ders[kk, r] = d
                s1, s2 = s2, s1
        factor = float(p)
        for kk in range(1, top + 1):
            for j in range(p + 1):
                ders[kk, j] *= factor
            factor *= p - kk
        for kk in range(top + 1):
            for j in range(p + 1):
                w = ders[kk, j]
                for e in range(dim):
                    out[kk, q, e] += w * c[k - p + j, e]
    return out


@jit(allocates=True)
def _pieces(a, inv_h, coef, falling, u, nd):
    """Derivatives 0..nd at ``u`` of the polynomial pieces: on span ``s`` (from ``a[s]``, length
    ``1 / inv_h[s]``) the curve is ``sum_k coef[s, k] x^k`` with ``x = (u - a[s]) inv_h[s]``; ``falling[k, r]``
    is ``k (k - 1) ... (k - r + 1)``."""
    ns = coef.shape[0]
    p = coef.shape[1] - 1
    dim = coef.shape[2]
    m = u.shape[0]
    out = np.zeros((nd + 1, m, dim))
    for q in range(m):
        x = u[q]
        lo = _bisect(a, np.int64(0), ns, x)  # the last span starting at or before x
        xx = (x - a[lo]) * inv_h[lo]
        scale = 1.0
        for r in range(min(nd, p) + 1):
            for e in range(dim):
                out[r, q, e] = _horner(coef, falling, lo, e, xx, r) * scale
            scale *= inv_h[lo]
    return out


@jit(allocates=True)
def _taylor_pieces(t, c, p):
    """The polynomial pieces of the B-spline (knots ``t``, control points ``c``, degree ``p``): the span
    starts ``a``, ``1 / (span length)``, the coefficients ``coef[s, k] = h^k C^(k)(a_s) / k!`` (right
    derivatives at the span start, from A2.3), the falling factorials and the interior distinct knots."""
    n = c.shape[0]
    dim = c.shape[1]
    ns = 0
    for i in range(p, n):
        if t[i + 1] > t[i]:
            ns += 1
    a = np.empty(ns)
    inv_h = np.empty(ns)
    h = np.empty(ns)
    j = 0
    for i in range(p, n):
        if t[i + 1] > t[i]:
            a[j] = t[i]
            h[j] = t[i + 1] - t[i]
            inv_h[j] = 1.0 / h[j]
            j += 1
    d = _derivatives(t, c, p, a, p)
    coef = np.empty((ns, p + 1, dim))
    factorial = 1.0
    for k in range(p + 1):
        if k > 0:
            factorial *= k
        for q in range(ns):
            scale = h[q] ** k / factorial
            for e in range(dim):
                coef[q, k, e] = d[k, q, e] * scale
    falling = np.ones((p + 1, p + 1))
    for k in range(p + 1):
        for r in range(p + 1):
            f = 1.0
            for m in range(r):
                f *= k - m
            falling[k, r] = f
    return a, inv_h, coef, falling, a[1:].copy()


@jit(internal=True)
def _bisect(a, lo, hi, x):
    """The last index in ``[lo, hi)`` of the sorted ``a`` with ``a[index] <= x`` (``lo`` if none is)."""
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if a[mid] <= x:
            lo = mid
        else:
            hi = mid
    return lo


@jit(internal=True)
def _span_of(a, x):
    """The last span starting at or before ``x`` (the first one for an ``x`` before them all)."""
    return _bisect(a, np.int64(0), a.shape[0], x)


@jit(internal=True)
def _horner(coef, falling, s, e, x, r):
    """The r-th derivative (in the span's own variable) of coordinate ``e`` of piece ``s`` at ``x``."""
    acc = 0.0
    for k in range(coef.shape[1] - 1, r - 1, -1):
        acc = acc * x + falling[k, r] * coef[s, k, e]
    return acc


@jit(internal=True)
def _speed_at(a, inv_h, coef, falling, u):
    """``|C'(u)|`` of the pieces (homogeneous with four coordinates: rational)."""
    s = _span_of(a, u)
    x = (u - a[s]) * inv_h[s]
    sq = 0.0
    if coef.shape[2] == 4:
        w = _horner(coef, falling, s, np.int64(3), x, np.int64(0))
        w1 = _horner(coef, falling, s, np.int64(3), x, np.int64(1)) * inv_h[s]
        for e in range(3):
            v = _horner(coef, falling, s, e, x, np.int64(0))
            d = (_horner(coef, falling, s, e, x, np.int64(1)) * inv_h[s] - w1 * v / w) / w
            sq += d * d
    else:
        for e in range(coef.shape[2]):
            d = _horner(coef, falling, s, e, x, np.int64(1)) * inv_h[s]
            sq += d * d
    return math.sqrt(sq)


@jit(internal=True)
def _gauss_length(a, inv_h, coef, falling, gx, gw, lo, hi):
    """Gauss-Legendre estimate (nodes ``gx``, weights ``gw`` on [0, 1]) of the arc length over [lo, hi]."""
    h = hi - lo
    acc = 0.0
    for i in range(gx.shape[0]):
        acc += gw[i] * _speed_at(a, inv_h, coef, falling, lo + h * gx[i])
    return h * acc


@jit
def _interval_lengths(a, inv_h, coef, falling, gx, gw, inner, u, rtol, out, bad):
    """Arc length of each ``[u[i], u[i + 1]]``, cut at the interior knots inside it, each piece measured on
    its two halves and flagged in ``bad`` where that differs from the whole piece's estimate by more than
    ``rtol``."""
    k = 0
    for i in range(u.shape[0] - 1):
        lo = u[i]
        hi = u[i + 1]
        while k > 0 and inner[k - 1] > lo:
            k -= 1
        while k < inner.shape[0] and inner[k] <= lo:
            k += 1
        total = 0.0
        ok = True
        x0 = lo
        while True:
            x1 = inner[k] if k < inner.shape[0] and inner[k] < hi else hi
            mid = 0.5 * (x0 + x1)
            whole = _gauss_length(a, inv_h, coef, falling, gx, gw, x0, x1)
            halves = _gauss_length(a, inv_h, coef, falling, gx, gw, x0, mid) + _gauss_length(
                a, inv_h, coef, falling, gx, gw, mid, x1
            )
            if not abs(halves - whole) <= rtol * abs(halves):
                ok = False
            total += halves
            if x1 >= hi:
                break
            x0 = x1
            k += 1
        out[i] = total
        bad[i] = not ok


@jit
def _parameters_at(a, inv_h, coef, falling, gx, gw, inner, start, stop, target, guess, rtol, iterations, out,
                   todo):
    """For each q the parameter in ``[start[q], stop[q]]`` at arc length ``target[q]`` from ``start[q]``:
    Newton on the quadrature, bisection where a step leaves the bracket; ``todo[q]`` where it did not
    converge to ``rtol`` or the bracket holds a knot (one quadrature across a knot is not accurate)."""
    for q in range(start.shape[0]):
        lo = start[q]
        hi = stop[q]
        s0 = lo
        u = min(max(guess[q], lo), hi)
        out[q] = u
        todo[q] = True
        j = _span_of(inner, lo) if inner.shape[0] > 0 else 0
        across = False
        for m in range(j, inner.shape[0]):
            if inner[m] >= hi:
                break
            if inner[m] > lo:
                across = True
                break
        if across:
            continue
        t = target[q]
        tol = rtol * max(abs(t), 1e-300) + 1e-300
        for _ in range(iterations):
            f = _gauss_length(a, inv_h, coef, falling, gx, gw, s0, u) - t
            if abs(f) <= tol:
                todo[q] = False
                break
            if f < 0.0:
                lo = u
            else:
                hi = u
            v = _speed_at(a, inv_h, coef, falling, u)
            step = u - f / v if v > 0.0 else lo
            u = step if lo < step < hi else 0.5 * (lo + hi)
        out[q] = u


class Nurbs:
    """A non-periodic B-spline or NURBS curve in 3D: ``knots`` (flat, with multiplicities), ``poles``
    (n, 3), ``weights`` (n,) or None, ``degree``. Rational curves are evaluated in homogeneous form.

    Up to degree ``PIECES_MAX_DEGREE`` the curve is evaluated as polynomial pieces: on each knot span of
    length ``h`` starting at ``a`` it is ``sum_k c_k x^k`` with ``x = (u - a) / h`` and ``c_k = h^k C^(k)(a)
    / k!`` (the derivatives at the span's start from A2.3), which costs a few multiplications per point
    where A2.3 costs a dozen divisions. Higher degrees, where the power basis loses accuracy, use A2.3 at
    every point.
    """

    PIECES_MAX_DEGREE = 9

    def __init__(self, knots, poles, weights, degree: int) -> None:
        p = self.degree = int(degree)
        t = self.knots = np.ascontiguousarray(knots, dtype=np.float64)
        poles = np.asarray(poles, dtype=np.float64)
        self.rational = weights is not None
        if self.rational:
            w = np.asarray(weights, dtype=np.float64)
            c = np.column_stack([poles * w[:, None], w])  # homogeneous
        else:
            c = poles
        n = len(c)
        if p < 1 or len(t) != n + p + 1 or bool((t[1:] < t[:-1]).any()):
            raise ValueError("knot sequence and poles do not match")
        if not t[n] > t[p]:
            raise ValueError("no knot span")
        self._c = np.ascontiguousarray(c)
        self._pieces = None
        if p <= self.PIECES_MAX_DEGREE:
            *pieces, self._inner = _taylor_pieces(t, self._c, p)
            self._pieces = tuple(pieces)
        else:
            self._inner = np.unique(t[p : n + 1])[1:-1]  # where the derivatives may jump

    def _eval(self, u: np.ndarray, orders: int) -> np.ndarray:
        """The (homogeneous) curve and its first ``orders - 1`` derivatives at ``u``."""
        u = np.ascontiguousarray(u, dtype=np.float64)
        if self._pieces is not None:
            return _pieces(*self._pieces, u, orders - 1)
        return _derivatives(self.knots, self._c, self.degree, u, orders - 1)

    def points(self, u) -> np.ndarray:
        u = np.asarray(u, dtype=np.float64).reshape(-1)
        (a,) = self._eval(u, 1)
        return a[:, :3] / a[:, 3:] if self.rational else a

    def derivatives(self, u) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Points, first and second derivatives at parameters ``u``."""
        u = np.asarray(u, dtype=np.float64).reshape(-1)
        a0, a1, a2 = self._eval(u, 3)
        if not self.rational:
            return a0, a1, a2
        w0, w1, w2 = a0[:, 3:], a1[:, 3:], a2[:, 3:]
        c0 = a0[:, :3] / w0
        c1 = (a1[:, :3] - w1 * c0) / w0
        c2 = (a2[:, :3] - 2.0 * w1 * c1 - w2 * c0) / w0
        return c0, c1, c2

    def lengths(self, u: np.ndarray, rtol: float = 1e-10) -> tuple[np.ndarray, np.ndarray]:
        """Arc lengths of the intervals ``[u[i], u[i+1]]`` and a mask of those not measured to ``rtol`` (on
        some piece between knots the two halves' sum differs from the whole's estimate by more than
        ``rtol``; every interval above ``PIECES_MAX_DEGREE``, which the caller measures another way)."""
        u = np.ascontiguousarray(u, dtype=np.float64)
        out = np.zeros(max(len(u) - 1, 0))
        bad = np.ones(len(out), dtype=np.bool_)
        if self._pieces is not None and len(out):
            _interval_lengths(*self._pieces, _GX, _GW, self._inner, u, float(rtol), out, bad)
        return out, bad

    def parameters_at(self, start: np.ndarray, stop: np.ndarray, length: np.ndarray, guess: np.ndarray,
                      rtol: float = 1e-12, iterations: int = 30) -> tuple[np.ndarray, np.ndarray]:
        """Parameters ``u`` in ``[start, stop]`` with arc length ``length`` from ``start`` (Newton on the
        quadrature, bisection where a step leaves the bracket), and a mask of those left to the caller:
        not converged, across a knot, or every one above ``PIECES_MAX_DEGREE``. ``length`` must lie
        between 0 and the arc length of ``[start, stop]``."""
        start = np.ascontiguousarray(start, dtype=np.float64)
        guess = np.ascontiguousarray(guess, dtype=np.float64)
        if self._pieces is None:
            return guess.copy(), np.ones(len(guess), dtype=np.bool_)
        out = np.empty(len(start))
        todo = np.empty(len(start), dtype=np.bool_)
        _parameters_at(*self._pieces, _GX, _GW, self._inner, start, np.ascontiguousarray(stop, dtype=np.float64),
                       np.ascontiguousarray(length, dtype=np.float64), guess, float(rtol), int(iterations), out,
                       todo)
        return out, todo


def from_occ(bspline) -> Nurbs | None:
    """A :class:`Nurbs` of an OCCT ``Geom_BSplineCurve`` (or ``Geom_BezierCurve``), already in the edge's
    placement (what ``BRepAdaptor_Curve.BSpline()`` returns); None for a periodic curve."""
    if bspline.IsPeriodic():
        return None
    poles = bspline.Poles()
    n = poles.Length()
    lo = poles.Lower()
    xyz = np.array([poles.Value(lo + i).Coord() for i in range(n)], dtype=np.float64).reshape(n, 3)
    weights = None
    if bspline.IsRational():
        weights = np.array([bspline.Weight(i + 1) for i in range(n)], dtype=np.float64)
    degree = int(bspline.Degree())
    if hasattr(bspline, "KnotSequence"):
        ks = bspline.KnotSequence()
        knots = np.array([ks.Value(i) for i in range(ks.Lower(), ks.Upper() + 1)], dtype=np.float64)
    else:  # a Bezier curve: one span on [0, 1]
        knots = np.concatenate([np.zeros(degree + 1), np.ones(degree + 1)])
    try:
        return Nurbs(knots, xyz, weights, degree)
    except ValueError:  # pragma: no cover - OCCT's curves are consistent
        return None
