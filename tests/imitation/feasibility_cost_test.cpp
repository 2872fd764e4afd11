// The imitator's feasibility terms (src/imitation/feasibility_cost.hpp):
// what each term sees, and its analytic gradient against central
// differences; and an imitation with the terms and the final settling.
#include <gtest/gtest.h>

#include <limits>

#include <cmath>

#include <Eigen/Geometry>

#include "imitation/feasibility_cost.hpp"
#include "imitation/bundled_scenes.hpp"
#include "projection/projection_test_util.hpp"
#include "spatialrel/imitation.hpp"
#include "spatialrel/io.hpp"
#include "spatialrel/relation.hpp"
#include "support/finite_difference.hpp"
#include "support/fixtures.hpp"

namespace spatialrel {
namespace {

using imitation::FeasibilityCost;
using imitation::PoseGradient;
using testing::box_surface;
using testing::bundled_model;
using testing::bundled_pair;
using testing::scene_from_world;

// A block and a cube on it; `sink` lowers the cube into the block (m).
Scene stack(double sink, double lift = 0.0) {
  return scene_from_world(box_surface({0, 0, 0}, {0.2f, 0.2f, 0.1f}, 0.005f),
                          box_surface({0.06f, 0.06f, float(0.1 - sink + lift)},
                                      {0.14f, 0.14f, float(0.18 - sink + lift)}, 0.005f));
}

ImitationOptions weights(double penetration, double support, double upright) {
  ImitationOptions o;
  o.settling.enabled = true;
  o.ranking.penetration_weight = penetration;
  o.ranking.support_weight = support;
  o.ranking.upright_weight = upright;
  return o;
}

// x = [t0, q0, t1, q1] (14 values).
std::array<Pose, 2> poses_of(const Eigen::VectorXd& x) {
  std::array<Pose, 2> p;
  for (int i = 0; i < 2; ++i) {
    p[i].translation = x.segment<3>(7 * i);
    p[i] = Pose::FromWxyz(x.segment<4>(7 * i + 3), p[i].translation);
  }
  return p;
}
Eigen::VectorXd vector_of(const std::array<Pose, 2>& p) {
  Eigen::VectorXd x(14);
  for (int i = 0; i < 2; ++i) {
    x.segment<3>(7 * i) = p[i].translation;
    x.segment<4>(7 * i + 3) = p[i].wxyz();
  }
  return x;
}

TEST(FeasibilityTerms, EachTermSeesItsProblem) {
  const double s = 0.01;
  // Resting on the block: no penetration, supported, upright.
  const Scene resting = stack(0.0);
  const FeasibilityCost resting_cost(resting, 0.0, s, weights(1, 1, 1));
  const imitation::FeasibilityTerms ok = resting_cost.evaluate(resting.poses, nullptr);
  EXPECT_LT(ok.penetration, 1e-3);
  EXPECT_LT(ok.support, 1e-3);
  EXPECT_NEAR(ok.upright, 0.0, 1e-9);
  // 3 cm into the block: penetration grows with the depth.
  const Scene sunk = stack(0.03);
  const FeasibilityCost sunk_cost(sunk, 0.0, s, weights(1, 1, 1));
  const double p3 = sunk_cost.evaluate(sunk.poses, nullptr).penetration;
  const Scene sunk1 = stack(0.015);
  const double p1 = FeasibilityCost(sunk1, 0.0, s, weights(1, 1, 1)).evaluate(sunk1.poses, nullptr).penetration;
  EXPECT_GT(p1, 0.05);
  EXPECT_GT(p3, 2 * p1);
  // 2 cm above the block: support ((2 cm - slack) / 1 cm)^2 for the cube,
  // the slack half a cell of the block's field (6.25 mm).
  const Scene lifted = stack(0.0, 0.02);
  const imitation::FeasibilityTerms up =
      FeasibilityCost(lifted, 0.0, s, weights(1, 1, 1)).evaluate(lifted.poses, nullptr);
  EXPECT_NEAR(up.support, std::pow((0.02 - 0.2 / 64) / s, 2), 0.3);
  EXPECT_LT(up.penetration, 1e-3);
  // Tipped by 30 degrees: upright 1 - cos 30.
  std::array<Pose, 2> tipped = resting.poses;
  tipped[1].rotation = Pose::FromAxisAngle({1, 0, 0}, M_PI / 6).rotation;
  EXPECT_NEAR(resting_cost.evaluate(tipped, nullptr).upright, 1 - std::cos(M_PI / 6), 1e-9);
  // A zero weight switches a term off.
  EXPECT_NEAR(FeasibilityCost(sunk, 0.0, s, weights(0, 1, 1)).evaluate(sunk.poses, nullptr).total,
              sunk_cost.evaluate(sunk.poses, nullptr).total - p3, 1e-9);
}

// A wide object resting on a narrow one overhangs it on every side: most of
// its bottom is over the table, not over the base, yet it rests. The support
// term measures the bottom point nearest to a support, not whichever bottom
// point happens to be lowest.
TEST(FeasibilityTerms, AnOverhangingObjectRestsOnANarrowBase) {
  const double s = 0.01;
  // A 2 x 2 cm bar 10 cm high and a 12 cm cube on it, in several yaws.
  for (double yaw_deg : {0.0, 20.0, 45.0, 70.0}) {
    Scene scene = scene_from_world(box_surface({-0.01f, -0.01f, 0}, {0.01f, 0.01f, 0.1f}, 0.004f),
                                   box_surface({-0.06f, -0.06f, 0.1f}, {0.06f, 0.06f, 0.22f}, 0.004f));
    const Eigen::Vector3d centre(0, 0, 0.16);
    const Eigen::Quaterniond q(Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ()));
    scene.poses[1].rotation = q * scene.poses[1].rotation;
    scene.poses[1].translation = q * (scene.poses[1].translation - centre) + centre;
    const FeasibilityCost cost(scene, 0.0, s, weights(1, 1, 0));
    EXPECT_LT(cost.evaluate(scene.poses, nullptr).support, 1e-3) << "yaw " << yaw_deg;
    // Lifted 2 cm off the bar it floats: about ((2 cm - slack) / s)^2, less
    // the fields' interpolation error out there, and no point of its bottom
    // is nearer to the table.
    std::array<Pose, 2> lifted = scene.poses;
    lifted[1].translation.z() += 0.02;
    const double floating = cost.evaluate(lifted, nullptr).support;
    EXPECT_GT(floating, std::pow(0.015 / s, 2)) << "yaw " << yaw_deg;
    EXPECT_LT(floating, std::pow(0.02 / s, 2)) << "yaw " << yaw_deg;
  }
}

// Each term's gradient, and their sum, against central differences at a
// pose where all three are active: the cube sunk 1.5 cm into the block,
// turned, and the block lifted 5 mm off the table.
TEST(FeasibilityTerms, GradientsAgreeWithCentralDifferences) {
  const Scene given = stack(0.015);
  Scene scene = given;
  scene.poses[0].translation.z() += 0.005;
  scene.poses[1].translation.z() += 0.005;
  scene.poses[1].rotation = Eigen::Quaterniond(0.97, 0.12, -0.08, 0.2);  // not unit on purpose
  scene.poses[0].rotation = Eigen::Quaterniond(1.0, 0.03, 0.02, -0.05);
  const Eigen::VectorXd x = vector_of(scene.poses);
  for (const auto& w : {std::array<double, 3>{1, 0, 0}, std::array<double, 3>{0, 1, 0},
                        std::array<double, 3>{0, 0, 1}, std::array<double, 3>{1, 2, 0.5}}) {
    const FeasibilityCost cost(given, 0.0, 0.01, weights(w[0], w[1], w[2]));
    PoseGradient g;
    const double e = cost.evaluate(scene.poses, &g).total;
    EXPECT_GT(e, 0.0) << w[0] << " " << w[1] << " " << w[2];
    Eigen::VectorXd analytic(14);
    for (int i = 0; i < 2; ++i) {
      analytic.segment<3>(7 * i) = g.translation[i];
      analytic.segment<4>(7 * i + 3) = g.rotation[i];
    }
    EXPECT_GT(analytic.norm(), 0.0);
    testing::FiniteDifferenceOptions fd;
    fd.step = 1e-6;
    fd.relative_tolerance = 1e-4;
    fd.absolute_tolerance = 1e-6;
    const auto report = testing::CheckGradient(
        [&](const Eigen::VectorXd& v) { return cost.evaluate(poses_of(v), nullptr).total; }, x, analytic, fd);
    EXPECT_TRUE(report.ok) << "weights " << w[0] << " " << w[1] << " " << w[2] << "\n" << report.log;
  }
}

// The demo's scenes with the feasibility terms and the settling: the can
// ends up in the bowl, the result is feasible, and the metric chose it -
// no feasible settled result is closer to the reference, and the oracle was
// not asked.
TEST(FeasibleImitation, PutsTheCanIntoTheBowlFeasiblyByTheMetric) {
  const Scene reference = bundled_pair("bowl", "can", {0.01, 0, 0.006});
  const Scene test = bundled_pair("bowl", "can", {0.16, 0.02, 0});
  const ImitationSummary s = imitate(bundled_model(), reference, test);
  EXPECT_TRUE(s.feasibility_checked);
  EXPECT_TRUE(s.feasibility.feasible) << s.FullReport() << s.feasibility.FullReport();
  EXPECT_FALSE(s.oracle_assisted);
  const RelationSummary r = judge_relation(s.result);
  EXPECT_TRUE(relation_matches(Relation::kInside, 0, r)) << s.FullReport() << r.BriefReport();
  EXPECT_TRUE(s.relations_reported);
  EXPECT_TRUE(s.roles_kept);
  EXPECT_EQ(s.reference_relation.relation, Relation::kInside);
  ASSERT_FALSE(s.settled.empty());
  double closest_feasible = std::numeric_limits<double>::infinity();
  const SettledCandidate* kept = nullptr;
  for (const SettledCandidate& c : s.settled) {
    if (c.feasible) closest_feasible = std::min(closest_feasible, c.distance);
    if (c.name == s.chosen) kept = &c;
  }
  ASSERT_NE(kept, nullptr) << s.FullReport();
  EXPECT_DOUBLE_EQ(kept->distance, closest_feasible) << s.FullReport();
  EXPECT_NEAR(s.final_distance, metric_distance(bundled_model(), reference, s.result), 1e-6);
  // On by default; off, nothing is checked.
  EXPECT_TRUE(ImitationOptions().settling.enabled);
  EXPECT_FALSE(ImitationOptions().selection.relation_check);
  ImitationOptions off;
  off.settling.enabled = false;
  off.ranking.feasibility_terms = false;
  const ImitationSummary plain = imitate(bundled_model(), reference, test, off);
  EXPECT_FALSE(plain.feasibility_checked);
  EXPECT_TRUE(plain.settled.empty());
}

// A relation the test objects cannot show: "inside" with a closed box for
// a container. With the oracle opted in, no settled result shows it, so the
// selection falls back to the closest feasible one that shows another
// relation, or to the metric's best as it is.
TEST(FeasibleImitation, TheOracleOptInFallsBackWhenTheRelationIsOutOfReach) {
  const Scene reference = bundled_pair("bowl", "can", {0.01, 0, 0.006});
  ASSERT_EQ(judge_relation(reference).relation, Relation::kInside);
  const Scene test = bundled_pair("box", "can", {0.2, 0.02, 0});
  ImitationOptions o;
  o.selection.relation_check = true;
  ASSERT_TRUE(o.selection.fallback_to_feasible);
  const ImitationSummary s = imitate(bundled_model(), reference, test, o);
  EXPECT_TRUE(s.oracle_assisted);
  EXPECT_NE(s.selection.find("the relation given up"), std::string::npos) << s.selection;
  EXPECT_TRUE(s.feasibility.feasible) << s.selection << "\n" << s.feasibility.FullReport();
  EXPECT_NE(judge_relation(s.result).relation, Relation::kInside);
  o.selection.fallback_to_feasible = false;
  const ImitationSummary best = imitate(bundled_model(), reference, test, o);
  EXPECT_NE(best.selection.find("as it is"), std::string::npos) << best.selection;
  EXPECT_EQ(best.selection.find("the relation given up"), std::string::npos) << best.selection;
}

TEST(FeasibleImitation, BadOptionsAreRefused) {
  ImitationOptions o;
  std::string why;
  o.ranking.penetration_weight = -1;
  EXPECT_FALSE(o.IsValid(&why));
  o = ImitationOptions();
  o.settling.count = 0;
  EXPECT_FALSE(o.IsValid(&why));
  o = ImitationOptions();
  o.settling.per_family = -1;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("per_family"), std::string::npos) << why;
  o = ImitationOptions();
  o.settling.check.max_displacement = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("settling.check: max_displacement"), std::string::npos) << why;
}

}  // namespace
}  // namespace spatialrel
