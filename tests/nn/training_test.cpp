// The network learns: two synthetic relation classes ("object 1 left of
// object 0" vs "object 1 above object 0", drawn at random places) separate
// under the triplet loss within a few hundred steps of a small variant.
#include <gtest/gtest.h>

#include <random>

#include "spatialrel/optimizer.hpp"

namespace spatialrel {
namespace {

constexpr int kRes = 16;

NetworkArchitecture toy_architecture() {
  NetworkArchitecture a;
  a.resolution = kRes;
  a.view_layers = {LayerSpec::Conv(8, 5), LayerSpec::Elu(), LayerSpec::MaxPool(),  // 8x8
                   LayerSpec::Conv(8, 3), LayerSpec::Elu(), LayerSpec::MaxPool()};  // 4x4
  a.fusion_layers = {LayerSpec::Dense(16), LayerSpec::Elu(), LayerSpec::Dropout(0.5)};
  return a;
}

// A scene of class `label`: two 3x3 blocks, the second one to the right
// (label 0) or below (label 1) of the first, in every view.
void draw_scene(int label, std::mt19937& rng, float* s) {
  std::uniform_int_distribution<int> pos(1, kRes - 9), gap(4, 6);
  std::uniform_real_distribution<float> depth(100, 150);
  std::fill(s, s + 6 * kRes * kRes, 0.f);
  for (int v = 0; v < 3; ++v) {
    const int y0 = pos(rng), x0 = pos(rng), g = gap(rng);
    const int y1 = label == 1 ? y0 + g : y0, x1 = label == 0 ? x0 + g : x0;
    const float d0 = depth(rng), d1 = depth(rng);
    for (int dy = 0; dy < 3; ++dy)
      for (int dx = 0; dx < 3; ++dx) {
        s[((2 * v) * kRes + y0 + dy) * kRes + x0 + dx] = d0;
        s[((2 * v + 1) * kRes + y1 + dy) * kRes + x1 + dx] = d1;
      }
  }
}

Eigen::MatrixXf triplets(int T, std::mt19937& rng) {
  Eigen::MatrixXf b(6 * kRes * kRes, 3 * T);
  std::bernoulli_distribution coin(0.5);
  for (int t = 0; t < T; ++t) {
    const int a = coin(rng) ? 1 : 0;
    draw_scene(a, rng, b.col(3 * t).data());
    draw_scene(a, rng, b.col(3 * t + 1).data());
    draw_scene(1 - a, rng, b.col(3 * t + 2).data());
  }
  return b;
}

TEST(nn_Training, TwoSyntheticClassesSeparate) {
  for (auto type : {LossOptions::Type::kPaperHinge, LossOptions::Type::kSoftmaxRatio}) {
    std::mt19937 rng(7);
    Network net(toy_architecture(), 11);
    OptimizerOptions oo;
    oo.type = OptimizerOptions::Type::kAdam;
    oo.sgdr_period = 0;
    oo.learning_rate = 2e-3;
    Optimizer opt(oo, net.parameter_count());
    TrainStepOptions to;
    to.loss.type = type;
    const Eigen::MatrixXf held_out = triplets(64, rng);
    const auto evaluate = [&] {
      LossOptions lo;
      return triplet_loss(lo, net.embed(held_out), nullptr);
    };
    const TripletStats before = evaluate();
    for (int step = 0; step < 300; ++step) train_step(triplets(8, rng), to, step, &net, &opt);
    const TripletStats after = evaluate();
    SCOPED_TRACE(static_cast<int>(type));
    EXPECT_GE(after.accuracy, 0.95) << "before: " << before.accuracy;
    // Negatives end up clearly farther than positives, relative to the scale
    // of the embedding.
    EXPECT_LT(after.mean_positive_distance, 0.5 * after.mean_negative_distance)
        << "d+ " << after.mean_positive_distance << " d- " << after.mean_negative_distance;
    EXPECT_GT(net.distance_mean_updates(), 0u);
  }
}

}  // namespace
}  // namespace spatialrel
