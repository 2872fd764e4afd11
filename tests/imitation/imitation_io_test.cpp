// poses.json through the library (spatialrel/imitation_io.hpp): a record
// written and read back is the same record; the document has the tool's keys
// in the tool's order; every kind of damaged file is refused with a typed
// error naming the file, never a crash.
#include "spatialrel/imitation_io.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "imitation/box_scenes.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/feasibility.hpp"
#include "spatialrel/relation.hpp"

namespace spatialrel {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using Json = nlohmann::ordered_json;

// A summary as imitate() fills it, made by hand so that every field has a
// value of its own: the small box of side_by_side() moved onto the base and
// turned by 30 degrees.
ImitationSummary made_up_summary() {
  const Scene test = testing::side_by_side();
  ImitationSummary s;
  s.initial_poses = test.poses;
  s.final_poses = test.poses;
  s.final_poses[1].translation = Eigen::Vector3d(0.1, 0.1, 0.14);
  s.final_poses[1].rotation = Pose::FromAxisAngle(Eigen::Vector3d::UnitZ(), 0.5235987755982988 /* 30 degrees */).rotation;
  for (std::size_t i = 0; i < 2; ++i) s.motions[i] = motion_between(s.initial_poses[i], s.final_poses[i]);
  s.result = test;
  s.result.objects[0].name = "base box";
  s.result.objects[1].name = "small \"box\" \xc3\xa9";  // quotes and UTF-8 survive
  s.result.poses = s.final_poses;
  s.initial_distance = 1.2345678901234567;
  s.final_distance = 0.1 + 0.2;  // not a short decimal: every digit must survive
  s.chosen = "over base, grid 1 1, yaw 45";
  s.best_start = 1;
  s.distances = {0.9, 0.5, 1.0 / 3.0, s.final_distance};
  s.starts = {{"first", 0.9, 0.8, 0.85, 12}, {"second", 0.7, 0.4, 0.41, 7}};
  s.placements_ranked = 321;
  s.placements_distinct = 300;
  s.filters = {{"supports kept", 31, 10}, {"duplicates", 21, 2}};
  s.settled = {{"a", 0.4, 0.42, true, true, {}}, {"b", 0.5, 0.6, false, false, {}}};
  s.selection = "the feasible settled result with the smallest distance";
  s.oracle_assisted = true;
  s.feasibility_checked = true;
  s.feasibility.feasible = false;
  s.feasibility.simulated = true;
  s.feasibility.reasons = {"object 1 moved 2.3 cm in the simulation", "second reason"};
  s.relations_reported = true;
  s.reference_relation = judge_relation(testing::stacked());
  s.result_relation = judge_relation(s.result);
  s.notes = {"a note"};
  s.cost_evaluations = 4567;
  s.gradient_evaluations = 89;
  s.seconds = 12.75;
  s.termination = ImitationSummary::Termination::kTimeLimit;
  s.message = "out of time";
  return s;
}

ImitationRun made_up_run() {
  ImitationRun run;
  run.reference_file = "ref dir/stacked.pcd";
  run.test_file = "test.pcd";
  run.model_file = "models/default.srm";
  run.units = LengthUnit::kMillimetre;
  ImitationOptions& o = run.options;
  o.refinement.solver = ImitationOptions::Refinement::Solver::kAdam;
  o.refinement.ceres_method = ImitationOptions::Refinement::CeresMethod::kConjugateGradientArmijo;
  o.refinement.max_iterations = 40;
  o.refinement.starts = 3;
  o.candidates.enabled = false;
  o.selection.relation_check = true;
  o.execution.max_seconds = 2.5;
  o.objects[0] = {false, ObjectFreedom::Rotation::kFixed};  // --pin-object0
  o.objects[1].rotation = ObjectFreedom::Rotation::kYawOnly;  // --yaw-only
  o.refinement.contact = false;
  o.settling.stop_early = false;  // --settle-all
  o.selection.fallback_to_feasible = false;
  o.refinement.image_axis_gain = 7.5f;
  o.refinement.gradient_kernel = GradientKernel::kSobel;
  o.refinement.gradient_kernel_size = 3;
  o.refinement.differentiate_normalization = false;
  o.execution.precision = Precision::kFp32;
  o.execution.threads = 2;
  o.execution.seed = (std::uint64_t{1} << 63) + 5;  // beyond int64
  o.candidates.distances = {0.0, 0.07};
  o.candidates.local_factors = ImitationOptions::Candidates::Factors::kAll;
  o.filters.lean_on_needs_room = true;  // off by default
  o.ranking.upright_weight = 0.125;
  o.settling.check.friction = 0.45;
  return run;
}

void expect_same_pose(const Pose& a, const Pose& b, const std::string& what) {
  EXPECT_LT((a.translation - b.translation).norm(), 1e-15) << what;
  EXPECT_LT((a.rotation.coeffs() - b.rotation.coeffs()).norm(), 1e-15) << what;
}

void expect_same_record(const ImitationRecord& a, const ImitationRecord& b) {
  EXPECT_EQ(a.reference_file, b.reference_file);
  EXPECT_EQ(a.test_file, b.test_file);
  EXPECT_EQ(a.model_file, b.model_file);
  for (auto [x, y] : {std::pair{a.relations.reference, b.relations.reference},
                      std::pair{a.relations.before, b.relations.before},
                      std::pair{a.relations.after, b.relations.after}}) {
    EXPECT_EQ(x.relation, y.relation);
    EXPECT_EQ(x.base, y.base);
  }
  EXPECT_EQ(a.relations.match, b.relations.match);
  EXPECT_EQ(a.feasibility.feasible, b.feasibility.feasible);
  EXPECT_EQ(a.feasibility.simulated, b.feasibility.simulated);
  EXPECT_EQ(a.feasibility.reasons, b.feasibility.reasons);
  EXPECT_DOUBLE_EQ(a.initial_distance, b.initial_distance);
  EXPECT_DOUBLE_EQ(a.final_distance, b.final_distance);
  EXPECT_EQ(a.termination, b.termination);
  EXPECT_EQ(a.message, b.message);
  EXPECT_DOUBLE_EQ(a.seconds, b.seconds);
  EXPECT_EQ(a.cost_evaluations, b.cost_evaluations);
  EXPECT_EQ(a.gradient_evaluations, b.gradient_evaluations);
  EXPECT_EQ(a.placements_ranked, b.placements_ranked);
  EXPECT_EQ(a.placements_distinct, b.placements_distinct);
  ASSERT_EQ(a.filters.size(), b.filters.size());
  for (std::size_t k = 0; k < a.filters.size(); ++k) {
    EXPECT_EQ(a.filters[k].name, b.filters[k].name);
    EXPECT_EQ(a.filters[k].seen, b.filters[k].seen);
    EXPECT_EQ(a.filters[k].removed, b.filters[k].removed);
  }
  EXPECT_EQ(a.chosen, b.chosen);
  EXPECT_EQ(a.selection, b.selection);
  EXPECT_EQ(a.oracle_assisted, b.oracle_assisted);
  EXPECT_EQ(a.notes, b.notes);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(a.objects[i].name, b.objects[i].name);
    expect_same_pose(a.objects[i].initial, b.objects[i].initial, "initial " + std::to_string(i));
    expect_same_pose(a.objects[i].final_pose, b.objects[i].final_pose, "final " + std::to_string(i));
    expect_same_pose(a.objects[i].motion, b.objects[i].motion, "motion " + std::to_string(i));
  }
  EXPECT_EQ(a.best_start, b.best_start);
  ASSERT_EQ(a.starts.size(), b.starts.size());
  for (std::size_t k = 0; k < a.starts.size(); ++k) {
    EXPECT_EQ(a.starts[k].name, b.starts[k].name);
    EXPECT_DOUBLE_EQ(a.starts[k].initial_distance, b.starts[k].initial_distance);
    EXPECT_DOUBLE_EQ(a.starts[k].optimized_distance, b.starts[k].optimized_distance);
    EXPECT_DOUBLE_EQ(a.starts[k].settled_distance, b.starts[k].settled_distance);
    EXPECT_EQ(a.starts[k].iterations, b.starts[k].iterations);
  }
  ASSERT_EQ(a.settled.size(), b.settled.size());
  for (std::size_t k = 0; k < a.settled.size(); ++k) {
    EXPECT_EQ(a.settled[k].name, b.settled[k].name);
    EXPECT_DOUBLE_EQ(a.settled[k].distance_before, b.settled[k].distance_before);
    EXPECT_DOUBLE_EQ(a.settled[k].distance, b.settled[k].distance);
    EXPECT_EQ(a.settled[k].dropped, b.settled[k].dropped);
    EXPECT_EQ(a.settled[k].feasible, b.settled[k].feasible);
  }
  ASSERT_EQ(a.distances.size(), b.distances.size());
  for (std::size_t k = 0; k < a.distances.size(); ++k) EXPECT_DOUBLE_EQ(a.distances[k], b.distances[k]);
  // Every setting (imitation_option_table()).
  EXPECT_EQ(imitation_options_to_json(a.options), imitation_options_to_json(b.options));
  EXPECT_EQ(a.units, b.units);
}

class ImitationIo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           (std::string("imitation_io_") + ::testing::UnitTest::GetInstance()->current_test_info()->name() +
            "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  int entries() const {
    int n = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir_)) ++n;
    return n;
  }
  fs::path dir_;
};

TEST_F(ImitationIo, RecordTakesTheSummaryAndTheRun) {
  const ImitationSummary s = made_up_summary();
  const ImitationRecord r = imitation_record(s, made_up_run());
  EXPECT_EQ(r.reference_file, "ref dir/stacked.pcd");
  EXPECT_EQ(r.objects[1].name, s.result.objects[1].name);
  expect_same_pose(r.objects[1].final_pose, s.final_poses[1], "final");
  expect_same_pose(r.objects[1].motion, s.motions[1], "motion");
  // The oracle: the summary's verdicts, and its own on the test scene as given.
  EXPECT_EQ(r.relations.reference.relation, s.reference_relation.relation);
  EXPECT_EQ(r.relations.after.relation, s.result_relation.relation);
  EXPECT_EQ(r.relations.before.relation, judge_relation(testing::side_by_side()).relation);
  EXPECT_EQ(r.relations.match,
            relation_matches(s.reference_relation.relation, s.reference_relation.base, s.result_relation));
  EXPECT_EQ(r.feasibility.reasons, s.feasibility.reasons);
  // Every setting of the run, and its unit.
  EXPECT_EQ(imitation_options_to_json(r.options), imitation_options_to_json(made_up_run().options));
  EXPECT_EQ(r.units, LengthUnit::kMillimetre);
  EXPECT_EQ(r.options.refinement.solver, ImitationOptions::Refinement::Solver::kAdam);
  EXPECT_EQ(r.options.execution.seed, (std::uint64_t{1} << 63) + 5);
  EXPECT_FALSE(r.options.execution.callback);
}

TEST_F(ImitationIo, RecordJudgesWhatTheSummaryLacks) {
  ImitationSummary s = made_up_summary();
  s.feasibility_checked = false;
  s.feasibility = FeasibilitySummary();
  ImitationRun run = made_up_run();
  // The result's feasibility on the test scene's table (its lowest point).
  const Scene test = testing::side_by_side();
  FeasibilityOptions fo;
  fo.fixed_table = true;
  fo.table_z = std::min(test.world_points(0).row(2).minCoeff(), test.world_points(1).row(2).minCoeff());
  EXPECT_EQ(imitation_check(test).table_z, fo.table_z);
  EXPECT_TRUE(imitation_check(test).fixed_table);
  const FeasibilitySummary expected = assess_feasibility(s.result, fo);
  const ImitationRecord judged = imitation_record(s, run);
  EXPECT_EQ(judged.feasibility.feasible, expected.feasible);
  EXPECT_EQ(judged.feasibility.reasons, expected.reasons);
  // Verdicts the caller passes are taken as they are.
  RelationSummary before;
  before.relation = Relation::kInclined;
  before.base = 1;
  FeasibilitySummary given;
  given.feasible = true;
  given.reasons = {"given"};
  run.test_relation = before;
  run.result_feasibility = given;
  const ImitationRecord taken = imitation_record(s, run);
  EXPECT_EQ(taken.relations.before.relation, Relation::kInclined);
  EXPECT_EQ(taken.relations.before.base, 1);
  EXPECT_EQ(taken.feasibility.reasons, given.reasons);
  // Without the summary's relations the reference's verdict is unknown.
  s.relations_reported = false;
  EXPECT_THROW(imitation_record(s, run), OptionsError);
}

TEST_F(ImitationIo, DocumentHasTheToolsKeysInTheToolsOrder) {
  const std::string text = imitation_summary_json(made_up_summary(), made_up_run());
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n');
  const Json j = Json::parse(text);
  std::vector<std::string> keys;
  for (const auto& item : j.items()) keys.push_back(item.key());
  EXPECT_EQ(keys, (std::vector<std::string>{
                      "reference", "test", "model", "relations", "feasibility", "initial_distance",
                      "final_distance", "termination", "message", "seconds", "cost_evaluations",
                      "gradient_evaluations", "placements_ranked", "placements_distinct", "filters",
                      "chosen", "selection", "oracle_assisted", "notes", "objects", "best_start", "starts",
                      "settled", "distances", "units", "options"}));
  // The settings nested by stage, every one of the table.
  std::vector<std::string> groups;
  for (const auto& item : j.at("options").items()) groups.push_back(item.key());
  EXPECT_EQ(groups, (std::vector<std::string>{"objects", "candidates", "filters", "ranking", "refinement",
                                              "settling", "selection", "execution"}));
  for (const ImitationOptionInfo& info : imitation_option_table()) {
    const Json* at = &j.at("options");
    std::string rest = info.key;
    for (std::size_t dot = rest.find('.'); dot != std::string::npos; dot = rest.find('.')) {
      at = &at->at(rest.substr(0, dot));
      rest = rest.substr(dot + 1);
    }
    EXPECT_TRUE(at->contains(rest)) << info.key;
  }
  EXPECT_EQ(j.at("units"), "mm");
  EXPECT_EQ(j.at("filters").at(0).at("name"), "supports kept");
  const Json& object = j.at("objects").at(1);
  EXPECT_EQ(object.at("final").at("quaternion_wxyz").size(), 4u);
  EXPECT_EQ(j.at("relations").at("before").at("base"), nullptr);  // next to: no base
  EXPECT_EQ(j.at("termination"), "time_limit");
  // --json: the same document with the files last.
  const Json with_files = Json::parse(imitation_record_json(imitation_record(made_up_summary(), made_up_run()),
                                                            {{"result", "out/result.pcd"}, {"poses", "out/poses.json"}}));
  EXPECT_EQ(std::prev(with_files.end()).key(), "files");
  EXPECT_EQ(with_files.at("files").at("poses"), "out/poses.json");
  Json without = with_files;
  without.erase("files");
  EXPECT_EQ(without, j);
}

TEST_F(ImitationIo, RoundTripGivesTheSameRecord) {
  const ImitationRecord written = imitation_record(made_up_summary(), made_up_run());
  const std::string file = path("poses.json");
  write_imitation_poses(file, written);
  EXPECT_EQ(entries(), 1);  // no temporary file left
  const ImitationRecord read = read_imitation_poses(file);
  expect_same_record(written, read);
  // Written again, the record gives the same bytes.
  EXPECT_EQ(imitation_record_json(read), imitation_record_json(written));
  // The overload that takes the summary writes the same file.
  write_imitation_poses(path("again.json"), made_up_summary(), made_up_run());
  std::ifstream a(file), b(path("again.json"));
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(a), {}), std::string(std::istreambuf_iterator<char>(b), {}));
}

TEST_F(ImitationIo, QuaternionsAreWrittenOfUnitLength) {
  ImitationRecord r = imitation_record(made_up_summary(), made_up_run());
  r.objects[0].initial.rotation = Eigen::Quaterniond(2, 0, 0, 0);  // Scene accepts any non-zero length
  write_imitation_poses(path("poses.json"), r);
  const ImitationRecord read = read_imitation_poses(path("poses.json"));
  EXPECT_LT((read.objects[0].initial.wxyz() - Eigen::Vector4d(1, 0, 0, 0)).norm(), 1e-15);
  // A pose that is no rotation cannot be written.
  r.objects[1].motion.rotation.coeffs().setZero();
  EXPECT_THROW(write_imitation_poses(path("zero.json"), r), DataError);
  r.objects[1].motion.rotation = Eigen::Quaterniond::Identity();
  r.objects[1].motion.translation.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(write_imitation_poses(path("nan.json"), r), DataError);
  EXPECT_FALSE(fs::exists(path("zero.json")));
  EXPECT_FALSE(fs::exists(path("nan.json")));
}

TEST_F(ImitationIo, WritingIntoAMissingFolderFailsWithIoError) {
  const ImitationRecord r = imitation_record(made_up_summary(), made_up_run());
  EXPECT_THROW(write_imitation_poses(path("no/such/folder/poses.json"), r), IoError);
  EXPECT_THROW(write_imitation_poses(dir_.string(), r), IoError);
  EXPECT_EQ(entries(), 0);
}

TEST_F(ImitationIo, MissingOrUnreadableFilesGiveIoError) {
  for (const std::string& p : {path("missing.json"), dir_.string()}) {
    try {
      read_imitation_poses(p);
      ADD_FAILURE() << p << " was read";
    } catch (const IoError& e) {
      EXPECT_EQ(e.path(), p);
    }
  }
}

// Each damaged file: the typed error, the file named, and where in the file.
TEST_F(ImitationIo, DamagedFilesAreRefusedNamingTheFileAndTheKey) {
  const std::string good = imitation_record_json(imitation_record(made_up_summary(), made_up_run()));
  struct Case {
    std::string name;
    std::function<std::string()> text;
    ErrorKind kind;
    std::string says;  // in the problem
  };
  auto edit = [&](std::function<void(Json&)> change) {
    return [good, change] {
      Json j = Json::parse(good);
      change(j);
      return j.dump(2);
    };
  };
  auto text = [](std::string t) { return [t] { return t; }; };
  const std::vector<Case> cases = {
      {"not_json", text("this is not JSON\n"), ErrorKind::kFormat, "not a JSON document"},
      {"empty", text(""), ErrorKind::kFormat, "not a JSON document"},
      {"truncated", text(good.substr(0, good.rfind('\n', good.size() / 2))), ErrorKind::kFormat, "unexpected end of input"},
      {"truncated_at_the_end", text(good.substr(0, good.size() - 3)), ErrorKind::kFormat, "not a JSON document"},
      {"binary", text(std::string("\x89PNG\r\n\x1a\n\0\0", 10)), ErrorKind::kFormat, "not a JSON document"},
      {"array", text("[1, 2, 3]"), ErrorKind::kFormat, "expected a JSON object"},
      {"missing_objects", edit([](Json& j) { j.erase("objects"); }), ErrorKind::kFormat, "missing key \"objects\""},
      {"missing_motion", edit([](Json& j) { j["objects"][1].erase("motion"); }), ErrorKind::kFormat,
       "objects[1]: missing key \"motion\""},
      {"missing_base", edit([](Json& j) { j["relations"]["after"].erase("base"); }), ErrorKind::kFormat,
       "relations.after: missing key \"base\""},
      {"missing_options", edit([](Json& j) { j.erase("options"); }), ErrorKind::kFormat,
       "missing key \"options\""},
      {"unknown_option", edit([](Json& j) { j["options"]["ranking"]["upright"] = 0.1; }), ErrorKind::kData,
       "unknown imitation option 'ranking.upright'"},
      {"unknown_group", edit([](Json& j) { j["options"]["physics"] = Json::object(); }), ErrorKind::kData,
       "unknown imitation option 'physics'"},
      {"unknown_unit", edit([](Json& j) { j["units"] = "inch"; }), ErrorKind::kData, "units"},
      {"translation_string", edit([](Json& j) { j["objects"][0]["initial"]["translation"][2] = "0.1"; }),
       ErrorKind::kFormat, "objects[0].initial.translation[2]: expected a number"},
      {"distance_string", edit([](Json& j) { j["final_distance"] = "0.3"; }), ErrorKind::kFormat,
       "final_distance: expected a number"},
      {"match_integer", edit([](Json& j) { j["relations"]["match"] = 1; }), ErrorKind::kFormat,
       "relations.match: expected true or false"},
      {"objects_object", edit([](Json& j) { j["objects"] = Json::object(); }), ErrorKind::kFormat,
       "objects: expected an array"},
      {"one_object", edit([](Json& j) { j["objects"].erase(1); }), ErrorKind::kFormat, "expected 2 objects"},
      {"iterations_fraction", edit([](Json& j) { j["starts"][0]["iterations"] = 2.5; }), ErrorKind::kFormat,
       "starts[0].iterations: expected an integer"},
      {"seed_negative", edit([](Json& j) { j["options"]["execution"]["seed"] = -1; }), ErrorKind::kData,
       "option 'execution.seed' takes an integer >= 0"},
      {"weight_string", edit([](Json& j) { j["options"]["ranking"]["upright_weight"] = "0.1"; }), ErrorKind::kData,
       "option 'ranking.upright_weight' takes a number"},
      {"three_number_quaternion", edit([](Json& j) { j["objects"][0]["final"]["quaternion_wxyz"].erase(3); }),
       ErrorKind::kFormat, "objects[0].final.quaternion_wxyz: expected 4 numbers"},
      {"non_unit_quaternion",
       edit([](Json& j) { j["objects"][1]["final"]["quaternion_wxyz"] = Json::array({1.0, 1.0, 0.0, 0.0}); }),
       ErrorKind::kData, "objects[1].final.quaternion_wxyz: not a unit quaternion"},
      {"zero_quaternion",
       edit([](Json& j) { j["objects"][0]["motion"]["quaternion_wxyz"] = Json::array({0, 0, 0, 0}); }),
       ErrorKind::kData, "not a unit quaternion"},
      {"null_translation", edit([](Json& j) { j["objects"][0]["initial"]["translation"][0] = nullptr; }),
       ErrorKind::kFormat, "objects[0].initial.translation[0]: expected a number"},
      {"huge_translation", text([&] {
         std::string t = good;
         const std::string key = "\"translation\": [\n";
         const std::size_t at = t.find(key);
         const std::size_t end = t.find(',', at);
         return t.replace(at + key.size(), end - at - key.size(), "1e999");
       }()),
       ErrorKind::kFormat, "number overflow"},
      {"unknown_relation", edit([](Json& j) { j["relations"]["reference"]["relation"] = "beneath"; }),
       ErrorKind::kData, "relations.reference.relation: unknown relation 'beneath'"},
      {"base_two", edit([](Json& j) { j["relations"]["after"]["base"] = 2; }), ErrorKind::kData,
       "relations.after.base: expected 0, 1 or null"},
      {"unknown_solver", edit([](Json& j) { j["options"]["refinement"]["solver"] = "newton"; }), ErrorKind::kData,
       "option 'refinement.solver' takes one of ceres, adam"},
      {"unknown_termination", edit([](Json& j) { j["termination"] = "done"; }), ErrorKind::kData,
       "termination"},
      {"best_start_out_of_range", edit([](Json& j) { j["best_start"] = 7; }), ErrorKind::kData, "best_start"},
      {"negative_count", edit([](Json& j) { j["placements_ranked"] = -3; }), ErrorKind::kData,
       "placements_ranked: negative"},
      {"integer_overflow", edit([](Json& j) { j["cost_evaluations"] = std::int64_t{1} << 40; }), ErrorKind::kData,
       "cost_evaluations: integer out of range"},
  };
  for (const Case& c : cases) {
    const std::string file = path(c.name + ".json");
    {
      std::ofstream out(file, std::ios::binary);
      out << c.text();
    }
    try {
      read_imitation_poses(file);
      ADD_FAILURE() << c.name << ": read without an error";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), c.kind) << c.name << ": " << e.what();
      EXPECT_EQ(e.path(), file) << c.name;
      EXPECT_THAT(e.what(), HasSubstr(file)) << c.name;
      EXPECT_THAT(e.problem(), HasSubstr(c.says)) << c.name;
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << c.name << ": " << e.what();
    }
  }
  // Nulls where JSON cannot hold a number (nlohmann writes NaN as null) read
  // back as NaN.
  const std::string file = path("null_distance.json");
  std::ofstream(file) << edit([](Json& j) { j["distances"][0] = nullptr; })();
  EXPECT_TRUE(std::isnan(read_imitation_poses(file).distances[0]));
  // A setting absent from the record keeps the library's default.
  const std::string without = path("without_stop_early.json");
  std::ofstream(without) << edit([](Json& j) { j["options"]["settling"].erase("stop_early"); })();
  EXPECT_TRUE(read_imitation_poses(without).options.settling.stop_early);
}

}  // namespace
}  // namespace spatialrel
