// Placements that stand (src/imitation/overhang.hpp; docs/method.md §11):
// the overhang that holds read from two clouds, a corner placement at it
// that the physics keeps, and leans on a low base at a tilt that holds.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "imitation/box_scenes.hpp"
#include "imitation/bundled_scenes.hpp"
#include "imitation/candidates.hpp"
#include "imitation/overhang.hpp"
#include "relation/hull2d.hpp"
#include "spatialrel/feasibility.hpp"
#include "spatialrel/imitation.hpp"
#include "spatialrel/relation.hpp"

namespace spatialrel {
namespace {

using imitation::CandidateGenerator;
using imitation::Overhang;
using imitation::Placement;
using testing::box_surface;
using testing::scene_from_world;

constexpr double kCell = 0.0025;

// A closed cylinder's surface about the vertical through (x, y), from the
// table up to `height`, sampled about every `step`.
Eigen::Matrix3Xf cylinder(double x, double y, double radius, double height, double step) {
  std::vector<Eigen::Vector3f> p;
  const int around = static_cast<int>(std::ceil(2 * M_PI * radius / step));
  for (int k = 0; k < around; ++k) {
    const double a = 2 * M_PI * k / around;
    for (double z = 0; z <= height + 1e-9; z += step)
      p.emplace_back(x + radius * std::cos(a), y + radius * std::sin(a), z);
  }
  for (double r = step; r < radius - 1e-9; r += step) {
    const int n = static_cast<int>(std::ceil(2 * M_PI * r / step));
    for (int k = 0; k < n; ++k) {
      const double a = 2 * M_PI * k / n;
      for (double z : {0.0, height}) p.emplace_back(x + r * std::cos(a), y + r * std::sin(a), z);
    }
  }
  p.emplace_back(x, y, 0);
  p.emplace_back(x, y, height);
  Eigen::Matrix3Xf out(3, static_cast<Eigen::Index>(p.size()));
  for (std::size_t k = 0; k < p.size(); ++k) out.col(static_cast<Eigen::Index>(k)) = p[k];
  return out;
}

Scene with(const Scene& s, const std::array<Pose, 2>& poses) {
  Scene out = s;
  out.poses = poses;
  return out;
}

// A ray into a square shrunk by its margin stops at the shrunk edge; a
// start outside it, or a degenerate hull, gives no reach.
TEST(Overhang, AReachIsARayCastIntoTheShrunkHull) {
  const std::vector<Eigen::Vector2d> square = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const Eigen::Vector2d centre(0.5, 0.5);
  EXPECT_NEAR(imitation::reach_inside(square, centre, {1, 0}, 0.1), 0.4, 1e-12);
  EXPECT_NEAR(imitation::reach_inside(square, centre, Eigen::Vector2d(1, 1).normalized(), 0.1), 0.4 * std::sqrt(2.0),
              1e-12);
  EXPECT_LT(imitation::reach_inside(square, {0.95, 0.5}, {1, 0}, 0.1), 0.0);
  EXPECT_EQ(imitation::reach_inside(square, {0.5, 0.95}, {1, 0}, 0.1), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(imitation::reach_inside({{0, 0}, {1, 0}}, centre, {1, 0}, 0.1), -std::numeric_limits<double>::infinity());
}

// Box on box: a 20 x 12 x 10 cm base, an 8 x 6 x 4 cm mover, a 5 mm margin.
// Over the +x edge the overhang holds until the mover's centroid is 5 mm
// inside the top's edge: it then overhangs by its half length less the
// margin, 3.5 cm; level with the edge it does not overhang. Over the corner
// (towards the top box's corner) the centroid stops 5 mm inside the nearer
// shrunk edge.
TEST(Overhang, BoxOnBoxHoldsUntilTheCentroidReachesTheShrunkTop) {
  const float step = 0.005f;
  const Eigen::Matrix3Xf base = box_surface({0, 0, 0}, {0.2f, 0.12f, 0.1f}, step);
  const Eigen::Matrix3Xf mover = box_surface({0.3f, 0, 0}, {0.38f, 0.06f, 0.04f}, step);
  const double margin = 0.005;
  const Overhang edge = imitation::edge_overhang(base, mover, 1, 0, 0.005, margin);
  EXPECT_NEAR(edge.centre.x(), 0.1, 1e-6);
  EXPECT_NEAR(edge.centre.y(), 0.06, 1e-6);
  EXPECT_NEAR(edge.direction.x(), 1.0, 1e-12);
  EXPECT_NEAR(edge.holds, 0.1 - margin, 1e-6);
  EXPECT_NEAR(edge.flush, 0.1 - 0.04, 1e-6);
  EXPECT_NEAR(edge.overhang_at(edge.holds), 0.04 - margin, 1e-6);
  EXPECT_NEAR(edge.offset(0.5), 0.06 + 0.5 * (0.04 - margin), 1e-6);
  EXPECT_NEAR(edge.offset(0.0), edge.flush, 1e-12);

  const Overhang corner = imitation::edge_overhang(base, mover, 1, 1, 0.005, margin);
  const Eigen::Vector2d d = Eigen::Vector2d(0.1, 0.06).normalized();
  EXPECT_NEAR(corner.direction.x(), d.x(), 1e-6);
  EXPECT_NEAR(corner.direction.y(), d.y(), 1e-6);
  // The shrunk top is [0.005, 0.195] x [0.005, 0.115]: from (0.1, 0.06) the
  // ray leaves through y = 0.115 (0.055 / d_y < 0.095 / d_x).
  EXPECT_NEAR(corner.holds, std::min(0.095 / d.x(), 0.055 / d.y()), 1e-6);
  const Eigen::Vector2d at = corner.centre + corner.holds * corner.direction;
  const std::vector<Eigen::Vector2d> top = {{0, 0}, {0.2, 0}, {0.2, 0.12}, {0, 0.12}};
  EXPECT_NEAR(relation::signed_distance_to_hull(top, at), margin, 1e-6);
}

// A 6 cm cube over the corner of a round 12 cm wide, 6 cm high base at the
// larger default share: its centroid stays over the disc while its corner
// reaches past the rim, and the physics keeps it there (feasible as
// placed, no drop), the oracle reading on_top_corner. A placement at the
// corner of the base's bounding box by a fixed share of the mover's half
// width (the cube's centre 40 % of it inside both edges) would leave its
// centroid off the disc.
TEST(Overhang, ACornerPlacementAtTheOverhangThatHoldsStands) {
  const double radius = 0.06;
  const Scene test = scene_from_world(cylinder(0, 0, radius, 0.06, 0.004),
                                      box_surface({0.15f, 0, 0}, {0.21f, 0.06f, 0.06f}, 0.004f));
  const CandidateGenerator g(test, 0.0, kCell, {}, {});
  Placement corner;
  corner.kind = Placement::Kind::kOverEdge;
  corner.u = 1, corner.v = 1;
  corner.share = 0.8;
  const Scene s = with(test, g.realize(corner)->poses);
  const Eigen::Matrix3Xf pm = s.world_points(1);
  const Eigen::Vector2d centroid = pm.topRows<2>().rowwise().mean().cast<double>();
  EXPECT_LT(centroid.norm(), radius - 2 * kCell + 1e-3);
  double reach = 0;
  for (Eigen::Index i = 0; i < pm.cols(); ++i) reach = std::max(reach, pm.col(i).head<2>().cast<double>().norm());
  EXPECT_GT(reach, radius + 0.01);  // overhangs
  EXPECT_NEAR(s.lowest_z(1), 0.06, 2e-3);  // on the top
  const double fixed_share_centre = radius - 0.4 * 0.03;
  EXPECT_GT(std::sqrt(2.0) * fixed_share_centre, radius);

  const FeasibilitySummary f = assess_feasibility(s, imitation_check(test));
  EXPECT_TRUE(f.feasible) << f.FullReport();
  const RelationSummary r = judge_relation(s);
  EXPECT_EQ(r.relation, Relation::kOnTopCorner) << r.FullReport();
  EXPECT_EQ(r.base, 0);
}

// A 3 x 3 x 12 cm stick and a 10 x 10 x 5 cm box: leaning at 20 degrees the
// stick's centroid would lie beyond the box's top edge and tip it over onto
// the box; the lean is made at the least tilt at which the edge holds it
// above its centroid, and stands in the physics, the oracle reading
// inclined on the box.
TEST(Overhang, ALeanOnALowBaseIsMadeAtATiltThatHoldsAndStands) {
  const Scene test = scene_from_world(box_surface({0, 0, 0}, {0.1f, 0.1f, 0.05f}, 0.004f),
                                      box_surface({0.2f, 0.035f, 0}, {0.23f, 0.065f, 0.12f}, 0.004f));
  const CandidateGenerator g(test, 0.0, kCell, {}, {});
  const double least = imitation::least_lean_tilt_deg(0.05, 0.12, 0.06, 0.15);
  EXPECT_NEAR(least, std::acos(0.05 / (0.06 + 0.15 * 0.12)) * 180 / M_PI, 1e-9);
  EXPECT_GT(least, 20.0);
  Placement lean;
  lean.kind = Placement::Kind::kLean;
  lean.direction = 0;
  lean.tilt_deg = 20;
  const std::optional<imitation::Candidate> c = g.realize(lean);
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->placement.tilt_deg, least, 0.5);
  const Scene s = with(test, c->poses);
  const FeasibilitySummary f = assess_feasibility(s, imitation_check(test));
  EXPECT_TRUE(f.feasible) << f.FullReport();
  const RelationSummary r = judge_relation(s);
  EXPECT_EQ(r.relation, Relation::kInclined) << r.FullReport();
  EXPECT_EQ(r.base, 0);
}

// The imitator with a reference of the stick leaning on a 15 cm box and the
// 5 cm box and the stick side by side: leans on the low box are made (no
// rule of the generator's refuses the base as too low), settled, and one
// stands, the oracle reading it as the stick inclined on the box.
TEST(Overhang, TheImitatorTriesAndKeepsALeanOnALowBase) {
  const Eigen::Matrix3Xf stick = box_surface({0.2f, 0.035f, 0}, {0.23f, 0.065f, 0.12f}, 0.004f);
  const Scene tall = scene_from_world(box_surface({0, 0, 0}, {0.1f, 0.1f, 0.15f}, 0.004f), stick);
  Placement lean;
  lean.kind = Placement::Kind::kLean;
  lean.tilt_deg = 30;
  const Scene reference = with(tall, CandidateGenerator(tall, 0.0, kCell, {}, {}).realize(lean)->poses);
  const RelationSummary wanted = judge_relation(reference);
  ASSERT_EQ(wanted.relation, Relation::kInclined) << wanted.FullReport();
  ASSERT_EQ(wanted.base, 0);
  const Scene test = scene_from_world(box_surface({0, 0, 0}, {0.1f, 0.1f, 0.05f}, 0.004f), stick);
  ASSERT_FALSE(role_obstacle(test, Relation::kInclined, 0).empty());  // the generator's rule: too low

  ImitationOptions o;
  o.execution.threads = 2;
  const ImitationSummary summary = imitate(testing::bundled_model(), reference, test, o);
  for (const FilterReport& f : summary.filters) EXPECT_NE(f.name, "room to lean on");
  int leans = 0, standing = 0;
  for (const SettledCandidate& c : summary.settled) {
    if (c.name.find("1 leaning") != 0 || c.name.find(" on 0") == std::string::npos) continue;
    ++leans;
    if (!c.feasible) continue;
    const RelationSummary r = judge_relation(with(test, c.poses));
    standing += relation_matches(Relation::kInclined, 0, r);
  }
  EXPECT_GT(leans, 0) << summary.FullReport();
  EXPECT_GT(standing, 0) << summary.FullReport();
  EXPECT_TRUE(summary.feasibility.feasible) << summary.FullReport();
}

}  // namespace
}  // namespace spatialrel
