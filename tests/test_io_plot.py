"""Off-screen pictures: pyvista renders the mesh coloured by face; matplotlib draws the quality histogram."""

from __future__ import annotations

import numpy as np
import pytest

import delvor
from delvor.io._samples import cube_surface, plate_with_hole

pv = pytest.importorskip("pyvista")
pytest.importorskip("matplotlib")


def _image(path):
    import matplotlib.image

    return matplotlib.image.imread(str(path))


def test_screenshot_is_coloured_by_face(tmp_path):
    sm = cube_surface(3)
    path = tmp_path / "cube.png"
    sm.screenshot(path, window_size=(400, 300))
    img = _image(path)
    assert img.shape[:2] == (300, 400)
    rgb = (img[..., :3] * 255).astype(np.uint8).reshape(-1, 3)
    colours, counts = np.unique(rgb, axis=0, return_counts=True)
    # white background, black edges, and (at least) the three visible faces in large distinct areas
    big = colours[counts > 0.02 * len(rgb)]
    assert len(big) >= 4
    assert [p.name for p in tmp_path.iterdir()] == ["cube.png"]


def test_mesh2d_screenshot_and_histograms(tmp_path):
    m = plate_with_hole(2)
    m.screenshot(tmp_path / "plate.png", window_size=(300, 300))
    assert _image(tmp_path / "plate.png").shape[:2] == (300, 300)
    from delvor.io.plot import quality_histogram

    fig = quality_histogram(m, tmp_path / "q.png")
    assert len(fig.axes) == 2
    assert _image(tmp_path / "q.png").shape[1] > 500
    m.screenshot(tmp_path / "q.svg")  # a vector path draws the histogram
    assert (tmp_path / "q.svg").read_text().lstrip().startswith("<?xml")


def test_plot_off_screen_returns_a_plotter(tmp_path):
    p = cube_surface(1).plot(off_screen=True, screenshot=tmp_path / "p.png")
    assert isinstance(p, pv.Plotter)
    p.close()
    assert (tmp_path / "p.png").is_file()


def test_bad_screenshot_path_is_an_export_error(tmp_path):
    with pytest.raises(delvor.ExportError, match="screenshot"):
        cube_surface(1).screenshot(tmp_path / "x.msh")
    with pytest.raises(delvor.ExportError, match="does not exist"):
        cube_surface(1).screenshot(tmp_path / "no" / "x.png")
    assert list(tmp_path.iterdir()) == []
