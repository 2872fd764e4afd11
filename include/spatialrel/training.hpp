// Learning the metric (paper Sec. IV-A, V-A; SPEC §5): triplets of projected
// scenes (s, s+, s-) drawn so that the anchors' labels are uniform over the
// classes, augmented without changing their relation, fed to the triplet
// loss; checkpoints that resume bit-exactly.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "spatialrel/dataset.hpp"
#include "spatialrel/model_file.hpp"
#include "spatialrel/network.hpp"
#include "spatialrel/optimizer.hpp"
#include "spatialrel/projection.hpp"

namespace spatialrel {

// Augmentation that keeps a scene's relation (SPEC §5).
struct AugmentationOptions {
  // Gaussian noise on each object's translation (standard deviation per
  // axis, in scene units - metres) and rotation (angle about a random axis,
  // degrees).
  double translation_noise = 0.002;
  double rotation_noise_deg = 1.0;
  // Rotate the whole scene about the world z axis by a uniform random angle.
  bool rotate_about_z = true;
  // Swap the two objects (and so their channels) with this probability.
  double swap_probability = 0.5;
  // With this probability the negative is replaced by a random transform of
  // itself: each object moved by up to `random_negative_span` scene spans
  // along each axis and its quaternion perturbed by U(0, 1)^4 - almost
  // always some other, usually implausible, relation.
  double random_negative_probability = 0.2;
  double random_negative_span = 2.0;

  bool IsValid(std::string* why) const;
};

struct TrainingOptions {
  // Steps in total, counting the steps a resumed model already made.
  std::uint64_t iterations = 14000;
  int batch_triplets = 100;
  ProjectionOptions projection;
  OptimizerOptions optimizer;
  // The loss, the moving-mean momentum and step.precision, the arithmetic
  // of the network's passes (fp32 or bf16 on AMX, see network.hpp).
  TrainStepOptions step;
  AugmentationOptions augmentation;
  // Every random choice of step k derives from (seed, k) alone, so a run
  // that is stopped and resumed gives the same weights as one that is not
  // (for the same thread count).
  std::uint64_t seed = 1;
  // Save the model every this many steps (0: only at the end) to
  // checkpoint_path (empty: never).
  std::uint64_t checkpoint_every = 500;
  std::string checkpoint_path;

  bool IsValid(std::string* why) const;
};

struct TrainingProgress {
  std::uint64_t iteration = 0;  // steps done so far
  std::uint64_t total = 0;
  TripletStats stats;           // of the last step
  double learning_rate = 0;
  double seconds = 0;           // wall time of this run so far
  double seconds_left = 0;      // estimate
};

struct TrainingCallbacks {
  // After every step.
  std::function<void(const TrainingProgress&)> on_progress;
  // Polled before every step; true stops the run after a checkpoint.
  std::function<bool()> should_stop;
};

struct TrainingSummary {
  std::uint64_t first_iteration = 0;  // where this run started (resume)
  std::uint64_t iterations = 0;       // steps done in total
  bool stopped = false;               // should_stop ended the run early
  double seconds = 0;
  // Mean loss and distances over the first and the last 10 % of the run's steps.
  TripletStats first, last;
  std::vector<std::string> checkpoints;  // files written

  std::string BriefReport() const;
};

// The scene indices of `dataset` to train on: split `split` (1-based) of
// `kind`, or every scene for split = 0.
std::vector<int> training_scenes(const Dataset& dataset, int split);

// A fresh model for `options`: the architecture for the projection's
// resolution, initialised from `options.seed`, with an optimiser and the
// projection settings recorded.
ModelFile make_training_model(const TrainingOptions& options,
                              const NetworkArchitecture& architecture);

// Trains `model` on `scenes` of `dataset` from model->training.iterations up
// to options.iterations. The model's network must take the projection's
// resolution; its optimiser state is created if missing. Throws
// OptionsError for invalid options, DataError when the scenes cannot form
// triplets (fewer than two labels, or no label with two scenes).
TrainingSummary train(const Dataset& dataset, const std::vector<int>& scenes,
                      const TrainingOptions& options, ModelFile* model,
                      const TrainingCallbacks& callbacks = {});

// The scenes of one training step, exposed for tests and tools: 3 * T scenes
// (anchor, positive, negative, ...) for step `iteration`, with their labels;
// a negative replaced by a random transform gets the label -1 - its column.
std::vector<Scene> sample_triplets(const Dataset& dataset, const std::vector<int>& scenes,
                                   const TrainingOptions& options, std::uint64_t iteration,
                                   std::vector<int>* labels = nullptr);

}  // namespace spatialrel
