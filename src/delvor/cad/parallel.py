"""Meshing across cores and machines: the faces of one model, or many variants of a parametric model.

Two levels, both through any :class:`concurrent.futures.Executor` (a ``ProcessPoolExecutor`` on one
machine, ``dask.distributed.Client.get_executor()`` on a cluster, or None for a serial run):

- :func:`run_faces` meshes the planar faces of one model for :func:`delvor.mesh`. The shared edges are
  sampled once in the calling process; each face then goes out as a :class:`FaceTask` of plain data (its
  loops in its own plane frame, the sizes at its boundary nodes, its size-field parameters, the kernel
  options), never an OCP shape. A worker builds the face's size field, runs :func:`delvor.triangulate` and
  returns the arrays of the :class:`delvor.Mesh2D`. The serial run calls the same function in process (the
  larger faces on a thread beside the calling one), so the meshes are the same bit for bit; a face that is a
  translated copy of another gets that face's mesh, moved (:mod:`delvor.cad.copies`), either way. The
  results come back in the order of the tasks, whatever order the workers finish in; a
  :class:`delvor.MeshError` raised in a worker comes back as the same subclass with the same message (which
  names the face).
- :func:`mesh_many` meshes many variants of a model: each task builds the CAD object from its parameters,
  meshes it and writes or returns the result on the worker, so shapes never cross processes.
"""

from __future__ import annotations

import concurrent.futures as cf
import math
import os
import time
import traceback
import warnings
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from .. import _split, errors
from .._sweeps import usable_cpus
from ..errors import (
    CADError,
    DuplicateNodes,
    InvalidFace,
    InvalidGeometry,
    InvalidInput,
    KernelFailure,
    MeshError,
    SelfIntersection,
    TooManyPoints,
)
from ..triangulate import triangulate
from ._field import face_size

__all__ = [
    "FaceTask",
    "MeshResult",
    "mesh_face_task",
    "run_faces",
    "mesh_many",
    "check_executor",
    "check_progress",
]

# a face task's cost in estimated nodes: its interior plus a fixed part for the size field's background grid
_TASK_OVERHEAD = 400.0
# the face tasks of one model go out in about this many batches (the largest faces alone, first)
_BATCHES = 64
# without an executor, faces of this many expected nodes (:func:`_work`) or more may go to threads beside the
# calling one (:func:`_here_and_beside`); from the second figure on (where delvor.triangulate refines a domain
# in pieces on several threads by itself) a face is meshed in the calling thread
_SIDE_MIN_COST = 1200.0
_SIDE_MAX_COST = float(_split.MIN_NODES)


# ---------------------------------------------------------------------------------------------------------
# the faces of one model
# ---------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class FaceTask:
    """Everything a worker needs to mesh one planar face: plain numbers and arrays only.

    ``loops``: the boundary nodes of each loop in the face's plane frame (outer loop first), ``(n, 2)``
    float64 each; ``boundary_size``: the size at each of those nodes (all loops concatenated); the size field
    is :func:`delvor.cad._field.face_size` of them. ``where``: the face's centre (x, y, z), for messages
    (formatted only when one is written).
    """

    index: int
    loops: tuple
    boundary_size: np.ndarray
    h_face: float
    alpha: float
    h_min: float
    kernel_options: dict
    where: tuple
    cost: float = 0.0


def _label(task: FaceTask) -> str:
    from .faces import where

    return f"face {task.index} at {where(task.where)}"


def mesh_face_task(task: FaceTask) -> dict:
    """Mesh one face (in this process): the :class:`delvor.Mesh2D` fields as a dict of arrays.

    The first ``sum(len(loop))`` points are the given boundary nodes, in order. Raises the
    :class:`delvor.MeshError` subclass of the failure, its message naming the face.
    """
    t0 = time.perf_counter()
    loops = [np.asarray(lp, dtype=np.float64) for lp in task.loops]
    xy = np.concatenate(loops)
    size = face_size(xy, task.boundary_size, task.h_face, task.alpha, task.h_min)
    try:
        m = triangulate(loops, size, **task.kernel_options)
    except (SelfIntersection, DuplicateNodes) as exc:
        raise InvalidFace(f"{_label(task)}: its wires intersect themselves or each other ({exc})") from exc
    except (InvalidGeometry, InvalidInput) as exc:
        raise InvalidFace(f"{_label(task)}: unusable boundary ({exc})") from exc
    except (TooManyPoints, KernelFailure) as exc:
        raise type(exc)(f"{_label(task)}: {exc}") from exc
    except MeshError as exc:  # pragma: no cover - any other kernel error, with the face named
        raise CADError(f"{_label(task)}: {exc}") from exc
    # the boundary nodes come back unmoved, to the bit (NaN fails the test)
    if m.n_boundary_nodes != len(xy) or not (m.points[: len(xy)] == xy).all():
        raise KernelFailure(
            f"{_label(task)}: the 2D mesher changed the boundary nodes ({len(xy)} given, {m.n_boundary_nodes} "
            "returned); the face would not conform to its neighbours"
        )
    info = dict(m.info)
    info["task_time"] = time.perf_counter() - t0
    return dict(
        points=np.asarray(m.points),
        triangles=np.asarray(m.triangles),
        neighbors=np.asarray(m.neighbors),
        boundary=np.asarray(m.boundary),
        boundary_loop=np.asarray(m.boundary_loop),
        n_boundary_nodes=int(m.n_boundary_nodes),
        node_size=np.asarray(m.node_size),
        info=info,
    )


class _RemoteTraceback(Exception):
    """The traceback of an error raised in a worker (set as the ``__cause__`` of the error re-raised here)."""

    def __init__(self, text: str) -> None:
        super().__init__(text)
        self.text = text

    def __str__(self) -> str:
        return self.text


def _mesh_batch(tasks: list[FaceTask]) -> list[tuple]:
    """Worker side: mesh a batch of faces; a MeshError becomes an ``("error", class name, message,
    traceback)`` record (delvor's errors are recreated from plain strings on the other side)."""
    out = []
    for task in tasks:
        try:
            out.append(("ok", mesh_face_task(task)))
        except MeshError as exc:
            out.append(("error", type(exc).__name__, str(exc), traceback.format_exc()))
    return out


def _error_from(record: tuple) -> MeshError:
    _, name, message, text = record
    cls = getattr(errors, name, None)
    if not (isinstance(cls, type) and issubclass(cls, MeshError)):
        cls = MeshError
    exc = cls(message)
    exc.__cause__ = _RemoteTraceback(text)
    return exc


def _to_mesh2d(arrays: dict):
    from ..mesh2d import Mesh2D

    return Mesh2D(**arrays)


def check_executor(executor) -> None:
    if executor is not None and not callable(getattr(executor, "submit", None)):
        raise InvalidInput(
            f"executor must be a concurrent.futures.Executor (something with submit), got "
            f"{type(executor).__name__}"
        )


def check_progress(progress) -> None:
    if progress is not None and not callable(progress):
        raise InvalidInput(
            f"progress must be a callable progress(done, total), got {type(progress).__name__}"
        )


def run_faces(
    tasks: list[FaceTask],
    executor=None,
    progress: Callable[[int, int], Any] | None = None,
    total: int | None = None,
    done: int = 0,
    copies: bool = True,
) -> Iterator[tuple]:
    """Mesh the faces of ``tasks``; yield ``(Mesh2D, None)`` or ``(None, MeshError)`` for each task, in the
    order of ``tasks``.

    With ``copies``, a face that is a translated copy of an earlier one
    (:func:`delvor.cad.copies.find_copies`) gets that face's mesh, moved (or is meshed on its own, in this
    process, when the move fails its check or the earlier face failed). When ``executor`` is None the other
    faces are meshed in this process, the larger ones on threads beside this one (:func:`_here_and_beside`);
    with an executor every one is submitted at once, in batches, largest faces first; the results are still
    yielded in task order. Closing the generator early (the caller
    raising on a face's error) cancels the batches not yet started. ``progress(done, total)`` is called in
    this thread: once at the start with ``done`` faces already accounted for, then as faces finish.
    """
    from .copies import doubled_areas, find_copies, translated

    total = len(tasks) + done if total is None else total
    count = [done]

    def advance(n: int) -> None:
        count[0] += n
        if progress is not None:
            progress(count[0], total)

    if progress is not None:
        progress(done, total)
    source = find_copies(tasks) if copies else [-1] * len(tasks)
    own = [k for k in range(len(tasks)) if source[k] < 0]
    wanted = {s for s in source if s >= 0}
    results = _run_tasks([tasks[k] for k in own], executor, advance)
    kept: dict[int, tuple] = {}  # the results that copies are made from
    areas: dict[int, np.ndarray] = {}  # their triangles' doubled areas, for the copies' check
    try:
        for k, task in enumerate(tasks):
            s = source[k]
            if s < 0:
                out = next(results)
                if k in wanted:
                    kept[k] = out
            else:
                t0 = time.perf_counter()
                m, exc = kept[s]
                copy = None
                if exc is None:
                    if s not in areas:
                        areas[s] = doubled_areas(m.points, m.triangles)
                    copy = translated(m, tasks[s], task, areas[s])
                if copy is None:
                    out = _meshed_here(task)
                else:
                    copy.info["task_time"] = time.perf_counter() - t0
                    out = (copy, None)
                advance(1)
            yield out
    finally:
        results.close()


def _meshed_here(task: FaceTask) -> tuple:
    try:
        return _to_mesh2d(mesh_face_task(task)), None
    except MeshError as exc:
        return None, exc


def _run_tasks(tasks: list[FaceTask], executor, advance: Callable[[int], None]) -> Iterator[tuple]:
    """:func:`run_faces` without the copies: each task meshed (here, or through ``executor``), the results
    in task order, ``advance(n)`` called as ``n`` more faces finish."""
    if executor is None:
        yield from _here_and_beside(tasks, advance)
        return

    batches = _batches(tasks)
    slot: list[tuple[int, int]] = [(-1, -1)] * len(tasks)  # task -> (batch, position in it)
    for b, batch in enumerate(batches):
        for pos, k in enumerate(batch):
            slot[k] = (b, pos)
    futures = [executor.submit(_mesh_batch, [tasks[k] for k in batch]) for batch in batches]
    index_of = {fut: b for b, fut in enumerate(futures)}
    reported = [False] * len(futures)

    def report(finished) -> None:
        for fut in finished:
            b = index_of[fut]
            if not reported[b]:
                reported[b] = True
                advance(len(batches[b]))

    results: dict[int, list] = {}
    left = [len(batch) for batch in batches]  # results of each batch not yet yielded
    try:
        for k in range(len(tasks)):
            b, pos = slot[k]
            fut = futures[b]
            while not fut.done():
                pending = [f for i, f in enumerate(futures) if not reported[i]]
                finished, _ = cf.wait(pending, return_when=cf.FIRST_COMPLETED)
                report(finished)
            report([fut])
            if b not in results:
                results[b] = fut.result()
            record = results[b][pos]
            left[b] -= 1
            if not left[b]:
                del results[b]
            if record[0] == "ok":
                yield _to_mesh2d(record[1]), None
            else:
                yield None, _error_from(record)
    finally:
        for fut in futures:
            fut.cancel()


def thread_count(kernel_options: dict) -> int:
    """The threads one model's meshing may use without an executor: the kernel options' ``threads``, or one
    per usable CPU (one for a value that is not a count: the kernel names it when it meets it)."""
    threads = kernel_options.get("threads")
    try:
        n = int(threads or 0)
    except (TypeError, ValueError, OverflowError):
        return 1
    return n if n > 0 else usable_cpus()


def _work(task: FaceTask) -> float:
    """A face's expected node count for :func:`_here_and_beside`: its cost (boundary nodes and an equilateral
    mesh at the face's size), or four nodes per boundary node when more (a finely sampled boundary grades
    the interior down with it: 8,000 nodes for 1,875 boundary nodes on the router spindle mount's largest
    face, estimated at 2,079 by its size)."""
    return max(task.cost, 4.0 * sum(len(lp) for lp in task.loops))


def _here_and_beside(tasks: list[FaceTask], advance: Callable[[int], None]) -> Iterator[tuple]:
    """:func:`_run_tasks` without an executor: the faces meshed in this thread, in task order, the larger
    ones on threads beside it.

    A face of ``_SIDE_MIN_COST`` expected nodes or more spends nearly all its time in kernels, which release
    the GIL. Such faces are handed, largest first, to ``n - 1`` threads (``n``: the usable CPUs, or the
    kernel options' ``threads``); this thread meshes the others and returns each result as it comes (the
    caller's glue runs meanwhile too). When a larger face's turn comes and a thread beside has it, this
    thread meshes the smaller faces after it meanwhile; with none left, the larger faces no thread has
    started (that one first, then the smallest). The threads beside take no small face: the Python
    between a small face's kernel calls holds the GIL, and two of them would mostly wait for each other.
    Each face's mesh is the one it gets alone (it does not depend on what runs beside it), so the results
    are a serial run's, bit for bit. A result's ``info["task_time"]`` is the time this thread spent on the
    face: meshing it, or waiting for it (``info["side_by_side"]``: it was meshed beside)."""
    n_threads = thread_count(tasks[0].kernel_options) if tasks else 1
    work = [_work(t) for t in tasks]
    big = [k for k in range(len(tasks)) if _SIDE_MIN_COST <= work[k] < _SIDE_MAX_COST]
    if n_threads < 2 or not big:
        for task in tasks:
            out = _meshed_here(task)
            advance(1)
            yield out
        return
    big.sort(key=lambda k: -work[k])
    pool = cf.ThreadPoolExecutor(min(n_threads - 1, len(big)))
    try:
        futures = {k: pool.submit(_meshed_here, tasks[k]) for k in big}
        small = iter([k for k in range(len(tasks)) if k not in futures])  # this thread's own, in task order
        done: dict[int, tuple] = {}  # results made here ahead of their turn
        for k, task in enumerate(tasks):
            if k in done:
                out = done.pop(k)
            elif k not in futures:
                out = _meshed_here(task)
            else:
                out = _wait_or_mesh(k, tasks, futures, small, done)
            advance(1)
            yield out
    finally:  # an interrupt, an unexpected error or the caller stopping: the faces not started are not meshed
        pool.shutdown(wait=True, cancel_futures=True)


def _wait_or_mesh(k: int, tasks: list[FaceTask], futures: dict, small: Iterator[int], done: dict) -> tuple:
    """The result of the larger face ``k`` of :func:`_here_and_beside`: while a thread beside has it, this
    thread meshes the smaller faces after it (into ``done``); with none left, face ``k`` itself if no
    thread has started it, then the other larger faces not started, the smallest first; then it waits."""
    fut = futures.pop(k)
    while not fut.done():
        j = next((j for j in small if j > k), None)  # (the smaller faces before k are done: in task order)
        if j is not None:
            done[j] = _meshed_here(tasks[j])
            continue
        if fut.cancel():
            return _meshed_here(tasks[k])
        # the smallest first (the dict holds them largest first)
        j = next((j for j in reversed(list(futures)) if futures[j].cancel()), None)
        if j is None:
            break
        del futures[j]
        done[j] = _meshed_here(tasks[j])
    t0 = time.perf_counter()
    out = fut.result()
    if out[0] is not None:
        out[0].info["task_time"] = time.perf_counter() - t0
        out[0].info["side_by_side"] = True
    return out


def _batches(tasks: list[FaceTask]) -> list[list[int]]:
    """Group task indices into batches of similar cost, the costliest first (a large face goes alone)."""
    order = sorted(range(len(tasks)), key=lambda k: -tasks[k].cost)
    target = sum(t.cost + _TASK_OVERHEAD for t in tasks) / _BATCHES
    batches: list[list[int]] = []
    current: list[int] = []
    acc = 0.0
    for k in order:
        current.append(k)
        acc += tasks[k].cost + _TASK_OVERHEAD
        if acc >= target:
            batches.append(current)
            current, acc = [], 0.0
    if current:
        batches.append(current)
    return batches


# ---------------------------------------------------------------------------------------------------------
# many variants of a model
# ---------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class MeshResult:
    """The outcome of one variant of :func:`mesh_many`.

    ``mesh`` is the :class:`delvor.SurfaceMesh` (its arrays, Mesh2Ds, frames and info; ``faces`` and
    ``cad_edges`` are empty, the CAD objects stay on the worker), or None when the mesh was written to
    ``path`` or the variant failed. On failure ``error`` is ``"ErrorType: message"``, ``error_type`` the
    exception's class name and ``traceback`` its traceback text; the counts are 0 and the qualities NaN.
    """

    index: int
    parameters: Any
    mesh: Any = None
    path: str | None = None
    n_points: int = 0
    n_triangles: int = 0
    gamma_mean: float = math.nan
    min_angle: float = math.nan
    time: float = 0.0
    error: str | None = None
    error_type: str | None = None
    traceback: str | None = field(default=None, repr=False)

    @property
    def ok(self) -> bool:
        return self.error is None

    @property
    def summary(self) -> dict:
        """``triangles``, ``points``, ``gamma_mean``, ``min_angle``, ``time``, ``path`` and ``error``."""
        return dict(
            triangles=self.n_triangles,
            points=self.n_points,
            gamma_mean=self.gamma_mean,
            min_angle=self.min_angle,
            time=self.time,
            path=self.path,
            error=self.error,
        )


def _call_build(build, parameters):
    if isinstance(parameters, dict):
        return build(**parameters)
    if isinstance(parameters, tuple):
        return build(*parameters)
    return build(parameters)


def _file_name(pattern, index: int, parameters) -> str:
    values = dict(parameters) if isinstance(parameters, dict) else {}
    values["i"] = index
    try:
        return os.fspath(pattern).format_map(values)
    except (KeyError, IndexError, ValueError) as exc:
        raise InvalidInput(
            f"write={pattern!r}: cannot fill it in for variant {index} ({type(exc).__name__}: {exc}); use "
            "{i} for the variant's index and {name} for a parameter of a dict parameter set"
        ) from None


def _variant(build, index: int, parameters, size, options: dict, write) -> MeshResult:
    """Worker side: build, mesh, measure and write or return one variant; any exception is captured."""
    from .assemble import mesh

    t0 = time.perf_counter()
    try:
        shape = _call_build(build, parameters)
        sm = mesh(shape, size, **options)
        q = sm.quality()
        path = None
        if write is not None:
            path = os.path.abspath(_file_name(write, index, parameters))
            sm.write(path)
            out = None
        else:
            out = replace(sm, faces={}, cad_edges={})
        return MeshResult(
            index=index,
            parameters=parameters,
            mesh=out,
            path=path,
            n_points=sm.n_points,
            n_triangles=sm.n_triangles,
            gamma_mean=float(q.gamma_mean),
            min_angle=float(q.min_angle),
            time=time.perf_counter() - t0,
        )
    except Exception as exc:  # noqa: BLE001 - one failing variant is reported, not raised
        return _failed(index, parameters, exc, time.perf_counter() - t0, traceback.format_exc())


def _failed(index: int, parameters, exc: BaseException, elapsed: float, text: str | None) -> MeshResult:
    return MeshResult(
        index=index,
        parameters=parameters,
        time=elapsed,
        error=f"{type(exc).__name__}: {exc}",
        error_type=type(exc).__name__,
        traceback=text,
    )


def _warn_if_forking(executor) -> None:
    """Warn about a process pool that forks: a forked worker hangs in its first boolean operation when this
    process has already run one (OCCT's thread pool does not survive the fork)."""
    if not isinstance(executor, cf.ProcessPoolExecutor):
        return
    ctx = getattr(executor, "_mp_context", None)
    method = ctx.get_start_method() if ctx is not None else None
    if method == "fork":
        warnings.warn(
            "mesh_many: this ProcessPoolExecutor forks its workers; a build function that runs OCCT boolean "
            "operations can hang in a forked worker once this process has run one. Create the pool with "
            "mp_context=multiprocessing.get_context('forkserver') (or 'spawn').",
            RuntimeWarning,
            stacklevel=3,
        )


def mesh_many(
    build: Callable,
    parameters: Iterable,
    size,
    executor=None,
    *,
    write=None,
    progress: Callable[[int, int], Any] | None = None,
    **mesh_options,
) -> list[MeshResult]:
    """Mesh many variants of a parametric CAD model, one task per parameter set.

    Parameters
    ----------
    build
        A function making a CAD object (anything :func:`delvor.mesh` accepts) from one parameter set:
        ``build(**p)`` for a dict, ``build(*p)`` for a tuple, ``build(p)`` for anything else. With an
        executor it must be picklable (a module-level function; dask also takes closures).
    parameters
        The parameter sets, one per variant.
    size, **mesh_options
        Passed to :func:`delvor.mesh` for every variant (each variant is meshed serially on its worker).
    executor
        A :class:`concurrent.futures.Executor`, or None to run the variants one after the other here. A
        ``ProcessPoolExecutor`` should start its workers with ``forkserver`` or ``spawn``
        (``mp_context=multiprocessing.get_context("forkserver")``): OCCT's boolean operations can hang in a
        forked worker once the parent process has run one (a RuntimeWarning says so). With numba's cache
        empty, each worker process compiles the kernels itself: ``delvor compile`` (or
        :func:`delvor.precompile.compile_kernels`) beforehand fills the cache for all of them at once.
    write
        A file name pattern, e.g. ``"pattern_{i}.msh"`` (``{i}``: the variant's index; ``{name}``: a
        parameter of a dict parameter set): each worker writes its mesh there (a relative name is taken
        from the worker's working folder) and returns only the summary and the absolute path.
    progress
        ``progress(done, total)``, called here as variants finish.

    Returns
    -------
    list of MeshResult
        In the order of ``parameters``. A variant that fails (in ``build``, in meshing, in writing, or its
        task lost by the executor) has its error in ``error`` and does not stop the others.
    """
    check_executor(executor)
    check_progress(progress)
    _warn_if_forking(executor)
    if "executor" in mesh_options or "progress" in mesh_options:
        raise InvalidInput(
            "mesh_many meshes each variant serially on its worker: no executor / progress in its mesh options"
        )
    params = list(parameters)
    total = len(params)
    if progress is not None:
        progress(0, total)
    if executor is None:
        out = []
        for i, p in enumerate(params):
            out.append(_variant(build, i, p, size, mesh_options, write))
            if progress is not None:
                progress(i + 1, total)
        return out

    submitted: list = []
    for i, p in enumerate(params):
        try:
            submitted.append(executor.submit(_variant, build, i, p, size, mesh_options, write))
        except Exception as exc:  # noqa: BLE001 - e.g. the build function cannot be sent
            submitted.append(_failed(i, p, exc, 0.0, traceback.format_exc()))
    futures = {f: i for i, f in enumerate(submitted) if not isinstance(f, MeshResult)}
    results: list[MeshResult | None] = [f if isinstance(f, MeshResult) else None for f in submitted]
    done = total - len(futures)
    if progress is not None and done:
        progress(done, total)
    for fut in cf.as_completed(futures):
        i = futures[fut]
        try:
            r = fut.result()
        except Exception as exc:  # noqa: BLE001 - a task lost or unpicklable: reported for its variant
            r = _failed(i, params[i], exc, 0.0, "".join(traceback.format_exception(exc)))
        else:
            if r.mesh is not None:  # the arrays read-only again after the trip
                fm = {f: replace(m) for f, m in r.mesh.face_meshes.items()}
                r = replace(r, mesh=replace(r.mesh, face_meshes=fm))
        results[i] = r
        done += 1
        if progress is not None:
            progress(done, total)
    return results  # type: ignore[return-value]
