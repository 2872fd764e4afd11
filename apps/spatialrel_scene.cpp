// spatialrel_scene: composes a scene file (PCD with x y z label) from two
// object files and a pose for each.
#include <cstdint>
#include <iostream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "spatialrel/continuous_relation.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/io.hpp"
#include "spatialrel/perception.hpp"
#include "spatialrel/scene.hpp"

namespace {

using spatialrel::cli::UsageError;

const char* const kDescription = R"(Composes a scene file - one PCD with fields x y z label, label 0 for OBJECT0
and 1 for OBJECT1, points in the world frame (z up) - from two object files.
Objects are point clouds (.pcd, .ply without faces), used as they are, or
meshes (.obj .stl .ply .dae .gltf .glb and whatever else assimp reads),
sampled uniformly over their surface.

Each object is first brought into its own frame: its up axis is turned to +z,
it is scaled, and its origin is put at --origin; then it is placed in the
world at its pose.

With --view, a depth camera (perception.hpp, render_view) also takes a scan
of the scene standing on a table at its lowest point - visibility by a
z-buffer, Kinect-like noise - and writes it as an organised PCD (x y z label
[rgb], label 2 for the table, VIEWPOINT the camera's pose), the input of
spatialrel_segment.)";

const char* const kExample = R"(Example:
  # a small can standing inside the bowl (whose inner bottom is at 4 mm)
  spatialrel_scene data/objects/bowl.obj data/objects/can.obj -o scene.pcd \
      --fit1 0.06 --pose1 0,0,0.004)";

spatialrel::UpAxis parse_up(const std::string& flag, const std::string& v) {
  using spatialrel::UpAxis;
  if (v == "z" || v == "+z") return UpAxis::kZ;
  if (v == "y" || v == "+y") return UpAxis::kY;
  if (v == "x" || v == "+x") return UpAxis::kX;
  if (v == "-z") return UpAxis::kMinusZ;
  if (v == "-y") return UpAxis::kMinusY;
  if (v == "-x") return UpAxis::kMinusX;
  throw UsageError("--" + flag + ": '" + v + "' is not one of z y x -z -y -x");
}

spatialrel::ObjectOrigin parse_origin(const std::string& flag, const std::string& v) {
  using spatialrel::ObjectOrigin;
  if (v == "bottom") return ObjectOrigin::kBoundingBoxBottom;
  if (v == "center" || v == "centre") return ObjectOrigin::kBoundingBoxCenter;
  if (v == "asis") return ObjectOrigin::kAsIs;
  throw UsageError("--" + flag + ": '" + v + "' is not one of bottom center asis");
}

// "x,y,z" or "x,y,z,qw,qx,qy,qz".
spatialrel::Pose parse_pose(const std::string& flag, const std::string& v) {
  std::vector<double> n;
  std::stringstream ss(v);
  for (std::string item; std::getline(ss, item, ',');) {
    char* end = nullptr;
    const double d = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0') {
      throw UsageError("--" + flag + ": '" + item + "' is not a number");
    }
    n.push_back(d);
  }
  if (n.size() != 3 && n.size() != 7) {
    throw UsageError("--" + flag + " takes x,y,z or x,y,z,qw,qx,qy,qz, got '" + v + "'");
  }
  spatialrel::Pose pose;
  pose.translation = Eigen::Vector3d(n[0], n[1], n[2]);
  if (n.size() == 7) {
    pose.rotation = Eigen::Quaterniond(n[3], n[4], n[5], n[6]);
    if (!(pose.rotation.norm() > 0.0)) throw UsageError("--" + flag + ": the quaternion is zero");
  }
  if (!pose.translation.allFinite() || !pose.rotation.coeffs().allFinite()) {
    throw UsageError("--" + flag + ": numbers must be finite");
  }
  return pose;
}

struct Flags {
  std::string inputs[2];
  std::string output;
  spatialrel::ObjectLoadOptions common;
  std::string origin = "bottom";
  // Per object; empty: not given.
  std::string up[2], origin_of[2], pose[2];
  double scale[2] = {1.0, 1.0};
  double fit[2] = {0.0, 0.0};
  bool ascii = false, compressed = false;
  // --view: the scan file, the camera's seed and pose, colour.
  std::string view, view_pose;
  std::uint64_t view_seed = 1;
  bool view_colour = false;
  std::string place;  // --place: a relation beyond the classes
};

int compose(const Flags& flags) {
  spatialrel::ObjectLoadOptions common = flags.common;
  common.origin = parse_origin("origin", flags.origin);
  spatialrel::ObjectLoadOptions options[2] = {common, common};
  spatialrel::Pose poses[2];
  if (!flags.place.empty() && (!flags.pose[0].empty() || !flags.pose[1].empty())) {
    throw UsageError("--place sets both poses: give it or --pose0 / --pose1, not both");
  }
  for (int i = 0; i < 2; ++i) {
    const std::string k = std::to_string(i);
    options[i].scale = flags.scale[i];
    options[i].fit_to_size = flags.fit[i];
    if (!flags.up[i].empty()) options[i].up_axis = parse_up("up" + k, flags.up[i]);
    if (!flags.origin_of[i].empty()) options[i].origin = parse_origin("origin" + k, flags.origin_of[i]);
    if (!flags.pose[i].empty()) poses[i] = parse_pose("pose" + k, flags.pose[i]);
    std::string why;
    if (!options[i].IsValid(&why)) throw UsageError("object " + k + ": " + why);
  }
  const bool ascii = flags.ascii, compressed = flags.compressed;

  spatialrel::Scene scene;
  std::set<std::string> warned;
  for (int i = 0; i < 2; ++i) {
    spatialrel::ObjectLoadSummary summary;
    scene.objects[i] = spatialrel::load_object(flags.inputs[i], options[i], &summary);
    scene.poses[i] = poses[i];
    for (const auto& w : summary.warnings) {
      if (warned.insert(w).second) std::cerr << "warning: " << w << "\n";
    }
    std::cout << "object " << i << ": " << flags.inputs[i] << " (" << summary.format << ", "
              << scene.objects[i].size() << " points, scale " << summary.applied_scale << ")\n";
  }
  if (!flags.place.empty()) {
    try {
      scene = spatialrel::compose_relation(scene.objects[0], scene.objects[1],
                                           spatialrel::parse_continuous_relation(flags.place));
    } catch (const spatialrel::OptionsError& e) {
      throw UsageError(std::string("--place: ") + e.what());
    }
    std::cout << "object 1 " << spatialrel::parse_continuous_relation(flags.place).name() << " object 0\n";
  }
  const auto encoding = ascii        ? spatialrel::PcdEncoding::kAscii
                        : compressed ? spatialrel::PcdEncoding::kBinaryCompressed
                                     : spatialrel::PcdEncoding::kBinary;
  spatialrel::CameraOptions camera;
  if (!flags.view.empty()) {
    camera.colour = flags.view_colour;
    if (!flags.view_pose.empty()) {
      camera.use_pose = true;
      camera.world_T_camera = parse_pose("view-pose", flags.view_pose);
    }
  }
  spatialrel::save_scene(flags.output, scene, encoding);
  std::cout << "wrote " << flags.output << " (" << scene.objects[0].size() + scene.objects[1].size()
            << " points)\n";
  if (!flags.view.empty()) {
    const spatialrel::Scan scan = spatialrel::render_view(scene, camera, flags.view_seed);
    spatialrel::save_scan(flags.view, scan);
    const Eigen::Vector3d eye = scan.world_T_camera.translation;
    std::cout << "wrote " << flags.view << " (" << scan.size() << " points of a " << scan.width << "x"
              << scan.height << " depth image; camera at " << eye.x() << "," << eye.y() << "," << eye.z()
              << ")\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  spatialrel::cli::App app("spatialrel_scene", "OBJECT0 OBJECT1 -o SCENE.pcd [options]", kDescription);
  app.footer(kExample);
  Flags f;
  app.add_option("OBJECT0", f.inputs[0], "object file of label 0")->required();
  app.add_option("OBJECT1", f.inputs[1], "object file of label 1")->required();
  app.add_option("-o,--output", f.output, "scene file to write")->required()->type_name("FILE");
  const char* const pose_help[2] = {"pose of OBJECT0 (default: at the origin, not rotated)",
                                    "pose of OBJECT1; the quaternion need not be unit"};
  for (int i = 0; i < 2; ++i) {
    app.add_option("--pose" + std::to_string(i), f.pose[i], pose_help[i])
        ->type_name("x,y,z[,qw,qx,qy,qz]");
  }
  app.add_option("--place", f.place,
                 "set OBJECT1 relative to OBJECT0 by a relation no class names (continuous_relation.hpp): "
                 "on or beside, its up state, turn about the vertical, direction from OBJECT0 (0 = +x, "
                 "270 = in front, -y) and gap (m), e.g. beside,gap=0.1,direction=270,yaw=45")
      ->type_name("on|beside[,up=upright|upside-down|side][,yaw=DEG][,direction=DEG][,gap=M]");
  app.add_option("--spacing", f.common.point_spacing, "mesh sampling distance, in scaled units")
      ->check(spatialrel::cli::kPositive)
      ->type_name("S");
  app.add_option("--seed", f.common.seed, "sampling seed")->check(spatialrel::cli::kNonNegative)->type_name("N");
  for (int i = 0; i < 2; ++i) {
    const std::string k = std::to_string(i);
    app.add_option("--scale" + k, f.scale[i], "multiply object " + k + "'s coordinates by K")->type_name("K");
  }
  for (int i = 0; i < 2; ++i) {
    const std::string k = std::to_string(i);
    app.add_option("--fit" + k, f.fit[i],
                   "scale object " + k + " so that its largest bounding-box side is S (replaces --scale" + k + ")")
        ->type_name("S");
  }
  for (int i = 0; i < 2; ++i) {
    app.add_option("--up" + std::to_string(i), f.up[i], "the file's up axis: z y x -z -y -x (default z)")
        ->type_name("A");
  }
  app.add_option("--origin", f.origin,
                 "object origin for both: bottom (centre of the bounding box's bottom face), center, asis")
      ->type_name("O");
  for (int i = 0; i < 2; ++i) {
    app.add_option("--origin" + std::to_string(i), f.origin_of[i], "the same for one object")->type_name("O");
  }
  app.add_option("--max-points", f.common.max_points, "refuse a mesh that would give more points")
      ->check(spatialrel::cli::kPositive)
      ->type_name("N");
  app.add_option("--view", f.view, "also write a depth camera's scan of the scene on a table (organised PCD)")
      ->type_name("SCAN.pcd");
  app.add_option("--view-seed", f.view_seed, "seed of the camera's pose and noise")
      ->check(spatialrel::cli::kNonNegative)
      ->type_name("N");
  app.add_option("--view-pose", f.view_pose,
                 "the camera's pose (camera frame: x right, y down, z forward; default: drawn over the table, "
                 "looking at the scene)")
      ->type_name("x,y,z,qw,qx,qy,qz");
  app.add_flag("--view-colour", f.view_colour, "give the scan colours (one per object, a grey table)");
  auto* ascii = app.add_flag("--ascii", f.ascii, "write ASCII PCD (default binary)");
  app.add_flag("--compressed", f.compressed, "write binary_compressed PCD")->excludes(ascii);
  return spatialrel::cli::run(app, argc, argv, [&] { return compose(f); });
}
