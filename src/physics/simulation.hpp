// The rigid-body simulation of rule 4 of feasibility.hpp, with Bullet. Only
// simulation.cpp includes Bullet; the rest of the library sees boxes and
// poses.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "spatialrel/feasibility.hpp"
#include "spatialrel/scene.hpp"

namespace spatialrel::physics {

// One object's collision shape in its own frame: a compound of axis-aligned
// boxes, each with the number of points it was built from (its mass share).
struct CompoundShape {
  std::vector<Eigen::Vector3d> centre;
  std::vector<Eigen::Vector3d> half_extent;
  std::vector<int> points;
};

// Builds the compound of feasibility.hpp ("Collision shapes") from an
// object's points (its own frame) and its spacing. Returns an empty string,
// or why the object cannot be made into a collision shape (`shape` is then
// empty).
std::string make_compound(const Eigen::Matrix3Xf& points, double spacing, const FeasibilityOptions& options,
                          CompoundShape* shape);

struct SimulationResult {
  std::array<double, 2> displacement{{0.0, 0.0}};  // m, of each centre of mass
  std::array<double, 2> rotation_deg{{0.0, 0.0}};
  double simulated_seconds = 0.0;
  // The objects' poses (as in Scene::poses) at the end.
  std::array<Pose, 2> final_poses;
};

// Drops both objects, at `poses`, onto a static table at z = table_z and
// lets them move under gravity for options.simulation_seconds, each only as
// `freedom` allows (a pinned object is static, a rotation-restricted one
// turns about the vertical only, or not at all). `mass` in
// any unit (only the ratio matters).
SimulationResult simulate(const std::array<CompoundShape, 2>& shapes, const std::array<Pose, 2>& poses,
                          const std::array<double, 2>& mass, double table_z, const FeasibilityOptions& options,
                          const std::array<ObjectFreedom, 2>& freedom = {});

// The imitator's final settling step (imitation.hpp): drops the scene's
// objects from their poses onto the table z = table_z, simulating
// options.simulation_seconds as assess_feasibility does, and returns the
// poses they come to rest in. false (and `why`) when an object has no
// collision shape; `poses` is then the scene's.
bool drop(const Scene& scene, double table_z, const FeasibilityOptions& options, std::array<Pose, 2>* poses,
          std::string* why, const std::array<ObjectFreedom, 2>& freedom = {});

}  // namespace spatialrel::physics
