#!/usr/bin/env bash
# Trains (or resumes) the bundled default model on the generated dataset and
# evaluates it. Every step can be interrupted (Ctrl-C checkpoints) and run
# again: training resumes where it stopped, with the same weights as an
# uninterrupted run.
#
#   scripts/train_default_model.sh [WORK_DIR]   (default: build/default-model)
#
# Two stages (data/models/README.md): the split-1 model (model-random.srm),
# then that model fine-tuned on every scene of the dataset (default.srm, the
# bundled model: its test is other seeds' scenes).
#
# Environment: ITERATIONS (default 4500), SPLIT (default 1; 0 = all scenes),
# SPLITS (random or object, default random), THREADS (default 2; the weights
# do not depend on it), FINETUNE_ITERATIONS (default 600; 0 skips the second
# stage).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SPATIALREL_BUILD_DIR:-$root/build}"
work="${1:-$build/default-model}"
iterations="${ITERATIONS:-4500}"
split="${SPLIT:-1}"
kind="${SPLITS:-random}"
threads="${THREADS:-2}"
bin="$build/apps"
bash "$root/scripts/build.sh"
mkdir -p "$work"

[ -f "$work/synth-seed1/labels.tsv" ] || "$bin/spatialrel_synth" --out "$work/synth-seed1" --seed 1
model="$work/model-$kind.srm"
if [ "$split" = 0 ]; then which=(--all); else which=(--split "$split"); fi
resume=()
[ -f "$model" ] && resume=(--resume)
"$bin/spatialrel_train" --dataset "$work/synth-seed1" "${which[@]}" --splits "$kind" \
    --out "$model" --iterations "$iterations" --batch 32 --resolution 64 --loss softmax \
    --triplets batch-all --optimizer sgd --lr 0.003 --sgdr-period 1500 --seed 1 \
    --threads "$threads" --checkpoint-every 100 "${resume[@]}"

if [ "$split" != 0 ]; then
  "$bin/spatialrel_eval" --dataset "$work/synth-seed1" --model "$model" --splits "$split" \
      --kind "$kind" --plot "$work/embedding_${kind}_split$split.png"
fi
# Stage 2: every scene of seed 1, starting from the stage-1 weights; one
# cosine period from half the learning rate, other sampling (seed 2).
finetune="${FINETUNE_ITERATIONS:-600}"
if [ "$finetune" != 0 ]; then
  final="$work/default.srm"
  resume=()
  [ -f "$final" ] && resume=(--resume)
  "$bin/spatialrel_train" --dataset "$work/synth-seed1" --all --out "$final" --init "$model" \
      --iterations "$finetune" --batch 32 --resolution 64 --loss softmax \
      --triplets batch-all --optimizer sgd --lr 0.0015 --sgdr-period "$finetune" --seed 2 \
      --threads "$threads" --checkpoint-every 100 "${resume[@]}"
  model="$final"
fi
# Other seeds: scenes and object samples the model has never seen.
for seed in 2 3 4 5; do
  [ -f "$work/synth-seed$seed/labels.tsv" ] ||
      "$bin/spatialrel_synth" --out "$work/synth-seed$seed" --seed "$seed" --no-examples
  "$bin/spatialrel_eval" --dataset "$work/synth-seed$seed" --model "$model" --all-scenes \
      --plot "$work/embedding_seed$seed.png"
done
