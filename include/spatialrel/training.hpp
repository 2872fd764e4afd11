// Learning the metric (paper Sec. IV-A, V-A; docs/method.md §6): triplets of projected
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

// Augmentation that keeps a scene's relation (docs/method.md §6).
struct AugmentationOptions {
  // Gaussian noise on each object's translation (standard deviation per
  // axis, in scene units - metres) and rotation (angle about a random axis,
  // degrees).
  double translation_noise = 0.002;
  double rotation_noise_deg = 1.0;
  // Rotate the whole scene about the world z axis by a uniform random angle.
  bool rotate_about_z = true;
  // Swap the two objects (and so their channels) with this probability.
  // With TrainingOptions::keep_roles the trainer orients the scenes itself
  // and this applies only to scenes without a base (symmetric relations).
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
  // Roles (docs/method.md §6): the metric tells "object 0 on object 1"
  // from "object 1 on object 0". A scene whose dataset names a base
  // (DatasetScene::base) is a member of the class (label, base): the anchor
  // of each triplet is shown with a random base (its objects swapped when
  // needed), its positive with the same base, and the same relation with the
  // other base is a negative. With probability role_negative_probability the
  // negative of a triplet whose anchor has a base is the anchor's own scene
  // with the roles swapped - the same two objects in the mirrored relation.
  // Scenes without a base (symmetric relations, or a dataset without the
  // column) are swapped at random as the paper does. false: the paper's
  // role-blind training, every scene swapped with swap_probability.
  bool keep_roles = true;
  double role_negative_probability = 0.25;
  // Same-object contrasts (docs/method.md §6): with this probability the
  // negative of a triplet is a scene of the same two objects as the anchor
  // in another relation, where the training scenes hold one (datasets with
  // SynthOptions::group_share > 0), shown with the same object in the same
  // channel as the anchor. Of those negatives, near_miss_share come from the
  // class across the anchor's class boundary where the pair shows it
  // (on_top / on_top_corner, inside / inside_inclined, next_to / touching,
  // by the dataset's label names). 0: the paper's random negatives only.
  double same_objects_negative_probability = 0.0;
  double near_miss_share = 0.5;
  // Also inclined / touching as near misses of each other (leaning against
  // the other object against standing upright touching it): touching then
  // has two partners. false: the three pairs above (the bundled model).
  bool lean_near_miss = false;
  // Pose contrasts within a class (docs/method.md §6): with this
  // probability a triplet whose anchor class is on_top, on_top_corner,
  // next_to or touching (by the dataset's label names) contrasts a pose of
  // the placed object - the non-base object, or the smaller one where the
  // relation has no base - instead of a relation. One change is drawn:
  // turned upside down, laid on a side, turned 45 degrees about the
  // vertical against the other object (both objects upright and not round;
  // the unchanged scenes then square to it), or (next_to) moved 5-10 cm
  // farther away; the object is turned about its centre and set back on
  // its support at its gap. The triplet is (A', P', P) or (A, P, P'): the
  // anchor and positive scenes of the class, changed alike or not at all,
  // and the positive's scene in the other pose, so that the metric learns
  // the pose across objects. The changed scenes form classes of their own
  // in the batch-all loss. 0: no pose contrasts (the bundled model's
  // stages).
  double pose_contrast_probability = 0.0;
  // Single views (docs/dataset.md, "Depth-camera views"): with this
  // probability each scene of each triplet is replaced, after its augmentation, by what a fresh depth
  // camera sees of it (render_scene_view with `views`: the scene on a table
  // at its lowest point, both objects and the table occluding, the sensor's
  // noise; the camera drawn from (seed, step, column)), so that the distance
  // follows the relation and not the viewpoint or what is hidden. A scene
  // no camera of views.max_draws shows with views.min_points points of each
  // object stays complete. Where views.camera.point_spacing is 0 the
  // splats take the larger of the two objects' estimate_point_spacing,
  // worked out once per object. 0: complete scenes only.
  double view_share = 0.0;
  ViewOptions views{CameraOptions{}, 50, 3};
  // Every random choice of step k derives from (seed, k) alone, so a run
  // that is stopped and resumed gives the same weights as one that is not
  // (with any thread count, see gradient_blocks).
  std::uint64_t seed = 1;
  // Save the model every this many steps (0: only at the end) to
  // checkpoint_path (empty: never).
  std::uint64_t checkpoint_every = 500;
  std::string checkpoint_path;
  // A step's 3 * T scene columns are cut into this many contiguous blocks
  // (fewer when the step has fewer columns); each block's forward and
  // backward pass runs on one thread, and the blocks' gradients are added
  // along a fixed binary tree (halving the block range). The weights
  // therefore do not depend on the thread count, nor on the number of
  // processes of a data-parallel run when that number is a power of two
  // dividing the block count (see Communicator). More blocks allow more
  // processes and threads; each costs a gradient vector of memory and
  // passes over fewer scenes (the cost per block count is measured in
  // docs/results/training_mpi.md).
  int gradient_blocks = 8;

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

// The processes of a data-parallel run, as the trainer needs them; an
// implementation over MPI is in apps/ (processes_mpi.cpp), so that the
// library itself does not depend on MPI. Every rank calls the same
// functions in the same order with the same sizes (collective calls).
class Communicator {
 public:
  virtual ~Communicator() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  // Every rank passes its counts[rank()] values in `mine`; `all` (the sum
  // of counts values) receives every rank's values in rank order.
  virtual void all_gather(const float* mine, const std::vector<int>& counts, float* all) = 0;
  // Sends `count` values to rank `partner` and receives as many from it
  // (the partner calls exchange with this rank at the same time).
  virtual void exchange(int partner, const float* send, float* receive, std::ptrdiff_t count) = 0;
  // Element-wise sum over the ranks in an order the implementation chooses
  // (MPI_Allreduce): used only when the size is not a power of two.
  virtual void all_sum(float* values, std::ptrdiff_t count) = 0;
};

struct TrainingSummary {
  std::uint64_t first_iteration = 0;  // where this run started (resume)
  std::uint64_t iterations = 0;       // steps done in total
  bool stopped = false;               // should_stop ended the run early
  double seconds = 0;
  // Mean loss and distances over the first and the last 10 % of the run's steps.
  TripletStats first, last;
  std::vector<std::string> checkpoints;  // files written
  int processes = 1;                     // ranks of the communicator
  // Whether the gradient sum's order was the fixed tree of
  // TrainingOptions::gradient_blocks (false: all_sum, see Communicator).
  bool fixed_sum_order = true;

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
//
// With a communicator (synchronous data parallelism): every rank holds the
// same model, dataset and options; each step's gradient blocks are shared
// out in rank order (rank r takes blocks [r B / N, (r + 1) B / N)), each
// rank projects and passes only its columns, the embeddings (64 floats a
// scene) are gathered so that every rank evaluates the loss over the whole
// step, and the blocks' gradients are summed so that every rank applies the
// same update. For N a power of two dividing the block count B the sum
// runs along the same tree as in one process (recursive doubling with
// exchange(); IEEE addition is commutative, so both partners get the same
// bits), which makes the weights bit-identical to a single-process run;
// otherwise the ranks' partial sums go through all_sum. Only rank 0 writes
// checkpoints and calls on_progress; should_stop stops every rank when it
// is true on any.
TrainingSummary train(const Dataset& dataset, const std::vector<int>& scenes,
                      const TrainingOptions& options, ModelFile* model,
                      const TrainingCallbacks& callbacks = {},
                      Communicator* communicator = nullptr);

// The scenes of one training step, exposed for tests and tools: 3 * T scenes
// (anchor, positive, negative, ...) for step `iteration`, with their labels;
// a negative replaced by a random transform gets the label -1 - its column.
// `viewed` (optional) receives per scene whether it is a single view
// (TrainingOptions::view_share).
std::vector<Scene> sample_triplets(const Dataset& dataset, const std::vector<int>& scenes,
                                   const TrainingOptions& options, std::uint64_t iteration,
                                   std::vector<int>* labels = nullptr, std::vector<bool>* viewed = nullptr);

}  // namespace spatialrel
