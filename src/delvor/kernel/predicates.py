"""Robust geometric predicates: exact signs for ``orient2d`` and ``incircle``.

Contract
--------
``orient2d(ax, ay, bx, by, cx, cy)``
    > 0 iff a, b, c turn counter-clockwise, < 0 iff they turn clockwise, exactly ``0.0`` iff they are
    collinear (including coincident points).
``incircle(ax, ay, bx, by, cx, cy, dx, dy)``
    For counter-clockwise a, b, c: > 0 iff d lies strictly inside their circumcircle, < 0 iff strictly
    outside, exactly ``0.0`` iff the four points are cocircular. For clockwise a, b, c the sign flips;
    for collinear a, b, c it is the side of the line the point d lies on (the determinant is degenerate).

The value returned is the determinant

    orient2d = | ax-cx  ay-cy |        incircle = | ax-dx  ay-dy  (ax-dx)**2 + (ay-dy)**2 |
               | bx-cx  by-cy |                   | bx-dx  by-dy  (bx-dx)**2 + (by-dy)**2 |
                                                  | cx-dx  cy-dy  (cx-dx)**2 + (cy-dy)**2 |

(twice the signed area of abc, and the lifted-paraboloid determinant). Its SIGN is exact, i.e. equal to
the sign of the determinant evaluated in exact rational arithmetic on the given doubles, for every finite
double input: there is no restriction of range. Consequently the sign does not depend on scale or
translation except where exact arithmetic says so. The MAGNITUDE is approximate: a few ulps when the
floating-point filter decides; for ``incircle`` decided by the double-double stage, within a sixth of
the value (its error bound is a sixth of the smallest value it answers); otherwise the exact value
rounded to about one ulp, saturating to
+-inf when the exact value exceeds the double range and to +-5e-324 (the smallest subnormal, never 0.0)
when it is nonzero but below it. Inputs are converted to float64; non-finite inputs give NaN.

Evaluation in three stages, each exact where it answers:

1. **Filter**: the determinant in plain floating point with a static error coefficient times the
   permanent (the same expression with absolute values), ``errbound = coefficient * permanent + guard``.
   The coefficients are derived from the rounding of every operation, the guard term covers gradual
   underflow of products (which Shewchuk's bounds exclude). No allocation, no branches besides the test.
   It decides whenever the inputs are not nearly degenerate and the determinant terms stay within the
   normal range: for ``orient2d`` when the coordinate differences are roughly within 1e-150 .. 1e150,
   for ``incircle`` roughly within 1e-75 .. 1e75 (degree four). Outside that range stage 2 answers.
   For ``incircle`` a **double-double** evaluation comes next (:func:`_incircle_double_double`): from
   the exact differences, with an error bound of about 40 eps**2 times the permanent, it decides the
   nearly cocircular inputs the filter leaves (rounded points of one circle, which CAD arcs and the
   holes of a plate give the boundary triangulation by the hundred) in about a tenth of stage 2's time;
   exactly cocircular ones go on to stage 2.
2. **Exact expansion arithmetic** (Shewchuk's expansions, Dekker splitting, no fma): the coordinate
   differences are formed exactly as two-term expansions with ``two_diff`` from the raw coordinates,
   multiplied out with ``scale_expansion``, summed with zero-eliminating ``grow_expansion`` and shortened
   with ``compress``; the sign is that of the largest component. Before multiplying, the differences are
   scaled by a power of two (exact) so that no intermediate value can overflow or become subnormal; this
   is possible whenever the binary exponents of the nonzero difference components span at most about
   900 binades for ``orient2d`` and 420 for ``incircle`` (any uniform scale is fine; what counts is the
   spread between the largest difference and the lowest set bit of the smallest one).
3. **Exact rational arithmetic** for the remaining inputs (differences that overflow near +-1.8e308, or
   an exponent spread wider than stage 2 allows, e.g. 1e-300 next to 1e300): every double is a
   ``fractions.Fraction`` (an integer times a power of two), the determinant is evaluated exactly in
   Python integers and rounded once. Compiled code enters it through a numba object-mode block: such
   inputs are far outside what a mesh meets (no test of a mesher's path reaches it), so the few
   microseconds of a call into the interpreter cost nothing, while compiling an integer version into
   every kernel that calls a predicate cost about 2 s of the compilation from an empty cache.

All functions are numba-compiled (``delvor.kernel._jit.jit``: nopython, no fastmath, so every operation
is a correctly rounded IEEE-754 double operation with round-to-nearest-even) and can be called from
Python and from other jitted functions. Stages 2 and 3 are entered through two C functions compiled
once at import (``delvor_orient2d_exact``, ``delvor_incircle_exact``, see
:func:`delvor.kernel._jit.c_entry`), so that a kernel calling a predicate compiles only the filter.

Also here: :func:`circumcenter` and :func:`incenter`, plain floating point helpers for the mesher.

References
----------
J. R. Shewchuk, "Adaptive precision floating-point arithmetic and fast robust geometric predicates",
Discrete & Computational Geometry 18(3):305-363, 1997.

T. J. Dekker, "A floating-point technique for extending the available precision", Numerische
Mathematik 18:224-242, 1971.

S. Boldo, "Pitfalls of a full floating-point proof: example on the formal proof of the Veltkamp/Dekker
algorithms", IJCAR 2006 (conditions under which Dekker's product stays exact near underflow).
"""

from __future__ import annotations

import math
from fractions import Fraction

import numba
import numpy as np

from ._jit import c_entry, jit

# ---------------------------------------------------------------------------------------------------------
# constants

_EPS = 2.0**-53  # unit roundoff of binary64 with round-to-nearest
_SPLITTER = 2.0**27 + 1.0  # Dekker/Veltkamp splitter for a 53-bit significand
# Filter coefficients. With gamma_n = n*eps/(1 - n*eps): the pre-rounding determinant is off by at most
# gamma_3 (orient2d) or gamma_10 (incircle) times the true permanent; allowing for the rounding of the
# computed permanent (gamma_4, gamma_11), of the bound and of the final operation, orient2d needs about
# 3*eps + 30*eps**2 and incircle about 10*eps + 240*eps**2. The values below are larger, and exactly
# representable.
_ORIENT_COEF = (3.0 + 64.0 * _EPS) * _EPS
_INCIRCLE_COEF = (10.0 + 256.0 * _EPS) * _EPS
# Absolute guard for gradual underflow: each underflowing product is off by at most 2**-1075 in absolute
# terms; in incircle those errors are multiplied by the lifts, hence the guard scaled by (1 + sum of lifts).
_UNDERFLOW_GUARD = 2.0**-1022  # smallest normal double; subnormal constants would slow the fast path
_TINY = 5e-324  # smallest positive subnormal, returned for nonzero determinants below the double range

# Stage 2 limits: after scaling by 2**s, every value of degree k in the differences stays below
# 2**(960 + small) and is a multiple of 2**-960, so nothing overflows (Dekker's split included) and
# nothing is subnormal.
_EXP_LIMIT = 960
_NO_SCALE = 1 << 30  # returned by _differences: stage 2 cannot take the input
_ALL_ZERO = -(1 << 30)  # returned by _differences: every difference is zero

# ---------------------------------------------------------------------------------------------------------
# error-free transformations


@jit(internal=True)
def _two_sum(a, b):
    """``(x, y)`` with ``x = fl(a + b)`` and ``x + y = a + b`` exactly.

    Notes
    -----
    Knuth's branch-free two-sum; exact for any finite a, b whose sum does not overflow (gradual
    underflow cannot make an addition inexact).
    """
    x = a + b
    bv = x - a
    av = x - bv
    return x, (a - av) + (b - bv)


@jit(internal=True)
def _fast_two_sum(a, b):
    """``(x, y)`` with ``x = fl(a + b)`` and ``x + y = a + b``, valid when ``|a| >= |b|`` (or a == 0).

    Notes
    -----
    Dekker's three-operation version; used only where the magnitude order is guaranteed (Shewchuk's
    scale-expansion and compress).
    """
    x = a + b
    return x, b - (x - a)


@jit(internal=True)
def _two_diff(a, b):
    """``(x, y)`` with ``x = fl(a - b)`` and ``x + y = a - b`` exactly.

    Notes
    -----
    Exact whenever ``a - b`` does not overflow; the caller checks that ``x`` is finite.
    """
    x = a - b
    bv = a - x
    av = x + bv
    return x, (a - av) + (bv - b)


@jit(internal=True)
def _split(a):
    """``(hi, lo)`` with ``hi + lo = a``, each fitting in 26 significant bits (Veltkamp/Dekker).

    Notes
    -----
    Requires ``|a| * (2**27 + 1)`` not to overflow; the exact stage keeps all split values far below.
    """
    c = _SPLITTER * a
    big = c - a
    hi = c - big
    return hi, a - hi


@jit(internal=True)
def _two_product_split(a, b, bhi, blo):
    """``(x, y)`` with ``x = fl(a * b)`` and ``x + y = a * b`` exactly, ``b`` already split.

    Notes
    -----
    Dekker's product with plain multiplications and subtractions (no fused multiply-add: the
    generated code is checked not to contract these operations). Exact when no intermediate
    overflows or underflows, which the exact stage guarantees by scaling.
    """
    x = a * b
    ahi, alo = _split(a)
    err = x - ahi * bhi
    err = err - alo * bhi
    err = err - ahi * blo
    return x, alo * blo - err


@jit(internal=True)
def _two_product(a, b):
    """``(x, y)`` with ``x = fl(a * b)`` and ``x + y = a * b`` exactly.

    Notes
    -----
    See :func:`_two_product_split`.
    """
    bhi, blo = _split(b)
    return _two_product_split(a, b, bhi, blo)


# ---------------------------------------------------------------------------------------------------------
# expansion arithmetic
#
# An expansion is a run ``w[off : off + n]`` of one float64 workspace: nonoverlapping components in
# increasing magnitude, zeros eliminated, n = 0 meaning 0.0. Keeping every expansion in one array, passed
# with offsets, keeps the exact stage to one allocation and few array-passing calls.


@jit(internal=True)
def _scale_expansion(w, e0, elen, b, h0):
    """``w[h0:] = w[e0 : e0 + elen] * b`` exactly; returns the length (at most ``2 * elen``).

    Notes
    -----
    Shewchuk's Scale-Expansion with zero elimination: nonoverlapping in, nonoverlapping out. Zero
    components of the input are skipped. The two runs must not overlap.
    """
    if b == 0.0:
        return 0
    bhi, blo = _split(b)
    hlen = 0
    q = 0.0
    first = True
    for i in range(elen):
        a = w[e0 + i]
        if a == 0.0:
            continue
        p_hi, p_lo = _two_product_split(a, b, bhi, blo)
        if first:
            first = False
            q = p_hi
            if p_lo != 0.0:
                w[h0 + hlen] = p_lo
                hlen += 1
            continue
        q, err = _two_sum(q, p_lo)
        if err != 0.0:
            w[h0 + hlen] = err
            hlen += 1
        q, err = _fast_two_sum(p_hi, q)
        if err != 0.0:
            w[h0 + hlen] = err
            hlen += 1
    if q != 0.0:
        w[h0 + hlen] = q
        hlen += 1
    return hlen


@jit(internal=True)
def _compress(w, off, n):
    """Compress the expansion ``w[off : off + n]`` in place; returns the new length.

    Notes
    -----
    Shewchuk's Compress: a downward pass of fast-two-sums collects the running sums at the top of
    the run, an upward pass renormalizes them. The value is unchanged, the output is nonoverlapping
    and its largest component approximates the whole value to within about one ulp.
    """
    if n <= 1:
        return n
    bottom = n - 1
    q = w[off + bottom]
    for i in range(n - 2, -1, -1):
        s, err = _fast_two_sum(q, w[off + i])
        if err != 0.0:
            w[off + bottom] = s
            bottom -= 1
            q = err
        else:
            q = s
    top = 0
    for i in range(bottom + 1, n):
        s, err = _fast_two_sum(w[off + i], q)
        if err != 0.0:
            w[off + top] = err
            top += 1
        q = s
    if q != 0.0:
        w[off + top] = q
        top += 1
    return top


@jit(internal=True)
def _mul_acc(w, e0, elen, f0, flen, o0, olen, t0, sign):
    """``out += sign * e * f`` exactly, ``out = w[o0 : o0 + olen]``; returns the new (compressed) length.

    Notes
    -----
    For each component of ``f``: a scale-expansion of ``e`` into the scratch run at ``t0`` (``2 * elen``
    slots), each of its components added to ``out`` by Shewchuk's Grow-Expansion (nonoverlapping in,
    nonoverlapping out, exact), then ``out`` compressed. ``out`` needs
    ``olen + 2 * elen * flen`` slots in the worst case. ``sign`` is +1.0 or -1.0 (negating a factor is
    exact).
    """
    for j in range(flen):
        b = sign * w[f0 + j]
        if b == 0.0:
            continue
        tlen = _scale_expansion(w, e0, elen, b, t0)
        for i in range(tlen):
            # Grow-Expansion (zero-eliminating) of out by w[t0 + i], inline: the hot loop of stage 2.
            # In place is safe: component k is read before any write at an index <= k.
            q = w[t0 + i]
            m = 0
            for k in range(olen):
                q, err = _two_sum(q, w[o0 + k])
                if err != 0.0:
                    w[o0 + m] = err
                    m += 1
            if q != 0.0:
                w[o0 + m] = q
                m += 1
            olen = m
        olen = _compress(w, o0, olen)
    return olen


@jit(internal=True)
def _differences(w, npairs, degree):
    """Scale the exact differences ``w[2i] (tail), w[2i + 1] (head)`` by a power of two, in place.

    Returns ``s`` (the differences are now ``2**s`` times the true ones), ``_ALL_ZERO`` if every
    difference is zero, or ``_NO_SCALE`` if stage 2 cannot take the input (overflowed difference, or
    exponent spread too wide).

    Notes
    -----
    ``frexp`` gives ``|v| < 2**e`` and ``v`` a multiple of ``2**(e - 53)`` (also for subnormals, whose
    true granularity 2**-1074 is coarser), hence ``emax`` and ``emin`` below. The polynomial has degree
    ``degree`` in the differences; ``s`` must give ``degree * (emax + s) <= 960`` (no overflow, Dekker's
    split included) and ``degree * (emin + s) >= -960`` (every intermediate value a multiple of
    ``2**-960``, so nothing is subnormal and all error-free transformations are exact). Among the
    admissible ``s`` the one bringing the largest difference nearest to 1. Scaling by ``ldexp`` is
    then exact. Zero tails are kept (as zeros) and skipped by the arithmetic.
    """
    emax = -100000
    emin = 100000
    for i in range(2 * npairs):
        v = w[i]
        if not math.isfinite(v):
            return _NO_SCALE
        if v != 0.0:
            e = math.frexp(v)[1]
            emax = max(emax, e)
            emin = min(emin, e - 53)
    if emax < emin:
        return _ALL_ZERO
    s_lo = -(_EXP_LIMIT // degree) - emin
    s_hi = _EXP_LIMIT // degree - emax
    if s_lo > s_hi:
        return _NO_SCALE
    s = -emax
    s = max(s, s_lo)
    s = min(s, s_hi)
    for i in range(2 * npairs):
        w[i] = math.ldexp(w[i], s)
    return s


@jit(internal=True)
def _finish(top, shift):
    """The approximate determinant ``top * 2**shift``, nonzero when ``top`` is nonzero.

    Notes
    -----
    ``ldexp`` rounds and saturates: overflow gives +-inf, an underflow to zero is replaced by +-5e-324 so
    that the sign survives.
    """
    if top == 0.0:
        return 0.0
    v = math.ldexp(top, shift)
    if v == 0.0:
        return math.copysign(_TINY, top)
    return v


# ---------------------------------------------------------------------------------------------------------
# stage 3: exact rational arithmetic in Python, entered from compiled code through numba's object mode


def _rounded(det: Fraction) -> float:
    """The exact ``det`` as a double: correctly rounded, saturated to +-inf, never 0.0 unless exact."""
    if det == 0:
        return 0.0
    sign = 1.0 if det > 0 else -1.0
    try:
        v = float(det)
    except OverflowError:
        return sign * math.inf
    return v if v != 0.0 else sign * _TINY


def _orient2d_rational(ax, ay, bx, by, cx, cy):
    """Stage 3 of :func:`orient2d` in Python: every double is a rational, the determinant exact."""
    ax, ay, bx, by, cx, cy = (Fraction(v) for v in (ax, ay, bx, by, cx, cy))
    return _rounded((ax - cx) * (by - cy) - (ay - cy) * (bx - cx))


def _incircle_rational(ax, ay, bx, by, cx, cy, dx, dy):
    """Stage 3 of :func:`incircle` in Python: the lifted 3 x 3 determinant in exact rationals."""
    ax, ay, bx, by, cx, cy, dx, dy = (Fraction(v) for v in (ax, ay, bx, by, cx, cy, dx, dy))
    adx, ady, bdx, bdy, cdx, cdy = ax - dx, ay - dy, bx - dx, by - dy, cx - dx, cy - dy
    return _rounded(
        (adx * adx + ady * ady) * (bdx * cdy - cdx * bdy)
        + (bdx * bdx + bdy * bdy) * (cdx * ady - adx * cdy)
        + (cdx * cdx + cdy * cdy) * (adx * bdy - bdx * ady)
    )


# nogil=False: an object-mode block takes the GIL whoever calls it (numba warns when a nogil function
# holds one); the callers keep nogil.
@jit(nogil=False)
def _orient2d_bigint(ax, ay, bx, by, cx, cy):
    """Stage 3 of :func:`orient2d`: exact evaluation for any finite input (:func:`_orient2d_rational`)."""
    with numba.objmode(r="float64"):
        r = _orient2d_rational(ax, ay, bx, by, cx, cy)
    return r


@jit(nogil=False)
def _incircle_bigint(ax, ay, bx, by, cx, cy, dx, dy):
    """Stage 3 of :func:`incircle`: exact evaluation for any finite input (:func:`_incircle_rational`)."""
    with numba.objmode(r="float64"):
        r = _incircle_rational(ax, ay, bx, by, cx, cy, dx, dy)
    return r


# ---------------------------------------------------------------------------------------------------------
# stage 2: exact expansion arithmetic


@jit(allocates=True)
def _orient2d_exact(ax, ay, bx, by, cx, cy):
    """Exact :func:`orient2d` (stages 2 and 3), for inputs the filter cannot decide.

    Notes
    -----
    ``acx, bcy, acy, bcx`` as exact two-term expansions from :func:`_two_diff`, scaled by ``2**s``
    (:func:`_differences`), then ``acx * bcy - acy * bcx`` in expansion arithmetic (at most 16
    components). Falls back to :func:`_orient2d_bigint` when a difference overflows or no ``s`` fits.
    Workspace: 8 slots of differences, 4 of scratch, 16 of result.
    """
    if not (
        math.isfinite(ax)
        and math.isfinite(ay)
        and math.isfinite(bx)
        and math.isfinite(by)
        and math.isfinite(cx)
        and math.isfinite(cy)
    ):
        return math.nan
    w = np.empty(28, np.float64)
    w[1], w[0] = _two_diff(ax, cx)
    w[3], w[2] = _two_diff(by, cy)
    w[5], w[4] = _two_diff(ay, cy)
    w[7], w[6] = _two_diff(bx, cx)
    s = _differences(w, np.intp(4), np.intp(2))
    if s == _ALL_ZERO:
        return 0.0
    if s == _NO_SCALE:
        return _orient2d_bigint(ax, ay, bx, by, cx, cy)
    # offsets typed as plain np.intp, not literals, so that numba compiles one version of each helper
    two, out, tmp = np.intp(2), np.intp(12), np.intp(8)
    n = _mul_acc(w, np.intp(0), two, two, two, out, np.intp(0), tmp, 1.0)
    n = _mul_acc(w, np.intp(4), two, np.intp(6), two, out, n, tmp, -1.0)
    if n == 0:
        return 0.0
    return _finish(w[out + n - 1], -2 * s)


@jit(allocates=True)
def _incircle_exact(ax, ay, bx, by, cx, cy, dx, dy):
    """Exact :func:`incircle` (stages 2 and 3), for inputs the filter cannot decide.

    Notes
    -----
    The six differences to d as exact two-term expansions, scaled by ``2**s`` (:func:`_differences`);
    then ``alift * (bdx*cdy - cdx*bdy) + blift * (cdx*ady - adx*cdy) + clift * (adx*bdy - bdx*ady)`` in
    expansion arithmetic, each lift and minor compressed before the product, the three products
    accumulated into one expansion. Worst-case lengths (no benefit from compression): 16 per lift or
    minor, 1536 for the sum; in practice a handful of components. Falls back to
    :func:`_incircle_bigint` when a difference overflows or no ``s`` fits.
    """
    if not (
        math.isfinite(ax)
        and math.isfinite(ay)
        and math.isfinite(bx)
        and math.isfinite(by)
        and math.isfinite(cx)
        and math.isfinite(cy)
        and math.isfinite(dx)
        and math.isfinite(dy)
    ):
        return math.nan
    # workspace: 0..11 differences (tail, head) of adx, ady, bdx, bdy, cdx, cdy; 12 lift; 28 minor;
    # 44 scratch (32); 76 the determinant (1536)
    w = np.empty(76 + 1536, np.float64)
    w[1], w[0] = _two_diff(ax, dx)
    w[3], w[2] = _two_diff(ay, dy)
    w[5], w[4] = _two_diff(bx, dx)
    w[7], w[6] = _two_diff(by, dy)
    w[9], w[8] = _two_diff(cx, dx)
    w[11], w[10] = _two_diff(cy, dy)
    s = _differences(w, np.intp(6), np.intp(4))
    if s == _ALL_ZERO:
        return 0.0
    if s == _NO_SCALE:
        return _incircle_bigint(ax, ay, bx, by, cx, cy, dx, dy)
    # offsets typed as plain np.intp, not literals, so that numba compiles one version of each helper
    two, zero = np.intp(2), np.intp(0)
    lift, minor, tmp, det = np.intp(12), np.intp(28), np.intp(44), np.intp(76)
    n = zero
    for k in range(3):
        # k = 0: alift * (bdx*cdy - cdx*bdy); 1: blift * (cdx*ady - adx*cdy); 2: clift * (adx*bdy - bdx*ady)
        i = 4 * k
        j = 4 * ((k + 1) % 3)
        h = 4 * ((k + 2) % 3)
        ln = _mul_acc(w, i, two, i, two, lift, zero, tmp, 1.0)
        ln = _mul_acc(w, i + 2, two, i + 2, two, lift, ln, tmp, 1.0)
        mn = _mul_acc(w, j, two, h + 2, two, minor, zero, tmp, 1.0)
        mn = _mul_acc(w, h, two, j + 2, two, minor, mn, tmp, -1.0)
        n = _mul_acc(w, lift, ln, minor, mn, det, n, tmp, 1.0)
    if n == 0:
        return 0.0
    return _finish(w[det + n - 1], -4 * s)


_EXACT_LO = 2.0**-400  # differences in this range: Dekker's products are exact (no partial product
_EXACT_HI = 2.0**400  # underflows below 2**-904 or overflows)


@jit(internal=True)
def _exactly_collinear(ax, ay, bx, by, cx, cy):
    """True when a, b, c are collinear and that shows without expansion arithmetic; False says nothing
    (stage 2 decides).

    The determinant is ``(ax - cx)(by - cy) - (ay - cy)(bx - cx)`` in exact arithmetic. Each product is
    exactly 0 when one of its coordinates is equal (``ax == cx`` or ``by == cy``; ``ay == cy`` or
    ``bx == cx``): both are, for nodes on a line parallel to an axis, the usual reason for leaving the
    filter (the determinant is 0.0 and so is its bound, but for the underflow guard). Otherwise, when the
    four differences are exact (``_two_diff`` tails zero) and within ``_EXACT_LO .. _EXACT_HI``, the two
    products are compared as two-term expansions (``_two_product``, exact there, and the pair is unique for
    a value). Stage 2 costs about 350 ns where this costs a few."""
    if not math.isfinite(ax + ay + bx + by + cx + cy):
        return False  # a non-finite input (stage 2 returns NaN), or a sum that overflows: stage 2 decides
    if (ax == cx or by == cy) and (ay == cy or bx == cx):
        return True
    acx, t0 = _two_diff(ax, cx)
    bcy, t1 = _two_diff(by, cy)
    acy, t2 = _two_diff(ay, cy)
    bcx, t3 = _two_diff(bx, cx)
    if t0 != 0.0 or t1 != 0.0 or t2 != 0.0 or t3 != 0.0:
        return False
    for d in (acx, bcy, acy, bcx):
        if d != 0.0 and not (_EXACT_LO <= abs(d) <= _EXACT_HI):
            return False
    p, e = _two_product(acx, bcy)
    q, f = _two_product(acy, bcx)
    return p == q and e == f


# The double-double stage of incircle: differences of at most this magnitude (or exactly zero) keep every
# product, lift and term of the determinant, and their low parts, far from overflow and underflow.
_DD_LO = 2.0**-200
_DD_HI = 2.0**200
# |double-double determinant - exact determinant| <= about 40 eps**2 times the permanent (see
# _incircle_double_double)
_DD_COEF = 256.0 * _EPS * _EPS


@jit(internal=True)
def _dd_add(xh, xl, yh, yl):
    """The sum of two double-double numbers, relative error at most 3 eps**2 (AccurateDWPlusDW of Joldes,
    Muller and Popescu, "Tight and rigorous error bounds for basic building blocks of double-word
    arithmetic", ACM TOMS 44 (2017), algorithm 6)."""
    sh, sl = _two_sum(xh, yh)
    th, tl = _two_sum(xl, yl)
    c = sl + th
    vh, vl = _fast_two_sum(sh, c)
    w = tl + vl
    return _fast_two_sum(vh, w)


@jit(internal=True)
def _dd_mul(xh, xl, yh, yl):
    """The product of two double-double numbers without a fused multiply-add, relative error at most
    7 eps**2 (DWTimesDW1, algorithm 10 of the same paper)."""
    ch, l1 = _two_product(xh, yh)
    cl2 = xh * yl + xl * yh
    return _fast_two_sum(ch, l1 + cl2)


@jit(internal=True)
def _incircle_double_double(ax, ay, bx, by, cx, cy, dx, dy):
    """(decided, value): the incircle determinant in double-double arithmetic from the exact differences,
    when that decides its sign; else (False, 0.0), and the expansion stage decides.

    Notes
    -----
    The differences are exact double-doubles (``_two_diff``). Each 2 x 2 minor ``p - q`` is off by at
    most (7 + 3) eps**2 times ``|p| + |q|`` (two products, one sum), each lift by (7 + 3) eps**2 of
    itself, each term ``lift * minor`` by 7 + 10 + 10 eps**2 times ``lift * (|p| + |q|)``, and the two
    sums add 3 eps**2 of the permanent each: under 40 eps**2 times the permanent in all, to first order
    (``_DD_COEF`` allows six times that, which also covers the rounding of the computed permanent).
    Nearly cocircular points, whose determinant the filter cannot tell from its rounding error (about
    eps times the permanent), are decided here; exactly cocircular ones go on to the expansion stage.
    Only differences within ``_DD_LO .. _DD_HI`` (or zero) are taken, so that no product overflows or
    underflows enough to matter.
    """
    adx, adxt = _two_diff(ax, dx)
    ady, adyt = _two_diff(ay, dy)
    bdx, bdxt = _two_diff(bx, dx)
    bdy, bdyt = _two_diff(by, dy)
    cdx, cdxt = _two_diff(cx, dx)
    cdy, cdyt = _two_diff(cy, dy)
    for d in (adx, ady, bdx, bdy, cdx, cdy):
        if d != 0.0 and not (_DD_LO <= abs(d) <= _DD_HI):
            return False, 0.0
    p1h, p1l = _dd_mul(bdx, bdxt, cdy, cdyt)
    q1h, q1l = _dd_mul(cdx, cdxt, bdy, bdyt)
    p2h, p2l = _dd_mul(cdx, cdxt, ady, adyt)
    q2h, q2l = _dd_mul(adx, adxt, cdy, cdyt)
    p3h, p3l = _dd_mul(adx, adxt, bdy, bdyt)
    q3h, q3l = _dd_mul(bdx, bdxt, ady, adyt)
    m1h, m1l = _dd_add(p1h, p1l, -q1h, -q1l)
    m2h, m2l = _dd_add(p2h, p2l, -q2h, -q2l)
    m3h, m3l = _dd_add(p3h, p3l, -q3h, -q3l)
    xh, xl = _dd_mul(adx, adxt, adx, adxt)
    yh, yl = _dd_mul(ady, adyt, ady, adyt)
    l1h, l1l = _dd_add(xh, xl, yh, yl)
    xh, xl = _dd_mul(bdx, bdxt, bdx, bdxt)
    yh, yl = _dd_mul(bdy, bdyt, bdy, bdyt)
    l2h, l2l = _dd_add(xh, xl, yh, yl)
    xh, xl = _dd_mul(cdx, cdxt, cdx, cdxt)
    yh, yl = _dd_mul(cdy, cdyt, cdy, cdyt)
    l3h, l3l = _dd_add(xh, xl, yh, yl)
    t1h, t1l = _dd_mul(l1h, l1l, m1h, m1l)
    t2h, t2l = _dd_mul(l2h, l2l, m2h, m2l)
    t3h, t3l = _dd_mul(l3h, l3l, m3h, m3l)
    sh, sl = _dd_add(t1h, t1l, t2h, t2l)
    det, _ = _dd_add(sh, sl, t3h, t3l)
    permanent = (
        (abs(p1h) + abs(q1h)) * l1h + (abs(p2h) + abs(q2h)) * l2h + (abs(p3h) + abs(q3h)) * l3h
    )
    bound = _DD_COEF * permanent
    if permanent > 0.0 and (det > bound or -det > bound):
        return True, det
    return False, 0.0


def _orient2d_stage2(ax, ay, bx, by, cx, cy):
    if _exactly_collinear(ax, ay, bx, by, cx, cy):
        return 0.0
    return _orient2d_exact(ax, ay, bx, by, cx, cy)


def _incircle_stage2(ax, ay, bx, by, cx, cy, dx, dy):
    if math.isfinite(ax + ay + bx + by + cx + cy + dx + dy):
        decided, det = _incircle_double_double(ax, ay, bx, by, cx, cy, dx, dy)
        if decided:
            return det
    return _incircle_exact(ax, ay, bx, by, cx, cy, dx, dy)


# Stages 2 and 3 compiled once as C functions: every kernel that calls a predicate links only its filter
# and a call by name (compiling them into each caller cost about 5 s of the compilation from an empty
# cache). Own Python functions, so that their cache files are not the dispatchers' above.
_orient2d_slow = c_entry(_orient2d_stage2, numba.float64(*[numba.float64] * 6), "delvor_orient2d_exact")
_incircle_slow = c_entry(_incircle_stage2, numba.float64(*[numba.float64] * 8), "delvor_incircle_exact")


# ---------------------------------------------------------------------------------------------------------
# public predicates


@jit
def orient2d(ax, ay, bx, by, cx, cy):
    """Orientation of the triangle a, b, c: > 0 counter-clockwise, < 0 clockwise, 0.0 collinear.

    Parameters
    ----------
    ax, ay, bx, by, cx, cy : float
        Coordinates of a, b, c (converted to float64).

    Returns
    -------
    float
        ``(ax - cx) * (by - cy) - (ay - cy) * (bx - cx)`` (twice the signed area) with the exact sign;
        exactly ``0.0`` iff the points are collinear. NaN for non-finite input.

    Notes
    -----
    Filter: ``|det| > (3 + 64 eps) eps (|detleft| + |detright|) + 2**-1022`` decides the sign with 4
    subtractions, 2 multiplications and no allocation; otherwise :func:`_orient2d_exact` (through its C
    entry point, see :func:`delvor.kernel._jit.c_entry`). The filter
    gives up on overflow (the bound is then inf or NaN) and near underflow (the absolute guard), so the
    sign is exact for every finite input.
    """
    ax = float(ax)
    ay = float(ay)
    bx = float(bx)
    by = float(by)
    cx = float(cx)
    cy = float(cy)
    detleft = (ax - cx) * (by - cy)
    detright = (ay - cy) * (bx - cx)
    det = detleft - detright
    errbound = _ORIENT_COEF * (abs(detleft) + abs(detright)) + _UNDERFLOW_GUARD
    if det > errbound or -det > errbound:
        return det
    return _orient2d_slow(ax, ay, bx, by, cx, cy)


@jit
def incircle(ax, ay, bx, by, cx, cy, dx, dy):
    """In-circle test: > 0 if d is strictly inside the circle through the counter-clockwise a, b, c.

    Parameters
    ----------
    ax, ay, bx, by, cx, cy : float
        Coordinates of a, b, c (converted to float64).
    dx, dy : float
        Coordinates of the query point d.

    Returns
    -------
    float
        The lifted determinant of the differences to d with the exact sign: > 0 inside, < 0 outside,
        exactly ``0.0`` iff a, b, c, d are cocircular (for counter-clockwise a, b, c; the sign flips for
        clockwise). NaN for non-finite input.

    Notes
    -----
    Filter: ``|det| > (10 + 256 eps) eps * permanent + 2**-1022 * (1 + alift + blift + clift)``, where the
    permanent is the determinant expression with absolute values of the 2 x 2 minors' products. The
    second term bounds the absolute error of underflowing products, which the lifts amplify. Otherwise
    :func:`_incircle_exact` (through its C entry point). No allocation on the filtered path.
    """
    ax = float(ax)
    ay = float(ay)
    bx = float(bx)
    by = float(by)
    cx = float(cx)
    cy = float(cy)
    dx = float(dx)
    dy = float(dy)
    adx = ax - dx
    bdx = bx - dx
    cdx = cx - dx
    ady = ay - dy
    bdy = by - dy
    cdy = cy - dy

    bdxcdy = bdx * cdy
    cdxbdy = cdx * bdy
    alift = adx * adx + ady * ady

    cdxady = cdx * ady
    adxcdy = adx * cdy
    blift = bdx * bdx + bdy * bdy

    adxbdy = adx * bdy
    bdxady = bdx * ady
    clift = cdx * cdx + cdy * cdy

    det = alift * (bdxcdy - cdxbdy) + blift * (cdxady - adxcdy) + clift * (adxbdy - bdxady)
    permanent = (
        (abs(bdxcdy) + abs(cdxbdy)) * alift
        + (abs(cdxady) + abs(adxcdy)) * blift
        + (abs(adxbdy) + abs(bdxady)) * clift
    )
    errbound = _INCIRCLE_COEF * permanent + _UNDERFLOW_GUARD * (1.0 + (alift + blift + clift))
    if det > errbound or -det > errbound:
        return det
    return _incircle_slow(ax, ay, bx, by, cx, cy, dx, dy)


# ---------------------------------------------------------------------------------------------------------
# floating-point helpers for the mesher


@jit
def circumcenter(ax, ay, bx, by, cx, cy):
    """Circumcenter ``(x, y)`` of the triangle a, b, c.

    Parameters
    ----------
    ax, ay, bx, by, cx, cy : float
        Coordinates of the three corners.

    Returns
    -------
    (float, float)
        The point equidistant from a, b and c; non-finite (inf or NaN) when a, b, c are collinear.

    Notes
    -----
    Computed as ``a + u`` with ``u`` from the differences to a (so a large common translation costs no
    accuracy in ``u``) and the denominator ``2 * orient2d(a, b, c)``, whose sign is exact and whose value
    is accurate to a few ulps whenever the filter decides. Plain floating point otherwise: the relative
    error grows like the condition number (circumradius over the shortest altitude).
    """
    ax = float(ax)
    ay = float(ay)
    bax = float(bx) - ax
    bay = float(by) - ay
    cax = float(cx) - ax
    cay = float(cy) - ay
    b2 = bax * bax + bay * bay
    c2 = cax * cax + cay * cay
    d = 2.0 * orient2d(ax, ay, bx, by, cx, cy)
    ux = (cay * b2 - bay * c2) / d
    uy = (bax * c2 - cax * b2) / d
    return ax + ux, ay + uy


@jit
def incenter(ax, ay, bx, by, cx, cy):
    """Incenter ``(x, y)`` of the triangle a, b, c (the centre of its inscribed circle).

    Parameters
    ----------
    ax, ay, bx, by, cx, cy : float
        Coordinates of the three corners.

    Returns
    -------
    (float, float)
        ``(la * a + lb * b + lc * c) / (la + lb + lc)`` with ``la = |bc|``, ``lb = |ca|``, ``lc = |ab|``;
        NaN when the three points coincide.

    Notes
    -----
    Evaluated as ``a + (lb * (b - a) + lc * (c - a)) / (la + lb + lc)`` so that a common translation costs
    no accuracy; side lengths by ``math.hypot`` (no overflow or underflow of the squares). Plain floating
    point; for a degenerate (collinear, not coincident) triangle it returns a point on the segment.
    """
    ax = float(ax)
    ay = float(ay)
    bax = float(bx) - ax
    bay = float(by) - ay
    cax = float(cx) - ax
    cay = float(cy) - ay
    la = math.hypot(float(cx) - float(bx), float(cy) - float(by))
    lb = math.hypot(cax, cay)
    lc = math.hypot(bax, bay)
    p = la + lb + lc
    return ax + (lb * bax + lc * cax) / p, ay + (lb * bay + lc * cay) / p
