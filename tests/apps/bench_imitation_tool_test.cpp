// spatialrel_bench_imitation as a user runs it to look into one case:
// --only picks the combinations by name and --scenes writes their scenes
// and each result's full report; --only that matches nothing is a usage
// error, and so is an option the imitator refuses. The dataset is a small
// generated one; one imitation runs.
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "spatialrel/io.hpp"
#include "support/fixtures.hpp"
#include "support/run_tool.hpp"

namespace spatialrel {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;
using testing::slurp;

class BenchImitationTool : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::path(::testing::TempDir()) / ("bench_imitation_tool_" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    const auto made = testing::run_tool(SPATIALREL_SYNTH_APP,
                                        {"--out", (*dir_ / "data").string(), "--seed", "3", "--scenes", "70",
                                         "--no-examples"},
                                        dir_->string());
    ASSERT_EQ(made.exit_code, 0) << made.err;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    dir_ = nullptr;
  }
  std::vector<std::string> args(const std::string& only) const {
    return {"--dataset", (*dir_ / "data").string(), "--objects", testing::source_path("data/objects"),
            "--sets", "beyond", "--solvers", "default", "--feasible", "on", "--precision", "fp32",
            "--jobs", "1", "--only", only};
  }
  static fs::path* dir_;
};

fs::path* BenchImitationTool::dir_ = nullptr;

TEST_F(BenchImitationTool, OnlyRunsTheNamedCaseAndScenesWritesItsFiles) {
  const fs::path scenes = *dir_ / "scenes";
  // One pair of shapes for the relation (the pairs are drawn from the
  // object seed): the one combination "beyond/upside down on/A+B".
  std::vector<std::string> a = args("beyond/upside down on/");
  a.insert(a.end(), {"--beyond-tests", "1", "--beyond-objects", "4", "--scenes", scenes.string(), "--csv",
                     (*dir_ / "one.csv").string()});
  const auto r = testing::run_tool(SPATIALREL_BENCH_IMITATION_APP, a, dir_->string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("1 combinations"));
  // The table of relations no class names counts the matches by the frames
  // alone beside those that count the objects' symmetries.
  EXPECT_THAT(r.out, HasSubstr("upside down on"));
  EXPECT_THAT(r.out, HasSubstr("frames"));
  // The CSV: its header and one imitation.
  const std::string csv = slurp((*dir_ / "one.csv").string());
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 2) << csv;
  EXPECT_THAT(csv, HasSubstr("beyond,upside down on,-1,-1,"));
  EXPECT_THAT(csv, HasSubstr(",default+feasible,"));
  for (const char* name : {"000-reference.pcd", "000-test.pcd", "000-default-feasible.pcd"}) {
    SCOPED_TRACE(name);
    ASSERT_TRUE(fs::is_regular_file(scenes / name));
    EXPECT_EQ(load_scene((scenes / name).string()).objects.size(), 2u);
  }
  const std::string report = slurp((scenes / "000-default-feasible.txt").string());
  EXPECT_THAT(report, StartsWith("beyond 'upside down on' with "));
  EXPECT_THAT(report, HasSubstr(", default+feasible: "));
  EXPECT_THAT(report, HasSubstr("ranked 1 '"));
  EXPECT_THAT(report, HasSubstr("stages: ranking"));
  // Nothing else was run.
  EXPECT_FALSE(fs::exists(scenes / "001-reference.pcd"));
}

TEST_F(BenchImitationTool, OnlyThatMatchesNothingIsAUsageError) {
  const auto r = testing::run_tool(SPATIALREL_BENCH_IMITATION_APP, args("no such case"), dir_->string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("--only 'no such case' matches no combination"));
}

// An option the imitator refuses is a usage error before any case runs (and
// before a dataset is generated): exit 2, the option named, no CSV written.
TEST_F(BenchImitationTool, AnOptionTheImitatorRefusesIsAUsageError) {
  const fs::path csv = *dir_ / "refused.csv";
  std::vector<std::string> a = args("beyond/");
  a.insert(a.end(), {"--first-lean-deg", "95", "--csv", csv.string()});
  const auto r = testing::run_tool(SPATIALREL_BENCH_IMITATION_APP, a, dir_->string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("first_lean_deg must be in (0, 90)"));
  EXPECT_FALSE(fs::exists(csv));
}

// The fresh set: shape family objects drawn from --object-seed, the pairs
// the placer left out counted on stderr; one imitation of it runs.
TEST_F(BenchImitationTool, FreshObjectsRunTheFreshSet) {
  const fs::path csv = *dir_ / "fresh.csv";
  const std::vector<std::string> a = {"--dataset", (*dir_ / "data").string(), "--sets", "fresh", "--fresh-objects",
                                      "6", "--object-seed", "11", "--fresh-tests", "1", "--fresh-attempts", "5",
                                      "--limit", "1", "--solvers", "default", "--feasible", "on", "--precision",
                                      "fp32", "--jobs", "1", "--csv", csv.string()};
  const auto r = testing::run_tool(SPATIALREL_BENCH_IMITATION_APP, a, dir_->string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("1 combinations"));
  EXPECT_THAT(r.err, HasSubstr("fresh pairs left out: the generator's placer could not show the relation"));
  EXPECT_THAT(r.out, HasSubstr("\nfresh objects\n"));
  const std::string lines = slurp(csv.string());
  EXPECT_EQ(std::count(lines.begin(), lines.end(), '\n'), 2) << lines;
  EXPECT_THAT(lines, HasSubstr("\nfresh,"));
}

TEST_F(BenchImitationTool, TheFreshSetWithoutObjectsIsAUsageError) {
  const auto r = testing::run_tool(SPATIALREL_BENCH_IMITATION_APP,
                                   {"--dataset", (*dir_ / "data").string(), "--sets", "fresh"}, dir_->string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("--sets fresh needs --fresh-objects N"));
}

// The number in column `column` (0: the name) of the row named `row` of the
// table that follows the line containing `title`; -1 when there is none.
double table_cell(const std::string& out, const std::string& title, const std::string& row, int column) {
  std::size_t at = out.find(title);
  if (at == std::string::npos) return -1;
  std::istringstream lines(out.substr(at));
  for (std::string line; std::getline(lines, line);) {
    std::istringstream words(line);
    std::vector<std::string> w;
    for (std::string x; words >> x;) w.push_back(x);
    if (!w.empty() && w[0] == row && static_cast<int>(w.size()) > column) return std::stod(w[column]);
  }
  return -1;
}

// --views: the reference and the test scene each seen from one camera, the
// variant run on the complete scenes, the views as seen and the views
// completed, each judged on the complete objects. In this case (a torus and
// a mug imitating a mug on a book) the imitation of the views as seen
// rests the mug's lowest seen point on the table and its real bottom ends
// up 6 mm through it; completed, the mug stays above the table.
TEST_F(BenchImitationTool, ViewsCountResultsThroughTheTable) {
  const fs::path csv = *dir_ / "views.csv";
  const std::vector<std::string> a = {"--dataset", (*dir_ / "data").string(), "--objects",
                                      testing::source_path("data/objects"), "--sets", "never-seen", "--only",
                                      "never-seen/book_coffeemug_14/torus+mug", "--solvers", "default", "--feasible",
                                      "on", "--precision", "fp32", "--jobs", "1", "--views", "--csv", csv.string()};
  const auto r = testing::run_tool(SPATIALREL_BENCH_IMITATION_APP, a, dir_->string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("1 combinations"));
  EXPECT_THAT(r.out, HasSubstr("default+feasible@completed"));
  const std::string title = "every result (complete objects in the poses returned): through the table";
  ASSERT_THAT(r.out, HasSubstr(title));
  // Columns: variant, n, through the table, its worst (mm), through the other, its worst.
  EXPECT_EQ(table_cell(r.out, title, "default+feasible", 2), 0) << r.out;
  EXPECT_EQ(table_cell(r.out, title, "default+feasible@view", 2), 1) << r.out;
  EXPECT_GT(table_cell(r.out, title, "default+feasible@view", 3), 5.0) << r.out;
  EXPECT_EQ(table_cell(r.out, title, "default+feasible@completed", 2), 0) << r.out;
  EXPECT_LT(table_cell(r.out, title, "default+feasible@completed", 3), 5.0) << r.out;
  // The completion table: the seen points alone miss much of the objects.
  EXPECT_THAT(r.out, HasSubstr("the test scenes' objects completed from their view"));
  EXPECT_GT(table_cell(r.out, "completed from their view", "none", 4),
            table_cell(r.out, "completed from their view", "columns", 4)) << r.out;
  // One CSV line per column, with the counts of the table.
  const std::string lines = slurp(csv.string());
  EXPECT_EQ(std::count(lines.begin(), lines.end(), '\n'), 4) << lines;
  EXPECT_THAT(lines, HasSubstr("through_table,through_other\n"));
  EXPECT_THAT(lines, HasSubstr("default+feasible@view,"));
}

}  // namespace
}  // namespace spatialrel
