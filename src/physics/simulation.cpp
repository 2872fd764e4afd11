// Bullet's rigid-body world for rule 4 of feasibility.hpp.
//
// Units: Bullet is tuned for bodies of 0.05 to 10 units (its collision
// margins and contact thresholds are absolute: gContactBreakingThreshold is
// 0.02 units), and a box of the compound is about 1 cm. The world is
// therefore scaled: one Bullet unit is 0.1 m, and gravity is scaled with it
// (9.81 m/s^2 = 98.1 units/s^2), which leaves the motion, in metres and
// seconds, unchanged.
#include "physics/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <sstream>
#include <unordered_map>

#include <Eigen/Eigenvalues>
#include <btBulletDynamicsCommon.h>

#include "spatialrel/error.hpp"

namespace spatialrel::physics {
namespace {

constexpr double kScale = 10.0;  // Bullet units per metre
constexpr double kGravity = 9.81;

btVector3 to_bt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }

// A Pose as a btTransform in Bullet units.
btTransform to_bt(const Pose& pose) {
  const Eigen::Quaterniond q = pose.rotation.normalized();
  return btTransform(btQuaternion(q.x(), q.y(), q.z(), q.w()), to_bt(pose.translation * kScale));
}

// One physics world; bodies are removed before anything is destroyed.
struct World {
  btDefaultCollisionConfiguration configuration;
  btCollisionDispatcher dispatcher{&configuration};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &configuration};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btMotionState>> states;
  std::vector<std::unique_ptr<btRigidBody>> bodies;

  World(const World&) = delete;
  World& operator=(const World&) = delete;
  World() = default;
  ~World() {
    for (auto& b : bodies) world.removeRigidBody(b.get());
  }
  btRigidBody* add_body(btCollisionShape* shape, double mass, const btVector3& inertia, const btTransform& at,
                        double friction, double rolling_lever) {
    states.push_back(std::make_unique<btDefaultMotionState>(at));
    btRigidBody::btRigidBodyConstructionInfo info(static_cast<btScalar>(mass), states.back().get(), shape, inertia);
    // Bullet combines the two bodies' frictions of a contact by product
    // (btManifoldResult::calculateCombinedFriction), so each body gets the
    // square root of the coefficient asked for.
    info.m_friction = static_cast<btScalar>(std::sqrt(friction));
    // Rolling and spinning friction (a torque of at most lever x normal
    // force, the lever in Bullet units) are combined as r0 f1 + r1 f0
    // (calculateCombinedRollingFriction), so r = lever / (2 sqrt(friction)).
    if (rolling_lever > 0 && friction > 0) {
      const double r = rolling_lever * kScale / (2.0 * std::sqrt(friction));
      info.m_rollingFriction = static_cast<btScalar>(r);
      info.m_spinningFriction = static_cast<btScalar>(r);
    }
    info.m_restitution = 0;
    bodies.push_back(std::make_unique<btRigidBody>(info));
    world.addRigidBody(bodies.back().get());
    return bodies.back().get();
  }
};

}  // namespace

std::string make_compound(const Eigen::Matrix3Xf& points, double spacing, const FeasibilityOptions& options,
                          CompoundShape* shape) {
  *shape = CompoundShape();
  std::ostringstream why;
  if (points.cols() < options.min_shape_points) {
    why << "no collision shape (" << points.cols() << " points < " << options.min_shape_points << ")";
    return why.str();
  }
  // A single plane: the extent along the narrowest principal axis.
  const Eigen::Matrix3Xd p = points.cast<double>();
  const Eigen::Vector3d mean = p.rowwise().mean();
  const Eigen::Matrix3d cov = (p.colwise() - mean) * (p.colwise() - mean).transpose() / static_cast<double>(p.cols());
  const Eigen::Vector3d axis = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(0);
  const Eigen::VectorXd along = axis.transpose() * (p.colwise() - mean);
  const double thickness = along.maxCoeff() - along.minCoeff();
  if (thickness < options.min_thickness) {
    why << "no collision shape (a single plane: " << thickness * 1000 << " mm thick < "
        << options.min_thickness * 1000 << " mm)";
    return why.str();
  }
  const Eigen::Vector3d lo = p.rowwise().minCoeff(), hi = p.rowwise().maxCoeff();
  const double cell = std::max(3.0 * spacing, (hi - lo).maxCoeff() / options.max_cells_per_axis);
  // The points of each occupied cell.
  std::unordered_map<std::uint64_t, std::vector<Eigen::Index>> cells;
  for (Eigen::Index k = 0; k < p.cols(); ++k) {
    const Eigen::Array3i c = ((p.col(k) - lo) / cell).array().floor().cast<int>();
    // At most max_cells_per_axis + 1 cells per axis: 16 bits each suffice.
    const std::uint64_t key = (static_cast<std::uint64_t>(c[0]) << 32) | (static_cast<std::uint64_t>(c[1]) << 16) |
                              static_cast<std::uint64_t>(c[2]);
    cells[key].push_back(k);
  }
  // Each cell becomes the bounding box of its points. A box that is thick
  // along all three axes holds a concave corner (a crate's floor meeting
  // its wall) or a curved patch, and fills space the object does not: at 8
  // cells per axis a crate's corner boxes reached 1 cm into its cavity and
  // pushed a tin standing there aside. Such a box is split into the octants
  // of its cell, down to cells of 3 spacings (at most `refine_levels`
  // times); a flat patch stays one box.
  //
  // A box of a flat face has no thickness along the face normal; it is
  // thickened to 2 min_half_thickness towards the object's centroid
  // (inwards for a convex object; a thin wall's box has points on both of
  // its sides and needs no thickening), so that a face resting on the table
  // or on the other object does not start sunk into it.
  const double t = 2.0 * options.min_half_thickness;
  const std::function<void(const std::vector<Eigen::Index>&, const Eigen::Vector3d&, double, int)> emit =
      [&](const std::vector<Eigen::Index>& members, const Eigen::Vector3d& origin, double side, int level) {
        Eigen::Vector3d blo = p.col(members[0]), bhi = blo;
        for (Eigen::Index k : members) {
          blo = blo.cwiseMin(p.col(k));
          bhi = bhi.cwiseMax(p.col(k));
        }
        const double half = 0.5 * side;
        if (level < options.refine_levels && half >= 3.0 * spacing && members.size() >= 8 &&
            (bhi - blo).minCoeff() > options.refine_thickness * side) {
          std::array<std::vector<Eigen::Index>, 8> octant;
          for (Eigen::Index k : members) {
            const Eigen::Vector3d q = p.col(k) - origin;
            octant[(q.x() >= half ? 1 : 0) | (q.y() >= half ? 2 : 0) | (q.z() >= half ? 4 : 0)].push_back(k);
          }
          for (int o = 0; o < 8; ++o) {
            if (octant[o].empty()) continue;
            const Eigen::Vector3d corner = origin + half * Eigen::Vector3d(o & 1, (o >> 1) & 1, (o >> 2) & 1);
            emit(octant[o], corner, half, level + 1);
          }
          return;
        }
        for (int a = 0; a < 3; ++a) {
          if (bhi[a] - blo[a] >= t) continue;
          if (mean[a] >= 0.5 * (blo[a] + bhi[a])) bhi[a] = blo[a] + t;
          else blo[a] = bhi[a] - t;
        }
        shape->centre.push_back(0.5 * (blo + bhi));
        shape->half_extent.push_back(0.5 * (bhi - blo));
        shape->points.push_back(static_cast<int>(members.size()));
      };
  // In key order, so that the compound does not depend on the hash map.
  std::vector<std::uint64_t> keys;
  for (const auto& entry : cells) keys.push_back(entry.first);
  std::sort(keys.begin(), keys.end());
  for (std::uint64_t key : keys) {
    const Eigen::Vector3d index(static_cast<double>(key >> 32), static_cast<double>((key >> 16) & 0xffff),
                                static_cast<double>(key & 0xffff));
    emit(cells[key], lo + cell * index, cell, 0);
  }
  return std::string();
}

SimulationResult simulate(const std::array<CompoundShape, 2>& shapes, const std::array<Pose, 2>& poses,
                          const std::array<double, 2>& mass, double table_z, const FeasibilityOptions& options,
                          const std::array<ObjectFreedom, 2>& freedom) {
  World w;
  w.world.setGravity(btVector3(0, 0, static_cast<btScalar>(-kGravity * kScale)));
  // The box compounds approximate the surfaces to a few millimetres, so two
  // objects that touch start with a little overlap. Bullet resolves a
  // penetration shallower than m_splitImpulsePenetrationThreshold (0.04
  // units, 4 mm here) by Baumgarte velocity, which pushes the bodies apart
  // with momentum. With the threshold at 0 every overlap is resolved by
  // split impulse, a position correction that gives them none (its effect on
  // the generated scenes: docs/results/feasibility.md).
  w.world.getSolverInfo().m_splitImpulse = 1;
  w.world.getSolverInfo().m_splitImpulsePenetrationThreshold = 0;
  // By default Bullet's solver gives each contact one friction constraint,
  // along the contact's lateral velocity; the tangent direction across it is
  // free, so a body held by friction alone can drift sideways. A leaning
  // object is held by friction in both tangent directions, so every contact
  // gets two (Coulomb's cone as a pyramid); with one, most of the
  // generator's leaning scenes fall over (docs/results/feasibility.md). The
  // block on an incline (BlockOnAnInclineFollowsCoulomb, which holds below
  // atan(mu) and slides above it) behaves the same either way.
  w.world.getSolverInfo().m_solverMode |= SOLVER_USE_2_FRICTION_DIRECTIONS;
  // The table: a static plane z = table_z.
  w.shapes.push_back(std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), static_cast<btScalar>(table_z * kScale)));
  w.add_body(w.shapes.back().get(), 0.0, btVector3(0, 0, 0), btTransform::getIdentity(), options.friction,
             options.rolling_resistance);

  std::array<btRigidBody*, 2> body{};
  std::array<btTransform, 2> start;
  for (int i = 0; i < 2; ++i) {
    const CompoundShape& s = shapes[static_cast<std::size_t>(i)];
    SPATIALREL_CHECK(!s.centre.empty(), "simulate: object without a collision shape");
    auto compound = std::make_unique<btCompoundShape>(true, static_cast<int>(s.centre.size()));
    std::vector<btScalar> masses;
    int total = 0;
    for (int n : s.points) total += n;
    for (std::size_t k = 0; k < s.centre.size(); ++k) {
      auto box = std::make_unique<btBoxShape>(to_bt(s.half_extent[k] * kScale));
      // Bullet's default margin (0.04 units, 4 mm here) rounds every box's
      // edges with that radius and exceeds the half-thickness of the 2 mm
      // face boxes; it is kept to at most half of the smallest half-extent.
      const double thinnest = s.half_extent[k].minCoeff() * kScale;
      box->setMargin(static_cast<btScalar>(std::min<double>(box->getMargin(), 0.5 * thinnest)));
      w.shapes.push_back(std::move(box));
      compound->addChildShape(btTransform(btQuaternion::getIdentity(), to_bt(s.centre[k] * kScale)),
                              w.shapes.back().get());
      masses.push_back(static_cast<btScalar>(mass[static_cast<std::size_t>(i)] * s.points[k] / total));
    }
    // Bullet's bodies turn about their centre of mass on principal axes:
    // the children are re-expressed in that frame.
    btTransform principal;
    btVector3 inertia;
    compound->calculatePrincipalAxisTransform(masses.data(), principal, inertia);
    auto shifted = std::make_unique<btCompoundShape>(true, compound->getNumChildShapes());
    for (int k = 0; k < compound->getNumChildShapes(); ++k)
      shifted->addChildShape(principal.inverse() * compound->getChildTransform(k), compound->getChildShape(k));
    start[static_cast<std::size_t>(i)] = to_bt(poses[static_cast<std::size_t>(i)]) * principal;
    w.shapes.push_back(std::move(compound));
    w.shapes.push_back(std::move(shifted));
    const ObjectFreedom& m = freedom[static_cast<std::size_t>(i)];
    // A pinned object is part of the static world (mass 0).
    btRigidBody* b = w.add_body(w.shapes.back().get(), m.translate ? mass[static_cast<std::size_t>(i)] : 0.0,
                                m.translate ? inertia : btVector3(0, 0, 0), start[static_cast<std::size_t>(i)],
                                options.friction, options.rolling_resistance);
    if (m.rotation == ObjectFreedom::Rotation::kFixed) b->setAngularFactor(btVector3(0, 0, 0));
    if (m.rotation == ObjectFreedom::Rotation::kYawOnly) b->setAngularFactor(btVector3(0, 0, 1));
    // The boxes of a flat face are 2 mm thick; a falling object moves up to
    // 1 cm per step after a 10 cm fall, so continuous collision detection
    // (a swept sphere) keeps it from passing through.
    b->setCcdMotionThreshold(static_cast<btScalar>(options.min_half_thickness * kScale));
    b->setCcdSweptSphereRadius(static_cast<btScalar>(options.min_half_thickness * kScale));
    body[static_cast<std::size_t>(i)] = b;
  }
  const int steps = static_cast<int>(std::lround(options.simulation_seconds / options.time_step));
  const btScalar dt = static_cast<btScalar>(options.time_step);
  const int rest_steps = static_cast<int>(std::lround(options.rest_seconds / options.time_step));
  const double rest_speed = options.rest_speed * kScale;
  const double rest_turn = options.rest_angular_speed_deg * M_PI / 180.0;
  SimulationResult r;
  int at_rest = 0, k = 0;
  for (; k < steps; ++k) {
    w.world.stepSimulation(dt, 1, dt);
    bool rest = true;
    for (btRigidBody* b : body)
      rest = rest && b->getLinearVelocity().length() < rest_speed && b->getAngularVelocity().length() < rest_turn;
    at_rest = rest ? at_rest + 1 : 0;
    if (rest_steps > 0 && at_rest >= rest_steps) {
      ++k;
      break;
    }
  }
  r.simulated_seconds = k * options.time_step;

  for (std::size_t i = 0; i < 2; ++i) {
    const btTransform& end = body[i]->getWorldTransform();
    r.displacement[i] = static_cast<double>((end.getOrigin() - start[i].getOrigin()).length()) / kScale;
    const btQuaternion turn = end.getRotation() * start[i].getRotation().inverse();
    double angle = static_cast<double>(turn.getAngle());  // in [0, 2 pi]
    if (angle > M_PI) angle = 2 * M_PI - angle;
    r.rotation_deg[i] = angle * 180.0 / M_PI;
    // Back from the centre-of-mass frame to the object's own frame.
    const btTransform object = end * start[i].inverse() * to_bt(poses[i]);
    const btQuaternion q = object.getRotation();
    r.final_poses[i].rotation = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z());
    const btVector3 t = object.getOrigin() / static_cast<btScalar>(kScale);
    r.final_poses[i].translation = Eigen::Vector3d(t.x(), t.y(), t.z());
  }
  return r;
}

}  // namespace spatialrel::physics
