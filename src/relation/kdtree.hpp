// The oracle's nearest-neighbour search (see kdtree.cpp for why it is not
// PCL's).
#pragma once

#include <memory>

#include <Eigen/Core>

#include "relation/search.hpp"

namespace spatialrel::relation {

// A static kd-tree over a copy of the points.
std::unique_ptr<PointSearch> make_kdtree_search(const Eigen::Matrix3Xf& points);

}  // namespace spatialrel::relation
