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
#include <memory>
#include <string>
#include <vector>

#include "spatialrel/dataset.hpp"
#include "spatialrel/relation.hpp"
#include "spatialrel/scene.hpp"

namespace spatialrel {

struct SynthOptions {
  std::uint64_t seed = 1;
  // The objects: 0 the fixed catalogue of 28 objects (7 families); n > 0
  // n objects of the seven families in turn with random parameters
  // (docs/dataset.md), drawn from random_object_seed - new shapes of the
  // same kinds (superquadrics, star-shaped prisms and dishes among them),
  // for shape diversity or never-seen test objects.
  int random_objects = 0;
  std::uint64_t random_object_seed = 1;
  // Or fresh objects: every scene draws its own two random objects of the
  // random catalogue's kinds from random_object_seed (scene i's objects
  // depend on that seed, i and the class of scene i only), so the dataset
  // holds two objects per scene, none shared. Every scene split is then
  // object-disjoint: the object-disjoint splits are drawn as the random
  // ones (stratified by class, test_share in test), from their own seeds
  // (docs/dataset.md). Excludes random_objects, object_dirs and
  // group_share > 0 (a group shares one pair between scenes).
  bool fresh_objects = false;
  // Or the user's objects: the mesh files in these folders (recursive; one
  // object per file stem and folder, .obj preferred), each scaled so that
  // its largest side is object_fit metres and described by facts read from
  // its geometry (docs/dataset.md, "Objects from files"). Point clouds are
  // skipped with a warning (SynthSummary::warnings). Excludes
  // random_objects.
  std::vector<std::string> object_dirs;
  double object_fit = 0.12;  // as spatialrel_bench_imitation --fit
  // > 0: the files' sizes are kept instead, read as this many metres per
  // file unit (0.001 for millimetres); a mesh whose largest side is then
  // outside [0.01, 2] m is a DataError naming the file.
  double object_units = 0.0;
  // Scenes in total, spread evenly over the classes the objects can show
  // (all seven for the catalogues; the first num_scenes % classes classes
  // get one more).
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
  // Same-object groups (docs/dataset.md): this share of the blocks of seven
  // consecutive scenes (one per class) draws one pair of objects for the
  // whole block and places it in every class it can show, so that training
  // can contrast the same two objects in different relations
  // (TrainingOptions::same_objects_negative_probability); a class the pair
  // cannot show is drawn as usual. 0 gives the datasets the bundled model
  // was trained on.
  double group_share = 0.0;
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
  enum class FeasibilityCheck { kOff, kReport, kRequire };
  FeasibilityCheck feasibility = FeasibilityCheck::kOff;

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
  // Classes no pair of the objects could show, each with the reason
  // (e.g. "inside_inclined: no object is a container at least 4.5 cm deep",
  // or "on_top: no plausible scene in 500 attempts at scene 12 ..." when a
  // class's scene could not be placed); they have no scenes. Always empty
  // for the catalogues.
  std::vector<std::string> impossible_classes;
  // Files skipped or read with reservations (SynthOptions::object_dirs), and
  // other notes on the output (e.g. no object-disjoint splits for fewer
  // than four objects).
  std::vector<std::string> warnings;
  // With object_dirs: one line per object, its rests found by the
  // simulation and the one it stands in ("mug: upright on the file's
  // (0, 0, -1) of 3 stable rests, tips at 34 deg; lies in 1").
  std::vector<std::string> object_rests;
  double rest_search_seconds = 0.0;  // reading the files and finding their rests

  std::string BriefReport() const;
};

// ----------------------------------------------------- chosen arrangements

struct ArrangerOptions {
  // The objects, as SynthOptions::random_objects and random_object_seed.
  int random_objects = 0;
  std::uint64_t random_object_seed = 1;
  // Or the mesh files of these folders, as SynthOptions::object_dirs and
  // object_fit.
  std::vector<std::string> object_dirs;
  double object_fit = 0.12;  // as spatialrel_bench_imitation --fit
  // Their clouds, as SynthOptions::point_spacing and max_points_per_object
  // (a coarser default: arrangements are projected, not written).
  double point_spacing = 0.004;
  int max_points_per_object = 10'000;
  // Seed of the clouds' surface samples.
  std::uint64_t cloud_seed = 1;

  bool IsValid(std::string* why) const;
};

// The generator's objects and its placement of a chosen pair in a chosen
// relation - the same two objects in several relations, which tools compare
// (the ranking benchmark, the turn check). Immutable after construction:
// every const member may be called from several threads at once.
class ObjectArranger {
 public:
  // Builds the objects and samples their clouds (on all OpenMP threads).
  // Throws OptionsError for invalid options.
  explicit ObjectArranger(const ArrangerOptions& options = {});
  ~ObjectArranger();
  ObjectArranger(ObjectArranger&&) noexcept;
  ObjectArranger& operator=(ObjectArranger&&) noexcept;

  int num_objects() const;
  // Object i's cloud (object frame, metres, named after the object) and
  // family ("box", "can", "bottle", "bowl", "plate", "mug", "tray").
  const ObjectCloud& cloud(int i) const;
  std::string family(int i) const;

  // Whether `other` can be placed in `relation` to `base` at all (the base
  // has a flat top, a cavity, the height to lean on, ... as the relation
  // needs; for the leaning relations the other object is elongated).
  bool can_arrange(Relation relation, int base, int other) const;

  // A scene of objects `base` and `other` in `relation` (`base` holds,
  // contains or neighbours `other`), drawn from `seed` as the generator
  // draws its scenes: the base on the ground (z = 0) at the origin. Object
  // 0 of the scene is `base` unless base_second, then object 1. Tries up to
  // max_attempts draws; false when none gives a plausible scene of the
  // relation (the last reason in `why`). Throws OptionsError for an object
  // index out of range.
  bool arrange(Relation relation, int base, int other, std::uint64_t seed, Scene* scene,
               bool base_second = false, int max_attempts = 200, std::string* why = nullptr) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Writes a dataset into `out_dir` (created if missing; existing dataset files
// are overwritten). Throws OptionsError for invalid options, IoError when the
// folder cannot be written, DataError if a class cannot be filled (the
// catalogues); with object_dirs a class whose scenes cannot all be placed
// is left out instead (SynthSummary::impossible_classes; the scenes are
// spread over the others, and objects_info.json records the objects' rests
// and the classes left out), and the errors are those of load_user_objects
// (an object folder that does not exist, a file that cannot be read, fewer
// than two objects) and a DataError when fewer than two classes remain.
SynthSummary generate_dataset(const std::string& out_dir, const SynthOptions& options = {});

// ---------------------------------------------------- depth-camera views

// The views of a dataset (dataset.hpp: views.tsv, views/SCENE.pcd): each
// scene seen from one depth camera (render_view: the scene on a table at its
// lowest point, a z-buffer in which both objects and the table occlude, the
// sensor's noise), scene i's cameras drawn from core::mix_seed(seed, i).
struct DatasetViewOptions {
  ViewOptions view;
  std::uint64_t seed = 1;

  bool IsValid(std::string* why) const;
};

struct DatasetViewSummary {
  int scenes = 0;          // in the dataset
  int viewed = 0;          // written to views.tsv
  int redrawn = 0;         // viewed, but not by the first camera drawn
  std::vector<std::string> left_out;  // no camera of max_draws showed both objects
  long long total_points = 0;  // over the views' objects
  int min_points_per_object = 0;
  int max_points_per_object = 0;
  double seconds = 0.0;

  std::string BriefReport() const;
};

// Renders a view of every scene of the dataset in `root` (its complete
// clouds and poses) and writes views/SCENE.pcd and views.tsv there, in
// scenes.txt order; a scene no camera showed well enough is left out of
// views.tsv (DatasetViewSummary::left_out). The same dataset and options
// give the same files, whatever the thread count. Throws OptionsError for
// invalid options, the errors of load_dataset, IoError when the files
// cannot be written.
DatasetViewSummary write_dataset_views(const std::string& root, const DatasetViewOptions& options = {});

}  // namespace spatialrel
