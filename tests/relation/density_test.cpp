// The oracle gives the same verdict for the same scene at 1 to 6 mm point
// spacing (docs/oracle.md, "Sampling density").
#include <gtest/gtest.h>

#include "relation/scenes.hpp"
#include "spatialrel/relation.hpp"

namespace spatialrel {
namespace {

using testing::about_y;
using testing::bundled;
using testing::place;

const Eigen::Matrix3d kI = Eigen::Matrix3d::Identity();

// Judges both object orders and checks they agree.
RelationSummary judge(const Eigen::Matrix3Xf& a, const Eigen::Matrix3Xf& b) {
  const RelationSummary r = judge_relation(a, b);
  const RelationSummary swapped = judge_relation(b, a);
  EXPECT_EQ(r.relation, swapped.relation) << r.FullReport() << swapped.FullReport();
  return r;
}

std::string spacing_name(const ::testing::TestParamInfo<double>& p) {
  return std::to_string(static_cast<int>(p.param * 1000 + 0.5)) + "mm";
}

class Density : public ::testing::TestWithParam<double> {
 protected:
  double spacing() const { return GetParam(); }
  const TriangleMesh can_ = bundled("can.obj");                    // r 3.3 cm, 12.2 cm tall
  const TriangleMesh block_ = synth::make_box({0.2, 0.2, 0.1});    // the user's block
  const TriangleMesh post_ = synth::make_box({0.06, 0.06, 0.12});
};

// The reported scene: a can standing in the middle of the block, 0.5 mm
// above it. At 6 mm the former fixed 6 mm support radius missed a sixth of
// the can's bottom and called it "on top at the corner".
TEST_P(Density, CanOnBlockIsOnTop) {
  const Eigen::Matrix3Xf block = place(block_, spacing(), {0, 0}, 0);
  const Eigen::Matrix3Xf can = place(can_, spacing(), {0, 0}, 0.1005, kI, 2);
  const RelationSummary r = judge(block, can);
  EXPECT_EQ(r.relation, Relation::kOnTop) << r.FullReport();
  EXPECT_EQ(r.base, 0);
  EXPECT_GT(r.pair[1].supported_share, 1.0 - r.options.corner_overhang / 2) << r.FullReport();
  // The measured spacing follows the sampling: for uniform random samples
  // the median nearest-neighbour distance is about 0.47 x sqrt(area / N).
  for (int i = 0; i < 2; ++i) {
    EXPECT_GT(r.objects[i].spacing, 0.35 * spacing());
    EXPECT_LT(r.objects[i].spacing, 0.6 * spacing());
  }
  EXPECT_TRUE(r.plausibility.plausible) << r.plausibility.FullReport();
}

INSTANTIATE_TEST_SUITE_P(Spacings, Density, ::testing::Values(0.001, 0.003, 0.006), spacing_name);

// The other relations where sampling matters, at 2, 4 and 6 mm (1 mm is
// covered above; these scenes would take seconds there).
class DensityOthers : public Density {};

// An overhang stays an overhang: the post's centre 1 cm inside the block's
// corner. Of its bottom band (the 6 x 6 cm face and a 4 mm strip of its
// sides) 4 x 4 cm of face and a third of the strip lie over the block, so
// the overhang is 1 - (16 + 0.4 x 8) / (36 + 0.4 x 24) = 0.58.
TEST_P(DensityOthers, PostAtTheCornerIsOnTopCorner) {
  const RelationSummary r =
      judge(place(block_, spacing(), {0, 0}, 0), place(post_, spacing(), {0.09, 0.09}, 0.1005));
  EXPECT_EQ(r.relation, Relation::kOnTopCorner) << r.FullReport();
  EXPECT_NEAR(1.0 - r.pair[1].supported_share, 0.58, 0.07) << r.FullReport();
}

// Touching at 0.5 mm stays touching and a gap of 12 mm (4 mm beyond the
// contact distance) stays next_to, for a face contact (post) and a line
// contact (can): the gap is measured to the local tangent planes, not to the
// nearest samples that sparse clouds push apart, and no allowance for the
// sampling is added to the contact distance (at 6 mm spacing one of 2.5
// spacings would make 12 mm touch).
TEST_P(DensityOthers, TouchingAndNextToDoNotDependOnSpacing) {
  const Eigen::Matrix3Xf block = place(block_, spacing(), {0, 0}, 0);
  for (double gap : {0.0005, 0.012}) {
    const Relation expected = gap < 0.001 ? Relation::kTouching : Relation::kNextTo;
    const RelationSummary post = judge(block, place(post_, spacing(), {0.1 + gap + 0.03, 0.02}, 0));
    EXPECT_EQ(post.relation, expected) << gap << "\n" << post.FullReport();
    EXPECT_NEAR(post.surface_gap, gap, 0.001) << gap;
    const RelationSummary can = judge(block, place(can_, spacing(), {0.1 + gap + 0.033, 0.02}, 0));
    EXPECT_EQ(can.relation, expected) << gap << "\n" << can.FullReport();
    EXPECT_NEAR(can.surface_gap, gap, 0.001) << gap;
  }
}

// A 4 x 4 x 20 cm post leaning 25 degrees on a tall box, its upper edge
// 0.5 mm from the box's side: an edge contact, which sparse clouds sample
// worst.
TEST_P(DensityOthers, LeaningPostIsInclined) {
  const double t = 25 * M_PI / 180;
  const Eigen::Vector3d size(0.04, 0.04, 0.2);
  const double half_width = 0.5 * (size.x() * std::cos(t) + size.z() * std::sin(t));
  const RelationSummary r = judge(place(synth::make_box({0.2, 0.14, 0.25}), spacing(), {0, 0}, 0),
                                 place(synth::make_box(size), spacing(), {0.1 + 0.0005 + half_width, 0}, 0,
                                       about_y(-25)));
  EXPECT_EQ(r.relation, Relation::kInclined) << r.FullReport();
  EXPECT_EQ(r.base, 0);
  EXPECT_TRUE(r.plausibility.plausible) << r.plausibility.FullReport();
}

INSTANTIATE_TEST_SUITE_P(Spacings, DensityOthers, ::testing::Values(0.002, 0.004, 0.006), spacing_name);

// The reported clouds: 4,000 points on each object (about 6.3 mm spacing on
// the block, 2.8 mm on the can).
TEST(DensityReport, CanOnBlockAt4000PointsEach) {
  const TriangleMesh can = bundled("can.obj");
  const TriangleMesh block = synth::make_box({0.2, 0.2, 0.1});
  const RelationSummary r = judge(place(block, std::sqrt(block.surface_area() / 4000), {0, 0}, 0),
                                 place(can, std::sqrt(can.surface_area() / 4000), {0, 0}, 0.1005, kI, 2));
  EXPECT_EQ(r.objects[0].num_points, 4000);
  EXPECT_EQ(r.objects[1].num_points, 4000);
  EXPECT_EQ(r.relation, Relation::kOnTop) << r.FullReport();
}

// A can hovering 1 cm above the block is not on top of it however sparse
// the clouds: support is a distance to the block's surface, not a search
// radius that grows with the spacing.
TEST(DensityReport, HoveringCanIsNotOnTopWhenSparse) {
  const TriangleMesh can = bundled("can.obj");
  const TriangleMesh block = synth::make_box({0.2, 0.2, 0.1});
  const RelationSummary r = judge(place(block, 0.006, {0, 0}, 0), place(can, 0.006, {0, 0}, 0.11));
  EXPECT_EQ(r.relation, Relation::kNone) << r.FullReport();
  EXPECT_EQ(r.pair[1].supported_share, 0.0);
  EXPECT_TRUE(r.plausibility.floating[1]);
}

}  // namespace
}  // namespace spatialrel
