"""Errors raised by delvor.

Every error is a :class:`MeshError`. Each subclass says *what* is wrong; the message says *where*
(loop, segment or node index for 2D input; CAD face or edge index and position for CAD input).
"""

from __future__ import annotations

__all__ = [
    "MeshError",
    "InvalidInput",
    "InvalidGeometry",
    "SelfIntersection",
    "DuplicateNodes",
    "InvalidSize",
    "TooManyPoints",
    "KernelFailure",
    "CADError",
    "NoPlanarFaces",
    "InvalidFace",
    "CADFileError",
    "ExportError",
    "MeshFileError",
    "NonManifold",
]


class MeshError(Exception):
    """Base class of every error delvor raises on purpose."""


class InvalidInput(MeshError, ValueError):
    """The input has the wrong type, shape or dtype, or holds NaN / infinite numbers."""


class InvalidGeometry(MeshError, ValueError):
    """The input is well formed but does not describe a valid domain (zero area, hole outside, ...)."""


class SelfIntersection(InvalidGeometry):
    """Two boundary segments cross or touch (within one loop or between loops)."""


class DuplicateNodes(InvalidGeometry):
    """Two boundary nodes coincide."""


class InvalidSize(MeshError, ValueError):
    """The size (target edge length or size field) is not a positive finite number."""


class TooManyPoints(MeshError):
    """The requested size would need more nodes than ``max_points`` allows."""


class KernelFailure(MeshError, RuntimeError):
    """An internal bound of the mesher was reached (a bug or a pathological input): never silent."""


class CADError(MeshError):
    """A CAD model cannot be meshed as given."""


class NoPlanarFaces(CADError):
    """The selection holds no planar face."""


class InvalidFace(CADError):
    """A CAD face has open, self-intersecting or otherwise unusable wires."""


class NonManifold(CADError):
    """An edge is shared by more than two faces (pass ``non_manifold="allow"`` to mesh it anyway)."""


class CADFileError(CADError, OSError):
    """A CAD file is missing, unreadable or corrupt."""


class ExportError(MeshError):
    """A mesh could not be written (nothing is left behind)."""


class MeshFileError(MeshError, OSError):
    """A mesh file is missing, unreadable, corrupt, or holds no triangles."""
