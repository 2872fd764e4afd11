// The relation oracle: explicit geometric predicates that name the spatial
// relation between two objects given only their points in the world frame
// (z up, gravity along -z; docs/method.md §1). It labels the procedural dataset's scenes
// independently of how they were made, and it judges imitation results, so it
// must work on any two shapes - boxes, bottles, a teapot - not only on the
// objects the generator builds, and at any reasonable sampling density.
// docs/oracle.md explains every threshold and where the oracle is unsure.
//
// Sampling. Each cloud's spacing is measured (median nearest-neighbour
// distance); thresholds about sampling follow it, thresholds about geometry
// stay in metres. Distances to a cloud's surface are estimated from local
// plane fits, not from the nearest sample alone, so they do not grow when a
// cloud gets sparser. Each cloud also gets a solid model (a voxel grid whose
// exterior is flood-filled from outside) that tells a closed object's
// material from a container's cavity.
//
// The predicates, all computed from the two clouds alone:
//   * ground: the lowest point of the scene; an object stands on the ground
//     when its own lowest point is within `ground_tolerance` (plus its
//     spacing) of it.
//   * contact: the estimated gap between the two surfaces is at most
//     `contact_distance`.
//   * support from below: the "bottom band" of an object (its points within
//     `bottom_band` of its lowest point) and the share of that band that lies
//     over the other's footprint within `support_radius` of its surface (the
//     rest is the overhang).
//   * containment: an object's bottom band lies inside the other's convex
//     footprint (xy), below the other's top by at least `inside_depth`, rests
//     on the other (the container's floor, so its lowest point is not below
//     the other's bottom band; supported by it, or carried by it alone, as a
//     flat bottom on a curved floor is), and neither object reaches into
//     the other's material (a can sunk into a closed box is not inside it).
//   * tilt w.r.t. gravity: the smallest angle between z and the object's
//     principal axes (PCA of its points; symmetric axis pairs count as a
//     plane), and whether the object rests on a flat horizontal face; for
//     leaning on the other, an object tilted that far which the
//     plausibility check finds held up by the other counts as tilted too.
//   * horizontal adjacency: both objects on the ground, not in contact, and
//     their closest points at most `adjacency_distance` apart.
//
// judge_relation() also reports what makes a scene physically implausible
// (RelationSummary::plausibility): interpenetration, a floating object, an
// object balanced on an edge or a corner. The physical check for users is
// assess_feasibility (feasibility.hpp), which is stricter.
//
// Relations are symmetric in the object order (training swaps the order at
// random, docs/method.md §6); the report names which object is the base.
#pragma once

#include <array>
#include <string>

#include <Eigen/Core>

#include "spatialrel/scene.hpp"

namespace spatialrel {

// The relation classes. The integer values are the labels spatialrel_synth
// writes to labels.tsv; kNone is never a label.
enum class Relation : int {
  kNone = -1,          // none of the classes below fits
  kOnTop = 0,          // one object rests on top of the other, fully supported
  kOnTopCorner = 1,    // on top, but overhanging the base's edge or corner
  kInside = 2,         // one object stands inside the other (a container)
  kInsideInclined = 3, // inside, and tilted (leaning against the container)
  kNextTo = 4,         // both on the ground, apart, within adjacency distance
  kInclined = 5,       // one stands on the ground tilted, leaning on the other
  kTouching = 6,       // both upright on the ground, side by side in contact
};

constexpr int kNumRelations = 7;

// "on_top", "on_top_corner", "inside", "inside_inclined", "next_to",
// "inclined", "touching", "none".
const char* relation_name(Relation relation);
// Inverse of relation_name; throws OptionsError for an unknown name.
Relation relation_from_name(const std::string& name);
// Whether the relation has a base object (on top, on top at the corner,
// inside, inside inclined, inclined): its role-swapped scene shows another
// relation. next_to, touching and none are symmetric in the object order.
bool relation_has_base(Relation relation);

// How a cloud's sampling and solid are modelled (docs/oracle.md, "Sampling
// density" and "Solid models"). A cloud's spacing is the median distance
// from a point to its nearest other point.
struct SamplingOptions {
  // The sampling gap of a cloud: h = gap_factor x spacing, the distance
  // within which every point of the sampled surface is expected to have a
  // sample. For uniform random sampling at N points per area A the spacing
  // is about 0.47 sqrt(A / N), and about 1 % of the surface lies farther than
  // 2.5 spacings from the nearest sample; for grid-like sampling (a voxel
  // filter) the farthest is about 0.7 spacings. Distances estimated from the
  // nearest sample are uncertain by up to h.
  double gap_factor = 2.5;
  // Local plane fits use this many nearest points.
  int plane_neighbours = 10;
  // Solid model: voxel side = voxel_factor x spacing, but at least the
  // cloud's largest side / max_voxels_per_axis (bounds time and memory).
  // Three spacings put about two points of a flat surface into each voxel it
  // crosses; one voxel of dilation closes the remaining holes.
  double voxel_factor = 3.0;
  int max_voxels_per_axis = 128;

  bool IsValid(std::string* why) const;
};

struct PlausibilityOptions {
  // Interpenetration: one object reaches deeper than this into the other's
  // material (m).
  double max_penetration = 0.005;
  // A point touches the ground when it lies within contact_tolerance plus
  // the spacing of its cloud (or of the cloud that sets the ground, whichever
  // is larger) above the scene's lowest point: the lowest sample of an edge
  // or corner lies up to about one spacing above the true contact. It
  // touches the other object when its estimated distance to the other's
  // surface is within contact_tolerance (m).
  double contact_tolerance = 0.002;
  // An object rests on a face, not on an edge or a corner, when the standard
  // deviation of its support contacts (xy) along their narrower direction is
  // at least max(min_support_spread, support_spread_factor x t), t its ground
  // contact tolerance: a knife edge between two 45-degree faces gives a
  // contact strip of width 2 t, i.e. a deviation of 0.58 t.
  double min_support_spread = 0.003;
  double support_spread_factor = 0.8;
  // The centroid (xy) must lie at least this far inside the convex hull of
  // the support contacts (m); negative values allow an overhang.
  double com_margin = 0.0;

  bool IsValid(std::string* why) const;
};

// How one object is held, for the plausibility report.
struct SupportPredicates {
  bool on_ground = false;   // lowest point within the ground contact tolerance
  double ground_tolerance = 0.0;  // that tolerance for this object (m)
  int ground_contacts = 0;  // points touching the ground
  int object_contacts = 0;  // points of either object where the two touch
  // Contacts that carry weight: on the ground, or on the other object below
  // this object's centroid. Their spread (standard deviation along the
  // narrower xy direction, m) and the signed distance of the centroid (xy)
  // to their convex hull (positive inside, m).
  int carrying_contacts = 0;
  double support_spread = 0.0;
  double spread_threshold = 0.0;
  double com_margin = 0.0;
  // All contacts (carrying or not): the height between the lowest and the
  // highest (m), and the signed distance of the centroid (xy) to their convex
  // hull (m).
  double contact_height = 0.0;
  double lean_margin = 0.0;
  // Not stable, but held by carrying contacts and by the other object, with
  // the centroid (xy) within the ground tolerance of the hull of all
  // contacts: a bottle leaning on a box, a carton leaning in a tray.
  bool leaning = false;
  bool stable = false;  // carrying contacts spread out, centroid over them
};

struct PlausibilitySummary {
  // penetration_depth[i]: how deep object i reaches into object 1 - i's
  // material (m): the largest estimated distance to 1 - i's surface of a
  // point of i inside 1 - i's solid model; 0 when none is inside.
  std::array<double, 2> penetration_depth{{0.0, 0.0}};
  bool interpenetrating = false;  // either depth > max_penetration
  // Neither on the ground nor touching the other object.
  std::array<bool, 2> floating{{false, false}};
  // Held, but neither stable on its contacts nor leaning: resting on an edge
  // or a corner, or with its centroid outside the support.
  std::array<bool, 2> on_edge_or_corner{{false, false}};
  std::array<SupportPredicates, 2> support;
  // None of interpenetrating, floating, on_edge_or_corner.
  bool plausible = false;
  PlausibilityOptions options;

  // One line: plausible or the problems found.
  std::string BriefReport() const;
  // Every value and threshold, one per line.
  std::string FullReport() const;
};

struct RelationOptions {
  // Two objects touch when the estimated gap between their surfaces is at
  // most this (m). Gaps are estimated from local plane fits, so this is a
  // geometric tolerance, not a sampling allowance (the value is the one the
  // oracle had when it also had to cover the gaps between samples, so dense
  // clouds keep their verdicts); it stays below the smallest gap meant as
  // "apart" (2.5 cm in the generated data).
  double contact_distance = 0.008;
  // An object stands on the ground when its lowest point is within this of
  // the scene's lowest point, plus the larger spacing of its own cloud and
  // of the cloud that has that point (m).
  double ground_tolerance = 0.005;
  // Thickness of the bottom band: the points within this of an object's
  // lowest point form its resting face (m).
  double bottom_band = 0.004;
  // A bottom-band point is supported when its estimated distance to the
  // other object's surface is at most this (m).
  double support_radius = 0.006;
  // On top with an overhang share (unsupported part of the bottom band) at
  // or above this is "on top at the corner".
  double corner_overhang = 0.12;
  // Inside: the inner object's lowest point lies at least this far below the
  // container's highest point (m).
  double inside_depth = 0.006;
  // Inside: at least this share of the bottom band lies within the
  // container's convex footprint, and at least `inside_support` of it is
  // supported by the container.
  double inside_footprint = 0.8;
  double inside_support = 0.3;
  // Tilted: principal-axis tilt at or above this (degrees) and no flat
  // resting face.
  double tilt_threshold_deg = 8.0;
  // A resting face is flat when the bottom band spreads at least this far in
  // its narrower horizontal direction (standard deviation, m).
  double flat_face_spread = 0.005;
  // Two principal axes whose variances differ by less than this ratio are
  // treated as one symmetric plane (their individual directions are
  // arbitrary).
  double isotropy_ratio = 1.15;
  // Next to: closest points at most this far apart (m).
  double adjacency_distance = 0.30;
  // The cloud models, and the plausibility report judge_relation includes
  // (its max_penetration also rules out "inside").
  SamplingOptions sampling;
  PlausibilityOptions plausibility;

  bool IsValid(std::string* why) const;
};

// Predicates of one object on its own.
struct ObjectPredicates {
  Eigen::Index num_points = 0;
  // Median nearest-neighbour distance and the sampling gap h (m).
  double spacing = 0.0;
  double sampling_gap = 0.0;
  double lowest_z = 0.0;
  double highest_z = 0.0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  bool on_ground = false;
  // Smallest angle between z and a principal axis (or symmetric axis plane).
  double tilt_deg = 0.0;
  // All three principal variances within isotropy_ratio: tilt_deg says nothing.
  bool isotropic = false;
  // Standard deviation of the bottom band along its narrower horizontal axis.
  double bottom_spread = 0.0;
  bool flat_bottom = false;
  bool tilted = false;
};

// Predicates of object `upper` with respect to the other object.
struct PairPredicates {
  // Share of the bottom band over the other's footprint and within
  // support_radius of its surface.
  double supported_share = 0.0;
  // Share of the bottom band inside the other's convex xy footprint.
  double footprint_share = 0.0;
  // Lowest point below the other's highest point (positive: lower), m.
  double depth_below_top = 0.0;
  bool rests_on = false;  // on top of the other (not on the ground, supported)
  bool inside = false;    // inside the other
};

struct RelationSummary {
  Relation relation = Relation::kNone;
  // The supporting / containing / leaned-against object (0 or 1), or -1 for
  // the symmetric relations next_to, touching and none.
  int base = -1;
  double ground_z = 0.0;
  double min_distance = 0.0;  // closest pair of points of the two clouds
  // Estimated gap between the two surfaces (plane fits; <= min_distance).
  double surface_gap = 0.0;
  bool contact = false;       // surface_gap <= contact_distance
  std::array<ObjectPredicates, 2> objects;
  // pair[i]: object i with respect to object 1 - i.
  std::array<PairPredicates, 2> pair;
  // Interpenetration, floating objects, objects on an edge or a corner.
  PlausibilitySummary plausibility;
  std::string reason;  // which rule decided, in words
  RelationOptions options;

  // One line: the relation, the base and the decisive values.
  std::string BriefReport() const;
  // Every predicate and threshold, one per line.
  std::string FullReport() const;
};

// The success of an imitation (spatialrel_imitate, the imitation benchmark
// and the tests share it): `result` shows relation `wanted` and, for a
// relation with a base (relation_has_base), the same base object
// `wanted_base` (0 or 1). For a symmetric relation the base is not compared.
bool relation_matches(Relation wanted, int wanted_base, const RelationSummary& result);

// Why the objects of `scene`, in their poses, cannot show `relation` with
// object `base` as the base - judged from their shapes by the rules the
// generator places its scenes by (docs/method.md §11, "Roles"): the base
// needs a flat top to carry the other (and, for on_top, room for it), a
// cavity at least 1 cm deep that the other's two smaller sides pass, the
// height to be leaned on (9 cm; 4.4 cm inside); a leaning object needs a
// long axis. Empty when nothing stands in the way, and for the symmetric
// relations (base -1). Throws OptionsError for a base other than -1, 0, 1.
std::string role_obstacle(const Scene& scene, Relation relation, int base);

// Judges two world-frame clouds (3 x N each). Throws DataError for an empty
// cloud or non-finite coordinates, OptionsError for invalid options.
RelationSummary judge_relation(const Eigen::Matrix3Xf& object0, const Eigen::Matrix3Xf& object1,
                              const RelationOptions& options = {});
// Same for a scene's two objects in their poses.
RelationSummary judge_relation(const Scene& scene, const RelationOptions& options = {});

// ------------------------------------------------- relative poses

// How closely `result` reproduces the relative pose of `reference`, for
// relations no class names ("upside down on", "turned 45 degrees on", "10 cm
// in front of"). Both scenes' objects must have been upright in their own
// frames (identity rotation) before they were posed, so that an object's
// frame z axis is its up direction. Lengths in metres.
struct RelativePoseTolerances {
  double yaw_deg = 15.0;        // object 1's yaw relative to object 0's
  double up_deg = 20.0;         // each object's up axis
  double direction_deg = 20.0;  // horizontal direction from object 0 to object 1
  double distance = 0.02;       // the gap between the objects (m)
  // The relative yaw is compared modulo this (360; 180 for objects that look
  // the same turned by half a turn, 90 for square ones).
  double yaw_period_deg = 360.0;
  // Below this horizontal offset between the centroids (m) a scene has no
  // direction, and the gap is the vertical one.
  double min_offset = 0.03;
  // Compare each result object also at every pose that looks the same as
  // its own (a turn under which its cloud matches itself, by the mean
  // nearest-point distance, within 2 % of its largest side: a box or a can
  // upside down, a cube on a side), since no one can tell those apart; the
  // best fitting poses count.
  bool symmetries = true;
  bool IsValid(std::string* why) const;
};

struct RelativePoseMatch {
  double yaw_error_deg = 0;
  std::array<double, 2> up_error_deg{{0, 0}};
  double direction_error_deg = 0;  // 0 when the reference has no direction
  double distance_error = 0;       // m
  bool has_direction = false;      // the reference's offset is at least min_offset
  bool matches = false;            // every error within its tolerance
  // Whether the angles are those of result object i turned by one of its
  // symmetries (RelativePoseTolerances::symmetries).
  std::array<bool, 2> by_symmetry{{false, false}};
  std::string BriefReport() const;
};

// The gap: with a direction, the support-function gap along it (object 1's
// nearest extreme minus object 0's farthest, horizontally); without, the
// height of object 1's lowest point above object 0's highest. Throws
// DataError for invalid scenes, OptionsError for invalid tolerances.
RelativePoseMatch compare_relative_poses(const Scene& reference, const Scene& result,
                                         const RelativePoseTolerances& tolerances = {});

}  // namespace spatialrel
