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

// How deep object `i` reaches into the other's material: the largest
// depth_inside of its points. A point's depth is at most its distance to the
// nearest sample of the other, so points nearer than the deepest so far are
// skipped with one bounded query.
double penetration_depth(SceneModels& m, int i) {
  const CloudModel& other = m[1 - i];
  const Eigen::Matrix3Xf& p = m[i].points();
  double depth = 0.0;
  for (Eigen::Index k = 0; k < p.cols(); ++k) {
    const Eigen::Vector3f q = p.col(k);
    if (other.region(q) == Region::kExterior) continue;
    const float bound = static_cast<float>(depth * depth);
    if (depth > 0.0 && other.nearest_sq(q, bound) < bound) continue;
    depth = std::max(depth, other.depth_inside(q, m.surface_of(i, k)));
  }
  return depth;
}

SupportPredicates support_of(SceneModels& m, int i, const Backend& backend, const PlausibilityOptions& o) {
  SupportPredicates s;
  const CloudModel& self = m[i];
  const Eigen::Matrix3Xf& p = self.points();
  const double lowest = p.row(2).minCoeff();
  const Eigen::Vector3d centroid = p.cast<double>().rowwise().mean();
  // The scene's lowest sample may itself sit up to a spacing above the true
  // ground contact (an edge or corner of either object).
  s.ground_tolerance = o.contact_tolerance + std::max(self.spacing(), m[m.ground_object()].spacing());
  s.on_ground = lowest - m.ground_z() <= s.ground_tolerance;
  std::vector<Eigen::Vector2d> carrying, all;
  double contact_low = std::numeric_limits<double>::infinity(), contact_high = -contact_low;
  auto add = [&](const Eigen::Vector3f& q, bool carries) {
    all.push_back(q.head<2>().cast<double>());
    if (carries) carrying.push_back(all.back());
    contact_low = std::min(contact_low, static_cast<double>(q.z()));
    contact_high = std::max(contact_high, static_cast<double>(q.z()));
  };
  for (Eigen::Index k = 0; k < p.cols(); ++k) {
    if (p(2, k) - m.ground_z() <= s.ground_tolerance) {
      ++s.ground_contacts;
      add(p.col(k), true);
    }
  }
  // Contacts with the other object, found from both sides: the points of
  // either cloud within contact_tolerance of the other's surface. Seen from
  // one side a contact may lie at an edge or a corner, where no tangent
  // plane fits; from the other side it usually lies on a face. A contact
  // below the centroid can carry weight (the other object is under it); one
  // above it can only hold the object from the side.
  for (int side = 0; side < 2; ++side) {
    const int from = side == 0 ? i : 1 - i;
    const CloudModel& target = m[1 - from];
    const Eigen::Matrix3Xf& q = m[from].points();
    const float bound = static_cast<float>(o.contact_tolerance + target.sampling_gap());
    for (Eigen::Index k = 0; k < q.cols(); ++k) {
      if (from == i && q(2, k) - m.ground_z() <= s.ground_tolerance) continue;  // counted on the ground
      if (target.nearest_sq(q.col(k), bound * bound) >= bound * bound) continue;
      // Where no tangent plane fits (an edge, a rim), the nearest sample is
      // typically about one spacing farther than the surface itself.
      const SurfaceEstimate& e = m.surface_of(from, k);
      const double d = e.from_plane ? e.distance : std::max(0.0, e.nearest - target.spacing());
      if (d > o.contact_tolerance) continue;
      ++s.object_contacts;
      add(q.col(k), q(2, k) < centroid.z());
    }
  }
  s.carrying_contacts = static_cast<int>(carrying.size());
  s.support_spread = narrow_spread(carrying);
  s.spread_threshold = std::max(o.min_support_spread, o.support_spread_factor * s.ground_tolerance);
  const Eigen::Vector2d c = centroid.head<2>();
  s.com_margin = carrying.empty() ? -std::numeric_limits<double>::infinity()
                                  : backend.signed_distance_to_hull(backend.convex_hull(carrying), c);
  s.stable = !carrying.empty() && s.support_spread >= s.spread_threshold && s.com_margin >= o.com_margin;
  s.contact_height = all.empty() ? 0.0 : contact_high - contact_low;
  s.lean_margin = all.empty() ? -std::numeric_limits<double>::infinity()
                              : backend.signed_distance_to_hull(backend.convex_hull(all), c);
  // Leaning: held low and high, with the centroid between the contacts (the
  // hull of a lean's contacts is thin, hence the tolerance instead of a
  // margin).
  s.leaning = !s.stable && s.object_contacts > 0 && s.carrying_contacts > 0 &&
              s.lean_margin >= -s.ground_tolerance;
  return s;
}

}  // namespace

PlausibilitySummary assess_plausibility(SceneModels& m, const Backend& backend,
                                       const PlausibilityOptions& options) {
  PlausibilitySummary r;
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

PlausibilitySummary assess_plausibility(const Backend& backend, const Eigen::Matrix3Xf& cloud0,
                                       const Eigen::Matrix3Xf& cloud1, const PlausibilityOptions& options,
                                       const SamplingOptions& sampling) {
  std::string why;
  if (!options.IsValid(&why)) throw OptionsError(why);
  if (!sampling.IsValid(&why)) throw OptionsError(why);
  SceneModels m(cloud0, cloud1, backend, sampling, options.contact_tolerance);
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

PlausibilitySummary assess_plausibility(const Eigen::Matrix3Xf& object0, const Eigen::Matrix3Xf& object1,
                                       const PlausibilityOptions& options, const SamplingOptions& sampling) {
  return relation::assess_plausibility(relation::library_backend(), object0, object1, options, sampling);
}

PlausibilitySummary assess_plausibility(const Scene& scene, const PlausibilityOptions& options,
                                       const SamplingOptions& sampling) {
  scene.validate();
  return assess_plausibility(scene.world_points(0), scene.world_points(1), options, sampling);
}

std::string PlausibilitySummary::BriefReport() const {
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

std::string PlausibilitySummary::FullReport() const {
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
    s << "  contact_height " << p.contact_height << ", lean_margin " << p.lean_margin << "\n";
  }
  return s.str();
}

}  // namespace spatialrel
