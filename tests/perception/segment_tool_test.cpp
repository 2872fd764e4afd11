// spatialrel_segment as a user runs it: a rendered scan in, a scene file out
// that load_scene reads; errors name the file and set the exit status.
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "perception/scans.hpp"
#include "spatialrel/io.hpp"
#include "spatialrel/perception.hpp"
#include "support/fixtures.hpp"
#include "support/run_tool.hpp"

namespace spatialrel {
namespace {

namespace fs = std::filesystem;

class SegmentTool : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("spatialrel_segment_tool_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  testing::ToolResult run(const std::vector<std::string>& args) {
    return testing::run_tool(SPATIALREL_SEGMENT_APP, args, dir_.string());
  }
  // Two boxes on a table, seen from -y (world -x on the image's left).
  Scan two_boxes_scan() const { return render_view(testing::two_boxes(), testing::from_minus_y(), 5); }
  fs::path dir_;
};

TEST_F(SegmentTool, WritesTheSceneTheOtherToolsRead) {
  const std::string scan = path("scan.pcd"), scene = path("scene.pcd");
  save_scan(scan, two_boxes_scan());
  const auto r = run({scan, "-o", scene});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("wrote " + scene), std::string::npos) << r.out;
  const Scene s = load_scene(scene);
  // Largest first: the big box at x = 0.1.
  EXPECT_NEAR(s.poses[0].translation.x(), 0.1, 0.02);
  EXPECT_GT(s.objects[0].size(), s.objects[1].size());

  const auto left = run({scan, "-o", scene, "--order", "left-to-right"});
  ASSERT_EQ(left.exit_code, 0) << left.err;
  EXPECT_NEAR(load_scene(scene).poses[0].translation.x(), -0.1, 0.02);
  const auto near = run({scan, "-o", scene, "--order", "nearest:0.1,0,0"});
  ASSERT_EQ(near.exit_code, 0) << near.err;
  EXPECT_NEAR(load_scene(scene).poses[0].translation.x(), 0.1, 0.02);
  // A camera pose on the command line replaces the VIEWPOINT: from +y the
  // left object is the other one.
  const auto flipped = run({scan, "-o", scene, "--order", "left-to-right", "--camera-pose", "0", "2", "0.5", "0",
                            "0", "0.7071068", "-0.7071068"});
  ASSERT_EQ(flipped.exit_code, 0) << flipped.err;
  EXPECT_NEAR(load_scene(scene).poses[0].translation.x(), 0.1, 0.02);
}

TEST_F(SegmentTool, SegmentsTheScanThatSpatialrelSceneRenders) {
  // The bundled bowl and a 6 cm can 15 cm beside it (+x), the camera on -y.
  const std::string scene = path("scene.pcd"), scan = path("view.pcd"), found = path("found.pcd");
  const auto made = testing::run_tool(SPATIALREL_SCENE_APP,
                                      {testing::source_path("data/objects/bowl.obj"),
                                       testing::source_path("data/objects/can.obj"), "-o", scene, "--fit1", "0.06",
                                       "--pose1", "0.15,0,0", "--view", scan, "--view-colour", "--view-pose",
                                       "0.07,-0.7,0.6,0.3826834,-0.9238795,0,0"},
                                      dir_.string());
  ASSERT_EQ(made.exit_code, 0) << made.err;
  EXPECT_NE(made.out.find("wrote " + scan), std::string::npos) << made.out;
  const Scan view = read_scan(scan);
  EXPECT_EQ(view.width, 320);
  EXPECT_EQ(std::count(view.labels.begin(), view.labels.end(), 1) > 100, true);
  const auto r = run({scan, "-o", found, "--order", "left-to-right"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The bowl is on the left, and object 0.
  const Scene s = load_scene(found);
  EXPECT_LT(s.poses[0].translation.x(), s.poses[1].translation.x());
  EXPECT_GT(s.objects[0].size(), s.objects[1].size());
}

TEST_F(SegmentTool, ErrorsNameTheFileAndLeaveNoOutput) {
  const std::string scene = path("scene.pcd");
  const auto missing = run({path("missing.pcd"), "-o", scene});
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find(path("missing.pcd")), std::string::npos) << missing.err;

  const std::string garbage = path("garbage.pcd");
  std::ofstream(garbage) << "this is not a point cloud\n";
  const auto bad = run({garbage, "-o", scene});
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find(garbage), std::string::npos) << bad.err;

  // A table with one box: the error says what was found.
  const Scan one = testing::one_box_scan();
  const std::string one_file = path("one.pcd");
  save_scan(one_file, one);
  const auto single = run({one_file, "-o", scene});
  EXPECT_EQ(single.exit_code, 1);
  EXPECT_NE(single.err.find(one_file + ": one object above the table"), std::string::npos) << single.err;
  EXPECT_FALSE(fs::exists(scene));

  const std::string scan = path("scan.pcd");
  save_scan(scan, two_boxes_scan());
  EXPECT_EQ(run({scan, "-o", scene, "--order", "biggest"}).exit_code, 2);
  EXPECT_EQ(run({scan, "-o", scene, "--camera-pose", "1", "2", "3"}).exit_code, 2);
  EXPECT_EQ(run({scan}).exit_code, 2);
  EXPECT_FALSE(fs::exists(scene));
}

}  // namespace
}  // namespace spatialrel
