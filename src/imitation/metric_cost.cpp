#include "imitation/metric_cost.hpp"

#include <functional>
#include <string_view>
#include <unordered_map>
#include <utility>

namespace spatialrel::imitation {

MetricCost::MetricCost(const Network& network, const Projector& projector,
                       Eigen::MatrixXf references, const Scene& scene, Precision precision)
    : network_(network),
      projector_(projector),
      references_(std::move(references)),
      inverse_mean_(1.0 / network.distance_mean()),
      scene_(scene),
      precision_(precision) {}

double MetricCost::distance(const Eigen::VectorXf& embedding, Eigen::VectorXf* d_embedding) const {
  const Eigen::Index n = references_.cols();
  double sum = 0;
  if (d_embedding) d_embedding->setZero(embedding.size());
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::VectorXf diff = embedding - references_.col(k);
    const double norm = diff.cast<double>().norm();
    sum += norm;
    // d|e - r| / de = (e - r) / |e - r|; at |e - r| = 0 the distance is at
    // its minimum and the zero vector is a subgradient.
    if (d_embedding && norm > 0) *d_embedding += diff * static_cast<float>(inverse_mean_ / (norm * n));
  }
  return sum / n * inverse_mean_;
}

double MetricCost::evaluate(const std::array<Pose, 2>& poses, PoseGradient* gradient) {
  scene_.poses = poses;
  const Projection projection = projector_.project(scene_);
  const Eigen::VectorXf embedding = network_.embed(projection, gradient ? &tape_ : nullptr, precision_);
  ++costs_;
  if (gradient == nullptr) return distance(embedding, nullptr);
  ++gradients_;
  *gradient = PoseGradient{};
  Eigen::VectorXf d_embedding;
  const double d = distance(embedding, &d_embedding);
  if (d_embedding.isZero(0)) return d;
  const Eigen::MatrixXf d_images = network_.input_gradient(tape_, d_embedding);
  const ProjectionGradient g = projector_.backward(scene_, projection, d_images.col(0));
  gradient->translation = g.translation;
  gradient->rotation = g.rotation;
  return d;
}

std::vector<double> MetricCost::evaluate_batch(const std::vector<std::array<Pose, 2>>& poses) {
  const Eigen::Index n = static_cast<Eigen::Index>(poses.size());
  std::vector<Scene> scenes(poses.size(), scene_);
  for (std::size_t k = 0; k < poses.size(); ++k) scenes[k].poses = poses[k];
  Eigen::MatrixXf images(static_cast<Eigen::Index>(projector_.image_size()), n);
  projector_.project_batch(scenes, images.data());
  // Placements that project to the same images (a turn of a symmetric
  // object, a shift below a pixel) have the same distance: embed each
  // distinct projection once. Columns are compared in full after a hash.
  std::vector<Eigen::Index> first_of(poses.size());
  std::unordered_multimap<std::size_t, Eigen::Index> seen;
  std::vector<Eigen::Index> unique;
  for (Eigen::Index k = 0; k < n; ++k) {
    const float* col = images.col(k).data();
    const std::size_t h = std::hash<std::string_view>()(
        std::string_view(reinterpret_cast<const char*>(col), sizeof(float) * static_cast<std::size_t>(images.rows())));
    Eigen::Index match = -1;
    const auto range = seen.equal_range(h);
    for (auto it = range.first; it != range.second && match < 0; ++it)
      if (images.col(it->second) == images.col(k)) match = it->second;
    if (match < 0) {
      seen.emplace(h, k);
      unique.push_back(k);
      match = k;
    }
    first_of[static_cast<std::size_t>(k)] = match;
  }
  // Embed in chunks: the activations of a large batch would take hundreds of MB.
  std::vector<double> distance_of(poses.size(), 0.0);
  const std::size_t chunk = 32;
  for (std::size_t b = 0; b < unique.size(); b += chunk) {
    const std::size_t m = std::min(chunk, unique.size() - b);
    Eigen::MatrixXf part(images.rows(), static_cast<Eigen::Index>(m));
    for (std::size_t j = 0; j < m; ++j) part.col(static_cast<Eigen::Index>(j)) = images.col(unique[b + j]);
    const Eigen::MatrixXf embeddings = network_.embed(part, precision_);
    for (std::size_t j = 0; j < m; ++j)
      distance_of[static_cast<std::size_t>(unique[b + j])] =
          distance(embeddings.col(static_cast<Eigen::Index>(j)), nullptr);
  }
  costs_ += static_cast<int>(unique.size());
  unique_ += static_cast<int>(unique.size());
  requested_ += static_cast<int>(poses.size());
  std::vector<double> out(poses.size());
  for (std::size_t k = 0; k < poses.size(); ++k) out[k] = distance_of[static_cast<std::size_t>(first_of[k])];
  return out;
}

}  // namespace spatialrel::imitation
