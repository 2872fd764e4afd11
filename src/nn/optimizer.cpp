#include "spatialrel/optimizer.hpp"

#include <algorithm>
#include <cmath>

#include "spatialrel/error.hpp"

namespace spatialrel {

namespace {
bool fail(std::string* why, const char* m) {
  if (why != nullptr) *why = m;
  return false;
}
bool finite_nonneg(double x) { return std::isfinite(x) && x >= 0; }
}  // namespace

bool OptimizerOptions::IsValid(std::string* why) const {
  if (type != Type::kSgdMomentum && type != Type::kAdam) return fail(why, "unknown optimizer type");
  if (!(std::isfinite(learning_rate) && learning_rate > 0))
    return fail(why, "learning_rate must be finite and > 0");
  if (!finite_nonneg(min_learning_rate) || min_learning_rate > learning_rate)
    return fail(why, "min_learning_rate must be in [0, learning_rate]");
  if (sgdr_period < 0) return fail(why, "sgdr_period must be >= 0");
  if (!(std::isfinite(sgdr_period_multiplier) && sgdr_period_multiplier >= 1))
    return fail(why, "sgdr_period_multiplier must be >= 1");
  if (!(finite_nonneg(momentum) && momentum < 1)) return fail(why, "momentum must be in [0, 1)");
  if (!finite_nonneg(weight_decay) || !finite_nonneg(weight_decay_floor))
    return fail(why, "weight_decay and weight_decay_floor must be finite and >= 0");
  if (!(finite_nonneg(adam_beta1) && adam_beta1 < 1 && finite_nonneg(adam_beta2) &&
        adam_beta2 < 1))
    return fail(why, "adam betas must be in [0, 1)");
  if (!(std::isfinite(adam_epsilon) && adam_epsilon > 0))
    return fail(why, "adam_epsilon must be finite and > 0");
  return true;
}

Optimizer::Optimizer(const OptimizerOptions& options, std::ptrdiff_t parameters)
    : options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) throw OptionsError("optimizer: " + why);
  if (parameters < 0) throw OptionsError("optimizer: negative parameter count");
  m_ = Eigen::VectorXf::Zero(parameters);
  if (options_.type == OptimizerOptions::Type::kAdam) v_ = Eigen::VectorXf::Zero(parameters);
}

double Optimizer::LearningRate(const OptimizerOptions& o, std::uint64_t step) {
  if (o.sgdr_period == 0) return o.learning_rate;
  // Find the period containing `step`: periods T, T*mult, T*mult^2, ...
  double t = static_cast<double>(step);
  double period = o.sgdr_period;
  while (t >= period) {
    t -= period;
    period *= o.sgdr_period_multiplier;
  }
  const double kPi = 3.14159265358979323846;
  return o.min_learning_rate +
         (o.learning_rate - o.min_learning_rate) * 0.5 * (1.0 + std::cos(kPi * t / period));
}

void Optimizer::step(Eigen::VectorXf* w, const Eigen::VectorXf& g) {
  if (w->size() != m_.size() || g.size() != m_.size()) {
    throw DataError("optimizer step: parameter or gradient size does not match the optimizer");
  }
  const double lr = learning_rate();
  const double wd = std::max(options_.weight_decay * lr / options_.learning_rate,
                             options_.weight_decay_floor);
  const float decay = static_cast<float>(1.0 - wd);
  if (options_.type == OptimizerOptions::Type::kSgdMomentum) {
    const float mu = static_cast<float>(options_.momentum);
    m_ = mu * m_ + g;
    *w = decay * *w - static_cast<float>(lr) * m_;
  } else {
    const double b1 = options_.adam_beta1, b2 = options_.adam_beta2;
    m_ = static_cast<float>(b1) * m_ + static_cast<float>(1 - b1) * g;
    v_ = static_cast<float>(b2) * v_ + static_cast<float>(1 - b2) * g.cwiseAbs2();
    const double t = static_cast<double>(steps_ + 1);
    const float c1 = static_cast<float>(lr / (1 - std::pow(b1, t)));
    const float c2 = static_cast<float>(1 / (1 - std::pow(b2, t)));
    const float eps = static_cast<float>(options_.adam_epsilon);
    *w = decay * *w -
         (c1 * m_.array() / ((c2 * v_.array()).sqrt() + eps)).matrix();
  }
  ++steps_;
}

void Optimizer::set_state(std::uint64_t steps, const Eigen::VectorXf& first,
                          const Eigen::VectorXf& second) {
  const bool adam = options_.type == OptimizerOptions::Type::kAdam;
  if (first.size() != m_.size() || second.size() != (adam ? m_.size() : 0)) {
    throw DataError("optimizer state does not fit the optimizer (size mismatch)");
  }
  steps_ = steps;
  m_ = first;
  v_ = second;
}

bool TrainStepOptions::IsValid(std::string* why) const {
  if (!loss.IsValid(why)) return false;
  if (!(distance_mean_momentum >= 0 && distance_mean_momentum < 1))
    return fail(why, "distance_mean_momentum must be in [0, 1)");
  return true;
}

TripletStats train_step(const Eigen::Ref<const Eigen::MatrixXf>& triplets,
                        const TrainStepOptions& options, std::uint64_t dropout_seed,
                        Network* network, Optimizer* optimizer, ForwardTape* workspace,
                        const std::vector<int>* labels) {
  std::string why;
  if (!options.IsValid(&why)) throw OptionsError("train step: " + why);
  Eigen::VectorXf gradient;
  const TripletStats stats =
      network->triplet_gradient(triplets, options.loss, dropout_seed, &gradient, workspace, labels,
                                options.precision);
  Eigen::VectorXf w = network->parameters();
  optimizer->step(&w, gradient);
  network->set_parameters(w);
  network->update_distance_mean(
      0.5 * (stats.mean_positive_distance + stats.mean_negative_distance),
      options.distance_mean_momentum);
  return stats;
}

}  // namespace spatialrel
