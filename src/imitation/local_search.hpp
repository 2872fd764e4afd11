// Stage 6b of the imitator (ImitationOptions::Selection::local_search_rounds;
// docs/method.md §11): a continuous local search around the chosen feasible
// settled result. The placed object is moved a step along x and y and turned
// about the vertical through its centroid, each variant set onto its
// support by the contact stage and measured by the metric; the closer
// variants are checked in the physics (as they are, no drop), and the
// closest that stays feasible and keeps the reference's supports replaces
// the result. A round that keeps none halves the step.
#pragma once

#include "imitation/pipeline.hpp"

namespace spatialrel::imitation {

// Searches around `choice` when it is a feasible settled result (else does
// nothing); `mover` is the object the search moves. Adds what it did to
// summary->selection.
void local_search(Context* context, Choice* choice, int mover, ImitationSummary* summary);

}  // namespace spatialrel::imitation
