// The imitator's pipeline (src/imitation/pipeline.hpp): one context, then
// each stage on its own over the records of the stage before it.
#include <gtest/gtest.h>

#include <algorithm>

#include "imitation/bundled_scenes.hpp"
#include "imitation/pipeline.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/relation.hpp"
#include "support/fixtures.hpp"

namespace spatialrel {
namespace {

using testing::bundled_model;
using testing::bundled_pair;

class Pipeline : public ::testing::Test {
 protected:
  // The README's demo: a can standing in a bowl, imitated by the two side by side.
  Scene reference_ = bundled_pair("bowl", "can", {0.01, 0, 0.006});
  Scene test_ = bundled_pair("bowl", "can", {0.16, 0.02, 0});
  ImitationOptions options_ = [] {
    ImitationOptions o;
    o.execution.threads = 2;
    return o;
  }();
};

TEST_F(Pipeline, EachStageReadsTheRecordsOfTheOneBefore) {
  imitation::Context context(bundled_model(), reference_, test_, options_);
  EXPECT_EQ(context.resting, 1);  // the can rests on the bowl
  EXPECT_DOUBLE_EQ(context.table_z, test_.lowest_z());
  EXPECT_TRUE(context.check.fixed_table);
  ImitationSummary summary;

  // Generate and filter: the given scene first, then only placements of the
  // can over the bowl; the filters say what they removed.
  const std::vector<imitation::Candidate> first = imitation::generate(&context, &summary);
  ASSERT_GT(first.size(), 5u);
  EXPECT_EQ(first[0].placement.kind, imitation::Placement::Kind::kGiven);
  for (std::size_t k = 1; k < first.size(); ++k) {
    EXPECT_TRUE(imitation::placed_over(first[k].placement.kind)) << first[k].placement.name(8);
    EXPECT_EQ(first[k].placement.mover, 1) << first[k].placement.name(8);
  }
  const std::vector<FilterReport>& log = context.filter_log.reports();
  const auto supports = std::find_if(log.begin(), log.end(), [](const FilterReport& f) { return f.name == "supports kept"; });
  ASSERT_NE(supports, log.end());
  EXPECT_GT(supports->removed, 0);
  EXPECT_LT(supports->removed, supports->seen);

  // Rank: best score first, the second round added, the counts in the summary.
  std::vector<imitation::Hypothesis> pool = imitation::rank(&context, first, &summary);
  ASSERT_GE(pool.size(), first.size());
  for (std::size_t k = 1; k < pool.size(); ++k) EXPECT_LE(pool[k - 1].score, pool[k].score);
  EXPECT_EQ(summary.placements_ranked, context.cost.batch_requests());
  EXPECT_GT(summary.initial_distance, 0);
  EXPECT_EQ(summary.filters.size(), context.filter_log.reports().size());
  for (const imitation::Hypothesis& h : pool) {
    EXPECT_EQ(h.distances.size(), 1u);
    EXPECT_DOUBLE_EQ(h.score, context.score(h.poses, h.distance));
  }

  // Refine, without iterations (the default): the best is the one start.
  imitation::refine(&context, &pool, &summary);
  ASSERT_EQ(summary.starts.size(), 1u);
  EXPECT_EQ(pool[0].start, 0);
  EXPECT_EQ(summary.starts[0].name, pool[0].name);
  EXPECT_EQ(summary.ranked.front().name, pool[0].name);

  // Settle: what was settled are hypotheses of the pool, in rank order.
  const std::vector<std::size_t> settled = imitation::settle(&context, pool, &summary);
  ASSERT_FALSE(settled.empty());
  ASSERT_EQ(settled.size(), summary.settled.size());
  for (std::size_t k = 0; k < settled.size(); ++k) EXPECT_EQ(summary.settled[k].name, pool[settled[k]].name);
  EXPECT_TRUE(std::is_sorted(settled.begin(), settled.end()));

  // Select: a feasible settled result that keeps the supports, the closest of them.
  const imitation::Choice choice = imitation::select(&context, pool, settled, &summary);
  const auto kept = std::find_if(summary.settled.begin(), summary.settled.end(),
                                 [&](const SettledCandidate& c) { return c.name == choice.hypothesis.name; });
  ASSERT_NE(kept, summary.settled.end());
  EXPECT_TRUE(kept->feasible && kept->keeps_supports) << summary.selection;
  for (const SettledCandidate& c : summary.settled)
    if (c.feasible && c.keeps_supports) EXPECT_LE(kept->distance, c.distance) << c.name;

  // Report: the result in its gauge, judged and summarised.
  imitation::report(&context, choice, &summary);
  EXPECT_EQ(summary.chosen, choice.hypothesis.name);
  EXPECT_EQ(judge_relation(summary.result).relation, Relation::kInside) << summary.FullReport();
  EXPECT_NEAR(summary.result.lowest_z(), test_.lowest_z(), 1e-9);
  EXPECT_NE(summary.FullReport().find("filter 'supports kept': "), std::string::npos);
}

// The stages as imitate() runs them give imitate()'s result.
TEST_F(Pipeline, TheStagesInTurnAreImitate) {
  const ImitationSummary whole = imitate(bundled_model(), reference_, test_, options_);
  imitation::Context context(bundled_model(), reference_, test_, options_);
  ImitationSummary summary;
  std::vector<imitation::Hypothesis> pool = imitation::rank(&context, imitation::generate(&context, &summary), &summary);
  imitation::refine(&context, &pool, &summary);
  const std::vector<std::size_t> settled = imitation::settle(&context, pool, &summary);
  imitation::report(&context, imitation::select(&context, pool, settled, &summary), &summary);
  EXPECT_EQ(summary.chosen, whole.chosen);
  EXPECT_DOUBLE_EQ(summary.final_distance, whole.final_distance);
  EXPECT_TRUE(same_poses(summary.final_poses, whole.final_poses));
}

TEST_F(Pipeline, TheContextChecksTheOptionsAndTheScenesFirst) {
  ImitationOptions bad = options_;
  bad.settling.count = 0;
  EXPECT_THROW(imitation::Context(bundled_model(), reference_, test_, bad), OptionsError);
  Scene empty = test_;
  empty.objects[1].points.resize(3, 0);
  EXPECT_THROW(imitation::Context(bundled_model(), reference_, empty, options_), DataError);
  // Without the supports kept, no object is asked to rest on the other.
  ImitationOptions any = options_;
  any.filters.keep_supports = false;
  EXPECT_EQ(imitation::Context(bundled_model(), reference_, test_, any).resting, imitation::kAnySupport);
}

}  // namespace
}  // namespace spatialrel
