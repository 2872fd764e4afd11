// Stage 5 of the imitator: which settled result is the answer. The metric
// decides: of the feasible settled results that keep the reference's
// supports (SettledCandidate::keeps_supports), the one with the smallest
// distance to the reference; when none keeps them, of the feasible ones. Only with Selection::relation_check (an
// opt-in) does the relation oracle take part, as a filter.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "spatialrel/imitation.hpp"

namespace spatialrel::imitation {

struct Selection {
  int index = -1;          // into the settled results
  bool settled = true;     // false: take that result as it was ranked, not settled
  bool supports_given_up = false;  // no feasible result keeps the reference's supports
  std::string log;         // how the choice was made, for ImitationSummary::selection
};

// `shows_relation(k)` is asked only with options.selection.relation_check:
// whether settled result k shows the reference's relation and base.
Selection select_result(const std::vector<SettledCandidate>& settled, const ImitationOptions& options,
                        const std::function<bool(int)>& shows_relation);

}  // namespace spatialrel::imitation
