"""Refinement: location test (eq. 4), spacing test (eqs. 5-8), shape test (rho) and the element sweep.

The sweep (section 5.5). The paper numbers elements so that every element not yet tested, regenerated
ones included, has a number >= E_{k+1} = min{numbers in B_{k+1}}; the next location test starts at
E_{k+1}, and refinement ends when no element from E_{k+1} to the last one is picked. The paper gets
there by stacking the survivors down after every insertion, which costs O(n) per insertion. Here the
same order is kept with O(1) bookkeeping: the untested elements sit in a first-in first-out ring
``Q`` (position in the ring = element number from E_{k+1} on), regenerated elements reuse the removed
elements' slots and join at the back, and refinement ends when the ring is empty.

Candidate criteria (what a quality mesher adds to the paper's "too big" screening): an element is
picked when its circumradius exceeds ``size_ratio * D / sqrt(3)`` (D the target spacing at its
centroid; an equilateral triangle of side D has R = D / sqrt(3)) or when its smallest angle is below
``min_angle``. A picked element gets the prospective node of eq. (4); it becomes a regular node only if
it passes the location, spacing and shape tests.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import jit
from .insert import CNT_POINTS, boundary_chain, chain_is_star, fan, remeshing_block
from .locate import walk
from .predicates import orient2d
from .prefetch import prefetch_row
from .sizing_kernel import target_size
from .status import (  # noqa: F401 - the refinement statistics' slots (RS array), re-exported
    RS_INSERTED,
    RS_REJECT_LOCATION,
    RS_REJECT_SHAPE,
    RS_REJECT_SPACING,
    RS_REJECT_STAR,
    RS_SIZE,
    RS_TESTED,
)
from .topology import FULL_POINTS, FULL_TRIANGLES, MAX_POINTS, OK, WALK_FAILED, nxt

SQRT2 = math.sqrt(2.0)
SQRT3 = math.sqrt(3.0)


@jit(internal=True)
def prospective_node(ax, ay, bx, by, cx, cy):
    """Prospective node of eq. (4): x_j = (1 - w) x_I + w x_C, w = 2 R_I / R_C.

    Returns (x, y, R_C, R_I).

    Notes
    -----
    Section 5.1, location test. The circumcentre is taken relative to corner a for accuracy.
    """
    bax = bx - ax
    bay = by - ay
    cax = cx - ax
    cay = cy - ay
    lab = math.sqrt(bax * bax + bay * bay)
    lbc = math.sqrt((cx - bx) ** 2 + (cy - by) ** 2)
    lca = math.sqrt(cax * cax + cay * cay)
    d = 2.0 * (bax * cay - bay * cax)
    b2 = bax * bax + bay * bay
    c2 = cax * cax + cay * cay
    ux = (cay * b2 - bay * c2) / d
    uy = (bax * c2 - cax * b2) / d
    rc = math.sqrt(ux * ux + uy * uy)
    per = lab + lbc + lca
    area = 0.5 * abs(d) * 0.5
    ri = 2.0 * area / per
    # incentre: corners weighted by the opposite side lengths
    ix = (lbc * ax + lca * bx + lab * cx) / per
    iy = (lbc * ay + lca * by + lab * cy) / per
    w = 2.0 * ri / rc  # eq. (4): weighting ratio, 1 for an equilateral triangle
    if w > 1.0:
        w = 1.0
    x = (1.0 - w) * ix + w * (ax + ux)
    y = (1.0 - w) * iy + w * (ay + uy)
    return x, y, rc, ri


@jit(internal=True)
def frontal_node(ax, ay, bx, by, cx, cy, h):
    """Frontal node on the shortest side (see ``frontal_node_on``)."""
    l0 = (bx - ax) ** 2 + (by - ay) ** 2
    l1 = (cx - bx) ** 2 + (cy - by) ** 2
    l2 = (ax - cx) ** 2 + (ay - cy) ** 2
    # the side as a typed integer, not a literal: one compilation of frontal_node_on, not one per side
    if l0 <= l1 and l0 <= l2:
        return frontal_node_on(ax, ay, bx, by, cx, cy, h, np.int64(0))
    if l1 <= l2:
        return frontal_node_on(ax, ay, bx, by, cx, cy, h, np.int64(1))
    return frontal_node_on(ax, ay, bx, by, cx, cy, h, np.int64(2))


@jit(internal=True)
def frontal_node_on(ax, ay, bx, by, cx, cy, h, side):
    """Frontal prospective node: on the perpendicular bisector of the shortest side, where the new
    triangle on that side gets circumradius rho = max(h / sqrt(3), l / 2) (side h equilateral), but no
    farther than the circumcentre (Rebay 1993; Ungor's off-centres).

    Returns (x, y).
    """
    # base p -> q = the given side, counter-clockwise, so the triangle lies on its left
    if side == 0:
        px, py, qx, qy = ax, ay, bx, by
    elif side == 1:
        px, py, qx, qy = bx, by, cx, cy
    else:
        px, py, qx, qy = cx, cy, ax, ay
    mx = 0.5 * (px + qx)
    my = 0.5 * (py + qy)
    ex = qx - px
    ey = qy - py
    length = math.sqrt(ex * ex + ey * ey)
    nx = -ey / length  # left normal, into the triangle
    ny = ex / length
    half = 0.5 * length
    # distance from the midpoint to the circumcentre along the normal
    ccx, ccy, rc, ri = prospective_centres(ax, ay, bx, by, cx, cy)
    q = (ccx - mx) * nx + (ccy - my) * ny
    rho = max(h / SQRT3, half)
    d = rho + math.sqrt(max(rho * rho - half * half, 0.0))
    if d > q:
        d = q
    return mx + d * nx, my + d * ny


@jit(internal=True)
def prospective_centres(ax, ay, bx, by, cx, cy):
    """Circumcentre (x, y), circumradius and inradius of a triangle."""
    bax = bx - ax
    bay = by - ay
    cax = cx - ax
    cay = cy - ay
    d = 2.0 * (bax * cay - bay * cax)
    b2 = bax * bax + bay * bay
    c2 = cax * cax + cay * cay
    ux = (cay * b2 - bay * c2) / d
    uy = (bax * c2 - cax * b2) / d
    lab = math.sqrt(b2)
    lbc = math.sqrt((cx - bx) ** 2 + (cy - by) ** 2)
    lca = math.sqrt(c2)
    ri = abs(d) / (lab + lbc + lca)
    return ax + ux, ay + uy, math.sqrt(ux * ux + uy * uy), ri


@jit(internal=True)
def min_angle_sin2(ax, ay, bx, by, cx, cy):
    """sin^2 of the smallest angle of a triangle (from the shortest side, opposite the smallest angle)."""
    l0 = (bx - ax) ** 2 + (by - ay) ** 2
    l1 = (cx - bx) ** 2 + (cy - by) ** 2
    l2 = (ax - cx) ** 2 + (ay - cy) ** 2
    d = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    # 2 * area = |d|; sin(angle opposite side s) = |d| / (product of the two other sides)
    if l0 <= l1 and l0 <= l2:
        den = l1 * l2
    elif l1 <= l2:
        den = l0 * l2
    else:
        den = l0 * l1
    if den == 0.0:
        return 0.0
    return d * d / den


@jit(internal=True)
def _queued(Q, qs, k):
    """The element ``k`` pops after the next one in the ring (``k < qs[2]``)."""
    j = qs[0] + k
    return Q[j - Q.shape[0] if j >= Q.shape[0] else j]


@jit(internal=True)
def _push(Q, INQ, qs, t):
    if INQ[t] != 0:
        return
    Q[qs[1]] = t
    qs[1] += 1
    if qs[1] == Q.shape[0]:
        qs[1] = 0
    qs[2] += 1
    INQ[t] = 1


@jit(internal=True)
def _clear_ring(INQ, qs):
    qs[0] = 0
    qs[1] = 0
    qs[2] = 0
    for t in range(INQ.shape[0]):
        INQ[t] = 0


@jit
def seed_queue(T, Q, INQ, qs, high):
    """Put every live element in the ring in element-number order (E_1 = the first element)."""
    _clear_ring(INQ, qs)
    for t in range(high):
        if T[t, 0] >= 0:
            _push(Q, INQ, qs, t)


@jit
def seed_bad_shapes(P, T, Q, INQ, qs, high, sin2_min, BAD):
    """Put in the ring, in element-number order, the live elements whose smallest angle is below the
    limit: the start of the shape-repair sweep. The elements that are only too large were all tested by
    the sweep before, which ended with an empty ring; those that a repair regenerates come in as new.

    Only the slots the sweep flagged in ``BAD`` are measured (and their flags cleared): the sweep tested
    every element in the form it ends with (each new element joins the ring) and flagged each one with a
    bad shape, so an element not flagged has a good one."""
    _clear_ring(INQ, qs)
    for t in range(high):
        if BAD[t] == 0:
            continue
        BAD[t] = 0
        a = T[t, 0]
        if a < 0:
            continue
        b = T[t, 1]
        c = T[t, 2]
        if min_angle_sin2(P[a, 0], P[a, 1], P[b, 0], P[b, 1], P[c, 0], P[c, 1]) < sin2_min:
            _push(Q, INQ, qs, t)


@jit(internal=True)
def incentre(ax, ay, bx, by, cx, cy):
    """The centre of the inscribed circle: the corners weighted by the lengths of the opposite sides."""
    la = math.sqrt((cx - bx) ** 2 + (cy - by) ** 2)
    lb = math.sqrt((ax - cx) ** 2 + (ay - cy) ** 2)
    lc = math.sqrt((bx - ax) ** 2 + (by - ay) ** 2)
    per = la + lb + lc
    return (la * ax + lb * bx + lc * cx) / per, (la * ay + lb * by + lc * cy) / per


@jit(internal=True)
def _segment_distance2(P, a, b, x, y):
    """Squared distance from (x, y) to the segment a - b."""
    ax, ay = P[a, 0], P[a, 1]
    dx, dy = P[b, 0] - ax, P[b, 1] - ay
    L2 = dx * dx + dy * dy
    s = ((x - ax) * dx + (y - ay) * dy) / L2 if L2 > 0.0 else 0.0
    s = min(max(s, 0.0), 1.0)
    px, py = ax + s * dx - x, ay + s * dy - y
    return px * px + py * py


#: pops ahead at which the sweep asks for an element's row (and, half as far, for its corners' coordinates
#: and its neighbours' rows)
PREFETCH_AHEAD = 16

# outcomes of one trial (try_node)
TRY_INSERTED = 0
TRY_LOCATION = 1
TRY_SPACING = 2
TRY_SHAPE = 3
TRY_STAR = 4


@jit(inline="always")
def try_node(P, T, N, C, VT, H, MARK, BLK, CA, CB, CO, CC, FREE, NEWT, cnt, Q, INQ, qs, G, GP, BT, BN, BH, BGT,
             t, xj, yj, rho_min, spacing_factor, walk_limit):
    """Test a prospective node (x_j, y_j) picked for element ``t``; insert it if it passes.

    Returns (status, outcome): status is OK or a kernel status (FULL_* when arrays must grow first,
    nothing changed); outcome is TRY_INSERTED or the test that rejected the node.
    """
    # location test: the node must lie in the domain, reached from t without crossing a boundary
    # segment, and not on a boundary segment (a flat sliver can put its centres at infinity: rejected)
    if not (math.isfinite(xj) and math.isfinite(yj)):
        return OK, TRY_LOCATION
    tc, code = walk(P, T, N, C, np.int64(t), xj, yj, max(walk_limit, T.shape[0] + 16), np.bool_(True))
    if code == 2:
        return WALK_FAILED, TRY_LOCATION
    if code == 1:
        return OK, TRY_LOCATION
    for i in range(3):
        if C[tc, i] != 0:
            p = T[tc, i]
            q = T[tc, nxt(i)]
            if orient2d(P[p, 0], P[p, 1], P[q, 0], P[q, 1], xj, yj) <= 0.0:
                return OK, TRY_LOCATION
    dj_target, tb = target_size(G, GP, P, C, BT, BN, BH, BGT, T[tc, 0], xj, yj)  # D_j, eq. (6)
    lim = spacing_factor * dj_target
    lim2 = lim * lim
    # spacing test as printed in section 5.2, step 3: the sides from x_j to the corners P, Q, R of the
    # element that holds it; failing here saves building the block
    for k in range(3):
        v = T[tc, k]
        if (P[v, 0] - xj) ** 2 + (P[v, 1] - yj) ** 2 < lim2:
            return OK, TRY_SPACING
    nb = remeshing_block(P, T, N, C, MARK, BLK, cnt, tc, xj, yj, BLK.shape[0] - 8)
    if nb < 0:
        return FULL_TRIANGLES, TRY_STAR
    m = boundary_chain(T, N, C, MARK, BLK, nb, cnt[3], CA, CB, CO, CC)
    if m < 0:
        return OK, TRY_STAR
    # spacing test: d_j = min length of the sides that would join node j (eq. 5), against D_j
    dj2 = np.inf
    for k in range(m):
        v = CA[k]
        d2 = (P[v, 0] - xj) ** 2 + (P[v, 1] - yj) ** 2
        if d2 < dj2:
            dj2 = d2
    if dj2 < lim2:  # eq. (8): d_j >= D_j / sqrt(2), over every side node j would get
        return OK, TRY_SPACING
    # and never next to a boundary segment: half that distance from every segment on the chain, so that
    # no interior node ends up (within rounding) on the boundary
    for k in range(m):
        if CC[k] != 0:
            if _segment_distance2(P, CA[k], CB[k], xj, yj) < 0.25 * lim2:
                return OK, TRY_SPACING
    # shape test: rho = n + 2 triangles would meet at node j (section 5.3)
    if m < rho_min:
        return OK, TRY_SHAPE
    if not chain_is_star(P, CA, CB, m, xj, yj):
        return OK, TRY_STAR
    v = cnt[CNT_POINTS]
    if v >= P.shape[0]:
        return FULL_POINTS, TRY_STAR
    if cnt[2] + (T.shape[0] - cnt[1]) < m - nb:
        return FULL_TRIANGLES, TRY_STAR
    P[v, 0] = xj
    P[v, 1] = yj
    H[v] = dj_target
    BGT[v] = tb
    status = fan(P, T, N, C, VT, FREE, cnt, v, BLK, nb, CA, CB, CO, CC, m, NEWT)
    if status != OK:
        return status, TRY_STAR
    cnt[CNT_POINTS] = v + 1
    for k in range(m):
        _push(Q, INQ, qs, np.int64(NEWT[k]))
    return OK, TRY_INSERTED


@jit
def refine(P, T, N, C, VT, H, MARK, BLK, CA, CB, CO, CC, FREE, NEWT, cnt, Q, INQ, qs, G, GP, BT, BN, BH, BGT,
           BAD, params, RS):
    """Refine until the ring of untested elements is empty. Returns a status code.

    Every tested element whose smallest angle is below the limit gets ``BAD[t] = 1`` (read by
    ``seed_bad_shapes``).

    ``params``: [size_ratio, sin^2(min_angle), rho_min, max_points, walk_limit, spacing_factor,
    placement, shape_spacing_factor]. The spacing factor is 1/sqrt(2) for the paper's eq. (8).

    A picked element gets the frontal node (``placement`` 1 or 2) or the eq. (4) node (0). In the repair
    sweep (``params[8]`` = 1) an element with a bad shape gets the eq. (4) node and, if that one is
    rejected, its circumcentre, both under the spacing test with ``shape_spacing_factor`` and with
    rho >= 3; an element that is only too large is treated as in the first sweep.

    Notes
    -----
    Sections 5.1 (location test, eq. 4), 5.2 (spacing test, eqs. 5-8), 5.3 (shape test, rho lower limit),
    5.4 (remeshing block and boundary chain) and 5.5 (generation of elements and the element sweep).
    """
    size_ratio = params[0]
    sin2_min = params[1]
    rho_min = int(params[2])
    max_points = int(params[3])
    walk_limit = int(params[4])
    spacing_factor = params[5]
    placement = int(params[6])
    shape_spacing = params[7]
    repair = params[8] != 0.0
    n_slots = T.shape[0]
    while qs[2] > 0:
        # the element PREFETCH_AHEAD pops ahead: its KLM row now, its corners' coordinates and its
        # neighbours' rows half as many pops later (its own row is in the cache by then); hints only,
        # whatever the element holds by then (kernel.prefetch)
        if qs[2] > PREFETCH_AHEAD:
            prefetch_row(T, _queued(Q, qs, np.int64(PREFETCH_AHEAD)))
        if qs[2] > PREFETCH_AHEAD // 2:
            u = _queued(Q, qs, np.int64(PREFETCH_AHEAD // 2))
            if 0 <= u < n_slots and T[u, 0] >= 0:
                for i in range(3):
                    prefetch_row(P, T[u, i])
                    w = N[u, i]
                    if w >= 0:
                        prefetch_row(T, w)
        t = Q[qs[0]]
        # pop
        qs[0] += 1
        if qs[0] == Q.shape[0]:
            qs[0] = 0
        qs[2] -= 1
        INQ[t] = 0
        if T[t, 0] < 0:
            continue
        RS[RS_TESTED] += 1
        a, b, c = T[t, 0], T[t, 1], T[t, 2]
        ax, ay = P[a, 0], P[a, 1]
        bx, by = P[b, 0], P[b, 1]
        cx, cy = P[c, 0], P[c, 1]
        xj, yj, rc, ri = prospective_node(ax, ay, bx, by, cx, cy)
        gx = (ax + bx + cx) / 3.0
        gy = (ay + by + cy) / 3.0
        dc, _ = target_size(G, GP, P, C, BT, BN, BH, BGT, a, gx, gy)
        too_big = rc > size_ratio * dc / SQRT3
        bad_shape = min_angle_sin2(ax, ay, bx, by, cx, cy) < sin2_min
        if not (too_big or bad_shape):
            continue
        if bad_shape:
            BAD[t] = 1
        if cnt[CNT_POINTS] >= max_points:
            return MAX_POINTS
        n_trials = 1
        factor = spacing_factor
        rho = rho_min
        # second trial: the circumcentre after eq. (4) (shape repair), or eq. (4) after a frontal node that
        # fell outside the domain (eq. 4 stays near the incentre, inside the element)
        second_is_eq4 = False
        ex, ey = xj, yj
        if repair and bad_shape:
            n_trials = 2
            factor = shape_spacing
            rho = 3
        else:
            if placement != 0:
                base = np.int64(-1)
                if rc > 1.5 * dc / SQRT3:
                    # far too large and on the boundary: advance from the boundary segment itself
                    for i in range(3):
                        if C[t, i] != 0:
                            base = i
                if base >= 0:
                    xj, yj = frontal_node_on(ax, ay, bx, by, cx, cy, dc, base)
                else:
                    xj, yj = frontal_node(ax, ay, bx, by, cx, cy, dc)
                n_trials = 2
                second_is_eq4 = True
            if rc > 1.5 * dc / SQRT3:
                # the shape test's lower limit is for the later stage (section 5.3); an element still far
                # too large is split whatever its rho, or a coarse boundary could never be refined
                rho = 3
        if second_is_eq4:
            n_trials = 3
        outcome = TRY_LOCATION
        for trial in range(n_trials):
            if trial == 1:
                if second_is_eq4:
                    if outcome != TRY_LOCATION:
                        break
                    xj, yj = ex, ey
                else:
                    xj, yj, rc, ri = prospective_centres(ax, ay, bx, by, cx, cy)
            elif trial == 2:
                # eq. (4) leaves a strongly obtuse element too (its circumcentre is far outside): the
                # incentre never does
                if outcome != TRY_LOCATION:
                    break
                xj, yj = incentre(ax, ay, bx, by, cx, cy)
            status, outcome = try_node(P, T, N, C, VT, H, MARK, BLK, CA, CB, CO, CC, FREE, NEWT, cnt, Q, INQ,
                                       qs, G, GP, BT, BN, BH, BGT, t, xj, yj, rho, factor, walk_limit)
            if status != OK:
                if status == FULL_POINTS or status == FULL_TRIANGLES:
                    _push(Q, INQ, qs, np.int64(t))
                return status
            if outcome == TRY_INSERTED:
                break
        if outcome == TRY_INSERTED:
            RS[RS_INSERTED] += 1
        elif outcome == TRY_LOCATION:
            RS[RS_REJECT_LOCATION] += 1
        elif outcome == TRY_SPACING:
            RS[RS_REJECT_SPACING] += 1
        elif outcome == TRY_SHAPE:
            RS[RS_REJECT_SHAPE] += 1
        else:
            RS[RS_REJECT_STAR] += 1
    return OK
