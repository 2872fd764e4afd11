// CGAL's planar hull and distances behind hull2d.hpp. This is the oracle's
// only CGAL translation unit: it is compiled apart with CGAL's
// -frounding-math (src/relation/CMakeLists.txt), which must not reach the
// rest of the library.
#include "relation/hull2d.hpp"

#include <cmath>
#include <iterator>
#include <limits>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/convex_hull_2.h>
#include <CGAL/squared_distance_2.h>

namespace spatialrel::relation {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_2;
using Segment = Kernel::Segment_2;

Point to_cgal(const Eigen::Vector2d& p) { return Point(p.x(), p.y()); }

}  // namespace

std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> points) {
  std::vector<Point> in;
  in.reserve(points.size());
  for (const Eigen::Vector2d& p : points) in.push_back(to_cgal(p));
  std::vector<Point> out;
  // Exact orientation predicates: collinear and duplicate points are
  // dropped, the extreme points come out counter-clockwise.
  CGAL::convex_hull_2(in.begin(), in.end(), std::back_inserter(out));
  std::vector<Eigen::Vector2d> hull;
  hull.reserve(out.size());
  for (const Point& p : out) hull.emplace_back(p.x(), p.y());
  return hull;
}

double signed_distance_to_hull(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& p) {
  if (hull.empty()) return -std::numeric_limits<double>::infinity();
  const Point q = to_cgal(p);
  if (hull.size() == 1) return -std::sqrt(CGAL::squared_distance(q, to_cgal(hull[0])));
  if (hull.size() == 2) return -std::sqrt(CGAL::squared_distance(q, Segment(to_cgal(hull[0]), to_cgal(hull[1]))));
  // Inside a counter-clockwise convex polygon: never to the right of an
  // edge (exact orientation predicate). The edges are taken straight from
  // the vertices: no polygon is built per query.
  bool inside = true;
  double boundary_sq = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Point a = to_cgal(hull[i]), b = to_cgal(hull[(i + 1) % hull.size()]);
    if (CGAL::orientation(a, b, q) == CGAL::RIGHT_TURN) inside = false;
    boundary_sq = std::min(boundary_sq, CGAL::squared_distance(q, Segment(a, b)));
  }
  const double boundary = std::sqrt(boundary_sq);
  return inside ? boundary : -boundary;
}

}  // namespace spatialrel::relation
