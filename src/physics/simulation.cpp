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
  const Eigen::Vector4d q = pose.rotation.normalized();  // (w, x, y, z)
  return btTransform(btQuaternion(q[1], q[2], q[3], q[0]), to_bt(pose.translation * kScale));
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
                        double friction) {
    states.push_back(std::make_unique<btDefaultMotionState>(at));
    btRigidBody::btRigidBodyConstructionInfo info(static_cast<btScalar>(mass), states.back().get(), shape, inertia);
    info.m_friction = static_cast<btScalar>(friction);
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
  // Per occupied cell: the bounding box of its points.
  struct Cell {
    Eigen::Vector3d lo, hi;
    int n = 0;
  };
  std::unordered_map<std::uint64_t, Cell> cells;
  for (Eigen::Index k = 0; k < p.cols(); ++k) {
    const Eigen::Vector3d q = p.col(k);
    const Eigen::Array3i c = ((q - lo) / cell).array().floor().cast<int>();
    // At most max_cells_per_axis + 1 cells per axis: 16 bits each suffice.
    const std::uint64_t key = (static_cast<std::uint64_t>(c[0]) << 32) | (static_cast<std::uint64_t>(c[1]) << 16) |
                              static_cast<std::uint64_t>(c[2]);
    auto [it, fresh] = cells.try_emplace(key);
    Cell& b = it->second;
    if (fresh) b.lo = b.hi = q;
    b.lo = b.lo.cwiseMin(q);
    b.hi = b.hi.cwiseMax(q);
    ++b.n;
  }
  // A cell of a flat face has a box of no thickness along the face normal;
  // it is thickened to 2 min_half_thickness towards the object's centroid
  // (inwards for a convex object; a thin wall's cell has points on both of
  // its sides and needs no thickening), so that a face resting on the table
  // or on the other object does not start sunk into it.
  const double t = 2.0 * options.min_half_thickness;
  for (const auto& [key, b] : cells) {
    Eigen::Vector3d blo = b.lo, bhi = b.hi;
    for (int a = 0; a < 3; ++a) {
      if (bhi[a] - blo[a] >= t) continue;
      if (mean[a] >= 0.5 * (blo[a] + bhi[a])) bhi[a] = blo[a] + t;
      else blo[a] = bhi[a] - t;
    }
    shape->centre.push_back(0.5 * (blo + bhi));
    shape->half_extent.push_back(0.5 * (bhi - blo));
    shape->points.push_back(b.n);
  }
  return std::string();
}

SimulationResult simulate(const std::array<CompoundShape, 2>& shapes, const std::array<Pose, 2>& poses,
                          const std::array<double, 2>& mass, double table_z, const FeasibilityOptions& options,
                          const std::array<Mobility, 2>& mobility) {
  World w;
  w.world.setGravity(btVector3(0, 0, static_cast<btScalar>(-kGravity * kScale)));
  // The table: a static plane z = table_z.
  w.shapes.push_back(std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), static_cast<btScalar>(table_z * kScale)));
  w.add_body(w.shapes.back().get(), 0.0, btVector3(0, 0, 0), btTransform::getIdentity(), options.friction);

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
      w.shapes.push_back(std::make_unique<btBoxShape>(to_bt(s.half_extent[k] * kScale)));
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
    const Mobility& m = mobility[static_cast<std::size_t>(i)];
    // A pinned object is part of the static world (mass 0).
    btRigidBody* b = w.add_body(w.shapes.back().get(), m.translate ? mass[static_cast<std::size_t>(i)] : 0.0,
                                m.translate ? inertia : btVector3(0, 0, 0), start[static_cast<std::size_t>(i)],
                                options.friction);
    if (m.rotation == Mobility::Rotation::kFixed) b->setAngularFactor(btVector3(0, 0, 0));
    if (m.rotation == Mobility::Rotation::kYawOnly) b->setAngularFactor(btVector3(0, 0, 1));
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
    r.final_poses[i].rotation = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
    const btVector3 t = object.getOrigin() / static_cast<btScalar>(kScale);
    r.final_poses[i].translation = Eigen::Vector3d(t.x(), t.y(), t.z());
  }
  return r;
}

}  // namespace spatialrel::physics
