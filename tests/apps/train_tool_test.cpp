// spatialrel_train and spatialrel_eval as a user runs them: Ctrl-C saves a
// checkpoint and exits with 130, --resume finishes the run, eval reads the
// model, and bad input fails with one line.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "spatialrel/model_file.hpp"
#include "support/run_tool.hpp"

extern char** environ;

namespace spatialrel {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class TrainTool : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // One folder per process: CTest runs the tests of this suite in parallel.
    dir_ = fs::path(::testing::TempDir()) / ("train_tool_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    const auto r = testing::run_tool(SPATIALREL_SYNTH_APP,
                                     {"--out", (dir_ / "ds").string(), "--seed", "3", "--scenes",
                                      "28", "--splits", "1", "--no-examples"},
                                     dir_.string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static std::vector<std::string> train_args(const std::string& model, int iterations) {
    return {"--dataset", (dir_ / "ds").string(), "--split", "1", "--out", model, "--iterations",
            std::to_string(iterations), "--batch", "2", "--resolution", "32",
            "--optimizer", "adam", "--checkpoint-every", "1000", "--threads", "1"};
  }
  static fs::path dir_;
};
fs::path TrainTool::dir_;

TEST_F(TrainTool, CtrlCSavesACheckpointAndResumeFinishes) {
  const std::string model = (dir_ / "m.srm").string();
  std::vector<std::string> args = train_args(model, 100000);
  args.insert(args.begin(), SPATIALREL_TRAIN_APP);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string err_file = (dir_ / "train_err.txt").string();
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 2, err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, args[0].c_str(), &actions, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  // Wait until training runs (the first progress line), then press Ctrl-C.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (slurp(err_file).find("train [") == std::string::npos &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_EQ(kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << slurp(err_file);
  EXPECT_EQ(WEXITSTATUS(status), 130) << slurp(err_file);
  EXPECT_THAT(slurp(err_file), HasSubstr("--resume"));
  const ModelFile saved = load_model(model);
  EXPECT_GE(saved.training.iterations, 1u);
  EXPECT_LT(saved.training.iterations, 100000u);
  ASSERT_TRUE(saved.optimizer.has_value());

  // Resume to a few steps more and finish normally.
  std::vector<std::string> more = train_args(model, static_cast<int>(saved.training.iterations) + 3);
  more.push_back("--resume");
  const auto r = testing::run_tool(SPATIALREL_TRAIN_APP, more, dir_.string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(load_model(model).training.iterations, saved.training.iterations + 3);
  // Resuming with an option that shapes the weights changed is refused.
  std::vector<std::string> other = train_args(model, static_cast<int>(saved.training.iterations) + 6);
  other.insert(other.end(), {"--resume", "--triplets", "batch-all"});
  const auto refused = testing::run_tool(SPATIALREL_TRAIN_APP, other, dir_.string());
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_THAT(refused.err, HasSubstr("training.triplets = sampled, not batch-all"));
  EXPECT_EQ(load_model(model).training.iterations, saved.training.iterations + 3);
  // The model evaluates.
  const auto e = testing::run_tool(SPATIALREL_EVAL_APP,
                                   {"--dataset", (dir_ / "ds").string(), "--model", model,
                                    "--splits", "1", "--plot", (dir_ / "plot.png").string()},
                                   dir_.string());
  EXPECT_EQ(e.exit_code, 0) << e.err;
  EXPECT_THAT(e.out, HasSubstr("learned 3-out-of-5"));
  EXPECT_TRUE(fs::exists(dir_ / "plot.png"));
  // Every scene as one test set (a model trained elsewhere).
  const auto all = testing::run_tool(SPATIALREL_EVAL_APP,
                                     {"--dataset", (dir_ / "ds").string(), "--model", model,
                                      "--all-scenes"},
                                     dir_.string());
  EXPECT_EQ(all.exit_code, 0) << all.err;
  EXPECT_THAT(all.out, HasSubstr("  all      28"));
}

TEST_F(TrainTool, BadInputFailsWithOneLine) {
  const std::string model = (dir_ / "bad.srm").string();
  std::vector<std::string> args = train_args(model, 3);
  args[1] = (dir_ / "no_such_dataset").string();
  auto r = testing::run_tool(SPATIALREL_TRAIN_APP, args, dir_.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("no_such_dataset"));
  EXPECT_FALSE(fs::exists(model));
  // --resume of a file that is not a model.
  std::ofstream(dir_ / "junk.srm") << "not a model";
  args = train_args((dir_ / "junk.srm").string(), 3);
  args.push_back("--resume");
  r = testing::run_tool(SPATIALREL_TRAIN_APP, args, dir_.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("junk.srm"));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  // Usage errors.
  args = train_args(model, 3);
  args.push_back("--loss");
  args.push_back("hinge2");
  EXPECT_EQ(testing::run_tool(SPATIALREL_TRAIN_APP, args, dir_.string()).exit_code, 2);
  EXPECT_EQ(testing::run_tool(SPATIALREL_EVAL_APP, {"--dataset", (dir_ / "ds").string()},
                              dir_.string()).exit_code, 2);
  r = testing::run_tool(SPATIALREL_EVAL_APP,
                        {"--dataset", (dir_ / "ds").string(), "--model",
                         (dir_ / "missing{split}.srm").string()},
                        dir_.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("missing1.srm"));
}

}  // namespace
}  // namespace spatialrel
