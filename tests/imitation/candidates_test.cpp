// The imitator's candidate placements (src/imitation/candidates.hpp): what
// each kind of placement builds, that the first round covers the relations,
// the freedoms, and the seed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <tuple>

#include <Eigen/Geometry>

#include "imitation/box_scenes.hpp"
#include "imitation/bundled_scenes.hpp"
#include "imitation/candidates.hpp"
#include "spatialrel/relation.hpp"
#include "spatialrel/synth.hpp"

namespace spatialrel {
namespace {

using imitation::Candidate;
using imitation::CandidateGenerator;
using imitation::Placement;
using testing::bundled_pair;
using testing::kBaseHi;
using testing::box_surface;
using testing::scene_from_world;
using testing::side_by_side;

constexpr double kCell = 0.0025;

// The default filters, which lean on any base (the generator's rule that
// the box scenes' bases are too low to lean on, lean_on_needs_room, is off
// by default and tested alone); `resting` as supports.hpp's resting_object
// gives it (kAnySupport: any).
imitation::PlacementFilters lean_anywhere(const Scene& test, int resting = imitation::kAnySupport) {
  ImitationOptions::Filters f;
  EXPECT_FALSE(f.lean_on_needs_room);
  EXPECT_FALSE(f.lean_in_needs_room);
  return imitation::PlacementFilters(test, f, resting);
}

Scene with(const Scene& s, const std::array<Pose, 2>& poses) {
  Scene out = s;
  out.poses = poses;
  return out;
}

Eigen::Vector3f lo(const Scene& s, int i) { return s.world_points(i).rowwise().minCoeff(); }
Eigen::Vector3f hi(const Scene& s, int i) { return s.world_points(i).rowwise().maxCoeff(); }

// Object i's up axis (its frame's z) in the world.
Eigen::Vector3d up(const Scene& s, int i) { return s.poses[i].rotation_matrix().col(2); }

TEST(Candidates, EachKindOfPlacementBuildsWhatItSays) {
  const Scene test = side_by_side();
  const CandidateGenerator g(test, 0.0, kCell, {}, {}, lean_anywhere(test));

  Placement over;
  over.kind = Placement::Kind::kOver;
  over.mover = 1;
  const Scene on = with(test, g.realize(over)->poses);
  EXPECT_NEAR(lo(on, 1).z(), kBaseHi.z(), 1e-5);  // on the base's top
  EXPECT_NEAR(lo(on, 0).z(), 0.0, 1e-6);
  EXPECT_EQ(judge_relation(on).relation, Relation::kOnTop);

  // 10 cm beside the base along -y: the gap between the bounding boxes.
  Placement beside;
  beside.kind = Placement::Kind::kBeside;
  beside.direction = -M_PI / 2;
  beside.distance = 0.10;
  const Scene front = with(test, g.realize(beside)->poses);
  EXPECT_NEAR(lo(front, 0).y() - hi(front, 1).y(), 0.10, 1e-5);
  EXPECT_NEAR(lo(front, 1).z(), 0.0, 1e-6);

  // Upside down and turned by 45 degrees about the vertical.
  Placement flipped = over;
  flipped.up = 1;
  flipped.yaw = 1;  // of 8
  const Scene f = with(test, g.realize(flipped)->poses);
  EXPECT_NEAR(up(f, 1).z(), -1.0, 1e-9);
  const Eigen::Vector3d x = f.poses[1].rotation_matrix().col(0);
  EXPECT_NEAR(std::atan2(x.y(), x.x()), M_PI / 4, 1e-9);  // a turn about x keeps x; then 45 about z
  EXPECT_NEAR(lo(f, 1).z(), kBaseHi.z(), 1e-5);

  // On its side: the up axis horizontal.
  Placement side = over;
  side.up = 4;
  EXPECT_NEAR(up(with(test, g.realize(side)->poses), 1).z(), 0.0, 1e-9);

  // Leaning 20 degrees on the base from +x: tilted towards it, in contact.
  Placement lean;
  lean.kind = Placement::Kind::kLean;
  lean.direction = 0;
  lean.tilt_deg = 20;
  const Scene l = with(test, g.realize(lean)->poses);
  EXPECT_NEAR(std::acos(up(l, 1).z()) * 180 / M_PI, 20.0, 1e-6);
  EXPECT_LT(up(l, 1).x(), 0.0);  // the top towards the base at -x
  EXPECT_NEAR(lo(l, 1).z(), 0.0, 1e-5);
  EXPECT_LT(lo(l, 1).x() - hi(l, 0).x(), 0.005);

  // Over the base's corner at half the overhang that holds: the 8 cm cube's
  // centroid may go to 2 cells (5 mm) inside the square top's corner, i.e.
  // overhang by 4 - 0.5 cm on each side; half of that is 1.75 cm. It
  // overhangs on two sides, the oracle's on_top_corner; over the +x edge
  // only on one.
  Placement corner;
  corner.kind = Placement::Kind::kOverEdge;
  corner.u = 1, corner.v = 1;
  corner.share = 0.5;
  const Scene c = with(test, g.realize(corner)->poses);
  EXPECT_NEAR(lo(c, 1).z(), kBaseHi.z(), 1e-5);
  EXPECT_NEAR(hi(c, 1).x() - kBaseHi.x(), 0.5 * (0.04 - 2 * kCell), 1e-4);
  EXPECT_NEAR(hi(c, 1).y() - kBaseHi.y(), 0.5 * (0.04 - 2 * kCell), 1e-4);
  EXPECT_EQ(judge_relation(c).relation, Relation::kOnTopCorner);
  Placement edge = corner;
  edge.v = 0;
  const Scene e = with(test, g.realize(edge)->poses);
  EXPECT_NEAR(hi(e, 1).x() - kBaseHi.x(), 0.5 * (0.04 - 2 * kCell), 1e-4);
  EXPECT_NEAR((lo(e, 1) + hi(e, 1)).y() / 2, (lo(e, 0) + hi(e, 0)).y() / 2, 1e-4);
  // Over the base anywhere on the grid of its room: wholly over the top.
  Placement off = over;
  off.u = -1, off.v = 1;
  const Scene o = with(test, g.realize(off)->poses);
  EXPECT_NEAR(lo(o, 1).x(), lo(o, 0).x(), 1e-4);
  EXPECT_NEAR(hi(o, 1).y(), hi(o, 0).y(), 1e-4);
  EXPECT_EQ(judge_relation(o).relation, Relation::kOnTop);

  EXPECT_EQ(over.name(8), "1 over 0");
  EXPECT_EQ(corner.name(8), "1 over 0's corner (1, 1), 50 % of the overhang that holds");
  EXPECT_EQ(flipped.name(8), "1 over 0, upside down, yaw 45");
  EXPECT_EQ(beside.name(8), "1 beside 0 at -90 deg, 10.0 cm");
}

// The reference's supports (supports.hpp) decide the kinds of placement:
// object 1 resting on object 0 - only object 1 over object 0; both on the
// table - only beside or leaning, in either role; not asked - all of them.
TEST(Candidates, TheFirstRoundKeepsTheReferencesSupports) {
  const Scene test = bundled_pair("bowl", "can", {0.16, 0.02, 0});
  using Kind = Placement::Kind;
  auto over = [](Kind k) { return k == Kind::kOver || k == Kind::kOverEdge || k == Kind::kLeanIn; };
  for (int resting : {1, 0, -1, imitation::kAnySupport}) {
    SCOPED_TRACE(resting);
    const CandidateGenerator g(test, 0.0, kCell, {}, {}, lean_anywhere(test, resting));
    const std::vector<Candidate> first = g.first_round(3);
    ASSERT_GT(first.size(), 5u);
    EXPECT_EQ(first.front().placement.kind, Kind::kGiven);  // the test scene as given, always
    std::set<int> movers_over, movers_beside;
    for (const Candidate& c : first) {
      const Placement& p = c.placement;
      if (p.kind == Kind::kGiven) continue;
      (over(p.kind) ? movers_over : movers_beside).insert(p.mover);
      // The second round stays within the kinds too.
      for (const Candidate& a : g.around(p)) {
        EXPECT_EQ(over(a.placement.kind), over(p.kind));
        if (resting >= 0) {
          EXPECT_EQ(a.placement.mover, resting);
        }
      }
    }
    if (resting >= 0) {
      EXPECT_EQ(movers_over, std::set<int>{resting});
      EXPECT_TRUE(movers_beside.empty());
    } else if (resting == -1) {
      EXPECT_TRUE(movers_over.empty());
      EXPECT_EQ(movers_beside, (std::set<int>{0, 1}));
    } else {
      EXPECT_EQ(movers_over, (std::set<int>{0, 1}));
      EXPECT_EQ(movers_beside, (std::set<int>{0, 1}));
    }
  }
}

TEST(Candidates, LeaningInsideTiltsTheMoverInTheCavityAgainstTheWall) {
  const Scene test = bundled_pair("bowl", "can", {0.16, 0.02, 0});
  const CandidateGenerator g(test, 0.0, kCell, {}, {}, lean_anywhere(test));
  Placement in;
  in.kind = Placement::Kind::kLeanIn;
  in.tilt_deg = 35;
  in.direction = M_PI / 2;  // towards +y
  const Scene s = with(test, g.realize(in)->poses);
  EXPECT_NEAR(std::acos(up(s, 1).z()) * 180 / M_PI, 35.0, 1e-6);
  EXPECT_GT(up(s, 1).y(), 0.0);
  // Slid from the centre towards +y, below the rim.
  const double bowl_y = (lo(s, 0).y() + hi(s, 0).y()) / 2;
  EXPECT_GT((lo(s, 1).y() + hi(s, 1).y()) / 2, bowl_y + 0.005);
  EXPECT_LT(lo(s, 1).z(), hi(s, 0).z() - 0.01);
  const RelationSummary r = judge_relation(s);
  EXPECT_EQ(r.relation, Relation::kInsideInclined) << r.reason;
  EXPECT_EQ(r.base, 0);
  EXPECT_FALSE(r.plausibility.interpenetrating) << r.reason;
  in.direction = 0;
  EXPECT_EQ(in.name(8), "1 leaning 35 deg in 0 towards 0 deg");
}

// The first round's placements of `kind` with object 1 - base moving.
int first_round_count(const Scene& test, const ImitationOptions::Filters& f, Placement::Kind kind, int base) {
  const CandidateGenerator g(test, 0.0, kCell, {}, {}, imitation::PlacementFilters(test, f, imitation::kAnySupport));
  int n = 0;
  for (const Candidate& c : g.first_round(1)) n += c.placement.kind == kind && c.placement.mover == 1 - base;
  return n;
}

// Leaning inside only where the mover goes into the base ("into the
// base"): none into a box, whose flat top would leave it tilted on an edge,
// whether or not the generator's rule (lean_in_needs_room) is on; into the
// bowl, yes, with the rule or without.
TEST(Candidates, LeanInsideOnlyWhereTheMoverGoesIntoTheBase) {
  auto lean_ins = [](const Scene& test, bool needs_room, int base) {
    ImitationOptions::Filters o;
    o.lean_in_needs_room = needs_room;
    return first_round_count(test, o, Placement::Kind::kLeanIn, base);
  };
  const Scene boxes = side_by_side();
  ASSERT_FALSE(role_obstacle(boxes, Relation::kInsideInclined, 0).empty());
  EXPECT_EQ(lean_ins(boxes, true, 0), 0);
  EXPECT_EQ(lean_ins(boxes, false, 0), 0);
  const Scene bowl_and_can = bundled_pair("bowl", "can", {0.16, 0.02, 0});
  ASSERT_TRUE(role_obstacle(bowl_and_can, Relation::kInsideInclined, 0).empty());
  EXPECT_GT(lean_ins(bowl_and_can, true, 0), 0);
  EXPECT_GT(lean_ins(bowl_and_can, false, 0), 0);
  EXPECT_EQ(lean_ins(bowl_and_can, false, 1), 0);  // the can has no cavity
}

// Leaning on only a base that can be leaned on (lean_on_needs_room): a lean
// of object 1 - b on object b is made exactly where role_obstacle finds
// nothing against inclined with base b; with the rule off, in every case.
TEST(Candidates, LeanOnOnlyABaseThatCanBeLeanedOn) {
  auto leans = [](const Scene& test, bool needs_room, int base) {
    ImitationOptions::Filters o;
    o.lean_on_needs_room = needs_room;
    return first_round_count(test, o, Placement::Kind::kLean, base);
  };
  int allowed = 0, refused = 0;
  // A 20 cm block and a 3 x 3 x 15 cm stick beside it: the stick may lean
  // on the block, not the block on the stick.
  const Scene block_and_stick = scene_from_world(box_surface({0, 0, 0}, {0.2f, 0.2f, 0.2f}, 0.005f),
                                                 box_surface({0.3f, 0, 0}, {0.33f, 0.03f, 0.15f}, 0.005f));
  for (const Scene& test : {side_by_side(), bundled_pair("bowl", "can", {0.16, 0.02, 0}), block_and_stick})
    for (int base = 0; base < 2; ++base) {
      const bool can = role_obstacle(test, Relation::kInclined, base).empty();
      (can ? allowed : refused) += 1;
      EXPECT_EQ(leans(test, true, base) > 0, can) << role_obstacle(test, Relation::kInclined, base);
      EXPECT_GT(leans(test, false, base), 0);
    }
  EXPECT_GT(allowed, 0);
  EXPECT_GT(refused, 0);
}

TEST(Candidates, FirstRoundCoversTheRelations) {
  // The bundled bowl and can side by side: the placements include ones the
  // oracle reads as each of the seven relations, in both roles where the
  // relation has a base - the metric only has to rank them.
  // Leaning on any base: the bowl is too low for the generator to lean on.
  const Scene test = bundled_pair("bowl", "can", {0.16, 0.02, 0});
  const CandidateGenerator g(test, 0.0, kCell, {}, {}, lean_anywhere(test));
  const std::vector<Candidate> first = g.first_round(1);
  EXPECT_EQ(first.front().placement.kind, Placement::Kind::kGiven);
  std::set<std::pair<Relation, int>> seen;
  for (const Candidate& c : first) {
    const RelationSummary r = judge_relation(with(test, c.poses));
    seen.insert({r.relation, r.base});
  }
  for (Relation r : {Relation::kInside, Relation::kInsideInclined, Relation::kOnTopCorner, Relation::kInclined})
    EXPECT_EQ(seen.count({r, 0}), 1u) << relation_name(r) << " in the bowl (base 0)";
  EXPECT_EQ(seen.count({Relation::kOnTop, 1}), 1u) << "the bowl on the can (base 1)";
  for (Relation r : {Relation::kTouching, Relation::kNextTo}) EXPECT_EQ(seen.count({r, -1}), 1u) << relation_name(r);
  // The given scene, 9 structured placements in each role (4 up states
  // over the other, its edge and corner at the largest share of the
  // overhang, one lean inside where the mover goes into the other, two
  // leans on it), 8 beside and 8 at random, less the few that coincide.
  EXPECT_GT(first.size(), 33u);
  EXPECT_LE(first.size(), 40u);
}

// Over pairs of the generator's catalogue that can show a relation in the
// roles asked (role_obstacle), the first round holds a placement the oracle
// reads as that relation and base for nearly every pair: what is left to
// the metric is the ranking.
TEST(Candidates, FirstRoundHoldsEachRelationForCataloguePairsThatCanShowIt) {
  const ObjectArranger arranger;
  const int n = arranger.num_objects();
  std::vector<std::pair<int, int>> pairs;
  for (int b = 0; b < n; ++b)
    for (int o = 0; o < n; ++o)
      if (b != o) pairs.emplace_back(b, o);
  std::mt19937 rng(7);
  std::shuffle(pairs.begin(), pairs.end(), rng);
  for (int r = 0; r < kNumRelations; ++r) {
    const Relation relation = static_cast<Relation>(r);
    const int base = relation_has_base(relation) ? 0 : -1;
    int tried = 0, held = 0;
    for (const auto& [b, o] : pairs) {
      if (tried == 10) break;
      Scene s;
      s.objects = {arranger.cloud(b), arranger.cloud(o)};
      s.poses[0].translation = {0, 0, -s.objects[0].points.row(2).minCoeff()};
      s.poses[1].translation = {0.4, 0, -s.objects[1].points.row(2).minCoeff()};
      if (!role_obstacle(s, relation, base).empty()) continue;
      ++tried;
      const CandidateGenerator g(s, 0.0, kCell * s.extent() / 0.3, {}, {}, lean_anywhere(s));
      for (const Candidate& c : g.first_round(1))
        if (relation_matches(relation, base, judge_relation(with(s, c.poses)))) {
          ++held;
          break;
        }
    }
    EXPECT_EQ(tried, 10) << relation_name(relation);
    EXPECT_GE(held, 8) << relation_name(relation);
  }
}

// Relations no class names (upside down on, turned by 45 degrees on, 10 cm
// in front of, on its side on) are within the search: a first-round
// placement or one of its variations matches each within the pose
// tolerances (compare_relative_poses), so the metric can find them.
TEST(Candidates, RelationsNoClassNamesAreWithinReach) {
  const Scene test = side_by_side();  // a 20 x 20 x 10 cm box and an 8 x 8 x 8 cm box
  const Eigen::Vector3d on_top(0.1, 0.1, kBaseHi.z() + 0.04);
  auto reference = [&](const Eigen::Vector3d& at, const Eigen::Quaterniond& turn) {
    Scene s = test;
    s.poses[1].translation = at;
    s.poses[1].rotation = turn;
    return s;
  };
  RelativePoseTolerances no_yaw;
  no_yaw.yaw_deg = 180;
  RelativePoseTolerances yaw;
  yaw.yaw_period_deg = 90;  // a cube
  const Eigen::Quaterniond none = Eigen::Quaterniond::Identity();
  const std::vector<std::tuple<std::string, Scene, RelativePoseTolerances>> relations = {
      {"upside down on", reference(on_top, Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))), no_yaw},
      {"turned 45 deg on", reference(on_top, Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitZ()))), yaw},
      {"10 cm in front of", reference({0.1, -0.14, 0.04}, none), no_yaw},
      {"on its side on", reference(on_top, Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()))), no_yaw},
  };
  const CandidateGenerator g(test, 0.0, kCell, {}, {}, lean_anywhere(test));
  std::vector<Candidate> all = g.first_round(1);
  const std::size_t first = all.size();
  for (std::size_t k = 1; k < first; ++k)
    for (const Candidate& c : g.around(all[k].placement)) all.push_back(c);
  for (const auto& [name, ref, tolerances] : relations) {
    bool found = false;
    for (const Candidate& c : all) found = found || compare_relative_poses(ref, with(test, c.poses), tolerances).matches;
    EXPECT_TRUE(found) << name;
  }
}

// The generator over `test` whose second round varies `factors`.
CandidateGenerator varying(const Scene& test, ImitationOptions::Candidates::Factors factors) {
  ImitationOptions::Candidates options;
  options.local_factors = factors;
  return CandidateGenerator(test, 0.0, kCell, options, {}, lean_anywhere(test));
}

TEST(Candidates, TheSecondRoundVariesOneFactorAtATime) {
  const Scene test = side_by_side();
  const CandidateGenerator g = varying(test, ImitationOptions::Candidates::Factors::kAll);
  Placement p;
  p.kind = Placement::Kind::kBeside;
  p.distance = 0.05;
  const std::vector<Candidate> around = g.around(p);
  int yaws = 0, ups = 0, directions = 0, distances = 0, swapped = 0;
  for (const Candidate& c : around) {
    const Placement& q = c.placement;
    const int changed = (q.yaw != p.yaw) + (q.up != p.up) + (q.direction != p.direction) +
                        (q.distance != p.distance) + (q.mover != p.mover);
    EXPECT_EQ(changed, 1) << q.name(8);
    yaws += q.yaw != p.yaw;
    ups += q.up != p.up;
    directions += q.direction != p.direction;
    distances += q.distance != p.distance;
    swapped += q.mover != p.mover;
  }
  // A box has no rotational symmetry that would merge yaws of 45 degrees.
  EXPECT_EQ(yaws, 7);
  EXPECT_EQ(ups, 5);
  EXPECT_EQ(directions, 7);
  EXPECT_EQ(distances, 4);
  EXPECT_EQ(swapped, 1);
}

TEST(Candidates, TheFirstRoundLeansAtItsOwnTilts) {
  const Scene test = side_by_side();
  ImitationOptions::Candidates options;
  options.random = 0;
  options.first_lean_deg = {35.0, 50.0};
  const CandidateGenerator g(test, 0.0, kCell, options, {}, lean_anywhere(test));
  std::set<double> tilts;
  int leans = 0;
  for (const Candidate& c : g.first_round(1)) {
    if (c.placement.kind != Placement::Kind::kLean) continue;
    ++leans;
    const Placement& p = c.placement;
    tilts.insert(p.tilt_deg);
    // The second round still tries every tilt of lean_deg, each raised to
    // the least that holds (lean_tilt_deg: a box on its side, 20 cm high,
    // leans on the 8 cm cube only steeply).
    std::set<double> around{p.tilt_deg}, wanted{p.tilt_deg};
    for (double t : options.lean_deg) wanted.insert(g.lean_tilt_deg(p.mover, p.up, t));
    for (const Candidate& d : g.around(p))
      if (d.placement.kind == Placement::Kind::kLean && d.placement.up == p.up) around.insert(d.placement.tilt_deg);
    EXPECT_EQ(around, wanted) << p.name(8);
  }
  // Both bases hold either mover above its centroid at any tilt.
  EXPECT_EQ(tilts, std::set<double>({35.0, 50.0}));
  EXPECT_GT(g.lean_tilt_deg(0, 4, 20.0), 50.0);  // the box on its side on the cube
  EXPECT_EQ(leans, 2 * 2 * 2);  // both roles, two directions, two tilts
}

TEST(Candidates, APoseOnlySecondRoundVariesTheTurnTiltAndGap) {
  const Scene test = side_by_side();
  const CandidateGenerator g = varying(test, ImitationOptions::Candidates::Factors::kPose);
  Placement beside;
  beside.kind = Placement::Kind::kBeside;
  beside.distance = 0.05;
  Placement over;
  over.kind = Placement::Kind::kOver;
  Placement lean;
  lean.kind = Placement::Kind::kLean;
  lean.tilt_deg = 35;
  Placement corner;
  corner.kind = Placement::Kind::kOverEdge;
  corner.u = corner.v = 1;
  for (const Placement& p : {beside, over, lean, corner}) {
    int yaws = 0, ups = 0, tilts = 0, distances = 0;
    for (const Candidate& c : g.around(p)) {
      const Placement& q = c.placement;
      // Neither the roles, nor the direction, nor the place on the base.
      EXPECT_EQ(q.mover, p.mover) << q.name(8);
      EXPECT_EQ(q.direction, p.direction) << q.name(8);
      EXPECT_EQ(q.u, p.u) << q.name(8);
      EXPECT_EQ(q.v, p.v) << q.name(8);
      EXPECT_EQ(q.share, p.share) << q.name(8);
      const int changed = (q.yaw != p.yaw) + (q.up != p.up) + (q.tilt_deg != p.tilt_deg) + (q.distance != p.distance);
      EXPECT_EQ(changed, 1) << q.name(8);
      yaws += q.yaw != p.yaw;
      ups += q.up != p.up;
      tilts += q.tilt_deg != p.tilt_deg;
      distances += q.distance != p.distance;
    }
    EXPECT_EQ(yaws, 7) << p.name(8);
    EXPECT_EQ(ups, 5) << p.name(8);
    EXPECT_EQ(distances, p.kind == Placement::Kind::kBeside ? 4 : 0) << p.name(8);
    EXPECT_EQ(tilts, p.kind == Placement::Kind::kLean ? 3 : p.kind == Placement::Kind::kOver ? 1 : 0) << p.name(8);
  }
  // Each pose-only round is a subset of the full one.
  const CandidateGenerator full = varying(test, ImitationOptions::Candidates::Factors::kAll);
  EXPECT_LT(g.around(beside).size(), full.around(beside).size());
  EXPECT_LT(g.around(over).size(), full.around(over).size());
}

TEST(Candidates, AFamilyIsThePlacementButForTheTurnAndTheDirection) {
  Placement corner;
  corner.kind = Placement::Kind::kOverEdge;
  corner.u = corner.v = 1;
  Placement turned = corner;
  turned.up = 1;
  turned.yaw = 3;
  EXPECT_EQ(corner.family(), turned.family());
  EXPECT_NE(corner.name(8), turned.name(8));
  Placement edge = corner;
  edge.v = 0;  // another support: an edge, not the corner
  EXPECT_NE(corner.family(), edge.family());
  Placement centred;
  centred.kind = Placement::Kind::kOver;
  EXPECT_NE(corner.family(), centred.family());
  Placement swapped = corner;
  swapped.mover = 0;
  EXPECT_NE(corner.family(), swapped.family());

  Placement lean_in;
  lean_in.kind = Placement::Kind::kLeanIn;
  lean_in.tilt_deg = 20;
  Placement steeper = lean_in;
  steeper.tilt_deg = 65;
  steeper.direction = M_PI / 2;
  EXPECT_EQ(lean_in.family(), steeper.family());
  Placement lean_on = lean_in;
  lean_on.kind = Placement::Kind::kLean;
  EXPECT_NE(lean_in.family(), lean_on.family());

  Placement near;
  near.kind = Placement::Kind::kBeside;
  near.distance = 0.02;
  Placement near_other_way = near;
  near_other_way.direction = M_PI;
  Placement far = near;
  far.distance = 0.10;
  EXPECT_EQ(near.family(), near_other_way.family());
  EXPECT_NE(near.family(), far.family());
}

TEST(Candidates, RespectTheFreedoms) {
  const Scene test = side_by_side();
  std::array<ObjectFreedom, 2> freedom;
  freedom[0] = {false, ObjectFreedom::Rotation::kFixed};
  freedom[1].rotation = ObjectFreedom::Rotation::kYawOnly;
  const CandidateGenerator g(test, 0.0, kCell, {}, freedom, lean_anywhere(test));
  std::vector<Candidate> all = g.first_round(3);
  for (const Candidate& c : g.around(all.back().placement)) all.push_back(c);
  ASSERT_GT(all.size(), 5u);
  for (const Candidate& c : all) {
    EXPECT_EQ(c.poses[0].translation, test.poses[0].translation) << c.placement.name(8);
    EXPECT_EQ(c.poses[0].rotation.coeffs(), test.poses[0].rotation.coeffs()) << c.placement.name(8);
    EXPECT_NEAR(with(test, c.poses).poses[1].rotation_matrix()(2, 2), 1.0, 1e-9) << c.placement.name(8);
  }
}

TEST(Candidates, TheSeedDrawsTheRandomPlacements) {
  const Scene test = side_by_side();
  ImitationOptions::Candidates o;
  const CandidateGenerator g(test, 0.0, kCell, o, {}, lean_anywhere(test));
  const std::vector<Candidate> a = g.first_round(1), b = g.first_round(1), c = g.first_round(2);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) EXPECT_EQ(a[k].poses[1].translation, b[k].poses[1].translation);
  bool differs = a.size() != c.size();
  for (std::size_t k = 0; k < std::min(a.size(), c.size()) && !differs; ++k)
    differs = a[k].poses[1].translation != c[k].poses[1].translation;
  EXPECT_TRUE(differs);
  o.random = 0;
  o.enabled = true;
  const std::size_t structured = CandidateGenerator(test, 0.0, kCell, o, {}, lean_anywhere(test)).first_round(1).size();
  EXPECT_LT(structured, a.size());
  o.enabled = false;
  EXPECT_EQ(CandidateGenerator(test, 0.0, kCell, o, {}, lean_anywhere(test)).first_round(1).size(), 1u);
}

}  // namespace
}  // namespace spatialrel
