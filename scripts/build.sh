#!/usr/bin/env bash
# Configures and builds spatialrel in build/ (Release, Ninja). Extra arguments
# go to the CMake configure step, e.g. -DSPATIALREL_NATIVE=ON.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/install_deps.sh"
build="${SPATIALREL_BUILD_DIR:-$root/build}"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build "$build" -j "$(nproc)"
