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
  using Support = ContinuousRelation::Support;
  using Up = ContinuousRelation::Up;
  auto on = [](Up up, double yaw) {
    ContinuousRelation r;
    r.support = Support::kOnTop;
    r.up = up;
    r.yaw_deg = yaw;
    return r;
  };
  auto beside = [](double direction, double gap, Up up, double yaw) {
    ContinuousRelation r;
    r.direction_deg = direction;
    r.gap = gap;
    r.up = up;
    r.yaw_deg = yaw;
    return r;
  };
  return {
      {"box", "bowl", on(Up::kUpsideDown, 0)},
      {"box", "box", on(Up::kUpright, 45)},
      {"box", "can", beside(270, 0.10, Up::kUpright, 0)},
      {"box", "can", on(Up::kOnSide, 0)},
      {"box", "bowl", beside(0, 0.20, Up::kUpright, 0)},
      {"can", "box", beside(90, 0.02, Up::kUpright, 0)},
      {"box", "box", beside(180, 0.05, Up::kUpright, 45)},
      {"bowl", "can", beside(270, 0.05, Up::kOnSide, 0)},
  };
}

Scene beyond_reference(const BeyondRelation& r, const TestObject& a, const TestObject& b) {
  return compose_relation(a.cloud, b.cloud, r.relation);
}

}  // namespace spatialrel::benchmark
