#!/usr/bin/env bash
# Install delvor and run every test, in the two CAD environments (build123d and CadQuery pin different
# OCP versions and cannot share one). This is the README's test command; .ci/run calls it.
#
#   .venv-build123d : delvor[test,io,viz,cli,build123d] + bd_warehouse + scikit-fem -> the whole suite
#   .venv-cadquery  : delvor[test,cadquery]                                          -> the CAD and compile-ahead tests
set -uo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}

if [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null; then
  bash .ci/system_deps.sh || echo "warning: system libraries could not be installed" >&2
fi

status=0
# pip repeats one "Location ... is ignored" warning per package for this machine's unused find-links
quiet() { "$@" 2>&1 | grep -v "^WARNING: Location '.*' is ignored"; return "${PIPESTATUS[0]}"; }

echo "== build123d environment: the whole suite"
"$PY" -m venv .venv-build123d
.venv-build123d/bin/python -m pip install -q --upgrade pip 2>/dev/null
quiet .venv-build123d/bin/python -m pip install -q -e '.[test,io,viz,cli,build123d,examples,parallel]' bd_warehouse || status=1
# the kernels compiled into numba's cache first, in one process per CPU (the tests then load them)
.venv-build123d/bin/delvor compile || status=1
.venv-build123d/bin/python -m pytest -q -p no:cacheprovider tests || status=1

if [ -f .ci/cad_env.sh ]; then
  echo "== CadQuery environment: the CAD tests"
  quiet bash .ci/cad_env.sh cadquery .venv-cadquery || status=1
fi

exit $status
