// The layers one by one: fast kernels against the reference loops (every
// instruction set this CPU has) and every backward pass against central
// finite differences in double precision.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "nn/kernels.hpp"
#include "nn/layers.hpp"
#include "support/finite_difference.hpp"
#include "nn/reference_conv.hpp"

namespace spatialrel::nn {
namespace {

using testing_fd = spatialrel::testing::FiniteDifferenceOptions;
using spatialrel::testing::CheckGradient;

template <typename S>
std::vector<S> random_vector(std::size_t n, std::mt19937& rng, double scale = 1.0) {
  std::uniform_real_distribution<double> u(-scale, scale);
  std::vector<S> v(n);
  for (S& x : v) x = static_cast<S>(u(rng));
  return v;
}

std::vector<const KernelTable<float>*> float_tables() {
  std::vector<const KernelTable<float>*> t;
  for (Isa isa : {Isa::kGeneric, Isa::kAvx2, Isa::kAvx512})
    if (const auto* k = kernels_for<float>(isa)) t.push_back(k);
  return t;
}

struct ConvCase {
  int ci, co, k, H, W;
};
const ConvCase kConvCases[] = {
    {2, 32, 10, 17, 13}, {3, 7, 8, 9, 11}, {5, 13, 6, 7, 7}, {4, 6, 4, 13, 13}, {6, 5, 3, 4, 9},
    {3, 12, 2, 4, 4},    {2, 3, 1, 5, 6},  {1, 1, 5, 3, 2},  {7, 9, 4, 1, 1},
};

TEST(nn_ConvKernel, ForwardMatchesReferenceOnEveryIsa) {
  std::mt19937 rng(1);
  for (const auto* table : float_tables()) {
   for (bool cv : {false, true}) {
    for (const ConvCase& c : kConvCases) {
      const ConvGeometry g(c.ci, c.co, c.k, c.H, c.W);
      const auto in = random_vector<float>(c.ci * c.H * c.W, rng);
      const auto w = random_vector<float>(c.co * c.ci * c.k * c.k, rng);
      const auto b = random_vector<float>(c.co, rng);
      std::vector<float> fast(c.co * c.H * c.W), ref(fast.size());
      conv2d_forward(g, in.data(), w.data(), b.data(), fast.data(), table, cv);
      reference::conv2d_forward(c.ci, c.co, c.k, c.H, c.W, in.data(), w.data(), b.data(),
                                ref.data());
      for (std::size_t i = 0; i < ref.size(); ++i) {
        ASSERT_NEAR(fast[i], ref[i], 1e-4f * (1 + std::abs(ref[i])))
            << table->isa << (cv ? " conv_cv" : " conv") << " ci " << c.ci << " co " << c.co
            << " k " << c.k << " " << c.H << "x" << c.W << " at " << i;
      }
    }
   }
  }
}

TEST(nn_ConvKernel, BackwardMatchesReferenceOnEveryIsa) {
  std::mt19937 rng(2);
  for (const auto* table : float_tables()) {
   for (bool cv : {false, true}) {
    for (const ConvCase& c : kConvCases) {
      const ConvGeometry g(c.ci, c.co, c.k, c.H, c.W);
      const auto in = random_vector<float>(c.ci * c.H * c.W, rng);
      const auto w = random_vector<float>(c.co * c.ci * c.k * c.k, rng);
      const auto dout = random_vector<float>(c.co * c.H * c.W, rng);
      std::vector<float> din(in.size(), 0.f), dw(w.size(), 0.f), db(c.co, 0.f);
      std::vector<float> rin(in.size()), rw(w.size()), rb(c.co);
      conv2d_backward(g, in.data(), w.data(), dout.data(), din.data(), dw.data(), db.data(), table,
                      cv);
      reference::conv2d_backward(c.ci, c.co, c.k, c.H, c.W, in.data(), w.data(), dout.data(),
                                 rin.data(), rw.data(), rb.data());
      const auto near = [&](const std::vector<float>& a, const std::vector<float>& r,
                            const char* what) {
        for (std::size_t i = 0; i < r.size(); ++i) {
          ASSERT_NEAR(a[i], r[i], 1e-4f * (1 + std::abs(r[i])))
              << table->isa << " " << what << " ci " << c.ci << " co " << c.co << " k " << c.k
              << " " << c.H << "x" << c.W << " at " << i;
        }
      };
      near(din, rin, cv ? "din (conv_cv)" : "din");
      near(dw, rw, "dw");
      near(db, rb, "db");
    }
   }
  }
}

// A random linear functional L = sum(r .* out) makes the backward pass of
// any layer checkable as a gradient: dL/d(out) = r.
TEST(nn_ConvLayer, GradientsMatchFiniteDifferences) {
  std::mt19937 rng(3);
  for (const ConvCase& c : {ConvCase{3, 7, 4, 6, 5}, ConvCase{2, 8, 5, 5, 7}}) {
    const ConvGeometry g(c.ci, c.co, c.k, c.H, c.W);
    const int nin = c.ci * c.H * c.W, nw = c.co * c.ci * c.k * c.k, nout = c.co * c.H * c.W;
    const auto r = random_vector<double>(nout, rng);
    Eigen::VectorXd x(nin + nw + c.co);
    for (int i = 0; i < x.size(); ++i) x[i] = std::uniform_real_distribution<double>(-1, 1)(rng);
    auto loss = [&](const Eigen::VectorXd& v) {
      std::vector<double> out(nout);
      conv2d_forward<double>(g, v.data(), v.data() + nin, v.data() + nin + nw, out.data());
      double s = 0;
      for (int i = 0; i < nout; ++i) s += r[i] * out[i];
      return s;
    };
    Eigen::VectorXd grad = Eigen::VectorXd::Zero(x.size());
    conv2d_backward<double>(g, x.data(), x.data() + nin, r.data(), grad.data(), grad.data() + nin,
                            grad.data() + nin + nw);
    Eigen::VectorXd grad_cv = Eigen::VectorXd::Zero(x.size());
    conv2d_backward<double>(g, x.data(), x.data() + nin, r.data(), grad_cv.data(),
                            grad_cv.data() + nin, grad_cv.data() + nin + nw, nullptr, true);
    EXPECT_LT((grad_cv - grad).cwiseAbs().maxCoeff(), 1e-12 * (1 + grad.cwiseAbs().maxCoeff()));
    // L is linear in each coordinate, so a large step is exact and keeps
    // rounding noise (eps * |L| / h) far below the tolerance.
    testing_fd o;
    o.step = 1e-2;
    const auto report = CheckGradient(loss, x, grad, o);
    EXPECT_TRUE(report.ok) << report.log;
  }
}

TEST(nn_MaxPool, ForwardPicksWindowMaximaWithCeilBorder) {
  // 3 x 3 -> 2 x 2; the last row/column windows hold one row/column.
  const std::vector<double> x = {1, 5, 2,  //
                                 4, 3, 9,  //
                                 7, 8, 6};
  std::vector<double> y(4);
  maxpool_forward(x.data(), dense_layout(3, 3), 1, 3, 3, y.data(), dense_layout(2, 2));
  EXPECT_EQ(y, (std::vector<double>{5, 9, 8, 6}));
}

TEST(nn_MaxPool, GradientsMatchFiniteDifferences) {
  std::mt19937 rng(4);
  for (int H : {4, 5, 7}) {
    const int W = H + 1, C = 3, Ho = pooled_size(H), Wo = pooled_size(W);
    // Distinct values: no ties, so the function is differentiable here.
    Eigen::VectorXd x(C * H * W);
    for (int i = 0; i < x.size(); ++i) x[i] = i * 0.37 - 3;
    std::shuffle(x.data(), x.data() + x.size(), rng);
    const auto r = random_vector<double>(C * Ho * Wo, rng);
    auto loss = [&](const Eigen::VectorXd& v) {
      std::vector<double> y(C * Ho * Wo);
      maxpool_forward(v.data(), dense_layout(H, W), C, H, W, y.data(), dense_layout(Ho, Wo));
      double s = 0;
      for (std::size_t i = 0; i < y.size(); ++i) s += r[i] * y[i];
      return s;
    };
    Eigen::VectorXd grad = Eigen::VectorXd::Zero(x.size());
    maxpool_backward(x.data(), dense_layout(H, W), C, H, W, r.data(), dense_layout(Ho, Wo),
                     grad.data(), dense_layout(H, W));
    testing_fd o;
    o.step = 1e-4;  // far below the spacing of the values (0.37)
    const auto report = CheckGradient(loss, x, grad, o);
    EXPECT_TRUE(report.ok) << report.log;
  }
}

TEST(nn_MaxPool, FusedEluBackwardEqualsTheTwoLayers) {
  std::mt19937 rng(6);
  const int C = 2, H = 5, W = 6, Ho = 3, Wo = 3;
  std::vector<double> y(C * H * W);
  for (std::size_t i = 0; i < y.size(); ++i) y[i] = std::expm1(std::uniform_real_distribution<double>(-2, 2)(rng));
  const auto dy = random_vector<double>(C * Ho * Wo, rng);
  std::vector<double> fused(y.size(), 0.0), split(y.size(), 0.0);
  maxpool_backward(y.data(), dense_layout(H, W), C, H, W, dy.data(), dense_layout(Ho, Wo),
                   fused.data(), dense_layout(H, W), true);
  maxpool_backward(y.data(), dense_layout(H, W), C, H, W, dy.data(), dense_layout(Ho, Wo),
                   split.data(), dense_layout(H, W));
  elu_backward_inplace(y.data(), split.data(), static_cast<std::ptrdiff_t>(y.size()));
  for (std::size_t i = 0; i < y.size(); ++i) EXPECT_DOUBLE_EQ(fused[i], split[i]) << i;
}

TEST(nn_Elu, ForwardMatchesDefinitionOnEveryIsa) {
  std::vector<float> x;
  for (int i = -2000; i <= 2000; ++i) x.push_back(i * 0.01f);
  x.push_back(-100.f);
  x.push_back(-1e-8f);
  for (const auto* table : float_tables()) {
    std::vector<float> y = x;
    table->elu(y.data(), static_cast<std::ptrdiff_t>(y.size()));
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double expect = x[i] > 0 ? x[i] : std::expm1(static_cast<double>(x[i]));
      ASSERT_NEAR(y[i], expect, 2e-7 * (1 + std::abs(expect))) << table->isa << " x " << x[i];
    }
  }
}

TEST(nn_Elu, GradientsMatchFiniteDifferences) {
  std::mt19937 rng(5);
  const int n = 200;
  Eigen::VectorXd x(n);
  for (int i = 0; i < n; ++i) x[i] = std::uniform_real_distribution<double>(-4, 3)(rng);
  const auto r = random_vector<double>(n, rng);
  auto loss = [&](const Eigen::VectorXd& v) {
    std::vector<double> y(v.data(), v.data() + n);
    elu_forward(y.data(), n);
    double s = 0;
    for (int i = 0; i < n; ++i) s += r[i] * y[i];
    return s;
  };
  std::vector<double> y(x.data(), x.data() + n);
  elu_forward(y.data(), n);
  Eigen::VectorXd grad = Eigen::Map<const Eigen::VectorXd>(r.data(), n);
  elu_backward_inplace(y.data(), grad.data(), n);
  const auto report = CheckGradient(loss, x, grad);
  EXPECT_TRUE(report.ok) << report.log;
}

TEST(nn_FiniteDifference, FlagsAWrongSignAndAWrongIndex) {
  const spatialrel::testing::ScalarFunction f = [](const Eigen::VectorXd& v) {
    return v[0] * v[0] + 3 * v[1] - std::sin(v[2]);
  };
  Eigen::VectorXd x(3);
  x << 0.5, -1.0, 0.3;
  Eigen::VectorXd good(3);
  good << 1.0, 3.0, -std::cos(0.3);
  EXPECT_TRUE(CheckGradient(f, x, good).ok);
  Eigen::VectorXd sign = good;
  sign[2] = -sign[2];
  const auto r1 = CheckGradient(f, x, sign);
  EXPECT_FALSE(r1.ok);
  EXPECT_NE(r1.log.find("d x[2]"), std::string::npos) << r1.log;
  Eigen::VectorXd swapped = good;
  std::swap(swapped[0], swapped[1]);
  EXPECT_FALSE(CheckGradient(f, x, swapped).ok);
}

}  // namespace
}  // namespace spatialrel::nn
