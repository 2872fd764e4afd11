// The imitation benchmark without imitating (imitation_benchmark.hpp): its
// options' checks, the combinations it makes of a small generated dataset
// and of the bundled objects, and the tables it makes of given outcomes.
#include <algorithm>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "spatialrel/dataset.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/imitation_benchmark.hpp"
#include "spatialrel/synth.hpp"
#include "support/fixtures.hpp"
#include "synth/test_util.hpp"

namespace spatialrel {
namespace {

using ::testing::HasSubstr;

TEST(ImitationBenchmarkOptions, ChecksRangesAndEveryVariantsOptions) {
  ImitationBenchmarkOptions o;
  o.variants.push_back({"default", ImitationOptions()});
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  ImitationBenchmarkOptions no_jobs = o;
  no_jobs.jobs = 0;
  EXPECT_FALSE(no_jobs.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("jobs"));
  ImitationBenchmarkOptions bad_split = o;
  bad_split.split = 16;
  EXPECT_FALSE(bad_split.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("split"));
  // A variant's own refusal is passed on as the imitator words it.
  ImitationBenchmarkOptions bad_variant = o;
  bad_variant.variants.push_back({"steep", ImitationOptions()});
  bad_variant.variants.back().options.candidates.first_lean_deg = {95.0};
  EXPECT_FALSE(bad_variant.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("first_lean_deg must be in (0, 90)"));
  EXPECT_THROW(make_imitation_benchmark_cases(bad_variant), OptionsError);
}

class ImitationBenchmarkCasesTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir("imitation_benchmark");
    SynthOptions so;
    so.seed = 3;
    so.num_scenes = 70;
    so.write_examples = false;
    generate_dataset(dir_->path(), so);
    cases_ = new ImitationBenchmarkCases(make_imitation_benchmark_cases(known_only()));
  }
  static void TearDownTestSuite() {
    delete cases_;
    cases_ = nullptr;
    delete dir_;
    dir_ = nullptr;
  }
  static ImitationBenchmarkOptions known_only() {
    ImitationBenchmarkOptions o;
    o.dataset = dir_->path();
    o.never_seen = o.beyond = false;
    o.references_per_class = 1;
    o.known_tests = 2;
    return o;
  }
  static std::vector<std::string> names(const ImitationBenchmarkCases& cases) {
    std::vector<std::string> out;
    for (const ImitationCombination& c : cases.combinations) out.push_back(c.name());
    return out;
  }
  static testing::TempDir* dir_;
  static ImitationBenchmarkCases* cases_;  // of known_only()
};

testing::TempDir* ImitationBenchmarkCasesTest::dir_ = nullptr;
ImitationBenchmarkCases* ImitationBenchmarkCasesTest::cases_ = nullptr;

TEST_F(ImitationBenchmarkCasesTest, KnownPairsAreOtherObjectsThanTheReferencesAndCanShowItsRelation) {
  const ImitationBenchmarkOptions o = known_only();
  const ImitationBenchmarkCases& cases = *cases_;
  const Dataset d = load_dataset(dir_->path());
  ASSERT_FALSE(cases.combinations.empty());
  EXPECT_EQ(cases.label_names, d.label_names);
  EXPECT_LE(cases.combinations.size(), d.label_names.size() * 2);
  std::map<std::string, int> per_reference;
  for (const ImitationCombination& c : cases.combinations) {
    SCOPED_TRACE(c.name());
    EXPECT_EQ(c.set, "known");
    EXPECT_FALSE(c.by_pose);
    const int k = d.scene_index(c.reference);
    ASSERT_GE(k, 0);
    const DatasetScene& ref = d.scenes[static_cast<std::size_t>(k)];
    EXPECT_EQ(c.label, ref.label);
    for (const ObjectCloud& o : c.test_scene.objects) {
      EXPECT_NE(o.name, ref.object_names[0]);
      EXPECT_NE(o.name, ref.object_names[1]);
    }
    EXPECT_EQ(c.test_name, c.test_scene.objects[0].name + "+" + c.test_scene.objects[1].name);
    EXPECT_EQ(role_obstacle(c.test_scene, static_cast<Relation>(c.label), c.base), "");
    ++per_reference[c.reference];
  }
  for (const auto& [reference, n] : per_reference) EXPECT_LE(n, o.known_tests) << reference;
  EXPECT_EQ(cases.count("known"), static_cast<int>(cases.combinations.size()));
  EXPECT_EQ(cases.count("beyond"), 0);
  EXPECT_EQ(cases.left_out_total("never-seen"), 0);
}

TEST_F(ImitationBenchmarkCasesTest, TheSeedDecidesThePairsAndLimitAndOnlyNarrowThem) {
  ImitationBenchmarkOptions o = known_only();
  const std::vector<std::string> first = names(*cases_);
  ASSERT_GE(first.size(), 3u);
  o.seed = 9;
  EXPECT_NE(names(make_imitation_benchmark_cases(o)), first);
  o.seed = 1;
  o.limit = 3;
  const std::vector<std::string> limited = names(make_imitation_benchmark_cases(o));
  ASSERT_EQ(limited.size(), 3u);
  EXPECT_TRUE(std::equal(limited.begin(), limited.end(), first.begin()));
  o.limit = 0;
  o.only = first[1];
  EXPECT_EQ(names(make_imitation_benchmark_cases(o)), std::vector<std::string>{first[1]});
}

TEST_F(ImitationBenchmarkCasesTest, BeyondTheClassesEveryRelationWithPairsOfShapes) {
  ImitationBenchmarkOptions o = known_only();
  o.known = false;
  o.beyond = true;
  o.beyond_objects = 5;
  o.object_seed = 3;
  o.object_folders = {testing::source_path("data/objects")};
  const ImitationBenchmarkCases cases = make_imitation_benchmark_cases(o);
  ASSERT_EQ(cases.beyond_relations.size(), 8u);
  ASSERT_EQ(cases.combinations.size(), 8u * 4);
  std::set<std::string> relations, pairs;
  for (const ImitationCombination& c : cases.combinations) {
    EXPECT_EQ(c.set, "beyond");
    EXPECT_TRUE(c.by_pose);
    EXPECT_EQ(c.label, -1);
    relations.insert(c.reference);
    pairs.insert(c.test_name);
    // Each reference is what its relation says, by the judge's own measure.
    EXPECT_TRUE(compare_relative_poses(c.reference_scene, c.reference_scene, c.tolerances).matches) << c.name();
    EXPECT_EQ(c.tolerances.distance, 0.02);
    EXPECT_EQ(c.tolerances.up_deg, 40.0);
  }
  EXPECT_EQ(relations, std::set<std::string>(cases.beyond_relations.begin(), cases.beyond_relations.end()));
  EXPECT_GT(pairs.size(), 4u);  // drawn afresh for each reference, not one fixed list
  for (const char* r : {"upside down on", "turned 45 deg on", "10 cm in front of", "20 cm right of"})
    EXPECT_TRUE(relations.count(r)) << r;
  // Another object seed, other shapes.
  o.object_seed = 4;
  const Scene other = make_imitation_benchmark_cases(o).combinations[0].test_scene;
  const Scene& first = cases.combinations[0].test_scene;
  EXPECT_TRUE(other.objects[0].points.cols() != first.objects[0].points.cols() ||
              !other.objects[0].points.isApprox(first.objects[0].points));
  o.beyond_tests = 0;
  EXPECT_TRUE(make_imitation_benchmark_cases(o).combinations.empty());
}

// The fresh set: pairs of shape family objects drawn at random, left out
// only by the generator's placer, never by the imitator's role rules.
TEST_F(ImitationBenchmarkCasesTest, FreshPairsAreLeftOutOnlyByThePlacer) {
  ImitationBenchmarkOptions o = known_only();
  o.known = false;
  o.fresh_objects = 6;
  o.object_seed = 11;
  o.fresh_tests = 2;
  o.fresh_attempts = 5;
  const ImitationBenchmarkCases cases = make_imitation_benchmark_cases(o);
  const Dataset d = load_dataset(dir_->path());
  ASSERT_FALSE(cases.combinations.empty());
  EXPECT_EQ(cases.count("fresh"), static_cast<int>(cases.combinations.size()));
  const std::set<std::string> families = {"superquadric", "extrusion", "revolved", "union"};
  std::map<std::string, int> per_reference;
  for (const ImitationCombination& c : cases.combinations) {
    SCOPED_TRACE(c.name());
    EXPECT_EQ(c.set, "fresh");
    const int k = d.scene_index(c.reference);
    ASSERT_GE(k, 0);
    EXPECT_EQ(c.label, d.scenes[static_cast<std::size_t>(k)].label);
    for (int i = 0; i < 2; ++i) {
      const std::string& name = c.test_scene.objects[static_cast<std::size_t>(i)].name;
      EXPECT_EQ(families.count(name.substr(0, name.find_first_of("0123456789"))), 1u) << name;
      EXPECT_NEAR(c.test_scene.world_points(i).row(2).minCoeff(), 0.0, 1e-5);  // on the table
    }
    EXPECT_NE(c.test_scene.objects[0].name, c.test_scene.objects[1].name);
    EXPECT_EQ(c.role_obstacle, role_obstacle(c.test_scene, static_cast<Relation>(c.label), c.base));
    ++per_reference[c.reference];
  }
  // One reference per class, each with at most fresh_tests pairs.
  EXPECT_LE(per_reference.size(), d.label_names.size());
  for (const auto& [reference, n] : per_reference) EXPECT_LE(n, o.fresh_tests) << reference;
  // Every pair left out has one of the placer's reasons.
  const std::set<std::string> placer = {"the placer finds no cavity in the base", "the placer needs a base 4.5 cm high",
                                        "the placer needs a base 9 cm high", "the placer has no such roles"};
  const std::string draws = "no plausible placement in 5 draws, most often: ";
  for (const auto& [why, n] : cases.left_out_fresh) {
    EXPECT_TRUE(placer.count(why) == 1 || why.rfind(draws, 0) == 0) << why;
    EXPECT_EQ(why.find('\''), std::string::npos) << why;  // no object names: kinds count together
    EXPECT_GT(n, 0);
  }
  EXPECT_TRUE(cases.left_out_known.empty());
  EXPECT_TRUE(cases.left_out_unseen.empty());
  // Deterministic for the seeds; another object seed draws other objects.
  std::vector<std::string> first;
  for (const ImitationCombination& c : cases.combinations) first.push_back(c.name());
  EXPECT_EQ(names(make_imitation_benchmark_cases(o)), first);
  o.object_seed = 12;
  EXPECT_NE(names(make_imitation_benchmark_cases(o)), first);
  // The fresh set is off without objects or when not asked for.
  o.fresh_objects = 0;
  EXPECT_TRUE(make_imitation_benchmark_cases(o).combinations.empty());
  o.fresh_objects = 6;
  o.fresh = false;
  EXPECT_TRUE(make_imitation_benchmark_cases(o).combinations.empty());
  o.fresh = true;
  o.fresh_attempts = 0;
  EXPECT_THROW(make_imitation_benchmark_cases(o), OptionsError);
}

// A summary of given outcomes: two known combinations of class 0, one of
// class 1, one beyond the classes; two variants.
ImitationBenchmarkSummary given_outcomes() {
  ImitationBenchmarkSummary s;
  s.cases.label_names = {"on_top", "inside"};
  s.cases.beyond_relations = {"upside down on"};
  s.cases.left_out_known = {{"no flat top", 2}};
  for (int label : {0, 0, 1, -1}) {
    ImitationCombination c;
    c.set = label < 0 ? "beyond" : "known";
    c.reference = label < 0 ? "upside down on" : "ref" + std::to_string(s.cases.combinations.size());
    c.label = label;
    c.test_name = "a+b";
    s.cases.combinations.push_back(c);
  }
  s.variants = {"default", "adam"};
  s.outcomes.assign(4, std::vector<ImitationOutcome>(2));
  for (std::size_t c = 0; c < 4; ++c)
    for (std::size_t v = 0; v < 2; ++v) {
      ImitationOutcome& o = s.outcomes[c][v];
      o.variant = s.variants[v];
      o.seconds = 1.0 + c;
      o.plausible = true;
      o.feasible = true;
    }
  // default: both of class 0 right, the second infeasible (floating);
  // class 1 with the roles swapped. adam: class 1 right but implausible.
  s.outcomes[0][0].success = s.outcomes[1][0].success = true;
  s.outcomes[1][0].feasible = false;
  s.outcomes[1][0].floating = true;
  s.outcomes[2][0].roles_swapped = true;
  s.outcomes[2][1].success = true;
  s.outcomes[2][1].plausible = false;
  s.outcomes[3][1].success = s.outcomes[3][1].by_frames = true;
  tabulate_imitation_benchmark(&s);
  return s;
}

TEST(ImitationBenchmarkTables, CountPerClassAndVariant) {
  const ImitationBenchmarkSummary s = given_outcomes();
  ASSERT_EQ(s.sets.size(), 1u);  // no never-seen combinations
  const ImitationSetTable& t = s.sets[0];
  EXPECT_EQ(t.set, "known");
  ASSERT_EQ(t.rows.size(), 3u);
  EXPECT_EQ(t.rows[0].name, "all");
  EXPECT_EQ(t.rows[0].n, 3);
  EXPECT_EQ(t.rows[0].cells[0].ok, 2);
  EXPECT_EQ(t.rows[0].cells[0].ok_feasible, 1);
  EXPECT_EQ(t.rows[0].cells[1].implausible, 1);
  EXPECT_DOUBLE_EQ(t.rows[0].cells[0].median_seconds, 2.0);  // of 1, 2, 3 s
  EXPECT_DOUBLE_EQ(t.rows[0].cells[0].p90_seconds, 2.8);
  EXPECT_EQ(t.rows[1].name, "on_top");
  EXPECT_EQ(t.rows[1].n, 2);
  EXPECT_EQ(t.rows[2].name, "inside");
  EXPECT_EQ(t.rows[2].cells[1].ok, 1);
  EXPECT_EQ(t.roles_swapped, (std::vector<int>{1, 0}));
  EXPECT_EQ(t.reasons[0].ok, 2);
  EXPECT_EQ(t.reasons[0].infeasible, 1);
  EXPECT_EQ(t.reasons[0].floating, 1);
  EXPECT_EQ(t.reasons[1].infeasible, 0);
  ASSERT_EQ(s.beyond.rows.size(), 2u);
  EXPECT_EQ(s.beyond.rows[1].name, "upside down on");
  EXPECT_EQ(s.beyond.rows[1].cells[1].ok, 1);
  EXPECT_EQ(s.beyond.rows[1].cells[1].by_frames, 1);
  EXPECT_EQ(s.beyond.rows[1].cells[0].ok, 0);
}

TEST(ImitationBenchmarkTables, PrintTheFiguresAndOneCsvLinePerImitation) {
  const ImitationBenchmarkSummary s = given_outcomes();
  const std::string text = s.Tables();
  EXPECT_THAT(text, HasSubstr("\nknown objects\n"));
  EXPECT_THAT(text, HasSubstr("pairs left out, their shapes cannot show the relation in the reference's roles: "
                              "no flat top 2\n"));
  EXPECT_THAT(text, HasSubstr("2 (67%)"));  // default's successes of all 3
  EXPECT_THAT(text, HasSubstr("1 of 1"));   // adam's implausible success
  EXPECT_THAT(text, HasSubstr("the other object as the base: default 1, adam 0\n"));
  EXPECT_THAT(text, HasSubstr("relations no class names"));
  EXPECT_THAT(text, ::testing::Not(HasSubstr("never-seen objects")));
  const std::string csv = s.Csv();
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 4 * 2);
  EXPECT_THAT(csv, HasSubstr("\nknown,ref2,1,-1,a+b,adam,none,1,0,0,1,\"\",3,"));
}

// Results through the table or the other object are counted per variant,
// with the worst of each; the views' completion table needs views.
TEST(ImitationBenchmarkTables, CountResultsThroughTheTableOrTheOther) {
  ImitationBenchmarkSummary s = given_outcomes();
  s.outcomes[0][0].through_table = true;
  s.outcomes[0][0].below_table = 0.012;
  s.outcomes[1][0].through_table = true;
  s.outcomes[1][0].below_table = 0.03;
  s.outcomes[2][1].through_other = true;
  s.outcomes[2][1].penetration = 0.02;
  s.outcomes[3][1].through_table = true;  // the beyond set: not in the known table
  tabulate_imitation_benchmark(&s);
  const ImitationSetTable& known = s.sets.at(0);
  ASSERT_EQ(known.set, "known");
  EXPECT_EQ(known.through_table, (std::vector<int>{2, 0}));
  EXPECT_EQ(known.through_other, (std::vector<int>{0, 1}));
  EXPECT_DOUBLE_EQ(known.worst_below_table[0], 0.03);
  EXPECT_DOUBLE_EQ(known.worst_penetration[1], 0.02);
  const std::string text = s.Tables();
  EXPECT_THAT(text, HasSubstr("known objects, every result (complete objects in the poses returned): through the table"));
  EXPECT_THAT(text, ::testing::Not(HasSubstr("completed from their view")));
  const std::string csv = s.Csv();
  EXPECT_THAT(csv, HasSubstr(",0.03,0,1,0\n"));
}

TEST(ImitationBenchmarkTables, TheFreshSetStatesThePairsThePlacerLeftOut) {
  ImitationBenchmarkSummary s;
  s.cases.label_names = {"on_top", "inside"};
  s.cases.left_out_fresh = {{"no plausible placement in 100 draws", 3}, {"the placer finds no cavity in the base", 5}};
  ImitationCombination c;
  c.set = "fresh";
  c.reference = "ref";
  c.label = 1;
  c.test_name = "revolved2+union3";
  s.cases.combinations = {c, c};
  s.cases.combinations[0].role_obstacle = "the base has no cavity at least 1 cm deep";
  s.variants = {"default"};
  s.outcomes.assign(2, std::vector<ImitationOutcome>(1));
  s.outcomes[0][0].success = s.outcomes[0][0].feasible = true;
  tabulate_imitation_benchmark(&s);
  ASSERT_EQ(s.sets.size(), 1u);
  EXPECT_EQ(s.sets[0].set, "fresh");
  EXPECT_EQ(s.sets[0].rows[0].n, 2);
  EXPECT_EQ(s.sets[0].rows[0].cells[0].ok, 1);
  EXPECT_EQ(s.cases.left_out_total("fresh"), 8);
  EXPECT_EQ(s.sets[0].role_refused, 1);
  EXPECT_EQ(s.sets[0].role_refused_ok, std::vector<int>{1});
  const std::string text = s.Tables();
  EXPECT_THAT(text, HasSubstr("\nfresh objects\n"));
  EXPECT_THAT(text, HasSubstr("pairs left out, the generator's placer could not put them into the relation: "
                              "no plausible placement in 100 draws 3; the placer finds no cavity in the base 5\n"));
  EXPECT_THAT(text, HasSubstr("pairs the imitator's role rules would refuse (asked and counted): 1, of them right: "
                              "default 1\n"));
}

}  // namespace
}  // namespace spatialrel
