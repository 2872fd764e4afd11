// The classes a dataset of the user's objects holds: objects that cannot
// show a class (two closed cubes have no cavity and do not lean) leave it
// out with the reason, the dataset of the other classes loads, and
// objects_info.json records the classes and the objects' rests; a class one
// of whose scenes cannot be placed is left out too, and fewer than two
// classes are refused.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>
#include <gtest/gtest.h>

#include "spatialrel/dataset.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/synth.hpp"
#include "synth/test_util.hpp"

namespace spatialrel {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

// A cube of side `s` as OBJ text, resting on z = 0.
std::string cube_obj(double s) {
  std::ostringstream o;
  for (int i = 0; i < 8; ++i) o << "v " << s * (i & 1) << " " << s * ((i >> 1) & 1) << " " << s * ((i >> 2) & 1) << "\n";
  o << "f 1 3 2\nf 2 3 4\nf 5 6 7\nf 6 8 7\nf 1 2 5\nf 2 6 5\nf 3 7 4\nf 4 7 8\nf 1 5 3\nf 3 5 7\nf 2 4 6\nf 4 8 6\n";
  return o.str();
}

bool lists(const std::vector<std::string>& lines, const std::string& prefix) {
  return std::any_of(lines.begin(), lines.end(), [&](const std::string& l) { return l.rfind(prefix, 0) == 0; });
}

TEST(UserClasses, TwoCubesLeaveOutTheClassesTheyCannotShow) {
  TempDir objects("cubes"), out("cubes_out");
  // 8 and 4 cm, kept at their size (the files are in metres).
  testing::write_text(objects / "big.obj", cube_obj(0.08));
  testing::write_text(objects / "small.obj", cube_obj(0.04));
  SynthOptions o;
  o.object_dirs = {objects.path()};
  o.object_units = 1.0;
  o.num_scenes = 24;
  o.num_splits = 2;
  o.write_examples = false;
  const SynthSummary s = generate_dataset(out.path(), o);
  // No cavity: nothing inside; cubes do not lean.
  for (const char* c : {"inside:", "inside_inclined:", "inclined:"}) EXPECT_TRUE(lists(s.impossible_classes, c)) << c;
  // Stacked and side by side they can be.
  for (const char* c : {"on_top:", "next_to:", "touching:"}) EXPECT_FALSE(lists(s.impossible_classes, c)) << c;
  int shown = 0;
  for (std::size_t l = 0; l < s.label_names.size(); ++l) {
    const bool left_out = lists(s.impossible_classes, s.label_names[l] + ":");
    EXPECT_EQ(s.scenes_per_label[l] == 0, left_out) << s.label_names[l];
    shown += left_out ? 0 : 1;
  }
  EXPECT_GE(shown, 2);
  EXPECT_EQ(shown + static_cast<int>(s.impossible_classes.size()), kNumRelations);

  // The dataset of the shown classes loads with all seven names.
  DatasetLoadOptions lo;
  lo.load_clouds = false;
  lo.num_splits = 2;
  const Dataset d = load_dataset(out.path(), lo);
  EXPECT_EQ(d.label_names.size(), static_cast<std::size_t>(kNumRelations));
  EXPECT_EQ(d.scenes.size(), 24u);
  const std::vector<int> counts = d.label_counts();
  for (std::size_t l = 0; l < counts.size(); ++l) EXPECT_EQ(counts[l], s.scenes_per_label[l]) << l;

  // objects_info.json: the classes, those left out with their reasons, and
  // each cube's six rests, upright on the file's bottom face.
  std::ifstream in(out / "objects_info.json");
  ASSERT_TRUE(in.good());
  const nlohmann::json info = nlohmann::json::parse(in);
  EXPECT_EQ(info["classes"].size(), static_cast<std::size_t>(shown));
  ASSERT_EQ(info["classes_left_out"].size(), s.impossible_classes.size());
  std::set<std::string> left_out;
  for (const auto& c : info["classes_left_out"]) {
    left_out.insert(c["class"].get<std::string>());
    EXPECT_FALSE(c["reason"].get<std::string>().empty());
  }
  EXPECT_EQ(left_out.count("inside"), 1u);
  ASSERT_EQ(info["objects"].size(), 2u);
  for (const auto& obj : info["objects"]) {
    SCOPED_TRACE(obj["name"].get<std::string>());
    ASSERT_EQ(obj["rests"].size(), 6u);
    EXPECT_EQ(obj["rests"][0]["use"], "upright");
    EXPECT_EQ(obj["rests"][0]["down_in_file"], nlohmann::json({0.0, 0.0, -1.0}));
  }
}

TEST(UserClasses, ADatasetNeedsTwoClasses) {
  // One placement try per class and scene: of the equal cubes' classes
  // (the same size: nothing is small enough to stand on the other's top)
  // fewer than two find a plausible placement in it, and the generator
  // refuses, listing what was left out, and writes no dataset.
  TempDir objects("cubes1"), out("cubes1_out");
  testing::write_text(objects / "a.obj", cube_obj(1.0));
  testing::write_text(objects / "b.obj", cube_obj(0.5));
  SynthOptions o;
  o.object_dirs = {objects.path()};
  o.num_scenes = 40;
  o.num_splits = 2;
  o.max_attempts_per_scene = 1;
  o.write_examples = false;
  try {
    generate_dataset(out.path(), o);
    FAIL() << "a dataset of fewer than two classes was written";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("at least two"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("inside:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("on_top:"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(out / "labels.tsv"));
}

TEST(UserClasses, AClassWhoseSceneCannotBePlacedIsLeftOut) {
  // Eight placement tries per scene: the probe of on_top_corner succeeds,
  // but one of its scenes finds no plausible placement in its eight. The
  // class is left out, naming that scene, and the scenes are spread over
  // the classes that remain.
  TempDir objects("cubes8"), out("cubes8_out");
  testing::write_text(objects / "big.obj", cube_obj(0.08));
  testing::write_text(objects / "small.obj", cube_obj(0.04));
  SynthOptions o;
  o.object_dirs = {objects.path()};
  o.object_units = 1.0;
  o.num_scenes = 60;
  o.num_splits = 2;
  o.max_attempts_per_scene = 8;
  o.write_examples = false;
  const SynthSummary s = generate_dataset(out.path(), o);
  ASSERT_TRUE(lists(s.impossible_classes, "on_top_corner: no plausible 'on_top_corner' scene in 8 attempts at scene"));
  int shown = 0, scenes = 0;
  for (std::size_t l = 0; l < s.label_names.size(); ++l) {
    if (s.scenes_per_label[l] > 0) ++shown;
    scenes += s.scenes_per_label[l];
    EXPECT_EQ(s.scenes_per_label[l] == 0, lists(s.impossible_classes, s.label_names[l] + ":")) << s.label_names[l];
  }
  EXPECT_GE(shown, 2);
  EXPECT_EQ(scenes, 60);
  DatasetLoadOptions lo;
  lo.load_clouds = false;
  lo.num_splits = 2;
  EXPECT_EQ(load_dataset(out.path(), lo).label_counts(), s.scenes_per_label);
}

}  // namespace
}  // namespace spatialrel
