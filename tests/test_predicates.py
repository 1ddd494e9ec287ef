"""Exact signs of orient2d / incircle against a fractions.Fraction oracle on adversarial inputs."""

from __future__ import annotations

import math
import random
from fractions import Fraction

import numba
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from delvor.kernel import predicates as pr
from delvor.kernel._jit import python_callable
from delvor.kernel.predicates import circumcenter, incenter, incircle, orient2d

# ----------------------------------------------------------------------------------------------------------
# oracles and helpers

# the error-free transformations are called from compiled code only (no Python entry point)
_two_sum, _two_diff, _two_product, _split, _differences = (
    python_callable(f) for f in (pr._two_sum, pr._two_diff, pr._two_product, pr._split, pr._differences)
)


def exact_orient(ax, ay, bx, by, cx, cy):
    ax, ay, bx, by, cx, cy = map(Fraction, (ax, ay, bx, by, cx, cy))
    return (ax - cx) * (by - cy) - (ay - cy) * (bx - cx)


def exact_incircle(ax, ay, bx, by, cx, cy, dx, dy):
    ax, ay, bx, by, cx, cy, dx, dy = map(Fraction, (ax, ay, bx, by, cx, cy, dx, dy))
    adx, ady, bdx, bdy, cdx, cdy = ax - dx, ay - dy, bx - dx, by - dy, cx - dx, cy - dy
    alift = adx * adx + ady * ady
    blift = bdx * bdx + bdy * bdy
    clift = cdx * cdx + cdy * cdy
    return alift * (bdx * cdy - cdx * bdy) + blift * (cdx * ady - adx * cdy) + clift * (adx * bdy - bdx * ady)


def naive_orient(ax, ay, bx, by, cx, cy):
    return (ax - cx) * (by - cy) - (ay - cy) * (bx - cx)


def naive_incircle(ax, ay, bx, by, cx, cy, dx, dy):
    adx, ady, bdx, bdy, cdx, cdy = ax - dx, ay - dy, bx - dx, by - dy, cx - dx, cy - dy
    alift = adx * adx + ady * ady
    blift = bdx * bdx + bdy * bdy
    clift = cdx * cdx + cdy * cdy
    return alift * (bdx * cdy - cdx * bdy) + blift * (cdx * ady - adx * cdy) + clift * (adx * bdy - bdx * ady)


def sgn(x):
    return (x > 0) - (x < 0)


def check_orient(*p):
    """Assert the predicate's sign is exact; return True when the naive formula got the sign wrong."""
    got = orient2d(*p)
    want = sgn(exact_orient(*p))
    assert sgn(got) == want, (p, got, want)
    if want == 0:
        assert got == 0.0
    return sgn(naive_orient(*p)) != want


def check_incircle(*p):
    got = incircle(*p)
    want = sgn(exact_incircle(*p))
    assert sgn(got) == want, (p, got, want)
    if want == 0:
        assert got == 0.0
    return sgn(naive_incircle(*p)) != want


def ulps(x, k):
    """x moved by k ulps."""
    for _ in range(abs(k)):
        x = math.nextafter(x, math.inf if k > 0 else -math.inf)
    return x


def stage_of(diffs_pairs, degree):
    """Which exact stage a set of raw coordinate pairs (a_i, b_i) -> a_i - b_i would take (2 or 3)."""
    w = np.empty(2 * len(diffs_pairs))
    for i, (a, b) in enumerate(diffs_pairs):
        w[2 * i + 1], w[2 * i] = _two_diff(a, b)
    return 3 if _differences(w, len(diffs_pairs), degree) == pr._NO_SCALE else 2


FINITE = st.floats(allow_nan=False, allow_infinity=False)
MODERATE = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, allow_infinity=False)


# ----------------------------------------------------------------------------------------------------------
# basics


def test_simple_signs():
    assert orient2d(0.0, 0.0, 1.0, 0.0, 0.0, 1.0) > 0
    assert orient2d(0.0, 0.0, 0.0, 1.0, 1.0, 0.0) < 0
    assert orient2d(0.0, 0.0, 1.0, 1.0, 2.0, 2.0) == 0.0
    assert orient2d(1.0, 1.0, 1.0, 1.0, 5.0, -3.0) == 0.0  # coincident points
    assert orient2d(0.0, 0.0, 1.0, 0.0, 0.0, 1.0) == 1.0  # twice the area
    # unit circle, counter-clockwise a, b, c
    a, b, c = (1.0, 0.0), (0.0, 1.0), (-1.0, 0.0)
    assert incircle(*a, *b, *c, 0.0, 0.0) > 0
    assert incircle(*a, *b, *c, 0.0, -1.0) == 0.0
    assert incircle(*a, *b, *c, 0.0, -2.0) < 0
    assert incircle(*c, *b, *a, 0.0, 0.0) < 0  # clockwise flips the sign
    assert incircle(*a, *b, *c, 0.0, 0.0) == 2.0


def test_integer_and_mixed_arguments_from_python():
    assert orient2d(0, 0, 1, 0, 0, 1) == 1.0
    assert orient2d(0, 0.0, 2, 2, 4.0, 4) == 0.0
    assert incircle(1, 0, 0, 1, -1, 0, 0, -1) == 0.0


def test_non_finite_input_gives_nan():
    assert math.isnan(orient2d(math.nan, 0.0, 1.0, 0.0, 0.0, 1.0))
    assert math.isnan(orient2d(math.inf, 0.0, 1.0, 0.0, 0.0, 1.0))
    assert math.isnan(incircle(1.0, 0.0, 0.0, 1.0, -1.0, 0.0, 0.0, -math.inf))
    assert math.isnan(incircle(1.0, 0.0, 0.0, math.nan, -1.0, 0.0, 0.0, 0.0))


def test_called_from_njit_function():
    @numba.njit(cache=False)
    def count_ccw(pts):
        n = 0
        s = 0.0
        for i in range(pts.shape[0] - 2):
            if orient2d(pts[i, 0], pts[i, 1], pts[i + 1, 0], pts[i + 1, 1], pts[i + 2, 0], pts[i + 2, 1]) > 0:
                n += 1
        for i in range(pts.shape[0] - 3):
            s += incircle(
                pts[i, 0],
                pts[i, 1],
                pts[i + 1, 0],
                pts[i + 1, 1],
                pts[i + 2, 0],
                pts[i + 2, 1],
                pts[i + 3, 0],
                pts[i + 3, 1],
            )
        x, y = circumcenter(0.0, 0.0, 2.0, 0.0, 0.0, 2.0)
        u, v = incenter(0.0, 0.0, 3.0, 0.0, 0.0, 4.0)
        # exactly collinear but inexact in floating point: the exact path runs inside the jitted caller
        z = orient2d(0.1, 0.1, 0.2, 0.2, 0.30000000000000004, 0.30000000000000004)
        return n, s, x, y, u, v, z

    rng = np.random.default_rng(1)
    pts = rng.random((50, 2))
    n, s, x, y, u, v, z = count_ccw(pts)
    want_n = sum(orient2d(*pts[i], *pts[i + 1], *pts[i + 2]) > 0 for i in range(48))
    assert n == want_n
    assert math.isfinite(s)
    assert (x, y) == (1.0, 1.0)
    assert (u, v) == pytest.approx((1.0, 1.0))
    assert sgn(z) == sgn(exact_orient(0.1, 0.1, 0.2, 0.2, 0.30000000000000004, 0.30000000000000004))


# ----------------------------------------------------------------------------------------------------------
# nearly collinear


def test_shewchuk_grid_orient2d():
    """orient2d(p, (12, 12), (24, 24)) for p on a 256 x 256 grid of one-ulp spacing at (0.5, 0.5).

    The exact value is 12 * (py - px), so the sign is sign(j - i); the naive formula gets a large part
    of the grid wrong.
    """
    ulp = math.ulp(0.5)
    wrong_naive = 0
    for i in range(256):
        px = 0.5 + i * ulp
        for j in range(256):
            py = 0.5 + j * ulp
            got = orient2d(px, py, 12.0, 12.0, 24.0, 24.0)
            want = sgn(j - i)
            assert sgn(got) == want, (i, j, got)
            if want == 0:
                assert got == 0.0
            wrong_naive += sgn(naive_orient(px, py, 12.0, 12.0, 24.0, 24.0)) != want
    assert wrong_naive > 1000  # the classic picture: the naive formula is wrong in many places
    # the analytic oracle agrees with Fraction on a sample
    for i, j in [(0, 0), (3, 200), (255, 254), (17, 17), (128, 3)]:
        px, py = 0.5 + i * ulp, 0.5 + j * ulp
        assert sgn(exact_orient(px, py, 12.0, 12.0, 24.0, 24.0)) == sgn(j - i)


@pytest.mark.parametrize("slope", [1.0, 0.1, 3.0, -7.3, 1e-3, 123456.789, math.pi])
def test_points_on_line_with_last_bit_perturbations(slope):
    rng = random.Random(int(slope * 1000) & 0xFFFF)
    wrong_naive = 0
    for _ in range(300):
        xs = [rng.uniform(-100.0, 100.0) for _ in range(3)]
        pts = [(x, x * slope) for x in xs]
        (ax, ay), (bx, by), (cx, cy) = pts
        for k in (-2, -1, 0, 1, 2):
            wrong_naive += check_orient(ax, ay, bx, by, cx, ulps(cy, k))
            wrong_naive += check_orient(ax, ulps(ay, k), bx, by, cx, cy)
            wrong_naive += check_orient(ulps(ax, k), ay, bx, ulps(by, -k), cx, cy)
    assert wrong_naive > 0


def test_points_just_off_a_line():
    rng = random.Random(7)
    wrong_naive = 0
    for _ in range(1000):
        ax, ay = rng.uniform(-1, 1), rng.uniform(-1, 1)
        bx, by = rng.uniform(-1, 1), rng.uniform(-1, 1)
        t = rng.uniform(-3, 3)
        nx, ny = -(by - ay), bx - ax
        off = rng.choice([0.0, 1e-13, -1e-13, 1e-16, -1e-17, 1e-300])
        cx = ax + t * (bx - ax) + off * nx
        cy = ay + t * (by - ay) + off * ny
        wrong_naive += check_orient(ax, ay, bx, by, cx, cy)
    assert wrong_naive > 0


def test_exactly_collinear_scaled_and_translated_by_powers_of_two():
    base = [(0.0, 0.0), (1.0, 1.0), (3.0, 3.0), (-5.0, -5.0), (1.0, 3.0), (2.0, 5.0)]  # two lines
    for k in range(-1060, 1000, 53):
        for j in (k - 30, k, k + 20):
            sx, t = 2.0**k, 2.0**j if -1074 <= j <= 1020 else 0.0
            p = [(x * sx + t, y * sx - t) for x, y in base]
            for a, b, c in [(0, 1, 2), (1, 3, 0), (4, 5, 0), (0, 4, 5)]:
                args = (*p[a], *p[b], *p[c])
                if sgn(exact_orient(*args)) == 0:
                    assert orient2d(*args) == 0.0
                check_orient(*args)


def test_the_collinear_shortcut_of_stage_two_answers_only_exact_zeros():
    """Stage 2 of orient2d first asks whether the points are collinear in a way that needs no expansion
    arithmetic (a product with an equal coordinate, or exact differences with equal exact products): that
    test may say True only where the exact determinant is 0, and it must say True for nodes on an
    axis-parallel line and on exactly representable diagonals; orient2d then returns exactly 0.0."""
    shortcut = python_callable(pr._exactly_collinear)
    rng = random.Random(17)
    hits = 0
    for _ in range(4000):
        kind = rng.randrange(4)
        x0, y0, h = rng.uniform(-1e3, 1e3), rng.uniform(-1e3, 1e3), rng.uniform(1e-3, 10)
        xs = [x0 + h * rng.randrange(-50, 50) / 8 for _ in range(3)]
        if kind == 0:  # on a horizontal line
            p = (xs[0], y0, xs[1], y0, xs[2], y0)
        elif kind == 1:  # on a vertical line
            p = (y0, xs[0], y0, xs[1], y0, xs[2])
        elif kind == 2:  # on a diagonal with small integer steps (exact)
            t = [rng.randrange(-64, 64) for _ in range(3)]
            p = (t[0] * 0.25, t[0] * 0.75, t[1] * 0.25, t[1] * 0.75, t[2] * 0.25, t[2] * 0.75)
        else:  # nearly collinear: a rounded point of a general line, or one ulp off it
            a, b = rng.uniform(-3, 3), rng.uniform(-3, 3)
            p = tuple(v for x in xs for v in (x, a * x + b))
            if rng.random() < 0.5:
                p = p[:5] + (math.nextafter(p[5], math.inf),)
        exact = exact_orient(*p)
        said = shortcut(*p)
        assert not said or exact == 0, p
        if kind < 3:
            assert said, p
            hits += 1
        if exact == 0:
            assert orient2d(*p) == 0.0
        check_orient(*p)
    assert hits > 2500
    # outside the range where Dekker's products are exact the product test declines (stage 2 scales)
    tiny = (0.0, 0.0, 2.0**-450, 2.0**-450, 3.0 * 2.0**-450, 3.0 * 2.0**-450)
    huge = (0.0, 0.0, 2.0**600, 2.0**600, 3.0 * 2.0**600, 3.0 * 2.0**600)
    for p in (tiny, huge):
        assert not shortcut(*p) and orient2d(*p) == 0.0
    assert shortcut(0.0, 5.0, 2.0**-450, 5.0, 2.0**600, 5.0)  # on a horizontal line at any scale
    for p in ((math.nan, 0.0, 1.0, 0.5, 2.0, 1.0), (math.inf, 0.0, math.inf, 0.0, math.inf, 0.0)):
        assert not shortcut(*p) and math.isnan(orient2d(*p))


# ----------------------------------------------------------------------------------------------------------
# cocircular


UNIT = [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)]
PYTHAGOREAN = [
    (5.0, 0.0),
    (4.0, 3.0),
    (3.0, 4.0),
    (0.0, 5.0),
    (-3.0, 4.0),
    (-4.0, 3.0),
    (-5.0, 0.0),
    (-4.0, -3.0),
    (-3.0, -4.0),
    (0.0, -5.0),
    (3.0, -4.0),
    (4.0, -3.0),
]  # counter-clockwise


@pytest.mark.parametrize("k", [-1000, -600, -300, -150, -52, -1, 0, 1, 30, 150, 300, 600, 1000])
def test_exactly_cocircular_unit_points_scaled_and_translated(k):
    for j in (None, k, k + 5, k + 20):
        s = 2.0**k
        t = 0.0 if j is None else 2.0**j
        p = [(x * s + t, y * s - t) for x, y in UNIT]
        for rot in range(4):
            a, b, c, d = (p[(rot + i) % 4] for i in range(4))
            assert incircle(*a, *b, *c, *d) == 0.0
            assert exact_incircle(*a, *b, *c, *d) == 0
            # one ulp inward / outward along y of d
            for kk in (-1, 1):
                check_incircle(*a, *b, *c, d[0], ulps(d[1], kk))
                check_incircle(*a, *b, *c, ulps(d[0], kk), d[1])


def test_pythagorean_points_are_cocircular_everywhere():
    rng = random.Random(3)
    shifts = [(0.0, 0.0), (1e6, -1e6), (2.0**40, 3.0**20), (123456789.0, 987654321.0)]
    for cx0, cy0 in shifts:
        pts = [(x + cx0, y + cy0) for x, y in PYTHAGOREAN]
        for _ in range(60):
            i, j, k, m = sorted(rng.sample(range(len(pts)), 4))
            a, b, c = pts[i], pts[j], pts[k]  # counter-clockwise (increasing angle)
            assert orient2d(*a, *b, *c) > 0
            assert incircle(*a, *b, *c, *pts[m]) == 0.0
            # nearby points: the centre is inside, a far point outside, ulp moves are decided exactly
            assert incircle(*a, *b, *c, cx0, cy0) > 0
            assert incircle(*a, *b, *c, cx0 + 6.0, cy0) < 0
            dx, dy = pts[m]
            for kk in (-3, -1, 1, 3):
                check_incircle(*a, *b, *c, ulps(dx, kk), dy)
                check_incircle(*a, *b, *c, dx, ulps(dy, kk))


def test_incircle_grid_around_a_point_of_the_circle():
    """d on a 48 x 48 ulp grid around (0, -1) for the unit circle translated to (0.5, 0.5)."""
    a, b, c = (1.5, 0.5), (0.5, 1.5), (-0.5, 0.5)
    ulp = math.ulp(0.5)
    wrong_naive = 0
    for i in range(-24, 24):
        for j in range(-24, 24):
            wrong_naive += check_incircle(*a, *b, *c, 0.5 + i * ulp, -0.5 + j * ulp * 2)
    assert wrong_naive > 0


def test_nearly_cocircular_rounded_points():
    rng = random.Random(11)
    wrong_naive = 0
    for _ in range(600):
        cx0, cy0 = rng.uniform(-10, 10), rng.uniform(-10, 10)
        r = rng.uniform(0.1, 10)
        angles = sorted(rng.uniform(0, 2 * math.pi) for _ in range(4))
        p = [(cx0 + r * math.cos(t), cy0 + r * math.sin(t)) for t in angles]
        wrong_naive += check_incircle(*p[0], *p[1], *p[2], *p[3])
        wrong_naive += check_incircle(*p[0], *p[1], *p[2], ulps(p[3][0], 1), p[3][1])
    assert wrong_naive > 0


# ----------------------------------------------------------------------------------------------------------
# translation and scale


@pytest.mark.parametrize("offset", [1e5, 1e6, 1e7, 1e8, 1e9, 1e10, -3.3e9])
def test_large_translations_with_tiny_offsets(offset):
    rng = random.Random(int(abs(offset)) % 1000)
    u = math.ulp(offset)
    wrong_o = wrong_i = 0
    for _ in range(300):
        pts = [(offset + rng.randint(-8, 8) * u, offset + rng.randint(-8, 8) * u) for _ in range(4)]
        wrong_o += check_orient(*pts[0], *pts[1], *pts[2])
        wrong_i += check_incircle(*pts[0], *pts[1], *pts[2], *pts[3])
        # rounded points of a line and of a circle far from the origin, spread at the offset's scale
        t = rng.uniform(-1, 1)
        q = [(x, offset + x * t) for x in (offset * rng.uniform(0.5, 1.5) for _ in range(3))]
        wrong_o += check_orient(*q[0], *q[1], *q[2])
        angles = sorted(rng.uniform(0, 6.28) for _ in range(4))
        r = [(offset * (1 + 0.5 * math.cos(a)), offset * (1 + 0.5 * math.sin(a))) for a in angles]
        wrong_i += check_incircle(*r[0], *r[1], *r[2], *r[3])
    assert wrong_o > 0 and wrong_i > 0


@pytest.mark.parametrize("exp10", [-300, -200, -150, -120, -75, -30, -1, 0, 1, 30, 75, 120, 150, 200, 300])
def test_tiny_and_huge_scales(exp10):
    """Random and nearly degenerate configurations at scales 1e-300 .. 1e300 (any scale is supported)."""
    rng = random.Random(exp10 + 1000)
    s = 10.0**exp10
    for _ in range(150):
        p = [(rng.uniform(-1, 1) * s, rng.uniform(-1, 1) * s) for _ in range(4)]
        check_orient(*p[0], *p[1], *p[2])
        check_incircle(*p[0], *p[1], *p[2], *p[3])
        # collinear up to rounding
        t = rng.uniform(-2, 2)
        c = (p[0][0] + t * (p[1][0] - p[0][0]), p[0][1] + t * (p[1][1] - p[0][1]))
        check_orient(*p[0], *p[1], *c)
        # cocircular up to rounding
        r = [(s * math.cos(a), s * math.sin(a)) for a in sorted(rng.uniform(0, 6.28) for _ in range(4))]
        check_incircle(*r[0], *r[1], *r[2], *r[3])


def test_scale_and_translation_invariance_by_exact_operations():
    """Scaling by 2**k and translating by a representable grid shift never changes the sign."""
    rng = random.Random(5)
    for _ in range(300):
        # points on a 2**-20 grid in [-1, 1]: translation by multiples of 2**-20 below 2**30 is exact
        p = [
            (rng.randint(-(2**20), 2**20) * 2.0**-20, rng.randint(-(2**20), 2**20) * 2.0**-20)
            for _ in range(4)
        ]
        if rng.random() < 0.5:  # make a, b, c collinear or a, b, c, d cocircular-ish on the grid
            p[2] = (2 * p[1][0] - p[0][0], 2 * p[1][1] - p[0][1])
        so = sgn(orient2d(*p[0], *p[1], *p[2]))
        si = sgn(incircle(*p[0], *p[1], *p[2], *p[3]))
        assert so == sgn(exact_orient(*p[0], *p[1], *p[2]))
        assert si == sgn(exact_incircle(*p[0], *p[1], *p[2], *p[3]))
        k = rng.randint(-900, 900)
        tx, ty = rng.randint(-(2**29), 2**29) * 2.0**-20, rng.randint(-(2**29), 2**29) * 2.0**-20
        q = [(math.ldexp(x + tx, k), math.ldexp(y + ty, k)) for x, y in p]
        assert sgn(orient2d(*q[0], *q[1], *q[2])) == so
        assert sgn(incircle(*q[0], *q[1], *q[2], *q[3])) == si


def test_underflow_in_the_filter_is_not_trusted():
    # The naive products underflow to zero; the exact determinants are -1e-400 and +2**-2100.
    assert orient2d(0.0, 0.0, 1.0, 1e-200, 1e-200, 0.0) < 0
    assert naive_orient(0.0, 0.0, 1.0, 1e-200, 1e-200, 0.0) == 0.0
    check_orient(0.0, 0.0, 2.0**-1050, 0.0, 0.0, 2.0**-1050)
    check_orient(0.0, 0.0, 5e-324, 0.0, 0.0, 5e-324)
    check_orient(5e-324, 0.0, 0.0, 5e-324, -5e-324, 1e-320)
    check_incircle(1e-160, 0.0, 0.0, 1e-160, -1e-160, 0.0, 0.0, -1e-160 * (1 - 2**-52))
    check_incircle(1.0, 0.0, 0.0, 1.0, -1.0, 0.0, 1e-170, -1.0)  # cocircular up to a 1e-170 move
    v = incircle(1e-100, 0.0, 0.0, 1e-100, -1e-100, 0.0, 0.0, 0.0)  # exact value 2e-400
    assert v == 5e-324  # below the double range: the sign survives as the smallest subnormal


def test_overflow_and_mixed_extremes_take_the_integer_stage():
    big = 1.7976931348623157e308
    cases_o = [
        (big, big, -big, -big, 0.0, 0.0),
        (big, -big, -big, big, big * 0.5, -big * 0.5),
        (big, 1e-300, -big, 0.0, 1e-300, 5e-324),
        (1e300, 1e-300, 1e-300, 1e300, 3e-310, 7e299),
        (1.0, 2.0**-1074, 2.0**1000, 2.0**-1000, -(2.0**1000), 2.0**-1073),
    ]
    for args in cases_o:
        check_orient(*args)
    assert stage_of([(big, 0.0), (-big, 0.0), (big, -big), (0.0, 0.0)], 2) == 3
    assert stage_of([(1.0, 2.0**-1074), (2.0**1000, 1.0)], 2) == 3
    cases_i = [
        (1e300, 0.0, 0.0, 1e300, -1e300, 0.0, 0.0, -1e300),
        (1e300, 0.0, 0.0, 1e300, -1e300, 0.0, 1e-300, -1e300),
        (1.0, 1e-200, 1e-200, 1.0, -1.0, 1e-200, 0.0, -1.0),
        (big, 0.0, 0.0, big, -big, 0.0, 0.0, -big),
        (1e150, 1e-150, -1e150, 3e-150, 2e-150, 1e150, 0.0, -1e150),
    ]
    for args in cases_i:
        check_incircle(*args)
    assert stage_of([(1.0, 1e-200), (1e-200, 0.0)], 4) == 3
    assert stage_of([(1e150, 1e-150), (2e-150, 0.0)], 4) == 3
    assert stage_of([(1.0, 0.1), (0.3, 0.7)], 4) == 2


# ----------------------------------------------------------------------------------------------------------
# the exact path is exercised, and the exact stages are right on their own


@pytest.mark.parametrize("exp2", [-190, -100, -40, -1, 0, 1, 40, 100, 190])
def test_the_double_double_stage_decides_only_with_the_exact_sign(exp2):
    """The double-double stage of incircle against ``Fraction``: on rounded points of circles (nearly
    cocircular, which the filter cannot decide), their last-bit neighbours and exactly cocircular integer
    points, at scales 2**-190 .. 2**190 and far from the origin, every value it decides has the exact
    sign; it decides nearly all of the rounded ones and none of the exact ones (those are 0, for the
    expansion stage); differences outside its range it leaves alone."""
    dd = python_callable(pr._incircle_double_double)
    rng = random.Random(exp2 + 500)
    s = 2.0**exp2
    decided = tried = 0
    for _ in range(400):
        cx0, cy0 = rng.uniform(-10, 10) * s, rng.uniform(-10, 10) * s
        if rng.random() < 0.3:
            cx0 += s * 2.0**30  # far from the origin: the differences lose their low bits to rounding
        r = rng.uniform(0.01, 10) * s
        angles = sorted(rng.uniform(0, 2 * math.pi) for _ in range(4))
        p = [(cx0 + r * math.cos(t), cy0 + r * math.sin(t)) for t in angles]
        for q in (p, p[:3] + [(ulps(p[3][0], 1), p[3][1])], p[:3] + [(p[3][0], ulps(p[3][1], -2))]):
            args = [c for xy in q for c in xy]
            ok, value = dd(*args)
            tried += 1
            if ok:
                decided += 1
                assert sgn(value) == sgn(exact_incircle(*args)) != 0, args
    assert decided > 0.99 * tried
    for a, b in ((3, 4), (5, 12), (8, 15), (20, 21)):  # Pythagorean: (+-a, +-b) and (+-b, +-a) on one circle
        c = math.hypot(a, b)
        pts = [(a * s, b * s), (-b * s, a * s), (-a * s, -b * s), (b * s, -a * s), (c * s, 0.0)]
        for quad in ((0, 1, 2, 3), (0, 1, 2, 4), (4, 1, 3, 0)):
            args = [v for k in quad for v in pts[k]]
            assert exact_incircle(*args) == 0
            assert dd(*args) == (False, 0.0)
    out = [0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 2.0**-250, 2.0**-250]  # differences below the stage's range
    assert dd(*out) == (False, 0.0)


def test_exact_path_is_exercised_and_right():
    """Adversarial inputs where the naive formulas give the wrong sign; the predicates get all of them."""
    rng = random.Random(2024)
    wrong_o = wrong_i = 0
    for _ in range(2000):
        ax, ay = rng.uniform(-1, 1), rng.uniform(-1, 1)
        bx, by = rng.uniform(-1, 1), rng.uniform(-1, 1)
        t = rng.uniform(-2, 2)
        c = (ax + t * (bx - ax), ay + t * (by - ay))
        wrong_o += check_orient(ax, ay, bx, by, *c)
        ang = sorted(rng.uniform(0, 6.28) for _ in range(4))
        r = [(0.3 + math.cos(a), -0.7 + math.sin(a)) for a in ang]
        wrong_i += check_incircle(*r[0], *r[1], *r[2], *r[3])
    # a sizeable share of these would be decided wrongly without the exact stage
    assert wrong_o > 50, wrong_o
    assert wrong_i > 50, wrong_i


@settings(max_examples=400, deadline=None)
@given(st.lists(FINITE, min_size=8, max_size=8))
def test_exact_stages_alone_match_fraction_everywhere(v):
    """Stage 2 (with its stage-3 fallbacks) and stage 3 alone, on arbitrary finite input."""
    want_o = sgn(exact_orient(*v[:6]))
    want_i = sgn(exact_incircle(*v))
    assert sgn(pr._orient2d_exact(*v[:6])) == want_o
    assert sgn(pr._orient2d_bigint(*v[:6])) == want_o
    assert sgn(pr._incircle_exact(*v)) == want_i
    assert sgn(pr._incircle_bigint(*v)) == want_i


@settings(max_examples=400, deadline=None)
@given(st.lists(MODERATE, min_size=8, max_size=8), st.integers(-800, 800))
def test_expansion_stage_magnitude(v, k):
    """Stage 2 returns the exact value rounded to about one ulp (here within 1e-15 relative)."""
    v = [math.ldexp(x, k // 4) for x in v]
    eo = exact_orient(*v[:6])
    ei = exact_incircle(*v)
    go = pr._orient2d_exact(*v[:6])
    gi = pr._incircle_exact(*v)
    for got, want in ((go, eo), (gi, ei)):
        if want == 0:
            assert got == 0.0
        elif abs(want) < Fraction(2.0**-1000) or abs(want) > Fraction(2.0**1000):
            assert sgn(got) == sgn(want)
        else:
            assert abs(Fraction(got) - want) <= abs(want) * Fraction(1, 10**15)
    bo = pr._orient2d_bigint(*v[:6])
    bi = pr._incircle_bigint(*v)
    for got, want in ((bo, eo), (bi, ei)):
        if want != 0 and Fraction(2.0**-1000) < abs(want) < Fraction(2.0**1000):
            assert abs(Fraction(got) - want) <= abs(want) * Fraction(1, 10**15)


def test_filter_path_magnitude_is_close():
    rng = random.Random(9)
    for _ in range(500):
        v = [rng.uniform(-10, 10) for _ in range(8)]
        for got, want in ((orient2d(*v[:6]), exact_orient(*v[:6])), (incircle(*v), exact_incircle(*v))):
            assert abs(Fraction(got) - want) <= abs(want) * Fraction(1, 10**6) + Fraction(1, 10**9)


SAFE = st.floats(min_value=-(2.0**400), max_value=2.0**400, allow_nan=False, allow_infinity=False).filter(
    lambda x: x == 0.0 or abs(x) > 2.0**-400
)


@settings(max_examples=500, deadline=None)
@given(SAFE, SAFE)
def test_error_free_transformations_are_exact(a, b):
    """two_sum / two_diff / two_product (Dekker, no fused multiply-add) represent the result exactly."""
    x, y = _two_sum(a, b)
    assert x == a + b and Fraction(x) + Fraction(y) == Fraction(a) + Fraction(b)
    x, y = _two_diff(a, b)
    assert x == a - b and Fraction(x) + Fraction(y) == Fraction(a) - Fraction(b)
    x, y = _two_product(a, b)
    assert x == a * b and Fraction(x) + Fraction(y) == Fraction(a) * Fraction(b)
    hi, lo = _split(a)
    assert hi + lo == a and Fraction(hi) + Fraction(lo) == Fraction(a)


# ----------------------------------------------------------------------------------------------------------
# random inputs (hypothesis)


@settings(max_examples=600, deadline=None)
@given(st.lists(FINITE, min_size=8, max_size=8))
def test_random_full_range_floats(v):
    check_orient(*v[:6])
    check_incircle(*v)


@settings(max_examples=600, deadline=None)
@given(st.lists(MODERATE, min_size=8, max_size=8))
def test_random_moderate_floats(v):
    check_orient(*v[:6])
    check_incircle(*v)


@st.composite
def near_collinear(draw):
    ax, ay, bx, by = (draw(MODERATE) for _ in range(4))
    t = draw(st.floats(-4, 4))
    cx, cy = ax + t * (bx - ax), ay + t * (by - ay)
    cx = ulps(cx, draw(st.integers(-2, 2)))
    cy = ulps(cy, draw(st.integers(-2, 2)))
    k = draw(st.integers(-300, 300))
    return tuple(math.ldexp(x, k) for x in (ax, ay, bx, by, cx, cy))


@st.composite
def near_cocircular(draw):
    x0, y0 = draw(MODERATE), draw(MODERATE)
    r = draw(st.floats(1e-6, 1e6))
    angles = sorted(draw(st.lists(st.floats(0, 2 * math.pi), min_size=4, max_size=4)))
    p = [(x0 + r * math.cos(a), y0 + r * math.sin(a)) for a in angles]
    dx = ulps(p[3][0], draw(st.integers(-2, 2)))
    dy = ulps(p[3][1], draw(st.integers(-2, 2)))
    k = draw(st.integers(-200, 200))
    return tuple(math.ldexp(x, k) for x in (*p[0], *p[1], *p[2], dx, dy))


@settings(max_examples=800, deadline=None)
@given(near_collinear())
def test_hypothesis_near_collinear(p):
    check_orient(*p)
    # permutations change the sign as the determinant does
    a, b, c = p[0:2], p[2:4], p[4:6]
    s = sgn(orient2d(*a, *b, *c))
    assert sgn(orient2d(*b, *c, *a)) == s
    assert sgn(orient2d(*b, *a, *c)) == -s


@settings(max_examples=800, deadline=None)
@given(near_cocircular())
def test_hypothesis_near_cocircular(p):
    check_incircle(*p)
    a, b, c, d = p[0:2], p[2:4], p[4:6], p[6:8]
    s = sgn(incircle(*a, *b, *c, *d))
    assert sgn(incircle(*b, *c, *a, *d)) == s
    assert sgn(incircle(*b, *a, *c, *d)) == -s


# ----------------------------------------------------------------------------------------------------------
# circumcenter and incenter


def test_circumcenter_values():
    assert circumcenter(0.0, 0.0, 2.0, 0.0, 0.0, 2.0) == (1.0, 1.0)
    x, y = circumcenter(3.0, 4.0, 5.0, 0.0, -3.0, -4.0)  # on the circle of radius 5 about the origin
    assert abs(x) < 1e-15 and abs(y) < 1e-15
    # large translation: the offset relative to a keeps full accuracy
    t = 1e9
    x, y = circumcenter(t + 0.0, t + 0.0, t + 2.0, t + 0.0, t + 0.0, t + 2.0)
    assert (x, y) == (t + 1.0, t + 1.0)
    rng = random.Random(4)
    for _ in range(200):
        p = [(rng.uniform(-5, 5), rng.uniform(-5, 5)) for _ in range(3)]
        if abs(orient2d(*p[0], *p[1], *p[2])) < 1e-3:
            continue
        x, y = circumcenter(*p[0], *p[1], *p[2])
        r = [math.hypot(x - px, y - py) for px, py in p]
        assert max(r) - min(r) <= 1e-9 * max(r)
    x, y = circumcenter(0.0, 0.0, 1.0, 1.0, 2.0, 2.0)
    assert not (math.isfinite(x) and math.isfinite(y))


def test_incenter_values():
    assert incenter(0.0, 0.0, 3.0, 0.0, 0.0, 4.0) == pytest.approx((1.0, 1.0), abs=1e-15)
    x, y = incenter(1e8, 1e8, 1e8 + 3.0, 1e8, 1e8, 1e8 + 4.0)
    assert (x - 1e8, y - 1e8) == pytest.approx((1.0, 1.0), abs=1e-7)
    rng = random.Random(8)
    for _ in range(200):
        p = [(rng.uniform(-5, 5), rng.uniform(-5, 5)) for _ in range(3)]
        if abs(orient2d(*p[0], *p[1], *p[2])) < 1e-3:
            continue
        if orient2d(*p[0], *p[1], *p[2]) < 0:
            p[1], p[2] = p[2], p[1]
        x, y = incenter(*p[0], *p[1], *p[2])
        # equidistant from the three sides, and inside
        dist = []
        for i in range(3):
            (ux, uy), (vx, vy) = p[i], p[(i + 1) % 3]
            area2 = orient2d(ux, uy, vx, vy, x, y)
            assert area2 > 0
            dist.append(area2 / math.hypot(vx - ux, vy - uy))
        assert max(dist) - min(dist) <= 1e-9 * max(dist)
    assert all(math.isnan(v) for v in incenter(1.0, 1.0, 1.0, 1.0, 1.0, 1.0))


def test_stage_three_from_compiled_code_running_without_the_gil():
    """Stage 3 runs in Python (an object-mode block, which takes the GIL); kernels run with the GIL
    released, here from several threads at once."""
    import threading

    import numba

    @numba.njit(nogil=True)
    def signs(v, out):
        for k in range(v.shape[0]):
            out[k, 0] = pr.orient2d(v[k, 0], v[k, 1], v[k, 2], v[k, 3], v[k, 4], v[k, 5])
            out[k, 1] = pr.incircle(v[k, 0], v[k, 1], v[k, 2], v[k, 3], v[k, 4], v[k, 5], v[k, 6], v[k, 7])

    rng = np.random.default_rng(5)
    # exponent spreads that stage 2 cannot scale (1e-300 next to 1e300) and overflowing differences
    v = rng.choice([1e300, -1e300, 1.7e308, -1.7e308, 1e-300, 3e-310, 0.0, 1.0], size=(200, 8))
    want = np.array([[sgn(exact_orient(*r[:6])), sgn(exact_incircle(*r))] for r in v])
    outs = [np.zeros((200, 2)) for _ in range(4)]
    threads = [threading.Thread(target=signs, args=(v, out)) for out in outs]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for out in outs:
        assert (np.sign(out) == want).all()
    assert (want == 0).sum() < 150 and (want != 0).any()
