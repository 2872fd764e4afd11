// The simulated depth camera (perception.hpp, render_view): a z-buffer of
// splatted surface samples and an analytic table plane, then the sensor's
// error model (DepthNoise).
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "core/random.hpp"
#include "spatialrel/dataset.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/perception.hpp"

namespace spatialrel {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
// Nothing nearer than this to the camera is imaged.
constexpr double kNearPlane = 0.05;

bool fail(std::string* why, const std::string& text) {
  if (why) *why = text;
  return false;
}

bool finite_range(double lo, double hi) { return std::isfinite(lo) && std::isfinite(hi) && lo <= hi; }


// RGB of a hue (degrees) at fixed saturation and value.
Eigen::Vector3d hue_rgb(double hue_deg, double s, double v) {
  const double h = std::fmod(std::fmod(hue_deg, 360.0) + 360.0, 360.0) / 60.0;
  const double c = v * s, x = c * (1.0 - std::fabs(std::fmod(h, 2.0) - 1.0)), m = v - c;
  Eigen::Vector3d rgb;
  switch (static_cast<int>(h)) {
    case 0: rgb << c, x, 0; break;
    case 1: rgb << x, c, 0; break;
    case 2: rgb << 0, c, x; break;
    case 3: rgb << 0, x, c; break;
    case 4: rgb << x, 0, c; break;
    default: rgb << c, 0, x; break;
  }
  return 255.0 * (rgb.array() + m).matrix();
}

// The box around both objects (world frame), its centre and largest side.
struct SceneBox {
  Eigen::Vector3d lo, hi, centre;
  double extent = 0.0;
};

SceneBox scene_box(const Eigen::Matrix3Xf (&world)[2]) {
  SceneBox b;
  b.lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  b.hi = -b.lo;
  for (const auto& p : world) {
    b.lo = b.lo.cwiseMin(p.rowwise().minCoeff().cast<double>());
    b.hi = b.hi.cwiseMax(p.rowwise().maxCoeff().cast<double>());
  }
  b.centre = 0.5 * (b.lo + b.hi);
  b.extent = (b.hi - b.lo).maxCoeff();
  return b;
}

// The pose: the given one, else looking at the centre from a point drawn on
// a sphere's cap (camera z along the view, x level with the table).
Pose camera_pose(const CameraOptions& cam, const Eigen::Vector3d& centre, std::uint64_t seed) {
  if (cam.use_pose) return cam.world_T_camera;
  core::Random pose_rng(core::mix_seed(seed, 0));
  const auto draw = [&](double a, double b) { return a + (b - a) * pose_rng.uniform(); };
  const double d = draw(cam.min_distance, cam.max_distance);
  const double e = draw(cam.min_elevation_deg, cam.max_elevation_deg) * kDeg;
  const double a = draw(cam.min_azimuth_deg, cam.max_azimuth_deg) * kDeg;
  const Eigen::Vector3d eye =
      centre + d * Eigen::Vector3d(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
  const Eigen::Vector3d z = (centre - eye).normalized();
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  if (x.norm() < 1e-9) x = Eigen::Vector3d::UnitX();  // looking straight down
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = y;
  r.col(2) = z;
  return Pose::FromQuaternion(Eigen::Quaterniond(r), eye);
}

// The depth image before the sensor's errors: per pixel the nearest depth
// (camera z, infinite where nothing is seen) and what it belongs to.
struct ZBuffer {
  explicit ZBuffer(const CameraOptions& c)
      : cam(c), w(c.width), h(c.height),
        depth(static_cast<std::size_t>(c.width) * static_cast<std::size_t>(c.height),
              std::numeric_limits<float>::infinity()),
        label(depth.size(), static_cast<signed char>(kUnknownLabel)) {}
  std::size_t index(int u, int v) const { return static_cast<std::size_t>(v) * w + u; }
  // The ray through pixel (u, v) in the camera frame, of unit camera-z.
  Eigen::Vector3d ray(double u, double v) const {
    return Eigen::Vector3d((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0);
  }
  bool valid(int u, int v) const { return u >= 0 && v >= 0 && u < w && v < h && std::isfinite(depth[index(u, v)]); }
  double at(int u, int v) const { return static_cast<double>(depth[index(u, v)]); }
  Eigen::Vector3d point(int u, int v) const { return Eigen::Vector3d(ray(u, v) * at(u, v)); }

  const CameraOptions& cam;
  int w, h;
  std::vector<float> depth;
  std::vector<signed char> label;
};

// The table: each pixel's ray meets the plane z = box.lo.z at depth t (the
// ray has unit camera-z, so its parameter is the depth).
void draw_table(const Eigen::Isometry3d& to_world, const SceneBox& box, ZBuffer* zb) {
  const CameraOptions& cam = zb->cam;
  const Eigen::Matrix3d r_wc = to_world.linear();
  const Eigen::Vector3d eye = to_world.translation();
  const double half = 0.5 * cam.table_scale * std::max(box.extent, 1e-3);
  for (int v = 0; v < zb->h; ++v) {
    for (int u = 0; u < zb->w; ++u) {
      const Eigen::Vector3d dir = r_wc * zb->ray(u, v);
      if (std::fabs(dir.z()) < 1e-12) continue;
      const double t = (box.lo.z() - eye.z()) / dir.z();
      if (!(t > kNearPlane)) continue;
      const Eigen::Vector3d p = eye + t * dir;
      if (std::fabs(p.x() - box.centre.x()) > half || std::fabs(p.y() - box.centre.y()) > half) continue;
      const std::size_t i = zb->index(u, v);
      zb->depth[i] = static_cast<float>(t);
      zb->label[i] = static_cast<signed char>(kTableLabel);
    }
  }
}

// Object k: every sample a disc facing the camera, of the radius that
// closes the gaps between neighbouring samples at its depth. For samples
// spread uniformly at random with density rho, the distance to the 6th
// nearest neighbour is about sqrt(6 / (pi rho)), and discs of that radius
// leave a share exp(-rho pi r^2) = e^-6 (0.25 %) of the surface uncovered.
void splat_object(const Eigen::Matrix3Xf& world, int k, const Eigen::Isometry3d& to_camera, ZBuffer* zb) {
  const CameraOptions& cam = zb->cam;
  const int w = zb->w, h = zb->h;
  double spacing = cam.point_spacing;
  if (spacing <= 0.0) spacing = estimate_point_spacing(world);
  const Eigen::Matrix3Xd q = to_camera * world.cast<double>();
  for (Eigen::Index j = 0; j < q.cols(); ++j) {
    const double z = q(2, j);
    if (!(z > kNearPlane)) continue;
    const double u = cam.fx * q(0, j) / z + cam.cx, v = cam.fy * q(1, j) / z + cam.cy;
    const double ru = std::max(0.5, cam.splat_scale * spacing * cam.fx / z);
    const double rv = std::max(0.5, cam.splat_scale * spacing * cam.fy / z);
    const int u0 = std::max(0, static_cast<int>(std::ceil(u - ru)));
    const int u1 = std::min(w - 1, static_cast<int>(std::floor(u + ru)));
    const int v0 = std::max(0, static_cast<int>(std::ceil(v - rv)));
    const int v1 = std::min(h - 1, static_cast<int>(std::floor(v + rv)));
    for (int pv = v0; pv <= v1; ++pv) {
      for (int pu = u0; pu <= u1; ++pu) {
        const double du = (pu - u) / ru, dv = (pv - v) / rv;
        if (du * du + dv * dv > 1.0) continue;
        const std::size_t i = zb->index(pu, pv);
        if (z < zb->depth[i]) {
          zb->depth[i] = static_cast<float>(z);
          zb->label[i] = static_cast<signed char>(k);
        }
      }
    }
  }
}

// Colours: two hues at least 90 degrees apart, a grey table (index 2).
std::array<Eigen::Vector3d, 3> scene_colours(std::uint64_t seed) {
  core::Random colour_rng(core::mix_seed(seed, 2));
  const double h0 = 360.0 * colour_rng.uniform();
  const double h1 = h0 + 90.0 + 180.0 * colour_rng.uniform();
  return {hue_rgb(h0, 0.75, 0.85), hue_rgb(h1, 0.75, 0.85), Eigen::Vector3d(150, 145, 140)};
}

// A discontinuity at (u, v): an empty 4-neighbour or one across a depth jump.
bool on_edge(const ZBuffer& zb, int u, int v, double edge_jump) {
  const double z0 = zb.at(u, v);
  const int nu[4] = {u - 1, u + 1, u, u};
  const int nv[4] = {v, v, v - 1, v + 1};
  for (int m = 0; m < 4; ++m) {
    const bool inside = nu[m] >= 0 && nv[m] >= 0 && nu[m] < zb.w && nv[m] < zb.h;
    if (!inside) continue;
    if (!zb.valid(nu[m], nv[m]) || std::fabs(zb.at(nu[m], nv[m]) - z0) > edge_jump) return true;
  }
  return false;
}

// The cosine of the angle between the ray through (u, v) and the surface
// normal, the normal from central (else one-sided) differences with the
// neighbours on the same surface; 1 where there are too few of them.
double cos_incidence(const ZBuffer& zb, int u, int v, double edge_jump) {
  const double z0 = zb.at(u, v);
  const auto side = [&](int du, int dv, Eigen::Vector3d* d) {
    const int a = u + du, b = v + dv, c = u - du, e = v - dv;
    const bool fa = zb.valid(a, b) && std::fabs(zb.at(a, b) - z0) <= edge_jump;
    const bool fc = zb.valid(c, e) && std::fabs(zb.at(c, e) - z0) <= edge_jump;
    if (fa && fc) *d = zb.point(a, b) - zb.point(c, e);
    else if (fa) *d = zb.point(a, b) - zb.point(u, v);
    else if (fc) *d = zb.point(u, v) - zb.point(c, e);
    else return false;
    return true;
  };
  Eigen::Vector3d du, dv;
  double cos_theta = 1.0;
  if (side(1, 0, &du) && side(0, 1, &dv)) {
    const Eigen::Vector3d n = du.cross(dv);
    const Eigen::Vector3d ray = zb.ray(u, v);
    if (n.norm() > 0.0) cos_theta = std::fabs(n.dot(ray)) / (n.norm() * ray.norm());
  }
  return cos_theta;
}

// The measured points, in raster order, before they become a Scan.
struct Measured {
  std::vector<Eigen::Vector3f> points;
  std::vector<int> labels, pixels;
  std::vector<Eigen::Vector3d> rgb;
};

// The error model (DepthNoise), pixel by pixel in raster order (one stream
// of draws, so the same seed gives the same scan): edge pixels take the
// depth of a neighbour drawn within lateral_sigma_px, grazing surfaces drop
// out, the depth gets axial noise and the disparity's quantisation.
Measured measure_depth(const ZBuffer& zb, const Eigen::Isometry3d& to_world,
                       const std::array<Eigen::Vector3d, 3>& colours, std::uint64_t seed) {
  const CameraOptions& cam = zb.cam;
  const DepthNoise& nz = cam.noise;
  core::Random rng(core::mix_seed(seed, 1));
  const double cos_start = std::cos(nz.grazing_start_deg * kDeg);
  const double cos_end = std::cos(nz.grazing_end_deg * kDeg);
  Measured out;
  out.points.reserve(zb.depth.size());
  for (int v = 0; v < zb.h; ++v) {
    for (int u = 0; u < zb.w; ++u) {
      if (!zb.valid(u, v)) continue;
      const bool edge = on_edge(zb, u, v, nz.edge_jump);
      const double cos_theta = cos_incidence(zb, u, v, nz.edge_jump);
      int su = u, sv = v;
      if (edge && nz.lateral_sigma_px > 0.0) {
        su = u + static_cast<int>(std::lround(nz.lateral_sigma_px * rng.gaussian()));
        sv = v + static_cast<int>(std::lround(nz.lateral_sigma_px * rng.gaussian()));
        if (!zb.valid(su, sv)) continue;  // the pixel fell off the surface
      }
      if (cos_theta < cos_start) {
        const double p = cos_start > cos_end ? (cos_start - cos_theta) / (cos_start - cos_end) : 1.0;
        if (rng.uniform() < p) continue;
      }
      double z = zb.at(su, sv);
      const int lab = zb.label[zb.index(su, sv)];
      z += (nz.axial_a + nz.axial_b * z * z) * rng.gaussian();
      if (nz.quantisation > 0.0) {
        const double steps = std::round(1.0 / (z * nz.quantisation));
        if (steps < 1.0) continue;
        z = 1.0 / (steps * nz.quantisation);
      }
      if (!(z > kNearPlane)) continue;
      const Eigen::Vector3d p = to_world * (zb.ray(u, v) * z);
      out.points.push_back(p.cast<float>());
      out.labels.push_back(lab);
      out.pixels.push_back(v * zb.w + u);
      if (cam.colour) {
        Eigen::Vector3d c = colours[static_cast<std::size_t>(lab == kTableLabel ? 2 : lab)];
        for (int m = 0; m < 3; ++m) c[m] += cam.rgb_noise * rng.gaussian();
        out.rgb.push_back(c);
      }
    }
  }
  return out;
}

// The measured points as a Scan of the camera's layout and pose.
Scan to_scan(Measured&& m, const ZBuffer& zb, const Pose& world_T_camera) {
  Scan scan;
  scan.points.resize(3, static_cast<Eigen::Index>(m.points.size()));
  for (std::size_t i = 0; i < m.points.size(); ++i) scan.points.col(static_cast<Eigen::Index>(i)) = m.points[i];
  scan.labels = std::move(m.labels);
  scan.pixels = std::move(m.pixels);
  scan.width = zb.w;
  scan.height = zb.h;
  scan.has_camera_pose = true;
  scan.world_T_camera = world_T_camera;
  if (zb.cam.colour) {
    scan.rgb.resize(3, static_cast<Eigen::Index>(m.rgb.size()));
    for (std::size_t i = 0; i < m.rgb.size(); ++i) {
      for (int c = 0; c < 3; ++c) {
        scan.rgb(c, static_cast<Eigen::Index>(i)) =
            static_cast<std::uint8_t>(std::clamp(std::lround(m.rgb[i][c]), 0L, 255L));
      }
    }
  }
  return scan;
}


}  // namespace

DepthNoise DepthNoise::None() {
  DepthNoise n;
  n.axial_a = n.axial_b = 0.0;
  n.lateral_sigma_px = 0.0;
  n.grazing_start_deg = n.grazing_end_deg = 90.0;
  n.quantisation = 0.0;
  return n;
}

bool DepthNoise::IsValid(std::string* why) const {
  if (!(axial_a >= 0.0 && std::isfinite(axial_a)) || !(axial_b >= 0.0 && std::isfinite(axial_b))) {
    return fail(why, "axial noise coefficients must be finite and >= 0");
  }
  if (!(lateral_sigma_px >= 0.0 && lateral_sigma_px <= 10.0)) {
    return fail(why, "lateral_sigma_px must be in [0, 10]");
  }
  if (!(edge_jump > 0.0 && std::isfinite(edge_jump))) return fail(why, "edge_jump must be > 0");
  if (!(grazing_start_deg >= 0.0 && grazing_start_deg <= grazing_end_deg && grazing_end_deg <= 90.0)) {
    return fail(why, "grazing angles need 0 <= grazing_start_deg <= grazing_end_deg <= 90");
  }
  if (!(quantisation >= 0.0 && quantisation < 1.0)) return fail(why, "quantisation must be in [0, 1) 1/m");
  return true;
}

bool CameraOptions::IsValid(std::string* why) const {
  if (width < 2 || height < 2 || width > 8192 || height > 8192) {
    return fail(why, "the image must be 2 to 8192 pixels wide and high");
  }
  if (!(fx > 0.0 && fy > 0.0 && std::isfinite(fx) && std::isfinite(fy))) {
    return fail(why, "focal lengths fx, fy must be finite and > 0");
  }
  if (!std::isfinite(cx) || !std::isfinite(cy)) return fail(why, "cx, cy must be finite");
  if (use_pose) {
    if (!world_T_camera.translation.allFinite() || !world_T_camera.rotation.coeffs().allFinite() ||
        !(world_T_camera.rotation.norm() > 0.0)) {
      return fail(why, "world_T_camera needs a finite translation and a non-zero finite quaternion");
    }
  } else {
    if (!finite_range(min_distance, max_distance) || !(min_distance > kNearPlane)) {
      return fail(why, "distance range must satisfy 0.05 < min_distance <= max_distance");
    }
    if (!finite_range(min_elevation_deg, max_elevation_deg) || min_elevation_deg <= 0.0 ||
        max_elevation_deg > 90.0) {
      return fail(why, "elevation range must lie in (0, 90] degrees, min <= max");
    }
    if (!finite_range(min_azimuth_deg, max_azimuth_deg)) return fail(why, "azimuth range needs min <= max");
  }
  if (table && !(table_scale >= 1.0 && table_scale <= 100.0)) return fail(why, "table_scale must be in [1, 100]");
  if (!(point_spacing >= 0.0 && std::isfinite(point_spacing))) return fail(why, "point_spacing must be >= 0");
  if (!(splat_scale > 0.0 && splat_scale <= 10.0)) return fail(why, "splat_scale must be in (0, 10]");
  if (!(rgb_noise >= 0.0 && rgb_noise <= 255.0)) return fail(why, "rgb_noise must be in [0, 255]");
  std::string inner;
  if (!noise.IsValid(&inner)) return fail(why, "noise: " + inner);
  return true;
}

Scan render_view(const Scene& scene, const CameraOptions& cam, std::uint64_t seed) {
  std::string why;
  if (!cam.IsValid(&why)) throw OptionsError("CameraOptions: " + why);
  scene.validate();
  const Eigen::Matrix3Xf world[2] = {scene.world_points(0), scene.world_points(1)};
  const SceneBox box = scene_box(world);
  const Pose world_T_camera = camera_pose(cam, box.centre, seed);
  const Eigen::Isometry3d to_world = world_T_camera.isometry();
  const Eigen::Isometry3d to_camera = to_world.inverse();
  ZBuffer zb(cam);
  if (cam.table) draw_table(to_world, box, &zb);
  for (int k = 0; k < 2; ++k) splat_object(world[k], k, to_camera, &zb);
  return to_scan(measure_depth(zb, to_world, scene_colours(seed), seed), zb, world_T_camera);
}

}  // namespace spatialrel
