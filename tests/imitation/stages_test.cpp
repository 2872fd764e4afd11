// The imitator's later stages, each alone: ranking (identical projections
// embedded once, order by score), settling (the drop makes a floating
// result feasible, a feasible one is kept as it is, and it stops, two at a
// time, once a feasible one is the closest), selection (the metric
// decides among the feasible results; the oracle only when asked) and the
// gauge (one object stays, the other lies in the reference's direction).
#include <gtest/gtest.h>

#include <omp.h>

#include <cmath>

#include "imitation/box_scenes.hpp"
#include "imitation/bundled_scenes.hpp"
#include "imitation/candidates.hpp"
#include "imitation/feasibility_cost.hpp"
#include "imitation/gauge.hpp"
#include "imitation/metric_cost.hpp"
#include "imitation/ranking.hpp"
#include "imitation/selection.hpp"
#include "imitation/settling.hpp"
#include "spatialrel/relation.hpp"

namespace spatialrel {
namespace {

using testing::bundled_model;
using testing::imitation_projector;
using testing::side_by_side;
using testing::stacked;

Eigen::Vector3d centroid(const Scene& s, int i) { return s.world_points(i).rowwise().mean().cast<double>(); }

// The ranking and settling tests' scene: the test objects side by side, the
// reference stacked, a result floating 3 cm above the base, the table at
// z = 0 held fixed.
class StackedReference : public ::testing::Test {
 protected:
  StackedReference()
      : model_(bundled_model()),
        projector_(imitation_projector(model_)),
        test_(side_by_side()),
        cost_(model_.network, projector_, model_.network.embed(projector_.project(stacked())), test_,
              Precision::kFp32),
        floating_(stacked().poses) {
    floating_[1].translation.z() += 0.03;
    check_.fixed_table = true;
    check_.table_z = 0.0;
  }

  const ModelFile& model_;
  const Projector projector_;
  const Scene test_;
  imitation::MetricCost cost_;
  std::array<Pose, 2> floating_;
  FeasibilityOptions check_;
};

using Ranking = StackedReference;
using Settling = StackedReference;

TEST_F(Ranking, IdenticalProjectionsAreEmbeddedOnceAndTheOrderIsByScore) {
  const imitation::CandidateGenerator g(test_, 0.0, 0.0025, ImitationOptions::Candidates(), {},
                                        imitation::PlacementFilters(test_, {}, imitation::kAnySupport));
  std::vector<imitation::Candidate> candidates = g.first_round(1);
  const std::size_t n = candidates.size();
  // The same placement twice, and one moved by far less than a pixel.
  candidates.push_back(candidates[3]);
  candidates.push_back(candidates[3]);
  candidates.back().poses[0].translation.x() += 1e-7;
  candidates.back().poses[1].translation.x() += 1e-7;
  const std::vector<imitation::RankedCandidate> ranked = imitation::rank_candidates(&cost_, nullptr, candidates);
  ASSERT_EQ(ranked.size(), n + 2);
  EXPECT_EQ(cost_.batch_requests(), static_cast<int>(n + 2));
  EXPECT_LE(cost_.batch_unique(), static_cast<int>(n));
  for (std::size_t k = 1; k < ranked.size(); ++k) EXPECT_LE(ranked[k - 1].score, ranked[k].score);
  for (const auto& r : ranked) {
    EXPECT_DOUBLE_EQ(r.score, r.distance);  // no feasibility terms
    Scene s = test_;
    s.poses = r.candidate.poses;
    EXPECT_NEAR(r.distance, metric_distance(model_, stacked(), s, Precision::kFp32), 1e-5);
  }
}

TEST_F(Ranking, TheUprightPriorAddsToTheScoreOfATurnedMover) {
  const ImitationOptions options;  // the defaults
  ASSERT_GT(options.ranking.upright_weight, 0.0);
  const imitation::FeasibilityCost terms(test_, 0.0, options.ranking.length_scale * test_.extent() / 0.3, options);
  ImitationOptions::Candidates structured;
  structured.random = 0;
  const imitation::CandidateGenerator g(test_, 0.0, 0.0025, structured, {},
                                        imitation::PlacementFilters(test_, {}, imitation::kAnySupport));
  const std::vector<imitation::RankedCandidate> ranked = imitation::rank_candidates(&cost_, &terms, g.first_round(1));
  int upside_down = 0, on_a_side = 0;
  for (const auto& r : ranked) {
    const imitation::FeasibilityTerms e = terms.evaluate(r.candidate.poses, nullptr);
    EXPECT_NEAR(r.score - r.distance, e.total, 1e-9);
    if (r.candidate.placement.kind != imitation::Placement::Kind::kOver) continue;
    // 1 - cos of the mover's tilt: 2 upside down, 1 on a side, 0 upright.
    const double expected = r.candidate.placement.up == 1 ? 2.0 : r.candidate.placement.up > 1 ? 1.0 : 0.0;
    EXPECT_NEAR(e.upright, expected, 1e-6) << r.candidate.placement.name(8);
    EXPECT_GE(r.score - r.distance, options.ranking.upright_weight * expected - 1e-9);
    upside_down += r.candidate.placement.up == 1;
    on_a_side += r.candidate.placement.up > 1;
  }
  EXPECT_EQ(upside_down, 2);  // both roles
  EXPECT_EQ(on_a_side, 4);
}

TEST_F(Settling, DropsAFloatingResultAndKeepsAFeasibleOne) {
  const std::vector<imitation::ResultToSettle> results = {{"floating", floating_, 0.5}, {"stacked", stacked().poses, 0.4}};
  ImitationOptions o;
  o.settling.stop_early = false;  // both, whatever their distances
  std::vector<FeasibilitySummary> reports;
  const std::vector<SettledCandidate> s = imitation::settle_results(test_, 0.0, results, o, check_, &cost_, &reports);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_TRUE(s[0].dropped);
  EXPECT_TRUE(s[0].feasible) << reports[0].FullReport();
  EXPECT_NEAR(s[0].poses[1].translation.z(), stacked().poses[1].translation.z(), 0.005);
  EXPECT_FALSE(s[1].dropped);
  EXPECT_TRUE(s[1].feasible);
  EXPECT_EQ(s[1].poses[1].translation, stacked().poses[1].translation);
  Scene settled = test_;
  settled.poses = s[0].poses;
  EXPECT_NEAR(s[0].distance, metric_distance(model_, stacked(), settled, Precision::kFp32), 1e-5);
  EXPECT_DOUBLE_EQ(s[0].distance_before, 0.5);
  o.settling.drop = false;
  const std::vector<SettledCandidate> kept = imitation::settle_results(test_, 0.0, results, o, check_, &cost_, &reports);
  EXPECT_FALSE(kept[0].dropped);
  EXPECT_FALSE(kept[0].feasible);
}

// Sets the OpenMP threads for one scope.
class Threads {
 public:
  explicit Threads(int n) : previous_(omp_get_max_threads()) { omp_set_num_threads(n); }
  ~Threads() { omp_set_num_threads(previous_); }

 private:
  int previous_;
};

TEST_F(Settling, StopsOnceAFeasibleResultIsAsCloseAsTheRestWereRanked) {
  const std::array<Pose, 2> apart = side_by_side().poses;
  const double d_stacked = cost_.evaluate(stacked().poses, nullptr);
  ImitationOptions o;
  o.settling.drop = false;  // the floating result stays infeasible
  std::vector<FeasibilitySummary> reports;
  // Ranked first and feasible: the first two (settled two at a time) and
  // no more - nothing after them was ranked closer.
  const std::vector<imitation::ResultToSettle> first_feasible = {{"stacked", stacked().poses, d_stacked},
                                                                 {"floating", floating_, d_stacked + 0.01},
                                                                 {"apart", apart, d_stacked + 0.02},
                                                                 {"apart too", apart, d_stacked + 0.03}};
  for (const int threads : {1, 2, 3}) {
    const Threads scope(threads);  // the same results on any number of threads
    std::vector<SettledCandidate> s = imitation::settle_results(test_, 0.0, first_feasible, o, check_, &cost_, &reports);
    ASSERT_EQ(s.size(), 2u) << threads << " threads";
    EXPECT_EQ(reports.size(), 2u);
    EXPECT_TRUE(s[0].feasible);
    EXPECT_FALSE(s[1].feasible);
  }
  // Nothing feasible among the first two: the next two are settled too.
  const std::vector<imitation::ResultToSettle> first_infeasible = {{"floating", floating_, d_stacked + 0.01},
                                                                   {"floating too", floating_, d_stacked + 0.02},
                                                                   {"stacked", stacked().poses, d_stacked + 0.03},
                                                                   {"apart", apart, d_stacked + 0.04},
                                                                   {"apart too", apart, d_stacked + 0.05}};
  std::vector<SettledCandidate> s = imitation::settle_results(test_, 0.0, first_infeasible, o, check_, &cost_, &reports);
  ASSERT_EQ(s.size(), 4u);
  EXPECT_TRUE(s[2].feasible);
  EXPECT_NEAR(s[2].distance, d_stacked, 1e-6);
  EXPECT_EQ(imitation::select_result(s, o, [](int) { return true; }).index, 2);
  // A later result ranked closer than the feasible one (the rank is by
  // d + E, not d alone): settling goes on.
  const std::vector<imitation::ResultToSettle> closer_later = {
      {"stacked", stacked().poses, d_stacked}, {"floating", floating_, d_stacked}, {"apart", apart, d_stacked - 0.05}};
  EXPECT_EQ(imitation::settle_results(test_, 0.0, closer_later, o, check_, &cost_, &reports).size(), 3u);
  // Off: all of them; with the oracle in the choice: all of them.
  o.settling.stop_early = false;
  EXPECT_EQ(imitation::settle_results(test_, 0.0, first_feasible, o, check_, &cost_, &reports).size(), 4u);
  o.settling.stop_early = true;
  o.selection.relation_check = true;
  EXPECT_EQ(imitation::settle_results(test_, 0.0, first_feasible, o, check_, &cost_, &reports).size(), 4u);
}

SettledCandidate settled(const std::string& name, double distance, bool feasible) {
  SettledCandidate c;
  c.name = name;
  c.distance = distance;
  c.feasible = feasible;
  return c;
}

TEST(SettlingPick, TakesFewOfOneFamilyWhileOthersRemain) {
  // Ranked best first: four corner placements, then two others.
  const std::vector<std::string> families = {"corner", "corner", "corner", "corner", "centre", "beside", "corner"};
  EXPECT_EQ(imitation::pick_to_settle(families, 4, 2), (std::vector<std::size_t>{0, 1, 4, 5}));
  EXPECT_EQ(imitation::pick_to_settle(families, 4, 0), (std::vector<std::size_t>{0, 1, 2, 3}));
  // One of each of the three families, then the best skipped one.
  EXPECT_EQ(imitation::pick_to_settle(families, 4, 1), (std::vector<std::size_t>{0, 1, 4, 5}));
  EXPECT_EQ(imitation::pick_to_settle(families, 3, 1), (std::vector<std::size_t>{0, 4, 5}));
  // Too few other families: the best skipped ones fill the rest, in rank order.
  EXPECT_EQ(imitation::pick_to_settle(families, 6, 2), (std::vector<std::size_t>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(imitation::pick_to_settle(families, 20, 1).size(), families.size());
  EXPECT_TRUE(imitation::pick_to_settle(families, 0, 2).empty());
}

TEST(Selection, TheMetricDecidesAmongTheFeasibleResults) {
  const std::vector<SettledCandidate> s = {settled("a", 0.30, false), settled("b", 0.50, true),
                                           settled("c", 0.20, false), settled("d", 0.40, true)};
  ImitationOptions o;
  int asked = 0;
  const auto oracle = [&](int k) {
    ++asked;
    return k == 1;
  };
  const imitation::Selection sel = imitation::select_result(s, o, oracle);
  EXPECT_EQ(sel.index, 3);  // the closest feasible one
  EXPECT_TRUE(sel.settled);
  EXPECT_EQ(asked, 0);  // the oracle is not consulted by default
  EXPECT_NE(sel.log.find("'d'"), std::string::npos) << sel.log;
  // Opted in: the oracle filters.
  o.selection.relation_check = true;
  EXPECT_EQ(imitation::select_result(s, o, oracle).index, 1);
  EXPECT_GT(asked, 0);
  // No feasible one shows the relation: the closest feasible one, or the
  // best ranked as it is.
  const auto never = [](int) { return false; };
  const imitation::Selection given_up = imitation::select_result(s, o, never);
  EXPECT_EQ(given_up.index, 3);
  EXPECT_NE(given_up.log.find("the relation given up"), std::string::npos) << given_up.log;
  o.selection.fallback_to_feasible = false;
  const imitation::Selection as_is = imitation::select_result(s, o, never);
  EXPECT_EQ(as_is.index, 0);
  EXPECT_FALSE(as_is.settled);
  // Nothing feasible at all.
  o = ImitationOptions();
  const imitation::Selection none = imitation::select_result({settled("a", 0.3, false), settled("b", 0.1, false)}, o, oracle);
  EXPECT_EQ(none.index, 0);
  EXPECT_FALSE(none.settled);
  EXPECT_NE(none.log.find("none feasible"), std::string::npos) << none.log;
}

// A feasible result in which what rests on what differs from the reference
// (a stack that fell apart in the drop) is taken only when no feasible one
// keeps the supports, and the log says so.
TEST(Selection, PrefersTheResultsThatKeepTheReferencesSupports) {
  std::vector<SettledCandidate> s = {settled("fell", 0.20, true), settled("stacked", 0.35, true),
                                     settled("closer", 0.10, false)};
  s[0].keeps_supports = false;
  const auto unused = [](int) { return true; };
  imitation::Selection sel = imitation::select_result(s, ImitationOptions(), unused);
  EXPECT_EQ(sel.index, 1);
  EXPECT_FALSE(sel.supports_given_up);
  s[1].keeps_supports = false;
  sel = imitation::select_result(s, ImitationOptions(), unused);
  EXPECT_EQ(sel.index, 0);  // the closest feasible one
  EXPECT_TRUE(sel.supports_given_up);
  EXPECT_NE(sel.log.find("none keeps the reference's supports"), std::string::npos) << sel.log;
}

TEST(Gauge, TurnsTheSceneSoTheOtherObjectLiesInTheReferencesDirection) {
  // The reference: object 1 in front of object 0 (along -y); the result:
  // object 1 beside object 0 along +x.
  Scene reference = side_by_side();
  reference.poses[1].translation = reference.poses[0].translation + Eigen::Vector3d(0, -0.25, -0.01);
  Scene result = side_by_side();
  const Scene before = result;
  const double gap = (centroid(result, 1) - centroid(result, 0)).norm();
  ASSERT_TRUE(imitation::align_direction(&result, reference, 0));
  const Eigen::Vector3d offset = centroid(result, 1) - centroid(result, 0);
  EXPECT_NEAR(offset.norm(), gap, 2e-5);  // a rigid turn (float clouds)
  EXPECT_NEAR(std::atan2(offset.y(), offset.x()), -M_PI / 2, 1e-4);
  EXPECT_LT((centroid(result, 0) - centroid(before, 0)).norm(), 2e-5);  // about object 0's centroid
  // A centred stack has no direction to keep.
  Scene stack = stacked();
  EXPECT_FALSE(imitation::align_direction(&stack, reference, 0));
  EXPECT_EQ(stack.poses[1].translation, stacked().poses[1].translation);
}

TEST(Gauge, TheLeastMovedObjectKeepsItsPlaceAndTheSceneRestsOnTheTable) {
  const Scene initial = side_by_side();
  Scene moved = initial;
  for (Pose& p : moved.poses) p.translation += Eigen::Vector3d(0.3, -0.1, 0.2);  // a common drift
  moved.poses[1].translation.x() += 0.05;
  EXPECT_EQ(imitation::least_moved(moved, initial), 0);
  imitation::anchor(&moved, initial, 0, 0.0);
  EXPECT_LT((centroid(moved, 0) - centroid(initial, 0)).head<2>().norm(), 2e-5);
  EXPECT_NEAR(std::min(moved.world_points(0).row(2).minCoeff(), moved.world_points(1).row(2).minCoeff()), 0.0, 2e-5);
  EXPECT_NEAR((centroid(moved, 1) - centroid(initial, 1)).x(), 0.05, 2e-5);
}

}  // namespace
}  // namespace spatialrel
