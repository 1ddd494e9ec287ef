"""Mesh a build123d sketch (a 2D mesh) and a part (a conforming surface mesh of its planar faces), and show
them.

1. A plate sketch with a hole, a slot and a rectangular cut-out: ``delvor.mesh(sketch, h).to_2d()`` gives a
   :class:`delvor.Mesh2D` in the sketch's plane, graded from the small features to the target size.
2. A bracket with a filleted corner, a slot and a hole: the planar faces are meshed with shared edge nodes;
   the curved faces (fillet, slot ends, hole) are skipped and listed, their edges sampled all the same.
3. An all-planar pocketed block: a watertight mesh whose enclosed volume is the part's volume.

The pictures go to ``mesh_sketch_and_part.png`` (and a window opens where there is a display).

Run:  python examples/mesh_sketch_and_part.py        (needs: pip install 'delvor[build123d]' matplotlib)
"""

from __future__ import annotations

import numpy as np
from build123d import (
    Axis,
    Box,
    BuildLine,
    BuildPart,
    BuildSketch,
    Circle,
    Locations,
    Mode,
    Plane,
    Polyline,
    Rectangle,
    SlotOverall,
    extrude,
    fillet,
    make_face,
)

import delvor


def plate_sketch():
    with BuildSketch() as s:
        Rectangle(80, 40)
        with Locations((-22, 0)):
            Circle(8, mode=Mode.SUBTRACT)
        with Locations((14, 9)):
            SlotOverall(30, 8, mode=Mode.SUBTRACT)
        with Locations((14, -10)):
            Rectangle(20, 6, mode=Mode.SUBTRACT)
    return s.sketch


def bracket():
    with BuildPart() as p:
        with BuildSketch(Plane.XZ):
            with BuildLine():
                Polyline((0, 0), (60, 0), (60, 5), (5, 5), (5, 40), (0, 40), (0, 0))
            make_face()
        extrude(amount=-30)
        inner = p.edges().filter_by(Axis.Y).filter_by_position(Axis.X, 4, 6).filter_by_position(Axis.Z, 4, 6)
        fillet(inner, radius=3)
        with BuildSketch(Plane.XY.offset(5)), Locations((38, 15)):
            SlotOverall(18, 6)
        extrude(amount=-5, mode=Mode.SUBTRACT)
        with BuildSketch(Plane.YZ.offset(5)), Locations((15, 26)):
            Circle(4)
        extrude(amount=-5, mode=Mode.SUBTRACT)
    return p.part


def pocketed_block():
    with BuildPart() as p:
        Box(50, 30, 12)
        with Locations((-10, 0, 6)):
            Box(16, 12, 6, mode=Mode.SUBTRACT)
        with Locations((14, 0, 0)):
            Box(6, 20, 20, mode=Mode.SUBTRACT)
    return p.part


def main() -> None:
    sketch = plate_sketch()
    m2d = delvor.mesh(sketch, 3.0).to_2d()
    print("sketch (2D mesh in the sketch plane)")
    print(m2d.quality())

    part = bracket()
    sm = delvor.mesh(part, 2.5)
    print("\nbracket: planar faces meshed, curved faces skipped")
    print(sm.quality())
    for s in sm.skipped_faces:
        print(f"  face {s.face_id}: {s.reason}")
    sm.check()  # conforming: every CAD edge's segments are triangle edges of each face on it

    block = pocketed_block()
    closed = delvor.mesh(block, 3.0)
    closed.check(watertight=True)
    print(f"\npocketed block: watertight, volume {closed.volume():.6f} (CAD {block.volume:.6f})")

    show(m2d, sm, closed)


def show(m2d, sm, closed) -> None:
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    fig = plt.figure(figsize=(15, 5))
    ax = fig.add_subplot(1, 3, 1)
    ax.triplot(m2d.points[:, 0], m2d.points[:, 1], m2d.triangles, lw=0.4, color="#1f5f8b")
    b = m2d.points[m2d.boundary]
    ax.plot(b[:, :, 0].T, b[:, :, 1].T, color="black", lw=1.2)
    ax.set_aspect("equal")
    ax.set_title(f"sketch: {m2d.n_triangles} triangles, gamma {m2d.quality().gamma_mean:.3f}")
    ax.axis("off")
    for k, (mesh, title) in enumerate(((sm, "bracket (planar faces)"), (closed, "pocketed block (closed)"))):
        ax3 = fig.add_subplot(1, 3, k + 2, projection="3d")
        tri = mesh.points[mesh.triangles]
        colours = plt.cm.tab20(np.asarray(mesh.face_ids) % 20)
        ax3.add_collection3d(Poly3DCollection(tri, facecolors=colours, edgecolors="#202020", linewidths=0.1))
        lo, hi = mesh.points.min(axis=0), mesh.points.max(axis=0)
        c, r = (lo + hi) / 2, (hi - lo).max() / 2
        ax3.set_xlim(c[0] - r, c[0] + r)
        ax3.set_ylim(c[1] - r, c[1] + r)
        ax3.set_zlim(c[2] - r, c[2] + r)
        ax3.set_title(f"{title}: {mesh.n_triangles} triangles")
        ax3.axis("off")
    fig.tight_layout()
    fig.subplots_adjust(top=0.88)
    fig.savefig("mesh_sketch_and_part.png", dpi=110)
    print("\nwrote mesh_sketch_and_part.png")
    if plt.get_backend().lower() not in ("agg", "pdf", "svg", "ps", "cairo", "template"):
        plt.show()


if __name__ == "__main__":
    main()
