// The procedural household-scene generator (spatialrel's bundled default
// dataset). It models kitchen objects of seven families as closed triangle
// meshes (boxes, cans, bottles, bowls, plates, mugs with a handle, open boxes
// and trays), samples them to clouds and arranges pairs of them into scenes of
// the relation classes of relation.hpp. Every scene is made physically
// plausible - the meshes do not intersect (checked exactly with CGAL on the
// written poses), the upper or leaning object touches what holds it and its
// centre of mass lies over its contacts - and the relation is built with
// margins to the oracle's thresholds (docs/dataset.md).
//
// The output has the Freiburg layout of dataset.hpp, plus
// cross_validation_splits_object_disjoint/ and label_names.txt. The same
// options give byte-identical files from the same build (the placement is
// floating-point arithmetic; other compilers or flags may change the last
// digits).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace spatialrel {

struct SynthOptions {
  std::uint64_t seed = 1;
  // Scenes in total, spread evenly over the classes (the first
  // num_scenes % classes classes get one more).
  int num_scenes = 546;
  // Cross-validation splits of each kind.
  int num_splits = 15;
  // Share of each class's scenes in the test set of a random split.
  double test_share = 0.2;
  // Share of each object family held out in an object-disjoint split (at
  // least one object per family).
  double held_out_object_share = 0.3;
  // An object-disjoint split's held-out objects are drawn again (up to
  // 2000 times) until its test set has at least this many scenes of every
  // class and no earlier split held out the same objects: with fewer than
  // three scenes of a class, none of them can have three same-class
  // neighbours among its five, which caps the 3-out-of-5 accuracy. When no draw reaches it, the draw with the largest smallest class
  // is kept (SynthSummary says how small). 0 keeps the first draw.
  int min_object_disjoint_test_scenes = 6;
  // Surface sampling of the written object clouds: the finest spacing (m)
  // tried; coarser spacings (in whole millimetres) are used for objects that
  // would exceed max_points_per_object.
  double point_spacing = 0.002;
  int max_points_per_object = 40'000;
  // Placement tries per scene before another object pair is drawn.
  int max_attempts_per_scene = 500;
  // Also write ROOT/examples/<label>.pcd: one scene file per class (world
  // frame, fields x y z label) for pictures and the oracle command.
  bool write_examples = true;
  // Physical feasibility by the one definition of feasibility.hpp
  // (assess_feasibility with its defaults, on the written clouds and poses),
  // on top of the generator's own mesh checks above:
  //  kOff      not judged (the datasets the bundled model was trained and
  //            evaluated on);
  //  kReport   every scene judged, SynthSummary counts the feasible ones;
  //  kRequire  an infeasible placement counts as a failed attempt, so every
  //            scene written is feasible (its cost on seed 1:
  //            docs/results/generator.md).
  // Judging costs about 0.1-0.2 s per placement on 2 cores.
  enum class Feasibility { kOff, kReport, kRequire };
  Feasibility feasibility = Feasibility::kOff;

  bool IsValid(std::string* why) const;
};

struct SynthSummary {
  int num_objects = 0;
  int num_scenes = 0;
  std::vector<int> scenes_per_label;
  std::vector<std::string> label_names;
  long long total_points = 0;       // over all object clouds
  int min_points_per_object = 0;
  int max_points_per_object = 0;
  long long placement_attempts = 0;  // sampled poses, accepted or not
  double seconds = 0.0;
  // The smallest number of test scenes of one class in any object-disjoint
  // split (compare SynthOptions::min_object_disjoint_test_scenes).
  int object_disjoint_min_class_test_scenes = 0;
  // With SynthOptions::feasibility kReport or kRequire: feasible scenes per
  // label, and placements rejected as infeasible (kRequire); empty / 0
  // otherwise.
  std::vector<int> feasible_per_label;
  long long infeasible_placements = 0;

  std::string BriefReport() const;
};

// Writes a dataset into `out_dir` (created if missing; existing dataset files
// are overwritten). Throws OptionsError for invalid options, IoError when the
// folder cannot be written, DataError if a class cannot be filled.
SynthSummary generate_dataset(const std::string& out_dir, const SynthOptions& options = {});

}  // namespace spatialrel
