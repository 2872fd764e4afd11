// Tabletop segmentation (perception.hpp, segment_tabletop) with PCL: thin the
// scan (voxel grid, statistical outlier removal), find the support plane
// (RANSAC), keep what stands on it (a height band), cluster it (Euclidean
// clusters), and split a cluster that holds two touching objects (colour,
// else LCCP over supervoxels, its segments merged into two).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <pcl/ModelCoefficients.h>
#include <pcl/filters/extract_indices.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/lccp_segmentation.h>
#include <pcl/segmentation/sac_segmentation.h>
#include <pcl/segmentation/supervoxel_clustering.h>

#include "spatialrel/error.hpp"
#include "spatialrel/perception.hpp"

namespace spatialrel {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

bool fail(std::string* why, const std::string& text) {
  if (why) *why = text;
  return false;
}

std::string cm(double metres) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", 100.0 * metres);
  return b;
}

std::string describe(const FoundCluster& c) {
  return std::to_string(c.points) + " points, " + cm(c.size.x()) + " x " + cm(c.size.y()) + " x " +
         cm(c.size.z()) + " cm";
}

Cloud::Ptr to_cloud(const Eigen::Matrix3Xf& points, const std::vector<int>* subset = nullptr) {
  Cloud::Ptr cloud(new Cloud);
  const std::size_t n = subset ? subset->size() : static_cast<std::size_t>(points.cols());
  cloud->resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Index j = subset ? (*subset)[i] : static_cast<Eigen::Index>(i);
    (*cloud)[i].getVector3fMap() = points.col(j);
  }
  cloud->width = static_cast<std::uint32_t>(n);
  cloud->height = 1;
  cloud->is_dense = true;
  return cloud;
}

FoundCluster describe_points(const Eigen::Matrix3Xf& table_points, const std::vector<int>& idx) {
  FoundCluster c;
  c.points = static_cast<int>(idx.size());
  if (idx.empty()) return c;
  Eigen::Vector3d lo = table_points.col(idx[0]).cast<double>(), hi = lo, sum = Eigen::Vector3d::Zero();
  for (int i : idx) {
    const Eigen::Vector3d p = table_points.col(i).cast<double>();
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
    sum += p;
  }
  c.size = hi - lo;
  c.centroid = sum / static_cast<double>(idx.size());
  return c;
}

// Two colour groups by 2-means in RGB, started from the two most different
// colours of a sample. Returns the separation of the group means (0-255
// scale); `side` gets 0 or 1 per point.
double colour_two_means(const Eigen::Matrix<std::uint8_t, 3, Eigen::Dynamic>& rgb,
                        const std::vector<int>& idx, std::vector<int>* side) {
  const auto colour = [&](int i) { return rgb.col(i).cast<double>().eval(); };
  Eigen::Vector3d c0 = colour(idx[0]), c1 = c0;
  double far = -1.0;
  for (std::size_t k = 0; k < idx.size(); k += std::max<std::size_t>(1, idx.size() / 500)) {
    const double d = (colour(idx[k]) - c0).squaredNorm();
    if (d > far) far = d, c1 = colour(idx[k]);
  }
  far = -1.0;
  for (std::size_t k = 0; k < idx.size(); k += std::max<std::size_t>(1, idx.size() / 500)) {
    const double d = (colour(idx[k]) - c1).squaredNorm();
    if (d > far) far = d, c0 = colour(idx[k]);
  }
  side->assign(idx.size(), 0);
  for (int iter = 0; iter < 10; ++iter) {
    Eigen::Vector3d s[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    int n[2] = {0, 0};
    for (std::size_t k = 0; k < idx.size(); ++k) {
      const Eigen::Vector3d c = colour(idx[k]);
      const int g = (c - c0).squaredNorm() <= (c - c1).squaredNorm() ? 0 : 1;
      (*side)[k] = g;
      s[g] += c;
      ++n[g];
    }
    if (n[0] == 0 || n[1] == 0) return 0.0;
    c0 = s[0] / n[0];
    c1 = s[1] / n[1];
  }
  return (c0 - c1).norm();
}

// The segments of LCCP and how they touch: per segment its points and
// centroid; per pair of adjacent segments (smaller label first) the
// supervoxel adjacencies across their boundary and the sum of the angles
// between the normals of those supervoxels.
struct Segments {
  struct Boundary {
    int edges = 0;
    double angle_sum = 0.0;
  };
  std::map<std::uint32_t, int> points;
  std::map<std::uint32_t, Eigen::Vector3f> centroid;
  std::map<std::pair<std::uint32_t, std::uint32_t>, Boundary> boundary;
};

// LCCP over supervoxels of one cluster's thinned points: convex patches
// joined across convex edges, cut at concave ones (Stein et al. 2014,
// "Object Partitioning using Local Convexity"). `labels` gets one segment
// label per point (0: in no supervoxel). Returns false (with the reason)
// when it does not find two segments.
//
// The supervoxels' normals are turned towards the origin of their cloud, so
// the cloud is shifted to put `viewpoint` (the camera) there: normals turned
// away from the camera would make every convex edge look concave.
bool lccp_segments(const Cloud::Ptr& cluster, const Eigen::Vector3f& viewpoint, const SegmentationOptions& o,
                   std::vector<std::uint32_t>* labels, Segments* segments, std::string* why) {
  Cloud::Ptr cloud(new Cloud(*cluster));
  for (auto& p : *cloud) p.getVector3fMap() -= viewpoint;
  pcl::SupervoxelClustering<pcl::PointXYZ> super(static_cast<float>(o.supervoxel_resolution),
                                                 static_cast<float>(o.supervoxel_seed));
  super.setUseSingleCameraTransform(false);
  super.setInputCloud(cloud);
  super.setColorImportance(0.0f);
  super.setSpatialImportance(1.0f);
  super.setNormalImportance(4.0f);
  std::map<std::uint32_t, pcl::Supervoxel<pcl::PointXYZ>::Ptr> supervoxels;
  super.extract(supervoxels);
  if (supervoxels.size() < 2) return fail(why, "fewer than two supervoxels");
  std::multimap<std::uint32_t, std::uint32_t> adjacency;
  super.getSupervoxelAdjacency(adjacency);
  pcl::LCCPSegmentation<pcl::PointXYZ> lccp;
  lccp.setConcavityToleranceThreshold(static_cast<float>(o.concavity_tolerance_deg));
  lccp.setSanityCheck(true);
  lccp.setSmoothnessCheck(true, static_cast<float>(o.supervoxel_resolution),
                          static_cast<float>(o.supervoxel_seed), 0.1f);
  lccp.setKFactor(1);
  lccp.setMinSegmentSize(3);
  lccp.setInputSupervoxels(supervoxels, adjacency);
  lccp.segment();
  pcl::PointCloud<pcl::PointXYZL>::Ptr labelled = super.getLabeledCloud();
  lccp.relabelCloud(*labelled);
  if (labelled->size() != cloud->size()) return fail(why, "LCCP labelled a different number of points");
  labels->resize(labelled->size());
  std::map<std::uint32_t, Eigen::Vector3f> sum;
  for (std::size_t i = 0; i < labelled->size(); ++i) {
    const std::uint32_t l = (*labelled)[i].label;
    (*labels)[i] = l;
    if (l == 0) continue;
    ++segments->points[l];
    sum.try_emplace(l, Eigen::Vector3f::Zero()).first->second += (*cluster)[i].getVector3fMap();
  }
  if (segments->points.size() < 2) return fail(why, "LCCP found one convex part");
  for (const auto& [l, s] : sum) segments->centroid[l] = s / static_cast<float>(segments->points[l]);
  std::map<std::uint32_t, std::uint32_t> segment_of;
  lccp.getSupervoxelToSegmentMap(segment_of);
  for (const auto& [a, b] : adjacency) {
    if (a >= b) continue;  // each adjacency once
    const std::uint32_t sa = segment_of[a], sb = segment_of[b];
    if (sa == sb) continue;
    const Eigen::Vector3d na = supervoxels[a]->normal_.getNormalVector3fMap().cast<double>().normalized();
    const Eigen::Vector3d nb = supervoxels[b]->normal_.getNormalVector3fMap().cast<double>().normalized();
    Segments::Boundary& e = segments->boundary[{std::min(sa, sb), std::max(sa, sb)}];
    ++e.edges;
    e.angle_sum += std::acos(std::clamp(na.dot(nb), -1.0, 1.0));
  }
  return true;
}

// LCCP's segments merged into two groups (the group, 0 or 1, of each
// label): the smallest group joins the neighbour across the smoothest
// boundary between them (the least mean angle between the normals of the
// supervoxels facing each other across it), until two groups are left; a
// group without neighbours joins the one of the nearest centroid. The
// pieces LCCP cuts out of one object (a mug's handle, the inside of a
// bowl, a tray's walls) are mostly smaller than either object, and the
// pieces of a curved object meet at gentler bends than two objects at their
// contact (docs/results/perception.md compares the other rules tried).
std::map<std::uint32_t, int> merge_to_two(const Segments& s) {
  std::map<std::uint32_t, std::uint32_t> root;
  std::map<std::uint32_t, int> size;
  std::map<std::uint32_t, Eigen::Vector3f> centre;
  for (const auto& [l, n] : s.points) root[l] = l, size[l] = n, centre[l] = s.centroid.at(l);
  const auto find = [&](std::uint32_t l) {
    while (root[l] != l) l = root[l];
    return l;
  };
  while (size.size() > 2) {
    std::uint32_t from = size.begin()->first;
    for (const auto& [l, n] : size) {
      if (n < size[from]) from = l;
    }
    // The boundaries of `from`'s group with the other groups.
    std::map<std::uint32_t, Segments::Boundary> with;
    for (const auto& [ab, e] : s.boundary) {
      const std::uint32_t a = find(ab.first), b = find(ab.second);
      if (a == b || (a != from && b != from)) continue;
      Segments::Boundary& t = with[a == from ? b : a];
      t.edges += e.edges;
      t.angle_sum += e.angle_sum;
    }
    std::uint32_t into = from;
    double best = std::numeric_limits<double>::infinity();
    for (const auto& [other, e] : with) {
      const double mean_angle = e.angle_sum / e.edges;
      if (mean_angle < best) best = mean_angle, into = other;
    }
    if (into == from) {
      for (const auto& [l, c] : centre) {
        const double d = (c - centre[from]).norm();
        if (l != from && d < best) best = d, into = l;
      }
    }
    centre[into] = (centre[into] * static_cast<float>(size[into]) + centre[from] * static_cast<float>(size[from])) /
                   static_cast<float>(size[into] + size[from]);
    size[into] += size[from];
    size.erase(from);
    centre.erase(from);
    root[from] = into;
  }
  std::map<std::uint32_t, int> group;
  const std::uint32_t first = size.begin()->first;
  for (const auto& [l, n] : s.points) group[l] = find(l) == first ? 0 : 1;
  return group;
}

// One cluster's thinned points split in two by LCCP, its segments merged
// into two groups (merge_to_two): `side` gets 0 or 1 per point, the points
// of no segment taking the side of their nearest segmented point. Returns
// false (with the reason) when LCCP does not find two segments.
bool lccp_split(const Cloud::Ptr& cluster, const Eigen::Vector3f& viewpoint, const SegmentationOptions& o,
                std::vector<int>* side, std::string* why) {
  std::vector<std::uint32_t> labels;
  Segments segments;
  if (!lccp_segments(cluster, viewpoint, o, &labels, &segments, why)) return false;
  const std::map<std::uint32_t, int> group = merge_to_two(segments);
  Cloud::Ptr core(new Cloud);
  std::vector<int> core_side;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] == 0) continue;
    core->push_back((*cluster)[i]);
    core_side.push_back(group.at(labels[i]));
  }
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(core);
  side->assign(cluster->size(), 0);
  pcl::Indices nn(1);
  std::vector<float> d2(1);
  std::size_t k = 0;
  for (std::size_t i = 0; i < cluster->size(); ++i) {
    if (labels[i] != 0) {
      (*side)[i] = core_side[k++];
    } else if (tree.nearestKSearch((*cluster)[i], 1, nn, d2) > 0) {
      (*side)[i] = core_side[static_cast<std::size_t>(nn[0])];
    }
  }
  return true;
}

// The options and the scan's layout, checked at the API boundary.
void check_input(const Scan& scan, const SegmentationOptions& o, const std::string& origin) {
  std::string why;
  if (!o.IsValid(&why)) throw OptionsError("SegmentationOptions: " + why);
  if (o.order == ObjectOrder::kLeftToRight && !scan.has_camera_pose) {
    throw OptionsError("the left-to-right order needs the camera pose (a PCD VIEWPOINT or --camera-pose)");
  }
  const Eigen::Index n = scan.size();
  if (n == 0) throw DataError(origin, "the scan has no points");
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!scan.points.col(i).allFinite()) {
      throw DataError(origin, "point " + std::to_string(i) + " has a NaN or infinite coordinate");
    }
  }
  if (!scan.pixels.empty() &&
      (scan.pixels.size() != static_cast<std::size_t>(n) || scan.width < 1 || scan.height < 1)) {
    throw DataError(origin, "the scan's layout does not match its points");
  }
}

// The voxel grid (it bounds the cost of what follows; 0: off).
Cloud::Ptr thin_out(const Eigen::Matrix3Xf& points, double voxel_size) {
  Cloud::Ptr input = to_cloud(points);
  if (!(voxel_size > 0.0)) return input;
  Cloud::Ptr thin(new Cloud);
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(input);
  const float leaf = static_cast<float>(voxel_size);
  grid.setLeafSize(leaf, leaf, leaf);
  grid.filter(*thin);
  return thin;
}

// The support plane by RANSAC (perpendicular to the given up when there is
// one), unit normal towards the camera, else along the given up, else
// along +z; `inliers` gets its thinned points.
Eigen::Vector4d support_plane(const Cloud::Ptr& thin, const Scan& scan, const SegmentationOptions& o,
                              const std::string& origin, pcl::PointIndices::Ptr* inliers) {
  pcl::SACSegmentation<pcl::PointXYZ> sac;
  sac.setOptimizeCoefficients(true);
  const bool know_up = o.up.norm() > 0.0;
  if (know_up) {
    sac.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
    sac.setAxis(o.up.normalized().cast<float>());
    sac.setEpsAngle(o.up_tolerance_deg * kDeg);
  } else {
    sac.setModelType(pcl::SACMODEL_PLANE);
  }
  sac.setMethodType(pcl::SAC_RANSAC);
  sac.setDistanceThreshold(o.plane_distance);
  sac.setMaxIterations(o.plane_iterations);
  sac.setInputCloud(thin);
  inliers->reset(new pcl::PointIndices);
  pcl::ModelCoefficients coefficients;
  sac.segment(**inliers, coefficients);
  const std::size_t found = (*inliers)->indices.size();
  const std::size_t need = static_cast<std::size_t>(std::ceil(o.min_plane_share * thin->size()));
  if (coefficients.values.size() != 4 || found < std::max<std::size_t>(need, 3)) {
    std::ostringstream s;
    s << "no support plane found: the largest plane RANSAC found holds " << found << " of " << thin->size()
      << " thinned points, fewer than the " << need << " needed (" << 100.0 * o.min_plane_share << "%)";
    if (know_up) s << " among planes within " << o.up_tolerance_deg << " degrees of the given up";
    throw DataError(origin, s.str());
  }
  Eigen::Vector4d plane(coefficients.values[0], coefficients.values[1], coefficients.values[2],
                        coefficients.values[3]);
  plane /= plane.head<3>().norm();
  double sign = plane.z() >= 0.0 ? 1.0 : -1.0;
  if (scan.has_camera_pose) {
    sign = plane.head<3>().dot(scan.world_T_camera.translation) + plane.w() >= 0.0 ? 1.0 : -1.0;
  } else if (know_up) {
    sign = plane.head<3>().dot(o.up) >= 0.0 ? 1.0 : -1.0;
  }
  return plane * sign;
}

// The table frame: z the normal, x the input's x projected onto the table
// (its y if x is nearly normal to it), origin the input origin's foot on
// the plane. Returns table_T_input.
Eigen::Isometry3d table_frame(const Eigen::Vector4d& plane) {
  const Eigen::Vector3d nz = plane.head<3>();
  Eigen::Vector3d nx = Eigen::Vector3d::UnitX() - nz.x() * nz;
  if (nx.norm() < 0.3) nx = Eigen::Vector3d::UnitY() - nz.y() * nz;
  nx.normalize();
  Eigen::Matrix3d r;
  r.col(0) = nx;
  r.col(1) = nz.cross(nx);
  r.col(2) = nz;
  const Eigen::Vector3d foot = -plane.w() * nz;
  Eigen::Isometry3d table_T_input = Eigen::Isometry3d::Identity();
  table_T_input.linear() = r.transpose();
  table_T_input.translation() = -r.transpose() * foot;
  return table_T_input;
}

// What stands on the plane, in the table frame: its inliers out, then the
// height band, then the statistical outlier removal. The filter acts here,
// where the sensor's flying pixels between an object and the table would
// bridge clusters (the table's own outliers need no filter: RANSAC ignores
// them, and on the whole cloud the filter costs about ten times as much).
Cloud::Ptr standing_on_plane(const Cloud::Ptr& thin, const pcl::PointIndices::Ptr& inliers,
                             const Eigen::Isometry3d& table_T_input, const SegmentationOptions& o) {
  Cloud::Ptr above(new Cloud);
  pcl::ExtractIndices<pcl::PointXYZ> extract;
  extract.setInputCloud(thin);
  extract.setIndices(inliers);
  extract.setNegative(true);
  Cloud::Ptr rest(new Cloud);
  extract.filter(*rest);
  const Eigen::Isometry3f t = table_T_input.cast<float>();
  for (const auto& p : *rest) {
    pcl::PointXYZ q;
    q.getVector3fMap() = t * p.getVector3fMap();
    if (q.z > o.min_height && q.z < o.max_height) above->push_back(q);
  }
  if (o.outlier_neighbours > 0 && static_cast<int>(above->size()) > o.outlier_neighbours) {
    pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
    sor.setInputCloud(above);
    sor.setMeanK(o.outlier_neighbours);
    sor.setStddevMulThresh(o.outlier_std_ratio);
    Cloud::Ptr kept(new Cloud);
    sor.filter(*kept);
    above = kept;
  }
  return above;
}

// Euclidean clusters of the points above the plane, largest first.
std::vector<pcl::PointIndices> euclidean_clusters(const Cloud::Ptr& above, const SegmentationOptions& o) {
  std::vector<pcl::PointIndices> found;
  if (!above->empty()) {
    pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
    tree->setInputCloud(above);
    pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
    ec.setClusterTolerance(o.cluster_tolerance);
    ec.setMinClusterSize(o.min_cluster_points);
    ec.setMaxClusterSize(std::numeric_limits<int>::max());
    ec.setSearchMethod(tree);
    ec.setInputCloud(above);
    ec.extract(found);
  }
  std::sort(found.begin(), found.end(),
            [](const pcl::PointIndices& a, const pcl::PointIndices& b) { return a.indices.size() > b.indices.size(); });
  return found;
}

// Every input point takes the cluster of the nearest clustered thinned
// point (within a voxel's reach), or the table within the plane's band
// (`labels`, one per input point). Returns each cluster's input points.
std::vector<std::vector<int>> cluster_members(const Eigen::Matrix3Xf& table_points, const Cloud::Ptr& above,
                                              const std::vector<pcl::PointIndices>& found,
                                              const SegmentationOptions& o, std::vector<int>* labels) {
  const Eigen::Index n = table_points.cols();
  Cloud::Ptr clustered(new Cloud);
  std::vector<int> cluster_of;
  for (std::size_t c = 0; c < found.size(); ++c) {
    for (int i : found[c].indices) {
      clustered->push_back((*above)[static_cast<std::size_t>(i)]);
      cluster_of.push_back(static_cast<int>(c));
    }
  }
  labels->assign(static_cast<std::size_t>(n), kUnknownLabel);
  std::vector<std::vector<int>> members(found.size());
  const double reach = std::max(1.5 * o.voxel_size, o.cluster_tolerance);
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  if (!clustered->empty()) tree.setInputCloud(clustered);
  pcl::Indices nn(1);
  std::vector<float> d2(1);
  for (Eigen::Index i = 0; i < n; ++i) {
    const float h = table_points(2, i);
    if (std::fabs(h) <= o.plane_distance) (*labels)[static_cast<std::size_t>(i)] = kTableLabel;
    if (clustered->empty() || h <= 0.5 * o.min_height || h >= o.max_height) continue;
    pcl::PointXYZ q;
    q.getVector3fMap() = table_points.col(i);
    if (tree.nearestKSearch(q, 1, nn, d2) > 0 && d2[0] <= reach * reach) {
      members[static_cast<std::size_t>(cluster_of[static_cast<std::size_t>(nn[0])])].push_back(static_cast<int>(i));
      (*labels)[static_cast<std::size_t>(i)] = kUnknownLabel;
    }
  }
  return members;
}

std::string listing(const std::vector<FoundCluster>& clusters) {
  std::string s;
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    s += (c ? "; " : "") + std::string("cluster ") + std::to_string(c) + ": " + describe(clusters[c]);
  }
  return s;
}

// A cluster cut by the border of the scan is not a whole object (and may
// be one of several pieces of it): checked before the count.
void check_border(const Scan& scan, const Eigen::Matrix3Xf& table_points, const std::vector<std::vector<int>>& members,
                  const std::vector<FoundCluster>& clusters, const SegmentationOptions& o, const std::string& origin) {
  const bool organised = !scan.pixels.empty();
  const Eigen::Vector2f lo = table_points.topRows<2>().rowwise().minCoeff();
  const Eigen::Vector2f hi = table_points.topRows<2>().rowwise().maxCoeff();
  for (std::size_t c = 0; c < members.size(); ++c) {
    for (int i : members[c]) {
      bool cut = false;
      std::string where;
      if (organised) {
        const int u = scan.pixels[static_cast<std::size_t>(i)] % scan.width;
        const int v = scan.pixels[static_cast<std::size_t>(i)] / scan.width;
        cut = u < o.border_pixels || v < o.border_pixels || u >= scan.width - o.border_pixels ||
              v >= scan.height - o.border_pixels;
        where = "it touches the image border at pixel (" + std::to_string(u) + ", " + std::to_string(v) + ")";
      } else {
        const Eigen::Vector2f p = table_points.col(i).head<2>();
        const float b = static_cast<float>(o.border_distance);
        cut = (p - lo).minCoeff() <= b || (hi - p).minCoeff() <= b;
        where = "it reaches the cloud's bounding box";
      }
      if (cut) {
        throw DataError(origin, "an object (" + describe(clusters[c]) + ") is cut by the scan's border: " + where +
                                    "; the scan must show both objects whole");
      }
    }
  }
}

// One cluster's input points `m` split in two: by colour when its two
// colour groups differ enough, else by LCCP on its thinned points `thin`
// (each input point follows its nearest thinned point). Returns the split's
// name ("colour", "lccp"), or an empty string with the reason in `why`.
std::string split_cluster(const Scan& scan, const Eigen::Matrix3Xf& table_points, const std::vector<int>& m,
                          const Cloud::Ptr& thin, const Eigen::Vector3f& viewpoint, const SegmentationOptions& o,
                          std::vector<int> (&parts)[2], std::string* why) {
  std::string reason;
  std::vector<int> side;
  if (scan.rgb.cols() == scan.size() && scan.size() > 0 && !m.empty()) {
    const double separation = colour_two_means(scan.rgb, m, &side);
    const long ones = std::count(side.begin(), side.end(), 1);
    const double share = std::min<double>(ones, m.size() - ones) / m.size();
    if (separation >= o.colour_separation && share >= o.min_split_share) {
      for (std::size_t k = 0; k < m.size(); ++k) parts[side[k]].push_back(m[k]);
      return "colour";
    }
    reason = "its colours differ by " + std::to_string(static_cast<int>(separation)) + " (< " +
             std::to_string(static_cast<int>(o.colour_separation)) + ") and ";
  }
  std::string lccp_why;
  if (lccp_split(thin, viewpoint, o, &side, &lccp_why)) {
    const long ones = std::count(side.begin(), side.end(), 1);
    const double share = std::min<double>(ones, side.size() - ones) / side.size();
    if (share >= o.min_split_share) {
      pcl::KdTreeFLANN<pcl::PointXYZ> tree;
      tree.setInputCloud(thin);
      pcl::Indices nn(1);
      std::vector<float> d2(1);
      for (int i : m) {
        pcl::PointXYZ q;
        q.getVector3fMap() = table_points.col(i);
        const int s = tree.nearestKSearch(q, 1, nn, d2) > 0 ? side[static_cast<std::size_t>(nn[0])] : 0;
        parts[s].push_back(i);
      }
      if (!parts[0].empty() && !parts[1].empty()) return "lccp";
    } else {
      lccp_why = "the smaller LCCP part holds " + std::to_string(static_cast<int>(100 * share)) + "% of it";
    }
  }
  *why = reason + lccp_why;
  return std::string();
}

// Whether object 1 comes first under the order `o.order`.
bool second_first(const FoundCluster (&objects)[2], std::size_t size0, std::size_t size1,
                  const Eigen::Isometry3d& table_T_input, const SegmentationResult& result,
                  const SegmentationOptions& o) {
  switch (o.order) {
    case ObjectOrder::kLargest:
      return size1 > size0;
    case ObjectOrder::kNearest: {
      const Eigen::Vector3d target = table_T_input * o.nearest_point;
      return (objects[1].centroid - target).norm() < (objects[0].centroid - target).norm();
    }
    case ObjectOrder::kLeftToRight: {
      const Eigen::Isometry3d camera_T_table = result.table_T_camera.isometry().inverse();
      const auto image_x = [&](const Eigen::Vector3d& c) {
        const Eigen::Vector3d q = camera_T_table * c;
        return q.z() > 0.0 ? q.x() / q.z() : q.x();
      };
      return image_x(objects[1].centroid) < image_x(objects[0].centroid);
    }
  }
  return false;
}

// The objects into the result: labels, descriptions, and the scene (each
// object's points about its centroid, the pose its centroid in the table frame).
void fill_objects(const Eigen::Matrix3Xf& table_points, const std::vector<int> (&parts)[2],
                  const FoundCluster (&objects)[2], const std::string& origin, SegmentationResult* result) {
  const std::string stem = origin.empty() ? std::string("scan") : std::filesystem::path(origin).stem().string();
  for (int k = 0; k < 2; ++k) {
    result->objects[k] = objects[k];
    for (int i : parts[k]) result->labels[static_cast<std::size_t>(i)] = k;
    ObjectCloud& obj = result->scene.objects[k];
    obj.name = stem + "#" + std::to_string(k);
    obj.points.resize(3, static_cast<Eigen::Index>(parts[k].size()));
    const Eigen::Vector3f c = objects[k].centroid.cast<float>();
    for (std::size_t j = 0; j < parts[k].size(); ++j) {
      obj.points.col(static_cast<Eigen::Index>(j)) = table_points.col(parts[k][j]) - c;
    }
    result->scene.poses[k] = Pose::Identity();
    result->scene.poses[k].translation = objects[k].centroid;
  }
}
}  // namespace

bool SegmentationOptions::IsValid(std::string* why) const {
  if (outlier_neighbours < 0 || outlier_neighbours > 1000) return fail(why, "outlier_neighbours must be in [0, 1000]");
  if (!(outlier_std_ratio > 0.0 && std::isfinite(outlier_std_ratio))) return fail(why, "outlier_std_ratio must be > 0");
  if (!(voxel_size >= 0.0 && voxel_size < 1.0)) return fail(why, "voxel_size must be in [0, 1) m");
  if (!(plane_distance > 0.0 && plane_distance < 1.0)) return fail(why, "plane_distance must be in (0, 1) m");
  if (plane_iterations < 1) return fail(why, "plane_iterations must be >= 1");
  if (!up.allFinite()) return fail(why, "up must be finite (zero: unknown)");
  if (!(up_tolerance_deg > 0.0 && up_tolerance_deg <= 90.0)) return fail(why, "up_tolerance_deg must be in (0, 90]");
  if (!(min_plane_share > 0.0 && min_plane_share <= 1.0)) return fail(why, "min_plane_share must be in (0, 1]");
  if (!(min_height >= 0.0 && min_height < max_height && std::isfinite(max_height))) {
    return fail(why, "the height band needs 0 <= min_height < max_height");
  }
  if (!(cluster_tolerance > 0.0 && cluster_tolerance < 1.0)) return fail(why, "cluster_tolerance must be in (0, 1) m");
  if (min_cluster_points < 1) return fail(why, "min_cluster_points must be >= 1");
  if (!nearest_point.allFinite()) return fail(why, "nearest_point must be finite");
  if (!(colour_separation >= 0.0)) return fail(why, "colour_separation must be >= 0");
  if (!(supervoxel_resolution > 0.0 && supervoxel_seed > supervoxel_resolution)) {
    return fail(why, "supervoxels need 0 < supervoxel_resolution < supervoxel_seed");
  }
  if (!(concavity_tolerance_deg >= 0.0 && concavity_tolerance_deg < 90.0)) {
    return fail(why, "concavity_tolerance_deg must be in [0, 90)");
  }
  if (!(min_split_share > 0.0 && min_split_share < 0.5)) return fail(why, "min_split_share must be in (0, 0.5)");
  if (border_pixels < 0) return fail(why, "border_pixels must be >= 0");
  if (!(border_distance >= 0.0)) return fail(why, "border_distance must be >= 0");
  return true;
}

std::string SegmentationResult::BriefReport() const {
  std::ostringstream s;
  s << "plane " << plane_points << " of " << thinned_points << " thinned points; ";
  for (int k = 0; k < 2; ++k) s << "object " << k << ": " << describe(objects[k]) << "; ";
  s << clusters.size() << (clusters.size() == 1 ? " cluster" : " clusters") << ", split " << split;
  char t[32];
  std::snprintf(t, sizeof t, " (%.2f s)", seconds);
  s << t;
  return s.str();
}

SegmentationResult segment_tabletop(const Eigen::Matrix3Xf& points, const SegmentationOptions& options,
                                    const std::string& origin) {
  Scan scan;
  scan.points = points;
  return segment_tabletop(scan, options, origin);
}

SegmentationResult segment_tabletop(const Scan& scan, const SegmentationOptions& o,
                                    const std::string& origin) {
  const auto start = std::chrono::steady_clock::now();
  check_input(scan, o, origin);
  SegmentationResult result;
  const Cloud::Ptr thin = thin_out(scan.points, o.voxel_size);
  result.thinned_points = static_cast<int>(thin->size());
  if (thin->size() < 3) throw DataError(origin, "no support plane found: fewer than 3 points after thinning");
  pcl::PointIndices::Ptr inliers;
  result.plane = support_plane(thin, scan, o, origin, &inliers);
  result.plane_points = static_cast<int>(inliers->indices.size());
  const Eigen::Isometry3d table_T_input = table_frame(result.plane);
  result.table_T_input = Pose::FromIsometry(table_T_input);
  if (scan.has_camera_pose) {
    result.has_camera_pose = true;
    result.table_T_camera = Pose::FromIsometry(table_T_input * scan.world_T_camera.isometry());
  }
  const Eigen::Matrix3Xf table_points = (table_T_input.cast<float>() * scan.points).eval();

  const Cloud::Ptr above = standing_on_plane(thin, inliers, table_T_input, o);
  const std::vector<pcl::PointIndices> found = euclidean_clusters(above, o);
  const std::vector<std::vector<int>> members = cluster_members(table_points, above, found, o, &result.labels);
  for (const auto& m : members) result.clusters.push_back(describe_points(table_points, m));
  check_border(scan, table_points, members, result.clusters, o, origin);

  // Two objects: the two clusters, or one split in two.
  std::vector<int> parts[2];
  result.split = "none";
  if (found.size() == 2) {
    parts[0] = members[0];
    parts[1] = members[1];
  } else if (found.size() == 1) {
    std::string reason = "splitting is off";
    if (o.split_contact) {
      Cloud::Ptr part(new Cloud);
      for (int i : found[0].indices) part->push_back((*above)[static_cast<std::size_t>(i)]);
      // The camera, else a point above the cluster (a view from above).
      Eigen::Vector3f viewpoint = result.clusters[0].centroid.cast<float>() + Eigen::Vector3f(0, 0, 1);
      if (scan.has_camera_pose) viewpoint = result.table_T_camera.translation.cast<float>();
      result.split = split_cluster(scan, table_points, members[0], part, viewpoint, o, parts, &reason);
    }
    if (result.split.empty() || result.split == "none") {
      throw DataError(origin, "one object above the table where two are expected (" + listing(result.clusters) +
                                  "); it could not be split: " + reason);
    }
  } else if (found.empty()) {
    throw DataError(origin, "no object above the table: " + std::to_string(above->size()) +
                                " thinned points stand on it, in no cluster of at least " +
                                std::to_string(o.min_cluster_points));
  } else {
    throw DataError(origin, std::to_string(found.size()) + " objects above the table where two are expected: " +
                                listing(result.clusters));
  }

  FoundCluster objects[2] = {describe_points(table_points, parts[0]), describe_points(table_points, parts[1])};
  if (second_first(objects, parts[0].size(), parts[1].size(), table_T_input, result, o)) {
    std::swap(parts[0], parts[1]);
    std::swap(objects[0], objects[1]);
  }
  fill_objects(table_points, parts, objects, origin, &result);
  result.scene.validate(origin);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

double object_iou(const std::vector<int>& truth, const std::vector<int>& found, double per_object[2]) {
  SPATIALREL_CHECK(truth.size() == found.size(), "one label per point in both");
  // inter[t][f]: points with truth t and found f; totals per label.
  double inter[2][2] = {{0, 0}, {0, 0}}, nt[2] = {0, 0}, nf[2] = {0, 0};
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const int t = truth[i], f = found[i];
    if (t == 0 || t == 1) ++nt[t];
    if (f == 0 || f == 1) ++nf[f];
    if ((t == 0 || t == 1) && (f == 0 || f == 1)) ++inter[t][f];
  }
  const auto iou = [&](int t, int f) {
    const double u = nt[t] + nf[f] - inter[t][f];
    return u > 0 ? inter[t][f] / u : 0.0;
  };
  const double same[2] = {iou(0, 0), iou(1, 1)}, crossed[2] = {iou(0, 1), iou(1, 0)};
  const bool keep = std::min(same[0], same[1]) >= std::min(crossed[0], crossed[1]);
  const double* best = keep ? same : crossed;
  if (per_object) per_object[0] = best[0], per_object[1] = best[1];
  return std::min(best[0], best[1]);
}

}  // namespace spatialrel
