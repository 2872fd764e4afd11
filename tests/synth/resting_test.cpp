// Resting poses of objects from files (synth/resting.hpp): found by dropping
// the mesh in the rigid-body simulation, a cube has six equal rests, a cone
// stands on its base and never on its tip, and a bundled mesh given lying on
// its side is stood upright again.
#include <cmath>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "spatialrel/error.hpp"
#include "spatialrel/io.hpp"
#include "support/fixtures.hpp"
#include "synth/catalog.hpp"
#include "synth/resting.hpp"
#include "synth/user_objects.hpp"

namespace spatialrel {
namespace {

TriangleMesh cone(double radius, double height) {
  return synth::make_swept({{-1, 0}, {0, 0}, {-1, height}}, Eigen::Vector2d(radius, radius), true, 32);
}

TEST(RestingPoses, ACubeHasSixEqualRests) {
  const double side = 0.08;
  int drops = 0;
  const auto rests = synth::find_resting_poses(synth::make_box(Eigen::Vector3d::Constant(side)), {}, &drops);
  EXPECT_GE(drops, 14);
  ASSERT_EQ(rests.size(), 6u);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& r : rests) {
    // Face down, square to the axes: the support is the face and the
    // centre of mass is over its middle.
    EXPECT_NEAR(r.down.cwiseAbs().maxCoeff(), 1.0, 1e-9);
    EXPECT_NEAR(r.support_area, side * side, 0.05 * side * side);
    EXPECT_NEAR(r.com_height, side / 2, 1e-3);
    EXPECT_NEAR(r.com_margin, side / 2, 1e-3);
    EXPECT_NEAR(r.tip_deg, 45.0, 1.0);
    EXPECT_NEAR((r.rotation * r.down - -Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-9);
    sum += r.down;
  }
  // The six faces, each once.
  EXPECT_NEAR(sum.norm(), 0.0, 1e-9);
  // The file's orientation is a firm rest: it stays the upright.
  EXPECT_NEAR((rests.front().down - -Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-9);
}

TEST(RestingPoses, ABoxTurnedAnyhowHasItsSixRests) {
  // 12 x 7.5 x 4.5 cm, turned by an arbitrary rotation: the search finds
  // its faces in the box's own axes.
  TriangleMesh m = synth::make_box(Eigen::Vector3d(0.12, 0.075, 0.045));
  const Eigen::Matrix3d turn = (Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(1.1, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitX()))
                                   .toRotationMatrix();
  m.vertices = turn * m.vertices;
  const auto rests = synth::find_resting_poses(m);
  ASSERT_EQ(rests.size(), 6u);
  // The steadiest: flat on its largest face, the centre of mass 2.25 cm up.
  EXPECT_NEAR(std::abs(rests.front().down.dot(turn.col(2))), 1.0, 1e-3);
  EXPECT_NEAR(rests.front().com_height, 0.0225, 5e-4);
  EXPECT_NEAR(rests.front().support_area, 0.12 * 0.075, 5e-4);
  // Its rotation sets the box square to the axes: its box is the box's.
  const Eigen::Matrix3Xd upright = rests.front().rotation * m.vertices;
  const Eigen::Vector3d size = upright.rowwise().maxCoeff() - upright.rowwise().minCoeff();
  EXPECT_NEAR(size.prod(), 0.12 * 0.075 * 0.045, 1e-6);
  // Three pairs of opposite faces, each tipping at atan(half side / half
  // height) over its nearer edge: 59.0, 31.0 and 20.6 degrees.
  EXPECT_NEAR(rests[0].tip_deg, std::atan(3.75 / 2.25) * 180 / M_PI, 0.2);
  EXPECT_NEAR(rests[5].tip_deg, std::atan(2.25 / 6.0) * 180 / M_PI, 0.2);
}

TEST(RestingPoses, AConeStandsOnItsBaseNeverOnItsTip) {
  // Given upside down (tip down), as a file might hold it.
  TriangleMesh m = cone(0.04, 0.1);
  m.vertices = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix() * m.vertices;
  const auto rests = synth::find_resting_poses(m);
  ASSERT_FALSE(rests.empty());
  // Upright on its base, which is +z of the turned file.
  EXPECT_GT(rests.front().down.z(), 0.99);
  EXPECT_GT(rests.front().support_area, 0.5 * M_PI * 0.04 * 0.04);
  EXPECT_NEAR(rests.front().com_height, 0.025, 0.003);  // a quarter of the height
  for (const auto& r : rests) EXPECT_GT(r.down.z(), -0.9) << "rests on its tip";
}

TEST(RestingPoses, AMeshLyingOnItsSideIsStoodUpright) {
  const TriangleMesh bottle = load_mesh(testing::source_path("data/objects/real/mesh/bottle.obj"));
  TriangleMesh lying = bottle;
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  lying.vertices = turn * lying.vertices;
  const auto upright = synth::object_from_mesh("bottle", bottle, 0.12, "bottle.obj");
  const auto stood = synth::object_from_mesh("bottle", lying, 0.12, "lying.obj");
  ASSERT_FALSE(stood.rests.empty());
  // It stands on the face that was the file's bottom: turned, +y.
  EXPECT_NEAR((stood.rests.front().down - turn * -Eigen::Vector3d::UnitZ()).norm(), 0.0, 0.05);
  // As tall and as wide as the bottle given upright, with the same facts.
  EXPECT_NEAR(stood.half_extent.z(), upright.half_extent.z(), 0.002);
  EXPECT_NEAR(stood.half_extent.head<2>().maxCoeff(), upright.half_extent.head<2>().maxCoeff(), 0.002);
  EXPECT_EQ(stood.round, upright.round);
  EXPECT_EQ(stood.elongated, upright.elongated);
  EXPECT_EQ(stood.family, upright.family);
  EXPECT_TRUE(stood.elongated);
  // Lying on its side is a weaker rest than standing, if one at all.
  for (std::size_t k = 1; k < stood.rests.size(); ++k) {
    EXPECT_LE(stood.rests[k].tip_deg, stood.rests.front().tip_deg);
  }
}

TEST(RestingPoses, AFileUnitKeepsTheSizeAndAbsurdSizesNameTheFile) {
  // A 60 x 40 x 30 mm box written in millimetres.
  const TriangleMesh box = synth::make_box(Eigen::Vector3d(60, 40, 30));
  const auto kept = synth::object_from_mesh("box", box, 0.12, "box_mm.obj", nullptr, 0.001);
  EXPECT_NEAR(2 * kept.half_extent.maxCoeff(), 0.06, 1e-6);
  EXPECT_NEAR(kept.file_scale, 0.001, 1e-12);
  const auto fitted = synth::object_from_mesh("box", box, 0.12, "box_mm.obj");
  EXPECT_NEAR(2 * fitted.half_extent.maxCoeff(), 0.12, 1e-6);
  // Read as metres it would be 60 m long.
  try {
    synth::object_from_mesh("box", box, 0.12, "box_mm.obj", nullptr, 1.0);
    FAIL() << "a 60 m object was accepted";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("box_mm.obj"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--units"), std::string::npos) << e.what();
  }
  EXPECT_THROW(synth::object_from_mesh("box", box, 0.12, "box_mm.obj", nullptr, 1e-7), DataError);
}

}  // namespace
}  // namespace spatialrel
