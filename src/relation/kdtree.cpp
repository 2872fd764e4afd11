// The oracle's nearest-neighbour search: a kd-tree written for it.
//
// It is used instead of PCL's pcl::KdTreeFLANN, which bench/oracle_bench
// (PCL's search in bench/baseline/, the same judge_relation otherwise)
// measures slower for the oracle's queries: FLANN enters an OpenMP region
// and allocates on every query, and it prunes by the cells its split planes
// bound, which inside a hollow shell are large and empty. The figures are in
// docs/results/oracle.md.
#include "relation/kdtree.hpp"

#include <algorithm>
#include <limits>
#include <numeric>

#include "spatialrel/error.hpp"

namespace spatialrel::relation {
namespace {

constexpr int kLeafSize = 16;
// nearest_k's limit; the oracle asks for SamplingOptions::plane_neighbours
// (at most 100) or 4.
constexpr int kMaxK = 128;

// A static kd-tree: median splits along the widest axis, leaves of up to 16
// points, and the bounding box of each node's points for pruning (tighter
// than the cells the split planes bound, which matters for queries from
// inside a hollow shell: the whole interior is one empty cell).
class KdTree final : public PointSearch {
 public:
  explicit KdTree(const Eigen::Matrix3Xf& points) : points_(points), order_(points.cols()) {
    std::iota(order_.begin(), order_.end(), 0);
    if (points_.cols() > 0) {
      nodes_.reserve(2 * points_.cols() / kLeafSize + 2);
      build(0, static_cast<int>(points_.cols()));
    }
  }

  float nearest_sq(const Eigen::Vector3f& q, float bound_sq) const override {
    if (nodes_.empty()) return std::numeric_limits<float>::infinity();
    float best = bound_sq;
    int stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& n = nodes_[stack[--top]];
      if (box_sq(n, q) >= best) continue;
      if (n.left < 0) {
        for (int i = n.begin; i < n.end; ++i) best = std::min(best, (points_.col(order_[i]) - q).squaredNorm());
        continue;
      }
      const bool left_first = q[n.axis] < n.split;  // the nearer child is pushed last
      stack[top++] = left_first ? n.right : n.left;
      stack[top++] = left_first ? n.left : n.right;
    }
    return best;
  }

  void nearest_k(const Eigen::Vector3f& q, int k, std::vector<int>* indices,
                 std::vector<float>* sq_distances) const override {
    indices->clear();
    sq_distances->clear();
    k = std::min<int>(k, static_cast<int>(points_.cols()));
    if (k <= 0) return;
    // The k best so far, kept sorted by distance (insertion: k is small).
    SPATIALREL_CHECK(k <= kMaxK, "nearest_k asks for more than 128 neighbours");
    std::pair<float, int> best[kMaxK];
    int count = 0;
    auto worst = [&] { return count < k ? std::numeric_limits<float>::infinity() : best[k - 1].first; };
    int stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& n = nodes_[stack[--top]];
      if (box_sq(n, q) >= worst()) continue;
      if (n.left < 0) {
        for (int i = n.begin; i < n.end; ++i) {
          const float d = (points_.col(order_[i]) - q).squaredNorm();
          if (d >= worst()) continue;
          int at = std::min(count, k - 1);
          while (at > 0 && best[at - 1].first > d) {
            best[at] = best[at - 1];
            --at;
          }
          best[at] = {d, order_[i]};
          count = std::min(count + 1, k);
        }
        continue;
      }
      const bool left_first = q[n.axis] < n.split;
      stack[top++] = left_first ? n.right : n.left;
      stack[top++] = left_first ? n.left : n.right;
    }
    for (int i = 0; i < count; ++i) {
      indices->push_back(best[i].second);
      sq_distances->push_back(best[i].first);
    }
  }

 private:
  struct Node {
    int begin, end;   // range in order_
    int left, right;  // children, -1 for a leaf
    int axis;
    float split;
    Eigen::Vector3f lo, hi;
  };

  static float box_sq(const Node& n, const Eigen::Vector3f& q) {
    return (n.lo - q).cwiseMax(q - n.hi).cwiseMax(0.f).squaredNorm();
  }

  int build(int begin, int end) {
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

  Eigen::Matrix3Xf points_;
  std::vector<int> order_;
  std::vector<Node> nodes_;
};

}  // namespace

std::unique_ptr<PointSearch> make_kdtree_search(const Eigen::Matrix3Xf& points) {
  return std::make_unique<KdTree>(points);
}

}  // namespace spatialrel::relation
