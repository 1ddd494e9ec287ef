"""Start-up: ``import delvor`` imports no compiled kernel (nor numba), and a fresh process meshing a square
with the numba cache warm compiles nothing and loads only the kernels ``triangulate`` uses.

Each check runs in a fresh subprocess with this process's environment (so the same ``NUMBA_CACHE_DIR``)
and counts numba's dispatchers (:func:`delvor._diagnostics.kernel_dispatchers`). No time is asserted:
start-up times are measured by ``benchmarks/bench_startup.py``.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

CHILD = r"""
import json, sys
import delvor
if sys.argv[1] == "mesh":
    delvor.triangulate([[(0, 0), (1, 0), (1, 1), (0, 1)]], size=0.1)
from delvor._diagnostics import kernel_dispatchers
print(json.dumps(kernel_dispatchers()))
"""


def _kernels(mode: str) -> dict:
    proc = subprocess.run([sys.executable, "-c", CHILD, mode], capture_output=True, text=True, timeout=900,
                          env=dict(os.environ))
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_import_compiles_and_loads_no_kernel():
    assert _kernels("import") == {}


def test_import_does_not_import_numba():
    """The compiled kernel is imported on the first mesh (with it numba, and the exact predicates' C entry
    points, which kernels loaded from the cache call by name), not by ``import delvor``."""
    code = "import sys, delvor; print(sorted(m for m in sys.modules if m == 'numba' or m.startswith('delvor.kernel.')))"
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300,
                          env=dict(os.environ), check=False)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "['delvor.kernel.status']"


def test_warm_square_compiles_nothing_and_loads_only_its_kernels():
    _kernels("mesh")  # fills the cache when no earlier process has
    kernels = _kernels("mesh")
    assert kernels, "no kernel loaded"
    compiled = sorted(k for k, (_, hits, misses) in kernels.items() if misses)
    assert compiled == [], f"compiled with the cache warm: {compiled}"
    # the entry points triangulate calls, loaded once each; nothing from the checker, refine or the CAD layer
    assert {k: n for k, (n, _, _) in kernels.items() if n != 1} == {}
    unused = sorted(k for k in kernels if k.startswith(("kernel.checks.", "kernel.adapt.", "cad.")))
    assert unused == [], f"kernels triangulate does not use: {unused}"
    assert {"kernel.insert.boundary_triangulation", "kernel.refine.refine", "kernel.smooth.smooth_pass"} <= set(kernels)


BLAS_CHILD = r"""
import json, sys
import numpy as np
import delvor
delvor.triangulate([[(0, 0), (1, 0), (1, 1), (0, 1)]], size=0.1)
from numba.np import arraymath
state = {"linalg_after_mesh": "scipy.linalg" in sys.modules, "have_blas": arraymath._HAVE_BLAS}
import numba
x = np.arange(12.0).reshape(3, 4) ** 1.5
dot = numba.njit(lambda a, b: np.dot(a, b))(x, x.T)
cov = numba.njit(lambda a: np.cov(a))(x)
state["dot"] = bool(np.allclose(dot, x @ x.T))
state["cov"] = bool(np.allclose(cov, np.cov(x)))
print(json.dumps(state))
"""


def test_numba_is_set_up_without_importing_scipy_linalg_and_blas_still_works():
    """The kernel's first use does not import ``scipy.linalg`` for numba's BLAS probe, numba's flag holds what
    the probe itself finds, and functions that use BLAS compile and run afterwards (they import it then)."""
    plain = subprocess.run(
        [sys.executable, "-c", "import json; from numba.np import arraymath; print(json.dumps(arraymath._HAVE_BLAS))"],
        capture_output=True, text=True, timeout=300, env=dict(os.environ), check=False)
    assert plain.returncode == 0, plain.stderr
    proc = subprocess.run([sys.executable, "-c", BLAS_CHILD], capture_output=True, text=True, timeout=900,
                          env=dict(os.environ), check=False)
    assert proc.returncode == 0, proc.stderr
    state = json.loads(proc.stdout.strip().splitlines()[-1])
    assert state == {"linalg_after_mesh": False, "have_blas": json.loads(plain.stdout), "dot": True, "cov": True}
