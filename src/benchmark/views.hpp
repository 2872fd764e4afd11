// The benchmark from one camera's view (imitation_benchmark.hpp): the views
// of a combination's scenes and their completions.
#pragma once

#include <cstdint>

#include "spatialrel/imitation_benchmark.hpp"

namespace spatialrel::benchmark {

// The views of combination `index`'s reference and test scene, each seen by
// options.camera from a pose drawn from options.view_seed and `index`, and
// their completions (options.completion); the errors of every completion
// method on the test scene's objects.
ImitationCombination::Views make_views(const ImitationBenchmarkOptions& options, const ImitationCombination& c,
                                       std::uint64_t index);

}  // namespace spatialrel::benchmark
