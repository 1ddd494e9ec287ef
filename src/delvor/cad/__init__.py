"""The CAD layer of delvor: planar faces of build123d / CadQuery / OCP models to conforming surface meshes.

Optional and imported lazily (``delvor.mesh`` imports it on first use). Everything reduces to OCP's
``TopoDS_Shape``; the OCP 7.9 / 8 differences live in :mod:`delvor.cad.occ`.

Modules (dependencies point downwards)::

    assemble.py   delvor.mesh: input -> shape maps -> loops -> edge sizes and samples -> faces -> SurfaceMesh
    faces.py      a planar face's loops in its own frame, local feature size, the call into triangulate
    edges.py      graded sampling of each edge once (size function, grading, vertex matching)
    occ.py        the OCP shim: shape maps, downcasts, frames, curves, file reading
    refine.py     delvor.refine of a SurfaceMesh: CAD edges split on their curves, then each face in 2D
    build123d.py, cadquery.py   library objects <-> OCP shapes (each imported only for its own objects)
"""

from __future__ import annotations

from .assemble import NonManifold, mesh, to_shape

__all__ = ["mesh", "to_shape", "NonManifold"]
