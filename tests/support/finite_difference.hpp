// A reusable central finite-difference checker for hand-written derivatives.
//
//   numeric J(:, j) = (f(x + h e_j) - f(x - h e_j)) / (2 h)
//
// An entry passes when |analytic - numeric| <= absolute_tolerance +
// relative_tolerance * max(|analytic|, |numeric|). Use it in double
// precision (h ~ 1e-6, relative tolerance ~ 1e-6 catch a wrong index or
// sign reliably). For large inputs check a subset of coordinates
// (`coordinates`); `skip` lets a caller drop coordinates at a kink (e.g. a
// max-pooling tie or a z-buffer switch) where the derivative is undefined.
//
// Typical use:
//   auto r = spatialrel::testing::CheckJacobian(f, x, J);
//   EXPECT_TRUE(r.ok) << r.log;
#pragma once

#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace spatialrel::testing {

struct FiniteDifferenceOptions {
  double step = 1e-6;
  double relative_tolerance = 1e-6;
  double absolute_tolerance = 1e-9;
  // Coordinates of x to perturb; empty means all.
  std::vector<Eigen::Index> coordinates;
  // Returns true for a coordinate to leave out (checked before perturbing).
  std::function<bool(Eigen::Index)> skip;
  // How many failing entries the log lists (the worst first).
  int max_reported = 10;
};

struct FiniteDifferenceReport {
  bool ok = true;
  int checked = 0;  // entries compared
  int failed = 0;
  double max_abs_error = 0;
  double max_rel_error = 0;  // |a - n| / max(|a|, |n|) over entries above the absolute tolerance
  std::string log;           // readable summary and the worst entries
};

using VectorFunction = std::function<Eigen::VectorXd(const Eigen::VectorXd&)>;
using ScalarFunction = std::function<double(const Eigen::VectorXd&)>;

// Compares `analytic` (m x n, rows = outputs of f, columns = inputs) with
// central differences of f at x.
inline FiniteDifferenceReport CheckJacobian(const VectorFunction& f, const Eigen::VectorXd& x,
                                            const Eigen::MatrixXd& analytic,
                                            const FiniteDifferenceOptions& options = {}) {
  FiniteDifferenceReport report;
  std::vector<Eigen::Index> cols = options.coordinates;
  if (cols.empty()) {
    for (Eigen::Index j = 0; j < x.size(); ++j) cols.push_back(j);
  }
  const Eigen::VectorXd f0 = f(x);
  struct Bad {
    Eigen::Index row, col;
    double a, n, err;
  };
  std::vector<Bad> bad;
  std::ostringstream log;
  if (analytic.rows() != f0.size() || analytic.cols() != x.size()) {
    log << "analytic Jacobian is " << analytic.rows() << " x " << analytic.cols() << ", expected "
        << f0.size() << " x " << x.size() << "\n";
    report.ok = false;
    report.log = log.str();
    return report;
  }
  for (Eigen::Index j : cols) {
    if (options.skip && options.skip(j)) continue;
    Eigen::VectorXd xp = x, xm = x;
    xp[j] += options.step;
    xm[j] -= options.step;
    const Eigen::VectorXd numeric = (f(xp) - f(xm)) / (2 * options.step);
    for (Eigen::Index i = 0; i < numeric.size(); ++i) {
      const double a = analytic(i, j), n = numeric[i];
      const double err = std::abs(a - n);
      const double scale = std::max(std::abs(a), std::abs(n));
      ++report.checked;
      report.max_abs_error = std::max(report.max_abs_error, err);
      if (err > options.absolute_tolerance && scale > 0)
        report.max_rel_error = std::max(report.max_rel_error, err / scale);
      if (!(err <= options.absolute_tolerance + options.relative_tolerance * scale)) {
        bad.push_back({i, j, a, n, err});
      }
    }
  }
  report.failed = static_cast<int>(bad.size());
  report.ok = bad.empty() && report.checked > 0;
  log << "finite differences: " << report.checked << " entries checked, " << report.failed
      << " failed; max abs error " << report.max_abs_error << ", max rel error "
      << report.max_rel_error << " (h = " << options.step << ", rel tol "
      << options.relative_tolerance << ", abs tol " << options.absolute_tolerance << ")\n";
  if (report.checked == 0) log << "nothing was checked\n";
  std::sort(bad.begin(), bad.end(), [](const Bad& p, const Bad& q) { return p.err > q.err; });
  for (int k = 0; k < static_cast<int>(bad.size()) && k < options.max_reported; ++k) {
    log << "  d out[" << bad[k].row << "] / d x[" << bad[k].col << "]: analytic " << bad[k].a
        << ", numeric " << bad[k].n << ", error " << bad[k].err << "\n";
  }
  report.log = log.str();
  return report;
}

// The gradient of a scalar function: a 1 x n Jacobian.
inline FiniteDifferenceReport CheckGradient(const ScalarFunction& f, const Eigen::VectorXd& x,
                                            const Eigen::VectorXd& gradient,
                                            const FiniteDifferenceOptions& options = {}) {
  const VectorFunction vf = [&f](const Eigen::VectorXd& v) {
    return Eigen::VectorXd::Constant(1, f(v));
  };
  return CheckJacobian(vf, x, gradient.transpose(), options);
}

}  // namespace spatialrel::testing
