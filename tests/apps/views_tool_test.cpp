// Depth-camera views through the tools, as a user runs them:
// spatialrel_synth --views writes views/ and views.tsv beside the complete
// scenes, spatialrel_train --view-share mixes views into training and
// records it in the model, spatialrel_eval --views reports kNN on views
// beside complete clouds; bad camera flags are usage errors naming the
// flag.
#include <unistd.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "spatialrel/dataset.hpp"
#include "spatialrel/model_file.hpp"
#include "support/run_tool.hpp"

namespace spatialrel {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class ViewsTool : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::path(::testing::TempDir()) / ("views_tool_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    const auto r = run(SPATIALREL_SYNTH_APP, {"--out", (dir_ / "ds").string(), "--seed", "4", "--scenes", "14",
                                              "--splits", "1", "--no-examples", "--views", "--view-seed", "5",
                                              "--view-distance", "0.8,0.9", "--view-noise", "off"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    synth_out_ = r.out;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static testing::ToolResult run(const std::string& tool, const std::vector<std::string>& args) {
    return testing::run_tool(tool, args, dir_.string());
  }
  static std::string ds() { return (dir_ / "ds").string(); }
  static fs::path dir_;
  static std::string synth_out_;
};
fs::path ViewsTool::dir_;
std::string ViewsTool::synth_out_;

TEST_F(ViewsTool, SynthWritesAViewOfEverySceneWithItsCamera) {
  EXPECT_THAT(synth_out_, HasSubstr("wrote the views: "));
  EXPECT_THAT(synth_out_, HasSubstr(" of 14 scenes viewed"));
  DatasetLoadOptions o;
  o.num_splits = 1;
  const Dataset d = load_dataset(ds(), o);
  ASSERT_TRUE(d.has_views());
  for (std::size_t i = 0; i < d.scenes.size(); ++i) {
    if (d.scenes[i].view < 0) continue;
    EXPECT_TRUE(fs::exists(dir_ / "ds" / "views" / view_file_name(d.scenes[i].name)));
    // The camera in the distance range of the flags, from the scene's centre.
    const auto [lo, hi] = d.make_scene(i).bounds();
    const double distance =
        (d.views[static_cast<std::size_t>(d.scenes[i].view)].world_T_camera.translation - 0.5 * (lo + hi)).norm();
    EXPECT_GE(distance, 0.8 - 1e-9);
    EXPECT_LE(distance, 0.9 + 1e-9);
  }
  // --views-only on the same dataset with the same flags rewrites the same index.
  const std::string index = testing::slurp(dir_ / "ds" / "views.tsv");
  const auto again = run(SPATIALREL_SYNTH_APP, {"--out", ds(), "--views-only", "--view-seed", "5", "--view-distance",
                                                "0.8,0.9", "--view-noise", "off"});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(testing::slurp(dir_ / "ds" / "views.tsv"), index);
}

TEST_F(ViewsTool, BadCameraFlagsAreUsageErrors) {
  const std::string out = (dir_ / "bad").string();
  auto r = run(SPATIALREL_SYNTH_APP, {"--out", out, "--scenes", "7", "--views", "--view-distance", "1,0.5"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--view-distance: MIN must not exceed MAX"));
  r = run(SPATIALREL_SYNTH_APP, {"--out", out, "--scenes", "7", "--views", "--view-elevation", "0,100"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("elevation range"));
  r = run(SPATIALREL_SYNTH_APP, {"--out", out, "--scenes", "7", "--views", "--view-resolution", "big"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--view-resolution takes WxH"));
  r = run(SPATIALREL_SYNTH_APP, {"--out", out, "--scenes", "7", "--view-azimuth", "0,90"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("need --views"));
  EXPECT_FALSE(fs::exists(out));
  r = run(SPATIALREL_TRAIN_APP, {"--dataset", ds(), "--out", (dir_ / "m.srm").string(), "--view-distance", "0.5,1"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("need --view-share"));
  r = run(SPATIALREL_TRAIN_APP, {"--dataset", ds(), "--out", (dir_ / "m.srm").string(), "--view-share", "1.5"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--view-share"));
}

TEST_F(ViewsTool, TrainingWithViewsIsRecordedAndShapesTheWeights) {
  const std::string with = (dir_ / "views.srm").string(), without = (dir_ / "plain.srm").string();
  const std::vector<std::string> base = {"--dataset", ds(), "--all", "--iterations", "2", "--batch", "4",
                                         "--resolution", "32", "--optimizer", "adam", "--threads", "1"};
  std::vector<std::string> a = base, b = base;
  a.insert(a.end(), {"--out", with, "--view-share", "1", "--view-elevation", "40,50"});
  b.insert(b.end(), {"--out", without});
  auto r = run(SPATIALREL_TRAIN_APP, a);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("single views: each scene with probability 1"));
  ASSERT_EQ(run(SPATIALREL_TRAIN_APP, b).exit_code, 0);
  const ModelFile m = load_model(with), p = load_model(without);
  EXPECT_THAT(m.settings.at("training.views"), HasSubstr("1; 320x240"));
  EXPECT_THAT(m.settings.at("training.views"), HasSubstr("elevation 40-50 deg"));
  EXPECT_EQ(p.settings.at("training.views"), "0");
  EXPECT_FALSE((m.network.parameters().array() == p.network.parameters().array()).all());
  // --resume with another share is refused.
  std::vector<std::string> resume = base;
  resume[4] = "3";
  resume.insert(resume.end(), {"--out", with, "--view-share", "0.5", "--resume"});
  r = run(SPATIALREL_TRAIN_APP, resume);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("training.views"));
}

TEST_F(ViewsTool, EvalOnViewsReportsViewsBesideCompleteClouds) {
  const std::string model = (fs::path(SPATIALREL_SOURCE_DIR) / "data" / "models" / "default.srm").string();
  auto r = run(SPATIALREL_EVAL_APP, {"--dataset", ds(), "--model", model, "--all-scenes", "--views"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("single views, learned 3-out-of-5"));
  EXPECT_THAT(r.out, HasSubstr("views  learned 3-out-of-5: complete "));
  EXPECT_THAT(r.out, HasSubstr(" %, views among complete "));
  // A dataset without views: a clear error.
  const std::string plain = (dir_ / "plain").string();
  ASSERT_EQ(run(SPATIALREL_SYNTH_APP, {"--out", plain, "--scenes", "7", "--splits", "1", "--no-examples"}).exit_code,
            0);
  r = run(SPATIALREL_EVAL_APP, {"--dataset", plain, "--model", model, "--all-scenes", "--views"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("--views: the dataset has no views"));
}

}  // namespace
}  // namespace spatialrel
