// Stage 4 of the imitator: the physics of the best results. Each is checked
// with assess_feasibility (feasibility.hpp) as it is and, when that fails
// and dropping is on, dropped onto the table in the rigid-body simulation
// (each object only as its freedom allows) and checked again; the settled
// scenes' distances are measured again, so that the selection compares
// what a robot would build. The results are settled in rank order, in
// parallel on the OpenMP threads, and with Settling::stop_early two at a
// time, only until a feasible one is as close as the rest were ranked; the
// returned vector holds the settled ones, in rank order.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "imitation/metric_cost.hpp"
#include "imitation/supports.hpp"
#include "spatialrel/feasibility.hpp"
#include "spatialrel/imitation.hpp"

namespace spatialrel::imitation {

struct ResultToSettle {
  std::string name;
  std::array<Pose, 2> poses;
  double distance = 0;
};

// The results to settle, as indices in rank order: the first `count` of
// `families` (one per ranked result, best first) taking at most
// `per_family` of one family while results of other families remain, then
// the best skipped ones if fewer than `count` are left (per_family 0: the
// first `count`).
std::vector<std::size_t> pick_to_settle(const std::vector<std::string>& families, int count, int per_family);

// `check` is the feasibility check with the test scene's table; `reports`
// receives each settled scene's feasibility report. `resting`: the
// reference's resting object (supports.hpp; kAnySupport: not asked); a
// settled scene keeps the supports (SettledCandidate::keeps_supports) when
// the same object rests on the other, or again neither; with stop_early
// only a feasible result that keeps the supports ends the settling.
std::vector<SettledCandidate> settle_results(const Scene& test, double table_z, const std::vector<ResultToSettle>& results,
                                             const ImitationOptions& options, const FeasibilityOptions& check,
                                             MetricCost* cost, std::vector<FeasibilitySummary>* reports,
                                             int resting = kAnySupport);

}  // namespace spatialrel::imitation
