"""The ``delvor`` command.

::

    delvor mesh INPUT --size S [--min-size H] [--grading G] [--curvature DEG] [--faces planar|0,3,5]
                      -o OUTPUT [-o OUTPUT ...] [--plot PNG] [--histogram PNG] [--msh-version 4.1|2.2]
                      [--jobs N] [--no-copies]
    delvor demo [--size S]          # a built-in bracket -> demo.msh, demo.vtu, demo.png in the current folder
    delvor info FILE                # quality report of any mesh file meshio reads
    delvor compile [--jobs N]       # compile the kernels into numba's cache ahead of first use

``INPUT`` is a STEP / BREP file or a Python file that builds a build123d or CadQuery object: the script's
variable ``result`` if it has one, else its last global that is a shape (a Part, Solid, Compound, Sketch,
Workplane, builder, ...). The script runs with ``__name__ == "__delvor__"``, so an
``if __name__ == "__main__":`` block (a viewer call, say) is not run.

User errors (a missing or corrupt file, a bad option, any :class:`delvor.MeshError`) print one line on
stderr and exit with status 1 (2 for a bad command line); no output file is left behind.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import sys
import time
from pathlib import Path

__all__ = ["demo_part", "main", "quality_table"]

_CAD_SUFFIXES = (".step", ".stp", ".brep", ".brp")
_IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff")
_KEEP = object()  # an option left at the mesher's own default


class UserError(Exception):
    """A problem the user can fix: printed as one line, exit status ``code``."""

    def __init__(self, message: str, code: int = 1):
        super().__init__(message)
        self.code = code


class _Parser(argparse.ArgumentParser):
    """argparse that reports a bad command line in one line (not usage + message)."""

    def error(self, message: str):
        raise UserError(f"{message} (see '{self.prog} --help')", code=2)


# --------------------------------------------------------------------------------------------------------
# argument types


def _positive(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not math.isfinite(v) or v <= 0:
        raise argparse.ArgumentTypeError(f"must be a positive number (got {text})")
    return v


def _grading(text: str) -> float:
    v = _positive(text)
    if v < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1 (got {text})")
    return v


def _curvature(text: str):
    if text.lower() in ("off", "none", "0"):
        return None
    return _positive(text)


def _jobs(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a whole number: {text!r}") from None
    if n < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0 (got {text})")
    return n


def _faces(text: str):
    if text.strip().lower() == "planar":
        return "planar"
    try:
        ids = [int(x) for x in text.replace(" ", "").split(",") if x]
    except ValueError:
        raise argparse.ArgumentTypeError(f"'planar' or comma-separated face ids (got {text!r})") from None
    if not ids or min(ids) < 0:
        raise argparse.ArgumentTypeError(f"face ids must be >= 0 (got {text!r})")
    return ids


# --------------------------------------------------------------------------------------------------------
# loading the input


def _is_shape_like(obj) -> bool:
    """A build123d / CadQuery / OCP object (by its classes' modules; the library is not imported here)."""
    if isinstance(obj, type) or callable(obj) and not hasattr(obj, "wrapped") and not hasattr(obj, "val"):
        return False
    roots = {c.__module__.split(".")[0] for c in type(obj).__mro__}
    if not roots & {"build123d", "cadquery", "OCP"}:
        return False
    try:
        from .cad import to_shape

        to_shape(obj)
    except Exception:  # noqa: BLE001 - not a shape (a Plane, a Vector, ...)
        return False
    return True


def _run_script(path: Path):
    """Run a model script; return its ``result`` or its last shape-like global."""
    import runpy
    import traceback

    try:
        namespace = runpy.run_path(str(path), run_name="__delvor__")
    except SystemExit as exc:
        raise UserError(f"{path} called exit({exc.code}) before building a shape") from None
    except Exception as exc:  # noqa: BLE001 - whatever the user's script raised, reported in one line
        frames = [f for f in traceback.extract_tb(exc.__traceback__) if Path(f.filename) == path.resolve()]
        where = f"{path}:{frames[-1].lineno}" if frames else str(path)
        raise UserError(f"{where}: {type(exc).__name__}: {exc}") from None
    if "result" in namespace:
        obj = namespace["result"]
        if not _is_shape_like(obj):
            raise UserError(f"{path}: 'result' is a {type(obj).__name__}, not a build123d / CadQuery shape")
        return obj, "result"
    for name, obj in reversed(list(namespace.items())):
        if not name.startswith("_") and _is_shape_like(obj):
            return obj, name
    raise UserError(f"{path} builds no build123d / CadQuery shape (set a variable named 'result')")


def _load(path_text: str):
    """``(shape, description)`` for a STEP / BREP / Python input."""
    path = Path(path_text)
    if not path.exists():
        raise UserError(f"no such file: {path}")
    if path.is_dir():
        raise UserError(f"{path} is a folder, not a STEP, BREP or Python file")
    suffix = path.suffix.lower()
    if suffix == ".py":
        obj, name = _run_script(path)
        return obj, f"{path} ({name})"
    if suffix in _CAD_SUFFIXES:
        from .cad import to_shape
        from .errors import MeshError

        with _native_output() as said:
            try:
                shape, _ = to_shape(str(path))  # CADFileError for a corrupt or empty file
            except MeshError as exc:
                why = said()
                raise UserError(f"{exc}: {why}" if why else str(exc)) from None
        return shape, str(path)
    raise UserError(f"cannot read {path}: expected a .step, .stp, .brep, .brp or .py file")


@contextlib.contextmanager
def _native_output():
    """Hold back what native code (OCCT's STEP parser) prints on file descriptors 1 and 2.

    Yields a function returning the first message held back, cleaned up, for an error report.
    """
    import re
    import tempfile

    try:
        sys.stdout.flush()
        sys.stderr.flush()
        saved = [os.dup(1), os.dup(2)]
    except (OSError, ValueError, AttributeError):  # no real descriptors (an embedding host)
        yield lambda: ""
        return
    with tempfile.TemporaryFile(mode="w+b") as sink:

        def first() -> str:
            sink.flush()
            sink.seek(0)
            text = re.sub(r"\x1b\[[0-9;]*m", "", sink.read().decode("utf-8", "replace"))
            lines = (line.strip(" *\t") for line in text.splitlines())
            return next((line for line in lines if line), "")

        try:
            os.dup2(sink.fileno(), 1)
            os.dup2(sink.fileno(), 2)
            yield first
        finally:
            for fd, keep in zip((1, 2), saved):
                os.dup2(keep, fd)
                os.close(keep)


# --------------------------------------------------------------------------------------------------------
# worker threads and progress over faces


@contextlib.contextmanager
def _face_executor(jobs: int):
    """None for one job (the faces are meshed one after the other), else a pool of ``jobs`` threads (0: one
    per usable CPU). Threads start at once, where worker processes import delvor and load its kernels
    first (about 2 s here, longer than meshing a whole part of 280k triangles takes); the compiled kernels
    release the GIL, so large faces are meshed side by side, but the Python between a small face's kernel
    calls holds it (see the ``executor`` option of :func:`delvor.mesh`)."""
    from .precompile import usable_cpus

    n = usable_cpus() if jobs == 0 else jobs
    if n <= 1:
        yield None
        return
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(n, thread_name_prefix="delvor-face") as pool:
        yield pool


@contextlib.contextmanager
def _face_progress(enabled: bool | None):
    """A ``progress(done, total)`` callback for :func:`delvor.mesh` drawing a tqdm bar over the faces (on
    stderr; off when stderr is not a terminal, by default), or None without tqdm or with ``--no-progress``."""
    try:
        from tqdm import tqdm
    except ImportError:
        tqdm = None
    if tqdm is None or enabled is False:
        yield None
        return
    bar = None

    def progress(done: int, total: int) -> None:
        nonlocal bar
        if bar is None:
            bar = tqdm(
                total=total,
                unit="face",
                desc="meshing",
                disable=None if enabled is None else not enabled,
                file=sys.stderr,
                leave=False,
            )
        bar.update(done - bar.n)

    try:
        yield progress
    finally:
        if bar is not None:
            bar.close()


# --------------------------------------------------------------------------------------------------------
# reports


def quality_table(
    mesh,
    *,
    title: str | None = None,
    extra: list[tuple[str, str]] | None = None,
    after: list[tuple[str, str]] | None = None,
) -> str:
    """The quality summary of a mesh (or a :class:`delvor.Quality`) as an aligned two-column table.

    ``extra`` rows come before the quality rows, ``after`` rows after them.
    """
    from .mesh2d import Quality

    q = mesh if isinstance(mesh, Quality) else mesh.quality()
    rows: list[tuple[str, str]] = []
    rows += extra or []
    rows += [
        ("nodes", f"{q.n_points}"),
        ("triangles", f"{q.n_triangles}"),
        ("min angle", f"{q.min_angle:.2f} deg"),
        ("max angle", f"{q.max_angle:.2f} deg"),
        ("gamma mean", f"{q.gamma_mean:.4f}"),
        ("gamma 5th pct", f"{q.gamma_p05:.4f}"),
        ("gamma min", f"{q.gamma_min:.4f}"),
    ]
    if q.edge_ratio_in_band is not None and math.isfinite(q.edge_ratio_in_band):
        rows.append(("edges within size/sqrt2..size*sqrt2", f"{100 * q.edge_ratio_in_band:.1f} %"))
    rows += after or []
    w = max(len(k) for k, _ in rows)
    lines = [title, "-" * len(title)] if title else []
    lines += [f"  {k:<{w}}  {v}" for k, v in rows]
    return "\n".join(lines)


def _surface_rows(sm) -> list[tuple[str, str]]:
    rows = [("CAD faces meshed", f"{len(sm.face_id_list)}")]
    copied = (sm.info or {}).get("copied_faces") or {}
    if copied:
        n = len(sm.face_id_list)
        rows[0] = ("CAD faces meshed", f"{n} ({len(copied)} of them copies of another, moved)")
    if sm.skipped_faces:
        kinds: dict[str, int] = {}
        for s in sm.skipped_faces:
            key = s.surface_type or s.reason
            kinds[key] = kinds.get(key, 0) + 1
        desc = ", ".join(f"{n} {k}" for k, n in sorted(kinds.items()))
        rows.append(("CAD faces skipped", f"{len(sm.skipped_faces)} ({desc})"))
    rows.append(("CAD edges", f"{len(set(sm.edge_ids.tolist()))}"))
    return rows


# --------------------------------------------------------------------------------------------------------
# commands


def _check_outputs(outputs: list[str], plot: str | None, histogram: str | None = None) -> list[Path]:
    from .io import formats

    paths = []
    for o in outputs:
        p = Path(o)
        if p.suffix.lower() not in formats():
            raise UserError(
                f"cannot write {p}: unknown extension {p.suffix or '(none)'!r} "
                f"(known: {', '.join(formats())})",
                code=2,
            )
        paths.append(p)
    if plot is not None and Path(plot).suffix.lower() not in _IMAGE_SUFFIXES:
        raise UserError(f"--plot {plot}: a picture is .png, .jpg, .bmp or .tif", code=2)
    if histogram is not None and Path(histogram).suffix.lower() not in (".png", ".svg", ".pdf", ".jpg"):
        raise UserError(f"--histogram {histogram}: a chart is .png, .svg, .pdf or .jpg", code=2)
    for p in paths + [Path(x) for x in (plot, histogram) if x]:
        folder = p.parent if str(p.parent) else Path(".")
        if not folder.is_dir():
            raise UserError(f"cannot write {p}: folder {folder} does not exist")
    return paths


def _write_all(
    sm, paths: list[Path], plot: str | None, msh_version: str | None, histogram: str | None = None
) -> list[str]:
    """Write every output; on any failure remove the ones this run wrote and re-raise."""
    written: list[Path] = []
    notes = []
    try:
        for p in paths:
            opts = {"version": msh_version} if (msh_version and p.suffix.lower() == ".msh") else {}
            companions_before = (
                set(p.parent.glob(p.stem + ".h5")) if p.suffix.lower() in (".xdmf", ".xmf") else set()
            )
            sm.write(p, **opts)
            written.append(p)
            if p.suffix.lower() in (".xdmf", ".xmf"):
                written += [h for h in p.parent.glob(p.stem + ".h5") if h not in companions_before]
            notes.append(str(p))
        if plot:
            sm.screenshot(plot)
            written.append(Path(plot))
            notes.append(str(plot))
        if histogram:
            from .io.plot import quality_histogram

            quality_histogram(sm, histogram)
            written.append(Path(histogram))
            notes.append(str(histogram))
    except BaseException:
        for w in written:
            with contextlib.suppress(OSError):
                w.unlink()
        raise
    return notes


def _cmd_mesh(args) -> int:
    import delvor

    paths = _check_outputs(args.output, args.plot, args.histogram)
    shape, what = _load(args.input)
    options = {}
    if args.min_size is not None:
        options["min_size"] = args.min_size
    if args.grading is not None:
        options["grading"] = args.grading
    if args.curvature is not _KEEP:
        options["curvature"] = args.curvature
    options["faces"] = args.faces
    options["copies"] = args.copies
    _compile_first("mesh", args.quiet)
    t0 = time.perf_counter()
    with _face_executor(args.jobs) as executor, _face_progress(args.progress) as progress:
        sm = delvor.mesh(shape, args.size, progress=progress, executor=executor, **options)
    elapsed = time.perf_counter() - t0
    notes = _write_all(sm, paths, args.plot, args.msh_version, args.histogram)
    if not args.quiet:
        extra = [("input", what), ("size", f"{args.size:g}")] + _surface_rows(sm)
        extra.append(("time", f"{elapsed:.2f} s"))
        print(quality_table(sm, title="delvor mesh", extra=extra, after=[("wrote", ", ".join(notes))]))
    return 0


def demo_part():
    """The built-in demo part: an L-shaped bracket with four bolt holes, a slot in the base, and a hole and a
    slot in the upright (build123d, millimetres)."""
    try:
        from build123d import Align, Box, Cylinder, Pos, Rot, SlotCenterToCenter, extrude
    except ImportError:
        raise UserError("the demo needs build123d (pip install 'delvor[build123d]')") from None
    low = (Align.MIN, Align.MIN, Align.MIN)
    centred = (Align.CENTER, Align.CENTER, Align.MIN)
    part = Box(80, 50, 6, align=low) + Box(6, 50, 40, align=low)
    for x, y in ((30, 12), (30, 38), (68, 12), (68, 38)):
        part -= Pos(x, y, 0) * Cylinder(3, 6, align=centred)
    part -= Pos(50, 25, 0) * extrude(SlotCenterToCenter(16, 6, rotation=90), 6)
    part -= Pos(0, 25, 28) * Rot(0, 90, 0) * Cylinder(6, 6, align=centred)
    part -= Pos(0, 25, 12) * Rot(0, 90, 0) * extrude(SlotCenterToCenter(24, 5, rotation=90), 6)
    return part


def _cmd_demo(args) -> int:
    import delvor

    paths = [Path("demo.msh"), Path("demo.vtu")]
    plot = None if args.no_plot else "demo.png"
    part = demo_part()
    _compile_first("demo")
    t0 = time.perf_counter()
    with _face_progress(args.progress) as progress:
        sm = delvor.mesh(part, args.size, progress=progress)
    elapsed = time.perf_counter() - t0
    notes = _write_all(sm, paths, plot, None)
    extra = [("part", "bracket 80 x 50 x 40 mm, 5 holes, 2 slots"), ("size", f"{args.size:g} mm")]
    extra += _surface_rows(sm) + [("time", f"{elapsed:.2f} s")]
    print(quality_table(sm, title="delvor demo", extra=extra, after=[("wrote", ", ".join(notes))]))
    return 0


def _compile_first(command: str, quiet: bool = False) -> None:
    """On a first run, the kernels compiled into numba's cache in one process per CPU (``delvor compile``)
    before meshing: sooner than compiling them one after the other as the mesh needs them, and every later
    run only loads them. With the cache complete this only looks them up (no process is started)."""
    from .precompile import compile_kernels

    try:
        r = compile_kernels(0)
    except Exception as exc:  # noqa: BLE001 - never in the way of the mesh: the kernels compile when called
        if not quiet:
            print(f"delvor {command}: the kernels could not be compiled ahead ({type(exc).__name__}: {exc}); "
                  "they compile as the mesh needs them", flush=True)
        return
    if r.compiled and not quiet:  # a note, on stdout: stderr carries errors only, each on one line
        print(f"delvor {command}: first run: {r.compiled} kernel signatures compiled into numba's cache in "
              f"{_processes(r.processes)}, {r.seconds:.1f} s", flush=True)


def _processes(n: int) -> str:
    return f"{n} process{'es' if n != 1 else ''}"


def _cmd_compile(args) -> int:
    from .precompile import compile_kernels

    r = compile_kernels(args.jobs)
    if r.compiled:
        done = f"{r.compiled} compiled in {_processes(r.processes)}, {r.signatures - r.compiled} in numba's cache already"
    else:
        done = "all in numba's cache already"
    print(f"delvor compile: {r.kernels} kernels, {r.signatures} signatures: {done} ({r.seconds:.1f} s)")
    if r.skipped:
        print(f"  {len(r.skipped)} kernels of the CAD layer skipped: OCP is not installed")
    for note in r.notes:
        print(f"  {note}")
    return 0


def _cmd_info(args) -> int:
    import numpy as np

    from .io import read_meshio
    from .mesh2d import summarize_quality

    path = Path(args.file)
    if not path.is_file():
        raise UserError(f"no such file: {path}")
    mm = read_meshio(path)
    pts = np.asarray(mm.points, dtype=np.float64)
    counts: dict[str, int] = {}
    for c in mm.cells:
        counts[c.type] = counts.get(c.type, 0) + len(c.data)
    tri_blocks = [(i, np.asarray(c.data)) for i, c in enumerate(mm.cells) if c.type == "triangle"]
    extra = [("file", str(path)), ("cells", ", ".join(f"{n} {t}" for t, n in counts.items()) or "none")]
    dim2 = pts.shape[1] == 2 or (len(pts) and np.all(pts[:, 2] == 0))
    extra.append(("points", f"{len(pts)} ({'2D' if dim2 else '3D'})"))
    extra += _groups(mm, tri_blocks)
    if not tri_blocks:
        w = max(len(k) for k, _ in extra)
        print("\n".join(["delvor info", "-" * 11] + [f"  {k:<{w}}  {v}" for k, v in extra]))
        print("  (no triangles to measure)")
        return 0
    tri = np.concatenate([b for _, b in tri_blocks])
    if pts.shape[1] == 2:
        pts = np.column_stack([pts, np.zeros(len(pts))])
    used = np.unique(tri)
    q = summarize_quality(pts[used], np.searchsorted(used, tri))
    print(quality_table(q, title="delvor info", extra=extra))
    return 0


def _groups(mm, tri_blocks) -> list[tuple[str, str]]:
    import numpy as np

    rows = []
    if mm.field_data:
        dims: dict[int, int] = {}
        for v in mm.field_data.values():
            v = np.asarray(v).reshape(-1)
            if len(v) >= 2:
                dims[int(v[1])] = dims.get(int(v[1]), 0) + 1
        desc = ", ".join(f"{n} of dim {d}" for d, n in sorted(dims.items()))
        rows.append(("named groups", f"{len(mm.field_data)} ({desc})" if desc else f"{len(mm.field_data)}"))
    if "face_id" in mm.cell_data and tri_blocks:
        ids = np.concatenate([np.asarray(mm.cell_data["face_id"][i]) for i, _ in tri_blocks])
        rows.append(("face ids", f"{len(np.unique(ids[ids >= 0]))} faces"))
    cell_tags = getattr(mm, "cell_tags", None)
    if cell_tags:
        rows.append(("MED families", f"{len(cell_tags)}"))
    if mm.cell_sets and not mm.field_data:  # meshio mirrors Gmsh's named groups as cell sets
        sets = [k for k in mm.cell_sets if not k.startswith("gmsh:")]
        if sets:
            rows.append(("element sets", f"{len(sets)}"))
    if getattr(mm, "point_sets", None):
        rows.append(("node sets", f"{len(mm.point_sets)}"))
    return rows


# --------------------------------------------------------------------------------------------------------


def _parser() -> argparse.ArgumentParser:
    from . import __version__

    p = _Parser(prog="delvor", description="Quality triangle meshes of the planar faces of CAD models.")
    p.add_argument("--version", action="version", version=f"delvor {__version__}")
    p.add_argument("--debug", action="store_true", help="show the traceback of an unexpected error")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True

    m = sub.add_parser("mesh", help="mesh a STEP / BREP file or a build123d / CadQuery script")
    m.add_argument("input", metavar="INPUT", help="a .step, .stp, .brep, .brp or .py file")
    m.add_argument("--size", "-s", type=_positive, required=True, help="target edge length")
    m.add_argument("--min-size", type=_positive, help="smallest edge length (default size / 20)")
    m.add_argument("--grading", type=_grading, help="largest ratio of neighbouring sizes (default 1.25)")
    m.add_argument(
        "--curvature",
        type=_curvature,
        default=_KEEP,
        help="degrees of arc per segment on curved edges (default 15; 'off')",
    )
    m.add_argument("--faces", type=_faces, default="planar", help="'planar' (default) or face ids: 0,3,5")
    m.add_argument(
        "-o",
        "--output",
        action="append",
        required=True,
        metavar="OUTPUT",
        help="output file, format by extension (.msh .vtu .inp .stl ...); repeat for several",
    )
    m.add_argument("--plot", metavar="PNG", help="also save a picture of the mesh")
    m.add_argument("--histogram", metavar="PNG", help="also save the quality histogram (gamma, angles)")
    m.add_argument("--msh-version", choices=["4.1", "2.2"], help="Gmsh file version (default 4.1)")
    m.add_argument(
        "--progress",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="progress bar over faces (default: when stderr is a terminal)",
    )
    m.add_argument(
        "--jobs",
        "-j",
        type=_jobs,
        default=1,
        metavar="N",
        help="mesh the faces in N threads (default 1; 0: one per CPU; little gain on many small faces); the mesh "
        "is the same",
    )
    m.add_argument(
        "--copies",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="a face that is a translated copy of another gets its mesh, moved (default); --no-copies meshes "
        "every face on its own",
    )
    m.add_argument("-q", "--quiet", action="store_true", help="print nothing on success")
    m.set_defaults(func=_cmd_mesh)

    d = sub.add_parser("demo", help="mesh a built-in bracket: demo.msh, demo.vtu, demo.png here")
    d.add_argument("--size", "-s", type=_positive, default=2.0, help="target edge length in mm (default 2)")
    d.add_argument("--no-plot", action="store_true", help="do not render demo.png")
    d.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None, help=argparse.SUPPRESS)
    d.set_defaults(func=_cmd_demo)

    c = sub.add_parser("compile", help="compile the kernels into numba's cache now, in N processes")
    c.add_argument(
        "--jobs",
        "-j",
        type=_jobs,
        default=0,
        metavar="N",
        help="processes, this one included (default 0: one per CPU)",
    )
    c.set_defaults(func=_cmd_compile)

    i = sub.add_parser("info", help="quality report of any mesh file meshio reads")
    i.add_argument("file", metavar="FILE")
    i.set_defaults(func=_cmd_info)
    return p


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``delvor`` command; returns the exit status."""
    from .errors import MeshError

    debug = "--debug" in (sys.argv[1:] if argv is None else argv)
    try:
        args = _parser().parse_args(argv)
        return int(args.func(args) or 0)
    except UserError as exc:
        print(f"delvor: error: {exc}", file=sys.stderr)
        return exc.code
    except MeshError as exc:
        print(f"delvor: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("delvor: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 1
    except Exception as exc:
        if debug:
            raise
        print(
            f"delvor: internal error: {type(exc).__name__}: {exc} (run with --debug for the traceback)",
            file=sys.stderr,
        )
        return 3


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
