// spatialrel_project as a user runs it: the PNG it writes, the gradient
// figure, and clear failures on bad input (exit 1, one line naming the file,
// no output file) and on bad usage (exit 2).
#include <filesystem>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "projection/projection_test_util.hpp"
#include "spatialrel/io.hpp"
#include "support/run_tool.hpp"
#include "support/scaled_scene.hpp"

namespace spatialrel {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class ProjectTool : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           (std::string("project_tool_") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // A 20 cm box with a 6 cm box on top and the same box moved aside.
    const Eigen::Matrix3Xf base = testing::box_surface({0, 0, 0}, {0.2f, 0.2f, 0.1f}, 0.003f);
    save_scene(path("on_top.pcd"),
               testing::scene_from_world(
                   base, testing::box_surface({0.07f, 0.07f, 0.1f}, {0.13f, 0.13f, 0.16f}, 0.003f)));
    save_scene(path("beside.pcd"),
               testing::scene_from_world(
                   base, testing::box_surface({0.25f, 0.07f, 0.0f}, {0.31f, 0.13f, 0.06f}, 0.003f)));
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  testing::ToolResult run(const std::vector<std::string>& args) const {
    return testing::run_tool(SPATIALREL_PROJECT_APP, args, dir_.string());
  }
  fs::path dir_;
};

TEST_F(ProjectTool, WritesThreeViewsSideBySide) {
  const auto r = run({path("on_top.pcd"), "-o", path("out.png"), "--pixel-scale", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const cv::Mat img = cv::imread(path("out.png"), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  // Three 200-pixel tiles and the caption margins.
  EXPECT_GT(img.cols, 3 * 200);
  EXPECT_EQ(img.rows, 22 + 200);
  // Both objects appear: some red-only and some green pixels, no blue.
  int red = 0, green = 0, blue = 0;
  for (int r0 = 22; r0 < img.rows; ++r0)
    for (int c = 150; c < img.cols; ++c) {
      const cv::Vec3b p = img.at<cv::Vec3b>(r0, c);
      red += p[2] > 90 && p[1] == 0;
      green += p[1] > 90;
      blue += p[0] > 0 && p[0] != 40;  // 40: the grey gaps between tiles
    }
  EXPECT_GT(red, 1000);
  EXPECT_GT(green, 300);
  EXPECT_EQ(blue, 0);
}

TEST_F(ProjectTool, GradientFigureAndPoseGradient) {
  const auto r = run({path("beside.pcd"), "--gradient", path("on_top.pcd"), "-o", path("g.png")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("object 1: dL/dt"));
  const cv::Mat img = cv::imread(path("g.png"), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  EXPECT_GT(img.rows, 6 * 300);  // scene, target, four gradient rows
}

TEST_F(ProjectTool, BadInputFailsWithOneLineAndNoOutput) {
  std::ofstream(path("garbage.pcd")) << "this is not a point cloud\n";
  for (const std::string& input : {path("missing.pcd"), path("garbage.pcd"), dir_.string()}) {
    const auto r = run({input, "-o", path("out.png")});
    EXPECT_EQ(r.exit_code, 1) << input;
    EXPECT_THAT(r.err, HasSubstr(input));
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(path("out.png")));
  }
  // An output folder that does not exist.
  const auto r = run({path("on_top.pcd"), "-o", path("nowhere/out.png")});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("nowhere"));
  // Nothing but the inputs is left in the folder (no temporary files).
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir_)) files += e.is_regular_file();
  EXPECT_EQ(files, 3);
}

// A scene in millimetres read as metres is refused, naming the file; with
// --units mm it is converted on load and projects as the scene in metres.
TEST_F(ProjectTool, MillimetreScenesNeedTheirUnit) {
  save_scene(path("on_top_mm.pcd"), testing::scaled(load_scene(path("on_top.pcd")), 1000));
  const auto refused = run({path("on_top_mm.pcd"), "-o", path("mm.png")});
  EXPECT_EQ(refused.exit_code, 1) << refused.err;
  EXPECT_THAT(refused.err, HasSubstr(path("on_top_mm.pcd")));
  EXPECT_THAT(refused.err, HasSubstr("--units mm"));
  EXPECT_FALSE(fs::exists(path("mm.png")));
  const auto metres = run({path("on_top.pcd"), "-o", path("m.png")});
  const auto converted = run({path("on_top_mm.pcd"), "-o", path("mm.png"), "--units", "mm"});
  ASSERT_EQ(metres.exit_code, 0) << metres.err;
  ASSERT_EQ(converted.exit_code, 0) << converted.err;
  // "wrote FILE (N + M points, scale S px/unit)": the same counts and scale.
  const auto tail = [](const std::string& out) { return out.substr(out.find(" (")); };
  EXPECT_EQ(tail(converted.out), tail(metres.out));
}

TEST_F(ProjectTool, UsageErrorsExitWithTwo) {
  EXPECT_EQ(run({path("on_top.pcd")}).exit_code, 2);  // no -o
  EXPECT_EQ(run({path("on_top.pcd"), "-o", path("o.png"), "--kernel", "4"}).exit_code, 2);
  EXPECT_EQ(run({path("on_top.pcd"), "-o", path("o.png"), "--resolution", "x"}).exit_code, 2);
  EXPECT_EQ(run({path("on_top.pcd"), "-o", path("o.png"), "--bogus"}).exit_code, 2);
  EXPECT_FALSE(fs::exists(path("o.png")));
  const auto help = run({"--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_THAT(help.out, HasSubstr("usage: spatialrel_project"));
}

}  // namespace
}  // namespace spatialrel
