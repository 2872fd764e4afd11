// The generated dataset: layout, balance, determinism, plausibility of every
// scene, object-disjoint splits, and agreement with the relation oracle.
#include <filesystem>
#include <iostream>
#include <set>

#include <map>

#include <gtest/gtest.h>

#include "spatialrel/dataset.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/feasibility.hpp"
#include "spatialrel/relation.hpp"
#include "spatialrel/synth.hpp"
#include "synth/placement.hpp"
#include "synth/oracle_util.hpp"
#include "synth/test_util.hpp"

namespace spatialrel {
namespace {

namespace fs = std::filesystem;
using testing::oracle_agreement;
using testing::TempDir;

// The full-size default dataset (546 scenes). CTest runs every test in its
// own process, so the checks of this one generation share one test.
class FullDataset : public ::testing::Test {
 protected:
  void SetUp() override {
    SynthOptions o;
    o.seed = 7;
    summary_ = generate_dataset(dir_.path(), o);
    std::cout << summary_.BriefReport() << "\n";
  }
  void CheckLayoutAndBalance();
  void CheckObjectDisjointSplits();
  void CheckEveryScenePlausible();
  void CheckOracleAgreement();
  TempDir dir_{"synth_full"};
  SynthSummary summary_;
};

TEST_F(FullDataset, LayoutBalanceSplitsPlausibilityAndOracle) {
  CheckLayoutAndBalance();
  CheckObjectDisjointSplits();
  CheckEveryScenePlausible();
  CheckOracleAgreement();
}

void FullDataset::CheckLayoutAndBalance() {
  SCOPED_TRACE("layout and balance");
  // The summary records the time (a figure for docs/results/generator.md,
  // not a limit: speed is measured by benchmarks, and a sanitizer build is
  // many times slower).
  EXPECT_GT(summary_.seconds, 0.0);
  const Dataset d = load_dataset(dir_.path());
  EXPECT_EQ(d.scenes.size(), 546u);
  EXPECT_GE(d.objects.size(), 25u);
  ASSERT_EQ(d.num_labels(), kNumRelations);
  for (int l = 0; l < kNumRelations; ++l) {
    EXPECT_EQ(d.label_names[l], relation_name(static_cast<Relation>(l)));
    EXPECT_EQ(d.label_counts()[l], 78) << d.label_names[l];
  }
  ASSERT_EQ(d.splits.size(), 15u);
  for (const auto& s : d.splits) {
    EXPECT_EQ(s.train.size() + s.test.size(), 546u);
    std::set<int> all(s.train.begin(), s.train.end());
    for (int i : s.test) EXPECT_TRUE(all.insert(i).second) << "scene in train and test";
  }
  for (std::size_t k = 0; k < d.objects.size(); ++k) {
    EXPECT_GE(d.objects[k].size(), 5000) << d.objects[k].name;
    EXPECT_LE(d.objects[k].size(), 40000) << d.objects[k].name;
    // The file name states the spacing the cloud was sampled at.
    EXPECT_GE(d.object_spacings[k], 0.002);
    EXPECT_LE(d.object_spacings[k], 0.004);
  }
  for (int l = 0; l < kNumRelations; ++l) {
    EXPECT_TRUE(fs::exists(dir_ / ("examples/" + std::string(relation_name(static_cast<Relation>(l))) + ".pcd")));
  }
}

void FullDataset::CheckObjectDisjointSplits() {
  SCOPED_TRACE("object-disjoint splits");
  DatasetLoadOptions lo;
  lo.splits = SplitKind::kObjectDisjoint;
  lo.load_clouds = false;
  const Dataset d = load_dataset(dir_.path(), lo);
  ASSERT_EQ(d.splits.size(), 15u);
  for (const auto& s : d.splits) {
    std::set<int> train_objects;
    for (int i : s.train) train_objects.insert(d.scenes[i].object_ids.begin(), d.scenes[i].object_ids.end());
    for (int i : s.test) {
      for (int o : d.scenes[i].object_ids) EXPECT_EQ(train_objects.count(o), 0u) << d.objects[o].name;
    }
    EXPECT_GE(s.test.size(), 10u);
    EXPECT_GE(s.train.size(), 150u);
    // Every class in every test set with at least 6 scenes (--min-class-test).
    std::vector<int> per_class(kNumRelations, 0);
    for (int i : s.test) ++per_class[static_cast<std::size_t>(d.scenes[i].label)];
    for (int l = 0; l < kNumRelations; ++l) EXPECT_GE(per_class[l], 6) << d.label_names[l];
  }
  EXPECT_GE(summary_.object_disjoint_min_class_test_scenes, 6);
  // No two splits hold out the same objects.
  std::set<std::vector<int>> tests;
  for (const auto& s : d.splits) EXPECT_TRUE(tests.insert(s.test).second) << "two equal test sets";
}

void FullDataset::CheckEveryScenePlausible() {
  SCOPED_TRACE("physical plausibility");
  // Rebuild each scene's meshes in the poses read back from scenes.txt and
  // check them exactly: no intersection, every object supported.
  DatasetLoadOptions lo;
  lo.load_clouds = false;
  lo.num_splits = 0;
  const Dataset d = load_dataset(dir_.path(), lo);
  const auto catalog = synth::build_catalog();
  const synth::SceneSampler sampler(catalog, synth::PlacementOptions{});
  auto index_of = [&](const std::string& name) {
    for (int i = 0; i < static_cast<int>(catalog.size()); ++i) {
      if (catalog[i].name == name) return i;
    }
    return -1;
  };
  auto iso = [](const Pose& p) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = p.rotation_matrix();
    t.translation() = p.translation;
    return t;
  };
  int plausible = 0;
  for (const auto& s : d.scenes) {
    synth::Placement pl;
    pl.base = index_of(s.object_names[0]);
    pl.other = index_of(s.object_names[1]);
    EXPECT_GE(pl.base, 0);
    EXPECT_GE(pl.other, 0);
    if (pl.base < 0 || pl.other < 0) continue;
    pl.base_pose = iso(s.poses[0]);
    pl.other_pose = iso(s.poses[1]);
    const synth::PlausibilitySummary r = sampler.check(pl);
    EXPECT_TRUE(r.plausible) << s.name << ": " << r.problem;
    // Resting and touching objects are within the contact tolerance; the
    // others keep their distance.
    const int label = s.label;
    if (label == static_cast<int>(Relation::kNextTo)) {
      EXPECT_GE(r.min_gap, 0.025) << s.name;
    } else {
      EXPECT_LE(r.min_gap, 0.002) << s.name;
    }
    plausible += r.plausible;
  }
  EXPECT_EQ(plausible, static_cast<int>(d.scenes.size()));
}

void FullDataset::CheckOracleAgreement() {
  SCOPED_TRACE("oracle agreement");
  const Dataset d = load_dataset(dir_.path());
  EXPECT_GE(oracle_agreement(d, "seed 7, 546 scenes"), 0.99);
}

TEST(Generate, SameSeedSameBytesOtherSeedOtherBytes) {
  SynthOptions o;
  o.num_scenes = 35;
  o.num_splits = 3;
  o.seed = 3;
  const TempDir a("synth_a"), b("synth_b"), c("synth_c");
  generate_dataset(a.path(), o);
  generate_dataset(b.path(), o);
  o.seed = 4;
  generate_dataset(c.path(), o);
  int files = 0, differing = 0;
  for (const auto& entry : fs::recursive_directory_iterator(a.path())) {
    if (!entry.is_regular_file()) continue;
    const std::string rel = fs::relative(entry.path(), a.path()).string();
    ++files;
    EXPECT_EQ(testing::read_text(entry.path().string()), testing::read_text(b / rel)) << rel;
    if (!fs::exists(c / rel) || testing::read_text(entry.path().string()) != testing::read_text(c / rel)) ++differing;
  }
  EXPECT_EQ(files, 28 + 3 + 2 * 3 * 2 + 7);  // clouds, 3 tables, 2 kinds x 3 splits x 2, examples
  EXPECT_NE(testing::read_text(a / "scenes.txt"), testing::read_text(c / "scenes.txt"));
  EXPECT_GT(differing, files / 2);  // the clouds are sampled with the seed too
}

TEST(Generate, OracleAgreesOnSeveralSeeds) {
  for (std::uint64_t seed : {11u, 12u, 13u}) {
    SynthOptions o;
    o.seed = seed;
    o.num_scenes = 140;
    o.num_splits = 2;
    o.write_examples = false;
    const TempDir dir("synth_seed");
    generate_dataset(dir.path(), o);
    DatasetLoadOptions lo;
    lo.num_splits = 2;
    const Dataset d = load_dataset(dir.path(), lo);
    EXPECT_GE(oracle_agreement(d, "seed " + std::to_string(seed) + ", 140 scenes"), 0.99) << seed;
  }
}

// SynthOptions::feasibility: the generator judges its scenes by the one
// definition (assess_feasibility), as written to disk and loaded back.
TEST(Generate, FeasibilityReportCountsAndRequireRejects) {
  SynthOptions o;
  o.seed = 5;
  o.num_scenes = 14;
  o.num_splits = 1;
  o.write_examples = false;
  DatasetLoadOptions lo;
  lo.num_splits = 1;
  auto judged = [&](const std::string& dir) {
    const Dataset d = load_dataset(dir, lo);
    std::vector<int> feasible(kNumRelations, 0);
    for (std::size_t i = 0; i < d.scenes.size(); ++i)
      if (assess_feasibility(d.make_scene(i)).feasible) ++feasible[static_cast<std::size_t>(d.scenes[i].label)];
    return feasible;
  };
  const TempDir off("synth_feas_off"), report("synth_feas_report"), require("synth_feas_require");
  const SynthSummary s_off = generate_dataset(off.path(), o);
  EXPECT_TRUE(s_off.feasible_per_label.empty());
  o.feasibility = SynthOptions::FeasibilityCheck::kReport;
  const SynthSummary s_report = generate_dataset(report.path(), o);
  // Reporting changes nothing written, and its counts are those of the files.
  EXPECT_EQ(testing::read_text(off / "scenes.txt"), testing::read_text(report / "scenes.txt"));
  EXPECT_EQ(s_report.feasible_per_label, judged(report.path()));
  EXPECT_EQ(s_report.infeasible_placements, 0);
  o.feasibility = SynthOptions::FeasibilityCheck::kRequire;
  const SynthSummary s_require = generate_dataset(require.path(), o);
  EXPECT_EQ(s_require.feasible_per_label, std::vector<int>(kNumRelations, 2));
  EXPECT_EQ(judged(require.path()), std::vector<int>(kNumRelations, 2));
  // Seed 5's leaning scenes are not all feasible as first placed
  // (docs/results/feasibility.md), so some were rejected.
  int reported = 0;
  for (int f : s_report.feasible_per_label) reported += f;
  EXPECT_LT(reported, 14);
  EXPECT_GT(s_require.infeasible_placements, 0);
  EXPECT_NE(s_require.BriefReport().find("infeasible placements"), std::string::npos) << s_require.BriefReport();
}

// A class that cannot be filled is a DataError naming the class, and nothing
// is written: the clouds are sampled first but written only after every scene
// has been placed.
TEST(Generate, UnfillableClassWritesNothing) {
  SynthOptions o;
  o.seed = 2;
  o.num_scenes = 28;
  o.num_splits = 1;
  o.max_attempts_per_scene = 1;
  const TempDir dir("synth_unfillable");
  try {
    generate_dataset(dir.path(), o);
    ADD_FAILURE() << "28 scenes of one placement attempt each: expected a DataError";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("attempts"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "objects"));
  EXPECT_FALSE(fs::exists(dir / "labels.tsv"));
  EXPECT_FALSE(fs::exists(dir / "scenes.txt"));
}

TEST(Generate, RejectsInvalidOptions) {
  SynthOptions o;
  std::string why;
  o.num_scenes = 3;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THROW(generate_dataset("unused", o), OptionsError);
  o = SynthOptions();
  o.test_share = 1.0;
  EXPECT_FALSE(o.IsValid(&why));
  o = SynthOptions();
  o.point_spacing = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  o = SynthOptions();
  o.random_objects = 5;  // fewer than two of each family
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_TRUE(SynthOptions().IsValid(&why));
}

TEST(Generate, GroupsShowOnePairInSeveralClassesAndTheDefaultIsUnchanged) {
  SynthOptions o;
  o.num_scenes = 28;
  o.num_splits = 1;
  o.seed = 6;
  o.write_examples = false;
  const TempDir plain("synth_plain"), grouped("synth_grouped");
  generate_dataset(plain.path(), o);
  o.group_share = 1.0;
  generate_dataset(grouped.path(), o);
  DatasetLoadOptions lo;
  lo.num_splits = 1;
  for (const bool groups : {false, true}) {
    const Dataset d = load_dataset(groups ? grouped.path() : plain.path(), lo);
    ASSERT_EQ(d.scenes.size(), 28u);
    // The largest number of scenes of one block of seven sharing a pair.
    int largest = 0;
    for (int block = 0; block < 4; ++block) {
      std::map<std::pair<std::string, std::string>, int> count;
      for (int i = 7 * block; i < 7 * block + 7; ++i) {
        const auto& n = d.scenes[static_cast<std::size_t>(i)].object_names;
        largest = std::max(largest, ++count[std::minmax(n[0], n[1])]);
      }
    }
    if (groups) {
      EXPECT_GE(largest, 4);
      EXPECT_GE(oracle_agreement(d, "groups"), 0.95);
    } else {
      EXPECT_LE(largest, 2);
    }
  }
  o.group_share = 1.5;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
}

TEST(Generate, RandomObjectsGiveADatasetOfNewShapes) {
  SynthOptions o;
  o.num_scenes = 14;
  o.num_splits = 1;
  o.random_objects = 21;
  o.random_object_seed = 9;
  o.write_examples = false;
  const TempDir dir("synth_random");
  const SynthSummary s = generate_dataset(dir.path(), o);
  EXPECT_EQ(s.num_objects, 21);
  DatasetLoadOptions lo;
  lo.num_splits = 1;
  const Dataset d = load_dataset(dir.path(), lo);
  ASSERT_EQ(d.scenes.size(), 14u);
  for (const auto& scene : d.scenes) {
    EXPECT_EQ(scene.name.rfind("rand", 0), 0u) << scene.name;
  }
  EXPECT_GE(oracle_agreement(d, "random objects"), 0.85);
}

}  // namespace
}  // namespace spatialrel
