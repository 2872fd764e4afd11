#include "imitation/overhang.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "relation/hull2d.hpp"

namespace spatialrel::imitation {

std::vector<Eigen::Vector2d> top_support(const Eigen::Matrix3Xf& base, double band) {
  if (base.cols() == 0) return {};
  const double top = base.row(2).maxCoeff();
  std::vector<Eigen::Vector2d> points;
  for (Eigen::Index i = 0; i < base.cols(); ++i)
    if (base(2, i) >= top - band) points.emplace_back(base(0, i), base(1, i));
  return relation::convex_hull(std::move(points));
}

double reach_inside(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& from,
                    const Eigen::Vector2d& direction, double margin) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (hull.size() < 3) return -kInf;
  // Each edge a -> b of a counter-clockwise polygon bounds the half-plane
  // n . p <= n . a, n = (e_y, -e_x) / |e| its outward normal; shrunk, n . p
  // <= n . a - margin. Along the ray p = from + t direction each bound is
  // t <= (n . a - margin - n . from) / (n . direction) where n . direction
  // > 0, t >= the same where it is < 0.
  double hi = kInf, lo = -kInf;
  for (std::size_t k = 0; k < hull.size(); ++k) {
    const Eigen::Vector2d& a = hull[k];
    const Eigen::Vector2d e = hull[(k + 1) % hull.size()] - a;
    if (e.norm() == 0) continue;
    const Eigen::Vector2d n = Eigen::Vector2d(e.y(), -e.x()) / e.norm();
    const double room = n.dot(a) - margin - n.dot(from), along = n.dot(direction);
    if (std::abs(along) < 1e-12) {
      if (room < 0) return -kInf;
    } else if (along > 0) {
      hi = std::min(hi, room / along);
    } else {
      lo = std::max(lo, room / along);
    }
  }
  if (lo > hi) return -kInf;
  return hi;
}

double Overhang::offset(double share) const {
  if (!std::isfinite(holds)) return 0.0;
  if (holds > flush) return flush + share * (holds - flush);
  return share * std::max(holds, 0.0);
}

Overhang edge_overhang(const Eigen::Matrix3Xf& base, const Eigen::Matrix3Xf& mover, double u, double v, double band,
                       double margin) {
  Overhang o;
  const std::vector<Eigen::Vector2d> hull = top_support(base, band);
  if (hull.empty() || mover.cols() == 0) {
    o.holds = -std::numeric_limits<double>::infinity();
    return o;
  }
  Eigen::Vector2d lo = hull.front(), hi = hull.front();
  for (const Eigen::Vector2d& p : hull) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  o.centre = (lo + hi) / 2;
  const Eigen::Vector2d half = (hi - lo) / 2;
  // An edge: straight towards it; a corner: towards the corner of the top's
  // box, so that a rectangle's corner is reached whatever its aspect.
  Eigen::Vector2d d(u * (u != 0 && v != 0 ? half.x() : 1.0), v * (u != 0 && v != 0 ? half.y() : 1.0));
  if (d.norm() == 0) d = Eigen::Vector2d(u, v);
  o.direction = d.normalized();
  double top_front = -std::numeric_limits<double>::infinity();
  for (const Eigen::Vector2d& p : hull) top_front = std::max(top_front, o.direction.dot(p - o.centre));
  const Eigen::Vector2d centroid = mover.topRows<2>().rowwise().mean().cast<double>();
  const double mover_front =
      (o.direction.transpose().cast<float>() * mover.topRows<2>()).maxCoeff() - o.direction.dot(centroid);
  o.flush = top_front - mover_front;
  o.holds = reach_inside(hull, o.centre, o.direction, margin);
  return o;
}

double least_lean_tilt_deg(double base_height, double length, double centroid_height, double margin) {
  const double contact = centroid_height + margin * length;
  if (contact <= 0 || base_height >= contact) return 0.0;
  return std::acos(std::max(0.0, base_height / contact)) * 180 / M_PI;
}

}  // namespace spatialrel::imitation
