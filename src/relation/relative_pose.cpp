#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>
#include <sstream>

#include <Eigen/Geometry>

#include "core/self_match.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/relation.hpp"

namespace spatialrel {

namespace {

constexpr double kDegrees = 180.0 / M_PI;

// The horizontal heading of an orientation's x axis (radians).
double heading(const Eigen::Matrix3d& r) { return std::atan2(r(1, 0), r(0, 0)); }

// The own-frame turns S, other than the identity, under which the cloud
// looks the same (core::SelfMatch of 256 points to 6,144 within 2 % of its
// largest side; a cube turned onto another face: about 1 %, a box open at
// the top turned onto a side: about 3.5 %): each of the six faces of the
// frame's box turned down, under turns about the frame's z axis by
// multiples of 15 degrees. An object at R S is the object at R.
std::vector<Eigen::Matrix3d> symmetries(const Eigen::Matrix3Xf& points) {
  const core::SelfMatch shape(points, 256, 6144);
  // A first look with a tenth of the samples drops most turns of a shape
  // that is not symmetric (its coarser surface sample makes the distances
  // larger, hence the wider bound).
  const core::SelfMatch glance(points, 32, 512);
  const Eigen::Matrix3d faces[] = {
      Eigen::Matrix3d::Identity(),
      Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix(),
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix(),
      Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix(),
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix(),
      Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix()};
  std::vector<Eigen::Matrix3d> out;
  for (const Eigen::Matrix3d& face : faces)
    for (int k = 0; k < 24; ++k) {
      if (k == 0 && face.isIdentity()) continue;
      const Eigen::Matrix3d s = Eigen::AngleAxisd(k * M_PI / 12, Eigen::Vector3d::UnitZ()).toRotationMatrix() * face;
      if (glance.mismatch(s.cast<float>()) > 0.08f * shape.side()) continue;
      if (shape.mismatch(s.cast<float>()) <= 0.02f * shape.side()) out.push_back(s);
    }
  return out;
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
  Eigen::Vector3d d = s.centroid(1) - s.centroid(0);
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
  const double yaw_ref = (heading(reference.poses[1].rotation_matrix()) - heading(reference.poses[0].rotation_matrix())) * kDegrees;
  const Eigen::Vector3d up_ref[2] = {reference.poses[0].rotation_matrix().col(2), reference.poses[1].rotation_matrix().col(2)};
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
  // The angles: each result object at its pose and, with t.symmetries,
  // at every pose that looks the same; the pair of poses that fits best.
  // The symmetries are looked for only where they can decide.
  std::array<std::vector<Eigen::Matrix3d>, 2> turns;
  for (int i = 0; i < 2; ++i) turns[i].push_back(result.poses[i].rotation_matrix());
  double best_excess = std::numeric_limits<double>::infinity();
  auto fit = [&] {
    for (std::size_t a = 0; a < turns[0].size(); ++a)
      for (std::size_t b = 0; b < turns[1].size(); ++b) {
        const double yaw = folded(yaw_ref, (heading(turns[1][b]) - heading(turns[0][a])) * kDegrees, t.yaw_period_deg);
        const double up0 = angle_deg(up_ref[0], turns[0][a].col(2)), up1 = angle_deg(up_ref[1], turns[1][b].col(2));
        const double excess = std::max({yaw - t.yaw_deg, up0 - t.up_deg, up1 - t.up_deg});
        if (excess >= best_excess) continue;  // ties keep the poses as they are
        best_excess = excess;
        m.yaw_error_deg = yaw;
        m.up_error_deg = {up0, up1};
        m.by_symmetry = {a > 0, b > 0};
      }
  };
  fit();
  if (t.symmetries && best_excess > 0 && m.direction_error_deg <= t.direction_deg && m.distance_error <= t.distance) {
    for (int i = 0; i < 2; ++i)
      for (const Eigen::Matrix3d& s : symmetries(result.objects[i].points)) turns[i].push_back(turns[i].front() * s);
    fit();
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
  for (int i = 0; i < 2; ++i)
    if (by_symmetry[static_cast<std::size_t>(i)]) s << ", object " << i << " by a turn that looks the same";
  return s.str();
}

}  // namespace spatialrel
