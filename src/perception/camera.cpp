// The simulated depth camera (perception.hpp, render_view): a z-buffer of
// splatted surface samples and an analytic table plane, then the sensor's
// error model (DepthNoise).
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "core/random.hpp"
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

// Median distance from up to `samples` points of `points` to their k-th
// nearest neighbour among all of them (brute force over the object: a few
// tens of millions of operations for the generator's clouds).
double median_knn_distance(const Eigen::Matrix3Xf& points, int k, int samples) {
  const Eigen::Index n = points.cols();
  if (n <= k) return 0.0;
  const Eigen::Index step = std::max<Eigen::Index>(1, n / samples);
  std::vector<double> d;
  std::vector<float> best;
  for (Eigen::Index i = 0; i < n; i += step) {
    best.assign(static_cast<std::size_t>(k), std::numeric_limits<float>::infinity());
    for (Eigen::Index j = 0; j < n; ++j) {
      const float s = (points.col(j) - points.col(i)).squaredNorm();
      if (j == i || !(s > 0.0f) || s >= best.back()) continue;
      best.back() = s;
      std::sort(best.begin(), best.end());
    }
    if (std::isfinite(best.back())) d.push_back(std::sqrt(static_cast<double>(best.back())));
  }
  if (d.empty()) return 0.0;
  std::nth_element(d.begin(), d.begin() + static_cast<long>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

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
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const auto& p : world) {
    lo = lo.cwiseMin(p.rowwise().minCoeff().cast<double>());
    hi = hi.cwiseMax(p.rowwise().maxCoeff().cast<double>());
  }
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  const double extent = (hi - lo).maxCoeff();

  // The pose: looking at the centre from a point drawn on a sphere's cap.
  core::Random pose_rng(core::mix_seed(seed, 0));
  Pose world_T_camera = cam.world_T_camera;
  if (!cam.use_pose) {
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
    world_T_camera = Pose::FromQuaternion(Eigen::Quaterniond(r), eye);
  }
  const Eigen::Isometry3d to_world = world_T_camera.isometry();
  const Eigen::Isometry3d to_camera = to_world.inverse();
  const Eigen::Matrix3d r_wc = to_world.linear();
  const Eigen::Vector3d eye = to_world.translation();

  const int w = cam.width, h = cam.height;
  const std::size_t npix = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  constexpr float kEmpty = std::numeric_limits<float>::infinity();
  std::vector<float> depth(npix, kEmpty);
  std::vector<signed char> label(npix, static_cast<signed char>(kUnknownLabel));
  const auto ray_of = [&](double u, double v) {
    return Eigen::Vector3d((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0);
  };

  // The table: each pixel's ray meets the plane z = lo.z at depth t (the ray
  // has unit camera-z, so its parameter is the depth).
  if (cam.table) {
    const double half = 0.5 * cam.table_scale * std::max(extent, 1e-3);
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        const Eigen::Vector3d dir = r_wc * ray_of(u, v);
        if (std::fabs(dir.z()) < 1e-12) continue;
        const double t = (lo.z() - eye.z()) / dir.z();
        if (!(t > kNearPlane)) continue;
        const Eigen::Vector3d p = eye + t * dir;
        if (std::fabs(p.x() - centre.x()) > half || std::fabs(p.y() - centre.y()) > half) continue;
        const std::size_t i = static_cast<std::size_t>(v) * w + u;
        depth[i] = static_cast<float>(t);
        label[i] = static_cast<signed char>(kTableLabel);
      }
    }
  }

  // The objects: every sample a disc facing the camera, of the radius that
  // closes the gaps between neighbouring samples at its depth. For samples
  // spread uniformly at random with density rho, the distance to the 6th
  // nearest neighbour is about sqrt(6 / (pi rho)), and discs of that radius
  // leave a share exp(-rho pi r^2) = e^-6 (0.25 %) of the surface uncovered.
  for (int k = 0; k < 2; ++k) {
    double spacing = cam.point_spacing;
    if (spacing <= 0.0) spacing = median_knn_distance(world[k], 6, 300);
    const Eigen::Matrix3Xd q = to_camera * world[k].cast<double>();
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
          const std::size_t i = static_cast<std::size_t>(pv) * w + pu;
          if (z < depth[i]) {
            depth[i] = static_cast<float>(z);
            label[i] = static_cast<signed char>(k);
          }
        }
      }
    }
  }

  // Colours: two hues at least 90 degrees apart, a grey table.
  core::Random colour_rng(core::mix_seed(seed, 2));
  Eigen::Vector3d colours[3];
  {
    const double h0 = 360.0 * colour_rng.uniform();
    const double h1 = h0 + 90.0 + 180.0 * colour_rng.uniform();
    colours[0] = hue_rgb(h0, 0.75, 0.85);
    colours[1] = hue_rgb(h1, 0.75, 0.85);
    colours[2] = Eigen::Vector3d(150, 145, 140);
  }

  // The error model, pixel by pixel in raster order (one stream of draws,
  // so the same seed gives the same scan).
  const DepthNoise& nz = cam.noise;
  const auto valid = [&](int u, int v) {
    return u >= 0 && v >= 0 && u < w && v < h && std::isfinite(depth[static_cast<std::size_t>(v) * w + u]);
  };
  const auto at = [&](int u, int v) { return static_cast<double>(depth[static_cast<std::size_t>(v) * w + u]); };
  const auto point_at = [&](int u, int v) { return Eigen::Vector3d(ray_of(u, v) * at(u, v)); };
  core::Random rng(core::mix_seed(seed, 1));
  const double cos_start = std::cos(nz.grazing_start_deg * kDeg);
  const double cos_end = std::cos(nz.grazing_end_deg * kDeg);
  std::vector<Eigen::Vector3f> pts;
  std::vector<int> labels, pixels;
  std::vector<Eigen::Vector3d> rgbs;
  pts.reserve(npix);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      if (!valid(u, v)) continue;
      const double z0 = at(u, v);
      // A discontinuity: an empty 4-neighbour or one across a depth jump.
      bool edge = false;
      const int nu[4] = {u - 1, u + 1, u, u};
      const int nv[4] = {v, v, v - 1, v + 1};
      for (int m = 0; m < 4 && !edge; ++m) {
        const bool inside = nu[m] >= 0 && nv[m] >= 0 && nu[m] < w && nv[m] < h;
        if (!inside) continue;
        edge = !valid(nu[m], nv[m]) || std::fabs(at(nu[m], nv[m]) - z0) > nz.edge_jump;
      }
      // The surface normal from the neighbours on the same surface.
      double cos_theta = 1.0;
      {
        const auto side = [&](int du, int dv, Eigen::Vector3d* d) {
          const int a = u + du, b = v + dv, c = u - du, e = v - dv;
          const bool fa = valid(a, b) && std::fabs(at(a, b) - z0) <= nz.edge_jump;
          const bool fc = valid(c, e) && std::fabs(at(c, e) - z0) <= nz.edge_jump;
          if (fa && fc) *d = point_at(a, b) - point_at(c, e);
          else if (fa) *d = point_at(a, b) - point_at(u, v);
          else if (fc) *d = point_at(u, v) - point_at(c, e);
          else return false;
          return true;
        };
        Eigen::Vector3d du, dv;
        if (side(1, 0, &du) && side(0, 1, &dv)) {
          const Eigen::Vector3d n = du.cross(dv);
          const Eigen::Vector3d ray = ray_of(u, v);
          if (n.norm() > 0.0) cos_theta = std::fabs(n.dot(ray)) / (n.norm() * ray.norm());
        }
      }
      int su = u, sv = v;
      if (edge && nz.lateral_sigma_px > 0.0) {
        su = u + static_cast<int>(std::lround(nz.lateral_sigma_px * rng.gaussian()));
        sv = v + static_cast<int>(std::lround(nz.lateral_sigma_px * rng.gaussian()));
        if (!valid(su, sv)) continue;  // the pixel fell off the surface
      }
      if (cos_theta < cos_start) {
        const double p = cos_start > cos_end ? (cos_start - cos_theta) / (cos_start - cos_end) : 1.0;
        if (rng.uniform() < p) continue;
      }
      double z = at(su, sv);
      const int lab = label[static_cast<std::size_t>(sv) * w + su];
      z += (nz.axial_a + nz.axial_b * z * z) * rng.gaussian();
      if (nz.quantisation > 0.0) {
        const double steps = std::round(1.0 / (z * nz.quantisation));
        if (steps < 1.0) continue;
        z = 1.0 / (steps * nz.quantisation);
      }
      if (!(z > kNearPlane)) continue;
      const Eigen::Vector3d p = to_world * (ray_of(u, v) * z);
      pts.push_back(p.cast<float>());
      labels.push_back(lab);
      pixels.push_back(v * w + u);
      if (cam.colour) {
        Eigen::Vector3d c = colours[lab == kTableLabel ? 2 : lab];
        for (int m = 0; m < 3; ++m) c[m] += cam.rgb_noise * rng.gaussian();
        rgbs.push_back(c);
      }
    }
  }

  Scan scan;
  scan.points.resize(3, static_cast<Eigen::Index>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) scan.points.col(static_cast<Eigen::Index>(i)) = pts[i];
  scan.labels = std::move(labels);
  scan.pixels = std::move(pixels);
  scan.width = w;
  scan.height = h;
  scan.has_camera_pose = true;
  scan.world_T_camera = world_T_camera;
  if (cam.colour) {
    scan.rgb.resize(3, static_cast<Eigen::Index>(rgbs.size()));
    for (std::size_t i = 0; i < rgbs.size(); ++i) {
      for (int m = 0; m < 3; ++m) {
        scan.rgb(m, static_cast<Eigen::Index>(i)) =
            static_cast<std::uint8_t>(std::clamp(std::lround(rgbs[i][m]), 0L, 255L));
      }
    }
  }
  return scan;
}

}  // namespace spatialrel
