// Running the imitation benchmark (imitation_benchmark.hpp): every variant
// on every combination, `jobs` imitations at a time, each judged and, with
// ImitationBenchmarkOptions::scenes, written with its full report.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <filesystem>
#include <iomanip>
#include <mutex>
#include <sstream>
#include <thread>

#include "benchmark/judging.hpp"
#include "spatialrel/perception.hpp"
#include "core/atomic_file.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/imitation_benchmark.hpp"
#include "spatialrel/io.hpp"

namespace spatialrel {

namespace fs = std::filesystem;

bool ImitationBenchmarkOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (split < 1 || split > 15) return fail("split must be in [1, 15]");
  if (references_per_class < 1) return fail("references_per_class must be positive");
  if (known_tests < 1) return fail("known_tests must be positive");
  if (unseen_tests < 1) return fail("unseen_tests must be positive");
  if (fresh_objects < 0 || fresh_objects > 1000) return fail("fresh_objects must be in [0, 1000]");
  if (fresh_tests < 1) return fail("fresh_tests must be positive");
  if (beyond_objects < 2 || beyond_objects > 1000) return fail("beyond_objects must be in [2, 1000]");
  if (beyond_tests < 0) return fail("beyond_tests must not be negative");
  if (fresh_attempts < 1 || fresh_attempts > 100'000) return fail("fresh_attempts must be in [1, 100000]");
  if (!(fit > 0) || !std::isfinite(fit)) return fail("fit must be positive and finite");
  if (limit < 0) return fail("limit must not be negative");
  if (jobs < 1) return fail("jobs must be positive");
  if (!(through_tolerance >= 0.0 && through_tolerance <= 0.1)) return fail("through_tolerance must be in [0, 0.1] m");
  if (views) {
    std::string inner;
    CameraOptions drawn = camera;
    drawn.use_pose = false;
    if (!drawn.IsValid(&inner)) return fail("camera: " + inner);
    if (!completion.IsValid(&inner)) return fail("completion: " + inner);
    if (min_seen_points < 1) return fail("min_seen_points must be positive");
  }
  for (const ImitationBenchmarkVariant& v : variants) {
    if (v.name.empty()) return fail("every variant needs a name");
    if (!v.options.IsValid(why)) return false;
  }
  return true;
}

namespace {

// The scenes file of combination `c`: NNN-what.ext.
std::string scene_file(const std::string& dir, std::size_t c, const std::string& what, const std::string& ext) {
  std::ostringstream name;
  name << std::setw(3) << std::setfill('0') << c << "-" << what << ext;
  return (fs::path(dir) / name.str()).string();
}

// Makes the scenes folder and writes every combination's reference and test.
void write_cases(const std::string& dir, const ImitationBenchmarkCases& cases) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir, ec) || ::access(dir.c_str(), W_OK) != 0)
    throw IoError(dir, "cannot be made or is not a writable folder");
  for (std::size_t c = 0; c < cases.combinations.size(); ++c) {
    save_scene(scene_file(dir, c, "reference", ".pcd"), cases.combinations[c].reference_scene);
    save_scene(scene_file(dir, c, "test", ".pcd"), cases.combinations[c].test_scene);
    if (!cases.combinations[c].has_views) continue;
    const ImitationCombination::Views& v = cases.combinations[c].views;
    save_viewed_scene(scene_file(dir, c, "reference-view", ".pcd"), v.reference, v.cameras[0]);
    save_viewed_scene(scene_file(dir, c, "test-view", ".pcd"), v.test, v.cameras[1]);
    save_viewed_scene(scene_file(dir, c, "reference-completed", ".pcd"), v.reference_completed, v.cameras[0]);
    save_viewed_scene(scene_file(dir, c, "test-completed", ".pcd"), v.test_completed, v.cameras[1]);
  }
}

// A variant's result of combination `c` and its full report, headed by the
// outcome.
// A result on views is written as the complete objects in its poses.
void write_result(const std::string& dir, std::size_t c, const ImitationCombination& combination,
                  const ImitationOutcome& out, const ImitationSummary& r, bool on_complete) {
  std::string file_variant = out.variant;
  std::replace(file_variant.begin(), file_variant.end(), '+', '-');
  Scene shown = r.result;
  if (on_complete) {
    shown = combination.test_scene;
    shown.poses = r.result.poses;
  }
  save_scene(scene_file(dir, c, file_variant, ".pcd"), shown);
  std::ostringstream report;
  report << combination.set << " '" << combination.reference << "' with " << combination.test_name << ", "
         << out.variant << ": " << (out.success ? "success" : "failure") << ", result "
         << relation_name(out.relation) << (out.feasible ? ", feasible" : ", infeasible")
         << (out.pose_match.empty() ? "" : ", " + out.pose_match) << "\n"
         << r.FullReport();
  core::write_file_atomically(scene_file(dir, c, file_variant, ".txt"), report.str());
}

// A column of the tables: a variant on the complete scenes, on the views as
// seen, or on the views completed.
enum class Input { kComplete, kView, kCompleted };
struct Column {
  std::string name;
  std::size_t variant = 0;
  Input input = Input::kComplete;
};

std::vector<Column> columns_of(const ImitationBenchmarkOptions& options) {
  std::vector<Column> columns;
  for (std::size_t v = 0; v < options.variants.size(); ++v) {
    const std::string& name = options.variants[v].name;
    columns.push_back({name, v, Input::kComplete});
    if (options.views) {
      columns.push_back({name + "@view", v, Input::kView});
      columns.push_back({name + "@completed", v, Input::kCompleted});
    }
  }
  return columns;
}

// Runs the (combination, column) jobs on `options.jobs` threads, each
// taking the next job; the first failure stops the others from taking more
// and is rethrown once they have ended.
void run_jobs(const ImitationBenchmarkOptions& options, const ModelFile& model, ImitationBenchmarkSummary* summary,
              const std::function<void(const ImitationBenchmarkProgress&)>& on_progress) {
  const std::vector<ImitationCombination>& combos = summary->cases.combinations;
  const std::vector<Column> columns = columns_of(options);
  const std::size_t variants = columns.size(), total = combos.size() * variants;
  std::atomic<std::size_t> next{0}, done{0};
  std::atomic<int> successes{0};
  std::mutex lock;
  std::exception_ptr failure;
  auto worker = [&] {
    for (std::size_t job; (job = next++) < total;) {
      const std::size_t c = job / variants, s = job % variants;
      try {
        const Column& column = columns[s];
        const ImitationBenchmarkVariant& variant = options.variants[column.variant];
        const ImitationCombination& k = combos[c];
        const bool viewed = column.input != Input::kComplete;
        if (viewed && !k.has_views) throw InternalError("a combination without views in a run of views");
        const Scene& reference = column.input == Input::kView        ? k.views.reference
                                 : column.input == Input::kCompleted ? k.views.reference_completed
                                                                     : k.reference_scene;
        const Scene& test = column.input == Input::kView        ? k.views.test
                            : column.input == Input::kCompleted ? k.views.test_completed
                                                                : k.test_scene;
        const ImitationSummary r = imitate(model, reference, test, variant.options);
        ImitationOutcome& out = summary->outcomes[c][s];
        out = benchmark::judge_imitation(k, column.name, r, options.through_tolerance, viewed);
        if (!options.scenes.empty()) write_result(options.scenes, c, k, out, r, viewed);
        successes += out.success;
      } catch (...) {
        std::lock_guard<std::mutex> l(lock);
        if (!failure) failure = std::current_exception();
        next = total;
      }
      const std::size_t n = ++done;
      std::lock_guard<std::mutex> l(lock);
      if (on_progress) on_progress({n, total, successes.load()});
    }
  };
  std::vector<std::thread> pool;
  for (int j = 0; j < options.jobs; ++j) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace

ImitationBenchmarkSummary run_imitation_benchmark(
    const ImitationBenchmarkOptions& options, const ModelFile& model, ImitationBenchmarkCases cases,
    const std::function<void(const ImitationBenchmarkProgress&)>& on_progress) {
  std::string why;
  if (!options.IsValid(&why)) throw OptionsError(why);
  ImitationBenchmarkSummary summary;
  summary.cases = std::move(cases);
  for (const Column& column : columns_of(options)) summary.variants.push_back(column.name);
  summary.views = options.views;
  summary.through_tolerance = options.through_tolerance;
  const std::size_t n = summary.cases.combinations.size();
  summary.outcomes.assign(n, std::vector<ImitationOutcome>(summary.variants.size()));
  if (!options.scenes.empty()) write_cases(options.scenes, summary.cases);
  if (on_progress) on_progress({0, n * summary.variants.size(), 0});
  run_jobs(options, model, &summary, on_progress);
  tabulate_imitation_benchmark(&summary);
  return summary;
}

ImitationBenchmarkSummary run_imitation_benchmark(
    const ImitationBenchmarkOptions& options, const ModelFile& model,
    const std::function<void(const ImitationBenchmarkProgress&)>& on_progress) {
  ImitationBenchmarkCases cases = make_imitation_benchmark_cases(options);
  if (cases.combinations.empty() && !options.only.empty())
    throw OptionsError("only '" + options.only + "' matches no combination");
  return run_imitation_benchmark(options, model, std::move(cases), on_progress);
}

}  // namespace spatialrel
