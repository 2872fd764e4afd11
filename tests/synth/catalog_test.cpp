// The generator's meshes: closed, outward, kitchen-sized, enough of them.
#include <set>

#include <gtest/gtest.h>

#include "synth/catalog.hpp"
#include "synth/collider.hpp"

namespace spatialrel::synth {
namespace {

TEST(Catalog, HasAtLeast25ObjectsOfSevenFamilies) {
  const auto catalog = build_catalog();
  EXPECT_GE(catalog.size(), 25u);
  std::set<Family> families;
  std::set<std::string> names;
  for (const auto& m : catalog) {
    families.insert(m.family);
    EXPECT_TRUE(names.insert(m.name).second) << "duplicate name " << m.name;
    EXPECT_EQ(m.name.find('_'), std::string::npos) << m.name;
  }
  EXPECT_EQ(families.size(), static_cast<std::size_t>(kNumFamilies));
}

TEST(Catalog, MeshesAreClosedOutwardAndKitchenSized) {
  for (const auto& m : build_catalog()) {
    for (const auto& part : m.parts) {
      EXPECT_EQ(count_open_or_misoriented_edges(part), 0) << m.name;
      EXPECT_GT(signed_volume(part), 0.0) << m.name;
    }
    const double largest = 2 * m.half_extent.maxCoeff(), smallest = 2 * m.half_extent.minCoeff();
    EXPECT_GE(largest, 0.07) << m.name;
    EXPECT_LE(largest, 0.45) << m.name;
    EXPECT_GE(smallest, 0.015) << m.name;
    // The object frame is the centre of the bounding box.
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
    for (const auto& part : m.parts) {
      lo = lo.cwiseMin(part.vertices.rowwise().minCoeff());
      hi = hi.cwiseMax(part.vertices.rowwise().maxCoeff());
    }
    EXPECT_LT((lo + hi).norm(), 1e-9) << m.name;
  }
}

TEST(Catalog, ContainersHaveAFloorInsideTheirBox) {
  for (const auto& m : build_catalog()) {
    if (!m.container) continue;
    EXPECT_GT(m.floor_z, -m.half_extent.z()) << m.name;
    EXPECT_LT(m.floor_z, m.half_extent.z() - 0.02) << m.name;
    EXPECT_GT(m.floor_half.minCoeff(), 0.02) << m.name;
    const Collider c(m.parts);
    // Just above the floor's centre is empty space; just below is material.
    EXPECT_FALSE(c.contains({0, 0, m.floor_z + 0.002})) << m.name;
    EXPECT_TRUE(c.contains({0, 0, m.floor_z - 0.002})) << m.name;
  }
}

TEST(RandomCatalog, FamiliesInTurnClosedMeshesAndReproducible) {
  const auto a = build_random_catalog(7, 42), b = build_random_catalog(7, 42), c = build_random_catalog(8, 42);
  ASSERT_EQ(a.size(), 42u);
  std::set<std::string> names;
  int differs = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const ObjectModel& m = a[i];
    EXPECT_EQ(static_cast<int>(m.family), static_cast<int>(i) % kNumFamilies) << m.name;
    EXPECT_TRUE(names.insert(m.name).second) << "duplicate name " << m.name;
    EXPECT_EQ(m.name.find('_'), std::string::npos) << m.name;
    for (const auto& part : m.parts) {
      EXPECT_EQ(count_open_or_misoriented_edges(part), 0) << m.name;
      EXPECT_GT(signed_volume(part), 0.0) << m.name;
    }
    EXPECT_GE(2 * m.half_extent.maxCoeff(), 0.03) << m.name;
    EXPECT_LE(2 * m.half_extent.maxCoeff(), 0.45) << m.name;
    EXPECT_GE(2 * m.half_extent.minCoeff(), 0.01) << m.name;
    if (m.container) {
      EXPECT_GT(m.floor_half.minCoeff(), 0.005) << m.name;
      const Collider collider(m.parts);
      const Eigen::Vector2d c = m.floor_centre;
      EXPECT_FALSE(collider.contains({c.x(), c.y(), m.floor_z + 0.002})) << m.name;
      EXPECT_TRUE(collider.contains({c.x(), c.y(), m.floor_z - 0.002})) << m.name;
    }
    EXPECT_EQ(m.half_extent, b[i].half_extent) << m.name;
    if (!m.half_extent.isApprox(c[i].half_extent)) ++differs;
  }
  EXPECT_GT(differs, 35);  // another seed, other shapes
  // The first objects do not depend on the count.
  EXPECT_EQ(build_random_catalog(7, 5)[4].half_extent, a[4].half_extent);
}

TEST(Collider, RaysDistancesAndIntersections) {
  const Collider box(std::vector<TriangleMesh>{make_box({0.2, 0.1, 0.1})});
  EXPECT_NEAR(box.ray_distance({0, 0, 1}, {0, 0, -1}), 0.95, 1e-9);
  EXPECT_TRUE(std::isinf(box.ray_distance({0, 0, 1}, {0, 0, 1})));
  EXPECT_NEAR(box.surface_distance({0.3, 0, 0}), 0.2, 1e-9);
  EXPECT_TRUE(box.contains({0.05, 0.01, 0.0}));
  EXPECT_FALSE(box.contains({0.15, 0.0, 0.0}));
  const Collider small(std::vector<TriangleMesh>{make_box({0.02, 0.02, 0.02})});
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  EXPECT_TRUE(box.intersects(small, t));  // wholly inside: no surfaces cross
  t.translation() << 0.0, 0.0, 0.0605;    // 0.5 mm above the top: apart
  EXPECT_FALSE(box.intersects(small, t));
  t.translation() << 0.0, 0.0, 0.055;     // crossing the top face
  EXPECT_TRUE(box.intersects(small, t));
}

}  // namespace
}  // namespace spatialrel::synth
