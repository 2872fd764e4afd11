// spatialrel_scene: composes a scene file (PCD with x y z label) from two
// object files and a pose for each.
#include <iostream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/io.hpp"
#include "spatialrel/scene.hpp"

namespace {

using spatialrel::cli::Args;
using spatialrel::cli::UsageError;

const char* const kUsage = R"(usage: spatialrel_scene OBJECT0 OBJECT1 -o SCENE.pcd [options]

Composes a scene file - one PCD with fields x y z label, label 0 for OBJECT0
and 1 for OBJECT1, points in the world frame (z up) - from two object files.
Objects are point clouds (.pcd, .ply without faces), used as they are, or
meshes (.obj .stl .ply .dae .gltf .glb and whatever else assimp reads),
sampled uniformly over their surface.

Each object is first brought into its own frame: its up axis is turned to +z,
it is scaled, and its origin is put at --origin; then it is placed in the
world at its pose.

  -o, --output FILE              scene file to write (required)
  --pose0 x,y,z[,qw,qx,qy,qz]    pose of OBJECT0 (default 0,0,0 and no rotation)
  --pose1 x,y,z[,qw,qx,qy,qz]    pose of OBJECT1; the quaternion need not be unit
  --spacing S                    mesh sampling distance, in scaled units (default 0.002)
  --seed N                       sampling seed (default 1)
  --scale0 K, --scale1 K         multiply the object's coordinates by K (default 1)
  --fit0 S, --fit1 S             scale the object so that its largest bounding-box
                                 side is S (replaces --scale)
  --up0 A, --up1 A               the file's up axis: z y x -z -y -x (default z)
  --origin O                     object origin for both: bottom (centre of the
                                 bounding box's bottom face; default), center, asis
  --origin0 O, --origin1 O       the same for one object
  --max-points N                 refuse a mesh that would give more points
                                 (default 2000000)
  --ascii | --compressed         PCD encoding (default binary)
  -h, --help                     this text

Example:
  # a small can standing inside the bowl (whose inner bottom is at 4 mm)
  spatialrel_scene data/objects/bowl.obj data/objects/can.obj -o scene.pcd \
      --fit1 0.06 --pose1 0,0,0.004
)";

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
    pose.rotation = Eigen::Vector4d(n[3], n[4], n[5], n[6]);
    if (!(pose.rotation.norm() > 0.0)) throw UsageError("--" + flag + ": the quaternion is zero");
  }
  if (!pose.translation.allFinite() || !pose.rotation.allFinite()) {
    throw UsageError("--" + flag + ": numbers must be finite");
  }
  return pose;
}

int compose(Args& args) {
  const auto output = args.value("output");
  spatialrel::ObjectLoadOptions common;
  common.point_spacing = args.number_or("spacing", common.point_spacing);
  const long seed = args.integer_or("seed", 1);
  if (seed < 0) throw UsageError("--seed must be non-negative");
  common.seed = static_cast<std::uint64_t>(seed);
  const long max_points = args.integer_or("max-points", static_cast<long>(common.max_points));
  if (max_points <= 0) throw UsageError("--max-points must be positive");
  common.max_points = static_cast<std::size_t>(max_points);
  common.origin = parse_origin("origin", args.value_or("origin", "bottom"));

  spatialrel::ObjectLoadOptions options[2] = {common, common};
  spatialrel::Pose poses[2];
  for (int i = 0; i < 2; ++i) {
    const std::string k = std::to_string(i);
    options[i].scale = args.number_or("scale" + k, 1.0);
    options[i].fit_to_size = args.number_or("fit" + k, 0.0);
    if (auto up = args.value("up" + k)) options[i].up_axis = parse_up("up" + k, *up);
    if (auto o = args.value("origin" + k)) options[i].origin = parse_origin("origin" + k, *o);
    if (auto p = args.value("pose" + k)) poses[i] = parse_pose("pose" + k, *p);
    std::string why;
    if (!options[i].IsValid(&why)) throw UsageError("object " + k + ": " + why);
  }
  const bool ascii = args.flag("ascii");
  const bool compressed = args.flag("compressed");
  if (ascii && compressed) throw UsageError("--ascii and --compressed exclude each other");
  const std::vector<std::string> inputs = args.positionals(2, 2);
  if (!output) throw UsageError("no output file; give -o SCENE.pcd");

  spatialrel::Scene scene;
  std::set<std::string> warned;
  for (int i = 0; i < 2; ++i) {
    spatialrel::ObjectLoadSummary summary;
    scene.objects[i] = spatialrel::load_object(inputs[i], options[i], &summary);
    scene.poses[i] = poses[i];
    for (const auto& w : summary.warnings) {
      if (warned.insert(w).second) std::cerr << "warning: " << w << "\n";
    }
    std::cout << "object " << i << ": " << inputs[i] << " (" << summary.format << ", "
              << scene.objects[i].size() << " points, scale " << summary.applied_scale << ")\n";
  }
  const auto encoding = ascii        ? spatialrel::PcdEncoding::kAscii
                        : compressed ? spatialrel::PcdEncoding::kBinaryCompressed
                                     : spatialrel::PcdEncoding::kBinary;
  spatialrel::save_scene(*output, scene, encoding);
  std::cout << "wrote " << *output << " (" << scene.objects[0].size() + scene.objects[1].size()
            << " points)\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // cli::Args knows only --long flags; accept the customary -o too.
  std::vector<std::string> words(argv, argv + argc);
  for (auto& w : words) {
    if (w == "-o") w = "--output";
  }
  std::vector<char*> pointers;
  for (auto& w : words) pointers.push_back(w.data());
  return spatialrel::cli::run(argc, pointers.data(), kUsage, compose);
}
