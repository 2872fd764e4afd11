#include "imitation/metric_cost.hpp"

#include <algorithm>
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
  double d = sum / n * inverse_mean_;
  if (contrast_k_ == 0) return d;
  // Pair contrast: d - (1/2k) sum of the k smallest |e - a_j| / mean, the
  // hubness correction of cross-domain retrieval (CSLS, docs/method.md
  // §10); its gradient that of the k nearest, which are locally fixed.
  const Eigen::Index m = arrangements_.cols();
  std::vector<std::pair<double, Eigen::Index>> near(static_cast<std::size_t>(m));
  for (Eigen::Index j = 0; j < m; ++j)
    near[static_cast<std::size_t>(j)] = {(embedding - arrangements_.col(j)).cast<double>().norm(), j};
  const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(contrast_k_), near.size());
  std::partial_sort(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(k), near.end());
  for (std::size_t j = 0; j < k; ++j) {
    const auto [norm, col] = near[j];
    d -= 0.5 * norm * inverse_mean_ / static_cast<double>(k);
    if (d_embedding && norm > 0)
      *d_embedding -= (embedding - arrangements_.col(col)) * static_cast<float>(0.5 * inverse_mean_ / (norm * k));
  }
  return d;
}

void MetricCost::contrast_with(Eigen::MatrixXf arrangements, int k) {
  arrangements_ = std::move(arrangements);
  contrast_k_ = arrangements_.cols() > 0 ? k : 0;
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
  return distances(embed_batch(poses));
}

std::vector<double> MetricCost::distances(const Eigen::MatrixXf& embeddings) const {
  std::vector<double> out(static_cast<std::size_t>(embeddings.cols()));
  for (Eigen::Index k = 0; k < embeddings.cols(); ++k)
    out[static_cast<std::size_t>(k)] = distance(embeddings.col(k), nullptr);
  return out;
}

void MetricCost::shift_references(const Eigen::VectorXf& by) { references_.colwise() += by; }

Eigen::MatrixXf MetricCost::embed_batch(const std::vector<std::array<Pose, 2>>& poses) {
  const Eigen::Index n = static_cast<Eigen::Index>(poses.size());
  std::vector<Scene> scenes(poses.size(), scene_);
  for (std::size_t k = 0; k < poses.size(); ++k) scenes[k].poses = poses[k];
  Eigen::MatrixXf images(static_cast<Eigen::Index>(projector_.image_size()), n);
  projector_.project_batch(scenes, images.data());
  // Placements that project to the same images (a turn of a symmetric
  // object, a shift below a pixel) have the same embedding: embed each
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
  Eigen::MatrixXf out(network_.architecture().embedding_size(), n);
  const std::size_t chunk = 32;
  for (std::size_t b = 0; b < unique.size(); b += chunk) {
    const std::size_t m = std::min(chunk, unique.size() - b);
    Eigen::MatrixXf part(images.rows(), static_cast<Eigen::Index>(m));
    for (std::size_t j = 0; j < m; ++j) part.col(static_cast<Eigen::Index>(j)) = images.col(unique[b + j]);
    const Eigen::MatrixXf embeddings = network_.embed(part, precision_);
    for (std::size_t j = 0; j < m; ++j) out.col(unique[b + j]) = embeddings.col(static_cast<Eigen::Index>(j));
  }
  for (Eigen::Index k = 0; k < n; ++k)
    if (first_of[static_cast<std::size_t>(k)] != k) out.col(k) = out.col(first_of[static_cast<std::size_t>(k)]);
  costs_ += static_cast<int>(unique.size());
  unique_ += static_cast<int>(unique.size());
  requested_ += static_cast<int>(poses.size());
  return out;
}

}  // namespace spatialrel::imitation
