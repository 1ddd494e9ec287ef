"""The delvor command: mesh / demo / info, and one-line errors that leave no file behind."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import numpy as np
import pytest

from delvor.cli import main
from delvor.io._samples import cube_surface

b3d = pytest.importorskip("build123d")


@pytest.fixture(scope="module")
def plate_step(tmp_path_factory):
    """A 30 x 20 x 4 plate with a hole, as STEP and BREP files."""
    folder = tmp_path_factory.mktemp("cad")
    part = b3d.Box(30, 20, 4) - b3d.Cylinder(4, 4)
    step, brep = folder / "plate.step", folder / "plate.brep"
    b3d.export_step(part, str(step))
    b3d.export_brep(part, str(brep))
    return step, brep


def _one_line_error(capsys):
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("delvor: error: ")
    assert "Traceback" not in err + out
    return lines[0]


def test_mesh_step_writes_every_output_and_the_quality_table(tmp_path, plate_step, capsys):
    step, _ = plate_step
    msh, vtu, png = tmp_path / "p.msh", tmp_path / "p.vtu", tmp_path / "p.png"
    hist = tmp_path / "q.svg"
    argv = [
        "mesh",
        str(step),
        "--size",
        "2",
        "-o",
        str(msh),
        "-o",
        str(vtu),
        "--plot",
        str(png),
        "--histogram",
    ]
    rc = main([*argv, str(hist)])
    out, err = capsys.readouterr()
    assert rc == 0, err
    for row in ("CAD faces meshed", "triangles", "min angle", "gamma mean", "wrote"):
        assert row in out
    assert msh.is_file() and vtu.is_file() and png.is_file() and hist.read_text().lstrip().startswith("<?xml")
    import delvor

    sm = delvor.read(msh)
    assert len(sm.face_id_list) == 6  # the cylinder wall is skipped
    assert sm.quality().gamma_mean > 0.8


def test_mesh_options_reach_the_mesher(tmp_path, plate_step, capsys):
    _, brep = plate_step
    out = tmp_path / "p.msh"
    rc = main(
        [
            "mesh",
            str(brep),
            "-s",
            "3",
            "--min-size",
            "0.5",
            "--grading",
            "1.5",
            "--curvature",
            "off",
            "--faces",
            "0,1",
            "-o",
            str(out),
            "--msh-version",
            "2.2",
            "-q",
        ]
    )
    assert rc == 0, capsys.readouterr().err
    assert capsys.readouterr().out == ""
    assert out.read_text().startswith("$MeshFormat\n2.2")
    import delvor

    assert set(delvor.read(out).face_id_list) <= {0, 1}


def test_mesh_python_script_uses_result_or_the_last_shape(tmp_path, capsys):
    script = tmp_path / "model.py"
    script.write_text(
        textwrap.dedent("""
        from build123d import Box, Pos, Plane
        helper = Box(5, 5, 5)
        frame = Plane.XY          # has .wrapped too, but is not a shape
        result = Pos(10, 0, 0) * Box(10, 4, 2)
        if __name__ == "__main__":
            raise SystemExit("a viewer call the command must not run")
    """)
    )
    out = tmp_path / "m.vtu"
    assert main(["mesh", str(script), "--size", "1", "-o", str(out)]) == 0, capsys.readouterr().err
    import delvor

    sm = delvor.read(out)
    assert sm.points[:, 0].min() == pytest.approx(5.0)  # the box named result, not helper
    script.write_text(
        "from build123d import Box, Cylinder\nsmall = Box(1, 1, 1)\nlast = Box(2, 3, 4)\nn = 3\n"
    )
    assert main(["mesh", str(script), "--size", "1", "-o", str(out)]) == 0
    assert "(last)" in capsys.readouterr().out
    assert delvor.read(out).area() == pytest.approx(2 * (6 + 8 + 12))


@pytest.mark.parametrize(
    "argv, code, message",
    [
        (["mesh", "{tmp}/missing.step", "--size", "1", "-o", "{tmp}/o.msh"], 1, "no such file"),
        (["mesh", "{step}", "--size", "-1", "-o", "{tmp}/o.msh"], 2, "positive"),
        (["mesh", "{step}", "--size", "abc", "-o", "{tmp}/o.msh"], 2, "not a number"),
        (["mesh", "{step}", "--size", "1", "-o", "{tmp}/o.xyz"], 2, "unknown extension"),
        (["mesh", "{step}", "--size", "1", "-o", "{tmp}/nodir/o.msh"], 1, "does not exist"),
        (["mesh", "{step}", "--size", "1", "-o", "{tmp}/o.msh", "--plot", "{tmp}/p.msh"], 2, "picture"),
        (["mesh", "{step}", "--size", "1", "--grading", "0.5", "-o", "{tmp}/o.msh"], 2, ">= 1"),
        (["mesh", "{step}", "--size", "1", "--jobs", "-2", "-o", "{tmp}/o.msh"], 2, ">= 0"),
        (["mesh", "{step}", "--size", "1", "-j", "two", "-o", "{tmp}/o.msh"], 2, "not a whole number"),
        (["mesh", "{step}", "--size", "1"], 2, "-o/--output"),
        (["mesh", "{step}", "--size", "1", "--bogus", "-o", "{tmp}/o.msh"], 2, "unrecognized"),
        (["mesh", "{tmp}/corrupt.step", "--size", "1", "-o", "{tmp}/o.msh"], 1, "corrupt.step"),
        (["mesh", "{tmp}/notes.txt", "--size", "1", "-o", "{tmp}/o.msh"], 1, "expected a .step"),
        (
            ["mesh", "{tmp}/broken.py", "--size", "1", "-o", "{tmp}/o.msh"],
            1,
            "broken.py:2: ZeroDivisionError",
        ),
        (["mesh", "{tmp}/empty.py", "--size", "1", "-o", "{tmp}/o.msh"], 1, "builds no build123d"),
        (["mesh", "{step}", "--size", "1", "--faces", "999", "-o", "{tmp}/o.msh"], 1, "999"),
        (["mesh", "{step}", "--size", "1", "--min-size", "5", "-o", "{tmp}/o.msh"], 1, "min_size"),
        (["compile", "--jobs", "-1"], 2, ">= 0"),
        (["compile", "-j", "two"], 2, "not a whole number"),
        (["info", "{tmp}/corrupt.step"], 1, "cannot read"),
        (["info", "{tmp}/missing.vtu"], 1, "no such file"),
        (["frobnicate"], 2, "invalid choice"),
    ],
)
def test_user_errors_are_one_line_and_leave_no_file(tmp_path, plate_step, capsys, argv, code, message):
    (tmp_path / "corrupt.step").write_text("ISO-10303-21;\nthis is not a STEP file\n")
    (tmp_path / "notes.txt").write_text("hello")
    (tmp_path / "broken.py").write_text("x = 1\ny = x / 0\n")
    (tmp_path / "empty.py").write_text("x = 1\n")
    before = set(tmp_path.iterdir())
    args = [a.format(tmp=tmp_path, step=plate_step[0]) for a in argv]
    assert main(args) == code
    line = _one_line_error(capsys)
    assert message in line
    assert set(tmp_path.iterdir()) == before


def test_failed_picture_removes_the_meshes_already_written(tmp_path, plate_step, capsys, monkeypatch):
    import delvor.io.plot

    def fail(*a, **k):
        raise delvor.ExportError("no renderer")

    monkeypatch.setattr(delvor.io.plot, "screenshot", fail)
    out, png = tmp_path / "o.msh", tmp_path / "o.png"
    assert main(["mesh", str(plate_step[0]), "-s", "3", "-o", str(out), "--plot", str(png)]) == 1
    assert "no renderer" in _one_line_error(capsys)
    assert list(tmp_path.iterdir()) == []


def test_info_reports_quality_and_groups(tmp_path, capsys):
    sm = cube_surface(3)
    sm.write(tmp_path / "c.msh")
    sm.write(tmp_path / "c.vtu")
    assert main(["info", str(tmp_path / "c.msh")]) == 0
    out = capsys.readouterr().out
    assert "108 triangle" in out and "18 (12 of dim 1, 6 of dim 2)" in out and "gamma mean" in out
    assert main(["info", str(tmp_path / "c.vtu")]) == 0
    assert "6 faces" in capsys.readouterr().out
    meshio = pytest.importorskip("meshio")
    tet = meshio.Mesh(np.eye(4, 3), [("tetra", np.array([[0, 1, 2, 3]]))])
    tet.write(tmp_path / "t.vtu")
    assert main(["info", str(tmp_path / "t.vtu")]) == 0
    assert "no triangles" in capsys.readouterr().out


def test_demo_writes_msh_vtu_png_in_the_current_folder(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["demo", "--size", "5"]) == 0, capsys.readouterr().err
    out = capsys.readouterr().out
    assert "gamma mean" in out and "bracket" in out
    assert sorted(p.name for p in tmp_path.iterdir()) == ["demo.msh", "demo.png", "demo.vtu"]
    gmsh = pytest.importorskip("gmsh")
    gmsh.initialize(interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open("demo.msh")
        names = [gmsh.model.getPhysicalName(d, t) for d, t in gmsh.model.getPhysicalGroups()]
    finally:
        gmsh.finalize()
    assert sum(n.startswith("face_") for n in names) == 12  # the bracket's planar faces
    assert sum(n.startswith("edge_") for n in names) > 12


def test_python_m_delvor_runs_and_fails_in_one_line(tmp_path):
    ok = subprocess.run(
        [sys.executable, "-m", "delvor", "--version"],
        check=False,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert ok.returncode == 0 and ok.stdout.startswith("delvor ")
    bad = subprocess.run(
        [
            sys.executable,
            "-m",
            "delvor",
            "mesh",
            str(tmp_path / "none.step"),
            "-s",
            "1",
            "-o",
            str(tmp_path / "a.msh"),
        ],
        check=False,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert bad.returncode == 1
    assert bad.stderr.strip().splitlines() == [f"delvor: error: no such file: {tmp_path / 'none.step'}"]
    assert list(tmp_path.iterdir()) == []


def test_jobs_mesh_the_faces_in_threads_and_give_the_serial_mesh(tmp_path, plate_step):
    """``--jobs 2`` in this process and through ``python -m delvor``: a pool of two threads meshes the faces,
    the command runs once, and the files hold the serial mesh, node for node."""
    import concurrent.futures

    import delvor
    from delvor.cli import _face_executor

    with _face_executor(2) as pool:
        assert isinstance(pool, concurrent.futures.ThreadPoolExecutor) and pool._max_workers == 2
    with _face_executor(1) as none:
        assert none is None
    _, brep = plate_step
    serial, pooled, pooled_m = tmp_path / "serial.msh", tmp_path / "pooled.msh", tmp_path / "pooled_m.msh"
    assert main(["mesh", str(brep), "-s", "2", "-o", str(serial), "-q"]) == 0
    assert main(["mesh", str(brep), "-s", "2", "-o", str(pooled), "-q", "--jobs", "2"]) == 0
    run = subprocess.run(
        [sys.executable, "-m", "delvor", "mesh", str(brep), "-s", "2", "-o", str(pooled_m), "-j", "2"],
        check=False,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert run.returncode == 0, run.stderr
    assert run.stdout.count("delvor mesh") == 1  # the command ran once, not again in a worker
    a, b, c = delvor.read(serial), delvor.read(pooled), delvor.read(pooled_m)
    for other in (b, c):
        assert np.array_equal(a.points, other.points)
        assert np.array_equal(a.triangles, other.triangles)
        assert np.array_equal(a.face_ids, other.face_ids)


def test_corrupt_step_in_a_real_process_prints_one_line_and_nothing_else(tmp_path):
    bad = tmp_path / "bad.step"
    bad.write_text("ISO-10303-21;\nHEADER;\nbroken\n")
    proc = subprocess.run(
        [sys.executable, "-m", "delvor", "mesh", str(bad), "-s", "1", "-o", str(tmp_path / "a.msh")],
        check=False,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 1
    assert proc.stdout == ""  # OCCT's own parser messages are held back ...
    (line,) = proc.stderr.strip().splitlines()
    assert line.startswith("delvor: error: cannot read STEP file") and "Line" in line  # ... and quoted once
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.step"]
