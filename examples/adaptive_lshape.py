"""Adaptive finite elements on the L-shaped domain with delvor.refine, against uniform refinement.

    -laplace(u) = 0 in  (-1, 1)^2 without [0, 1) x (-1, 0],    u = g on the boundary,

with the exact solution u = r^(2/3) sin(2 theta / 3) (theta in [0, 3 pi / 2) from the positive x axis),
whose gradient is singular at the re-entrant corner (the origin). P1 elements with scikit-fem.

The adaptive loop is   SOLVE -> ESTIMATE -> MARK -> REFINE:

* SOLVE     P1 Galerkin solution, the boundary nodes set to u.
* ESTIMATE  residual indicator: with f = 0 the element residual of P1 vanishes, so
            eta_T^2 = sum over the interior edges E of T of 1/2 h_E ||[du_h/dn]||_E^2 (each edge shared
            half and half by its two triangles). The normal-derivative jump is constant along an edge,
            so eta_T^2 = 1/2 sum_E h_E^2 [du_h/dn]^2.
* MARK      Doerfler (bulk) marking, theta = 0.5: the fewest elements holding half of sum eta_T^2.
* REFINE    delvor.refine with a per-triangle size: marked elements get half their longest edge, the
            others twice theirs (larger than they are, so nothing is asked of them).

The energy error |u - u_h|_H1 is integrated element by element with a 12th-order quadrature rule
of the gradient error (the exact gradient at the quadrature points); the total is checked against
the boundary identity |u - u_h|^2 = int_dOmega (u - 2 u_h) du/dn ds + u_h^T A u_h (u harmonic),
which needs no quadrature near the singularity since u = u_h = 0 on the two edges at the corner.

Uniform refinement re-meshes the domain with delvor.triangulate at h, h/sqrt(2), h/2, ... The rates are
the least-squares slopes of log(error) against log(dofs): about -1/3 for uniform meshes (the corner
singularity limits them) and about -1/2, the optimal rate for P1, for the adaptive loop.

Run:  python examples/adaptive_lshape.py [--plot adaptive_lshape.png]   (needs: pip install 'delvor[examples]')
"""

from __future__ import annotations

import argparse
import math
import sys
import time

import numpy as np
import skfem
from skfem.helpers import dot, grad

import delvor

H0 = 0.25  # initial mesh size (boundary node spacing)
THETA = 0.5  # Doerfler parameter
MAX_DOFS = 30_000  # the adaptive loop stops once a mesh has more unknowns than this
UNIFORM_LEVELS = 9  # h = H0 * 2^(-k/2), k = 0..8
ADAPTIVE_MAX_SLOPE = -0.45  # the adaptive rate must be at least this steep
UNIFORM_MIN_SLOPE = -0.40  # the uniform rate must be no steeper than this
FIT_FROM_DOFS = 500
ERROR_INTORDER = 12  # quadrature order of the energy error  # rates are fitted over the meshes with at least this many unknowns

# corners of the L-shape, counter-clockwise, the re-entrant corner at the origin
CORNERS = np.array([(0.0, 0.0), (0.0, -1.0), (-1.0, -1.0), (-1.0, 1.0), (1.0, 1.0), (1.0, 0.0)])


def exact(x, y):
    """u = r^(2/3) sin(2 theta / 3), theta in [0, 3 pi / 2)."""
    r = np.hypot(x, y)
    theta = np.mod(np.arctan2(y, x), 2.0 * np.pi)
    return r ** (2.0 / 3.0) * np.sin(2.0 * theta / 3.0)


def exact_grad(x, y):
    """(du/dx, du/dy): du/dr = 2/3 r^(-1/3) sin(2t/3), (1/r) du/dt = 2/3 r^(-1/3) cos(2t/3)."""
    r = np.hypot(x, y)
    theta = np.mod(np.arctan2(y, x), 2.0 * np.pi)
    with np.errstate(divide="ignore", invalid="ignore"):
        c = (2.0 / 3.0) * r ** (-1.0 / 3.0)
    ur, ut = c * np.sin(2.0 * theta / 3.0), c * np.cos(2.0 * theta / 3.0)
    ct, st = np.cos(theta), np.sin(theta)
    return ur * ct - ut * st, ur * st + ut * ct


def lshape_loop(h: float) -> np.ndarray:
    """Boundary nodes of the L-shape, at most h apart, evenly spaced along each side."""
    pts = []
    for a, b in zip(CORNERS, np.roll(CORNERS, -1, axis=0)):
        n = max(1, math.ceil(np.linalg.norm(b - a) / h - 1e-9))
        s = np.arange(n)[:, None] / n
        pts.append(a + s * (b - a))
    return np.concatenate(pts)


@skfem.BilinearForm
def laplace(u, v, _):
    return dot(grad(u), grad(v))


@skfem.Functional
def grad_error_sq(w):
    gx, gy = exact_grad(w.x[0], w.x[1])
    du = w["uh"].grad
    return (gx - du[0]) ** 2 + (gy - du[1]) ** 2


def solve(m2d: delvor.Mesh2D):
    """P1 solution with u_h = u at the boundary nodes: (basis, stiffness matrix, nodal values)."""
    mesh = skfem.MeshTri(np.ascontiguousarray(m2d.points.T), np.ascontiguousarray(m2d.triangles.T))
    basis = skfem.Basis(mesh, skfem.ElementTriP1())
    a = laplace.assemble(basis)
    dirichlet = np.unique(m2d.boundary)  # delvor's boundary segments name the boundary nodes exactly
    x = np.zeros(basis.N)
    x[dirichlet] = exact(*m2d.points[dirichlet].T)
    uh = skfem.solve(*skfem.condense(a, np.zeros(basis.N), x=x, D=dirichlet))
    return basis, a, uh


def energy_error(m2d: delvor.Mesh2D, basis, a, uh) -> tuple[float, float]:
    """|u - u_h|_H1 by element quadrature, and the same by the boundary identity (a cross-check)."""
    # the gradient error is not a polynomial: a high-order rule on the same P1 space
    fine = skfem.Basis(basis.mesh, basis.elem, intorder=ERROR_INTORDER)
    quad = math.sqrt(grad_error_sq.assemble(fine, uh=fine.interpolate(uh)))
    # boundary identity: |u - u_h|^2 = int u du/dn - 2 int u_h du/dn + u_h^T A u_h   (Delta u = 0)
    gl, gw = np.polynomial.legendre.leggauss(8)
    s = 0.5 * (gl + 1.0)
    seg = m2d.boundary
    p, q = m2d.points[seg[:, 0]], m2d.points[seg[:, 1]]
    t = q - p
    length = np.hypot(*t.T)
    normal = np.stack([t[:, 1], -t[:, 0]], axis=1) / length[:, None]
    if _signed_area(m2d) < 0:
        normal = -normal
    xq = p[:, None, :] + s[None, :, None] * t[:, None, :]  # (segments, points, 2)
    gx, gy = exact_grad(xq[..., 0], xq[..., 1])
    dudn = np.nan_to_num(gx * normal[:, None, 0] + gy * normal[:, None, 1])  # 0 * inf at the corner node
    u = exact(xq[..., 0], xq[..., 1])
    uhq = uh[seg[:, 0]][:, None] * (1.0 - s) + uh[seg[:, 1]][:, None] * s
    ident = float((((u - 2.0 * uhq) * dudn) @ gw * 0.5 * length).sum() + uh @ (a @ uh))
    return quad, math.sqrt(max(ident, 0.0))


def _signed_area(m2d: delvor.Mesh2D) -> float:
    """Twice the area enclosed by the boundary segments as ordered: positive if they run CCW."""
    p, q = m2d.points[m2d.boundary[:, 0]], m2d.points[m2d.boundary[:, 1]]
    return float((p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1]).sum())


def indicator(m2d: delvor.Mesh2D, uh: np.ndarray) -> np.ndarray:
    """eta_T^2 = 1/2 sum over the interior edges of T of h_E^2 [du_h/dn]^2 (residual type, f = 0)."""
    pts, tri, nbr = m2d.points, m2d.triangles, m2d.neighbors
    a, b, c = pts[tri[:, 0]], pts[tri[:, 1]], pts[tri[:, 2]]
    det = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    # gradient of the linear interpolant on each triangle
    ua, ub, uc = uh[tri[:, 0]], uh[tri[:, 1]], uh[tri[:, 2]]
    gx = ((ub - ua) * (c[:, 1] - a[:, 1]) - (uc - ua) * (b[:, 1] - a[:, 1])) / det
    gy = ((uc - ua) * (b[:, 0] - a[:, 0]) - (ub - ua) * (c[:, 0] - a[:, 0])) / det
    eta2 = np.zeros(len(tri))
    for i in range(3):  # side i runs from corner i to corner i + 1
        other = nbr[:, i]
        inner = other >= 0
        e = pts[tri[:, (i + 1) % 3]] - pts[tri[:, i]]
        # the jump of grad u_h across an edge is normal to it (u_h is continuous along the edge), so
        # h_E |[du_h/dn]| = |[grad u_h] x e| with e the edge vector
        jx = gx - gx[np.maximum(other, 0)]
        jy = gy - gy[np.maximum(other, 0)]
        jump_h = jx * e[:, 1] - jy * e[:, 0]
        eta2 += np.where(inner, 0.5 * jump_h**2, 0.0)
    return eta2


def doerfler(eta2: np.ndarray, theta: float = THETA) -> np.ndarray:
    """Indices of the fewest elements whose eta^2 sums to theta times the total."""
    order = np.argsort(eta2)[::-1]
    cum = np.cumsum(eta2[order])
    k = int(np.searchsorted(cum, theta * cum[-1])) + 1
    return order[:k]


def longest_edge(m2d: delvor.Mesh2D) -> np.ndarray:
    p, t = m2d.points, m2d.triangles
    e = p[t[:, [1, 2, 0]]] - p[t]
    return np.sqrt((e**2).sum(axis=2)).max(axis=1)


def adaptive(max_dofs: int = MAX_DOFS, theta: float = THETA):
    """SOLVE -> ESTIMATE -> MARK -> REFINE until the mesh has more than max_dofs nodes."""
    m2d = delvor.triangulate([lshape_loop(H0)], H0)
    rows = []
    while True:
        basis, a, uh = solve(m2d)
        err, err_check = energy_error(m2d, basis, a, uh)
        eta2 = indicator(m2d, uh)
        rows.append((m2d.n_points, err, math.sqrt(eta2.sum()), err_check, m2d))
        if m2d.n_points > max_dofs:
            return rows
        marked = doerfler(eta2, theta)
        h = longest_edge(m2d)
        size = 2.0 * h
        size[marked] = 0.5 * h[marked]
        m2d = delvor.refine(m2d, size)


def uniform(levels: int = UNIFORM_LEVELS):
    rows = []
    for k in range(levels):
        h = H0 * 2.0 ** (-k / 2)
        m2d = delvor.triangulate([lshape_loop(h)], h)
        basis, a, uh = solve(m2d)
        err, err_check = energy_error(m2d, basis, a, uh)
        rows.append((m2d.n_points, err, math.sqrt(indicator(m2d, uh).sum()), err_check, m2d))
    return rows


def slope(rows, from_dofs: int = FIT_FROM_DOFS) -> float:
    n = np.array([r[0] for r in rows if r[0] >= from_dofs], dtype=float)
    e = np.array([r[1] for r in rows if r[0] >= from_dofs])
    return float(np.polyfit(np.log(n), np.log(e), 1)[0])


def plot(path: str, ada, uni, s_ada: float, s_uni: float) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, axm) = plt.subplots(1, 2, figsize=(11, 4.6))
    for rows, s, mk, name in ((uni, s_uni, "s-", "uniform"), (ada, s_ada, "o-", "adaptive (Doerfler 0.5)")):
        n = np.array([r[0] for r in rows])
        ax.loglog(n, [r[1] for r in rows], mk, label=f"{name}: slope {s:.3f}")
    n_ref = np.array([ada[0][0], ada[-1][0]], dtype=float)
    ax.loglog(n_ref, ada[-1][1] * (n_ref / n_ref[-1]) ** -0.5, "k:", lw=1, label="dofs^(-1/2)")
    ax.loglog(n_ref, uni[-1][1] * (n_ref / uni[-1][0]) ** (-1 / 3), "k--", lw=1, label="dofs^(-1/3)")
    ax.set_xlabel("degrees of freedom (nodes)")
    ax.set_ylabel("energy error |u - u_h|_H1")
    ax.set_title("L-shape, u = r^(2/3) sin(2θ/3), P1")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    # the last adaptive mesh whose picture is still readable
    m = next(r[4] for r in reversed(ada) if r[0] <= 4000)
    axm.triplot(m.points[:, 0], m.points[:, 1], m.triangles, lw=0.3, color="k")
    axm.set_aspect("equal")
    axm.set_title(f"adaptive mesh, {m.n_points} nodes")
    axm.set_xticks([])
    axm.set_yticks([])
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--plot", metavar="PATH", help="save the convergence plot to PATH")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    ada = adaptive()
    t1 = time.perf_counter()
    uni = uniform()
    t2 = time.perf_counter()
    for name, rows in (("adaptive", ada), ("uniform", uni)):
        print(f"{name}:")
        print(f"  {'cycle':>5} {'dofs':>7} {'|u-u_h|_H1':>11} {'eta':>10} {'eff':>6} {'check':>6}")
        for k, (n, err, eta, chk, _) in enumerate(rows):
            print(f"  {k:5d} {n:7d} {err:11.4e} {eta:10.4e} {eta / err:6.3f} {chk / err:6.3f}")
    s_ada, s_uni = slope(ada), slope(uni)
    print(
        f"adaptive cycles: {len(ada) - 1}, time {t1 - t0:.1f} s; uniform meshes: {len(uni)}, time {t2 - t1:.1f} s"
    )
    print(f"rate adaptive: {s_ada:.3f}")
    print(f"rate uniform: {s_uni:.3f}")
    if args.plot:
        plot(args.plot, ada, uni, s_ada, s_uni)
        print(f"plot saved to {args.plot}")
    assert len(ada) - 1 >= 6, f"only {len(ada) - 1} adaptive cycles"
    assert s_ada <= ADAPTIVE_MAX_SLOPE, f"adaptive rate {s_ada:.3f} is not below {ADAPTIVE_MAX_SLOPE}"
    assert s_uni >= UNIFORM_MIN_SLOPE, f"uniform rate {s_uni:.3f} is below {UNIFORM_MIN_SLOPE}"
    return 0


if __name__ == "__main__":
    sys.exit(main())
