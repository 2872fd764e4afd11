// compare_relative_poses (relation.hpp): golden cases of each error it
// measures, and the tolerances it applies.
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Geometry>

#include "projection/projection_test_util.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/relation.hpp"

namespace spatialrel {
namespace {

using testing::box_surface;

// Object 0 a 20 x 20 x 10 cm box at the origin; object 1 a 10 x 6 x 4 cm box
// turned by `turn` about its centre, its centre at `at`; frames at the
// centres, so the rotations are the objects' orientations.
Scene scene(const Eigen::Vector3d& at, const Eigen::Quaterniond& turn = Eigen::Quaterniond::Identity()) {
  Scene s;
  s.objects[0].points = box_surface({-0.1f, -0.1f, -0.05f}, {0.1f, 0.1f, 0.05f}, 0.01f);
  s.objects[1].points = box_surface({-0.05f, -0.03f, -0.02f}, {0.05f, 0.03f, 0.02f}, 0.01f);
  s.poses[0].translation = {0, 0, 0.05};
  s.poses[1].translation = at;
  s.poses[1].rotation = turn;
  return s;
}

Eigen::Quaterniond about(const Eigen::Vector3d& axis, double deg) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(deg * M_PI / 180, axis.normalized()));
}

TEST(RelativePose, MeasuresYawUpDirectionAndGap) {
  // On top, turned by 45 degrees about the vertical.
  const Scene reference = scene({0, 0, 0.12}, about(Eigen::Vector3d::UnitZ(), 45));
  RelativePoseMatch m = compare_relative_poses(reference, scene({0.01, 0, 0.12}, about(Eigen::Vector3d::UnitZ(), 50)));
  EXPECT_NEAR(m.yaw_error_deg, 5.0, 1e-6);
  EXPECT_NEAR(m.up_error_deg[1], 0.0, 1e-6);
  EXPECT_FALSE(m.has_direction);  // a centred stack
  EXPECT_NEAR(m.distance_error, 0.0, 1e-6);
  EXPECT_TRUE(m.matches) << m.BriefReport();
  // Turned by 80 instead: 35 degrees off.
  m = compare_relative_poses(reference, scene({0, 0, 0.12}, about(Eigen::Vector3d::UnitZ(), 80)));
  EXPECT_NEAR(m.yaw_error_deg, 35.0, 1e-6);
  EXPECT_FALSE(m.matches);
  // Modulo a half turn, 45 and 225 are the same.
  RelativePoseTolerances half;
  half.yaw_period_deg = 180;
  EXPECT_NEAR(compare_relative_poses(reference, scene({0, 0, 0.12}, about(Eigen::Vector3d::UnitZ(), 225)), half)
                  .yaw_error_deg,
              0.0, 1e-6);
  // Tilted by 30 degrees: the up vector is off; 3 cm higher: the gap is.
  m = compare_relative_poses(reference, scene({0, 0, 0.12}, about(Eigen::Vector3d::UnitX(), 30) * about(Eigen::Vector3d::UnitZ(), 45)));
  EXPECT_NEAR(m.up_error_deg[1], 30.0, 1e-6);
  EXPECT_FALSE(m.matches);
  m = compare_relative_poses(reference, scene({0, 0, 0.15}, about(Eigen::Vector3d::UnitZ(), 45)));
  EXPECT_NEAR(m.distance_error, 0.03, 1e-6);
  EXPECT_FALSE(m.matches);
}

TEST(RelativePose, BesideComparesTheDirectionAndTheGapAlongIt) {
  // 10 cm in front (-y): object 1 (6 cm deep) centred at y = -0.23, its
  // near side 10 cm from object 0's at y = -0.1.
  const Scene reference = scene({0, -0.23, 0.02});
  RelativePoseMatch m = compare_relative_poses(reference, scene({0.02, -0.235, 0.02}));
  EXPECT_TRUE(m.has_direction);
  EXPECT_LT(m.direction_error_deg, 5.0);
  EXPECT_LT(m.distance_error, 0.01);
  EXPECT_TRUE(m.matches) << m.BriefReport();
  // Beside along +x at the same gap: 90 degrees off.
  m = compare_relative_poses(reference, scene({0.25, 0, 0.02}));
  EXPECT_NEAR(m.direction_error_deg, 90.0, 1e-3);
  EXPECT_FALSE(m.matches);
  // In front but 5 cm farther.
  m = compare_relative_poses(reference, scene({0, -0.28, 0.02}));
  EXPECT_NEAR(m.distance_error, 0.05, 1e-5);
  EXPECT_FALSE(m.matches);
}

TEST(RelativePose, BadTolerancesAreRefused) {
  RelativePoseTolerances t;
  t.yaw_period_deg = 0;
  std::string why;
  EXPECT_FALSE(t.IsValid(&why));
  EXPECT_THROW(compare_relative_poses(scene({0, 0, 0.12}), scene({0, 0, 0.12}), t), OptionsError);
}

}  // namespace
}  // namespace spatialrel
