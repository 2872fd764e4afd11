#!/usr/bin/env bash
# Checks the Python package as a user gets it: a fresh `git clone` of HEAD,
# a new venv, `pip install .` (scikit-build-core builds the whole library
# into the module: minutes), then `import spatialrel; spatialrel.Model.load()`
# and the pytest suite of tests/python against the installed package (the
# tests that need the C++ tools skip: the wheel has none). Not part of
# scripts/test.sh, which tests the package of the normal build.
#
#   scripts/test_python_package.sh [--keep] [--no-tests]
#     --keep      keep the temporary folder (clone, venv) and print its path
#     --no-tests  only install and import
#   PYTHON=python3.12 scripts/...   the interpreter of the venv (default python3)
#
# pip fetches scikit-build-core, pybind11 and numpy (and pytest for the
# tests) from the package index; the C++ dependencies are the system's
# (scripts/install_deps.sh).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
keep=0
tests=1
for arg in "$@"; do
  case "$arg" in
    --keep) keep=1 ;;
    --no-tests) tests=0 ;;
    *) echo "usage: $0 [--keep] [--no-tests]" >&2; exit 2 ;;
  esac
done
python="${PYTHON:-python3}"

work="$(mktemp -d "${TMPDIR:-/tmp}/spatialrel-python.XXXXXX")"
if [ "$keep" = 1 ]; then
  echo "keeping $work"
else
  trap 'rm -rf "$work"' EXIT
fi
git clone --quiet "$root" "$work/spatialrel"
cd "$work/spatialrel"
echo "python package check: $(git log -1 --format='%h %s') in $work"
"$python" -m venv "$work/v"
"$work/v/bin/pip" install --quiet .
# Outside the clone, so that the installed package is the one imported.
cd "$work"
"$work/v/bin/python" -c 'import spatialrel; m = spatialrel.Model.load(); print("imported", spatialrel.__file__, "and loaded", m)'
if [ "$tests" = 1 ]; then
  "$work/v/bin/pip" install --quiet pytest
  "$work/v/bin/python" -m pytest -q -rs -p no:cacheprovider "$work/spatialrel/tests/python"
fi
echo "python package check: passed"
