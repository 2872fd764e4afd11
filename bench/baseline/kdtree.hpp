// A static 3-D kd-tree over a cloud's points for nearest-neighbour and
// radius queries (the oracle's distances between clouds).
#pragma once

#include <vector>

#include <Eigen/Core>

namespace spatialrel::relation {

class KdTree {
 public:
  // Keeps a copy of the points (3 x N).
  explicit KdTree(const Eigen::Matrix3Xf& points);

  // Squared distance to the nearest point; +infinity for an empty tree.
  // Only points nearer than sqrt(bound_sq) are considered (pass the current
  // best to prune; +infinity for none).
  float nearest_sq(const Eigen::Vector3f& q, float bound_sq) const;
  bool any_within(const Eigen::Vector3f& q, float radius) const {
    return nearest_sq(q, radius * radius) < radius * radius;
  }
  Eigen::Index size() const { return points_.cols(); }

 private:
  struct Node {
    int begin, end;    // range in order_
    int left, right;   // children, -1 for a leaf
    int axis;
    float split;
    Eigen::Vector3f lo, hi;  // bounding box of the node's points
  };
  int build(int begin, int end);
  Eigen::Matrix3Xf points_;
  std::vector<int> order_;
  std::vector<Node> nodes_;
};

}  // namespace spatialrel::relation
