// ObjectArranger: the generator's placement of chosen pairs, judged by the
// oracle, in both roles, for the catalogue and for random shapes.
#include <gtest/gtest.h>

#include "spatialrel/error.hpp"
#include "spatialrel/relation.hpp"
#include "spatialrel/synth.hpp"

namespace spatialrel {
namespace {

// Places pairs of `objects` in every relation and role and asks the oracle.
void expect_arrangements_show_their_relation(const ObjectArranger& objects, int pairs_per_relation) {
  for (int c = 0; c < kNumRelations; ++c) {
    const auto relation = static_cast<Relation>(c);
    int placed = 0, agreed = 0;
    std::uint64_t seed = 11;
    for (int a = 0; a < objects.num_objects() && placed < pairs_per_relation; ++a) {
      for (int b = objects.num_objects() - 1; b >= 0 && placed < pairs_per_relation; --b) {
        if (!objects.can_arrange(relation, a, b)) continue;
        const bool base_second = placed % 2 == 1;
        Scene scene;
        if (!objects.arrange(relation, a, b, ++seed, &scene, base_second, 30)) continue;
        ++placed;
        EXPECT_EQ(scene.objects[base_second ? 1 : 0].name, objects.cloud(a).name);
        EXPECT_EQ(scene.objects[base_second ? 0 : 1].name, objects.cloud(b).name);
        const RelationSummary report = judge_relation(scene);
        if (relation_matches(relation, base_second ? 1 : 0, report)) ++agreed;
      }
    }
    SCOPED_TRACE(relation_name(relation));
    EXPECT_EQ(placed, pairs_per_relation);
    EXPECT_GE(agreed, placed - 1);  // the generator's margins: the oracle agrees (docs/dataset.md)
  }
}

TEST(ObjectArranger, CatalogueArrangementsShowTheRelationInTheRolesAsked) {
  const ObjectArranger objects;
  EXPECT_EQ(objects.num_objects(), 28);
  expect_arrangements_show_their_relation(objects, 4);
}

TEST(ObjectArranger, RandomShapesArrangementsShowTheRelation) {
  ArrangerOptions o;
  o.random_objects = 28;
  o.random_object_seed = 5;
  const ObjectArranger objects(o);
  ASSERT_EQ(objects.num_objects(), 28);
  EXPECT_EQ(objects.family(2), "bottle");
  expect_arrangements_show_their_relation(objects, 3);
}

TEST(ObjectArranger, EligibilitySeedsAndErrors) {
  const ObjectArranger objects;
  int bowl = -1, can = -1;
  for (int i = 0; i < objects.num_objects(); ++i) {
    if (objects.family(i) == "bowl" && bowl < 0) bowl = i;
    if (objects.family(i) == "can" && can < 0) can = i;
  }
  ASSERT_GE(bowl, 0);
  ASSERT_GE(can, 0);
  // A can holds nothing; the same object cannot be placed against itself.
  EXPECT_FALSE(objects.can_arrange(Relation::kInside, can, bowl));
  EXPECT_TRUE(objects.can_arrange(Relation::kInside, bowl, can));
  EXPECT_FALSE(objects.can_arrange(Relation::kTouching, can, can));
  Scene scene;
  std::string why;
  EXPECT_FALSE(objects.arrange(Relation::kInside, can, bowl, 1, &scene, false, 50, &why));
  EXPECT_NE(why.find("cannot show"), std::string::npos) << why;
  // The same seed, the same scene; another seed, another.
  Scene a, b, c;
  ASSERT_TRUE(objects.arrange(Relation::kInside, bowl, can, 3, &a));
  ASSERT_TRUE(objects.arrange(Relation::kInside, bowl, can, 3, &b));
  ASSERT_TRUE(objects.arrange(Relation::kInside, bowl, can, 4, &c));
  EXPECT_EQ(a.poses[1].translation, b.poses[1].translation);
  EXPECT_NE(a.poses[1].translation, c.poses[1].translation);
  EXPECT_THROW(objects.arrange(Relation::kInside, 99, can, 1, &scene), OptionsError);
  EXPECT_THROW(objects.cloud(-1), OptionsError);
  ArrangerOptions bad;
  bad.point_spacing = 0;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_THROW(ObjectArranger{bad}, OptionsError);
}

}  // namespace
}  // namespace spatialrel
