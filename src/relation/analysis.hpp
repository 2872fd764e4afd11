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

// Both cloud models of a judgement, the ground, and the surface estimates of
// each cloud's points against the other cloud, computed on first use (the
// relation predicates and the plausibility report ask for the same points).
// One judgement is one thread's: the memo is not synchronised.
class SceneModels {
 public:
  // Validates the clouds (DataError) and builds both models; `reach` as for
  // CloudModel.
  SceneModels(const Eigen::Matrix3Xf& cloud0, const Eigen::Matrix3Xf& cloud1, const Backend& backend,
              const SamplingOptions& sampling, double reach);
  const CloudModel& operator[](int i) const { return *models_[i]; }
  double ground_z() const { return ground_z_; }
  int ground_object() const { return ground_object_; }  // the object with the scene's lowest point

  // CloudModel::surface of point k of cloud i against cloud 1 - i.
  const SurfaceEstimate& surface_of(int i, Eigen::Index k);
  QueryScratch& scratch() { return scratch_; }

 private:
  std::array<std::unique_ptr<CloudModel>, 2> models_;
  double ground_z_ = 0.0;
  int ground_object_ = 0;
  std::array<std::vector<int>, 2> slot_;  // index into estimates_[i], -1 before the first use
  std::array<std::vector<SurfaceEstimate>, 2> estimates_;
  QueryScratch scratch_;
};

PlausibilitySummary assess_plausibility(SceneModels& models, const Backend& backend,
                                       const PlausibilityOptions& options);

RelationSummary judge_relation(const Backend& backend, const Eigen::Matrix3Xf& cloud0,
                              const Eigen::Matrix3Xf& cloud1, const RelationOptions& options);
PlausibilitySummary assess_plausibility(const Backend& backend, const Eigen::Matrix3Xf& cloud0,
                                       const Eigen::Matrix3Xf& cloud1, const PlausibilityOptions& options,
                                       const SamplingOptions& sampling);

}  // namespace spatialrel::relation

namespace spatialrel {

// The oracle's plausibility report alone (RelationSummary::plausibility;
// the users' check is assess_feasibility): of two world-frame clouds, or of
// a scene's two objects in their poses. Throws DataError for an empty cloud
// or non-finite coordinates, OptionsError for invalid options.
PlausibilitySummary assess_plausibility(const Eigen::Matrix3Xf& object0, const Eigen::Matrix3Xf& object1,
                                       const PlausibilityOptions& options = {},
                                       const SamplingOptions& sampling = {});
PlausibilitySummary assess_plausibility(const Scene& scene, const PlausibilityOptions& options = {},
                                       const SamplingOptions& sampling = {});

}  // namespace spatialrel
