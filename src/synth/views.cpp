// The depth-camera views of a dataset (synth.hpp, write_dataset_views).
#include <algorithm>
#include <chrono>
#include <exception>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <mutex>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/random.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/synth.hpp"

namespace fs = std::filesystem;

namespace spatialrel {

bool DatasetViewOptions::IsValid(std::string* why) const { return view.IsValid(why); }

std::string DatasetViewSummary::BriefReport() const {
  std::ostringstream s;
  s << viewed << " of " << scenes << " scenes viewed";
  if (redrawn > 0) s << " (" << redrawn << " by a camera drawn again)";
  if (!left_out.empty()) s << ", " << left_out.size() << " left out (no camera showed both objects)";
  if (viewed > 0) {
    s << "; " << min_points_per_object << " to " << max_points_per_object << " points per object, "
      << total_points / (2 * viewed) << " on average";
  }
  s << "; " << std::fixed << std::setprecision(1) << seconds << " s";
  return s.str();
}

DatasetViewSummary write_dataset_views(const std::string& root, const DatasetViewOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw OptionsError("DatasetViewOptions: " + why);
  const auto start = std::chrono::steady_clock::now();
  DatasetLoadOptions lo;
  lo.num_splits = 0;
  lo.load_views = false;
  const Dataset dataset = load_dataset(root, lo);
  const int n = static_cast<int>(dataset.scenes.size());
  std::vector<SceneView> views(static_cast<std::size_t>(n));
  std::vector<Scan> scans(static_cast<std::size_t>(n));
  std::vector<int> draws(static_cast<std::size_t>(n), 0);
  std::exception_ptr failure;
  std::mutex mutex;
  // Each scene's cameras depend on (seed, i) alone, so the order in which
  // the threads take the scenes does not change the views.
#pragma omp parallel for schedule(dynamic)
  for (int i = 0; i < n; ++i) {
    try {
      const Scene scene = dataset.make_scene(static_cast<std::size_t>(i));
      draws[static_cast<std::size_t>(i)] =
          render_scene_view(scene, options.view, core::mix_seed(options.seed, static_cast<std::uint64_t>(i)),
                            &views[static_cast<std::size_t>(i)], &scans[static_cast<std::size_t>(i)]);
    } catch (...) {
      const std::lock_guard<std::mutex> lock(mutex);
      if (!failure) failure = std::current_exception();
    }
  }
  if (failure) std::rethrow_exception(failure);

  DatasetViewSummary summary;
  summary.scenes = n;
  summary.min_points_per_object = std::numeric_limits<int>::max();
  const fs::path folder = fs::path(root) / "views";
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throw IoError(folder.string(), "cannot create the folder: " + ec.message());
  std::ostringstream index;
  index << "scene\tcamera_position\tcamera_rotation_wxyz\tpoints0\tpoints1\n" << std::setprecision(17);
  for (int i = 0; i < n; ++i) {
    const DatasetScene& s = dataset.scenes[static_cast<std::size_t>(i)];
    const int d = draws[static_cast<std::size_t>(i)];
    if (d == 0) {
      summary.left_out.push_back(s.name);
      continue;
    }
    ++summary.viewed;
    if (d > 1) ++summary.redrawn;
    const SceneView& v = views[static_cast<std::size_t>(i)];
    save_scan((folder / view_file_name(s.name)).string(), scans[static_cast<std::size_t>(i)]);
    const Eigen::Vector3d& t = v.world_T_camera.translation;
    const Eigen::Vector4d q = v.world_T_camera.wxyz();
    index << s.name << '\t' << t.x() << ',' << t.y() << ',' << t.z() << '\t' << q[0] << ',' << q[1] << ',' << q[2]
          << ',' << q[3] << '\t' << v.objects[0].size() << '\t' << v.objects[1].size() << '\n';
    for (const ObjectCloud& o : v.objects) {
      summary.total_points += o.size();
      summary.min_points_per_object = std::min(summary.min_points_per_object, static_cast<int>(o.size()));
      summary.max_points_per_object = std::max(summary.max_points_per_object, static_cast<int>(o.size()));
    }
  }
  if (summary.viewed == 0) {
    throw DataError(root, "no camera of " + std::to_string(options.view.max_draws) +
                              " showed both objects of any scene with " + std::to_string(options.view.min_points) +
                              " points each");
  }
  core::write_file_atomically((fs::path(root) / "views.tsv").string(), index.str());
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace spatialrel
