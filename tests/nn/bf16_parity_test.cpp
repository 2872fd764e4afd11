// Accuracy parity of the bf16 path with the bundled model
// (data/models/default.srm, trained in fp32 on seed 1): on every scene of a
// dataset generated with seed 2, embedding in bf16 instead of fp32 changes
// the majority label of a scene's 5 nearest neighbours on at most 1 % of
// the scenes, and the 3-out-of-5 accuracy by at most one point; the pose
// gradient an imitator follows points the same way. Where the CPU has no
// AMX, bf16 runs as fp32 and nothing may change at all.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "spatialrel/dataset.hpp"
#include "spatialrel/evaluation.hpp"
#include "spatialrel/model_file.hpp"
#include "spatialrel/projection.hpp"
#include "spatialrel/synth.hpp"
#include "support/fixtures.hpp"

namespace spatialrel {
namespace {

namespace fs = std::filesystem;

// The majority label of each column's 5 nearest other columns (Euclidean),
// ties to the label of the nearer neighbour - the rule of neighbour_stats.
std::vector<int> five_nearest_labels(const Eigen::MatrixXf& e, const std::vector<int>& labels,
                                     int num_labels) {
  const Eigen::Index n = e.cols();
  std::vector<int> out(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    std::vector<std::pair<float, Eigen::Index>> d;
    for (Eigen::Index j = 0; j < n; ++j)
      if (j != i) d.emplace_back((e.col(i) - e.col(j)).squaredNorm(), j);
    std::partial_sort(d.begin(), d.begin() + 5, d.end());
    std::vector<int> votes(static_cast<std::size_t>(num_labels), 0);
    int best = -1;
    for (int k = 0; k < 5; ++k) ++votes[static_cast<std::size_t>(labels[d[k].second])];
    for (int k = 0; k < 5; ++k) {  // the nearest label among the most voted
      const int l = labels[d[k].second];
      if (best < 0 || votes[l] > votes[best]) best = l;
    }
    out[static_cast<std::size_t>(i)] = best;
  }
  return out;
}

TEST(Bf16Parity, BundledModelKeepsItsNeighboursOnAnotherSeed) {
  const ModelFile model = load_model(testing::source_path("data/models/default.srm"));
  const fs::path dir = fs::path(::testing::TempDir()) / ("bf16_parity_" + std::to_string(::getpid()));
  SynthOptions so;
  so.seed = 2;  // the bundled model was trained on seed 1
  so.num_splits = 1;
  so.write_examples = false;
  generate_dataset(dir.string(), so);
  DatasetLoadOptions lo;
  lo.num_splits = 0;
  const Dataset dataset = load_dataset(dir.string(), lo);
  fs::remove_all(dir);
  std::vector<int> all(dataset.scenes.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  const Projector projector(model.projection);
  const SplitEvaluation e32 = evaluate_scenes(dataset, all, model, Precision::kFp32);
  const SplitEvaluation e16 = evaluate_scenes(dataset, all, model, Precision::kBf16);
  ASSERT_EQ(e32.learned.scenes, 546);
  const std::vector<int> l32 = five_nearest_labels(e32.embeddings, e32.labels, dataset.num_labels());
  const std::vector<int> l16 = five_nearest_labels(e16.embeddings, e16.labels, dataset.num_labels());
  int changed = 0;
  for (std::size_t i = 0; i < l32.size(); ++i) changed += l32[i] != l16[i];
  const double moved = (e16.embeddings - e32.embeddings).norm() / e32.embeddings.norm();
  std::cout << "bf16 vs fp32 on 546 scenes of seed 2: 5-NN label changed on " << changed
            << " scenes; 3-out-of-5 " << 100 * e32.learned.three_of_five << " % (fp32) vs "
            << 100 * e16.learned.three_of_five << " % (bf16); 5-out-of-5 "
            << 100 * e32.learned.five_of_five << " % vs " << 100 * e16.learned.five_of_five
            << " %; embeddings moved by " << moved << " (relative)\n";
  if (Network::effective_precision(Precision::kBf16) == Precision::kFp32) {
    EXPECT_EQ(changed, 0);
    EXPECT_EQ(moved, 0);
    return;
  }
  EXPECT_GT(moved, 0) << "bf16 gave the fp32 embeddings: is the AMX path running?";
  EXPECT_LE(changed, 5) << "more than 1 % of 546 scenes";
  EXPECT_NEAR(e16.learned.three_of_five, e32.learned.three_of_five, 0.01);

  // The imitator's gradient: d|e(s) - e(r)| / d(pose of s) through the
  // network's input gradient and the projection's backward pass, for pairs
  // of scenes (s = scene 3k, r = scene 3k + 1), in both precisions.
  const int pairs = 40;
  double cos_sum = 0, cos_min = 1, input_rel_sum = 0;
  for (int k = 0; k < pairs; ++k) {
    const Scene s = dataset.make_scene(static_cast<std::size_t>(3 * k));
    const Scene r = dataset.make_scene(static_cast<std::size_t>(3 * k + 1));
    const Projection ps = projector.project(s), pr = projector.project(r);
    Eigen::VectorXd g[2];
    Eigen::MatrixXf dinput[2];
    for (int q = 0; q < 2; ++q) {
      const Precision precision = q == 0 ? Precision::kFp32 : Precision::kBf16;
      ForwardTape tape;
      const Eigen::VectorXf es = model.network.embed(ps, &tape, precision);
      const Eigen::VectorXf er = model.network.embed(pr, nullptr, precision);
      const Eigen::VectorXf diff = es - er;
      dinput[q] = model.network.input_gradient(tape, diff / diff.norm());
      const ProjectionGradient pg = projector.backward(s, ps, dinput[q].col(0));
      g[q].resize(14);
      for (int o = 0; o < 2; ++o) {
        g[q].segment<3>(7 * o) = pg.translation[o];
        g[q].segment<4>(7 * o + 3) = pg.rotation[o];
      }
    }
    const double c = g[0].dot(g[1]) / (g[0].norm() * g[1].norm());
    cos_sum += c;
    cos_min = std::min(cos_min, c);
    input_rel_sum += (dinput[1] - dinput[0]).norm() / dinput[0].norm();
  }
  std::cout << "pose gradient of the embedding distance, bf16 vs fp32 over " << pairs
            << " scene pairs: cosine mean " << cos_sum / pairs << ", min " << cos_min
            << "; input gradient relative difference mean " << input_rel_sum / pairs << "\n";
  // Measured on this project's machine: mean 0.9988, min 0.9935.
  EXPECT_GT(cos_sum / pairs, 0.98);
  EXPECT_GT(cos_min, 0.95);
}

}  // namespace
}  // namespace spatialrel
