// Completing one camera's view of an object (perception.hpp,
// complete_view): a box seen from one side is completed down to the table,
// inside its true bounds and behind the seen surface; an object standing
// on the other stops on it; bad inputs are refused with their reason.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "perception/scans.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/perception.hpp"

namespace spatialrel {
namespace {

using ::testing::HasSubstr;

// A 10 x 8 x 12 cm box standing on z = 0 at the origin, and far aside a
// small one, seen from a camera 0.8 m away, 50 degrees above the table,
// from -y (so the box's back half and its bottom are hidden).
struct SeenBox {
  Scene scene;
  Scan scan;
  CameraOptions camera;
  Eigen::Matrix3Xf seen, other;
};

SeenBox seen_box() {
  SeenBox b;
  b.scene.objects[0].points = testing::box_on_table({0.10, 0.08, 0.12}, 0.0, 0.0, 1);
  b.scene.objects[1].points = testing::box_on_table({0.04, 0.04, 0.04}, 0.25, 0.0, 2);
  CameraOptions drawn = testing::from_minus_y();
  drawn.min_distance = drawn.max_distance = 0.8;
  drawn.min_elevation_deg = drawn.max_elevation_deg = 50.0;
  b.scan = render_view(b.scene, drawn, 3);
  b.camera = drawn;
  b.camera.use_pose = true;
  b.camera.world_T_camera = b.scan.world_T_camera;
  std::vector<Eigen::Index> zero, one;
  for (Eigen::Index j = 0; j < b.scan.size(); ++j) {
    const int l = b.scan.labels[static_cast<std::size_t>(j)];
    if (l == 0) zero.push_back(j);
    if (l == 1) one.push_back(j);
  }
  b.seen = b.scan.points(Eigen::all, zero);
  b.other = b.scan.points(Eigen::all, one);
  return b;
}

// The share of a grid over the box's footprint at z = 0 (its hidden
// bottom) that has a point of `cloud` within 1 cm.
double bottom_covered(const Eigen::Matrix3Xf& cloud) {
  int near = 0, all = 0;
  for (double x = -0.045; x <= 0.045; x += 0.01) {
    for (double y = -0.035; y <= 0.035; y += 0.01) {
      ++all;
      const Eigen::Vector3f p(static_cast<float>(x), static_cast<float>(y), 0.0f);
      near += ((cloud.colwise() - p).colwise().norm().array() < 0.01f).any();
    }
  }
  return static_cast<double>(near) / all;
}

TEST(Completion, ABoxSeenFromOneSideReachesTheTableWithinItsBounds) {
  const SeenBox b = seen_box();
  ASSERT_GT(b.seen.cols(), 500);
  CompletionReport report;
  const Eigen::Matrix3Xf done = complete_view(b.seen, b.camera, 0.0, {}, b.other, "box", &report);
  EXPECT_GT(report.added, 0);
  // The seen points cover only the bottom's front edge; the completion
  // fills the footprint down to the table.
  EXPECT_LT(bottom_covered(b.seen), 0.4);
  EXPECT_GT(bottom_covered(done), 0.9);
  // The seen points' noise (a few mm along the ray) reaches below the table.
  EXPECT_NEAR(done.row(2).minCoeff(), 0.0, 0.005);
  // Inside the true box (5 x 4 x 12 cm half-sides) but for the sensor's
  // noise and the thinning.
  const float tol = 0.01f;
  EXPECT_LE(done.row(0).cwiseAbs().maxCoeff(), 0.05f + tol);
  EXPECT_LE(done.row(1).cwiseAbs().maxCoeff(), 0.04f + tol);
  EXPECT_LE(done.row(2).maxCoeff(), 0.12f + tol);
  EXPECT_GE(done.row(2).minCoeff(), -tol);
  // Behind the seen surface: no completed point nearer to the camera than
  // the front face (y = -4 cm) by more than the tolerance.
  EXPECT_GE(done.row(1).minCoeff(), -0.04f - tol);
  const CompletionError e = completion_error(done, b.scene.world_points(0));
  const CompletionError seen_only = completion_error(b.seen, b.scene.world_points(0));
  EXPECT_LT(e.true_to_completed, 0.5 * seen_only.true_to_completed);
  EXPECT_LT(std::fabs(e.bottom_gap), 0.005);
}

TEST(Completion, AnObjectStandingOnTheOtherStopsOnIt) {
  // A 4 cm cube on a wider, 4 cm high box: its columns end on the base's
  // top (seen around it), not on the table through the base.
  Scene s;
  s.objects[0].points = testing::box_on_table({0.20, 0.16, 0.04}, 0.0, 0.0, 1);  // the base
  s.objects[1].points = testing::box_on_table({0.04, 0.04, 0.04}, 0.0, 0.0, 2);
  s.objects[1].points.row(2).array() += 0.04f;  // standing on the base
  CameraOptions drawn = testing::from_minus_y();
  drawn.min_elevation_deg = drawn.max_elevation_deg = 55.0;
  const Scan scan = render_view(s, drawn, 4);
  CameraOptions camera = drawn;
  camera.use_pose = true;
  camera.world_T_camera = scan.world_T_camera;
  std::vector<Eigen::Index> top, base;
  for (Eigen::Index j = 0; j < scan.size(); ++j) {
    if (scan.labels[static_cast<std::size_t>(j)] == 1) top.push_back(j);
    if (scan.labels[static_cast<std::size_t>(j)] == 0) base.push_back(j);
  }
  const Eigen::Matrix3Xf done =
      complete_view(scan.points(Eigen::all, top), camera, 0.0, {}, scan.points(Eigen::all, base));
  EXPECT_GT(done.row(2).minCoeff(), 0.03f) << "the top box's columns went through the base to the table";
  EXPECT_LT(done.row(2).minCoeff(), 0.05f);
  // Without the base as the occluder the columns reach the table.
  const Eigen::Matrix3Xf alone = complete_view(scan.points(Eigen::all, top), camera, 0.0);
  EXPECT_LT(alone.row(2).minCoeff(), 0.03f);
}

TEST(Completion, BadInputsAreRefusedWithTheirReason) {
  const SeenBox b = seen_box();
  CameraOptions no_pose = b.camera;
  no_pose.use_pose = false;
  try {
    complete_view(b.seen, no_pose, 0.0);
    FAIL() << "no camera pose accepted";
  } catch (const OptionsError& e) {
    EXPECT_THAT(e.what(), HasSubstr("camera's pose"));
  }
  try {
    complete_view(Eigen::Matrix3Xf(3, 0), b.camera, 0.0, {}, Eigen::Matrix3Xf(), "scan.pcd");
    FAIL() << "an empty object accepted";
  } catch (const DataError& e) {
    EXPECT_EQ(e.path(), "scan.pcd");
    EXPECT_THAT(e.problem(), HasSubstr("no seen points"));
  }
  EXPECT_THROW(complete_view(b.seen, b.camera, 5.0), DataError);  // the camera below the table
  Eigen::Matrix3Xf nan = b.seen;
  nan(0, 3) = std::nanf("");
  EXPECT_THROW(complete_view(nan, b.camera, 0.0), DataError);
  CompletionOptions bad;
  bad.depth_margin = -1.0;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("depth_margin"));
  EXPECT_THROW(complete_view(b.seen, b.camera, 0.0, bad), OptionsError);
  EXPECT_THROW(completion_method_from_name("mirror"), OptionsError);
}

TEST(Completion, TheSceneKeepsEachObjectsFrameAndPose) {
  const SeenBox b = seen_box();
  Scene view;
  view.poses[0] = Pose::FromAxisAngle(Eigen::Vector3d::UnitZ(), 0.3, Eigen::Vector3d(0.0, 0.0, 0.06));
  view.poses[1] = Pose::FromAxisAngle(Eigen::Vector3d::UnitZ(), 0.0, Eigen::Vector3d(0.25, 0.0, 0.02));
  view.objects[0].points = view.poses[0].isometry().inverse().cast<float>() * b.seen;
  view.objects[1].points = view.poses[1].isometry().inverse().cast<float>() * b.other;
  const Scene done = complete_scene_views(view, b.camera, 0.0);
  EXPECT_TRUE(same_poses(done.poses, view.poses));
  EXPECT_GT(done.objects[0].size(), view.objects[0].size());
  EXPECT_NEAR(done.lowest_z(0), 0.0, 0.005);
  EXPECT_GT(bottom_covered(done.world_points(0)), 0.9);
}

TEST(Completion, ViewedSceneFilesCarryTheCamerasPose) {
  const SeenBox b = seen_box();
  Scene view;
  view.objects[0].points = b.seen;
  view.objects[1].points = b.other;
  const std::string path = ::testing::TempDir() + "/viewed_scene_" + std::to_string(::getpid()) + ".pcd";
  save_viewed_scene(path, view, b.camera.world_T_camera);
  Pose read;
  ASSERT_TRUE(read_scene_viewpoint(path, &read));
  EXPECT_LT((read.translation - b.camera.world_T_camera.translation).norm(), 1e-5);
  EXPECT_GT(std::fabs(read.quaternion().dot(b.camera.world_T_camera.quaternion())), 1.0 - 1e-6);
  const Scene loaded = load_scene(path);
  EXPECT_EQ(loaded.objects[0].size(), view.objects[0].size());
  // A scene file without a camera (the PCD's default VIEWPOINT).
  save_scene(path, view);
  EXPECT_FALSE(read_scene_viewpoint(path, &read));
  std::remove(path.c_str());
}

TEST(Completion, ThinningBoundsThePointsOfADenseCloud) {
  Scene dense;
  dense.objects[0].points = testing::square(0.1, 0.0005);
  dense.objects[1].points = testing::square(0.05, 0.0005);
  dense.poses[1].translation = Eigen::Vector3d(0.2, 0, 0);
  const Scene thin = thin_scene(dense, 0.003);
  EXPECT_LT(thin.objects[0].size(), dense.objects[0].size() / 20);
  EXPECT_GT(thin.objects[0].size(), 34 * 34 / 2);
  EXPECT_TRUE(same_poses(thin.poses, dense.poses));
  EXPECT_THROW(thin_scene(dense, 0.0), OptionsError);
}

}  // namespace
}  // namespace spatialrel
