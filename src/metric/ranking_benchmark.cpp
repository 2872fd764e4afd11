// run_ranking_benchmark: the generator's placements of a test pair ranked
// by the metric against a reference (ranking_benchmark.hpp).
#include "spatialrel/ranking_benchmark.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>

#include "core/random.hpp"
#include "metric/embed_scenes.hpp"
#include "metric/pose_changes.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/projection.hpp"

namespace spatialrel {

bool RankingBenchmarkOptions::IsValid(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (references_per_class < 1 || references_per_class > 10'000) return fail("references_per_class must be in [1, 10000]");
  if (pairs_per_reference < 1 || pairs_per_reference > 1000) return fail("pairs_per_reference must be in [1, 1000]");
  if (placements_per_class < 1 || placements_per_class > 100) return fail("placements_per_class must be in [1, 100]");
  if (placement_attempts < 1 || placement_attempts > 100'000) return fail("placement_attempts must be in [1, 100000]");
  for (double t : turn_degrees) {
    if (!std::isfinite(t)) return fail("turn_degrees must be finite");
  }
  return true;
}

int RankingSummary::total_cases() const {
  int n = 0;
  for (int c : cases_per_class) n += c;
  return n;
}

int RankingSummary::total_correct() const {
  int n = 0;
  for (int c : correct_per_class) n += c;
  return n;
}

double RankingSummary::top1() const {
  const int n = total_cases();
  return n > 0 ? static_cast<double>(total_correct()) / n : 0.0;
}

namespace {

// The scene turned by `degrees` about the vertical through the centre of its
// bounding box.
Scene turned(const Scene& scene, double degrees) {
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max()), hi = -lo;
  for (int i = 0; i < 2; ++i) {
    const Eigen::Matrix3Xf w = scene.world_points(i);
    lo = lo.cwiseMin(w.rowwise().minCoeff());
    hi = hi.cwiseMax(w.rowwise().maxCoeff());
  }
  Eigen::Vector3d centre = ((lo + hi) / 2).cast<double>();
  centre.z() = 0;
  const Eigen::Isometry3d turn = Eigen::Translation3d(centre) *
                                 Eigen::AngleAxisd(degrees * M_PI / 180.0, Eigen::Vector3d::UnitZ()) *
                                 Eigen::Translation3d(-centre);
  Scene out = scene;
  for (Pose& p : out.poses) p = Pose::FromIsometry(turn * p.isometry());
  return out;
}

std::string pair_name(const Scene& s) { return s.objects[0].name + " " + s.objects[1].name; }

constexpr int kDraws = 2000;  // pair draws before a relation counts as impossible

// A placement: the scene and the class it shows (relation, base object).
struct Placed {
  Scene scene;
  Relation relation = Relation::kNone;
  int base = -1;
  bool shows(Relation r, int b) const { return relation == r && base == b; }
};

// A reference scene of the relation: its dataset objects in channels 0 and
// 1, and the channel of its base (-1 for a relation without one).
struct Reference {
  Scene scene;
  int objects[2] = {-1, -1};
  int base = -1;
};

// One case of the benchmark: a test pair's placements ranked against the
// reference, and the scenes whose embeddings the checks compare.
struct RankingTask {
  Relation relation = Relation::kNone;
  const Reference* reference = nullptr;
  std::vector<Placed> placed;
  std::vector<std::size_t> first_of_class;  // the turn check's placements
  // [reference, placed..., each first_of_class turned by each turn_degrees,
  //  per pose change (reference, reference', test, test')].
  std::vector<Scene> scenes;
  std::size_t pose_first = 0;     // the pose check's first column
  std::vector<int> pose_changes;  // the changes checked, in order
};

// The reference: a pair that can show the relation, the base as object 0 or
// 1 at random.
Reference draw_reference(Relation relation, const ObjectArranger& objects, core::Random& rng) {
  Reference ref;
  const bool base_second = rng.uniform() < 0.5;
  for (int draws = 0; draws < kDraws; ++draws) {
    const int a = static_cast<int>(rng.index(static_cast<std::size_t>(objects.num_objects())));
    const int b = static_cast<int>(rng.index(static_cast<std::size_t>(objects.num_objects())));
    if (!objects.can_arrange(relation, a, b)) continue;
    if (objects.arrange(relation, a, b, rng.next(), &ref.scene, base_second)) {
      ref.objects[base_second ? 1 : 0] = a;
      ref.objects[base_second ? 0 : 1] = b;
      ref.base = relation_has_base(relation) ? (base_second ? 1 : 0) : -1;
      return ref;
    }
  }
  throw DataError("ranking benchmark",
                  std::string("no reference objects can show '") + relation_name(relation) + "'");
}

// A test pair (object 0, object 1) that can show the relation in the
// reference's roles; with the reference's arranger and without
// allow_shared_objects, none of the reference's objects.
std::pair<int, int> draw_test_pair(Relation relation, const Reference& ref, const ObjectArranger& reference_objects,
                                   const ObjectArranger& test_objects, const RankingBenchmarkOptions& options,
                                   core::Random& rng) {
  for (int draws = 0; draws < kDraws; ++draws) {
    const int x = static_cast<int>(rng.index(static_cast<std::size_t>(test_objects.num_objects())));
    const int y = static_cast<int>(rng.index(static_cast<std::size_t>(test_objects.num_objects())));
    if (x == y) continue;
    if (!options.allow_shared_objects && &test_objects == &reference_objects &&
        (x == ref.objects[0] || x == ref.objects[1] || y == ref.objects[0] || y == ref.objects[1])) {
      continue;
    }
    const int base = ref.base == 1 ? y : x, other = ref.base == 1 ? x : y;
    if (test_objects.can_arrange(relation, base, other)) return {x, y};
  }
  throw DataError("ranking benchmark",
                  std::string("no test objects can show '") + relation_name(relation) + "'");
}

// Every relation and role the pair (x, y) can show, several placements each:
// the draws' seeds in a fixed order, the placements (the benchmark's main
// cost: rays against the meshes) on all threads. Fills the task's placed and
// first_of_class with the placements that succeeded, in draw order.
void place_pair(int x, int y, const ObjectArranger& test_objects, const RankingBenchmarkOptions& options,
                core::Random& rng, RankingTask* task) {
  std::vector<Placed> tasks;
  std::vector<std::uint64_t> seeds;
  for (int c = 0; c < kNumRelations; ++c) {
    const auto relation = static_cast<Relation>(c);
    const bool has_base = relation_has_base(relation);
    for (int role = 0; role < (has_base ? 2 : 1); ++role) {
      if (!test_objects.can_arrange(relation, role == 1 ? y : x, role == 1 ? x : y)) continue;
      for (int k = 0; k < options.placements_per_class; ++k) {
        Placed p;
        p.relation = relation;
        p.base = has_base ? role : -1;
        tasks.push_back(std::move(p));
        seeds.push_back(rng.next());
      }
    }
  }
  std::vector<char> ok(tasks.size(), 0);
#pragma omp parallel for schedule(dynamic, 1)
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    Placed& p = tasks[i];
    const bool second = p.base == 1;
    ok[i] = test_objects.arrange(p.relation, second ? y : x, second ? x : y, seeds[i], &p.scene, second,
                                 options.placement_attempts)
                ? 1
                : 0;
  }
  std::vector<Placed>& placed = task->placed;
  std::vector<std::size_t>& first_of_class = task->first_of_class;
  placed.clear();
  first_of_class.clear();
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    if (!ok[i]) continue;
    const bool first = first_of_class.empty() || !placed[first_of_class.back()].shows(tasks[i].relation, tasks[i].base);
    if (first) first_of_class.push_back(placed.size());
    placed.push_back(std::move(tasks[i]));
  }
}

// A test pair drawn and placed until one of its placements shows the
// reference's class: a pair that could show it in principle may fail every
// draw. `retries` counts such pairs across the reference's test pairs.
RankingTask draw_placed_pair(Relation relation, const Reference& ref, const ObjectArranger& reference_objects,
                             const ObjectArranger& test_objects, const RankingBenchmarkOptions& options,
                             core::Random& rng, int* retries) {
  RankingTask task;
  task.relation = relation;
  task.reference = &ref;
  for (;;) {
    const auto [x, y] = draw_test_pair(relation, ref, reference_objects, test_objects, options, rng);
    place_pair(x, y, test_objects, options, rng, &task);
    const bool right_exists = std::any_of(task.placed.begin(), task.placed.end(),
                                          [&](const Placed& p) { return p.shows(relation, ref.base); });
    if (right_exists) return task;
    if (++*retries > kDraws) {
      throw DataError("ranking benchmark",
                      std::string("no test pair could be placed in '") + relation_name(relation) + "'");
    }
  }
}

// The pose check's scenes: per change the reference and the first right
// placement, both unchanged (squared for kTurned) and changed. `case_key`
// and `pair_index` name the case, whose changes draw from a stream of their
// own so that the other cases are those of a run without the check.
void add_pose_scenes(const RankingBenchmarkOptions& options, std::uint64_t case_key, int pair_index,
                     RankingTask* task) {
  const Relation relation = task->relation;
  const Reference& ref = *task->reference;
  const auto right = std::find_if(task->placed.begin(), task->placed.end(),
                                  [&](const Placed& p) { return p.shows(relation, ref.base); });
  const int moved_ref = metric::placed_object(ref.base, ref.scene);
  const int moved_test = metric::placed_object(ref.base, right->scene);
  const bool beside = metric::stands_beside(relation);
  for (int k = 0; k < metric::kNumPoseChanges; ++k) {
    const auto change = static_cast<metric::PoseChange>(k);
    if (!(metric::pose_changes_of(relation) & (1u << k))) continue;
    if (change == metric::PoseChange::kTurned &&
        !(metric::can_turn(ref.scene, moved_ref) && metric::can_turn(right->scene, moved_test))) {
      continue;
    }
    if (!metric::change_is_visible(ref.scene, moved_ref, change) ||
        !metric::change_is_visible(right->scene, moved_test, change)) {
      continue;
    }
    const std::uint64_t pose_seed = core::mix_seed(core::mix_seed(options.seed, 0x706f7365ULL), case_key);
    core::Random prng(
        core::mix_seed(pose_seed, static_cast<std::uint64_t>(pair_index * metric::kNumPoseChanges + k)));
    Scene pair[2] = {ref.scene, right->scene};
    const int moved[2] = {moved_ref, moved_test};
    for (int s = 0; s < 2; ++s) {
      if (change == metric::PoseChange::kTurned) metric::square_yaw(&pair[s], moved[s], beside, prng);
      task->scenes.push_back(pair[s]);
      metric::change_pose(&pair[s], moved[s], change, beside, prng);
      task->scenes.push_back(pair[s]);
    }
    task->pose_changes.push_back(k);
  }
}

// The scenes to embed, in the column order of RankingTask::scenes.
void add_scenes(const RankingBenchmarkOptions& options, std::uint64_t case_key, int pair_index, RankingTask* task) {
  task->scenes = {task->reference->scene};
  for (const Placed& p : task->placed) task->scenes.push_back(p.scene);
  for (std::size_t i : task->first_of_class) {
    for (double deg : options.turn_degrees) task->scenes.push_back(turned(task->placed[i].scene, deg));
  }
  task->pose_first = task->scenes.size();
  if (options.pose_check) add_pose_scenes(options, case_key, pair_index, task);
}

// The placements ranked by their embedding's distance to the reference's
// (column 0 of `e`), the top one and the right one's rank recorded.
RankingCase rank_placements(const RankingTask& task, const Eigen::MatrixXf& e) {
  const Eigen::Index n = static_cast<Eigen::Index>(task.placed.size());
  std::vector<std::pair<double, int>> order;
  for (Eigen::Index i = 0; i < n; ++i) order.emplace_back((e.col(1 + i) - e.col(0)).norm(), static_cast<int>(i));
  std::sort(order.begin(), order.end());
  const int ref_base = task.reference->base;
  RankingCase rc;
  rc.reference = pair_name(task.reference->scene);
  rc.test = pair_name(task.placed.front().scene);
  rc.relation = task.relation;
  rc.base = ref_base;
  rc.placements = static_cast<int>(n);
  const Placed& top = task.placed[static_cast<std::size_t>(order.front().second)];
  rc.top_relation = top.relation;
  rc.top_base = top.base;
  rc.correct = top.shows(task.relation, ref_base);
  for (std::size_t k = 0; k < order.size(); ++k) {
    if (task.placed[static_cast<std::size_t>(order[k].second)].shows(task.relation, ref_base)) {
      rc.rank_of_right = static_cast<int>(k);
      break;
    }
  }
  return rc;
}

// The turn check: a placement turned about the vertical stays nearer to
// itself than to every placement of another class.
void count_turn_checks(const RankingTask& task, const RankingBenchmarkOptions& options, const Eigen::MatrixXf& e,
                       RankingSummary* summary) {
  const Eigen::Index n = static_cast<Eigen::Index>(task.placed.size());
  Eigen::Index col = 1 + n;
  for (std::size_t i : task.first_of_class) {
    const Placed& p = task.placed[i];
    const Eigen::VectorXf own = e.col(1 + static_cast<Eigen::Index>(i));
    for (std::size_t d = 0; d < options.turn_degrees.size(); ++d, ++col) {
      const Eigen::VectorXf turn = e.col(col);
      double nearest_other = std::numeric_limits<double>::infinity();
      for (Eigen::Index j = 0; j < n; ++j) {
        if (task.placed[static_cast<std::size_t>(j)].shows(p.relation, p.base)) continue;
        nearest_other = std::min({nearest_other, static_cast<double>((e.col(1 + j) - own).norm()),
                                  static_cast<double>((e.col(1 + j) - turn).norm())});
      }
      ++summary->turn_checks;
      if ((turn - own).norm() < nearest_other) ++summary->turn_holds;
    }
  }
}

// The pose check on columns (reference, reference', test, test'): each
// changed scene nearer to the other changed one, each unchanged scene
// nearer to the other unchanged one.
void count_pose_checks(const RankingTask& task, const Eigen::MatrixXf& e, RankingSummary* summary) {
  for (std::size_t k = 0; k < task.pose_changes.size(); ++k) {
    const Eigen::Index at = static_cast<Eigen::Index>(task.pose_first + 4 * k);
    auto d = [&](Eigen::Index a, Eigen::Index b) { return (e.col(at + a) - e.col(at + b)).norm(); };
    const bool holds = d(1, 3) < d(1, 2) && d(0, 2) < d(0, 3);
    const std::size_t slot = static_cast<std::size_t>(task.pose_changes[k]);
    ++summary->pose_checks[slot];
    if (holds) ++summary->pose_holds[slot];
  }
}

// One model's verdict on a task, added to its summary; returns whether the
// top placement shows the reference's class.
bool score_task(const RankingTask& task, const ModelFile& model, const Projector& projector,
                const RankingBenchmarkOptions& options, RankingSummary* summary) {
  const Eigen::MatrixXf e = metric::embed_scenes(model.network, projector, task.scenes, options.precision);
  const RankingCase rc = rank_placements(task, e);
  const std::size_t c = static_cast<std::size_t>(task.relation);
  ++summary->cases_per_class[c];
  if (rc.correct) ++summary->correct_per_class[c];
  if (!rc.correct && rc.top_relation == task.relation) ++summary->roles_swapped;
  ++summary->confusion[c][static_cast<std::size_t>(rc.top_relation)];
  summary->cases.push_back(rc);
  count_turn_checks(task, options, e, summary);
  count_pose_checks(task, e, summary);
  return rc.correct;
}

std::vector<RankingSummary> empty_summaries(std::size_t n) {
  std::vector<RankingSummary> summaries(n);
  for (RankingSummary& summary : summaries) {
    summary.cases_per_class.assign(kNumRelations, 0);
    summary.correct_per_class.assign(kNumRelations, 0);
    summary.confusion.assign(kNumRelations, std::vector<int>(kNumRelations + 1, 0));
  }
  return summaries;
}

}  // namespace

std::vector<RankingSummary> run_ranking_benchmark(const std::vector<const ModelFile*>& models,
                                                  const ObjectArranger& reference_objects,
                                                  const ObjectArranger& test_objects,
                                                  const RankingBenchmarkOptions& options,
                                                  const std::function<void(const RankingProgress&)>& on_progress) {
  std::string why;
  if (!options.IsValid(&why)) throw OptionsError(why);
  if (models.empty()) throw OptionsError("the ranking benchmark needs a model");
  for (const ModelFile* m : models) SPATIALREL_CHECK(m != nullptr, "a null model");
  const auto start = std::chrono::steady_clock::now();
  // One projector per model, with the model's own projection settings.
  std::vector<Projector> projectors;
  projectors.reserve(models.size());
  for (const ModelFile* m : models) projectors.emplace_back(m->projection);

  std::vector<RankingSummary> summaries = empty_summaries(models.size());
  RankingProgress progress;
  progress.total = kNumRelations * options.references_per_class * options.pairs_per_reference;
  for (int c = 0; c < kNumRelations; ++c) {
    const auto relation = static_cast<Relation>(c);
    for (int r = 0; r < options.references_per_class; ++r) {
      const auto case_key = static_cast<std::uint64_t>(c * 100'003 + r);
      core::Random rng(core::mix_seed(options.seed, case_key));
      const Reference reference = draw_reference(relation, reference_objects, rng);
      int retries = 0;
      for (int t = 0; t < options.pairs_per_reference; ++t) {
        RankingTask task =
            draw_placed_pair(relation, reference, reference_objects, test_objects, options, rng, &retries);
        add_scenes(options, case_key, t, &task);
        bool first_correct = false;
        for (std::size_t mi = 0; mi < models.size(); ++mi) {
          const bool correct = score_task(task, *models[mi], projectors[mi], options, &summaries[mi]);
          if (mi == 0) first_correct = correct;
        }
        ++progress.done;
        if (first_correct) ++progress.correct;
        if (on_progress) on_progress(progress);
      }
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  for (RankingSummary& summary : summaries) summary.seconds = seconds;
  return summaries;
}

RankingSummary run_ranking_benchmark(const ModelFile& model, const ObjectArranger& reference_objects,
                                     const ObjectArranger& test_objects, const RankingBenchmarkOptions& options,
                                     const std::function<void(const RankingProgress&)>& on_progress) {
  return run_ranking_benchmark(std::vector<const ModelFile*>{&model}, reference_objects, test_objects, options,
                               on_progress)
      .front();
}

}  // namespace spatialrel
