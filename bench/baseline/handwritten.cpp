// The oracle's former hand-written search and hull (src/relation/kdtree.cpp
// and hull2d.cpp until PCL's kd-tree and CGAL's hull replaced them), kept
// here only so that bench/oracle_bench.cpp can time judge_relation with both
// in one run. The k-nearest query was added for the comparison: the oracle's
// plane fits need it.
#include "baseline/handwritten.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace spatialrel::bench {
namespace {

constexpr int kLeafSize = 16;
constexpr int kMaxK = 128;

// A static kd-tree: median splits along the widest axis, leaves of up to 16
// points, a bounding box per node for pruning.
class KdTree final : public relation::PointSearch {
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
    // The k best so far, kept sorted by distance (k <= 100: the oracle asks
    // for SamplingOptions::plane_neighbours or 4).
    k = std::min(k, kMaxK);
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

double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

double distance_to_segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

std::unique_ptr<relation::PointSearch> make_kdtree(const Eigen::Matrix3Xf& points) {
  return std::make_unique<KdTree>(points);
}

// Andrew's monotone chain.
std::vector<Eigen::Vector2d> monotone_chain(std::vector<Eigen::Vector2d> points) {
  std::sort(points.begin(), points.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  points.erase(std::unique(points.begin(), points.end()), points.end());
  if (points.size() < 3) return points;
  std::vector<Eigen::Vector2d> hull(2 * points.size());
  std::size_t k = 0;
  for (const auto& p : points) {  // lower hull
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p) <= 0) --k;
    hull[k++] = p;
  }
  for (std::size_t i = points.size() - 1, lower = k + 1; i-- > 0;) {  // upper hull
    while (k >= lower && cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1);
  return hull;
}

double signed_distance(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& p) {
  if (hull.empty()) return -std::numeric_limits<double>::infinity();
  if (hull.size() == 1) return -(hull[0] - p).norm();
  if (hull.size() == 2) return -distance_to_segment(hull[0], hull[1], p);
  bool inside = true;
  double boundary = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d& a = hull[i];
    const Eigen::Vector2d& b = hull[(i + 1) % hull.size()];
    if (cross(a, b, p) < 0) inside = false;
    boundary = std::min(boundary, distance_to_segment(a, b, p));
  }
  return inside ? boundary : -boundary;
}

}  // namespace

relation::Backend handwritten_backend() { return relation::Backend{&make_kdtree, &monotone_chain, &signed_distance}; }

}  // namespace spatialrel::bench
