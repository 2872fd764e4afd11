// The imitator's settings (imitation_options.hpp): one table of every
// setting, read and written as JSON; each group's checks.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <set>

#include <nlohmann/json.hpp>

#include "spatialrel/error.hpp"
#include "spatialrel/imitation_options.hpp"

namespace spatialrel {
namespace {

using ::testing::HasSubstr;
using Json = nlohmann::json;

// A value of `info`'s type that differs from `current` (JSON).
Json other_value(const ImitationOptionInfo& info, const Json& current) {
  if (info.type == "boolean") return !current.get<bool>();
  if (info.type == "integer") return current.get<std::int64_t>() + 1;
  if (info.type == "number") return current.get<double>() + 0.25;  // exact in float too
  if (info.type == "numbers") return Json::array({0.03, 0.04});
  if (info.type == "string") {
    for (const std::string& c : info.choices)
      if (c != current.get<std::string>()) return c;
  }
  if (info.type == "freedoms") return Json::parse(R"([{"translate": false, "rotation": "fixed"}, {"translate": true, "rotation": "yaw_only"}])");
  ADD_FAILURE() << info.key << ": no other value of type " << info.type;
  return current;
}

TEST(ImitationOptionTable, ListsEverySettingOnceUnderItsGroup) {
  const std::set<std::string> groups = {"candidates", "filters",   "ranking",  "refinement",
                                        "settling",   "selection", "execution"};
  std::set<std::string> keys;
  for (const ImitationOptionInfo& info : imitation_option_table()) {
    EXPECT_TRUE(keys.insert(info.key).second) << info.key << " twice";
    const std::string group = info.key.substr(0, info.key.find('.'));
    EXPECT_TRUE(info.key == "objects" || groups.count(group)) << info.key;
    EXPECT_TRUE(info.flag.empty() || info.flag.rfind("--", 0) == 0) << info.key << ": " << info.flag;
  }
  // Each group is there, and the settings the tool's flags set.
  for (const std::string& g : groups) {
    const bool any = std::any_of(keys.begin(), keys.end(), [&](const std::string& k) { return k.rfind(g + ".", 0) == 0; });
    EXPECT_TRUE(any) << g;
  }
  for (const char* k : {"filters.keep_supports", "refinement.max_iterations", "settling.count",
                        "selection.relation_check", "execution.seed", "settling.check.friction"})
    EXPECT_TRUE(keys.count(k)) << k;
}

// Every setting is read and written through the table: a changed value
// reads back, and the JSON of all settings applied to the defaults gives
// the same settings.
TEST(ImitationOptionTable, EverySettingRoundTripsThroughJson) {
  ImitationOptions changed;
  for (const ImitationOptionInfo& info : imitation_option_table()) {
    const Json before = Json::parse(get_imitation_option(changed, info.key));
    const Json value = other_value(info, before);
    set_imitation_option(&changed, info.key, value.dump());
    EXPECT_EQ(Json::parse(get_imitation_option(changed, info.key)), value) << info.key;
    EXPECT_NE(Json::parse(get_imitation_option(ImitationOptions(), info.key)), value) << info.key;
  }
  const std::string all = imitation_options_to_json(changed);
  ImitationOptions read;
  apply_imitation_options_json(&read, all, "test");
  EXPECT_EQ(imitation_options_to_json(read), all);
  EXPECT_NE(imitation_options_to_json(ImitationOptions()), all);
  // Some fields directly, so that the table is tied to the struct.
  EXPECT_EQ(read.settling.count, ImitationOptions().settling.count + 1);
  EXPECT_NE(read.filters.keep_supports, ImitationOptions().filters.keep_supports);
  EXPECT_FALSE(read.objects[0].translate);
  EXPECT_EQ(read.objects[1].rotation, ObjectFreedom::Rotation::kYawOnly);
  EXPECT_DOUBLE_EQ(read.settling.check.friction, ImitationOptions().settling.check.friction + 0.25);
}

TEST(ImitationOptionTable, AnObjectWithSomeSettingsChangesOnlyThose) {
  ImitationOptions o;
  apply_imitation_options_json(&o, R"({"ranking": {"upright_weight": 0.5}, "execution": {"threads": 3}})", "f.json");
  EXPECT_DOUBLE_EQ(o.ranking.upright_weight, 0.5);
  EXPECT_EQ(o.execution.threads, 3);
  ImitationOptions expected;
  expected.ranking.upright_weight = 0.5;
  expected.execution.threads = 3;
  EXPECT_EQ(imitation_options_to_json(o), imitation_options_to_json(expected));
}

TEST(ImitationOptionTable, RefusesUnknownKeysAndValuesOfTheWrongKind) {
  ImitationOptions o;
  auto says = [&](const std::function<void()>& f, const std::string& text) {
    try {
      f();
      ADD_FAILURE() << "accepted: " << text;
    } catch (const OptionsError& e) {
      EXPECT_THAT(e.what(), HasSubstr(text));
    }
  };
  says([&] { set_imitation_option(&o, "ranking.upright", "1"); }, "unknown imitation option 'ranking.upright'");
  says([&] { set_imitation_option(&o, "refinement.solver", "\"newton\""); }, "takes one of ceres, adam");
  says([&] { set_imitation_option(&o, "refinement.max_iterations", "2.5"); }, "takes an integer");
  says([&] { set_imitation_option(&o, "execution.seed", "-1"); }, "takes an integer >= 0");
  says([&] { set_imitation_option(&o, "filters.keep_supports", "1"); }, "takes true or false");
  says([&] { set_imitation_option(&o, "candidates.distances", "[0.1, \"a\"]"); }, "an array of numbers");
  says([&] { set_imitation_option(&o, "ranking.length_scale", "not json"); }, "not a JSON value");
  says([&] { apply_imitation_options_json(&o, R"({"physics": {}})", "f.json"); }, "f.json: unknown imitation option 'physics'");
  says([&] { apply_imitation_options_json(&o, R"({"ranking": 3})", "f.json"); }, "expected an object");
  says([&] { apply_imitation_options_json(&o, R"({"objects": [{"translate": true}]})", "f.json"); }, "two freedoms");
  // Nothing was changed by the refused values.
  EXPECT_EQ(imitation_options_to_json(o), imitation_options_to_json(ImitationOptions()));
}

TEST(ImitationOptions, EachGroupChecksItsOwnSettings) {
  auto refused = [](auto change, const std::string& text) {
    ImitationOptions o;
    change(o);
    std::string why;
    EXPECT_FALSE(o.IsValid(&why)) << text;
    EXPECT_THAT(why, HasSubstr(text));
  };
  refused([](ImitationOptions& o) { o.candidates.yaw_steps = 0; }, "candidates.yaw_steps");
  refused([](ImitationOptions& o) { o.ranking.reference_turns = 37; }, "ranking.reference_turns");
  refused([](ImitationOptions& o) { o.ranking.upright_weight = -1; }, "feasibility weights");
  refused([](ImitationOptions& o) { o.refinement.starts = 0; }, "refinement.starts");
  refused([](ImitationOptions& o) { o.refinement.gradient_kernel_size = 4; }, "refinement:");
  refused([](ImitationOptions& o) { o.settling.count = 0; }, "settling.count");
  refused([](ImitationOptions& o) { o.settling.check.fixed_table = true; }, "the table is the test scene's");
  refused([](ImitationOptions& o) { o.settling.check.table_z = 0.1; }, "the table is the test scene's");
  refused([](ImitationOptions& o) { o.settling.check.friction = -1; }, "settling.check:");
  refused([](ImitationOptions& o) { o.execution.threads = -1; }, "execution.threads");
  refused([](ImitationOptions& o) { o.execution.max_seconds = -1; }, "execution.max_seconds");
  refused([](ImitationOptions& o) { o.objects = {{{false, ObjectFreedom::Rotation::kFixed}, {false, ObjectFreedom::Rotation::kFixed}}}; },
          "no object may move");
  std::string why;
  EXPECT_TRUE(ImitationOptions().IsValid(&why)) << why;
}

}  // namespace
}  // namespace spatialrel
