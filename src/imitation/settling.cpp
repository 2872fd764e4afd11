#include "imitation/settling.hpp"

#include <algorithm>
#include <exception>
#include <limits>
#include <map>
#include <mutex>

#include "imitation/supports.hpp"

namespace spatialrel::imitation {

namespace {

// Results settled at a time with stop_early: a fixed number, not the thread
// count, so that the result does not depend on the machine; two keeps both
// cores of a small machine busy.
constexpr std::size_t kWave = 2;

// Settles results [begin, end) in parallel on the OpenMP threads.
void settle_range(const Scene& test, double table_z, const std::vector<ResultToSettle>& results, std::size_t begin,
                  std::size_t end, const ImitationOptions& options, const FeasibilityOptions& check,
                  std::vector<SettledCandidate>* settled, std::vector<FeasibilitySummary>* reports, int resting) {
  std::exception_ptr failure;
  std::mutex mutex;
  const int n = static_cast<int>(end - begin);
#pragma omp parallel for schedule(dynamic)
  for (int i = 0; i < n; ++i) {
    const std::size_t k = begin + static_cast<std::size_t>(i);
    try {
      const ResultToSettle& r = results[k];
      SettledCandidate& out = (*settled)[k];
      out.name = r.name;
      out.distance_before = r.distance;
      Scene s = test;
      s.poses = r.poses;
      FeasibilitySummary report = assess_feasibility(s, check);
      if (!report.feasible && options.settling.drop) {
        // The result as it is first, dropped only when that is not
        // feasible: the drop's coarse collision shapes can tilt an object
        // that already rests (a box near a tray's wall).
        std::array<Pose, 2> dropped;
        std::string why;
        if (drop_onto_table(s, table_z, check, &dropped, &why, options.objects)) {
          s.poses = dropped;
          report = assess_feasibility(s, check);
          out.dropped = true;
        }
      }
      out.feasible = report.feasible;
      out.keeps_supports = resting == kAnySupport || resting_object(s) == resting;
      out.poses = s.poses;
      (*reports)[k] = std::move(report);
    } catch (...) {
      const std::lock_guard<std::mutex> lock(mutex);
      if (!failure) failure = std::current_exception();
    }
  }
  if (failure) std::rethrow_exception(failure);
}

}  // namespace

std::vector<std::size_t> pick_to_settle(const std::vector<std::string>& families, int count, int per_family) {
  const std::size_t n = std::min(families.size(), static_cast<std::size_t>(std::max(count, 0)));
  std::vector<std::size_t> picked, skipped;
  std::map<std::string, int> taken;
  for (std::size_t k = 0; k < families.size() && picked.size() < n; ++k) {
    if (per_family > 0 && taken[families[k]] >= per_family) {
      skipped.push_back(k);
      continue;
    }
    ++taken[families[k]];
    picked.push_back(k);
  }
  for (std::size_t k : skipped) {
    if (picked.size() == n) break;
    picked.push_back(k);
  }
  std::sort(picked.begin(), picked.end());
  return picked;
}

std::vector<SettledCandidate> settle_results(const Scene& test, double table_z, const std::vector<ResultToSettle>& results,
                                             const ImitationOptions& options, const FeasibilityOptions& check,
                                             MetricCost* cost, std::vector<FeasibilitySummary>* reports,
                                             int resting) {
  std::vector<SettledCandidate> settled(results.size());
  reports->assign(results.size(), FeasibilitySummary{});
  const bool stop_early = options.settling.stop_early && !options.selection.relation_check;
  const std::size_t wave = stop_early ? kWave : results.size();
  double best = std::numeric_limits<double>::infinity();  // closest feasible settled result
  std::size_t done = 0;
  while (done < results.size()) {
    const std::size_t end = std::min(results.size(), done + wave);
    settle_range(test, table_z, results, done, end, options, check, &settled, reports, resting);
    std::vector<std::array<Pose, 2>> poses;
    for (std::size_t k = done; k < end; ++k) poses.push_back(settled[k].poses);
    const std::vector<double> distance = cost->evaluate_batch(poses);
    for (std::size_t k = done; k < end; ++k) {
      settled[k].distance = distance[k - done];
      if (settled[k].feasible && settled[k].keeps_supports) best = std::min(best, settled[k].distance);
    }
    done = end;
    if (!stop_early) continue;
    double rest = std::numeric_limits<double>::infinity();  // the closest not yet settled, as ranked
    for (std::size_t k = done; k < results.size(); ++k) rest = std::min(rest, results[k].distance);
    if (best <= rest) break;
  }
  settled.resize(done);
  reports->resize(done);
  return settled;
}

}  // namespace spatialrel::imitation
