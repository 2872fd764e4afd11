// spatialrel_synth --objects as a user runs it: meshes in any orientation
// and unit, the classes the objects cannot show listed (exit 0), and clear
// failures: a mesh file that cannot be read or an absurd size (exit 1, the
// file named), --fit with --units (exit 2).
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "support/run_tool.hpp"

namespace spatialrel {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

// A box of sides (x, y, z) as OBJ text, its corner at the origin.
std::string box_obj(double x, double y, double z) {
  std::ostringstream o;
  for (int i = 0; i < 8; ++i) o << "v " << x * (i & 1) << " " << y * ((i >> 1) & 1) << " " << z * ((i >> 2) & 1) << "\n";
  o << "f 1 3 2\nf 2 3 4\nf 5 6 7\nf 6 8 7\nf 1 2 5\nf 2 6 5\nf 3 7 4\nf 4 7 8\nf 1 5 3\nf 3 5 7\nf 2 4 6\nf 4 8 6\n";
  return o.str();
}

class SynthTool : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           (std::string("synth_tool_") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "objects");
  }
  void TearDown() override { fs::remove_all(dir_); }
  void write(const std::string& rel, const std::string& text) const {
    fs::create_directories((dir_ / rel).parent_path());
    std::ofstream(dir_ / rel) << text;
  }
  std::string path(const std::string& rel) const { return (dir_ / rel).string(); }
  testing::ToolResult run(std::vector<std::string> args) const {
    for (const char* a : {"--scenes", "24", "--splits", "2", "--no-examples"}) args.emplace_back(a);
    return testing::run_tool(SPATIALREL_SYNTH_APP, args, dir_.string());
  }
  fs::path dir_;
};

TEST_F(SynthTool, ListsTheClassesTwoBoxesCannotShowAndSucceeds) {
  // In millimetres, kept at their size.
  write("objects/crate.obj", box_obj(80, 80, 80));
  write("objects/block.obj", box_obj(40, 40, 40));
  const auto r = run({"--out", path("out"), "--objects", path("objects"), "--units", "0.001"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_THAT(r.out, HasSubstr("classes left out (3):"));
  EXPECT_THAT(r.out, HasSubstr("  inside: no object is a container"));
  EXPECT_THAT(r.out, HasSubstr("  inclined: "));
  EXPECT_THAT(r.out, Not(HasSubstr("  on_top: ")));
  EXPECT_THAT(r.out, HasSubstr("crate: upright on the file's (0.00, 0.00, -1.00) of 6 stable rests"));
  const std::string info = testing::slurp(dir_ / "out" / "objects_info.json");
  EXPECT_THAT(info, HasSubstr("\"classes_left_out\""));
  EXPECT_THAT(info, HasSubstr("\"inside_inclined\""));
  EXPECT_THAT(info, HasSubstr("\"units_m\": 0.001"));
  EXPECT_TRUE(fs::exists(dir_ / "out" / "labels.tsv"));
}

TEST_F(SynthTool, AMeshGivenOnItsTipIsStoodOnItsBase) {
  // A square pyramid, 10 cm wide and 6 cm high, given standing on its tip
  // (its base on top, at z = 6 cm), and a cube.
  write("objects/pyramid.obj",
        "v 0 0 0\nv -0.05 -0.05 0.06\nv 0.05 -0.05 0.06\nv 0.05 0.05 0.06\nv -0.05 0.05 0.06\n"
        "f 1 3 2\nf 1 4 3\nf 1 5 4\nf 1 2 5\nf 2 3 4\nf 2 4 5\n");
  write("objects/cube.obj", box_obj(0.1, 0.1, 0.1));
  const auto r = run({"--out", path("out"), "--objects", path("objects"), "--units", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  // Down is the file's +z: it stands on its base.
  EXPECT_THAT(r.out, HasSubstr("pyramid: upright on the file's (0.00, 0.00, 1.00)"));
}

TEST_F(SynthTool, AnUnreadableMeshOrAnAbsurdSizeFailsNamingTheFile) {
  write("objects/box.obj", box_obj(60, 40, 30));
  write("objects/box2.obj", box_obj(30, 30, 30));
  // Millimetres read as metres: 60 m long.
  auto r = run({"--out", path("out"), "--objects", path("objects"), "--units", "1"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("box.obj"));
  EXPECT_THAT(r.err, HasSubstr("--units"));
  EXPECT_FALSE(fs::exists(dir_ / "out" / "labels.tsv"));
  // A file that is no mesh.
  write("objects/broken.obj", "this is not an OBJ file\nf 1 2 3\n");
  r = run({"--out", path("out"), "--objects", path("objects")});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("broken.obj"));
  // --fit and --units exclude each other.
  r = run({"--out", path("out"), "--objects", path("objects"), "--fit", "0.1", "--units", "0.001"});
  EXPECT_EQ(r.exit_code, 2);
}

}  // namespace
}  // namespace spatialrel
