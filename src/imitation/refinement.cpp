#include "imitation/refinement.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Geometry>
#include <ceres/ceres.h>

#include "spatialrel/error.hpp"

namespace spatialrel::imitation {

namespace {

// ---------------------------------------------------------------- parameters
//
// The solver's ambient vector is [t0 / u, q0, t1 / u, q1] (14 values): the
// translations in units u of the scene's pixel size at the network's
// resolution, so that one unit of translation and one unit of the
// quaternion's tangent (half an angle in radians) move an object's points
// by comparable numbers of pixels, and the quaternions in Ceres' (w, x, y,
// z) order.
constexpr int kAmbient = 14;
constexpr int kQuaternionAt[2] = {3, 10};
constexpr int kTranslationAt[2] = {0, 7};

std::array<Pose, 2> poses_from(const double* x, double unit) {
  std::array<Pose, 2> p;
  for (int i = 0; i < 2; ++i) {
    p[i].translation = Eigen::Map<const Eigen::Vector3d>(x + kTranslationAt[i]) * unit;
    const double* q = x + kQuaternionAt[i];  // (w, x, y, z)
    p[i].rotation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
  }
  return p;
}

Eigen::Matrix<double, kAmbient, 1> parameters_from(const std::array<Pose, 2>& poses, double unit) {
  Eigen::Matrix<double, kAmbient, 1> x;
  for (int i = 0; i < 2; ++i) {
    x.segment<3>(kTranslationAt[i]) = poses[i].translation / unit;
    x.segment<4>(kQuaternionAt[i]) = poses[i].wxyz().normalized();
  }
  return x;
}

// The manifold of the free degrees of freedom: per object R^3 (or nothing)
// for the translation and Ceres' QuaternionManifold (or its yaw direction,
// or nothing) for the rotation. ceres::ProductManifold fixes its factors at
// compile time; the freedoms are run-time options, so the product is
// assembled here, delegating every quaternion operation to Ceres.
class PoseManifold final : public ceres::Manifold {
 public:
  explicit PoseManifold(const std::array<ObjectFreedom, 2>& freedom) : freedom_(freedom) {
    for (const ObjectFreedom& f : freedom_) tangent_ += (f.translate ? 3 : 0) + rotation_size(f);
  }
  int AmbientSize() const override { return kAmbient; }
  int TangentSize() const override { return tangent_; }

  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override {
    std::copy(x, x + kAmbient, x_plus_delta);
    int d = 0;
    for (int i = 0; i < 2; ++i) {
      if (freedom_[i].translate) {
        for (int a = 0; a < 3; ++a) x_plus_delta[kTranslationAt[i] + a] += delta[d + a];
        d += 3;
      }
      const int r = rotation_size(freedom_[i]);
      if (r > 0) {
        double full[3] = {0.0, 0.0, 0.0};
        if (r == 3) std::copy(delta + d, delta + d + 3, full);
        else full[2] = delta[d];  // about world z: Ceres' Plus is exp(delta) * q
        quaternion_.Plus(x + kQuaternionAt[i], full, x_plus_delta + kQuaternionAt[i]);
        d += r;
      }
    }
    return true;
  }

  // Row-major AmbientSize x TangentSize.
  bool PlusJacobian(const double* x, double* jacobian) const override {
    std::fill(jacobian, jacobian + kAmbient * tangent_, 0.0);
    int d = 0;
    for (int i = 0; i < 2; ++i) {
      if (freedom_[i].translate) {
        for (int a = 0; a < 3; ++a) jacobian[(kTranslationAt[i] + a) * tangent_ + d + a] = 1.0;
        d += 3;
      }
      const int r = rotation_size(freedom_[i]);
      if (r > 0) {
        double j[12];  // 4 x 3, row-major
        quaternion_.PlusJacobian(x + kQuaternionAt[i], j);
        for (int row = 0; row < 4; ++row)
          for (int c = 0; c < r; ++c)
            jacobian[(kQuaternionAt[i] + row) * tangent_ + d + c] = j[row * 3 + (r == 3 ? c : 2)];
        d += r;
      }
    }
    return true;
  }

  bool Minus(const double* y, const double* x, double* y_minus_x) const override {
    int d = 0;
    for (int i = 0; i < 2; ++i) {
      if (freedom_[i].translate) {
        for (int a = 0; a < 3; ++a)
          y_minus_x[d + a] = y[kTranslationAt[i] + a] - x[kTranslationAt[i] + a];
        d += 3;
      }
      const int r = rotation_size(freedom_[i]);
      if (r > 0) {
        double full[3];
        quaternion_.Minus(y + kQuaternionAt[i], x + kQuaternionAt[i], full);
        if (r == 3) std::copy(full, full + 3, y_minus_x + d);
        else y_minus_x[d] = full[2];
        d += r;
      }
    }
    return true;
  }

  // Row-major TangentSize x AmbientSize.
  bool MinusJacobian(const double* x, double* jacobian) const override {
    std::fill(jacobian, jacobian + kAmbient * tangent_, 0.0);
    int d = 0;
    for (int i = 0; i < 2; ++i) {
      if (freedom_[i].translate) {
        for (int a = 0; a < 3; ++a) jacobian[(d + a) * kAmbient + kTranslationAt[i] + a] = 1.0;
        d += 3;
      }
      const int r = rotation_size(freedom_[i]);
      if (r > 0) {
        double j[12];  // 3 x 4, row-major
        quaternion_.MinusJacobian(x + kQuaternionAt[i], j);
        for (int c = 0; c < r; ++c)
          for (int col = 0; col < 4; ++col)
            jacobian[(d + c) * kAmbient + kQuaternionAt[i] + col] = j[(r == 3 ? c : 2) * 4 + col];
        d += r;
      }
    }
    return true;
  }

  static int rotation_size(const ObjectFreedom& f) {
    switch (f.rotation) {
      case ObjectFreedom::Rotation::kFree: return 3;
      case ObjectFreedom::Rotation::kYawOnly: return 1;
      case ObjectFreedom::Rotation::kFixed: return 0;
    }
    return 0;
  }

 private:
  std::array<ObjectFreedom, 2> freedom_;
  int tangent_ = 0;
  ceres::QuaternionManifold quaternion_;
};

// d(distance)/d(ambient parameters) for Ceres, plus the feasibility terms
// when `feasibility` is not null.
class MetricFunction final : public ceres::FirstOrderFunction {
 public:
  MetricFunction(MetricCost* cost, double unit, const FeasibilityCost* feasibility)
      : cost_(cost), unit_(unit), feasibility_(feasibility) {}
  bool Evaluate(const double* x, double* value, double* gradient) const override {
    const std::array<Pose, 2> poses = poses_from(x, unit_);
    PoseGradient g;
    *value = cost_->evaluate(poses, gradient ? &g : nullptr);
    if (feasibility_ != nullptr) *value += feasibility_->evaluate(poses, gradient ? &g : nullptr).total;
    if (gradient != nullptr) {
      for (int i = 0; i < 2; ++i) {
        Eigen::Map<Eigen::Vector3d>(gradient + kTranslationAt[i]) = g.translation[i] * unit_;
        Eigen::Map<Eigen::Vector4d>(gradient + kQuaternionAt[i]) = g.rotation[i];
      }
    }
    return std::isfinite(*value);
  }
  int NumParameters() const override { return kAmbient; }

 private:
  MetricCost* cost_;
  double unit_;
  const FeasibilityCost* feasibility_;
};

// ------------------------------------------------------------- optimisation

// The metric distance d at `poses` from the solvers' objective d + E: the
// trajectory and the callback report d (ImitationIteration::distance).
double metric_part(const FeasibilityCost* feasibility, const std::array<Pose, 2>& poses, double objective) {
  return feasibility != nullptr ? objective - feasibility->evaluate(poses, nullptr).total : objective;
}

class CeresRecorder final : public ceres::IterationCallback {
 public:
  CeresRecorder(Recorder* recorder, const double* parameters, double unit, const FeasibilityCost* feasibility,
                RunResult* run)
      : recorder_(recorder), parameters_(parameters), unit_(unit), feasibility_(feasibility), run_(run) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    // update_state_every_iteration: `parameters_` holds the current iterate.
    const std::array<Pose, 2> poses = poses_from(parameters_, unit_);
    return recorder_->record(s.iteration, metric_part(feasibility_, poses, s.cost), poses, run_)
               ? ceres::SOLVER_CONTINUE
               : ceres::SOLVER_TERMINATE_SUCCESSFULLY;
  }

 private:
  Recorder* recorder_;
  const double* parameters_;
  double unit_;
  const FeasibilityCost* feasibility_;
  RunResult* run_;
};

RunResult run_ceres_impl(MetricCost* cost, const FeasibilityCost* feasibility, const std::array<Pose, 2>& start,
                    double unit, const ImitationOptions& options, Recorder* recorder) {
  Eigen::Matrix<double, kAmbient, 1> x = parameters_from(start, unit);
  ceres::GradientProblem problem(new MetricFunction(cost, unit, feasibility), new PoseManifold(options.objects));
  ceres::GradientProblemSolver::Options o;
  switch (options.refinement.ceres_method) {
    case ImitationOptions::Refinement::CeresMethod::kLbfgsWolfe:
      o.line_search_direction_type = ceres::LBFGS;
      o.line_search_type = ceres::WOLFE;
      break;
    case ImitationOptions::Refinement::CeresMethod::kSteepestDescentArmijo:
      o.line_search_direction_type = ceres::STEEPEST_DESCENT;
      o.line_search_type = ceres::ARMIJO;
      break;
    case ImitationOptions::Refinement::CeresMethod::kConjugateGradientArmijo:
      o.line_search_direction_type = ceres::NONLINEAR_CONJUGATE_GRADIENT;
      o.line_search_type = ceres::ARMIJO;
      break;
  }
  o.max_num_iterations = options.refinement.max_iterations;
  if (options.execution.max_seconds > 0)
    o.max_solver_time_in_seconds = std::max(1e-3, options.execution.max_seconds - recorder->elapsed());
  // The distance changes in steps of whole pixels: relative changes below
  // 1e-4 are noise, and a gradient that small means no pixel would move.
  o.function_tolerance = 1e-4;
  o.gradient_tolerance = 1e-8;
  o.parameter_tolerance = 1e-6;
  o.logging_type = ceres::SILENT;
  o.update_state_every_iteration = true;
  RunResult run;
  CeresRecorder callback(recorder, x.data(), unit, feasibility, &run);
  o.callbacks.push_back(&callback);
  std::string invalid;
  SPATIALREL_CHECK(o.IsValid(&invalid), "Ceres options: " + invalid);
  ceres::GradientProblemSolver::Summary summary;
  ceres::Solve(o, problem, x.data(), &summary);
  run.hit_iteration_limit = summary.termination_type == ceres::NO_CONVERGENCE &&
                            summary.iterations.size() > static_cast<std::size_t>(options.refinement.max_iterations);
  // The returned iterate is the last accepted one: line searches only accept
  // decreases, so it is also the best.
  const std::array<Pose, 2> final_poses = poses_from(x.data(), unit);
  const double final_distance = metric_part(feasibility, final_poses, summary.final_cost);
  if (run.distances.empty()) run.distances.push_back(final_distance);
  if (run.trajectory.empty() || run.trajectory.back() != final_poses) {
    run.distances.push_back(final_distance);
    run.trajectory.push_back(final_poses);
  }
  return run;
}

// The paper's loop (docs/method.md §10, §11): Adam on the raw parameters, the quaternions'
// w held fixed, translations in pixel units. The best iterate is kept.
RunResult run_adam_impl(MetricCost* cost, const FeasibilityCost* feasibility, const std::array<Pose, 2>& start,
                   double unit, const ImitationOptions& options, Recorder* recorder) {
  Eigen::Matrix<double, kAmbient, 1> x = parameters_from(start, unit);
  Eigen::Matrix<double, kAmbient, 1> m = Eigen::Matrix<double, kAmbient, 1>::Zero(), v = m, rate;
  for (int i = 0; i < 2; ++i) {
    rate.segment<3>(kTranslationAt[i]).setConstant(options.objects[i].translate ? options.refinement.adam_translation_rate : 0.0);
    rate.segment<4>(kQuaternionAt[i]).setConstant(
        options.objects[i].rotation == ObjectFreedom::Rotation::kFixed ? 0.0 : options.refinement.adam_rotation_rate);
    rate[kQuaternionAt[i]] = 0.0;  // w held fixed, as the reference code did
  }
  const double beta1 = 0.9, beta2 = 0.999, epsilon = 1e-8;
  RunResult run;
  Eigen::Matrix<double, kAmbient, 1> best = x;
  double best_distance = std::numeric_limits<double>::infinity();
  MetricFunction f(cost, unit, feasibility);
  for (int step = 0; step <= options.refinement.max_iterations; ++step) {
    double d = 0;
    Eigen::Matrix<double, kAmbient, 1> g;
    f.Evaluate(x.data(), &d, g.data());
    if (d < best_distance) {
      best_distance = d;
      best = x;
    }
    const std::array<Pose, 2> poses = poses_from(x.data(), unit);
    if (!recorder->record(step, metric_part(feasibility, poses, d), poses, &run)) break;
    if (step == options.refinement.max_iterations) {
      run.hit_iteration_limit = true;
      break;
    }
    for (int i = 0; i < 2; ++i) {
      if (options.objects[i].rotation == ObjectFreedom::Rotation::kYawOnly) {
        // Keep only the rotation about z: project the quaternion gradient
        // onto d q / d yaw = (z-axis generator) q / 2.
        const Eigen::Vector4d q = x.segment<4>(kQuaternionAt[i]);
        const Eigen::Vector4d dq_dyaw(-q[3], -q[2], q[1], q[0]);
        const Eigen::Vector4d gq = g.segment<4>(kQuaternionAt[i]);
        g.segment<4>(kQuaternionAt[i]) = dq_dyaw * (dq_dyaw.dot(gq) / dq_dyaw.squaredNorm());
      }
    }
    m = beta1 * m + (1 - beta1) * g;
    v = beta2 * v + (1 - beta2) * g.cwiseProduct(g);
    const double c1 = 1 - std::pow(beta1, step + 1), c2 = 1 - std::pow(beta2, step + 1);
    x -= (rate.array() * (m.array() / c1) / ((v.array() / c2).sqrt() + epsilon)).matrix();
  }
  // The best iterate last, unless it is the last one recorded.
  const std::array<Pose, 2> best_poses = poses_from(best.data(), unit);
  const auto same = [](const std::array<Pose, 2>& a, const std::array<Pose, 2>& b) { return a == b; };
  if (run.trajectory.empty() || !same(run.trajectory.back(), best_poses)) {
    run.distances.push_back(metric_part(feasibility, best_poses, best_distance));
    run.trajectory.push_back(best_poses);
  }
  return run;
}

}  // namespace

RunResult refine(MetricCost* cost, const FeasibilityCost* feasibility, const std::array<Pose, 2>& start, double unit,
                 const ImitationOptions& options, Recorder* recorder) {
  return options.refinement.solver == ImitationOptions::Refinement::Solver::kCeres
             ? run_ceres_impl(cost, feasibility, start, unit, options, recorder)
             : run_adam_impl(cost, feasibility, start, unit, options, recorder);
}

}  // namespace spatialrel::imitation
