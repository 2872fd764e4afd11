#!/usr/bin/env bash
# The README's test command: installs the dependencies, builds everything
# and runs every test with CTest - unit tests, tool tests, and a consumer
# project built against the installed CMake package. Then it reruns the tests
# that read files from the source tree (label "fixtures") against a fresh
# `git clone` in a temporary folder outside this tree, so a fixture that was
# never committed or a path leading out of the repository fails the run.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SPATIALREL_BUILD_DIR:-$root/build}"
bash "$root/scripts/build.sh"
ctest --test-dir "$build" --output-on-failure -j "$(nproc)" --timeout 600

if ! git -C "$root" rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  echo "error: $root is not a git checkout; the standalone-clone check needs one" >&2
  exit 1
fi
clone_parent="$(mktemp -d "${TMPDIR:-/tmp}/spatialrel-clone.XXXXXX")"
trap 'rm -rf "$clone_parent"' EXIT
git clone --quiet "$root" "$clone_parent/spatialrel"
[ ! -e "$clone_parent/shared" ] || { echo "error: $clone_parent/shared exists" >&2; exit 1; }
echo "standalone-clone check: the fixture tests against a clone of HEAD in $clone_parent"
SPATIALREL_TEST_SOURCE_DIR="$clone_parent/spatialrel" \
  ctest --test-dir "$build" --output-on-failure -j "$(nproc)" --timeout 600 -L fixtures
