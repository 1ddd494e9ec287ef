"""The global smoothing sweeps of a large mesh: coloured blocks of nodes, smoothed across threads.

After refinement the nodes are in Hilbert order (``kernel.locate.spatial_renumber``), so a run of
consecutive node numbers is a compact patch of the domain. The movable nodes are cut into blocks of
consecutive numbers. Two blocks conflict when an element has movable corners in both: moving a node reads
the positions of its neighbours and writes the cached shapes of the elements around it, and only nodes of
one element share either. The blocks are coloured greedily, in block order, so that no two blocks of one
colour conflict (:func:`delvor.kernel.smooth.block_adjacency`). A sweep smooths colour after colour; the
blocks of one colour do not interact, so they are smoothed concurrently (``smooth_pass`` releases the GIL)
and the mesh is the same, to the bit, whatever the number of threads: the nodes move colour by colour,
block by block, each block in node order (Gauss-Seidel in that order rather than in plain node order).

Below ``MIN_NODES`` movable nodes a sweep is one pass in node order, as for any small mesh (a CAD face).
"""

from __future__ import annotations

import itertools
import os
import queue
from concurrent.futures import ThreadPoolExecutor

import numpy as np

#: movable nodes from which the sweeps go by coloured blocks (and across threads when there are several)
MIN_NODES = 20_000
#: at most this many blocks, of a power of two nodes each (129 to 256 of them): five colours or so of a
#: few dozen blocks each, which two or four threads share evenly (on the 300k and 1M plates a sweep took
#: 21 and 70 ms on two threads with 256 blocks, 23.5 and 77 ms with 64)
BLOCKS = 256

_RING = 256  # smooth_pass's ring and scratch capacity (as in triangulate)
#: the blocks of a colour go to the threads in this many runs per thread, taken as threads come free: a
#: thread that runs slower (a shared machine's cores are not always equal) takes fewer
RUNS_PER_THREAD = 4


def usable_cpus() -> int:
    """The CPUs this process may run on (what ``threads=None`` means for a large mesh, and ``jobs=0`` for
    ``delvor compile`` and ``delvor mesh --jobs``)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not on Linux
        return os.cpu_count() or 1


class SweepPlan:
    """The colour classes of the node blocks of ``first .. n_points - 1``, each split into runs.

    ``classes[c]`` lists, for colour ``c``, the runs of its blocks (each run's nodes, block after block):
    ``RUNS_PER_THREAD`` runs per thread of about equal node counts, which the ``threads`` workers take as
    they come free (one run per colour on one thread).
    """

    def __init__(self, K, ws, first: int, n_points: int, threads: int) -> None:
        self.K = K
        self.first = first
        self.n_points = n_points
        self.threads = max(1, int(threads))
        self.pool = ThreadPoolExecutor(self.threads, thread_name_prefix="delvor-smooth") if self.threads > 1 else None
        self.scratch: queue.SimpleQueue = queue.SimpleQueue()  # one set per thread, taken by each run
        for _ in range(self.threads):
            self.scratch.put((np.empty(_RING, dtype=np.int64), np.empty((8, _RING)), np.empty(8, dtype=np.int32)))
        self.classes: list[list[np.ndarray]] = []
        self.update(ws)

    def update(self, ws) -> None:
        """Colour the blocks for the current elements (again after flips: a flip may join two blocks)."""
        n = self.n_points - self.first
        shift = max(0, (-(-n // BLOCKS) - 1).bit_length())  # blocks of a power of two nodes, at most BLOCKS
        size = 1 << shift
        n_blocks = -(-n // size)
        adj = np.zeros((n_blocks, n_blocks), dtype=np.uint8)
        self.K.block_adjacency(ws.T, int(ws.cnt[1]), self.first, self.n_points, shift, adj)
        colour = np.full(n_blocks, -1, dtype=np.int64)
        for b in range(n_blocks):
            taken = set(colour[np.flatnonzero(adj[b])].tolist())
            c = 0
            while c in taken:
                c += 1
            colour[b] = c
        self.classes = []
        for c in range(int(colour.max()) + 1):
            blocks = np.flatnonzero(colour == c)
            # contiguous runs of the colour's blocks, of about equal node counts
            runs = 1 if self.threads == 1 else RUNS_PER_THREAD * self.threads
            ends = np.minimum(self.first + (blocks + 1) * size, self.n_points)
            counts = ends - (self.first + blocks * size)
            cut = np.searchsorted(np.cumsum(counts), counts.sum() * np.arange(1, runs) / runs)
            parts = []
            for run in np.split(blocks, cut):
                if len(run):
                    parts.append(np.concatenate([
                        np.arange(self.first + b * size, min(self.first + (b + 1) * size, self.n_points))
                        for b in run.tolist()
                    ]))
            self.classes.append(parts)

    def sweep(self, ws, relaxation: float, sin2_min: float, gamma_floor: float, TG, TS) -> int:
        """One global sweep of eq. (10); returns the number of nodes moved."""
        K = self.K
        moved = 0

        def part(nodes: np.ndarray) -> int:
            scratch = self.scratch.get()
            try:
                ring, W, stk = scratch
                _, m, _, _ = K.smooth_pass(ws.P, ws.T, ws.N, ws.VT, self.first, self.n_points, nodes, len(nodes),
                                           relaxation, sin2_min, gamma_floor, ring, _RING, stk, TG, TS, W)
            finally:
                self.scratch.put(scratch)
            return int(m)

        for parts in self.classes:
            if self.pool is None or len(parts) == 1:
                moved += sum(part(nodes) for nodes in parts)
            else:
                futures = [self.pool.submit(part, nodes) for nodes in parts]
                moved += sum(f.result() for f in futures)
        return moved

    def cache_shapes(self, ws, TG, TS) -> None:
        """``cache_shapes`` of every live element, the slots split among the workers."""
        high = int(ws.cnt[1])
        if self.pool is None:
            self.K.cache_shapes(ws.P, ws.T, high, TG, TS, ws.CA, -1)
            return
        bounds = np.linspace(0, high, RUNS_PER_THREAD * self.threads + 1).astype(np.int64).tolist()
        futures = [
            self.pool.submit(self.K.cache_shapes, ws.P, ws.T[a:b], b - a, TG[a:b], TS[a:b], ws.CA, -1)
            for a, b in itertools.pairwise(bounds)
        ]
        for f in futures:
            f.result()

    def close(self) -> None:
        if self.pool is not None:
            self.pool.shutdown(wait=True)
            self.pool = None
