// The whole sibling network: architecture, gradients against finite
// differences (the double-precision build of the same engine), float vs
// double, the inference-only input gradient, initialisation, threads.
#include <gtest/gtest.h>

#include <limits>
#include <random>
#include <thread>

#include "nn/engine.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/network.hpp"
#include "support/finite_difference.hpp"

namespace spatialrel {
namespace {

// Small, but with every layer kind: odd and even kernels, pooling of odd
// and even sizes, a conv without ELU/pool, two dense layers, dropout.
NetworkArchitecture small_architecture() {
  NetworkArchitecture a;
  a.resolution = 13;
  a.view_layers = {LayerSpec::Conv(4, 3), LayerSpec::Elu(), LayerSpec::MaxPool(),  // 13 -> 7
                   LayerSpec::Conv(5, 4), LayerSpec::Elu(), LayerSpec::MaxPool(),  // 7 -> 4
                   LayerSpec::Conv(3, 2),                                            // 4 -> 4
                   LayerSpec::Conv(16, 1)};  // many channels, few positions: conv_cv
  a.fusion_layers = {LayerSpec::Dense(6), LayerSpec::Elu(), LayerSpec::Dropout(0.5),
                     LayerSpec::Dense(4)};
  return a;
}

// Projection-like raw input: object pixels 100 + depth, empty pixels 0.
template <typename Mat>
Mat random_scenes(const NetworkArchitecture& a, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> depth(0, 98);
  std::bernoulli_distribution occupied(0.4);
  Mat s(a.input_size(), n);
  for (Eigen::Index i = 0; i < s.size(); ++i)
    s.data()[i] = occupied(rng) ? static_cast<typename Mat::Scalar>(100 + depth(rng)) : 0;
  return s;
}

TEST(nn_Architecture, PaperNetworkHasTheSpecLayerSizes) {
  const NetworkArchitecture a = NetworkArchitecture::Paper();
  std::string why;
  ASSERT_TRUE(a.IsValid(&why)) << why;
  EXPECT_EQ(a.input_size(), 6 * 100 * 100);
  EXPECT_EQ(a.embedding_size(), 64);
  const std::string d = a.Describe();
  for (const char* s : {"conv 32@10x10 100x100 elu maxpool -> 50x50", "conv 42@8x8 50x50",
                        "-> 25x25", "-> 13x13", "-> 7x7", "conv 128@4x4 7x7 elu maxpool -> 4x4",
                        "conv 128@2x2 4x4 elu -> 4x4", "concat 6144", "dense 6144 -> 64 elu dropout 0.5"}) {
    EXPECT_NE(d.find(s), std::string::npos) << s << " missing in\n" << d;
  }
  const Network net;
  // About 1.1 M parameters (docs/method.md §4); this is the exact count.
  EXPECT_EQ(net.parameter_count(), 1107338);
  EXPECT_NEAR(a.forward_flops() / 1e9, 2.17, 0.01);  // docs/method.md §4: 2.17 GFLOP
}

TEST(nn_Architecture, IsValidRejectsBrokenDescriptions) {
  std::string why;
  NetworkArchitecture a = small_architecture();
  a.view_layers.insert(a.view_layers.begin(), LayerSpec::MaxPool());
  EXPECT_FALSE(a.IsValid(&why));
  EXPECT_NE(why.find("conv"), std::string::npos) << why;
  a = small_architecture();
  a.fusion_layers[2].rate = 1.0;
  EXPECT_FALSE(a.IsValid(&why));
  a = small_architecture();
  a.view_layers[0].kernel = 0;
  EXPECT_FALSE(a.IsValid(&why));
  a = small_architecture();
  a.fusion_layers.clear();
  EXPECT_FALSE(a.IsValid(&why));
  a = small_architecture();
  a.resolution = 0;
  EXPECT_FALSE(a.IsValid(&why));
  EXPECT_THROW({ Network n(a); }, OptionsError);
}

TEST(nn_Network, GradientsMatchFiniteDifferencesInDouble) {
  using Engine = nn::Engine<double>;
  const NetworkArchitecture a = small_architecture();
  Engine engine(a);
  engine.initialize(7);
  // Non-zero biases so that their gradients and the ELU's both branches count.
  Eigen::VectorXd p = engine.parameters();
  std::mt19937 rng(8);
  for (Eigen::Index i = 0; i < p.size(); ++i) p[i] += 0.05 * std::normal_distribution<double>()(rng);
  engine.set_parameters(p);
  const Eigen::MatrixXd scenes = random_scenes<Eigen::MatrixXd>(a, 2, 9);
  Eigen::MatrixXd r(a.embedding_size(), 2);
  for (Eigen::Index i = 0; i < r.size(); ++i) r.data()[i] = std::normal_distribution<double>()(rng);
  const std::uint64_t seed = 5;  // dropout on, the same mask in every evaluation

  Engine::Tape tape;
  engine.forward(scenes, &tape, &seed);
  Eigen::MatrixXd dinput;
  Eigen::VectorXd dparams = Eigen::VectorXd::Zero(p.size());
  engine.backward(tape, r, &dinput, &dparams);

  const spatialrel::testing::ScalarFunction loss_of_params = [&](const Eigen::VectorXd& q) {
    Engine e(a);
    e.set_parameters(q);
    return e.forward(scenes, nullptr, &seed).cwiseProduct(r).sum();
  };
  ASSERT_TRUE(engine.plan().conv.back().cv_forward) << "the test should cover conv_cv";
  // Every conv parameter, every 9th dense one (the dense layers are plain
  // Eigen products; this keeps the test fast).
  spatialrel::testing::FiniteDifferenceOptions po;
  const std::ptrdiff_t dense_start = engine.plan().dense.front().weight_offset;
  for (Eigen::Index i = 0; i < p.size(); ++i)
    if (i < dense_start || i % 9 == 0) po.coordinates.push_back(i);
  const auto rp = spatialrel::testing::CheckGradient(loss_of_params, p, dparams, po);
  EXPECT_TRUE(rp.ok) << "parameters: " << rp.log;

  const Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(scenes.data(), scenes.size());
  const spatialrel::testing::ScalarFunction loss_of_input = [&](const Eigen::VectorXd& v) {
    const Eigen::Map<const Eigen::MatrixXd> s(v.data(), scenes.rows(), scenes.cols());
    return engine.forward(s, nullptr, &seed).cwiseProduct(r).sum();
  };
  spatialrel::testing::FiniteDifferenceOptions o;
  o.step = 1e-4;  // raw inputs are ~100; the network sees value / 255
  o.relative_tolerance = 1e-5;
  o.absolute_tolerance = 1e-10;
  for (Eigen::Index i = 0; i < scenes.size(); i += 3) o.coordinates.push_back(i);  // a third
  const Eigen::VectorXd gx = Eigen::Map<const Eigen::VectorXd>(dinput.data(), dinput.size());
  const auto ri = spatialrel::testing::CheckGradient(loss_of_input, x, gx, o);
  EXPECT_TRUE(ri.ok) << "inputs: " << ri.log;
}

TEST(nn_Network, PartialBackwardPassesMatchTheFullOne) {
  const NetworkArchitecture a = small_architecture();
  nn::Engine<double> engine(a);
  engine.initialize(3);
  const Eigen::MatrixXd scenes = random_scenes<Eigen::MatrixXd>(a, 3, 4);
  const Eigen::MatrixXd r = Eigen::MatrixXd::Random(a.embedding_size(), 3);
  nn::Engine<double>::Tape tape;
  engine.forward(scenes, &tape, nullptr);
  Eigen::MatrixXd only, full;
  Eigen::VectorXd dparams = Eigen::VectorXd::Zero(engine.parameters().size());
  engine.backward(tape, r, &only, nullptr);
  engine.backward(tape, r, &full, &dparams);
  EXPECT_LT((only - full).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GT(dparams.norm(), 0);
  // Without input gradients the first layer takes a shortcut (pooling
  // straight into the transposed weight-gradient layout); same result.
  Eigen::VectorXd weights_only = Eigen::VectorXd::Zero(dparams.size());
  engine.backward(tape, r, nullptr, &weights_only);
  EXPECT_LT((weights_only - dparams).cwiseAbs().maxCoeff(), 1e-12 * (1 + dparams.cwiseAbs().maxCoeff()));
}

TEST(nn_Network, FloatMatchesDoubleOnThePaperNetwork) {
  const Network net;  // paper architecture, 100 x 100
  nn::Engine<double> engine(net.architecture());
  engine.set_parameters(net.parameters().cast<double>());
  const Eigen::MatrixXf scenes = random_scenes<Eigen::MatrixXf>(net.architecture(), 1, 11);
  ForwardTape tape;
  const Eigen::MatrixXf e = net.embed(scenes, &tape, Precision::kFp32);  // the fp32 kernels
  nn::Engine<double>::Tape dtape;
  const Eigen::MatrixXd ed = engine.forward(scenes.cast<double>(), &dtape, nullptr);
  ASSERT_EQ(e.rows(), 64);
  EXPECT_LT((e.cast<double>() - ed).cwiseAbs().maxCoeff(), 1e-4 * (1 + ed.cwiseAbs().maxCoeff()));
  const Eigen::MatrixXf r = Eigen::MatrixXf::Random(64, 1);
  const Eigen::MatrixXf g = net.input_gradient(tape, r);
  Eigen::MatrixXd gd;
  engine.backward(dtape, r.cast<double>(), &gd, nullptr);
  ASSERT_EQ(g.rows(), net.architecture().input_size());
  // Not elementwise: where two values of a pooling window are within float
  // rounding of each other, float and double may route the gradient to
  // different pixels. A wrong index or sign would change far more.
  EXPECT_LT((g.cast<double>() - gd).norm(), 2e-2 * gd.norm());
  EXPECT_GT(gd.cwiseAbs().maxCoeff(), 0);
}

TEST(nn_Network, InitialisationIsSeededAndHasVariance2Point1OverFanIn) {
  const NetworkArchitecture a = NetworkArchitecture::Paper();
  const Network n1(a, 42), n2(a, 42), n3(a, 43);
  EXPECT_EQ(n1.parameters(), n2.parameters());
  EXPECT_NE(n1.parameters(), n3.parameters());
  // conv2: 42 x 32 x 8 x 8 weights after conv1's 6400 weights and 32 biases.
  const Eigen::VectorXf w = n1.parameters().segment(6432, 42 * 32 * 64);
  const double var = w.cast<double>().squaredNorm() / w.size();
  EXPECT_NEAR(var, 2.1 / (32 * 64), 0.05 * 2.1 / (32 * 64));
  EXPECT_EQ(n1.parameters().segment(6400, 32).cwiseAbs().maxCoeff(), 0.f);  // conv1 biases
}

TEST(nn_Network, BatchSizeDoesNotChangeEmbeddings) {
  // Batch 1 runs the views one after another with parallel convolutions;
  // larger batches give whole images to threads. Both must agree.
  const Network net(small_architecture(), 5);
  const Eigen::MatrixXf scenes = random_scenes<Eigen::MatrixXf>(net.architecture(), 9, 6);
  const Eigen::MatrixXf all = net.embed(scenes);
  for (int i = 0; i < 9; ++i) {
    const Eigen::MatrixXf one = net.embed(scenes.col(i));
    EXPECT_LT((one.col(0) - all.col(i)).cwiseAbs().maxCoeff(), 1e-5f) << i;
  }
}

TEST(nn_Network, SplittingTheLastImagesOverThreadsChangesNothing) {
  // Batch 1 has 3 view images: with 2 threads either two go to the threads
  // whole and the third is split, or all three go whole.
  using Engine = nn::Engine<double>;
  const NetworkArchitecture a = small_architecture();
  Engine split(a), whole(a);
  split.initialize(2);
  whole.set_parameters(split.parameters());
  split.set_split_policy(Engine::SplitPolicy::kAlways);
  whole.set_split_policy(Engine::SplitPolicy::kNever);
  for (int n : {1, 3}) {
    const Eigen::MatrixXd scenes = random_scenes<Eigen::MatrixXd>(a, n, 20 + n);
    const Eigen::MatrixXd r = Eigen::MatrixXd::Random(a.embedding_size(), n);
    Engine::Tape ts, tw;
    EXPECT_EQ(split.forward(scenes, &ts, nullptr), whole.forward(scenes, &tw, nullptr));
    Eigen::MatrixXd gs, gw;
    Eigen::VectorXd ps = Eigen::VectorXd::Zero(split.parameters().size());
    Eigen::VectorXd pw = ps;
    split.backward(ts, r, &gs, &ps);
    whole.backward(tw, r, &gw, &pw);
    EXPECT_EQ(gs, gw);
    EXPECT_LT((ps - pw).cwiseAbs().maxCoeff(), 1e-12 * (1 + ps.cwiseAbs().maxCoeff()));
  }
}

TEST(nn_Network, ConstModelEmbedsFromSeveralThreadsAtOnce) {
  const Network net(small_architecture(), 5);
  const int kThreads = 4, kScenes = 6;
  std::vector<Eigen::MatrixXf> inputs, serial;
  for (int t = 0; t < kThreads; ++t) {
    inputs.push_back(random_scenes<Eigen::MatrixXf>(net.architecture(), kScenes, 100 + t));
    serial.push_back(net.embed(inputs.back()));
  }
  std::vector<Eigen::MatrixXf> embeds(kThreads), grads(kThreads), serial_grads(kThreads);
  for (int t = 0; t < kThreads; ++t) {
    ForwardTape tape;
    net.embed(inputs[t], &tape);
    serial_grads[t] = net.input_gradient(tape, Eigen::MatrixXf::Ones(4, kScenes));
  }
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      for (int rep = 0; rep < 5; ++rep) {
        embeds[t] = net.embed(inputs[t]);
        ForwardTape tape;
        net.embed(inputs[t], &tape);
        grads[t] = net.input_gradient(tape, Eigen::MatrixXf::Ones(4, kScenes));
      }
    });
  }
  for (auto& th : threads) th.join();
  for (int t = 0; t < kThreads; ++t) {
    EXPECT_EQ(embeds[t], serial[t]) << t;
    EXPECT_EQ(grads[t], serial_grads[t]) << t;
  }
}

TEST(nn_Network, ReusedWorkspaceGivesTheSameGradients) {
  const Network net(small_architecture(), 5);
  const Eigen::MatrixXf big = random_scenes<Eigen::MatrixXf>(net.architecture(), 12, 1);
  const Eigen::MatrixXf small = random_scenes<Eigen::MatrixXf>(net.architecture(), 6, 2);
  ForwardTape workspace;
  LossOptions loss;
  Eigen::VectorXf g1, g2, g3, g4;
  const TripletStats s1 = net.triplet_gradient(big, loss, 3, &g1, &workspace);
  net.triplet_gradient(small, loss, 4, &g2, &workspace);  // reuses the larger buffer
  const TripletStats s3 = net.triplet_gradient(big, loss, 3, &g3);
  net.triplet_gradient(small, loss, 4, &g4);
  EXPECT_EQ(g1, g3);
  EXPECT_EQ(g2, g4);
  EXPECT_EQ(s1.loss, s3.loss);
}

TEST(nn_Network, RejectsInputOfTheWrongSizeAndForeignTapes) {
  const Network net(small_architecture(), 5), other(small_architecture(), 6);
  EXPECT_THROW(net.embed(Eigen::MatrixXf::Zero(10, 1)), DataError);
  Eigen::MatrixXf nan = random_scenes<Eigen::MatrixXf>(net.architecture(), 1, 1);
  nan(5, 0) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(net.embed(nan), DataError);
  ForwardTape tape;
  other.embed(random_scenes<Eigen::MatrixXf>(other.architecture(), 1, 1), &tape);
  EXPECT_THROW(net.input_gradient(tape, Eigen::MatrixXf::Zero(4, 1)), DataError);
  ForwardTape empty;
  EXPECT_THROW(net.input_gradient(empty, Eigen::MatrixXf::Zero(4, 1)), DataError);
}

}  // namespace
}  // namespace spatialrel
