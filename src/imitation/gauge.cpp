#include "imitation/gauge.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace spatialrel::imitation {

namespace {

Eigen::Vector3d centroid(const Scene& scene, int i) {
  return scene.world_points(i).rowwise().mean().cast<double>();
}

double lowest_point(const Scene& scene) {
  return std::min(scene.world_points(0).row(2).minCoeff(), scene.world_points(1).row(2).minCoeff());
}

}  // namespace

void anchor(Scene* scene, const Scene& initial, int anchor_object, double table_z) {
  Eigen::Vector3d shift = centroid(initial, anchor_object) - centroid(*scene, anchor_object);
  shift.z() = table_z - lowest_point(*scene);
  for (Pose& p : scene->poses) p.translation += shift;
}

int least_moved(const Scene& scene, const Scene& initial) {
  double moved[2];
  for (int i = 0; i < 2; ++i) moved[i] = (centroid(scene, i) - centroid(initial, i)).head<2>().norm();
  return moved[1] < moved[0] ? 1 : 0;
}

bool align_direction(Scene* scene, const Scene& reference, int anchor_object, double min_share) {
  const int other = 1 - anchor_object;
  const Eigen::Vector3d c = centroid(*scene, anchor_object);
  const Eigen::Vector2d here = (centroid(*scene, other) - c).head<2>();
  const Eigen::Vector2d there = (centroid(reference, other) - centroid(reference, anchor_object)).head<2>();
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
