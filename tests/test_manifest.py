"""plugin_manifest.toml: static, import-free, consistent with the package it describes."""

from __future__ import annotations

import importlib
import subprocess
import sys
from importlib.metadata import entry_points
from pathlib import Path

import pytest

try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11
    tomllib = pytest.importorskip("tomli")

import delvor
from delvor import _manifest

ROOT = Path(__file__).resolve().parent.parent
SOURCE = ROOT / "plugin_manifest.toml"
SPDX_SIMPLE = {
    "MIT",
    "Apache-2.0",
    "BSD-3-Clause",
    "BSD-2-Clause",
    "MPL-2.0",
    "LGPL-2.1-or-later",
    "GPL-3.0-or-later",
}


@pytest.fixture(scope="module")
def manifest():
    return delvor.plugin_manifest()


@pytest.fixture(scope="module")
def pyproject():
    with open(ROOT / "pyproject.toml", "rb") as f:
        return tomllib.load(f)


def test_manifest_is_readable_at_run_time_and_equals_the_file(manifest):
    with open(_manifest.path(), "rb") as f:
        assert tomllib.load(f) == manifest
    if SOURCE.is_file():
        with open(SOURCE, "rb") as f:
            assert tomllib.load(f) == manifest
    # a fresh copy each call: callers cannot change the cached one
    manifest2 = delvor.plugin_manifest()
    manifest2["id"] = "changed"
    assert delvor.plugin_manifest()["id"] == "delvor"


def test_manifest_reads_without_importing_delvor():
    code = (
        "import sys, tomllib\n"
        f"m = tomllib.load(open({str(_manifest.path())!r}, 'rb'))\n"
        "assert 'delvor' not in sys.modules and 'numpy' not in sys.modules\n"
        "print(m['id'])\n"
    )
    if sys.version_info < (3, 11):
        code = code.replace("import sys, tomllib", "import sys, tomli as tomllib")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "delvor"


def test_identity_version_and_licence(manifest, pyproject):
    assert manifest["schema_version"] == 1
    assert manifest["id"] == "delvor" == delvor.__name__
    assert manifest["version"] == delvor.__version__ == pyproject["project"]["version"]
    assert manifest["license"] == pyproject["project"]["license"]
    assert manifest["license"] in SPDX_SIMPLE
    assert manifest["python"] == pyproject["project"]["requires-python"]


def test_hosts_have_version_ranges_and_extras(manifest, pyproject):
    names = {h["name"] for h in manifest["hosts"]}
    assert {"build123d", "cadquery", "OCP"} <= names
    extras = pyproject["project"]["optional-dependencies"]
    for h in manifest["hosts"]:
        assert h["versions"].startswith((">", "<", "=", "~", "!"))
        assert h["activate"]
        if "extra" in h:
            assert h["extra"] in extras
            assert any(dep.startswith(h["import"]) for dep in extras[h["extra"]])


def test_functions_exist(manifest):
    for fn in manifest["functions"]:
        module, _, attr = fn["name"].rpartition(".")
        try:
            obj = importlib.import_module(module)
        except ImportError:
            # delvor.build123d / delvor.SurfaceMesh.to_2d: resolve step by step, host libraries may be absent
            parts = fn["name"].split(".")
            obj = importlib.import_module(parts[0])
            for p in parts[1:-1]:
                try:
                    obj = getattr(obj, p)
                except AttributeError:
                    try:
                        obj = importlib.import_module(f"{obj.__name__}.{p}")
                    except ImportError as exc:
                        pytest.skip(f"{fn['name']}: {exc}")
            attr = parts[-1]
        assert callable(getattr(obj, attr)), fn["name"]
        assert fn["returns"] and fn["signature"].startswith(attr + "(")


def test_mesh_signature_matches(manifest):
    import inspect

    (entry,) = [f for f in manifest["functions"] if f["name"] == "delvor.mesh"]
    from delvor.cad.assemble import mesh

    params = [p for p in inspect.signature(mesh).parameters if p != "kernel_options"]
    for p in params:
        assert p in entry["signature"], p


def test_cadquery_methods_are_registered(manifest):
    pytest.importorskip("cadquery")
    import cadquery as cq

    importlib.import_module("delvor.cadquery")
    for m in manifest["cadquery_methods"]:
        cls = getattr(cq, m["class"].split(".")[-1])
        assert callable(getattr(cls, m["name"])), m
        assert m["activate"] == "import delvor.cadquery"
        assert m["name"][0].islower() and not m["name"].islower()  # camelCase


def test_export_formats_match_the_writers(manifest):
    io = pytest.importorskip("delvor.io")
    declared = set(manifest["export"]["formats"])
    assert declared <= {f.lstrip(".") for f in io.formats()}
    assert set(manifest["export"]["tagged_formats"]) <= declared


def test_capabilities(manifest):
    cap = manifest["capabilities"]
    assert cap["cell_types"] == ["triangle"]
    assert cap["conforming"] is True
    assert "face_ids" in cap["tags"] and "edge_ids" in cap["tags"]


def test_entry_points_are_declared(pyproject):
    eps = pyproject["project"]["entry-points"]
    assert eps["cadquery.plugins"]["delvor"] == "delvor.cadquery"
    assert eps["build123d.plugins"]["delvor"] == "delvor.build123d"
    assert eps["cad.plugin_manifest"]["delvor"] == "delvor._manifest:load"
    # the wheel carries the manifest inside the package
    force = pyproject["tool"]["hatch"]["build"]["targets"]["wheel"]["force-include"]
    assert force["plugin_manifest.toml"] == "delvor/plugin_manifest.toml"


def test_installed_entry_point_loads_the_manifest():
    found = [ep for ep in entry_points(group="cad.plugin_manifest") if ep.name == "delvor"]
    if not found:
        pytest.skip("delvor was installed before the cad.plugin_manifest entry point existed: reinstall it")
    assert found[0].load()() == delvor.plugin_manifest()
