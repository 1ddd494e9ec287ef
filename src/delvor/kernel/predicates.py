"""Geometric predicates (placeholder: plain floating point; to be replaced by the exact version)."""

from ._jit import jit


@jit
def orient2d(ax, ay, bx, by, cx, cy):
    """> 0 if a, b, c turn counter-clockwise, < 0 clockwise, 0 collinear."""
    return (ax - cx) * (by - cy) - (ay - cy) * (bx - cx)


@jit
def incircle(ax, ay, bx, by, cx, cy, dx, dy):
    """> 0 if d lies inside the circle through the counter-clockwise a, b, c; < 0 outside; 0 on it."""
    adx = ax - dx
    ady = ay - dy
    bdx = bx - dx
    bdy = by - dy
    cdx = cx - dx
    cdy = cy - dy
    alift = adx * adx + ady * ady
    blift = bdx * bdx + bdy * bdy
    clift = cdx * cdx + cdy * cdy
    return alift * (bdx * cdy - cdx * bdy) + blift * (cdx * ady - adx * cdy) + clift * (adx * bdy - bdx * ady)
