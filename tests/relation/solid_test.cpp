// Solid models: a closed object's material is not a container's cavity, and
// penetration depths are measured in metres whatever the spacing
// (docs/oracle.md, "Solid models").
#include <gtest/gtest.h>

#include "relation/analysis.hpp"
#include "relation/scenes.hpp"
#include "spatialrel/relation.hpp"

namespace spatialrel {
namespace {

using testing::bundled;
using testing::place;

const Eigen::Matrix3d kI = Eigen::Matrix3d::Identity();

relation::CloudModel model(const Eigen::Matrix3Xf& p) {
  return relation::CloudModel(p, relation::library_backend(), SamplingOptions{}, 0.006);
}

// The flood fill from outside reaches a bowl's cavity but not a closed
// box's inside, at any spacing.
TEST(SolidModel, BowlCavityIsExteriorBoxInsideIsMaterial) {
  for (double s : {0.002, 0.006}) {
    const Eigen::Matrix3Xf bowl = place(bundled("bowl.obj"), s, {0, 0}, 0);  // 15 cm wide, 6 cm deep
    const Eigen::Matrix3Xf box = place(bundled("box.obj"), s, {0, 0}, 0);    // 16 x 10 x 6 cm
    const relation::CloudModel b = model(bowl), x = model(box);
    EXPECT_EQ(b.region({0, 0, 0.03f}), relation::Region::kExterior) << s;
    EXPECT_EQ(b.region({0, 0, 0.08f}), relation::Region::kExterior) << s;
    EXPECT_EQ(x.region({0, 0, 0.03f}), relation::Region::kInterior) << s;
    EXPECT_EQ(x.region({0.05f, 0.02f, 0.02f}), relation::Region::kInterior) << s;
    EXPECT_EQ(x.region({0, 0, 0.08f}), relation::Region::kExterior) << s;
    EXPECT_EQ(x.region({0.1f, 0, 0.03f}), relation::Region::kExterior) << s;
    // Depth inside: 3 cm below the top and above the bottom, 5 cm from the
    // long sides.
    relation::QueryScratch scratch;
    const Eigen::Vector3f centre(0, 0, 0.03f);
    EXPECT_NEAR(x.depth_inside(centre, x.surface(centre, &scratch)), 0.03, 0.002) << s;
    EXPECT_NEAR(b.spacing(), 0.47 * s, 0.15 * s);
  }
}

// The reported case: the can standing in the middle of a closed box, sunk
// halfway - both on the ground, as spatialrel_scene composes box.obj and
// can.obj with default poses - and the same in the 10 cm block. The can's
// bottom lies in the box's footprint, deep below its top and on the box's
// bottom face: everything the footprint-and-depth rule asked, so it was
// "inside". It is in the box's material, not in a cavity.
TEST(Interpenetration, CanSunkIntoClosedBoxIsNotInside) {
  const TriangleMesh can = bundled("can.obj");
  struct Case {
    TriangleMesh base;
    double depth;  // the largest distance of a can point inside the base to the base's surface
  };
  // box.obj is 6 cm tall: can points at mid-height are 3 cm from its top and
  // bottom; the block is 10 cm tall.
  const Case cases[] = {{bundled("box.obj"), 0.03}, {synth::make_box({0.2, 0.2, 0.1}), 0.05}};
  for (const Case& c : cases) {
    for (double s : {0.003, 0.006}) {
      const Eigen::Matrix3Xf base = place(c.base, s, {0, 0}, 0);
      const Eigen::Matrix3Xf sunk = place(can, s, {0, 0}, 0, kI, 2);
      const RelationSummary r = judge_relation(base, sunk);
      EXPECT_NE(r.relation, Relation::kInside) << r.FullReport();
      EXPECT_NE(r.relation, Relation::kInsideInclined);
      EXPECT_GE(r.pair[1].footprint_share, r.options.inside_footprint);
      EXPECT_GE(r.pair[1].depth_below_top, r.options.inside_depth);
      EXPECT_GE(r.pair[1].supported_share, r.options.inside_support);
      EXPECT_FALSE(r.pair[1].inside);
      EXPECT_TRUE(r.plausibility.interpenetrating);
      EXPECT_NEAR(r.plausibility.penetration_depth[1], c.depth, 0.004) << s << "\n" << r.FullReport();
      EXPECT_NE(r.reason.find("material"), std::string::npos) << r.reason;
      EXPECT_EQ(judge_relation(sunk, base).relation, r.relation);
    }
  }
  // Sunk 6 cm from above (its bottom 4 cm above the ground), it was none
  // before and is none now, with the penetration in the reason.
  const RelationSummary deep =
      judge_relation(place(synth::make_box({0.2, 0.2, 0.1}), 0.004, {0, 0}, 0), place(can, 0.004, {0, 0}, 0.04));
  EXPECT_EQ(deep.relation, Relation::kNone);
  EXPECT_NEAR(deep.plausibility.penetration_depth[1], 0.05, 0.004);
  EXPECT_NE(deep.reason.find("material"), std::string::npos) << deep.reason;
}

// The same can standing in the bowl is inside: the bowl's cavity is
// exterior, and neither object reaches into the other's material.
TEST(Interpenetration, CanInBowlIsInside) {
  for (double s : {0.003, 0.006}) {
    const RelationSummary r =
        judge_relation(place(bundled("bowl.obj"), s, {0, 0}, 0), place(bundled("can.obj"), s, {0, 0}, 0.0045));
    EXPECT_EQ(r.relation, Relation::kInside) << r.FullReport();
    EXPECT_EQ(r.base, 0);
    EXPECT_FALSE(r.plausibility.interpenetrating);
    EXPECT_LT(std::max(r.plausibility.penetration_depth[0], r.plausibility.penetration_depth[1]), 0.002);
  }
}

// A bundled mesh scaled so that its largest side is 12 cm, as the imitation
// benchmark fits never-seen objects (--fit).
TriangleMesh fitted_to_12cm(TriangleMesh m) {
  const Eigen::Vector3d size = m.vertices.rowwise().maxCoeff() - m.vertices.rowwise().minCoeff();
  m.vertices *= 0.12 / size.maxCoeff();
  return m;
}

// A can (the scanned one) taller than the bowl it stands in, both 12 cm at
// their largest side (as the imitation benchmark fits never-seen objects): the bowl's
// narrow foot lies nearly all in the can's footprint, 5.5 mm below the can's
// bottom on the bowl's thin floor, and far below the can's top - every
// footprint, depth and support figure of the bowl "in" the can. But the
// bowl's bottom is below the can's: the can is inside the bowl.
TEST(Interpenetration, ACanTallerThanTheBowlItStandsInIsInsideTheBowl) {
  const TriangleMesh bowl = fitted_to_12cm(bundled("bowl.obj")), can = fitted_to_12cm(bundled("real/mesh/can.obj"));
  for (double s : {0.002, 0.003}) {
    const Eigen::Matrix3Xf b = place(bowl, s, {0, 0}, 0), c = place(can, s, {0, 0}, 0.0055);
    const RelationSummary r = judge_relation(b, c);
    EXPECT_EQ(r.relation, Relation::kInside) << s << "\n" << r.FullReport();
    EXPECT_EQ(r.base, 0) << s << "\n" << r.FullReport();
    EXPECT_FALSE(r.pair[0].inside);
    EXPECT_GE(r.pair[0].footprint_share, r.options.inside_footprint) << s;
    EXPECT_GE(r.pair[0].supported_share, r.options.inside_support) << s;
    EXPECT_GT(r.pair[0].depth_below_top, r.pair[1].depth_below_top) << s;
    const RelationSummary swapped = judge_relation(c, b);
    EXPECT_EQ(swapped.relation, Relation::kInside);
    EXPECT_EQ(swapped.base, 1);
  }
}

// A box standing on its end in the bowl (both fitted to 12 cm): its flat
// bottom meets the bowl's curved floor near its edges only, so little of
// its bottom band lies within the support radius of the bowl - yet the
// bowl alone carries it, stably, below its rim: it is inside.
TEST(Interpenetration, ABoxCarriedByABowlsCurvedFloorIsInsideIt) {
  const TriangleMesh bowl = fitted_to_12cm(bundled("bowl.obj")), box = fitted_to_12cm(bundled("box.obj"));
  for (double s : {0.002, 0.003}) {
    const Eigen::Matrix3Xf b = place(bowl, s, {0, 0}, 0), x = place(box, s, {0, 0}, 0.0106, testing::about_y(90));
    const RelationSummary r = judge_relation(b, x);
    EXPECT_EQ(r.relation, Relation::kInside) << s << "\n" << r.FullReport();
    EXPECT_EQ(r.base, 0);
    EXPECT_LT(r.pair[1].supported_share, r.options.inside_support) << s;
    EXPECT_FALSE(r.plausibility.support[1].on_ground);
    EXPECT_TRUE(r.plausibility.support[1].stable) << r.plausibility.FullReport();
    EXPECT_EQ(judge_relation(x, b).relation, Relation::kInside);
  }
}

// Depths near the surface come from the tangent planes, so they do not
// depend on the voxel size: a post sunk 3 mm into the block is below the
// 5 mm threshold, one sunk 9 mm above it, and two blocks overlapping by 2 cm
// measure 2 cm, at 2 and 6 mm spacing.
TEST(Interpenetration, DepthIsMeasuredInMetres) {
  const TriangleMesh block = synth::make_box({0.2, 0.2, 0.1});
  const TriangleMesh post = synth::make_box({0.06, 0.06, 0.12});
  for (double s : {0.002, 0.006}) {
    const Eigen::Matrix3Xf base = place(block, s, {0, 0}, 0);
    for (double sink : {0.003, 0.009}) {
      const PlausibilitySummary p = assess_plausibility(base, place(post, s, {0, 0}, 0.1 - sink));
      EXPECT_NEAR(p.penetration_depth[1], sink, 0.0015) << s << " " << sink << "\n" << p.FullReport();
      EXPECT_EQ(p.interpenetrating, sink > 0.005) << s << " " << sink;
    }
    const PlausibilitySummary side = assess_plausibility(base, place(post, s, {0.1 - 0.02 + 0.03, 0}, 0));
    EXPECT_NEAR(side.penetration_depth[0], 0.02, 0.002) << s << "\n" << side.FullReport();
    EXPECT_NEAR(side.penetration_depth[1], 0.02, 0.002) << s;
    EXPECT_TRUE(side.interpenetrating);
    // Resting on top (0.5 mm above) is no penetration.
    const PlausibilitySummary resting = assess_plausibility(base, place(post, s, {0, 0}, 0.1005));
    EXPECT_LT(std::max(resting.penetration_depth[0], resting.penetration_depth[1]), 0.001) << s;
  }
}

}  // namespace
}  // namespace spatialrel
