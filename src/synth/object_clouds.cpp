#include "synth/object_clouds.hpp"

#include <vector>

#include "spatialrel/io.hpp"

namespace spatialrel::synth {
namespace {

double mesh_area(const TriangleMesh& m) {
  double a = 0.0;
  for (Eigen::Index f = 0; f < m.faces.cols(); ++f) {
    const Eigen::Vector3d p = m.vertices.col(m.faces(0, f));
    a += 0.5 * (Eigen::Vector3d(m.vertices.col(m.faces(1, f))) - p)
                   .cross(Eigen::Vector3d(m.vertices.col(m.faces(2, f))) - p)
                   .norm();
  }
  return a;
}

}  // namespace

SampledCloud sample_object_cloud(const SceneSampler& sampler, int k, double point_spacing,
                                 int max_points, std::uint64_t seed) {
  const PreparedObject& object = sampler.object(k);
  const ObjectModel& m = *object.model;
  double area = 0;
  for (const auto& part : m.parts) area += mesh_area(part);
  SampledCloud out;
  out.spacing = point_spacing;
  while (area / (out.spacing * out.spacing) > max_points) out.spacing += 0.001;
  std::vector<Eigen::Vector3f> kept;
  for (int p = 0; p < static_cast<int>(m.parts.size()); ++p) {
    const Eigen::Matrix3Xf pts = sample_surface(m.parts[static_cast<std::size_t>(p)], out.spacing,
                                                mix_seed(seed, (1ull << 32) + static_cast<std::uint64_t>(k) * 64 +
                                                                  static_cast<std::uint64_t>(p)));
    for (Eigen::Index i = 0; i < pts.cols(); ++i) {
      bool buried = false;
      for (int q = 0; q < static_cast<int>(m.parts.size()) && !buried; ++q) {
        buried = q != p && object.collider.contains_in_part(pts.col(i).cast<double>(), q);
      }
      if (!buried) kept.push_back(pts.col(i));
    }
  }
  out.cloud.name = m.name;
  out.cloud.points.resize(3, static_cast<Eigen::Index>(kept.size()));
  for (std::size_t i = 0; i < kept.size(); ++i) out.cloud.points.col(static_cast<Eigen::Index>(i)) = kept[i];
  return out;
}

}  // namespace spatialrel::synth
