// The contact stage (src/imitation/contact.hpp): objects set onto what
// supports them, and slid into side contact.
#include <gtest/gtest.h>

#include <cmath>

#include "imitation/box_scenes.hpp"
#include "imitation/contact.hpp"
#include "spatialrel/relation.hpp"

namespace spatialrel {
namespace {

using testing::box_surface;
using testing::kBaseHi;
using testing::kBaseLo;
using testing::open_box;
using testing::scene_from_world;
using testing::stacked;

float lowest(const Scene& s, int i) { return s.world_points(i).row(2).minCoeff(); }

TEST(ContactStage, LowersABoxOntoAnotherAndIntoAContainer) {
  const float cell = 0.0025f;
  Scene hover = scene_from_world(box_surface(kBaseLo, kBaseHi, 0.005f),
                                 box_surface({0.06f, 0.06f, 0.15f}, {0.14f, 0.14f, 0.23f}, 0.005f));
  imitation::rest_on_supports(&hover, 0.0, cell);
  EXPECT_NEAR(lowest(hover, 1), kBaseHi.z(), 1e-6);
  EXPECT_NEAR(lowest(hover, 0), 0.0, 1e-6);
  EXPECT_EQ(judge_relation(hover).relation, Relation::kOnTop);
  // Over an open box it falls to the floor.
  Scene over_container = scene_from_world(open_box(kBaseLo, kBaseHi, 0.005f),
                                          box_surface({0.06f, 0.06f, 0.15f}, {0.14f, 0.14f, 0.23f}, 0.005f));
  imitation::rest_on_supports(&over_container, 0.0, cell);
  EXPECT_NEAR(lowest(over_container, 1), 0.0, 1e-6);
  EXPECT_EQ(judge_relation(over_container).relation, Relation::kInside);
  // Both objects raised: the lower one goes to the table first.
  Scene raised = stacked();
  for (Pose& p : raised.poses) p.translation.z() += 0.05;
  imitation::rest_on_supports(&raised, 0.0, cell);
  EXPECT_NEAR(lowest(raised, 0), 0.0, 1e-6);
  EXPECT_NEAR(lowest(raised, 1), kBaseHi.z(), 1e-6);
}

TEST(ContactStage, ASideContactDoesNotLiftAnObject) {
  // A small box pressed against the base's side, on the table: the base's
  // height field reaches one cell into its footprint, but what is above its
  // bottom there is a wall beside it, not a support.
  Scene s = scene_from_world(box_surface(kBaseLo, kBaseHi, 0.005f),
                             box_surface({0.2005f, 0.06f, 0}, {0.28f, 0.14f, 0.08f}, 0.005f));
  imitation::rest_on_supports(&s, 0.0, 0.0025);
  EXPECT_NEAR(lowest(s, 1), 0.0, 1e-6);
  EXPECT_EQ(judge_relation(s).relation, Relation::kTouching);
}

TEST(ContactStage, SlidesIntoContactAlongAnyHorizontalDirection) {
  // A 4 cm cube 10 cm from the base's +x+y corner region along the diagonal:
  // the gap along the diagonal is what separates their closest columns.
  const Eigen::Matrix3Xf base = box_surface(kBaseLo, kBaseHi, 0.004f);
  const Eigen::Matrix3Xf cube = box_surface({0.26f, 0.26f, 0}, {0.30f, 0.30f, 0.04f}, 0.004f);
  const Eigen::Vector3d diagonal = Eigen::Vector3d(1, 1, 0).normalized();
  const double g = imitation::gap_along(base, cube, diagonal, 0.0025);
  // Corner (0.2, 0.2) to corner (0.26, 0.26): 0.06 * sqrt(2) along the diagonal.
  EXPECT_NEAR(g, 0.06 * std::sqrt(2.0), 0.006);
  // Along +x the cube's column range (y 0.26-0.30) misses the base (y <= 0.2).
  EXPECT_TRUE(std::isinf(imitation::gap_along(base, cube, Eigen::Vector3d::UnitX(), 0.0025)));
  // Along +x for a cube beside the base's face: the face-to-face gap.
  const Eigen::Matrix3Xf beside = box_surface({0.25f, 0.08f, 0}, {0.29f, 0.12f, 0.04f}, 0.004f);
  EXPECT_NEAR(imitation::gap_along(base, beside, Eigen::Vector3d::UnitX(), 0.0025), 0.05, 1e-5);
}

TEST(ContactStage, GapAheadIsTheWayToAContainersFarWall) {
  // A 4 cm cube inside a 20 x 20 x 10 cm open box, 1 cm above its floor, its
  // +x face at x = 0.12: 8 cm to the wall at x = 0.2 along +x, 6 cm along -x
  // (the near wall behind it does not count), nothing ahead upwards.
  const Eigen::Matrix3Xf box = open_box(kBaseLo, kBaseHi, 0.004f);
  const Eigen::Matrix3Xf cube = box_surface({0.08f, 0.08f, 0.01f}, {0.12f, 0.12f, 0.05f}, 0.004f);
  EXPECT_NEAR(imitation::gap_ahead(box, cube, Eigen::Vector3d::UnitX(), 0.0025), 0.08, 1e-5);
  EXPECT_NEAR(imitation::gap_ahead(box, cube, -Eigen::Vector3d::UnitX(), 0.0025), 0.08, 1e-5);
  EXPECT_NEAR(imitation::gap_ahead(box, cube, Eigen::Vector3d::UnitY(), 0.0025), 0.08, 1e-5);
  const Eigen::Matrix3Xf off = box_surface({0.04f, 0.08f, 0.01f}, {0.08f, 0.12f, 0.05f}, 0.004f);
  EXPECT_NEAR(imitation::gap_ahead(box, off, Eigen::Vector3d::UnitX(), 0.0025), 0.12, 1e-5);
  EXPECT_NEAR(imitation::gap_ahead(box, off, -Eigen::Vector3d::UnitX(), 0.0025), 0.04, 1e-5);
  // Above the rim nothing lies ahead.
  const Eigen::Matrix3Xf high = box_surface({0.08f, 0.08f, 0.15f}, {0.12f, 0.12f, 0.19f}, 0.004f);
  EXPECT_TRUE(std::isinf(imitation::gap_ahead(box, high, Eigen::Vector3d::UnitX(), 0.0025)));
}

}  // namespace
}  // namespace spatialrel
