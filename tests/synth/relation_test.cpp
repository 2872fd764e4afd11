// The relation oracle on simple sampled shapes with known relations.
#include <algorithm>
#include <vector>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "spatialrel/error.hpp"
#include "spatialrel/io.hpp"
#include "spatialrel/relation.hpp"
#include "synth/catalog.hpp"

namespace spatialrel {
namespace {

// A box of the given size sampled at 2 mm, rotated by r and moved so that
// its centre is at `centre`.
Eigen::Matrix3Xf box(const Eigen::Vector3d& size, const Eigen::Vector3d& centre,
                     const Eigen::Matrix3d& r = Eigen::Matrix3d::Identity(), std::uint64_t seed = 1) {
  const Eigen::Matrix3Xf p = sample_surface(synth::make_box(size), 0.002, seed);
  return ((r.cast<float>() * p).colwise() + centre.cast<float>());
}

Eigen::Matrix3Xf open_box(const Eigen::Vector3d& size, const Eigen::Vector3d& centre) {
  const double h = size.z();
  const std::vector<Eigen::Vector2d> profile = {{-1, -h / 2}, {0, -h / 2}, {0, h / 2},
                                                {0.006, h / 2}, {0.006, -h / 2 + 0.006}, {-1, -h / 2 + 0.006}};
  const Eigen::Matrix3Xf p = sample_surface(synth::make_swept(profile, size.head<2>() / 2, false, 4), 0.002, 2);
  return p.colwise() + centre.cast<float>();
}

Relation judge(const Eigen::Matrix3Xf& a, const Eigen::Matrix3Xf& b, int* base = nullptr) {
  const RelationSummary r = judge_relation(a, b);
  const RelationSummary swapped = judge_relation(b, a);
  // The relation does not depend on the object order; the base swaps.
  EXPECT_EQ(r.relation, swapped.relation) << r.FullReport() << swapped.FullReport();
  EXPECT_EQ(r.base < 0 ? -1 : 1 - r.base, swapped.base);
  if (base) *base = r.base;
  return r.relation;
}

const Eigen::Vector3d kBase(0.2, 0.14, 0.1);  // base box, centre at z = 0.05

TEST(RelationOracle, OnTop) {
  int base = -1;
  EXPECT_EQ(judge(box(kBase, {0, 0, 0.05}), box({0.06, 0.06, 0.1}, {0.02, 0.01, 0.1505}), &base),
            Relation::kOnTop);
  EXPECT_EQ(base, 0);
}

TEST(RelationOracle, OnTopAtTheCorner) {
  // A 6 cm cube-ish box whose centre is 1 cm inside the corner: most of it overhangs.
  EXPECT_EQ(judge(box(kBase, {0, 0, 0.05}), box({0.06, 0.07, 0.08}, {0.09, 0.06, 0.1405})),
            Relation::kOnTopCorner);
  // At an edge.
  EXPECT_EQ(judge(box(kBase, {0, 0, 0.05}), box({0.06, 0.07, 0.08}, {0.095, 0.0, 0.1405})),
            Relation::kOnTopCorner);
}

TEST(RelationOracle, InsideAndInsideInclined) {
  const Eigen::Matrix3Xf tray = open_box({0.3, 0.2, 0.12}, {0, 0, 0.06});
  int base = -1;
  EXPECT_EQ(judge(tray, box({0.05, 0.05, 0.08}, {0.02, 0.0, 0.0465}), &base), Relation::kInside);
  EXPECT_EQ(base, 0);
  // Tilted 30 degrees about y, lowest corner on the floor.
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.5236, Eigen::Vector3d::UnitY()).matrix();
  const Eigen::Vector3d size(0.04, 0.04, 0.16);
  const double lowest = 0.5 * (size.x() * std::sin(0.5236) + size.z() * std::cos(0.5236));
  EXPECT_EQ(judge(tray, box(size, {0.0, 0.0, 0.0065 + lowest}, r)), Relation::kInsideInclined);
}

TEST(RelationOracle, NextToTouchingAndApart) {
  const Eigen::Matrix3Xf a = box(kBase, {0, 0, 0.05});
  EXPECT_EQ(judge(a, box({0.06, 0.06, 0.12}, {0.1 + 0.05 + 0.03, 0, 0.06})), Relation::kNextTo);
  EXPECT_EQ(judge(a, box({0.06, 0.06, 0.12}, {0.1 + 0.0005 + 0.03, 0.02, 0.06})), Relation::kTouching);
  EXPECT_EQ(judge(a, box({0.06, 0.06, 0.12}, {0.1 + 0.5 + 0.03, 0, 0.06})), Relation::kNone);
}

TEST(RelationOracle, InclinedAgainstTheOther) {
  // A 4 x 4 x 20 cm box leaning 25 degrees towards the base box (at -x),
  // its lower edge on the ground, its upper edge touching the base's side.
  const double t = 25 * M_PI / 180;
  const Eigen::Matrix3d r = Eigen::AngleAxisd(-t, Eigen::Vector3d::UnitY()).matrix();
  const Eigen::Vector3d size(0.04, 0.04, 0.2);
  // Box corners after rotation: the lowest point is at z = -(w sin t + h cos t) / 2.
  const double half_low = 0.5 * (size.x() * std::sin(t) + size.z() * std::cos(t));
  // Leftmost point (towards the base) is at x = -(w cos t + h sin t) / 2.
  const double half_left = 0.5 * (size.x() * std::cos(t) + size.z() * std::sin(t));
  const Eigen::Vector3d centre(0.1 + 0.0005 + half_left, 0, half_low);
  int base = -1;
  EXPECT_EQ(judge(box({0.2, 0.14, 0.25}, {0, 0, 0.125}), box(size, centre, r), &base), Relation::kInclined);
  EXPECT_EQ(base, 0);
}

// The catalogue's saucer leaning against a tall box, its face tilted by
// 30-38 degrees from the horizontal, so that it stands on a strip of its
// outer wall: that strip spreads far enough to read as a flat bottom, but
// the saucer stands only because the box holds it (plausibility's
// `leaning`) - inclined.
TEST(RelationOracle, APlateHeldUpByTheOtherLeansOnIt) {
  const std::vector<synth::ObjectModel> catalogue = synth::build_catalog();
  const auto saucer = std::find_if(catalogue.begin(), catalogue.end(),
                                   [](const synth::ObjectModel& m) { return m.name == "saucer"; });
  ASSERT_NE(saucer, catalogue.end());
  Eigen::Matrix3Xf local(3, 0);
  for (const TriangleMesh& part : saucer->parts) {
    const Eigen::Matrix3Xf p = sample_surface(part, 0.002, 1);
    local.conservativeResize(3, local.cols() + p.cols());
    local.rightCols(p.cols()) = p;
  }
  for (double deg : {30.0, 37.6}) {
    SCOPED_TRACE(deg);
    const float angle = static_cast<float>(deg * M_PI / 180);
    const Eigen::Matrix3f tilt = Eigen::AngleAxisf(angle, Eigen::Vector3f::UnitX()).matrix();
    Eigen::Matrix3Xf plate = tilt * local;
    plate.row(2).array() -= plate.row(2).minCoeff();
    // The raised rim (+y) against the box's -y face.
    const double rim_y = plate.row(1).maxCoeff();
    const Eigen::Matrix3Xf tall = box({0.16, 0.06, 0.21}, {0, rim_y + 0.0005 + 0.03, 0.105});
    int base = -1;
    const RelationSummary r = judge_relation(plate, tall);
    EXPECT_EQ(judge(plate, tall, &base), Relation::kInclined) << r.FullReport() << r.plausibility.FullReport();
    EXPECT_EQ(base, 1);
    EXPECT_TRUE(r.plausibility.support[0].leaning);
    // Its bottom reads as flat, so the tilt alone does not make it lean.
    EXPECT_TRUE(r.objects[0].flat_bottom) << r.objects[0].bottom_spread;
  }
}

TEST(RelationOracle, ReportsPredicatesAndThresholds) {
  const RelationSummary r = judge_relation(box(kBase, {0, 0, 0.05}), box({0.06, 0.06, 0.1}, {0, 0, 0.1505}));
  EXPECT_TRUE(r.contact);
  EXPECT_TRUE(r.objects[0].on_ground);
  EXPECT_FALSE(r.objects[1].on_ground);
  EXPECT_TRUE(r.objects[1].flat_bottom);
  EXPECT_NEAR(r.objects[1].tilt_deg, 0.0, 2.0);
  EXPECT_FALSE(r.objects[1].tilted);
  EXPECT_TRUE(r.pair[1].rests_on);
  EXPECT_GT(r.pair[1].supported_share, 0.95);
  EXPECT_NE(r.FullReport().find("contact if <= 0.008"), std::string::npos);
  EXPECT_NE(r.BriefReport().find("on_top"), std::string::npos);
}

TEST(RelationOracle, NamesRoundTrip) {
  for (int i = 0; i < kNumRelations; ++i) {
    EXPECT_EQ(relation_from_name(relation_name(static_cast<Relation>(i))), static_cast<Relation>(i));
  }
  EXPECT_STREQ(relation_name(Relation::kNone), "none");
  EXPECT_THROW(relation_from_name("beside"), OptionsError);
}

TEST(RelationOracle, RejectsBadInput) {
  const Eigen::Matrix3Xf a = box(kBase, {0, 0, 0.05});
  EXPECT_THROW(judge_relation(a, Eigen::Matrix3Xf(3, 0)), DataError);
  Eigen::Matrix3Xf nan = a;
  nan(1, 3) = std::nanf("");
  EXPECT_THROW(judge_relation(nan, a), DataError);
  RelationOptions o;
  o.contact_distance = -1;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THROW(judge_relation(a, a, o), OptionsError);
}

}  // namespace
}  // namespace spatialrel
