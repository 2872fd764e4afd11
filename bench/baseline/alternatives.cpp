// The alternatives the oracle_bench compares the library's choices with:
// PCL's kd-tree and a hand-written convex hull (Andrew's monotone chain),
// against the library's own kd-tree and CGAL's hull (src/relation/hull2d.cpp);
// the figures are in docs/results/oracle.md. Here only so that the
// comparison can be rerun.
#include "baseline/alternatives.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

namespace spatialrel::bench {
namespace {

pcl::PointXYZ to_pcl(const Eigen::Vector3f& q) { return pcl::PointXYZ(q.x(), q.y(), q.z()); }

class PclSearch final : public relation::PointSearch {
 public:
  explicit PclSearch(const Eigen::Matrix3Xf& points) : size_(points.cols()) {
    if (size_ == 0) return;
    auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    cloud->resize(static_cast<std::size_t>(size_));
    for (Eigen::Index i = 0; i < size_; ++i) (*cloud)[i] = to_pcl(points.col(i));
    tree_.setInputCloud(cloud);
  }

  float nearest_sq(const Eigen::Vector3f& q, float bound_sq) const override {
    if (size_ == 0) return std::numeric_limits<float>::infinity();
    pcl::Indices index;
    std::vector<float> d2;
    if (std::isfinite(bound_sq)) {
      // FLANN's radius search limited to one neighbour keeps the nearest one
      // inside the radius and prunes with it, like a bounded nearest search.
      if (tree_.radiusSearch(to_pcl(q), std::sqrt(static_cast<double>(bound_sq)), index, d2, 1) == 0) {
        return bound_sq;
      }
      return d2[0];
    }
    tree_.nearestKSearch(to_pcl(q), 1, index, d2);
    return d2[0];
  }

  void nearest_k(const Eigen::Vector3f& q, int k, std::vector<int>* indices,
                 std::vector<float>* sq_distances) const override {
    indices->clear();
    sq_distances->clear();
    if (size_ == 0 || k <= 0) return;
    tree_.nearestKSearch(to_pcl(q), k, *indices, *sq_distances);
  }

 private:
  Eigen::Index size_;
  pcl::KdTreeFLANN<pcl::PointXYZ> tree_;
};

static_assert(std::is_same_v<pcl::index_t, int>, "nearest_k hands PCL's index vector through");

double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

double distance_to_segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

}  // namespace

std::unique_ptr<relation::PointSearch> make_pcl_search(const Eigen::Matrix3Xf& points) {
  return std::make_unique<PclSearch>(points);
}

// Andrew's monotone chain.
std::vector<Eigen::Vector2d> monotone_chain_hull(std::vector<Eigen::Vector2d> points) {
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

double monotone_chain_signed_distance(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& p) {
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

}  // namespace spatialrel::bench
