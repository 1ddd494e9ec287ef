"""Meshing across processes (and threads): delvor.mesh(executor=...) gives the serial mesh bit for bit, errors and progress
come back from the workers, delvor.mesh_many meshes variants on the workers, and a size far too small fails
at once."""

from __future__ import annotations

import multiprocessing
import time
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
import pytest

pytest.importorskip("build123d")

import delvor  # noqa: E402

ARRAYS = ("points", "triangles", "face_ids", "edges", "edge_ids", "node_size")


def plate(width=30.0, height=20.0, thickness=4.0, hole=3.0):
    """A plate with two round holes and a slot (6 planar faces around the slot's straight sides too)."""
    from build123d import Box, Cylinder, Pos, SlotCenterToCenter, extrude

    part = Box(width, height, thickness)
    part -= Pos(-width / 4, 0, 0) * Cylinder(hole, thickness)
    part -= Pos(width / 4, height / 4, 0) * Cylinder(hole / 2, thickness)
    part -= Pos(width / 4, -height / 5, -thickness / 2) * extrude(
        SlotCenterToCenter(width / 6, hole), thickness
    )
    return part


@pytest.fixture(scope="module")
def part():
    return plate()


@pytest.fixture(scope="module")
def pool():
    # forkserver, not fork: OCCT's boolean operations hang in a child forked after the parent ran one
    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("forkserver")) as ex:
        yield ex


def assert_same(a, b):
    for name in ARRAYS:
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype and x.shape == y.shape and np.array_equal(x, y), name
    assert list(a.face_meshes) == list(b.face_meshes)
    for f, m in a.face_meshes.items():
        assert np.array_equal(m.points, b.face_meshes[f].points)
        assert np.array_equal(m.triangles, b.face_meshes[f].triangles)
        assert np.array_equal(a.face_nodes[f], b.face_nodes[f])
    assert a.skipped_faces == b.skipped_faces


def n_planar(part) -> int:
    from delvor.cad import occ, to_shape

    maps = occ.ShapeMaps(to_shape(part)[0])
    return sum(occ.surface_type(f) == "plane" for f in maps.faces)


def test_process_pool_gives_the_serial_mesh(part, pool):
    serial = delvor.mesh(part, 1.0)
    parallel = delvor.mesh(part, 1.0, executor=pool)
    assert_same(serial, parallel)
    parallel.check(watertight=False)
    assert parallel.info["executor"] == "ProcessPoolExecutor" and serial.info["executor"] is None
    assert len(serial.face_meshes) == n_planar(part) and serial.n_triangles > 500


def test_thread_pool_gives_the_serial_mesh(part):
    """Threads (what ``delvor mesh --jobs`` uses): the kernels release the GIL, the tasks share nothing."""
    serial = delvor.mesh(part, 0.5)
    with ThreadPoolExecutor(3) as threads:
        parallel = delvor.mesh(part, 0.5, executor=threads)
    assert_same(serial, parallel)
    assert parallel.info["executor"] == "ThreadPoolExecutor"


def test_a_worker_error_comes_back_as_the_same_error(part, pool):
    # one edge sampled very finely: its faces' boundaries alone exceed max_points in the kernel, which only
    # a worker sees (the whole-model estimate counts face areas)
    options = dict(sizes={"edge:0": 0.01}, max_points=1500)
    with pytest.raises(delvor.TooManyPoints) as serial:
        delvor.mesh(part, 2.0, **options)
    with pytest.raises(delvor.TooManyPoints) as parallel:
        delvor.mesh(part, 2.0, executor=pool, **options)
    assert str(parallel.value) == str(serial.value)
    assert str(serial.value).startswith("face ") and "max_points" in str(serial.value)


@pytest.mark.parametrize("use_pool", [False, True], ids=["serial", "pool"])
def test_progress_counts_the_planar_faces(part, pool, use_pool):
    calls = []
    delvor.mesh(part, 2.0, executor=pool if use_pool else None, progress=lambda d, t: calls.append((d, t)))
    total = n_planar(part)
    assert {t for _, t in calls} == {total}
    done = [d for d, _ in calls]
    assert done[0] == 0 and done[-1] == total and done == sorted(done)


def test_bad_executor_and_progress_are_input_errors(part):
    with pytest.raises(delvor.InvalidInput, match="executor"):
        delvor.mesh(part, 2.0, executor=object())
    with pytest.raises(delvor.InvalidInput, match="progress"):
        delvor.mesh(part, 2.0, progress=3)


def test_a_size_far_too_small_fails_at_once():
    from build123d import Box

    box = Box(30, 20, 2)
    t0 = time.perf_counter()
    with pytest.raises(
        delvor.TooManyPoints, match=r"size 1e-05 .* on 6 planar faces .* max_points=20,000,000"
    ):
        delvor.mesh(box, 1e-5)
    assert time.perf_counter() - t0 < 1.0
    with pytest.raises(delvor.TooManyPoints, match="max_points=1,000"):
        delvor.mesh(box, 0.5, max_points=1000)  # about 5,900 nodes needed
    assert delvor.mesh(box, 0.5, max_points=20_000).n_points < 20_000


# -- mesh_many ------------------------------------------------------------------------------------------

VARIANTS = [
    dict(width=30.0, hole=3.0),
    dict(width=40.0, hole=3.0),
    dict(width=30.0, thickness=0.0),  # a degenerate part: build123d cannot make a flat box
    dict(width=24.0, hole=2.0),
]


def check_results(results, with_mesh=True):
    assert [r.parameters for r in results] == VARIANTS and [r.index for r in results] == [0, 1, 2, 3]
    bad = results[2]
    assert not bad.ok and bad.mesh is None and bad.error and bad.error_type and bad.traceback
    assert bad.summary["error"] == bad.error and bad.n_triangles == 0
    for r in (results[0], results[1], results[3]):
        assert r.ok, r.error
        assert r.n_triangles > 0 and 0.8 < r.gamma_mean <= 1.0 and r.min_angle > 20 and r.time > 0
        assert set(r.summary) >= {"triangles", "gamma_mean", "min_angle", "time", "error"}
        if with_mesh:
            assert r.mesh.n_triangles == r.n_triangles and r.mesh.faces == {}  # no CAD object crossed
            assert not r.mesh.points.flags.writeable
    assert results[1].n_triangles > results[0].n_triangles  # a larger plate at the same size


def test_mesh_many_serial_and_in_processes(pool):
    serial = delvor.mesh_many(plate, VARIANTS, 2.0)
    check_results(serial)
    calls = []
    parallel = delvor.mesh_many(
        plate, VARIANTS, 2.0, executor=pool, progress=lambda d, t: calls.append((d, t))
    )
    check_results(parallel)
    for a, b in zip(serial, parallel):
        if a.ok:
            assert_same(a.mesh, b.mesh)
    assert calls[0] == (0, 4) and calls[-1] == (4, 4)


def test_mesh_many_warns_about_a_forking_pool():
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("fork")) as ex:
        with pytest.warns(RuntimeWarning, match="forkserver"):
            (r,) = delvor.mesh_many(plate, [dict(width=0.0)], 2.0, executor=ex)  # fails before any boolean
    assert not r.ok and r.parameters == dict(width=0.0)


def test_mesh_many_writes_on_the_workers(pool, tmp_path):
    pattern = str(tmp_path / "plate_{i}_w{width:g}.msh")
    results = delvor.mesh_many(plate, VARIANTS, 2.0, executor=pool, write=pattern)
    check_results(results, with_mesh=False)
    assert results[1].path == str(tmp_path / "plate_1_w40.msh")
    written = sorted(p.name for p in tmp_path.iterdir())
    assert written == ["plate_0_w30.msh", "plate_1_w40.msh", "plate_3_w24.msh"]
    assert all(r.mesh is None for r in results)


# -- dask.distributed --------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def dask_executor():
    distributed = pytest.importorskip("distributed")
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        yield client.get_executor()


def test_dask_cluster_gives_the_serial_mesh(part, dask_executor):
    serial = delvor.mesh(part, 1.0)
    calls = []
    parallel = delvor.mesh(part, 1.0, executor=dask_executor, progress=lambda d, t: calls.append(d))
    assert_same(serial, parallel)
    assert calls[-1] == n_planar(part)


def test_dask_worker_error_comes_back_as_the_same_error(part, dask_executor):
    options = dict(sizes={"edge:0": 0.01}, max_points=1500)
    with pytest.raises(delvor.TooManyPoints) as serial:
        delvor.mesh(part, 2.0, **options)
    with pytest.raises(delvor.TooManyPoints) as parallel:
        delvor.mesh(part, 2.0, executor=dask_executor, **options)
    assert str(parallel.value) == str(serial.value)


def test_dask_cluster_mesh_many(dask_executor):
    check_results(delvor.mesh_many(plate, VARIANTS, 2.0, executor=dask_executor))


def test_larger_faces_go_beside_and_give_the_serial_mesh(part):
    """Without an executor the larger faces are meshed on a thread beside the calling one, which meshes the
    others meanwhile; ``threads=1`` meshes one face after the other: the same mesh, bit for bit, the same
    progress count, and the time the calling thread spent on the faces adds up to no more than their wall
    time."""
    from delvor.cad import parallel
    from delvor.precompile import usable_cpus

    calls = []
    sm = delvor.mesh(part, 0.35, progress=lambda d, t: calls.append(d))
    alone = delvor.mesh(part, 0.35, threads=1)
    assert_same(sm, alone)
    side = {f for f, m in sm.face_meshes.items() if m.info.get("side_by_side")}
    largest = max(sm.face_meshes, key=lambda f: sm.face_meshes[f].n_points)
    assert sm.face_meshes[largest].n_points > 2 * parallel._SIDE_MIN_COST
    assert not any(m.info.get("side_by_side") for m in alone.face_meshes.values())
    if usable_cpus() >= 2:  # the largest goes first to the thread beside; no small face goes there
        assert largest in side and all(sm.face_meshes[f].n_points > 200 for f in side)
    assert calls[0] == 0 and calls[-1] == n_planar(part) and calls == sorted(calls)
    timings = sm.info["timings"]
    assert 0 < timings["kernel"] <= timings["faces"] * 1.001
