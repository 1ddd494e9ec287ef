"""The kernel's working arrays with spare capacity, grown geometrically (numpy only, no numba here)."""

from __future__ import annotations

import numpy as np

from ..errors import TooManyPoints
from .insert import CNT_SIZE, work_arrays
from .refine import RS_SIZE
from .topology import INDEX, MAX_SLOTS, klm_next, new_state_arrays


class Workspace:
    """Flat arrays for points, KLM, NEXT, constraint flags and the refinement ring, with spare capacity.

    ``n_fixed`` input nodes come first; the four fictitious rectangle nodes follow them.
    """

    def __init__(self, n_fixed: int, cap_points: int):
        cap_points = max(cap_points, n_fixed + 8)
        cap_tri = 2 * cap_points + 16
        _check_capacity(cap_tri)
        self.n_fixed = n_fixed
        self.P, self.T, self.N, self.C, self.VT, self.H = new_state_arrays(cap_points, cap_tri)
        (self.MARK, self.BLK, self.CA, self.CB, self.CO, self.CC, self.FREE, self.NEWT) = work_arrays(cap_tri)
        self.cnt = np.zeros(CNT_SIZE, dtype=np.int64)
        self.Q = np.zeros(cap_tri + 1, dtype=INDEX)
        self.INQ = np.zeros(cap_tri, dtype=np.uint8)
        self.BAD = np.zeros(cap_tri, dtype=np.uint8)  # elements the sweep found with a bad shape
        self.qs = np.zeros(3, dtype=np.int64)
        self.RS = np.zeros(RS_SIZE, dtype=np.int64)
        self.STK = np.zeros(cap_tri + 8, dtype=INDEX)
        self.BGT = np.empty(cap_points, dtype=np.int64)  # background element of each node
        self.BGT.fill(-1)
        # the background mesh of the implicit spacing (eq. 6): elements, NEXT, node spacings
        # no background: two unused rows (an empty or one-row array is contiguous, which numba types apart
        # from the mesh's own KLM and NEXT: the walk would be compiled twice)
        self.BT, self.BN = klm_next(2)
        self.BH = np.zeros(0, dtype=np.float64)

    def set_background(self, T: np.ndarray, N: np.ndarray, H: np.ndarray) -> None:
        """The background mesh for eq. (6): compact elements and NEXT over the current node ids.

        Copied into the layout of the mesh's own KLM and NEXT (``topology.klm_next``, int32), so that the
        walk through the background is the walk through the mesh, compiled once."""
        self.BT, self.BN = klm_next(len(T))
        self.BT[:] = T
        self.BN[:] = N
        self.BH = np.require(H, np.float64, ["C", "W"])
        self.BGT[:] = -1
        self.BGT[self.BT.ravel()] = np.repeat(np.arange(len(self.BT)), 3)

    @property
    def insert_args(self):
        return (self.P, self.T, self.N, self.C, self.VT, self.MARK, self.BLK, self.CA, self.CB, self.CO,
                self.CC, self.FREE, self.NEWT, self.cnt)

    def grow_points(self) -> None:
        cap = self.P.shape[0]
        new = int(cap * 1.6) + 16
        _check_capacity(2 * new + 16)
        self.P = _grow(self.P, new)
        self.VT = _grow(self.VT, new, -1)
        self.H = _grow(self.H, new)
        self.BGT = _grow(self.BGT, new, -1)

    def grow_triangles(self) -> None:
        cap = self.T.shape[0]
        new = int(cap * 1.6) + 32
        _check_capacity(new)
        T, N = klm_next(new)
        T[:cap] = self.T
        N[:cap] = self.N
        self.T, self.N = T, N
        self.C = _grow(self.C, new)
        self.MARK = _grow(self.MARK, new)
        for name in ("BLK", "CA", "CB", "CO", "NEWT"):
            setattr(self, name, _grow(getattr(self, name), new + 8))
        self.CC = _grow(self.CC, new + 8)
        self.FREE = _grow(self.FREE, new)
        self.STK = _grow(self.STK, new + 8)
        # the ring keeps its order: unroll it into the new array
        head, tail, count = (int(v) for v in self.qs)
        idx = (head + np.arange(count)) % self.Q.shape[0]
        Q = np.zeros(new + 1, dtype=INDEX)
        Q[:count] = self.Q[idx]
        self.Q = Q
        self.qs[:] = (0, count, count)
        self.INQ = _grow(self.INQ, new)
        self.BAD = _grow(self.BAD, new)

    def live_triangles(self) -> np.ndarray:
        """Indices of the live triangle slots."""
        high = int(self.cnt[1])
        return np.flatnonzero(self.T[:high, 0] >= 0)


def _check_capacity(cap_triangles: int) -> None:
    if cap_triangles > MAX_SLOTS:
        raise TooManyPoints(
            f"a mesh of {cap_triangles:,} element slots is beyond the kernel's int32 numbering "
            f"({MAX_SLOTS:,}); use a larger size"
        )


def _grow(a: np.ndarray, n: int, fill=0) -> np.ndarray:
    shape = (n,) + a.shape[1:]
    b = np.full(shape, fill, dtype=a.dtype)
    b[: a.shape[0]] = a
    return b
