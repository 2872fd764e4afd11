// The procedural shape families (spatialrel/shape_families.hpp,
// synth/shape_families.hpp): closed meshes of tabletop size standing on
// their base, clouds as dense as the catalogue's, a cavity in the hollow
// ones, and the same objects for the same seed.
#include <algorithm>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "relation/roles.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/shape_families.hpp"
#include "synth/catalog.hpp"
#include "synth/shape_families.hpp"

namespace spatialrel {
namespace {

ShapeFamilyOptions options(std::uint64_t seed) {
  ShapeFamilyOptions o;
  o.count = 16;
  o.seed = seed;
  return o;
}

const std::vector<ShapeFamilyObject>& objects_of_seed_5() {
  static const std::vector<ShapeFamilyObject> objects = make_shape_family_objects(options(5));
  return objects;
}

TEST(ShapeFamilyOptions, RefusesCountsAndSpacingsOutOfRange) {
  std::string why;
  EXPECT_TRUE(ShapeFamilyOptions().IsValid(&why)) << why;
  ShapeFamilyOptions o;
  o.count = -1;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("count"), std::string::npos);
  o = ShapeFamilyOptions();
  o.point_spacing = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THROW(make_shape_family_objects(o), OptionsError);
}

TEST(ShapeFamilies, MeshesAreClosedAndOutwardAndTheFamiliesTakeTurns) {
  const std::vector<synth::ObjectModel> models = synth::build_shape_family_objects(5, 16);
  ASSERT_EQ(models.size(), 16u);
  const char* families[] = {"superquadric", "extrusion", "revolved", "union"};
  for (std::size_t i = 0; i < models.size(); ++i) {
    const synth::ObjectModel& m = models[i];
    SCOPED_TRACE(m.name);
    const std::string family = families[i % 4];
    EXPECT_EQ(m.name, family + std::to_string(i));
    EXPECT_TRUE(m.shape == family || m.shape == "hollow " + family) << m.shape;
    ASSERT_EQ(m.parts.size(), family == "union" ? 2u : 1u);
    for (const TriangleMesh& part : m.parts) {
      EXPECT_EQ(synth::count_open_or_misoriented_edges(part), 0);
      EXPECT_GT(synth::signed_volume(part), 0);
    }
  }
}

TEST(ShapeFamilies, CloudsAreOfTabletopSizeStandingOnTheirBaseAsDenseAsTheCatalogues) {
  const std::vector<ShapeFamilyObject>& objects = objects_of_seed_5();
  std::map<std::string, int> per_family;
  for (const ShapeFamilyObject& o : objects) {
    SCOPED_TRACE(o.name);
    ++per_family[o.family];
    const Eigen::Matrix3Xf& p = o.cloud.points;
    ASSERT_GT(p.cols(), 0);
    const Eigen::Vector3f lo = p.rowwise().minCoeff(), hi = p.rowwise().maxCoeff(), size = hi - lo;
    // Surface samples come within a few millimetres of the mesh's box.
    EXPECT_GE(size.minCoeff(), 0.04 - 0.005);
    EXPECT_LE(size.maxCoeff(), 0.30);
    EXPECT_FLOAT_EQ(lo.z(), 0.0f);
    EXPECT_NEAR(lo.x() + hi.x(), 0.0f, 1e-5);
    EXPECT_NEAR(lo.y() + hi.y(), 0.0f, 1e-5);
    // A closed surface sampled at 2 mm: points on every side of the box
    // (within 3 mm of each face), and about one point per 4 mm^2 of the
    // box's smallest face at least.
    for (int axis = 0; axis < 3; ++axis) {
      EXPECT_LT((p.row(axis).array() - lo(axis)).abs().minCoeff(), 0.003f);
      EXPECT_LT((p.row(axis).array() - hi(axis)).abs().minCoeff(), 0.003f);
    }
    const float faces[] = {size.x() * size.y(), size.y() * size.z(), size.x() * size.z()};
    EXPECT_GT(p.cols(), *std::min_element(faces, faces + 3) / (0.002f * 0.002f) * 0.5f);
    EXPECT_LE(p.cols(), 40'000 * 1.1);
    // The hollow ones have a cavity the shape measure finds; the solid ones
    // no floor to hold things on.
    const relation::ShapeFacts f = relation::measure_shape(p);
    if (o.hollow) {
      EXPECT_GE(f.cavity_depth, 0.01);
      EXPECT_FALSE(f.floor_box.isEmpty());
    } else {
      EXPECT_TRUE(f.cavity_depth < 0.01 || f.floor_box.isEmpty() || f.floor_box.sizes().minCoeff() < 0.01 ||
                  hi.z() - f.floor_z < 0.01);
    }
  }
  const std::map<std::string, int> four_each = {{"extrusion", 4}, {"revolved", 4}, {"superquadric", 4}, {"union", 4}};
  EXPECT_EQ(per_family, four_each);
  int hollow = 0;
  for (const ShapeFamilyObject& o : objects) hollow += o.hollow;
  EXPECT_GE(hollow, 1);
  for (const ShapeFamilyObject& o : objects) {
    if (!o.hollow) continue;
    EXPECT_TRUE(o.family == "extrusion" || o.family == "revolved") << o.name;
  }
}

TEST(ShapeFamilies, TheSameSeedGivesTheSameShapesAndAnotherOtherOnes) {
  const std::vector<ShapeFamilyObject>& a = objects_of_seed_5();
  const std::vector<ShapeFamilyObject> b = make_shape_family_objects(options(5));
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].name, b[i].name);
    EXPECT_EQ(a[i].hollow, b[i].hollow);
    ASSERT_EQ(a[i].cloud.points.cols(), b[i].cloud.points.cols());
    EXPECT_TRUE(a[i].cloud.points == b[i].cloud.points) << a[i].name;
  }
  ShapeFamilyOptions other = options(6);
  other.count = 4;
  const std::vector<ShapeFamilyObject> c = make_shape_family_objects(other);
  for (std::size_t i = 0; i < c.size(); ++i)
    EXPECT_FALSE(c[i].cloud.points.cols() == a[i].cloud.points.cols() && c[i].cloud.points == a[i].cloud.points);
}

}  // namespace
}  // namespace spatialrel
