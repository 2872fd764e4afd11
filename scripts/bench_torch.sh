#!/usr/bin/env bash
# Side-by-side timing of the metric network: PyTorch (CPU, 2 threads, the
# shared reference script) and spatialrel's bench/nn_bench, in one run on
# the same machine. PyTorch is only a measuring stick: it is installed into
# a virtual environment OUTSIDE the repository and never used by the build.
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

if ! "$venv/bin/python" -c "import torch" 2>/dev/null; then
  echo "installing torch (CPU wheel from PyPI) into $venv ..." >&2
  python3 -m venv "$venv"
  "$venv/bin/pip" install --quiet --upgrade pip
  "$venv/bin/pip" install --quiet torch
fi

out="$(mktemp -d "${TMPDIR:-/tmp}/spatialrel-bench.XXXXXX")"
trap 'rm -rf "$out"' EXIT

echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)" >&2
echo "running PyTorch ($threads threads) ..." >&2
OMP_NUM_THREADS="$threads" /usr/bin/time -v "$venv/bin/python" "$script" "$threads" \
  >"$out/torch.txt" 2>"$out/torch.time"

# One process per task, so that each peak RSS belongs to that task alone.
for task in forward/1 forward/64 train_step imitation_step; do
  echo "running nn_bench $task ..." >&2
  OMP_NUM_THREADS="$threads" "$bench" --benchmark_filter="^$task" --benchmark_format=csv \
    2>/dev/null | grep -E "^\"?$task" >>"$out/ours.csv" || true
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)" >&2

torch_value() { awk -v k="$1" '$1 == k { print $2 }' "$out/torch.txt"; }
# CSV columns of Google Benchmark: name,iterations,real_time,cpu_time,time_unit,
# bytes_per_second,items_per_second,label,error_occurred,error_message,<counters...>
ours_counter() {
  python3 - "$out/ours.csv" "$1" "$2" <<'PY'
import csv, sys
path, task, counter = sys.argv[1:]
header = ["name", "iterations", "real_time", "cpu_time", "time_unit", "bytes_per_second",
          "items_per_second", "label", "error_occurred", "error_message"]
for row in csv.reader(open(path)):
    if row and row[0].startswith(task):
        extra = row[len(header):]
        # counters are written in alphabetical order: GFLOP/s, ms_per_scene|ms_per_step, peak_rss_MiB
        names = ["GFLOP/s", "ms", "peak_rss_MiB"]
        values = dict(zip(names, extra))
        print(values.get(counter, "?"))
        break
PY
}

printf '\n%-34s %12s %12s %10s %14s\n' "task ($threads threads)" "PyTorch ms" "ours ms" "ours GF/s" "ours peak MiB"
row() {
  printf '%-34s %12s %12.2f %10.1f %14.0f\n' "$1" "$(torch_value "$2")" \
    "$(ours_counter "$3" ms)" "$(ours_counter "$3" GFLOP/s)" "$(ours_counter "$3" peak_rss_MiB)"
}
row "forward, batch 1 (ms/scene)" forward_b1_ms_per_scene "forward/1/"
row "forward, batch 64 (ms/scene)" forward_b64_ms_per_scene "forward/64/"
row "train step, 32 triplets (ms/scene)" train_step_32triplets_ms_per_scene "train_step/32"
row "imitation step (ms)" imitation_step_ms "imitation_step"
printf '\nPyTorch peak RSS (whole script): %s MiB\n' \
  "$(awk '/Maximum resident set size/ { printf "%.0f", $NF / 1024 }' "$out/torch.time")"
printf 'ours: kernels %s\n' "$(awk -F, 'NR == 1 { gsub(/"/, "", $8); print $8 }' "$out/ours.csv")"
