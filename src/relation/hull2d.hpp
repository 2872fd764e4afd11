// Planar convex hulls, used for footprints (is this point over that
// object?) and support polygons (does the centre of mass lie over the
// contacts?). Implemented with CGAL (hull2d.cpp).
#pragma once

#include <vector>

#include <Eigen/Core>

namespace spatialrel::relation {

// Convex hull of 2-D points, counter-clockwise, without collinear points.
// Fewer than three distinct non-collinear points give a degenerate hull of
// 1 or 2 points.
std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> points);

// Signed distance from `p` to the boundary of a counter-clockwise convex
// polygon: positive inside, 0 on the boundary, negative outside (for
// degenerate hulls: minus the distance to the point or segment; -infinity for
// an empty hull).
double signed_distance_to_hull(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& p);

}  // namespace spatialrel::relation
