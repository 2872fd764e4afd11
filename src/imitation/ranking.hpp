// Stage 2 of the imitator: ranking candidate placements by the learned
// metric. Each candidate's score is its distance to the reference (one
// batched forward pass, identical projections embedded once) plus the
// feasibility terms when they are on; lower is better.
#pragma once

#include <vector>

#include "imitation/candidates.hpp"
#include "imitation/feasibility_cost.hpp"
#include "imitation/metric_cost.hpp"

namespace spatialrel::imitation {

struct RankedCandidate {
  Candidate candidate;
  double distance = 0;  // the metric's
  double score = 0;     // distance + feasibility terms
};

// The candidates with their distances and scores, best score first (ties
// keep the candidates' order). `feasibility` may be null (no terms).
std::vector<RankedCandidate> rank_candidates(MetricCost* cost, const FeasibilityCost* feasibility,
                                             const std::vector<Candidate>& candidates);

// `ranked` and `more` merged, best score first; a candidate of `more` whose
// poses are already in `ranked` is dropped.
std::vector<RankedCandidate> merge_ranked(std::vector<RankedCandidate> ranked, std::vector<RankedCandidate> more);

}  // namespace spatialrel::imitation
