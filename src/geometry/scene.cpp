#include "spatialrel/scene.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "geometry/scene_checks.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/transform.hpp"

namespace spatialrel {

Pose Pose::FromAxisAngle(const Eigen::Vector3d& axis, double angle_rad,
                         const Eigen::Vector3d& translation) {
  Pose pose;
  pose.translation = translation;
  const double n = axis.norm();
  if (n == 0.0 || !std::isfinite(n)) throw OptionsError("rotation axis must be non-zero and finite");
  pose.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(angle_rad, axis / n));
  return pose;
}

Pose Pose::FromQuaternion(const Eigen::Quaterniond& q, const Eigen::Vector3d& translation) {
  const double n = q.coeffs().norm();
  if (!(n > 0.0) || !std::isfinite(n)) throw OptionsError("quaternion must be non-zero and finite");
  Pose pose;
  pose.translation = translation;
  pose.rotation = q;
  return pose;
}

Pose Pose::FromWxyz(const Eigen::Vector4d& q, const Eigen::Vector3d& translation) {
  return FromQuaternion(Eigen::Quaterniond(q[0], q[1], q[2], q[3]), translation);
}

Eigen::Vector4d Pose::wxyz() const {
  return Eigen::Vector4d(rotation.w(), rotation.x(), rotation.y(), rotation.z());
}

Pose Pose::FromIsometry(const Eigen::Isometry3d& pose) {
  return FromQuaternion(Eigen::Quaterniond(pose.linear()), pose.translation());
}

Eigen::Quaterniond Pose::quaternion() const {
  return rotation.normalized();
}

Eigen::Isometry3d Pose::isometry() const {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = rotation_matrix();
  out.translation() = translation;
  return out;
}

Eigen::Matrix3d Pose::rotation_matrix() const {
  Eigen::Matrix3d r;
  for (int k = 0; k < 3; ++k) {
    r.col(k) = rotate_point<double>(wxyz(), Eigen::Vector3d::Unit(k));
  }
  return r;
}

Eigen::Matrix3Xf Scene::world_points(int i) const {
  SPATIALREL_CHECK(i == 0 || i == 1, "object index must be 0 or 1");
  // R x + t for all points at once; R from the normalised quaternion.
  const Eigen::Matrix3f r = poses[i].rotation_matrix().cast<float>();
  const Eigen::Vector3f t = poses[i].translation.cast<float>();
  return (r * objects[i].points).colwise() + t;
}

namespace geometry {

std::string describe_object(const Scene& scene, int i) {
  const std::string& name = scene.objects[i].name;
  return "object " + std::to_string(i) + (name.empty() ? "" : " ('" + name + "')");
}

void check_objects_and_poses(const Scene& scene, const std::string& origin) {
  for (int i = 0; i < 2; ++i) {
    if (scene.objects[i].points.cols() == 0) {
      throw DataError(origin, describe_object(scene, i) + " has no points");
    }
    const Pose& p = scene.poses[i];
    if (!p.translation.allFinite() || !p.rotation.coeffs().allFinite()) {
      throw DataError(origin, describe_object(scene, i) + " has a non-finite pose");
    }
    if (p.rotation.coeffs().squaredNorm() < 1e-24) {
      throw DataError(origin, describe_object(scene, i) + " has a zero rotation quaternion");
    }
  }
}

}  // namespace geometry

double Scene::extent() const {
  Eigen::Array3f lo = Eigen::Array3f::Constant(std::numeric_limits<float>::max());
  Eigen::Array3f hi = -lo;
  for (int i = 0; i < 2; ++i) {
    const Eigen::Matrix3Xf w = world_points(i);
    lo = lo.min(w.rowwise().minCoeff().array());
    hi = hi.max(w.rowwise().maxCoeff().array());
  }
  return static_cast<double>((hi - lo).maxCoeff());
}

std::pair<Eigen::Vector3d, Eigen::Vector3d> Scene::bounds(int i) const {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (int k = 0; k < 2; ++k) {
    if (i >= 0 && k != i) continue;
    const Eigen::Matrix3Xf w = world_points(k);
    lo = lo.cwiseMin(w.rowwise().minCoeff().cast<double>());
    hi = hi.cwiseMax(w.rowwise().maxCoeff().cast<double>());
  }
  return {lo, hi};
}

double Scene::lowest_z(int i) const {
  if (i >= 0) return world_points(i).row(2).minCoeff();
  return std::min(lowest_z(0), lowest_z(1));
}

Eigen::Vector3d Scene::centroid(int i) const { return world_points(i).rowwise().mean().cast<double>(); }

bool same_poses(const std::array<Pose, 2>& a, const std::array<Pose, 2>& b, double translation_tolerance,
                double rotation_tolerance) {
  for (std::size_t i = 0; i < 2; ++i) {
    if ((a[i].translation - b[i].translation).norm() > translation_tolerance) return false;
    const double dot = std::abs(a[i].rotation.normalized().dot(b[i].rotation.normalized()));
    if (1 - dot > rotation_tolerance) return false;
  }
  return true;
}

void check_tabletop_extent(const Scene& scene, const std::string& origin) {
  const double e = scene.extent();
  if (e >= kMinSceneExtent && e <= kMaxSceneExtent) return;
  std::ostringstream m;
  m << "the scene is " << e << " m across (the largest side of its bounding box); spatialrel works in metres "
    << "and takes tabletop scenes from " << kMinSceneExtent << " to " << kMaxSceneExtent << " m";
  if (e > kMaxSceneExtent && e / 1000 >= kMinSceneExtent && e / 1000 <= kMaxSceneExtent)
    m << " - in millimetres it would be " << e / 1000 << " m (--units mm)";
  else if (e > kMaxSceneExtent && e / 100 >= kMinSceneExtent && e / 100 <= kMaxSceneExtent)
    m << " - in centimetres it would be " << e / 100 << " m (--units cm)";
  throw DataError(origin, m.str());
}

void Scene::validate(const std::string& origin) const {
  geometry::check_objects_and_poses(*this, origin);
  for (int i = 0; i < 2; ++i) {
    if (!objects[i].points.allFinite()) {
      throw DataError(origin, geometry::describe_object(*this, i) + " has NaN or infinite coordinates");
    }
  }
  if (!(extent() > 0.0)) {
    throw DataError(origin, "all points coincide; the scene has no extent to project");
  }
}

}  // namespace spatialrel
