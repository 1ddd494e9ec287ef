"""examples/adaptive_lshape.py: the adaptive loop built on delvor.refine reaches the optimal rate.

The example solves Poisson's equation on the L-shaped domain with P1 elements (scikit-fem), marks by
Doerfler and refines with delvor.refine; uniform meshes converge at about -1/3 in energy error per
unknown, the adaptive loop at about -1/2. The script asserts both rates itself; this test runs it in a
subprocess and reads the printed rates, so a loop that stops refining where it should fails here.
"""

from __future__ import annotations

import itertools
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parent.parent / "examples" / "adaptive_lshape.py"


@pytest.mark.slow
def test_adaptive_lshape_reaches_the_optimal_rate(tmp_path):
    pytest.importorskip("skfem")
    pytest.importorskip("matplotlib")
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONUNBUFFERED="1")
    env.pop("DISPLAY", None)
    proc = subprocess.run(
        [sys.executable, str(SCRIPT), "--plot", "convergence.png"],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert proc.returncode == 0, f"adaptive_lshape.py failed:\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
    out = proc.stdout
    rates = {
        k: float(v) for k, v in re.findall(r"^rate (adaptive|uniform): (-?\d+\.\d+)$", out, re.MULTILINE)
    }
    assert set(rates) == {"adaptive", "uniform"}, out
    assert rates["adaptive"] <= -0.45, out
    assert -0.40 <= rates["uniform"] <= -0.25, out
    cycles = int(re.search(r"^adaptive cycles: (\d+)", out, re.MULTILINE).group(1))
    assert cycles >= 6, out
    # the adaptive table: dofs grow every cycle, the error falls every cycle
    table = out.split("adaptive:")[1].split("uniform:")[0]
    rows = [tuple(map(float, r.split()[1:3])) for r in table.strip().splitlines()[1:]]
    dofs, err = zip(*rows)
    assert len(rows) == cycles + 1
    assert all(b > a for a, b in itertools.pairwise(dofs)), out
    assert all(b < a for a, b in itertools.pairwise(err)), out
    assert 20_000 <= dofs[-1] <= 60_000, out
    assert (tmp_path / "convergence.png").stat().st_size > 10_000
