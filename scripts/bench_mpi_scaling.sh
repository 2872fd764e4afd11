#!/usr/bin/env bash
# Steps per second of spatialrel_train with the bundled model's schedule
# (data/models/README.md) for: 1 process x 1 thread, 1 process x 2 threads,
# 2 MPI processes x 1 thread. Prints one line per configuration with the
# training time the tool reports (start-up and loading excluded) and
# /proc/loadavg before and after, which tells whether other work shared the
# cores.
#
#   scripts/bench_mpi_scaling.sh [WORK_DIR]     (default: build/bench-mpi)
#
# Environment: STEPS (default 200), PRECISION (default bf16), CONFIGS
# (default "1x1 1x2 2x1"; PxT = P processes x T threads).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SPATIALREL_BUILD_DIR:-$root/build}"
work="${1:-$build/bench-mpi}"
steps="${STEPS:-200}"
precision="${PRECISION:-bf16}"
configs="${CONFIGS:-1x1 1x2 2x1}"
bin="$build/apps"
mkdir -p "$work"
[ -f "$work/synth-seed1/labels.tsv" ] || "$bin/spatialrel_synth" --out "$work/synth-seed1" --seed 1 >/dev/null
# Open MPI refuses root without these (containers, CI).
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
for c in $configs; do
  p="${c%x*}"; t="${c#*x}"
  model="$work/model-$c.srm"
  rm -f "$model"
  cmd=("$bin/spatialrel_train" --dataset "$work/synth-seed1" --split 1 --out "$model"
       --iterations "$steps" --batch 32 --resolution 64 --loss softmax --triplets batch-all
       --optimizer sgd --lr 0.003 --sgdr-period 1500 --seed 1 --threads "$t"
       --checkpoint-every 100 --precision "$precision" --log-seconds 600)
  # One process runs without mpirun (no core binding); P > 1 with mpirun's
  # default binding of one core per rank.
  if [ "$p" -gt 1 ]; then cmd=(mpirun --oversubscribe -np "$p" "${cmd[@]}"); fi
  before="$(cut -d' ' -f1 /proc/loadavg)"
  # CPU time (user + system) of the tool and its ranks, start-up included.
  log="$(/usr/bin/time -f '%U %S' -o "$work/cpu-$c.txt" "${cmd[@]}" 2>&1 >/dev/null)"
  after="$(cut -d' ' -f1 /proc/loadavg)"
  seconds="$(sed -n 's/.*steps 0 -> [0-9]* in \([0-9.e+]*\) s.*/\1/p' <<<"$log" | tail -1)"
  cpu="$(tail -1 "$work/cpu-$c.txt" | awk '{ print $1 + $2 }')"
  awk -v c="$c" -v s="$seconds" -v n="$steps" -v b="$before" -v a="$after" -v pr="$precision" \
      -v cpu="$cpu" \
    'BEGIN { printf "%s (processes x threads) %s: %d steps in %.1f s = %.3f steps/s (%.3f s/step), CPU %.1f s (%.3f s/step with start-up), load %s -> %s\n", c, pr, n, s, n / s, s / n, cpu, cpu / n, b, a }'
done
