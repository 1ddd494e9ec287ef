"""CadQuery integration: importing this module registers delvor's methods on CadQuery's classes.

Following the cadquery-plugins convention (camelCase methods attached on import)::

    import cadquery as cq
    import delvor.cadquery  # noqa: F401  (registers the methods)

    part = cq.Workplane().box(40, 30, 10).faces(">Z").workplane().rect(10, 10).cutBlind(-4)
    sm = part.delvorMesh(2.0)                 # a delvor.SurfaceMesh of the planar faces
    part.delvorExport("part.msh", 2.0)        # mesh and write (the format from the extension)

    assy = cq.Assembly().add(part, name="a")
    assy.delvorExport("assy.msh", 2.0)        # one conforming mesh of the assembly's compound

Registered: ``Workplane.delvorMesh``, ``Workplane.delvorExport``, ``Sketch.delvorMesh``,
``Assembly.delvorMesh``, ``Assembly.delvorExport``. Each takes the options of :func:`delvor.mesh`.
"""

from __future__ import annotations

import cadquery as cq

from .surface import SurfaceMesh

__all__ = ["delvorMesh", "delvorExport", "register"]


def delvorMesh(self, size, **options) -> SurfaceMesh:
    """Mesh the planar faces of the object (every shape on a Workplane's stack) with :func:`delvor.mesh`."""
    from .cad import mesh

    return mesh(self, size, **options)


def delvorExport(self, path, size, *, write_options: dict | None = None, **options) -> SurfaceMesh:
    """Mesh with :func:`delvor.mesh` and write the mesh to ``path`` (``SurfaceMesh.write``; the format from
    the extension, e.g. ``.msh``, ``.vtu``, ``.inp``). Returns the mesh."""
    from .cad import mesh

    sm = mesh(self, size, **options)
    sm.write(path, **(write_options or {}))
    return sm


def register() -> None:
    """Attach the methods (done on import; calling it again is harmless)."""
    cq.Workplane.delvorMesh = delvorMesh
    cq.Workplane.delvorExport = delvorExport
    cq.Sketch.delvorMesh = delvorMesh
    cq.Assembly.delvorMesh = delvorMesh
    cq.Assembly.delvorExport = delvorExport


register()
