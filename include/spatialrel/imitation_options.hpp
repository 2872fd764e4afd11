// The imitator's options, one group per stage of its pipeline
// (imitation.hpp; docs/method.md §10, §11):
//
//   candidates -> filters -> ranking -> refinement -> settling -> selection
//
// and an execution group (threads, arithmetic, seed, time limit, callback,
// what is reported). Each group has its own IsValid; each setting's comment
// says when it acts. imitation_option_table() lists every setting once, with
// the key under which poses.json records it and Python's imitate() takes it,
// and the spatialrel_imitate flag that sets it: the mirrors are read from
// that one table (and a test checks the tool's flags against it).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "spatialrel/feasibility.hpp"
#include "spatialrel/network.hpp"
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
  // What each object may do, in every stage: a pinned object keeps its pose
  // in every candidate and in the simulation.
  std::array<ObjectFreedom, 2> objects;

  // Generate (src/imitation/candidates.hpp): placements of one object (the
  // "mover") relative to the other (its base or neighbour); both roles are
  // tried.
  struct Candidates {
    // false: the test scene as given is the only candidate (the paper's
    // setting; then refinement does all the work).
    bool enabled = true;
    // Yaws of the mover about the vertical: this many, 360 / yaw_steps
    // degrees apart (both rounds).
    int yaw_steps = 8;
    // Also upside down and on each of its four sides, beside upright (both
    // rounds).
    bool flips = true;
    // Over the base: the mover's centre on a footprint_grid x footprint_grid
    // grid over the room its footprint leaves on the base's. Acts only in
    // the second round with local_factors kAll (the first round takes the
    // centre, the random placements any point).
    int footprint_grid = 3;
    // Beside and leaning: horizontal directions from the base, this many,
    // evenly spaced, starting at +x. Acts only in the second round with
    // local_factors kAll (the first round takes four, the random placements
    // any).
    int directions = 8;
    // Beside: gaps between the two objects (m); 0 is in contact.
    std::vector<double> distances{0.0, 0.02, 0.05, 0.10, 0.20};
    // Leaning on the base or inside it: the tilts the second round takes,
    // and the largest bounds the random placements' (degrees; the generator
    // leans objects by 20-50, plates by 55-70).
    std::vector<double> lean_deg{20.0, 35.0, 50.0, 65.0};
    // The tilts of the first round's leans (degrees). One tilt there
    // imitated as well as all four in the benchmark, with fewer placements
    // to rank (docs/results/imitation.md).
    std::vector<double> first_lean_deg{40.0};
    // Over an edge or a corner: the shares of the overhang that holds
    // (docs/method.md §11: 0 the mover's edge level with the base's top, 1
    // its centroid a margin inside the top's hull, from the two clouds) the
    // first round takes, and the second round with local_factors kAll; the
    // random placements draw between the smallest and the largest.
    std::vector<double> overhang_shares{0.5, 0.8};
    // Placements drawn at random over all of the above (seeded by
    // Execution::seed) beside the structured first round.
    int random = 8;
    // The second round varies each of the best `local_best` placements of
    // the first one factor at a time (local_factors); 0: no second round.
    // More than one imitated less well in the benchmark (more placements for
    // the metric to misrank).
    int local_best = 1;
    // What the second round varies: kAll every factor (every yaw, up
    // state, grid position, edge, direction, gap, tilt and the swapped
    // roles); kPose only the mover's turn (yaw, up state), tilt and gap.
    enum class Factors { kAll, kPose };
    Factors local_factors = Factors::kPose;

    bool IsValid(std::string* why) const;
  };
  Candidates candidates;

  // Filter: rules that remove placements before the metric sees them. Each
  // is named in ImitationSummary::filters with the count it removed.
  struct Filters {
    // "supports kept" (docs/method.md §11, "Roles"; supports.hpp): where
    // object i of the reference rests on the other object, only placements
    // of object i over the other (on its top, at an edge or a corner, into
    // its cavity, leaning inside it); where both stand on the table, only
    // placements beside each other or one leaning on the other. The
    // selection then prefers settled results that still keep them. When no
    // placement of that kind is possible (the freedoms), every kind is tried
    // and the summary says so.
    bool keep_supports = true;
    // The generator's sampling rules for leaning (role_obstacle,
    // relation.hpp), off by default: what a pair can show is decided by the
    // physics instead - leans are made on every base at a tilt that holds and
    // settled, and a lean inside is kept only where the mover went into the
    // base ("into the base"), docs/method.md §11.
    // "room to lean in": a lean inside only a base that can take the mover
    // so (role_obstacle for inside_inclined: a cavity at least 1 cm deep
    // whose opening the mover passes, 4.4 cm of height inside, a long axis
    // to lean along).
    bool lean_in_needs_room = false;
    // "room to lean on": a lean on only a base that can be leaned on so
    // (role_obstacle for inclined: a base 9 cm high, a mover with a long
    // axis to lean along).
    bool lean_on_needs_room = false;

    bool IsValid(std::string* why) const;
  };
  Filters filters;

  // Rank (src/imitation/ranking.hpp): each placement's distance to the
  // reference plus the feasibility terms E (feasibility_cost.hpp), which
  // refinement's cost adds too.
  struct Ranking {
    // The reference turned about the vertical through its centre this many
    // times, 360 / reference_turns degrees apart: d is the mean of the
    // distances to the turned copies' embeddings. It imitated less well
    // than the reference as it is in the benchmark, hence 1.
    int reference_turns = 1;
    // false: the distance alone (no feasibility terms).
    bool feasibility_terms = true;
    // The terms' weights: penetration (depth of each object's points inside
    // the other), support (some point of each object's bottom on the table
    // or on the other) and an upright prior (1 - cos of each object's tilt
    // from its up as given), kept small so that it breaks near ties towards
    // the objects' own up; 0 switches a term off. Act with feasibility_terms.
    double penetration_weight = 1.0;
    double support_weight = 1.0;
    double upright_weight = 0.01;
    // The terms' length scale in a 30 cm scene, scaled with the scene (m).
    // Acts with feasibility_terms.
    double length_scale = 0.01;

    bool IsValid(std::string* why) const;
  };
  Ranking ranking;

  // Refine (src/imitation/refinement.hpp): gradient descent from the best
  // candidates on the analytic gradient psi -> rho -> G_W. Every setting
  // but max_iterations acts only when max_iterations > 0.
  struct Refinement {
    // Solver iterations (Ceres) or Adam steps from each of the best
    // `starts` candidates; 0: none, the candidates are the results.
    int max_iterations = 0;
    int starts = 1;
    enum class Solver {
      // ceres::GradientProblemSolver on translations in R^3 and rotations on
      // Ceres' quaternion manifold, with the analytic gradient.
      kCeres,
      // The paper's loop (docs/method.md §10): Adam on (t, q) with the
      // quaternion's w held fixed, a fixed number of steps.
      kAdam,
    };
    Solver solver = Solver::kCeres;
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
    // The contact stage on each refined result (candidates always get it):
    // the lower object set on the table, the other lowered straight down
    // onto the table or onto it, whichever it meets first.
    bool contact = true;

    bool IsValid(std::string* why) const;
  };
  Refinement refinement;

  // Settle (src/imitation/settling.hpp): the best results by score are
  // checked with assess_feasibility as they are and, if that fails and
  // `drop` is on, after a drop onto the table in the simulation (pinned
  // objects stay, rotation-restricted ones turn only as allowed).
  struct Settling {
    // false: no settling; the result is the metric's best placement as it is.
    bool enabled = true;
    bool drop = true;
    // How many of the best results are settled at most.
    int count = 8;
    // Of the `count`, at most this many of one placement family (the same
    // placement but for the placed object's turn, its direction and, for
    // leaning, its tilt), while results of other families remain: a family
    // the physics refuses then does not fill the settling. 0: the best
    // `count` whatever their family.
    int per_family = 2;
    // Settle the best results in rank order, two at a time (on two threads;
    // the same results on any number), and stop once a feasible settled
    // result is as close as every result not yet settled was before
    // settling. false settles all `count`. Acts without
    // Selection::relation_check (which needs every result judged).
    bool stop_early = true;
    // The check and the drop's simulation. Its table is the test scene's
    // lowest point: fixed_table and table_z are the imitator's to set, and
    // IsValid refuses them set.
    FeasibilityOptions check;

    bool IsValid(std::string* why) const;
  };
  Settling settling;

  // Select (src/imitation/selection.hpp): of the settled results, the
  // feasible one the metric finds closest among those that keep the
  // reference's supports (Filters::keep_supports), else among the feasible
  // ones; when none is feasible, the best ranked result as it is.
  struct Selection {
    // true: also require the relation oracle to name the reference's
    // relation and base in the result - the oracle then takes part in the
    // decision (an opt-in for comparison; ImitationSummary::oracle_assisted
    // says so).
    bool relation_check = false;
    // With relation_check, when no feasible settled result shows the
    // relation: true keeps the closest feasible one, false the best ranked
    // result as it is. Acts only with relation_check.
    bool fallback_to_feasible = true;
    // A local search around the chosen feasible settled result
    // (src/imitation/local_search.hpp): this many rounds, each moving the
    // placed object by +-local_step along x and y and turning it by
    // +-local_turn_deg about the vertical, setting it onto its support,
    // measuring d and checking the closer moves in the physics; a move is
    // kept when d drops and the scene stays feasible with the same supports,
    // the step halved when none is. 0: none.
    int local_search_rounds = 0;
    // The local search's step in a 30 cm scene, scaled with the scene (m),
    // and its turn (degrees). Act with local_search_rounds > 0.
    double local_step = 0.01;
    double local_turn_deg = 10.0;

    bool IsValid(std::string* why) const;
  };
  Selection selection;

  // How the work runs and what is reported.
  struct Execution {
    // OpenMP threads of the network, the projection and the settling (0: the
    // OpenMP default).
    int threads = 0;
    // The network's arithmetic (network.hpp): bf16 on AMX where the CPU has
    // it (fp32 elsewhere).
    Precision precision = kDefaultPrecision;
    // Seeds the random candidates (Candidates::random).
    std::uint64_t seed = 1;
    // Wall-time limit of the whole call, seconds (0: none); checked between
    // refinement iterations, so it acts with Refinement::max_iterations > 0.
    // When it runs out, the best result so far is returned.
    double max_seconds = 0;
    // Report the relation oracle's verdict on the reference and the result
    // in the summary (reporting only: the oracle does not choose the result).
    bool report_relations = true;
    // Called after every iteration of every refined start (and once per
    // start without refinement), from the calling thread; kStop ends the
    // imitation with the best result so far (robot software uses it for
    // progress, pictures and early stops). Not recorded in poses.json.
    std::function<CallbackResult(const ImitationIteration&)> callback;

    bool IsValid(std::string* why) const;
  };
  Execution execution;

  // Every group's IsValid, and that some object may move.
  bool IsValid(std::string* why) const;
};

// One setting of ImitationOptions (imitation_option_table()).
struct ImitationOptionInfo {
  // "group.setting" (or "objects"): the key in poses.json's "options" object
  // (nested by group) and Python's imitate() keyword (group=dict(setting=...)).
  std::string key;
  // The spatialrel_imitate flag that sets it ("" when only --options and
  // Python set it).
  std::string flag;
  // The JSON type of its value: "boolean", "integer", "number", "string"
  // (one of `choices`), "numbers" (an array), "freedoms" or "object".
  std::string type;
  std::vector<std::string> choices;
};

// Every setting of ImitationOptions but the callback, in the order of the
// struct.
const std::vector<ImitationOptionInfo>& imitation_option_table();

// The value of setting `key` as JSON text; throws OptionsError for an unknown key.
std::string get_imitation_option(const ImitationOptions& options, const std::string& key);
// Sets setting `key` from JSON text; throws OptionsError naming the key for
// an unknown key or a value of the wrong type or choice (IsValid still
// judges the value's range).
void set_imitation_option(ImitationOptions* options, const std::string& key, const std::string& json);

// All settings as one JSON object, nested by group (what poses.json records).
std::string imitation_options_to_json(const ImitationOptions& options);
// The settings of a JSON object as imitation_options_to_json writes it,
// applied to `options` (settings absent from the object keep their value).
// Throws OptionsError naming `where` and the key path for an unknown key or
// a bad value.
void apply_imitation_options_json(ImitationOptions* options, const std::string& json, const std::string& where);

}  // namespace spatialrel
