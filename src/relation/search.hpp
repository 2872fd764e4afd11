// Nearest-neighbour queries over one cloud, and the seam through which the
// oracle gets its spatial search and planar hulls.
//
// The library's implementations are its own kd-tree (kdtree.cpp, which
// says why it is not PCL's) and CGAL's planar hull (hull2d.cpp). The oracle
// reaches them only through `Backend`, so bench/oracle_bench.cpp can time
// the same judge_relation with PCL's kd-tree and the former hand-written
// hull (bench/baseline/) in one run.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

namespace spatialrel::relation {

// Built once over a cloud (3 x N); every query is const and thread-safe.
class PointSearch {
 public:
  virtual ~PointSearch() = default;
  // Squared distance from q to its nearest point when that is below
  // bound_sq; otherwise some value >= bound_sq (pass the best distance so far
  // to prune, +infinity for none). +infinity for an empty cloud.
  virtual float nearest_sq(const Eigen::Vector3f& q, float bound_sq) const = 0;
  // The min(k, N) nearest points of q (k <= 128), nearest first: their column indices
  // and squared distances (the vectors are resized; reuse them across calls).
  virtual void nearest_k(const Eigen::Vector3f& q, int k, std::vector<int>* indices,
                         std::vector<float>* sq_distances) const = 0;
};

// The structures the oracle is built on. Each member is a plain function so
// the backend is a value without state.
struct Backend {
  std::unique_ptr<PointSearch> (*make_search)(const Eigen::Matrix3Xf& points);
  // Counter-clockwise convex hull without collinear points (see hull2d.hpp).
  std::vector<Eigen::Vector2d> (*convex_hull)(std::vector<Eigen::Vector2d> points);
  // Positive inside the hull, negative outside (see hull2d.hpp).
  double (*signed_distance_to_hull)(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& p);
};

// The kd-tree of kdtree.cpp and CGAL's hull: what judge_relation uses.
Backend library_backend();

}  // namespace spatialrel::relation
