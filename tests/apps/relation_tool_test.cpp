// spatialrel_relation as a user runs it: the oracle's report and, with
// --feasibility, the feasibility verdict of assess_feasibility.
#include <filesystem>

#include <gtest/gtest.h>

#include "spatialrel/io.hpp"
#include "support/run_tool.hpp"
#include "support/scaled_scene.hpp"
#include "synth/catalog.hpp"

namespace spatialrel {
namespace {

namespace fs = std::filesystem;

// A 20 x 20 x 10 cm block at the origin and an 8 cm cube above it, its
// bottom `gap` above the block's top.
Scene cube_over_block(double gap) {
  Scene s;
  s.objects[0].name = "block";
  s.objects[0].points = sample_surface(synth::make_box({0.2, 0.2, 0.1}), 0.004, 1);
  s.objects[1].name = "cube";
  s.objects[1].points = sample_surface(synth::make_box({0.08, 0.08, 0.08}), 0.004, 2);
  s.poses[0].translation = Eigen::Vector3d(0, 0, 0.05);
  s.poses[1].translation = Eigen::Vector3d(0.02, 0, 0.1 + gap + 0.04);
  return s;
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::string line;
  for (char c : text) {
    if (c == '\n') {
      out.push_back(line);
      line.clear();
    } else {
      line += c;
    }
  }
  if (!line.empty()) out.push_back(line);
  return out;
}

class RelationTool : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("spatialrel_relation_tool_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string scene_file(const std::string& name, const Scene& s) {
    const std::string p = (dir_ / name).string();
    save_scene(p, s);
    return p;
  }
  testing::ToolResult run(const std::vector<std::string>& args) {
    return testing::run_tool(SPATIALREL_RELATION_APP, args, dir_.string());
  }
  fs::path dir_;
};

TEST_F(RelationTool, BriefReportWithAndWithoutFeasibility) {
  const std::string stack = scene_file("stack.pcd", cube_over_block(0.0005));
  const auto plain = run({stack, "--brief"});
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  const auto two = lines(plain.out);
  ASSERT_EQ(two.size(), 2u) << plain.out;
  EXPECT_EQ(two[0].rfind("on_top (base: object 0): ", 0), 0u) << plain.out;  // as --help says
  EXPECT_EQ(two[1], "plausible") << plain.out;

  const auto judged = run({stack, "--brief", "--feasibility"});
  ASSERT_EQ(judged.exit_code, 0) << judged.err;
  const auto three = lines(judged.out);
  ASSERT_EQ(three.size(), 3u) << judged.out;
  EXPECT_EQ(three[0], two[0]);
  EXPECT_EQ(three[2], "feasibility: feasible") << judged.out;

  // 3 cm above the block: it falls in the simulation, and the report says
  // which object and by how much.
  const std::string floating = scene_file("floating.pcd", cube_over_block(0.03));
  const auto fell = run({floating, "--brief", "--feasibility"});
  ASSERT_EQ(fell.exit_code, 0) << fell.err;
  const auto l = lines(fell.out);
  ASSERT_EQ(l.size(), 3u) << fell.out;
  EXPECT_EQ(l[2].rfind("feasibility: infeasible: ", 0), 0u) << fell.out;
  EXPECT_NE(l[2].find("object 1"), std::string::npos) << fell.out;
  EXPECT_NE(l[2].find("floating"), std::string::npos) << fell.out;

  // The full report starts with "relation: NAME" and ends with the
  // feasibility report's values.
  const auto full = run({stack, "--feasibility"});
  ASSERT_EQ(full.exit_code, 0) << full.err;
  EXPECT_EQ(full.out.rfind("relation: on_top\n", 0), 0u) << full.out;
  EXPECT_NE(full.out.find("\nfeasibility: feasible\n"), std::string::npos) << full.out;
  EXPECT_NE(full.out.find("simulated "), std::string::npos) << full.out;
}

// A scene in millimetres read as metres is refused, naming the file; with
// --units mm it is converted on load and judged as the scene in metres.
TEST_F(RelationTool, MillimetreScenesNeedTheirUnit) {
  const Scene s = cube_over_block(0.0005);
  const std::string metres = scene_file("stack.pcd", s);
  const std::string mm = scene_file("stack_mm.pcd", testing::scaled(s, 1000));
  const auto refused = run({mm, "--brief"});
  EXPECT_EQ(refused.exit_code, 1) << refused.err;
  EXPECT_NE(refused.err.find(mm), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("--units mm"), std::string::npos) << refused.err;
  EXPECT_TRUE(refused.out.empty()) << refused.out;
  const auto converted = run({mm, "--brief", "--units", "mm"});
  ASSERT_EQ(converted.exit_code, 0) << converted.err;
  const auto expected = run({metres, "--brief"});
  ASSERT_EQ(expected.exit_code, 0) << expected.err;
  EXPECT_EQ(lines(converted.out)[0].rfind("on_top (base: object 0): ", 0), 0u) << converted.out;
  EXPECT_EQ(lines(expected.out)[0].rfind("on_top (base: object 0): ", 0), 0u) << expected.out;
  EXPECT_EQ(lines(converted.out)[1], lines(expected.out)[1]);
}

TEST_F(RelationTool, MissingSceneFailsWithOneLine) {
  const auto r = run({(dir_ / "nope.pcd").string(), "--feasibility"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("nope.pcd"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

}  // namespace
}  // namespace spatialrel
