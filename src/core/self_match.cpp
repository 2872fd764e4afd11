#include "core/self_match.hpp"

#include <algorithm>
#include <cmath>

namespace spatialrel::core {

namespace {

// Mean distance from each column of a to its nearest column of b.
float mean_nearest(const Eigen::Matrix3Xf& a, const Eigen::Matrix3Xf& b) {
  double sum = 0;
  for (Eigen::Index i = 0; i < a.cols(); ++i) sum += std::sqrt((b.colwise() - a.col(i)).colwise().squaredNorm().minCoeff());
  return static_cast<float>(sum / static_cast<double>(a.cols()));
}

}  // namespace

SelfMatch::SelfMatch(const Eigen::Matrix3Xf& all, Eigen::Index probes, Eigen::Index surface) {
  // Evenly through the cloud.
  auto sample = [&](Eigen::Index n) {
    const Eigen::Index step = std::max<Eigen::Index>(1, all.cols() / n);
    Eigen::Matrix3Xf p(3, (all.cols() + step - 1) / step);
    for (Eigen::Index i = 0; i < p.cols(); ++i) p.col(i) = all.col(i * step);
    return p;
  };
  const Eigen::Vector3f centroid = all.rowwise().mean();
  probes_ = sample(probes);
  surface_ = sample(surface);
  probes_.colwise() -= centroid;
  surface_.colwise() -= centroid;
  side_ = (surface_.rowwise().maxCoeff() - surface_.rowwise().minCoeff()).maxCoeff();
}

float SelfMatch::mismatch(const Eigen::Matrix3f& turn) const {
  // The turned probes against the surface, and the probes against the
  // turned surface.
  const Eigen::Matrix3Xf turned_probes = turn * probes_, turned_surface = turn * surface_;
  return 0.5f * (mean_nearest(turned_probes, surface_) + mean_nearest(probes_, turned_surface));
}

}  // namespace spatialrel::core
