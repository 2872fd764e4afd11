#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "relation/analysis.hpp"
#include "relation/hull2d.hpp"
#include "relation/kdtree.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/relation.hpp"

namespace spatialrel {
namespace {

constexpr const char* kNames[] = {"on_top", "on_top_corner", "inside", "inside_inclined",
                                  "next_to", "inclined", "touching"};

// Tilt of a cloud w.r.t. gravity from its principal axes. With variances
// l0 <= l1 <= l2 and axes e0, e1, e2, an upright or lying box, can or bottle
// has one axis along z. An axis whose variance is within `ratio` of another's
// is not determined on its own (a can's two cross axes may point anywhere in
// their plane), so such a pair counts as a plane and its angle to z is the
// asin of z's component along the remaining axis.
void principal_tilt(const Eigen::Matrix3Xf& p, double ratio, double* tilt_deg, bool* isotropic) {
  const Eigen::Vector3d mean = p.cast<double>().rowwise().mean();
  const Eigen::Matrix3Xd centred = p.cast<double>().colwise() - mean;
  const Eigen::Matrix3d cov = centred * centred.transpose() / std::max<Eigen::Index>(1, p.cols());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  const Eigen::Vector3d l = es.eigenvalues().cwiseMax(1e-18);
  const Eigen::Matrix3d e = es.eigenvectors();
  auto close = [&](int a, int b) { return std::max(l[a], l[b]) / std::min(l[a], l[b]) < ratio; };
  *isotropic = close(0, 2);
  double best = 90.0;
  if (*isotropic) {
    best = 0.0;
  } else {
    for (int k = 0; k < 3; ++k) {
      const int a = (k + 1) % 3, b = (k + 2) % 3;
      const bool paired_a = close(k, a), paired_b = close(k, b);
      if (!paired_a && !paired_b) {
        best = std::min(best, std::acos(std::min(1.0, std::abs(e(2, k)))) * 180.0 / M_PI);
      }
      // The plane of a close pair (k, other) against the third axis.
      if (paired_a) best = std::min(best, std::asin(std::min(1.0, std::abs(e(2, b)))) * 180.0 / M_PI);
      if (paired_b) best = std::min(best, std::asin(std::min(1.0, std::abs(e(2, a)))) * 180.0 / M_PI);
    }
  }
  *tilt_deg = best;
}

std::vector<Eigen::Vector2d> xy_of(const Eigen::Matrix3Xf& p) {
  std::vector<Eigen::Vector2d> out(p.cols());
  for (Eigen::Index i = 0; i < p.cols(); ++i) out[i] = p.col(i).head<2>().cast<double>();
  return out;
}

}  // namespace

const char* relation_name(Relation relation) {
  const int i = static_cast<int>(relation);
  return i >= 0 && i < kNumRelations ? kNames[i] : "none";
}

bool relation_has_base(Relation relation) {
  switch (relation) {
    case Relation::kOnTop:
    case Relation::kOnTopCorner:
    case Relation::kInside:
    case Relation::kInsideInclined:
    case Relation::kInclined: return true;
    case Relation::kNextTo:
    case Relation::kTouching:
    case Relation::kNone: return false;
  }
  return false;
}

bool relation_matches(Relation wanted, int wanted_base, const RelationSummary& result) {
  if (result.relation != wanted) return false;
  return !relation_has_base(wanted) || result.base == wanted_base;
}

Relation relation_from_name(const std::string& name) {
  for (int i = 0; i < kNumRelations; ++i) {
    if (name == kNames[i]) return static_cast<Relation>(i);
  }
  if (name == "none") return Relation::kNone;
  throw OptionsError("unknown relation '" + name + "'");
}

bool RelationOptions::IsValid(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  auto positive = [](double v) { return v > 0 && std::isfinite(v); };
  if (!positive(contact_distance)) return fail("contact_distance must be positive");
  if (!positive(ground_tolerance)) return fail("ground_tolerance must be positive");
  if (!positive(bottom_band)) return fail("bottom_band must be positive");
  if (!positive(support_radius)) return fail("support_radius must be positive");
  if (!(corner_overhang > 0 && corner_overhang < 1)) return fail("corner_overhang must be in (0, 1)");
  if (!(inside_depth >= 0 && std::isfinite(inside_depth))) return fail("inside_depth must be >= 0");
  if (!(inside_footprint > 0 && inside_footprint <= 1)) return fail("inside_footprint must be in (0, 1]");
  if (!(inside_support > 0 && inside_support <= 1)) return fail("inside_support must be in (0, 1]");
  if (!(tilt_threshold_deg > 0 && tilt_threshold_deg < 45)) return fail("tilt_threshold_deg must be in (0, 45)");
  if (!(flat_face_spread >= 0 && std::isfinite(flat_face_spread))) return fail("flat_face_spread must be >= 0");
  if (!(isotropy_ratio >= 1 && std::isfinite(isotropy_ratio))) return fail("isotropy_ratio must be >= 1");
  if (!(adjacency_distance > contact_distance && std::isfinite(adjacency_distance))) {
    return fail("adjacency_distance must exceed contact_distance");
  }
  return sampling.IsValid(why) && plausibility.IsValid(why);
}

namespace relation {

Backend library_backend() { return Backend{&make_kdtree_search, &convex_hull, &signed_distance_to_hull}; }

namespace {

// The bottom band of a cloud - its points within `bottom_band` of the lowest
// one, whose indices go to `band` - and the band's spread along its narrower
// horizontal axis: a face spreads in both directions, an edge or corner
// does not.
double bottom_band_spread(const Eigen::Matrix3Xf& p, double lowest_z, double bottom_band,
                          std::vector<Eigen::Index>* band) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (Eigen::Index k = 0; k < p.cols(); ++k) {
    if (p(2, k) <= lowest_z + bottom_band) {
      band->push_back(k);
      mean += p.col(k).head<2>().cast<double>();
    }
  }
  mean /= static_cast<double>(band->size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (Eigen::Index k : *band) {
    const Eigen::Vector2d d = p.col(k).head<2>().cast<double>() - mean;
    cov += d * d.transpose();
  }
  cov /= static_cast<double>(band->size());
  return std::sqrt(std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov).eigenvalues()[0]));
}

// The predicates of object i on its own, with its bottom band and the convex
// hull of its xy footprint, which the pair predicates use.
ObjectPredicates judge_object(const Backend& backend, const SceneModels& m, int i, const Eigen::Matrix3Xf& p,
                              double ground_z, const RelationOptions& options,
                              std::vector<Eigen::Index>* band, std::vector<Eigen::Vector2d>* hull) {
  ObjectPredicates o;
  o.num_points = p.cols();
  o.spacing = m[i].spacing();
  o.sampling_gap = m[i].sampling_gap();
  o.lowest_z = p.row(2).minCoeff();
  o.highest_z = p.row(2).maxCoeff();
  o.centroid = p.cast<double>().rowwise().mean();
  // The lowest sample of an edge or a corner lies up to about a spacing
  // above the true lowest point, in this cloud or in the one that sets the
  // ground.
  o.on_ground = o.lowest_z - ground_z <= options.ground_tolerance + std::max(o.spacing, m[m.ground_object()].spacing());
  principal_tilt(p, options.isotropy_ratio, &o.tilt_deg, &o.isotropic);
  o.bottom_spread = bottom_band_spread(p, o.lowest_z, options.bottom_band, band);
  o.flat_bottom = o.bottom_spread >= options.flat_face_spread;
  o.tilted = !o.flat_bottom && (o.isotropic || o.tilt_deg >= options.tilt_threshold_deg);
  *hull = backend.convex_hull(xy_of(p));
  return o;
}

// The closest pair of points: every point of the smaller cloud against the
// other cloud's tree, pruned by the best distance so far. The first pass is
// bounded by `reach`, which the models answer mostly without searching;
// only clouds farther apart than that need the unbounded pass.
double min_distance(const SceneModels& m, const Eigen::Matrix3Xf* const clouds[2], double reach) {
  const int small = clouds[0]->cols() <= clouds[1]->cols() ? 0 : 1;
  const float first_bound = static_cast<float>(reach * reach);
  float best = first_bound;
  for (int pass = 0; pass < 2 && best >= first_bound; ++pass) {
    if (pass == 1) best = std::numeric_limits<float>::infinity();
    for (Eigen::Index k = 0; k < clouds[small]->cols(); ++k) {
      best = std::min(best, m[1 - small].nearest_sq(clouds[small]->col(k), best));
    }
  }
  return std::sqrt(static_cast<double>(best));
}

// The gap between the surfaces: near contact, the plane-fit distance of each
// point to the other's surface (which is at least nearest - h, so only
// points within contact_distance + h of the other can matter); farther
// apart, the closest distance itself.
double surface_gap(SceneModels& m, const Eigen::Matrix3Xf* const clouds[2], double closest,
                   const RelationOptions& options) {
  double gap = closest;
  for (int i = 0; i < 2; ++i) {
    const CloudModel& other = m[1 - i];
    for (Eigen::Index k = 0; k < clouds[i]->cols(); ++k) {
      const float bound = static_cast<float>(std::min(gap, options.contact_distance) + other.sampling_gap());
      if (other.nearest_sq(clouds[i]->col(k), bound * bound) >= bound * bound) continue;
      gap = std::min(gap, m.surface_of(i, k).distance);
    }
  }
  return gap;
}

// How many points of object i's bottom band lie over the other's footprint,
// and how many of those the other supports.
struct BandCounts {
  int in_footprint = 0;
  int supported = 0;
};

BandCounts count_band_over(const Backend& backend, SceneModels& m, int i, const Eigen::Matrix3Xf& p,
                           const std::vector<Eigen::Index>& band, const std::vector<Eigen::Vector2d>& other_hull,
                           const RelationOptions& options) {
  const CloudModel& other = m[1 - i];
  const float reach = static_cast<float>(options.support_radius + other.sampling_gap());
  BandCounts c;
  for (Eigen::Index k : band) {
    const Eigen::Vector3f point = p.col(k);
    const bool over = (point.head<2>().array() >= other.lo().head<2>().array()).all() &&
                      (point.head<2>().array() <= other.hi().head<2>().array()).all() &&
                      backend.signed_distance_to_hull(other_hull, point.head<2>().cast<double>()) >= 0.0;
    if (!over) continue;
    ++c.in_footprint;
    // Supported: over the other's footprint (so points just past an edge
    // do not count through the edge's own points) and near its surface.
    if (other.nearest_sq(point, reach * reach) < reach * reach &&
        m.surface_of(i, k).distance <= options.support_radius) {
      ++c.supported;
    }
  }
  return c;
}

// The predicates of object i with respect to object j = 1 - i: the shares of
// its bottom band, and whether it is inside the other or rests on it.
PairPredicates judge_pair(const BandCounts& counts, std::size_t band_size, int i, const RelationSummary& r,
                          const RelationOptions& options) {
  const int j = 1 - i;
  PairPredicates q;
  const double band = static_cast<double>(band_size);
  q.supported_share = counts.supported / band;
  q.footprint_share = counts.in_footprint / band;
  q.depth_below_top = r.objects[j].highest_z - r.objects[i].lowest_z;
  // Inside rests on the container's floor, which is not below the
  // container's own bottom: an object whose lowest point lies below the
  // other's bottom band (a bowl under a can standing in it, the can's
  // bottom on the bowl's floor) is not inside it, however its footprint
  // and support read.
  const bool above_bottom = r.objects[i].lowest_z >= r.objects[j].lowest_z - options.bottom_band;
  // Carried by the other alone: off the ground, held by carrying contacts
  // (all on the other object), stable on them or leaning. A flat bottom on
  // a curved floor touches it near its edges only, so its support share
  // stays low although the container carries it.
  const SupportPredicates& held = r.plausibility.support[i];
  const bool carried = !held.on_ground && held.carrying_contacts > 0 && (held.stable || held.leaning);
  q.inside = q.depth_below_top >= options.inside_depth && q.footprint_share >= options.inside_footprint &&
             (q.supported_share >= options.inside_support || carried) && above_bottom &&
             !r.plausibility.interpenetrating;
  q.rests_on = !r.objects[i].on_ground && q.supported_share > 0.0 &&
               q.depth_below_top <= options.inside_depth;
  return q;
}

void set_relation(Relation relation, int base, RelationSummary* r) {
  r->relation = relation;
  r->base = base;
}

// The object inside the other (if both read as inside, the one deeper below
// the other's top), or -1.
int inner_object(const RelationSummary& r) {
  if (!r.pair[0].inside) return r.pair[1].inside ? 1 : -1;
  return r.pair[1].inside && r.pair[1].depth_below_top > r.pair[0].depth_below_top ? 1 : 0;
}

// The object resting on top of the other (object 0 first), or -1.
int upper_object(const RelationSummary& r) {
  return r.pair[0].rests_on ? 0 : (r.pair[1].rests_on ? 1 : -1);
}

// Object `inner` is inside the other; inside_inclined when it is tilted.
void decide_inside(int inner, RelationSummary* r, std::ostream& why) {
  const ObjectPredicates& o = r->objects[inner];
  const PairPredicates& q = r->pair[inner];
  set_relation(o.tilted ? Relation::kInsideInclined : Relation::kInside, 1 - inner, r);
  why << "object " << inner << "'s bottom lies in object " << 1 - inner << "'s footprint ("
      << q.footprint_share << "), " << q.depth_below_top << " m below its top, supported by it ("
      << q.supported_share << ")" << (o.tilted ? ", and it is tilted" : "");
}

// Object `upper` rests on the other; on_top_corner when the unsupported share
// of its bottom band reaches corner_overhang.
void decide_on_top(int upper, const RelationOptions& options, RelationSummary* r, std::ostream& why) {
  const double over = 1.0 - r->pair[upper].supported_share;
  set_relation(over >= options.corner_overhang ? Relation::kOnTopCorner : Relation::kOnTop, 1 - upper, r);
  why << "object " << upper << " rests on top of object " << 1 - upper << " with overhang " << over
      << (over >= options.corner_overhang ? " >= " : " < ") << options.corner_overhang;
}

// Both on the ground and in contact: inclined when one leans on the other,
// else touching.
void decide_in_contact(const RelationOptions& options, RelationSummary* r, std::ostream& why) {
  // Tilted, or held up by the other while its axes are tilted: a plate
  // leaning on a strip of its outer wall has a bottom band wide enough
  // to read as a flat face, but it would fall without the other object
  // (plausibility's `leaning`).
  auto leans = [&](int i) {
    const ObjectPredicates& o = r->objects[i];
    return o.tilted || (r->plausibility.support[i].leaning && o.tilt_deg >= options.tilt_threshold_deg);
  };
  const bool t0 = leans(0), t1 = leans(1);
  if (!t0 && !t1) {
    set_relation(Relation::kTouching, -1, r);
    why << "both upright on the ground, in contact (gap " << r->surface_gap << " m)";
    return;
  }
  // The tilted one leans on the other; if both are, the more tilted.
  const int leaner = t0 && t1 ? (r->objects[0].tilt_deg >= r->objects[1].tilt_deg ? 0 : 1) : (t0 ? 0 : 1);
  set_relation(Relation::kInclined, 1 - leaner, r);
  why << "both on the ground in contact; object " << leaner << " is tilted (" << r->objects[leaner].tilt_deg
      << " deg, " << (r->objects[leaner].tilted ? "no flat bottom)" : "held up by the other)");
}

// Both on the ground: in contact, next to each other within
// adjacency_distance, or unrelated.
void decide_on_ground(const RelationOptions& options, RelationSummary* r, std::ostream& why) {
  if (r->contact) {
    decide_in_contact(options, r, why);
  } else if (r->min_distance <= options.adjacency_distance) {
    set_relation(Relation::kNextTo, -1, r);
    why << "both on the ground, " << r->min_distance << " m apart";
  } else {
    set_relation(Relation::kNone, -1, r);
    why << "both on the ground but " << r->min_distance << " m apart (> " << options.adjacency_distance << ")";
  }
}

// The decision from the predicates, the first rule that applies: inside,
// on top, then the rules for two objects on the ground; the reason names
// the deciding values and any interpenetration.
void decide_relation(const RelationOptions& options, RelationSummary* r) {
  std::ostringstream why;
  const int inner = inner_object(*r);
  const int upper = upper_object(*r);
  if (inner >= 0) {
    decide_inside(inner, r, why);
  } else if (upper >= 0) {
    decide_on_top(upper, options, r, why);
  } else if (r->objects[0].on_ground && r->objects[1].on_ground) {
    decide_on_ground(options, r, why);
  } else {
    set_relation(Relation::kNone, -1, r);
    why << "an object is off the ground without resting on or inside the other";
  }
  const PlausibilitySummary& pl = r->plausibility;
  if (pl.interpenetrating) {
    const int deeper = pl.penetration_depth[0] >= pl.penetration_depth[1] ? 0 : 1;
    why << " (object " << deeper << " reaches " << pl.penetration_depth[deeper] << " m into object "
        << 1 - deeper << "'s material)";
  }
  r->reason = why.str();
}

}  // namespace

RelationSummary judge_relation(const Backend& backend, const Eigen::Matrix3Xf& cloud0,
                              const Eigen::Matrix3Xf& cloud1, const RelationOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw OptionsError(why);
  // The bounded searches reach at most this far beyond the sampling gap.
  const double reach = std::max({options.contact_distance, options.support_radius,
                                 options.plausibility.contact_tolerance});
  SceneModels m(cloud0, cloud1, backend, options.sampling, reach);
  const Eigen::Matrix3Xf* const clouds[2] = {&cloud0, &cloud1};
  RelationSummary r;
  r.options = options;
  r.ground_z = m.ground_z();

  std::vector<Eigen::Vector2d> hulls[2];
  std::vector<Eigen::Index> bands[2];
  for (int i = 0; i < 2; ++i) {
    r.objects[i] = judge_object(backend, m, i, *clouds[i], r.ground_z, options, &bands[i], &hulls[i]);
  }

  r.min_distance = min_distance(m, clouds, reach);
  r.surface_gap = surface_gap(m, clouds, r.min_distance, options);
  r.contact = r.surface_gap <= options.contact_distance;

  // Physical plausibility; its interpenetration rules out "inside".
  r.plausibility = assess_plausibility(m, backend, options.plausibility);

  for (int i = 0; i < 2; ++i) {
    const BandCounts counts = count_band_over(backend, m, i, *clouds[i], bands[i], hulls[1 - i], options);
    r.pair[i] = judge_pair(counts, bands[i].size(), i, r, options);
  }

  decide_relation(options, &r);
  return r;
}

}  // namespace relation

RelationSummary judge_relation(const Eigen::Matrix3Xf& cloud0, const Eigen::Matrix3Xf& cloud1,
                              const RelationOptions& options) {
  return relation::judge_relation(relation::library_backend(), cloud0, cloud1, options);
}

RelationSummary judge_relation(const Scene& scene, const RelationOptions& options) {
  scene.validate();
  return judge_relation(scene.world_points(0), scene.world_points(1), options);
}

std::string RelationSummary::BriefReport() const {
  std::ostringstream s;
  s << relation_name(relation);
  if (base >= 0) s << " (base: object " << base << ")";
  s << ": " << reason;
  return s.str();
}

std::string RelationSummary::FullReport() const {
  std::ostringstream s;
  const RelationOptions& o = options;
  s << "relation: " << relation_name(relation) << "\n";
  s << "base: " << base << "\n";
  s << "reason: " << reason << "\n";
  s << "ground_z: " << ground_z << "\n";
  s << "min_distance: " << min_distance << ", surface_gap: " << surface_gap << " (contact if <= "
    << o.contact_distance << ")\n";
  s << "contact: " << (contact ? "yes" : "no") << "\n";
  for (int i = 0; i < 2; ++i) {
    const ObjectPredicates& p = objects[i];
    const PairPredicates& q = pair[i];
    s << "object " << i << ": points " << p.num_points << ", spacing " << p.spacing << " (sampling gap "
      << p.sampling_gap << "), z " << p.lowest_z << " .. " << p.highest_z << ", on_ground "
      << (p.on_ground ? "yes" : "no") << " (lowest - ground <= " << o.ground_tolerance << " + spacing)\n";
    s << "  tilt " << p.tilt_deg << " deg" << (p.isotropic ? " (isotropic: undetermined)" : "")
      << ", bottom_spread " << p.bottom_spread << " (flat if >= " << o.flat_face_spread << "), tilted "
      << (p.tilted ? "yes" : "no") << " (tilt >= " << o.tilt_threshold_deg << " and not flat)\n";
    s << "  w.r.t. object " << 1 - i << ": supported_share " << q.supported_share << " (radius "
      << o.support_radius << "), footprint_share " << q.footprint_share << ", depth_below_top "
      << q.depth_below_top << ", rests_on " << (q.rests_on ? "yes" : "no") << ", inside "
      << (q.inside ? "yes" : "no") << " (depth >= " << o.inside_depth << ", footprint >= " << o.inside_footprint
      << ", support >= " << o.inside_support << ")\n";
  }
  s << "thresholds: corner_overhang " << o.corner_overhang << ", adjacency_distance " << o.adjacency_distance
    << ", bottom_band " << o.bottom_band << ", isotropy_ratio " << o.isotropy_ratio << "\n";
  s << "sampling: gap_factor " << o.sampling.gap_factor << ", plane_neighbours " << o.sampling.plane_neighbours
    << ", voxel_factor " << o.sampling.voxel_factor << ", max_voxels_per_axis " << o.sampling.max_voxels_per_axis
    << "\n";
  s << "plausibility:\n" << plausibility.FullReport();
  return s.str();
}

}  // namespace spatialrel
