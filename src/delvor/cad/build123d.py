"""build123d adapter: build123d objects to OCP shapes and OCP shapes back to build123d objects.

Imported only when a build123d object is given (so CadQuery users never import build123d).
"""

from __future__ import annotations

__all__ = ["is_build123d", "to_topods", "wrap"]


def _modules(obj) -> set[str]:
    return {(c.__module__ or "").split(".")[0] for c in type(obj).__mro__}


def is_build123d(obj) -> bool:
    return "build123d" in _modules(obj)


def to_topods(obj):
    """The OCP shape of a build123d Shape, ShapeList or builder (BuildPart, BuildSketch, BuildLine)."""
    from . import occ

    if hasattr(obj, "_obj") and not hasattr(obj, "wrapped"):  # a builder
        for name in ("part", "sketch", "line"):
            if type(obj).__name__ == "Build" + name.capitalize():
                obj = getattr(obj, name)
                break
        else:
            obj = obj._obj
        if obj is None:
            return None
    if isinstance(obj, (list, tuple)):  # ShapeList
        shapes = [to_topods(o) for o in obj]
        return occ.make_compound([s for s in shapes if s is not None])
    return getattr(obj, "wrapped", None)


def wrap(topods):
    """The build123d object of an OCP face / edge / other shape."""
    import build123d as bd

    from . import occ

    kind = topods.ShapeType()
    if kind == occ.TopAbs_FACE:
        return bd.Face(topods)
    if kind == occ.TopAbs_EDGE:
        return bd.Edge(topods)
    if kind == occ.TopAbs_VERTEX:
        return bd.Vertex(topods)
    return bd.Compound(topods)
