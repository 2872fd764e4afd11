// Data-parallel training (docs/method.md §8): a step's gradient blocks shared out
// among ranks give the weights of one process bit for bit (ranks a power of
// two dividing the blocks), whatever the thread count; the blocks' forward
// and backward passes give triplet_gradient's gradient. The ranks here are
// threads of this process joined by an in-memory Communicator, so the
// library's part is tested without MPI (tests/apps/train_mpi_test.cpp runs
// the tool under mpirun).
#include <omp.h>

#include <condition_variable>
#include <mutex>
#include <thread>

#include <gtest/gtest.h>

#include "spatialrel/error.hpp"
#include "spatialrel/training.hpp"
#include "metric/tiny_dataset.hpp"

namespace spatialrel {
namespace {

// Ranks that are threads: each call publishes the rank's buffer, waits for
// every rank, reads, and waits again before the buffers may change.
class Hub {
 public:
  explicit Hub(int size) : size_(size), slots_(static_cast<std::size_t>(size)) {}
  int size() const { return size_; }
  void publish(int rank, const float* data) { slots_[static_cast<std::size_t>(rank)] = data; }
  const float* slot(int rank) const { return slots_[static_cast<std::size_t>(rank)]; }
  void barrier() {
    std::unique_lock<std::mutex> lock(mutex_);
    const long generation = generation_;
    if (++waiting_ == size_) {
      waiting_ = 0;
      ++generation_;
      cv_.notify_all();
    } else {
      cv_.wait(lock, [&] { return generation_ != generation; });
    }
  }

 private:
  int size_;
  std::vector<const float*> slots_;
  std::mutex mutex_;
  std::condition_variable cv_;
  int waiting_ = 0;
  long generation_ = 0;
};

class ThreadCommunicator final : public Communicator {
 public:
  ThreadCommunicator(Hub* hub, int rank) : hub_(hub), rank_(rank) {}
  int rank() const override { return rank_; }
  int size() const override { return hub_->size(); }
  void all_gather(const float* mine, const std::vector<int>& counts, float* all) override {
    hub_->publish(rank_, mine);
    hub_->barrier();
    std::ptrdiff_t at = 0;
    for (int r = 0; r < size(); ++r) {
      std::copy_n(hub_->slot(r), counts[static_cast<std::size_t>(r)], all + at);
      at += counts[static_cast<std::size_t>(r)];
    }
    hub_->barrier();
  }
  void exchange(int partner, const float* send, float* receive, std::ptrdiff_t count) override {
    ++exchanges;
    hub_->publish(rank_, send);
    hub_->barrier();
    std::copy_n(hub_->slot(partner), count, receive);
    hub_->barrier();
  }
  void all_sum(float* values, std::ptrdiff_t count) override {
    ++sums;
    hub_->publish(rank_, values);
    hub_->barrier();
    std::vector<float> total(static_cast<std::size_t>(count), 0.f);
    for (int r = 0; r < size(); ++r) {
      for (std::ptrdiff_t i = 0; i < count; ++i) total[static_cast<std::size_t>(i)] += hub_->slot(r)[i];
    }
    hub_->barrier();
    std::copy(total.begin(), total.end(), values);
  }
  int exchanges = 0, sums = 0;

 private:
  Hub* hub_;
  int rank_;
};

// The fixture's small network with dropout, so that the blocks' dropout
// masks are tested too.
NetworkArchitecture architecture() {
  NetworkArchitecture a;
  a.resolution = 32;
  a.view_layers = {LayerSpec::Conv(8, 5), LayerSpec::Elu(), LayerSpec::MaxPool(),
                   LayerSpec::Conv(12, 3), LayerSpec::Elu(), LayerSpec::MaxPool()};
  a.fusion_layers = {LayerSpec::Dense(24), LayerSpec::Elu(), LayerSpec::Dropout(0.5),
                     LayerSpec::Dense(16)};
  return a;
}

TrainingOptions options(Precision precision, LossOptions::Triplets triplets) {
  TrainingOptions o;
  o.iterations = 4;
  o.batch_triplets = 6;  // 18 columns: blocks of two or three columns
  o.projection.resolution = 32;
  o.optimizer.learning_rate = 1e-3;
  o.checkpoint_every = 0;
  o.seed = 11;
  o.step.precision = precision;
  o.step.loss.triplets = triplets;
  return o;
}

struct Result {
  Eigen::VectorXf parameters, moment;
  double distance_mean = 0;
  TrainingSummary summary;
  int exchanges = 0, sums = 0;
};

// Trains `ranks` thread-ranks (each with `threads` OpenMP threads) and
// returns rank 0's model; the test fails if the ranks' models differ.
Result train_ranks(int ranks, int threads, const TrainingOptions& o) {
  const Dataset d = testing::tiny_dataset();
  std::vector<Result> results(static_cast<std::size_t>(ranks));
  Hub hub(ranks);
  auto run = [&](int rank) {
    omp_set_num_threads(threads);
    ModelFile m = make_training_model(o, architecture());
    ThreadCommunicator comm(&hub, rank);
    Result& r = results[static_cast<std::size_t>(rank)];
    r.summary = train(d, d.splits[0].train, o, &m, {}, ranks > 1 ? &comm : nullptr);
    r.parameters = m.network.parameters();
    r.moment = m.optimizer->first_moment();
    r.distance_mean = m.network.distance_mean();
    r.exchanges = comm.exchanges;
    r.sums = comm.sums;
  };
  std::vector<std::thread> pool;
  for (int rank = 0; rank < ranks; ++rank) pool.emplace_back(run, rank);
  for (std::thread& t : pool) t.join();
  for (int rank = 1; rank < ranks; ++rank) {
    EXPECT_TRUE((results[static_cast<std::size_t>(rank)].parameters.array() ==
                 results[0].parameters.array()).all())
        << "rank " << rank << " holds other weights than rank 0";
  }
  return results[0];
}

bool identical(const Result& a, const Result& b) {
  return (a.parameters.array() == b.parameters.array()).all() &&
         (a.moment.array() == b.moment.array()).all() && a.distance_mean == b.distance_mean;
}

struct Case {
  Precision precision;
  LossOptions::Triplets triplets;
};

class DataParallel : public ::testing::TestWithParam<Case> {};

TEST_P(DataParallel, RanksAndThreadsGiveTheSingleProcessWeightsBitForBit) {
  const TrainingOptions o = options(GetParam().precision, GetParam().triplets);
  const Result one = train_ranks(1, 1, o);
  EXPECT_TRUE(one.summary.fixed_sum_order);
  EXPECT_GT((one.parameters - make_training_model(o, architecture()).network.parameters()).norm(), 0)
      << "the run did not change the weights";
  const Result two_threads = train_ranks(1, 2, o);
  EXPECT_TRUE(identical(one, two_threads)) << "1 process: 1 thread and 2 threads differ";
  for (int ranks : {2, 4}) {
    const Result r = train_ranks(ranks, ranks == 2 ? 2 : 1, o);
    EXPECT_EQ(r.summary.processes, ranks);
    EXPECT_TRUE(r.summary.fixed_sum_order);
    // Recursive doubling: log2(ranks) exchanges a step, no all_sum.
    EXPECT_EQ(r.exchanges, 4 * (ranks == 2 ? 1 : 2));
    EXPECT_EQ(r.sums, 0);
    EXPECT_TRUE(identical(one, r)) << ranks << " ranks differ from one process";
    EXPECT_EQ(r.summary.last.loss, one.summary.last.loss);
  }
}

INSTANTIATE_TEST_SUITE_P(
    PrecisionAndLoss, DataParallel,
    ::testing::Values(Case{Precision::kFp32, LossOptions::Triplets::kGiven},
                      Case{Precision::kFp32, LossOptions::Triplets::kAllInBatch},
                      Case{Precision::kBf16, LossOptions::Triplets::kAllInBatch}),
    [](const auto& info) {
      return std::string(to_string(info.param.precision)) +
             (info.param.triplets == LossOptions::Triplets::kGiven ? "Sampled" : "BatchAll");
    });

TEST(DataParallel, ThreeRanksSumThroughAllSumAndStayClose) {
  const TrainingOptions o = options(Precision::kFp32, LossOptions::Triplets::kAllInBatch);
  const Result one = train_ranks(1, 1, o);
  const Result three = train_ranks(3, 1, o);
  EXPECT_FALSE(three.summary.fixed_sum_order);  // 8 blocks do not split in three
  EXPECT_EQ(three.sums, 4);
  EXPECT_EQ(three.exchanges, 0);
  // Only the order of the sums differs: float rounding, far below the step.
  const float change =
      (one.parameters - make_training_model(o, architecture()).network.parameters()).norm();
  EXPECT_LT((three.parameters - one.parameters).norm(), 1e-3f * change);
}

TEST(DataParallel, MoreRanksThanBlocksStillTrain) {
  TrainingOptions o = options(Precision::kFp32, LossOptions::Triplets::kGiven);
  o.gradient_blocks = 2;  // ranks 2 and 3 get no columns
  o.iterations = 2;
  const Result one = train_ranks(1, 1, o);
  const Result four = train_ranks(4, 1, o);
  EXPECT_FALSE(four.summary.fixed_sum_order);
  const float change =
      (one.parameters - make_training_model(o, architecture()).network.parameters()).norm();
  EXPECT_LT((four.parameters - one.parameters).norm(), 1e-3f * change);
}

TEST(DataParallel, BlockPassesGiveTheWholeBatchGradient) {
  // forward_train over column blocks with the batch's dropout masks, the
  // loss over all columns, parameter_gradient per block: the gradient of
  // triplet_gradient up to the order of sums.
  const Dataset d = testing::tiny_dataset();
  const TrainingOptions o = options(Precision::kFp32, LossOptions::Triplets::kAllInBatch);
  const ModelFile m = make_training_model(o, architecture());
  std::vector<int> labels;
  const std::vector<Scene> scenes = sample_triplets(d, d.splits[0].train, o, 0, &labels);
  Eigen::MatrixXf batch(architecture().input_size(), static_cast<Eigen::Index>(scenes.size()));
  Projector(o.projection).project_batch(scenes, batch.data());
  Eigen::VectorXf whole;
  const TripletStats stats = m.network.triplet_gradient(batch, o.step.loss, 77, &whole, nullptr,
                                                        &labels, Precision::kFp32);
  const std::ptrdiff_t cuts[] = {0, 5, 6, 13, 18};
  std::vector<ForwardTape> tapes(4);
  Eigen::MatrixXf e(16, 18);
  for (int b = 0; b < 4; ++b) {
    e.middleCols(cuts[b], cuts[b + 1] - cuts[b]) =
        m.network.forward_train(batch.middleCols(cuts[b], cuts[b + 1] - cuts[b]), 77, cuts[b],
                                &tapes[static_cast<std::size_t>(b)], Precision::kFp32);
  }
  Eigen::MatrixXf de;
  const TripletStats blocked = triplet_loss(o.step.loss, e, labels, &de);
  EXPECT_NEAR(blocked.loss, stats.loss, 1e-6 * std::abs(stats.loss));
  Eigen::VectorXf sum = Eigen::VectorXf::Zero(m.network.parameter_count());
  for (int b = 0; b < 4; ++b) {
    m.network.parameter_gradient(tapes[static_cast<std::size_t>(b)],
                                 de.middleCols(cuts[b], cuts[b + 1] - cuts[b]), &sum);
  }
  EXPECT_LT((sum - whole).norm(), 1e-5f * whole.norm());
  // A block masked as the batch's first columns (wrong offset) differs.
  ForwardTape wrong;
  const Eigen::MatrixXf shifted =
      m.network.forward_train(batch.middleCols(13, 5), 77, 0, &wrong, Precision::kFp32);
  EXPECT_GT((shifted - e.middleCols(13, 5)).norm(), 1e-3f * e.middleCols(13, 5).norm());
  // A tape of another network is refused.
  const ModelFile other = make_training_model(o, architecture());
  Eigen::VectorXf g = Eigen::VectorXf::Zero(m.network.parameter_count());
  EXPECT_THROW(other.network.parameter_gradient(tapes[0], de.middleCols(0, 5), &g), DataError);
}

}  // namespace
}  // namespace spatialrel
