"""Compile the kernels into numba's on-disk cache ahead of their first use, in several processes at once.

numba compiles a kernel when it is first called and keeps the result in its cache; from an empty cache
the 2D mesher's first call spends some 25 to 35 s compiling (on the benchmark machine), one kernel after
the other in one process, most of it numba's type inference. The kernels' argument types do not depend
on the input (the Python layer always passes the same array kinds), so the signatures that the mesher
compiles can be listed ahead (:data:`delvor._signatures.SIGNATURES`) and compiled without
meshing anything, spread over processes: each process compiles its share into the cache, from which the
calling process, and every later one, loads it. ``delvor compile`` (or :func:`compile_kernels`) does that
once after an installation; afterwards every first call of a process only loads its kernels.

The list is recorded from real calls (:func:`workloads`: the 2D mesher on small and large domains, every
kind of size, segment recovery, adaptive refinement, and CAD models when OCP is installed) by
``python -m delvor.precompile --record`` (:func:`record`): once with an empty cache, which times each
kernel's compilation (the times balance the processes' shares), and once more with that cache, which
gives the signatures called from Python. A test runs the same calls and compares, so the list cannot
drift from the code; a kernel that a call needs and the list misses would simply be compiled at that
call, as without this module. Signatures already in the cache are looked up in numba's index and not
compiled again, so with a complete cache :func:`compile_kernels` starts no process.
"""

from __future__ import annotations

import contextlib
import importlib
import importlib.util
import json
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from ._sweeps import usable_cpus

__all__ = ["CompileReport", "compile_kernels", "record", "usable_cpus", "workloads"]

_SRC_ROOT = str(Path(__file__).resolve().parent.parent)  # the folder that holds the delvor package


@dataclass
class CompileReport:
    """What :func:`compile_kernels` did: the kernels and signatures listed, how many of those signatures
    it compiled (the others were in the cache already), in how many processes, and the time."""

    kernels: int = 0
    signatures: int = 0
    compiled: int = 0
    processes: int = 0
    seconds: float = 0.0
    skipped: list[str] = field(default_factory=list)  # kernels of the CAD layer, when OCP is not installed
    notes: list[str] = field(default_factory=list)  # worker processes that failed (their share redone here)


def _type_namespace() -> dict:
    from numba.core import types

    ns = {k: v for k, v in vars(types).items() if not k.startswith("_")}
    ns["bool"] = types.boolean  # the repr of a boolean array's dtype
    return ns


def parse_signature(text: str, ns: dict | None = None) -> tuple:
    """A signature's argument types from their ``repr`` (as :func:`record` writes them)."""
    value = eval(text, {"__builtins__": {}}, ns or _type_namespace())  # the package's own list, no builtins
    return tuple(value)


def _dispatcher(key: str):
    module, name = key.split(":")
    return getattr(importlib.import_module(module), name)


def _compile_share(keys: list[str], signatures: dict, notes: list[str] | None = None) -> None:
    """Compile the listed signatures of ``keys``. With ``notes``, a signature that fails (one this numba
    cannot read or compile) is named there and left to its first call; without, the error is raised."""
    ns = _type_namespace()
    for key in keys:
        d = _dispatcher(key)
        for text in signatures[key]["signatures"]:
            try:
                d.compile(parse_signature(text, ns))
            except Exception as exc:
                if notes is None:
                    raise
                notes.append(f"{key}: not compiled ahead ({type(exc).__name__}: {exc}); it compiles at its first call")


def _parsed(text: str, ns: dict) -> tuple | None:
    try:
        return parse_signature(text, ns)
    except Exception:  # noqa: BLE001 - not a signature this numba reads: _compile_share says so
        return None


def _in_cache(dispatcher, sig: tuple | None) -> bool:
    """Whether numba's cache holds ``dispatcher`` compiled for ``sig`` (numba's own index lookup; False
    whenever that cannot be told, so the signature is compiled, or loaded, to be sure)."""
    if sig is None:
        return False
    try:
        cache = dispatcher._cache
        key = cache._index_key(sig, dispatcher.targetctx.codegen())
        return key in cache._cache_file._load_index()
    except Exception:  # noqa: BLE001 - numba's internals changed: not known
        return False


def _balance(keys: list[str], signatures: dict, n: int) -> list[list[str]]:
    """``n`` shares of about equal compilation time: the longest first, each to the least loaded share."""
    shares: list[list[str]] = [[] for _ in range(n)]
    load = [0.0] * n
    for key in sorted(keys, key=lambda k: -signatures[k]["seconds"]):
        i = load.index(min(load))
        shares[i].append(key)
        load[i] += signatures[key]["seconds"]
    return [s for s in shares if s]


def _python(code: str) -> list[str]:
    """The command that runs ``code`` in this interpreter, with this delvor first on the path."""
    return [sys.executable, "-c", f"import sys; sys.path.insert(0, {_SRC_ROOT!r}); {code}"]


def compile_kernels(jobs: int = 0) -> CompileReport:
    """Compile into numba's cache every kernel signature the mesher uses that the cache lacks, in ``jobs``
    processes (this one included; 0: one per usable CPU).

    Each kernel is compiled in one process only; the others' kernels reach this process, like every
    later one, through the cache at their first call. With the cache complete nothing is compiled or
    loaded, and no process is started. A worker that fails (it cannot start, or numba cannot write the
    cache) has its share compiled here instead, and is named in ``notes``. Kernels of the CAD layer are
    skipped when OCP is not installed. With numba's JIT disabled (``NUMBA_DISABLE_JIT=1``) nothing is
    compiled.
    """
    import numba

    from ._signatures import SIGNATURES

    t0 = time.perf_counter()
    report = CompileReport()
    if numba.config.DISABLE_JIT:
        report.notes.append("numba's JIT is disabled: nothing to compile")
        return report
    cad = importlib.util.find_spec("OCP") is not None
    ns = _type_namespace()
    todo = {}
    for key, entry in SIGNATURES.items():
        if not cad and key.startswith("delvor.cad."):
            report.skipped.append(key)
            continue
        d = _dispatcher(key)  # imports the module here first: the cache check, the exact predicates' C functions
        report.kernels += 1
        report.signatures += len(entry["signatures"])
        missing = [t for t in entry["signatures"] if not _in_cache(d, _parsed(t, ns))]
        if missing:
            todo[key] = dict(entry, signatures=missing)
    report.compiled = sum(len(e["signatures"]) for e in todo.values())
    n = usable_cpus() if jobs <= 0 else int(jobs)
    shares = _balance(list(todo), todo, max(1, min(n, len(todo))))
    report.processes = len(shares)
    env = dict(os.environ)
    if numba.config.CACHE_DIR:
        env["NUMBA_CACHE_DIR"] = str(numba.config.CACHE_DIR)
    with contextlib.ExitStack() as stack:
        workers = []
        for share in shares[1:]:
            # a worker compiles every listed signature of its kernels
            cmd = [*_python("from delvor.precompile import _worker; _worker()"), *share]
            err = stack.enter_context(tempfile.TemporaryFile("w+"))  # a file, not a pipe: never fills up
            try:
                proc = subprocess.Popen(cmd, env=env, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=err)
            except OSError as exc:
                report.notes.append(f"a worker process could not start ({exc}); its share was compiled here")
                proc = None
            workers.append((proc, share, err))
            if proc is not None:
                stack.callback(_stop, proc)  # should this process fail or be interrupted
        if shares:
            _compile_share(shares[0], todo, report.notes)
        for proc, share, err in workers:
            if proc is not None:
                if proc.wait() == 0:
                    continue
                err.seek(0)
                last = (err.read().strip().splitlines() or [f"exit status {proc.returncode}"])[-1]
                report.notes.append(f"a worker process failed ({last}); its share was compiled here")
            _compile_share(share, todo, report.notes)
    report.seconds = time.perf_counter() - t0
    return report


def _stop(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        proc.kill()
        proc.wait()


def _worker() -> None:
    from ._signatures import SIGNATURES

    _compile_share(sys.argv[1:], SIGNATURES)


# ---------------------------------------------------------------------------------------------------------
# recording the list
# ---------------------------------------------------------------------------------------------------------


def workloads(cad: bool = True) -> None:
    """Real calls that use every kernel the list holds: what :func:`record` records and the test checks.

    With ``cad`` and OCP installed, a CAD model is meshed too (a box with a round hole, and a face with
    a B-spline boundary).
    """
    import numpy as np

    import delvor

    square = [[(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]]
    a = np.linspace(0.0, 2.0 * np.pi, 200, endpoint=False)
    disc = [np.column_stack([np.cos(a), np.sin(a)]), 0.3 * np.column_stack([np.cos(a[::-4]), np.sin(a[::-4])])]
    # a notch whose boundary triangulation misses the segments to its tip: segment recovery
    notch = [[(0.0, 0.0), (4.0, 0.0), (4.0, 1.0), (2.0, 0.05), (0.0, 1.0)]]
    delvor.triangulate(square, 0.1)  # at most 64 segments: the pairwise checks
    delvor.triangulate(disc, 0.1)  # larger: the grid and hash checks
    delvor.triangulate(disc, None)  # the spacing from the boundary (eq. 6)
    delvor.triangulate(disc, lambda x, y: 0.05 + 0.1 * np.abs(x))  # a size field
    delvor.triangulate(notch, 0.25)
    # over 60,000 nodes on two threads: the halves joined along a chord (delvor._split), then the sweeps
    # by coloured blocks
    side = np.linspace(0.0, 1.0, 250, endpoint=False)
    zero, one = np.zeros_like(side), np.ones_like(side)
    fine_square = [np.concatenate([np.c_[side, zero], np.c_[one, side], np.c_[1.0 - side, one], np.c_[zero, 1.0 - side]])]
    delvor.triangulate(fine_square, 0.004, threads=2)
    m = delvor.triangulate(square, 0.2)
    m.quality()
    delvor.refine(m, lambda x, y: 0.05 + 0.1 * x)
    delvor.refine(m, np.full(len(m.points), 0.1))
    if cad and importlib.util.find_spec("OCP") is not None:
        for shape in _cad_shapes():
            delvor.refine(delvor.mesh(shape, 1.0), lambda x, y, z: 0.5 + 0.05 * x)


def _cad_shapes() -> list:
    """Two OCP shapes (OCP only, so the same in every CAD environment): a box with a round hole, and a
    face bounded by a B-spline and a line."""
    from OCP.BRepAlgoAPI import BRepAlgoAPI_Cut
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeEdge, BRepBuilderAPI_MakeFace, BRepBuilderAPI_MakeWire
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox, BRepPrimAPI_MakeCylinder
    from OCP.GeomAPI import GeomAPI_PointsToBSpline
    from OCP.gp import gp_Ax2, gp_Dir, gp_Pnt

    try:  # OCP 7
        from OCP.TColgp import TColgp_Array1OfPnt as Array1OfPnt
    except ImportError:  # OCP 8 names the collections by their templates
        from OCP.collections import Array1_gp_Pnt as Array1OfPnt

    box = BRepPrimAPI_MakeBox(10.0, 8.0, 4.0).Shape()
    hole = BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(5.0, 4.0, 0.0), gp_Dir(0.0, 0.0, 1.0)), 2.0, 4.0).Shape()
    part = BRepAlgoAPI_Cut(box, hole).Shape()
    pts = Array1OfPnt(1, 5)
    for i, (x, y) in enumerate([(0, 0), (3, 2), (6, 1), (9, 3), (12, 0)], start=1):
        pts.SetValue(i, gp_Pnt(float(x), float(y), 0.0))
    spline = BRepBuilderAPI_MakeEdge(GeomAPI_PointsToBSpline(pts).Curve()).Edge()
    line = BRepBuilderAPI_MakeEdge(gp_Pnt(12.0, 0.0, 0.0), gp_Pnt(0.0, 0.0, 0.0)).Edge()
    face = BRepBuilderAPI_MakeFace(BRepBuilderAPI_MakeWire(spline, line).Wire()).Face()
    return [part, face]


def _key(dispatcher) -> str:
    """A kernel's name in the list: ``module:function``."""
    return f"{dispatcher.py_func.__module__}:{dispatcher.py_func.__qualname__}"


def _entry_points() -> dict:
    """Every kernel with a Python entry point in the imported delvor modules, with its compiled signatures."""
    from ._diagnostics import delvor_dispatchers
    from .kernel._jit import CompiledOnly

    return {_key(d): sorted(repr(s) for s in d.signatures) for _, _, d in delvor_dispatchers()
            if not isinstance(d, CompiledOnly)}


def _compile_times() -> dict[str, float]:
    """Run :func:`workloads` and time every kernel's compilation (its callees' included)."""
    from numba.core import event

    times: dict[str, float] = {}
    stack: list[list] = []

    class _Timer(event.Listener):
        def on_start(self, ev):
            stack.append([_key(ev.data["dispatcher"]), time.perf_counter()])

        def on_end(self, ev):
            key, start = stack.pop()
            times[key] = times.get(key, 0.0) + time.perf_counter() - start

    event.register("numba:compile", _Timer())
    workloads()
    return times


def _write(path: Path, found: dict, times: dict) -> None:
    ns = _type_namespace()
    for key, sigs in found.items():
        for text in sigs:
            if repr(parse_signature(text, ns)) != text:
                raise RuntimeError(f"{key}: the signature {text} does not read back")
    lines = [
        '"""The kernel signatures that the mesher calls from Python, with their compilation time (callees',
        "included) from an empty cache.",
        "",
        "Written by ``python -m delvor.precompile --record`` (do not edit by hand); read by",
        ":func:`delvor.precompile.compile_kernels`, checked against the calls by ``tests/test_precompile.py``.",
        '"""',
        "",
        "SIGNATURES = {",
    ]
    for key in sorted(found):
        lines.append(f"    {key!r}: {{")
        lines.append(f"        'seconds': {times.get(key, 0.0):.2f},")
        lines.append("        'signatures': [")
        lines += [f"            {s!r}," for s in found[key]]
        lines.append("        ],")
        lines.append("    },")
    lines.append("}")
    path.write_text("\n".join(lines) + "\n")


_STEP = "import json; from delvor import precompile as p; json.dump(p.{}, open(sys.argv[1], 'w'))"


def record(path: Path) -> dict:
    """Write the list to ``path`` (returned): :func:`workloads` run in a process with an empty numba cache,
    which times each kernel's compilation, then in a second one with that cache, whose kernels called
    from Python hold exactly the signatures the calls ask for (in the first, a kernel that other kernels
    also call holds the signatures it was compiled for as their callee)."""
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, NUMBA_CACHE_DIR=str(Path(tmp) / "numba"))
        out = Path(tmp) / "out.json"

        def run(step: str):
            subprocess.run([*_python(_STEP.format(step)), str(out)], env=env, check=True)
            return json.loads(out.read_text())

        times = run("_compile_times()")  # the cache empty
        found = run("_entry_points_after_workloads()")  # the cache the first run filled
    _write(path, found, times)
    return found


def _entry_points_after_workloads() -> dict:
    workloads()
    return _entry_points()


def main(argv: list[str] | None = None) -> int:
    """``python -m delvor.precompile --record``: rewrite the list (see :func:`record`)."""
    argv = sys.argv[1:] if argv is None else argv
    if argv != ["--record"]:
        print("usage: python -m delvor.precompile --record", file=sys.stderr)
        return 2
    target = Path(__file__).with_name("_signatures.py")
    found = record(target)
    print(f"{target}: {len(found)} kernels, {sum(map(len, found.values()))} signatures")
    return 0


if __name__ == "__main__":
    sys.exit(main())
