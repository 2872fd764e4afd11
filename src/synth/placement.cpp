#include "synth/placement.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "relation/hull2d.hpp"
#include "spatialrel/error.hpp"

namespace spatialrel::synth {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDeg = M_PI / 180.0;

Eigen::Matrix3d rot_z(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).matrix(); }

// Rotation that tips +z by `angle` towards the horizontal unit vector `towards`.
Eigen::Matrix3d tilt_towards(const Eigen::Vector3d& towards, double angle) {
  return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ().cross(towards).normalized()).matrix();
}

Eigen::Vector3d horizontal(double a) { return {std::cos(a), std::sin(a), 0.0}; }

double world_min_z(const PreparedObject& o, const Eigen::Isometry3d& pose) {
  return (pose.linear().row(2) * o.vertices).minCoeff() + pose.translation().z();
}
double world_max_z(const PreparedObject& o, const Eigen::Isometry3d& pose) {
  return (pose.linear().row(2) * o.vertices).maxCoeff() + pose.translation().z();
}

// Distance from `p` (object frame) to the object's bounding box.
double box_distance(const ObjectModel& m, const Eigen::Vector3d& p) {
  return (p.cwiseAbs() - m.half_extent).cwiseMax(0.0).norm();
}

// A stable resting rotation: upright, or (boxes that may lie) on a side face:
// a mesh from a file in one of the side rests the simulation found for it
// (ObjectModel::lying), a catalogue box on one turned 90 degrees.
Eigen::Matrix3d resting_rotation(const ObjectModel& m, bool allow_lying, Rng& rng) {
  if (!allow_lying || !m.can_lie || rng.chance(0.5)) return Eigen::Matrix3d::Identity();
  if (!m.lying.empty()) return m.lying[static_cast<std::size_t>(rng.index(static_cast<int>(m.lying.size())))];
  const Eigen::Vector3d axis = rng.chance(0.5) ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return Eigen::AngleAxisd(M_PI / 2, axis).matrix();
}

// Pose with rotation r whose lowest point is at z = ground and whose origin
// is at xy.
Eigen::Isometry3d standing_pose(const PreparedObject& o, const Eigen::Matrix3d& r,
                                const Eigen::Vector2d& xy, double ground) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = r;
  pose.translation() << xy, ground - (r.row(2) * o.vertices).minCoeff();
  return pose;
}

double xy_radius(const PreparedObject& o) { return o.model->half_extent.norm(); }

}  // namespace

bool can_be_base(Relation relation, const ObjectModel& m) {
  switch (relation) {
    case Relation::kOnTop:
    case Relation::kOnTopCorner: return m.flat_top;
    case Relation::kInside: return m.container;
    case Relation::kInsideInclined: return m.container && 2 * m.half_extent.z() >= 0.045;
    case Relation::kInclined: return 2 * m.half_extent.z() >= 0.09;
    case Relation::kNone: return false;
    default: return true;
  }
}

bool can_be_other(Relation relation, const ObjectModel& m) {
  switch (relation) {
    case Relation::kInsideInclined:
    case Relation::kInclined: return m.elongated;
    case Relation::kNone: return false;
    default: return true;
  }
}

PreparedObject::PreparedObject(const ObjectModel& m, double spacing)
    : model(&m), collider(m.parts) {
  std::vector<Eigen::Vector3d> points;
  Eigen::Index num_vertices = 0;
  for (const auto& part : m.parts) num_vertices += part.vertices.cols();
  vertices.resize(3, num_vertices);
  Eigen::Index at = 0;
  double volume = 0.0;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  Rng rng(0x5eed);
  for (int k = 0; k < static_cast<int>(m.parts.size()); ++k) {
    const TriangleMesh& part = m.parts[k];
    std::vector<Eigen::Vector3d> candidates;
    vertices.middleCols(at, part.vertices.cols()) = part.vertices;
    at += part.vertices.cols();
    for (Eigen::Index f = 0; f < part.faces.cols(); ++f) {
      const Eigen::Vector3d a = part.vertices.col(part.faces(0, f));
      const Eigen::Vector3d b = part.vertices.col(part.faces(1, f));
      const Eigen::Vector3d c = part.vertices.col(part.faces(2, f));
      // Centre of mass from signed tetrahedra (origin, a, b, c).
      const double v = a.dot(b.cross(c)) / 6.0;
      volume += v;
      moment += v * (a + b + c) / 4.0;
      // Check points: the vertices, points along every edge at `spacing`
      // (each shared edge once: from its lower to its higher index) and
      // interior points drawn uniformly by area at one per spacing^2, from a
      // fixed stream so the points are the same every run.
      const Eigen::Vector3i face = part.faces.col(f);
      const Eigen::Vector3d corners[3] = {a, b, c};
      for (int e = 0; e < 3; ++e) {
        if (face[e] > face[(e + 1) % 3]) continue;
        const Eigen::Vector3d& p0 = corners[e];
        const Eigen::Vector3d& p1 = corners[(e + 1) % 3];
        const int steps = std::max(1, static_cast<int>(std::ceil((p1 - p0).norm() / spacing)));
        for (int i = 0; i < steps; ++i) candidates.push_back(p0 + (p1 - p0) * (static_cast<double>(i) / steps));
      }
      const double area = 0.5 * (b - a).cross(c - a).norm();
      const double expected = area / (spacing * spacing);
      int count = static_cast<int>(expected);
      if (rng.uniform() < expected - count) ++count;
      for (int i = 0; i < count; ++i) {
        double u = rng.uniform(), v = rng.uniform();
        if (u + v > 1) {
          u = 1 - u;
          v = 1 - v;
        }
        candidates.push_back(a + u * (b - a) + v * (c - a));
      }
    }
    for (Eigen::Index i = 0; i < part.vertices.cols(); ++i) candidates.push_back(part.vertices.col(i));
    for (const Eigen::Vector3d& p : candidates) {
      bool buried = false;
      for (int other = 0; other < static_cast<int>(m.parts.size()) && !buried; ++other) {
        buried = other != k && collider.contains_in_part(p, other);
      }
      if (!buried) points.push_back(p);
    }
  }
  check_points.resize(3, static_cast<Eigen::Index>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) check_points.col(i) = points[i];
  SPATIALREL_CHECK(volume > 0, "a catalogue mesh has non-positive volume: " + m.name);
  centre_of_mass = moment / volume;
}

SceneSampler::SceneSampler(const std::vector<ObjectModel>& catalog, const PlacementOptions& options)
    : options_(options) {
  objects_.reserve(catalog.size());
  for (int i = 0; i < static_cast<int>(catalog.size()); ++i) {
    const ObjectModel& m = catalog[i];
    objects_.emplace_back(m, options.check_spacing);
    all_.push_back(i);
    if (can_be_base(Relation::kOnTop, m)) flat_tops_.push_back(i);
    if (can_be_base(Relation::kInside, m)) containers_.push_back(i);
    if (can_be_base(Relation::kInsideInclined, m)) deep_containers_.push_back(i);
    if (can_be_other(Relation::kInclined, m)) leaners_.push_back(i);
    if (can_be_base(Relation::kInclined, m)) tall_.push_back(i);
  }
}

double SceneSampler::travel(const PreparedObject& fixed, const Eigen::Isometry3d& fixed_pose,
                            const PreparedObject& moving, const Eigen::Isometry3d& moving_pose,
                            const Eigen::Vector3d& dir) const {
  // Rays from each object's check points along the motion (relative to the
  // other) find the first contact; both directions are needed, since a
  // vertex of either object may touch a face of the other first.
  double best = kInf;
  auto cast = [&](const PreparedObject& from, const Eigen::Isometry3d& from_pose,
                  const PreparedObject& to, const Eigen::Isometry3d& to_pose,
                  const Eigen::Vector3d& d) {
    // Cheap rejection: the target's world box projected onto the plane
    // across the motion and onto the motion axis.
    const Eigen::Vector3d u = d.unitOrthogonal(), v = d.cross(u);
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(kInf), hi = -lo;
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d corner(c & 1 ? 1 : -1, c & 2 ? 1 : -1, c & 4 ? 1 : -1);
      const Eigen::Vector3d w = to_pose * corner.cwiseProduct(to.model->half_extent);
      const Eigen::Vector3d q(w.dot(u), w.dot(v), w.dot(d));
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
    const Eigen::Isometry3d world_to_target = to_pose.inverse();
    const Eigen::Vector3d local_dir = to_pose.linear().transpose() * d;
    const Eigen::Matrix3Xd world = from_pose * from.check_points;
    for (Eigen::Index i = 0; i < world.cols(); ++i) {
      const Eigen::Vector3d p = world.col(i);
      const double pu = p.dot(u), pv = p.dot(v);
      if (pu < lo.x() || pu > hi.x() || pv < lo.y() || pv > hi.y() || p.dot(d) > hi.z()) continue;
      best = std::min(best, to.collider.ray_distance(world_to_target * p, local_dir));
    }
  };
  cast(moving, moving_pose, fixed, fixed_pose, dir);
  cast(fixed, fixed_pose, moving, moving_pose, -dir);
  return best;
}

double SceneSampler::overhang(const PreparedObject& lower, const Eigen::Isometry3d& lower_pose,
                              const PreparedObject& upper, const Eigen::Isometry3d& upper_pose) const {
  const Eigen::Matrix3Xd world = upper_pose * upper.check_points;
  const double bottom = world.row(2).minCoeff();
  const Eigen::Isometry3d to_lower = lower_pose.inverse();
  int total = 0, unsupported = 0;
  for (Eigen::Index i = 0; i < world.cols(); ++i) {
    if (world(2, i) > bottom + 0.001) continue;
    ++total;
    const Eigen::Vector3d p = to_lower * Eigen::Vector3d(world.col(i));
    if (lower.collider.surface_distance(p) > options_.gap + 0.001) ++unsupported;
  }
  return total > 0 ? static_cast<double>(unsupported) / total : 1.0;
}

double SceneSampler::min_gap(const Placement& pl, double limit) const {
  double best = limit;
  auto scan = [&](const PreparedObject& from, const Eigen::Isometry3d& from_pose,
                  const PreparedObject& to, const Eigen::Isometry3d& to_pose) {
    const Eigen::Matrix3Xd local = (to_pose.inverse() * from_pose) * from.check_points;
    for (Eigen::Index i = 0; i < local.cols(); ++i) {
      const Eigen::Vector3d p = local.col(i);
      if (box_distance(*to.model, p) >= best) continue;
      best = std::min(best, to.collider.surface_distance(p));
    }
  };
  scan(objects_[pl.other], pl.other_pose, objects_[pl.base], pl.base_pose);
  scan(objects_[pl.base], pl.base_pose, objects_[pl.other], pl.other_pose);
  return best;
}

namespace {

// Support of object `x` (see placement.hpp): contacts with the ground and
// with the other object `y`.
bool is_supported(const PreparedObject& x, const Eigen::Isometry3d& x_pose, const PreparedObject& y,
                  const Eigen::Isometry3d& y_pose, double ground, const PlacementOptions& o) {
  const double tol = o.contact_tolerance;
  const Eigen::Matrix3Xd world = x_pose * x.check_points;
  const Eigen::Isometry3d to_y = y_pose.inverse();
  const Eigen::Vector3d com = x_pose * x.centre_of_mass;
  std::vector<Eigen::Vector2d> on_ground, all, below;
  bool leaning_contact = false;
  for (Eigen::Index i = 0; i < world.cols(); ++i) {
    const Eigen::Vector3d p = world.col(i);
    bool contact = false;
    if (p.z() <= ground + tol) {
      on_ground.push_back(p.head<2>());
      contact = true;
    } else {
      const Eigen::Vector3d q = to_y * p;
      if (box_distance(*y.model, q) <= tol && y.collider.surface_distance(q) <= tol) {
        contact = true;
        if (p.z() >= com.z()) leaning_contact = true;
      }
    }
    if (!contact) continue;
    all.push_back(p.head<2>());
    if (p.z() < com.z()) below.push_back(p.head<2>());
  }
  const Eigen::Vector2d c = com.head<2>();
  if (relation::signed_distance_to_hull(relation::convex_hull(on_ground), c) >= o.com_margin) return true;
  if (relation::signed_distance_to_hull(relation::convex_hull(all), c) < o.com_margin) return false;
  if (relation::signed_distance_to_hull(relation::convex_hull(below), c) >= o.com_margin) return true;
  return leaning_contact;
}

}  // namespace

PlausibilitySummary SceneSampler::check(const Placement& pl) const {
  PlausibilitySummary r;
  const PreparedObject& a = objects_[pl.base];
  const PreparedObject& b = objects_[pl.other];
  r.ground_z = std::min(world_min_z(a, pl.base_pose), world_min_z(b, pl.other_pose));
  r.intersects = a.collider.intersects(b.collider, pl.base_pose.inverse() * pl.other_pose);
  r.min_gap = min_gap(pl, 0.3);
  r.supported[0] = is_supported(a, pl.base_pose, b, pl.other_pose, r.ground_z, options_);
  r.supported[1] = is_supported(b, pl.other_pose, a, pl.base_pose, r.ground_z, options_);
  if (r.intersects) {
    r.problem = "the meshes intersect";
  } else if (!r.supported[0]) {
    r.problem = "object '" + a.model->name + "' is not supported";
  } else if (!r.supported[1]) {
    r.problem = "object '" + b.model->name + "' is not supported";
  }
  r.plausible = r.problem.empty();
  return r;
}

bool SceneSampler::try_sample(Relation relation, Rng& rng, Placement* out, std::string* failure) const {
  auto fail = [&](const std::string& why) {
    if (failure) *failure = why;
    return false;
  };
  auto pick = [&](const std::vector<int>& from) { return from[rng.index(static_cast<int>(from.size()))]; };
  const auto [bases, others] = eligible(relation);
  const int base = pick(*bases);
  const int other = pick(*others);
  if (base == other) return fail("same object twice");
  return try_place(relation, base, other, rng, out, failure);
}

std::pair<const std::vector<int>*, const std::vector<int>*> SceneSampler::eligible(Relation relation) const {
  switch (relation) {
    case Relation::kOnTop:
    case Relation::kOnTopCorner: return {&flat_tops_, &all_};
    case Relation::kInside: return {&containers_, &all_};
    case Relation::kInsideInclined: return {&deep_containers_, &leaners_};
    case Relation::kInclined: return {&tall_, &leaners_};
    default: return {&all_, &all_};
  }
}

bool SceneSampler::can_place(Relation relation, int base, int other) const {
  if (relation == Relation::kNone || base == other) return false;
  const auto [bases, others] = eligible(relation);
  return std::find(bases->begin(), bases->end(), base) != bases->end() &&
         std::find(others->begin(), others->end(), other) != others->end();
}

std::string SceneSampler::why_impossible(Relation relation) const {
  if (relation == Relation::kNone) return "not a class";
  const auto [bases, others] = eligible(relation);
  for (int b : *bases) {
    for (int o : *others) {
      if (b != o) return "";
    }
  }
  const char* base_need = "";
  switch (relation) {
    case Relation::kOnTop:
    case Relation::kOnTopCorner: base_need = "has a flat top"; break;
    case Relation::kInside: base_need = "is a container"; break;
    case Relation::kInsideInclined: base_need = "is a container at least 4.5 cm deep"; break;
    case Relation::kInclined: base_need = "is at least 9 cm high"; break;
    default: base_need = "exists"; break;
  }
  const bool leaning = relation == Relation::kInsideInclined || relation == Relation::kInclined;
  if (bases->empty()) return std::string("no object ") + base_need;
  if (others->empty()) return leaning ? "no object is elongated enough to lean" : "fewer than two objects";
  // Both lists hold the same single object.
  return "the only object that " + std::string(base_need) + " (" + objects_[bases->front()].model->name +
         ") is also the only one that could " + (leaning ? "lean on it" : "go with it");
}

namespace {

bool fail_with(std::string* why, const char* reason) {
  *why = reason;
  return false;
}

// One placement attempt of `other` in `relation` to `base`, in the making:
// the base standing at the origin (stand_base), the other object's rotation
// and its extent in the base's yaw frame (orient_other), then its position
// as the relation needs (place_on_top, place_inside, slide_in).
struct Draft {
  Relation relation = Relation::kNone;
  Placement pl;
  const PreparedObject* a = nullptr;  // the base
  const PreparedObject* b = nullptr;  // the other object
  double yaw_a = 0.0;                 // the base's yaw
  Eigen::Matrix3d rest_a = Eigen::Matrix3d::Identity();  // its resting rotation, before the yaw
  double a_top = 0.0;                 // the base's highest point (m)
  bool tilted = false;                // a leaning class
  Eigen::Matrix3d r_b = Eigen::Matrix3d::Identity();  // the other object's rotation
  Eigen::Vector3d out_dir = Eigen::Vector3d::Zero();   // horizontal: where a sliding object starts
  Eigen::Vector3d lean_dir = Eigen::Vector3d::Zero();  // horizontal: where a tilted object leans
  // The other object in the base's yaw frame: its vertices, the half sides
  // and centre of their horizontal box around its origin, and their largest
  // horizontal distance from its origin.
  Eigen::Matrix3Xd in_a;
  Eigen::Vector2d half_a = Eigen::Vector2d::Zero(), centre_a = Eigen::Vector2d::Zero();
  double radius_b = 0.0;
};

// The base stands on the ground (z = 0) at the origin with a random yaw,
// upright or - where it carries or neighbours the other object - possibly
// lying.
void stand_base(Draft* d, Rng& rng) {
  const Relation relation = d->relation;
  const bool base_may_lie = relation == Relation::kOnTop || relation == Relation::kOnTopCorner ||
                            relation == Relation::kNextTo || relation == Relation::kTouching;
  d->yaw_a = rng.angle();
  d->rest_a = resting_rotation(*d->a->model, base_may_lie, rng);
  const Eigen::Matrix3d r_a = rot_z(d->yaw_a) * d->rest_a;
  d->pl.base_pose = standing_pose(*d->a, r_a, Eigen::Vector2d::Zero(), 0.0);
  d->a_top = world_max_z(*d->a, d->pl.base_pose);
}

// The other object's rotation: resting (upright or lying) with a random
// yaw, and for the leaning classes tipped by the tilt angle towards the
// lean direction. Next to, touching and inclined start out in `out_dir` and
// slide in; an inclined object leans back towards the base. Inside a
// rectangular container, half of the objects are turned square to it (so
// that boxes fit), with a little play. Then its extent in the base's yaw
// frame (Draft::in_a).
void orient_other(const PlacementOptions& o, Draft* d, Rng& rng) {
  const ObjectModel& am = *d->a->model;
  const ObjectModel& bm = *d->b->model;
  const double yaw_a = d->yaw_a;
  const bool square = d->relation == Relation::kInside && !am.round && rng.chance(0.5);
  const double yaw_b = square ? yaw_a + M_PI / 2 * rng.index(4) + rng.uniform(-0.15, 0.15) : rng.angle();
  const bool tilted = d->relation == Relation::kInsideInclined || d->relation == Relation::kInclined;
  const Eigen::Matrix3d rest_b = resting_rotation(bm, !tilted, rng);
  Eigen::Matrix3d r_b = rot_z(yaw_b) * rest_b;
  const Eigen::Vector3d out_dir = horizontal(rng.angle());
  const Eigen::Vector3d lean_dir = d->relation == Relation::kInclined ? Eigen::Vector3d(-out_dir)
                                                                      : horizontal(rng.angle());
  if (tilted) {
    const bool plate = bm.family == Family::kPlate;
    const double tilt = plate ? rng.uniform(o.plate_tilt_min_deg, o.plate_tilt_max_deg)
                              : rng.uniform(o.tilt_min_deg, o.tilt_max_deg);
    r_b = tilt_towards(lean_dir, tilt * kDeg) * r_b;
  }
  Eigen::Matrix3Xd in_a = rot_z(-yaw_a) * r_b * d->b->vertices;
  const Eigen::Vector2d lo_a = in_a.topRows(2).rowwise().minCoeff(), hi_a = in_a.topRows(2).rowwise().maxCoeff();
  d->tilted = tilted;
  d->r_b = r_b;
  d->out_dir = out_dir;
  d->lean_dir = lean_dir;
  d->half_a = (hi_a - lo_a) / 2;
  d->centre_a = (hi_a + lo_a) / 2;
  d->radius_b = in_a.topRows(2).colwise().norm().maxCoeff();
  d->in_a = std::move(in_a);
}

// Puts the other object 2 cm above the base's top with its origin at `xy`
// and drops it until it touches the base, stopping `gap` short.
bool drop_onto_base(const SceneSampler& s, const Eigen::Vector2d& xy, Draft* d, std::string* why) {
  Placement& pl = d->pl;
  pl.other_pose = standing_pose(*d->b, d->r_b, xy, d->a_top + 0.02);
  const double drop = s.travel(*d->a, pl.base_pose, *d->b, pl.other_pose, -Eigen::Vector3d::UnitZ());
  if (!std::isfinite(drop)) return fail_with(why, "dropped past the base");
  pl.other_pose.translation().z() -= drop - s.options().gap;
  return true;
}

// "On top": the other object's origin in the base's yaw frame, anywhere
// its whole footprint stays on the top face (half sides `top_half`).
bool on_top_offset(const Draft& d, const Eigen::Vector3d& top_half, Rng& rng, Eigen::Vector2d* offset,
                   std::string* why) {
  if (d.a->model->round) {
    const double room = top_half.x() - d.radius_b;
    if (room < 0) return fail_with(why, "too wide for the top");
    const double r = room * std::sqrt(rng.uniform()), t = rng.angle();
    *offset << r * std::cos(t), r * std::sin(t);
  } else {
    const Eigen::Vector2d room = top_half.head<2>() - d.half_a;
    if (room.minCoeff() < 0) return fail_with(why, "too wide for the top");
    *offset << rng.uniform(-1, 1) * room.x(), rng.uniform(-1, 1) * room.y();
    *offset -= d.centre_a;
  }
  return true;
}

// "On top at the corner": the other object's origin in the base's yaw
// frame, towards an edge or (half of the time) a corner of the top face,
// then inwards by part of the other object's half width, so that part of it
// overhangs.
Eigen::Vector2d corner_offset(const Draft& d, const Eigen::Vector3d& top_half, Rng& rng) {
  const bool round = d.a->model->round;
  double psi = rng.angle();
  if (!round && rng.chance(0.5)) {
    psi = std::atan2((rng.chance(0.5) ? 1 : -1) * top_half.y(),
                     (rng.chance(0.5) ? 1 : -1) * top_half.x()) + rng.uniform(-0.15, 0.15);
  }
  // rho: distance from the centre to the edge of the top face along psi.
  const double c = std::cos(psi), s = std::sin(psi);
  const double rho = round ? top_half.x()
                           : std::min(top_half.x() / std::max(std::abs(c), 1e-9),
                                      top_half.y() / std::max(std::abs(s), 1e-9));
  // Overhang of a footprint of half width w along psi whose centre is
  // `inward` inside the edge: about (w - inward) / 2w along one axis,
  // more at a corner; stable while the centre of mass is supported.
  const double w = (Eigen::RowVector2d(c, s) * d.in_a.topRows(2)).maxCoeff();
  const double inward = rng.uniform(0.0, 0.55) * w;
  Eigen::Vector2d offset;
  offset << (rho - inward) * c, (rho - inward) * s;
  return offset;
}

// "On top" and "on top at the corner": dropped onto the top face, which it
// must land on (not on something lower), with no overhang or an overhang
// share within [corner_overhang_min, corner_overhang_max].
bool place_on_top(const SceneSampler& s, Draft* d, Rng& rng, std::string* why) {
  const PlacementOptions& o = s.options();
  // The base's top face in its yaw frame: the bounding box of its resting
  // pose (boxes, cans - both have flat tops filling the box).
  const Eigen::Vector3d top_half = (d->rest_a * d->a->model->half_extent).cwiseAbs();
  Eigen::Vector2d offset;
  if (d->relation == Relation::kOnTop) {
    if (!on_top_offset(*d, top_half, rng, &offset, why)) return false;
  } else {
    offset = corner_offset(*d, top_half, rng);
  }
  const Eigen::Vector2d xy = Eigen::Rotation2Dd(d->yaw_a) * offset;
  if (!drop_onto_base(s, xy, d, why)) return false;
  const Placement& pl = d->pl;
  if (world_min_z(*d->b, pl.other_pose) > d->a_top + o.gap + 0.001) {
    return fail_with(why, "did not land on the top face");
  }
  const double over = s.overhang(*d->a, pl.base_pose, *d->b, pl.other_pose);
  if (d->relation == Relation::kOnTop && over > 0.0) return fail_with(why, "overhangs");
  if (d->relation == Relation::kOnTopCorner && (over < o.corner_overhang_min || over > o.corner_overhang_max)) {
    return fail_with(why, "overhang out of range");
  }
  return true;
}

// "Inside" and "inside inclined": dropped onto the container's floor,
// somewhere it fits - upright: the footprint within the flat floor; tilted:
// the footprint within the opening, near its centre, then slid along the
// lean until its top meets the wall.
bool place_inside(const SceneSampler& s, Draft* d, Rng& rng, std::string* why) {
  const PlacementOptions& o = s.options();
  const ObjectModel& am = *d->a->model;
  Placement& pl = d->pl;
  const bool tilted = d->tilted;
  const double floor = pl.base_pose.translation().z() + am.floor_z;
  const Eigen::Vector2d bound = tilted ? am.opening_half : am.floor_half;
  const double play = tilted ? 0.3 : 1.0;
  Eigen::Vector2d offset;
  if (am.round) {
    const double room = bound.x() - (tilted ? d->half_a.maxCoeff() : d->radius_b);
    if (room < 0) return fail_with(why, "does not fit the container");
    const double r = play * room * std::sqrt(rng.uniform()), t = rng.angle();
    offset << r * std::cos(t), r * std::sin(t);
  } else {
    const Eigen::Vector2d room = bound - d->half_a;
    if (room.minCoeff() < 0) return fail_with(why, "does not fit the container");
    offset << play * rng.uniform(-1, 1) * room.x(), play * rng.uniform(-1, 1) * room.y();
  }
  offset -= d->centre_a;
  offset += tilted ? am.opening_centre : am.floor_centre;
  const Eigen::Vector2d xy = Eigen::Rotation2Dd(d->yaw_a) * offset;
  if (!drop_onto_base(s, xy, d, why)) return false;
  if (world_min_z(*d->b, pl.other_pose) > floor + o.gap + 0.001) return fail_with(why, "caught above the floor");
  if (tilted) {
    const double slide = s.travel(*d->a, pl.base_pose, *d->b, pl.other_pose, d->lean_dir);
    if (!std::isfinite(slide)) return fail_with(why, "slid past");
    pl.other_pose.translation() += (slide - o.gap) * d->lean_dir;
  }
  return true;
}

// "Next to", "touching" and "inclined": the other object starts far out
// along `out_dir` on the ground and slides in until it touches the base,
// then backs off to `gap` (next to: a random gap in
// [next_to_gap_min, next_to_gap_max], and no point of either object nearer
// the other than next_to_gap_min).
bool slide_in(const SceneSampler& s, Draft* d, Rng& rng, std::string* why) {
  const PlacementOptions& o = s.options();
  Placement& pl = d->pl;
  const double far = xy_radius(*d->a) + xy_radius(*d->b) + o.next_to_gap_max + 0.05;
  // Slide 0.1 mm above the ground: rays along the ground plane would
  // graze both bottom faces, where intersection points are ill-conditioned.
  pl.other_pose = standing_pose(*d->b, d->r_b, (far * d->out_dir).head<2>(), 1e-4);
  const double slide = s.travel(*d->a, pl.base_pose, *d->b, pl.other_pose, -d->out_dir);
  pl.other_pose.translation().z() -= 1e-4;
  if (!std::isfinite(slide)) return fail_with(why, "slid past");
  double stop = o.gap;
  if (d->relation == Relation::kNextTo) stop = rng.uniform(o.next_to_gap_min, o.next_to_gap_max);
  if (slide < stop) return fail_with(why, "too close at the start");
  pl.other_pose.translation() -= (slide - stop) * d->out_dir;
  if (d->relation == Relation::kNextTo) {
    const double g = s.min_gap(pl, o.next_to_gap_max + 0.05);
    if (g < o.next_to_gap_min) return fail_with(why, "gap below the minimum");
  }
  return true;
}

}  // namespace

bool SceneSampler::try_place(Relation relation, int base, int other, Rng& rng, Placement* out,
                             std::string* failure) const {
  auto fail = [&](const std::string& why) {
    if (failure) *failure = why;
    return false;
  };
  if (base < 0 || other < 0 || base >= num_objects() || other >= num_objects()) {
    return fail("object index out of range");
  }
  if (!can_place(relation, base, other)) {
    return fail("'" + objects_[static_cast<std::size_t>(base)].model->name + "' and '" +
                objects_[static_cast<std::size_t>(other)].model->name + "' cannot show '" +
                relation_name(relation) + "' in these roles");
  }
  Draft d;
  d.relation = relation;
  d.pl.base = base;
  d.pl.other = other;
  d.a = &objects_[d.pl.base];
  d.b = &objects_[d.pl.other];
  stand_base(&d, rng);
  orient_other(options_, &d, rng);
  std::string why;
  bool placed = false;
  switch (relation) {
    case Relation::kOnTop:
    case Relation::kOnTopCorner: placed = place_on_top(*this, &d, rng, &why); break;
    case Relation::kInside:
    case Relation::kInsideInclined: placed = place_inside(*this, &d, rng, &why); break;
    case Relation::kNextTo:
    case Relation::kTouching:
    case Relation::kInclined: placed = slide_in(*this, &d, rng, &why); break;
    case Relation::kNone: return fail("no relation");
  }
  if (!placed) return fail(why);
  // The base at the origin and write-precision poses (quantize_pose), so
  // that the physics is checked on exactly what a reader gets back.
  Placement& pl = d.pl;
  pl.other_pose.translation() -= pl.base_pose.translation();
  pl.base_pose.translation().setZero();
  pl.base_pose = quantize_pose(pl.base_pose);
  pl.other_pose = quantize_pose(pl.other_pose);
  const PlausibilitySummary report = check(pl);
  if (!report.plausible) return fail(report.problem.c_str());
  *out = pl;
  return true;
}

Eigen::Isometry3d quantize_pose(const Eigen::Isometry3d& pose) {
  Eigen::Quaterniond q(pose.linear());
  if (q.w() < 0) q.coeffs() *= -1;
  Eigen::Vector4d wxyz(q.w(), q.x(), q.y(), q.z());
  wxyz = (wxyz * 1e7).array().round() / 1e7;
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = Eigen::Quaterniond(wxyz[0], wxyz[1], wxyz[2], wxyz[3]).normalized().toRotationMatrix();
  out.translation() = (pose.translation() * 1e6).array().round() / 1e6;
  return out;
}

}  // namespace spatialrel::synth
