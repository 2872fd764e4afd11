// The views of the imitation benchmark's scenes (views.hpp).
#include "benchmark/views.hpp"

#include <string>

#include "core/random.hpp"
#include "spatialrel/error.hpp"

namespace spatialrel::benchmark {

namespace {

// The points of the scan labelled `label`, in object i's frame.
Eigen::Matrix3Xf seen_points(const Scan& scan, int label, const Pose& pose) {
  Eigen::Index n = 0;
  for (int l : scan.labels) n += l == label;
  Eigen::Matrix3Xf world(3, n);
  Eigen::Index at = 0;
  for (Eigen::Index j = 0; j < scan.size(); ++j)
    if (scan.labels[static_cast<std::size_t>(j)] == label) world.col(at++) = scan.points.col(j);
  return pose.isometry().inverse().cast<float>() * world;
}

// One scene as a camera drawn from `seed` sees it (the next draw while an
// object shows fewer than min_seen_points points; the last draw kept with
// at least one point each), the objects' frames and poses kept.
Scene view_of(const Scene& scene, const ImitationBenchmarkOptions& o, std::uint64_t seed, Pose* camera,
              const std::string& what) {
  CameraOptions cam = o.camera;
  cam.use_pose = false;
  for (int attempt = 0; attempt < 10; ++attempt) {
    const Scan scan = render_view(scene, cam, core::mix_seed(seed, static_cast<std::uint64_t>(attempt)));
    Scene view = scene;
    int fewest = 1 << 30;
    for (int i = 0; i < 2; ++i) {
      view.objects[static_cast<std::size_t>(i)].points = seen_points(scan, i, scene.poses[static_cast<std::size_t>(i)]);
      fewest = std::min(fewest, static_cast<int>(view.objects[static_cast<std::size_t>(i)].size()));
    }
    if (fewest >= o.min_seen_points || (attempt == 9 && fewest > 0)) {
      *camera = scan.world_T_camera;
      return view;
    }
  }
  throw DataError(what + ": an object is hidden from every camera drawn");
}

}  // namespace

ImitationCombination::Views make_views(const ImitationBenchmarkOptions& o, const ImitationCombination& c,
                                       std::uint64_t index) {
  ImitationCombination::Views v;
  const std::uint64_t seed = core::mix_seed(o.view_seed, index);
  v.reference = view_of(c.reference_scene, o, core::mix_seed(seed, 0), &v.cameras[0], c.name() + " (reference)");
  v.test = view_of(c.test_scene, o, core::mix_seed(seed, 1), &v.cameras[1], c.name() + " (test)");
  // render_view puts the table at the scene's lowest point.
  v.reference_table = c.reference_scene.lowest_z();
  v.test_table = c.test_scene.lowest_z();
  CameraOptions cam = o.camera;
  cam.use_pose = true;
  cam.world_T_camera = v.cameras[0];
  v.reference_completed = complete_scene_views(v.reference, cam, v.reference_table, o.completion, c.name());
  cam.world_T_camera = v.cameras[1];
  v.test_completed = complete_scene_views(v.test, cam, v.test_table, o.completion, c.name());
  // Every method's completion of the test objects against the true ones.
  const CompletionMethod methods[3] = {CompletionMethod::kNone, CompletionMethod::kColumns, CompletionMethod::kRevolve};
  for (int m = 0; m < 3; ++m) {
    CompletionOptions co = o.completion;
    co.method = methods[m];
    std::array<CompletionReport, 2> report;
    const Scene done = complete_scene_views(v.test, cam, v.test_table, co, c.name(), &report);
    for (int i = 0; i < 2; ++i) {
      v.errors[static_cast<std::size_t>(i)][static_cast<std::size_t>(m)] =
          completion_error(done.world_points(i), c.test_scene.world_points(i));
      if (methods[m] == CompletionMethod::kRevolve) v.revolved[static_cast<std::size_t>(i)] = report[static_cast<std::size_t>(i)].revolved;
    }
  }
  return v;
}

}  // namespace spatialrel::benchmark
