// Losses (values and finite-difference gradients), learning-rate schedule,
// SGD / Adam updates and the moving distance mean.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "spatialrel/error.hpp"
#include "spatialrel/network.hpp"
#include "spatialrel/optimizer.hpp"
#include "support/finite_difference.hpp"

namespace spatialrel {
namespace {

Eigen::MatrixXd triplet(double dp, double dn) {
  // anchor at 0, positive at distance dp along x, negative at dn along y.
  Eigen::MatrixXd e = Eigen::MatrixXd::Zero(3, 3);
  e(0, 1) = dp;
  e(1, 2) = dn;
  return e;
}

TEST(nn_Loss, PaperHingeValues) {
  LossOptions o;
  EXPECT_NEAR(triplet_loss(o, triplet(0.5, 0.25), nullptr).loss, 0.5 * 0.25 + 0.5 * 0.5625, 1e-12);
  EXPECT_NEAR(triplet_loss(o, triplet(0.5, 2.0), nullptr).loss, 0.125, 1e-12);  // hinge inactive
  const TripletStats s = triplet_loss(o, triplet(0.5, 2.0), nullptr);
  EXPECT_EQ(s.triplets, 1);
  EXPECT_NEAR(s.mean_positive_distance, 0.5, 1e-12);
  EXPECT_NEAR(s.mean_negative_distance, 2.0, 1e-12);
  EXPECT_EQ(s.accuracy, 1.0);
}

TEST(nn_Loss, SoftmaxRatioValues) {
  LossOptions o;
  o.type = LossOptions::Type::kSoftmaxRatio;
  // Equal distances: p+ = p- = 1/2, C = 1.
  EXPECT_NEAR(triplet_loss(o, triplet(1.0, 1.0), nullptr).loss, 1.0, 1e-12);
  const double pp = 1 / (1 + std::exp(2.0));  // d+ = 0, d- = 2
  EXPECT_NEAR(triplet_loss(o, triplet(1e-300, 2.0), nullptr).loss, std::pow(2 * pp, 2), 1e-9);
}

// dC/de against central differences at random embeddings (dim x
// labels.size(), entries N(0, sigma)), for both losses. With
// Triplets::kGiven the labels only set the column count.
void expect_gradients_match(LossOptions o, int dim, const std::vector<int>& labels, double sigma,
                            unsigned seed) {
  std::mt19937 rng(seed);
  const int n = static_cast<int>(labels.size());
  for (auto type : {LossOptions::Type::kPaperHinge, LossOptions::Type::kSoftmaxRatio}) {
    o.type = type;
    Eigen::MatrixXd e(dim, n);
    for (Eigen::Index i = 0; i < e.size(); ++i)
      e.data()[i] = std::normal_distribution<double>(0, sigma)(rng);
    Eigen::MatrixXd g;
    triplet_loss(o, e, labels, &g);
    ASSERT_EQ(g.cols(), n);
    const Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(e.data(), e.size());
    const spatialrel::testing::ScalarFunction f = [&](const Eigen::VectorXd& v) {
      return triplet_loss(o, Eigen::MatrixXd(Eigen::Map<const Eigen::MatrixXd>(v.data(), dim, n)),
                          labels, nullptr)
          .loss;
    };
    const auto r = spatialrel::testing::CheckGradient(
        f, x, Eigen::Map<const Eigen::VectorXd>(g.data(), g.size()));
    EXPECT_TRUE(r.ok) << static_cast<int>(type) << ": " << r.log;
  }
}

TEST(nn_Loss, GradientsMatchFiniteDifferences) {
  // Four triplets (anchor, positive, negative) in 5-d.
  expect_gradients_match(LossOptions{}, 5, std::vector<int>(12, 0), 0.3, 1);
}

TEST(nn_Loss, RejectsBadInput) {
  LossOptions o;
  EXPECT_THROW(triplet_loss(o, Eigen::MatrixXd(Eigen::MatrixXd::Zero(3, 4)), nullptr), DataError);
  o.margin = -1;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THROW(triplet_loss(o, triplet(1, 1), nullptr), OptionsError);
}

TEST(nn_Loss, BatchAllCountsEveryValidTriplet) {
  LossOptions o;
  o.triplets = LossOptions::Triplets::kAllInBatch;
  // Columns 0, 1 of label 0, columns 2, 3 of label 1, column 4 of a label of
  // its own: each of the four anchors has one positive and three negatives.
  Eigen::MatrixXd e(2, 5);
  e << 0, 1, 0, 0, 5,  //
      0, 0, 2, 3, 5;
  const std::vector<int> labels = {0, 0, 1, 1, -7};
  const TripletStats s = triplet_loss(o, e, labels, nullptr);
  EXPECT_EQ(s.triplets, 12);
  // d+: 1 (anchors 0, 1) and 1 (anchors 2, 3); the negatives' mean by hand.
  EXPECT_NEAR(s.mean_positive_distance, 1.0, 1e-12);
  const double d04 = std::sqrt(50.0), d14 = std::sqrt(41.0), d24 = std::sqrt(34.0), d34 = std::sqrt(29.0);
  const double negatives = (2 + 3 + d04) + (std::sqrt(5.0) + std::sqrt(10.0) + d14) +
                           (2 + std::sqrt(5.0) + d24) + (3 + std::sqrt(10.0) + d34);
  EXPECT_NEAR(s.mean_negative_distance, negatives / 12, 1e-12);
  // With only the given layout (a, p, n) = (0, 1, 2) the loss is the one
  // triplet's; batch all over the same three columns also counts (1, 0, 2).
  LossOptions given;
  const Eigen::MatrixXd three = e.leftCols(3);
  const double c012 = triplet_loss(given, three, nullptr).loss;
  const double c102 = triplet_loss(given, Eigen::MatrixXd(three(Eigen::all, {1, 0, 2})), nullptr).loss;
  EXPECT_NEAR(triplet_loss(o, three, {0, 0, 1}, nullptr).loss, 0.5 * (c012 + c102), 1e-12);
  // kGiven ignores the labels.
  EXPECT_EQ(triplet_loss(given, three, {5, 6, 7}, nullptr).loss, c012);
}

TEST(nn_Loss, BatchAllGradientsMatchFiniteDifferences) {
  LossOptions o;
  o.triplets = LossOptions::Triplets::kAllInBatch;
  expect_gradients_match(o, 4, {0, 0, 1, 2, 1, 0, -1, 2, 1}, 0.4, 2);
}

TEST(nn_Loss, BatchAllRejectsBadInput) {
  LossOptions o;
  o.triplets = LossOptions::Triplets::kAllInBatch;
  const Eigen::MatrixXd e = triplet(1, 2);
  EXPECT_THROW(triplet_loss(o, e, nullptr), OptionsError);            // no labels
  EXPECT_THROW(triplet_loss(o, e, {0, 0}, nullptr), DataError);       // one label short
  EXPECT_THROW(triplet_loss(o, e, {0, 1, 2}, nullptr), DataError);    // no positive pair
  EXPECT_THROW(triplet_loss(o, e, {3, 3, 3}, nullptr), DataError);    // no negative
}

TEST(nn_Optimizer, SgdrScheduleRestartsWithDoublingPeriods) {
  OptimizerOptions o;  // lr 1e-3, period 1500, x2
  EXPECT_DOUBLE_EQ(Optimizer::LearningRate(o, 0), 1e-3);
  EXPECT_NEAR(Optimizer::LearningRate(o, 750), 0.5e-3, 1e-15);
  EXPECT_NEAR(Optimizer::LearningRate(o, 1499), 0.5e-3 * (1 + std::cos(M_PI * 1499 / 1500)), 1e-15);
  EXPECT_DOUBLE_EQ(Optimizer::LearningRate(o, 1500), 1e-3);              // restart
  EXPECT_NEAR(Optimizer::LearningRate(o, 1500 + 1500), 0.5e-3, 1e-15);  // middle of 3000
  EXPECT_DOUBLE_EQ(Optimizer::LearningRate(o, 4500), 1e-3);              // next restart
  o.sgdr_period = 0;
  EXPECT_DOUBLE_EQ(Optimizer::LearningRate(o, 12345), 1e-3);
}

TEST(nn_Optimizer, SgdMomentumWithDecoupledWeightDecay) {
  OptimizerOptions o;
  o.sgdr_period = 0;
  o.learning_rate = 0.1;
  o.weight_decay = 0.01;
  Optimizer opt(o, 2);
  Eigen::VectorXf w(2), g(2);
  w << 1, -2;
  g << 0.5, 1;
  opt.step(&w, g);  // v = g; w = w (1 - 0.01) - 0.1 g
  EXPECT_NEAR(w[0], 0.99 - 0.05, 1e-6);
  EXPECT_NEAR(w[1], -1.98 - 0.1, 1e-6);
  const Eigen::VectorXf w1 = w;
  opt.step(&w, g);  // v = 0.9 g + g
  EXPECT_NEAR(w[0], w1[0] * 0.99f - 0.1f * 1.9f * 0.5f, 1e-6);
  EXPECT_EQ(opt.steps(), 2u);
}

TEST(nn_Optimizer, WeightDecayFollowsTheScheduleDownToItsFloor) {
  // Large decays so that float resolution does not hide the factor.
  OptimizerOptions o;
  o.sgdr_period = 10;
  o.weight_decay = 1e-2;
  Optimizer opt(o, 1);
  Eigen::VectorXf w = Eigen::VectorXf::Constant(1, 1.0f), g = Eigen::VectorXf::Zero(1);
  for (int i = 0; i < 9; ++i) opt.step(&w, g);
  // Step 9 of 10: lr / lr0 = (1 + cos(0.9 pi)) / 2 = 0.0245 -> wd = 2.45e-4.
  const double factor = 0.5 * (1 + std::cos(M_PI * 0.9));
  const float before = w[0];
  opt.step(&w, g);
  EXPECT_NEAR(1 - w[0] / before, 1e-2 * factor, 1e-6);
  OptimizerOptions low = o;
  low.weight_decay = 1e-6;  // below the floor: the floor applies
  low.weight_decay_floor = 1e-3;
  Optimizer opt2(low, 1);
  Eigen::VectorXf w2 = Eigen::VectorXf::Constant(1, 1.0f);
  opt2.step(&w2, g);
  EXPECT_NEAR(1 - w2[0], 1e-3, 1e-6);
}

TEST(nn_Optimizer, AdamMatchesTheTextbookUpdate) {
  OptimizerOptions o;
  o.type = OptimizerOptions::Type::kAdam;
  o.sgdr_period = 0;
  o.learning_rate = 0.01;
  o.weight_decay = 0;
  o.weight_decay_floor = 0;
  Optimizer opt(o, 1);
  Eigen::VectorXf w = Eigen::VectorXf::Constant(1, 1.0f);
  double m = 0, v = 0, wd = 1.0;
  for (int t = 1; t <= 5; ++t) {
    const double g = 0.3 * t - 0.7;
    opt.step(&w, Eigen::VectorXf::Constant(1, static_cast<float>(g)));
    m = 0.9 * m + 0.1 * g;
    v = 0.999 * v + 0.001 * g * g;
    wd -= 0.01 * (m / (1 - std::pow(0.9, t))) / (std::sqrt(v / (1 - std::pow(0.999, t))) + 1e-8);
    EXPECT_NEAR(w[0], wd, 1e-5) << t;
  }
}

TEST(nn_Optimizer, OptionsValidation) {
  std::string why;
  OptimizerOptions o;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.momentum = 1.0;
  EXPECT_FALSE(o.IsValid(&why));
  o = OptimizerOptions();
  o.learning_rate = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THROW(Optimizer(o, 3), OptionsError);
  Optimizer ok(OptimizerOptions(), 3);
  Eigen::VectorXf w = Eigen::VectorXf::Zero(2);
  EXPECT_THROW(ok.step(&w, w), DataError);
}

TEST(nn_DistanceMean, MovingMeanStartsAtTheFirstBatch) {
  NetworkArchitecture a;
  a.resolution = 4;
  a.view_layers = {LayerSpec::Conv(2, 3)};
  a.fusion_layers = {LayerSpec::Dense(3)};
  Network net(a, 1);
  EXPECT_EQ(net.distance_mean(), 1.0);
  net.update_distance_mean(2.0, 0.9);
  EXPECT_DOUBLE_EQ(net.distance_mean(), 2.0);
  net.update_distance_mean(4.0, 0.9);
  EXPECT_DOUBLE_EQ(net.distance_mean(), 0.9 * 2.0 + 0.1 * 4.0);
  EXPECT_EQ(net.distance_mean_updates(), 2u);
  Eigen::VectorXf x = Eigen::VectorXf::Zero(3), y = Eigen::VectorXf::Zero(3);
  y[0] = 4.4f;
  EXPECT_NEAR(net.normalized_distance(x, y), 4.4 / 2.2, 1e-6);
}

}  // namespace
}  // namespace spatialrel
