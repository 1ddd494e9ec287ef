"""Mesh a build123d sketch with delvor and solve a Poisson problem on it with scikit-fem.

    -laplace(u) = 1 in the domain,   u = 0 on its boundary

1. A disc of radius R, where the exact solution is u = (R^2 - r^2) / 4: the P1 error shrinks as h^2.
2. A plate with holes and a slot: the solution is saved as a picture (sketch_fem.png) and a .vtu file
   with the nodal field, ready for ParaView.

Run:  python examples/sketch_fem.py        (needs: pip install 'delvor[examples]')
"""

from __future__ import annotations

import numpy as np
import skfem
from build123d import BuildSketch, Circle, Locations, Mode, Rectangle, SlotCenterToCenter
from skfem.helpers import dot, grad

import delvor


@skfem.BilinearForm
def laplace(u, v, _):
    return dot(grad(u), grad(v))


@skfem.LinearForm
def unit_load(v, _):
    return 1.0 * v


def solve_poisson(m2d: delvor.Mesh2D):
    """P1 finite elements on a delvor Mesh2D: returns (scikit-fem mesh, nodal solution)."""
    mesh = skfem.MeshTri(np.ascontiguousarray(m2d.points.T), np.ascontiguousarray(m2d.triangles.T))
    basis = skfem.Basis(mesh, skfem.ElementTriP1())
    a = laplace.assemble(basis)
    b = unit_load.assemble(basis)
    boundary = np.unique(m2d.boundary)  # delvor's boundary segments name the Dirichlet nodes exactly
    u = skfem.solve(*skfem.condense(a, b, D=boundary))
    return mesh, u


def disc_convergence(radius: float = 1.0) -> list[tuple[float, int, float]]:
    rows = []
    for h in (0.2, 0.1, 0.05):
        with BuildSketch() as disc:
            Circle(radius)
        m2d = delvor.mesh(disc.sketch, h).to_2d()
        _, u = solve_poisson(m2d)
        r2 = (m2d.points**2).sum(axis=1)
        exact = (radius**2 - r2) / 4
        rows.append((h, m2d.n_triangles, float(np.abs(u - exact).max())))
    return rows


def plate_with_holes():
    with BuildSketch() as plate:
        Rectangle(4.0, 2.0)
        with Locations((-1.2, 0.4), (-1.2, -0.4), (1.3, 0.0)):
            Circle(0.25, mode=Mode.SUBTRACT)
        SlotCenterToCenter(1.0, 0.3, mode=Mode.SUBTRACT)
    return plate.sketch


def main() -> None:
    print("disc, -laplace(u) = 1, u = 0 on r = 1 (exact max u = 0.25)")
    print(f"  {'h':>6} {'triangles':>10} {'max error':>12}")
    rows = disc_convergence()
    for h, n, err in rows:
        print(f"  {h:6.3f} {n:10d} {err:12.2e}")
    rates = [np.log2(rows[i][2] / rows[i + 1][2]) for i in range(len(rows) - 1)]
    print("  observed orders:", ", ".join(f"{r:.2f}" for r in rates))

    sm = delvor.mesh(plate_with_holes(), 0.08)
    m2d = sm.to_2d()
    _, u = solve_poisson(m2d)
    print(
        f"plate with holes: {m2d.n_triangles} triangles, gamma mean {m2d.quality().gamma_mean:.3f}, "
        f"max u = {u.max():.4f}"
    )

    import meshio

    out = m2d.to_meshio()
    out.point_data["u"] = u
    meshio.write("sketch_fem.vtu", out)

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4.2), layout="constrained")
    tpc = ax.tripcolor(
        m2d.points[:, 0], m2d.points[:, 1], m2d.triangles, u, shading="gouraud", cmap="viridis"
    )
    ax.triplot(m2d.points[:, 0], m2d.points[:, 1], m2d.triangles, color="white", lw=0.15)
    ax.set_aspect("equal")
    ax.set_title(r"$-\Delta u = 1$, $u = 0$ on the boundary (delvor mesh, scikit-fem P1)")
    fig.colorbar(tpc, ax=ax, shrink=0.8, label="u")
    fig.savefig("sketch_fem.png", dpi=120)
    print("wrote sketch_fem.png, sketch_fem.vtu")


if __name__ == "__main__":
    main()
