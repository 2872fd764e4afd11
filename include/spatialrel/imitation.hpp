// Imitation (paper Sec. IV-B, V-B, V-C; docs/method.md §10, §11): given
// a reference scene and a test scene of two other objects, find poses of the
// test scene's objects (t_0, q_0, t_1, q_1) whose scene the learned metric
// finds closest to the reference,
//     d(s_ref, s_test) = |Gamma(s_ref) - Gamma(s_test)| / mean        (eq. 1, 2)
// with Gamma = G_W o rho o psi and `mean` the model's moving mean of training
// distances (so one step size fits every model). Object i of the test scene
// takes the role of object i of the reference.
//
// The pipeline, one file per stage in src/imitation/:
//   1. candidates (candidates.cpp): placements of one object relative to the
//      other sampled over the relative pose - each object over the other on
//      a grid of its footprint and over its edges and corners, beside it in
//      several directions and at several distances, leaning on it or inside
//      it at several angles; each with several
//      yaws, upright, upside down or on a side - each set onto what supports
//      it (the contact stage, contact.cpp); of them those that keep the
//      reference's supports (keep_supports: what rests on what, supports.cpp);
//   2. ranking (ranking.cpp): every candidate's distance, in batched forward
//      passes (identical projections embedded once), plus the feasibility
//      terms; a second round varies the best one factor at a time;
//   3. refinement (refinement.cpp): optional gradient descent from the best
//      candidates with Ceres (or the paper's Adam loop) on the analytic
//      gradient psi -> rho -> G_W;
//   4. settling (settling.cpp): the best results, in rank order until a
//      feasible one is the closest, are checked for physical feasibility
//      (feasibility.hpp) and, where they fail, dropped onto the table in a
//      rigid-body simulation;
//   5. selection (selection.cpp): of the settled results the one the metric
//      finds closest to the reference among the feasible ones that keep the
//      reference's supports. The relation
//      oracle (relation.hpp) does not take part unless
//      Feasibility::relation_check asks for it.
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
#include "spatialrel/model_file.hpp"
#include "spatialrel/projection.hpp"
#include "spatialrel/scene.hpp"

namespace spatialrel {

// What the per-iteration callback sees.
struct ImitationIteration {
  int start = 0;        // index into ImitationSummary::starts
  int iteration = 0;    // solver iteration within that start (0: the start)
  double distance = 0;  // normalised metric distance at `poses`
  double seconds = 0;   // wall time since imitate() began
  std::array<Pose, 2> poses;
};

enum class CallbackResult { kContinue, kStop };

struct ImitationOptions {
  enum class Solver {
    // ceres::GradientProblemSolver on translations in R^3 and rotations on
    // Ceres' quaternion manifold, with the analytic gradient.
    kCeres,
    // The paper's loop (docs/method.md §10, §11): Adam on (t, q) with
    // the quaternion's w held fixed, a fixed number of steps.
    kAdam,
  };
  Solver solver = Solver::kCeres;
  // What each object may do; a pinned object keeps its pose in every
  // candidate and in the simulation.
  std::array<ObjectFreedom, 2> objects;

  // Stage 1: the candidate placements (src/imitation/candidates.hpp). One
  // object (the "mover") is placed relative to the other (its base or
  // neighbour); both roles are tried.
  struct Candidates {
    // false: the test scene as given is the only candidate (the paper's
    // setting; then refinement does all the work).
    bool enabled = true;
    // Yaws of the mover about the vertical: this many, 360 / yaw_steps
    // degrees apart.
    int yaw_steps = 8;
    // Also upside down and on each of its four sides, beside upright.
    bool flips = true;
    // Over the base: the mover's centre on a footprint_grid x footprint_grid
    // grid over the room its footprint leaves on the base's (so that it
    // stays wholly over the base); over its edges and corners, partly
    // overhanging, at three depths.
    int footprint_grid = 3;
    // Beside and leaning: horizontal directions from the base, this many,
    // evenly spaced, starting at +x.
    int directions = 8;
    // Beside: gaps between the two objects (m); 0 is in contact.
    std::vector<double> distances{0.0, 0.02, 0.05, 0.10, 0.20};
    // Leaning on the base or inside it: tilts of the mover (degrees; the
    // generator leans objects by 20-50, plates by 55-70).
    std::vector<double> lean_deg{20.0, 35.0, 50.0, 65.0};
    // The tilts of the first round's leans (degrees); the second round
    // varies a lean's tilt over all of lean_deg. One tilt there imitated as
    // well as all four in the benchmark, with fewer placements to rank
    // (docs/results/imitation.md).
    std::vector<double> first_lean_deg{40.0};
    // Leaning inside only a base that can take the mover so
    // (role_obstacle for inside_inclined: a cavity at least 1 cm deep whose
    // opening the mover passes, 4.4 cm of height inside, a long axis to
    // lean along). false: inside any base - on a flat top the mover is then
    // left tilted on its edge, which the physics mostly sees fall.
    bool lean_in_needs_room = true;
    // Leaning on only a base that can be leaned on so (role_obstacle for
    // inclined: a base 9 cm high, a mover with a long axis to lean along).
    // false: on any base - a bottle leaning on a low tray, which the metric
    // may prefer to the tray leaning on the bottle.
    bool lean_on_needs_room = true;
    // Placements drawn at random over all of the above (seeded by
    // ImitationOptions::seed) beside the structured first round; none
    // imitated less well in the benchmark, 16 a little less well than 8.
    int random = 8;
    // The second round varies each of the best `local_best` placements of
    // the first one factor at a time (local_factors). More than the
    // best one imitated less well in the benchmark (more placements for the
    // metric to misrank, docs/results/imitation.md); 0 leaves relations
    // that need a variation (a yaw, an up state) out of reach.
    int local_best = 1;
    // What the second round varies: kAll every factor (every yaw, up
    // state, grid position, edge, direction, gap, tilt and the swapped
    // roles); kPose only the mover's turn (yaw, up state), tilt and gap -
    // what a relation beyond the seven classes is made of, while the first
    // round spreads the placements over positions, directions and roles.
    // kPose ranks about 9 fewer placements a case in the benchmark and
    // imitated as well (docs/results/imitation.md).
    enum class Factors { kAll, kPose };
    Factors local_factors = Factors::kPose;
  };
  Candidates candidates;

  // Stage 3, refinement: solver iterations (Ceres) or Adam steps from each
  // of the best `starts` candidates (0: none; the candidates are then the
  // results).
  int max_iterations = 0;
  int starts = 1;
  // Wall-time limit of the whole call, seconds (0: none). When it runs out,
  // the best result so far is returned.
  double max_seconds = 0;

  // Ceres: the search direction and line search. L-BFGS needs Wolfe line
  // searches (a Ceres rule), whose curvature condition rarely holds on a
  // piecewise constant objective; steepest descent and nonlinear conjugate
  // gradients work with Armijo, which needs costs only.
  enum class CeresMethod { kLbfgsWolfe, kSteepestDescentArmijo, kConjugateGradientArmijo };
  CeresMethod ceres_method = CeresMethod::kLbfgsWolfe;

  // Adam step sizes: translation in units of the test scene's pixel size
  // (its largest span / (H - 2)), rotation in quaternion units.
  double adam_translation_rate = 0.5;
  double adam_rotation_rate = 0.02;

  // The backward pass of the projection (ProjectionOptions): the imitator
  // projects with the model's own forward settings and these gradient
  // settings. The defaults reach a mean cosine >= 0.95 between the
  // translation gradient and a known move (tests/imitation).
  GradientKernel gradient_kernel = GradientKernel::kInverseDistance;
  int gradient_kernel_size = 5;
  float image_axis_gain = 10.0f;
  bool differentiate_normalization = true;

  // The contact stage on refined results (candidates are always settled):
  // the lower object is set on the table, the other lowered straight down
  // onto the table or onto it, whichever it meets first.
  bool settle = true;

  // The network's arithmetic (network.hpp): bf16 on AMX where the CPU has
  // it (fp32 elsewhere).
  Precision precision = kDefaultPrecision;
  // The reference turned about the vertical through its centre this many
  // times, 360 / reference_turns degrees apart: d is the mean of the
  // distances to the turned copies' embeddings. Training makes the metric
  // invariant to such turns, which it is only approximately; the mean
  // evens that out, but it imitates less well than the reference as it is
  // (docs/results/imitation.md), hence 1.
  int reference_turns = 1;

  // The result keeps the reference's supports (docs/method.md §11,
  // "Roles"): where object i of the reference rests on the other object,
  // the candidates put object i over the other (on its top, at an edge or a
  // corner, into its cavity, leaning inside it) and the selection takes a
  // settled result in which it still rests on it; where both stand on the
  // table, the candidates put them beside each other or one leaning on the
  // other. That keeps object i in the role of reference object i (the
  // metric sees the roles weakly) and is the reference's geometry, not the
  // relation oracle. When no placement of that kind is possible (the
  // freedoms) or none settles so and is feasible, the summary says so.
  bool keep_supports = true;

  // Physical feasibility (stages 2, 4 and 5).
  struct Feasibility {
    // false: no feasibility terms and no settling; the result is the
    // metric's best placement as it is.
    bool enabled = true;
    // The terms E added to the distance in the ranking and the solver
    // (src/imitation/feasibility_cost.hpp): penetration (depth of each
    // object's points inside the other), support (each object's lowest point
    // to the table or to the other) and an upright prior; a zero weight
    // switches a term off. The upright prior, 1 - cos of each object's
    // tilt from its up as given, is kept small: 0.01 for an object on its
    // side is of the order of the differences between the metric's best
    // placements, so it breaks near ties towards the objects' own up and a
    // clear preference of the metric still wins.
    double penetration_weight = 1.0;
    double support_weight = 1.0;
    double upright_weight = 0.01;
    // The terms' length scale in a 30 cm scene, scaled with the scene (m).
    double length_scale = 0.01;
    // Settling: the best `candidates` results by d + E are checked with
    // assess_feasibility as they are and, if that fails and `drop` is on,
    // after a drop onto the table in the simulation (pinned objects stay,
    // rotation-restricted ones turn only as allowed).
    bool drop = true;
    int candidates = 8;
    // Of the `candidates`, at most this many of one placement family (the
    // same placement but for the placed object's turn, its direction and,
    // for leaning, its tilt), while results of other families remain: a
    // family the physics refuses - a corner too narrow to carry the object -
    // then does not fill the settling. 0: the best `candidates` whatever
    // their family.
    int per_family = 2;
    // Settle the best results in rank order, two at a time (on two
    // threads; the same results on any number), and stop once a feasible
    // settled result is as close as every result not yet settled was
    // before settling (a result found feasible as it is keeps its
    // distance, so only a drop could bring a later one closer). false
    // settles all `candidates`. Ignored with relation_check.
    bool stop_early = true;
    // Selection: the feasible settled result with the smallest distance.
    // relation_check true also requires the relation oracle to name the
    // reference's relation and base in it - the oracle then takes part in
    // the decision (an opt-in for comparison; the imitation benchmark
    // reports it in a column of its own).
    bool relation_check = false;
    // When no settled result is feasible (or, with relation_check, none
    // shows the relation): false keeps the metric's best as it is (the
    // summary says so); true keeps, with relation_check, the closest
    // feasible one that shows another relation.
    bool fallback_to_feasible = true;
    // The check (and the drop's simulation); its table is the test scene's.
    FeasibilityOptions check;
  };
  Feasibility feasibility;

  // Report the relation oracle's verdict on the reference and the result in
  // the summary (reporting only: the oracle does not choose the result).
  bool report_relations = true;

  // OpenMP threads of the network, the projection and the settling (0: the
  // OpenMP default).
  int threads = 0;
  // Seeds the random candidates (Candidates::random).
  std::uint64_t seed = 1;

  // Called after every iteration of every refined start (and once per start
  // without refinement), from the calling thread; kStop ends the imitation
  // with the best result so far (robot software uses it for progress,
  // pictures and early stops).
  std::function<CallbackResult(const ImitationIteration&)> callback;

  bool IsValid(std::string* why) const;
};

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
  std::string family;   // Feasibility::per_family's placement family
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
  // What rests on what is as in the reference (ImitationOptions::keep_supports).
  bool keeps_supports = true;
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

  int candidates = 0;        // placements ranked in both rounds
  int unique_candidates = 0; // of those, with distinct projections
  // The best 10 of them by score, best first: what the settling chose from.
  std::vector<RankedPlacement> ranked;
  // The settling stage's results in the order they were ranked, and how the
  // selection chose among them.
  std::vector<SettledCandidate> settled;
  std::string selection;
  bool oracle_assisted = false;  // Feasibility::relation_check was on

  // With options.feasibility.enabled: the result's feasibility (table: the
  // test scene's) and the feasibility terms at the result.
  bool feasibility_checked = false;
  FeasibilitySummary feasibility;
  double feasibility_cost = 0;

  // With options.report_relations: the oracle's verdicts (reporting only),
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

// Imitates `reference` with the objects of `test` (object i of the test scene
// takes the role of object i of the reference). Throws OptionsError for
// invalid options, DataError when a scene is unusable (Scene::validate, or
// not of tabletop size in metres) or the model's projection does not fit
// its network.
ImitationSummary imitate(const ModelFile& model, const Scene& reference, const Scene& test,
                         const ImitationOptions& options = {});

// The normalised distance d(reference, scene) under `model` with its own
// projection; with reference_turns > 1 the mean over the reference turned
// as ImitationOptions::reference_turns turns it - what imitate() minimises
// with that setting (then d(s, s) > 0: a turned copy is not the scene).
// Throws OptionsError for reference_turns outside [1, 36].
double metric_distance(const ModelFile& model, const Scene& reference, const Scene& scene,
                       Precision precision = kDefaultPrecision, int reference_turns = 1);

// The rigid motion taking an object from pose `from` to pose `to`, in the
// world frame (see ImitationSummary::motions).
Pose motion_between(const Pose& from, const Pose& to);

}  // namespace spatialrel
