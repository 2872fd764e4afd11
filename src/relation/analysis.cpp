#include "relation/analysis.hpp"

#include <algorithm>
#include <string>

#include "spatialrel/error.hpp"

namespace spatialrel::relation {
namespace {

void validate_cloud(const Eigen::Matrix3Xf& p, int i) {
  if (p.cols() == 0) throw DataError("relation oracle: object " + std::to_string(i) + " has no points");
  if (!p.allFinite()) throw DataError("relation oracle: object " + std::to_string(i) + " has non-finite points");
}

}  // namespace

SceneModels::SceneModels(const Eigen::Matrix3Xf& cloud0, const Eigen::Matrix3Xf& cloud1, const Backend& backend,
                         const SamplingOptions& sampling, double reach) {
  validate_cloud(cloud0, 0);
  validate_cloud(cloud1, 1);
  models_[0] = std::make_unique<CloudModel>(cloud0, backend, sampling, reach);
  models_[1] = std::make_unique<CloudModel>(cloud1, backend, sampling, reach);
  const double z0 = cloud0.row(2).minCoeff(), z1 = cloud1.row(2).minCoeff();
  ground_object_ = z0 <= z1 ? 0 : 1;
  ground_z_ = std::min(z0, z1);
  for (int i = 0; i < 2; ++i) slot_[i].assign(static_cast<std::size_t>(models_[i]->points().cols()), -1);
}

const SurfaceEstimate& SceneModels::surface_of(int i, Eigen::Index k) {
  int& slot = slot_[i][static_cast<std::size_t>(k)];
  if (slot < 0) {
    slot = static_cast<int>(estimates_[i].size());
    estimates_[i].push_back(models_[1 - i]->surface(models_[i]->points().col(k), &scratch_));
  }
  return estimates_[i][static_cast<std::size_t>(slot)];
}

}  // namespace spatialrel::relation
