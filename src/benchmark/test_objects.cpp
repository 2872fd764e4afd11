// Test objects and the scenes of the imitation benchmark (test_objects.hpp).
#include "benchmark/test_objects.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "spatialrel/error.hpp"
#include "spatialrel/io.hpp"

namespace spatialrel::benchmark {

namespace fs = std::filesystem;

TestObject make_test_object(const std::string& name, const Eigen::Matrix3Xf& points) {
  TestObject o;
  o.name = name;
  const Eigen::Vector3f lo = points.rowwise().minCoeff(), hi = points.rowwise().maxCoeff();
  const Eigen::Vector3f bottom_centre((lo.x() + hi.x()) / 2, (lo.y() + hi.y()) / 2, lo.z());
  o.cloud.name = name;
  o.cloud.points = points.colwise() - bottom_centre;
  return o;
}

Scene side_by_side(const TestObject& a, const TestObject& b) {
  Scene s;
  s.objects = {a.cloud, b.cloud};
  for (int i = 0; i < 2; ++i) {
    const Eigen::Vector3f c = s.objects[i].points.rowwise().mean();
    s.objects[i].points.colwise() -= c;
    s.poses[i].translation = c.cast<double>();
  }
  s.poses[1].translation.x() += a.cloud.points.row(0).maxCoeff() - b.cloud.points.row(0).minCoeff();
  return s;
}

std::vector<TestObject> objects_of_dataset(const Dataset& dataset) {
  std::vector<TestObject> out;
  for (const ObjectCloud& o : dataset.objects) out.push_back(make_test_object(o.name, o.points));
  return out;
}

namespace {

// The object files under `folders` by stem: can.obj and can.stl are one
// object, the .obj preferred.
std::map<std::string, fs::path> object_files(const std::vector<std::string>& folders) {
  std::map<std::string, fs::path> by_stem;
  const std::set<std::string> known = {".obj", ".stl", ".ply", ".pcd", ".dae", ".gltf", ".glb", ".off"};
  for (const std::string& dir : folders) {
    if (!fs::is_directory(dir)) throw IoError(dir, "not a folder");
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
      std::string ext = e.path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
      if (!e.is_regular_file() || known.count(ext) == 0) continue;
      const std::string stem = e.path().stem().string();
      if (by_stem.count(stem) == 0 || ext == ".obj") by_stem[stem] = e.path();
    }
  }
  return by_stem;
}

}  // namespace

std::vector<TestObject> objects_of_folders(const std::vector<std::string>& folders, double fit) {
  std::vector<TestObject> out;
  for (const auto& [stem, path] : object_files(folders)) {
    ObjectLoadOptions lo;
    lo.fit_to_size = fit;
    lo.point_spacing = 0.002;
    ObjectCloud c = load_object(path.string(), lo);
    // Clouds are used as they are: thin them to about the meshes' density.
    if (c.points.cols() > 40000) {
      const Eigen::Index step = c.points.cols() / 20000;
      Eigen::Matrix3Xf thin(3, c.points.cols() / step);
      for (Eigen::Index i = 0; i < thin.cols(); ++i) thin.col(i) = c.points.col(i * step);
      c.points = thin;
    }
    out.push_back(make_test_object(stem, c.points));
  }
  return out;
}

std::vector<BeyondRelation> beyond_relations() {
  RelativePoseTolerances no_yaw;
  no_yaw.yaw_deg = 180;  // the relative yaw is not part of these relations
  RelativePoseTolerances yaw = no_yaw;
  yaw.yaw_deg = 15;
  yaw.yaw_period_deg = 180;  // a box turned by half a turn looks the same
  const Eigen::Quaterniond none = Eigen::Quaterniond::Identity();
  return {
      {"upside down on", "box", "bowl", Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX())), false,
       {}, 0, no_yaw},
      {"turned 45 deg on", "box", "box", Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitZ())),
       false, {}, 0, yaw},
      {"10 cm in front of", "box", "can", none, true, -Eigen::Vector3d::UnitY(), 0.10, no_yaw},
      {"on its side on", "box", "can", Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY())),
       false, {}, 0, no_yaw},
  };
}

Scene beyond_reference(const BeyondRelation& r, const TestObject& a, const TestObject& b) {
  Scene s;
  s.objects = {a.cloud, b.cloud};
  s.poses[1].rotation = r.turn;
  const Eigen::Matrix3Xf pa = s.world_points(0), pb = s.world_points(1);
  const Eigen::Vector3d lo = pb.rowwise().minCoeff().cast<double>(), hi = pb.rowwise().maxCoeff().cast<double>();
  Eigen::Vector3d t(-(lo.x() + hi.x()) / 2, -(lo.y() + hi.y()) / 2, -lo.z());
  if (r.beside) {
    const Eigen::RowVector3f d = r.direction.transpose().cast<float>();
    t += ((d * pa).maxCoeff() - (d * pb).minCoeff() + r.gap) * r.direction;
  } else {
    t.z() += pa.row(2).maxCoeff();
  }
  s.poses[1].translation = t;
  return s;
}

}  // namespace spatialrel::benchmark
