// assess_plausibility on hand-built scenes (docs/oracle.md, "Physical
// plausibility").
#include <gtest/gtest.h>

#include "relation/analysis.hpp"
#include "relation/scenes.hpp"
#include "spatialrel/dataset.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/relation.hpp"
#include "spatialrel/synth.hpp"
#include "synth/test_util.hpp"

namespace spatialrel {
namespace {

using testing::about_x;
using testing::about_y;
using testing::bundled;
using testing::place;

const Eigen::Matrix3d kI = Eigen::Matrix3d::Identity();
const TriangleMesh kBlock = synth::make_box({0.2, 0.2, 0.1});
const TriangleMesh kCube = synth::make_box({0.08, 0.08, 0.08});

// Both object orders give the mirrored report.
PlausibilitySummary assess(const Eigen::Matrix3Xf& a, const Eigen::Matrix3Xf& b) {
  const PlausibilitySummary r = assess_plausibility(a, b);
  const PlausibilitySummary swapped = assess_plausibility(b, a);
  EXPECT_EQ(r.plausible, swapped.plausible) << r.FullReport() << swapped.FullReport();
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(r.floating[i], swapped.floating[1 - i]);
    EXPECT_EQ(r.on_edge_or_corner[i], swapped.on_edge_or_corner[1 - i]);
    EXPECT_NEAR(r.penetration_depth[i], swapped.penetration_depth[1 - i], 1e-9);
  }
  return r;
}

TEST(Plausibility, InterpenetratingBoxes) {
  const PlausibilitySummary r =
      assess(place(kBlock, 0.003, {0, 0}, 0), place(kCube, 0.003, {0.1 + 0.04 - 0.015, 0}, 0));
  EXPECT_TRUE(r.interpenetrating);
  EXPECT_NEAR(r.penetration_depth[1], 0.015, 0.002) << r.FullReport();
  EXPECT_FALSE(r.plausible);
  EXPECT_NE(r.BriefReport().find("interpenetrating"), std::string::npos) << r.BriefReport();
  // Both stand on the ground on a face: nothing else is wrong.
  EXPECT_FALSE(r.floating[0] || r.floating[1] || r.on_edge_or_corner[0] || r.on_edge_or_corner[1]);
}

TEST(Plausibility, FloatingBox) {
  // The cube 3 cm above the ground, beside the block, touching nothing.
  const PlausibilitySummary r = assess(place(kBlock, 0.003, {0, 0}, 0), place(kCube, 0.003, {0.2, 0}, 0.03));
  EXPECT_TRUE(r.floating[1]) << r.FullReport();
  EXPECT_FALSE(r.floating[0]);
  EXPECT_FALSE(r.plausible);
  EXPECT_NE(r.BriefReport().find("object 1 floating"), std::string::npos) << r.BriefReport();
  // Hovering 4 mm above the block's top is floating too; 0.5 mm is resting.
  EXPECT_TRUE(assess(place(kBlock, 0.003, {0, 0}, 0), place(kCube, 0.003, {0, 0}, 0.104)).floating[1]);
  EXPECT_TRUE(assess(place(kBlock, 0.003, {0, 0}, 0), place(kCube, 0.003, {0, 0}, 0.1005)).plausible);
}

// A cube rotated 45 degrees about x, resting on the ground by an edge, and
// one resting on a corner: their contacts are a line or a point.
TEST(Plausibility, BoxBalancedOnAnEdgeOrACorner) {
  for (double s : {0.002, 0.006}) {
    const Eigen::Matrix3Xf far_block = place(kBlock, s, {0.5, 0}, 0);
    const PlausibilitySummary edge = assess(place(kCube, s, {0, 0}, 0, about_x(45)), far_block);
    EXPECT_TRUE(edge.on_edge_or_corner[0]) << s << "\n" << edge.FullReport();
    EXPECT_FALSE(edge.floating[0]);
    EXPECT_FALSE(edge.plausible);
    EXPECT_LT(edge.support[0].support_spread, edge.support[0].spread_threshold);
    const Eigen::Matrix3d corner_up = about_y(-std::atan(std::sqrt(0.5)) * 180 / M_PI) * about_x(45);
    const PlausibilitySummary corner = assess(place(kCube, s, {0, 0}, 0, corner_up), far_block);
    EXPECT_TRUE(corner.on_edge_or_corner[0]) << s << "\n" << corner.FullReport();
    // The same cube on a face is fine.
    EXPECT_TRUE(assess(place(kCube, s, {0, 0}, 0), far_block).plausible) << s;
  }
}

TEST(Plausibility, StableStack) {
  const PlausibilitySummary r = assess(place(kBlock, 0.003, {0, 0}, 0), place(kCube, 0.003, {0.03, -0.02}, 0.1005));
  EXPECT_TRUE(r.plausible) << r.FullReport();
  EXPECT_GT(r.support[1].object_contacts, 0);
  EXPECT_EQ(r.support[1].ground_contacts, 0);
  EXPECT_TRUE(r.support[1].stable);
  EXPECT_GT(r.support[1].com_margin, 0.03);
}

// Overhanging the block's corner with the centroid beyond the edges: on top
// at the corner for the relation, but it would topple.
TEST(Plausibility, CentroidBeyondTheSupportIsOnAnEdge) {
  const Eigen::Matrix3Xf block = place(kBlock, 0.003, {0, 0}, 0);
  const PlausibilitySummary tipping = assess(block, place(kCube, 0.003, {0.12, 0.12}, 0.1005));
  EXPECT_TRUE(tipping.on_edge_or_corner[1]) << tipping.FullReport();
  EXPECT_LT(tipping.support[1].com_margin, 0.0);
  const PlausibilitySummary holding = assess(block, place(kCube, 0.003, {0.08, 0.08}, 0.1005));
  EXPECT_TRUE(holding.plausible) << holding.FullReport();
}

TEST(Plausibility, CanInBowl) {
  const PlausibilitySummary r =
      assess(place(bundled("bowl.obj"), 0.003, {0, 0}, 0), place(bundled("can.obj"), 0.003, {0, 0}, 0.0045));
  EXPECT_TRUE(r.plausible) << r.FullReport();
  EXPECT_TRUE(r.support[1].stable);
}

// A can lying on its side: its ground contacts are a line, but a round body
// widens the strip within the tolerance (half width sqrt(2 r t)), so it
// counts as resting, not as balanced.
TEST(Plausibility, LyingCan) {
  const PlausibilitySummary r =
      assess(place(bundled("can.obj"), 0.003, {0, 0}, 0, about_x(90)), place(kBlock, 0.003, {0.3, 0}, 0));
  EXPECT_TRUE(r.plausible) << r.FullReport();
}

// The bottle tipped 25 degrees towards the box, its bottom rim on the
// ground and its shoulder 0.5 mm from the box's side: held by the ground
// and the box, so plausible (a lean), though its own support is one rim
// point.
TEST(Plausibility, BottleLeaningOnBox) {
  const TriangleMesh bottle = load_mesh(testing::real_mesh("bottle.obj"));
  const Eigen::Matrix3d tilt = about_y(-25);
  const Eigen::Matrix3Xd rotated = tilt * bottle.vertices;
  const double width = rotated.row(0).maxCoeff() - rotated.row(0).minCoeff();
  for (double s : {0.002, 0.004}) {
    const Eigen::Matrix3Xf box = place(synth::make_box({0.2, 0.14, 0.25}), s, {0, 0}, 0);
    const PlausibilitySummary r = assess(box, place(bottle, s, {0.1 + 0.0005 + width / 2, 0}, 0, tilt));
    EXPECT_TRUE(r.plausible) << s << "\n" << r.FullReport();
    EXPECT_TRUE(r.support[1].leaning) << s;
    EXPECT_GT(r.support[1].ground_contacts, 0);
    EXPECT_GT(r.support[1].object_contacts, 0);
    // Without the box it would stand on its rim: on an edge.
    const PlausibilitySummary alone = assess(place(bottle, s, {0, 0}, 0, tilt), place(kCube, s, {0.4, 0}, 0));
    EXPECT_TRUE(alone.on_edge_or_corner[0]) << s << "\n" << alone.FullReport();
  }
}

// The generator builds only plausible scenes (mesh intersection tests and
// support by centre of mass, src/synth/placement.cpp); the report, which
// sees only the sampled clouds, must agree on all of them - two per class,
// including the inclined ones that lean on an edge.
TEST(Plausibility, GeneratedScenesArePlausible) {
  SynthOptions o;
  o.seed = 21;
  o.num_scenes = 2 * kNumRelations;
  o.num_splits = 1;
  o.write_examples = false;
  // Sparser clouds than the default 2 mm: faster, and harder for the report
  // (the placement checks the meshes, not the clouds).
  o.point_spacing = 0.004;
  const testing::TempDir dir("plausibility");
  generate_dataset(dir.path(), o);
  DatasetLoadOptions lo;
  lo.num_splits = 1;
  const Dataset d = load_dataset(dir.path(), lo);
  ASSERT_EQ(d.scenes.size(), static_cast<std::size_t>(o.num_scenes));
  for (std::size_t i = 0; i < d.scenes.size(); ++i) {
    const PlausibilitySummary r = assess_plausibility(d.make_scene(i));
    EXPECT_TRUE(r.plausible) << d.scenes[i].name << "\n" << r.FullReport();
  }
}

TEST(Plausibility, JudgeRelationIncludesTheSameReport) {
  const Eigen::Matrix3Xf a = place(kBlock, 0.004, {0, 0}, 0), b = place(kCube, 0.004, {0.2, 0}, 0.03);
  const RelationSummary r = judge_relation(a, b);
  const PlausibilitySummary p = assess_plausibility(a, b);
  EXPECT_EQ(r.plausibility.plausible, p.plausible);
  EXPECT_EQ(r.plausibility.floating, p.floating);
  EXPECT_EQ(r.plausibility.penetration_depth, p.penetration_depth);
  EXPECT_NE(r.FullReport().find("floating yes"), std::string::npos);
}

TEST(Plausibility, RejectsBadInput) {
  const Eigen::Matrix3Xf a = place(kCube, 0.004, {0, 0}, 0);
  EXPECT_THROW(assess_plausibility(a, Eigen::Matrix3Xf(3, 0)), DataError);
  Eigen::Matrix3Xf nan = a;
  nan(2, 5) = std::nanf("");
  EXPECT_THROW(assess_plausibility(nan, a), DataError);
  std::string why;
  PlausibilityOptions o;
  o.max_penetration = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("max_penetration"), std::string::npos);
  EXPECT_THROW(assess_plausibility(a, a, o), OptionsError);
  SamplingOptions s;
  s.plane_neighbours = 2;
  EXPECT_FALSE(s.IsValid(&why));
  EXPECT_THROW(assess_plausibility(a, a, PlausibilityOptions{}, s), OptionsError);
  RelationOptions r;
  r.plausibility.contact_tolerance = -1;
  EXPECT_FALSE(r.IsValid(&why));
  EXPECT_THROW(judge_relation(a, a, r), OptionsError);
}

}  // namespace
}  // namespace spatialrel
