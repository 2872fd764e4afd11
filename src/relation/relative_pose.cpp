#include <algorithm>
#include <cmath>
#include <sstream>

#include "spatialrel/error.hpp"
#include "spatialrel/relation.hpp"

namespace spatialrel {

namespace {

constexpr double kDegrees = 180.0 / M_PI;

Eigen::Vector3d centroid(const Scene& s, int i) { return s.world_points(i).rowwise().mean().cast<double>(); }

// The horizontal heading of object i's frame x axis (radians).
double heading(const Scene& s, int i) {
  const Eigen::Vector3d x = s.poses[i].rotation_matrix().col(0);
  return std::atan2(x.y(), x.x());
}

// |a - b| folded into [0, period / 2] (degrees).
double folded(double a_deg, double b_deg, double period_deg) {
  double d = std::fmod(std::abs(a_deg - b_deg), period_deg);
  return std::min(d, period_deg - d);
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * kDegrees;
}

struct Offset {
  bool has_direction = false;
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  // horizontal unit
};

Offset offset_of(const Scene& s, double min_offset) {
  Offset o;
  Eigen::Vector3d d = centroid(s, 1) - centroid(s, 0);
  d.z() = 0;
  if (d.norm() >= min_offset) {
    o.has_direction = true;
    o.direction = d.normalized();
  }
  return o;
}

double gap(const Scene& s, const Offset& o) {
  const Eigen::Matrix3Xf a = s.world_points(0), b = s.world_points(1);
  if (!o.has_direction) return static_cast<double>(b.row(2).minCoeff() - a.row(2).maxCoeff());
  const Eigen::RowVector3f d = o.direction.transpose().cast<float>();
  return static_cast<double>((d * b).minCoeff() - (d * a).maxCoeff());
}

}  // namespace

bool RelativePoseTolerances::IsValid(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  for (double v : {yaw_deg, up_deg, direction_deg})
    if (!(v >= 0 && v <= 180)) return fail("angle tolerances must be in [0, 180] degrees");
  if (!(distance >= 0 && std::isfinite(distance))) return fail("distance must be >= 0");
  if (!(yaw_period_deg > 0 && yaw_period_deg <= 360)) return fail("yaw_period_deg must be in (0, 360]");
  if (!(min_offset >= 0 && std::isfinite(min_offset))) return fail("min_offset must be >= 0");
  return true;
}

RelativePoseMatch compare_relative_poses(const Scene& reference, const Scene& result,
                                         const RelativePoseTolerances& t) {
  std::string why;
  if (!t.IsValid(&why)) throw OptionsError("relative pose tolerances: " + why);
  reference.validate("reference scene");
  result.validate("result scene");
  RelativePoseMatch m;
  const double yaw_ref = (heading(reference, 1) - heading(reference, 0)) * kDegrees;
  const double yaw_res = (heading(result, 1) - heading(result, 0)) * kDegrees;
  m.yaw_error_deg = folded(yaw_ref, yaw_res, t.yaw_period_deg);
  for (int i = 0; i < 2; ++i)
    m.up_error_deg[i] = angle_deg(reference.poses[i].rotation_matrix().col(2), result.poses[i].rotation_matrix().col(2));
  const Offset ref = offset_of(reference, t.min_offset);
  m.has_direction = ref.has_direction;
  Offset res_offset = offset_of(result, 0.0);
  if (ref.has_direction) {
    m.direction_error_deg = res_offset.has_direction ? angle_deg(ref.direction, res_offset.direction) : 180.0;
    // The gap along each scene's own direction.
    m.distance_error = std::abs(gap(reference, ref) - gap(result, res_offset));
  } else {
    m.distance_error = std::abs(gap(reference, ref) - gap(result, Offset{}));
  }
  m.matches = m.yaw_error_deg <= t.yaw_deg && m.up_error_deg[0] <= t.up_deg && m.up_error_deg[1] <= t.up_deg &&
              m.direction_error_deg <= t.direction_deg && m.distance_error <= t.distance;
  return m;
}

std::string RelativePoseMatch::BriefReport() const {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(1);
  s << (matches ? "matches" : "differs") << ": yaw " << yaw_error_deg << " deg, up " << up_error_deg[0] << " / "
    << up_error_deg[1] << " deg, direction " << (has_direction ? direction_error_deg : 0.0) << " deg, gap "
    << 100 * distance_error << " cm";
  return s.str();
}

}  // namespace spatialrel
