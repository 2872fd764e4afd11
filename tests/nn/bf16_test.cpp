// The bf16 path (Precision::kBf16, AMX tiles): every layer kind against the
// fp32 reference within bounds that follow from bf16 rounding, the whole
// network against fp32, the run-time dispatch and its fallback.
//
// The bounds. bf16 keeps 8 significand bits, so rounding a value to bf16
// (to nearest) changes it by a relative amount |d| <= u = 2^-8. A product
// of two rounded operands is exact in fp32, so it is off by a factor
// (1 + d1)(1 + d2): relative error <= 2u + u^2. The fp32 sum of n such
// products adds at most about n * 2^-24 relative to the sum of their
// magnitudes. Hence for out = sum_i a_i b_i over a reduction of length n
//   |out_bf16 - out| <= (2u + u^2 + (n + 2) 2^-24) * sum_i |a_i b_i|    (1)
// and, against the exact sum of the ROUNDED operands,
//   |out_bf16 - out_rounded| <= (n + 2) 2^-24 * sum_i |a'_i b'_i|        (2)
// Bound (1) is what a user of bf16 gets; bound (2) is tight enough that a
// wrong index, a missing tap or a wrong sign fails it (one term of n is
// ~1/n of the magnitude sum, n * 2^-24 is far smaller for n < 4096).
// Every CPU without AMX runs the fallback instead, and the tests then check
// that it is reported and that bf16 requests give the fp32 results.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <random>
#include <thread>
#include <vector>

#include "nn/amx.hpp"
#include "nn/engine.hpp"
#include "nn/engine_bf16.hpp"
#include "nn/kernels.hpp"
#include "nn/reference_conv.hpp"
#include "spatialrel/network.hpp"
#include "spatialrel/optimizer.hpp"
#include "support/run_tool.hpp"

namespace spatialrel::nn {
namespace {

constexpr double kU = 1.0 / 256;             // bf16 unit roundoff, 2^-8
constexpr double kU32 = 1.0 / 16777216.0;    // fp32, 2^-24

// Round to the nearest bf16 (ties to even), in the test's own words: keep
// the top 16 bits of the float, rounding on the dropped 16.
float round_bf16(float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  const std::uint32_t dropped = u & 0xFFFFu, kept = u >> 16;
  std::uint32_t r = kept;
  if (dropped > 0x8000u || (dropped == 0x8000u && (kept & 1u))) ++r;
  r <<= 16;
  float out;
  std::memcpy(&out, &r, 4);
  return out;
}

std::vector<float> random_vector(std::size_t n, std::mt19937& rng, double scale = 1.0) {
  std::uniform_real_distribution<double> u(-scale, scale);
  std::vector<float> v(n);
  for (float& x : v) x = static_cast<float>(u(rng));
  return v;
}
std::vector<double> to_double(const std::vector<float>& v, bool round, bool absolute) {
  std::vector<double> d(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    const double x = round ? round_bf16(v[i]) : v[i];
    d[i] = absolute ? std::abs(x) : x;
  }
  return d;
}

// Checks `got` against both bounds: (1) against `exact` (fp32 operands),
// (2) against `rounded` (bf16-rounded operands, exact sums); `magnitude`
// is sum |a b| of the rounded operands, `n` the reduction length.
void expect_within_bf16_bounds(const std::vector<float>& got, const std::vector<double>& exact,
                               const std::vector<double>& rounded,
                               const std::vector<double>& magnitude, int n, const std::string& what) {
  ASSERT_EQ(got.size(), exact.size());
  const double tol1 = 2 * kU + kU * kU + (n + 2) * kU32;
  const double tol2 = (n + 2) * kU32;
  double sum1 = 0, sum2 = 0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    // The magnitude of the unrounded operands is at most 1 / (1 - u)^2 times it.
    const double m = magnitude[i] / ((1 - kU) * (1 - kU)) + 1e-30;
    const double e1 = std::abs(got[i] - exact[i]), e2 = std::abs(got[i] - rounded[i]);
    sum1 += e1;
    sum2 += e2;
    ASSERT_LE(e1, tol1 * m) << what << " at " << i << ": " << got[i] << " vs " << exact[i];
    ASSERT_LE(e2, tol2 * m) << what << " at " << i << ": " << got[i] << " vs rounded " << rounded[i];
  }
  // The kernels did round to bf16 (they are not an fp32 path in disguise):
  // their results are much nearer the sums of the rounded operands.
  EXPECT_LT(sum2, 0.5 * sum1) << what;
}

// The AMX kernels of this machine, or null; without them every layer test
// checks the fallback's report instead (and FallbackMatchesFp32Exactly the
// results).
const AmxKernels* amx_or_report_fallback() {
  const AmxKernels* k = amx_kernels();
  if (k == nullptr) {
    EXPECT_EQ(Network::effective_precision(Precision::kBf16), Precision::kFp32);
    EXPECT_STREQ(Network::kernel_isa(Precision::kBf16), Network::kernel_isa(Precision::kFp32));
    EXPECT_FALSE(cpu_supports(Isa::kAmx) &&
                 isa_limit(std::getenv("SPATIALREL_ISA")) == Isa::kAmx);
  }
  return k;
}

struct ConvCase {
  int ci, co, k, H, W;
};
// The fp32 kernel cases plus the paper's layer shapes (smaller images):
// two input channels with k = 10 (column groups in the weight gradient),
// 42 channels (a partial channel group and an odd number of output tiles),
// 128 channels (four pairs of output tiles).
const ConvCase kCases[] = {
    {2, 32, 10, 17, 13}, {3, 7, 8, 9, 11},  {5, 13, 6, 7, 7},   {4, 6, 4, 13, 13},
    {6, 5, 3, 4, 9},     {3, 12, 2, 4, 4},  {2, 3, 1, 5, 6},    {1, 1, 5, 3, 2},
    {7, 9, 4, 1, 1},     {2, 32, 10, 24, 24}, {32, 42, 8, 12, 11}, {42, 64, 6, 9, 9},
    {64, 128, 4, 7, 7},  {128, 128, 2, 4, 4}, {17, 20, 3, 6, 5},
};

TEST(nn_Bf16Conv, ForwardWithinBf16BoundsOfFp32) {
  const AmxKernels* K = amx_or_report_fallback();
  if (K == nullptr) return;
  std::mt19937 rng(11);
  for (const ConvCase& c : kCases) {
    const ConvGeometry g(c.ci, c.co, c.k, c.H, c.W);
    const auto in = random_vector(c.ci * c.H * c.W, rng);
    const auto w = random_vector(c.co * c.ci * c.k * c.k, rng);
    const auto b = random_vector(c.co, rng);
    const std::vector<double> zero_b(c.co, 0.0);
    std::vector<float> got(c.co * c.H * c.W);
    conv2d_forward_bf16(*K, g, in.data(), w.data(), b.data(), got.data());
    std::vector<double> exact(got.size()), rounded(got.size()), mag(got.size());
    const auto bd = to_double(b, false, false);
    reference::conv2d_forward(c.ci, c.co, c.k, c.H, c.W, to_double(in, false, false).data(),
                              to_double(w, false, false).data(), bd.data(), exact.data());
    reference::conv2d_forward(c.ci, c.co, c.k, c.H, c.W, to_double(in, true, false).data(),
                              to_double(w, true, false).data(), bd.data(), rounded.data());
    reference::conv2d_forward(c.ci, c.co, c.k, c.H, c.W, to_double(in, true, true).data(),
                              to_double(w, true, true).data(), zero_b.data(), mag.data());
    // The bias is added in fp32: one more rounding of the sum.
    for (std::size_t i = 0; i < mag.size(); ++i) mag[i] += std::abs(bd[i / (c.H * c.W)]);
    expect_within_bf16_bounds(got, exact, rounded, mag, c.ci * c.k * c.k,
                              "conv forward ci " + std::to_string(c.ci) + " co " +
                                  std::to_string(c.co) + " k " + std::to_string(c.k));
  }
}

TEST(nn_Bf16Conv, InputAndWeightGradientsWithinBf16BoundsOfFp32) {
  const AmxKernels* K = amx_or_report_fallback();
  if (K == nullptr) return;
  std::mt19937 rng(12);
  for (const ConvCase& c : kCases) {
    const ConvGeometry g(c.ci, c.co, c.k, c.H, c.W);
    const auto in = random_vector(c.ci * c.H * c.W, rng);
    const auto w = random_vector(c.co * c.ci * c.k * c.k, rng);
    const auto dout = random_vector(c.co * c.H * c.W, rng);
    std::vector<float> din(in.size()), dw(w.size()), db(c.co);
    conv2d_backward_bf16(*K, g, in.data(), w.data(), dout.data(), din.data(), dw.data(), db.data());
    auto run_reference = [&](bool round, bool absolute, std::vector<double>* rin,
                             std::vector<double>* rw, std::vector<double>* rb) {
      rin->resize(in.size());
      rw->resize(w.size());
      rb->resize(c.co);
      reference::conv2d_backward(c.ci, c.co, c.k, c.H, c.W, to_double(in, round, absolute).data(),
                                 to_double(w, round, absolute).data(),
                                 to_double(dout, round, absolute).data(), rin->data(), rw->data(),
                                 rb->data());
    };
    std::vector<double> ein, ew, eb, rin, rw, rb, min, mw, mb;
    run_reference(false, false, &ein, &ew, &eb);
    run_reference(true, false, &rin, &rw, &rb);
    run_reference(true, true, &min, &mw, &mb);
    const std::string shape = " ci " + std::to_string(c.ci) + " co " + std::to_string(c.co) +
                              " k " + std::to_string(c.k) + " " + std::to_string(c.H) + "x" +
                              std::to_string(c.W);
    // din(i, y, x) sums co * k * k products, dw(o, i, u, v) H * W products.
    expect_within_bf16_bounds(din, ein, rin, min, c.co * c.k * c.k, "conv input gradient" + shape);
    expect_within_bf16_bounds(dw, ew, rw, mw, c.H * c.W, "conv weight gradient" + shape);
    // The bias gradient sums the fp32 output gradient: fp32 accuracy.
    for (int o = 0; o < c.co; ++o) {
      double m = 0;
      for (int p = 0; p < c.H * c.W; ++p) m += std::abs(dout[o * c.H * c.W + p]);
      EXPECT_NEAR(db[o], eb[o], (c.H * c.W + 2) * kU32 * m + 1e-30) << "db" << shape;
    }
  }
}

TEST(nn_Bf16Dense, ForwardAndBackwardWithinBf16BoundsOfFp32) {
  const AmxKernels* K = amx_or_report_fallback();
  if (K == nullptr) return;
  std::mt19937 rng(13);
  struct DenseCase {
    int in, out, batch;
  };
  // The paper's fusion layer (6144 -> 64) with the batches of inference and
  // training, and sizes that are no multiple of the tiles.
  for (const DenseCase& c : {DenseCase{6144, 64, 1}, DenseCase{6144, 64, 96}, DenseCase{37, 5, 3},
                             DenseCase{100, 33, 17}}) {
    Eigen::MatrixXf w(c.out, c.in), x(c.in, c.batch), dz(c.out, c.batch);
    auto fill = [&](Eigen::MatrixXf* m) {
      const auto v = random_vector(static_cast<std::size_t>(m->size()), rng);
      std::copy(v.begin(), v.end(), m->data());
    };
    fill(&w);
    fill(&x);
    fill(&dz);
    const Eigen::MatrixXd wd = w.cast<double>(), xd = x.cast<double>(), dzd = dz.cast<double>();
    auto rounded = [](const Eigen::MatrixXf& m) {
      return m.unaryExpr([](float v) { return static_cast<double>(round_bf16(v)); }).eval();
    };
    const Eigen::MatrixXd wr = rounded(w), xr = rounded(x), dzr = rounded(dz);
    auto flat = [](const Eigen::MatrixXd& m) {
      return std::vector<double>(m.data(), m.data() + m.size());
    };
    auto flatf = [](const Eigen::MatrixXf& m) {
      return std::vector<float>(m.data(), m.data() + m.size());
    };
    const std::string shape = " " + std::to_string(c.in) + " -> " + std::to_string(c.out) +
                              " batch " + std::to_string(c.batch);
    const Eigen::MatrixXf z = dense_forward_bf16(*K, w, x);
    expect_within_bf16_bounds(flatf(z), flat(wd * xd), flat(wr * xr),
                              flat(wr.cwiseAbs() * xr.cwiseAbs()), c.in, "dense forward" + shape);
    Eigen::MatrixXf dx, dw;
    dense_backward_bf16(*K, w, x, dz, &dx, &dw);
    expect_within_bf16_bounds(flatf(dx), flat(wd.transpose() * dzd), flat(wr.transpose() * dzr),
                              flat(wr.cwiseAbs().transpose() * dzr.cwiseAbs()), c.out,
                              "dense input gradient" + shape);
    expect_within_bf16_bounds(flatf(dw), flat(dzd * xd.transpose()), flat(dzr * xr.transpose()),
                              flat(dzr.cwiseAbs() * xr.cwiseAbs().transpose()), c.batch,
                              "dense weight gradient" + shape);
  }
}

// ------------------------------------------------------------ the network

NetworkArchitecture small_architecture() {
  NetworkArchitecture a;
  a.resolution = 13;
  a.view_layers = {LayerSpec::Conv(4, 3), LayerSpec::Elu(), LayerSpec::MaxPool(),  // 13 -> 7
                   LayerSpec::Conv(5, 4), LayerSpec::Elu(), LayerSpec::MaxPool(),  // 7 -> 4
                   LayerSpec::Conv(3, 2),                                            // no ELU
                   LayerSpec::Conv(16, 1), LayerSpec::Elu()};
  a.fusion_layers = {LayerSpec::Dense(6), LayerSpec::Elu(), LayerSpec::Dropout(0.5),
                     LayerSpec::Dense(4)};
  return a;
}

Eigen::MatrixXf random_scenes(const NetworkArchitecture& a, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> depth(0, 98);
  std::bernoulli_distribution occupied(0.4);
  Eigen::MatrixXf s(a.input_size(), n);
  for (Eigen::Index i = 0; i < s.size(); ++i)
    s.data()[i] = occupied(rng) ? static_cast<float>(100 + depth(rng)) : 0.f;
  return s;
}

double relative(const Eigen::MatrixXf& a, const Eigen::MatrixXf& b) {
  return (a - b).norm() / b.norm();
}

TEST(nn_Bf16Network, FallbackMatchesFp32Exactly) {
  // An engine without AMX kernels (what every CPU without AMX runs, and
  // what SPATIALREL_ISA=avx512 selects) answers bf16 requests in fp32.
  for (const NetworkArchitecture& a : {small_architecture(), NetworkArchitecture::Paper(32)}) {
    Engine<float> engine(a);
    engine.initialize(3);
    engine.set_amx_kernels(nullptr);
    EXPECT_EQ(engine.effective(Precision::kBf16), Precision::kFp32);
    const Eigen::MatrixXf scenes = random_scenes(a, 3, 4);
    const Eigen::MatrixXf r = Eigen::MatrixXf::Random(a.embedding_size(), 3);
    const std::uint64_t seed = 9;
    Engine<float>::Tape t32, t16;
    const Eigen::MatrixXf e32 = engine.forward(scenes, &t32, &seed, Precision::kFp32);
    const Eigen::MatrixXf e16 = engine.forward(scenes, &t16, &seed, Precision::kBf16);
    EXPECT_EQ(e16, e32);
    EXPECT_EQ(t16.precision, Precision::kFp32);
    Eigen::MatrixXf d32, d16;
    Eigen::VectorXf p32 = Eigen::VectorXf::Zero(engine.parameters().size()), p16 = p32;
    engine.backward(t32, r, &d32, &p32);
    engine.backward(t16, r, &d16, &p16);
    EXPECT_EQ(d16, d32);
    EXPECT_EQ(p16, p32);
  }
}

// Where AMX runs: the paper's network at 100 px in bf16 against fp32 (a
// random initialisation on random projection-like scenes). The embedding
// differs by about u = 2^-8 (each layer's rounding, partly averaged
// out). The gradients differ more, and not because of the products: each
// of the five max-pooling layers routes its gradient to the largest value
// of a window, and where two are within bf16 rounding of each other bf16
// and fp32 pick different pixels; a rounding step of an activation also
// moves the activations after it, which then round differently in turn.
// MatchesAnEmulationOfItsRoundingInDouble shows that the path computes what
// its rounding implies; this test bounds what that costs against fp32.
// Measured on this project's machine: embedding 0.5 %, input gradient
// 22 % in norm (cosine 0.976), parameter gradient 3 %.
TEST(nn_Bf16Network, PaperNetworkMatchesFp32WithinBf16Accuracy) {
  const AmxKernels* K = amx_or_report_fallback();
  if (K == nullptr) return;
  const Network net(NetworkArchitecture::Paper(100), 1);
  const Eigen::MatrixXf scenes = random_scenes(net.architecture(), 2, 21);
  ForwardTape t32, t16;
  const Eigen::MatrixXf e32 = net.embed(scenes, &t32, Precision::kFp32);
  const Eigen::MatrixXf e16 = net.embed(scenes, &t16, Precision::kBf16);
  const double de = relative(e16, e32);
  EXPECT_LT(de, 4 * kU);
  EXPECT_GT(de, 0) << "bf16 gave the fp32 result: is the AMX path running?";
  const Eigen::MatrixXf r = Eigen::MatrixXf::Random(64, 2);
  const Eigen::MatrixXf g32 = net.input_gradient(t32, r);
  const Eigen::MatrixXf g16 = net.input_gradient(t16, r);
  const double dg = relative(g16, g32);
  const double cg = g16.cwiseProduct(g32).sum() / (g16.norm() * g32.norm());
  EXPECT_LT(dg, 0.5);
  EXPECT_GT(cg, 0.9);
  LossOptions loss;
  Eigen::VectorXf w32, w16;
  const Eigen::MatrixXf triplets = random_scenes(net.architecture(), 6, 22);
  const TripletStats s32 =
      net.triplet_gradient(triplets, loss, 5, &w32, nullptr, nullptr, Precision::kFp32);
  const TripletStats s16 =
      net.triplet_gradient(triplets, loss, 5, &w16, nullptr, nullptr, Precision::kBf16);
  EXPECT_NEAR(s16.loss, s32.loss, 4 * kU * std::abs(s32.loss));
  const double dw = (w16 - w32).norm() / w32.norm();
  EXPECT_LT(dw, 0.1);
  std::cout << "bf16 vs fp32 at 100 px (relative): embedding " << de << ", input gradient " << dg
            << " (cosine " << cg << "), parameter gradient " << dw << "\n";
}

TEST(nn_Bf16Network, SplittingImagesOverThreadsChangesNothing) {
  const AmxKernels* K = amx_or_report_fallback();
  if (K == nullptr) return;
  // Batch 1 has 3 view images: with 2 threads either two go to the threads
  // whole and the third is split (every kernel over the team), or all
  // three go whole. Each tile product is computed by one thread in the same
  // order either way; only the sum of the threads' weight gradients is
  // ordered differently.
  const NetworkArchitecture a = small_architecture();
  Engine<float> split(a), whole(a);
  split.initialize(2);
  whole.set_parameters(split.parameters());
  split.set_split_policy(Engine<float>::SplitPolicy::kAlways);
  whole.set_split_policy(Engine<float>::SplitPolicy::kNever);
  const std::uint64_t seed = 3;
  for (int n : {1, 5}) {
    const Eigen::MatrixXf scenes = random_scenes(a, n, 30 + n);
    const Eigen::MatrixXf r = Eigen::MatrixXf::Random(a.embedding_size(), n);
    Engine<float>::Tape ts, tw;
    EXPECT_EQ(split.forward(scenes, &ts, &seed, Precision::kBf16),
              whole.forward(scenes, &tw, &seed, Precision::kBf16));
    Eigen::MatrixXf gs, gw;
    Eigen::VectorXf ps = Eigen::VectorXf::Zero(split.parameters().size()), pw = ps;
    split.backward(ts, r, &gs, &ps);
    whole.backward(tw, r, &gw, &pw);
    EXPECT_EQ(gs, gw);
    EXPECT_LT((ps - pw).cwiseAbs().maxCoeff(), 1e-5f * (1 + pw.cwiseAbs().maxCoeff()));
  }
}

TEST(nn_Bf16Network, BatchSizeAndThreadsDoNotChangeEmbeddings) {
  const AmxKernels* K = amx_or_report_fallback();
  if (K == nullptr) return;
  const Network net(small_architecture(), 5);
  const Eigen::MatrixXf scenes = random_scenes(net.architecture(), 9, 6);
  const Eigen::MatrixXf all = net.embed(scenes, Precision::kBf16);
  for (int i = 0; i < 9; ++i)
    EXPECT_EQ(net.embed(scenes.col(i), Precision::kBf16).col(0), all.col(i)) << i;
  std::vector<Eigen::MatrixXf> out(4);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (int rep = 0; rep < 3; ++rep) {
        ForwardTape tape;
        net.embed(scenes, &tape, Precision::kBf16);
        out[t] = net.input_gradient(tape, Eigen::MatrixXf::Ones(4, 9));
      }
    });
  for (auto& th : threads) th.join();
  ForwardTape tape;
  net.embed(scenes, &tape, Precision::kBf16);
  const Eigen::MatrixXf serial = net.input_gradient(tape, Eigen::MatrixXf::Ones(4, 9));
  for (int t = 0; t < 4; ++t) EXPECT_EQ(out[t], serial) << t;
}

TEST(nn_Bf16Network, TrainsTwoSyntheticClassesApart) {
  // Whatever the CPU: bf16 training (or its fp32 fallback) must learn.
  NetworkArchitecture a;
  a.resolution = 16;
  a.view_layers = {LayerSpec::Conv(8, 5), LayerSpec::Elu(), LayerSpec::MaxPool(),
                   LayerSpec::Conv(8, 3), LayerSpec::Elu(), LayerSpec::MaxPool()};
  a.fusion_layers = {LayerSpec::Dense(16), LayerSpec::Elu(), LayerSpec::Dropout(0.5)};
  std::mt19937 rng(7);
  // Two 3x3 blocks in every view, side by side (class 0) or stacked (1).
  auto scene = [&](int label, float* s) {
    std::uniform_int_distribution<int> pos(1, 7), gap(4, 6);
    std::fill(s, s + 6 * 256, 0.f);
    for (int v = 0; v < 3; ++v) {
      const int y0 = pos(rng), x0 = pos(rng), g = gap(rng);
      for (int dy = 0; dy < 3; ++dy)
        for (int dx = 0; dx < 3; ++dx) {
          s[((2 * v) * 16 + y0 + dy) * 16 + x0 + dx] = 120;
          s[((2 * v + 1) * 16 + y0 + dy + (label ? g : 0)) * 16 + x0 + dx + (label ? 0 : g)] = 140;
        }
    }
  };
  auto batch = [&](int T) {
    Eigen::MatrixXf b(6 * 256, 3 * T);
    for (int t = 0; t < T; ++t) {
      const int l = t % 2;
      scene(l, b.col(3 * t).data());
      scene(l, b.col(3 * t + 1).data());
      scene(1 - l, b.col(3 * t + 2).data());
    }
    return b;
  };
  Network net(a, 11);
  OptimizerOptions oo;
  oo.type = OptimizerOptions::Type::kAdam;
  oo.sgdr_period = 0;
  oo.learning_rate = 2e-3;
  Optimizer opt(oo, net.parameter_count());
  TrainStepOptions to;
  to.precision = Precision::kBf16;
  const Eigen::MatrixXf held_out = batch(64);
  for (int step = 0; step < 300; ++step) train_step(batch(8), to, step, &net, &opt);
  const TripletStats after = triplet_loss(LossOptions{}, net.embed(held_out, Precision::kBf16), nullptr);
  EXPECT_GE(after.accuracy, 0.95);
  EXPECT_LT(after.mean_positive_distance, 0.5 * after.mean_negative_distance);
}

// An emulation of the bf16 path's arithmetic in double precision: the
// same operands rounded to bf16 at the same places (every conv and dense
// input, the weights, the output gradients entering the backward products),
// everything else exact. The AMX path agrees with it up to its fp32
// accumulation, which is what this checks - the whole bf16 image pipeline:
// bias, pooling and its argmax, ELU and its derivative, the layouts, several
// channel vectors, odd tile counts. The agreement is not exact: where an
// activation lies within the fp32 noise of a bf16 rounding boundary, or two
// values of a pooling window within that noise of each other, the two
// round or route differently. In these small networks that happens a few
// times (measured: embeddings within 3e-7, gradients within 1e-4); in deep
// ones such flips perturb the next layers by a bf16 step and multiply (the
// paper's network at 32 px: 0.4 % on the embeddings), so the emulation is
// run on networks a flip cannot dominate.
struct Emulation {
  const NetworkArchitecture& a;
  const Plan& plan;
  Eigen::VectorXd w;  // the parameters

  struct Block {
    std::vector<double> in;   // rounded conv input, ci x H x W
    std::vector<double> out;  // block output (after ELU / pool): the next input before rounding
    std::vector<int> argmax;  // per pooled value: flat index into H x W of the winner
  };
  static double r(double v) { return round_bf16(static_cast<float>(v)); }
  static double elu(double x) { return x > 0 ? x : std::expm1(x); }
  static double elu_d(double y) { return y > 0 ? 1 : y + 1; }

  std::vector<double> rounded_weights(const ConvStage& s) const {
    std::vector<double> v(w.data() + s.weight_offset, w.data() + s.bias_offset);
    for (double& x : v) x = r(x);
    return v;
  }

  // One view image; returns its features.
  std::vector<Block> forward_view(const float* raw, std::vector<double>* features) const {
    std::vector<Block> blocks;
    const int R = a.resolution;
    std::vector<double> x(static_cast<std::size_t>(a.channels_per_view) * R * R);
    for (std::size_t i = 0; i < x.size(); ++i)
      x[i] = r(raw[i] * static_cast<float>(a.input_scale) + static_cast<float>(a.input_offset));
    for (std::size_t l = 0; l < plan.conv.size(); ++l) {
      const ConvStage& s = plan.conv[l];
      const ConvGeometry& g = s.geo;
      Block b;
      b.in = x;
      std::vector<double> conv(static_cast<std::size_t>(g.co) * g.H * g.W);
      reference::conv2d_forward(g.ci, g.co, g.k, g.H, g.W, b.in.data(), rounded_weights(s).data(),
                                w.data() + s.bias_offset, conv.data());
      const int Ho = s.out_h, Wo = s.out_w;
      b.out.assign(static_cast<std::size_t>(g.co) * Ho * Wo, 0);
      if (s.pool) b.argmax.assign(b.out.size(), 0);
      for (int c = 0; c < g.co; ++c)
        for (int i = 0; i < Ho; ++i)
          for (int j = 0; j < Wo; ++j) {
            int best = i * g.W + j;
            if (s.pool) {
              best = 2 * i * g.W + 2 * j;
              for (int wy = 0; wy < 2; ++wy)
                for (int wx = 0; wx < 2; ++wx) {
                  const int y = std::min(2 * i + wy, g.H - 1), xx = std::min(2 * j + wx, g.W - 1);
                  if (conv[c * g.H * g.W + y * g.W + xx] > conv[c * g.H * g.W + best]) best = y * g.W + xx;
                }
              b.argmax[(c * Ho + i) * Wo + j] = best;
            }
            const double v = conv[c * g.H * g.W + best];
            b.out[(c * Ho + i) * Wo + j] = s.elu ? elu(v) : v;
          }
      x = b.out;
      if (l + 1 < plan.conv.size()) {
        for (double& v : x) v = r(v);
      }
      blocks.push_back(std::move(b));
    }
    *features = x;
    return blocks;
  }

  // dL/d(raw view) and the parameter gradients (added) from dL/d(features).
  void backward_view(const std::vector<Block>& blocks, std::vector<double> dnext, double* dw,
                     std::vector<double>* draw) const {
    for (int l = static_cast<int>(plan.conv.size()) - 1; l >= 0; --l) {
      const ConvStage& s = plan.conv[l];
      const ConvGeometry& g = s.geo;
      const Block& b = blocks[l];
      // The ELU derivative from the block output as the path keeps it:
      // rounded, except for the last block (fp32 features).
      const bool last = l + 1 == static_cast<int>(plan.conv.size());
      std::vector<double> G(static_cast<std::size_t>(g.co) * g.H * g.W, 0.0);
      const int Ho = s.out_h, Wo = s.out_w;
      for (int c = 0; c < g.co; ++c)
        for (int q = 0; q < Ho * Wo; ++q) {
          const double y = last ? b.out[c * Ho * Wo + q] : r(b.out[c * Ho * Wo + q]);
          double d = dnext[c * Ho * Wo + q];
          if (s.elu) d *= elu_d(y);
          G[c * g.H * g.W + (s.pool ? b.argmax[c * Ho * Wo + q] : q)] = d;
        }
      std::vector<double> Gr = G;
      for (double& v : Gr) v = r(v);
      std::vector<double> din(b.in.size()), dwl(static_cast<std::size_t>(g.co) * g.ci * g.k * g.k),
          db(g.co);
      reference::conv2d_backward(g.ci, g.co, g.k, g.H, g.W, b.in.data(), rounded_weights(s).data(),
                                 Gr.data(), din.data(), dwl.data(), db.data());
      for (std::size_t i = 0; i < dwl.size(); ++i) dw[s.weight_offset + i] += dwl[i];
      for (int c = 0; c < g.co; ++c)
        for (int q = 0; q < g.H * g.W; ++q) dw[s.bias_offset + c] += G[c * g.H * g.W + q];
      dnext = din;
    }
    *draw = dnext;
    for (double& v : *draw) v *= a.input_scale;
  }
};

TEST(nn_Bf16Network, MatchesAnEmulationOfItsRoundingInDouble) {
  const AmxKernels* K = amx_or_report_fallback();
  if (K == nullptr) return;
  NetworkArchitecture wide;
  wide.resolution = 20;
  wide.view_layers = {LayerSpec::Conv(20, 5), LayerSpec::Elu(), LayerSpec::MaxPool(),
                      LayerSpec::Conv(36, 3), LayerSpec::Elu(), LayerSpec::MaxPool(),
                      LayerSpec::Conv(40, 2), LayerSpec::Elu()};
  for (NetworkArchitecture a : {small_architecture(), wide}) {
  a.fusion_layers = {LayerSpec::Dense(6), LayerSpec::Elu()};  // one dense layer, no dropout
  Engine<float> engine(a);
  engine.initialize(5);
  Eigen::VectorXf p = engine.parameters();
  std::mt19937 rng(6);
  for (Eigen::Index i = 0; i < p.size(); ++i) p[i] += 0.05f * std::normal_distribution<float>()(rng);
  engine.set_parameters(p);
  const int N = a.resolution > 50 ? 1 : 3;
  const Eigen::MatrixXf scenes = random_scenes(a, N, 7);
  const Eigen::Index view_in = 2 * a.resolution * a.resolution;
  const Eigen::MatrixXf dz = Eigen::MatrixXf::Random(6, N);
  Engine<float>::Tape tape;
  const Eigen::MatrixXf e = engine.forward(scenes, &tape, nullptr, Precision::kBf16);
  Eigen::MatrixXf dinput;
  Eigen::VectorXf dparams = Eigen::VectorXf::Zero(p.size());
  engine.backward(tape, dz, &dinput, &dparams);

  const Emulation emu{a, engine.plan(), p.cast<double>()};
  const DenseStage& d = engine.plan().dense[0];
  const int F = engine.plan().features;
  Eigen::MatrixXd e_emu(6, N), din_emu(a.input_size(), N);
  Eigen::VectorXd dp_emu = Eigen::VectorXd::Zero(p.size());
  const Eigen::MatrixXd Wr =
      Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          emu.w.data() + d.weight_offset, d.out, d.in)
          .unaryExpr([](double v) { return Emulation::r(v); });
  for (int n = 0; n < N; ++n) {
    std::vector<std::vector<Emulation::Block>> views;
    Eigen::VectorXd feat(F);
    for (int v = 0; v < a.views; ++v) {
      std::vector<double> f;
      views.push_back(emu.forward_view(scenes.col(n).data() + v * view_in, &f));
      std::copy(f.begin(), f.end(), feat.data() + v * engine.plan().view_features);
    }
    const Eigen::VectorXd fr = feat.unaryExpr([](double v) { return Emulation::r(v); });
    Eigen::VectorXd z = Wr * fr + emu.w.segment(d.bias_offset, d.out);
    for (int o = 0; o < d.out; ++o) z[o] = Emulation::elu(z[o]);
    e_emu.col(n) = z;
    Eigen::VectorXd g = dz.col(n).cast<double>();
    for (int o = 0; o < d.out; ++o) g[o] *= Emulation::elu_d(z[o]);
    const Eigen::VectorXd gr = g.unaryExpr([](double v) { return Emulation::r(v); });
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
        dp_emu.data() + d.weight_offset, d.out, d.in) += gr * fr.transpose();
    dp_emu.segment(d.bias_offset, d.out) += g;
    const Eigen::VectorXd dfeat = Wr.transpose() * gr;
    for (int v = 0; v < a.views; ++v) {
      std::vector<double> dnext(dfeat.data() + v * engine.plan().view_features,
                                dfeat.data() + (v + 1) * engine.plan().view_features);
      std::vector<double> draw;
      emu.backward_view(views[v], dnext, dp_emu.data(), &draw);
      std::copy(draw.begin(), draw.end(), din_emu.col(n).data() + v * view_in);
    }
  }
  auto rel = [](const auto& x, const Eigen::MatrixXd& ref) {
    return (x.template cast<double>() - ref).norm() / ref.norm();
  };
  SCOPED_TRACE(std::to_string(a.resolution) + " px");
  EXPECT_LT(rel(e, e_emu), 1e-5);
  EXPECT_LT(rel(dinput, din_emu), 1e-3);
  EXPECT_LT(rel(dparams, Eigen::MatrixXd(dp_emu)), 1e-3);
  // Block by block, so that no small layer hides in the norm of a large one.
  for (const ConvStage& st : engine.plan().conv) {
    const Eigen::Index n = st.bias_offset + st.geo.co - st.weight_offset;
    EXPECT_LT(rel(Eigen::VectorXf(dparams.segment(st.weight_offset, n)),
                  Eigen::MatrixXd(dp_emu.segment(st.weight_offset, n))), 1e-3)
        << "conv " << st.geo.ci << " -> " << st.geo.co;
  }
  }
}

// ------------------------------------------------------------- dispatch

TEST(nn_Bf16Dispatch, SpatialrelIsaValuesOrderTheKernelSets) {
  EXPECT_EQ(isa_limit(nullptr), Isa::kAmx);
  EXPECT_EQ(isa_limit("generic"), Isa::kGeneric);
  EXPECT_EQ(isa_limit("avx2"), Isa::kAvx2);
  EXPECT_EQ(isa_limit("avx512"), Isa::kAvx512);
  EXPECT_EQ(isa_limit("amx"), Isa::kAmx);
  EXPECT_EQ(isa_limit("something-else"), Isa::kAmx);
  // AMX implies the AVX-512 set of the fp32 kernels; none has fp32 tables.
  if (cpu_supports(Isa::kAmx)) {
    EXPECT_TRUE(cpu_supports(Isa::kAvx512));
  }
  EXPECT_EQ(kernels_for<float>(Isa::kAmx), nullptr);
  EXPECT_STREQ(to_string(Precision::kBf16), "bf16");
  Precision p = Precision::kFp32;
  EXPECT_TRUE(parse_precision("bf16", &p));
  EXPECT_EQ(p, Precision::kBf16);
  EXPECT_FALSE(parse_precision("fp16", &p));
  EXPECT_EQ(p, Precision::kBf16);
}

// What this process runs, checked against what its environment and CPU
// allow. Run as is, and by the next test in child processes with
// SPATIALREL_ISA set.
TEST(nn_Bf16Dispatch, ReportsTheKernelsItRuns) {
  const char* env = std::getenv("SPATIALREL_ISA");
  const bool amx = isa_limit(env) == Isa::kAmx && cpu_supports(Isa::kAmx);
  EXPECT_EQ(amx_kernels() != nullptr, amx);
  EXPECT_EQ(Network::effective_precision(Precision::kBf16), amx ? Precision::kBf16 : Precision::kFp32);
  EXPECT_EQ(Network::effective_precision(Precision::kFp32), Precision::kFp32);
  if (amx) {
    EXPECT_STREQ(Network::kernel_isa(Precision::kBf16), "amx-bf16");
  } else {
    EXPECT_STREQ(Network::kernel_isa(Precision::kBf16), Network::kernel_isa(Precision::kFp32));
  }
  const Network net(small_architecture(), 4);
  const Eigen::MatrixXf scenes = random_scenes(net.architecture(), 2, 8);
  const Eigen::MatrixXf e32 = net.embed(scenes, Precision::kFp32);
  const Eigen::MatrixXf e16 = net.embed(scenes, Precision::kBf16);
  if (amx) {
    EXPECT_NE(e16, e32);
    EXPECT_LT(relative(e16, e32), 0.03);
  } else {
    EXPECT_EQ(e16, e32);
  }
  std::cout << "bf16 kernels: " << Network::kernel_isa(Precision::kBf16) << "\n";
}

TEST(nn_Bf16Dispatch, SpatialrelIsaSwitchesTheAmxPathOff) {
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  const std::string scratch = ::testing::TempDir();
  const std::string best_fp32 = Network::kernel_isa(Precision::kFp32);
  struct Case {
    const char* env;
    std::string expect;  // the kernels a bf16 request runs on in the child
  };
  std::vector<Case> cases = {{"avx512", best_fp32}, {"generic", "generic"}};
  cases.push_back({"amx", cpu_supports(Isa::kAmx) ? "amx-bf16" : best_fp32});
  for (const Case& c : cases) {
    const spatialrel::testing::ToolResult r = spatialrel::testing::run_tool(
        "/usr/bin/env",
        {std::string("SPATIALREL_ISA=") + c.env, self,
         "--gtest_filter=nn_Bf16Dispatch.ReportsTheKernelsItRuns"},
        scratch);
    EXPECT_EQ(r.exit_code, 0) << c.env << "\n" << r.out << r.err;
    EXPECT_NE(r.out.find("[  PASSED  ] 1 test"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("bf16 kernels: " + c.expect + "\n"), std::string::npos)
        << "SPATIALREL_ISA=" << c.env << ":\n" << r.out;
  }
}

}  // namespace
}  // namespace spatialrel::nn
