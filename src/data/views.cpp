// Depth-camera views of a dataset's scenes (dataset.hpp, "views"): what
// render_view sees of each object, kept in the object's own frame so that a
// view takes the scene's poses - the relation, the augmentation and the
// roles apply to it unchanged.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/random.hpp"
#include "spatialrel/dataset.hpp"
#include "spatialrel/error.hpp"

namespace spatialrel {

bool ViewOptions::IsValid(std::string* why) const {
  std::string inner;
  if (!camera.IsValid(&inner)) {
    if (why) *why = "camera: " + inner;
    return false;
  }
  if (min_points < 1 || min_points > 1'000'000) {
    if (why) *why = "min_points must be in [1, 1000000]";
    return false;
  }
  if (max_draws < 1 || max_draws > 10'000) {
    if (why) *why = "max_draws must be in [1, 10000]";
    return false;
  }
  return true;
}

SceneView scan_to_view(const Scan& scan, const Scene& scene, const std::string& origin) {
  if (scan.labels.size() != static_cast<std::size_t>(scan.size())) {
    throw DataError(origin, "the view has no label per point");
  }
  SceneView view;
  view.world_T_camera = scan.world_T_camera;
  for (int k = 0; k < 2; ++k) {
    // p_object = R^T (p_world - t): the inverse of the object's pose.
    const Eigen::Isometry3f object_T_world = scene.poses[static_cast<std::size_t>(k)].isometry().inverse().cast<float>();
    std::vector<Eigen::Index> mine;
    for (Eigen::Index j = 0; j < scan.size(); ++j) {
      if (scan.labels[static_cast<std::size_t>(j)] == k) mine.push_back(j);
    }
    if (mine.empty()) throw DataError(origin, "object " + std::to_string(k) + " has no point in the view");
    ObjectCloud& cloud = view.objects[static_cast<std::size_t>(k)];
    cloud.name = scene.objects[static_cast<std::size_t>(k)].name;
    cloud.points.resize(3, static_cast<Eigen::Index>(mine.size()));
    for (std::size_t m = 0; m < mine.size(); ++m) {
      cloud.points.col(static_cast<Eigen::Index>(m)) = object_T_world * Eigen::Vector3f(scan.points.col(mine[m]));
    }
  }
  return view;
}

Scan view_to_scan(const Scene& scene, const SceneView& view) {
  Scan scan;
  const Eigen::Index n = view.objects[0].size() + view.objects[1].size();
  scan.points.resize(3, n);
  scan.labels.reserve(static_cast<std::size_t>(n));
  Eigen::Index at = 0;
  for (int k = 0; k < 2; ++k) {
    const Eigen::Isometry3f world_T_object = scene.poses[static_cast<std::size_t>(k)].isometry().cast<float>();
    const Eigen::Matrix3Xf& p = view.objects[static_cast<std::size_t>(k)].points;
    for (Eigen::Index j = 0; j < p.cols(); ++j) {
      scan.points.col(at++) = world_T_object * Eigen::Vector3f(p.col(j));
      scan.labels.push_back(k);
    }
  }
  scan.has_camera_pose = true;
  scan.world_T_camera = view.world_T_camera;
  return scan;
}

Scene apply_view(const Scene& scene, const SceneView& view) {
  Scene out = scene;
  for (std::size_t k = 0; k < 2; ++k) out.objects[k].points = view.objects[k].points;
  return out;
}

// The scan's points labelled 0 or 1, unorganised.
Scan objects_only(const Scan& scan) {
  std::vector<Eigen::Index> keep;
  for (Eigen::Index j = 0; j < scan.size(); ++j) {
    const int l = scan.labels[static_cast<std::size_t>(j)];
    if (l == 0 || l == 1) keep.push_back(j);
  }
  Scan out;
  out.points.resize(3, static_cast<Eigen::Index>(keep.size()));
  const bool rgb = scan.rgb.cols() == scan.size();
  if (rgb) out.rgb.resize(3, static_cast<Eigen::Index>(keep.size()));
  for (std::size_t m = 0; m < keep.size(); ++m) {
    const auto c = static_cast<Eigen::Index>(m);
    out.points.col(c) = scan.points.col(keep[m]);
    out.labels.push_back(scan.labels[static_cast<std::size_t>(keep[m])]);
    if (rgb) out.rgb.col(c) = scan.rgb.col(keep[m]);
  }
  out.has_camera_pose = scan.has_camera_pose;
  out.world_T_camera = scan.world_T_camera;
  return out;
}

int render_scene_view(const Scene& scene, const ViewOptions& options, std::uint64_t seed, SceneView* view,
                      Scan* kept) {
  std::string why;
  if (!options.IsValid(&why)) throw OptionsError("ViewOptions: " + why);
  SPATIALREL_CHECK(view != nullptr, "render_scene_view needs an output");
  for (int d = 0; d < options.max_draws; ++d) {
    const Scan scan = render_view(scene, options.camera, core::mix_seed(seed, static_cast<std::uint64_t>(d)));
    int counts[2] = {0, 0};
    for (int l : scan.labels) {
      if (l == 0 || l == 1) ++counts[l];
    }
    if (std::min(counts[0], counts[1]) < options.min_points) continue;
    *view = scan_to_view(scan, scene);
    if (kept) *kept = objects_only(scan);
    return d + 1;
  }
  return 0;
}

double estimate_point_spacing(const Eigen::Matrix3Xf& points) {
  // Brute force over the cloud for each sample (a few tens of millions of
  // operations for the generator's clouds); render_view uses it too.
  constexpr int k = 6, samples = 300;
  const Eigen::Index n = points.cols();
  if (n <= k) return 0.0;
  const Eigen::Index step = std::max<Eigen::Index>(1, n / samples);
  std::vector<double> d;
  std::vector<float> best;
  for (Eigen::Index i = 0; i < n; i += step) {
    best.assign(static_cast<std::size_t>(k), std::numeric_limits<float>::infinity());
    for (Eigen::Index j = 0; j < n; ++j) {
      const float s = (points.col(j) - points.col(i)).squaredNorm();
      if (j == i || !(s > 0.0f) || s >= best.back()) continue;
      best.back() = s;
      std::sort(best.begin(), best.end());
    }
    if (std::isfinite(best.back())) d.push_back(std::sqrt(static_cast<double>(best.back())));
  }
  if (d.empty()) return 0.0;
  std::nth_element(d.begin(), d.begin() + static_cast<long>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

std::string view_file_name(const std::string& scene_name) { return scene_name + ".pcd"; }

Scene Dataset::make_view_scene(std::size_t i) const {
  if (i >= scenes.size()) throw OptionsError("scene index " + std::to_string(i) + " out of range");
  const DatasetScene& s = scenes[i];
  if (s.view < 0 || static_cast<std::size_t>(s.view) >= views.size()) {
    throw DataError(root, "scene '" + s.name + "' has no view (no views.tsv, or the scene is not in it)");
  }
  const SceneView& v = views[static_cast<std::size_t>(s.view)];
  Scene scene;
  for (std::size_t j = 0; j < 2; ++j) {
    if (v.objects[j].points.cols() == 0) {
      throw DataError(root, "the view of scene '" + s.name + "' has no points (clouds not loaded?)");
    }
    scene.objects[j] = v.objects[j];
    scene.poses[j] = s.poses[j];
  }
  return scene;
}

std::vector<int> Dataset::scenes_with_views(const std::vector<int>& indices) const {
  std::vector<int> out;
  for (int i : indices) {
    if (i >= 0 && static_cast<std::size_t>(i) < scenes.size() && scenes[static_cast<std::size_t>(i)].view >= 0) {
      out.push_back(i);
    }
  }
  return out;
}

}  // namespace spatialrel
