// Completing what one camera saw of an object (perception.hpp,
// complete_view): the camera's shadow below the seen surface, down to the
// table, carved by the free space in front of what the camera saw; and a
// solid of revolution where the seen points fit one.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Geometry>
#include <pcl/PCLPointCloud2.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/io/pcd_io.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "core/atomic_file.hpp"
#include "relation/hull2d.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/perception.hpp"

namespace spatialrel {
namespace {

constexpr double kPi = 3.14159265358979323846;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;

bool fail(std::string* why, const std::string& text) {
  if (why) *why = text;
  return false;
}

Cloud::Ptr to_cloud(const Eigen::Matrix3Xf& points) {
  Cloud::Ptr cloud(new Cloud);
  cloud->resize(static_cast<std::size_t>(points.cols()));
  for (Eigen::Index i = 0; i < points.cols(); ++i) (*cloud)[static_cast<std::size_t>(i)].getVector3fMap() = points.col(i);
  cloud->width = static_cast<std::uint32_t>(points.cols());
  cloud->height = 1;
  return cloud;
}

Eigen::Matrix3Xf from_cloud(const Cloud& cloud) {
  Eigen::Matrix3Xf out(3, static_cast<Eigen::Index>(cloud.size()));
  for (std::size_t i = 0; i < cloud.size(); ++i) out.col(static_cast<Eigen::Index>(i)) = cloud[i].getVector3fMap();
  return out;
}

// PCL's voxel grid; 0 leaves the points as they are. The grid's index is
// 32-bit, so a leaf too small for the cloud's extent is widened to fit.
Eigen::Matrix3Xf voxel_thin(const Eigen::Matrix3Xf& points, double leaf) {
  if (!(leaf > 0.0) || points.cols() < 2) return points;
  const Eigen::Vector3f extent = points.rowwise().maxCoeff() - points.rowwise().minCoeff();
  const double cells = ((extent.cast<double>() / leaf).array().floor().max(0.0) + 1.0).prod();
  if (cells > 1.0e9) leaf *= std::cbrt(cells / 1.0e9) * 1.01;
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(to_cloud(points));
  grid.setLeafSize(static_cast<float>(leaf), static_cast<float>(leaf), static_cast<float>(leaf));
  Cloud thin;
  grid.filter(thin);
  return from_cloud(thin);
}

// The median distance from up to 200 of the points to their k-th nearest
// neighbour (kd-tree).
double median_knn(const Eigen::Matrix3Xf& points, int k) {
  if (points.cols() <= k) return 0.0;
  Cloud::Ptr cloud = to_cloud(points);
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(cloud);
  std::vector<int> index(static_cast<std::size_t>(k + 1));
  std::vector<float> d2(static_cast<std::size_t>(k + 1));
  std::vector<double> d;
  const Eigen::Index step = std::max<Eigen::Index>(1, points.cols() / 200);
  for (Eigen::Index i = 0; i < points.cols(); i += step) {
    if (tree.nearestKSearch((*cloud)[static_cast<std::size_t>(i)], k + 1, index, d2) == k + 1)
      d.push_back(std::sqrt(static_cast<double>(d2[static_cast<std::size_t>(k)])));
  }
  if (d.empty()) return 0.0;
  std::nth_element(d.begin(), d.begin() + static_cast<long>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

// The observed depth image over the pixels the seen points (and the
// occluders) cover: per pixel the nearest depth seen, infinite where
// nothing was. Its raster is the camera's focal lengths over the bounding
// box of the projected points, so the image's own size does not matter.
struct DepthImage {
  DepthImage(const CameraOptions& cam, const Pose& world_T_camera)
      : fx(cam.fx), fy(cam.fy), to_camera(world_T_camera.isometry().inverse()) {}

  // Camera coordinates of a world point.
  Eigen::Vector3d camera(const Eigen::Vector3f& p) const { return to_camera * p.cast<double>(); }

  void build(const Eigen::Matrix3Xf& seen, const Eigen::Matrix3Xf& occluders, double radius_m, double pad_px) {
    double lo_u = std::numeric_limits<double>::infinity(), lo_v = lo_u, hi_u = -lo_u, hi_v = -lo_u;
    const auto bound = [&](const Eigen::Matrix3Xf& pts) {
      for (Eigen::Index j = 0; j < pts.cols(); ++j) {
        const Eigen::Vector3d q = camera(pts.col(j));
        if (!(q.z() > 0.0)) continue;
        const double u = fx * q.x() / q.z(), v = fy * q.y() / q.z();
        lo_u = std::min(lo_u, u), hi_u = std::max(hi_u, u), lo_v = std::min(lo_v, v), hi_v = std::max(hi_v, v);
      }
    };
    bound(seen);
    u0 = std::floor(lo_u - pad_px), v0 = std::floor(lo_v - pad_px);
    w = static_cast<int>(std::ceil(hi_u + pad_px) - u0) + 1;
    h = static_cast<int>(std::ceil(hi_v + pad_px) - v0) + 1;
    depth.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), std::numeric_limits<float>::infinity());
    splat(seen, radius_m);
    splat(occluders, radius_m);
  }

  // Each point a disc of `radius_m` at its depth.
  void splat(const Eigen::Matrix3Xf& pts, double radius_m) {
    for (Eigen::Index j = 0; j < pts.cols(); ++j) {
      const Eigen::Vector3d q = camera(pts.col(j));
      if (!(q.z() > 0.0)) continue;
      const double u = fx * q.x() / q.z() - u0, v = fy * q.y() / q.z() - v0;
      const double ru = std::max(0.75, radius_m * fx / q.z()), rv = std::max(0.75, radius_m * fy / q.z());
      const int a0 = std::max(0, static_cast<int>(std::ceil(u - ru))), a1 = std::min(w - 1, static_cast<int>(std::floor(u + ru)));
      const int b0 = std::max(0, static_cast<int>(std::ceil(v - rv))), b1 = std::min(h - 1, static_cast<int>(std::floor(v + rv)));
      for (int b = b0; b <= b1; ++b) {
        for (int a = a0; a <= a1; ++a) {
          const double du = (a - u) / ru, dv = (b - v) / rv;
          if (du * du + dv * dv > 1.0) continue;
          float& d = depth[static_cast<std::size_t>(b) * w + a];
          d = std::min(d, static_cast<float>(q.z()));
        }
      }
    }
  }

  // Whether a world point may belong to the object: it projects onto a
  // pixel where something was seen, and no nearer than that by `margin`.
  bool hidden(const Eigen::Vector3f& p, double margin) const {
    const Eigen::Vector3d q = camera(p);
    if (!(q.z() > 0.0)) return false;
    const int a = static_cast<int>(std::lround(fx * q.x() / q.z() - u0));
    const int b = static_cast<int>(std::lround(fy * q.y() / q.z() - v0));
    if (a < 0 || b < 0 || a >= w || b >= h) return false;
    const float d = depth[static_cast<std::size_t>(b) * w + a];
    return std::isfinite(d) && q.z() >= d - margin;
  }

  double fx, fy;
  Eigen::Isometry3d to_camera;
  double u0 = 0, v0 = 0;
  int w = 0, h = 0;
  std::vector<float> depth;
};

// What a column below a seen point stops on: the table, or the other
// object where the point lies over it (inside the horizontal convex hull of
// its seen points) - the object may have stood on it. Where it stood, the
// other's top is hidden under it, so the floor is the highest of the
// other's seen points below the column within `reach` of it.
struct SupportMap {
  SupportMap(const Eigen::Matrix3Xf& pts, double cell, double reach) : cell(cell), reach(reach) {
    for (Eigen::Index j = 0; j < pts.cols(); ++j) heights[key(pts(0, j), pts(1, j))].push_back(pts.col(j));
    hull = convex_hull(pts);
  }
  static std::vector<Eigen::Vector2d> convex_hull(const Eigen::Matrix3Xf& pts) {
    std::vector<Eigen::Vector2d> p;
    for (Eigen::Index j = 0; j < pts.cols(); ++j) p.emplace_back(pts(0, j), pts(1, j));
    std::vector<Eigen::Vector2d> h = relation::convex_hull(std::move(p));
    if (h.size() < 3) h.clear();
    return h;
  }
  bool over(float x, float y) const {
    return hull.size() >= 3 && relation::signed_distance_to_hull(hull, Eigen::Vector2d(x, y)) >= 0.0;
  }
  std::int64_t key(double x, double y) const {
    return key_of(static_cast<long long>(std::floor(x / cell)), static_cast<long long>(std::floor(y / cell)));
  }
  static std::int64_t key_of(long long i, long long j) { return (static_cast<std::int64_t>(i) << 32) ^ (j & 0xffffffffll); }
  // The floor below (x, y, z): `table` unless the point is over the other.
  float floor_below(float x, float y, float z, float table) const {
    if (!over(x, y)) return table;
    const long long i = static_cast<long long>(std::floor(x / cell)), j = static_cast<long long>(std::floor(y / cell));
    const long long r = static_cast<long long>(std::ceil(reach / cell));
    float best = table;
    for (long long a = i - r; a <= i + r; ++a) {
      for (long long b = j - r; b <= j + r; ++b) {
        const auto it = heights.find(key_of(a, b));
        if (it == heights.end()) continue;
        for (const Eigen::Vector3f& h : it->second) {
          if (h.z() < z && h.z() > best && std::hypot(h.x() - x, h.y() - y) <= reach) best = h.z();
        }
      }
    }
    return best;
  }
  double cell, reach;
  std::unordered_map<std::int64_t, std::vector<Eigen::Vector3f>> heights;
  std::vector<Eigen::Vector2d> hull;
};

// A circle x^2 + y^2 + a x + b y + c = 0 through points by least squares
// (Kasa's fit); false when degenerate.
bool fit_circle(const std::vector<Eigen::Vector2d>& xy, Eigen::Vector2d* centre, double* radius) {
  if (xy.size() < 3) return false;
  Eigen::MatrixX3d a(static_cast<Eigen::Index>(xy.size()), 3);
  Eigen::VectorXd b(static_cast<Eigen::Index>(xy.size()));
  for (std::size_t i = 0; i < xy.size(); ++i) {
    a.row(static_cast<Eigen::Index>(i)) << xy[i].x(), xy[i].y(), 1.0;
    b[static_cast<Eigen::Index>(i)] = -xy[i].squaredNorm();
  }
  const Eigen::Vector3d s = a.colPivHouseholderQr().solve(b);
  *centre = -0.5 * s.head<2>();
  const double r2 = centre->squaredNorm() - s[2];
  if (!(r2 > 0.0) || !s.allFinite()) return false;
  *radius = std::sqrt(r2);
  return true;
}

// A vertical axis the seen points turn about: one circle per horizontal slab
// (Kasa), the axis at the slabs' median centre; accepted when the slabs'
// points lie within max_revolve_residual of their radius about it (RMS,
// relative) and the points cover min_revolve_arc_deg about it.
bool revolve_axis(const Eigen::Matrix3Xf& seen, const CompletionOptions& o, Eigen::Vector2d* axis) {
  const double z_lo = seen.row(2).minCoeff(), z_hi = seen.row(2).maxCoeff();
  const int slabs = std::max(1, static_cast<int>(std::ceil((z_hi - z_lo) / o.slab_height)));
  std::vector<std::vector<Eigen::Vector2d>> by_slab(static_cast<std::size_t>(slabs));
  for (Eigen::Index j = 0; j < seen.cols(); ++j) {
    const int s = std::min(slabs - 1, static_cast<int>((seen(2, j) - z_lo) / o.slab_height));
    by_slab[static_cast<std::size_t>(s)].emplace_back(seen(0, j), seen(1, j));
  }
  std::vector<double> cx, cy;
  for (const auto& xy : by_slab) {
    Eigen::Vector2d c;
    double r = 0.0;
    if (xy.size() >= 12 && fit_circle(xy, &c, &r) && r <= o.max_revolve_radius) cx.push_back(c.x()), cy.push_back(c.y());
  }
  if (cx.empty()) return false;
  std::nth_element(cx.begin(), cx.begin() + static_cast<long>(cx.size() / 2), cx.end());
  std::nth_element(cy.begin(), cy.begin() + static_cast<long>(cy.size() / 2), cy.end());
  *axis = Eigen::Vector2d(cx[cx.size() / 2], cy[cy.size() / 2]);
  // Residuals about the common axis, per slab against the slab's mean radius.
  double sum_rel2 = 0.0;
  int counted = 0;
  std::vector<bool> arc(72, false);
  for (const auto& xy : by_slab) {
    if (xy.size() < 12) continue;
    double mean = 0.0;
    for (const auto& p : xy) mean += (p - *axis).norm();
    mean /= static_cast<double>(xy.size());
    if (!(mean > 1e-4) || mean > o.max_revolve_radius) return false;
    for (const auto& p : xy) {
      const double e = ((p - *axis).norm() - mean) / mean;
      sum_rel2 += e * e;
      ++counted;
      const double angle = std::atan2(p.y() - axis->y(), p.x() - axis->x());
      arc[static_cast<std::size_t>(std::clamp(static_cast<int>((angle + kPi) / (2 * kPi) * 72), 0, 71))] = true;
    }
  }
  if (counted == 0) return false;
  const double covered = 5.0 * static_cast<double>(std::count(arc.begin(), arc.end(), true));
  return std::sqrt(sum_rel2 / counted) <= o.max_revolve_residual && covered >= o.min_revolve_arc_deg;
}

void check_points(const Eigen::Matrix3Xf& points, const std::string& what, const std::string& origin) {
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    if (!points.col(i).allFinite())
      throw DataError(origin, what + ": point " + std::to_string(i) + " has a NaN or infinite coordinate");
  }
}

}  // namespace

const char* completion_method_name(CompletionMethod method) {
  switch (method) {
    case CompletionMethod::kNone: return "none";
    case CompletionMethod::kColumns: return "columns";
    case CompletionMethod::kRevolve: return "revolve";
  }
  return "columns";
}

CompletionMethod completion_method_from_name(const std::string& name) {
  if (name == "none") return CompletionMethod::kNone;
  if (name == "columns") return CompletionMethod::kColumns;
  if (name == "revolve") return CompletionMethod::kRevolve;
  throw OptionsError("unknown completion method '" + name + "' (none, columns or revolve)");
}

bool CompletionOptions::IsValid(std::string* why) const {
  if (!(voxel_size >= 0.0 && voxel_size <= 0.05)) return fail(why, "voxel_size must be in [0, 0.05] m");
  if (!(spacing >= 0.0 && spacing <= 0.05)) return fail(why, "spacing must be in [0, 0.05] m (0: estimated)");
  if (!(depth_margin >= 0.0 && depth_margin <= 0.1)) return fail(why, "depth_margin must be in [0, 0.1] m");
  if (!(splat_scale > 0.0 && splat_scale <= 10.0)) return fail(why, "splat_scale must be in (0, 10]");
  if (!(slab_height > 0.0 && slab_height <= 0.5)) return fail(why, "slab_height must be in (0, 0.5] m");
  if (!(max_revolve_residual > 0.0 && max_revolve_residual <= 1.0))
    return fail(why, "max_revolve_residual must be in (0, 1]");
  if (!(min_revolve_arc_deg >= 0.0 && min_revolve_arc_deg <= 360.0))
    return fail(why, "min_revolve_arc_deg must be in [0, 360]");
  if (!(max_revolve_radius > 0.0 && std::isfinite(max_revolve_radius)))
    return fail(why, "max_revolve_radius must be finite and > 0");
  return true;
}

Eigen::Matrix3Xf complete_view(const Eigen::Matrix3Xf& seen_in, const CameraOptions& camera, double table_z,
                               const CompletionOptions& o, const Eigen::Matrix3Xf& occluders,
                               const std::string& origin, CompletionReport* report) {
  std::string why;
  if (!o.IsValid(&why)) throw OptionsError("CompletionOptions: " + why);
  if (!camera.use_pose)
    throw OptionsError("the completion of a view needs the camera's pose (CameraOptions::use_pose and world_T_camera)");
  if (!camera.IsValid(&why)) throw OptionsError("CameraOptions: " + why);
  if (!std::isfinite(table_z)) throw OptionsError("the table height must be finite");
  if (seen_in.cols() == 0) throw DataError(origin, "the object has no seen points to complete");
  check_points(seen_in, "the object", origin);
  check_points(occluders, "the occluders", origin);
  const Pose& world_T_camera = camera.world_T_camera;
  if (!(world_T_camera.translation.z() > table_z)) {
    throw DataError(origin, "the camera (z = " + std::to_string(world_T_camera.translation.z()) +
                                ") is not above the table (z = " + std::to_string(table_z) + ")");
  }

  const Eigen::Matrix3Xf seen = voxel_thin(seen_in, o.voxel_size);
  double spacing = o.spacing > 0.0 ? o.spacing : median_knn(seen, 4);
  if (!(spacing > 0.0)) spacing = o.voxel_size > 0.0 ? o.voxel_size : 0.003;
  spacing = std::max(spacing, 5e-4);
  CompletionReport r;
  r.seen = static_cast<int>(seen.cols());
  r.spacing = spacing;

  std::vector<Eigen::Vector3f> added;
  if (o.method != CompletionMethod::kNone) {
    DepthImage image(camera, world_T_camera);
    const Eigen::Matrix3Xf others = voxel_thin(occluders, o.voxel_size);
    image.build(seen, others, o.splat_scale * spacing, 2.0);
    const SupportMap support(others, std::max(spacing, 0.005), 0.03);
    const float table = static_cast<float>(table_z);
    // Columns: below each seen point, one point per spacing down to the
    // table or to the other object's seen surface below it (the last one
    // on it), kept where the camera could not have seen it.
    for (Eigen::Index j = 0; j < seen.cols(); ++j) {
      const Eigen::Vector3f p = seen.col(j);
      const float floor_z = support.floor_below(p.x(), p.y(), p.z() - static_cast<float>(spacing), table);
      if (!(p.z() > floor_z)) continue;
      const int steps = static_cast<int>(std::ceil((p.z() - floor_z) / spacing));
      for (int k = 1; k <= steps; ++k) {
        const Eigen::Vector3f q(p.x(), p.y(), std::max(floor_z, p.z() - static_cast<float>(k * spacing)));
        if (image.hidden(q, o.depth_margin)) added.push_back(q);
      }
    }
    // The solid of revolution: every seen point turned about the axis in
    // steps of one spacing along its circle, kept where it is hidden.
    Eigen::Vector2d axis;
    if (o.method == CompletionMethod::kRevolve && revolve_axis(seen, o, &axis)) {
      r.revolved = true;
      r.axis = axis;
      for (Eigen::Index j = 0; j < seen.cols(); ++j) {
        const Eigen::Vector2d d(seen(0, j) - axis.x(), seen(1, j) - axis.y());
        const double radius = d.norm();
        if (radius < 0.5 * spacing) continue;
        const int turns = static_cast<int>(std::ceil(2 * kPi * radius / spacing));
        const double a0 = std::atan2(d.y(), d.x());
        for (int k = 1; k < turns; ++k) {
          const double a = a0 + 2 * kPi * k / turns;
          const Eigen::Vector3f q(static_cast<float>(axis.x() + radius * std::cos(a)),
                                  static_cast<float>(axis.y() + radius * std::sin(a)), seen(2, j));
          if (q.z() >= table && image.hidden(q, o.depth_margin)) added.push_back(q);
        }
      }
    }
  }
  r.added = static_cast<int>(added.size());
  Eigen::Matrix3Xf all(3, seen.cols() + static_cast<Eigen::Index>(added.size()));
  all.leftCols(seen.cols()) = seen;
  for (std::size_t k = 0; k < added.size(); ++k) all.col(seen.cols() + static_cast<Eigen::Index>(k)) = added[k];
  Eigen::Matrix3Xf out = added.empty() ? all : voxel_thin(all, o.voxel_size);
  r.points = static_cast<int>(out.cols());
  if (report) *report = r;
  return out;
}

Scene complete_scene_views(const Scene& scene, const CameraOptions& camera, double table_z,
                           const CompletionOptions& options, const std::string& origin,
                           std::array<CompletionReport, 2>* report) {
  scene.validate(origin);
  const Eigen::Matrix3Xf world[2] = {scene.world_points(0), scene.world_points(1)};
  Scene out = scene;
  for (int i = 0; i < 2; ++i) {
    const std::string what = origin.empty() ? std::string() : origin;
    CompletionReport r;
    Eigen::Matrix3Xf done;
    try {
      done = complete_view(world[i], camera, table_z, options, world[1 - i], what, &r);
    } catch (const DataError& e) {
      throw DataError(e.path(), "object " + std::to_string(i) + ": " + e.problem());
    }
    // Back into the object's own frame, so that its pose is the scene's.
    const Eigen::Isometry3f to_object = scene.poses[static_cast<std::size_t>(i)].isometry().inverse().cast<float>();
    out.objects[static_cast<std::size_t>(i)].points = to_object * done;
    if (report) (*report)[static_cast<std::size_t>(i)] = r;
  }
  return out;
}

CompletionError completion_error(const Eigen::Matrix3Xf& completed, const Eigen::Matrix3Xf& truth) {
  if (completed.cols() == 0 || truth.cols() == 0) throw DataError("completion_error needs points in both clouds");
  CompletionError e;
  e.bottom_gap = static_cast<double>(completed.row(2).minCoeff() - truth.row(2).minCoeff());
  const auto mean_nearest = [](const Eigen::Matrix3Xf& from, const Eigen::Matrix3Xf& to) {
    Cloud::Ptr cloud = to_cloud(to);
    pcl::KdTreeFLANN<pcl::PointXYZ> tree;
    tree.setInputCloud(cloud);
    std::vector<int> index(1);
    std::vector<float> d2(1);
    double sum = 0.0;
    for (Eigen::Index j = 0; j < from.cols(); ++j) {
      pcl::PointXYZ p;
      p.getVector3fMap() = from.col(j);
      if (tree.nearestKSearch(p, 1, index, d2) == 1) sum += std::sqrt(static_cast<double>(d2[0]));
    }
    return sum / static_cast<double>(from.cols());
  };
  e.true_to_completed = mean_nearest(truth, completed);
  e.completed_to_true = mean_nearest(completed, truth);
  return e;
}

Scene thin_scene(const Scene& scene, double voxel_size) {
  if (!(voxel_size > 0.0) || !std::isfinite(voxel_size)) throw OptionsError("thin_scene: the voxel size must be > 0");
  Scene out = scene;
  for (ObjectCloud& o : out.objects) {
    if (o.points.cols() < 2) continue;
    Eigen::Matrix3Xf thin = voxel_thin(o.points, voxel_size);
    if (thin.cols() > 0) o.points = std::move(thin);
  }
  return out;
}

void save_viewed_scene(const std::string& path, const Scene& scene, const Pose& world_T_camera, bool ascii) {
  scene.validate(path);
  const Eigen::Matrix3Xf world[2] = {scene.world_points(0), scene.world_points(1)};
  pcl::PCLPointCloud2 cloud;
  const char* names[4] = {"x", "y", "z", "label"};
  for (int k = 0; k < 4; ++k) {
    pcl::PCLPointField f;
    f.name = names[k];
    f.offset = static_cast<std::uint32_t>(4 * k);
    f.datatype = k < 3 ? pcl::PCLPointField::FLOAT32 : pcl::PCLPointField::UINT32;
    f.count = 1;
    cloud.fields.push_back(f);
  }
  const std::size_t n = static_cast<std::size_t>(world[0].cols() + world[1].cols());
  cloud.width = static_cast<std::uint32_t>(n);
  cloud.height = 1;
  cloud.point_step = 16;
  cloud.row_step = cloud.point_step * cloud.width;
  cloud.is_bigendian = false;
  cloud.is_dense = true;
  cloud.data.resize(n * cloud.point_step);
  std::size_t at = 0;
  for (std::uint32_t label = 0; label < 2; ++label) {
    for (Eigen::Index j = 0; j < world[label].cols(); ++j, ++at) {
      std::memcpy(cloud.data.data() + at * 16, world[label].col(j).data(), 12);
      std::memcpy(cloud.data.data() + at * 16 + 12, &label, 4);
    }
  }
  Eigen::Vector4f origin = Eigen::Vector4f::Zero();
  origin.head<3>() = world_T_camera.translation.cast<float>();
  const Eigen::Quaternionf orientation = world_T_camera.quaternion().cast<float>();
  core::AtomicFile file(path);
  int rc = -1;
  try {
    pcl::PCDWriter writer;
    rc = ascii ? writer.writeASCII(file.temp_path(), cloud, origin, orientation, 9)
               : writer.writeBinary(file.temp_path(), cloud, origin, orientation);
  } catch (const std::exception& e) {
    throw IoError(path, std::string("cannot write the PCD file: ") + e.what());
  }
  if (rc < 0) throw IoError(path, "cannot write the PCD file (disk full or no permission?)");
  file.commit();
}

bool read_scene_viewpoint(const std::string& path, Pose* world_T_camera) {
  pcl::PCLPointCloud2 cloud;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0, type = 0;
  unsigned int offset = 0;
  pcl::PCDReader reader;
  if (reader.readHeader(path, cloud, origin, orientation, version, type, offset) < 0)
    throw FormatError(path, "PCL could not read the PCD header");
  const Eigen::Quaterniond q = orientation.cast<double>();
  if (!origin.allFinite() || !q.coeffs().allFinite() || !(q.norm() > 0.0))
    throw FormatError(path, "the VIEWPOINT is not a finite pose with a non-zero quaternion");
  const bool identity = origin.head<3>().isZero(0.0) && std::fabs(std::fabs(q.w()) - q.norm()) < 1e-12;
  if (identity) return false;
  if (world_T_camera) *world_T_camera = Pose::FromQuaternion(q, origin.head<3>().cast<double>());
  return true;
}

}  // namespace spatialrel
