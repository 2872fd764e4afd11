// The depth camera: visibility (objects and the table occlude), the noise
// model measured on a plane, determinism, the drawn poses.
#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include "perception/scans.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/perception.hpp"

namespace spatialrel {
namespace {

int count_label(const Scan& scan, int label) {
  int n = 0;
  for (int l : scan.labels) n += l == label;
  return n;
}

// A camera at the world origin looking along world +z (identity pose).
CameraOptions fixed_camera(const Pose& pose = Pose::Identity()) {
  CameraOptions c;
  c.use_pose = true;
  c.world_T_camera = pose;
  c.table = false;
  c.noise = DepthNoise::None();
  return c;
}

// Object 0 a 20 cm square at depth `front`, object 1 a 5 cm square at
// depth `back`, offset sideways by `offset`.
Scene two_squares(double front, double back, double offset) {
  Scene s;
  s.objects[0].points = testing::square(0.2, 0.002);
  s.objects[1].points = testing::square(0.05, 0.002);
  s.poses[0].translation = Eigen::Vector3d(0, 0, front);
  s.poses[1].translation = Eigen::Vector3d(offset, 0, back);
  return s;
}

TEST(DepthCamera, ASurfaceHidesWhatIsBehindIt) {
  const Scan hidden = render_view(two_squares(0.5, 0.7, 0.0), fixed_camera(), 1);
  EXPECT_GT(count_label(hidden, 0), 1000);
  EXPECT_EQ(count_label(hidden, 1), 0) << "points of the square behind show through";
  // Moved aside, the back square is seen: the test above can fail.
  const Scan aside = render_view(two_squares(0.5, 0.7, 0.3), fixed_camera(), 1);
  EXPECT_GT(count_label(aside, 1), 100);
  // Every pixel of the front square is covered (no holes between samples):
  // it spans 0.2 / 0.5 * 285 = 114 pixels a side.
  EXPECT_GT(count_label(hidden, 0), 0.95 * 114 * 114);
}

TEST(DepthCamera, TheTableHidesWhatStandsOnItFromBelow) {
  Scene s;
  s.objects[0].points = testing::box_on_table({0.1, 0.1, 0.1}, 0.0, 0.0, 1);
  s.objects[1].points = testing::box_on_table({0.05, 0.05, 0.05}, 0.12, 0.0, 2);
  // Looking up from 40 cm below the table (camera z = world +z).
  CameraOptions below = fixed_camera(Pose::FromAxisAngle(Eigen::Vector3d::UnitX(), 0.0, Eigen::Vector3d(0, 0, -0.4)));
  below.table = true;
  const Scan scan = render_view(s, below, 1);
  EXPECT_GT(count_label(scan, kTableLabel), 1000);
  // Only points at the table's own level (the boxes' lower edges, in
  // contact with it) may win the depth test against it.
  int above = 0;
  for (Eigen::Index i = 0; i < scan.size(); ++i) {
    above += scan.labels[static_cast<std::size_t>(i)] != kTableLabel && scan.points(2, i) > 0.002f;
  }
  EXPECT_EQ(above, 0);
  below.table = false;
  const Scan open = render_view(s, below, 1);
  EXPECT_GT(count_label(open, 0), 1000);
  EXPECT_GT(count_label(open, 1), 200);
}

// The depth of a fronto-parallel plane at `depth`, its standard deviation
// over the pixels away from its edges.
double depth_std(double depth, const DepthNoise& noise) {
  Scene s;
  s.objects[0].points = testing::square(0.3 * depth, 0.001 * depth);
  s.objects[1].points = testing::square(0.02, 0.002);
  s.poses[0].translation = Eigen::Vector3d(0, 0, depth);
  s.poses[1].translation = Eigen::Vector3d(0, 0, depth + 0.5);  // hidden behind
  CameraOptions c = fixed_camera();
  c.noise = noise;
  const Scan scan = render_view(s, c, 7);
  double sum = 0, sum2 = 0;
  int n = 0;
  for (Eigen::Index i = 0; i < scan.size(); ++i) {
    if (scan.labels[static_cast<std::size_t>(i)] != 0) continue;
    const Eigen::Vector3f p = scan.points.col(i);
    if (std::fabs(p.x()) > 0.1 * depth || std::fabs(p.y()) > 0.1 * depth) continue;
    const double e = p.z() - depth;
    sum += e;
    sum2 += e * e;
    ++n;
  }
  EXPECT_GT(n, 2000);
  const double mean = sum / n;
  return std::sqrt(sum2 / n - mean * mean);
}

TEST(DepthCamera, AxialNoiseGrowsWithDepthAsTheModelSays) {
  DepthNoise noise = DepthNoise::None();
  noise.axial_a = 0.0012;
  noise.axial_b = 0.0019;
  for (double z : {0.6, 1.0, 1.6}) {
    const double expected = noise.axial_a + noise.axial_b * z * z;
    EXPECT_NEAR(depth_std(z, noise), expected, 0.08 * expected) << "at depth " << z;
  }
  EXPECT_LT(depth_std(0.6, noise), 0.7 * depth_std(1.6, noise));
}

TEST(DepthCamera, DepthIsQuantisedInDisparity) {
  DepthNoise noise = DepthNoise::None();
  noise.quantisation = 0.0029;
  noise.axial_a = 0.004;  // spread the depths over several steps
  for (double z : {0.8, 1.5}) {
    Scene s;
    s.objects[0].points = testing::square(0.3 * z, 0.001 * z);
    s.objects[1].points = testing::square(0.02, 0.002);
    s.poses[0].translation = Eigen::Vector3d(0, 0, z);
    s.poses[1].translation = Eigen::Vector3d(0, 0, z + 0.5);
    CameraOptions c = fixed_camera();
    c.noise = noise;
    const Scan scan = render_view(s, c, 3);
    std::set<float> depths;
    for (Eigen::Index i = 0; i < scan.size(); ++i) depths.insert(scan.points(2, i));
    ASSERT_GE(depths.size(), 3u);
    // Neighbouring levels near z are one disparity step apart: q z^2.
    float last = -1.0f;
    double step = 1e9;
    for (float d : depths) {
      if (last > 0 && std::fabs(d - z) < 0.02) step = std::min(step, static_cast<double>(d - last));
      last = d;
    }
    EXPECT_NEAR(step, noise.quantisation * z * z, 0.1 * noise.quantisation * z * z) << "at depth " << z;
  }
}

TEST(DepthCamera, GrazingSurfacesDropOut) {
  // A square turned 80 degrees from facing the camera: beyond the start of
  // the dropout ramp (70) most of it is lost; facing the camera none.
  Scene s = two_squares(0.6, 1.2, 0.5);
  CameraOptions c = fixed_camera();
  c.noise = DepthNoise::None();
  c.noise.grazing_start_deg = 70.0;
  c.noise.grazing_end_deg = 85.0;
  const int facing = count_label(render_view(s, c, 1), 0);
  s.poses[0].rotation = Eigen::Quaterniond(Eigen::AngleAxisd(80.0 * 3.14159265358979 / 180.0, Eigen::Vector3d::UnitY()));
  CameraOptions none = c;
  none.noise = DepthNoise::None();
  const int turned_clean = count_label(render_view(s, none, 1), 0);
  const int turned = count_label(render_view(s, c, 1), 0);
  EXPECT_GT(facing, 8000);
  EXPECT_GT(turned_clean, 500);
  EXPECT_LT(turned, 0.6 * turned_clean);
}

TEST(DepthCamera, SameSeedSameScanAndTheCameraIsKept) {
  Scene s;
  s.objects[0].points = testing::box_on_table({0.1, 0.08, 0.12}, 0, 0, 1);
  s.objects[1].points = testing::box_on_table({0.06, 0.06, 0.06}, 0.15, 0.02, 2);
  CameraOptions c;  // drawn pose, table, default noise
  const Scan a = render_view(s, c, 11), b = render_view(s, c, 11), other = render_view(s, c, 12);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_TRUE(a.points == b.points);
  EXPECT_EQ(a.labels, b.labels);
  EXPECT_EQ(a.pixels, b.pixels);
  EXPECT_FALSE(a.size() == other.size() && a.points == other.points);
  // The drawn pose: within the distance range of the scene's centre, above
  // the table, and looking at the centre.
  ASSERT_TRUE(a.has_camera_pose);
  Eigen::Vector3d lo = s.world_points(0).rowwise().minCoeff().cast<double>();
  Eigen::Vector3d hi = s.world_points(0).rowwise().maxCoeff().cast<double>();
  lo = lo.cwiseMin(s.world_points(1).rowwise().minCoeff().cast<double>());
  hi = hi.cwiseMax(s.world_points(1).rowwise().maxCoeff().cast<double>());
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  const Eigen::Vector3d eye = a.world_T_camera.translation;
  EXPECT_GE((eye - centre).norm(), c.min_distance - 1e-9);
  EXPECT_LE((eye - centre).norm(), c.max_distance + 1e-9);
  EXPECT_GT(eye.z() - centre.z(), std::sin(c.min_elevation_deg * 3.14159265358979 / 180.0) * c.min_distance - 1e-9);
  const Eigen::Vector3d axis = a.world_T_camera.rotation_matrix().col(2);
  EXPECT_GT(axis.dot((centre - eye).normalized()), 1.0 - 1e-9);
  EXPECT_GT(count_label(a, 0), 200);
  EXPECT_GT(count_label(a, 1), 100);
  EXPECT_GT(count_label(a, kTableLabel), 5000);
}

TEST(DepthCamera, OptionsAreChecked) {
  CameraOptions c;
  std::string why;
  EXPECT_TRUE(c.IsValid(&why)) << why;
  c.fx = 0;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("focal"), std::string::npos);
  c = CameraOptions();
  c.noise.grazing_start_deg = 89;
  c.noise.grazing_end_deg = 80;
  EXPECT_FALSE(c.IsValid(&why));
  Scene s = two_squares(0.5, 0.7, 0.0);
  EXPECT_THROW(render_view(s, c, 1), OptionsError);
}

}  // namespace
}  // namespace spatialrel
