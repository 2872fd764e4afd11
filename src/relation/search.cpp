#include "relation/search.hpp"

#include <cmath>
#include <limits>

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "relation/hull2d.hpp"

namespace spatialrel::relation {
namespace {

pcl::PointXYZ to_pcl(const Eigen::Vector3f& q) { return pcl::PointXYZ(q.x(), q.y(), q.z()); }

class PclSearch final : public PointSearch {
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

}  // namespace

std::unique_ptr<PointSearch> make_pcl_search(const Eigen::Matrix3Xf& points) {
  return std::make_unique<PclSearch>(points);
}

Backend library_backend() { return Backend{&make_pcl_search, &convex_hull, &signed_distance_to_hull}; }

}  // namespace spatialrel::relation
