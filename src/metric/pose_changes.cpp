// Pose changes of the placed object (pose_changes.hpp).
#include "metric/pose_changes.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>

#include "core/self_match.hpp"

namespace spatialrel::metric {
namespace {

bool upright(const Pose& p) { return p.rotation_matrix()(2, 2) > std::cos(10.0 * M_PI / 180.0); }

bool not_round(const ObjectCloud& o) {
  const Eigen::Matrix2Xf xy = o.points.topRows<2>();
  const Eigen::Matrix2Xf turned = Eigen::Rotation2Df(static_cast<float>(M_PI / 4)) * xy;
  auto area = [](const Eigen::Matrix2Xf& p) { return (p.rowwise().maxCoeff() - p.rowwise().minCoeff()).prod(); };
  const float a = area(xy), b = area(turned);
  return a > 0 && std::abs(b / a - 1.0f) > 0.1f;
}

// The heading of object i's frame x axis about the vertical (radians).
double heading(const Scene& s, int i) {
  const Eigen::Matrix3d r = s.poses[static_cast<std::size_t>(i)].rotation_matrix();
  return std::atan2(r(1, 0), r(0, 0));
}

// Turns object i by q about its centroid, sets it back on its support and,
// `beside`, back at its gap along the horizontal offset, `farther` beyond.
void repose(Scene* s, int i, const Eigen::Quaterniond& q, bool beside, double farther) {
  const Eigen::Matrix3Xf before = s->world_points(i), other = s->world_points(1 - i);
  const Eigen::Vector3d c = before.rowwise().mean().cast<double>();
  Eigen::Vector3d u = c - other.rowwise().mean().cast<double>();
  u.z() = 0;
  const bool along = beside && u.norm() > 1e-6;
  if (along) u.normalize();
  auto gap = [&](const Eigen::Matrix3Xf& p) {
    const Eigen::RowVector3f d = u.transpose().cast<float>();
    return static_cast<double>((d * p).minCoeff() - (d * other).maxCoeff());
  };
  const double gap_before = along ? gap(before) : 0.0;
  Pose& p = s->poses[static_cast<std::size_t>(i)];
  p.rotation = (q * p.rotation.normalized()).normalized();
  p.translation = q * (p.translation - c) + c;
  const Eigen::Matrix3Xf after = s->world_points(i);
  p.translation.z() += static_cast<double>(before.row(2).minCoeff() - after.row(2).minCoeff());
  if (along) p.translation += (gap_before + farther - gap(after)) * u;
}

void set_relative_yaw(Scene* s, int i, double target, bool beside) {
  const double turn = target - (heading(*s, i) - heading(*s, 1 - i));
  repose(s, i, Eigen::Quaterniond(Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ())), beside, 0);
}

}  // namespace

bool change_is_visible(const Scene& s, int placed, PoseChange change) {
  if (change == PoseChange::kTurned || change == PoseChange::kFarther) return true;
  // In the object's own frame: the change turns it about a horizontal axis,
  // and the scene may turn about the vertical, so the shape is compared with
  // itself turned about its x axis, under turns about its z axis.
  const core::SelfMatch shape(s.objects[static_cast<std::size_t>(placed)].points);
  const float angle = change == PoseChange::kUpsideDown ? static_cast<float>(M_PI) : static_cast<float>(M_PI / 2);
  const Eigen::Matrix3f flip = Eigen::AngleAxisf(angle, Eigen::Vector3f::UnitX()).toRotationMatrix();
  float best = std::numeric_limits<float>::infinity();
  for (int k = 0; k < 24; ++k) {
    const Eigen::Matrix3f turn =
        Eigen::AngleAxisf(static_cast<float>(k * M_PI / 12), Eigen::Vector3f::UnitZ()).toRotationMatrix() * flip;
    best = std::min(best, shape.mismatch(turn));
  }
  const float side = shape.side();
  return best > 0.03f * side;
}

const char* pose_change_name(PoseChange change) {
  switch (change) {
    case PoseChange::kUpsideDown: return "upside down";
    case PoseChange::kOnSide: return "on a side";
    case PoseChange::kTurned: return "turned 45 deg";
    case PoseChange::kFarther: return "farther";
  }
  return "?";
}

unsigned pose_changes_of(Relation relation) {
  switch (relation) {
    case Relation::kOnTop:
    case Relation::kOnTopCorner:
    case Relation::kTouching: return 0b0111u;
    case Relation::kNextTo: return 0b1111u;
    default: return 0u;
  }
}

bool stands_beside(Relation relation) { return relation == Relation::kNextTo || relation == Relation::kTouching; }

int placed_object(int base, const Scene& s) {
  if (base >= 0) return 1 - base;
  auto volume = [&](int i) {
    const Eigen::Matrix3Xf& p = s.objects[static_cast<std::size_t>(i)].points;
    return (p.rowwise().maxCoeff() - p.rowwise().minCoeff()).prod();
  };
  return volume(1) <= volume(0) ? 1 : 0;
}

bool can_turn(const Scene& s, int placed) {
  return upright(s.poses[0]) && upright(s.poses[1]) && not_round(s.objects[static_cast<std::size_t>(placed)]) &&
         not_round(s.objects[static_cast<std::size_t>(1 - placed)]);
}

void square_yaw(Scene* s, int placed, bool beside, core::Random& rng) {
  set_relative_yaw(s, placed, M_PI * static_cast<double>(rng.index(2)), beside);
}

void change_pose(Scene* s, int placed, PoseChange change, bool beside, core::Random& rng) {
  const double axis_angle = 2 * M_PI * rng.uniform();
  const Eigen::Vector3d horizontal(std::cos(axis_angle), std::sin(axis_angle), 0.0);
  switch (change) {
    case PoseChange::kUpsideDown:
      repose(s, placed, Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, horizontal)), beside, 0);
      break;
    case PoseChange::kOnSide:
      repose(s, placed, Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, horizontal)), beside, 0);
      break;
    case PoseChange::kTurned:
      set_relative_yaw(s, placed, M_PI / 4 + M_PI * static_cast<double>(rng.index(2)), beside);
      break;
    case PoseChange::kFarther:
      repose(s, placed, Eigen::Quaterniond::Identity(), true, 0.05 + 0.05 * rng.uniform());
      break;
  }
}

}  // namespace spatialrel::metric
