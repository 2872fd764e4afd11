// scripts/cross_validate.sh end to end on a tiny dataset (2 splits of each
// kind, 3 steps at 32 px): Table I is written with a row per kind, a second
// run skips the finished splits, an interrupted split resumes into the
// model of an uninterrupted one, and (with MPI) ranks over splits give the
// same models as one split after another.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "spatialrel/model_file.hpp"
#include "support/fixtures.hpp"
#include "support/run_tool.hpp"

namespace spatialrel {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

using testing::slurp;

class CrossValidate : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ::setenv("SPATIALREL_BUILD_DIR", SPATIALREL_BINARY_DIR, 1);
    ::setenv("SPLITS", "1-2", 1);
    ::setenv("KINDS", "random object", 1);
    ::setenv("ITERATIONS", "3", 1);
    ::setenv("BATCH", "2", 1);
    ::setenv("RESOLUTION", "32", 1);
    ::setenv("THREADS", "1", 1);
    ::setenv("MPIRUN_ARGS", "--oversubscribe", 1);
    dir_ = fs::path(::testing::TempDir()) / ("cross_validate_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    const auto r = testing::run_tool(std::string(SPATIALREL_BINARY_DIR) + "/apps/spatialrel_synth",
                                     {"--out", (dir_ / "ds").string(), "--seed", "3", "--scenes",
                                      "42", "--splits", "2", "--no-examples"},
                                     dir_.string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static testing::ToolResult run(const std::string& work) {
    return testing::run_tool("bash",
                             {testing::source_path("scripts/cross_validate.sh"),
                              (dir_ / "ds").string(), (dir_ / work).string()},
                             dir_.string());
  }
  // The same with TABLE_ONLY=1: the table of what is finished, no training.
  static testing::ToolResult run_table_only(const std::string& work) {
    ::setenv("TABLE_ONLY", "1", 1);
    auto r = run(work);
    ::unsetenv("TABLE_ONLY");
    return r;
  }
  static fs::path dir_;
};
fs::path CrossValidate::dir_;

void expect_same_weights(const fs::path& a, const fs::path& b) {
  EXPECT_TRUE((load_model(a.string()).network.parameters().array() ==
               load_model(b.string()).network.parameters().array()).all())
      << a << " and " << b << " differ";
}

TEST_F(CrossValidate, WritesTableOneSkipsFinishedSplitsAndResumes) {
  ::setenv("PARALLEL", "none", 1);
  const auto r = run("seq");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const std::string table = slurp(dir_ / "seq" / "table1.md");
  EXPECT_THAT(table, HasSubstr("| learned 3-out-of-5 | learned 5-out-of-5 | baseline 3-out-of-5"));
  EXPECT_THAT(table, HasSubstr("| 2 random splits |"));
  EXPECT_THAT(table, HasSubstr("| 2 object-disjoint splits |"));
  EXPECT_THAT(table, ::testing::ContainsRegex("\\| [0-9.]+ ± [0-9.]+ % \\| [0-9.]+ ± [0-9.]+ % \\|"));
  EXPECT_THAT(slurp(dir_ / "seq" / "eval-object.txt"), HasSubstr("mean   learned 3-out-of-5"));
  for (const char* kind : {"random", "object"}) {
    for (int k = 1; k <= 2; ++k) {
      const fs::path model = dir_ / "seq" / kind / ("model-" + std::to_string(k) + ".srm");
      EXPECT_EQ(load_model(model.string()).training.iterations, 3u) << model;
    }
  }
  // Again: nothing to train, the same table.
  const auto again = run("seq");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(std::count(again.out.begin(), again.out.end(), '\n') -
                std::count(table.begin(), table.end(), '\n'),
            4)
      << again.out;  // four "skipped" lines, then the table
  EXPECT_THAT(again.out, HasSubstr("random split 2: finished earlier, skipped"));

  // The table comes from each split's own evaluation, so it needs no model
  // once a split is finished; TABLE_ONLY=1 tables what is finished so far.
  EXPECT_THAT(slurp(dir_ / "seq" / "object" / "eval-2.txt"), HasSubstr("confusion of the learned metric"));
  fs::remove(dir_ / "seq" / "object" / "model-2.srm");
  fs::remove(dir_ / "seq" / "random" / "model-2.done");
  const auto partial = run_table_only("seq");
  ASSERT_EQ(partial.exit_code, 0) << partial.err;
  EXPECT_THAT(partial.out, HasSubstr("| 1 of 2 random splits |"));
  EXPECT_THAT(partial.out, HasSubstr("| 2 object-disjoint splits |"));
  EXPECT_THAT(partial.out, HasSubstr("Nothing trained by this invocation (TABLE_ONLY=1)."));
  EXPECT_THAT(partial.out, Not(HasSubstr(": training")));
  // The two object rows, with and without the model file, agree.
  const auto object_row = [](const std::string& t) {
    const auto b = t.find("| 2 object-disjoint splits |");
    return b == std::string::npos ? std::string() : t.substr(b, t.find('\n', b) - b);
  };
  EXPECT_EQ(object_row(partial.out), object_row(table));
  // The last split of the last kind unfinished (the loops end on it).
  fs::remove(dir_ / "seq" / "object" / "model-2.done");
  const auto partial2 = run_table_only("seq");
  ASSERT_EQ(partial2.exit_code, 0) << partial2.err;
  EXPECT_THAT(partial2.out, HasSubstr("| 1 of 2 object-disjoint splits |"));

  // An interrupted split: 2 of 3 steps trained, no .done; the next run
  // resumes it into the uninterrupted model.
  ::setenv("ITERATIONS", "2", 1);
  ::setenv("SPLITS", "1", 1);
  ::setenv("KINDS", "random", 1);
  ASSERT_EQ(run("part").exit_code, 0);
  fs::remove(dir_ / "part" / "random" / "model-1.done");
  ::setenv("ITERATIONS", "3", 1);
  const auto resumed = run("part");
  ::setenv("SPLITS", "1-2", 1);
  ::setenv("KINDS", "random object", 1);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_THAT(resumed.out, HasSubstr("random split 1: training (resuming)"));
  expect_same_weights(dir_ / "part" / "random" / "model-1.srm",
                      dir_ / "seq" / "random" / "model-1.srm");
}

TEST_F(CrossValidate, BadArgumentsFail) {
  const auto none = testing::run_tool("bash", {testing::source_path("scripts/cross_validate.sh")},
                                      dir_.string());
  EXPECT_EQ(none.exit_code, 2);
  const auto missing = testing::run_tool(
      "bash", {testing::source_path("scripts/cross_validate.sh"), (dir_ / "nothing").string(),
               (dir_ / "w").string()},
      dir_.string());
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_THAT(missing.err, HasSubstr("not a dataset"));
}

#ifdef SPATIALREL_TEST_MPI
TEST_F(CrossValidate, RanksOverSplitsGiveTheModelsOfOneSplitAfterAnother) {
  ::setenv("PARALLEL", "splits", 1);
  ::setenv("PROCS", "2", 1);
  const auto r = run("ranks");
  ::setenv("PARALLEL", "none", 1);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const auto s = run("seq2");
  ASSERT_EQ(s.exit_code, 0) << s.out << s.err;
  for (const char* kind : {"random", "object"}) {
    for (int k = 1; k <= 2; ++k) {
      const std::string name = "model-" + std::to_string(k) + ".srm";
      expect_same_weights(dir_ / "ranks" / kind / name, dir_ / "seq2" / kind / name);
    }
  }
  // Rank 0 trained split 1 of each kind, rank 1 split 2, each as a job of
  // one process (not as a member of the script's job).
  EXPECT_THAT(slurp(dir_ / "ranks" / "random" / "train-1.log"),
              HasSubstr("1 process (not under mpirun)"));
  EXPECT_THAT(slurp(dir_ / "ranks" / "object" / "train-2.log"),
              HasSubstr("1 process (not under mpirun)"));

  // Data-parallel splits: mpirun -np 2 per split, the same model again.
  ::setenv("PARALLEL", "data", 1);
  ::setenv("SPLITS", "1", 1);
  ::setenv("KINDS", "random", 1);
  const auto d = run("data");
  ::setenv("PARALLEL", "none", 1);
  ::setenv("SPLITS", "1-2", 1);
  ::setenv("KINDS", "random object", 1);
  ASSERT_EQ(d.exit_code, 0) << d.out << d.err;
  EXPECT_THAT(slurp(dir_ / "data" / "random" / "train-1.log"), HasSubstr("2 processes (MPI)"));
  expect_same_weights(dir_ / "data" / "random" / "model-1.srm",
                      dir_ / "seq2" / "random" / "model-1.srm");
}
#endif

}  // namespace
}  // namespace spatialrel
