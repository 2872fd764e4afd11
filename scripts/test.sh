#!/usr/bin/env bash
# The README's test command: installs the dependencies, builds everything
# and runs every test with CTest - unit tests, tool tests, and a consumer
# project built against the installed CMake package.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SPATIALREL_BUILD_DIR:-$root/build}"
bash "$root/scripts/build.sh"
ctest --test-dir "$build" --output-on-failure -j "$(nproc)" --timeout 600
