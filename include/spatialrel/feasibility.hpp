// Physical feasibility of a scene (docs/method.md §12): could a robot build it and
// would it stay as built? A scene is feasible when
//   1. the objects interpenetrate by at most `max_penetration` (2 mm): the
//      depth of the deepest point of one inside the other's solid model;
//   2. each object rests on the table (the plane through the scene's lowest
//      point, or a given table height; gravity along -z) or on the other
//      object, which itself rests on the table;
//   3. it is statically stable: every object's centroid lies over the
//      support polygon of its carrying contacts (or it leans, held by the
//      other object), and the combined centroid of a stack lies over the
//      lower object's ground contacts;
//   4. a rigid-body simulation (Bullet) of `simulation_seconds` (2 s) under
//      gravity moves neither object by more than `max_displacement` (1 cm)
//      or `max_rotation_deg` (5 degrees).
// Rules 1-3 are the relation oracle's plausibility report
// (RelationSummary::plausibility in relation.hpp, docs/oracle.md) with this file's
// thresholds, so the oracle, the imitator and the benchmark share one
// definition; feasibility adds the table, the stack's combined centroid and
// the simulation.
//
// Collision shapes. The objects are clouds; each becomes a compound of
// boxes: its points are binned into cubic cells of its own frame (side
// max(3 spacings, largest side / max_cells_per_axis)) and every occupied
// cell becomes the axis-aligned bounding box of its points, thickened to
// 2 x min_half_thickness towards the object's centroid where it is thinner. This follows the surface, so a bowl, a tray
// or a mug keeps its cavity (a convex hull would fill it), and a flat face
// stays flat in the object's frame. Mass: uniform surface density, each
// cell weighted by its points and each object's total by its estimated area
// (points x spacing^2); only the ratio of the two masses matters under
// gravity alone.
//
// Objects that cannot be made into a collision shape (fewer than
// `min_shape_points` points, or all points within `min_thickness` of one
// plane) get the static checks 1-3 only; the report says so
// (`shape_problem`) and `simulated` is false.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "spatialrel/relation.hpp"
#include "spatialrel/scene.hpp"

namespace spatialrel {

struct FeasibilityOptions {
  // Rule 1: the interpenetration depth limit is plausibility.max_penetration
  // (below), 2 mm here.
  // Rule 2: the table. false: the plane through the scene's lowest point (an
  // object always stands on it). true: z = table_z; the scene's lowest point
  // must lie within the ground tolerance of it (above: floating) and at most
  // plausibility.max_penetration below it.
  bool fixed_table = false;
  double table_z = 0.0;
  // Rule 3: the combined centroid of a stack must lie at least this far
  // inside the lower object's ground contacts (m).
  double stack_com_margin = 0.0;

  // Rule 4: the simulation (false: rules 1-3 only).
  bool simulate = true;
  double simulation_seconds = 2.0;
  // Bullet's step (s). On a stack of two boxes, at 1/240 s the compounds'
  // many contact manifolds keep the top box jittering for the whole 2 s; at
  // 1/120 s both come to rest (docs/results/feasibility.md).
  double time_step = 1.0 / 120.0;
  double max_displacement = 0.01;  // m, of an object's centre of mass
  double max_rotation_deg = 5.0;
  // Coulomb friction coefficient of every contact (table and objects); wood
  // or cardboard on wood is about 0.4-0.6. (Each Bullet body gets its square
  // root: Bullet multiplies the two bodies' values.)
  double friction = 0.6;
  // Rolling and spinning resistance of every contact, as a lever (m): a
  // contact resists turning with a torque of up to this times its normal
  // force. Bullet's contacts are points; a real contact is a patch of a few
  // millimetres, and without it a can or bottle leaning on its rim is in an
  // unstable equilibrium about the line through its two contacts and rolls
  // off (docs/results/feasibility.md gives the measured effect of 0 to
  // 15 mm on the generator's leaning scenes). 0: point contacts.
  double rolling_resistance = 0.002;
  // The simulation ends early once both objects have been at rest (every
  // body speed below rest_speed m/s and rest_angular_speed_deg deg/s) for
  // rest_seconds: a resting configuration under gravity alone stays at rest,
  // so the rest of the 2 s cannot move it (0: always the full time). A body
  // balanced in an unstable equilibrium can look at rest for a while; rule 3
  // rejects those statically.
  double rest_seconds = 0.25;
  double rest_speed = 0.005;
  double rest_angular_speed_deg = 3.0;
  // Collision shapes (see above).
  int max_cells_per_axis = 8;
  // A cell's box thicker than refine_thickness x its side along all three
  // axes (a corner or a curved patch) is split into octants, at most
  // refine_levels times (0: never).
  int refine_levels = 2;
  double refine_thickness = 0.5;
  double min_half_thickness = 0.001;  // m
  int min_shape_points = 30;
  double min_thickness = 0.001;  // m: thinner along the narrowest principal axis is a single plane

  // The oracle's contact and support rules and its cloud models; its
  // max_penetration is rule 1's limit, 2 mm (the oracle's own default is
  // 5 mm: a feasible scene is held to less than a plausible one).
  PlausibilityOptions plausibility = [] {
    PlausibilityOptions p;
    p.max_penetration = 0.002;
    return p;
  }();
  SamplingOptions sampling;

  bool IsValid(std::string* why) const;
};

struct FeasibilitySummary {
  // Rules 1-3 as the oracle sees them (its max_penetration is ours).
  PlausibilitySummary statics;
  bool interpenetrating = false;                      // rule 1
  std::array<bool, 2> unsupported{{false, false}};    // rule 2
  bool off_table = false;                             // rule 2 with fixed_table: floating above or sunk into it
  std::array<bool, 2> unstable{{false, false}};       // rule 3, own centroid (statics.on_edge_or_corner)
  bool stack_unstable = false;                        // rule 3, combined centroid of a stack
  double stack_com_margin = 0.0;                      // its signed distance to the ground contacts' hull (m)
  double ground_z = 0.0;                              // the table used

  // Rule 4.
  std::array<std::string, 2> shape_problem;  // empty: the object has a collision shape
  std::array<int, 2> shape_boxes{{0, 0}};     // boxes of its compound
  bool simulated = false;
  std::array<double, 2> displacement{{0.0, 0.0}};  // m, centre of mass after the simulation
  std::array<double, 2> rotation_deg{{0.0, 0.0}};
  std::array<bool, 2> moved{{false, false}};
  double simulated_seconds = 0.0;  // simulated time (less than 2 s when both came to rest)
  double simulation_wall_seconds = 0.0;

  // Every violated rule in words ("interpenetrating 4.1 mm > 2 mm", "object 1
  // moved 2.3 cm in the simulation", "object 0: no collision shape (12
  // points < 30); static checks only", ...).
  std::vector<std::string> reasons;
  bool feasible = false;  // no rule violated (rule 4 only when simulated)
  FeasibilityOptions options;

  // One line: "feasible" or "infeasible: <reasons>".
  std::string BriefReport() const;
  // Every value and threshold, one per line.
  std::string FullReport() const;
};

// Judges a scene's two objects in their poses. Throws DataError for an
// unusable scene (Scene::validate), OptionsError for invalid options. Pure
// and thread-safe: every call builds its own physics world.
FeasibilitySummary assess_feasibility(const Scene& scene, const FeasibilityOptions& options = {});

// Drops the scene's objects from their poses onto a table at z = table_z in
// the rigid-body simulation of rule 4 (options' friction, time and shapes),
// each only as `freedom` allows (a pinned object is static, a
// rotation-restricted one turns about the vertical only, or not at all),
// and returns in `poses` the poses they come to rest in. false (and `why`)
// when an object cannot be made into a collision shape; `poses` is then the
// scene's. Thread-safe like assess_feasibility.
bool drop_onto_table(const Scene& scene, double table_z, const FeasibilityOptions& options, std::array<Pose, 2>* poses,
                     std::string* why = nullptr, const std::array<ObjectFreedom, 2>& freedom = {});

}  // namespace spatialrel
