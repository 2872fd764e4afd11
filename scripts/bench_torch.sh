#!/usr/bin/env bash
# Side-by-side timing of the metric network in one run on the same machine:
# PyTorch on the CPU in fp32 and in its fastest CPU mode (bf16 autocast,
# channels-last, oneDNN; bench/torch_reference.py), and spatialrel's
# bench/nn_bench in fp32 and bf16, with the peak memory of each task and the
# share of the AMX ceiling (bench/nn_bench's amx_peak, measured in the same
# run). PyTorch is only a measuring stick: it is installed into a virtual
# environment OUTSIDE the repository and never used by the build. Without
# network access for the install the script says so and reports ours only.
#
# Usage: scripts/bench_torch.sh [BUILD_DIR]   (default: build)
# Environment:
#   THREADS      threads for both sides (default 2)
#   TORCH_VENV   where the venv lives (default ${TMPDIR:-/tmp}/spatialrel-torch-venv)
#   TORCH_SCRIPT the reference script (default <repo>/bench/torch_reference.py)
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$repo/build}"
threads="${THREADS:-2}"
venv="${TORCH_VENV:-${TMPDIR:-/tmp}/spatialrel-torch-venv}"
script="${TORCH_SCRIPT:-$repo/bench/torch_reference.py}"
bench="$build/bench/nn_bench"

case "$venv" in
  "$repo"/*) echo "error: the venv must live outside the repository ($venv)" >&2; exit 2 ;;
esac
[ -x "$bench" ] || { echo "error: $bench not built (cmake --build $build --target nn_bench)" >&2; exit 2; }
[ -f "$script" ] || { echo "error: reference script $script not found" >&2; exit 2; }

have_torch=1
if ! "$venv/bin/python" -c "import torch" 2>/dev/null; then
  echo "installing torch (PyPI) into $venv ..." >&2
  if ! { python3 -m venv "$venv" && "$venv/bin/pip" install --quiet --upgrade pip &&
         "$venv/bin/pip" install --quiet torch; } >&2; then
    echo "PyTorch could not be installed (no network?): reporting spatialrel only" >&2
    have_torch=0
  fi
fi

out="$(mktemp -d "${TMPDIR:-/tmp}/spatialrel-bench.XXXXXX")"
trap 'rm -rf "$out"' EXIT

echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)" >&2
peak_mib() { awk '/Maximum resident set size/ { printf "%.0f", $NF / 1024 }' "$1"; }
if [ "$have_torch" = 1 ]; then
  # One process per mode, so that each peak RSS belongs to that mode alone.
  for mode in fp32 bf16; do
    echo "running PyTorch $mode ($threads threads) ..." >&2
    OMP_NUM_THREADS="$threads" /usr/bin/time -v "$venv/bin/python" "$script" "$threads" "$mode" \
      >"$out/torch_$mode.txt" 2>"$out/torch_$mode.time"
  done
fi

# One process per task, for the same reason.
tasks="forward/fp32/1/ forward/bf16/1/ forward/fp32/64/ forward/bf16/64/ train_step/fp32/ \
train_step/bf16/ imitation_step/fp32 imitation_step/bf16 amx_peak"
for task in $tasks; do
  echo "running nn_bench $task ..." >&2
  OMP_NUM_THREADS="$threads" "$bench" --benchmark_filter="^$task" --benchmark_format=csv \
    2>/dev/null | grep -E "^\"?$task" >>"$out/ours.csv" || true
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)" >&2

torch_value() { [ "$have_torch" = 1 ] && awk -v k="$1" '$1 == k { print $2 }' "$out/torch_$2.txt" || echo "-"; }
# A counter of a row of Google Benchmark's CSV (columns name, iterations,
# real_time, cpu_time, time_unit, bytes_per_second, items_per_second, label,
# error_occurred, error_message, then the counters in alphabetical order).
ours() {
  python3 - "$out/ours.csv" "$1" "$2" <<'PY'
import csv, sys
path, task, what = sys.argv[1:]
fixed = 10
for row in csv.reader(open(path)):
    if not row or not row[0].startswith(task):
        continue
    if what == "label":
        print(row[7]); break
    counters = row[fixed:]
    # amx_peak: GFLOP/s, threads; the others: GFLOP/s, ms_per_*, peak_rss_MiB
    names = ["GFLOP/s", "threads"] if task.startswith("amx_peak") else ["GFLOP/s", "ms", "peak_rss_MiB"]
    value = dict(zip(names, counters)).get(what, "")
    print(value if value else "-"); break
else:
    print("-")
PY
}

peak="$(ours amx_peak GFLOP/s)"
printf '\n%-36s %9s %9s %9s %9s %8s %8s %9s %9s\n' "task ($threads threads)" "torch" "torch" "ours" "ours" \
  "ours" "ours" "ours" "AMX"
printf '%-36s %9s %9s %9s %9s %8s %8s %9s %9s\n' "" "fp32" "bf16 CL" "fp32" "bf16" "fp32 MiB" "bf16 MiB" \
  "bf16 GF/s" "share"
# One task: PyTorch's key in its fp32 and bf16 output (its bf16 keys have
# "_bf16" before the unit), our benchmark in fp32 and bf16.
# A number with `digits` decimals, or "-" for a missing one (a task that
# failed leaves its columns empty instead of ending the table).
num() { python3 -c "import sys; print('%.*f' % (int(sys.argv[2]), float(sys.argv[1])))" "$1" "$2" 2>/dev/null || echo -; }
row_pair() {
  local label="$1" key32="$2" key16="$3" ours32="$4" ours16="$5" gf share
  gf="$(ours "$ours16" GFLOP/s)"
  share="$(python3 -c "import sys; g, p = sys.argv[1:]; print('%.1f %%' % (100 * float(g) / float(p)))" \
           "$gf" "$peak" 2>/dev/null || echo -)"
  printf '%-36s %9s %9s %9s %9s %8s %8s %9s %9s\n' "$label" "$(torch_value "$key32" fp32)" \
    "$(torch_value "$key16" bf16)" "$(num "$(ours "$ours32" ms)" 2)" "$(num "$(ours "$ours16" ms)" 2)" \
    "$(num "$(ours "$ours32" peak_rss_MiB)" 0)" "$(num "$(ours "$ours16" peak_rss_MiB)" 0)" \
    "$(num "$gf" 0)" "$share"
}
row_pair "forward, batch 1 (ms/scene)" forward_b1_ms_per_scene forward_b1_bf16_ms_per_scene \
  forward/fp32/1/ forward/bf16/1/
row_pair "forward, batch 64 (ms/scene)" forward_b64_ms_per_scene forward_b64_bf16_ms_per_scene \
  forward/fp32/64/ forward/bf16/64/
row_pair "train step, 32 triplets (ms/scene)" train_step_32triplets_ms_per_scene \
  train_step_32triplets_bf16_ms_per_scene train_step/fp32/ train_step/bf16/
row_pair "imitation step (ms)" imitation_step_ms imitation_step_bf16_ms imitation_step/fp32 \
  imitation_step/bf16
echo
if [ "$have_torch" = 1 ]; then
  printf 'PyTorch peak RSS (whole script): fp32 %s MiB, bf16 %s MiB\n' \
    "$(peak_mib "$out/torch_fp32.time")" "$(peak_mib "$out/torch_bf16.time")"
fi
printf 'ours: kernels %s (fp32), %s (bf16); AMX ceiling in this run: %s GFLOP/s on %s threads\n' \
  "$(ours forward/fp32/1/ label)" "$(ours forward/bf16/1/ label)" "$peak" "$(ours amx_peak threads)"
