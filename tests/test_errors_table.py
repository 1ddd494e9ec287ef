"""The bad-input table of ``docs/errors.md``: one test per row.

Each row gives an input problem, the :class:`delvor.MeshError` subclass it must raise, and patterns its
message must hold: *what* is wrong and *where* (loop / segment / node index and coordinates for 2D input,
face / edge index and position for CAD input). Every error must come within one second (timed on a second
call, after the kernels are compiled or loaded). The command line turns the CAD rows into one line on
stderr and a non-zero exit status, without a traceback (run in real processes).
"""

from __future__ import annotations

import faulthandler
import math
import re
import subprocess
import sys
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

import delvor

SQ = [(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (0.0, 4.0)]
NUM = r"-?\d+(?:\.\d*)?(?:e[+-]?\d+)?"
XY = rf"\({NUM}, {NUM}\)"
XYZ = rf"\({NUM}, {NUM}, {NUM}\)"


#: A test still running after this long has hung: the run stops with every thread's traceback.
WATCHDOG_SECONDS = 600


@pytest.fixture(autouse=True)
def _watchdog():
    faulthandler.dump_traceback_later(WATCHDOG_SECONDS, exit=True)
    yield
    faulthandler.cancel_dump_traceback_later()


@dataclass
class Row:
    """One row of the table: ``call()`` must raise ``error`` with a message matching every pattern."""

    name: str
    problem: str
    call: object
    error: type
    patterns: list = field(default_factory=list)
    needs: str | None = None  # a module the row needs ("OCP", "build123d")
    xfail: str | None = None  # a known bug: the row fails today (strict)
    warm: bool = True  # call once before the timed call (off for rows whose first call is slow anyway)


def tri(loops, size=1.0, **options):
    return lambda: delvor.triangulate(loops, size, **options)


def _ocp_bow_tie():
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace, BRepBuilderAPI_MakePolygon
    from OCP.gp import gp_Pnt

    poly = BRepBuilderAPI_MakePolygon()
    for x, y in ((0, 0), (10, 10), (10, 0), (0, 10)):
        poly.Add(gp_Pnt(x, y, 0))
    poly.Close()
    return BRepBuilderAPI_MakeFace(poly.Wire(), True).Face()


def _ocp_sphere():
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeSphere

    return BRepPrimAPI_MakeSphere(5.0).Shape()


def _ocp_box():
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox

    return BRepPrimAPI_MakeBox(10.0, 10.0, 10.0).Shape()


def _ocp_cylinder():
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeCylinder

    return BRepPrimAPI_MakeCylinder(2.0, 5.0).Shape()


def _empty_compound():
    from OCP.BRep import BRep_Builder
    from OCP.TopoDS import TopoDS_Compound

    comp = TopoDS_Compound()
    BRep_Builder().MakeCompound(comp)
    return comp


def _cylinder_side_only():
    """faces= naming only the curved side of a cylinder."""
    shape = _ocp_cylinder()
    from delvor.cad import occ

    maps = occ.ShapeMaps(shape)
    side = [i for i, f in enumerate(maps.faces) if occ.surface_type(f) != "plane"]
    return delvor.mesh(shape, 1.0, faces=side)


CORRUPT_STEP_TEXT = "ISO-10303-21;\nHEADER;\nthis is not a STEP file\n"
FILES: dict[str, Path] = {}  # the CAD files of the rows, written in a temporary folder by _files


@pytest.fixture(scope="module", autouse=True)
def _files(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("files")
    FILES["missing"] = tmp / "missing.step"
    FILES["corrupt"] = tmp / "corrupt.step"
    FILES["corrupt"].write_text(CORRUPT_STEP_TEXT)
    FILES["empty"] = tmp / "empty.step"
    FILES["empty"].write_text("")
    yield
    FILES.clear()

ROWS = [
    # ---- 2D boundary loops ----------------------------------------------------------------------------
    Row("self_intersecting_loop", "a loop crosses itself (a bow tie)", tri([[(0, 0), (2, 2), (2, 0), (0, 2)]]),
        delvor.SelfIntersection, [r"loop 0 segment 0 \(", r"loop 0 segment 2 \(", r"cross at \(1\.0, 1\.0\)"]),
    Row("touching_loops", "a hole touches the outer loop (a node on its side)", tri([SQ, [(0, 2), (1, 1), (1, 3)]]),
        delvor.SelfIntersection, [r"loop 0 segment 3 \(", r"loop 1 segment 0 \(", "touch",
                                  r"loop 1 node 0 \(global node 4\) at \(0\.0, 2\.0\)"]),
    Row("hole_outside", "a hole outside the outer loop", tri([SQ, [(5, 5), (6, 5), (6, 6)]]),
        delvor.InvalidGeometry, [r"hole loop 1 lies outside the outer loop 0", rf"global node 4\) at {XY}"]),
    Row("holes_overlapping", "two holes overlap (their sides cross)",
        tri([SQ, [(1, 1), (2, 1), (2, 2), (1, 2)], [(1.5, 1.5), (3, 1.5), (3, 3), (1.5, 3)]]),
        delvor.SelfIntersection, [r"loop 1 segment 1 \(", r"loop 2 segment 0 \(", r"cross at \(2\.0, 1\.5\)"]),
    Row("hole_inside_hole", "a hole inside another hole",
        tri([SQ, [(1, 1), (3, 1), (3, 3), (1, 3)], [(1.5, 1.5), (2, 1.5), (2, 2)]]),
        delvor.InvalidGeometry, [r"hole loop 2 lies inside hole loop 1", r"at \(1\.5, 1\.5\)"]),
    Row("outer_inside_hole", "the outer loop given after (inside) a hole", tri([[(1, 1), (2, 1), (2, 2)], SQ]),
        delvor.InvalidGeometry, [r"outer loop 0 lies inside hole loop 1", "first loop must be the outer"]),
    Row("duplicate_nodes", "two nodes coincide", tri([SQ, [(1, 1), (4, 4), (1, 3)]]),
        delvor.DuplicateNodes, [r"loop 0 node 2 \(global node 2\) at \(4\.0, 4\.0\)",
                                r"loop 1 node 1 \(global node 5\) at \(4\.0, 4\.0\)", "coincide"]),
    Row("nan_coordinate", "a NaN coordinate", tri([SQ, [(1, 1), (2, 1), (math.nan, 2)]]),
        delvor.InvalidInput, [r"loop 1 node 2 \(global node 6\)", "non-finite", r"\(nan, 2\.0\)"]),
    Row("infinite_coordinate", "an infinite coordinate", tri([SQ, [(1, 1), (2, -math.inf), (3, 2)]]),
        delvor.InvalidInput, [r"loop 1 node 1 \(global node 5\)", "non-finite", r"\(2\.0, -inf\)"]),
    Row("too_large_coordinate", "a coordinate beyond 1e150 (exact predicates would overflow)",
        tri([[(0, 0), (1e200, 0), (0, 1)]]), delvor.InvalidInput, [r"loop 0 node 1 \(global node 1\)", "larger than"]),
    Row("too_small_domain", "a domain smaller than 1e-150 (areas underflow)",
        tri([[(0, 0), (1e-160, 0), (0, 1e-160)]], None), delvor.InvalidInput,
        ["too small", "spans 1e-160", "less than 1e-150"]),
    Row("fewer_than_three_nodes", "a loop with fewer than three nodes", tri([SQ, [(1, 1), (2, 1)]]),
        delvor.InvalidInput, ["loop 1 has 2 nodes", "at least 3"]),
    Row("closed_two_node_loop", "a closed loop of two distinct nodes", tri([[(0, 0), (1, 0), (0, 0)]]),
        delvor.InvalidInput, ["loop 0 has 2 nodes once its repeated closing node is dropped"]),
    Row("zero_area", "a loop with zero area (all nodes on one line)", tri([SQ, [(1, 1), (2, 2), (3, 3)]]),
        delvor.InvalidGeometry, ["loop 1 has zero area", r"global nodes 4\.\.6", "one line"]),
    Row("wrong_shape", "coordinates of the wrong shape", tri([np.zeros((4, 3))]),
        delvor.InvalidInput, [r"loop 0: expected an \(n, 2\) array", r"shape \(4, 3\)"]),
    Row("wrong_type", "not loops at all (a string)", tri("square"), delvor.InvalidInput, ["got str"]),
    Row("wrong_element_type", "a coordinate that is not a number", tri([SQ, [(1, 1), (2, None), (3, 2)]]),
        delvor.InvalidInput, ["loop 1", "real numbers", "NoneType", r"node 1"]),
    Row("wrong_dtype", "complex coordinates", tri([np.array(SQ, complex)]), delvor.InvalidInput,
        ["loop 0", "dtype complex128"]),
    Row("empty_input", "no loop at all", tri([]), delvor.InvalidInput, ["empty"]),
    Row("mapping_as_loop", "a dict where a loop should be", tri([SQ, {"x": 1}]), delvor.InvalidInput,
        ["loop 1", "got dict"]),
    Row("masked_coordinate", "a masked coordinate",
        tri([np.ma.masked_array(np.array(SQ), mask=[[0, 0], [0, 1], [0, 0], [0, 0]])]), delvor.InvalidInput,
        ["loop 0 node 1", "masked"]),
    # ---- size and options ------------------------------------------------------------------------------
    Row("size_zero", "size 0", tri([SQ], 0.0), delvor.InvalidSize, ["size must be a positive finite number", "0.0"]),
    Row("size_negative", "a negative size", tri([SQ], -1.0), delvor.InvalidSize, ["positive", "-1.0"]),
    Row("size_nan", "size NaN", tri([SQ], math.nan), delvor.InvalidSize, ["positive finite", "nan"]),
    Row("size_not_a_number", "size of the wrong type", tri([SQ], "big"), delvor.InvalidSize, ["got str"]),
    Row("size_callable_negative", "a size callable with negative values", tri([SQ], lambda x, y: x - 2),
        delvor.InvalidSize, ["size callable", "positive", "-2.0"]),
    Row("size_callable_raises", "a size callable that raises", tri([SQ], lambda x, y: 1 / 0),
        delvor.InvalidSize, ["size callable raised ZeroDivisionError"]),
    Row("size_exceeds_max_points", "a size so small that max_points would be exceeded",
        tri([SQ], 0.01, max_points=1000), delvor.TooManyPoints, [r"size 0\.01", r"about 184,\d{3} nodes",
                                                                 "max_points=1,000"]),
    Row("size_far_too_small", "a size so small that its square underflows (1e-200)", tri([SQ], 1e-200),
        delvor.TooManyPoints, [r"size 1e-200", r"more than 10\^308 nodes", "max_points"]),
    Row("refine_size_far_too_small", "delvor.refine with a size needing far too many nodes (1e-4 on a 4 x 4 square)",
        lambda: delvor.refine(delvor.triangulate([SQ], 0.25), 1e-4), delvor.TooManyPoints,
        [r"down to 0\.0001", r"about 1,847,\d{3},\d{3} nodes", "max_points=20,000,000"]),
    Row("bad_option", "an option out of range", tri([SQ], 1.0, min_angle=80), delvor.InvalidInput,
        ["option min_angle", r"\[0\.0, 34\.0\]", "80"]),
    # ---- CAD -------------------------------------------------------------------------------------------
    Row("cad_empty_selection", "an empty face selection (faces=[])", lambda: delvor.mesh(_ocp_box(), 1.0, faces=[]),
        delvor.NoPlanarFaces, ["no planar face", "0 selected faces"], needs="OCP"),
    Row("cad_empty_shape", "a compound without faces", lambda: delvor.mesh(_empty_compound(), 1.0),
        delvor.NoPlanarFaces, ["no face at all"], needs="OCP"),
    Row("cad_non_planar_shape", "a shape without planar faces (a sphere)", lambda: delvor.mesh(_ocp_sphere(), 1.0),
        delvor.NoPlanarFaces, ["no planar face", "sphere"], needs="OCP"),
    Row("cad_non_planar_selection", "a selection of curved faces only", _cylinder_side_only, delvor.NoPlanarFaces,
        ["no planar face", "1 selected faces", "cylinder"], needs="OCP"),
    Row("cad_face_index_out_of_range", "a face index that does not exist",
        lambda: delvor.mesh(_ocp_box(), 1.0, faces=[99]), delvor.InvalidInput, ["face index 99", "6 faces"],
        needs="OCP"),
    Row("cad_self_intersecting_face", "a face whose wire crosses itself",
        lambda: delvor.mesh(_ocp_bow_tie(), 1.0), delvor.InvalidFace,
        [rf"face 0 at {XYZ}", "intersect", r"cross at"], needs="OCP"),
    Row("cad_size_zero", "CAD size 0", lambda: delvor.mesh(_ocp_box(), 0.0), delvor.InvalidSize, ["size", "positive"],
        needs="OCP"),
    Row("cad_size_exceeds_max_points", "a CAD size that would exceed max_points",
        lambda: delvor.mesh(_ocp_box(), 0.05, max_points=2000), delvor.TooManyPoints,
        [r"size 0\.05", r"on 6 planar faces", r"face 0 alone", "max_points=2,000", "!object at 0x"], needs="OCP"),
    Row("cad_size_far_below_model", "a CAD size 1e-7 of the model size", lambda: delvor.mesh(_ocp_box(), 1e-6),
        delvor.TooManyPoints, [r"size 1e-06", r"planar faces", r"face \d+ alone", "max_points", "!object at 0x"],
        needs="OCP"),
    Row("step_missing", "a missing STEP file", lambda: delvor.mesh(FILES["missing"], 1.0), delvor.CADFileError,
        ["not found", r"missing\.step"], needs="OCP"),
    Row("step_corrupt", "a corrupt STEP file", lambda: delvor.mesh(FILES["corrupt"], 1.0), delvor.CADFileError,
        ["cannot read STEP file", r"corrupt\.step"], needs="OCP"),
    Row("step_empty", "an empty STEP file", lambda: delvor.mesh(FILES["empty"], 1.0), delvor.CADFileError,
        [r"empty\.step"], needs="OCP"),
]


def _match(patterns, text, what):
    """Every pattern must match ``text``; one starting with "!" must not."""
    for pattern in patterns:
        if pattern.startswith("!"):
            assert not re.search(pattern[1:], text), f"{what}: {pattern[1:]!r} in {text!r}"
        else:
            assert re.search(pattern, text), f"{what}: {pattern!r} not in {text!r}"


def _call(row):
    try:
        row.call()
    except Exception as exc:  # noqa: BLE001 - the test looks at what came out
        return exc
    return None


@pytest.mark.parametrize("row", [pytest.param(r, id=r.name, marks=[pytest.mark.xfail(strict=True, reason=r.xfail)]
                                              if r.xfail else []) for r in ROWS])
def test_bad_input_is_named_within_a_second(row):
    if row.needs:
        pytest.importorskip(row.needs)
    if row.warm:
        _call(row)  # the first call may compile or load kernels and import the CAD stack
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)  # the error is the whole answer: no numpy warning
        exc = _call(row)
    elapsed = time.perf_counter() - t0
    assert not isinstance(exc, RuntimeWarning), f"{row.problem}: {exc}"
    assert exc is not None, f"{row.problem}: no error raised"
    assert isinstance(exc, row.error), f"{row.problem}: {type(exc).__name__}: {exc}"
    assert isinstance(exc, delvor.MeshError)
    msg = str(exc)
    assert "\n" not in msg, msg
    _match(row.patterns, msg, row.problem)
    assert elapsed < 1.0, f"{row.problem}: raised after {elapsed:.2f} s"


def test_the_docs_table_lists_every_row():
    text = (Path(__file__).resolve().parents[1] / "docs" / "errors.md").read_text()
    missing = [r.name for r in ROWS if f"`{r.name}`" not in text]
    assert not missing, f"rows missing from docs/errors.md: {missing}"


# --------------------------------------------------------------------------------------------------------
# the command line: one line on stderr, a non-zero exit, no traceback (real processes, run side by side)
# --------------------------------------------------------------------------------------------------------

CLI_ROWS = {
    # name: (arguments after "mesh", exit status, patterns of the one stderr line)
    "cli_step_missing": (["{tmp}/missing.step", "-s", "1"], 1, ["no such file", "missing.step"]),
    "cli_step_corrupt": (["{tmp}/corrupt.step", "-s", "1"], 1, ["cannot read STEP file", "corrupt.step"]),
    "cli_non_planar": (["{tmp}/sphere.brep", "-s", "1"], 1, ["no planar face", "sphere"]),
    "cli_self_intersecting_face": (["{tmp}/bowtie.brep", "-s", "1"], 1, [r"face 0 at \(", "intersect"]),
    "cli_face_out_of_range": (["{tmp}/box.brep", "-s", "1", "--faces", "99"], 1, ["face index 99"]),
    "cli_size_zero": (["{tmp}/box.brep", "-s", "0"], 2, ["positive"]),
    "cli_size_exceeds_max_points": (["{tmp}/box.brep", "-s", "0.001"], 1, ["max_points", "!object at 0x"]),
}
CLI_XFAIL: dict[str, str] = {}  # name -> the known bug that makes the row fail today (strict xfail)


@pytest.fixture(scope="module")
def cli_runs(tmp_path_factory):
    pytest.importorskip("OCP")
    from OCP.BRepTools import BRepTools

    tmp = tmp_path_factory.mktemp("cli")
    (tmp / "corrupt.step").write_text(CORRUPT_STEP_TEXT)
    (tmp / "empty.step").write_text("")
    for name, shape in (("sphere", _ocp_sphere()), ("bowtie", _ocp_bow_tie()), ("box", _ocp_box())):
        BRepTools.Write_s(shape, str(tmp / f"{name}.brep"))
    procs = {}
    for name, (args, _, _) in CLI_ROWS.items():
        out = tmp / f"{name}.msh"
        argv = [sys.executable, "-m", "delvor", "mesh"] + [a.format(tmp=tmp) for a in args] + ["-o", str(out)]
        procs[name] = (subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True), out)
    results = {}
    for name, (proc, out) in procs.items():
        try:
            stdout, stderr = proc.communicate(timeout=300)
        except subprocess.TimeoutExpired:
            proc.kill()
            stdout, stderr = proc.communicate()
        results[name] = (proc.returncode, stdout, stderr, out.exists())
    return results


@pytest.mark.parametrize("name", [pytest.param(n, marks=[pytest.mark.xfail(strict=True, reason=CLI_XFAIL[n])]
                                               if n in CLI_XFAIL else []) for n in CLI_ROWS])
def test_cli_prints_one_line_and_exits_non_zero(cli_runs, name):
    code, stdout, stderr, wrote = cli_runs[name]
    _, want_code, patterns = CLI_ROWS[name]
    lines = stderr.strip().splitlines()
    assert code == want_code, f"exit status {code}: {stderr[-2000:]}"
    assert len(lines) == 1, stderr[-2000:]
    assert lines[0].startswith("delvor: error: "), lines[0]
    assert "Traceback" not in stdout + stderr
    _match(patterns, lines[0], name)
    assert not wrote, "no output file may be left behind"
