"""Every script in examples/ runs to the end (in a temporary folder, with a timeout)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = sorted((Path(__file__).resolve().parent.parent / "examples").glob("*.py"))

# files an example is expected to leave in its working folder
EXPECTED = {
    "export_for_simulation.py": ["bracket.msh", "bracket_v22.msh", "bracket.inp"],
    "sketch_fem.py": ["sketch_fem.png", "sketch_fem.vtu"],
    "parametric_study.py": ["parametric_study.png"],
}


def test_there_are_examples():
    assert {p.name for p in EXAMPLES} >= set(EXPECTED)


@pytest.mark.slow
@pytest.mark.parametrize("script", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_example_runs(script, tmp_path):
    pytest.importorskip("build123d")
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONUNBUFFERED="1")
    env.pop("DISPLAY", None)
    proc = subprocess.run(
        [sys.executable, str(script)],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert proc.returncode == 0, f"{script.name} failed:\n{proc.stdout[-2000:]}\n{proc.stderr[-4000:]}"
    for name in EXPECTED.get(script.name, []):
        assert (tmp_path / name).is_file(), f"{script.name} did not write {name}"
