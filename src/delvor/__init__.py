"""delvor: Delaunay-Voronoi quality triangle meshes for planar CAD faces.

The 2D mesher (:func:`triangulate`) implements Song's Delaunay-Voronoi refinement with adjacency arrays
(KLM / NEXT), made robust with exact predicates and constrained boundaries. The CAD plugin
(:func:`mesh`) meshes the planar faces of build123d / CadQuery / OCP models with shared edge nodes.
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version as _version

from .errors import (
    CADError,
    CADFileError,
    DuplicateNodes,
    ExportError,
    InvalidFace,
    InvalidGeometry,
    InvalidInput,
    InvalidSize,
    KernelFailure,
    MeshError,
    MeshFileError,
    NonManifold,
    NoPlanarFaces,
    SelfIntersection,
    TooManyPoints,
)
from .mesh2d import Mesh2D, Quality
from .surface import SkippedFace, SurfaceMesh
from .triangulate import triangulate
from .refine import refine

try:
    __version__ = _version("delvor")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0.0.0"

__all__ = [
    "triangulate",
    "refine",
    "mesh",
    "mesh_many",
    "read",
    "plugin_manifest",
    "Mesh2D",
    "SurfaceMesh",
    "SkippedFace",
    "Quality",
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
    "__version__",
]


def mesh(shape, size, **options) -> SurfaceMesh:
    """Mesh the planar faces of a CAD model into one conforming surface mesh (see :mod:`delvor.cad`)."""
    from .cad import mesh as _mesh

    return _mesh(shape, size, **options)


def mesh_many(build, parameters, size, executor=None, **mesh_options):
    """Mesh many variants of a parametric CAD model (build, mesh and write or return each on a worker), in
    parameter order, one failing variant reported without stopping the others (see
    :func:`delvor.cad.parallel.mesh_many`)."""
    from .cad.parallel import mesh_many as _mesh_many

    return _mesh_many(build, parameters, size, executor, **mesh_options)


def read(path):
    """Read a mesh file written by delvor (or any file meshio reads) back, with its tags."""
    from .io import read as _read

    return _read(path)


def plugin_manifest() -> dict:
    """The plugin manifest (``plugin_manifest.toml``) as a dict."""
    from ._manifest import load

    return load()
