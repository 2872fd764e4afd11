// compare_relative_poses (relation.hpp): golden cases of each error it
// measures, and the tolerances it applies.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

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

// Object 0 the block of scene(); object 1 `points` (own frame, centred)
// turned by `turn`, centred 12 cm up.
Scene with_object1(const Eigen::Matrix3Xf& points, const Eigen::Quaterniond& turn) {
  Scene s = scene({0, 0, 0.12}, turn);
  s.objects[1].points = points;
  return s;
}

// No one can tell a cube upside down or on a side from the cube upright:
// with symmetries (the default) the result object is also compared at the
// poses that look the same as its own. A shape that is not symmetric so is
// still told apart.
TEST(RelativePose, AResultObjectCountsAtEveryPoseThatLooksTheSame) {
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY(), z = Eigen::Vector3d::UnitZ();
  const Eigen::Matrix3Xf cube = box_surface({-0.03f, -0.03f, -0.03f}, {0.03f, 0.03f, 0.03f}, 0.005f);
  const Scene upright = with_object1(cube, Eigen::Quaterniond::Identity());
  RelativePoseTolerances no_yaw;  // an x axis turned vertical has no heading
  no_yaw.yaw_deg = 180;
  for (const Eigen::Quaterniond& turn : {about(x, 180), about(y, 90), about(x, -90) * about(z, 90)}) {
    const Scene reference = with_object1(cube, turn);
    RelativePoseMatch m = compare_relative_poses(reference, upright, no_yaw);
    EXPECT_TRUE(m.matches) << m.BriefReport();
    EXPECT_TRUE(m.by_symmetry[1]);
    EXPECT_FALSE(m.by_symmetry[0]);  // the block as it is fits already
    EXPECT_LT(m.up_error_deg[1], 1.0);
    RelativePoseTolerances frames = no_yaw;
    frames.symmetries = false;
    m = compare_relative_poses(reference, upright, frames);
    EXPECT_GE(m.up_error_deg[1], 89.0);
    EXPECT_FALSE(m.matches);
  }
  // The 10 x 6 x 4 cm box is the same upside down, not on a side.
  const Scene flat = scene({0, 0, 0.12});
  EXPECT_TRUE(compare_relative_poses(scene({0, 0, 0.12}, about(x, 180)), flat).matches);
  EXPECT_FALSE(compare_relative_poses(scene({0, 0, 0.12}, about(x, 90)), flat).matches);
  // A cup (a 10 x 6 x 6 cm box open at the top) upside down is another
  // shape; turned by half a turn about its z axis the same.
  const Eigen::Matrix3Xf box = box_surface({-0.05f, -0.03f, -0.03f}, {0.05f, 0.03f, 0.03f}, 0.005f);
  std::vector<Eigen::Index> kept;
  for (Eigen::Index k = 0; k < box.cols(); ++k)
    if (box(2, k) < 0.03f - 1e-6f) kept.push_back(k);
  Eigen::Matrix3Xf cup(3, static_cast<Eigen::Index>(kept.size()));
  for (std::size_t k = 0; k < kept.size(); ++k) cup.col(static_cast<Eigen::Index>(k)) = box.col(kept[k]);
  cup.colwise() -= Eigen::Vector3f(cup.rowwise().mean());
  const Scene cup_upright = with_object1(cup, Eigen::Quaterniond::Identity());
  RelativePoseMatch m = compare_relative_poses(with_object1(cup, about(x, 180)), cup_upright, no_yaw);
  EXPECT_FALSE(m.matches) << m.BriefReport();
  EXPECT_GE(m.up_error_deg[1], 150.0);
  RelativePoseTolerances yaw;
  yaw.yaw_deg = 15;
  EXPECT_TRUE(compare_relative_poses(with_object1(cup, about(z, 180)), cup_upright, yaw).matches);
  // A quarter turn against the square block: the block turned by a quarter
  // looks the same, so the relative yaw is that modulo 90 degrees.
  m = compare_relative_poses(with_object1(cup, about(z, 90)), cup_upright, yaw);
  EXPECT_TRUE(m.matches) << m.BriefReport();
  EXPECT_TRUE(m.by_symmetry[0]);
  EXPECT_FALSE(compare_relative_poses(with_object1(cup, about(z, 45)), cup_upright, yaw).matches);
  EXPECT_TRUE(compare_relative_poses(with_object1(cup, about(z, 10)), cup_upright, yaw).matches);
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
