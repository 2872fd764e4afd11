#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <map>
#include <mutex>
#include <sstream>

#include "core/random.hpp"
#include "metric/pose_changes.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/training.hpp"

namespace spatialrel {
namespace {

using core::Random;
using metric::PoseChange;

// A generator for one purpose of one step: every random choice of step k is
// a function of (seed, k, purpose), which is what makes resuming exact.
Random stream(std::uint64_t seed, std::uint64_t iteration, std::uint64_t purpose) {
  return Random(core::mix_seed(core::mix_seed(seed, iteration), purpose));
}

int pick(Random& rng, std::size_t n) { return static_cast<int>(rng.index(n)); }

Eigen::Quaterniond small_rotation(Random& rng, double sigma_rad) {
  Eigen::Vector3d axis(rng.gaussian(), rng.gaussian(), rng.gaussian());
  if (axis.norm() < 1e-12) axis = Eigen::Vector3d::UnitZ();
  return Pose::FromAxisAngle(axis, sigma_rad * rng.gaussian()).rotation;
}


void swap_objects(Scene* s) {
  std::swap(s->objects[0], s->objects[1]);
  std::swap(s->poses[0], s->poses[1]);
}

// Returns whether the scene was replaced by a random transform of itself.
bool augment(Scene* s, const AugmentationOptions& o, bool negative, Random& rng) {
  const bool randomised = negative && rng.uniform() < o.random_negative_probability;
  if (randomised) {
    const double span = s->extent();
    for (Pose& p : s->poses) {
      for (int a = 0; a < 3; ++a) p.translation[a] += span * o.random_negative_span * (2 * rng.uniform() - 1);
      Eigen::Vector4d q = p.wxyz();
      for (int a = 0; a < 4; ++a) q[a] += rng.uniform();
      p.rotation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
    }
  }
  for (Pose& p : s->poses) {
    for (int a = 0; a < 3; ++a) p.translation[a] += o.translation_noise * rng.gaussian();
    if (o.rotation_noise_deg > 0) {
      p.rotation = small_rotation(rng, o.rotation_noise_deg * M_PI / 180.0) * p.rotation;
    }
  }
  if (o.rotate_about_z) {
    const Pose z = Pose::FromAxisAngle(Eigen::Vector3d::UnitZ(), 2 * M_PI * rng.uniform());
    const Eigen::Matrix3d r = z.rotation_matrix();
    for (Pose& p : s->poses) {
      p.translation = r * p.translation;
      p.rotation = z.rotation * p.rotation;
    }
  }
  if (rng.uniform() < o.swap_probability) swap_objects(s);
  return randomised;
}

// The class of a scene for the triplet loss when roles are kept: the label
// and which object is the base (none, 0 or 1), one integer.
int role_class(int label, int base) { return 3 * label + base + 1; }

struct LabelIndex {
  std::map<int, std::vector<int>> by_label;
  std::vector<int> anchor_labels;  // labels with at least two scenes
  std::vector<int> all_labels;
  // The training scenes of each unordered pair of objects (dataset object
  // indices, smaller first), and the labels across each label's class
  // boundaries.
  std::map<std::pair<int, int>, std::vector<int>> by_pair;
  std::vector<std::vector<int>> near_miss;
  // The pose changes each label allows (pose_changes_of_labels).
  std::vector<unsigned> pose_changes;
};

std::pair<int, int> object_pair(const DatasetScene& d) {
  return {std::min(d.object_ids[0], d.object_ids[1]), std::max(d.object_ids[0], d.object_ids[1])};
}

// The labels across the class boundaries of each label, by the dataset's
// label names (the near misses of docs/method.md §6); `lean` adds inclined /
// touching.
std::vector<std::vector<int>> near_miss_labels(const Dataset& dataset, bool lean) {
  static const std::pair<const char*, const char*> kPartners[] = {
      {"on_top", "on_top_corner"}, {"inside", "inside_inclined"}, {"next_to", "touching"}, {"inclined", "touching"}};
  std::vector<std::vector<int>> out(dataset.label_names.size());
  auto find = [&](const char* name) {
    for (std::size_t l = 0; l < dataset.label_names.size(); ++l) {
      if (dataset.label_names[l] == name) return static_cast<int>(l);
    }
    return -1;
  };
  for (const auto& [a, b] : kPartners) {
    if (!lean && std::string(a) == "inclined") continue;
    const int la = find(a), lb = find(b);
    if (la >= 0 && lb >= 0) {
      out[static_cast<std::size_t>(la)].push_back(lb);
      out[static_cast<std::size_t>(lb)].push_back(la);
    }
  }
  return out;
}

// The pose changes each label allows (metric::pose_changes_of, by the
// label's relation name), and kBesideBit where its placed object stands
// beside the other.
constexpr unsigned kBesideBit = 1u << 8;
std::vector<unsigned> pose_changes_of_labels(const Dataset& dataset) {
  std::vector<unsigned> out(dataset.label_names.size(), 0u);
  for (std::size_t l = 0; l < out.size(); ++l) {
    for (int r = 0; r < kNumRelations; ++r) {
      const auto relation = static_cast<Relation>(r);
      if (dataset.label_names[l] != relation_name(relation)) continue;
      out[l] = metric::pose_changes_of(relation) | (metric::stands_beside(relation) ? kBesideBit : 0u);
    }
  }
  return out;
}

LabelIndex index_labels(const Dataset& dataset, const std::vector<int>& scenes, bool lean_near_miss) {
  LabelIndex idx;
  for (int i : scenes) {
    if (i < 0 || static_cast<std::size_t>(i) >= dataset.scenes.size()) {
      throw DataError(dataset.root, "training scene index " + std::to_string(i) + " out of range");
    }
    idx.by_label[dataset.scenes[static_cast<std::size_t>(i)].label].push_back(i);
    idx.by_pair[object_pair(dataset.scenes[static_cast<std::size_t>(i)])].push_back(i);
  }
  idx.near_miss = near_miss_labels(dataset, lean_near_miss);
  idx.pose_changes = pose_changes_of_labels(dataset);
  for (const auto& [label, members] : idx.by_label) {
    idx.all_labels.push_back(label);
    if (members.size() >= 2) idx.anchor_labels.push_back(label);
  }
  if (idx.all_labels.size() < 2 || idx.anchor_labels.empty()) {
    throw DataError(dataset.root,
                    "the training scenes cannot form triplets: they need two labels and a label "
                    "with two scenes");
  }
  return idx;
}

TripletStats mean_of(const std::vector<TripletStats>& v, std::size_t begin, std::size_t end) {
  TripletStats m;
  const double n = static_cast<double>(end - begin);
  for (std::size_t k = begin; k < end; ++k) {
    m.triplets += v[k].triplets;
    m.loss += v[k].loss / n;
    m.mean_positive_distance += v[k].mean_positive_distance / n;
    m.mean_negative_distance += v[k].mean_negative_distance / n;
    m.accuracy += v[k].accuracy / n;
  }
  return m;
}

// The communicator of a run without one.
class SingleProcess final : public Communicator {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  void all_gather(const float* mine, const std::vector<int>& counts, float* all) override {
    std::copy_n(mine, counts.at(0), all);
  }
  void exchange(int, const float*, float*, std::ptrdiff_t) override {
    SPATIALREL_CHECK(false, "a single process has no partner to exchange with");
  }
  void all_sum(float*, std::ptrdiff_t) override {}
};

// First column of block b when C columns are cut into B blocks.
std::ptrdiff_t block_begin(int b, int blocks, std::ptrdiff_t columns) {
  return columns * b / blocks;
}

// Adds g[lo + 1 .. hi) into g[lo] along the halving tree of the block range
// [lo, hi): the sum of a node is (sum of its left half) + (sum of its right
// half), mid = lo + (hi - lo) / 2. A rank's range of blocks, when the rank
// count is a power of two dividing the block count, is a node of the tree
// over all blocks, so its sum is the one a single process forms there.
void tree_sum(std::vector<Eigen::VectorXf>* g, int lo, int hi) {
  if (hi - lo < 2) return;
  const int mid = lo + (hi - lo) / 2;
  tree_sum(g, lo, mid);
  tree_sum(g, mid, hi);
  (*g)[static_cast<std::size_t>(lo)] += (*g)[static_cast<std::size_t>(mid)];
}

bool power_of_two(int n) { return n > 0 && (n & (n - 1)) == 0; }

// Runs body(b) for b in [begin, end) on the OpenMP threads, one thread per
// call and each call single-threaded inside (omp_set_num_threads(1) sets the
// calling task's thread count only), so the network's passes of a block sum
// in the same order whatever the thread count. The first exception is
// rethrown after the loop.
template <typename Body>
void for_blocks(int begin, int end, const Body& body) {
  std::exception_ptr failure;
  std::mutex mutex;
#pragma omp parallel
  {
    omp_set_num_threads(1);
#pragma omp for schedule(dynamic)
    for (int b = begin; b < end; ++b) {
      try {
        body(b);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(mutex);
        if (!failure) failure = std::current_exception();
      }
    }
  }
  if (failure) std::rethrow_exception(failure);
}

}  // namespace

bool AugmentationOptions::IsValid(std::string* why) const {
  auto fail = [why](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(translation_noise >= 0) || !(rotation_noise_deg >= 0)) return fail("noise must be >= 0");
  for (double p : {swap_probability, random_negative_probability}) {
    if (!(p >= 0 && p <= 1)) return fail("probabilities must be in [0, 1]");
  }
  if (!(random_negative_span >= 0)) return fail("random_negative_span must be >= 0");
  return true;
}

bool TrainingOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (batch_triplets < 1 || batch_triplets > 4096) return fail("batch_triplets must be in [1, 4096]");
  if (gradient_blocks < 1 || gradient_blocks > 4096) return fail("gradient_blocks must be in [1, 4096]");
  std::string sub;
  if (!projection.IsValid(&sub)) return fail("projection: " + sub);
  if (!optimizer.IsValid(&sub)) return fail("optimizer: " + sub);
  if (!step.IsValid(&sub)) return fail("step: " + sub);
  if (!augmentation.IsValid(&sub)) return fail("augmentation: " + sub);
  if (!(role_negative_probability >= 0 && role_negative_probability <= 1))
    return fail("role_negative_probability must be in [0, 1]");
  if (!(same_objects_negative_probability >= 0 && same_objects_negative_probability <= 1))
    return fail("same_objects_negative_probability must be in [0, 1]");
  if (!(near_miss_share >= 0 && near_miss_share <= 1)) return fail("near_miss_share must be in [0, 1]");
  if (!(pose_contrast_probability >= 0 && pose_contrast_probability <= 1))
    return fail("pose_contrast_probability must be in [0, 1]");
  if (!(view_share >= 0 && view_share <= 1)) return fail("view_share must be in [0, 1]");
  if (view_share > 0 && !views.IsValid(&sub)) return fail("views: " + sub);
  return true;
}

std::string TrainingSummary::BriefReport() const {
  std::ostringstream s;
  s << "steps " << first_iteration << " -> " << iterations << (stopped ? " (stopped)" : "")
    << " in " << seconds << " s; loss " << first.loss << " -> " << last.loss << ", d+ "
    << first.mean_positive_distance << " -> " << last.mean_positive_distance << ", d- "
    << first.mean_negative_distance << " -> " << last.mean_negative_distance;
  return s.str();
}

std::vector<int> training_scenes(const Dataset& dataset, int split) {
  if (split == 0) {
    std::vector<int> all(dataset.scenes.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
    return all;
  }
  if (split < 1 || static_cast<std::size_t>(split) > dataset.splits.size()) {
    throw OptionsError("split " + std::to_string(split) + " does not exist (the dataset has " +
                       std::to_string(dataset.splits.size()) + ")");
  }
  return dataset.splits[static_cast<std::size_t>(split - 1)].train;
}

ModelFile make_training_model(const TrainingOptions& options,
                              const NetworkArchitecture& architecture) {
  std::string why;
  if (!options.IsValid(&why)) throw OptionsError("training options: " + why);
  if (architecture.resolution != options.projection.resolution) {
    throw OptionsError("the network's resolution (" + std::to_string(architecture.resolution) +
                       ") differs from the projection's (" +
                       std::to_string(options.projection.resolution) + ")");
  }
  ModelFile model{Network(architecture, options.seed), {}, {}, std::nullopt, options.projection};
  model.optimizer.emplace(options.optimizer, model.network.parameter_count());
  model.training.seed = options.seed;
  return model;
}

namespace {

// One triplet with roles (TrainingOptions::keep_roles): `chosen` holds the
// dataset's anchor, positive and negative scene. The anchor's base is drawn
// (0 or 1) and anchor and positive are shown with it; the negative is, with
// role_negative_probability, the anchor's scene with the other base, else
// `chosen[2]` at random orientation. Scenes without a base are swapped at
// random. Appends three scenes and their role classes.
void sample_with_roles(const Dataset& dataset, const TrainingOptions& options, const int chosen[3],
                       bool same_objects, Random& rng, std::vector<Scene>* out, std::vector<int>* labels) {
  AugmentationOptions no_swap = options.augmentation;
  no_swap.swap_probability = 0.0;
  const DatasetScene& anchor = dataset.scenes[static_cast<std::size_t>(chosen[0])];
  const int anchor_base = rng.uniform() < 0.5 ? 0 : 1;
  const bool mirrored_negative =
      !same_objects && anchor.base >= 0 && rng.uniform() < options.role_negative_probability;
  int anchor_first_object = -1;  // dataset object index in channel 0 of the anchor
  for (int k = 0; k < 3; ++k) {
    const int index = k == 2 && mirrored_negative ? chosen[0] : chosen[k];
    const DatasetScene& d = dataset.scenes[static_cast<std::size_t>(index)];
    Scene s = dataset.make_scene(static_cast<std::size_t>(index));
    int base = d.base;
    bool swapped = false;
    if (k == 2 && same_objects) {
      // The same object in the same channel as in the anchor.
      swapped = d.object_ids[0] != anchor_first_object;
      if (swapped && base >= 0) base = 1 - base;
    } else if (base >= 0) {
      const int wanted = k == 2 ? (mirrored_negative ? 1 - anchor_base : (rng.uniform() < 0.5 ? 0 : 1)) : anchor_base;
      swapped = base != wanted;
      base = wanted;
    } else {
      swapped = rng.uniform() < options.augmentation.swap_probability;
    }
    if (swapped) swap_objects(&s);
    if (k == 0) anchor_first_object = d.object_ids[swapped ? 1 : 0];
    const bool randomised = augment(&s, no_swap, k == 2 && !same_objects, rng);
    const int column = static_cast<int>(out->size());
    if (labels) labels->push_back(randomised ? -1 - column : role_class(d.label, base));
    out->push_back(std::move(s));
  }
}

// ------------------------------------------------ pose contrasts
// (TrainingOptions::pose_contrast_probability, docs/method.md §6)

// Whether a change shows on a dataset object (metric::change_is_visible),
// by (object index, change): the answer depends on the object's own points
// alone, and computing it is a large share of a step, so the training loop
// keeps it across steps.
using VisibilityCache = std::map<std::pair<int, int>, bool>;

bool change_shows(const Scene& scene, int placed, int object_id, PoseChange change, VisibilityCache* cache) {
  if (object_id < 0) return metric::change_is_visible(scene, placed, change);
  const std::pair<int, int> key{object_id, static_cast<int>(change)};
  const auto known = cache->find(key);
  if (known != cache->end()) return known->second;
  const bool shows = metric::change_is_visible(scene, placed, change);
  cache->emplace(key, shows);
  return shows;
}

// A changed scene's class in the batch-all loss: apart from every dataset
// class (role classes are 3 * label + 3 at most) and per (class, change).
constexpr int kPoseClassOffset = 1 << 20;

// A pose-contrast triplet of anchor chosen[0] and positive chosen[1] (one
// class): (A', P', P) or (A, P, P'), X' the scene with the change applied.
// For kTurned the unchanged scenes are squared first (relative yaw 0 or a
// half turn), so that the change is the same 45 degrees in all three.
// Returns false, drawing no scene, when the class allows no change for
// these two scenes.
bool sample_pose_contrast(const Dataset& dataset, const TrainingOptions& options, const LabelIndex& idx,
                          const int chosen[3], Random& rng, VisibilityCache* visibility, std::vector<Scene>* out,
                          std::vector<int>* labels) {
  const DatasetScene& anchor = dataset.scenes[static_cast<std::size_t>(chosen[0])];
  const std::size_t label = static_cast<std::size_t>(anchor.label);
  const unsigned bits = label < idx.pose_changes.size() ? idx.pose_changes[label] : 0u;
  unsigned allowed = bits & ((1u << metric::kNumPoseChanges) - 1);
  if (allowed == 0) return false;
  Scene scenes[2] = {dataset.make_scene(static_cast<std::size_t>(chosen[0])),
                     dataset.make_scene(static_cast<std::size_t>(chosen[1]))};
  int moved[2];
  for (int k = 0; k < 2; ++k) {
    moved[k] = metric::placed_object(dataset.scenes[static_cast<std::size_t>(chosen[k])].base, scenes[k]);
    if (!metric::can_turn(scenes[k], moved[k])) allowed &= ~(1u << static_cast<int>(PoseChange::kTurned));
    const DatasetScene& d = dataset.scenes[static_cast<std::size_t>(chosen[k])];
    const int object_id = d.object_ids[static_cast<std::size_t>(moved[k])];
    for (const PoseChange c : {PoseChange::kUpsideDown, PoseChange::kOnSide}) {
      if ((allowed & (1u << static_cast<int>(c))) && !change_shows(scenes[k], moved[k], object_id, c, visibility)) {
        allowed &= ~(1u << static_cast<int>(c));
      }
    }
  }
  std::vector<int> changes;
  for (int c = 0; c < metric::kNumPoseChanges; ++c)
    if (allowed & (1u << c)) changes.push_back(c);
  if (changes.empty()) return false;
  const auto change = static_cast<PoseChange>(changes[static_cast<std::size_t>(pick(rng, changes.size()))]);
  const bool beside = (bits & kBesideBit) != 0;
  const bool changed_anchor = rng.uniform() < 0.5;
  const int base_channel = rng.uniform() < 0.5 ? 0 : 1;
  AugmentationOptions no_swap = options.augmentation;
  no_swap.swap_probability = 0.0;
  for (int k = 0; k < 3; ++k) {
    const int which = k == 2 ? 1 : k;
    const DatasetScene& d = dataset.scenes[static_cast<std::size_t>(chosen[which])];
    Scene s = scenes[which];
    const int i = moved[which];
    const bool changed = k == 2 ? !changed_anchor : changed_anchor;
    if (change == PoseChange::kTurned) metric::square_yaw(&s, i, beside, rng);
    if (changed) metric::change_pose(&s, i, change, beside, rng);
    // Channels: with roles the base in one channel for all three, the placed
    // object of a relation without a base in channel 1.
    int base = d.base;
    bool swapped = false;
    if (options.keep_roles) {
      if (base >= 0) {
        swapped = base != base_channel;
        base = base_channel;
      } else {
        swapped = i != 1;
      }
    } else {
      swapped = rng.uniform() < options.augmentation.swap_probability;
    }
    if (swapped) swap_objects(&s);
    augment(&s, no_swap, false, rng);
    const int cls = options.keep_roles ? role_class(d.label, base) : d.label;
    if (labels) {
      labels->push_back(changed ? kPoseClassOffset + metric::kNumPoseChanges * cls + static_cast<int>(change) : cls);
    }
    out->push_back(std::move(s));
  }
  return true;
}

// sample_triplets with the training loop's visibility cache.
std::vector<Scene> sample_step(const Dataset& dataset, const std::vector<int>& scenes, const TrainingOptions& options,
                               std::uint64_t iteration, std::vector<int>* labels, VisibilityCache* visibility) {
  const LabelIndex idx = index_labels(dataset, scenes, options.lean_near_miss);
  Random rng = stream(options.seed, iteration, 1);
  std::vector<Scene> out;
  out.reserve(3 * static_cast<std::size_t>(options.batch_triplets));
  if (labels) labels->clear();
  for (int t = 0; t < options.batch_triplets; ++t) {
    // Anchor labels uniform over the classes (docs/method.md §6): a label with two
    // scenes for (s, s+), any other label for s-.
    const int la = idx.anchor_labels[static_cast<std::size_t>(pick(rng, idx.anchor_labels.size()))];
    int lb = la;
    while (lb == la) lb = idx.all_labels[static_cast<std::size_t>(pick(rng, idx.all_labels.size()))];
    const std::vector<int>& same = idx.by_label.at(la);
    const std::vector<int>& other = idx.by_label.at(lb);
    const int a = pick(rng, same.size());
    int p = pick(rng, same.size() - 1);
    if (p >= a) ++p;
    const int n = pick(rng, other.size());
    int chosen[3] = {same[static_cast<std::size_t>(a)], same[static_cast<std::size_t>(p)],
                     other[static_cast<std::size_t>(n)]};
    // A pose contrast (drawn only when asked for, as the same-object
    // negatives below).
    if (options.pose_contrast_probability > 0 && rng.uniform() < options.pose_contrast_probability &&
        sample_pose_contrast(dataset, options, idx, chosen, rng, visibility, &out, labels)) {
      continue;
    }
    // A same-object negative (drawn only when asked for, so that runs
    // without it keep their random streams).
    bool same_objects = false;
    if (options.same_objects_negative_probability > 0 && rng.uniform() < options.same_objects_negative_probability) {
      const DatasetScene& anchor = dataset.scenes[static_cast<std::size_t>(chosen[0])];
      std::vector<int> others, near;
      for (int j : idx.by_pair.at(object_pair(anchor))) {
        const int l = dataset.scenes[static_cast<std::size_t>(j)].label;
        if (l == la) continue;
        others.push_back(j);
        const std::size_t at = static_cast<std::size_t>(la);
        if (at < idx.near_miss.size() &&
            std::find(idx.near_miss[at].begin(), idx.near_miss[at].end(), l) != idx.near_miss[at].end())
          near.push_back(j);
      }
      const bool use_near = !near.empty() && rng.uniform() < options.near_miss_share;
      const std::vector<int>& from = use_near ? near : others;
      if (!from.empty()) {
        chosen[2] = from[static_cast<std::size_t>(pick(rng, from.size()))];
        same_objects = true;
      }
    }
    if (options.keep_roles) {
      sample_with_roles(dataset, options, chosen, same_objects, rng, &out, labels);
      continue;
    }
    AugmentationOptions no_swap = options.augmentation;
    no_swap.swap_probability = 0.0;
    for (int k = 0; k < 3; ++k) {
      Scene s = dataset.make_scene(static_cast<std::size_t>(chosen[k]));
      const bool contrast = k == 2 && same_objects;
      const bool randomised = augment(&s, contrast ? no_swap : options.augmentation, k == 2 && !same_objects, rng);
      // A same-object negative holds the anchor's objects in its channels.
      if (contrast && s.objects[0].name != out[out.size() - 2].objects[0].name) swap_objects(&s);
      // A randomised negative shows no class of the dataset: a label of its
      // own makes it a negative for every anchor and a positive for none.
      const int column = static_cast<int>(out.size());
      const int negative_label = same_objects ? dataset.scenes[static_cast<std::size_t>(chosen[2])].label : lb;
      if (labels) labels->push_back(k < 2 ? la : randomised ? -1 - column : negative_label);
      out.push_back(std::move(s));
    }
  }
  return out;
}

// ------------------------------------------------ single views
// (TrainingOptions::view_share)

// estimate_point_spacing per object name (names are unique in a dataset).
using SpacingCache = std::map<std::string, double>;

// Replaces each scene of `columns` [begin, end) of a step, with probability
// view_share, by a camera's view of it. The choice of every column of the
// step is drawn first from its own stream (so the choices do not depend on
// the range, and a share of 0 draws nothing: the step's scenes are those of
// a run without views), and each camera from (seed, step, column), so the
// views do not depend on the thread that renders them.
void view_columns(std::vector<Scene>* columns, std::ptrdiff_t begin, std::ptrdiff_t end,
                  const TrainingOptions& options, std::uint64_t iteration, SpacingCache* spacings,
                  std::vector<bool>* viewed) {
  const std::size_t n = columns->size();
  if (viewed) viewed->assign(n, false);
  if (!(options.view_share > 0)) return;
  Random choose = stream(options.seed, iteration, 3);
  std::vector<int> chosen;
  for (std::size_t c = 0; c < n; ++c) {
    const bool view = choose.uniform() < options.view_share;
    if (view && static_cast<std::ptrdiff_t>(c) >= begin && static_cast<std::ptrdiff_t>(c) < end) {
      chosen.push_back(static_cast<int>(c));
    }
  }
  const std::uint64_t camera_seed = stream(options.seed, iteration, 4).next();
  std::vector<double> spacing(chosen.size(), options.views.camera.point_spacing);
  if (options.views.camera.point_spacing <= 0) {
    for (std::size_t m = 0; m < chosen.size(); ++m) {
      const Scene& s = (*columns)[static_cast<std::size_t>(chosen[m])];
      for (const ObjectCloud& o : s.objects) {
        auto it = spacings->find(o.name);
        if (it == spacings->end()) it = spacings->emplace(o.name, estimate_point_spacing(o.points)).first;
        spacing[m] = std::max(spacing[m], it->second);
      }
    }
  }
  std::vector<char> done(chosen.size(), 0);
  std::exception_ptr failure;
  std::mutex mutex;
#pragma omp parallel for schedule(dynamic)
  for (std::size_t m = 0; m < chosen.size(); ++m) {
    try {
      Scene& s = (*columns)[static_cast<std::size_t>(chosen[m])];
      ViewOptions v = options.views;
      v.camera.point_spacing = spacing[m];
      SceneView view;
      if (render_scene_view(s, v, core::mix_seed(camera_seed, static_cast<std::uint64_t>(chosen[m])), &view) > 0) {
        s = apply_view(s, view);
        done[m] = 1;
      }
    } catch (...) {
      const std::lock_guard<std::mutex> lock(mutex);
      if (!failure) failure = std::current_exception();
    }
  }
  if (failure) std::rethrow_exception(failure);
  if (viewed) {
    for (std::size_t m = 0; m < chosen.size(); ++m) (*viewed)[static_cast<std::size_t>(chosen[m])] = done[m] != 0;
  }
}

// ------------------------------------------------ the data-parallel step

// This rank's share of every step: blocks [first_block, end_block) of B,
// columns [first_column, end_column) of C (TrainingOptions::gradient_blocks).
struct StepShare {
  std::ptrdiff_t columns = 0;  // C, the step's 3 * T scenes
  int blocks = 0;              // B
  int first_block = 0, end_block = 0;
  std::ptrdiff_t first_column = 0, end_column = 0;
  std::vector<int> gather_counts;  // embedding values of each rank's columns
  // Whether the ranks' block ranges are nodes of the tree over all blocks
  // (tree_sum), so that recursive doubling sums in the single-process order.
  bool fixed_order = false;

  std::ptrdiff_t begin(int b) const { return block_begin(b, blocks, columns); }
  std::ptrdiff_t local_columns() const { return end_column - first_column; }
};

StepShare share_of_rank(const TrainingOptions& options, int embedding_size, int ranks, int rank) {
  StepShare share;
  share.columns = 3 * static_cast<std::ptrdiff_t>(options.batch_triplets);
  share.blocks = static_cast<int>(std::min<std::ptrdiff_t>(options.gradient_blocks, share.columns));
  auto first_block_of = [&](int r) { return share.blocks * r / ranks; };
  share.first_block = first_block_of(rank);
  share.end_block = first_block_of(rank + 1);
  share.first_column = share.begin(share.first_block);
  share.end_column = share.begin(share.end_block);
  share.gather_counts.resize(static_cast<std::size_t>(ranks));
  for (int r = 0; r < ranks; ++r) {
    share.gather_counts[static_cast<std::size_t>(r)] =
        static_cast<int>(embedding_size * (share.begin(first_block_of(r + 1)) - share.begin(first_block_of(r))));
  }
  share.fixed_order = power_of_two(ranks) && share.blocks % ranks == 0;
  return share;
}

// Whether `mine` holds on any rank (every rank gets the same answer).
bool any_rank(Communicator& comm, bool mine) {
  const int ranks = comm.size();
  if (ranks == 1) return mine;
  const float flag = mine ? 1.f : 0.f;
  std::vector<float> all(static_cast<std::size_t>(ranks));
  comm.all_gather(&flag, std::vector<int>(static_cast<std::size_t>(ranks), 1), all.data());
  return std::any_of(all.begin(), all.end(), [](float f) { return f != 0; });
}

// The message of a step that failed: the checkpoint on disk still holds
// weights from before it, and the remedies that usually help.
std::string diverged(std::uint64_t step, const std::string& why) {
  return "training diverged at step " + std::to_string(step) + " (" + why +
         "); the last checkpoint is intact - lower the learning rate or use Adam";
}

// One training step of this rank, leaving the same weights on every rank:
// forward passes of its blocks, every column's embedding gathered so that
// the loss (also batch-all) and dL/de are the single-process ones on every
// rank, backward passes of its blocks, the gradient summed over all blocks
// and the optimiser's update. The buffers are kept from step to step.
class DataParallelStep {
 public:
  DataParallelStep(ModelFile* model, const TrainingOptions& options, Communicator& comm)
      : model_(*model),
        options_(options),
        comm_(comm),
        projector_(options.projection),
        share_(share_of_rank(options, model->network.architecture().embedding_size(), comm.size(), comm.rank())),
        batch_(model->network.architecture().input_size(), share_.local_columns()),
        tapes_(static_cast<std::size_t>(share_.end_block - share_.first_block)),
        gradients_(tapes_.size()) {}

  const StepShare& share() const { return share_; }

  // Step k on all ranks' scenes of the step and their labels. A step that
  // would make the weights non-finite is refused by the network and leaves
  // them as they were; it throws DataError (about `dataset_root`) naming
  // the step.
  TripletStats run(std::vector<Scene> triplets, const std::vector<int>& labels, std::uint64_t k,
                   const std::string& dataset_root) {
    const std::vector<Scene> mine(std::make_move_iterator(triplets.begin() + share_.first_column),
                                  std::make_move_iterator(triplets.begin() + share_.end_column));
    triplets.clear();
    if (!mine.empty()) projector_.project_batch(mine, batch_.data());
    const std::uint64_t dropout_seed = stream(options_.seed, k, 2).next();
    Network& network = model_.network;
    const Eigen::VectorXf before = network.parameters();
    TripletStats stats;
    try {
      const Eigen::MatrixXf embeddings = gathered_embeddings(dropout_seed);
      Eigen::MatrixXf dembeddings;
      stats = triplet_loss(options_.step.loss, embeddings, labels, &dembeddings);
      const Eigen::VectorXf gradient = summed_gradient(dembeddings);
      // The update of train_step (optimizer.hpp), the same on every rank.
      Eigen::VectorXf w = network.parameters();
      model_.optimizer->step(&w, gradient);
      network.set_parameters(w);
      network.update_distance_mean(0.5 * (stats.mean_positive_distance + stats.mean_negative_distance),
                                   options_.step.distance_mean_momentum);
    } catch (const Error& e) {
      throw DataError(dataset_root, diverged(k + 1, e.problem()));
    }
    if (!std::isfinite(stats.loss)) {
      network.set_parameters(before);
      throw DataError(dataset_root, diverged(k + 1, "non-finite loss"));
    }
    return stats;
  }

 private:
  // The forward passes of this rank's blocks (keeping their activations in
  // the tapes), then every column's embedding (E x C) from all ranks.
  Eigen::MatrixXf gathered_embeddings(std::uint64_t dropout_seed) {
    const Network& network = model_.network;
    Eigen::MatrixXf local(network.architecture().embedding_size(), share_.local_columns());
    for_blocks(share_.first_block, share_.end_block, [&](int b) {
      const std::ptrdiff_t c0 = share_.begin(b), n = share_.begin(b + 1) - c0;
      local.middleCols(c0 - share_.first_column, n) =
          network.forward_train(batch_.middleCols(c0 - share_.first_column, n), dropout_seed, c0,
                                &tapes_[static_cast<std::size_t>(b - share_.first_block)],
                                options_.step.precision);
    });
    Eigen::MatrixXf embeddings(network.architecture().embedding_size(), share_.columns);
    comm_.all_gather(local.data(), share_.gather_counts, embeddings.data());
    return embeddings;
  }

  // dL/dparameters over all blocks: the backward passes of this rank's
  // blocks summed as this rank's node of the tree, then the nodes above it
  // by recursive doubling (both partners add the same two sums), or all_sum
  // when the ranks' ranges are not nodes of the tree.
  Eigen::VectorXf summed_gradient(const Eigen::MatrixXf& dembeddings) {
    const Network& network = model_.network;
    const std::ptrdiff_t P = network.parameter_count();
    for_blocks(share_.first_block, share_.end_block, [&](int b) {
      const std::ptrdiff_t c0 = share_.begin(b), n = share_.begin(b + 1) - c0;
      Eigen::VectorXf& g = gradients_[static_cast<std::size_t>(b - share_.first_block)];
      g.setZero(P);
      network.parameter_gradient(tapes_[static_cast<std::size_t>(b - share_.first_block)],
                                 dembeddings.middleCols(c0, n), &g);
    });
    Eigen::VectorXf gradient;
    if (gradients_.empty()) {
      gradient.setZero(P);
    } else {
      tree_sum(&gradients_, 0, static_cast<int>(gradients_.size()));
      gradient = std::move(gradients_[0]);
    }
    if (share_.fixed_order) {
      received_.resize(P);
      const int rank = comm_.rank();
      for (int d = 1; d < comm_.size(); d <<= 1) {
        comm_.exchange(rank ^ d, gradient.data(), received_.data(), P);
        gradient += received_;
      }
    } else {
      comm_.all_sum(gradient.data(), P);
    }
    return gradient;
  }

  ModelFile& model_;
  const TrainingOptions& options_;
  Communicator& comm_;
  const Projector projector_;
  const StepShare share_;
  Eigen::MatrixXf batch_;  // this rank's projected scenes
  // Per block of this rank: the activations' memory and the gradient.
  std::vector<ForwardTape> tapes_;
  std::vector<Eigen::VectorXf> gradients_;
  Eigen::VectorXf received_;  // a partner's sum in recursive doubling
};

// ------------------------------------------------ the training loop

// Refuses a model that does not fit the options, and scenes that form no
// triplet, before any step.
void check_training_inputs(const Dataset& dataset, const std::vector<int>& scenes, const TrainingOptions& options,
                           const ModelFile* model) {
  std::string why;
  if (!options.IsValid(&why)) throw OptionsError("training options: " + why);
  SPATIALREL_CHECK(model != nullptr, "train() needs a model");
  if (model->network.architecture().resolution != options.projection.resolution) {
    throw OptionsError("the model takes " + std::to_string(model->network.architecture().resolution) +
                       " px views but the projection makes " +
                       std::to_string(options.projection.resolution));
  }
  // The weights were learnt on the model's projection: continuing with other
  // forward settings would train a different function.
  if (model->projection.depth_bias != options.projection.depth_bias ||
      model->projection.extent_quantum != options.projection.extent_quantum) {
    throw OptionsError("the model was trained with depth bias " +
                       std::to_string(model->projection.depth_bias) + " and extent quantum " +
                       std::to_string(model->projection.extent_quantum) +
                       ", the options project with " + std::to_string(options.projection.depth_bias) +
                       " and " + std::to_string(options.projection.extent_quantum));
  }
  if (model->projection.metric_span != options.projection.metric_span) {
    throw OptionsError("the model was trained with metric span " + std::to_string(model->projection.metric_span) +
                       " m (0: each scene at its own scale), the options project with " +
                       std::to_string(options.projection.metric_span) + " m");
  }
  index_labels(dataset, scenes, options.lean_near_miss);  // fails early when no triplet can be formed
}

// The progress after step k; `steps_run` steps took `seconds` in this call.
TrainingProgress progress_after(const TrainingOptions& options, const ModelFile& model, const TripletStats& stats,
                                std::uint64_t k, double seconds, std::size_t steps_run) {
  TrainingProgress p;
  p.iteration = k + 1;
  p.total = options.iterations;
  p.stats = stats;
  p.learning_rate = Optimizer::LearningRate(model.optimizer->options(), k);
  p.seconds = seconds;
  const double per_step = p.seconds / static_cast<double>(steps_run);
  p.seconds_left = per_step * static_cast<double>(options.iterations - (k + 1));
  return p;
}

// The means of the first and the last tenth of the steps run.
void summarise(const std::vector<TripletStats>& history, TrainingSummary* summary) {
  if (history.empty()) return;
  const std::size_t tenth = std::max<std::size_t>(1, history.size() / 10);
  summary->first = mean_of(history, 0, tenth);
  summary->last = mean_of(history, history.size() - tenth, history.size());
}

}  // namespace

std::vector<Scene> sample_triplets(const Dataset& dataset, const std::vector<int>& scenes,
                                   const TrainingOptions& options, std::uint64_t iteration,
                                   std::vector<int>* labels, std::vector<bool>* viewed) {
  VisibilityCache visibility;
  std::vector<Scene> out = sample_step(dataset, scenes, options, iteration, labels, &visibility);
  SpacingCache spacings;
  view_columns(&out, 0, static_cast<std::ptrdiff_t>(out.size()), options, iteration, &spacings, viewed);
  return out;
}

TrainingSummary train(const Dataset& dataset, const std::vector<int>& scenes,
                      const TrainingOptions& options, ModelFile* model,
                      const TrainingCallbacks& callbacks, Communicator* communicator) {
  check_training_inputs(dataset, scenes, options, model);
  if (!model->optimizer) model->optimizer.emplace(options.optimizer, model->network.parameter_count());
  SingleProcess single;
  Communicator& comm = communicator != nullptr ? *communicator : single;
  const int ranks = comm.size(), rank = comm.rank();
  SPATIALREL_CHECK(ranks >= 1 && rank >= 0 && rank < ranks, "communicator rank and size");
  DataParallelStep step(model, options, comm);
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };

  TrainingSummary summary;
  summary.first_iteration = model->training.iterations;
  summary.processes = ranks;
  summary.fixed_sum_order = step.share().fixed_order;
  std::vector<TripletStats> history;
  auto checkpoint = [&] {
    if (options.checkpoint_path.empty() || rank != 0) return;
    save_model(options.checkpoint_path, *model);
    summary.checkpoints.push_back(options.checkpoint_path);
  };
  VisibilityCache visibility;
  SpacingCache spacings;
  while (model->training.iterations < options.iterations) {
    if (any_rank(comm, callbacks.should_stop && callbacks.should_stop())) {
      summary.stopped = true;
      break;
    }
    const std::uint64_t k = model->training.iterations;
    std::vector<int> labels;
    std::vector<Scene> triplets = sample_step(dataset, scenes, options, k, &labels, &visibility);
    // Only this rank's columns are projected, so only they are viewed.
    view_columns(&triplets, step.share().first_column, step.share().end_column, options, k, &spacings, nullptr);
    const TripletStats stats = step.run(std::move(triplets), labels, k, dataset.root);
    history.push_back(stats);
    model->training.iterations = k + 1;
    if (callbacks.on_progress && rank == 0) {
      callbacks.on_progress(progress_after(options, *model, stats, k, elapsed(), history.size()));
    }
    if (options.checkpoint_every > 0 && (k + 1) % options.checkpoint_every == 0 &&
        model->training.iterations < options.iterations) {
      checkpoint();
    }
  }
  checkpoint();
  summary.iterations = model->training.iterations;
  summary.seconds = elapsed();
  summarise(history, &summary);
  return summary;
}

}  // namespace spatialrel
