#!/usr/bin/env bash
# Installs the Debian packages spatialrel builds against (Debian 12 "bookworm").
# Idempotent: a machine that already has them only pays for `dpkg -s`.
#   --fuzz   also Clang 14 with libFuzzer and its OpenMP runtime, for
#            scripts/fuzz.sh (the library itself builds with GCC)
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libpcl-dev libopencv-dev libassimp-dev libcgal-dev
  libceres-dev libgtest-dev libgmock-dev libbenchmark-dev
  nlohmann-json3-dev libcli11-dev libbullet-dev
  libopenmpi-dev openmpi-bin
  # the Python package (python/, docs/python.md) and its tests; python3-venv
  # and python3-pip for `pip install .` (scripts/test_python_package.sh)
  python3-dev pybind11-dev python3-numpy python3-pytest python3-venv python3-pip
)
if [ "${1:-}" = "--fuzz" ]; then
  packages+=(clang-14 libclang-rt-14-dev libomp-14-dev)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
