#include "imitation/metric_cost.hpp"

#include <utility>

namespace spatialrel::imitation {

MetricCost::MetricCost(const Network& network, const Projector& projector,
                       Eigen::VectorXf reference, const Scene& scene, Precision precision)
    : network_(network),
      projector_(projector),
      reference_(std::move(reference)),
      inverse_mean_(1.0 / network.distance_mean()),
      scene_(scene),
      precision_(precision) {}

double MetricCost::evaluate(const std::array<Pose, 2>& poses, PoseGradient* gradient) {
  scene_.poses = poses;
  const Projection projection = projector_.project(scene_);
  const Eigen::VectorXf embedding = network_.embed(projection, gradient ? &tape_ : nullptr, precision_);
  ++costs_;
  const Eigen::VectorXf diff = embedding - reference_;
  const double norm = diff.cast<double>().norm();
  if (gradient == nullptr) return norm * inverse_mean_;
  ++gradients_;
  *gradient = PoseGradient{};
  // d|e - r| / de = (e - r) / |e - r|; at |e - r| = 0 the distance is at its
  // minimum and the zero vector is a subgradient.
  if (norm == 0.0) return 0.0;
  const Eigen::VectorXf d_embedding = diff * static_cast<float>(inverse_mean_ / norm);
  const Eigen::MatrixXf d_images = network_.input_gradient(tape_, d_embedding);
  const ProjectionGradient g = projector_.backward(scene_, projection, d_images.col(0));
  gradient->translation = g.translation;
  gradient->rotation = g.rotation;
  return norm * inverse_mean_;
}

std::vector<double> MetricCost::evaluate_batch(const std::vector<std::array<Pose, 2>>& poses) {
  std::vector<Scene> scenes(poses.size(), scene_);
  for (std::size_t k = 0; k < poses.size(); ++k) scenes[k].poses = poses[k];
  Eigen::MatrixXf images(static_cast<Eigen::Index>(projector_.image_size()),
                         static_cast<Eigen::Index>(poses.size()));
  projector_.project_batch(scenes, images.data());
  const Eigen::MatrixXf embeddings = network_.embed(images, precision_);
  costs_ += static_cast<int>(poses.size());
  std::vector<double> out(poses.size());
  for (std::size_t k = 0; k < poses.size(); ++k) {
    out[k] = (embeddings.col(static_cast<Eigen::Index>(k)) - reference_).cast<double>().norm() *
             inverse_mean_;
  }
  return out;
}

}  // namespace spatialrel::imitation
