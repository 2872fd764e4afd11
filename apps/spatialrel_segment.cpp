// spatialrel_segment: one depth camera's scan of a tabletop (PCD, x y z
// [rgb]) to a scene file: the support plane found, the two objects standing
// on it labelled 0 and 1, in the table's frame.
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/io.hpp"
#include "spatialrel/perception.hpp"

namespace {

using spatialrel::cli::UsageError;

const char* const kDescription = R"(Segments a depth scan of a tabletop into the scene file the other tools read
(PCD with fields x y z label, label 0 and 1 for the two objects).

The scan is thinned (voxel grid, statistical outlier removal), the support
plane is found by RANSAC, the points standing on it are clustered, and a
single cluster where two objects touch is split (by colour when the scan has
rgb, else by its convex parts, LCCP). The scene is written in the table's
frame: z up (the table's normal, towards the camera), the table at z = 0, x
and y those of the scan's frame projected onto the table; its VIEWPOINT is
the camera's pose in that frame (for spatialrel_imitate --complete-views).

The camera pose (for the normal's direction and --order left-to-right) is the
PCD's VIEWPOINT unless --camera-pose gives it.)";

const char* const kExample = R"(Example:
  spatialrel_segment scan.pcd -o scene.pcd --order left-to-right
  spatialrel_relation scene.pcd)";

std::vector<double> numbers(const std::string& flag, const std::string& text, std::size_t count) {
  std::vector<double> out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(v)) {
      throw UsageError("--" + flag + ": '" + item + "' is not a finite number");
    }
    out.push_back(v);
  }
  if (out.size() != count) {
    throw UsageError("--" + flag + " takes " + std::to_string(count) + " comma-separated numbers, got '" +
                     text + "'");
  }
  return out;
}

struct Flags {
  std::string scan, output;
  std::vector<double> camera_pose;
  std::string order = "largest";
  std::string up;
  spatialrel::SegmentationOptions options;
  bool ascii = false;
};

int segment(Flags f) {
  using namespace spatialrel;
  if (f.order == "largest") {
    f.options.order = ObjectOrder::kLargest;
  } else if (f.order == "left-to-right") {
    f.options.order = ObjectOrder::kLeftToRight;
  } else if (f.order.rfind("nearest:", 0) == 0) {
    const auto p = numbers("order nearest:", f.order.substr(8), 3);
    f.options.order = ObjectOrder::kNearest;
    f.options.nearest_point = Eigen::Vector3d(p[0], p[1], p[2]);
  } else {
    throw UsageError("--order: '" + f.order + "' is not largest, nearest:X,Y,Z or left-to-right");
  }
  if (!f.up.empty()) {
    const auto u = numbers("up", f.up, 3);
    f.options.up = Eigen::Vector3d(u[0], u[1], u[2]);
    if (f.options.up.norm() == 0.0) throw UsageError("--up: the direction is zero");
  }
  std::string why;
  if (!f.options.IsValid(&why)) throw UsageError(why);

  Scan scan = read_scan(f.scan);
  if (!f.camera_pose.empty()) {
    const auto& c = f.camera_pose;
    const Eigen::Quaterniond q(c[3], c[4], c[5], c[6]);
    if (!(q.norm() > 0.0)) throw UsageError("--camera-pose: the quaternion is zero");
    scan.world_T_camera = Pose::FromQuaternion(q, Eigen::Vector3d(c[0], c[1], c[2]));
    scan.has_camera_pose = true;
  }
  std::cout << "scan: " << f.scan << " (" << scan.size() << " points"
            << (scan.pixels.empty() ? "" : ", organised " + std::to_string(scan.width) + "x" +
                                               std::to_string(scan.height))
            << (scan.rgb.cols() > 0 ? ", rgb" : "") << ")\n";
  const SegmentationResult result = segment_tabletop(scan, f.options, f.scan);
  std::cout << result.BriefReport() << "\n";
  // The camera's pose in the table frame goes with the scene (its VIEWPOINT),
  // for spatialrel_imitate --complete-views.
  if (result.has_camera_pose) {
    save_viewed_scene(f.output, result.scene, result.table_T_camera, f.ascii);
  } else {
    save_scene(f.output, result.scene, f.ascii ? PcdEncoding::kAscii : PcdEncoding::kBinary);
  }
  std::cout << "wrote " << f.output << " (" << result.scene.objects[0].size() + result.scene.objects[1].size()
            << " points, table frame" << (result.has_camera_pose ? ", the camera's pose as its VIEWPOINT" : "")
            << ")\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  spatialrel::cli::App app("spatialrel_segment", "SCAN.pcd -o SCENE.pcd [options]", kDescription);
  app.footer(kExample);
  Flags f;
  app.add_option("SCAN.pcd", f.scan, "depth scan: PCD with x y z [rgb], organised or not")->required();
  app.add_option("-o,--output", f.output, "scene file to write")->required()->type_name("FILE");
  app.add_option("--camera-pose", f.camera_pose,
                 "camera pose in the scan's frame: x y z qw qx qy qz (default: the PCD's VIEWPOINT)")
      ->expected(7)
      ->type_name("X Y Z QW QX QY QZ");
  app.add_option("--order", f.order,
                 "which object is 0: largest (most points), nearest:X,Y,Z (nearest to a point of the "
                 "scan's frame), left-to-right (as the camera sees them)")
      ->type_name("RULE");
  app.add_option("--up", f.up, "the up direction in the scan's frame, if known (fits only planes normal to it)")
      ->type_name("X,Y,Z");
  app.add_option("--voxel", f.options.voxel_size, "voxel grid leaf size (m; 0: no thinning)")
      ->check(spatialrel::cli::kNonNegative)
      ->type_name("S");
  app.add_option("--plane-distance", f.options.plane_distance, "RANSAC inlier distance of the plane (m)")
      ->check(spatialrel::cli::kPositive)
      ->type_name("D");
  app.add_option("--cluster-tolerance", f.options.cluster_tolerance, "Euclidean clustering distance (m)")
      ->check(spatialrel::cli::kPositive)
      ->type_name("D");
  app.add_option("--min-height", f.options.min_height, "lowest object point above the table (m)")
      ->check(spatialrel::cli::kNonNegative)
      ->type_name("H");
  app.add_flag("!--no-split", f.options.split_contact, "do not split a single cluster of two touching objects");
  app.add_flag("--ascii", f.ascii, "write ASCII PCD (default binary)");
  return spatialrel::cli::run(app, argc, argv, [&] { return segment(f); });
}
