#include "imitation/supports.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "relation/hull2d.hpp"

namespace spatialrel::imitation {

namespace {

constexpr float kBottom = 0.002f;  // a bottom: the points this close above the lowest
constexpr float kReach = 0.01f;    // horizontal reach from a bottom point to what carries it
constexpr float kLevel = 0.001f;   // heights this close count as level
constexpr float kLift = 0.0025f;   // above the table by more: lifted (a container's floor is 5.5 mm and more)
constexpr float kCentre = 0.005f;  // reach from a bottom's centre to a floor under it
constexpr double kHeldOut = 0.005;  // a leaning object's centroid at least this far outside its ground contacts
constexpr float kNear = 0.01f;      // a leaning object comes this close to what holds it

struct Bottom {
  float lowest = 0;
  Eigen::Vector2f centre = Eigen::Vector2f::Zero();
  Eigen::Matrix2Xf points;  // at most 256 of them, evenly
};

Bottom bottom_of(const Eigen::Matrix3Xf& a) {
  Bottom b;
  b.lowest = a.row(2).minCoeff();
  std::vector<Eigen::Index> at;
  for (Eigen::Index k = 0; k < a.cols(); ++k)
    if (a(2, k) <= b.lowest + kBottom) at.push_back(k);
  const std::size_t step = std::max<std::size_t>(1, at.size() / 256);
  b.points.resize(2, static_cast<Eigen::Index>((at.size() + step - 1) / step));
  for (std::size_t k = 0, j = 0; k < at.size(); k += step, ++j) b.points.col(static_cast<Eigen::Index>(j)) = a.col(at[k]).head<2>();
  for (std::size_t k = 0; k < at.size(); ++k) b.centre += a.col(at[k]).head<2>();
  b.centre /= static_cast<float>(at.size());
  return b;
}

// Whether object a (world points, its bottom `ab`) rests on object b, the
// table at `table`: its bottom's centre lies within b's horizontal bounding
// box, its lowest point is not below b's, and b carries it - a lifted a
// (more than kLift above the table) has points of b below its bottom within
// kReach of one of its points (b's top, a rim, a cavity's floor); an a on
// the table's level has a point of b as low within kCentre of its bottom's
// centre (a floor of one sheet of points under it; beside b, b's nearest
// point is a's half width away).
bool rests_on(const Bottom& ab, const Eigen::Matrix3Xf& b, float table) {
  const Eigen::Vector2f lo = b.topRows<2>().rowwise().minCoeff(), hi = b.topRows<2>().rowwise().maxCoeff();
  if ((ab.centre.array() < lo.array()).any() || (ab.centre.array() > hi.array()).any()) return false;
  if (ab.lowest < b.row(2).minCoeff() - kLevel) return false;
  const bool lifted = ab.lowest - table > kLift;
  for (Eigen::Index j = 0; j < b.cols(); ++j) {
    if (b(2, j) > ab.lowest + (lifted ? 0.0f : kLevel)) continue;
    if (lifted ? ((ab.points.colwise() - b.col(j).head<2>()).colwise().squaredNorm().array() <= kReach * kReach).any()
               : (ab.centre - b.col(j).head<2>()).squaredNorm() <= kCentre * kCentre)
      return true;
  }
  return false;
}

float footprint(const Eigen::Matrix3Xf& p) {
  return (p.topRows<2>().rowwise().maxCoeff() - p.topRows<2>().rowwise().minCoeff()).prod();
}

}  // namespace

int resting_object(const Scene& scene) {
  const std::array<Eigen::Matrix3Xf, 2> p = {scene.world_points(0), scene.world_points(1)};
  const std::array<Bottom, 2> bottom = {bottom_of(p[0]), bottom_of(p[1])};
  const float table = std::min(bottom[0].lowest, bottom[1].lowest);
  const bool on[2] = {rests_on(bottom[0], p[1], table), rests_on(bottom[1], p[0], table)};
  if (on[0] != on[1]) return on[0] ? 0 : 1;
  if (!on[0]) return -1;
  // Each on the other: two bottoms level (an object on a tray's thin
  // floor, the tray's bottom under it). The higher one, or where they are
  // level the one of the smaller footprint, is the one inside.
  const float rise = bottom[1].lowest - bottom[0].lowest;
  if (std::abs(rise) > kLevel) return rise > 0 ? 1 : 0;
  return footprint(p[1]) < footprint(p[0]) ? 1 : 0;
}

int leaning_object(const Scene& scene) {
  if (resting_object(scene) != -1) return -1;
  const std::array<Eigen::Matrix3Xf, 2> p = {scene.world_points(0), scene.world_points(1)};
  const float table = std::min(p[0].row(2).minCoeff(), p[1].row(2).minCoeff());
  bool leans[2] = {false, false};
  for (int a = 0; a < 2; ++a) {
    const Eigen::Matrix3Xf& pa = p[static_cast<std::size_t>(a)];
    const Eigen::Matrix3Xf& pb = p[static_cast<std::size_t>(1 - a)];
    std::vector<Eigen::Vector2d> ground;
    for (Eigen::Index k = 0; k < pa.cols(); ++k)
      if (pa(2, k) <= table + kBottom) ground.emplace_back(pa(0, k), pa(1, k));
    if (ground.empty()) continue;
    const Eigen::Vector2d centroid = pa.topRows<2>().rowwise().mean().cast<double>();
    if (relation::signed_distance_to_hull(relation::convex_hull(ground), centroid) > -kHeldOut) continue;
    // Near the other: some of a's points within kNear of one of b's (b's
    // points thinned to at most 2,048).
    const Eigen::Index step = std::max<Eigen::Index>(1, pb.cols() / 2048);
    const Eigen::Vector3f lo = pb.rowwise().minCoeff().array() - kNear, hi = pb.rowwise().maxCoeff().array() + kNear;
    bool near = false;
    for (Eigen::Index k = 0; k < pa.cols() && !near; ++k) {
      const Eigen::Vector3f q = pa.col(k);
      if ((q.array() < lo.array()).any() || (q.array() > hi.array()).any()) continue;
      for (Eigen::Index j = 0; j < pb.cols() && !near; j += step) near = (pb.col(j) - q).squaredNorm() <= kNear * kNear;
    }
    leans[a] = near;
  }
  if (leans[0] == leans[1]) return -1;
  return leans[0] ? 0 : 1;
}

}  // namespace spatialrel::imitation
