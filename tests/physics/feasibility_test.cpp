// assess_feasibility on hand-built scenes: every object is a
// sampled mesh in its own frame, placed by its pose, as the imitator's
// objects are.
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Geometry>

#include "relation/analysis.hpp"
#include "physics/simulation.hpp"
#include "relation/scenes.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/feasibility.hpp"
#include "synth/catalog.hpp"

namespace spatialrel {
namespace {

using testing::about_x;
using testing::about_y;
using testing::bundled;

const Eigen::Matrix3d kI = Eigen::Matrix3d::Identity();
const TriangleMesh kBlock = synth::make_box({0.2, 0.2, 0.1});
const TriangleMesh kCube = synth::make_box({0.08, 0.08, 0.08});

// `mesh` sampled at `spacing` in its own frame; its pose turns it by `r`
// and puts its lowest point at z = bottom and its bounding-box centre at xy.
ObjectCloud object(const TriangleMesh& mesh, double spacing, const std::string& name = "object") {
  ObjectCloud o;
  o.name = name;
  o.points = sample_surface(mesh, spacing, 1);
  return o;
}
Pose pose(const ObjectCloud& o, const Eigen::Vector2d& xy, double bottom, const Eigen::Matrix3d& r = kI) {
  const Eigen::Matrix3Xd rotated = r * o.points.cast<double>();
  const Eigen::Vector3d lo = rotated.rowwise().minCoeff(), hi = rotated.rowwise().maxCoeff();
  Pose p;
  const Eigen::Quaterniond q(r);
  p.rotation = q;
  p.translation = Eigen::Vector3d(xy.x() - 0.5 * (lo.x() + hi.x()), xy.y() - 0.5 * (lo.y() + hi.y()), bottom - lo.z());
  return p;
}
Scene scene(const ObjectCloud& a, const Pose& pa, const ObjectCloud& b, const Pose& pb) {
  Scene s;
  s.objects = {a, b};
  s.poses = {pa, pb};
  return s;
}

// A collision shape of one box of half-extents `half`, centred on its origin.
physics::CompoundShape single_box(const Eigen::Vector3d& half) {
  physics::CompoundShape s;
  s.centre = {Eigen::Vector3d::Zero()};
  s.half_extent = {half};
  s.points = {100};
  return s;
}

bool mentions(const FeasibilitySummary& r, const std::string& what) {
  return r.BriefReport().find(what) != std::string::npos;
}

TEST(Feasibility, StableStackStaysPut) {
  const ObjectCloud block = object(kBlock, 0.003), cube = object(kCube, 0.003);
  const FeasibilitySummary r =
      assess_feasibility(scene(block, pose(block, {0, 0}, 0), cube, pose(cube, {0.03, -0.02}, 0.1005)));
  EXPECT_TRUE(r.feasible) << r.FullReport();
  EXPECT_TRUE(r.simulated);
  EXPECT_EQ(r.BriefReport(), "feasible");
  for (int i = 0; i < 2; ++i) {
    EXPECT_GT(r.shape_boxes[i], 10);
    // The cube starts 0.5 mm above the block and drops onto it.
    EXPECT_LT(r.displacement[i], 0.001) << r.FullReport();
    EXPECT_LT(r.rotation_deg[i], 0.5) << r.FullReport();
  }
  EXPECT_GT(r.stack_com_margin, 0.05);
}

TEST(Feasibility, InterpenetratingBoxes) {
  const ObjectCloud block = object(kBlock, 0.003), cube = object(kCube, 0.003);
  // The cube 4 mm into the block's side: the oracle's plausibility allows
  // 5 mm, feasibility 2 mm.
  const Scene s = scene(block, pose(block, {0, 0}, 0), cube, pose(cube, {0.1 + 0.04 - 0.004, 0}, 0));
  const FeasibilitySummary r = assess_feasibility(s);
  EXPECT_TRUE(r.interpenetrating) << r.FullReport();
  EXPECT_FALSE(r.feasible);
  EXPECT_TRUE(mentions(r, "interpenetrating")) << r.BriefReport();
  EXPECT_FALSE(r.unsupported[0] || r.unsupported[1] || r.unstable[0] || r.unstable[1]) << r.FullReport();
  EXPECT_TRUE(assess_plausibility(s).plausible);
  // 1 cm apart: feasible.
  const FeasibilitySummary apart =
      assess_feasibility(scene(block, pose(block, {0, 0}, 0), cube, pose(cube, {0.1 + 0.04 + 0.01, 0}, 0)));
  EXPECT_TRUE(apart.feasible) << apart.FullReport();
}

TEST(Feasibility, FloatingCubeFallsInTheSimulation) {
  const ObjectCloud block = object(kBlock, 0.003), cube = object(kCube, 0.003);
  const FeasibilitySummary r =
      assess_feasibility(scene(block, pose(block, {0, 0}, 0), cube, pose(cube, {0.2, 0}, 0.03)));
  EXPECT_FALSE(r.feasible);
  EXPECT_TRUE(r.unsupported[1]) << r.FullReport();
  EXPECT_FALSE(r.unsupported[0]);
  EXPECT_TRUE(r.moved[1]);
  EXPECT_NEAR(r.displacement[1], 0.03, 0.005) << r.FullReport();
  EXPECT_FALSE(r.moved[0]);
  EXPECT_TRUE(mentions(r, "object 1 floating")) << r.BriefReport();
  EXPECT_TRUE(mentions(r, "object 1 moved")) << r.BriefReport();
}

TEST(Feasibility, GivenTable) {
  const ObjectCloud block = object(kBlock, 0.003), cube = object(kCube, 0.003);
  const Scene stack = scene(block, pose(block, {0, 0}, 0.05), cube, pose(cube, {0, 0}, 0.1505));
  FeasibilityOptions o;
  o.fixed_table = true;
  o.table_z = 0.0;
  // The whole stack 5 cm above the table: both fall.
  const FeasibilitySummary r = assess_feasibility(stack, o);
  EXPECT_TRUE(r.off_table) << r.FullReport();
  EXPECT_FALSE(r.feasible);
  EXPECT_TRUE(r.moved[0] && r.moved[1]) << r.FullReport();
  EXPECT_TRUE(mentions(r, "above the table")) << r.BriefReport();
  // On a table at 5 cm it is fine; without a given table too.
  o.table_z = 0.05;
  EXPECT_TRUE(assess_feasibility(stack, o).feasible) << assess_feasibility(stack, o).FullReport();
  EXPECT_TRUE(assess_feasibility(stack).feasible);
  // Sunk 1 cm into the table.
  o.table_z = 0.06;
  const FeasibilitySummary sunk = assess_feasibility(stack, o);
  EXPECT_TRUE(sunk.off_table);
  EXPECT_TRUE(mentions(sunk, "into the table")) << sunk.BriefReport();
}

// A cube tipped 30 degrees onto an edge topples (the static rule and the
// simulation agree); tipped 45 degrees, balanced on the edge, the static
// rule rejects it.
TEST(Feasibility, CubeOnAnEdge) {
  const ObjectCloud block = object(kBlock, 0.003), cube = object(kCube, 0.003);
  const Pose far = pose(block, {0.5, 0}, 0);
  const FeasibilitySummary tipped = assess_feasibility(scene(cube, pose(cube, {0, 0}, 0, about_x(30)), block, far));
  EXPECT_FALSE(tipped.feasible);
  EXPECT_TRUE(tipped.unstable[0]) << tipped.FullReport();
  EXPECT_TRUE(tipped.moved[0]) << tipped.FullReport();
  EXPECT_GT(tipped.rotation_deg[0], 20.0) << tipped.FullReport();
  EXPECT_FALSE(tipped.moved[1]);
  const FeasibilitySummary balanced = assess_feasibility(scene(cube, pose(cube, {0, 0}, 0, about_x(45)), block, far));
  EXPECT_TRUE(balanced.unstable[0]) << balanced.FullReport();
  EXPECT_FALSE(balanced.feasible);
  EXPECT_TRUE(mentions(balanced, "object 0 unstable")) << balanced.BriefReport();
  // On a face it is feasible.
  EXPECT_TRUE(assess_feasibility(scene(cube, pose(cube, {0, 0}, 0), block, far)).feasible);
}

// A cube overhanging the block's corner with its centroid beyond the edge:
// on top at the corner for the relation, but it falls.
TEST(Feasibility, OverhangingCubeFalls) {
  const ObjectCloud block = object(kBlock, 0.003), cube = object(kCube, 0.003);
  const FeasibilitySummary r =
      assess_feasibility(scene(block, pose(block, {0, 0}, 0), cube, pose(cube, {0.12, 0.12}, 0.1005)));
  EXPECT_FALSE(r.feasible);
  EXPECT_TRUE(r.unstable[1]) << r.FullReport();
  EXPECT_TRUE(r.moved[1]) << r.FullReport();
}

// A post with a shelf reaching out on one side (one object: the union of two
// sampled boxes) stands on its own; a cube on the shelf's far end is held by
// the shelf, but the stack's combined centroid lies beyond the post's foot,
// so the whole falls over.
TEST(Feasibility, StackWhoseCombinedCentroidOverhangs) {
  const Eigen::Matrix3Xf post = sample_surface(synth::make_box({0.04, 0.04, 0.1}), 0.003, 1);
  const Eigen::Matrix3Xf shelf = sample_surface(synth::make_box({0.12, 0.04, 0.01}), 0.003, 2);
  ObjectCloud base;
  base.name = "post with shelf";
  base.points.resize(3, post.cols() + shelf.cols());
  // make_box is centred at the origin: the post's foot spans x in [-2, 2] cm,
  // the shelf x in [-2, 10] cm on top of it.
  base.points << post, (shelf.colwise() + Eigen::Vector3f(0.04f, 0.0f, 0.055f));
  const ObjectCloud cube = object(kCube, 0.003);
  // Placed with its bounding box centred at x = 0: the foot spans x in
  // [-6, -2] cm, the shelf [-6, 6] cm, its top at 11 cm; the base's
  // centroid (surface density) lies at x = -2.4 cm, over the foot. The
  // 8 cm cube on the shelf's end spans [-2, 6] cm: the combined centroid is
  // at about x = 0, 2 cm beyond the foot.
  const Pose base_pose = pose(base, {0.0, 0}, 0);
  const Pose on_shelf = pose(cube, {0.02, 0}, 0.1105);
  const FeasibilitySummary r = assess_feasibility(scene(base, base_pose, cube, on_shelf));
  EXPECT_FALSE(r.unstable[0]) << r.FullReport();  // each alone is held
  EXPECT_FALSE(r.unstable[1]) << r.FullReport();
  EXPECT_TRUE(r.stack_unstable) << r.FullReport();
  EXPECT_LT(r.stack_com_margin, 0.0);
  EXPECT_TRUE(mentions(r, "stack unstable")) << r.BriefReport();
  EXPECT_TRUE(r.moved[0] || r.moved[1]) << r.FullReport();
  EXPECT_FALSE(r.feasible);
  // The base alone stands.
  const FeasibilitySummary alone =
      assess_feasibility(scene(base, base_pose, cube, pose(cube, {0.5, 0}, 0)));
  EXPECT_TRUE(alone.feasible) << alone.FullReport();
}

// The bowl keeps its cavity in the compound of boxes: the can stands inside.
TEST(Feasibility, CanInBowl) {
  const ObjectCloud bowl = object(bundled("bowl.obj"), 0.003), can = object(bundled("can.obj"), 0.003);
  const FeasibilitySummary r =
      assess_feasibility(scene(bowl, pose(bowl, {0, 0}, 0), can, pose(can, {0, 0}, 0.0045)));
  EXPECT_TRUE(r.feasible) << r.FullReport();
  EXPECT_TRUE(r.simulated);
  // It settles on the coarse boxes of the curved floor, well within 1 cm.
  EXPECT_FALSE(r.moved[0] || r.moved[1]) << r.FullReport();
  EXPECT_LT(r.displacement[1], 0.008) << r.FullReport();
}

// The bottle tipped 25 degrees, its rim on the ground and its shoulder
// against the box's side: held by friction and the box.
TEST(Feasibility, BottleLeaningOnBox) {
  const ObjectCloud box = object(synth::make_box({0.2, 0.14, 0.25}), 0.003);
  const ObjectCloud bottle = object(load_mesh(testing::real_mesh("bottle.obj")), 0.003, "bottle");
  const Eigen::Matrix3d tilt = about_y(-25);
  const Eigen::Matrix3Xd rotated = tilt * bottle.points.cast<double>();
  const double width = rotated.row(0).maxCoeff() - rotated.row(0).minCoeff();
  const FeasibilitySummary r = assess_feasibility(
      scene(box, pose(box, {0, 0}, 0), bottle, pose(bottle, {0.1 + 0.0005 + width / 2, 0}, 0, tilt)));
  EXPECT_TRUE(r.statics.support[1].leaning) << r.FullReport();
  EXPECT_TRUE(r.feasible) << r.FullReport();
  // Without the box it falls over.
  const FeasibilitySummary alone = assess_feasibility(
      scene(box, pose(box, {-0.5, 0}, 0), bottle, pose(bottle, {0.1 + 0.0005 + width / 2, 0}, 0, tilt)));
  EXPECT_FALSE(alone.feasible);
  EXPECT_TRUE(alone.moved[1]) << alone.FullReport();
  EXPECT_GT(alone.rotation_deg[1], 20.0) << alone.FullReport();
}

// Leaning steeper, 35 degrees from the vertical, on the same box: a rigid
// body leaning on a wall stands while tan 35 = 0.70 < 2 mu (friction at both
// contacts helps further). With Bullet's default single friction direction
// per contact (simulation.cpp) both slid and turned by 9-17 degrees; with two
// they stay.
TEST(Feasibility, CanAndCartonLeaningSteeplyOnBox) {
  const ObjectCloud box = object(synth::make_box({0.2, 0.14, 0.25}), 0.003);
  for (const char* mesh : {"can.obj", "milk.obj"}) {
    const ObjectCloud leaning = object(load_mesh(testing::real_mesh(mesh)), 0.003, mesh);
    const Eigen::Matrix3d tilt = about_y(-35);
    const Eigen::Matrix3Xd rotated = tilt * leaning.points.cast<double>();
    const double width = rotated.row(0).maxCoeff() - rotated.row(0).minCoeff();
    const FeasibilitySummary r = assess_feasibility(
        scene(box, pose(box, {0, 0}, 0), leaning, pose(leaning, {0.1 + 0.0005 + width / 2, 0}, 0, tilt)));
    EXPECT_TRUE(r.statics.support[1].leaning) << mesh << "\n" << r.FullReport();
    EXPECT_TRUE(r.feasible) << mesh << "\n" << r.FullReport();
    EXPECT_LT(r.rotation_deg[1], 5.0) << mesh;
  }
}

// A can standing in an open box, 1 mm from its wall and its floor: the
// compound's boxes where the floor meets the wall are split (refine_levels)
// so that they do not fill the cavity's corner and push the can aside.
TEST(Feasibility, CanStandingInACornerOfAnOpenBox) {
  // 26 x 18 x 10 cm, walls and floor 8 mm thick (the generator's fruit crate).
  const double H = 0.10, wall = 0.008;
  const TriangleMesh open_box = synth::make_swept({{-1, 0}, {0, 0}, {0, H}, {wall, H}, {wall, wall}, {-1, wall}},
                                                  Eigen::Vector2d(0.13, 0.09), false, 4);
  const ObjectCloud crate = object(open_box, 0.002, "crate");
  const ObjectCloud can = object(bundled("can.obj"), 0.002, "can");
  const double r = 0.5 * (can.points.row(0).maxCoeff() - can.points.row(0).minCoeff());
  const Pose crate_pose = pose(crate, {0, 0}, 0);
  const Pose can_pose = pose(can, {0.13 - wall - 0.001 - r, 0.09 - wall - 0.001 - r}, wall + 0.001);
  const FeasibilitySummary r_default = assess_feasibility(scene(crate, crate_pose, can, can_pose));
  EXPECT_TRUE(r_default.feasible) << r_default.FullReport();
  EXPECT_FALSE(r_default.moved[1]) << r_default.FullReport();
  // One box per cell: the corner boxes fill the cavity and push the can.
  FeasibilityOptions coarse;
  coarse.refine_levels = 0;
  const FeasibilitySummary r_coarse = assess_feasibility(scene(crate, crate_pose, can, can_pose), coarse);
  EXPECT_FALSE(r_coarse.feasible) << r_coarse.FullReport();
  EXPECT_GT(r_coarse.displacement[1], 2 * r_default.displacement[1]);
}

// A handful of points, a single plane: no collision shape, the static checks
// only, and the report says so.
TEST(Feasibility, ObjectsWithoutACollisionShape) {
  const ObjectCloud block = object(kBlock, 0.003);
  ObjectCloud few;
  few.name = "few";
  few.points = object(kCube, 0.003).points.leftCols(12);
  const FeasibilitySummary r = assess_feasibility(scene(block, pose(block, {0, 0}, 0), few, pose(few, {0.3, 0}, 0)));
  EXPECT_FALSE(r.simulated);
  EXPECT_FALSE(r.shape_problem[1].empty());
  EXPECT_TRUE(r.shape_problem[0].empty());
  EXPECT_TRUE(mentions(r, "object 1: no collision shape (12 points < 30); static checks only")) << r.BriefReport();

  ObjectCloud sheet;
  sheet.name = "sheet";
  sheet.points.resize(3, 400);
  for (int k = 0; k < 400; ++k) sheet.points.col(k) << 0.005f * (k % 20), 0.005f * (k / 20), 0.0f;
  const FeasibilitySummary flat =
      assess_feasibility(scene(block, pose(block, {0, 0}, 0), sheet, pose(sheet, {0.3, 0}, 0)));
  EXPECT_FALSE(flat.simulated);
  EXPECT_TRUE(mentions(flat, "a single plane")) << flat.BriefReport();
  // Statically it lies flat on the table: feasible as far as checked.
  EXPECT_TRUE(flat.feasible) << flat.FullReport();
  EXPECT_NE(flat.BriefReport().find("static checks only"), std::string::npos);
}

// Golden test of the simulation's friction: a 10 x 10 x 5 cm block on a
// pinned slab tilted by a. Coulomb: it holds while tan a < mu, and above
// slides from rest with acceleration g (sin a - mu cos a), d = a t^2 / 2.
TEST(Feasibility, BlockOnAnInclineFollowsCoulomb) {
  const std::array<physics::CompoundShape, 2> shapes{
      {single_box({2.0, 2.0, 0.01}), single_box({0.05, 0.05, 0.025})}};
  std::array<ObjectFreedom, 2> mobility;
  mobility[0].translate = false;  // the slab is part of the static world
  FeasibilityOptions o;
  o.rest_seconds = 0;  // always the full simulation_seconds
  for (const double mu : {0.3, 0.6}) {
    o.friction = mu;
    const double limit = std::atan(mu) * 180 / M_PI;  // 16.7 and 31.0 degrees
    for (const double deg : {limit - 3, limit - 1, limit + 2, limit + 4}) {
      const double a = deg * M_PI / 180;
      const Eigen::Quaterniond q(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()));
      Pose slab, block;
      slab.rotation = q;
      slab.translation = Eigen::Vector3d(0, 0, 1.5);
      block.rotation = slab.rotation;
      block.translation = slab.translation + q * Eigen::Vector3d(0, 0, 0.01 + 0.025 + 0.0002);
      const physics::SimulationResult r = physics::simulate(shapes, {slab, block}, {1.0, 1.0}, 0.0, o, mobility);
      const double t = o.simulation_seconds;
      const double expected = std::max(0.0, 0.5 * 9.81 * (std::sin(a) - mu * std::cos(a)) * t * t);
      SCOPED_TRACE(::testing::Message() << "mu " << mu << ", incline " << deg << " deg: moved " << r.displacement[1]
                                        << " m (expected " << expected << "), turned " << r.rotation_deg[1] << " deg");
      EXPECT_EQ(r.displacement[0], 0.0);
      if (expected == 0.0) {
        EXPECT_LT(r.displacement[1], 0.001);
        EXPECT_LT(r.rotation_deg[1], 0.5);
      } else {
        EXPECT_NEAR(r.displacement[1], expected, 0.1 * expected);
        EXPECT_LT(r.rotation_deg[1], 15.0);  // it slides (turning a little), it does not tumble
      }
    }
  }
}

// Golden test of a lean: a plank (2 x 10 x 30 cm) leaning at theta from
// the vertical against a heavy block, friction mu at the floor and at the
// block. The ladder's statics: it stands while tan theta <= 2 mu / (1 - mu^2),
// 33.4 degrees for mu = 0.3; beyond, its foot slides out and it falls.
TEST(Feasibility, PlankLeaningOnABlockStandsUpToTheLadderLimit) {
  const Eigen::Vector3d plank(0.01, 0.05, 0.15), block(0.1, 0.1, 0.15);
  FeasibilityOptions o;
  o.rest_seconds = 0;
  o.friction = 0.3;
  const double limit = std::atan(2 * 0.3 / (1 - 0.3 * 0.3)) * 180 / M_PI;
  for (const double deg : {10.0, limit - 5, limit + 5}) {
    const Eigen::Quaterniond q(Eigen::AngleAxisd(deg * M_PI / 180, Eigen::Vector3d::UnitY()));
    double lowest = 1e9, front = -1e9;  // of the plank's corners
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d corner =
          q * Eigen::Vector3d((c & 1 ? 1 : -1) * plank.x(), (c & 2 ? 1 : -1) * plank.y(), (c & 4 ? 1 : -1) * plank.z());
      lowest = std::min(lowest, corner.z());
      front = std::max(front, corner.x());
    }
    Pose p, b;
    p.rotation = q;
    p.translation = Eigen::Vector3d(0, 0, 0.0002 - lowest);
    b.rotation = Eigen::Quaterniond::Identity();
    b.translation = Eigen::Vector3d(front + 0.0005 + block.x(), 0, block.z() + 0.0002);
    const physics::SimulationResult r =
        physics::simulate({single_box(plank), single_box(block)}, {p, b}, {1.0, 20.0}, 0.0, o);
    SCOPED_TRACE(::testing::Message() << "lean " << deg << " deg (limit " << limit << "): plank moved "
                                      << r.displacement[0] << " m, turned " << r.rotation_deg[0] << " deg");
    EXPECT_LT(r.displacement[1], 0.001);  // the block stays
    if (deg < limit) {
      EXPECT_LT(r.displacement[0], 0.002);
      EXPECT_LT(r.rotation_deg[0], 0.5);
    } else {
      EXPECT_GT(r.rotation_deg[0], 20.0);
    }
  }
}

TEST(Feasibility, RejectsBadInput) {
  const ObjectCloud block = object(kBlock, 0.003), cube = object(kCube, 0.003);
  const Scene s = scene(block, pose(block, {0, 0}, 0), cube, pose(cube, {0.3, 0}, 0));
  FeasibilityOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.plausibility.max_penetration = -1;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("max_penetration"), std::string::npos) << why;
  EXPECT_DOUBLE_EQ(FeasibilityOptions().plausibility.max_penetration, 0.002);
  EXPECT_THROW(assess_feasibility(s, o), OptionsError);
  o = FeasibilityOptions();
  o.time_step = 0;
  EXPECT_THROW(assess_feasibility(s, o), OptionsError);
  o = FeasibilityOptions();
  o.max_cells_per_axis = 1000;
  EXPECT_FALSE(o.IsValid(&why));
  Scene bad = s;
  bad.objects[1].points(0, 0) = std::nanf("");
  EXPECT_THROW(assess_feasibility(bad), DataError);
}

}  // namespace
}  // namespace spatialrel
