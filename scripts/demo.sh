#!/usr/bin/env bash
# The README's main command: installs the dependencies, builds, and runs the
# main job on the bundled defaults. Writes its results to demo-output/.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SPATIALREL_BUILD_DIR:-$root/build}"
out="${1:-$root/demo-output}"
bash "$root/scripts/build.sh"
mkdir -p "$out"
bin="$build/apps"
objects="$root/data/objects"

# A can standing in a bowl, built from the bundled meshes (sampled at 1 mm).
"$bin/spatialrel_scene" "$objects/bowl.obj" "$objects/can.obj" -o "$out/can_in_bowl.pcd" \
    --spacing 0.001 --pose1 0.01,0,0.006
"$bin/spatialrel_project" "$out/can_in_bowl.pcd" -o "$out/can_in_bowl.png"

# The same can beside the bowl, and the backward pass that would move it back in.
"$bin/spatialrel_scene" "$objects/bowl.obj" "$objects/can.obj" -o "$out/can_next_to_bowl.pcd" \
    --spacing 0.001 --pose1 0.14,0.02,0
"$bin/spatialrel_project" "$out/can_next_to_bowl.pcd" --gradient "$out/can_in_bowl.pcd" \
    -o "$out/can_next_to_bowl_gradient.png"

# The bundled metric (data/models/default.srm) on scenes it never saw: a
# dataset generated with another seed than its training data. Prints the
# kNN accuracies of Table I beside the hand-made baseline and draws the
# embedding.
"$bin/spatialrel_synth" --out "$out/scenes-seed2" --seed 2 --no-examples > /dev/null
"$bin/spatialrel_eval" --dataset "$out/scenes-seed2" --model "$root/data/models/default.srm" \
    --all-scenes --plot "$out/embedding_seed2.png" | tee "$out/evaluation_seed2.txt"
# Imitation (paper Fig. 7): the can-in-bowl relation shown with two other
# objects, a tray from the real objects and the bundled box side by side; the
# bundled metric moves them. Writes $out/imitation/ (result.pcd, poses.json,
# distances.csv, timeline.png) and prints the relations before and after.
"$bin/spatialrel_scene" "$objects/real/mesh/tray.obj" "$objects/box.obj" \
    -o "$out/tray_and_box.pcd" --fit0 0.3 --spacing 0.002 --pose1 0.25,0,0
"$bin/spatialrel_imitate" "$out/can_in_bowl.pcd" "$out/tray_and_box.pcd" -o "$out/imitation" \
    | tee "$out/imitation.txt"
echo "results in $out"
