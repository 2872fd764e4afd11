// The imitation cost d(s_ref, s) = |Gamma(s_ref) - Gamma(s)| / mean and its
// analytic gradient with respect to both objects' poses (paper eq. 1-3,
// Sec. IV-B): psi -> rho -> G_W forward, then G_W's input gradient ->
// rho's backward pass -> psi's Jacobians. With several reference
// embeddings (the reference turned about the vertical,
// Ranking::reference_turns) d is the mean of the distances to
// them, and its gradient the mean of theirs (docs/method.md §10).
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>

#include "spatialrel/network.hpp"
#include "spatialrel/projection.hpp"
#include "spatialrel/scene.hpp"

namespace spatialrel::imitation {

struct PoseGradient {
  std::array<Eigen::Vector3d, 2> translation{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  // With respect to the raw (w, x, y, z) quaternion (through its normalisation).
  std::array<Eigen::Vector4d, 2> rotation{Eigen::Vector4d::Zero(), Eigen::Vector4d::Zero()};
};

// One per optimisation (it owns a tape); the network and projector are
// shared read-only.
class MetricCost {
 public:
  // `references`: one embedding per column.
  MetricCost(const Network& network, const Projector& projector, Eigen::MatrixXf references,
             const Scene& scene, Precision precision = kDefaultPrecision);

  // The distance with the test objects at `poses`; fills `gradient` when it
  // is not null (then the backward pass runs too).
  double evaluate(const std::array<Pose, 2>& poses, PoseGradient* gradient);
  // Distances of many pose pairs in batched forward passes; pose pairs
  // whose projections are identical are embedded once.
  std::vector<double> evaluate_batch(const std::vector<std::array<Pose, 2>>& poses);

  const Scene& scene() const { return scene_; }
  int cost_evaluations() const { return costs_; }
  int gradient_evaluations() const { return gradients_; }
  // evaluate_batch: pose pairs asked for, and of those with distinct projections.
  int batch_requests() const { return requested_; }
  int batch_unique() const { return unique_; }

 private:
  const Network& network_;
  const Projector& projector_;
  // The mean distance of `embedding` to the references, normalised; with
  // `d_embedding`, its gradient with respect to the embedding.
  double distance(const Eigen::VectorXf& embedding, Eigen::VectorXf* d_embedding) const;

  Eigen::MatrixXf references_;
  double inverse_mean_;
  Scene scene_;
  Precision precision_;
  ForwardTape tape_;
  int costs_ = 0;
  int gradients_ = 0;
  int requested_ = 0;
  int unique_ = 0;
};

}  // namespace spatialrel::imitation
