#include "relation/kdtree.hpp"

#include <algorithm>
#include <limits>
#include <numeric>

namespace spatialrel::relation {
namespace {
constexpr int kLeafSize = 16;
}

KdTree::KdTree(const Eigen::Matrix3Xf& points) : points_(points), order_(points.cols()) {
  std::iota(order_.begin(), order_.end(), 0);
  if (points_.cols() > 0) {
    nodes_.reserve(2 * points_.cols() / kLeafSize + 2);
    build(0, static_cast<int>(points_.cols()));
  }
}

int KdTree::build(int begin, int end) {
  const int id = static_cast<int>(nodes_.size());
  nodes_.push_back(Node{begin, end, -1, -1, 0, 0.f, Eigen::Vector3f::Zero(), Eigen::Vector3f::Zero()});
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity()), hi = -lo;
  for (int i = begin; i < end; ++i) {
    lo = lo.cwiseMin(points_.col(order_[i]));
    hi = hi.cwiseMax(points_.col(order_[i]));
  }
  nodes_[id].lo = lo;
  nodes_[id].hi = hi;
  if (end - begin <= kLeafSize) return id;
  // Split the widest axis at the median.
  int axis = 0;
  (hi - lo).maxCoeff(&axis);
  const int mid = (begin + end) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                   [&](int a, int b) { return points_(axis, a) < points_(axis, b); });
  nodes_[id].axis = axis;
  nodes_[id].split = points_(axis, order_[mid]);
  const int left = build(begin, mid);
  const int right = build(mid, end);
  nodes_[id].left = left;
  nodes_[id].right = right;
  return id;
}

float KdTree::nearest_sq(const Eigen::Vector3f& q, float bound_sq) const {
  float best = bound_sq;
  if (nodes_.empty()) return std::numeric_limits<float>::infinity();
  // Depth-first with a small explicit stack; a node is skipped when its box
  // is farther than the best distance so far.
  int stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[stack[--top]];
    const float box_sq = (n.lo - q).cwiseMax(q - n.hi).cwiseMax(0.f).squaredNorm();
    if (box_sq >= best) continue;
    if (n.left < 0) {
      for (int i = n.begin; i < n.end; ++i) best = std::min(best, (points_.col(order_[i]) - q).squaredNorm());
      continue;
    }
    // Visit the nearer child first (pushed last).
    const bool left_first = q[n.axis] < n.split;
    stack[top++] = left_first ? n.right : n.left;
    stack[top++] = left_first ? n.left : n.right;
  }
  return best;
}

}  // namespace spatialrel::relation
