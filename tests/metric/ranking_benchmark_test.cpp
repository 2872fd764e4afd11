// The ranking benchmark with the bundled model on a few cases: every case
// ranks a placement of the reference's relation and base, the bookkeeping
// adds up, and the metric ranks far above chance.
#include <gtest/gtest.h>

#include "spatialrel/error.hpp"
#include "spatialrel/model_file.hpp"
#include "spatialrel/ranking_benchmark.hpp"
#include "support/fixtures.hpp"

namespace spatialrel {
namespace {

TEST(RankingBenchmark, BundledModelRanksTheReferencesRelationFirstFarAboveChance) {
  const ModelFile model = load_model(testing::source_path("data/models/default.srm"));
  const ObjectArranger objects;
  RankingBenchmarkOptions o;
  o.references_per_class = 2;
  o.pairs_per_reference = 1;
  o.placements_per_class = 2;
  o.precision = Precision::kFp32;
  int calls = 0;
  // The same model twice: the same cases, ranked the same.
  const std::vector<RankingSummary> both =
      run_ranking_benchmark({&model, &model}, objects, objects, o, [&](const RankingProgress& p) {
        ++calls;
        EXPECT_EQ(p.done, calls);
        EXPECT_EQ(p.total, 14);
      });
  EXPECT_EQ(calls, 14);
  ASSERT_EQ(both.size(), 2u);
  const RankingSummary& s = both[0];
  ASSERT_EQ(both[1].cases.size(), s.cases.size());
  for (std::size_t i = 0; i < s.cases.size(); ++i) {
    EXPECT_EQ(both[1].cases[i].test, s.cases[i].test);
    EXPECT_EQ(both[1].cases[i].rank_of_right, s.cases[i].rank_of_right);
  }
  EXPECT_EQ(both[1].turn_holds, s.turn_holds);
  ASSERT_EQ(s.total_cases(), 14);
  ASSERT_EQ(s.cases.size(), 14u);
  double chance = 0;
  for (const RankingCase& c : s.cases) {
    EXPECT_EQ(s.cases_per_class[static_cast<std::size_t>(c.relation)], 2);
    EXPECT_GE(c.rank_of_right, 0);
    EXPECT_EQ(c.correct, c.rank_of_right == 0);
    EXPECT_EQ(c.correct, c.top_relation == c.relation && c.top_base == c.base);
    // No test object is one of its reference's.
    for (const std::string& name : {c.test.substr(0, c.test.find(' ')), c.test.substr(c.test.find(' ') + 1)}) {
      EXPECT_EQ((" " + c.reference + " ").find(" " + name + " "), std::string::npos) << c.reference << " / " << c.test;
    }
    // At most placements_per_class of the right class among the ranked.
    chance += 2.0 / c.placements;
  }
  int confusion = 0;
  for (const auto& row : s.confusion) {
    for (int k : row) confusion += k;
  }
  EXPECT_EQ(confusion, 14);
  // Two turns of the first placement of every class and role shown.
  EXPECT_GT(s.turn_checks, 14 * 2 * 4);
  EXPECT_EQ(s.turn_checks % 2, 0);
  EXPECT_GE(s.turn_holds, 0);
  EXPECT_LE(s.turn_holds, s.turn_checks);
  // The pose check: for each reference of on_top, on_top_corner, next_to
  // and touching, upside down and on a side where the placed objects look
  // different so (change_is_visible); farther for next_to; turned where
  // both scenes' objects are upright and not round.
  EXPECT_LE(s.pose_checks[0], 2 * 4);
  EXPECT_GE(s.pose_checks[1], 1);
  EXPECT_LE(s.pose_checks[1], 2 * 4);
  EXPECT_LE(s.pose_checks[2], 2 * 4);
  EXPECT_EQ(s.pose_checks[3], 2);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_GE(s.pose_holds[k], 0);
    EXPECT_LE(s.pose_holds[k], s.pose_checks[k]);
    EXPECT_EQ(both[1].pose_holds[k], s.pose_holds[k]);
  }
  // Chance is about one in six; the bundled model does much better.
  EXPECT_GE(s.total_correct(), std::max(7.0, 3 * chance)) << "chance " << chance;

}

// The pose check draws its changes from a stream of its own: without it the
// cases are the same, and it checks nothing.
TEST(RankingBenchmark, ThePoseCheckLeavesTheCasesAsTheyAre) {
  const ModelFile model = load_model(testing::source_path("data/models/default.srm"));
  const ObjectArranger objects;
  RankingBenchmarkOptions o;
  o.references_per_class = 1;
  o.pairs_per_reference = 1;
  o.placements_per_class = 1;
  o.turn_degrees.clear();
  o.precision = Precision::kFp32;
  const RankingSummary with = run_ranking_benchmark(model, objects, objects, o);
  o.pose_check = false;
  const RankingSummary without = run_ranking_benchmark(model, objects, objects, o);
  ASSERT_EQ(without.cases.size(), with.cases.size());
  for (std::size_t i = 0; i < with.cases.size(); ++i) {
    EXPECT_EQ(without.cases[i].test, with.cases[i].test);
    EXPECT_EQ(without.cases[i].rank_of_right, with.cases[i].rank_of_right);
  }
  EXPECT_EQ(with.pose_checks[3], 1);  // next_to, farther
  for (int k : without.pose_checks) EXPECT_EQ(k, 0);
}

TEST(RankingBenchmark, RejectsInvalidOptions) {
  RankingBenchmarkOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why));
  o.placements_per_class = 0;
  EXPECT_FALSE(o.IsValid(&why));
  o = RankingBenchmarkOptions();
  o.turn_degrees = {std::nan("")};
  EXPECT_FALSE(o.IsValid(&why));
  const ModelFile model = load_model(testing::source_path("data/models/default.srm"));
  const ObjectArranger objects;
  EXPECT_THROW(run_ranking_benchmark(model, objects, objects, o), OptionsError);
}

}  // namespace
}  // namespace spatialrel
