// The random catalogue's other shapes (superquadrics, star-shaped prisms and
// dishes): closed outward meshes, facts the shape analysis reads back from
// their surfaces, reproducible draws, and datasets the oracle agrees with
// scene by scene.
#include <iostream>
#include <map>

#include <gtest/gtest.h>

#include "relation/roles.hpp"
#include "spatialrel/dataset.hpp"
#include "spatialrel/io.hpp"
#include "spatialrel/relation.hpp"
#include "spatialrel/synth.hpp"
#include "synth/catalog.hpp"
#include "synth/collider.hpp"
#include "synth/oracle_util.hpp"
#include "synth/test_util.hpp"

namespace spatialrel::synth {
namespace {

using spatialrel::testing::oracle_misses;
using spatialrel::testing::TempDir;

TEST(Shapes, SuperquadricMeshReachesItsBoxAndEncloses) {
  for (const double e1 : {0.05, 0.3, 1.0}) {
    for (const double e2 : {0.1, 0.5, 1.0}) {
      const TriangleMesh m = make_superquadric({0.1, 0.05, 0.03}, e1, e2, 24, 48);
      EXPECT_EQ(count_open_or_misoriented_edges(m), 0) << e1 << " " << e2;
      // Between the inscribed ellipsoid (4/3 pi abc) and the box (8 abc).
      const double v = signed_volume(m), abc = 0.1 * 0.05 * 0.03;
      EXPECT_GT(v, 0.8 * 4.0 / 3 * M_PI * abc) << e1 << " " << e2;
      EXPECT_LT(v, 8 * abc) << e1 << " " << e2;
      EXPECT_NEAR(m.vertices.row(0).maxCoeff(), 0.1, 1e-12);
      EXPECT_NEAR(m.vertices.row(1).minCoeff(), -0.05, 1e-12);
      EXPECT_NEAR(m.vertices.row(2).maxCoeff(), 0.03, 1e-12);
    }
  }
  // e1 = e2 = 1 is the ellipsoid: the volume of the mesh within 2 %.
  const double ellipsoid = signed_volume(make_superquadric({0.1, 0.05, 0.03}, 1, 1, 24, 48));
  EXPECT_NEAR(ellipsoid, 4.0 / 3 * M_PI * 0.1 * 0.05 * 0.03, 0.02 * ellipsoid);
}

TEST(Shapes, PrismAndDishOfAStarOutline) {
  const std::vector<Eigen::Vector2d> star = {{0.1, 0}, {0.03, 0.03}, {0, 0.08}, {-0.03, 0.02},
                                             {-0.09, -0.01}, {0.0, -0.07}};
  ASSERT_TRUE(star_shaped_about_origin(star));
  std::vector<Eigen::Vector2d> reversed(star.rbegin(), star.rend());
  EXPECT_FALSE(star_shaped_about_origin(reversed));
  const TriangleMesh solid = make_prism(star, 0.05);
  EXPECT_EQ(count_open_or_misoriented_edges(solid), 0);
  double area = 0;
  for (std::size_t k = 0; k < star.size(); ++k) {
    const auto& a = star[k];
    const auto& b = star[(k + 1) % star.size()];
    area += 0.5 * (a.x() * b.y() - a.y() * b.x());
  }
  EXPECT_NEAR(signed_volume(solid), 0.05 * area, 1e-12);
  std::vector<Eigen::Vector2d> inner;
  ASSERT_TRUE(inset_outline(star, 0.006, &inner));
  const TriangleMesh dish = make_hollow_prism(star, inner, 0.05, 0.006);
  EXPECT_EQ(count_open_or_misoriented_edges(dish), 0);
  EXPECT_GT(signed_volume(dish), 0.0);
  EXPECT_LT(signed_volume(dish), 0.5 * signed_volume(solid));
  Eigen::Vector2d centre, half;
  inscribed_rectangle(inner, &centre, &half);
  EXPECT_GT(half.minCoeff(), 0.01);
  const Collider c(std::vector<TriangleMesh>{dish});
  for (int k = 0; k < 4; ++k) {
    // The rectangle's corners just above the floor are in the cavity.
    const Eigen::Vector2d corner = centre + Eigen::Vector2d(k & 1 ? 1 : -1, k & 2 ? 1 : -1).cwiseProduct(half);
    EXPECT_FALSE(c.contains({corner.x(), corner.y(), 0.008})) << k;
    EXPECT_TRUE(c.contains({corner.x(), corner.y(), 0.004})) << k;
  }
}

TEST(Shapes, RandomCatalogueMeshesClosedOutwardOverManySeeds) {
  std::map<std::string, int> shapes;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    for (const ObjectModel& m : build_random_catalog(seed, 70)) {
      shapes[std::string(family_name(m.family)) + " " + m.shape]++;
      for (const auto& part : m.parts) {
        EXPECT_EQ(count_open_or_misoriented_edges(part), 0) << m.name << " seed " << seed;
        EXPECT_GT(signed_volume(part), 0.0) << m.name << " seed " << seed;
      }
      EXPECT_LE(2 * m.half_extent.maxCoeff(), 0.45) << m.name;
      EXPECT_GE(2 * m.half_extent.minCoeff(), 0.01) << m.name;
      if (m.container) {
        // The floor rectangle lies in the cavity: empty just above the
        // floor at its corners, material just below.
        // (Round ones: floor_half.x() is the floor's radius.)
        const Collider c(m.parts);
        for (int k = 0; k < (m.round ? 1 : 4); ++k) {
          const Eigen::Vector2d corner =
              m.floor_centre +
              (m.round ? Eigen::Vector2d::Zero()
                       : Eigen::Vector2d(0.98 * Eigen::Vector2d(k & 1 ? 1 : -1, k & 2 ? 1 : -1).cwiseProduct(m.floor_half)));
          EXPECT_FALSE(c.contains({corner.x(), corner.y(), m.floor_z + 0.002})) << m.name;
          EXPECT_TRUE(c.contains({corner.x(), corner.y(), m.floor_z - 0.002})) << m.name;
        }
      }
    }
  }
  for (const auto& [shape, count] : shapes) std::cout << shape << ": " << count << "\n";
  // About a third of 120 boxes each, of 120 cans, bottles and trays.
  for (const char* s : {"box superquadric", "box prism", "can superquadric", "bottle superquadric", "tray dish"}) {
    EXPECT_GE(shapes[s], 25) << s;
  }
}

TEST(Shapes, SameSeedSameObjectsOtherSeedOtherObjects) {
  const auto a = build_random_catalog(21, 35), b = build_random_catalog(21, 35), c = build_random_catalog(22, 35);
  int differ = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].parts.size(), b[i].parts.size());
    EXPECT_EQ(a[i].shape, b[i].shape);
    for (std::size_t p = 0; p < a[i].parts.size(); ++p) {
      EXPECT_EQ(a[i].parts[p].vertices, b[i].parts[p].vertices) << a[i].name;
      EXPECT_EQ(a[i].parts[p].faces, b[i].parts[p].faces) << a[i].name;
    }
    EXPECT_EQ(a[i].flat_top, b[i].flat_top);
    EXPECT_EQ(a[i].floor_half, b[i].floor_half);
    if (a[i].shape != c[i].shape || !a[i].half_extent.isApprox(c[i].half_extent)) ++differ;
  }
  EXPECT_GT(differ, 30);
}

// The generator's facts against the shape analysis of the oracle's roles
// (relation::measure_shape) on the upright surface sampled at 2 mm, as
// roles_test does for the fixed catalogue.
TEST(Shapes, FactsAgreeWithTheMeasuredShape) {
  int checked = 0, flat = 0, rounded = 0;
  for (const ObjectModel& m : build_random_catalog(31, 140)) {
    if (m.shape.empty()) continue;
    SCOPED_TRACE(m.name + " (" + m.shape + ")");
    ++checked;
    Eigen::Matrix3Xf points = sample_surface(m.parts[0], 0.002, 7);
    const relation::ShapeFacts f = relation::measure_shape(points);
    EXPECT_EQ(f.flat_top, m.flat_top);
    (m.flat_top ? flat : rounded)++;
    if (m.flat_top) {
      EXPECT_GT(f.top_sides[0], 0.8 * 2 * m.half_extent.head<2>().minCoeff());
    }
    if (m.elongated) {
      EXPECT_TRUE(f.elongated);
    }
    if (m.round) {
      EXPECT_NEAR(f.extent.x(), f.extent.y(), 0.005);
    }
    if (m.container) {
      // At least as deep as the generator's floor lies below the rim (its
      // lowest cells reach past the floor by up to its thickness), and the
      // floor rectangle within the measured cavity.
      EXPECT_GE(f.cavity_depth, m.half_extent.z() - m.floor_z - 0.005);
      EXPECT_GE(f.cavity_depth, 0.01);
      const Eigen::Vector2d lo = m.floor_centre - m.floor_half, hi = m.floor_centre + m.floor_half;
      EXPECT_TRUE(f.cavity_box.min().x() <= lo.x() + 0.005 && f.cavity_box.min().y() <= lo.y() + 0.005 &&
                  f.cavity_box.max().x() >= hi.x() - 0.005 && f.cavity_box.max().y() >= hi.y() - 0.005);
    } else {
      EXPECT_EQ(f.cavity_depth, 0.0);
    }
  }
  EXPECT_GE(checked, 30);
  EXPECT_GE(flat, 10);
  EXPECT_GE(rounded, 5);
}

// The test that matters: every scene of a dataset of random objects, the
// new shapes among them, reads as its label.
TEST(Shapes, OracleReadsEverySceneOfRandomObjectsAsItsLabel) {
  for (const std::uint64_t object_seed : {3u, 4u}) {
    SynthOptions o;
    o.seed = object_seed + 10;
    o.num_scenes = 42;
    o.num_splits = 1;
    o.random_objects = 42;
    o.random_object_seed = object_seed;
    o.point_spacing = 0.003;
    o.write_examples = false;
    const TempDir dir("synth_shapes");
    generate_dataset(dir.path(), o);
    DatasetLoadOptions lo;
    lo.num_splits = 1;
    const Dataset d = load_dataset(dir.path(), lo);
    ASSERT_EQ(d.scenes.size(), 42u);
    const auto catalog = build_random_catalog(object_seed, 42);
    int new_shapes = 0;
    for (const auto& s : d.scenes) {
      for (const auto& n : s.object_names) {
        for (const auto& m : catalog) new_shapes += m.name == n && !m.shape.empty();
      }
    }
    std::cout << "object seed " << object_seed << ": " << new_shapes << " of 84 scene objects of the new shapes\n";
    EXPECT_GE(new_shapes, 10);
    EXPECT_EQ(oracle_misses(d, "object seed " + std::to_string(object_seed)), 0);
  }
}

// SynthOptions::fresh_objects: two objects of their own per scene, every
// split object-disjoint, every scene read as its label, reproducible.
TEST(Shapes, FreshObjectsGiveEverySceneItsOwnPair) {
  SynthOptions o;
  o.seed = 8;
  o.num_scenes = 28;
  o.num_splits = 2;
  o.fresh_objects = true;
  o.random_object_seed = 6;
  o.point_spacing = 0.003;
  o.write_examples = false;
  const TempDir dir("synth_fresh");
  const SynthSummary s = generate_dataset(dir.path(), o);
  EXPECT_EQ(s.num_objects, 56);
  std::cout << s.BriefReport() << "\n";
  for (const auto kind : {SplitKind::kRandom, SplitKind::kObjectDisjoint}) {
    DatasetLoadOptions lo;
    lo.num_splits = 2;
    lo.splits = kind;
    const Dataset d = load_dataset(dir.path(), lo);
    ASSERT_EQ(d.scenes.size(), 28u);
    ASSERT_EQ(d.objects.size(), 56u);
    std::vector<int> uses(d.objects.size(), 0);
    for (const auto& sc : d.scenes) {
      for (int id : sc.object_ids) ++uses[static_cast<std::size_t>(id)];
    }
    for (int u : uses) EXPECT_EQ(u, 1);
    ASSERT_EQ(d.splits.size(), 2u);
    for (const auto& split : d.splits) {
      EXPECT_EQ(split.train.size() + split.test.size(), 28u);
      std::vector<int> per_class(kNumRelations, 0);
      for (int i : split.test) ++per_class[static_cast<std::size_t>(d.scenes[static_cast<std::size_t>(i)].label)];
      for (int l = 0; l < kNumRelations; ++l) EXPECT_GE(per_class[static_cast<std::size_t>(l)], 1);
    }
    if (kind == SplitKind::kRandom) {
      EXPECT_EQ(oracle_misses(d, "fresh objects"), 0);
    }
  }
  EXPECT_EQ(s.object_disjoint_min_class_test_scenes, 1);
  SynthOptions bad = o;
  bad.random_objects = 14;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  bad = o;
  bad.group_share = 0.5;
  EXPECT_FALSE(bad.IsValid(&why));
  // Same options, same files.
  o.num_scenes = 14;
  o.num_splits = 1;
  const TempDir a("synth_fresh_a"), b("synth_fresh_b");
  generate_dataset(a.path(), o);
  generate_dataset(b.path(), o);
  EXPECT_EQ(testing::read_text(a / "scenes.txt"), testing::read_text(b / "scenes.txt"));
  EXPECT_EQ(testing::read_text(a / "labels.tsv"), testing::read_text(b / "labels.tsv"));
}

}  // namespace
}  // namespace spatialrel::synth
