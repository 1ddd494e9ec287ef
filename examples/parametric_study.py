"""A parametric study: vary the hole diameter of a plate, mesh each variant, tabulate and plot the results.

For each diameter the part is rebuilt with build123d and meshed with delvor at the same target size; the
table lists triangles, quality (gamma = 2 r_in / R, minimum angle) and meshing time, and
parametric_study.png plots them against the diameter.

Run:  python examples/parametric_study.py
"""

from __future__ import annotations

import time

from build123d import Box, Cylinder, Pos

import delvor

SIZE = 2.0
diameters = [4.0, 8.0, 12.0, 16.0, 20.0, 24.0]


def plate(d: float):
    """A 60 x 40 x 4 plate with a central hole of diameter d and four corner holes of d / 4."""
    p = Box(60, 40, 4) - Cylinder(d / 2, 4)
    for x in (-22, 22):
        for y in (-13, 13):
            p -= Pos(x, y, 0) * Cylinder(d / 8, 4)
    return p


delvor.mesh(Box(1, 1, 1), 0.5)  # warm up the compiled kernel so that the times compare meshing only

rows = []
for d in diameters:
    t0 = time.perf_counter()
    sm = delvor.mesh(plate(d), SIZE)
    dt = time.perf_counter() - t0
    q = sm.quality()
    rows.append((d, sm.n_triangles, q.gamma_mean, q.gamma_p05, q.min_angle, dt))

print(
    f"{'diameter':>8} {'triangles':>10} {'gamma mean':>11} {'gamma p05':>10} {'min angle':>10} {'time s':>7}"
)
for d, n, gm, g5, amin, dt in rows:
    print(f"{d:8.1f} {n:10d} {gm:11.4f} {g5:10.4f} {amin:10.2f} {dt:7.3f}")

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4), layout="constrained")
ds = [r[0] for r in rows]
a1.plot(ds, [r[1] for r in rows], "o-", label="triangles")
a1.set_xlabel("hole diameter (mm)")
a1.set_ylabel("triangles")
a1b = a1.twinx()
a1b.plot(ds, [r[5] for r in rows], "s--", color="#c03d3e", label="time")
a1b.set_ylabel("meshing time (s)")
a2.plot(ds, [r[2] for r in rows], "o-", label="gamma mean")
a2.plot(ds, [r[3] for r in rows], "s-", label="gamma 5th percentile")
a2.set_ylim(0, 1)
a2.set_xlabel("hole diameter (mm)")
a2.set_ylabel("gamma = 2 r_in / R")
a2.legend(loc="lower left")
fig.suptitle(f"plate 60 x 40 x 4 with holes, target size {SIZE} mm")
fig.savefig("parametric_study.png", dpi=110)
print("wrote parametric_study.png")
