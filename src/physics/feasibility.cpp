// assess_feasibility (feasibility.hpp): the oracle's plausibility rules with
// the feasibility thresholds, the table, the stack's combined centroid and
// the Bullet simulation.
#include "spatialrel/feasibility.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include <Eigen/Geometry>

#include "physics/simulation.hpp"
#include "relation/analysis.hpp"
#include "relation/hull2d.hpp"
#include "spatialrel/error.hpp"

namespace spatialrel {
namespace {

std::string mm(double metres) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(1);
  s << metres * 1000 << " mm";
  return s.str();
}

// Uniform surface density: area ~ points x spacing^2.
double object_mass(Eigen::Index points, double spacing) {
  const double s = std::max(spacing, 1e-6);
  return static_cast<double>(points) * s * s;
}

}  // namespace

bool drop_onto_table(const Scene& scene, double table_z, const FeasibilityOptions& options, std::array<Pose, 2>* poses,
                     std::string* why, const std::array<ObjectFreedom, 2>& freedom) {
  using physics::CompoundShape;  // Bullet stays in simulation.cpp
  *poses = scene.poses;
  std::array<CompoundShape, 2> shapes;
  std::array<double, 2> mass{};
  const relation::Backend backend = relation::library_backend();
  for (std::size_t i = 0; i < 2; ++i) {
    const relation::CloudModel model(scene.objects[i].points, backend, options.sampling, 0.0);
    const std::string problem = physics::make_compound(scene.objects[i].points, model.spacing(), options, &shapes[i]);
    if (!problem.empty()) {
      if (why) *why = "object " + std::to_string(i) + ": " + problem;
      return false;
    }
    mass[i] = object_mass(scene.objects[i].points.cols(), model.spacing());
  }
  *poses = physics::simulate(shapes, scene.poses, mass, table_z, options, freedom).final_poses;
  // Bullet works in single precision: a static body keeps its pose exactly,
  // and restricted rotations are made exact again (a fixed one kept, a yaw
  // recomposed in double precision from the simulated turn about z).
  for (std::size_t i = 0; i < 2; ++i) {
    const Pose& before = scene.poses[i];
    Pose& after = (*poses)[i];
    if (!freedom[i].translate) after = before;
    if (freedom[i].rotation == ObjectFreedom::Rotation::kFixed) after.rotation = before.rotation;
    if (freedom[i].rotation == ObjectFreedom::Rotation::kYawOnly) {
      const Eigen::Matrix3d turn = after.rotation_matrix() * before.rotation_matrix().transpose();
      const double yaw = std::atan2(turn(1, 0), turn(0, 0));
      after.rotation =
          Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())) * before.rotation.normalized();
    }
  }
  return true;
}

bool FeasibilityOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  auto positive = [](double v) { return v > 0 && std::isfinite(v); };
  if (!std::isfinite(table_z)) return fail("table_z must be finite");
  if (!std::isfinite(stack_com_margin)) return fail("stack_com_margin must be finite");
  if (!positive(simulation_seconds) || simulation_seconds > 60) return fail("simulation_seconds must be in (0, 60]");
  if (!positive(time_step) || time_step > 0.1) return fail("time_step must be in (0, 0.1]");
  if (simulation_seconds / time_step > 1e6) return fail("simulation_seconds / time_step must be at most 1e6 steps");
  if (!positive(max_displacement)) return fail("max_displacement must be positive");
  if (!positive(max_rotation_deg)) return fail("max_rotation_deg must be positive");
  if (!(friction >= 0) || !std::isfinite(friction)) return fail("friction must be >= 0");
  if (!(rolling_resistance >= 0) || rolling_resistance > 0.05) return fail("rolling_resistance must be in [0, 0.05] m");
  if (!(rest_seconds >= 0) || !std::isfinite(rest_seconds)) return fail("rest_seconds must be >= 0");
  if (!positive(rest_speed) || !positive(rest_angular_speed_deg)) return fail("rest speeds must be positive");
  if (max_cells_per_axis < 1 || max_cells_per_axis > 256) return fail("max_cells_per_axis must be in [1, 256]");
  if (!positive(min_half_thickness)) return fail("min_half_thickness must be positive");
  if (refine_levels < 0 || refine_levels > 4) return fail("refine_levels must be in [0, 4]");
  if (!(refine_thickness > 0 && refine_thickness <= 1)) return fail("refine_thickness must be in (0, 1]");
  if (min_shape_points < 4) return fail("min_shape_points must be >= 4");
  if (!(min_thickness >= 0) || !std::isfinite(min_thickness)) return fail("min_thickness must be >= 0");
  std::string inner;
  if (!plausibility.IsValid(&inner)) return fail("plausibility: " + inner);
  if (!sampling.IsValid(&inner)) return fail("sampling: " + inner);
  return true;
}

FeasibilitySummary assess_feasibility(const Scene& scene, const FeasibilityOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw OptionsError("feasibility options: " + why);
  scene.validate();
  FeasibilitySummary r;
  r.options = options;
  const PlausibilityOptions& po = options.plausibility;
  const std::array<Eigen::Matrix3Xf, 2> world{scene.world_points(0), scene.world_points(1)};
  const relation::Backend backend = relation::library_backend();
  relation::SceneModels models(world[0], world[1], backend, options.sampling, po.contact_tolerance);

  // Rules 1-3, the oracle's definitions.
  r.statics = relation::assess_plausibility(models, backend, po);
  r.interpenetrating = r.statics.interpenetrating;
  if (r.interpenetrating) {
    r.reasons.push_back("interpenetrating " + mm(std::max(r.statics.penetration_depth[0], r.statics.penetration_depth[1])) +
                        " > " + mm(options.plausibility.max_penetration));
  }
  // Rule 2: on the table, or touching the other which is on the table.
  r.ground_z = options.fixed_table ? options.table_z : models.ground_z();
  for (int i = 0; i < 2; ++i) {
    const SupportPredicates& s = r.statics.support[static_cast<std::size_t>(i)];
    const SupportPredicates& o = r.statics.support[static_cast<std::size_t>(1 - i)];
    r.unsupported[static_cast<std::size_t>(i)] = !s.on_ground && !(s.object_contacts > 0 && o.on_ground);
    if (r.unsupported[static_cast<std::size_t>(i)])
      r.reasons.push_back("object " + std::to_string(i) + " floating (on neither the table nor the other object)");
  }
  if (options.fixed_table) {
    const double lowest = models.ground_z();
    const double tolerance = po.contact_tolerance + models[models.ground_object()].spacing();
    if (lowest - r.ground_z > tolerance) {
      r.off_table = true;
      r.reasons.push_back("floating " + mm(lowest - r.ground_z) + " above the table");
    } else if (r.ground_z - lowest > options.plausibility.max_penetration) {
      r.off_table = true;
      r.reasons.push_back("sunk " + mm(r.ground_z - lowest) + " into the table");
    }
  }
  // Rule 3: each object's own centroid (the oracle's on_edge_or_corner).
  for (int i = 0; i < 2; ++i) {
    const std::size_t u = static_cast<std::size_t>(i);
    r.unstable[u] = r.statics.on_edge_or_corner[u];
    if (r.unstable[u]) {
      r.reasons.push_back("object " + std::to_string(i) + " unstable (on an edge or a corner, or centroid " +
                          mm(-r.statics.support[u].com_margin) + " beyond its support)");
    }
  }
  // Masses: uniform surface density, area ~ points x spacing^2.
  std::array<double, 2> mass{};
  for (int i = 0; i < 2; ++i)
    mass[static_cast<std::size_t>(i)] = object_mass(world[static_cast<std::size_t>(i)].cols(), models[i].spacing());
  // Rule 3 for a stack: object `top` rests only on object `base`, which
  // stands on the table; their combined centroid must lie over the base's
  // ground contacts.
  for (int top = 0; top < 2; ++top) {
    const int base = 1 - top;
    const SupportPredicates& st = r.statics.support[static_cast<std::size_t>(top)];
    const SupportPredicates& sb = r.statics.support[static_cast<std::size_t>(base)];
    if (st.on_ground || st.object_contacts == 0 || !sb.on_ground) continue;
    const Eigen::Matrix3Xf& p = world[static_cast<std::size_t>(base)];
    std::vector<Eigen::Vector2d> contacts;
    for (Eigen::Index k = 0; k < p.cols(); ++k)
      if (p(2, k) - models.ground_z() <= sb.ground_tolerance) contacts.push_back(p.col(k).head<2>().cast<double>());
    const Eigen::Vector2d c =
        (mass[static_cast<std::size_t>(base)] * p.cast<double>().rowwise().mean().head<2>() +
         mass[static_cast<std::size_t>(top)] * world[static_cast<std::size_t>(top)].cast<double>().rowwise().mean().head<2>()) /
        (mass[0] + mass[1]);
    r.stack_com_margin = relation::signed_distance_to_hull(relation::convex_hull(contacts), c);
    r.stack_unstable = r.stack_com_margin < options.stack_com_margin;
    if (r.stack_unstable)
      r.reasons.push_back("stack unstable (combined centroid " + mm(-r.stack_com_margin) + " beyond object " +
                          std::to_string(base) + "'s footprint)");
  }

  // Rule 4: the simulation, for objects with a collision shape.
  std::array<physics::CompoundShape, 2> shapes;
  bool shaped = true;
  for (int i = 0; i < 2; ++i) {
    const std::size_t u = static_cast<std::size_t>(i);
    r.shape_problem[u] = physics::make_compound(scene.objects[u].points, models[i].spacing(), options, &shapes[u]);
    r.shape_boxes[u] = static_cast<int>(shapes[u].centre.size());
    if (!r.shape_problem[u].empty()) {
      shaped = false;
      r.reasons.push_back("object " + std::to_string(i) + ": " + r.shape_problem[u] + "; static checks only");
    }
  }
  if (options.simulate && shaped) {
    const auto began = std::chrono::steady_clock::now();
    const physics::SimulationResult sim = physics::simulate(shapes, scene.poses, mass, r.ground_z, options);
    r.simulation_wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
    r.simulated = true;
    r.simulated_seconds = sim.simulated_seconds;
    for (int i = 0; i < 2; ++i) {
      const std::size_t u = static_cast<std::size_t>(i);
      r.displacement[u] = sim.displacement[u];
      r.rotation_deg[u] = sim.rotation_deg[u];
      r.moved[u] = sim.displacement[u] > options.max_displacement || sim.rotation_deg[u] > options.max_rotation_deg;
      if (r.moved[u]) {
        std::ostringstream s;
        s.setf(std::ios::fixed);
        s.precision(1);
        s << "object " << i << " moved " << sim.displacement[u] * 100 << " cm / " << sim.rotation_deg[u]
          << " deg in the simulation (> " << options.max_displacement * 100 << " cm or "
          << options.max_rotation_deg << " deg)";
        r.reasons.push_back(s.str());
      }
    }
  }
  // A missing collision shape is a limit of the check, not a violation.
  r.feasible = !r.interpenetrating && !r.unsupported[0] && !r.unsupported[1] && !r.off_table && !r.unstable[0] &&
               !r.unstable[1] && !r.stack_unstable && !r.moved[0] && !r.moved[1];
  return r;
}

std::string FeasibilitySummary::BriefReport() const {
  std::ostringstream s;
  s << (feasible ? "feasible" : "infeasible");
  if (!reasons.empty()) {
    s << ": ";
    for (std::size_t k = 0; k < reasons.size(); ++k) s << (k ? "; " : "") << reasons[k];
  }
  if (feasible && !simulated) s << (options.simulate ? " (static checks only)" : " (static checks; simulation off)");
  return s.str();
}

std::string FeasibilitySummary::FullReport() const {
  std::ostringstream s;
  s << BriefReport() << "\n";
  s << "table z " << ground_z << (options.fixed_table ? " (given)" : " (the scene's lowest point)") << "\n";
  s << "penetration depth " << statics.penetration_depth[0] << " / " << statics.penetration_depth[1] << " m (limit "
    << options.plausibility.max_penetration << ")\n";
  for (int i = 0; i < 2; ++i) {
    const std::size_t u = static_cast<std::size_t>(i);
    s << "object " << i << ": " << (unsupported[u] ? "unsupported" : "supported") << ", "
      << (unstable[u] ? "unstable" : "stable") << ", collision shape "
      << (shape_problem[u].empty() ? std::to_string(shape_boxes[u]) + " boxes" : shape_problem[u]);
    if (simulated) s << ", simulation: moved " << displacement[u] << " m, turned " << rotation_deg[u] << " deg";
    s << "\n";
  }
  s << "stack centroid margin " << stack_com_margin << " m" << (stack_unstable ? " (unstable)" : "") << "\n";
  if (simulated)
    s << "simulated " << simulated_seconds << " of " << options.simulation_seconds << " s (at rest after that) in "
      << simulation_wall_seconds << " s wall time\n";
  s << statics.FullReport();
  return s.str();
}

}  // namespace spatialrel
