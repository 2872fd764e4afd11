// Training and evaluation of the metric (docs/method.md §6, §9): kNN statistics with known
// answers, triplet sampling, a short run that lowers the loss and separates
// two classes, bit-exact resume and the stop/checkpoint path.
#include <filesystem>

#include <gtest/gtest.h>
#include <omp.h>

#include "projection/projection_test_util.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/evaluation.hpp"
#include "spatialrel/training.hpp"
#include "metric/tiny_dataset.hpp"

namespace spatialrel {
namespace {

namespace fs = std::filesystem;
using testing::box_surface;

// ------------------------------------------------------------------ kNN

TEST(NeighbourStats, TwoSeparatedClustersAreRetrievedPerfectly) {
  // 6 points near (0,0) with label 0 and 6 near (10,0) with label 1.
  Eigen::MatrixXd p(2, 12);
  std::vector<int> labels;
  for (int i = 0; i < 12; ++i) {
    p.col(i) << (i < 6 ? 0.0 : 10.0) + 0.1 * i, 0.05 * (i % 3);
    labels.push_back(i < 6 ? 0 : 1);
  }
  const NeighbourStats s = neighbour_stats(p, labels, 2);
  EXPECT_EQ(s.scenes, 12);
  EXPECT_DOUBLE_EQ(s.three_of_five, 1.0);
  EXPECT_DOUBLE_EQ(s.five_of_five, 1.0);
  EXPECT_EQ(s.confusion[0][0], 6);
  EXPECT_EQ(s.confusion[1][1], 6);
}

TEST(NeighbourStats, KnownAnswerOnALine) {
  // Points on a line at 0..9 with labels 0 0 0 0 1 1 1 1 1 1.
  // Nearest five of each point (ties to the lower index): x-out-of-5 by hand.
  Eigen::MatrixXd p(1, 10);
  std::vector<int> labels;
  for (int i = 0; i < 10; ++i) {
    p(0, i) = i;
    labels.push_back(i < 4 ? 0 : 1);
  }
  // Neighbours: 0:{1,2,3,4,5} same 3; 1:{0,2,3,4,5} 3; 2:{1,3,0,4,5} 3;
  // 3:{2,4,1,5,0} 3; 4:{3,5,2,6,1} 2; 5:{4,6,3,7,2} 3; 6..9: 5 of 5
  // except 6:{5,7,4,8,3} 4. So >=3: all but point 4 -> 9/10; 5/5: 7,8,9.
  const NeighbourStats s = neighbour_stats(p, labels, 2);
  EXPECT_DOUBLE_EQ(s.three_of_five, 0.9);
  EXPECT_DOUBLE_EQ(s.five_of_five, 0.3);
}

// ------------------------------------------------------ a tiny dataset

using testing::tiny_dataset;

NetworkArchitecture small_architecture() {
  NetworkArchitecture a;
  a.resolution = 32;
  a.view_layers = {LayerSpec::Conv(8, 5), LayerSpec::Elu(), LayerSpec::MaxPool(),
                   LayerSpec::Conv(12, 3), LayerSpec::Elu(), LayerSpec::MaxPool(),
                   LayerSpec::Conv(12, 3), LayerSpec::Elu(), LayerSpec::MaxPool()};
  a.fusion_layers = {LayerSpec::Dense(16), LayerSpec::Elu()};
  return a;
}

TrainingOptions small_options(std::uint64_t iterations) {
  TrainingOptions o;
  o.iterations = iterations;
  o.batch_triplets = 8;
  o.projection.resolution = 32;
  o.optimizer.type = OptimizerOptions::Type::kAdam;
  o.optimizer.learning_rate = 1e-3;
  o.optimizer.sgdr_period = 0;
  o.checkpoint_every = 0;
  o.seed = 5;
  return o;
}

TEST(Training, TripletsHaveTheRightLabelsAndAreReproducible) {
  const Dataset d = tiny_dataset();
  const TrainingOptions o = small_options(1);
  std::vector<int> labels, again;
  const std::vector<Scene> a = sample_triplets(d, d.splits[0].train, o, 7, &labels);
  const std::vector<Scene> b = sample_triplets(d, d.splits[0].train, o, 7, &again);
  ASSERT_EQ(a.size(), 3u * o.batch_triplets);
  EXPECT_EQ(labels, again);
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].poses[0].translation, b[k].poses[0].translation);
  }
  for (int t = 0; t < o.batch_triplets; ++t) {
    EXPECT_EQ(labels[3 * t], labels[3 * t + 1]);
    EXPECT_GE(labels[3 * t], 0);
    EXPECT_NE(labels[3 * t], labels[3 * t + 2]);
    // A randomised negative has a label of its own, -1 - its column.
    EXPECT_TRUE(labels[3 * t + 2] >= 0 || labels[3 * t + 2] == -1 - (3 * t + 2));
  }
  // Another step draws other scenes.
  const std::vector<Scene> c = sample_triplets(d, d.splits[0].train, o, 8);
  EXPECT_NE(a[0].poses[1].translation, c[0].poses[1].translation);
}

TEST(Training, RejectsScenesThatCannotFormTriplets) {
  const Dataset d = tiny_dataset();
  const TrainingOptions o = small_options(1);
  ModelFile m = make_training_model(o, small_architecture());
  EXPECT_THROW(train(d, {0, 1, 2}, o, &m), DataError);  // one label only
}

class ShortRun : public ::testing::TestWithParam<LossOptions::Triplets> {};

TEST_P(ShortRun, LowersTheLossAndSeparatesTwoClasses) {
  const Dataset d = tiny_dataset();
  TrainingOptions o = small_options(150);
  o.step.loss.triplets = GetParam();
  ModelFile m = make_training_model(o, small_architecture());
  const Projector projector(o.projection);
  const SplitEvaluation before = evaluate_scenes(d, d.splits[0].test, m.network, projector);
  const TrainingSummary s = train(d, d.splits[0].train, o, &m);
  EXPECT_EQ(s.iterations, 150u);
  EXPECT_LT(s.last.loss, 0.5 * s.first.loss) << s.BriefReport();
  if (GetParam() == LossOptions::Triplets::kAllInBatch) {
    // 24 columns of two labels carry far more triplets than the 8 sampled
    // ones: more than ten times as many in each of the last 15 steps.
    EXPECT_GT(s.last.triplets, 15 * 8 * 10) << s.BriefReport();
  }
  const SplitEvaluation after = evaluate_scenes(d, d.splits[0].test, m.network, projector);
  // Held-out scenes: different labels end up farther apart than equal ones.
  EXPECT_GT(after.mean_dissimilar, 2.0 * after.mean_similar)
      << "before " << before.mean_similar << " / " << before.mean_dissimilar;
}

INSTANTIATE_TEST_SUITE_P(Triplets, ShortRun,
                         ::testing::Values(LossOptions::Triplets::kGiven,
                                           LossOptions::Triplets::kAllInBatch),
                         [](const auto& info) {
                           return info.param == LossOptions::Triplets::kGiven ? "Sampled"
                                                                              : "BatchAll";
                         });

TEST(Training, ResumeIsBitExact) {
  const Dataset d = tiny_dataset();
  const fs::path dir = fs::path(::testing::TempDir()) / "resume_test";
  fs::create_directories(dir);
  TrainingOptions o = small_options(6);
  o.optimizer.type = OptimizerOptions::Type::kSgdMomentum;
  o.optimizer.sgdr_period = 4;  // cross a warm restart
  o.checkpoint_path = (dir / "model.srm").string();
  o.checkpoint_every = 3;

  ModelFile straight = make_training_model(o, small_architecture());
  train(d, d.splits[0].train, o, &straight);

  // Stop after 3 steps (as Ctrl-C does), reload the checkpoint, finish.
  ModelFile first = make_training_model(o, small_architecture());
  int polls = 0;
  TrainingCallbacks stop_after_three;
  stop_after_three.should_stop = [&] { return ++polls > 3; };
  const TrainingSummary part = train(d, d.splits[0].train, o, &first, stop_after_three);
  EXPECT_TRUE(part.stopped);
  EXPECT_EQ(part.iterations, 3u);
  ASSERT_FALSE(part.checkpoints.empty());
  ModelFile resumed = load_model(o.checkpoint_path, small_architecture());
  EXPECT_EQ(resumed.training.iterations, 3u);
  const TrainingSummary rest = train(d, d.splits[0].train, o, &resumed);
  EXPECT_EQ(rest.first_iteration, 3u);
  EXPECT_EQ(rest.iterations, 6u);
  // The same weights, optimiser state and moving mean, bit for bit.
  EXPECT_TRUE((resumed.network.parameters().array() == straight.network.parameters().array()).all());
  EXPECT_TRUE((resumed.optimizer->first_moment().array() ==
               straight.optimizer->first_moment().array()).all());
  EXPECT_EQ(resumed.network.distance_mean(), straight.network.distance_mean());
  fs::remove_all(dir);
}

TEST(Evaluation, BaselineSeparatesOnTopFromNextTo) {
  const Dataset d = tiny_dataset();
  const TrainingOptions o = small_options(1);
  const ModelFile m = make_training_model(o, small_architecture());
  std::vector<int> all(16);
  for (int i = 0; i < 16; ++i) all[i] = i;
  const SplitEvaluation e = evaluate_scenes(d, all, m.network, Projector(o.projection));
  // "On top" has a vertical offset and no horizontal gap, "next to" the
  // opposite: the baseline's nearest neighbours all share the label.
  EXPECT_DOUBLE_EQ(e.baseline.three_of_five, 1.0);
  EXPECT_DOUBLE_EQ(e.baseline.five_of_five, 1.0);
  EXPECT_EQ(e.embeddings.cols(), 16);
  // The learned statistics are those of the returned embeddings.
  const NeighbourStats again = neighbour_stats(e.embeddings.cast<double>(), e.labels, 2);
  EXPECT_DOUBLE_EQ(again.three_of_five, e.learned.three_of_five);
}

TEST(Evaluation, AModelIsEvaluatedWithTheProjectionItWasTrainedWith) {
  const Dataset d = tiny_dataset();
  TrainingOptions o = small_options(1);
  o.projection.depth_bias = 40.0f;  // not the default 100
  o.projection.extent_quantum = 0.0;
  const fs::path file = fs::path(::testing::TempDir()) / "projection_settings.srm";
  save_model(file.string(), make_training_model(o, small_architecture()));
  const ModelFile m = load_model(file.string());
  fs::remove(file);
  EXPECT_EQ(m.projection.depth_bias, 40.0f);
  EXPECT_EQ(m.projection.extent_quantum, 0.0);
  std::vector<int> all(16);
  for (int i = 0; i < 16; ++i) all[i] = i;
  const SplitEvaluation own = evaluate_scenes(d, all, m);
  const SplitEvaluation trained = evaluate_scenes(d, all, m.network, Projector(o.projection));
  ProjectionOptions defaults;
  defaults.resolution = o.projection.resolution;
  const SplitEvaluation other = evaluate_scenes(d, all, m.network, Projector(defaults));
  EXPECT_TRUE((own.embeddings.array() == trained.embeddings.array()).all());
  EXPECT_GT((own.embeddings - other.embeddings).norm(), 1e-3 * own.embeddings.norm());
  // Resuming with another forward projection would train another function.
  ModelFile resumed = m;
  TrainingOptions changed = o;
  changed.iterations = 2;
  changed.projection.depth_bias = 100.0f;
  EXPECT_THROW(train(d, d.splits[0].train, changed, &resumed), OptionsError);
}

TEST(Evaluation, BaselineFeaturesIgnoreObjectOrder) {
  const Dataset d = tiny_dataset();
  Scene s = d.make_scene(2);
  const Eigen::VectorXd f = baseline_features(s);
  std::swap(s.objects[0], s.objects[1]);
  std::swap(s.poses[0], s.poses[1]);
  EXPECT_LT((baseline_features(s) - f).norm(), 1e-9);
  EXPECT_EQ(static_cast<std::size_t>(f.size()), baseline_feature_names().size());
}

}  // namespace
}  // namespace spatialrel
