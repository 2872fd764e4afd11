// The clouds the generator writes for its objects: surface samples of the
// meshes, as dense as the point budget allows.
#pragma once

#include <cstdint>

#include "spatialrel/scene.hpp"
#include "synth/placement.hpp"

namespace spatialrel::synth {

struct SampledCloud {
  ObjectCloud cloud;     // object frame, named after the object
  double spacing = 0.0;  // the spacing used (m)
};

// Object `k` of the sampler sampled at `point_spacing`, or at the finest
// coarser spacing in whole millimetres that keeps it within `max_points`,
// without the points of one part buried inside another (a mug handle's ends
// inside the wall). The points are a function of (seed, k) alone.
SampledCloud sample_object_cloud(const SceneSampler& sampler, int k, double point_spacing,
                                 int max_points, std::uint64_t seed);

}  // namespace spatialrel::synth
