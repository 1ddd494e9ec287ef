"""Pictures of a mesh: pyvista renderings coloured by CAD face, and a matplotlib quality histogram.

Off screen
----------
With no display (no ``DISPLAY`` / ``WAYLAND_DISPLAY``), VTK's wheel renders through EGL with Mesa's software
rasteriser; ``VTK_DEFAULT_OPENGL_WINDOW=vtkEGLRenderWindow`` is set before VTK is loaded so that it does not
try X first. A bare Debian machine needs ``libegl1 libegl-mesa0 libgl1-mesa-dri`` (see
``.ci/system_deps.sh``); VTK builds that use OSMesa need ``libosmesa6``.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np

from ..errors import ExportError
from ._common import atomic_output, require, tagged

__all__ = ["plot", "plotter", "quality_histogram", "screenshot"]

_PALETTE = "tab20"  # categorical: neighbouring face ids get distinct colours


def _headless() -> bool:
    return not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def _pyvista():
    if _headless():
        os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    return require("pyvista", extra="viz")


def plotter(
    mesh,
    *,
    off_screen: bool | None = None,
    window_size=(1200, 900),
    show_edges: bool = True,
    cad_edges: bool = True,
    edge_color: str = "#303030",
    cad_edge_color: str = "black",
    cad_edge_width: float = 3.0,
    background: str = "white",
    title: str | None = None,
    view: str | None = None,
):
    """A :class:`pyvista.Plotter` showing ``mesh`` coloured by CAD face, triangle sides and CAD edges drawn.

    ``view`` is ``"xy"`` (the default for a 2D mesh), ``"iso"`` (default for a surface mesh) or any pyvista
    ``view_*`` suffix (``"xz"``, ``"yz"``, ...).
    """
    pv = _pyvista()
    from ._pyvista import cad_edge_lines, to_pyvista

    t = tagged(mesh)
    if off_screen is None:
        off_screen = _headless()
    p = pv.Plotter(off_screen=off_screen, window_size=list(window_size))
    p.set_background(background)
    poly = to_pyvista(t)
    n_faces = len(t.face_list)
    # colour index: rank of the face id, cycled through the palette
    rank = np.searchsorted(np.asarray(t.face_list), t.face_ids) % 20
    poly.cell_data["colour"] = rank.astype(np.int32)
    p.add_mesh(
        poly,
        scalars="colour",
        cmap=_PALETTE,
        clim=[0, 19],
        show_scalar_bar=False,
        show_edges=show_edges,
        edge_color=edge_color,
        line_width=0.6,
        lighting=not t.is_2d,
    )
    if cad_edges and len(t.segments):
        p.add_mesh(cad_edge_lines(t), color=cad_edge_color, line_width=cad_edge_width)
    q = _quality_line(t)
    p.add_text(title or q, position="upper_left", font_size=10, color="black")
    if n_faces > 1:
        p.add_text(f"{n_faces} faces", position="lower_left", font_size=9, color="black")
    v = view or ("xy" if t.is_2d else "iso")
    if v == "iso":
        p.view_isometric()
    else:
        getattr(p, f"view_{v}")()
    p.reset_camera()
    return p


def _quality_line(t) -> str:
    from ..mesh2d import summarize_quality

    q = summarize_quality(t.points, t.triangles)
    return (
        f"{q.n_points} nodes, {q.n_triangles} triangles   "
        f"min angle {q.min_angle:.1f} deg   gamma mean {q.gamma_mean:.3f}"
    )


def plot(mesh, *, screenshot: str | os.PathLike | None = None, **kwargs):
    """Show ``mesh`` in a window, or inline in a notebook; with no display, render off screen only.

    With ``screenshot`` the picture is also saved there. Returns the pyvista Plotter (closed once shown).
    """
    p = plotter(mesh, **kwargs)
    if screenshot is not None:
        _save(p, screenshot)
    if not p.off_screen or "ipykernel" in sys.modules:  # a notebook shows an off-screen render inline
        p.show()
    return p


def _save(p, path) -> None:
    path = Path(path)
    if path.suffix.lower() not in (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff"):
        raise ExportError(f"cannot write {path}: a screenshot is .png, .jpg, .bmp or .tif")
    with atomic_output(path) as tmp:
        p.screenshot(str(tmp))


def screenshot(mesh, path, **kwargs) -> None:
    """Render ``mesh`` off screen to an image file (``.png``, ``.jpg``, ...), atomically.

    A path ending in ``.svg`` or ``.pdf`` writes the quality histogram instead (see :func:`quality_histogram`).
    Keyword arguments go to :func:`plotter` (``window_size``, ``view``, ``show_edges``, ...).
    """
    if Path(path).suffix.lower() in (".svg", ".pdf"):
        quality_histogram(mesh, path)
        return
    kwargs["off_screen"] = True
    p = plotter(mesh, **kwargs)
    try:
        _save(p, path)
    finally:
        p.close()


def quality_histogram(mesh, path=None, *, bins: int = 40, title: str | None = None):
    """A matplotlib figure: histograms of gamma = 2 r_in / R and of the triangle angles.

    Saved to ``path`` (any format matplotlib writes) when given; returns the Figure.
    """
    require("matplotlib", extra="viz")
    import matplotlib

    if _headless() and path is not None:
        matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    from ..mesh2d import _flatten_3d, triangle_quality

    t = tagged(mesh)
    pts, tri = t.points, t.triangles
    flat, ftri = _flatten_3d(pts, tri)
    q = triangle_quality(flat, ftri)
    gamma, angles = q["gamma"], q["angles"]
    fig = Figure(figsize=(10, 4), layout="constrained")
    a1, a2 = fig.subplots(1, 2)
    a1.hist(gamma, bins=bins, range=(0, 1), color="#3b75af", edgecolor="white")
    a1.axvline(float(gamma.mean()), color="#c03d3e", ls="--", label=f"mean {gamma.mean():.3f}")
    a1.set_xlabel(r"$\gamma = 2 r_{in} / R$")
    a1.set_ylabel("triangles")
    a1.set_xlim(0, 1)
    a1.legend(loc="upper left")
    a2.hist(angles.min(axis=1), bins=bins, range=(0, 180), alpha=0.8, color="#3b75af", label="min angle")
    a2.hist(angles.max(axis=1), bins=bins, range=(0, 180), alpha=0.6, color="#e1812c", label="max angle")
    a2.axvline(60, color="grey", lw=0.8)
    a2.set_xlabel("angle (degrees)")
    a2.set_xlim(0, 180)
    a2.legend(loc="upper right")
    fig.suptitle(
        title
        or f"{len(tri)} triangles   min angle {angles.min():.1f} deg   max angle {angles.max():.1f} deg   "
        f"gamma 5th pct {np.percentile(gamma, 5):.3f}"
    )
    if path is not None:
        with atomic_output(path) as tmp:
            fig.savefig(str(tmp), dpi=120)
    return fig
