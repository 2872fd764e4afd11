// Spatial-relation datasets in the layout of the Freiburg Spatial Relations
// dataset (docs/method.md §13), which spatialrel_synth also writes:
//
//   ROOT/objects/**/NAME_uniform_leafzise_<spacing>.pcd   one cloud per object
//   ROOT/labels.tsv     header line, then SCENE<TAB>LABEL (integer), optionally
//                       <TAB>BASE: which object is the base (0: object 1 of
//                       scenes.txt, 1: object 2, -1: none - a symmetric
//                       relation); files without the column (the Freiburg
//                       set) load with every base -1
//   ROOT/scenes.txt     header line, then SCENE;tx,ty,tz;q2w,q2x,q2y,q2z;q1w,...
//                       t: object 2 relative to object 1's origin (world axes),
//                       q2: object 2's rotation, q1 (may be empty): object 1's
//   ROOT/cross_validation_splits/split{1..15}_{train,test}.txt   scene names
//   ROOT/cross_validation_splits_object_disjoint/...   (generated sets only)
//   ROOT/label_names.txt  optional: line i names label i (generated sets)
//   ROOT/views.tsv      optional: header line, then
//                       SCENE<TAB>tx,ty,tz<TAB>qw,qx,qy,qz<TAB>N0<TAB>N1 - a
//                       depth camera's view of the scene: the camera's pose
//                       (world_T_camera in the frame of scenes.txt: x right,
//                       y down, z forward) and the visible points per object
//   ROOT/views/SCENE.pcd  that view: x y z label (0, 1) [rgb] in the world
//                       frame of scenes.txt, VIEWPOINT = the camera's pose
//                       (spatialrel_synth --views; docs/dataset.md)
//
// Scene names are OBJ1_OBJ2_ID; object names contain no '_'. The Freiburg
// files name the clouds ..._0.001.pcd (sic, "leafzise"); any spacing is read.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "spatialrel/perception.hpp"
#include "spatialrel/scene.hpp"

namespace spatialrel {

struct DatasetScene {
  std::string name;                       // OBJ1_OBJ2_ID
  std::array<std::string, 2> object_names;
  std::array<int, 2> object_ids{{-1, -1}};  // indices into Dataset::objects
  // poses[0]: object 1 at the origin with rotation q1 (identity if empty);
  // poses[1]: object 2 at t with rotation q2.
  std::array<Pose, 2> poses;
  int label = -1;
  // The supporting, containing or leaned-against object: 0 (poses[0],
  // Scene::objects[0]), 1, or -1 for a symmetric relation (next to,
  // touching) or a dataset that does not say.
  int base = -1;
  // Index into Dataset::views of this scene's depth-camera view, or -1
  // (no views.tsv, or the scene left out of it).
  int view = -1;
};

// What one depth camera sees of a scene: the visible points of each object
// (labels from the complete scene, the table's points dropped), each in its
// object's frame, so that the view takes the scene's poses unchanged.
struct SceneView {
  Pose world_T_camera;  // camera to world (the scene's frame)
  std::array<ObjectCloud, 2> objects;
};

struct DatasetSplit {
  std::vector<int> train;  // indices into Dataset::scenes
  std::vector<int> test;
};

enum class SplitKind {
  kRandom,          // cross_validation_splits/ (the Freiburg splits)
  kObjectDisjoint,  // cross_validation_splits_object_disjoint/
};

struct DatasetLoadOptions {
  SplitKind splits = SplitKind::kRandom;
  // How many splits to read (files split1 .. splitN); the Freiburg set has 15.
  int num_splits = 15;
  // Whether to read the object clouds (false: names only, for quick listing).
  bool load_clouds = true;
  // Refuse object clouds with more points than this (guards memory).
  std::size_t max_points_per_object = 2'000'000;
  // Read views.tsv and views/ when the dataset has them (with load_clouds:
  // the view clouds too, else the camera poses alone).
  bool load_views = true;

  bool IsValid(std::string* why) const;
};

struct Dataset {
  std::string root;
  std::vector<ObjectCloud> objects;        // sorted by name
  std::vector<std::string> object_paths;   // same order
  std::vector<double> object_spacings;     // from the file name (m)
  std::vector<DatasetScene> scenes;        // in scenes.txt order
  std::vector<std::string> label_names;    // label i -> name ("label i" if unnamed)
  std::vector<DatasetSplit> splits;
  // The scenes' depth-camera views (DatasetScene::view), in views.tsv order.
  std::vector<SceneView> views;
  // Oddities that are not errors (e.g. a label for a scene scenes.txt does
  // not list - that label is ignored).
  std::vector<std::string> warnings;

  // Index of the object called `name`, or -1.
  int object_index(const std::string& name) const;
  // Index of the scene called `name`, or -1.
  int scene_index(const std::string& name) const;
  int num_labels() const { return static_cast<int>(label_names.size()); }
  // Scenes per label.
  std::vector<int> label_counts() const;
  // The two objects of scene i in their poses (object 1 of the file is
  // Scene::objects[0]). Throws DataError if the clouds were not loaded.
  Scene make_scene(std::size_t i) const;
  // Scene i as its depth camera saw it: the visible points of its objects
  // in the poses of make_scene(i). Throws DataError when the scene has no
  // view or the view clouds were not loaded.
  Scene make_view_scene(std::size_t i) const;
  bool has_views() const { return !views.empty(); }
  // The scenes among `indices` that have a view.
  std::vector<int> scenes_with_views(const std::vector<int>& indices) const;

 private:
  friend Dataset load_dataset(const std::string&, const DatasetLoadOptions&);
  friend Dataset merge_datasets(std::vector<Dataset>);
  std::map<std::string, int> object_by_name_;
  std::map<std::string, int> scene_by_name_;
};

// Reads a dataset. Throws IoError for a missing file or folder, FormatError
// (naming the file and line) for a malformed line, DataError for a scene
// naming an unknown object, a scene without a label,
// a split naming an unknown scene, or an empty split; for views.tsv, a view
// of an unknown scene, a scene viewed twice, a view file missing or holding
// other point counts than the index says. A label for a scene
// that scenes.txt does not list is ignored with a warning.
Dataset load_dataset(const std::string& root, const DatasetLoadOptions& options = {});

// Joins datasets into one, as if their folders were one (e.g. the
// generator's catalogue and the user's objects, to train on both): the
// objects of all, sorted by name as load_dataset sorts them, the scenes of
// each in the order given, their warnings, and no splits (a split belongs
// to its dataset). `root` is the roots joined by " + ". Throws DataError
// naming a dataset's root for an object name an earlier one has too (scene
// names hold object names), or for label names other than the first one's;
// OptionsError for an empty list.
Dataset merge_datasets(std::vector<Dataset> parts);

// ------------------------------------------------------------- views

// How a scene's view is taken: `camera` (its pose drawn per view over the
// table unless camera.use_pose), and the view kept only when each object
// shows at least min_points points; else another camera is drawn, up to
// max_draws cameras in all.
struct ViewOptions {
  CameraOptions camera;
  int min_points = 50;
  int max_draws = 20;

  bool IsValid(std::string* why) const;
};

// The view of `scene` by render_view, draw d (0-based) from
// core::mix_seed(seed, d): the points labelled 0 and 1 of the first draw
// in which each object has min_points of them, taken into the objects'
// frames (Scene::poses). Returns the number of draws made when a view was
// kept, else 0 (`view` is then untouched). Thread-safe; the same scene,
// options and seed give the same view. Throws OptionsError for invalid
// options, DataError for an invalid scene.
// `scan` (optional) receives the kept draw's scan without the table and
// unlabelled points and without its image layout (points, labels 0 and 1,
// colour when the camera gives it, the camera pose), the form
// views/SCENE.pcd stores.
int render_scene_view(const Scene& scene, const ViewOptions& options, std::uint64_t seed, SceneView* view,
                      Scan* scan = nullptr);

// The sample spacing render_view estimates for a cloud when
// CameraOptions::point_spacing is 0 (the median distance from up to 300 of
// its points to their 6th nearest neighbour), for callers that render the
// same objects many times and pass it as point_spacing.
double estimate_point_spacing(const Eigen::Matrix3Xf& points);

// `view` applied to `scene`: the scene with each object's points replaced
// by the view's (names and poses kept).
Scene apply_view(const Scene& scene, const SceneView& view);

// The view as a scan (world frame of `scene`, labels 0 and 1, its camera
// pose), the form views/SCENE.pcd stores; and back (points labelled other
// than 0 and 1 are dropped). scan_to_view throws DataError naming `origin`
// when an object has no point.
Scan view_to_scan(const Scene& scene, const SceneView& view);
SceneView scan_to_view(const Scan& scan, const Scene& scene, const std::string& origin = std::string());

// The file name of scene `name`'s view below ROOT/views/.
std::string view_file_name(const std::string& scene_name);

// Parses an object cloud's file name: "NAME_uniform_leafzise_SPACING.pcd" ->
// true with name and spacing; false for any other name.
bool parse_object_file_name(const std::string& file_name, std::string* name, double* spacing);

// The folder name of a split kind ("cross_validation_splits", ...).
const char* split_folder(SplitKind kind);

}  // namespace spatialrel
