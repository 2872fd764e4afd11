// The tabletop segmentation: rendered scans of generated scenes segmented
// into their two objects (IoU against the camera's ground truth), the table
// frame, the orders, and the errors.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <regex>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/random.hpp"
#include "perception/scans.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/perception.hpp"
#include "spatialrel/synth.hpp"

namespace spatialrel {
namespace {

const ObjectArranger& catalogue() {
  static const ObjectArranger objects = [] {
    ArrangerOptions o;
    o.point_spacing = 0.003;
    o.max_points_per_object = 20'000;
    return ObjectArranger(o);
  }();
  return objects;
}

// `count` scenes of `relation` of the generator's catalogue objects.
std::vector<Scene> generated(Relation relation, int count, std::uint64_t seed) {
  const ObjectArranger& objects = catalogue();
  core::Random rng(seed);
  std::vector<Scene> out;
  for (int tries = 0; static_cast<int>(out.size()) < count && tries < 400; ++tries) {
    const int base = static_cast<int>(rng.index(static_cast<std::uint64_t>(objects.num_objects())));
    const int other = static_cast<int>(rng.index(static_cast<std::uint64_t>(objects.num_objects())));
    if (base == other || !objects.can_arrange(relation, base, other)) continue;
    Scene s;
    if (objects.arrange(relation, base, other, seed * 1000 + static_cast<std::uint64_t>(tries), &s)) {
      out.push_back(s);
    }
  }
  EXPECT_EQ(static_cast<int>(out.size()), count) << relation_name(relation);
  return out;
}

struct Rates {
  int scans = 0, passed = 0, errors = 0;
  double iou_sum = 0.0, worst = 1.0, seconds = 0.0, render_seconds = 0.0;
};

// Renders two views of every scene and segments them; a scan passes when
// both objects' IoU reaches `threshold`.
Rates measure(const std::vector<Scene>& scenes, double threshold, bool colour, const char* what) {
  Rates r;
  CameraOptions camera;
  camera.colour = colour;
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    for (std::uint64_t view = 0; view < 2; ++view) {
      const auto start = std::chrono::steady_clock::now();
      const Scan scan = render_view(scenes[i], camera, 100 * i + view);
      r.render_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      ++r.scans;
      double iou = 0.0;
      std::string note;
      try {
        const SegmentationResult result = segment_tabletop(scan);
        iou = object_iou(scan.labels, result.labels);
        r.seconds += result.seconds;
        note = result.split;
      } catch (const DataError& e) {
        ++r.errors;
        note = e.what();
      }
      r.iou_sum += iou;
      r.worst = std::min(r.worst, iou);
      r.passed += iou >= threshold;
      if (iou < threshold) {
        std::printf("[%s] scene %zu view %d: IoU %.3f (%s)\n", what, i, static_cast<int>(view), iou, note.c_str());
      }
    }
  }
  std::printf("[%s] %d scans: %d with IoU >= %.1f, mean IoU %.3f, worst %.3f, %d errors, %.3f s per "
              "segmentation, %.3f s per render\n",
              what, r.scans, r.passed, threshold, r.iou_sum / r.scans, r.worst, r.errors,
              r.seconds / std::max(1, r.scans - r.errors), r.render_seconds / r.scans);
  return r;
}

TEST(Segmentation, ObjectsApartAreFoundWhole) {
  // Measured: 35 of 40, mean IoU 0.931 (docs/results/perception.md); the
  // bounds leave a margin of one scan for other compilers' last digits.
  const Rates r = measure(generated(Relation::kNextTo, 20, 1), 0.9, false, "apart");
  EXPECT_GE(r.passed, 34);
  EXPECT_GT(r.iou_sum / r.scans, 0.92);
}

TEST(Segmentation, ObjectsInContactAreSplitByShape) {
  std::vector<Scene> scenes = generated(Relation::kTouching, 10, 2);
  for (const Scene& s : generated(Relation::kOnTop, 10, 3)) scenes.push_back(s);
  // Measured: 30 of 40, mean IoU 0.768; LCCP cuts some objects at their
  // own concave edges (a mug's handle, a bowl's inside) and the merge of its
  // segments does not always join those pieces back. The bounds leave a
  // margin of two scans: PCL's supervoxels are not exactly reproducible.
  const Rates r = measure(scenes, 0.8, false, "contact, depth only");
  EXPECT_GE(r.passed, 28);
  EXPECT_GT(r.iou_sum / r.scans, 0.75);
}

TEST(Segmentation, ObjectsInContactAreSplitByColour) {
  std::vector<Scene> scenes = generated(Relation::kTouching, 10, 2);
  for (const Scene& s : generated(Relation::kOnTop, 10, 3)) scenes.push_back(s);
  // Measured: 39 of 40, mean IoU 0.936.
  const Rates r = measure(scenes, 0.8, true, "contact, colour");
  EXPECT_GE(r.passed, 38);
  EXPECT_GT(r.iou_sum / r.scans, 0.92);
}

using testing::from_minus_y;
using testing::two_boxes;

TEST(Segmentation, TableFrameKeepsAZUpScansCoordinates) {
  const Scene scene = two_boxes();
  const Scan scan = render_view(scene, from_minus_y(), 5);
  const SegmentationResult r = segment_tabletop(scan);
  EXPECT_EQ(r.clusters.size(), 2u);
  EXPECT_EQ(r.split, "none");
  EXPECT_GT(object_iou(scan.labels, r.labels), 0.9);
  // Largest first: the big box is object 0; the table frame is the world's
  // up to the plane fit, so the objects are where they were.
  EXPECT_NEAR(r.scene.poses[0].translation.x(), 0.1, 0.02);
  EXPECT_NEAR(r.scene.poses[1].translation.x(), -0.1, 0.02);
  EXPECT_NEAR(r.plane.z(), 1.0, 1e-3);
  EXPECT_NEAR(r.table_T_input.translation.norm(), 0.0, 0.005);
  ASSERT_TRUE(r.has_camera_pose);
  EXPECT_NEAR((r.table_T_camera.translation - scan.world_T_camera.translation).norm(), 0.0, 0.01);
  // The scene's table is at z = 0: nothing of the objects below it.
  for (int k = 0; k < 2; ++k) EXPECT_GT(r.scene.world_points(k).row(2).minCoeff(), -0.002f);

  // The same scan in a camera's own frame (the points as the sensor gives
  // them) gives the same objects in the same table frame, up to a turn about z.
  Scan own = scan;
  const Eigen::Isometry3f camera_T_world = scan.world_T_camera.isometry().inverse().cast<float>();
  own.points = camera_T_world * scan.points;
  own.world_T_camera = Pose::Identity();
  const SegmentationResult r2 = segment_tabletop(own);
  double per[2], per2[2];
  object_iou(scan.labels, r.labels, per);
  EXPECT_GT(object_iou(own.labels, r2.labels, per2), 0.85) << per[0] << " " << per[1] << " / " << per2[0] << " " << per2[1];
  const double d1 = (r.scene.poses[0].translation - r.scene.poses[1].translation).norm();
  const double d2 = (r2.scene.poses[0].translation - r2.scene.poses[1].translation).norm();
  EXPECT_NEAR(d1, d2, 0.005);
  EXPECT_NEAR(r2.scene.poses[0].translation.z(), r.scene.poses[0].translation.z(), 0.005);
}

TEST(Segmentation, TheOrderRules) {
  const Scene scene = two_boxes();
  const Scan scan = render_view(scene, from_minus_y(), 5);
  SegmentationOptions o;
  const SegmentationResult largest = segment_tabletop(scan, o);
  EXPECT_GT(largest.objects[0].points, largest.objects[1].points);
  EXPECT_NEAR(largest.objects[0].centroid.x(), 0.1, 0.02);
  o.order = ObjectOrder::kNearest;
  o.nearest_point = Eigen::Vector3d(-0.1, 0.0, 0.0);
  const SegmentationResult nearest = segment_tabletop(scan, o);
  EXPECT_NEAR(nearest.objects[0].centroid.x(), -0.1, 0.02);
  // Seen from -y, world -x is on the image's left.
  o.order = ObjectOrder::kLeftToRight;
  const SegmentationResult left = segment_tabletop(scan, o);
  EXPECT_NEAR(left.objects[0].centroid.x(), -0.1, 0.02);
  // Seen from +y, the other way round.
  CameraOptions behind = from_minus_y();
  behind.min_azimuth_deg = behind.max_azimuth_deg = 90.0;
  const SegmentationResult right = segment_tabletop(render_view(scene, behind, 5), o);
  EXPECT_NEAR(right.objects[0].centroid.x(), 0.1, 0.02);
  // Without a camera pose, left to right means nothing.
  EXPECT_THROW(segment_tabletop(scan.points, o), OptionsError);
}

TEST(Segmentation, NoPlaneIsAnError) {
  core::Random rng(4);
  Eigen::Matrix3Xf blob(3, 4000);
  for (Eigen::Index i = 0; i < blob.cols(); ++i) {
    for (int k = 0; k < 3; ++k) blob(k, i) = static_cast<float>(0.2 * rng.gaussian());
  }
  try {
    segment_tabletop(blob, {}, "blob.pcd");
    FAIL() << "no error";
  } catch (const DataError& e) {
    EXPECT_EQ(e.path(), "blob.pcd");
    EXPECT_NE(e.problem().find("no support plane found"), std::string::npos) << e.what();
  }
}

TEST(Segmentation, OneObjectIsAnError) {
  // A convex box seen by the camera is not split (LCCP finds one part).
  try {
    segment_tabletop(testing::one_box_scan(), {}, "one.pcd");
    FAIL() << "no error";
  } catch (const DataError& e) {
    EXPECT_NE(e.problem().find("one object above the table"), std::string::npos) << e.what();
    EXPECT_NE(e.problem().find("cluster 0: "), std::string::npos) << e.what();
  }
}

TEST(Segmentation, ThreeObjectsAreListedWithTheirSizes) {
  const std::vector<Eigen::Vector3d> sizes = {{0.12, 0.1, 0.14}, {0.08, 0.06, 0.05}, {0.05, 0.04, 0.1}};
  const Eigen::Matrix3Xf cloud = testing::table_with({testing::box_on_table(sizes[0], -0.15, 0, 1),
                                                      testing::box_on_table(sizes[1], 0.12, 0.1, 2),
                                                      testing::box_on_table(sizes[2], 0.1, -0.15, 3)});
  try {
    segment_tabletop(cloud, {}, "three.pcd");
    FAIL() << "no error";
  } catch (const DataError& e) {
    const std::string m = e.problem();
    EXPECT_EQ(m.rfind("3 objects above the table where two are expected", 0), 0u) << m;
    // Largest first, each with its box's footprint.
    const std::regex cluster(R"(cluster (\d): (\d+) points, ([0-9.]+) x ([0-9.]+) x ([0-9.]+) cm)");
    // Each cluster with the footprint and height of one of the boxes.
    std::vector<bool> matched(3, false);
    int found = 0, last_points = 1 << 30;
    for (std::sregex_iterator it(m.begin(), m.end(), cluster), end; it != end; ++it, ++found) {
      const int points = std::stoi((*it)[2]);
      EXPECT_LE(points, last_points) << "largest first: " << m;
      last_points = points;
      const Eigen::Vector3d size(std::stod((*it)[3]), std::stod((*it)[4]), std::stod((*it)[5]));
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d d = (size - 100 * sizes[k]).cwiseAbs();
        if (d.x() < 0.8 && d.y() < 0.8 && d.z() < 1.5) matched[static_cast<std::size_t>(k)] = true;
      }
    }
    EXPECT_EQ(found, 3) << m;
    EXPECT_EQ(matched, std::vector<bool>(3, true)) << m;
  }
}

TEST(Segmentation, AnObjectCutByTheBorderIsAnError) {
  // Unorganised: a box over the table patch's edge reaches the cloud's box.
  const Eigen::Matrix3Xf cloud = testing::table_with({testing::box_on_table({0.1, 0.1, 0.1}, 0.28, 0, 1),
                                                      testing::box_on_table({0.06, 0.06, 0.06}, -0.1, 0, 2)});
  try {
    segment_tabletop(cloud, {}, "edge.pcd");
    FAIL() << "no error";
  } catch (const DataError& e) {
    EXPECT_NE(e.problem().find("cut by the scan's border"), std::string::npos) << e.what();
  }
  // Organised: a zoomed camera sees only part of the scene.
  CameraOptions zoom = from_minus_y();
  zoom.fx = zoom.fy = 1200.0;
  const Scan scan = render_view(two_boxes(), zoom, 5);
  try {
    segment_tabletop(scan, {}, "zoom.pcd");
    FAIL() << "no error";
  } catch (const DataError& e) {
    EXPECT_NE(e.problem().find("touches the image border"), std::string::npos) << e.what();
  }
  // The same without zoom is whole.
  EXPECT_NO_THROW(segment_tabletop(render_view(two_boxes(), from_minus_y(), 5)));
}

TEST(Segmentation, ScanFilesRoundTrip) {
  CameraOptions c = from_minus_y();
  c.colour = true;
  const Scan scan = render_view(two_boxes(), c, 5);
  const std::string path = ::testing::TempDir() + "perception_scan_roundtrip.pcd";
  save_scan(path, scan);
  const Scan back = read_scan(path);
  EXPECT_TRUE(back.points == scan.points);
  EXPECT_EQ(back.labels, scan.labels);
  EXPECT_EQ(back.pixels, scan.pixels);
  EXPECT_EQ(back.width, scan.width);
  EXPECT_TRUE(back.rgb == scan.rgb);
  ASSERT_TRUE(back.has_camera_pose);
  EXPECT_LT((back.world_T_camera.translation - scan.world_T_camera.translation).norm(), 1e-5);
  EXPECT_LT(back.world_T_camera.quaternion().angularDistance(scan.world_T_camera.quaternion()), 1e-5);
  std::remove(path.c_str());
}

TEST(Segmentation, OptionsAreChecked) {
  SegmentationOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.min_height = 2.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THROW(segment_tabletop(testing::square(0.5, 0.01), o), OptionsError);
  double per[2];
  EXPECT_DOUBLE_EQ(object_iou({0, 0, 1, 1, 2}, {1, 1, 0, 0, 2}, per), 1.0);
  EXPECT_DOUBLE_EQ(object_iou({0, 0, 1, 1}, {0, -1, 1, 1}, per), 0.5);
  EXPECT_DOUBLE_EQ(per[1], 1.0);
}

}  // namespace
}  // namespace spatialrel
