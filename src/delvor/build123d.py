"""build123d integration: thin helpers over :func:`delvor.mesh` (which accepts build123d objects directly).

::

    from build123d import Box, Cylinder, Pos, Rectangle, Circle
    import delvor.build123d as dvb

    sm = dvb.mesh(Box(40, 30, 10) - Pos(8, 0, 0) * Cylinder(4, 10), 2.0)   # SurfaceMesh
    m2 = dvb.mesh_sketch(Rectangle(40, 20) - Circle(5), 1.0)               # Mesh2D in the sketch plane
    dvb.export(part, "part.msh", 2.0)                                      # mesh and write

build123d names stay snake_case; nothing is attached to build123d's classes.
"""

from __future__ import annotations

import build123d  # noqa: F401 - fail early (and clearly) without build123d

from .mesh2d import Mesh2D
from .surface import SurfaceMesh

__all__ = ["mesh", "mesh_sketch", "export"]


def mesh(obj, size, **options) -> SurfaceMesh:
    """:func:`delvor.mesh` of a build123d object (Part, Sketch, Face, Compound, ShapeList, builder)."""
    from .cad import mesh as _mesh

    return _mesh(obj, size, **options)


def mesh_sketch(sketch, size, *, plane=None, **options) -> Mesh2D:
    """A 2D mesh of a flat build123d object (a Sketch, a Face, a BuildSketch) in its plane.

    ``plane``: a build123d ``Plane`` for the 2D coordinates (default: see :meth:`SurfaceMesh.to_2d`; a sketch
    on ``Plane.XY`` keeps its x and y).
    """
    return mesh(sketch, size, **options).to_2d(plane)


def export(obj, path, size, *, write_options: dict | None = None, **options) -> SurfaceMesh:
    """Mesh and write to ``path`` (the format from the extension). Returns the mesh."""
    sm = mesh(obj, size, **options)
    sm.write(path, **(write_options or {}))
    return sm
