"""``delvor.precompile``: the signature list is what the mesher's calls compile, compiling it ahead into an
empty cache leaves those calls nothing to compile, and a failing worker process costs time, not kernels.

The two checks on real processes run :func:`delvor.precompile.workloads` in a fresh subprocess (this
process has compiled other signatures in other tests); the second one starts from an empty numba cache
of its own and takes as long as ``delvor compile`` does (about 45 s with two processes here).
"""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys

import pytest

import delvor._signatures
from delvor import cli, precompile
from delvor._signatures import SIGNATURES

CAD = importlib.util.find_spec("OCP") is not None

RECORD = r"""
import json
from delvor.precompile import _entry_points, workloads
workloads()
print(json.dumps(_entry_points()))
"""

AHEAD = r"""
import json
from delvor._diagnostics import kernel_dispatchers
from delvor.precompile import compile_kernels, workloads
report = compile_kernels(2)
before = kernel_dispatchers()
workloads()
after = kernel_dispatchers()
again = compile_kernels(2)
print(json.dumps({"first": vars(report), "again": vars(again), "before": before, "after": after}))
"""


def _run(code: str, env: dict) -> dict:
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=1800, env=env, check=False)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads(proc.stdout.strip().splitlines()[-1])


def _expected() -> dict:
    return {k: sorted(v["signatures"]) for k, v in SIGNATURES.items() if CAD or not k.startswith("delvor.cad.")}


def test_the_list_is_what_the_calls_compile():
    # with the cache warm: a kernel compiled as another's callee (a cold process) also holds that signature
    _run(RECORD, dict(os.environ))
    found = _run(RECORD, dict(os.environ))
    expected = _expected()
    missing = {k: v for k, v in found.items() if expected.get(k) != v}
    extra = sorted(set(expected) - set(found))
    assert not missing and not extra, (
        f"kernel signatures not in delvor/_signatures.py: {sorted(missing)}; listed but not compiled: {extra}; "
        "rewrite the list with: python -m delvor.precompile --record"
    )


def test_every_listed_signature_reads_back():
    ns = precompile._type_namespace()
    for key, entry in SIGNATURES.items():
        assert entry["signatures"], key
        for text in entry["signatures"]:
            assert repr(precompile.parse_signature(text, ns)) == text


def test_compiled_ahead_into_an_empty_cache_the_calls_compile_nothing(tmp_path):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    out = _run(AHEAD, env)
    first, again = out["first"], out["again"]
    assert first["processes"] == 2 and first["notes"] == []
    assert first["kernels"] == len(_expected()) and first["compiled"] == first["signatures"] > 0
    assert again["compiled"] == 0 and again["processes"] == 0  # the cache is complete: nothing to do
    compiled = sorted(k for k, (_, _, misses) in out["after"].items() if misses != out["before"].get(k, (0, 0, 0))[2])
    assert compiled == [], f"compiled by the calls after compile_kernels: {compiled}"
    loaded = sorted(k for k, (_, hits, _) in out["after"].items() if hits)
    assert loaded, "the calls loaded nothing from the cache the workers wrote"


def test_balance_gives_each_kernel_to_one_share():
    sigs = {f"m:k{i}": {"seconds": s, "signatures": []} for i, s in enumerate([5.0, 4.0, 3.0, 3.0, 2.0, 1.0, 0.5])}
    for n in (1, 2, 3, 10):
        shares = precompile._balance(list(sigs), sigs, n)
        assert sorted(k for s in shares for k in s) == sorted(sigs)
        assert len(shares) == min(n, len(sigs))
        loads = [sum(sigs[k]["seconds"] for k in s) for s in shares]
        assert max(loads) - min(loads) <= 5.0  # never more apart than the longest kernel


CHEAP = {
    "delvor.kernel.intersect:loop_areas": SIGNATURES["delvor.kernel.intersect:loop_areas"],
    "delvor.kernel.refine:seed_queue": SIGNATURES["delvor.kernel.refine:seed_queue"],
}


def test_a_worker_that_cannot_start_leaves_its_share_to_this_process(monkeypatch):
    monkeypatch.setattr(delvor._signatures, "SIGNATURES", CHEAP)
    monkeypatch.setattr(precompile, "_in_cache", lambda d, sig: False)  # as if the cache were empty
    monkeypatch.setattr(sys, "executable", "/nonexistent/python")
    report = precompile.compile_kernels(2)
    assert report.processes == 2 and report.kernels == 2 and report.signatures == report.compiled == 2
    assert len(report.notes) == 1 and "could not start" in report.notes[0]


def test_a_worker_that_fails_leaves_its_share_to_this_process(monkeypatch):
    monkeypatch.setattr(delvor._signatures, "SIGNATURES", CHEAP)
    monkeypatch.setattr(precompile, "_in_cache", lambda d, sig: False)
    monkeypatch.setenv("NUMBA_DISABLE_JIT", "1")  # the worker's kernels are plain functions: it fails
    report = precompile.compile_kernels(2)
    assert report.kernels == 2
    assert len(report.notes) == 1 and "failed" in report.notes[0], report.notes


def test_in_cache_tells_a_cached_signature_from_a_new_one():
    from delvor.kernel.intersect import loop_areas

    sig = precompile.parse_signature(CHEAP["delvor.kernel.intersect:loop_areas"]["signatures"][0])
    loop_areas.compile(sig)  # compiled or loaded: in the cache now
    assert precompile._in_cache(loop_areas, sig)
    from numba.core import types

    assert not precompile._in_cache(loop_areas, (types.Array(types.float32, 2, "C"), sig[1]))


def test_compile_command_reports_what_it_did(monkeypatch, capsys):
    monkeypatch.setattr(delvor._signatures, "SIGNATURES", CHEAP)
    for in_cache, expected in ((False, "2 compiled in 1 process, 0 in numba's cache already"),
                               (True, "all in numba's cache already")):
        monkeypatch.setattr(precompile, "_in_cache", lambda d, sig, v=in_cache: v)
        assert cli.main(["compile", "--jobs", "1"]) == 0
        out = capsys.readouterr().out
        assert out.startswith(f"delvor compile: 2 kernels, 2 signatures: {expected} ("), out


def test_a_signature_this_numba_cannot_read_is_left_to_its_first_call(monkeypatch):
    odd = dict(CHEAP)
    odd["delvor.kernel.topology:find_edge"] = {"seconds": 0.1, "signatures": ["(NoSuchType, int64)"]}
    monkeypatch.setattr(delvor._signatures, "SIGNATURES", odd)
    report = precompile.compile_kernels(1)
    assert report.kernels == 3 and report.compiled >= 1
    assert len(report.notes) == 1 and report.notes[0].startswith("delvor.kernel.topology:find_edge: not compiled")


def test_the_commands_mesh_even_when_compiling_ahead_fails(monkeypatch, capsys):
    def broken(jobs=0):
        raise OSError("no room left for the cache")

    monkeypatch.setattr(precompile, "compile_kernels", broken)
    cli._compile_first("mesh")  # warns and returns
    out = capsys.readouterr()
    assert "could not be compiled ahead (OSError: no room left for the cache)" in out.out and out.err == ""
    cli._compile_first("mesh", quiet=True)
    assert capsys.readouterr().out == ""


@pytest.mark.skipif(importlib.util.find_spec("build123d") is None, reason="needs build123d")
def test_a_first_run_note_goes_to_stdout_and_an_error_stays_one_line_on_stderr(monkeypatch, capsys, tmp_path):
    monkeypatch.setattr(
        precompile, "compile_kernels", lambda jobs=0: precompile.CompileReport(kernels=1, signatures=1, compiled=1,
                                                                               processes=2, seconds=0.5)
    )
    from build123d import Box, export_step

    export_step(Box(2, 2, 2), str(tmp_path / "box.step"))
    assert cli.main(["mesh", str(tmp_path / "box.step"), "-s", "1", "--faces", "999", "-o", str(tmp_path / "o.msh")]) == 1
    out = capsys.readouterr()
    assert out.out.startswith("delvor mesh: first run: 1 kernel signatures compiled into numba's cache in 2 processes")
    assert len(out.err.strip().splitlines()) == 1 and "999" in out.err
    assert not (tmp_path / "o.msh").exists()
