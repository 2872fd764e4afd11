// role_obstacle (relation.hpp) and the shape facts behind it (roles.hpp):
// measured from the catalogue's clouds they agree with the facts the
// generator places its scenes by; on scenes they name what stands in the way.
#include <gtest/gtest.h>

#include <string>

#include "relation/roles.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/relation.hpp"
#include "spatialrel/synth.hpp"

namespace spatialrel {
namespace {

// Whether object i can take the base's (or the other's) role in `relation`
// with some object of the catalogue, by the generator's rules.
bool generator_base(const ObjectArranger& a, Relation relation, int i) {
  for (int j = 0; j < a.num_objects(); ++j)
    if (j != i && a.can_arrange(relation, i, j)) return true;
  return false;
}
bool generator_other(const ObjectArranger& a, Relation relation, int i) {
  for (int j = 0; j < a.num_objects(); ++j)
    if (j != i && a.can_arrange(relation, j, i)) return true;
  return false;
}

TEST(Roles, FactsMeasuredFromTheCatalogueCloudsAgreeWithTheGenerators) {
  const ObjectArranger arranger;
  int containers = 0, leaners = 0, flat_tops = 0;
  for (int i = 0; i < arranger.num_objects(); ++i) {
    const std::string name = arranger.cloud(i).name, family = arranger.family(i);
    SCOPED_TRACE(name);
    const relation::ShapeFacts f = relation::measure_shape(arranger.cloud(i).points);
    // A flat top exactly where the generator stacks objects.
    EXPECT_EQ(f.flat_top, generator_base(arranger, Relation::kOnTop, i));
    flat_tops += f.flat_top;
    if (f.flat_top) {
      // The top region spans the top face (a can's bevel aside).
      EXPECT_GT(f.top_sides[0], 0.85 * std::min(f.extent.x(), f.extent.y()));
      EXPECT_LE(f.top_sides[1], std::max(f.extent.x(), f.extent.y()) + 1e-6);
    }
    // The generator's containers have a cavity of at least 1 cm; closed
    // shapes (boxes, cans, bottles) none at all.
    if (generator_base(arranger, Relation::kInside, i)) {
      ++containers;
      EXPECT_GE(f.cavity_depth, 0.01);
      EXPECT_GT(f.cavity_opening, 0.5 * std::min(f.extent.x(), f.extent.y()));
    }
    if (family == "box" || family == "can" || family == "bottle") {
      EXPECT_EQ(f.cavity_depth, 0.0);
      EXPECT_EQ(f.cavity_opening, 0.0);
    }
    // Every object the generator leans is elongated (the rule also lets
    // flat objects lean that the generator does not tilt: books, trays).
    if (generator_other(arranger, Relation::kInclined, i)) {
      ++leaners;
      EXPECT_TRUE(f.elongated);
    }
    // The generator leans only on bases 9 cm high.
    EXPECT_EQ(generator_base(arranger, Relation::kInclined, i), f.extent.z() >= 0.09);
  }
  EXPECT_GE(containers, 5);
  EXPECT_GE(leaners, 10);
  EXPECT_GE(flat_tops, 10);
}

// A scene of catalogue objects `base` and `other` side by side.
Scene pair(const ObjectArranger& a, const std::string& base, const std::string& other) {
  Scene s;
  for (int i = 0; i < a.num_objects(); ++i) {
    if (a.cloud(i).name == base) s.objects[0] = a.cloud(i);
    if (a.cloud(i).name == other) s.objects[1] = a.cloud(i);
  }
  EXPECT_FALSE(s.objects[0].points.cols() == 0 || s.objects[1].points.cols() == 0) << base << ", " << other;
  s.poses[0].translation = {0, 0, -s.objects[0].points.row(2).minCoeff()};
  s.poses[1].translation = {0.4, 0, -s.objects[1].points.row(2).minCoeff()};
  return s;
}

TEST(Roles, ObstaclesNameTheRoleAndWhatStandsInTheWay) {
  const ObjectArranger a;
  // A can on a box, in a bowl, leaning on a cereal box: nothing stands in
  // the way.
  EXPECT_EQ(role_obstacle(pair(a, "shoebox", "sodacan"), Relation::kOnTop, 0), "");
  EXPECT_EQ(role_obstacle(pair(a, "saladbowl", "sodacan"), Relation::kInside, 0), "");
  EXPECT_EQ(role_obstacle(pair(a, "cerealbox", "winebottle"), Relation::kInclined, 0), "");
  EXPECT_EQ(role_obstacle(pair(a, "storagebox", "winebottle"), Relation::kInsideInclined, 0), "");
  // The same with the roles swapped: object 0 is now to be the one on top,
  // inside or leaning.
  const std::string on_can = role_obstacle(pair(a, "shoebox", "sodacan"), Relation::kOnTop, 1);
  EXPECT_NE(on_can.find("object 0 cannot be 'on_top' with object 1 as the base"), std::string::npos) << on_can;
  EXPECT_NE(on_can.find("does not fit on the base's top"), std::string::npos) << on_can;
  // ... on a corner it may overhang.
  EXPECT_EQ(role_obstacle(pair(a, "shoebox", "sodacan"), Relation::kOnTopCorner, 1), "");
  EXPECT_NE(role_obstacle(pair(a, "saladbowl", "sodacan"), Relation::kInside, 1).find("no cavity"), std::string::npos);
  EXPECT_NE(role_obstacle(pair(a, "saladbowl", "sodacan"), Relation::kOnTop, 0).find("no flat top"), std::string::npos);
  EXPECT_NE(role_obstacle(pair(a, "smallbowl", "shoebox"), Relation::kInside, 0).find("opening"), std::string::npos);
  EXPECT_NE(role_obstacle(pair(a, "teabox", "winebottle"), Relation::kInclined, 0).find("too low"), std::string::npos);
  EXPECT_NE(role_obstacle(pair(a, "cerealbox", "tunacan"), Relation::kInclined, 0).find("not elongated"),
            std::string::npos);
  EXPECT_NE(role_obstacle(pair(a, "servingtray", "winebottle"), Relation::kInsideInclined, 0).find("too shallow"),
            std::string::npos);
  // Symmetric relations have no roles.
  EXPECT_EQ(role_obstacle(pair(a, "smallbowl", "shoebox"), Relation::kTouching, -1), "");
  EXPECT_EQ(role_obstacle(pair(a, "smallbowl", "shoebox"), Relation::kNextTo, 0), "");
  EXPECT_THROW(role_obstacle(pair(a, "smallbowl", "shoebox"), Relation::kOnTop, 2), OptionsError);
  EXPECT_THROW(role_obstacle(pair(a, "smallbowl", "shoebox"), Relation::kTouching, -2), OptionsError);
}

TEST(Roles, FactsFollowThePoseAndSurviveSparseClouds) {
  const ObjectArranger a;
  // A bowl upside down has a flat-ish top no longer, and no cavity.
  Scene s = pair(a, "saladbowl", "sodacan");
  s.poses[0].rotation = Eigen::Quaterniond(0, 1, 0, 0);  // half a turn about x
  s.poses[0].translation.z() = s.objects[0].points.row(2).maxCoeff();
  EXPECT_NE(role_obstacle(s, Relation::kInside, 0).find("no cavity"), std::string::npos);
  // Every fourth point of a box: still a flat top, still no cavity.
  const Scene full = pair(a, "shoebox", "sodacan");
  Scene sparse = full;
  Eigen::Matrix3Xf& p = sparse.objects[0].points;
  Eigen::Matrix3Xf thin(3, p.cols() / 4);
  for (Eigen::Index i = 0; i < thin.cols(); ++i) thin.col(i) = p.col(4 * i);
  p = thin;
  const relation::ShapeFacts f = relation::measure_shape(sparse.world_points(0));
  EXPECT_TRUE(f.flat_top);
  EXPECT_EQ(f.cavity_depth, 0.0);
  EXPECT_EQ(role_obstacle(sparse, Relation::kOnTop, 0), "");
  EXPECT_THROW(relation::measure_shape(Eigen::Matrix3Xf(3, 0)), DataError);
}

}  // namespace
}  // namespace spatialrel
