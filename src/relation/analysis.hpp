// The parts of a judgement that the relation predicates and the
// plausibility report share, and the entry points with an explicit backend
// (bench/oracle_bench.cpp times the library's against the hand-written one).
#pragma once

#include <array>
#include <memory>

#include "relation/cloud_model.hpp"
#include "relation/search.hpp"
#include "spatialrel/relation.hpp"

namespace spatialrel::relation {

struct SceneModels {
  // Validates the clouds (DataError) and builds both models.
  SceneModels(const Eigen::Matrix3Xf& cloud0, const Eigen::Matrix3Xf& cloud1, const Backend& backend,
              const SamplingOptions& sampling);
  const CloudModel& operator[](int i) const { return *models[i]; }

  std::array<std::unique_ptr<CloudModel>, 2> models;
  double ground_z = 0.0;  // the scene's lowest point
  int ground_object = 0;  // the object that has it
};

PlausibilityReport assess_plausibility(const SceneModels& models, const Backend& backend,
                                       const PlausibilityOptions& options);

RelationReport judge_relation(const Backend& backend, const Eigen::Matrix3Xf& cloud0,
                              const Eigen::Matrix3Xf& cloud1, const RelationOptions& options);
PlausibilityReport assess_plausibility(const Backend& backend, const Eigen::Matrix3Xf& cloud0,
                                       const Eigen::Matrix3Xf& cloud1, const PlausibilityOptions& options,
                                       const SamplingOptions& sampling);

}  // namespace spatialrel::relation
