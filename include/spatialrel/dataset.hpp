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
//
// Scene names are OBJ1_OBJ2_ID; object names contain no '_'. The Freiburg
// files name the clouds ..._0.001.pcd (sic, "leafzise"); any spacing is read.
#pragma once

#include <array>
#include <cstddef>
#include <map>
#include <string>
#include <vector>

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

 private:
  friend Dataset load_dataset(const std::string&, const DatasetLoadOptions&);
  friend Dataset merge_datasets(std::vector<Dataset>);
  std::map<std::string, int> object_by_name_;
  std::map<std::string, int> scene_by_name_;
};

// Reads a dataset. Throws IoError for a missing file or folder, FormatError
// (naming the file and line) for a malformed line, DataError for a scene
// naming an unknown object, a scene without a label,
// a split naming an unknown scene, or an empty split. A label for a scene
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

// Parses an object cloud's file name: "NAME_uniform_leafzise_SPACING.pcd" ->
// true with name and spacing; false for any other name.
bool parse_object_file_name(const std::string& file_name, std::string* name, double* spacing);

// The folder name of a split kind ("cross_validation_splits", ...).
const char* split_folder(SplitKind kind);

}  // namespace spatialrel
