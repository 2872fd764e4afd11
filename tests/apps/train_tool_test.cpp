// spatialrel_train and spatialrel_eval as a user runs them: Ctrl-C saves a
// checkpoint and exits with 130, --resume finishes the run, kill -9 at any
// moment loses at most one checkpoint interval and --resume still ends in
// the uninterrupted run's model, eval reads the model, and bad input fails
// with one line.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <sstream>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "spatialrel/error.hpp"
#include "spatialrel/model_file.hpp"
#include "support/run_tool.hpp"

extern char** environ;

namespace spatialrel {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

using testing::slurp;

// Starts `args` (args[0] the program) in the background with stdout to
// /dev/null and stderr to `err_file`; returns its pid (0 if it could not start).
pid_t spawn(std::vector<std::string> args, const std::string& err_file) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 2, err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, args[0].c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : 0;
}

// The last step a progress line of spatialrel_train reported ("train [...] K/N"), 0 if none.
std::uint64_t last_reported_step(const std::string& log) {
  std::uint64_t step = 0;
  for (std::size_t at = log.find("] "); at != std::string::npos; at = log.find("] ", at + 2)) {
    std::istringstream s(log.substr(at + 2, 24));
    std::uint64_t k = 0;
    char slash = 0;
    if (s >> k >> slash && slash == '/') step = k;
  }
  return step;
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
  const std::string err_file = (dir_ / "train_err.txt").string();
  const pid_t pid = spawn(args, err_file);
  ASSERT_NE(pid, 0);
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

// kill -9 gives the trainer no chance to save anything: what is on disk at
// that moment is all there is. At moments drawn at random over the steps of
// a run (a random step, then a random part of a step later, so that the
// moments fall between checkpoints on a fast machine and a slow one alike),
// the model file must be a complete, loadable checkpoint no more than one
// interval behind the last step the run reported; --resume from it must end
// in the very bytes of an uninterrupted run.
TEST_F(TrainTool, KillNineAtRandomMomentsLosesAtMostOneIntervalAndResumesBitIdentically) {
  constexpr int kIterations = 40;
  constexpr std::uint64_t kEvery = 6;
  const auto args_for = [](const std::string& model) {
    std::vector<std::string> args = train_args(model, kIterations);
    for (std::size_t i = 0; i + 1 < args.size(); ++i) {
      if (args[i] == "--checkpoint-every") args[i + 1] = std::to_string(kEvery);
    }
    // A progress line per step, so that the log says which step was done.
    args.insert(args.end(), {"--log-seconds", "0"});
    // fp32 steps: the kill moments are drawn over the whole run, and with
    // the faster bf16 steps (the default on AMX machines) the run at 32 px is
    // mostly start-up, so too few kills fall between checkpoints.
    args.insert(args.end(), {"--precision", "fp32"});
    return args;
  };
  const std::string reference_path = (dir_ / "uninterrupted.srm").string();
  const auto start = std::chrono::steady_clock::now();
  const auto ref = testing::run_tool(SPATIALREL_TRAIN_APP, args_for(reference_path), dir_.string());
  const double run_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(ref.exit_code, 0) << ref.err;
  const std::string reference = slurp(reference_path);
  ASSERT_FALSE(reference.empty());
  const double step_seconds = run_seconds / kIterations;  // an upper bound: the run includes its start-up

  std::mt19937 rng(9);  // fixed: a failure can be rerun with the same moments
  // After the first checkpoint and before the last step.
  std::uniform_int_distribution<std::uint64_t> step(kEvery + 1, kIterations - 1);
  std::uniform_real_distribution<double> part(0.0, 1.0);
  int killed_with_checkpoint = 0;
  for (int round = 0; round < 5; ++round) {
    const std::string model = (dir_ / ("killed" + std::to_string(round) + ".srm")).string();
    const std::string err_file = (dir_ / ("killed" + std::to_string(round) + "_err.txt")).string();
    std::vector<std::string> args = args_for(model);
    args.insert(args.begin(), SPATIALREL_TRAIN_APP);
    const std::uint64_t target = step(rng);
    const double delay = part(rng) * step_seconds;
    const pid_t pid = spawn(args, err_file);
    ASSERT_NE(pid, 0);
    // Wait (polling the progress log) until the run reports the target step
    // or ends; ctest's timeout catches a run that does neither.
    int status = 0;
    bool ended = false;
    while (last_reported_step(slurp(err_file)) < target) {
      if (waitpid(pid, &status, WNOHANG) == pid) {
        ended = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    if (!ended) {
      std::this_thread::sleep_for(std::chrono::duration<double>(delay));
      ASSERT_EQ(kill(pid, SIGKILL), 0);
      ASSERT_EQ(waitpid(pid, &status, 0), pid);
    }
    const std::string log = slurp(err_file);
    SCOPED_TRACE("round " + std::to_string(round) + ", killed " + std::to_string(delay) + " s after step " +
                 std::to_string(target) + " of " + std::to_string(kIterations));
    // A run that ended before the signal came is no kill; it must be the reference.
    if (WIFEXITED(status)) {
      EXPECT_EQ(WEXITSTATUS(status), 0) << log;
      EXPECT_EQ(slurp(model), reference);
      continue;
    }
    ASSERT_TRUE(WIFSIGNALED(status));
    const std::uint64_t reported = last_reported_step(log);
    std::uint64_t saved = 0;
    if (fs::exists(model)) {
      std::optional<ModelFile> checkpoint;
      try {
        checkpoint = load_model(model);
      } catch (const Error& e) {
        FAIL() << "the checkpoint on disk is not a complete model: " << e.what();
      }
      saved = checkpoint->training.iterations;
      EXPECT_EQ(saved % kEvery, 0u) << saved;
      EXPECT_LE(saved, reported);
      ++killed_with_checkpoint;
    }
    EXPECT_LE(reported - saved, kEvery) << "reported step " << reported << ", checkpoint " << saved;

    std::vector<std::string> resume = args_for(model);
    if (fs::exists(model)) resume.push_back("--resume");
    const auto r = testing::run_tool(SPATIALREL_TRAIN_APP, resume, dir_.string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(slurp(model), reference) << "the resumed model differs from the uninterrupted one";
  }
  // Every kill came after the first checkpoint; a run may still have ended
  // before its signal (the last steps are fast), which is no kill.
  EXPECT_GE(killed_with_checkpoint, 3);
}

// --pose-contrasts: the run's weights differ from one without, the model
// records the probability, and --resume with another one is refused.
TEST_F(TrainTool, PoseContrastsShapeTheWeightsAndAreRecorded) {
  const std::string with = (dir_ / "pose.srm").string(), without = (dir_ / "no_pose.srm").string();
  std::vector<std::string> args = train_args(with, 2);
  args[9] = "8";  // --batch 8: a few triplets of classes with pose changes
  args.insert(args.end(), {"--pose-contrasts", "1"});
  auto r = testing::run_tool(SPATIALREL_TRAIN_APP, args, dir_.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<std::string> plain = train_args(without, 2);
  plain[9] = "8";
  ASSERT_EQ(testing::run_tool(SPATIALREL_TRAIN_APP, plain, dir_.string()).exit_code, 0);
  const ModelFile a = load_model(with), b = load_model(without);
  EXPECT_EQ(a.settings.at("training.pose_contrasts"), "1");
  EXPECT_EQ(b.settings.at("training.pose_contrasts"), "0");
  EXPECT_FALSE((a.network.parameters().array() == b.network.parameters().array()).all());

  std::vector<std::string> resume = train_args(with, 3);
  resume[9] = "8";
  resume.insert(resume.end(), {"--pose-contrasts", "0.5", "--resume"});
  r = testing::run_tool(SPATIALREL_TRAIN_APP, resume, dir_.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("training.pose_contrasts = 1, not 0.5"));
  args[args.size() - 1] = "1.5";
  r = testing::run_tool(SPATIALREL_TRAIN_APP, args, dir_.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--pose-contrasts"));
}

// --init (fine-tuning): the run starts from the given model's weights and
// distance mean with a fresh optimiser at step 0. Zero steps copy the
// weights; steps move them away from both the source and a run from the
// seed; the checkpoint records the source, so --resume without --init is
// refused; a model of another resolution is refused with its name.
TEST_F(TrainTool, InitFineTunesFromAnotherModel) {
  const std::string source = (dir_ / "init_source.srm").string();
  ASSERT_EQ(testing::run_tool(SPATIALREL_TRAIN_APP, train_args(source, 4), dir_.string()).exit_code, 0);
  const ModelFile src = load_model(source);
  ASSERT_EQ(src.training.iterations, 4u);

  const std::string copy = (dir_ / "init_copy.srm").string();
  std::vector<std::string> args = train_args(copy, 0);
  args.insert(args.end(), {"--init", source, "--seed", "7"});
  auto r = testing::run_tool(SPATIALREL_TRAIN_APP, args, dir_.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const ModelFile copied = load_model(copy);
  EXPECT_EQ(copied.training.iterations, 0u);
  EXPECT_TRUE((copied.network.parameters().array() == src.network.parameters().array()).all());
  EXPECT_EQ(copied.network.distance_mean(), src.network.distance_mean());
  EXPECT_EQ(copied.settings.at("training.init"), "init_source.srm");
  EXPECT_THAT(copied.settings.at("training.init_from"), HasSubstr("4 steps"));

  const std::string tuned = (dir_ / "init_tuned.srm").string();
  args = train_args(tuned, 3);
  args.insert(args.end(), {"--init", source, "--seed", "7"});
  r = testing::run_tool(SPATIALREL_TRAIN_APP, args, dir_.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string fresh = (dir_ / "init_fresh.srm").string();
  std::vector<std::string> fresh_args = train_args(fresh, 3);
  fresh_args.insert(fresh_args.end(), {"--seed", "7"});
  ASSERT_EQ(testing::run_tool(SPATIALREL_TRAIN_APP, fresh_args, dir_.string()).exit_code, 0);
  const Eigen::VectorXf t = load_model(tuned).network.parameters();
  EXPECT_EQ(load_model(tuned).training.iterations, 3u);
  EXPECT_GT((t - src.network.parameters()).norm(), 0.0f);
  // Adam's three steps move each weight by at most about 3 lr: the tuned
  // weights stay near the source's, far from a network initialised afresh.
  EXPECT_LT((t - src.network.parameters()).norm(), 0.5f * (t - load_model(fresh).network.parameters()).norm());

  std::vector<std::string> resume = train_args(tuned, 5);
  resume.insert(resume.end(), {"--seed", "7", "--resume"});
  r = testing::run_tool(SPATIALREL_TRAIN_APP, resume, dir_.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("training.init = init_source.srm, not none"));
  resume.insert(resume.end(), {"--init", source});
  r = testing::run_tool(SPATIALREL_TRAIN_APP, resume, dir_.string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(load_model(tuned).training.iterations, 5u);

  args = train_args((dir_ / "init_bad.srm").string(), 1);
  args[11] = "48";  // --resolution 48 against the source's 32
  args.insert(args.end(), {"--init", source});
  r = testing::run_tool(SPATIALREL_TRAIN_APP, args, dir_.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("init_source.srm"));
  EXPECT_FALSE(fs::exists(dir_ / "init_bad.srm"));
}

// --metric-span trains a model whose projection keeps absolute size; the
// model records it, and fine-tuning or resuming keeps it.
TEST_F(TrainTool, MetricSpanIsRecordedAndKept) {
  const std::string model = (dir_ / "metric.srm").string();
  std::vector<std::string> args = train_args(model, 2);
  args.insert(args.end(), {"--metric-span", "0.6", "--seed", "5"});
  auto r = testing::run_tool(SPATIALREL_TRAIN_APP, args, dir_.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(load_model(model).projection.metric_span, 0.6);
  // The same run at the scene's own scale learns other weights.
  const std::string own = (dir_ / "own_scale.srm").string();
  std::vector<std::string> own_args = train_args(own, 2);
  own_args.insert(own_args.end(), {"--seed", "5"});
  ASSERT_EQ(testing::run_tool(SPATIALREL_TRAIN_APP, own_args, dir_.string()).exit_code, 0);
  EXPECT_EQ(load_model(own).projection.metric_span, 0.0);
  EXPECT_GT((load_model(own).network.parameters() - load_model(model).network.parameters()).norm(), 0.0f);
  // Fine-tuning takes the model's span, or the one asked for: a model of
  // the scene's own scale warm-starts a metric one, the same weights at
  // step 0.
  std::vector<std::string> tune = train_args((dir_ / "metric_tuned.srm").string(), 1);
  tune.insert(tune.end(), {"--init", model});
  ASSERT_EQ(testing::run_tool(SPATIALREL_TRAIN_APP, tune, dir_.string()).exit_code, 0);
  EXPECT_EQ(load_model((dir_ / "metric_tuned.srm").string()).projection.metric_span, 0.6);
  tune = train_args((dir_ / "own_to_metric.srm").string(), 0);
  tune.insert(tune.end(), {"--init", own, "--metric-span", "0.3"});
  r = testing::run_tool(SPATIALREL_TRAIN_APP, tune, dir_.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const ModelFile warm = load_model((dir_ / "own_to_metric.srm").string());
  EXPECT_EQ(warm.projection.metric_span, 0.3);
  EXPECT_EQ(warm.settings.at("training.metric_span"), "0.3");
  EXPECT_TRUE((warm.network.parameters().array() == load_model(own).network.parameters().array()).all());
  // Resuming the metric run without the flag: the checkpoint's projection
  // differs from the options'.
  std::vector<std::string> resume = train_args(model, 3);
  resume.insert(resume.end(), {"--seed", "5", "--resume"});
  r = testing::run_tool(SPATIALREL_TRAIN_APP, resume, dir_.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("training.metric_span = 0.6, not 0"));
  r = testing::run_tool(SPATIALREL_TRAIN_APP, {"--dataset", (dir_ / "ds").string(), "--out",
                                               (dir_ / "neg.srm").string(), "--metric-span", "-1"},
                        dir_.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--metric-span"));
}

// Several --dataset train on their scenes as one dataset: the same weights
// as training on a folder holding both.
TEST_F(TrainTool, SeveralDatasetsTrainAsTheirJoinedFolder) {
  const fs::path other = dir_ / "random", joined = dir_ / "joined";
  auto r = testing::run_tool(SPATIALREL_SYNTH_APP,
                             {"--out", other.string(), "--seed", "4", "--scenes", "14", "--random-objects", "14",
                              "--splits", "1", "--spacing", "0.004", "--no-examples"},
                             dir_.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  fs::create_directories(joined);
  fs::copy(dir_ / "ds/objects", joined / "objects", fs::copy_options::recursive);
  fs::copy(other / "objects", joined / "objects", fs::copy_options::recursive);
  fs::copy_file(dir_ / "ds/label_names.txt", joined / "label_names.txt");
  for (const char* table : {"labels.tsv", "scenes.txt"}) {
    const std::string rows = slurp((other / table).string());
    std::ofstream((joined / table).string()) << slurp((dir_ / "ds" / table).string())
                                             << rows.substr(rows.find('\n') + 1);
  }
  auto args = [&](const std::vector<std::string>& datasets, const std::string& model) {
    std::vector<std::string> a;
    for (const auto& d : datasets) a.insert(a.end(), {"--dataset", d});
    a.insert(a.end(), {"--all", "--out", model, "--iterations", "3", "--batch", "2", "--resolution", "32",
                       "--optimizer", "adam", "--threads", "1", "--same-objects", "0.5"});
    return a;
  };
  const std::string two = (dir_ / "two.srm").string(), one = (dir_ / "one.srm").string();
  r = testing::run_tool(SPATIALREL_TRAIN_APP, args({(dir_ / "ds").string(), other.string()}, two), dir_.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("training on 42 scenes"));
  r = testing::run_tool(SPATIALREL_TRAIN_APP, args({joined.string()}, one), dir_.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const ModelFile a = load_model(two), b = load_model(one);
  EXPECT_TRUE((a.network.parameters().array() == b.network.parameters().array()).all());
  EXPECT_EQ(a.training.dataset, "ds+random all");
  // A split belongs to one dataset; an object in two is refused by name.
  std::vector<std::string> split = args({(dir_ / "ds").string(), other.string()}, (dir_ / "x.srm").string());
  split[4] = "--split=1";
  r = testing::run_tool(SPATIALREL_TRAIN_APP, split, dir_.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--split K needs one --dataset"));
  r = testing::run_tool(SPATIALREL_TRAIN_APP, args({(dir_ / "ds").string(), joined.string()}, (dir_ / "x.srm").string()),
                        dir_.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr(joined.string()));
  EXPECT_THAT(r.err, HasSubstr("is in an earlier dataset too"));
  EXPECT_FALSE(fs::exists(dir_ / "x.srm"));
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
