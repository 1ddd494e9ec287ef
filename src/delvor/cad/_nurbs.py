"""B-spline and NURBS curves evaluated on arrays of parameters (numpy, no OCCT call per point).

OCCT evaluates a curve one parameter per call; sampling, measuring and placing nodes on the B-spline
edges of a CAD part that way costs about a millisecond per edge in call overhead alone. Here the curve is
read once (knot sequence, poles, weights) and evaluated for all parameters at once:

- points and derivatives from the basis functions and their derivatives (one compiled loop over the
  parameters), rational curves through their homogeneous form (``C = A / w``, ``C' = (A' - w' C) / w``,
  ``C'' = (A'' - 2 w' C' - w'' C) / w``);
- arc lengths by Gauss-Legendre quadrature of the speed, split at the knots (where the speed need not be
  smooth) and checked piece by piece against the same rule on the two halves (an interval where they
  disagree is reported, so that the caller measures it another way);
- the parameter at an arc length by safeguarded Newton iteration on that quadrature (an interval across a
  knot is reported instead).

Only non-periodic curves are taken (``from_occ`` returns None for the others, which stay with OCCT).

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
_GX = 0.5 * (_GX + 1.0)
_GW = 0.5 * _GW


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
            lo = first
            hi = last
            while hi - lo > 1:
                mid = (lo + hi) // 2
                if t[mid] <= x:
                    lo = mid
                else:
                    hi = mid
            k = lo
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
def _pieces(a, inv_h, coef, falling, u, r0, nd):
    """Derivatives 0..nd at ``u`` of the polynomial pieces: on span ``s`` (from ``a[s]``, length
    ``1 / inv_h[s]``) the curve is ``sum_k coef[s, k] x^k`` with ``x = (u - a[s]) inv_h[s]``; ``falling[k, r]``
    is ``k (k - 1) ... (k - r + 1)``. Orders below ``r0`` are left at zero."""
    ns = coef.shape[0]
    p = coef.shape[1] - 1
    dim = coef.shape[2]
    m = u.shape[0]
    out = np.zeros((nd + 1, m, dim))
    for q in range(m):
        x = u[q]
        lo = 0
        hi = ns
        while hi - lo > 1:  # the last span starting at or before x
            mid = (lo + hi) // 2
            if a[mid] <= x:
                lo = mid
            else:
                hi = mid
        xx = (x - a[lo]) * inv_h[lo]
        scale = inv_h[lo] ** r0
        for r in range(r0, min(nd, p) + 1):
            for e in range(dim):
                acc = 0.0
                for k in range(p, r - 1, -1):
                    acc = acc * xx + falling[k, r] * coef[lo, k, e]
                out[r, q, e] = acc * scale
            scale *= inv_h[lo]
    return out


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
        if p < 1 or len(t) != n + p + 1 or np.any(np.diff(t) < 0):
            raise ValueError("knot sequence and poles do not match")
        if not t[n] > t[p]:
            raise ValueError("no knot span")
        self._c = np.ascontiguousarray(c)
        distinct = np.unique(t[p : n + 1])
        self._inner = distinct[1:-1]  # where the derivatives may jump
        self._pieces = None
        if p <= self.PIECES_MAX_DEGREE:
            a = distinct[:-1]
            h = np.diff(distinct)
            d = _derivatives(t, self._c, p, a, p)  # (p + 1, spans, dim), right derivatives at the starts
            falling = np.ones((p + 1, p + 1))
            for k in range(p + 1):
                for r in range(p + 1):
                    falling[k, r] = math.perm(k, r)
            factorial = np.array([math.factorial(k) for k in range(p + 1)], dtype=np.float64)
            scale = h[None, :] ** np.arange(p + 1)[:, None] / factorial[:, None]
            coef = np.ascontiguousarray((d * scale[:, :, None]).transpose(1, 0, 2))
            self._pieces = (np.ascontiguousarray(a), np.ascontiguousarray(1.0 / h), coef, falling)

    def _eval(self, u: np.ndarray, orders: int, first: int = 0) -> np.ndarray:
        """The (homogeneous) curve and its first ``orders - 1`` derivatives at ``u`` (those of order below
        ``first`` may be left at zero)."""
        u = np.ascontiguousarray(u, dtype=np.float64)
        if self._pieces is not None:
            return _pieces(*self._pieces, u, first, orders - 1)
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

    def speed(self, u) -> np.ndarray:
        """``|C'(u)|``."""
        u = np.asarray(u, dtype=np.float64).reshape(-1)
        a0, a1 = self._eval(u, 2, first=1 if not self.rational else 0)
        if self.rational:
            w0 = a0[:, 3:]
            d = (a1[:, :3] - a1[:, 3:] * (a0[:, :3] / w0)) / w0
        else:
            d = a1
        return np.sqrt(np.einsum("ij,ij->i", d, d))

    def _gauss(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """5-point Gauss-Legendre estimate of the arc length over each [a, b]."""
        h = b - a
        x = a[:, None] + h[:, None] * _GX[None, :]
        return h * (self.speed(x.ravel()).reshape(x.shape) @ _GW)

    def lengths(self, u: np.ndarray, rtol: float = 1e-10) -> tuple[np.ndarray, np.ndarray]:
        """Arc lengths of the intervals ``[u[i], u[i+1]]`` and a mask of those not measured to ``rtol``
        (on some piece the two halves' sum differs from the whole's estimate by more than ``rtol``)."""
        u = np.asarray(u, dtype=np.float64)
        n = len(u) - 1
        inner = self._inner[(self._inner > u[0]) & (self._inner < u[-1])]
        # the intervals cut at the knots inside them (the speed need not be smooth across a knot)
        cuts = np.union1d(u, inner) if len(inner) else u
        a, b = cuts[:-1], cuts[1:]
        owner = np.clip(np.searchsorted(u, a, side="right") - 1, 0, n - 1)
        mid = 0.5 * (a + b)
        k = len(a)
        g = self._gauss(np.concatenate([a, a, mid]), np.concatenate([b, mid, b]))
        whole, halves = g[:k], g[k : 2 * k] + g[2 * k :]
        bad_piece = ~(np.abs(halves - whole) <= rtol * np.abs(halves))
        if k == n:
            return halves, bad_piece
        return np.bincount(owner, halves, minlength=n), np.bincount(owner, bad_piece, minlength=n) > 0

    def crosses_knot(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Which intervals ``(a, b)`` hold an interior knot."""
        return np.searchsorted(self._inner, b, side="left") > np.searchsorted(self._inner, a, side="right")

    def parameters_at(self, start: np.ndarray, stop: np.ndarray, length: np.ndarray, guess: np.ndarray,
                      rtol: float = 1e-12, iterations: int = 30) -> tuple[np.ndarray, np.ndarray]:
        """Parameters ``u`` in ``[start, stop]`` with arc length ``length`` from ``start`` (Newton on the
        quadrature, bisection where a step leaves the bracket), and a mask of those that did not converge.
        ``length`` must lie between 0 and the arc length of ``[start, stop]``."""
        lo = np.asarray(start, dtype=np.float64).copy()
        hi = np.asarray(stop, dtype=np.float64).copy()
        s0 = lo.copy()
        target = np.asarray(length, dtype=np.float64)
        u = np.clip(np.asarray(guess, dtype=np.float64), lo, hi)
        tol = rtol * np.maximum(np.abs(target), 1e-300) + 1e-300
        todo = np.ones(len(u), dtype=bool)
        kinked = self.crosses_knot(lo, hi)  # one Gauss rule across a knot is not accurate: left to the caller
        for _ in range(iterations):
            k = np.flatnonzero(todo)
            if len(k) == 0:
                break
            h = u[k] - s0[k]
            x = s0[k][:, None] + h[:, None] * _GX[None, :]
            sp = self.speed(np.concatenate([x.ravel(), u[k]]))  # the quadrature's and Newton's in one
            f = h * (sp[: x.size].reshape(x.shape) @ _GW) - target[k]
            v = sp[x.size :]
            done = np.abs(f) <= tol[k]
            todo[k[done]] = False
            k, f, v = k[~done], f[~done], v[~done]
            if len(k) == 0:
                break
            below = f < 0.0
            lo[k[below]] = u[k[below]]
            hi[k[~below]] = u[k[~below]]
            with np.errstate(divide="ignore", invalid="ignore"):
                step = u[k] - f / v
            inside = np.isfinite(step) & (step > lo[k]) & (step < hi[k])
            u[k] = np.where(inside, step, 0.5 * (lo[k] + hi[k]))
        return u, todo | kinked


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
