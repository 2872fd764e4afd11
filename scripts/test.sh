#!/usr/bin/env bash
# The README's test command (what CI runs), in four parts:
#  1. installs the dependencies, builds everything (build/) and runs every
#     test with CTest - unit tests, tool tests, and a consumer project built
#     against the installed CMake package;
#  2. reruns the tests that read files from the source tree (label
#     "fixtures") against a fresh `git clone` in a temporary folder outside
#     this tree, so a fixture that was never committed or a path leading out
#     of the repository fails the run;
#  3. the fast part of the AddressSanitizer + UndefinedBehaviorSanitizer
#     suite (build-asan/): the library and the unit-test binaries listed in
#     $fast_sanitized below, chosen by their measured time under the
#     sanitizers (docs/results/testing.md);
#  4. every libFuzzer target for 30 seconds (scripts/fuzz.sh 30).
#
#   scripts/test.sh --sanitize   instead: the whole suite under the
#                                sanitizers (slow; not part of CI)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SPATIALREL_BUILD_DIR:-$root/build}"
asan_build="${SPATIALREL_ASAN_BUILD_DIR:-$root/build-asan}"

# What the sanitizer runs share. Leaks are errors (LeakSanitizer), except the
# one of a third-party library that scripts/lsan.supp explains; UBSan aborts
# on the first report (-fno-sanitize-recover), with a stack trace.
export ASAN_OPTIONS="detect_leaks=1:strict_string_checks=1:check_initialization_order=1"
export LSAN_OPTIONS="suppressions=$root/scripts/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1"

configure_asan() {
  cmake -S "$root" -B "$asan_build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DSPATIALREL_SANITIZE=ON \
    -DSPATIALREL_BUILD_BENCHMARKS=OFF "$@" >/dev/null
}

if [ "${1:-}" = "--sanitize" ]; then
  bash "$root/scripts/install_deps.sh"
  configure_asan
  cmake --build "$asan_build" -j "$(nproc)"
  # The install test builds a project against the installed library without
  # the sanitizer runtime, which an instrumented libspatialrel cannot load.
  ctest --test-dir "$asan_build" --output-on-failure -j "$(nproc)" --timeout 3600 -E '^install\.'
  exit 0
fi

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

# The unit-test binaries that run in seconds under the sanitizers and between
# them reach every reader of outside input, the projection and the network.
fast_sanitized=(core_test cli_test dataset_test io_test transform_test projection_test
                nn_layers_test)
echo "sanitizers: ${fast_sanitized[*]} under ASan + UBSan (scripts/test.sh --sanitize runs them all)"
configure_asan
cmake --build "$asan_build" -j "$(nproc)" --target "${fast_sanitized[@]}"
pattern="^($(IFS='|'; echo "${fast_sanitized[*]}"))\\."
ctest --test-dir "$asan_build" --output-on-failure -j "$(nproc)" --timeout 600 -R "$pattern"

bash "$root/scripts/fuzz.sh" 30
