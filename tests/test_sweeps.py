"""The smoothing sweeps of large meshes by coloured node blocks, across threads (delvor._sweeps)."""

from __future__ import annotations

import importlib
import types

import numpy as np
import pytest
from test_triangulate import plate_with_holes

import delvor
from delvor import _sweeps
from delvor.kernel.checks import check_mesh, neighbors_from_triangles
from delvor.kernel.smooth import block_adjacency
from delvor.kernel.topology import klm_next

H = 0.009  # about 29,000 interior nodes: above _sweeps.MIN_NODES


@pytest.fixture(scope="module")
def plate():
    return plate_with_holes(H)


def test_a_large_mesh_is_the_same_to_the_bit_with_one_two_or_three_threads(plate):
    meshes = [delvor.triangulate(plate, H, threads=k) for k in (1, 2, 3)]
    n_interior = meshes[0].n_points - sum(len(loop) for loop in plate)
    assert n_interior >= _sweeps.MIN_NODES
    for m in meshes[1:]:
        assert np.array_equal(m.points, meshes[0].points)
        assert np.array_equal(m.triangles, meshes[0].triangles)
    m = meshes[0]
    check_mesh(m.points, m.triangles, neighbors_from_triangles(m.triangles), delaunay=True)
    q = m.quality()
    assert q.gamma_mean >= 0.95 and q.min_angle >= 30.0


def test_the_default_uses_the_usable_cores_and_gives_the_same_mesh(plate, monkeypatch):
    seen = []
    real = _sweeps.SweepPlan.__init__

    def spy(self, K, ws, first, n_points, threads):
        seen.append(threads)
        real(self, K, ws, first, n_points, threads)

    monkeypatch.setattr(_sweeps.SweepPlan, "__init__", spy)
    m = delvor.triangulate(plate, H)
    assert seen == [_sweeps.usable_cpus()]
    ref = delvor.triangulate(plate, H, threads=1)
    assert np.array_equal(m.points, ref.points)


def test_a_small_mesh_sweeps_in_node_order_without_a_plan(monkeypatch):
    made = []
    monkeypatch.setattr(_sweeps.SweepPlan, "__init__", lambda self, *a: made.append(a) or None)
    delvor.triangulate(plate_with_holes(0.05), 0.05, threads=2)
    assert made == []


def _workspace_of(m):
    """The mesh's triangles in the kernel's layout (int32 views of one array), a few dead slots after them."""
    T, _ = klm_next(len(m.triangles) + 5)
    T[: len(m.triangles)] = m.triangles
    return types.SimpleNamespace(T=T, cnt=np.array([m.n_points, len(T), 0, 0, 0], dtype=np.int64))


def test_block_adjacency_marks_exactly_the_blocks_an_element_joins(plate):
    m = delvor.triangulate(plate, H, smooth=False)
    first = sum(len(loop) for loop in plate)
    ws = _workspace_of(m)
    shift = 9
    n_blocks = -(-(m.n_points - first) // (1 << shift))
    adj = np.zeros((n_blocks, n_blocks), dtype=np.uint8)
    block_adjacency(ws.T, int(ws.cnt[1]), first, m.n_points, shift, adj)
    want = np.zeros_like(adj)
    blk = np.where(m.triangles >= first, (m.triangles - first) >> shift, -1)
    for i, j in ((0, 1), (1, 2), (0, 2)):
        a, b = blk[:, i], blk[:, j]
        keep = (a >= 0) & (b >= 0) & (a != b)
        want[a[keep], b[keep]] = 1
        want[b[keep], a[keep]] = 1
    assert np.array_equal(adj, want)
    assert adj.any() and not adj.diagonal().any()


@pytest.mark.parametrize("threads", [1, 2, 4])
def test_no_element_joins_two_blocks_of_one_colour_and_every_node_is_swept_once(plate, threads):
    m = delvor.triangulate(plate, H, smooth=False)
    first = sum(len(loop) for loop in plate)
    ws = _workspace_of(m)
    K = importlib.import_module("delvor.triangulate")._kernel()
    plan = _sweeps.SweepPlan(K, ws, first, m.n_points, threads)
    try:
        assert 1 < len(plan.classes) <= 8
        order = np.concatenate([nodes for parts in plan.classes for nodes in parts])
        assert np.array_equal(np.sort(order), np.arange(first, m.n_points))
        # one run per colour on one thread; on several, RUNS_PER_THREAD runs per thread, taken as threads come free
        runs = 1 if threads == 1 else _sweeps.RUNS_PER_THREAD * threads
        assert all(len(parts) <= runs for parts in plan.classes)
        colour = np.full(m.n_points, -1)
        part_of = np.full(m.n_points, -1)
        for c, parts in enumerate(plan.classes):
            for k, nodes in enumerate(parts):
                colour[nodes] = c
                part_of[nodes] = k
        # an element's movable corners of one colour lie in one block of it (one worker's run)
        size = 1 << max(0, (-(-(m.n_points - first) // _sweeps.BLOCKS) - 1).bit_length())
        for i, j in ((0, 1), (1, 2), (0, 2)):
            a, b = m.triangles[:, i], m.triangles[:, j]
            both = (a >= first) & (b >= first) & (colour[a] == colour[b])
            assert np.array_equal((a[both] - first) // size, (b[both] - first) // size)
            assert np.array_equal(part_of[a[both]], part_of[b[both]])
    finally:
        plan.close()


@pytest.mark.parametrize("bad", [0, -1, 1.5e9, "two"])
def test_a_bad_thread_count_is_refused(bad):
    with pytest.raises(delvor.InvalidInput, match="threads"):
        delvor.triangulate(plate_with_holes(0.1), 0.1, threads=bad)
