// Placements that stand (docs/method.md §11, "Candidates"): how far a
// mover may overhang the base's edge or corner before its centre of mass
// leaves the base's top, and the tilt at which a lean is held by the base's
// top edge or side rather than tipping over it. Both are read from the two
// clouds as placed, not from sampling constants.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace spatialrel::imitation {

// The base's top support region: its points within `band` of its highest
// point, their horizontal convex hull (counter-clockwise).
std::vector<Eigen::Vector2d> top_support(const Eigen::Matrix3Xf& base, double band);

// The largest t >= 0 at which from + t direction lies at least `margin`
// inside the convex counter-clockwise polygon `hull` (each edge's line moved
// inward by `margin`): a ray cast into the shrunk polygon. Negative when
// `from` itself lies closer than `margin` to an edge it moves towards, minus
// infinity when it lies outside the shrunk polygon across an edge parallel to
// the ray or the polygon is degenerate (fewer than 3 vertices).
double reach_inside(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& from,
                    const Eigen::Vector2d& direction, double margin);

// The overhang of a mover over one edge or corner of a base's top. Offsets
// are of the mover's centroid (the mean of its points, its centre of mass
// for a uniform shell) along `direction` from `centre`.
struct Overhang {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();     // the top region's box centre
  Eigen::Vector2d direction = Eigen::Vector2d::UnitX();  // horizontal unit, towards the edge or corner
  // The offset at which the mover's farthest point along `direction` is level
  // with the top region's farthest: no overhang.
  double flush = 0;
  // The largest offset at which the centroid stays `margin` inside the top's
  // hull: the overhang that holds (minus infinity when the top is degenerate).
  double holds = 0;
  // The offset for `share` (0 .. 1) of the overhang that holds: flush +
  // share (holds - flush); where the centroid leaves the top before the
  // mover's edge passes the base's (holds <= flush), share of holds, so that
  // the mover stays on.
  double offset(double share) const;
  // How far the mover's farthest point reaches beyond the top's at `offset`.
  double overhang_at(double offset) const { return offset - flush; }
};

// The overhang of `mover` (world points, turned as it will be placed) over
// the edge or corner (u, v) of `base`'s top (u, v in {-1, 0, 1}, not both
// 0): towards (u, v) for an edge, towards the corner of the top region's box
// for a corner. `band`: the top region's depth; `margin`: how far inside the
// hull the centroid is kept.
Overhang edge_overhang(const Eigen::Matrix3Xf& base, const Eigen::Matrix3Xf& mover, double u, double v, double band,
                       double margin);

// The tilt (degrees) from which a lean on a base `base_height` high holds:
// a mover `length` long along its axis, its centroid `centroid_height` up
// that axis from its foot, tilted by theta meets the base's top edge
// base_height / cos(theta) along its axis (or the base's side with its top
// when that is beyond its length); the contact must lie `margin` of its
// length above its centroid, else the mover tips over the edge onto the
// base: cos(theta) <= base_height / (centroid_height + margin length).
// 0 when any tilt holds so (a base as high as that contact).
double least_lean_tilt_deg(double base_height, double length, double centroid_height, double margin);

}  // namespace spatialrel::imitation
