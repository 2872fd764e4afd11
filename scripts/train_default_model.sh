#!/usr/bin/env bash
# Trains (or resumes) the bundled default model on the generated dataset and
# evaluates it. Every step can be interrupted (Ctrl-C checkpoints) and run
# again: training resumes where it stopped, with the same weights as an
# uninterrupted run.
#
#   scripts/train_default_model.sh [WORK_DIR]   (default: build/default-model)
#
# Six stages (data/models/README.md): the split-1 model (model-random.srm),
# that model fine-tuned on every scene of the dataset (model-all.srm), both
# role-blind as in the paper; then fine-tuned on every scene keeping the
# roles (default.srm); then with same-object contrasts on a dataset with
# same-object groups (default-contrasts.srm); then on the catalogue and 200
# random objects of the seven families together, with same-object groups
# (default-shapes.srm); then on the same scenes with lean near misses and
# pose contrasts (default-poses.srm, the bundled model: its test is other
# seeds' scenes and other random shapes).
#
# Environment: ITERATIONS (default 4500), SPLIT (default 1; 0 = all scenes),
# SPLITS (random or object, default random), THREADS (default 2; the weights
# do not depend on it), FINETUNE_ITERATIONS (default 600; 0 skips the second
# and later stages), ROLES_ITERATIONS (default 600; 0 skips the third and
# fourth), CONTRAST_ITERATIONS (default 600; 0 skips the fourth and fifth),
# SHAPES_ITERATIONS (default 900; 0 skips the fifth and sixth),
# POSE_ITERATIONS (default 600; 0 skips the sixth).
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

# A dataset without labels.tsv's base column (written by an older generator)
# is made again: the third stage needs the base objects.
head -n 1 "$work/synth-seed1/labels.tsv" 2>/dev/null | grep -q base ||
    "$bin/spatialrel_synth" --out "$work/synth-seed1" --seed 1
model="$work/model-$kind.srm"
if [ "$split" = 0 ]; then which=(--all); else which=(--split "$split"); fi
resume=()
[ -f "$model" ] && resume=(--resume)
"$bin/spatialrel_train" --dataset "$work/synth-seed1" "${which[@]}" --splits "$kind" \
    --out "$model" --iterations "$iterations" --batch 32 --resolution 64 --loss softmax \
    --triplets batch-all --optimizer sgd --lr 0.003 --sgdr-period 1500 --seed 1 --roles ignore \
    --threads "$threads" --checkpoint-every 100 "${resume[@]}"

if [ "$split" != 0 ]; then
  "$bin/spatialrel_eval" --dataset "$work/synth-seed1" --model "$model" --splits "$split" \
      --kind "$kind" --plot "$work/embedding_${kind}_split$split.png"
fi
# Stage 2: every scene of seed 1, starting from the stage-1 weights; one
# cosine period from half the learning rate, other sampling (seed 2).
finetune="${FINETUNE_ITERATIONS:-600}"
roles="${ROLES_ITERATIONS:-600}"
if [ "$finetune" != 0 ]; then
  all="$work/model-all.srm"
  resume=()
  [ -f "$all" ] && resume=(--resume)
  "$bin/spatialrel_train" --dataset "$work/synth-seed1" --all --out "$all" --init "$model" \
      --iterations "$finetune" --batch 32 --resolution 64 --loss softmax \
      --triplets batch-all --optimizer sgd --lr 0.0015 --sgdr-period "$finetune" --seed 2 --roles ignore \
      --threads "$threads" --checkpoint-every 100 --precision fp32 "${resume[@]}"
  model="$all"
  # Stage 3: every scene again, the roles kept (docs/method.md §6): the same
  # object order as the dataset's base column says, the role-swapped scene a
  # negative; 600 steps of a cosine period of 800 from lr 0.0015, sampling
  # seed 3.
  if [ "$roles" != 0 ]; then
    final="$work/default.srm"
    resume=()
    [ -f "$final" ] && resume=(--resume)
    "$bin/spatialrel_train" --dataset "$work/synth-seed1" --all --out "$final" --init "$model" \
        --iterations "$roles" --batch 32 --resolution 64 --loss softmax \
        --triplets batch-all --optimizer sgd --lr 0.0015 --sgdr-period 800 --seed 3 --roles keep \
        --threads "$threads" --checkpoint-every 50 --precision fp32 "${resume[@]}"
    model="$final"
    # Stage 4: same-object contrasts (docs/method.md §6) on a seed-1 dataset
    # with same-object groups; 600 steps of a cosine period of 800 from lr
    # 0.0015, sampling seed 4, a third of the negatives the anchor's objects
    # in another relation. Its output is the bundled model.
    contrasts="${CONTRAST_ITERATIONS:-600}"
    if [ "$contrasts" != 0 ]; then
      [ -f "$work/synth-seed1-groups/labels.tsv" ] ||
          "$bin/spatialrel_synth" --out "$work/synth-seed1-groups" --seed 1 --groups 0.5 --no-examples
      stage4="$work/default-contrasts.srm"
      resume=()
      [ -f "$stage4" ] && resume=(--resume)
      "$bin/spatialrel_train" --dataset "$work/synth-seed1-groups" --all --out "$stage4" --init "$model" \
          --iterations "$contrasts" --batch 32 --resolution 64 --loss softmax \
          --triplets batch-all --optimizer sgd --lr 0.0015 --sgdr-period 800 --seed 4 --roles keep \
          --same-objects 0.3 --near-miss 0.5 --threads "$threads" --checkpoint-every 50 --precision fp32 \
          "${resume[@]}"
      model="$stage4"
      # Stage 5: shape diversity (docs/dataset.md). The catalogue's scenes of
      # seed 11 and 200 random objects' scenes of seed 12 (object seed 7),
      # both with same-object groups, as one dataset of 1,092 scenes; 900
      # steps of one cosine period from lr 0.0015, sampling seed 5, two
      # fifths of the negatives the anchor's objects in another relation.
      shapes="${SHAPES_ITERATIONS:-900}"
      if [ "$shapes" != 0 ]; then
        [ -f "$work/synth-seed11-groups/labels.tsv" ] ||
            "$bin/spatialrel_synth" --out "$work/synth-seed11-groups" --seed 11 --groups 0.5 --no-examples
        [ -f "$work/synth-seed12-random-groups/labels.tsv" ] ||
            "$bin/spatialrel_synth" --out "$work/synth-seed12-random-groups" --seed 12 --random-objects 200 \
                --object-seed 7 --groups 0.5 --no-examples
        stage5="$work/default-shapes.srm"
        resume=()
        [ -f "$stage5" ] && resume=(--resume)
        "$bin/spatialrel_train" --dataset "$work/synth-seed11-groups" --dataset "$work/synth-seed12-random-groups" \
            --all --out "$stage5" --init "$model" \
            --iterations "$shapes" --batch 32 --resolution 64 --loss softmax \
            --triplets batch-all --optimizer sgd --lr 0.0015 --sgdr-period "$shapes" --seed 5 --roles keep \
            --same-objects 0.4 --near-miss 0.5 --threads "$threads" --checkpoint-every 50 --precision fp32 \
            "${resume[@]}"
        model="$stage5"
        # Stage 6: pose contrasts (docs/method.md §6) on the same scenes: four
        # fifths of the triplets whose anchor is on top, at the corner, next
        # to or touching contrast the placed object's pose instead (upside
        # down, on a side, turned 45 degrees, moved farther), and leaning
        # gets its near misses; 600 steps of one cosine period from lr 0.005,
        # sampling seed 10.
        poses="${POSE_ITERATIONS:-600}"
        if [ "$poses" != 0 ]; then
          stage6="$work/default-poses.srm"
          resume=()
          [ -f "$stage6" ] && resume=(--resume)
          "$bin/spatialrel_train" --dataset "$work/synth-seed11-groups" --dataset "$work/synth-seed12-random-groups" \
              --all --out "$stage6" --init "$model" \
              --iterations "$poses" --batch 32 --resolution 64 --loss softmax \
              --triplets batch-all --optimizer sgd --lr 0.005 --sgdr-period "$poses" --seed 10 --roles keep \
              --same-objects 0.4 --near-miss 0.5 --lean-near-miss --pose-contrasts 0.8 --threads "$threads" \
              --checkpoint-every 50 --precision fp32 "${resume[@]}"
          model="$stage6"
        fi
      fi
    fi
  fi
fi
# Other seeds: scenes and object samples the model has never seen.
for seed in 2 3 4 5; do
  [ -f "$work/synth-seed$seed/labels.tsv" ] ||
      "$bin/spatialrel_synth" --out "$work/synth-seed$seed" --seed "$seed" --no-examples
  "$bin/spatialrel_eval" --dataset "$work/synth-seed$seed" --model "$model" --all-scenes \
      --plot "$work/embedding_seed$seed.png"
done
