// Imitation (paper Sec. IV-B, V-B, V-C; docs/method.md §10, §11): given
// a reference scene and a test scene of two other objects, find poses of the
// test scene's objects (t_0, q_0, t_1, q_1) whose scene the learned metric
// finds closest to the reference,
//     d(s_ref, s_test) = |Gamma(s_ref) - Gamma(s_test)| / mean        (eq. 1, 2)
// with Gamma = G_W o rho o psi and `mean` the model's moving mean of training
// distances (so one step size fits every model). Object i of the test scene
// takes the role of object i of the reference.
//
// The pipeline (src/imitation/pipeline.hpp): one record per hypothesis
// passes through the stages, one file each in src/imitation/, each with its
// group of ImitationOptions (imitation_options.hpp):
//   1. generate (candidates.cpp): placements of one object relative to the
//      other over the relative pose - over the other (its footprint, and
//      its edges and corners at shares of the overhang that holds, from the
//      two clouds), beside it in several directions and at several gaps,
//      leaning on it at a tilt its top edge holds, or inside it; upright,
//      upside down or on a side, at several yaws - each set onto what
//      supports it (contact.cpp, overhang.cpp);
//   2. filter (filters.cpp): named rules remove placements before the
//      metric sees them - the reference's supports kept (supports.cpp), the
//      objects' freedoms, a lean inside that did not go into the base,
//      duplicates (the generator's rules of room to lean only when asked);
//      the summary lists what each removed;
//   3. rank (ranking.cpp): every placement's distance, in batched forward
//      passes (identical projections embedded once), plus the feasibility
//      terms; a second round varies the best one factor at a time;
//   4. refine (refinement.cpp): optional gradient descent from the best
//      placements with Ceres (or the paper's Adam loop) on the analytic
//      gradient psi -> rho -> G_W;
//   5. settle (settling.cpp): the best results, in rank order until a
//      feasible one is the closest, are checked for physical feasibility
//      (feasibility.hpp) and, where they fail, dropped onto the table in a
//      rigid-body simulation;
//   6. select (selection.cpp): of the settled results the one the metric
//      finds closest to the reference among the feasible ones that keep the
//      reference's supports. The relation oracle (relation.hpp) does not
//      take part unless Selection::relation_check asks for it;
//   7. report (report.cpp): the result in its gauge, its feasibility, the
//      oracle's verdicts (reporting only) and the summary.
// The result is then put in its gauge (gauge.cpp): the metric sees neither a
// common translation of both objects nor, having been trained on scenes
// turned about the vertical, a common turn about it; so the object that
// moved less keeps its horizontal position, the lowest point goes onto the
// table, and the scene is turned about the vertical through that object so
// that the other lies in the reference's direction from it.
//
// The result file poses.json (spatialrel_imitate's) is written and read by
// imitation_io.hpp.
//
// Units: metres (scene.hpp); both scenes must be of tabletop size
// (check_tabletop_extent). Thread safety: imitate() is pure (no printing, no
// global state) and may be called from several threads with the same model.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "spatialrel/feasibility.hpp"
#include "spatialrel/imitation_options.hpp"
#include "spatialrel/model_file.hpp"
#include "spatialrel/projection.hpp"
#include "spatialrel/scene.hpp"

namespace spatialrel {

struct ImitationStartSummary {
  std::string name;             // the candidate it started from
  double initial_distance = 0;  // at the start
  double optimized_distance = 0;
  double settled_distance = 0;  // after the contact stage (= optimized without it)
  int iterations = 0;
};

// One of the best ranked placements (ImitationSummary::ranked).
struct RankedPlacement {
  std::string name;
  std::string family;   // Settling::per_family's placement family
  double distance = 0;  // d to the reference
  double score = 0;     // d plus the feasibility terms, by which it was ranked
};

// One result of the settling stage.
struct SettledCandidate {
  std::string name;
  double distance_before = 0;  // of the placement as ranked
  double distance = 0;         // of the settled scene
  bool dropped = false;        // it had to be dropped in the simulation
  bool feasible = false;       // assess_feasibility of the settled scene
  std::array<Pose, 2> poses;   // the settled scene's
  // What rests on what is as in the reference (Filters::keep_supports).
  bool keeps_supports = true;
};

// One filter of the placements (ImitationSummary::filters): its name, how
// many placements reached it and how many it removed.
struct FilterReport {
  std::string name;
  int seen = 0;
  int removed = 0;
};

struct ImitationSummary {
  enum class Termination {
    kConverged,      // every start ended by a solver tolerance (or none ran)
    kMaxIterations,  // some start used all of max_iterations
    kTimeLimit,      // max_seconds ran out
    kUserStop,       // the callback returned kStop
  };

  // The test scene's poses before and after.
  std::array<Pose, 2> initial_poses;
  std::array<Pose, 2> final_poses;
  // The rigid motion a robot executes for each object, in the world frame:
  // p_final = R(motion.rotation) p_initial + motion.translation for every
  // point p of object i.
  std::array<Pose, 2> motions;
  // The test scene in its final poses.
  Scene result;

  double initial_distance = 0;  // of the test scene as given
  double final_distance = 0;    // of `result`
  // The kept result: its candidate's name, the index into `starts` of the
  // refined start it came from (-1: an unrefined candidate), and its
  // distances and poses on the way (the candidate, the solver's iterates,
  // the settled, then the gauged result).
  std::string chosen;
  int best_start = -1;
  std::vector<double> distances;
  std::vector<std::array<Pose, 2>> trajectory;
  std::vector<ImitationStartSummary> starts;

  int placements_ranked = 0;    // in both rounds
  int placements_distinct = 0;  // of those, with distinct projections
  // What each filter (ImitationOptions::Filters and the objects' freedoms)
  // removed before the ranking, in the order they apply.
  std::vector<FilterReport> filters;
  // The best 10 of them by score, best first: what the settling chose from.
  std::vector<RankedPlacement> ranked;
  // The settling stage's results in the order they were ranked, and how the
  // selection chose among them.
  std::vector<SettledCandidate> settled;
  std::string selection;
  bool oracle_assisted = false;  // Selection::relation_check was on

  // With Settling::enabled: the result's feasibility (table: the test
  // scene's) and the feasibility terms at the result.
  bool feasibility_checked = false;
  FeasibilitySummary feasibility;
  double feasibility_cost = 0;

  // With Execution::report_relations: the oracle's verdicts (reporting only),
  // whether the result shows the reference's relation in the same roles
  // (relation_matches), and notes on roles that cannot be kept (a larger
  // object cannot go inside a smaller one).
  bool relations_reported = false;
  RelationSummary reference_relation;
  RelationSummary result_relation;
  bool roles_kept = false;
  std::vector<std::string> notes;

  int cost_evaluations = 0;      // forward passes psi -> rho -> G_W
  int gradient_evaluations = 0;  // of those, with the backward pass
  double seconds = 0;
  // Wall time of the stages (docs/method.md §11): candidates and ranking
  // (both rounds), refinement, settling and selection; the rest of
  // `seconds` is the set-up, the gauge and the final report.
  double ranking_seconds = 0, refinement_seconds = 0, settling_seconds = 0;
  Termination termination = Termination::kConverged;
  std::string message;

  std::string BriefReport() const;
  std::string FullReport() const;
};

// "converged", "max_iterations", "time_limit" or "user_stop" (also the names
// in poses.json).
const char* termination_name(ImitationSummary::Termination termination);

// Imitates `reference` with the objects of `test` (object i of the test scene
// takes the role of object i of the reference). Throws OptionsError for
// invalid options, DataError when a scene is unusable (Scene::validate, or
// not of tabletop size in metres) or the model's projection does not fit
// its network.
ImitationSummary imitate(const ModelFile& model, const Scene& reference, const Scene& test,
                         const ImitationOptions& options = {});

// The normalised distance d(reference, scene) under `model` with its own
// projection; with reference_turns > 1 the mean over the reference turned
// as Ranking::reference_turns turns it - what imitate() minimises
// with that setting (then d(s, s) > 0: a turned copy is not the scene).
// Throws OptionsError for reference_turns outside [1, 36].
double metric_distance(const ModelFile& model, const Scene& reference, const Scene& scene,
                       Precision precision = kDefaultPrecision, int reference_turns = 1);

// The feasibility check the imitator judges results with: `check` on the
// test scene's table, the plane through its lowest point (fixed_table and
// table_z set).
FeasibilityOptions imitation_check(const Scene& test, FeasibilityOptions check = {});

// The rigid motion taking an object from pose `from` to pose `to`, in the
// world frame (see ImitationSummary::motions).
Pose motion_between(const Pose& from, const Pose& to);

}  // namespace spatialrel
