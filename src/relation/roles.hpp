// Shape facts of one object read from its points (roles.cpp; the public
// entry point is role_obstacle in relation.hpp).
#pragma once

#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "spatialrel/relation.hpp"

namespace spatialrel::relation {

struct ShapeFacts {
  Eigen::Vector3f extent = Eigen::Vector3f::Zero();  // axis-aligned box (m)
  // Most of the top (60 % of the height field's interior cells) within
  // 3 mm of the highest point; top_sides: that region's box, sorted.
  bool flat_top = false;
  Eigen::Vector2d top_sides = Eigen::Vector2d::Zero();
  // The region of the top at least 1 cm below the rim: how far its lowest
  // cell lies below the rim, and the narrower and the longer side of its
  // box (0 without).
  double cavity_depth = 0, cavity_opening = 0, cavity_length = 0;
  // Where they lie (world x and y; empty without a cavity): the cavity's
  // box as above, and the floor's. The floor is the 3 mm band of heights
  // in the cavity's lower half that holds the most of its cells (the lowest
  // such band on a tie): a flat floor rather than a few low cells where a
  // gap in the mesh shows the bottom through it. Its box is not grown at
  // the sides, so it stays on the floor; floor_z is the band's highest cell.
  Eigen::AlignedBox2d cavity_box, floor_box;
  double floor_z = 0;
  // A long axis to lean along: taller than 1.25 x the narrower width, or
  // at most 0.25 x as high as wide (a plate, a tray or a book leans on its
  // rim or edge).
  bool elongated = false;
};

// Points in the world frame (z up), in the pose the object is to take its
// role in; the height field's cells and the boxes are aligned with the
// world's x and y, so for an object turned about the vertical the boxes
// are those of its turned footprint. Throws DataError for an empty cloud.
ShapeFacts measure_shape(const Eigen::Matrix3Xf& points);

// Why an object of facts `other` cannot be in `relation` to one of facts
// `base`; empty when nothing in their shapes stands in the way.
std::string role_obstacle(const ShapeFacts& base, const ShapeFacts& other, Relation relation);

}  // namespace spatialrel::relation
