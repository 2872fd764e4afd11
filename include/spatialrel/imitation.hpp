// Imitation (paper Sec. IV-B, V-B, V-C; SPEC §7): given a reference scene and
// a test scene of two other objects, find the test scene's poses
// (t_0, q_0, t_1, q_1) that minimise the learned distance
//     d(s_ref, s_test) = |Gamma(s_ref) - Gamma(s_test)| / mean        (eq. 1, 2)
// with Gamma = G_W o rho o psi and `mean` the model's moving mean of training
// distances (so one step size fits every model).
//
// The cost and its gradient (one "evaluation"): the reference embedding is
// computed once; per evaluation psi -> rho -> G_W forward, then
// Network::input_gradient -> Projector::backward -> the pose Jacobians of
// transform.hpp give dd/dt and dd/dq of both objects.
//
// The objective is piecewise constant on the pixel grid and its image-axis
// gradient is an estimate (SPEC §3), so the solver is wrapped in what the
// measurements favoured (README "Imitation"): several start arrangements,
// each optimised, the best kept by its distance *after* a contact stage that
// sets the objects onto what supports them (the metric cannot see a gap of a
// few millimetres at 64 px, so the result would otherwise hover).
//
// Gauge: the projection normalises the scene's position and size, so the
// metric is blind to a common translation (and scale) of both objects. The
// result is therefore anchored: its lowest point is put on the test scene's
// table (the lowest point at the start) and object 0's centroid keeps its
// horizontal position, so the optimiser's common drift does not reach the
// robot.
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

// The degrees of freedom of one object.
struct ObjectFreedom {
  bool translate = true;
  enum class Rotation {
    kFree,     // any rotation (3 degrees of freedom)
    kYawOnly,  // about the world z axis through the object's origin only
    kFixed,
  };
  Rotation rotation = Rotation::kFree;
};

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
    // ceres::GradientProblemSolver (L-BFGS) on translations in R^3 and
    // rotations on Ceres' quaternion manifold, with the analytic gradient.
    kCeres,
    // The paper's loop (SPEC §7): Adam on (t, q) with the quaternion's w
    // held fixed, a fixed number of steps; kept for comparison.
    kAdam,
  };
  Solver solver = Solver::kCeres;
  std::array<ObjectFreedom, 2> objects;

  // Per start: solver iterations (Ceres) or Adam steps. The default 0 only
  // ranks the start arrangements and settles them: on the benchmark (README
  // "Imitation") refining the best one with 3 or 10 L-BFGS iterations lowered
  // the success rate (50 % vs 60 % of 42 known-object imitations) at twice
  // the time - at 64 px the gradient leads to lower distances in
  // arrangements of other relations. Set it > 0 to refine.
  int max_iterations = 0;
  // Wall-time limit of the whole call, seconds (0: none). When it runs out,
  // the best result so far is returned.
  double max_seconds = 0;

  // Ceres: the search direction and line search. L-BFGS needs Wolfe line
  // searches (a Ceres rule), whose curvature condition rarely holds on a
  // piecewise constant objective; steepest descent and nonlinear conjugate
  // gradients work with Armijo, which needs costs only (README "Imitation"
  // has the measurements).
  enum class CeresMethod { kLbfgsWolfe, kSteepestDescentArmijo, kConjugateGradientArmijo };
  CeresMethod ceres_method = CeresMethod::kLbfgsWolfe;

  // Adam step sizes: translation in units of the test scene's pixel size
  // (its largest span / (H - 2)), rotation in quaternion units.
  double adam_translation_rate = 0.5;
  double adam_rotation_rate = 0.02;

  // Start arrangements: the test scene as given, and with
  // `search_arrangements` 22 more - each object lowered onto the other
  // (centred, over its corner, tilted; over a container it lands inside),
  // object 1 touching, 4 cm beside and leaning on object 0 and object 0
  // leaning on object 1 along +x, -x, +y, -y - each set onto its support
  // (contact stage) and ranked by distance in one batched pass. Every ranked
  // arrangement is a candidate result; the best `starts` of them (the given
  // one always first) are refined when max_iterations > 0, and the lowest
  // distance after the contact stage wins. Arrangements the freedoms forbid
  // (a pinned object moved, a tilt where rotation is not free) are left out.
  int starts = 1;
  // false: the test scene as given is the only start and candidate, as in
  // the paper.
  bool search_arrangements = true;

  // The backward pass of the projection (ProjectionOptions): the imitator
  // projects with the model's own forward settings and these gradient
  // settings. The defaults reach a mean cosine >= 0.95 between the
  // translation gradient and a known move (tests/imitation).
  GradientKernel gradient_kernel = GradientKernel::kInverseDistance;
  int gradient_kernel_size = 5;
  float image_axis_gain = 10.0f;
  bool differentiate_normalization = true;

  // The contact stage on refined results (the ranked arrangements are always
  // settled): the lower object is set on the table, the other lowered
  // straight down onto the table or onto it, whichever it meets first.
  bool settle = true;

  // The network's arithmetic (network.hpp): bf16 on AMX where the CPU has
  // it (fp32 elsewhere). On the imitation benchmark's 315 imitations the two
  // gave the same relation in every result, bf16 in a third of the time
  // (README, "The default is bf16").
  Precision precision = kDefaultPrecision;
  // Physical feasibility (issue 12; README "Feasible imitation"). With
  // `enabled` false the imitator behaves as before issue 12 (the paper's
  // loop: also search_arrangements false, solver kAdam). With it (the
  // default, chosen by the benchmark, README "Feasible imitation": on 147
  // known-object imitations success went from 59 to 60 % and
  // success-and-feasible from 41 to 60 %, every success feasible, at about
  // 2.7 times the time):
  //   * the cost is d + E, E the weighted feasibility terms of
  //     src/imitation/feasibility_cost.hpp - penetration (depth of each
  //     object's points inside the other, from a distance field precomputed
  //     in each object's frame), support (each object's lowest point to the
  //     table or to the other object) and an upright prior, each switched
  //     off by a zero weight - in the solver (max_iterations > 0) and in the
  //     ranking of the start arrangements and results;
  //   * final settling: the best `candidates` results by d + E are judged
  //     by assess_feasibility and by the relation oracle, each as it is and,
  //     if that fails, dropped onto the table in a Bullet simulation
  //     (feasibility.hpp; pinned objects stay, rotation-restricted ones turn
  //     only as allowed); the first that is feasible and shows the relation
  //     the oracle names in the reference is kept; if none is, the first
  //     feasible one (fallback_to_feasible), else the best by d + E as it
  //     is. The oracle thus takes part in choosing the result (among the
  //     metric's best `candidates`).
  struct Feasibility {
    bool enabled = true;
    double penetration_weight = 1.0;
    double support_weight = 1.0;
    double upright_weight = 0.0;
    // The terms' length scale in a 30 cm scene, scaled with the scene (m).
    double length_scale = 0.01;
    bool drop = true;
    // 8: on 14 + 14 imitations, 3 candidates gave 5 + 3 successes that are
    // also feasible, 8 gave 7 + 6, 30 gave 8 + 7 at twice the time of 8.
    int candidates = 8;
    // Whether the settling step also asks the oracle (judge_relation) to
    // name the reference's relation in a candidate before keeping it. The
    // imitation benchmark judges success with the same oracle, so with this
    // on its success rate measures metric and oracle together; false keeps
    // the first feasible candidate, the metric's choice among the feasible
    // ones (README "Feasible imitation" has both).
    bool relation_check = true;
    // When no candidate is both feasible and shows the relation: true keeps
    // the first feasible candidate, a placement a robot can build that shows
    // another relation (ImitationSummary::settling says so); false the best
    // by d + E as it is, the relation perhaps unbuildable (before session 6).
    // The imitation benchmark, README "Feasible imitation", has both.
    bool fallback_to_feasible = true;
    // Further start arrangements leaning by these tilts (degrees) beside
    // the 20-degree ones: a squat object needs a steeper lean for its
    // centroid to pass its base and rest on the other.
    std::vector<double> steep_leans_deg{35.0};
    // The check (and the drop's simulation); its table is the test scene's.
    FeasibilityOptions check;
  };
  Feasibility feasibility;

  // OpenMP threads of the network and the projection (0: the OpenMP default).
  int threads = 0;
  std::uint64_t seed = 1;

  // Called after every iteration of every start, from the calling thread;
  // kStop ends the imitation with the best result so far (robot software
  // uses it for progress, pictures and early stops).
  std::function<CallbackResult(const ImitationIteration&)> callback;

  bool IsValid(std::string* why) const;
};

struct ImitationStartSummary {
  std::string name;             // "given", "on top", "beside +x", ...
  double initial_distance = 0;  // at the start arrangement
  double optimized_distance = 0;
  double settled_distance = 0;  // after the contact stage (= optimized without it)
  int iterations = 0;
};

struct ImitationSummary {
  enum class Termination {
    kConverged,      // every start ended by a solver tolerance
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
  // The kept start (an index into `starts`, or -1 when a start arrangement
  // that was not optimised won): its distance and poses per iteration (entry
  // 0 its start arrangement), then the settled result as the last entry
  // (with the feasibility settling, then the dropped result; when an
  // unoptimised arrangement won, the result alone).
  int best_start = 0;
  std::vector<double> distances;
  std::vector<std::array<Pose, 2>> trajectory;
  std::vector<ImitationStartSummary> starts;

  // With options.feasibility.enabled: the result's feasibility (table: the
  // test scene's), the feasibility terms at the result, and which candidate
  // the final settling kept and why.
  bool feasibility_checked = false;
  FeasibilityReport feasibility;
  double feasibility_cost = 0;
  std::string settling;

  int cost_evaluations = 0;      // forward passes psi -> rho -> G_W
  int gradient_evaluations = 0;  // of those, with the backward pass
  double seconds = 0;
  Termination termination = Termination::kConverged;
  std::string message;

  std::string BriefReport() const;
  std::string FullReport() const;
};

// Imitates `reference` with the objects of `test` (object i of the test scene
// takes the role of object i of the reference). Pure: no printing, no global
// state; safe to call from several threads at once with the same model.
// Throws OptionsError for invalid options, DataError when a scene is
// unusable (Scene::validate) or the model's projection does not fit its
// network.
ImitationSummary imitate(const ModelFile& model, const Scene& reference, const Scene& test,
                         const ImitationOptions& options = {});

// The normalised distance d(reference, scene) under `model` with its own
// projection (what imitate() minimises).
double metric_distance(const ModelFile& model, const Scene& reference, const Scene& scene,
                       Precision precision = kDefaultPrecision);

// The rigid motion taking an object from pose `from` to pose `to`, in the
// world frame (see ImitationSummary::motions).
Pose motion_between(const Pose& from, const Pose& to);

}  // namespace spatialrel
