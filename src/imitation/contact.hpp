// Geometry of the imitator that is not the metric: the contact stage that
// sets objects onto their support and slides an object into side contact
// (the gauge of the result is gauge.hpp).
#pragma once

#include <array>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "spatialrel/scene.hpp"

namespace spatialrel::imitation {

// Lowers the objects of `scene` straight down (translations in z only): the
// object whose lowest point is lower first, onto the table (z = table_z);
// then the other onto the table or onto the first object, whichever it meets
// first. The first object is seen as a height field: in each cell of a
// horizontal grid (side `cell`) the highest of its points; an empty cell next
// to occupied ones takes their highest, so that sampling gaps do not let
// points fall through. Points of the
// moving object that lie below the height field
// are beside or under the other object (a side contact, a handle), not over
// it, and do not rest on it. `fixed_object` (0, 1 or -1 for none) does not
// move; it is the first.
void rest_on_supports(Scene* scene, double table_z, double cell, int fixed_object = -1);

// How far `mover` can slide along the horizontal unit direction `direction`
// (from `still` towards `mover` is +direction; the mover approaches along
// -direction) before it touches `still`: per column of a grid (side `cell`)
// in the plane normal to the direction, the gap between the mover's nearest
// and the still object's farthest point; infinite when no column holds both.
double gap_along(const Eigen::Matrix3Xf& still, const Eigen::Matrix3Xf& mover, const Eigen::Vector3d& direction,
                 double cell);

// How far `mover` can slide along the horizontal unit direction `direction`
// before it touches a part of `still` ahead of it (a container's far wall
// for an object inside it): per column of the same grid, the gap between
// the mover's farthest point along the direction and the nearest point of
// `still` beyond it; infinite when nothing lies ahead. Points of `still`
// below `ignore_below_z` do not count (the floor under an object that
// slides along it).
double gap_ahead(const Eigen::Matrix3Xf& still, const Eigen::Matrix3Xf& mover, const Eigen::Vector3d& direction,
                 double cell, double ignore_below_z = -std::numeric_limits<double>::infinity());

// Turns object i about its own origin by `rotation` (a world-frame rotation,
// applied after its current one).
void rotate_object(Scene* scene, int i, const Eigen::Quaterniond& rotation);

}  // namespace spatialrel::imitation
