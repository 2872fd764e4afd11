// The imitation benchmark (paper Sec. V-B, V-C), judged by the relation
// oracle instead of by eye (spatialrel_bench_imitation prints its tables).
//
// Known objects: reference scenes from the test set of one split of a
// generated dataset, every class, each imitated with pairs of other objects
// of the dataset placed side by side. Never-seen objects: the reference
// scenes of one scene per class, imitated with ordered pairs of the objects
// in the object folders (side by side, as the paper placed its five models).
// Only pairs whose shapes can show the reference's relation in its roles are
// asked (role_obstacle in relation.hpp); the others are counted by reason.
// Fresh objects: the same references with ordered pairs of procedural
// shapes drawn from a seed (shape_families.hpp), drawn at random and left
// out only when the generator's placer cannot put them into the relation.
// Beyond the classes: references of relations the generator's seven classes
// do not produce ("upside down on", "turned 45 deg on", "10 cm in front
// of", ...; continuous_relation.hpp), composed from the bundled objects of
// the folders, imitated with ordered pairs of shape-family objects drawn at
// random from the object seed, and judged by the relative pose
// (compare_relative_poses) instead of the oracle.
//
// Success (relation_matches in relation.hpp): the oracle names the
// reference's label as the result's relation, with the reference's base
// object where the relation has one; the oracle judges only - unless a
// variant's ImitationOptions ask it to take part in the choice. Every
// variant runs on the same combinations, and every result is judged by
// assess_feasibility (feasibility.hpp) on the imitator's table (the test
// scene's lowest point).
//
// From one camera's view (ImitationBenchmarkOptions::views): the reference
// and the test scene of every combination are each seen by a depth camera
// drawn from the seed (render_view; its labels give each object's seen
// points, kept in the object's frame), and every variant also imitates the
// views as seen ("NAME@view") and the views completed ("NAME@completed",
// complete_scene_views in perception.hpp). Such a result is judged by
// applying the poses it returns to the complete objects - what a robot
// would build - beside the variant's run on the complete clouds of the same
// combination; and every result is checked for an object through the table
// (its lowest point more than through_tolerance below the test scene's
// table) or through the other object (the oracle's penetration depth more
// than through_tolerance).
//
// Thread safety: run_imitation_benchmark runs `jobs` imitations at a time on
// threads of its own; the model is only read.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "spatialrel/imitation.hpp"
#include "spatialrel/model_file.hpp"
#include "spatialrel/perception.hpp"
#include "spatialrel/relation.hpp"
#include "spatialrel/scene.hpp"

namespace spatialrel {

// One imitator configuration of the benchmark: a column of the tables.
struct ImitationBenchmarkVariant {
  std::string name;  // e.g. "default+feasible"; '+' becomes '-' in file names
  ImitationOptions options;
};

struct ImitationBenchmarkOptions {
  // A generated dataset (load_dataset) whose split `split` (1-based) gives
  // the known objects' references: its test scenes, the first
  // `references_per_class` of each class, each with `known_tests` pairs of
  // other objects of the dataset.
  std::string dataset;
  int split = 1;
  int references_per_class = 3;
  int known_tests = 7;
  // Folders of never-seen objects (meshes and clouds, searched recursively;
  // one object per file stem), scaled so that their largest side is `fit`
  // (m). Never-seen references: the first reference of each class, each
  // with `unseen_tests` ordered pairs of these objects.
  std::vector<std::string> object_folders;
  double fit = 0.12;
  int unseen_tests = 24;
  // Fresh never-seen objects (the "fresh" set): `fresh_objects` objects of
  // the procedural shape families of shape_families.hpp (superquadrics,
  // extrusions, revolved profiles, unions of two primitives - kinds the
  // generator's catalogue has none of), drawn from `object_seed`; no
  // default was tuned on them, and a seed not used while tuning keeps it
  // so. References: the first of each class, as for the folders' objects,
  // each with `fresh_tests` ordered pairs drawn at random - not chosen by
  // the imitator's role rules (role_obstacle). A drawn pair is left out
  // only when the generator's placer finds no plausible scene of the
  // reference's relation with it in `fresh_attempts` draws
  // (FreshObjects::why_not_placeable in src/benchmark/fresh_objects.hpp) -
  // its physics (no intersection, support) and the few conditions it sets
  // itself (a measured cavity to hold, a base 4.5 or 9 cm high to lean
  // on) stand for "the relation cannot stand"; the reasons are counted.
  // 0 objects: no fresh set.
  int fresh_objects = 0;
  std::uint64_t object_seed = 1;
  // Beyond the classes: `beyond_tests` ordered pairs per reference, drawn
  // at random (seeded by `seed`) from `beyond_objects` shape-family objects
  // of `object_seed`.
  int beyond_objects = 12;
  int beyond_tests = 4;
  int fresh_tests = 24;
  int fresh_attempts = 100;
  // The object sets run ("known", "never-seen", "beyond", "fresh"); the
  // second and third need object_folders, the last fresh_objects.
  bool known = true;
  bool never_seen = true;
  bool beyond = true;
  bool fresh = true;
  // At most this many combinations per object set (0: all).
  int limit = 0;
  // Seeds the sampling of the test pairs.
  std::uint64_t seed = 1;
  // Only the combinations whose name ("set/reference/test") contains this.
  std::string only;
  // The columns; each variant imitates every combination.
  std::vector<ImitationBenchmarkVariant> variants;
  // Imitations run at the same time.
  int jobs = 2;
  // A folder (made if missing) for each combination's reference and test
  // scene and each variant's result scene and full report:
  // NNN-reference.pcd, NNN-test.pcd, NNN-VARIANT.pcd, NNN-VARIANT.txt.
  // Empty: none written. With views also NNN-reference-view.pcd,
  // NNN-test-view.pcd and NNN-test-completed.pcd.
  std::string scenes;

  // From one camera's view (the header's comment): each scene seen by
  // `camera` (its pose drawn from view_seed and the combination), the views
  // completed with `completion`; an object seen by fewer than
  // min_seen_points points is seen again from the next camera drawn.
  bool views = false;
  CameraOptions camera;
  CompletionOptions completion;
  std::uint64_t view_seed = 1;
  int min_seen_points = 30;
  // An object through the table or the other object by more than this (m).
  double through_tolerance = 0.005;

  // Ranges, and every variant's ImitationOptions::IsValid (whose reason is
  // passed on as it is).
  bool IsValid(std::string* why) const;
};

// A reference scene and a test pair to imitate it with.
struct ImitationCombination {
  std::string set;        // "known", "never-seen", "beyond" or "fresh"
  std::string reference;  // the reference scene's name, or the relation's
  int label = -1;         // the reference's class (-1: beyond the classes)
  int base = -1;          // the reference's base object (-1: none, or symmetric)
  Scene reference_scene;
  Scene test_scene;
  std::string test_name;  // "object0+object1"
  // Fresh set: what the imitator's role rules say of the pair
  // (role_obstacle's reason; empty when they allow it). Not a reason to
  // leave the pair out: the table counts these pairs and their successes.
  std::string role_obstacle;
  // Judged by the relative pose (the "beyond" set), with these tolerances.
  bool by_pose = false;
  RelativePoseTolerances tolerances;

  // With ImitationBenchmarkOptions::views: the views of both scenes and
  // their completions, each object in its own frame at its pose.
  struct Views {
    Scene reference, test;
    Scene reference_completed, test_completed;
    std::array<Pose, 2> cameras;  // world_T_camera of the reference's and the test's view
    double reference_table = 0, test_table = 0;  // the tables they were seen on (the lowest points)
    // Per test object, the completion's error against the complete object
    // by each method (CompletionMethod kNone, kColumns, kRevolve), and
    // whether kRevolve found a solid of revolution.
    std::array<std::array<CompletionError, 3>, 2> errors;
    std::array<bool, 2> revolved{{false, false}};
  };
  bool has_views = false;
  Views views;

  // "set/reference/test", what ImitationBenchmarkOptions::only matches.
  std::string name() const;
};

// What a run imitates, before it runs.
struct ImitationBenchmarkCases {
  std::vector<ImitationCombination> combinations;
  // Pairs left out because their shapes cannot show the reference's
  // relation in its roles, by what stands in the way (role_obstacle's
  // reason without its sizes), per set.
  std::map<std::string, int> left_out_known, left_out_unseen;
  // Fresh pairs left out because the generator's placer could not put them
  // into the reference's relation (ImitationBenchmarkOptions::fresh_objects),
  // by reason.
  std::map<std::string, int> left_out_fresh;
  // The dataset's class names (label i -> name).
  std::vector<std::string> label_names;
  // The relations beyond the classes, in the order of their table.
  std::vector<std::string> beyond_relations;

  int count(const std::string& set) const;  // combinations of one set
  int left_out_total(const std::string& set) const;
  const std::map<std::string, int>& left_out(const std::string& set) const;
};

// One variant's imitation of one combination, as judged.
struct ImitationOutcome {
  std::string variant;
  Relation relation = Relation::kNone;  // the oracle's verdict on the result
  bool success = false;                 // the relation and the base (or the relative pose)
  bool roles_swapped = false;           // the relation, but the other object as the base
  bool plausible = false;               // the oracle's plausibility report on the result
  // assess_feasibility on the result, and its reasons.
  bool feasible = false;
  bool interpenetrating = false, floating = false, unstable = false, moved = false, no_shape = false;
  std::string reasons;
  double seconds = 0;
  double ranking_seconds = 0, settling_seconds = 0;  // ImitationSummary's stages
  double initial_distance = 0, final_distance = 0;
  int evaluations = 0;
  int settled = 0;         // results settled in the physics
  std::string pose_match;  // by pose: RelativePoseMatch::BriefReport
  bool by_frames = false;  // by pose: matches without the objects' symmetries
  // The (complete) result's lowest point below the test scene's table (m,
  // > 0 below it) and the deepest penetration of one object into the other
  // (the oracle's penetration_depth, m); beyond through_tolerance an object
  // went through the table or through the other.
  double below_table = 0, penetration = 0;
  bool through_table = false, through_other = false;
};

// The figures of the tables, per set of known, never-seen or fresh objects.
// A row's n counts the pairs asked; the pairs left out are not in it (for
// the fresh set only those the physics showed cannot stand).
struct ImitationSetTable {
  struct Cell {
    int ok = 0, ok_feasible = 0, implausible = 0;  // implausible: of the successes
    double median_seconds = 0, p90_seconds = 0;
  };
  struct Row {
    std::string name;  // the class, or "all"
    int n = 0;
    std::vector<Cell> cells;  // per variant
  };
  // Per variant: successes, and of them the infeasible ones and their
  // reasons (a result may have several; "no shape" is not a reason alone).
  struct Reasons {
    int ok = 0, infeasible = 0, interpenetrating = 0, floating = 0, unstable = 0, moved = 0, no_shape = 0;
  };
  std::string set;
  std::map<std::string, int> left_out;
  std::vector<Row> rows;         // "all" first, then the classes with combinations
  std::vector<int> roles_swapped;  // per variant
  // Combinations the imitator's role rules would refuse (fresh set;
  // ImitationCombination::role_obstacle), and per variant their successes.
  int role_refused = 0;
  std::vector<int> role_refused_ok;
  std::vector<Reasons> reasons;  // per variant
  // Per variant: results through the table, through the other object, and
  // the worst of each (m).
  std::vector<int> through_table, through_other;
  std::vector<double> worst_below_table, worst_penetration;
  // With views, per CompletionMethod (kNone, kColumns, kRevolve), over the
  // test scenes' objects: the mean |bottom gap|, the objects whose
  // completion ends more than through_tolerance above the true bottom, the
  // mean distances true -> completed and completed -> true (m), and the
  // objects the revolution completed.
  struct Completion {
    int objects = 0, short_of_bottom = 0, revolved = 0;
    double mean_bottom_gap = 0, true_to_completed = 0, completed_to_true = 0;
  };
  std::vector<Completion> completion;
};

// The relations beyond the classes, per relation.
struct ImitationBeyondTable {
  struct Cell {
    int ok = 0;
    int by_frames = 0;  // matches by the objects' frames alone
    double median_seconds = 0;
  };
  struct Row {
    std::string name;  // the relation, or "all"
    int n = 0;
    std::vector<Cell> cells;  // per variant
  };
  std::vector<Row> rows;  // empty without combinations of the set
};

struct ImitationBenchmarkSummary {
  ImitationBenchmarkCases cases;
  std::vector<std::string> variants;
  // outcomes[combination][variant].
  std::vector<std::vector<ImitationOutcome>> outcomes;
  std::vector<ImitationSetTable> sets;  // the known, never-seen and fresh sets that ran
  ImitationBeyondTable beyond;
  bool views = false;               // ImitationBenchmarkOptions::views
  double through_tolerance = 0.005;  // ImitationBenchmarkOptions::through_tolerance

  // The tables as spatialrel_bench_imitation prints them.
  std::string Tables() const;
  // One line per imitation, with a header line.
  std::string Csv() const;
};

// The figures of the tables from the outcomes (summary.cases, .variants and
// .outcomes); run_imitation_benchmark fills them in.
void tabulate_imitation_benchmark(ImitationBenchmarkSummary* summary);

struct ImitationBenchmarkProgress {
  std::size_t done = 0, total = 0;  // imitations
  int successes = 0;
};

// The combinations of a run: loads the dataset and the object folders,
// samples the test pairs (deterministic for a seed) and keeps those that
// `options.only` matches - possibly none. Throws IoError, FormatError or
// DataError for the files, OptionsError for invalid options.
ImitationBenchmarkCases make_imitation_benchmark_cases(const ImitationBenchmarkOptions& options);

// Imitates every combination with every variant and judges the results;
// writes the scenes when options.scenes is set (IoError when the folder
// cannot be made or written). `on_progress` is called once before the
// first imitation (done 0, from the calling thread) and after each one
// (from the worker threads, one call at a time). The first failing
// imitation's exception is rethrown once the running ones have ended.
ImitationBenchmarkSummary run_imitation_benchmark(
    const ImitationBenchmarkOptions& options, const ModelFile& model, ImitationBenchmarkCases cases,
    const std::function<void(const ImitationBenchmarkProgress&)>& on_progress = {});
// The same on make_imitation_benchmark_cases(options); OptionsError when
// `options.only` matches no combination.
ImitationBenchmarkSummary run_imitation_benchmark(
    const ImitationBenchmarkOptions& options, const ModelFile& model,
    const std::function<void(const ImitationBenchmarkProgress&)>& on_progress = {});

}  // namespace spatialrel
