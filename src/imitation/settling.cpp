#include "imitation/settling.hpp"

#include <exception>
#include <mutex>


namespace spatialrel::imitation {

std::vector<SettledCandidate> settle_results(const Scene& test, double table_z, const std::vector<ResultToSettle>& results,
                                             const ImitationOptions& options, const FeasibilityOptions& check,
                                             MetricCost* cost, std::vector<FeasibilitySummary>* reports) {
  const int n = static_cast<int>(results.size());
  std::vector<SettledCandidate> settled(results.size());
  reports->assign(results.size(), FeasibilitySummary{});
  std::exception_ptr failure;
  std::mutex mutex;
#pragma omp parallel for schedule(dynamic)
  for (int k = 0; k < n; ++k) {
    try {
      const ResultToSettle& r = results[static_cast<std::size_t>(k)];
      SettledCandidate& out = settled[static_cast<std::size_t>(k)];
      out.name = r.name;
      out.distance_before = r.distance;
      Scene s = test;
      s.poses = r.poses;
      FeasibilitySummary report = assess_feasibility(s, check);
      if (!report.feasible && options.feasibility.drop) {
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
      out.poses = s.poses;
      (*reports)[static_cast<std::size_t>(k)] = std::move(report);
    } catch (...) {
      const std::lock_guard<std::mutex> lock(mutex);
      if (!failure) failure = std::current_exception();
    }
  }
  if (failure) std::rethrow_exception(failure);
  std::vector<std::array<Pose, 2>> poses;
  for (const SettledCandidate& s : settled) poses.push_back(s.poses);
  const std::vector<double> distance = cost->evaluate_batch(poses);
  for (std::size_t k = 0; k < settled.size(); ++k) settled[k].distance = distance[k];
  return settled;
}

}  // namespace spatialrel::imitation
