// Embedding many scenes: projected and passed through the network in chunks,
// so that the memory of the projected images stays bounded.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "spatialrel/network.hpp"
#include "spatialrel/projection.hpp"

namespace spatialrel::metric {

// The embeddings (embedding_size() x N) of `scenes`, in order, 64 scenes at
// a time (each chunk projected in parallel by Projector::project_batch).
Eigen::MatrixXf embed_scenes(const Network& network, const Projector& projector,
                             const std::vector<Scene>& scenes, Precision precision);

}  // namespace spatialrel::metric
