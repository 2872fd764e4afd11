#!/usr/bin/env bash
# Table I by cross-validation: one model per split - the random
# and the object-disjoint splits of a dataset - trained with one schedule,
# each evaluated with spatialrel_eval on its own split's test scenes; writes
# the mean +- standard deviation over the splits of the learned metric's
# and the baseline's 3-out-of-5 and 5-out-of-5 accuracies as a markdown
# table.
#
#   scripts/cross_validate.sh DATASET_DIR WORK_DIR
#
# Resumable: a split whose model is finished (WORK_DIR/<kind>/model-K.done)
# is skipped, a checkpoint is resumed (bit-exactly); run the same command
# again after an interruption.
#
# Environment (defaults: the bundled model's schedule, data/models/README.md):
#   KINDS="random object"  SPLITS=1-15  ITERATIONS=4500  BATCH=32  RESOLUTION=64
#   LOSS=softmax  TRIPLETS=batch-all  OPTIMIZER=sgd  LR=0.003  SGDR_PERIOD=1500
#   SEED=1  PRECISION=bf16  THREADS=0 (the tool's default)  CHECKPOINT_EVERY=100
#   PARALLEL=none     one split after another, one process each
#   PARALLEL=data     each split as `mpirun -np PROCS spatialrel_train` (the
#                     same models as PARALLEL=none, bit for bit)
#   PARALLEL=splits   one MPI job of PROCS ranks, rank r training the splits
#                     r, r + PROCS, ... one process each (separate models in
#                     parallel)
#   PROCS=2  MPIRUN=mpirun  MPIRUN_ARGS (added to mpirun, e.g. --oversubscribe)
#   SPATIALREL_BUILD_DIR=build
#   TABLE_ONLY=1      train nothing: the table of the splits finished so far
#                     (its rows say "K of N splits")
# Output: WORK_DIR/table1.md, WORK_DIR/eval-<kind>.txt (per-split figures
# and their mean), WORK_DIR/<kind>/eval-K.txt (each split's evaluation,
# made when its training ends, with its confusion table).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SPATIALREL_BUILD_DIR:-$root/build}"
bin="$build/apps"
kinds="${KINDS:-random object}"
splits="${SPLITS:-1-15}"
parallel="${PARALLEL:-none}"
procs="${PROCS:-2}"
mpirun="${MPIRUN:-mpirun}"
schedule=(--iterations "${ITERATIONS:-4500}" --batch "${BATCH:-32}"
          --resolution "${RESOLUTION:-64}" --loss "${LOSS:-softmax}"
          --triplets "${TRIPLETS:-batch-all}" --optimizer "${OPTIMIZER:-sgd}"
          --lr "${LR:-0.003}" --sgdr-period "${SGDR_PERIOD:-1500}" --seed "${SEED:-1}"
          --precision "${PRECISION:-bf16}" --threads "${THREADS:-0}"
          --checkpoint-every "${CHECKPOINT_EVERY:-100}")

usage() { awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0" >&2; exit 2; }
[ $# -eq 2 ] || usage
dataset="$1"
work="$2"
[ -f "$dataset/labels.tsv" ] || { echo "error: $dataset: not a dataset (no labels.tsv)" >&2; exit 1; }
case "$parallel" in none|data|splits) ;; *) echo "error: PARALLEL=$parallel: none, data or splits" >&2; exit 2;; esac

# Split numbers from "1-15" or "1,3,5".
split_list() {
  local out=() part
  IFS=',' read -ra parts <<<"$1"
  for part in "${parts[@]}"; do
    if [[ "$part" =~ ^([0-9]+)-([0-9]+)$ ]]; then
      out+=($(seq "${BASH_REMATCH[1]}" "${BASH_REMATCH[2]}"))
    elif [[ "$part" =~ ^[0-9]+$ ]]; then
      out+=("$part")
    else
      echo "error: SPLITS=$1: use e.g. 1-15 or 1,2,3" >&2; exit 2
    fi
  done
  echo "${out[@]}"
}
read -ra split_numbers <<<"$(split_list "$splits")"

# Open MPI refuses to run as root without these (containers, CI).
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

# Evaluates the model of split $2 of kind $1 on that split's test scenes
# (WORK_DIR/<kind>/eval-K.txt, written through a temporary file). The table
# is made from these files, so a finished split's model is not needed again
# (runs/ commits the figures, not every model).
evaluate_split() {
  local kind="$1" k="$2" dir="$work/$1"
  "$bin/spatialrel_eval" --dataset "$dataset" --model "$dir/model-$k.srm" --splits "$k" \
      --kind "$kind" >"$dir/eval-$k.txt.tmp" 2>"$dir/eval-$k.log" || {
    echo "error: $kind split $k: spatialrel_eval failed, see $dir/eval-$k.log" >&2
    return 1
  }
  mv "$dir/eval-$k.txt.tmp" "$dir/eval-$k.txt"
}

# Trains (or resumes, or skips) the model of split $2 of kind $1.
train_split() {
  local kind="$1" k="$2" dir="$work/$1"
  local model="$dir/model-$k.srm" done_file="$dir/model-$k.done"
  mkdir -p "$dir"
  if [ -f "$done_file" ]; then
    echo "$kind split $k: finished earlier, skipped"
    # A finished split without its evaluation file is evaluated now (this
    # needs its model).
    [ -f "$dir/eval-$k.txt" ] || evaluate_split "$kind" "$k" || return 1
    return 0
  fi
  local resume=()
  [ -f "$model" ] && resume=(--resume)
  local cmd=("$bin/spatialrel_train" --dataset "$dataset" --split "$k" --splits "$kind"
             --out "$model" "${schedule[@]}" --log-seconds 300 "${resume[@]}")
  # shellcheck disable=SC2206  # MPIRUN_ARGS is a list of words
  if [ "$parallel" = data ]; then cmd=("$mpirun" -np "$procs" ${MPIRUN_ARGS:-} "${cmd[@]}"); fi
  echo "$kind split $k: training${resume:+ (resuming)}"
  "${cmd[@]}" >>"$dir/train-$k.log" 2>&1 || {
    echo "error: $kind split $k: spatialrel_train failed (status $?), see $dir/train-$k.log" >&2
    return 1
  }
  evaluate_split "$kind" "$k" || return 1
  touch "$done_file"
}

# A rank of PARALLEL=splits: the splits whose index i (over every kind and
# split of the run) has i % size == rank. Open MPI names the rank in
# OMPI_COMM_WORLD_RANK, MPICH and others in PMI_RANK.
if [ "${CROSS_VALIDATE_WORKER:-}" = 1 ]; then
  rank="${OMPI_COMM_WORLD_RANK:-${PMI_RANK:-0}}"
  size="${OMPI_COMM_WORLD_SIZE:-${PMI_SIZE:-1}}"
  # The tools this rank starts are jobs of their own (one process each), not
  # members of this job: without the launcher's variables MPI_Init makes them
  # singletons.
  for v in $(compgen -e | grep -E '^(OMPI_|PMIX_|PMI_)' | grep -v '^OMPI_ALLOW_RUN_AS_ROOT' || true); do
    unset "$v"
  done
  i=0
  for kind in $kinds; do
    for k in "${split_numbers[@]}"; do
      if [ $((i % size)) -eq "$rank" ]; then train_split "$kind" "$k"; fi
      i=$((i + 1))
    done
  done
  exit 0
fi

mkdir -p "$work"
start=$(date +%s)
if [ "${TABLE_ONLY:-0}" = 1 ]; then
  :  # the table of what is finished, nothing trained
elif [ "$parallel" = splits ]; then
  # The ranks read the same settings (one thread each unless THREADS says
  # otherwise); -x passes them to ranks on other machines too.
  export KINDS="$kinds" SPLITS="$splits" ITERATIONS="${ITERATIONS:-4500}" BATCH="${BATCH:-32}"
  export RESOLUTION="${RESOLUTION:-64}" LOSS="${LOSS:-softmax}" TRIPLETS="${TRIPLETS:-batch-all}"
  export OPTIMIZER="${OPTIMIZER:-sgd}" LR="${LR:-0.003}" SGDR_PERIOD="${SGDR_PERIOD:-1500}"
  export SEED="${SEED:-1}" PRECISION="${PRECISION:-bf16}" CHECKPOINT_EVERY="${CHECKPOINT_EVERY:-100}"
  export THREADS="${THREADS:-0}" PARALLEL SPATIALREL_BUILD_DIR="$build" CROSS_VALIDATE_WORKER=1
  [ "$THREADS" = 0 ] && THREADS=1
  exports=()
  for v in KINDS SPLITS ITERATIONS BATCH RESOLUTION LOSS TRIPLETS OPTIMIZER LR SGDR_PERIOD SEED \
           PRECISION CHECKPOINT_EVERY THREADS PARALLEL SPATIALREL_BUILD_DIR CROSS_VALIDATE_WORKER; do
    exports+=(-x "$v")
  done
  # shellcheck disable=SC2086  # MPIRUN_ARGS is a list of words
  "$mpirun" -np "$procs" ${MPIRUN_ARGS:-} "${exports[@]}" bash "$0" "$dataset" "$work"
  unset CROSS_VALIDATE_WORKER
else
  for kind in $kinds; do
    for k in "${split_numbers[@]}"; do train_split "$kind" "$k"; done
  done
fi
trained=$(( $(date +%s) - start ))

# Table I from the splits' own evaluations: mean and population standard
# deviation over the splits of each figure (each split's figure as
# spatialrel_eval printed it, to 0.1 %). TABLE_ONLY=1 skips the training and
# tables the splits finished so far.
rows=()
for kind in $kinds; do
  files=()
  for k in "${split_numbers[@]}"; do
    if [ -f "$work/$kind/model-$k.done" ] && [ -f "$work/$kind/eval-$k.txt" ]; then
      files+=("$work/$kind/eval-$k.txt")
    fi
  done
  [ ${#files[@]} -gt 0 ] || { echo "error: no finished $kind split under $work/$kind" >&2; exit 1; }
  # Line 2 of each file: split scenes learned-3/5 5/5 baseline-3/5 5/5 d_sim
  # d_dis. One pass writes eval-<kind>.txt (those lines and their means) and
  # prints the row's cells: scenes | learned 3/5 | 5/5 | baseline 3/5 | 5/5.
  cells="$(awk -v out="$work/eval-$kind.txt.tmp" '
    FNR == 2 && $1 !~ /^[0-9]+$/ { print "error: cannot read " FILENAME > "/dev/stderr"; bad = 1; exit 1 }
    FNR == 2 { n++; lines = lines $0 "\n"; for (c = 2; c <= 8; c++) { s[c] += $c; q[c] += $c * $c } }
    function m(c) { return s[c] / n }
    function sd(c) { v = q[c] / n - m(c) * m(c); return v > 0 ? sqrt(v) : 0 }
    END {
      if (bad) exit 1
      printf "split  scenes  learned 3/5  5/5   baseline 3/5  5/5   d_similar d_dissimilar\n%s", lines > out
      printf "mean   learned 3-out-of-5 %.1f %% +- %.1f, 5-out-of-5 %.1f %% +- %.1f\n", m(3), sd(3), m(4), sd(4) > out
      printf "       baseline 3-out-of-5 %.1f %% +- %.1f, 5-out-of-5 %.1f %% +- %.1f\n", m(5), sd(5), m(6), sd(6) > out
      printf "%.0f | %.1f ± %.1f %% | %.1f ± %.1f %% | %.1f ± %.1f %% | %.1f ± %.1f %%", m(2), m(3), sd(3), m(4), sd(4), m(5), sd(5), m(6), sd(6)
    }' "${files[@]}")" || exit 1
  mv "$work/eval-$kind.txt.tmp" "$work/eval-$kind.txt"
  name="$kind"; [ "$kind" = object ] && name="object-disjoint"
  count="${#files[@]}"; [ "$count" -eq "${#split_numbers[@]}" ] || count="$count of ${#split_numbers[@]}"
  noun=splits; [ "$count" = 1 ] && noun=split
  rows+=("| $count $name $noun | $cells |")
done

table="$work/table1.md"
{
  echo "| splits | test scenes per split (mean) | learned 3-out-of-5 | learned 5-out-of-5 | baseline 3-out-of-5 | baseline 5-out-of-5 |"
  echo "|---|---|---|---|---|---|"
  printf '%s\n' "${rows[@]}"
  echo
  echo "Mean ± standard deviation over the splits (population standard deviation), one model per split, k = 5 neighbours (spatialrel_eval)."
  echo "Dataset: $(basename "$dataset"); schedule: spatialrel_train ${schedule[*]}; PARALLEL=$parallel."
  # Each run of spatialrel_train logs "steps A -> B in X s"; a resumed split has several.
  total="$(for kind in $kinds; do for k in "${split_numbers[@]}"; do
             if [ -f "$work/$kind/model-$k.done" ]; then cat "$work/$kind/train-$k.log" 2>/dev/null || true; fi
           done; done |
           awk '/^train done/ { for (i = 1; i < NF; i++) if ($(i + 1) == "s;" ) t += $i } END { printf "%.0f", t }')"
  echo "Training time of the splits in the table, summed from their logs: ${total} s."
  if [ "${TABLE_ONLY:-0}" = 1 ]; then
    echo "Nothing trained by this invocation (TABLE_ONLY=1)."
  else
    echo "Training wall time of this invocation: ${trained} s (splits finished earlier were skipped)."
  fi
} >"$table.tmp"
mv "$table.tmp" "$table"
cat "$table"
