// The ranking benchmark of a metric (docs/method.md §9): the imitator's
// ranking step without the imitator. For a reference scene and a pair of
// test objects, the generator places the pair in every relation it can
// show, in both roles, several times (ObjectArranger); the metric is right
// when the placement nearest to the reference shows the reference's
// relation with the reference's base object (relation_matches). It also
// checks invariance to turning the scene about the vertical: a placement
// and its copy turned by 90 or 180 degrees about the vertical through the
// centre of its bounding box should be nearer to each other than either is
// to any placement of another relation (or role) of the same objects. And
// the pose check: for references of on_top, on_top_corner, next_to and
// touching, the reference and the test pair's first placement of its class
// with the placed object changed alike (upside down, on a side, turned 45
// degrees against the other object, farther away; docs/method.md §6, "Pose
// contrasts"): the changed reference must be nearer the changed placement
// than the unchanged one, and the unchanged reference the unchanged one.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "spatialrel/model_file.hpp"
#include "spatialrel/network.hpp"
#include "spatialrel/relation.hpp"
#include "spatialrel/synth.hpp"

namespace spatialrel {

struct RankingBenchmarkOptions {
  // Reference scenes of each relation, and test pairs per reference.
  int references_per_class = 6;
  int pairs_per_reference = 2;
  // Placements of the test pair per relation and role.
  int placements_per_class = 3;
  // Draws per placement (ObjectArranger::arrange); a placement that fails
  // them all is left out (a pair that rarely fits a relation shows it
  // fewer times).
  int placement_attempts = 50;
  // Whether a test pair may share an object with its reference (false for
  // the known objects' set: the metric must not match an object to itself).
  bool allow_shared_objects = false;
  // Turned copies of the first placement of every relation and role of a
  // test pair, each turn checked (empty: no turn check). Degrees.
  std::vector<double> turn_degrees = {90.0, 180.0};
  // The pose check (above).
  bool pose_check = true;
  std::uint64_t seed = 1;
  Precision precision = kDefaultPrecision;

  bool IsValid(std::string* why) const;
};

// One reference and test pair.
struct RankingCase {
  std::string reference;  // "obj0 obj1" of the reference scene
  std::string test;       // "obj0 obj1" of the test pair
  Relation relation = Relation::kNone;
  int base = -1;                          // the reference's base object, -1 none
  Relation top_relation = Relation::kNone;  // of the nearest placement
  int top_base = -1;
  bool correct = false;
  int placements = 0;  // ranked
  // Of the placements showing the reference's relation and base: the
  // position (0-based) of the best one in the ranking.
  int rank_of_right = -1;
};

struct RankingSummary {
  std::vector<RankingCase> cases;
  // Per relation (index: Relation): cases and top-1 right.
  std::vector<int> cases_per_class, correct_per_class;
  // Top-1 with the reference's relation but the other object as the base.
  int roles_swapped = 0;
  // confusion[reference relation][top relation].
  std::vector<std::vector<int>> confusion;
  // The turn check: (placement, turn) pairs checked and holding.
  int turn_checks = 0, turn_holds = 0;
  // The pose check per change, in the order of kPoseChangeNames: cases
  // checked and holding.
  std::array<int, 4> pose_checks{}, pose_holds{};
  double seconds = 0;  // of the whole run (all models)

  int total_cases() const;
  int total_correct() const;
  double top1() const;  // share of total_correct, 0 without cases
};

// The pose check's changes, in the order of RankingSummary::pose_checks.
inline constexpr std::array<const char*, 4> kPoseChangeNames = {"upside down", "on a side", "turned 45 deg",
                                                                "farther"};

struct RankingProgress {
  int done = 0, total = 0;
  int correct = 0;  // of the first model
};

// Runs the benchmark: references arranged from `reference_objects`, test
// pairs from `test_objects` (the same arranger for known objects). Every
// relation needs at least one pair of each arranger that can show it
// (DataError otherwise). Deterministic for given options and models.
// Throws OptionsError for invalid options.
RankingSummary run_ranking_benchmark(const ModelFile& model, const ObjectArranger& reference_objects,
                                     const ObjectArranger& test_objects,
                                     const RankingBenchmarkOptions& options = {},
                                     const std::function<void(const RankingProgress&)>& on_progress = {});
// The same cases - the same references, pairs and placements - ranked by
// each of `models` (one summary each, in order): models compared in one run.
std::vector<RankingSummary> run_ranking_benchmark(
    const std::vector<const ModelFile*>& models, const ObjectArranger& reference_objects,
    const ObjectArranger& test_objects, const RankingBenchmarkOptions& options = {},
    const std::function<void(const RankingProgress&)>& on_progress = {});

}  // namespace spatialrel
