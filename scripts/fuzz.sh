#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ with Clang (in build-fuzz/) and runs
# each one, every reader of outside input: PCD scene files in the three
# encodings, PLY objects, model files and the dataset's text files.
#
#   scripts/fuzz.sh [SECONDS]     each target for SECONDS (default 60)
#   scripts/fuzz.sh --runs N      each target for N executions
#   scripts/fuzz.sh --seeds       rewrite the seed corpora fuzz/corpus/ with
#                                 the library's own writers (fuzz/make_seeds.cpp)
#
# Targets run side by side, one per core. Each starts from its committed
# seeds (fuzz/corpus/<target>/, only read) and its own working corpus in
# build-fuzz/corpus/<target>/ (kept between runs); a crash, leak, hang (5 s)
# or use of more than 2 GB leaves the input in build-fuzz/artifacts/ and
# fails the script. The last lines are one per target: executions, seconds,
# result. CI (scripts/test.sh) runs `scripts/fuzz.sh 30`.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SPATIALREL_FUZZ_BUILD_DIR:-$root/build-fuzz}"

mode=time
amount=60
case "${1:-}" in
  "") ;;
  --runs) mode=runs; amount="${2:?--runs needs a number}" ;;
  --seeds) mode=seeds ;;
  -h|--help) sed -n '2,18p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
  *) [[ "$1" =~ ^[0-9]+$ ]] || { echo "usage: scripts/fuzz.sh [SECONDS | --runs N | --seeds]" >&2; exit 2; }
     amount="$1" ;;
esac

bash "$root/scripts/install_deps.sh" --fuzz
CC=clang-14 CXX=clang++-14 cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DSPATIALREL_FUZZ=ON >/dev/null
cmake --build "$build" -j "$(nproc)"

if [ "$mode" = seeds ]; then
  rm -rf "$root/fuzz/corpus"
  "$build/fuzz/fuzz_make_seeds" "$root/fuzz/corpus"
  find "$root/fuzz/corpus" -type f | sort
  exit 0
fi

targets=(scene_pcd_ascii scene_pcd_binary scene_pcd_compressed object_ply model
         dataset_scenes dataset_labels dataset_split)
limit=(-max_total_time="$amount")
[ "$mode" = runs ] && limit=(-runs="$amount")
# The one known leak outside spatialrel is suppressed (see the file).
export LSAN_OPTIONS="suppressions=$root/scripts/lsan.supp:print_suppressions=0"
export ASAN_OPTIONS="detect_leaks=1"
mkdir -p "$build/artifacts" "$build/logs"

run_target() {
  local t="$1"
  mkdir -p "$build/corpus/$t"
  local start end rc=0
  start=$(date +%s%N)
  "$build/fuzz/fuzz_$t" "$build/corpus/$t" "$root/fuzz/corpus/$t" "${limit[@]}" \
    -timeout=5 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$build/artifacts/$t-" >"$build/logs/$t.log" 2>&1 || rc=$?
  end=$(date +%s%N)
  local runs
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$build/logs/$t.log")
  local result=ok
  [ "$rc" -eq 0 ] || result="FAILED (exit $rc, log $build/logs/$t.log)"
  printf '%-22s %10s executions %7.1f s  %s\n' "$t" "${runs:-?}" \
    "$(awk -v ns="$((end - start))" 'BEGIN { print ns / 1e9 }')" "$result" >"$build/logs/$t.summary"
  echo "$rc" >"$build/logs/$t.rc"
}

for t in "${targets[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge "$(nproc)" ]; do wait -n || true; done
  rm -f "$build/logs/$t.rc"
  run_target "$t" &
done
wait
failed=0
for t in "${targets[@]}"; do [ "$(cat "$build/logs/$t.rc" 2>/dev/null)" = 0 ] || failed=1; done

echo "fuzz targets ($mode ${amount}, each from fuzz/corpus/<target> and build-fuzz/corpus/<target>):"
for t in "${targets[@]}"; do cat "$build/logs/$t.summary"; done
if [ "$failed" -ne 0 ]; then
  # The report of each failed target, so that a CI log alone says what was
  # found (the artifact itself is printed in hex, up to 4 KiB).
  for t in "${targets[@]}"; do
    [ "$(cat "$build/logs/$t.rc" 2>/dev/null)" = 0 ] && continue
    echo "---- $t: end of $build/logs/$t.log" >&2
    grep -v '^#[0-9]' "$build/logs/$t.log" | grep -v 'pcl::PLYReader\|ignoring extra data' | tail -n 60 >&2 || true
    for a in "$build/artifacts/$t-"*; do
      [ -f "$a" ] || continue
      echo "---- $t: input $(basename "$a") ($(stat -c %s "$a") bytes)" >&2
      head -c 4096 "$a" | od -An -tx1 -v >&2
    done
  done
  echo "error: a fuzz target failed; its input is in $build/artifacts/" >&2
  exit 1
fi
