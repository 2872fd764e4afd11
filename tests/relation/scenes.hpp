// Scenes composed from sampled meshes for the oracle tests: the same
// geometry at any sampling density.
#pragma once

#include <cstdint>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "spatialrel/io.hpp"
#include "support/fixtures.hpp"
#include "synth/catalog.hpp"

namespace spatialrel::testing {

// `mesh` sampled at `spacing` (m), rotated by `r` about its own origin, then
// moved so that its lowest point is at z = `bottom` and its bounding-box
// centre at `xy` in x and y.
inline Eigen::Matrix3Xf place(const TriangleMesh& mesh, double spacing, const Eigen::Vector2d& xy, double bottom,
                              const Eigen::Matrix3d& r = Eigen::Matrix3d::Identity(), std::uint64_t seed = 1) {
  const Eigen::Matrix3Xd rotated = r * mesh.vertices;
  const Eigen::Vector3d lo = rotated.rowwise().minCoeff(), hi = rotated.rowwise().maxCoeff();
  const Eigen::Vector3d shift(xy.x() - 0.5 * (lo.x() + hi.x()), xy.y() - 0.5 * (lo.y() + hi.y()), bottom - lo.z());
  const Eigen::Matrix3Xf local = sample_surface(mesh, spacing, seed);
  return (r.cast<float>() * local).colwise() + shift.cast<float>();
}

inline TriangleMesh bundled(const std::string& name) { return load_mesh(source_path("data/objects/" + name)); }

inline Eigen::Matrix3d about_x(double deg) { return Eigen::AngleAxisd(deg * M_PI / 180, Eigen::Vector3d::UnitX()).matrix(); }
inline Eigen::Matrix3d about_y(double deg) { return Eigen::AngleAxisd(deg * M_PI / 180, Eigen::Vector3d::UnitY()).matrix(); }

}  // namespace spatialrel::testing
