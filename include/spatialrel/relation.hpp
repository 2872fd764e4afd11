// The relation oracle: explicit geometric predicates that name the spatial
// relation between two objects given only their points in the world frame
// (z up, gravity along -z; SPEC §1). It labels the procedural dataset's scenes
// independently of how they were made, and it judges imitation results, so it
// must work on any two shapes - boxes, bottles, a teapot - not only on the
// objects the generator builds. docs/oracle.md explains every threshold and
// where the oracle is unsure.
//
// The predicates, all computed from the two clouds alone:
//   * ground: the lowest point of the scene; an object stands on the ground
//     when its own lowest point is within `ground_tolerance` of it.
//   * contact: the closest pair of points of the two clouds is nearer than
//     `contact_distance`.
//   * support from below: the "bottom band" of an object (its points within
//     `bottom_band` of its lowest point) and the share of that band that has
//     a point of the other object within `support_radius` (the rest is the
//     overhang).
//   * containment: an object's bottom band lies inside the other's convex
//     footprint (xy), below the other's top by at least `inside_depth`, and
//     rests on the other (the container's floor).
//   * tilt w.r.t. gravity: the smallest angle between z and the object's
//     principal axes (PCA of its points; symmetric axis pairs count as a
//     plane), and whether the object rests on a flat horizontal face.
//   * horizontal adjacency: both objects on the ground, not in contact, and
//     their closest points at most `adjacency_distance` apart.
//
// Relations are symmetric in the object order (training swaps the order at
// random, SPEC §5); the report names which object is the base.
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

struct RelationOptions {
  // Two clouds touch when their closest points are nearer than this (m).
  // Must exceed the sampling gaps of touching surfaces (about the point
  // spacing) and stay below the smallest gap meant as "apart" (2.5 cm in the
  // generated data).
  double contact_distance = 0.008;
  // An object stands on the ground when its lowest point is within this of
  // the scene's lowest point (m).
  double ground_tolerance = 0.006;
  // Thickness of the bottom band: the points within this of an object's
  // lowest point form its resting face (m).
  double bottom_band = 0.004;
  // A bottom-band point is supported when the other object has a point
  // within this radius (m).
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

  bool IsValid(std::string* why) const;
};

// Predicates of one object on its own.
struct ObjectPredicates {
  Eigen::Index num_points = 0;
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
  // Share of the bottom band with a point of the other object within
  // support_radius.
  double supported_share = 0.0;
  // Share of the bottom band inside the other's convex xy footprint.
  double footprint_share = 0.0;
  // Lowest point below the other's highest point (positive: lower), m.
  double depth_below_top = 0.0;
  bool rests_on = false;  // on top of the other (not on the ground, supported)
  bool inside = false;    // inside the other
};

struct RelationReport {
  Relation relation = Relation::kNone;
  // The supporting / containing / leaned-against object (0 or 1), or -1 for
  // the symmetric relations next_to, touching and none.
  int base = -1;
  double ground_z = 0.0;
  double min_distance = 0.0;  // closest pair of points of the two clouds
  bool contact = false;
  std::array<ObjectPredicates, 2> objects;
  // pair[i]: object i with respect to object 1 - i.
  std::array<PairPredicates, 2> pair;
  std::string reason;  // which rule decided, in words
  RelationOptions options;

  // One line: the relation, the base and the decisive values.
  std::string BriefReport() const;
  // Every predicate and threshold, one per line.
  std::string FullReport() const;
};

// Judges two world-frame clouds (3 x N each). Throws DataError for an empty
// cloud or non-finite coordinates, OptionsError for invalid options.
RelationReport judge_relation(const Eigen::Matrix3Xf& object0, const Eigen::Matrix3Xf& object1,
                              const RelationOptions& options = {});
// Same for a scene's two objects in their poses.
RelationReport judge_relation(const Scene& scene, const RelationOptions& options = {});

}  // namespace spatialrel
