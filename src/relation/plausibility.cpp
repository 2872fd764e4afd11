// Physical plausibility of two clouds: interpenetration (solid models),
// floating objects and objects balanced on an edge or a corner (support
// contacts with the ground and with the other object). docs/oracle.md,
// "Physical plausibility".
#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "relation/analysis.hpp"
#include "spatialrel/error.hpp"

namespace spatialrel {
namespace relation {
namespace {

void validate_cloud(const Eigen::Matrix3Xf& p, int i) {
  if (p.cols() == 0) throw DataError("relation oracle: object " + std::to_string(i) + " has no points");
  if (!p.allFinite()) throw DataError("relation oracle: object " + std::to_string(i) + " has non-finite points");
}

// Standard deviation of 2-D points along their narrower principal direction.
double narrow_spread(const std::vector<Eigen::Vector2d>& xy) {
  if (xy.size() < 2) return 0.0;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : xy) mean += p;
  mean /= static_cast<double>(xy.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const Eigen::Vector2d& p : xy) cov += (p - mean) * (p - mean).transpose();
  cov /= static_cast<double>(xy.size());
  return std::sqrt(std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov).eigenvalues()[0]));
}

// How deep object `i` reaches into the other's material.
double penetration_depth(const SceneModels& m, int i) {
  const CloudModel& other = m[1 - i];
  const Eigen::Matrix3Xf& p = m[i].points();
  QueryScratch scratch;
  double depth = 0.0;
  for (Eigen::Index k = 0; k < p.cols(); ++k) depth = std::max(depth, other.depth_inside(p.col(k), &scratch));
  return depth;
}

SupportPredicates support_of(const SceneModels& m, int i, const Backend& backend, const PlausibilityOptions& o) {
  SupportPredicates s;
  const CloudModel& self = m[i];
  const CloudModel& other = m[1 - i];
  const Eigen::Matrix3Xf& p = self.points();
  const double lowest = p.row(2).minCoeff();
  const Eigen::Vector3d centroid = p.cast<double>().rowwise().mean();
  // The scene's lowest sample may itself sit up to a spacing above the true
  // ground contact (an edge or corner of either object).
  s.ground_tolerance = o.contact_tolerance + std::max(self.spacing(), m[m.ground_object].spacing());
  s.on_ground = lowest - m.ground_z <= s.ground_tolerance;
  std::vector<Eigen::Vector2d> carrying, all;
  const float bound = static_cast<float>(o.contact_tolerance + other.sampling_gap());
  QueryScratch scratch;
  for (Eigen::Index k = 0; k < p.cols(); ++k) {
    const Eigen::Vector3f q = p.col(k);
    const Eigen::Vector2d xy = q.head<2>().cast<double>();
    if (q.z() - m.ground_z <= s.ground_tolerance) {
      ++s.ground_contacts;
      carrying.push_back(xy);
      all.push_back(xy);
      continue;
    }
    if (other.nearest_sq(q, bound * bound) >= bound * bound) continue;
    if (other.surface(q, &scratch).distance > o.contact_tolerance) continue;
    ++s.object_contacts;
    all.push_back(xy);
    // A contact below the centroid can carry weight (the other object is
    // under it); one above it can only hold the object from the side.
    if (q.z() < centroid.z()) carrying.push_back(xy);
  }
  s.carrying_contacts = static_cast<int>(carrying.size());
  s.support_spread = narrow_spread(carrying);
  s.spread_threshold = std::max(o.min_support_spread, o.support_spread_factor * s.ground_tolerance);
  const Eigen::Vector2d c = centroid.head<2>();
  s.com_margin = carrying.empty() ? -std::numeric_limits<double>::infinity()
                                  : backend.signed_distance_to_hull(backend.convex_hull(carrying), c);
  s.stable = !carrying.empty() && s.support_spread >= s.spread_threshold && s.com_margin >= o.com_margin;
  // Leaning: held by the ground and by the other object, with the centroid
  // between the two (the hull of a lean's contacts is thin, hence the
  // tolerance instead of a margin).
  s.leaning = !s.stable && s.ground_contacts > 0 && s.object_contacts > 0 &&
              backend.signed_distance_to_hull(backend.convex_hull(all), c) >= -s.ground_tolerance;
  return s;
}

}  // namespace

SceneModels::SceneModels(const Eigen::Matrix3Xf& cloud0, const Eigen::Matrix3Xf& cloud1, const Backend& backend,
                         const SamplingOptions& sampling) {
  validate_cloud(cloud0, 0);
  validate_cloud(cloud1, 1);
  models[0] = std::make_unique<CloudModel>(cloud0, backend, sampling);
  models[1] = std::make_unique<CloudModel>(cloud1, backend, sampling);
  const double z0 = cloud0.row(2).minCoeff(), z1 = cloud1.row(2).minCoeff();
  ground_object = z0 <= z1 ? 0 : 1;
  ground_z = std::min(z0, z1);
}

PlausibilityReport assess_plausibility(const SceneModels& m, const Backend& backend,
                                       const PlausibilityOptions& options) {
  PlausibilityReport r;
  r.options = options;
  for (int i = 0; i < 2; ++i) r.penetration_depth[i] = penetration_depth(m, i);
  r.interpenetrating = std::max(r.penetration_depth[0], r.penetration_depth[1]) > options.max_penetration;
  for (int i = 0; i < 2; ++i) {
    r.support[i] = support_of(m, i, backend, options);
    const SupportPredicates& s = r.support[i];
    r.floating[i] = !s.on_ground && s.object_contacts == 0;
    r.on_edge_or_corner[i] = !r.floating[i] && !s.stable && !s.leaning;
  }
  r.plausible = !r.interpenetrating && !r.floating[0] && !r.floating[1] && !r.on_edge_or_corner[0] &&
                !r.on_edge_or_corner[1];
  return r;
}

PlausibilityReport assess_plausibility(const Backend& backend, const Eigen::Matrix3Xf& cloud0,
                                       const Eigen::Matrix3Xf& cloud1, const PlausibilityOptions& options,
                                       const SamplingOptions& sampling) {
  std::string why;
  if (!options.IsValid(&why)) throw OptionsError(why);
  if (!sampling.IsValid(&why)) throw OptionsError(why);
  const SceneModels m(cloud0, cloud1, backend, sampling);
  return assess_plausibility(m, backend, options);
}

}  // namespace relation

bool PlausibilityOptions::IsValid(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  auto positive = [](double v) { return v > 0 && std::isfinite(v); };
  if (!positive(max_penetration)) return fail("max_penetration must be positive");
  if (!positive(contact_tolerance)) return fail("contact_tolerance must be positive");
  if (!(min_support_spread >= 0 && std::isfinite(min_support_spread))) return fail("min_support_spread must be >= 0");
  if (!(support_spread_factor >= 0 && std::isfinite(support_spread_factor))) {
    return fail("support_spread_factor must be >= 0");
  }
  if (!std::isfinite(com_margin)) return fail("com_margin must be finite");
  return true;
}

bool SamplingOptions::IsValid(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(gap_factor >= 0 && std::isfinite(gap_factor))) return fail("gap_factor must be >= 0");
  if (plane_neighbours < 3 || plane_neighbours > 100) return fail("plane_neighbours must be in [3, 100]");
  if (!(voxel_factor > 0 && std::isfinite(voxel_factor))) return fail("voxel_factor must be positive");
  if (max_voxels_per_axis < 8 || max_voxels_per_axis > 1024) return fail("max_voxels_per_axis must be in [8, 1024]");
  return true;
}

PlausibilityReport assess_plausibility(const Eigen::Matrix3Xf& object0, const Eigen::Matrix3Xf& object1,
                                       const PlausibilityOptions& options, const SamplingOptions& sampling) {
  return relation::assess_plausibility(relation::library_backend(), object0, object1, options, sampling);
}

PlausibilityReport assess_plausibility(const Scene& scene, const PlausibilityOptions& options,
                                       const SamplingOptions& sampling) {
  scene.validate();
  return assess_plausibility(scene.world_points(0), scene.world_points(1), options, sampling);
}

std::string PlausibilityReport::BriefReport() const {
  std::ostringstream s;
  if (plausible) {
    s << "plausible";
  } else {
    s << "implausible:";
    const char* sep = " ";
    if (interpenetrating) {
      s << sep << "interpenetrating (" << penetration_depth[0] << " / " << penetration_depth[1] << " m > "
        << options.max_penetration << ")";
      sep = ", ";
    }
    for (int i = 0; i < 2; ++i) {
      if (floating[i]) {
        s << sep << "object " << i << " floating";
        sep = ", ";
      }
      if (on_edge_or_corner[i]) {
        s << sep << "object " << i << " on an edge or corner (spread " << support[i].support_spread
          << ", centroid margin " << support[i].com_margin << ")";
        sep = ", ";
      }
    }
  }
  return s.str();
}

std::string PlausibilityReport::FullReport() const {
  std::ostringstream s;
  const PlausibilityOptions& o = options;
  s << "plausible: " << (plausible ? "yes" : "no") << "\n";
  s << "penetration_depth: " << penetration_depth[0] << " " << penetration_depth[1]
    << " (interpenetrating if > " << o.max_penetration << "): " << (interpenetrating ? "yes" : "no") << "\n";
  for (int i = 0; i < 2; ++i) {
    const SupportPredicates& p = support[i];
    s << "object " << i << ": on_ground " << (p.on_ground ? "yes" : "no") << " (tolerance " << p.ground_tolerance
      << "), ground_contacts " << p.ground_contacts << ", object_contacts " << p.object_contacts
      << " (within " << o.contact_tolerance << "), carrying " << p.carrying_contacts << "\n";
    s << "  support_spread " << p.support_spread << " (face if >= " << p.spread_threshold << "), centroid margin "
      << p.com_margin << " (>= " << o.com_margin << "), stable " << (p.stable ? "yes" : "no") << ", leaning "
      << (p.leaning ? "yes" : "no") << ", floating " << (floating[i] ? "yes" : "no") << ", on_edge_or_corner "
      << (on_edge_or_corner[i] ? "yes" : "no") << "\n";
  }
  return s.str();
}

}  // namespace spatialrel
