// Training and evaluation of the metric (docs/method.md §6, §9): kNN statistics with known
// answers, triplet sampling, a short run that lowers the loss and separates
// two classes, bit-exact resume and the stop/checkpoint path.
#include <array>
#include <filesystem>
#include <map>

#include <set>

#include <gtest/gtest.h>
#include <omp.h>

#include "projection/projection_test_util.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/evaluation.hpp"
#include "spatialrel/training.hpp"
#include "metric/pose_changes.hpp"
#include "metric/tiny_dataset.hpp"

namespace spatialrel {
namespace {

namespace fs = std::filesystem;
using testing::box_surface;

// ------------------------------------------------------------------ kNN

TEST(NeighbourStats, TwoSeparatedClustersAreRetrievedPerfectly) {
  // 6 points near (0,0) with label 0 and 6 near (10,0) with label 1.
  Eigen::MatrixXd p(2, 12);
  std::vector<int> labels;
  for (int i = 0; i < 12; ++i) {
    p.col(i) << (i < 6 ? 0.0 : 10.0) + 0.1 * i, 0.05 * (i % 3);
    labels.push_back(i < 6 ? 0 : 1);
  }
  const NeighbourStats s = neighbour_stats(p, labels, 2);
  EXPECT_EQ(s.scenes, 12);
  EXPECT_DOUBLE_EQ(s.three_of_five, 1.0);
  EXPECT_DOUBLE_EQ(s.five_of_five, 1.0);
  EXPECT_EQ(s.confusion[0][0], 6);
  EXPECT_EQ(s.confusion[1][1], 6);
}

TEST(NeighbourStats, KnownAnswerOnALine) {
  // Points on a line at 0..9 with labels 0 0 0 0 1 1 1 1 1 1.
  // Nearest five of each point (ties to the lower index): x-out-of-5 by hand.
  Eigen::MatrixXd p(1, 10);
  std::vector<int> labels;
  for (int i = 0; i < 10; ++i) {
    p(0, i) = i;
    labels.push_back(i < 4 ? 0 : 1);
  }
  // Neighbours: 0:{1,2,3,4,5} same 3; 1:{0,2,3,4,5} 3; 2:{1,3,0,4,5} 3;
  // 3:{2,4,1,5,0} 3; 4:{3,5,2,6,1} 2; 5:{4,6,3,7,2} 3; 6..9: 5 of 5
  // except 6:{5,7,4,8,3} 4. So >=3: all but point 4 -> 9/10; 5/5: 7,8,9.
  const NeighbourStats s = neighbour_stats(p, labels, 2);
  EXPECT_DOUBLE_EQ(s.three_of_five, 0.9);
  EXPECT_DOUBLE_EQ(s.five_of_five, 0.3);
}

// ------------------------------------------------------ a tiny dataset

using testing::tiny_dataset;

NetworkArchitecture small_architecture() {
  NetworkArchitecture a;
  a.resolution = 32;
  a.view_layers = {LayerSpec::Conv(8, 5), LayerSpec::Elu(), LayerSpec::MaxPool(),
                   LayerSpec::Conv(12, 3), LayerSpec::Elu(), LayerSpec::MaxPool(),
                   LayerSpec::Conv(12, 3), LayerSpec::Elu(), LayerSpec::MaxPool()};
  a.fusion_layers = {LayerSpec::Dense(16), LayerSpec::Elu()};
  return a;
}

TrainingOptions small_options(std::uint64_t iterations) {
  TrainingOptions o;
  o.iterations = iterations;
  o.batch_triplets = 8;
  o.projection.resolution = 32;
  o.optimizer.type = OptimizerOptions::Type::kAdam;
  o.optimizer.learning_rate = 1e-3;
  o.optimizer.sgdr_period = 0;
  o.checkpoint_every = 0;
  o.seed = 5;
  return o;
}

TEST(Training, TripletsHaveTheRightLabelsAndAreReproducible) {
  const Dataset d = tiny_dataset();
  const TrainingOptions o = small_options(1);
  std::vector<int> labels, again;
  const std::vector<Scene> a = sample_triplets(d, d.splits[0].train, o, 7, &labels);
  const std::vector<Scene> b = sample_triplets(d, d.splits[0].train, o, 7, &again);
  ASSERT_EQ(a.size(), 3u * o.batch_triplets);
  EXPECT_EQ(labels, again);
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].poses[0].translation, b[k].poses[0].translation);
  }
  for (int t = 0; t < o.batch_triplets; ++t) {
    EXPECT_EQ(labels[3 * t], labels[3 * t + 1]);
    EXPECT_GE(labels[3 * t], 0);
    EXPECT_NE(labels[3 * t], labels[3 * t + 2]);
    // A randomised negative has a label of its own, -1 - its column.
    EXPECT_TRUE(labels[3 * t + 2] >= 0 || labels[3 * t + 2] == -1 - (3 * t + 2));
  }
  // Another step draws other scenes.
  const std::vector<Scene> c = sample_triplets(d, d.splits[0].train, o, 8);
  EXPECT_NE(a[0].poses[1].translation, c[0].poses[1].translation);
}

// The tiny dataset with its "on top" scenes' base named (object 0 is the
// lower box); "next to" stays symmetric.
Dataset tiny_dataset_with_bases() {
  Dataset d = tiny_dataset();
  for (DatasetScene& s : d.scenes) s.base = s.label == 0 ? 0 : -1;
  return d;
}

// Which object of an "on top" scene is the base: the lower one.
int lower_object(const Scene& s) {
  return s.world_points(0).row(2).minCoeff() < s.world_points(1).row(2).minCoeff() ? 0 : 1;
}

TEST(Training, KeptRolesOrientAnchorAndPositiveAndMirrorTheNegative) {
  const Dataset d = tiny_dataset_with_bases();
  TrainingOptions o = small_options(1);
  o.batch_triplets = 64;
  o.role_negative_probability = 1.0;
  o.augmentation.translation_noise = 0;
  o.augmentation.rotation_noise_deg = 0;
  o.augmentation.rotate_about_z = false;
  o.augmentation.random_negative_probability = 0;
  std::vector<int> labels;
  const std::vector<Scene> a = sample_triplets(d, d.splits[0].train, o, 3, &labels);
  std::array<int, 2> bases_seen{{0, 0}};
  int on_top_anchors = 0;
  for (int t = 0; t < o.batch_triplets; ++t) {
    const Scene &anchor = a[3 * t], &positive = a[3 * t + 1], &negative = a[3 * t + 2];
    EXPECT_EQ(labels[3 * t], labels[3 * t + 1]);
    EXPECT_NE(labels[3 * t], labels[3 * t + 2]);
    if (labels[3 * t] == 0 * 3 + 2 || labels[3 * t] == 0 * 3 + 1) {  // on top, base 1 or 0
      ++on_top_anchors;
      const int base = lower_object(anchor);
      ++bases_seen[static_cast<std::size_t>(base)];
      EXPECT_EQ(labels[3 * t], 3 * 0 + base + 1);
      EXPECT_EQ(lower_object(positive), base);
      // The negative is the anchor's scene with the objects swapped.
      EXPECT_EQ(labels[3 * t + 2], 3 * 0 + (1 - base) + 1);
      EXPECT_EQ(lower_object(negative), 1 - base);
      EXPECT_TRUE(negative.objects[0].points.isApprox(anchor.objects[1].points));
      EXPECT_TRUE(negative.objects[1].points.isApprox(anchor.objects[0].points));
    } else {
      EXPECT_EQ(labels[3 * t], 3 * 1 + 0);  // next to: no base
    }
  }
  EXPECT_GT(on_top_anchors, 16);
  EXPECT_GT(bases_seen[0], 4);  // both roles are shown
  EXPECT_GT(bases_seen[1], 4);

  // Role-blind training keeps the dataset's labels as the classes.
  o.keep_roles = false;
  sample_triplets(d, d.splits[0].train, o, 3, &labels);
  for (int l : labels) EXPECT_TRUE(l == 0 || l == 1 || l < 0);
}

TEST(Training, SameObjectNegativesHoldTheAnchorsObjectsInTheSameChannels) {
  const Dataset d = tiny_dataset_with_bases();
  std::vector<int> all(d.scenes.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  auto pair_of = [](const Scene& s) {
    return std::minmax(s.objects[0].name, s.objects[1].name);
  };
  // The pairs shown in both relations.
  std::set<std::pair<std::string, std::string>> on_top, next_to, both;
  for (std::size_t i = 0; i < d.scenes.size(); ++i) {
    const Scene s = d.make_scene(i);
    if (s.objects[0].name == s.objects[1].name) continue;
    (d.scenes[i].label == 0 ? on_top : next_to).insert(pair_of(s));
  }
  for (const auto& p : on_top) {
    if (next_to.count(p)) both.insert(p);
  }
  ASSERT_FALSE(both.empty());
  for (bool roles : {true, false}) {
    TrainingOptions o = small_options(1);
    o.keep_roles = roles;
    o.batch_triplets = 96;
    o.same_objects_negative_probability = 1.0;
    o.augmentation.translation_noise = 0;
    o.augmentation.rotation_noise_deg = 0;
    o.augmentation.rotate_about_z = false;
    o.augmentation.random_negative_probability = 1.0;  // never for a same-object negative
    std::vector<int> labels;
    const std::vector<Scene> a = sample_triplets(d, all, o, 5, &labels);
    int contrasts = 0;
    for (int t = 0; t < o.batch_triplets; ++t) {
      const Scene &anchor = a[3 * t], &negative = a[3 * t + 2];
      if (anchor.objects[0].name == anchor.objects[1].name || !both.count(pair_of(anchor))) continue;
      ++contrasts;
      SCOPED_TRACE(anchor.objects[0].name + " " + anchor.objects[1].name);
      EXPECT_GE(labels[3 * t + 2], 0);  // a dataset scene, not a random transform
      EXPECT_NE(labels[3 * t + 2], labels[3 * t]);
      EXPECT_EQ(negative.objects[0].name, anchor.objects[0].name);
      EXPECT_EQ(negative.objects[1].name, anchor.objects[1].name);
    }
    EXPECT_GT(contrasts, 10) << roles;
  }
  TrainingOptions bad = small_options(1);
  bad.same_objects_negative_probability = 1.5;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
}

// --lean-near-miss: an inclined anchor's same-object near miss is its pair
// touching, and a touching anchor's comes from next_to and inclined; without
// it inclined has no partner across a boundary.
TEST(Training, LeanNearMissesPairInclinedWithTouching) {
  Dataset d = tiny_dataset();
  d.label_names = {"inclined", "touching", "next_to"};
  const std::size_t n = d.scenes.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (d.scenes[i].label != 1) continue;
    DatasetScene copy = d.scenes[i];
    copy.label = 2;
    copy.name += "_far";
    d.scenes.push_back(copy);
  }
  // The scenes of two different objects: each such pair shows every
  // relation here, so each anchor has same-object scenes of both others.
  std::vector<int> all;
  for (std::size_t i = 0; i < d.scenes.size(); ++i) {
    if (d.scenes[i].object_ids[0] != d.scenes[i].object_ids[1]) all.push_back(static_cast<int>(i));
  }
  for (bool lean : {true, false}) {
    SCOPED_TRACE(lean ? "lean near misses" : "the three pairs");
    TrainingOptions o = small_options(1);
    o.keep_roles = false;
    o.batch_triplets = 200;
    o.same_objects_negative_probability = 1.0;
    o.near_miss_share = 1.0;
    o.lean_near_miss = lean;
    o.augmentation.random_negative_probability = 0;
    std::vector<int> labels;
    sample_triplets(d, all, o, 9, &labels);
    std::map<int, std::set<int>> negative_labels;
    for (int t = 0; t < o.batch_triplets; ++t) negative_labels[labels[3 * t]].insert(labels[3 * t + 2]);
    if (lean) {
      EXPECT_EQ(negative_labels[0], std::set<int>({1}));     // inclined: touching only
      EXPECT_EQ(negative_labels[1], std::set<int>({0, 2}));  // touching: both partners
    } else {
      EXPECT_EQ(negative_labels[1], std::set<int>({2}));     // touching: next_to only
      EXPECT_EQ(negative_labels[0], std::set<int>({1, 2}));  // inclined: any other
    }
    EXPECT_EQ(negative_labels[2], std::set<int>({1}));  // next_to: touching
  }
}

// The horizontal gap between the objects of s along their centroids' offset.
double horizontal_gap(const Scene& s, int moved) {
  const Eigen::Matrix3Xf a = s.world_points(1 - moved), b = s.world_points(moved);
  Eigen::Vector3f u = b.rowwise().mean() - a.rowwise().mean();
  u.z() = 0;
  u.normalize();
  return (u.transpose() * b).minCoeff() - (u.transpose() * a).maxCoeff();
}

double relative_yaw_deg(const Scene& s, int moved) {
  auto heading = [&](int i) {
    const Eigen::Matrix3d r = s.poses[static_cast<std::size_t>(i)].rotation_matrix();
    return std::atan2(r(1, 0), r(0, 0));
  };
  double d = std::fmod((heading(moved) - heading(1 - moved)) * 180 / M_PI + 720.0, 180.0);
  return d;
}

// A change must make the object look different: a box upside down does
// not, an open box (a cup) does; on a side, a flat box does and a cube not.
TEST(PoseChanges, OnlyChangesThatShowAreVisible) {
  auto scene_of = [](const Eigen::Matrix3Xf& points) {
    Scene s;
    s.objects[0].points = points;
    s.objects[1].points = points;
    return s;
  };
  const Eigen::Matrix3Xf box = box_surface({-0.04f, -0.03f, 0.0f}, {0.04f, 0.03f, 0.02f}, 0.003f);
  const Eigen::Matrix3Xf cube = box_surface({-0.03f, -0.03f, 0.0f}, {0.03f, 0.03f, 0.06f}, 0.003f);
  // The cup: the box without its top face.
  std::vector<int> kept;
  for (Eigen::Index i = 0; i < box.cols(); ++i)
    if (box(2, i) < 0.02f - 1e-4f) kept.push_back(static_cast<int>(i));
  Eigen::Matrix3Xf cup(3, static_cast<Eigen::Index>(kept.size()));
  for (std::size_t k = 0; k < kept.size(); ++k) cup.col(static_cast<Eigen::Index>(k)) = box.col(kept[k]);
  using metric::PoseChange;
  EXPECT_FALSE(metric::change_is_visible(scene_of(box), 1, PoseChange::kUpsideDown));
  EXPECT_TRUE(metric::change_is_visible(scene_of(cup), 1, PoseChange::kUpsideDown));
  EXPECT_TRUE(metric::change_is_visible(scene_of(box), 1, PoseChange::kOnSide));
  EXPECT_FALSE(metric::change_is_visible(scene_of(cube), 1, PoseChange::kOnSide));
  EXPECT_TRUE(metric::change_is_visible(scene_of(cube), 1, PoseChange::kTurned));
  EXPECT_TRUE(metric::change_is_visible(scene_of(cube), 1, PoseChange::kFarther));
}

TEST(Training, PoseContrastsChangeThePlacedObjectOfOneSideOfTheTriplet) {
  const Dataset d = tiny_dataset_with_bases();
  for (bool roles : {true, false}) {
    SCOPED_TRACE(roles ? "roles kept" : "roles ignored");
    TrainingOptions o = small_options(1);
    o.keep_roles = roles;
    o.batch_triplets = 96;
    o.pose_contrast_probability = 1.0;
    o.augmentation.translation_noise = 0;
    o.augmentation.rotation_noise_deg = 0;
    o.augmentation.rotate_about_z = false;
    o.augmentation.swap_probability = 0;
    std::vector<int> labels;
    const std::vector<Scene> a = sample_triplets(d, d.splits[0].train, o, 4, &labels);
    ASSERT_EQ(labels.size(), a.size());
    std::array<int, 4> seen{};
    int anchors_changed = 0;
    for (int t = 0; t < o.batch_triplets; ++t) {
      SCOPED_TRACE("triplet " + std::to_string(t));
      const int la = labels[3 * t], lp = labels[3 * t + 1], ln = labels[3 * t + 2];
      constexpr int kOffset = 1 << 20;
      ASSERT_EQ(la, lp);  // anchor and positive changed alike or not at all
      ASSERT_NE(la >= kOffset, ln >= kOffset);  // exactly one side changed
      const bool anchor_changed = la >= kOffset;
      anchors_changed += anchor_changed;
      const int change = (anchor_changed ? la - kOffset : ln - kOffset) % 4;
      ++seen[static_cast<std::size_t>(change)];
      // The positive's scene unchanged and changed: the same objects in the
      // same channels, the other object where it was.
      const Scene& plain = anchor_changed ? a[3 * t + 2] : a[3 * t + 1];
      const Scene& changed = anchor_changed ? a[3 * t + 1] : a[3 * t + 2];
      ASSERT_EQ(plain.objects[0].name, changed.objects[0].name);
      ASSERT_EQ(plain.objects[1].name, changed.objects[1].name);
      // The class: 3 * label + base + 1 with roles, the label without.
      const int cls = (anchor_changed ? la - kOffset : ln - kOffset) / 4;
      const bool on_top = roles ? cls < 3 : cls == 0;
      // With roles the placed object of "next to" (no base) is in channel 1;
      // role-blind, in either.
      const int moved = on_top ? 1 - lower_object(plain) : roles || changed.poses[0] == plain.poses[0] ? 1 : 0;
      if (on_top && roles) {
        EXPECT_EQ(lower_object(changed), lower_object(plain));
      }
      const std::size_t other = static_cast<std::size_t>(1 - moved);
      EXPECT_TRUE(changed.poses[other] == plain.poses[other]);
      const Eigen::Matrix3d r0 = plain.poses[static_cast<std::size_t>(moved)].rotation_matrix();
      const Eigen::Matrix3d r1 = changed.poses[static_cast<std::size_t>(moved)].rotation_matrix();
      // Set back on its support.
      EXPECT_NEAR(changed.world_points(moved).row(2).minCoeff(), plain.world_points(moved).row(2).minCoeff(), 1e-5);
      if (change < 2) {
        EXPECT_TRUE(metric::change_is_visible(plain, moved, static_cast<metric::PoseChange>(change)));
      }
      switch (change) {
        case 0: EXPECT_NEAR(r0.col(2).dot(r1.col(2)), -1.0, 1e-9); break;
        case 1: EXPECT_NEAR(r0.col(2).dot(r1.col(2)), 0.0, 1e-9); break;
        case 2:
          EXPECT_NEAR(r0.col(2).dot(r1.col(2)), 1.0, 1e-9);
          EXPECT_NEAR(std::min(relative_yaw_deg(plain, moved), 180 - relative_yaw_deg(plain, moved)), 0.0, 1e-6);
          EXPECT_NEAR(relative_yaw_deg(changed, moved), 45.0, 1e-6);
          break;
        case 3: {
          EXPECT_FALSE(on_top);
          EXPECT_TRUE(r0.isApprox(r1));
          const double farther = horizontal_gap(changed, moved) - horizontal_gap(plain, moved);
          EXPECT_GE(farther, 0.05 - 1e-5);
          EXPECT_LE(farther, 0.10 + 1e-5);
          break;
        }
      }
      // Beside the other object, a turned object keeps its gap.
      if (!on_top && change != 3) {
        EXPECT_NEAR(horizontal_gap(changed, moved), horizontal_gap(plain, moved), 1e-5);
      }
    }
    // The tiny dataset's boxes mostly look the same upside down: that change
    // is drawn only where change_is_visible says otherwise (checked above).
    for (int c = 1; c < 4; ++c) EXPECT_GT(seen[static_cast<std::size_t>(c)], 3) << "change " << c;
    EXPECT_GT(anchors_changed, 20);
    EXPECT_LT(anchors_changed, 76);
  }
  TrainingOptions bad = small_options(1);
  bad.pose_contrast_probability = -0.1;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("pose_contrast"), std::string::npos);
}

TEST(Training, KeptRolesTellASceneFromItsMirror) {
  const Dataset d = tiny_dataset_with_bases();
  TrainingOptions o = small_options(150);
  o.step.loss.triplets = LossOptions::Triplets::kAllInBatch;
  ModelFile m = make_training_model(o, small_architecture());
  train(d, d.splits[0].train, o, &m);
  const Projector projector(o.projection);
  // Held-out "on top" scenes and their mirrors (the roles swapped): the
  // mirror is farther from the scene than another held-out scene of the
  // same relation and base, on average.
  std::vector<Scene> scenes, mirrors;
  for (int i : d.splits[0].test) {
    if (d.scenes[static_cast<std::size_t>(i)].label != 0) continue;
    scenes.push_back(d.make_scene(static_cast<std::size_t>(i)));
    Scene m2 = scenes.back();
    std::swap(m2.objects[0], m2.objects[1]);
    std::swap(m2.poses[0], m2.poses[1]);
    mirrors.push_back(m2);
  }
  ASSERT_GE(scenes.size(), 2u);
  const int n = static_cast<int>(scenes.size());
  Eigen::MatrixXf images(m.network.architecture().input_size(), n), mirrored(images.rows(), n);
  projector.project_batch(scenes, images.data());
  projector.project_batch(mirrors, mirrored.data());
  const Eigen::MatrixXf e = m.network.embed(images, Precision::kFp32);
  const Eigen::MatrixXf em = m.network.embed(mirrored, Precision::kFp32);
  double to_mirror = 0, to_same = 0;
  int pairs = 0;
  for (int i = 0; i < n; ++i) {
    to_mirror += (e.col(i) - em.col(i)).norm() / n;
    for (int j = 0; j < n; ++j)
      if (j != i) {
        to_same += (e.col(i) - e.col(j)).norm();
        ++pairs;
      }
  }
  to_same /= pairs;
  EXPECT_GT(to_mirror, 1.5 * to_same) << "scene to its mirror " << to_mirror << ", to the same relation " << to_same;
}

TEST(Training, RejectsScenesThatCannotFormTriplets) {
  const Dataset d = tiny_dataset();
  const TrainingOptions o = small_options(1);
  ModelFile m = make_training_model(o, small_architecture());
  EXPECT_THROW(train(d, {0, 1, 2}, o, &m), DataError);  // one label only
}

class ShortRun : public ::testing::TestWithParam<LossOptions::Triplets> {};

TEST_P(ShortRun, LowersTheLossAndSeparatesTwoClasses) {
  const Dataset d = tiny_dataset();
  TrainingOptions o = small_options(150);
  o.step.loss.triplets = GetParam();
  ModelFile m = make_training_model(o, small_architecture());
  const Projector projector(o.projection);
  const SplitEvaluation before = evaluate_scenes(d, d.splits[0].test, m.network, projector);
  const TrainingSummary s = train(d, d.splits[0].train, o, &m);
  EXPECT_EQ(s.iterations, 150u);
  EXPECT_LT(s.last.loss, 0.5 * s.first.loss) << s.BriefReport();
  if (GetParam() == LossOptions::Triplets::kAllInBatch) {
    // 24 columns of two labels carry far more triplets than the 8 sampled
    // ones: more than ten times as many in each of the last 15 steps.
    EXPECT_GT(s.last.triplets, 15 * 8 * 10) << s.BriefReport();
  }
  const SplitEvaluation after = evaluate_scenes(d, d.splits[0].test, m.network, projector);
  // Held-out scenes: different labels end up farther apart than equal ones.
  EXPECT_GT(after.mean_dissimilar, 2.0 * after.mean_similar)
      << "before " << before.mean_similar << " / " << before.mean_dissimilar;
}

INSTANTIATE_TEST_SUITE_P(Triplets, ShortRun,
                         ::testing::Values(LossOptions::Triplets::kGiven,
                                           LossOptions::Triplets::kAllInBatch),
                         [](const auto& info) {
                           return info.param == LossOptions::Triplets::kGiven ? "Sampled"
                                                                              : "BatchAll";
                         });

// Also with pose contrasts, whose visibility of a change the training loop
// keeps per object across steps: the resumed run starts without it.
TEST(Training, ResumeIsBitExact) {
  for (const double pose_contrasts : {0.0, 1.0}) {
    SCOPED_TRACE(pose_contrasts > 0 ? "pose contrasts" : "relations only");
    const Dataset d = pose_contrasts > 0 ? tiny_dataset_with_bases() : tiny_dataset();
    const fs::path dir = fs::path(::testing::TempDir()) / "resume_test";
    fs::create_directories(dir);
    TrainingOptions o = small_options(6);
    o.optimizer.type = OptimizerOptions::Type::kSgdMomentum;
    o.optimizer.sgdr_period = 4;  // cross a warm restart
    o.checkpoint_path = (dir / "model.srm").string();
    o.checkpoint_every = 3;
    o.pose_contrast_probability = pose_contrasts;

    ModelFile straight = make_training_model(o, small_architecture());
    train(d, d.splits[0].train, o, &straight);

    // Stop after 3 steps (as Ctrl-C does), reload the checkpoint, finish.
    ModelFile first = make_training_model(o, small_architecture());
    int polls = 0;
    TrainingCallbacks stop_after_three;
    stop_after_three.should_stop = [&] { return ++polls > 3; };
    const TrainingSummary part = train(d, d.splits[0].train, o, &first, stop_after_three);
    EXPECT_TRUE(part.stopped);
    EXPECT_EQ(part.iterations, 3u);
    ASSERT_FALSE(part.checkpoints.empty());
    ModelFile resumed = load_model(o.checkpoint_path, small_architecture());
    EXPECT_EQ(resumed.training.iterations, 3u);
    const TrainingSummary rest = train(d, d.splits[0].train, o, &resumed);
    EXPECT_EQ(rest.first_iteration, 3u);
    EXPECT_EQ(rest.iterations, 6u);
    // The same weights, optimiser state and moving mean, bit for bit.
    EXPECT_TRUE((resumed.network.parameters().array() == straight.network.parameters().array()).all());
    EXPECT_TRUE((resumed.optimizer->first_moment().array() ==
                 straight.optimizer->first_moment().array()).all());
    EXPECT_EQ(resumed.network.distance_mean(), straight.network.distance_mean());
    fs::remove_all(dir);
  }
}

TEST(Evaluation, BaselineSeparatesOnTopFromNextTo) {
  const Dataset d = tiny_dataset();
  const TrainingOptions o = small_options(1);
  const ModelFile m = make_training_model(o, small_architecture());
  std::vector<int> all(16);
  for (int i = 0; i < 16; ++i) all[i] = i;
  const SplitEvaluation e = evaluate_scenes(d, all, m.network, Projector(o.projection));
  // "On top" has a vertical offset and no horizontal gap, "next to" the
  // opposite: the baseline's nearest neighbours all share the label.
  EXPECT_DOUBLE_EQ(e.baseline.three_of_five, 1.0);
  EXPECT_DOUBLE_EQ(e.baseline.five_of_five, 1.0);
  EXPECT_EQ(e.embeddings.cols(), 16);
  // The learned statistics are those of the returned embeddings.
  const NeighbourStats again = neighbour_stats(e.embeddings.cast<double>(), e.labels, 2);
  EXPECT_DOUBLE_EQ(again.three_of_five, e.learned.three_of_five);
}

TEST(Evaluation, AModelIsEvaluatedWithTheProjectionItWasTrainedWith) {
  const Dataset d = tiny_dataset();
  TrainingOptions o = small_options(1);
  o.projection.depth_bias = 40.0f;  // not the default 100
  o.projection.extent_quantum = 0.0;
  const fs::path file = fs::path(::testing::TempDir()) / "projection_settings.srm";
  save_model(file.string(), make_training_model(o, small_architecture()));
  const ModelFile m = load_model(file.string());
  fs::remove(file);
  EXPECT_EQ(m.projection.depth_bias, 40.0f);
  EXPECT_EQ(m.projection.extent_quantum, 0.0);
  std::vector<int> all(16);
  for (int i = 0; i < 16; ++i) all[i] = i;
  const SplitEvaluation own = evaluate_scenes(d, all, m);
  const SplitEvaluation trained = evaluate_scenes(d, all, m.network, Projector(o.projection));
  ProjectionOptions defaults;
  defaults.resolution = o.projection.resolution;
  const SplitEvaluation other = evaluate_scenes(d, all, m.network, Projector(defaults));
  EXPECT_TRUE((own.embeddings.array() == trained.embeddings.array()).all());
  EXPECT_GT((own.embeddings - other.embeddings).norm(), 1e-3 * own.embeddings.norm());
  // Resuming with another forward projection would train another function.
  ModelFile resumed = m;
  TrainingOptions changed = o;
  changed.iterations = 2;
  changed.projection.depth_bias = 100.0f;
  EXPECT_THROW(train(d, d.splits[0].train, changed, &resumed), OptionsError);
}

TEST(Evaluation, BaselineFeaturesIgnoreObjectOrder) {
  const Dataset d = tiny_dataset();
  Scene s = d.make_scene(2);
  const Eigen::VectorXd f = baseline_features(s);
  std::swap(s.objects[0], s.objects[1]);
  std::swap(s.poses[0], s.poses[1]);
  EXPECT_LT((baseline_features(s) - f).norm(), 1e-9);
  EXPECT_EQ(static_cast<std::size_t>(f.size()), baseline_feature_names().size());
}

}  // namespace
}  // namespace spatialrel
