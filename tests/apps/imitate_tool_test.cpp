// spatialrel_imitate as a user runs it: a short imitation writes the scene,
// the poses, the distances and the timeline, and what they say agrees with
// each other and with the input; --json prints one parseable document; bad
// input fails with one line naming the file and leaves no output folder; bad
// usage exits with 2. Runs are kept to a few solver iterations.
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <Eigen/Geometry>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "projection/projection_test_util.hpp"
#include "spatialrel/imitation_io.hpp"
#include "spatialrel/io.hpp"
#include "spatialrel/model_file.hpp"
#include "spatialrel/network.hpp"
#include "spatialrel/relation.hpp"
#include "support/fixtures.hpp"
#include "support/run_tool.hpp"
#include "support/scaled_scene.hpp"

namespace spatialrel {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using Json = nlohmann::json;

using testing::slurp;

Pose pose_from(const Json& j) {
  Pose p;
  for (int a = 0; a < 3; ++a) p.translation[a] = j.at("translation").at(a).get<double>();
  Eigen::Vector4d q;
  for (int a = 0; a < 4; ++a) q[a] = j.at("quaternion_wxyz").at(a).get<double>();
  p.rotation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
  return p;
}

Eigen::Quaterniond quaternion(const Pose& p) {
  return p.rotation.normalized();
}

class ImitateTool : public ::testing::Test {
 protected:
  void SetUp() override {
    // One folder per test and process: CTest runs tests in parallel.
    dir_ = fs::path(::testing::TempDir()) /
           (std::string("imitate_tool_") +
            ::testing::UnitTest::GetInstance()->current_test_info()->name() + "_" +
            std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // Reference: a 6 cm box on a 20 cm box. Test: two other boxes side by side.
    save_scene(path("on_top.pcd"),
               testing::scene_from_world(
                   testing::box_surface({0, 0, 0}, {0.2f, 0.2f, 0.1f}, 0.004f),
                   testing::box_surface({0.07f, 0.07f, 0.1f}, {0.13f, 0.13f, 0.16f}, 0.004f)));
    save_scene(path("apart.pcd"),
               testing::scene_from_world(
                   testing::box_surface({0, 0, 0}, {0.16f, 0.12f, 0.08f}, 0.004f),
                   testing::box_surface({0.22f, 0.03f, 0.0f}, {0.27f, 0.08f, 0.07f}, 0.004f)));
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  static std::string model() { return testing::source_path("data/models/default.srm"); }
  testing::ToolResult run(const std::vector<std::string>& args) const {
    return testing::run_tool(SPATIALREL_IMITATE_APP, args, dir_.string());
  }
  // A short imitation of on_top.pcd with apart.pcd into `out`.
  std::vector<std::string> short_run(const std::string& out) const {
    return {path("on_top.pcd"), path("apart.pcd"), "-o", out, "--iterations", "5",
            "--starts", "1", "--threads", "2"};
  }

  fs::path dir_;
};

TEST_F(ImitateTool, ShortRunWritesConsistentOutputs) {
  const std::string out = path("out");
  std::vector<std::string> args = short_run(out);
  args.insert(args.end(), {"--model", model()});
  const auto r = run(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("reference  " + path("on_top.pcd")));
  EXPECT_THAT(r.err, HasSubstr("imitate"));  // the progress line

  // Exactly the four outputs, no temporary file left behind.
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(out)) names.insert(e.path().filename().string());
  EXPECT_EQ(names, (std::set<std::string>{"result.pcd", "poses.json", "distances.csv", "timeline.png"}));

  const Json poses = Json::parse(slurp(fs::path(out) / "poses.json"));
  const Scene test = load_scene(path("apart.pcd"));
  const Scene result = load_scene((fs::path(out) / "result.pcd").string());
  ASSERT_EQ(poses.at("objects").size(), 2u);
  for (int i = 0; i < 2; ++i) {
    const Json& o = poses.at("objects").at(static_cast<std::size_t>(i));
    const Pose initial = pose_from(o.at("initial")), final_pose = pose_from(o.at("final"));
    const Pose motion = pose_from(o.at("motion"));
    // The initial pose is the test scene's as read from its file.
    EXPECT_LT((initial.translation - test.poses[i].translation).norm(), 1e-9) << i;
    EXPECT_NEAR(std::abs(quaternion(initial).dot(quaternion(test.poses[i]))), 1.0, 1e-9) << i;
    // The motion takes the initial pose to the final one ...
    const Eigen::Quaterniond composed = quaternion(motion) * quaternion(initial);
    EXPECT_NEAR(std::abs(composed.dot(quaternion(final_pose))), 1.0, 1e-9) << i;
    EXPECT_LT((quaternion(motion) * initial.translation + motion.translation - final_pose.translation).norm(),
              1e-9)
        << i;
    // ... and every point of the test object to its place in result.pcd.
    const Eigen::Matrix3Xd moved =
        (quaternion(motion).toRotationMatrix() * test.world_points(i).cast<double>()).colwise() +
        motion.translation;
    ASSERT_EQ(moved.cols(), result.objects[i].size()) << i;
    EXPECT_LT((moved - result.world_points(i).cast<double>()).cwiseAbs().maxCoeff(), 1e-5) << i;
  }

  // The library reads the tool's file back: the same poses, digit for digit.
  const ImitationRecord record = read_imitation_poses((fs::path(out) / "poses.json").string());
  for (int i = 0; i < 2; ++i) {
    const Json& o = poses.at("objects").at(static_cast<std::size_t>(i));
    EXPECT_EQ(record.objects[static_cast<std::size_t>(i)].final_pose.translation, pose_from(o.at("final")).translation);
    EXPECT_EQ(record.objects[static_cast<std::size_t>(i)].motion.rotation.coeffs(), pose_from(o.at("motion")).rotation.coeffs());
  }
  EXPECT_EQ(record.distances.size(), poses.at("distances").size());
  EXPECT_EQ(record.relations.match, poses.at("relations").at("match").get<bool>());

  // The relations reported are the oracle's on the reference and on the result.
  const Json& relations = poses.at("relations");
  EXPECT_EQ(relations.at("reference").at("relation").get<std::string>(),
            relation_name(judge_relation(load_scene(path("on_top.pcd"))).relation));
  EXPECT_EQ(relations.at("before").at("relation").get<std::string>(),
            relation_name(judge_relation(test).relation));
  EXPECT_EQ(relations.at("after").at("relation").get<std::string>(),
            relation_name(judge_relation(result).relation));

  // distances.csv: a header, then one row per trajectory entry, as in poses.json.
  std::istringstream csv(slurp(fs::path(out) / "distances.csv"));
  std::string line;
  ASSERT_TRUE(std::getline(csv, line));
  EXPECT_EQ(line, "iteration,distance");
  const Json& distances = poses.at("distances");
  ASSERT_GE(distances.size(), 1u);
  std::size_t rows = 0;
  for (; std::getline(csv, line); ++rows) {
    const auto comma = line.find(',');
    ASSERT_NE(comma, std::string::npos) << line;
    EXPECT_EQ(std::stoul(line.substr(0, comma)), rows);
    const double d = std::stod(line.substr(comma + 1));
    EXPECT_TRUE(std::isfinite(d)) << line;
    ASSERT_LT(rows, distances.size());
    EXPECT_DOUBLE_EQ(d, distances.at(rows).get<double>());
  }
  EXPECT_EQ(rows, distances.size());
  // The last entry is the result; the first is the kept result's candidate
  // (the refined start's first entry when it came from one).
  EXPECT_DOUBLE_EQ(distances.back().get<double>(), poses.at("final_distance").get<double>());
  EXPECT_FALSE(poses.at("chosen").get<std::string>().empty());
  EXPECT_FALSE(poses.at("oracle_assisted").get<bool>());
  EXPECT_GT(poses.at("placements_ranked").get<int>(), 15);  // both rounds, placements that keep the supports
  // The filters say what they removed: the supports kept remove placements here.
  bool supports_listed = false;
  for (const Json& f : poses.at("filters")) {
    EXPECT_LE(f.at("removed").get<int>(), f.at("seen").get<int>());
    supports_listed = supports_listed || (f.at("name") == "supports kept" && f.at("removed").get<int>() > 0);
  }
  EXPECT_TRUE(supports_listed) << poses.at("filters").dump();
  EXPECT_THAT(r.out, HasSubstr("filter 'supports kept': "));
  const int best_start = poses.at("best_start").get<int>();
  if (best_start >= 0) {
    const Json& kept = poses.at("starts").at(static_cast<std::size_t>(best_start));
    EXPECT_NEAR(distances.front().get<double>(), kept.at("initial_distance").get<double>(),
                1e-3 * (1 + kept.at("initial_distance").get<double>()));
  } else {
    EXPECT_EQ(best_start, -1);
    EXPECT_GE(distances.size(), 2u);  // the candidate, then the result
  }

  // timeline.png is a PNG showing both objects (red and green pixels).
  const std::string png = slurp(fs::path(out) / "timeline.png");
  ASSERT_GE(png.size(), 8u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  const cv::Mat img = cv::imread((fs::path(out) / "timeline.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  EXPECT_GT(img.cols, img.rows);  // panels side by side
  int red = 0, green = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      red += p[2] > 90 && p[1] == 0 && p[0] == 0;
      green += p[1] > 90 && p[2] == 0 && p[0] == 0;
    }
  EXPECT_GT(red, 100);
  EXPECT_GT(green, 100);
}

TEST_F(ImitateTool, JsonOnStdoutWithTheBundledModel) {
  const std::string out = path("json-out");
  std::vector<std::string> args = short_run(out);
  // No --model: the copy beside the build's tool. The paper's solver, so
  // that both solvers run through the tool, and object 0 pinned.
  args.insert(args.end(), {"--json", "--solver", "adam", "--pin-object0"});
  const auto r = run(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  Json j;
  ASSERT_NO_THROW(j = Json::parse(r.out)) << r.out;  // the whole of stdout
  for (const char* key :
       {"reference", "test", "model", "relations", "initial_distance", "final_distance",
        "termination", "message", "seconds", "cost_evaluations", "gradient_evaluations",
        "objects", "best_start", "starts", "distances", "options", "files"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  for (const char* key : {"reference", "before", "after"}) {
    const std::string name = j.at("relations").at(key).at("relation").get<std::string>();
    EXPECT_NO_THROW(relation_from_name(name)) << name;
  }
  const Json& relations = j.at("relations");
  EXPECT_EQ(relations.at("match").get<bool>(),
            relations.at("after") == relations.at("reference"));  // relation and base
  EXPECT_THAT(j.at("termination").get<std::string>(),
              ::testing::AnyOf("converged", "max_iterations", "time_limit", "user_stop"));
  EXPECT_TRUE(std::isfinite(j.at("final_distance").get<double>()));
  EXPECT_EQ(j.at("options").at("refinement").at("max_iterations").get<int>(), 5);
  EXPECT_EQ(j.at("options").at("refinement").at("solver").get<std::string>(), "adam");
  EXPECT_TRUE(j.at("options").at("selection").at("fallback_to_feasible").get<bool>());  // the library's default
  // The pinned object does not move.
  const Pose motion0 = pose_from(j.at("objects").at(0).at("motion"));
  EXPECT_LT(motion0.translation.norm(), 1e-9);
  EXPECT_NEAR(std::abs(quaternion(motion0).w()), 1.0, 1e-9);
  // The bundled model it used is the repository's.
  EXPECT_EQ(slurp(j.at("model").get<std::string>()), slurp(model()));
  // poses.json holds the same document, without the list of files.
  for (const auto& file : j.at("files").items()) EXPECT_TRUE(fs::exists(file.value().get<std::string>()));
  Json printed = j;
  printed.erase("files");
  EXPECT_EQ(Json::parse(slurp(fs::path(out) / "poses.json")), printed);
  // The settings of the run as the flags set them; the pinned object 0.
  const ImitationRecord record = read_imitation_poses((fs::path(out) / "poses.json").string());
  EXPECT_EQ(record.options.refinement.solver, ImitationOptions::Refinement::Solver::kAdam);
  EXPECT_FALSE(record.options.objects[0].translate);
  EXPECT_EQ(record.options.objects[0].rotation, ObjectFreedom::Rotation::kFixed);
  EXPECT_EQ(record.options.objects[1].rotation, ObjectFreedom::Rotation::kFree);
  EXPECT_EQ(record.options.refinement.gradient_kernel_size, 5);
}

TEST_F(ImitateTool, BadInputFailsWithOneLineNamingTheFileAndNoOutput) {
  std::ofstream(path("garbage.pcd")) << "this is not a point cloud\n";
  std::ofstream(path("garbage.srm")) << "this is not a model\n";
  {
    // A scene file with only object 0.
    std::ofstream one(path("one_object.pcd"));
    one << "VERSION .7\nFIELDS x y z label\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\n"
           "WIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n"
           "0 0 0 0\n0.1 0 0 0\n0 0.1 0.1 0\n";
  }
  {
    // An untrained model of another resolution (32 px instead of the bundled 64).
    ModelFile m{Network(NetworkArchitecture::Paper(32)), {}, {}, std::nullopt, {}};
    m.projection.resolution = 32;
    save_model(path("untrained32.srm"), m);
  }
  {
    // A trained-looking model whose network takes one channel per view: a
    // scene's projection has two (one per object).
    NetworkArchitecture a = NetworkArchitecture::Paper(16);
    a.channels_per_view = 1;
    ModelFile m{Network(a), {}, {}, std::nullopt, {}};
    m.projection.resolution = 16;
    m.network.set_distance_mean(0.5, 100);
    save_model(path("one_channel.srm"), m);
  }
  const std::string out = path("out");
  const std::string ref = path("on_top.pcd"), test = path("apart.pcd");
  struct Case {
    std::vector<std::string> args;
    std::string named;  // the file the message must name
  };
  const std::vector<Case> cases = {
      {{path("missing.pcd"), test, "--model", model()}, path("missing.pcd")},
      {{ref, path("missing.pcd"), "--model", model()}, path("missing.pcd")},
      {{ref, path("garbage.pcd"), "--model", model()}, path("garbage.pcd")},
      {{dir_.string(), test, "--model", model()}, dir_.string()},
      {{ref, path("one_object.pcd"), "--model", model()}, path("one_object.pcd")},
      {{path("one_object.pcd"), test, "--model", model()}, path("one_object.pcd")},
      {{ref, test, "--model", path("garbage.srm")}, path("garbage.srm")},
      {{ref, test, "--model", path("missing.srm")}, path("missing.srm")},
      {{ref, test, "--model", path("untrained32.srm")}, path("untrained32.srm")},
      {{ref, test, "--model", path("one_channel.srm")}, path("one_channel.srm")},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = c.args;
    args.insert(args.end(), {"-o", out, "--iterations", "1", "--starts", "1"});
    const auto r = run(args);
    EXPECT_EQ(r.exit_code, 1) << c.named << "\n" << r.err;
    EXPECT_THAT(r.err, HasSubstr(c.named));
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_FALSE(fs::exists(out)) << c.named;
  }
  // An output folder that cannot be made (a file stands in the way): refused
  // before the imitation runs.
  std::ofstream(path("a_file")) << "x";
  const std::string blocked = path("a_file") + "/out";
  const auto r = run({ref, test, "--model", model(), "-o", blocked});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr(blocked));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

// Scenes in millimetres read as metres are 1000 times too large: refused,
// naming the file and the unit to give; with --units mm they are imitated
// and the result is written in metres.
TEST_F(ImitateTool, MillimetreScenesAreRefusedUnlessTheUnitIsGiven) {
  for (const char* name : {"on_top", "apart"}) {
    const Scene metres = load_scene(path(std::string(name) + ".pcd"));
    save_scene(path(std::string(name) + "_mm.pcd"), testing::scaled(metres, 1000));
  }
  const std::string out = path("out");
  const auto refused = run({path("on_top_mm.pcd"), path("apart_mm.pcd"), "--model", model(), "-o", out});
  EXPECT_EQ(refused.exit_code, 1) << refused.err;
  EXPECT_THAT(refused.err, HasSubstr(path("on_top_mm.pcd")));
  EXPECT_THAT(refused.err, HasSubstr("--units mm"));
  EXPECT_FALSE(fs::exists(out));
  const auto r = run({path("on_top_mm.pcd"), path("apart_mm.pcd"), "--model", model(), "-o", out, "--units", "mm",
                      "--threads", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Scene result = load_scene((fs::path(out) / "result.pcd").string());
  EXPECT_LT(result.extent(), 1.0);  // metres
  EXPECT_GT(result.extent(), 0.1);
}

TEST_F(ImitateTool, UsageErrorsExitWithTwoAndHelpWithZero) {
  const std::string out = path("out");
  const std::string ref = path("on_top.pcd"), test = path("apart.pcd");
  const std::vector<std::vector<std::string>> usages = {
      {},
      {ref},
      {ref, test, path("third.pcd")},
      {ref, test, "--bogus"},
      {ref, test, "--iterations", "-1"},
      {ref, test, "--iterations", "x"},
      {ref, test, "--starts", "0"},
      {ref, test, "--solver", "newton"},
      {ref, test, "--ceres-method", "bfgs"},
      {ref, test, "--fallback", "relation"},
      {ref, test, "--kernel", "4"},
      {ref, test, "--kernel", "five"},
      {ref, test, "--gain", "0"},
      {ref, test, "--time-limit", "-2"},
      {ref, test, "--threads", "-1"},
      {ref, test, "--seed", "-1"},
      {ref, test, "--model"},
      {ref, test, "--units", "inch"},
      {ref, test, "--repeat", path("poses.json")},  // the scenes come from the record
  };
  for (std::vector<std::string> args : usages) {
    args.insert(args.end(), {"-o", out});
    const auto r = run(args);
    std::string shown;
    for (const auto& a : args) shown += a + " ";
    EXPECT_EQ(r.exit_code, 2) << shown << "\n" << r.err;
    EXPECT_THAT(r.err, HasSubstr("error: ")) << shown;
    EXPECT_THAT(r.err, HasSubstr("spatialrel_imitate --help")) << shown;
    EXPECT_FALSE(fs::exists(out)) << shown;
  }
  const auto help = run({"--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_THAT(help.out, HasSubstr("usage: spatialrel_imitate REF.pcd TEST.pcd"));
  for (const char* flag :
       {"--model", "--output", "--solver", "--ceres-method", "--iterations", "--starts",
        "--no-candidates", "--units", "--relation-check", "--time-limit", "--pin-object0", "--yaw-only", "--any-supports", "--no-contact", "--gain",
        "--kernel", "--constant-normalization", "--threads", "--seed", "--json"}) {
    EXPECT_THAT(help.out, HasSubstr(flag));
  }
}

// The flags and the table of settings agree: every flag the table names is
// in the help, and every flag of the help that sets a setting is in the
// table (the others are the run's inputs and outputs).
TEST_F(ImitateTool, TheFlagsAreTheTableOfSettings) {
  const auto help = run({"--help"});
  ASSERT_EQ(help.exit_code, 0);
  std::set<std::string> table_flags;
  for (const ImitationOptionInfo& info : imitation_option_table()) {
    std::istringstream flags(info.flag);
    for (std::string flag; std::getline(flags, flag, ',');) {
      flag.erase(0, flag.find_first_not_of(' '));
      if (flag.empty()) continue;
      table_flags.insert(flag);
      EXPECT_THAT(help.out, HasSubstr(flag)) << info.key;
    }
  }
  // The run's inputs and outputs, and how the scenes are prepared before
  // the imitator sees them (thinned, completed from their views).
  const std::set<std::string> not_settings = {"--help", "--model", "--output", "--options", "--repeat", "--units",
                                              "--json", "--voxel", "--complete-views", "--completion", "--table-z"};
  std::istringstream lines(help.out);
  for (std::string line; std::getline(lines, line);) {
    const auto at = line.find("--");
    if (at == std::string::npos || line.find_first_not_of(" -,o", 0) < at) continue;  // not a flag's line
    std::string flag = "--";
    for (std::size_t k = at + 2; k < line.size() && (std::isalnum(static_cast<unsigned char>(line[k])) || line[k] == '-'); ++k)
      flag += line[k];
    if (not_settings.count(flag)) continue;
    EXPECT_TRUE(table_flags.count(flag)) << flag << " sets no setting of imitation_option_table()";
  }
}

// A poses.json repeats its run: --repeat takes the scenes, the model, the
// unit and every setting from it and gives the same result; --options takes
// the settings alone.
TEST_F(ImitateTool, APosesFileRepeatsItsRun) {
  const std::string first = path("first"), again = path("again"), opts = path("with-options");
  std::vector<std::string> args = short_run(first);
  args.insert(args.end(), {"--model", model(), "--any-supports", "--seed", "7", "--reference-turns", "2"});
  const auto a = run(args);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const std::string poses = (fs::path(first) / "poses.json").string();
  const auto b = run({"--repeat", poses, "-o", again});
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const ImitationRecord x = read_imitation_poses(poses);
  const ImitationRecord y = read_imitation_poses((fs::path(again) / "poses.json").string());
  EXPECT_EQ(imitation_options_to_json(x.options), imitation_options_to_json(y.options));
  EXPECT_FALSE(y.options.filters.keep_supports);
  EXPECT_EQ(y.options.execution.seed, 7u);
  EXPECT_EQ(y.options.ranking.reference_turns, 2);
  EXPECT_EQ(y.reference_file, x.reference_file);
  EXPECT_EQ(y.chosen, x.chosen);
  EXPECT_DOUBLE_EQ(y.final_distance, x.final_distance);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_LT((y.objects[i].final_pose.translation - x.objects[i].final_pose.translation).norm(), 1e-12) << i;
  }
  // A flag given with --repeat overrides the record's setting.
  const auto c = run({"--repeat", poses, "-o", path("fewer"), "--iterations", "0"});
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_EQ(read_imitation_poses(path("fewer") + "/poses.json").options.refinement.max_iterations, 0);
  // --options: the settings of a file, on the scenes of the command line.
  std::ofstream(path("settings.json")) << R"({"filters": {"keep_supports": false}, "execution": {"seed": 7, "threads": 2}})";
  const auto d = run({path("on_top.pcd"), path("apart.pcd"), "--model", model(), "--options", path("settings.json"),
                      "-o", opts});
  ASSERT_EQ(d.exit_code, 0) << d.err;
  const ImitationRecord z = read_imitation_poses(opts + "/poses.json");
  EXPECT_FALSE(z.options.filters.keep_supports);
  EXPECT_EQ(z.options.execution.seed, 7u);
  // A bad settings file is an input error naming the file and the key.
  std::ofstream(path("bad.json")) << R"({"ranking": {"upright": 1}})";
  const auto e = run({path("on_top.pcd"), path("apart.pcd"), "--options", path("bad.json"), "-o", path("bad")});
  EXPECT_EQ(e.exit_code, 1) << e.err;
  EXPECT_THAT(e.err, HasSubstr(path("bad.json")));
  EXPECT_THAT(e.err, HasSubstr("ranking.upright"));
  EXPECT_FALSE(fs::exists(path("bad")));
}

}  // namespace
}  // namespace spatialrel
