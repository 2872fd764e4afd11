#include "imitation/gauge.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace spatialrel::imitation {

void anchor(Scene* scene, const Scene& initial, int anchor_object, double table_z) {
  Eigen::Vector3d shift = initial.centroid(anchor_object) - scene->centroid(anchor_object);
  shift.z() = table_z - scene->lowest_z();
  for (Pose& p : scene->poses) p.translation += shift;
}

int least_moved(const Scene& scene, const Scene& initial) {
  double moved[2];
  for (int i = 0; i < 2; ++i) moved[i] = (scene.centroid(i) - initial.centroid(i)).head<2>().norm();
  return moved[1] < moved[0] ? 1 : 0;
}

bool align_direction(Scene* scene, const Scene& reference, int anchor_object, double min_share) {
  const int other = 1 - anchor_object;
  const Eigen::Vector3d c = scene->centroid(anchor_object);
  const Eigen::Vector2d here = (scene->centroid(other) - c).head<2>();
  const Eigen::Vector2d there = (reference.centroid(other) - reference.centroid(anchor_object)).head<2>();
  const Eigen::Matrix3Xf a = scene->world_points(anchor_object);
  const double half = 0.5 * static_cast<double>((a.rowwise().maxCoeff() - a.rowwise().minCoeff()).head<2>().maxCoeff());
  if (here.norm() < min_share * half || there.norm() < min_share * half) return false;
  const double angle = std::atan2(there.y(), there.x()) - std::atan2(here.y(), here.x());
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()));
  const Eigen::Matrix3d R = turn.toRotationMatrix();
  for (Pose& p : scene->poses) {
    Eigen::Vector3d t = p.translation - c;
    p.translation = c + R * t;
    p = Pose::FromQuaternion(turn * p.quaternion(), p.translation);
  }
  return true;
}

}  // namespace spatialrel::imitation
