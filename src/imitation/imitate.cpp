#include "spatialrel/imitation.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>
#include <sstream>

#include <Eigen/Geometry>
#include <ceres/ceres.h>

#include "imitation/arrangement.hpp"
#include "imitation/feasibility_cost.hpp"
#include "imitation/metric_cost.hpp"
#include "physics/simulation.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/relation.hpp"

namespace spatialrel {

namespace {

using imitation::MetricCost;
using imitation::PoseGradient;
using Clock = std::chrono::steady_clock;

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
    p[i].rotation = Eigen::Map<const Eigen::Vector4d>(x + kQuaternionAt[i]).normalized();
  }
  return p;
}

Eigen::Matrix<double, kAmbient, 1> parameters_from(const std::array<Pose, 2>& poses, double unit) {
  Eigen::Matrix<double, kAmbient, 1> x;
  for (int i = 0; i < 2; ++i) {
    x.segment<3>(kTranslationAt[i]) = poses[i].translation / unit;
    x.segment<4>(kQuaternionAt[i]) = poses[i].rotation.normalized();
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
  MetricFunction(MetricCost* cost, double unit, const imitation::FeasibilityCost* feasibility)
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
  const imitation::FeasibilityCost* feasibility_;
};

// ------------------------------------------------------------- optimisation

struct RunResult {
  std::vector<double> distances;
  std::vector<std::array<Pose, 2>> trajectory;
  bool hit_iteration_limit = false;
  bool stopped_by_user = false;
  bool out_of_time = false;
};

// Shared by both solvers: records every iteration, calls the user's callback
// and watches the time limit.
class Recorder {
 public:
  Recorder(const ImitationOptions& options, Clock::time_point start, int start_index)
      : options_(options), start_(start), index_(start_index) {}
  // false: stop.
  bool record(int iteration, double distance, const std::array<Pose, 2>& poses, RunResult* run) {
    run->distances.push_back(distance);
    run->trajectory.push_back(poses);
    if (options_.callback) {
      ImitationIteration it;
      it.start = index_;
      it.iteration = iteration;
      it.distance = distance;
      it.seconds = elapsed();
      it.poses = poses;
      if (options_.callback(it) == CallbackResult::kStop) {
        run->stopped_by_user = true;
        return false;
      }
    }
    if (options_.max_seconds > 0 && elapsed() >= options_.max_seconds) {
      run->out_of_time = true;
      return false;
    }
    return true;
  }
  double elapsed() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

 private:
  const ImitationOptions& options_;
  Clock::time_point start_;
  int index_;
};

class CeresRecorder final : public ceres::IterationCallback {
 public:
  CeresRecorder(Recorder* recorder, const double* parameters, double unit, RunResult* run)
      : recorder_(recorder), parameters_(parameters), unit_(unit), run_(run) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    // update_state_every_iteration: `parameters_` holds the current iterate.
    return recorder_->record(s.iteration, s.cost, poses_from(parameters_, unit_), run_)
               ? ceres::SOLVER_CONTINUE
               : ceres::SOLVER_TERMINATE_SUCCESSFULLY;
  }

 private:
  Recorder* recorder_;
  const double* parameters_;
  double unit_;
  RunResult* run_;
};

RunResult run_ceres(MetricCost* cost, const imitation::FeasibilityCost* feasibility, const std::array<Pose, 2>& start,
                    double unit, const ImitationOptions& options, Recorder* recorder) {
  Eigen::Matrix<double, kAmbient, 1> x = parameters_from(start, unit);
  ceres::GradientProblem problem(new MetricFunction(cost, unit, feasibility), new PoseManifold(options.objects));
  ceres::GradientProblemSolver::Options o;
  switch (options.ceres_method) {
    case ImitationOptions::CeresMethod::kLbfgsWolfe:
      o.line_search_direction_type = ceres::LBFGS;
      o.line_search_type = ceres::WOLFE;
      break;
    case ImitationOptions::CeresMethod::kSteepestDescentArmijo:
      o.line_search_direction_type = ceres::STEEPEST_DESCENT;
      o.line_search_type = ceres::ARMIJO;
      break;
    case ImitationOptions::CeresMethod::kConjugateGradientArmijo:
      o.line_search_direction_type = ceres::NONLINEAR_CONJUGATE_GRADIENT;
      o.line_search_type = ceres::ARMIJO;
      break;
  }
  o.max_num_iterations = options.max_iterations;
  if (options.max_seconds > 0)
    o.max_solver_time_in_seconds = std::max(1e-3, options.max_seconds - recorder->elapsed());
  // The distance changes in steps of whole pixels: relative changes below
  // 1e-4 are noise, and a gradient that small means no pixel would move.
  o.function_tolerance = 1e-4;
  o.gradient_tolerance = 1e-8;
  o.parameter_tolerance = 1e-6;
  o.logging_type = ceres::SILENT;
  o.update_state_every_iteration = true;
  RunResult run;
  CeresRecorder callback(recorder, x.data(), unit, &run);
  o.callbacks.push_back(&callback);
  std::string invalid;
  SPATIALREL_CHECK(o.IsValid(&invalid), "Ceres options: " + invalid);
  ceres::GradientProblemSolver::Summary summary;
  ceres::Solve(o, problem, x.data(), &summary);
  run.hit_iteration_limit = summary.termination_type == ceres::NO_CONVERGENCE &&
                            summary.iterations.size() > static_cast<std::size_t>(options.max_iterations);
  if (run.distances.empty()) run.distances.push_back(summary.final_cost);
  // The returned iterate is the last accepted one: line searches only accept
  // decreases, so it is also the best.
  const std::array<Pose, 2> final_poses = poses_from(x.data(), unit);
  if (run.trajectory.empty() || (run.trajectory.back()[0].translation != final_poses[0].translation ||
                                 run.trajectory.back()[1].translation != final_poses[1].translation ||
                                 run.trajectory.back()[0].rotation != final_poses[0].rotation ||
                                 run.trajectory.back()[1].rotation != final_poses[1].rotation)) {
    run.distances.push_back(summary.final_cost);
    run.trajectory.push_back(final_poses);
  }
  return run;
}

// The paper's loop (SPEC §7): Adam on the raw parameters, the quaternions'
// w held fixed, translations in pixel units. The best iterate is kept.
RunResult run_adam(MetricCost* cost, const imitation::FeasibilityCost* feasibility, const std::array<Pose, 2>& start,
                   double unit, const ImitationOptions& options, Recorder* recorder) {
  Eigen::Matrix<double, kAmbient, 1> x = parameters_from(start, unit);
  Eigen::Matrix<double, kAmbient, 1> m = Eigen::Matrix<double, kAmbient, 1>::Zero(), v = m, rate;
  for (int i = 0; i < 2; ++i) {
    rate.segment<3>(kTranslationAt[i]).setConstant(options.objects[i].translate ? options.adam_translation_rate : 0.0);
    rate.segment<4>(kQuaternionAt[i]).setConstant(
        options.objects[i].rotation == ObjectFreedom::Rotation::kFixed ? 0.0 : options.adam_rotation_rate);
    rate[kQuaternionAt[i]] = 0.0;  // w held fixed, as the reference code did
  }
  const double beta1 = 0.9, beta2 = 0.999, epsilon = 1e-8;
  RunResult run;
  Eigen::Matrix<double, kAmbient, 1> best = x;
  double best_distance = std::numeric_limits<double>::infinity();
  MetricFunction f(cost, unit, feasibility);
  for (int step = 0; step <= options.max_iterations; ++step) {
    double d = 0;
    Eigen::Matrix<double, kAmbient, 1> g;
    f.Evaluate(x.data(), &d, g.data());
    if (d < best_distance) {
      best_distance = d;
      best = x;
    }
    if (!recorder->record(step, d, poses_from(x.data(), unit), &run)) break;
    if (step == options.max_iterations) {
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
  if (run.trajectory.empty() || best_distance < run.distances.back()) {
    run.distances.push_back(best_distance);
    run.trajectory.push_back(poses_from(best.data(), unit));
  }
  return run;
}

// Sets the calling thread's OpenMP team size for the duration of a call
// (an ICV of the calling thread only, restored on return).
class ThreadScope {
 public:
  explicit ThreadScope(int threads) : previous_(omp_get_max_threads()), active_(threads > 0) {
    if (active_) omp_set_num_threads(threads);
  }
  ~ThreadScope() {
    if (active_) omp_set_num_threads(previous_);
  }
  ThreadScope(const ThreadScope&) = delete;
  ThreadScope& operator=(const ThreadScope&) = delete;

 private:
  int previous_;
  bool active_;
};

const char* termination_name(ImitationSummary::Termination t) {
  switch (t) {
    case ImitationSummary::Termination::kConverged: return "converged";
    case ImitationSummary::Termination::kMaxIterations: return "iteration limit";
    case ImitationSummary::Termination::kTimeLimit: return "time limit";
    case ImitationSummary::Termination::kUserStop: return "stopped by the callback";
  }
  return "?";
}

Projector imitation_projector(const ModelFile& model, const ImitationOptions& options) {
  ProjectionOptions p = model.projection;
  if (p.resolution != model.network.architecture().resolution) {
    throw DataError("the model's projection is " + std::to_string(p.resolution) +
                    " px but its network takes " +
                    std::to_string(model.network.architecture().resolution) + " px");
  }
  p.gradient_kernel = options.gradient_kernel;
  p.gradient_kernel_size = options.gradient_kernel_size;
  p.image_axis_gain = options.image_axis_gain;
  p.differentiate_normalization = options.differentiate_normalization;
  return Projector(p);
}

double largest_span(const Scene& s) {
  const Eigen::Matrix3Xf a = s.world_points(0), b = s.world_points(1);
  const Eigen::Vector3f lo = a.rowwise().minCoeff().cwiseMin(b.rowwise().minCoeff());
  const Eigen::Vector3f hi = a.rowwise().maxCoeff().cwiseMax(b.rowwise().maxCoeff());
  return static_cast<double>((hi - lo).maxCoeff());
}

}  // namespace

bool ImitationOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (max_iterations < 0) return fail("max_iterations must be >= 0");
  if (!(max_seconds >= 0) || !std::isfinite(max_seconds)) return fail("max_seconds must be >= 0");
  if (starts < 1) return fail("starts must be >= 1");
  if (!(adam_translation_rate >= 0) || !(adam_rotation_rate >= 0) ||
      !std::isfinite(adam_translation_rate) || !std::isfinite(adam_rotation_rate))
    return fail("Adam rates must be finite and >= 0");
  if (!(image_axis_gain > 0) || !std::isfinite(image_axis_gain))
    return fail("image_axis_gain must be > 0");
  if (threads < 0) return fail("threads must be >= 0");
  {
    const Feasibility& f = feasibility;
    auto weight = [](double w) { return w >= 0 && std::isfinite(w); };
    if (!weight(f.penetration_weight) || !weight(f.support_weight) || !weight(f.upright_weight))
      return fail("feasibility weights must be finite and >= 0");
    if (!(f.length_scale > 0) || !std::isfinite(f.length_scale)) return fail("feasibility length_scale must be > 0");
    if (f.candidates < 1) return fail("feasibility candidates must be >= 1");
    std::string inner;
    if (!f.check.IsValid(&inner)) return fail("feasibility check: " + inner);
  }
  bool any = false;
  for (const ObjectFreedom& f : objects)
    any = any || f.translate || f.rotation != ObjectFreedom::Rotation::kFixed;
  if (!any) return fail("no object may move: nothing to optimise");
  ProjectionOptions p;
  p.gradient_kernel = gradient_kernel;
  p.gradient_kernel_size = gradient_kernel_size;
  std::string inner;
  if (!p.IsValid(&inner)) return fail(inner);
  return true;
}

Pose motion_between(const Pose& from, const Pose& to) {
  const Eigen::Quaterniond a(from.rotation[0], from.rotation[1], from.rotation[2], from.rotation[3]);
  const Eigen::Quaterniond b(to.rotation[0], to.rotation[1], to.rotation[2], to.rotation[3]);
  const Eigen::Quaterniond r = b.normalized() * a.normalized().conjugate();
  Pose m;
  m.rotation << r.w(), r.x(), r.y(), r.z();
  m.translation = to.translation - r.toRotationMatrix() * from.translation;
  return m;
}

double metric_distance(const ModelFile& model, const Scene& reference, const Scene& scene,
                       Precision precision) {
  const Projector projector = imitation_projector(model, ImitationOptions());
  const Eigen::VectorXf a = model.network.embed(projector.project(reference), nullptr, precision);
  const Eigen::VectorXf b = model.network.embed(projector.project(scene), nullptr, precision);
  return (a - b).cast<double>().norm() / model.network.distance_mean();
}

ImitationSummary imitate(const ModelFile& model, const Scene& reference, const Scene& test,
                         const ImitationOptions& options) {
  const Clock::time_point began = Clock::now();
  std::string why;
  if (!options.IsValid(&why)) throw OptionsError("imitation options: " + why);
  reference.validate("reference scene");
  test.validate("test scene");
  const ThreadScope threads(options.threads);
  const Projector projector = imitation_projector(model, options);

  MetricCost cost(model.network, projector,
                  model.network.embed(projector.project(reference), nullptr, options.precision), test,
                  options.precision);
  const int H = projector.resolution();
  const double span = largest_span(test);
  const double unit = span / (H - 2);  // one pixel of the test scene at the start
  const double table_z = imitation::lowest_point(test);
  // The contact stage's grid: 2.5 mm in a 30 cm scene (finer than a pixel:
  // on a sloping wall an object rests up to a cell's rise too high), scaled
  // with the scene.
  const double cell = 0.0025 * span / 0.3;

  ImitationSummary summary;
  summary.initial_poses = test.poses;

  // Candidate starts, ranked by their distance in one batched pass; the
  // given arrangement is always among the optimised ones.
  std::vector<imitation::StartArrangement> candidates =
      options.search_arrangements
          ? imitation::start_arrangements(test, table_z, 0.01 * span / 0.3, cell,
                                          options.feasibility.enabled ? options.feasibility.steep_leans_deg
                                                                      : std::vector<double>{})
          : std::vector<imitation::StartArrangement>{{"given", test.poses}};
  // Only arrangements the freedoms allow: a pinned object keeps its pose,
  // an object that may not turn freely is not tilted.
  auto allowed = [&](const imitation::StartArrangement& c) {
    for (int i = 0; i < 2; ++i) {
      const ObjectFreedom& f = options.objects[i];
      if (!f.translate && (c.poses[i].translation - test.poses[i].translation).norm() > 1e-9) return false;
      if (f.rotation != ObjectFreedom::Rotation::kFree &&
          (c.poses[i].rotation - test.poses[i].rotation).norm() > 1e-12)
        return false;
    }
    return true;
  };
  candidates.erase(std::remove_if(candidates.begin() + 1, candidates.end(),
                                  [&](const auto& c) { return !allowed(c); }),
                   candidates.end());
  std::vector<std::array<Pose, 2>> candidate_poses;
  for (const auto& c : candidates) candidate_poses.push_back(c.poses);
  const std::vector<double> candidate_distance = cost.evaluate_batch(candidate_poses);
  summary.initial_distance = candidate_distance[0];
  // Feasibility terms (issue 12): they join the distance in the solver and
  // in every ranking below.
  std::unique_ptr<imitation::FeasibilityCost> feasibility;
  if (options.feasibility.enabled) {
    feasibility = std::make_unique<imitation::FeasibilityCost>(
        test, table_z, options.feasibility.length_scale * span / 0.3, options);
  }
  auto penalty = [&](const std::array<Pose, 2>& poses) {
    return feasibility ? feasibility->evaluate(poses, nullptr).total : 0.0;
  };
  std::vector<double> candidate_score(candidates.size());
  for (std::size_t c = 0; c < candidates.size(); ++c)
    candidate_score[c] = candidate_distance[c] + penalty(candidate_poses[c]);
  std::vector<std::size_t> order(candidates.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin() + 1, order.end(), [&](std::size_t a, std::size_t b) {
    return candidate_score[a] < candidate_score[b];
  });
  order.resize(std::min<std::size_t>(order.size(), static_cast<std::size_t>(options.starts)));

  // Every settled candidate is itself a possible result: the metric ranks
  // arrangements well even where its gradient leads nowhere (README).
  // Every result, for the final settling (feasibility only).
  struct Result {
    double score = 0, distance = 0;
    std::string name;
    int start = -1;
    std::vector<double> distances;
    std::vector<std::array<Pose, 2>> trajectory;
  };
  std::vector<Result> pool;
  double best = std::numeric_limits<double>::infinity();  // score: distance (+ feasibility terms)
  double best_distance = best;
  Scene result = test;
  for (std::size_t c = 1; c < candidates.size(); ++c) {
    if (feasibility)
      pool.push_back({candidate_score[c], candidate_distance[c], candidates[c].name, -1, {candidate_distance[c]},
                      {candidates[c].poses}});
    if (candidate_score[c] < best) {
      best = candidate_score[c];
      best_distance = candidate_distance[c];
      result.poses = candidates[c].poses;
      summary.best_start = -1;
      summary.distances = {best_distance};
      summary.trajectory = {result.poses};
    }
  }
  std::string best_name = best < std::numeric_limits<double>::infinity()
                              ? candidates[order.size() > 1 ? order[1] : 0].name
                              : std::string("given");
  for (std::size_t c = 1; c < candidates.size(); ++c)
    if (candidate_score[c] == best) best_name = candidates[c].name;

  bool any_limit = false, user_stop = false, out_of_time = false;
  for (std::size_t k = 0; k < order.size() && !user_stop && !out_of_time; ++k) {
    const imitation::StartArrangement& start = candidates[order[k]];
    Recorder recorder(options, began, static_cast<int>(k));
    RunResult run;
    if (options.max_iterations == 0) {
      // No refinement: the start itself, recorded once.
      recorder.record(0, candidate_distance[order[k]], start.poses, &run);
    } else if (options.solver == ImitationOptions::Solver::kCeres) {
      run = run_ceres(&cost, feasibility.get(), start.poses, unit, options, &recorder);
    } else {
      run = run_adam(&cost, feasibility.get(), start.poses, unit, options, &recorder);
    }
    any_limit = any_limit || run.hit_iteration_limit;
    user_stop = run.stopped_by_user;
    out_of_time = run.out_of_time;

    ImitationStartSummary s;
    s.name = start.name;
    s.initial_distance = candidate_distance[order[k]];
    s.iterations = static_cast<int>(run.distances.size()) - 1;
    s.optimized_distance = run.distances.back();
    Scene candidate = test;
    candidate.poses = run.trajectory.back();
    // Remove the common drift the metric cannot see, then set the objects
    // onto their support: the distance that ranks the results is that of
    // the scene the robot would build.
    const bool pinned = !options.objects[0].translate;
    if (!pinned) imitation::anchor(&candidate, test, 0, table_z);
    if (options.settle) imitation::settle(&candidate, table_z, cell, pinned ? 0 : -1);
    s.settled_distance = cost.evaluate(candidate.poses, nullptr);
    summary.starts.push_back(s);
    const double score = s.settled_distance + penalty(candidate.poses);
    if (feasibility) {
      Result r{score, s.settled_distance, s.name + " (optimised)", static_cast<int>(k), run.distances, run.trajectory};
      r.distances.push_back(s.settled_distance);
      r.trajectory.push_back(candidate.poses);
      pool.push_back(std::move(r));
    }
    if (score < best) {
      best = score;
      best_distance = s.settled_distance;
      best_name = s.name + " (optimised)";
      result = candidate;
      summary.best_start = static_cast<int>(k);
      summary.distances = run.distances;
      summary.trajectory = run.trajectory;
      summary.distances.push_back(s.settled_distance);
      summary.trajectory.push_back(candidate.poses);
    }
  }
  // Final settling (feasibility): of the best results, keep the first that
  // is feasible and shows the reference's relation (as the oracle names
  // it), as it is or else dropped onto the table.
  if (feasibility && !user_stop) {
    FeasibilityOptions check = options.feasibility.check;
    check.fixed_table = true;
    check.table_z = table_z;
    std::stable_sort(pool.begin(), pool.end(), [](const Result& a, const Result& b) { return a.score < b.score; });
    const Relation wanted = judge_relation(reference).relation;
    auto dropped_scene = [&](const std::array<Pose, 2>& poses, std::string* why) {
      Scene d = test;
      d.poses = poses;
      std::array<Pose, 2> settled;
      std::array<physics::Mobility, 2> mobility;
      for (std::size_t i = 0; i < 2; ++i) {
        mobility[i].translate = options.objects[i].translate;
        mobility[i].rotation = options.objects[i].rotation == ObjectFreedom::Rotation::kFree
                                   ? physics::Mobility::Rotation::kFree
                               : options.objects[i].rotation == ObjectFreedom::Rotation::kYawOnly
                                   ? physics::Mobility::Rotation::kYawOnly
                                   : physics::Mobility::Rotation::kFixed;
      }
      if (options.feasibility.drop && physics::drop(d, table_z, check, &settled, why, mobility)) d.poses = settled;
      return d;
    };
    const std::size_t tries = std::min<std::size_t>(pool.size(), static_cast<std::size_t>(options.feasibility.candidates));
    int chosen = -1;
    bool chosen_dropped = false;
    Scene chosen_scene = test;
    std::ostringstream log;
    // The first feasible candidate that shows another relation, for the
    // fallback when none shows the wanted one (Feasibility::fallback_to_feasible).
    struct Feasible {
      int k = -1;
      bool dropped = false;
      Scene scene;
      FeasibilityReport report;
      Relation relation = Relation::kNone;
    } other;
    for (std::size_t k = 0; k < tries && chosen < 0; ++k) {
      // The result as it is first, dropped only when that is not feasible:
      // the drop's coarse collision shapes can tilt an object that already
      // rests (a box near a tray's wall).
      Scene as_is = test;
      as_is.poses = pool[k].trajectory.back();
      FeasibilityReport fr = assess_feasibility(as_is, check);
      Relation got = judge_relation(as_is).relation;
      if (fr.feasible && (got == wanted || !options.feasibility.relation_check)) {
        chosen = static_cast<int>(k);
        chosen_scene = as_is;
        summary.feasibility = fr;
        break;
      }
      if (fr.feasible && other.k < 0) other = {static_cast<int>(k), false, as_is, fr, got};
      std::string why;
      const Scene d = dropped_scene(as_is.poses, &why);
      const FeasibilityReport fd = assess_feasibility(d, check);
      const Relation got_dropped = judge_relation(d).relation;
      if (fd.feasible && (got_dropped == wanted || !options.feasibility.relation_check)) {
        chosen = static_cast<int>(k);
        chosen_dropped = true;
        chosen_scene = d;
        summary.feasibility = fd;
        log << "'" << pool[k].name << "' dropped; ";
      } else {
        if (fd.feasible && other.k < 0) other = {static_cast<int>(k), true, d, fd, got_dropped};
        log << "'" << pool[k].name << "' " << (fr.feasible ? "feasible" : "infeasible") << " as "
            << relation_name(got) << ", dropped " << (fd.feasible ? "feasible" : "infeasible") << " as "
            << relation_name(got_dropped) << "; ";
      }
    }
    if (chosen >= 0) {
      log << "kept '" << pool[static_cast<std::size_t>(chosen)].name << "', feasible";
      if (options.feasibility.relation_check) log << " as " << relation_name(wanted);
    } else if (other.k >= 0 && options.feasibility.fallback_to_feasible) {
      // None is feasible and shows the relation: a placement the robot can
      // build comes before the relation.
      chosen = other.k;
      chosen_dropped = other.dropped;
      chosen_scene = other.scene;
      summary.feasibility = other.report;
      log << "none of " << tries << " feasible as " << relation_name(wanted) << "; kept '"
          << pool[static_cast<std::size_t>(chosen)].name << "'" << (other.dropped ? " dropped" : "")
          << ", feasible as " << relation_name(other.relation) << " (the relation given up)";
    } else if (!pool.empty()) {
      // None qualified: the best by score, as it is (the metric's choice).
      chosen = 0;
      chosen_scene = test;
      chosen_scene.poses = pool[0].trajectory.back();
      summary.feasibility = assess_feasibility(chosen_scene, check);
      log << "none of " << tries << " feasible"
          << (options.feasibility.relation_check ? std::string(" as ") + relation_name(wanted) : std::string())
          << "; kept '" << pool[0].name
          << "' as it is";
    }
    if (chosen >= 0) {
      const Result& r = pool[static_cast<std::size_t>(chosen)];
      result = chosen_scene;
      best_name = r.name;
      summary.best_start = r.start;
      best_distance = cost.evaluate(result.poses, nullptr);
      // An optimised start's record ends with its settled result, and then
      // the dropped one if it was dropped; an unoptimised arrangement's
      // record is the result alone.
      summary.distances = r.start >= 0 ? r.distances : std::vector<double>{};
      summary.trajectory = r.start >= 0 ? r.trajectory : std::vector<std::array<Pose, 2>>{};
      if (r.start < 0 || chosen_dropped) {
        summary.distances.push_back(best_distance);
        summary.trajectory.push_back(result.poses);
      }
      summary.feasibility_checked = true;
    }
    summary.settling = log.str();
  } else if (feasibility) {
    FeasibilityOptions check = options.feasibility.check;
    check.fixed_table = true;
    check.table_z = table_z;
    summary.feasibility = assess_feasibility(result, check);
    summary.feasibility_checked = true;
  }
  if (feasibility) summary.feasibility_cost = penalty(result.poses);
  summary.final_poses = result.poses;
  for (int i = 0; i < 2; ++i) summary.motions[i] = motion_between(test.poses[i], result.poses[i]);
  summary.result = result;
  summary.final_distance = best_distance;
  summary.cost_evaluations = cost.cost_evaluations();
  summary.gradient_evaluations = cost.gradient_evaluations();
  summary.termination = user_stop     ? ImitationSummary::Termination::kUserStop
                        : out_of_time ? ImitationSummary::Termination::kTimeLimit
                        : any_limit   ? ImitationSummary::Termination::kMaxIterations
                                      : ImitationSummary::Termination::kConverged;
  std::ostringstream msg;
  msg << termination_name(summary.termination) << (options.max_iterations == 0 ? " (no refinement)" : "")
      << "; kept '" << best_name << "' (" << candidates.size()
      << " start arrangements ranked, " << summary.starts.size() << " optimised)";
  summary.message = msg.str();
  summary.seconds = std::chrono::duration<double>(Clock::now() - began).count();
  return summary;
}

std::string ImitationSummary::BriefReport() const {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(3);
  s << "distance " << initial_distance << " -> " << final_distance << " in " << seconds << " s, "
    << cost_evaluations << " evaluations (" << gradient_evaluations << " with gradient), "
    << message;
  return s.str();
}

std::string ImitationSummary::FullReport() const {
  std::ostringstream s;
  s << BriefReport() << "\n";
  s.setf(std::ios::fixed);
  s.precision(4);
  for (std::size_t k = 0; k < starts.size(); ++k) {
    const ImitationStartSummary& st = starts[k];
    s << (static_cast<int>(k) == best_start ? "* " : "  ") << "start " << k << " '" << st.name
      << "': " << st.initial_distance << " -> " << st.optimized_distance << " (settled "
      << st.settled_distance << ") in " << st.iterations << " iterations\n";
  }
  for (int i = 0; i < 2; ++i) {
    const Pose& m = motions[i];
    s << "object " << i << " motion: translate " << m.translation.transpose() << ", rotate (w x y z) "
      << m.rotation.transpose() << "\n";
  }
  if (feasibility_checked) {
    s << "feasibility terms at the result " << feasibility_cost << "; settling: " << settling << "\n";
    s << "feasibility of the result: " << feasibility.BriefReport() << "\n";
  }
  return s.str();
}

}  // namespace spatialrel
