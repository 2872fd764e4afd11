// The depth-camera views of a generated dataset (synth.hpp,
// write_dataset_views; dataset.hpp, views.tsv): each view holds only what
// the camera sees - fewer points than the complete scene, none behind
// another surface nearer the camera - labelled from the complete scene, the
// camera pose recorded in views.tsv and the PCD's VIEWPOINT and read back.
#include <algorithm>
#include <filesystem>
#include <cmath>
#include <limits>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/random.hpp"
#include "spatialrel/dataset.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/perception.hpp"
#include "spatialrel/synth.hpp"
#include "synth/test_util.hpp"

namespace spatialrel {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;

// A 14-scene catalogue dataset (two of each class) with views, the noise
// off so that every viewed point lies on a surface the camera sees.
class Views : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("views");
    SynthOptions o;
    o.seed = 3;
    o.num_scenes = 14;
    o.num_splits = 1;
    o.write_examples = false;
    generate_dataset(dir_->path(), o);
    options_.view.camera.noise = DepthNoise::None();
    options_.seed = 9;
    summary_ = write_dataset_views(dir_->path(), options_);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static TempDir* dir_;
  static DatasetViewOptions options_;
  static DatasetViewSummary summary_;
};
TempDir* Views::dir_ = nullptr;
DatasetViewOptions Views::options_;
DatasetViewSummary Views::summary_;

// The dataset of the fixture (one split).
Dataset load(const std::string& root, bool views = true) {
  DatasetLoadOptions o;
  o.num_splits = 1;
  o.load_views = views;
  return load_dataset(root, o);
}

// A copy of the fixture's dataset without its views.
void copy_complete(const std::string& from, const std::string& to) {
  namespace fs = std::filesystem;
  for (const char* part : {"objects", "cross_validation_splits", "scenes.txt", "labels.tsv", "label_names.txt"}) {
    fs::copy(fs::path(from) / part, fs::path(to) / part, fs::copy_options::recursive);
  }
}

// The nearest depth of the complete scene's points (both objects) per
// pixel of the camera: a point of a view nearer than 1.5 cm behind it is
// on the visible surface, one farther is hidden by what that point shows.
std::vector<float> nearest_depths(const Scene& scene, const CameraOptions& cam, const Pose& world_T_camera) {
  std::vector<float> depth(static_cast<std::size_t>(cam.width * cam.height), std::numeric_limits<float>::infinity());
  const Eigen::Isometry3d to_camera = world_T_camera.isometry().inverse();
  for (int k = 0; k < 2; ++k) {
    const Eigen::Matrix3Xd q = to_camera * scene.world_points(k).cast<double>();
    for (Eigen::Index j = 0; j < q.cols(); ++j) {
      const double z = q(2, j);
      const long u = std::lround(cam.fx * q(0, j) / z + cam.cx), v = std::lround(cam.fy * q(1, j) / z + cam.cy);
      if (z <= 0 || u < 0 || v < 0 || u >= cam.width || v >= cam.height) continue;
      float& d = depth[static_cast<std::size_t>(v * cam.width + u)];
      d = std::min(d, static_cast<float>(z));
    }
  }
  return depth;
}

TEST_F(Views, EveryViewHoldsOnlyVisiblePointsOfItsObjectAndFewerThanTheScene) {
  EXPECT_EQ(summary_.scenes, 14);
  EXPECT_EQ(summary_.viewed + static_cast<int>(summary_.left_out.size()), 14);
  EXPECT_GE(summary_.viewed, 12);
  const Dataset d = load(dir_->path());
  ASSERT_TRUE(d.has_views());
  int checked = 0;
  for (std::size_t i = 0; i < d.scenes.size(); ++i) {
    if (d.scenes[i].view < 0) continue;
    ++checked;
    const Scene complete = d.make_scene(i);
    const Scene view = d.make_view_scene(i);
    const Pose& camera = d.views[static_cast<std::size_t>(d.scenes[i].view)].world_T_camera;
    const CameraOptions& cam = options_.view.camera;
    const std::vector<float> nearest = nearest_depths(complete, cam, camera);
    const Eigen::Isometry3d to_camera = camera.isometry().inverse();
    for (int k = 0; k < 2; ++k) {
      EXPECT_EQ(view.poses[k], complete.poses[k]);
      EXPECT_GE(view.objects[k].size(), options_.view.min_points);
      EXPECT_LT(view.objects[k].size(), complete.objects[k].size() / 2) << d.scenes[i].name;
      const Eigen::Matrix3Xf own = complete.world_points(k);
      const Eigen::Matrix3Xf other = complete.world_points(1 - k);
      const Eigen::Matrix3Xf seen = view.world_points(k);
      int hidden = 0, mislabelled = 0;
      for (Eigen::Index j = 0; j < seen.cols(); ++j) {
        // On its own object's surface (within a splat), not on the other's
        // (every 7th point: a brute-force search).
        if (j % 7 == 0) {
        const double to_own = (own.colwise() - seen.col(j)).colwise().norm().minCoeff();
        const double to_other = (other.colwise() - seen.col(j)).colwise().norm().minCoeff();
        if (to_own > 0.006 || to_other < 0.5 * to_own) ++mislabelled;
        }
        const Eigen::Vector3d q = to_camera * seen.col(j).cast<double>();
        const long u = std::lround(cam.fx * q.x() / q.z() + cam.cx), v = std::lround(cam.fy * q.y() / q.z() + cam.cy);
        ASSERT_TRUE(u >= 0 && v >= 0 && u < cam.width && v < cam.height);
        if (q.z() > nearest[static_cast<std::size_t>(v * cam.width + u)] + 0.015) ++hidden;
      }
      EXPECT_EQ(mislabelled, 0) << d.scenes[i].name << " object " << k;
      EXPECT_EQ(hidden, 0) << d.scenes[i].name << " object " << k;
    }
  }
  EXPECT_EQ(checked, summary_.viewed);
}

TEST_F(Views, TheCameraPoseIsRecordedAndReadBack) {
  const Dataset d = load(dir_->path());
  for (std::size_t i = 0; i < d.scenes.size(); ++i) {
    if (d.scenes[i].view < 0) continue;
    const Pose& recorded = d.views[static_cast<std::size_t>(d.scenes[i].view)].world_T_camera;
    // The pose render_scene_view draws for scene i (the same seed).
    SceneView again;
    ASSERT_GT(render_scene_view(d.make_scene(i), options_.view, core::mix_seed(options_.seed, i), &again), 0);
    EXPECT_TRUE(same_poses({recorded, recorded}, {again.world_T_camera, again.world_T_camera}, 1e-12, 1e-12))
        << d.scenes[i].name;
    // The camera looks down at the scene from the distance range.
    const Eigen::Vector3d axis = recorded.rotation_matrix().col(2);
    EXPECT_LT(axis.z(), -0.5);
    // The PCD's VIEWPOINT holds it too (in float).
    const Scan scan = read_scan(dir_->path() + "/views/" + view_file_name(d.scenes[i].name));
    ASSERT_TRUE(scan.has_camera_pose);
    EXPECT_LT((scan.world_T_camera.translation - recorded.translation).norm(), 1e-5);
    EXPECT_LT(1.0 - std::abs(scan.world_T_camera.quaternion().dot(recorded.quaternion())), 1e-6);
    EXPECT_EQ(scan.size(), again.objects[0].size() + again.objects[1].size());
  }
}

TEST_F(Views, TheSameOptionsGiveTheSameFilesAndTheCompleteDatasetIsUnchanged) {
  TempDir other("views_again");
  copy_complete(dir_->path(), other.path());
  write_dataset_views(other.path(), options_);
  EXPECT_EQ(testing::read_text(other / "views.tsv"), testing::read_text(dir_->path() + "/views.tsv"));
  DatasetViewOptions moved = options_;
  moved.seed = 10;
  write_dataset_views(other.path(), moved);
  EXPECT_NE(testing::read_text(other / "views.tsv"), testing::read_text(dir_->path() + "/views.tsv"));
  // The complete scenes are those of the dataset without views.
  const Dataset complete = load(dir_->path());
  const Dataset moved_views = load(other.path());
  for (std::size_t i = 0; i < complete.scenes.size(); ++i) {
    for (int k = 0; k < 2; ++k) {
      EXPECT_EQ(complete.make_scene(i).objects[k].points, moved_views.make_scene(i).objects[k].points);
    }
  }
  // Told to skip them, the dataset loads as before.
  const Dataset d = load(dir_->path(), false);
  EXPECT_FALSE(d.has_views());
  for (const DatasetScene& s : d.scenes) EXPECT_EQ(s.view, -1);
  EXPECT_THROW(d.make_view_scene(0), DataError);
}

TEST_F(Views, AnObjectTooSmallToShowLeavesTheSceneOutAndCounted) {
  TempDir other("views_out");
  copy_complete(dir_->path(), other.path());
  DatasetViewOptions strict = options_;
  strict.view.min_points = 1000;  // more than the small objects show
  strict.view.max_draws = 2;
  const DatasetViewSummary s = write_dataset_views(other.path(), strict);
  EXPECT_GT(s.left_out.size(), 0u);
  EXPECT_EQ(s.viewed + static_cast<int>(s.left_out.size()), 14);
  const Dataset d = load(other.path());
  for (const std::string& name : s.left_out) EXPECT_EQ(d.scenes[static_cast<std::size_t>(d.scene_index(name))].view, -1);
  EXPECT_EQ(static_cast<int>(d.views.size()), s.viewed);
}

TEST(ViewOptions, BadOptionsAreRefusedWithTheReason) {
  DatasetViewOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why));
  o.view.min_points = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("min_points"));
  o = DatasetViewOptions{};
  o.view.camera.min_distance = 2.0;
  o.view.camera.max_distance = 1.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("camera: distance range"));
  TempDir empty("views_bad");
  EXPECT_THROW(write_dataset_views(empty.path(), o), OptionsError);
  EXPECT_THROW(write_dataset_views(empty.path(), DatasetViewOptions{}), IoError);
}

}  // namespace
}  // namespace spatialrel
