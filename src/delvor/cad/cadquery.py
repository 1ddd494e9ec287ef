"""CadQuery adapter: CadQuery objects to OCP shapes and OCP shapes back to CadQuery objects.

Imported only when a CadQuery object is given (so build123d users never import CadQuery). The
``Workplane.delvorMesh`` method lives in :mod:`delvor.cadquery`.
"""

from __future__ import annotations

__all__ = ["is_cadquery", "to_topods", "wrap"]


def _modules(obj) -> set[str]:
    return {(c.__module__ or "").split(".")[0] for c in type(obj).__mro__}


def is_cadquery(obj) -> bool:
    # CadQuery shapes carry ``forConstruction``; Workplane, Sketch and Assembly are recognised by module
    return "cadquery" in _modules(obj) or (hasattr(obj, "wrapped") and hasattr(obj, "forConstruction"))


def to_topods(obj):
    """The OCP shape of a CadQuery Workplane (its stack), Shape, Sketch or Assembly."""
    from . import occ

    name = type(obj).__name__
    if hasattr(obj, "wrapped") and hasattr(obj, "forConstruction"):  # cq.Shape
        return obj.wrapped
    if name == "Assembly" and hasattr(obj, "toCompound"):
        return obj.toCompound().wrapped
    if name == "Sketch" and hasattr(obj, "_faces"):
        faces = obj._faces
        return None if faces is None else faces.wrapped
    if hasattr(obj, "vals") and hasattr(obj, "ctx"):  # Workplane: every shape on its stack
        shapes = []
        for v in obj.vals():
            s = to_topods(v) if (hasattr(v, "wrapped") or type(v).__name__ == "Sketch") else None
            if s is not None:
                shapes.append(s)
        if not shapes:
            return None
        return shapes[0] if len(shapes) == 1 else occ.make_compound(shapes)
    return getattr(obj, "wrapped", None)


def wrap(topods):
    """The CadQuery object of an OCP face / edge / other shape."""
    import cadquery as cq

    return cq.Shape.cast(topods)
