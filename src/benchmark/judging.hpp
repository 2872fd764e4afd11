// Judging one imitation of the benchmark (imitation_benchmark.hpp).
#pragma once

#include <string>

#include "spatialrel/imitation.hpp"
#include "spatialrel/imitation_benchmark.hpp"

namespace spatialrel::benchmark {

// The outcome of `variant`'s imitation `result` of `combination`: by the
// oracle (relation_matches) or, for a combination by pose, by the relative
// pose; and by assess_feasibility on the imitator's table (the test scene's
// lowest point), one definition for every variant.
// `result` is judged as it is, or with `on_complete` its poses applied to
// the combination's complete test scene (a result on views).
ImitationOutcome judge_imitation(const ImitationCombination& combination, const std::string& variant,
                                 const ImitationSummary& result, double through_tolerance = 0.005,
                                 bool on_complete = false);

}  // namespace spatialrel::benchmark
