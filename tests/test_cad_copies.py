"""Faces that are translated copies of another get its mesh, moved (delvor.cad.copies): found only when
every boundary node and size matches, the copy's boundary nodes its own, its interior the source's shifted,
its triangles the source's; checked, and meshed on its own when the move would spoil a triangle or the
source failed; the same through an executor."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from delvor import Mesh2D, TooManyPoints
from delvor.cad.copies import TOLERANCE, doubled_areas, find_copies, translated
from delvor.cad.parallel import FaceTask, mesh_face_task, run_faces


def task(index, loops, h=1.0, sizes=None, **kernel_options):
    loops = tuple(np.asarray(lp, dtype=np.float64) for lp in loops)
    n = sum(len(lp) for lp in loops)
    return FaceTask(
        index=index, loops=loops, boundary_size=np.full(n, 0.5 * h) if sizes is None else np.asarray(sizes),
        h_face=h, alpha=np.log(1.25), h_min=h / 20, kernel_options=dict(kernel_options),
        where=(0.0, 0.0, 0.0),
    )


SQUARE = np.array([[0, 0], [4, 0], [4, 4], [0, 4]], dtype=np.float64)
# the square's sides sampled every 0.5, a square hole inside (an outer loop and a hole, 40 nodes)
OUTER = np.concatenate([np.linspace(SQUARE[k], SQUARE[(k + 1) % 4], 9)[:-1] for k in range(4)])
HOLE = np.array([[1.5, 1.5], [1.5, 2.5], [2.5, 2.5], [2.5, 1.5]])


def test_translated_faces_are_found_and_nothing_else():
    shift = np.array([123.25, -7.5])
    base = task(0, [OUTER, HOLE])
    tasks = [
        base,
        task(1, [OUTER + shift, HOLE + shift]),  # a copy
        task(2, [OUTER[::-1], HOLE]),  # another start and direction
        task(3, [OUTER + shift, HOLE + shift + [1e-6, 0]]),  # one loop moved by 2e-5 of the smallest size
        task(4, [OUTER - shift, HOLE - shift], sizes=np.r_[np.full(36, 0.5), np.full(4, 0.4)]),  # sizes
        task(5, [OUTER + 2 * shift, HOLE + 2 * shift], min_angle=25.0),  # other kernel options
        task(6, [OUTER + 3 * shift, HOLE + 3 * shift], h=2.0),  # another face size
        task(7, [OUTER - 2 * shift, HOLE - 2 * shift]),  # a copy
        task(8, [OUTER[::-1] + shift, HOLE + shift]),  # a copy of task 2
    ]
    assert find_copies(tasks) == [-1, 0, -1, -1, -1, -1, -1, 0, 2]
    # within the tolerance: still a copy
    near = task(9, [OUTER + shift, HOLE + shift + [0.25 * TOLERANCE * base.h_min, 0]])
    assert find_copies([base, near]) == [-1, 0]


def test_a_copy_is_the_source_mesh_moved_onto_its_own_boundary_nodes():
    shift = np.array([1e3 / 3, 17.0 / 7])  # not exact in binary: the copy's nodes are rounded
    a, b = task(0, [OUTER, HOLE], h=0.5), task(1, [OUTER + shift, HOLE + shift], h=0.5)
    assert find_copies([a, b]) == [-1, 0]
    ma = Mesh2D(**mesh_face_task(a))
    mb = translated(ma, a, b)
    nb = ma.n_boundary_nodes
    assert mb is not None and mb.info["copy_of"] == 0 and mb.n_triangles == ma.n_triangles > 30
    assert np.array_equal(mb.points[:nb], np.concatenate(b.loops))  # its own nodes, to the bit
    np.testing.assert_allclose(mb.points[nb:] - ma.points[nb:], np.broadcast_to(shift, (ma.n_points - nb, 2)),
                               rtol=0, atol=1e-12)
    assert np.array_equal(mb.triangles, ma.triangles) and np.array_equal(mb.neighbors, ma.neighbors)
    mb.check()
    assert abs(mb.area() - ma.area()) < 1e-9 * ma.area()
    assert mb.info["timings"] is not ma.info["timings"]


def test_a_move_that_would_spoil_a_triangle_is_refused():
    # a source with a triangle 1e-12 thin: a boundary node of the copy off by far less than the tolerance
    # flips it, and the copy is refused
    pts = np.array([[0, 0], [2, 0], [2, 2], [0, 2], [1.0, 1e-12]])
    tri = np.array([[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]])
    src_mesh = Mesh2D(points=pts, triangles=tri, neighbors=-np.ones_like(tri),
                      boundary=np.array([[0, 1], [1, 2], [2, 3], [3, 0]]),
                      boundary_loop=np.zeros(4, dtype=np.int64), n_boundary_nodes=4, node_size=np.ones(5))
    a = task(0, [pts[:4]])
    moved = pts[:4] + [5.0, 0.0]
    moved[1, 1] += 3e-11  # within the tolerance (5e-11 here): the thin triangle's base tilts over its apex
    b = task(1, [moved])
    assert find_copies([a, b]) == [-1, 0]
    assert translated(src_mesh, a, b) is None
    c = task(2, [pts[:4] + [5.0, 0.0]])
    assert translated(src_mesh, a, c) is not None


def test_run_faces_copies_serially_and_through_an_executor_and_names_each_failing_face():
    shift = np.array([10.0, 0.0])
    tasks = [task(k, [OUTER + k * shift, HOLE + k * shift], h=0.5) for k in range(3)]
    serial = [m for m, _ in run_faces(tasks)]
    assert [m.info.get("copy_of") for m in serial] == [None, 0, 0]
    alone = [m for m, _ in run_faces(tasks, copies=False)]
    assert all("copy_of" not in m.info for m in alone)
    assert np.array_equal(alone[0].points, serial[0].points)
    calls = []
    with ThreadPoolExecutor(2) as ex:
        pooled = [m for m, _ in run_faces(tasks, ex, progress=lambda d, t: calls.append(d))]
    for x, y in zip(serial, pooled):
        assert np.array_equal(x.points, y.points) and np.array_equal(x.triangles, y.triangles)
    assert calls[0] == 0 and calls[-1] == 3 and calls == sorted(calls)
    # the source fails: each copy is meshed on its own and fails with its own face named
    bad = [task(k, [OUTER + k * shift, HOLE + k * shift], h=0.05, max_points=100) for k in range(2)]
    errors = [exc for _, exc in run_faces(bad)]
    assert all(isinstance(e, TooManyPoints) for e in errors)
    assert str(errors[0]).startswith("face 0 ") and str(errors[1]).startswith("face 1 ")


def pocketed_bar(n=4):
    """A bar with a row of ``n`` identical rectangular pockets and through slots."""
    from build123d import Box, Pos

    part = Box(20.0 * n, 24.0, 6.0)
    for k in range(n):
        x = 20.0 * (k - (n - 1) / 2)
        part -= Pos(x, 4.0, 2.0) * Box(12.0, 8.0, 2.0)
        part -= Pos(x, -6.0, 0.0) * Box(8.0, 3.0, 6.0)
    return part


@pytest.fixture(scope="module")
def bar():
    pytest.importorskip("build123d")
    return pocketed_bar()


def test_the_pockets_of_a_cad_part_are_copies(bar):
    import delvor

    sm = delvor.mesh(bar, 1.0)
    alone = delvor.mesh(bar, 1.0, copies=False)
    copied = sm.info["copied_faces"]
    assert alone.info["copied_faces"] == {}
    assert len(copied) >= 3 * 4  # each pocket's floor and walls, each slot's walls, 3 copies of each at least
    assert set(copied.values()).isdisjoint(copied)  # a source is no copy itself
    sm.check(watertight=True)
    for f, s in copied.items():
        mf, ms, mo = sm.face_meshes[f], sm.face_meshes[s], alone.face_meshes[f]
        nb = mf.n_boundary_nodes
        assert np.array_equal(mf.points[:nb], mo.points[:nb])  # its own boundary nodes, to the bit
        assert np.array_equal(mf.triangles, ms.triangles)
        d = mf.points[nb:] - ms.points[nb:]
        assert np.abs(d - d[0]).max() <= 1e-12 * max(1.0, np.abs(mf.points).max())
        assert np.array_equal(sm.face_nodes[f][:nb], alone.face_nodes[f][:nb])
    q, qa = sm.quality(), alone.quality()
    assert q.min_angle >= min(30.0, qa.min_angle) - 1e-9 and abs(q.gamma_mean - qa.gamma_mean) < 0.01
    assert abs(sm.area() - alone.area()) < 1e-9 * alone.area()
    with ThreadPoolExecutor(2) as ex:
        pooled = delvor.mesh(bar, 1.0, executor=ex)
    assert np.array_equal(pooled.points, sm.points) and np.array_equal(pooled.triangles, sm.triangles)
    assert pooled.info["copied_faces"] == copied


def test_the_command_reports_the_copies_and_can_mesh_every_face_alone(tmp_path, capsys):
    pytest.importorskip("build123d")
    import delvor
    from delvor.cli import main

    here = str(Path(__file__).parent)
    script = tmp_path / "bar.py"
    script.write_text(f"import sys\nsys.path.insert(0, {here!r})\nfrom test_cad_copies import pocketed_bar\n"
                      "result = pocketed_bar(3)\n")
    with_copies, alone = tmp_path / "copies.msh", tmp_path / "alone.msh"
    assert main(["mesh", str(script), "-s", "1.5", "-o", str(with_copies)]) == 0
    out = capsys.readouterr().out
    assert "of them copies of another, moved" in out
    assert main(["mesh", str(script), "-s", "1.5", "-o", str(alone), "--no-copies"]) == 0
    assert "copies" not in capsys.readouterr().out
    a, b = delvor.read(with_copies), delvor.read(alone)
    assert len(a.points) > 1000 and len(b.points) > 1000
    assert abs(len(a.triangles) - len(b.triangles)) < 0.02 * len(b.triangles)


def test_faces_side_by_side_give_each_its_own_mesh_and_an_unexpected_error_stops_them():
    from dataclasses import replace

    from delvor.cad import parallel

    shift = np.array([10.0, 0.0])
    # three faces costed as large (so they may go beside) and no copies (each its own size)
    tasks = [replace(task(k, [OUTER + k * shift, HOLE + k * shift], h=0.5 + 0.01 * k), cost=5000.0)
             for k in range(3)]
    side = list(run_faces(tasks))
    alone = [Mesh2D(**mesh_face_task(t)) for t in tasks]
    for (m, exc), ref in zip(side, alone):
        assert exc is None
        assert np.array_equal(m.points, ref.points) and np.array_equal(m.triangles, ref.triangles)
    if parallel.usable_cpus() >= 2:  # the thread beside takes some (this one those it has not started)
        assert any(m.info.get("side_by_side") for m, _ in side)
    # an option triangulate does not take: a TypeError, not a MeshError, comes out of the worker and stops
    bad = [replace(t, kernel_options={"no_such_option": 1}) for t in tasks]
    with pytest.raises(TypeError, match="no_such_option"):
        list(run_faces(bad))


def test_larger_faces_beside_smaller_ones_here_each_in_its_place_with_its_error():
    from dataclasses import replace

    from delvor import InvalidFace
    from delvor.cad import parallel

    shift = np.array([10.0, 0.0])
    # small and large faces mixed (costs say which), each its own size; face 3 crosses itself
    tasks = [task(k, [OUTER + k * shift, HOLE + k * shift], h=0.5 + 0.01 * k) for k in range(6)]
    bow = np.array([[0, 0], [4, 4], [4, 0], [0, 4]], dtype=np.float64) + 3 * shift
    tasks[3] = task(3, [bow])
    tasks = [replace(t, cost=5000.0 if k in (1, 3, 4) else 10.0) for k, t in enumerate(tasks)]
    done = []
    out = list(parallel.run_faces(tasks, progress=lambda d, t: done.append(d), copies=False))
    assert done == list(range(7))
    for k, (m, exc) in enumerate(out):
        if k == 3:
            assert m is None and isinstance(exc, InvalidFace) and "face 3" in str(exc)
            continue
        ref = Mesh2D(**mesh_face_task(tasks[k]))
        assert exc is None
        assert np.array_equal(m.points, ref.points) and np.array_equal(m.triangles, ref.triangles)
        assert not (tasks[k].cost < parallel._SIDE_MIN_COST and m.info.get("side_by_side"))
    if parallel.usable_cpus() >= 2:  # the thread beside takes some of the larger ones
        assert any(out[k][0].info.get("side_by_side") for k in (1, 4))
    # one thread: every face here, none beside
    serial = list(parallel.run_faces([replace(t, kernel_options={"threads": 1}) for t in tasks], copies=False))
    assert not any(m is not None and m.info.get("side_by_side") for m, _ in serial)


def test_doubled_areas_are_the_numpy_expression():
    rng = np.random.default_rng(5)
    p = rng.normal(size=(50, 2)) * 1e3
    tri = rng.integers(0, 50, size=(400, 3))
    c = p[tri]
    want = (c[:, 1, 0] - c[:, 0, 0]) * (c[:, 2, 1] - c[:, 0, 1]) - (c[:, 1, 1] - c[:, 0, 1]) * (c[:, 2, 0] - c[:, 0, 0])
    assert np.array_equal(doubled_areas(p, tri), want)
