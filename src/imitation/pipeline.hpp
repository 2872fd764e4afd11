// The imitator as a pipeline (imitation.hpp; docs/method.md §10, §11): a
// context built once, then one record per hypothesis through the stages
//
//   generate -> filter -> rank -> refine -> settle -> select -> report
//
// each a function of the context that reads the records of the stage
// before it and writes its own part of the summary.
#pragma once

#include <omp.h>

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "imitation/candidates.hpp"
#include "imitation/feasibility_cost.hpp"
#include "imitation/filters.hpp"
#include "imitation/metric_cost.hpp"
#include "imitation/refinement.hpp"
#include "spatialrel/imitation.hpp"
#include "spatialrel/relation.hpp"

namespace spatialrel::imitation {

// Sets the calling thread's OpenMP team size for the lifetime of the object
// (an ICV of the calling thread only, restored on destruction).
class ThreadScope {
 public:
  explicit ThreadScope(int threads) : previous_(omp_get_max_threads()), active_(threads > 0) {
    if (active_) omp_set_num_threads(threads);
  }
  ~ThreadScope() {
    if (active_) omp_set_num_threads(previous_);
  }
  ThreadScope(const ThreadScope&) = delete;
  ThreadScope& operator=(const ThreadScope&) = delete;

 private:
  int previous_;
  bool active_;
};

// The imitator's projector: the model's forward settings with the options'
// gradient settings. Throws DataError when the model's projection does not
// fit its network.
Projector imitation_projector(const ModelFile& model, const ImitationOptions& options);

// The reference's embedding turned about the vertical through its centre by
// 360 k / reference_turns degrees, k = 0 .. reference_turns - 1, one per
// column (docs/method.md §10).
Eigen::MatrixXf reference_embeddings(const ModelFile& model, const Projector& projector, const Scene& reference,
                                     int reference_turns, Precision precision);

// What every stage reads, built once per imitate() call after the options
// and both scenes are checked.
class Context {
 public:
  // Throws OptionsError for invalid options and DataError for an unusable
  // scene or model (imitate()).
  Context(const ModelFile& model, const Scene& reference, const Scene& test, const ImitationOptions& options);
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  // d + E at `poses` (E = 0 without feasibility terms).
  double score(const std::array<Pose, 2>& poses, double distance) const;
  // The feasibility terms E at `poses` (0 without them).
  double penalty(const std::array<Pose, 2>& poses) const;
  // The oracle's verdict on the reference, judged once when first asked
  // (for reporting, and for Selection::relation_check).
  const RelationSummary& reference_relation();

  const ModelFile& model;
  const Scene& reference;
  const Scene& test;
  const ImitationOptions& options;
  const Clock::time_point began;

 private:
  bool checked_;  // first: the checks run before anything is built

 public:
  ThreadScope threads;
  const Projector projector;
  MetricCost cost;
  // The test scene's largest span, one pixel of it at the start, its table
  // (its lowest point) and the contact stage's grid: 2.5 mm in a 30 cm scene
  // (finer than a pixel: on a sloping wall an object rests up to a cell's
  // rise too high), scaled with the scene.
  const double span, unit, table_z, cell;
  // The object that may not translate (0 or 1), or -1.
  const int pinned;
  // The feasibility terms (null without Ranking::feasibility_terms).
  const std::unique_ptr<FeasibilityCost> feasibility;
  // The settling's check, on the test scene's table.
  const FeasibilityOptions check;
  // The reference's resting object asked for by "supports kept"
  // (kAnySupport when it is off, or when no placement can keep it).
  int resting;
  // The reference's leaning object asked for by "supports kept" where both
  // stand on the table (leaning_object(); -1: either, or not asked).
  int leaning;
  // The generator of both rounds, with the filters; its log.
  std::optional<CandidateGenerator> generator;
  FilterLog filter_log;
  // The settled results' kinds of placement and movers, in
  // ImitationSummary::settled's order.
  std::vector<std::pair<Placement::Kind, int>> settled_kinds;
  // How the refinement ended.
  bool hit_iteration_limit = false, stopped_by_user = false, out_of_time = false;

 private:
  std::optional<RelationSummary> reference_relation_;
};

// One hypothesis: a ranked placement or a refined start.
struct Hypothesis {
  std::string name;
  std::string family;  // Placement::family
  std::array<Pose, 2> poses;
  double distance = 0, score = 0;
  int start = -1;  // the refined start it came from, or -1
  // Its distances and poses on the way (placement, solver iterates, the
  // contact stage, the settled and the gauged result).
  std::vector<double> distances;
  std::vector<std::array<Pose, 2>> trajectory;
  // The kind of placement it came from and its mover (report.cpp names the
  // kinds the physics refused).
  Placement::Kind kind = Placement::Kind::kGiven;
  int mover = 1;
};

// The hypothesis chosen and the poses of its result (settled, or as ranked).
struct Choice {
  Hypothesis hypothesis;
  std::array<Pose, 2> poses;
  // A feasible settled result (the local search starts only from one).
  bool feasible = false;
};

// Generate and filter: the first round's placements (the given scene first).
// Where no placement the freedoms allow keeps the reference's supports,
// every kind is tried, with a note.
std::vector<Candidate> generate(Context* context, ImitationSummary* summary);
// Rank: the placements by score, then a second round around the best
// (Candidates::local_best), merged; best score first.
std::vector<Hypothesis> rank(Context* context, const std::vector<Candidate>& first, ImitationSummary* summary);
// Refine: the best Refinement::starts hypotheses refined (max_iterations >
// 0) and added to the pool, which is then sorted by score.
void refine(Context* context, std::vector<Hypothesis>* pool, ImitationSummary* summary);
// Settle: the best of the pool (Settling::count, per_family) through the
// physics; returns the pool indices of what was settled, in
// summary->settled's order (empty without settling, or after a user stop).
std::vector<std::size_t> settle(Context* context, const std::vector<Hypothesis>& pool, ImitationSummary* summary);
// Select: the result among the settled (selection.hpp), or the best of the
// pool when nothing was settled.
Choice select(Context* context, const std::vector<Hypothesis>& pool, const std::vector<std::size_t>& settled,
              ImitationSummary* summary);
// Report (report.cpp): the result in its gauge (gauge.hpp), its
// feasibility, the oracle's verdicts and the summary's remaining fields.
void report(Context* context, Choice choice, ImitationSummary* summary);

}  // namespace spatialrel::imitation
