// Arranging two objects into a scene of a given relation, and checking that
// a scene is physically plausible.
//
// Placement moves an object along a direction until it touches the other
// (dropping onto a top or a floor, sliding against a side). The travel is
// found by casting rays from dense surface points of each object towards the
// other's mesh (CGAL, collider.hpp) and the object is stopped `gap` short of
// contact. The plausibility check then works on the exact meshes:
//   * no interpenetration: the two objects' triangles do not intersect and
//     neither object lies inside the other (exact predicates), so any overlap
//     is zero - contacts are `gap` apart;
//   * support: an object not standing on the ground by itself has its centre
//     of mass over the convex hull of its contacts, and either it rests on
//     contacts below the centre of mass, or it leans - held by contacts below
//     and by a contact with the other object above its centre of mass.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "spatialrel/relation.hpp"
#include "synth/catalog.hpp"
#include "synth/collider.hpp"
#include "synth/rng.hpp"

namespace spatialrel::synth {

struct PlacementOptions {
  double gap = 0.0005;               // objects stop this short of contact (m)
  double contact_tolerance = 0.002;  // a check point this near a surface touches it (m)
  double check_spacing = 0.005;      // spacing of the check points on the meshes (m)
  double com_margin = 0.002;         // centre of mass at least this far inside the support (m)
  // Relation margins (docs/dataset.md): overhang share of "on top at the
  // corner", gap range of "next to", tilt ranges of the leaning classes.
  double corner_overhang_min = 0.25, corner_overhang_max = 0.6;
  double next_to_gap_min = 0.025, next_to_gap_max = 0.15;
  double tilt_min_deg = 20.0, tilt_max_deg = 50.0;
  double plate_tilt_min_deg = 55.0, plate_tilt_max_deg = 70.0;
};

// An object of the catalogue ready for queries: its collider, check points
// (a regular barycentric grid on every triangle - vertices and edges
// included - without the points buried inside another part) and its centre
// of mass (volume centroid, uniform density).
struct PreparedObject {
  const ObjectModel* model = nullptr;
  Collider collider;
  Eigen::Matrix3Xd check_points;
  Eigen::Matrix3Xd vertices;  // all parts
  Eigen::Vector3d centre_of_mass = Eigen::Vector3d::Zero();

  PreparedObject(const ObjectModel& model, double check_spacing);
};

// Whether an object of these facts can take the base's role in `relation`
// (a flat top, a cavity, a cavity at least 4.5 cm deep, 9 cm of height to
// lean on) and the other object's (elongated, to lean). SceneSampler's
// eligible objects are exactly these.
bool can_be_base(Relation relation, const ObjectModel& m);
bool can_be_other(Relation relation, const ObjectModel& m);

// Two objects in world poses: `base` holds, contains or neighbours `other`.
struct Placement {
  int base = -1, other = -1;  // catalogue indices
  Eigen::Isometry3d base_pose = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d other_pose = Eigen::Isometry3d::Identity();
};

struct PlausibilitySummary {
  bool plausible = false;
  bool intersects = false;
  double ground_z = 0.0;
  double min_gap = 0.0;                 // closest check point to the other surface (m)
  std::array<bool, 2> supported{{false, false}};  // base, other
  std::string problem;                  // empty when plausible
};

class SceneSampler {
 public:
  SceneSampler(const std::vector<ObjectModel>& catalog, const PlacementOptions& options);

  // One attempt at a scene of `relation`: draws the objects and the pose
  // parameters from `rng`; returns false when the attempt fails (the pose
  // parameters did not give the relation or a plausible scene).
  // `failure` (optional) receives why the attempt failed.
  bool try_sample(Relation relation, Rng& rng, Placement* placement,
                  std::string* failure = nullptr) const;

  // One attempt at a scene of `relation` with the given objects in the given
  // roles (catalogue indices); false as try_sample, and also when the pair
  // cannot show the relation in these roles (can_place).
  bool try_place(Relation relation, int base, int other, Rng& rng, Placement* placement,
                 std::string* failure = nullptr) const;
  // Whether try_place may succeed: `base` has what the relation needs of a
  // base (a flat top, a cavity, a deep cavity, height to lean on) and
  // `other` what it needs of the other object (elongated, to lean).
  bool can_place(Relation relation, int base, int other) const;
  // Why no pair of the objects can show `relation` (no flat top, no
  // container, ...); empty when some pair can.
  std::string why_impossible(Relation relation) const;

  PlausibilitySummary check(const Placement& placement) const;

  const PreparedObject& object(int i) const { return objects_[i]; }
  int num_objects() const { return static_cast<int>(objects_.size()); }
  const PlacementOptions& options() const { return options_; }

  // How far `moving` can travel along the unit direction `dir` before it
  // touches `fixed` (+infinity if it never does).
  double travel(const PreparedObject& fixed, const Eigen::Isometry3d& fixed_pose,
                const PreparedObject& moving, const Eigen::Isometry3d& moving_pose,
                const Eigen::Vector3d& dir) const;
  // Share of the bottom face of `upper` (check points within 1 mm of its
  // lowest point) that has no surface of `lower` within gap + 1 mm.
  double overhang(const PreparedObject& lower, const Eigen::Isometry3d& lower_pose,
                  const PreparedObject& upper, const Eigen::Isometry3d& upper_pose) const;
  // Smallest distance from a check point of either object to the other's
  // surface (accurate below `limit`; larger distances return `limit`).
  double min_gap(const Placement& placement, double limit) const;

 private:
  // The catalogue indices that can be the base and the other object of a
  // relation.
  std::pair<const std::vector<int>*, const std::vector<int>*> eligible(Relation relation) const;

  std::vector<PreparedObject> objects_;
  PlacementOptions options_;
  std::vector<int> flat_tops_, containers_, deep_containers_, leaners_, tall_, all_;
};

// Poses as written to scenes.txt: object 1 at the origin, translation
// rounded to 1e-6 m and quaternions (w >= 0) to 1e-7, so that checks run on
// exactly what a reader gets back.
Eigen::Isometry3d quantize_pose(const Eigen::Isometry3d& pose);

}  // namespace spatialrel::synth
