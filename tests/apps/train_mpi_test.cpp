// spatialrel_train under mpirun: two processes give the model of
// one, bit for bit, in fp32 and bf16; a run stopped and resumed under MPI
// ends in the same model; the first line names the processes. Built when
// the tools are built with MPI (SPATIALREL_MPI). Open MPI refuses root
// unless told otherwise: CI runs as root, so the test allows it.
#include <cstdlib>
#include <filesystem>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "spatialrel/model_file.hpp"
#include "support/run_tool.hpp"

namespace spatialrel {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;

class TrainMpi : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ::setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
    ::setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
    dir_ = fs::path(::testing::TempDir()) / ("train_mpi_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    const auto r = testing::run_tool(SPATIALREL_SYNTH_APP,
                                     {"--out", (dir_ / "ds").string(), "--seed", "3", "--scenes",
                                      "28", "--splits", "1", "--no-examples"},
                                     dir_.string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  // mpirun -np N spatialrel_train ... (N = 0: the tool without mpirun).
  static testing::ToolResult train(int processes, const std::string& model, int iterations,
                                   const std::string& precision,
                                   std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {
        "--dataset", (dir_ / "ds").string(), "--split", "1", "--out", model, "--iterations",
        std::to_string(iterations), "--batch", "4", "--resolution", "32", "--triplets",
        "batch-all", "--precision", precision, "--checkpoint-every", "1000", "--threads", "1",
        "--log-seconds", "0"};
    args.insert(args.end(), extra.begin(), extra.end());
    if (processes == 0) return testing::run_tool(SPATIALREL_TRAIN_APP, args, dir_.string());
    std::vector<std::string> mpi = {"--oversubscribe", "--bind-to", "none", "-np",
                                    std::to_string(processes), SPATIALREL_TRAIN_APP};
    mpi.insert(mpi.end(), args.begin(), args.end());
    return testing::run_tool(SPATIALREL_MPIEXEC, mpi, dir_.string());
  }
  static fs::path dir_;
};
fs::path TrainMpi::dir_;

void expect_same_model(const std::string& a, const std::string& b) {
  const ModelFile x = load_model(a), y = load_model(b);
  EXPECT_EQ(x.training.iterations, y.training.iterations);
  EXPECT_TRUE((x.network.parameters().array() == y.network.parameters().array()).all())
      << a << " and " << b << " differ by "
      << (x.network.parameters() - y.network.parameters()).norm();
  ASSERT_TRUE(x.optimizer && y.optimizer);
  EXPECT_TRUE((x.optimizer->first_moment().array() == y.optimizer->first_moment().array()).all());
  EXPECT_EQ(x.network.distance_mean(), y.network.distance_mean());
}

class TrainMpiPrecision : public TrainMpi, public ::testing::WithParamInterface<const char*> {};

TEST_P(TrainMpiPrecision, TwoProcessesGiveTheModelOfOne) {
  const std::string p = GetParam();
  const std::string one = (dir_ / ("one_" + p + ".srm")).string();
  const std::string two = (dir_ / ("two_" + p + ".srm")).string();
  const std::string plain = (dir_ / ("plain_" + p + ".srm")).string();
  const auto r1 = train(1, one, 6, p);
  ASSERT_EQ(r1.exit_code, 0) << r1.err;
  EXPECT_THAT(r1.err, StartsWith("1 process (MPI)"));
  const auto r2 = train(2, two, 6, p);
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  EXPECT_THAT(r2.err, StartsWith("2 processes (MPI)"));
  // One progress bar and one "wrote" line: rank 0's.
  EXPECT_EQ(r2.out, "wrote " + two + " (6 steps)\n");
  const auto r0 = train(0, plain, 6, p);
  ASSERT_EQ(r0.exit_code, 0) << r0.err;
  EXPECT_THAT(r0.err, StartsWith("1 process (not under mpirun)"));
  expect_same_model(one, two);
  expect_same_model(one, plain);
  // Another seed trains another model (the comparison can fail).
  const std::string other = (dir_ / ("other_" + p + ".srm")).string();
  ASSERT_EQ(train(2, other, 6, p, {"--seed", "2"}).exit_code, 0);
  EXPECT_FALSE((load_model(other).network.parameters().array() ==
                load_model(two).network.parameters().array()).all());
}

INSTANTIATE_TEST_SUITE_P(Precision, TrainMpiPrecision, ::testing::Values("fp32", "bf16"));

TEST_F(TrainMpi, ResumeUnderMpiEndsInTheUninterruptedModel) {
  const std::string straight = (dir_ / "straight.srm").string();
  const std::string resumed = (dir_ / "resumed.srm").string();
  ASSERT_EQ(train(1, straight, 6, "bf16").exit_code, 0);
  ASSERT_EQ(train(2, resumed, 3, "bf16").exit_code, 0);
  EXPECT_EQ(load_model(resumed).training.iterations, 3u);
  const auto r = train(2, resumed, 6, "bf16", {"--resume"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("from step 3 to 6"));
  expect_same_model(straight, resumed);
}

TEST_F(TrainMpi, AFailureOnEveryRankEndsTheJobWithOneStatus) {
  // A missing dataset fails on both ranks before training: status 1, no hang.
  std::vector<std::string> mpi = {"--oversubscribe", "-np", "2", SPATIALREL_TRAIN_APP,
                                  "--dataset", (dir_ / "missing").string(), "--out",
                                  (dir_ / "x.srm").string()};
  const auto r = testing::run_tool(SPATIALREL_MPIEXEC, mpi, dir_.string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.err, HasSubstr("missing"));
  EXPECT_FALSE(fs::exists(dir_ / "x.srm"));
}

TEST_F(TrainMpi, AFailureOnRankZeroAloneEndsEveryRank) {
  // Only rank 0 writes checkpoints: when it cannot, rank 1 would wait in the
  // next step's collective forever; the tool aborts the job instead.
  const auto r = train(2, (dir_ / "no_such_folder" / "x.srm").string(), 50, "fp32",
                       {"--checkpoint-every", "1"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("error: rank 0: "));
  EXPECT_THAT(r.err, HasSubstr("does not exist"));
}

}  // namespace
}  // namespace spatialrel
