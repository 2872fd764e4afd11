// The generator on the user's mesh files (SynthOptions::object_dirs): the
// facts read from the bundled meshes are what the objects are, a dataset of
// the real meshes loads like the catalogue's and its labels agree with the
// oracle, and bad folders and files are typed errors naming them.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>

#include <gtest/gtest.h>

#include "spatialrel/dataset.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/relation.hpp"
#include "spatialrel/synth.hpp"
#include "support/fixtures.hpp"
#include "synth/catalog.hpp"
#include "synth/oracle_util.hpp"
#include "synth/test_util.hpp"
#include "synth/user_objects.hpp"

namespace spatialrel {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

void write_obj(const std::string& path, const TriangleMesh& m) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream out(path);
  for (Eigen::Index i = 0; i < m.vertices.cols(); ++i) {
    out << "v " << m.vertices(0, i) << " " << m.vertices(1, i) << " " << m.vertices(2, i) << "\n";
  }
  for (Eigen::Index f = 0; f < m.faces.cols(); ++f) {
    out << "f " << m.faces(0, f) + 1 << " " << m.faces(1, f) + 1 << " " << m.faces(2, f) + 1 << "\n";
  }
}

bool mentions(const std::vector<std::string>& lines, const std::string& what) {
  return std::any_of(lines.begin(), lines.end(), [&](const std::string& l) { return l.find(what) != std::string::npos; });
}

TEST(UserObjects, FactsReadFromTheBundledMeshesAreWhatTheObjectsAre) {
  // data/objects holds bowl, box and can; real/mesh the shared meshes
  // (another can: "can2"), real/pcd two clouds.
  std::vector<std::string> warnings;
  const auto objects = synth::load_user_objects({testing::source_path("data/objects")}, 0.15, &warnings);
  std::map<std::string, const synth::ObjectModel*> by_name;
  for (const auto& m : objects) {
    EXPECT_EQ(m.name.find('_'), std::string::npos) << m.name;
    EXPECT_NEAR(2 * m.half_extent.maxCoeff(), 0.15, 1e-9) << m.name;
    by_name[m.name] = &m;
  }
  for (const char* name : {"bowl", "box", "can", "bottle", "can2", "cereal", "concavebox", "jenga", "milk", "mug",
                           "tray"}) {
    ASSERT_EQ(by_name.count(name), 1u) << name;
  }
  EXPECT_EQ(objects.size(), 11u);
  // The clouds are skipped by name.
  EXPECT_TRUE(mentions(warnings, "teapot.pcd"));
  EXPECT_TRUE(mentions(warnings, "torus.pcd"));
  auto at = [&](const char* n) { return *by_name.at(n); };
  // Vessels: containers with their floor inside the box, below the rim.
  for (const char* n : {"bowl", "mug", "tray"}) {
    SCOPED_TRACE(n);
    const synth::ObjectModel& m = at(n);
    EXPECT_TRUE(m.container);
    EXPECT_FALSE(m.flat_top);
    EXPECT_LT(m.floor_z, m.half_extent.z() - 0.01);
    EXPECT_GT(m.floor_z, -m.half_extent.z());
    EXPECT_GT(m.floor_half.minCoeff(), 0.01);
    EXPECT_LE(m.floor_half.maxCoeff(), m.opening_half.maxCoeff() + 0.01);
  }
  EXPECT_TRUE(at("bowl").round);
  EXPECT_EQ(at("bowl").family, synth::Family::kBowl);
  EXPECT_EQ(at("tray").family, synth::Family::kTray);
  // The mug's handle widens its box in y: the cavity sits off the centre,
  // on the side away from the handle, by about half the handle's reach.
  EXPECT_FALSE(at("mug").round);
  EXPECT_GT(std::abs(at("mug").floor_centre.y()), 0.015);
  EXPECT_NEAR(at("mug").floor_centre.x(), 0.0, 0.005);
  // Closed shapes: flat tops, no cavity; cuboids may lie on a side.
  for (const char* n : {"box", "can", "can2", "cereal", "jenga"}) {
    SCOPED_TRACE(n);
    EXPECT_TRUE(at(n).flat_top);
    EXPECT_FALSE(at(n).container);
  }
  for (const char* n : {"can", "can2"}) {
    EXPECT_TRUE(at(n).round) << n;
    EXPECT_EQ(at(n).family, synth::Family::kCan) << n;
  }
  EXPECT_FALSE(at("box").round);
  EXPECT_TRUE(at("box").can_lie);
  EXPECT_TRUE(at("jenga").can_lie);
  EXPECT_FALSE(at("can").can_lie);
  // Tall and thin: they lean; the bottle's neck and the carton's gable top
  // are no flat tops.
  for (const char* n : {"bottle", "milk", "cereal", "can2"}) EXPECT_TRUE(at(n).elongated) << n;
  for (const char* n : {"bottle", "milk"}) {
    EXPECT_FALSE(at(n).flat_top) << n;
    EXPECT_FALSE(at(n).container) << n;
  }
  EXPECT_TRUE(at("bottle").round);
  for (const char* n : {"bowl", "box", "jenga", "mug", "tray"}) EXPECT_FALSE(at(n).elongated) << n;
}

// A small dataset of the real meshes: it loads with the dataset reader like
// the catalogue's, has a scene of every class its objects can show, and the
// oracle agrees with its labels.
TEST(UserObjects, ADatasetOfTheRealMeshesLoadsAndAgreesWithTheOracle) {
  SynthOptions o;
  o.object_dirs = {testing::source_path("data/objects/real/mesh")};
  o.num_scenes = 28;
  o.num_splits = 2;
  o.seed = 3;
  const TempDir dir("synth_user");
  const SynthSummary s = generate_dataset(dir.path(), o);
  std::cout << s.BriefReport() << "\n";
  EXPECT_EQ(s.num_objects, 8);
  EXPECT_EQ(s.num_scenes, 28);
  EXPECT_TRUE(mentions(s.warnings, "mug.obj"));  // not a closed surface
  // The classes are those shown plus those listed as impossible.
  int shown = 0;
  for (int l = 0; l < kNumRelations; ++l) {
    const std::string name = relation_name(static_cast<Relation>(l));
    const bool impossible = std::any_of(s.impossible_classes.begin(), s.impossible_classes.end(),
                                        [&](const std::string& c) { return c.rfind(name + ":", 0) == 0; });
    EXPECT_NE(s.scenes_per_label[static_cast<std::size_t>(l)] > 0, impossible) << name;
    shown += impossible ? 0 : 1;
  }
  // Stacking, containing, leaning and neighbouring all occur among these
  // objects (cans and boxes, a tray and a mug, a bottle and a carton).
  EXPECT_GE(shown, 6);
  for (Relation r : {Relation::kOnTop, Relation::kOnTopCorner, Relation::kInside, Relation::kNextTo,
                     Relation::kInclined, Relation::kTouching}) {
    EXPECT_GT(s.scenes_per_label[static_cast<std::size_t>(r)], 0) << relation_name(r);
  }
  DatasetLoadOptions lo;
  lo.num_splits = 2;
  const Dataset d = load_dataset(dir.path(), lo);
  ASSERT_EQ(d.scenes.size(), 28u);
  EXPECT_EQ(d.objects.size(), 8u);
  ASSERT_EQ(d.num_labels(), kNumRelations);
  EXPECT_EQ(d.splits.size(), 2u);
  lo.splits = SplitKind::kObjectDisjoint;
  EXPECT_EQ(load_dataset(dir.path(), lo).splits.size(), 2u);
  // labels.tsv carries the base column; examples/ one file per class shown.
  EXPECT_EQ(testing::read_text(dir / "labels.tsv").rfind("scene\tlabel\tbase\n", 0), 0u);
  for (int l = 0; l < kNumRelations; ++l) {
    const std::string name = relation_name(static_cast<Relation>(l));
    EXPECT_EQ(fs::exists(dir / ("examples/" + name + ".pcd")), s.scenes_per_label[static_cast<std::size_t>(l)] > 0)
        << name;
  }
  EXPECT_LE(testing::oracle_misses(d, "real meshes"), 3);
}

TEST(UserObjects, TheArrangerTakesTheSameFolders) {
  ArrangerOptions o;
  o.object_dirs = {testing::source_path("data/objects/real/mesh")};
  const ObjectArranger a(o);
  ASSERT_EQ(a.num_objects(), 8);
  int tray = -1, can = -1;
  for (int i = 0; i < a.num_objects(); ++i) {
    if (a.cloud(i).name == "tray") tray = i;
    if (a.cloud(i).name == "can") can = i;
  }
  ASSERT_GE(tray, 0);
  ASSERT_GE(can, 0);
  EXPECT_EQ(a.family(tray), "tray");
  EXPECT_TRUE(a.can_arrange(Relation::kInside, tray, can));
  EXPECT_FALSE(a.can_arrange(Relation::kInside, can, tray));
  EXPECT_TRUE(a.can_arrange(Relation::kOnTop, can, tray));
}

// Which error, naming what.
template <typename E, typename F>
void expect_error(F&& f, const std::string& named, const std::string& problem) {
  try {
    f();
    ADD_FAILURE() << "no error; expected one naming " << named;
  } catch (const E& e) {
    EXPECT_NE(std::string(e.what()).find(named), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(problem), std::string::npos) << e.what();
  }
}

TEST(UserObjects, BadFoldersAndFilesAreTypedErrorsNamingThem) {
  const TempDir dir("synth_user_bad");
  const std::string missing = dir / "nowhere";
  expect_error<IoError>([&] { synth::load_user_objects({missing}, 0.15); }, missing, "does not exist");
  // Only a cloud: nothing usable, and the cloud is named in the warnings.
  const std::string clouds = dir / "clouds";
  testing::write_text(clouds + "/pot.pcd", "# not read\n");
  expect_error<DataError>([&] { synth::load_user_objects({clouds}, 0.15); }, clouds, "no usable object");
  std::vector<std::string> warnings;
  try {
    synth::load_user_objects({clouds}, 0.15, &warnings);
  } catch (const DataError&) {
  }
  EXPECT_TRUE(mentions(warnings, "pot.pcd")) << (warnings.empty() ? "" : warnings[0]);
  // One mesh: a scene needs two.
  const std::string one = dir / "one";
  write_obj(one + "/crate_big.obj", synth::make_box({0.2, 0.1, 0.1}));
  expect_error<DataError>([&] { synth::load_user_objects({one}, 0.15); }, one, "only one");
  // Two stems that clean to one name get a number; the same stem in two
  // formats is one object.
  write_obj(one + "/cratebig.obj", synth::make_box({0.1, 0.1, 0.1}));
  testing::write_text(one + "/cratebig.stl", "solid x\nendsolid x\n");
  const auto two = synth::load_user_objects({one}, 0.15);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[0].name, "cratebig");
  EXPECT_EQ(two[1].name, "cratebig2");
  // A file that is no mesh, and a sheet without volume, name the file.
  const std::string bad = dir / "bad";
  write_obj(bad + "/a.obj", synth::make_box({0.1, 0.1, 0.1}));
  testing::write_text(bad + "/broken.obj", "v 0 0 0\nf 1 2 3 4 5\n");
  expect_error<Error>([&] { synth::load_user_objects({bad}, 0.15); }, "broken.obj", "");
  const std::string sheet = dir / "sheet";
  write_obj(sheet + "/a.obj", synth::make_box({0.1, 0.1, 0.1}));
  TriangleMesh square;
  square.vertices.resize(3, 4);
  square.vertices << 0, 1, 1, 0, 0, 0, 1, 1, 0, 0, 0, 0;
  square.faces.resize(3, 2);
  square.faces << 0, 0, 1, 2, 2, 3;
  write_obj(sheet + "/paper.obj", square);
  expect_error<DataError>([&] { synth::load_user_objects({sheet}, 0.15); }, "paper.obj", "no volume");
  // generate_dataset passes the errors on, naming the folder.
  SynthOptions o;
  o.object_dirs = {missing};
  expect_error<IoError>([&] { generate_dataset(dir / "out", o); }, missing, "does not exist");
  EXPECT_FALSE(fs::exists(dir / "out/labels.tsv"));
}

TEST(UserObjects, OptionsRejectMixingAndOutOfRangeSizes) {
  std::string why;
  SynthOptions o;
  o.object_dirs = {"somewhere"};
  EXPECT_TRUE(o.IsValid(&why)) << why;  // the folder is checked when read
  o.random_objects = 14;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("exclude"), std::string::npos) << why;
  EXPECT_THROW(generate_dataset("unused", o), OptionsError);
  o.random_objects = 0;
  o.object_fit = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  o.object_fit = 0.15;
  o.object_dirs = {""};
  EXPECT_FALSE(o.IsValid(&why));
  ArrangerOptions a;
  a.object_dirs = {"somewhere"};
  a.random_objects = 14;
  EXPECT_FALSE(a.IsValid(&why));
  EXPECT_EQ(synth::object_name_of_stem("my_can.v2"), "mycanv2");
  EXPECT_EQ(synth::object_name_of_stem("___"), "object");
}

}  // namespace
}  // namespace spatialrel
