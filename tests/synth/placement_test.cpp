// Scene sampling per relation and the plausibility check.
#include <gtest/gtest.h>

#include "synth/placement.hpp"

namespace spatialrel::synth {
namespace {

class PlacementTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    catalog_ = new std::vector<ObjectModel>(build_catalog());
    sampler_ = new SceneSampler(*catalog_, PlacementOptions{});
  }
  static void TearDownTestSuite() {
    delete sampler_;
    delete catalog_;
  }
  static int index_of(const std::string& name) {
    for (int i = 0; i < static_cast<int>(catalog_->size()); ++i) {
      if ((*catalog_)[i].name == name) return i;
    }
    return -1;
  }
  static std::vector<ObjectModel>* catalog_;
  static SceneSampler* sampler_;
};
std::vector<ObjectModel>* PlacementTest::catalog_ = nullptr;
SceneSampler* PlacementTest::sampler_ = nullptr;

TEST_F(PlacementTest, EveryRelationCanBeSampledAndIsPlausible) {
  for (int r = 0; r < kNumRelations; ++r) {
    Rng rng(mix_seed(42, r));
    Placement p;
    int attempts = 0;
    bool ok = false;
    while (!ok && attempts < 200) {
      ++attempts;
      ok = sampler_->try_sample(static_cast<Relation>(r), rng, &p);
    }
    ASSERT_TRUE(ok) << relation_name(static_cast<Relation>(r));
    const PlausibilitySummary report = sampler_->check(p);
    EXPECT_TRUE(report.plausible) << relation_name(static_cast<Relation>(r)) << ": " << report.problem;
    EXPECT_FALSE(report.intersects);
    EXPECT_GE(report.min_gap, 0.0);
  }
}

TEST_F(PlacementTest, OverlappingObjectsAreRejected) {
  Placement p;
  p.base = index_of("shoebox");
  p.other = index_of("sodacan");
  ASSERT_GE(p.base, 0);
  ASSERT_GE(p.other, 0);
  // The can's centre at the box's centre: they interpenetrate.
  const PlausibilitySummary r = sampler_->check(p);
  EXPECT_TRUE(r.intersects);
  EXPECT_FALSE(r.plausible);
}

TEST_F(PlacementTest, FloatingObjectIsNotSupported) {
  Placement p;
  p.base = index_of("shoebox");
  p.other = index_of("sodacan");
  // Box on the ground (half height 6 cm); the can 5 cm above its top.
  p.base_pose.translation() << 0, 0, 0.06;
  p.other_pose.translation() << 0, 0, 0.12 + 0.05 + 0.061;
  const PlausibilitySummary r = sampler_->check(p);
  EXPECT_FALSE(r.intersects);
  EXPECT_FALSE(r.supported[1]);
  EXPECT_FALSE(r.plausible);
  // Dropped onto the top it is supported.
  const double drop = sampler_->travel(sampler_->object(p.base), p.base_pose, sampler_->object(p.other),
                                       p.other_pose, -Eigen::Vector3d::UnitZ());
  EXPECT_NEAR(drop, 0.05, 1e-6);
  p.other_pose.translation().z() -= drop - 0.0005;
  const PlausibilitySummary on_top = sampler_->check(p);
  EXPECT_TRUE(on_top.plausible) << on_top.problem;
  EXPECT_NEAR(on_top.min_gap, 0.0005, 1e-4);
  EXPECT_DOUBLE_EQ(sampler_->overhang(sampler_->object(p.base), p.base_pose, sampler_->object(p.other),
                                      p.other_pose), 0.0);
}

TEST(QuantizePose, RoundsToTheWrittenPrecision) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).matrix();
  pose.translation() << 0.1234567891, -0.5, 2e-7;
  const Eigen::Isometry3d q = quantize_pose(pose);
  EXPECT_NEAR(q.translation().x(), 0.123457, 1e-12);
  EXPECT_EQ(q.translation().z(), 0.0);
  EXPECT_LT((q.linear() - pose.linear()).norm(), 1e-6);
}

}  // namespace
}  // namespace spatialrel::synth
