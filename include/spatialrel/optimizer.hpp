// Optimisers for the metric network (docs/method.md §6, paper Sec. V-A): SGD
// with momentum and warm restarts (SGDR, Loshchilov & Hutter) plus the
// reference code's decoupled weight decay, and Adam. Their state is part of
// the model file so that training resumes exactly.
#pragma once

#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "spatialrel/network.hpp"

namespace spatialrel {

struct OptimizerOptions {
  enum class Type { kSgdMomentum, kAdam };
  Type type = Type::kSgdMomentum;
  // Learning-rate schedule (SGDR): within a period of T steps the rate falls
  // from learning_rate to min_learning_rate along half a cosine,
  //   lr = min + (lr0 - min) * (1 + cos(pi * t / T)) / 2,
  // then restarts with T *= sgdr_period_multiplier. sgdr_period = 0 keeps
  // the rate constant.
  double learning_rate = 1e-3;
  double min_learning_rate = 0;
  int sgdr_period = 1500;
  double sgdr_period_multiplier = 2;
  // SGD: v <- momentum * v + g; w <- w - lr * v - wd * w.
  double momentum = 0.9;
  // Decoupled weight decay (not added to the gradient), scaled with the
  // schedule: wd = max(weight_decay * lr / learning_rate, weight_decay_floor).
  double weight_decay = 1e-5;
  double weight_decay_floor = 1e-7;
  // Adam (Kingma & Ba) with bias correction.
  double adam_beta1 = 0.9;
  double adam_beta2 = 0.999;
  double adam_epsilon = 1e-8;

  bool IsValid(std::string* why) const;
};

class Optimizer {
 public:
  // Throws OptionsError for invalid options or a negative size.
  Optimizer(const OptimizerOptions& options, std::ptrdiff_t parameters);

  const OptimizerOptions& options() const { return options_; }
  std::uint64_t steps() const { return steps_; }
  // The schedule's rate at step `step` (0-based).
  static double LearningRate(const OptimizerOptions& options, std::uint64_t step);
  double learning_rate() const { return LearningRate(options_, steps_); }

  // One update of `parameters` from `gradient` (same size).
  void step(Eigen::VectorXf* parameters, const Eigen::VectorXf& gradient);

  // State: SGD keeps the velocity in first_moment (second_moment empty);
  // Adam both moments.
  const Eigen::VectorXf& first_moment() const { return m_; }
  const Eigen::VectorXf& second_moment() const { return v_; }
  // Restores a saved state; throws DataError when the sizes do not fit.
  void set_state(std::uint64_t steps, const Eigen::VectorXf& first_moment,
                 const Eigen::VectorXf& second_moment);

 private:
  OptimizerOptions options_;
  std::uint64_t steps_ = 0;
  Eigen::VectorXf m_, v_;
};

struct TrainStepOptions {
  LossOptions loss;
  // Momentum of the moving mean of training distances kept in the network.
  double distance_mean_momentum = 0.99;
  // Of the forward and backward passes (the weights, their update and the
  // optimiser's state are fp32 either way).
  Precision precision = kDefaultPrecision;
  bool IsValid(std::string* why) const;
};

// One training step on 3 * T scene columns (anchor, positive, negative, ...):
// forward with dropout, loss, backward, optimiser update, moving mean.
// `workspace` (optional): memory reused from step to step. `labels` (one
// per column) is needed for the batch-all loss.
TripletStats train_step(const Eigen::Ref<const Eigen::MatrixXf>& triplets,
                        const TrainStepOptions& options, std::uint64_t dropout_seed,
                        Network* network, Optimizer* optimizer,
                        ForwardTape* workspace = nullptr,
                        const std::vector<int>* labels = nullptr);

}  // namespace spatialrel
