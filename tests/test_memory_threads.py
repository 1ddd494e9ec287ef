"""Nothing is lost: repeating a mesh 1,000 times in one process leaves its memory flat, and concurrent calls
from several threads (the kernels release the GIL) give results identical to serial ones."""

from __future__ import annotations

import faulthandler
import gc
import hashlib
import math
import sys
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import delvor

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc/self/status")


#: A test still running after this long has hung: the run stops with every thread's traceback.
WATCHDOG_SECONDS = 600


@pytest.fixture(autouse=True)
def _watchdog():
    faulthandler.dump_traceback_later(WATCHDOG_SECONDS, exit=True)
    yield
    faulthandler.cancel_dump_traceback_later()


def rss_bytes() -> int:
    """Resident set size of this process (VmRSS in /proc/self/status)."""
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) * 1024
    raise RuntimeError("no VmRSS line")


def polyline(corners, h):
    c = np.asarray(corners, float)
    out = []
    for i in range(len(c)):
        a, b = c[i], c[(i + 1) % len(c)]
        k = max(1, math.ceil(np.hypot(*(b - a)) / h))
        out.extend(a + (b - a) * (s / k) for s in range(k))
    return np.array(out)


def circle(cx, cy, r, h):
    k = max(8, math.ceil(2 * math.pi * r / h))
    t = np.linspace(0, 2 * math.pi, k, endpoint=False)
    return np.c_[cx + r * np.cos(t), cy + r * np.sin(t)]


def plate(h, shift=0.0):
    return [polyline([(0, 0), (2, 0), (2, 1), (0, 1)], h), circle(0.5 + shift, 0.5, 0.2, h),
            circle(1.4, 0.5, 0.25, h)]


def digest(m) -> str:
    h = hashlib.sha1()
    for a in (m.points, m.triangles, m.neighbors, m.boundary, m.node_size):
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


def _flat(run, n, warm=50, slack=4 * 2**20):
    for _ in range(warm):
        run()
    gc.collect()
    before = rss_bytes()
    for _ in range(n):
        run()
    gc.collect()
    grown = rss_bytes() - before
    assert grown < slack, f"{n} calls grew the resident memory by {grown / 2**20:.1f} MiB"
    return grown


def test_a_thousand_meshes_leave_memory_flat():
    loops = plate(0.1)

    def run():
        m = delvor.triangulate(loops, 0.1)
        assert m.n_triangles > 100

    _flat(run, 1000)


def test_a_thousand_graded_and_implicit_meshes_leave_memory_flat():
    loops = plate(0.1)
    sizes = [None, lambda x, y: 0.05 + 0.1 * x]
    k = iter(range(10**9))

    def run():
        delvor.triangulate(loops, sizes[next(k) % 2], smooth=False)

    _flat(run, 1000)


def test_a_thousand_errors_leave_memory_flat():
    bow_tie = [[(0, 0), (2, 2), (2, 0), (0, 2)]]
    bad = [bow_tie, [[(0, 0), (1, 0)]], [[(0, 0), (math.nan, 0), (1, 1)]]]
    k = iter(range(10**9))

    def run():
        with pytest.raises(delvor.MeshError):
            delvor.triangulate(bad[next(k) % 3], 0.1)

    _flat(run, 1000, slack=2 * 2**20)


def test_concurrent_calls_match_serial_ones():
    cases = [(plate(0.05, shift=0.01 * i), 0.05 + 0.005 * i, {"seed": i}) for i in range(6)]
    cases += [(plate(0.04), None, {}), (plate(0.05), lambda x, y: 0.03 + 0.05 * x, {"placement": "eq4"})]
    serial = [digest(delvor.triangulate(loops, size, **opt)) for loops, size, opt in cases]
    jobs = cases * 3
    with ThreadPoolExecutor(max_workers=4) as pool:
        threaded = list(pool.map(lambda c: digest(delvor.triangulate(c[0], c[1], **c[2])), jobs))
    assert threaded == serial * 3


def test_the_same_input_in_many_threads_at_once():
    loops = plate(0.03)
    ref = digest(delvor.triangulate(loops, 0.03))
    with ThreadPoolExecutor(max_workers=8) as pool:
        out = list(pool.map(lambda _: digest(delvor.triangulate(loops, 0.03)), range(16)))
    assert out == [ref] * 16


def test_concurrent_errors_are_named_like_serial_ones():
    bad = [[[(0, 0), (2, 2), (2, 0), (0, 2)]], [[(0, 0), (4, 0), (4, 4), (4, 0)]], [[(0, 0), (1, 1), (2, 2)]]]

    def message(loops):
        try:
            delvor.triangulate(loops, 0.5)
        except delvor.MeshError as exc:
            return f"{type(exc).__name__}: {exc}"
        return "no error"

    serial = [message(b) for b in bad]
    with ThreadPoolExecutor(max_workers=3) as pool:
        assert list(pool.map(message, bad * 10)) == serial * 10
