#!/usr/bin/env bash
# One CAD stack in a fresh virtual environment: install delvor with what the stack needs and run the CAD
# tests, the manifest test and the compile-ahead test (its kernel list holds the CAD layer's) in it.
# build123d 0.13 (OCP 8) and CadQuery 2.8 (OCP 7.9) cannot share one environment, so each gets its own.
#
#   bash .ci/cad_env.sh build123d [DIR]   # DIR defaults to .venv-build123d
#   bash .ci/cad_env.sh cadquery  [DIR]   # DIR defaults to .venv-cadquery
#
# The exit code is pytest's (or 2 for a usage error, or pip's if the installation fails).
# PYTHON chooses the interpreter (default python3); extra pytest arguments go in PYTEST_ARGS.
set -uo pipefail
cd "$(dirname "$0")/.."

STACK=${1:-}
case "$STACK" in
  build123d) EXTRAS='.[test,io,build123d]'; EXTRA_PKGS=(bd_warehouse) ;;
  cadquery)  EXTRAS='.[test,cadquery]';     EXTRA_PKGS=() ;;
  *) echo "usage: $0 build123d|cadquery [venv-dir]" >&2; exit 2 ;;
esac
VENV=${2:-.venv-$STACK}
PY=${PYTHON:-python3}

if [ -z "${NUMBA_CACHE_DIR:-}" ]; then
  NUMBA_CACHE_DIR="$(mktemp -d)"  # a fresh cache: numba does not see edits in other files
  export NUMBA_CACHE_DIR
fi

echo "== $STACK: creating $VENV"
"$PY" -m venv "$VENV" || exit $?
"$VENV/bin/python" -m pip install -q --upgrade pip || exit $?
"$VENV/bin/python" -m pip install -q -e "$EXTRAS" "${EXTRA_PKGS[@]}" || exit $?

shopt -s nullglob
TESTS=(tests/test_cad_*.py tests/test_manifest.py tests/test_precompile.py)
echo "== $STACK: pytest ${TESTS[*]}"
# shellcheck disable=SC2086
"$VENV/bin/python" -m pytest -q -p no:cacheprovider ${PYTEST_ARGS:-} "${TESTS[@]}"
exit $?
