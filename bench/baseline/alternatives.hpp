// PCL's kd-tree and a hand-written planar hull (monotone chain), as parts of a
// relation::Backend for bench/oracle_bench.cpp.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "relation/search.hpp"

namespace spatialrel::bench {

// pcl::KdTreeFLANN over a copy of the points.
std::unique_ptr<relation::PointSearch> make_pcl_search(const Eigen::Matrix3Xf& points);

// Andrew's monotone chain and the signed distance to its polygon, with the
// contract of src/relation/hull2d.hpp.
std::vector<Eigen::Vector2d> monotone_chain_hull(std::vector<Eigen::Vector2d> points);
double monotone_chain_signed_distance(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& p);

}  // namespace spatialrel::bench
