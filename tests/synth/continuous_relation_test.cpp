// Relations beyond the classes (continuous_relation.hpp): the composed scene
// has the turn, up state, direction and gap asked for, as the relative-pose
// judge (compare_relative_poses) measures them, and the text form parses.
#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "spatialrel/continuous_relation.hpp"
#include "spatialrel/error.hpp"

namespace spatialrel {
namespace {

using ::testing::HasSubstr;

// Points on the surface of a w x d x h box, bottom centre at `offset`.
ObjectCloud box(const char* name, float w, float d, float h, const Eigen::Vector3f& offset = {0.3f, -0.2f, 0.05f}) {
  const int n = 12;
  ObjectCloud c;
  c.name = name;
  c.points.resize(3, 6 * n * n);
  Eigen::Index k = 0;
  for (int face = 0; face < 6; ++face)
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const float u = (i + 0.5f) / n - 0.5f, v = (j + 0.5f) / n - 0.5f, s = face % 2 ? 0.5f : -0.5f;
        Eigen::Vector3f p = face < 2 ? Eigen::Vector3f(s, u, v) : face < 4 ? Eigen::Vector3f(u, s, v) : Eigen::Vector3f(u, v, s);
        c.points.col(k++) = Eigen::Vector3f(p.x() * w, p.y() * d, (p.z() + 0.5f) * h) + offset;
      }
  return c;
}

ContinuousRelation beside(double direction, double gap) {
  ContinuousRelation r;
  r.direction_deg = direction;
  r.gap = gap;
  return r;
}

TEST(ContinuousRelation, BesideHasTheGapAndDirectionAskedFor) {
  const ObjectCloud a = box("a", 0.12f, 0.08f, 0.10f), b = box("b", 0.06f, 0.06f, 0.12f);
  const Scene ref = compose_relation(a, b, beside(270, 0.10));
  // On the table: both lowest points at 0; b's nearest side 10 cm in front
  // (-y) of a's front.
  EXPECT_NEAR(ref.lowest_z(0), 0.0, 1e-6);
  EXPECT_NEAR(ref.lowest_z(1), 0.0, 1e-6);
  EXPECT_NEAR(ref.bounds(0).first.y() - ref.bounds(1).second.y(), 0.10, 1e-5);
  const RelativePoseTolerances t = beside(270, 0.10).tolerances();
  EXPECT_TRUE(compare_relative_poses(ref, ref, t).matches);
  // 3 cm more is outside the 2 cm tolerance, 1.5 cm inside it.
  const RelativePoseMatch far = compare_relative_poses(ref, compose_relation(a, b, beside(270, 0.13)), t);
  EXPECT_NEAR(far.distance_error, 0.03, 1e-3);
  EXPECT_FALSE(far.matches);
  EXPECT_TRUE(compare_relative_poses(ref, compose_relation(a, b, beside(270, 0.115)), t).matches);
  // Another side of the box.
  const RelativePoseMatch side = compare_relative_poses(ref, compose_relation(a, b, beside(0, 0.10)), t);
  EXPECT_NEAR(side.direction_error_deg, 90.0, 1.0);
  EXPECT_FALSE(side.matches);
}

TEST(ContinuousRelation, OnTopRestsCentredAndTurned) {
  const ObjectCloud a = box("a", 0.2f, 0.16f, 0.05f), b = box("b", 0.12f, 0.04f, 0.03f);
  ContinuousRelation on;
  on.support = ContinuousRelation::Support::kOnTop;
  const Scene flat = compose_relation(a, b, on);
  EXPECT_NEAR(flat.lowest_z(1), flat.bounds(0).second.z(), 1e-6);
  const Eigen::Vector3d c0 = (flat.bounds(0).first + flat.bounds(0).second) / 2;
  const Eigen::Vector3d c1 = (flat.bounds(1).first + flat.bounds(1).second) / 2;
  EXPECT_NEAR((c0 - c1).head<2>().norm(), 0.0, 1e-6);
  on.yaw_deg = 45;
  EXPECT_EQ(on.name(), "turned 45 deg on");
  const Scene turned = compose_relation(a, b, on);
  const RelativePoseMatch m = compare_relative_poses(turned, flat, on.tolerances());
  EXPECT_NEAR(m.yaw_error_deg, 45.0, 0.5);
  EXPECT_FALSE(m.matches);
  EXPECT_TRUE(compare_relative_poses(turned, turned, on.tolerances()).matches);
  // Upside down: b's up axis points down.
  on.yaw_deg = 0;
  on.up = ContinuousRelation::Up::kUpsideDown;
  EXPECT_EQ(on.name(), "upside down on");
  const Scene upside = compose_relation(a, b, on);
  EXPECT_NEAR((upside.poses[1].rotation_matrix() * Eigen::Vector3d::UnitZ()).z(), -1.0, 1e-9);
  EXPECT_NEAR(upside.lowest_z(1), upside.bounds(0).second.z(), 1e-6);
  RelativePoseTolerances strict = on.tolerances();
  strict.symmetries = false;  // a box upside down looks like itself
  EXPECT_FALSE(compare_relative_poses(upside, flat, strict).matches);
}

TEST(ContinuousRelation, NamesAndTextForm) {
  EXPECT_EQ(beside(270, 0.10).name(), "10 cm in front of");
  EXPECT_EQ(beside(90, 0.02).name(), "2 cm behind");
  ContinuousRelation r = parse_continuous_relation("beside,gap=0.05,direction=180,yaw=45,up=side");
  EXPECT_EQ(r.support, ContinuousRelation::Support::kBeside);
  EXPECT_EQ(r.up, ContinuousRelation::Up::kOnSide);
  EXPECT_DOUBLE_EQ(r.gap, 0.05);
  EXPECT_DOUBLE_EQ(r.direction_deg, 180.0);
  EXPECT_DOUBLE_EQ(r.yaw_deg, 45.0);
  EXPECT_EQ(r.name(), "on its side 5 cm left of, turned 45 deg");
  EXPECT_EQ(parse_continuous_relation("on,up=upside-down").name(), "upside down on");
  auto error_of = [](const std::string& text) {
    try {
      parse_continuous_relation(text);
    } catch (const OptionsError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(error_of("under"), HasSubstr("'under' is neither on nor beside"));
  EXPECT_THAT(error_of("beside,gap=ten"), HasSubstr("gap 'ten' is not a number"));
  EXPECT_THAT(error_of("beside,tilt=3"), HasSubstr("unknown setting 'tilt'"));
  EXPECT_THAT(error_of("on,gap=0.1"), HasSubstr("no gap"));
  EXPECT_THAT(error_of("beside,up=sideways"), HasSubstr("up 'sideways'"));
  EXPECT_THAT(error_of("beside,gap=-1"), HasSubstr("gap must be in [0, 1] m"));
  ObjectCloud empty;
  empty.name = "nothing.pcd";
  try {
    compose_relation(box("a", 0.1f, 0.1f, 0.1f), empty, beside(0, 0));
    FAIL() << "an empty object was composed";
  } catch (const DataError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("nothing.pcd"));
  }
}

}  // namespace
}  // namespace spatialrel
