#include "imitation/ranking.hpp"

#include <algorithm>

namespace spatialrel::imitation {

std::vector<RankedCandidate> rank_candidates(MetricCost* cost, const FeasibilityCost* feasibility,
                                             const std::vector<Candidate>& candidates) {
  std::vector<std::array<Pose, 2>> poses;
  poses.reserve(candidates.size());
  for (const Candidate& c : candidates) poses.push_back(c.poses);
  const std::vector<double> distance = cost->evaluate_batch(poses);
  std::vector<RankedCandidate> out;
  out.reserve(candidates.size());
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    const double terms = feasibility != nullptr ? feasibility->evaluate(poses[k], nullptr).total : 0.0;
    out.push_back({candidates[k], distance[k], distance[k] + terms});
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const RankedCandidate& a, const RankedCandidate& b) { return a.score < b.score; });
  return out;
}

std::vector<RankedCandidate> merge_ranked(std::vector<RankedCandidate> ranked, std::vector<RankedCandidate> more) {
  for (RankedCandidate& m : more) {
    const bool known = std::any_of(ranked.begin(), ranked.end(), [&](const RankedCandidate& r) {
      for (int i = 0; i < 2; ++i)
        if (r.candidate.poses[i].translation != m.candidate.poses[i].translation ||
            r.candidate.poses[i].rotation != m.candidate.poses[i].rotation)
          return false;
      return true;
    });
    if (!known) ranked.push_back(std::move(m));
  }
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const RankedCandidate& a, const RankedCandidate& b) { return a.score < b.score; });
  return ranked;
}

}  // namespace spatialrel::imitation
