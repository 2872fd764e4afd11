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

// A placement: the scene and the class it shows (relation, base object).
struct Placed {
  Scene scene;
  Relation relation = Relation::kNone;
  int base = -1;
};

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

  std::vector<RankingSummary> summaries(models.size());
  for (RankingSummary& summary : summaries) {
    summary.cases_per_class.assign(kNumRelations, 0);
    summary.correct_per_class.assign(kNumRelations, 0);
    summary.confusion.assign(kNumRelations, std::vector<int>(kNumRelations + 1, 0));
  }
  RankingProgress progress;
  progress.total = kNumRelations * options.references_per_class * options.pairs_per_reference;
  constexpr int kDraws = 2000;  // pair draws before a relation counts as impossible

  for (int c = 0; c < kNumRelations; ++c) {
    const auto relation = static_cast<Relation>(c);
    const bool has_base = relation_has_base(relation);
    for (int r = 0; r < options.references_per_class; ++r) {
      core::Random rng(core::mix_seed(options.seed, static_cast<std::uint64_t>(c * 100'003 + r)));
      // The reference: a pair that can show the relation, the base as
      // object 0 or 1 at random.
      Scene reference;
      int ref_objects[2] = {-1, -1};
      const bool base_second = rng.uniform() < 0.5;
      int draws = 0;
      for (; draws < kDraws; ++draws) {
        const int a = static_cast<int>(rng.index(static_cast<std::size_t>(reference_objects.num_objects())));
        const int b = static_cast<int>(rng.index(static_cast<std::size_t>(reference_objects.num_objects())));
        if (!reference_objects.can_arrange(relation, a, b)) continue;
        if (reference_objects.arrange(relation, a, b, rng.next(), &reference, base_second)) {
          ref_objects[base_second ? 1 : 0] = a;
          ref_objects[base_second ? 0 : 1] = b;
          break;
        }
      }
      if (draws == kDraws) {
        throw DataError("ranking benchmark", std::string("no reference objects can show '") +
                                                 relation_name(relation) + "'");
      }
      const int ref_base = has_base ? (base_second ? 1 : 0) : -1;
      int retries = 0;
      for (int t = 0; t < options.pairs_per_reference; ++t) {
        // A test pair (object 0, object 1) that can show the relation in the
        // reference's roles.
        int x = -1, y = -1;
        for (draws = 0; draws < kDraws; ++draws) {
          x = static_cast<int>(rng.index(static_cast<std::size_t>(test_objects.num_objects())));
          y = static_cast<int>(rng.index(static_cast<std::size_t>(test_objects.num_objects())));
          if (x == y) continue;
          if (!options.allow_shared_objects && &test_objects == &reference_objects &&
              (x == ref_objects[0] || x == ref_objects[1] || y == ref_objects[0] || y == ref_objects[1])) {
            continue;
          }
          const int base = ref_base == 1 ? y : x, other = ref_base == 1 ? x : y;
          if (test_objects.can_arrange(relation, base, other)) break;
        }
        if (draws == kDraws) {
          throw DataError("ranking benchmark", std::string("no test objects can show '") +
                                                   relation_name(relation) + "'");
        }
        // Every relation and role the pair can show, several placements
        // each: the draws' seeds in a fixed order, the placements (the
        // benchmark's main cost: rays against the meshes) on all threads.
        std::vector<Placed> tasks;
        std::vector<std::uint64_t> seeds;
        for (int c2 = 0; c2 < kNumRelations; ++c2) {
          const auto rel2 = static_cast<Relation>(c2);
          const bool base2 = relation_has_base(rel2);
          for (int role = 0; role < (base2 ? 2 : 1); ++role) {
            if (!test_objects.can_arrange(rel2, role == 1 ? y : x, role == 1 ? x : y)) continue;
            for (int k = 0; k < options.placements_per_class; ++k) {
              Placed p;
              p.relation = rel2;
              p.base = base2 ? role : -1;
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
        std::vector<Placed> placed;
        std::vector<std::size_t> first_of_class;  // the turn check's placements
        for (std::size_t i = 0; i < tasks.size(); ++i) {
          if (!ok[i]) continue;
          const bool first = first_of_class.empty() || placed[first_of_class.back()].relation != tasks[i].relation ||
                             placed[first_of_class.back()].base != tasks[i].base;
          if (first) first_of_class.push_back(placed.size());
          placed.push_back(std::move(tasks[i]));
        }
        const bool right_exists = std::any_of(placed.begin(), placed.end(), [&](const Placed& p) {
          return p.relation == relation && p.base == ref_base;
        });
        if (!right_exists) {
          // The pair could show the relation in principle but no draw did:
          // try another pair.
          if (++retries > kDraws) {
            throw DataError("ranking benchmark", std::string("no test pair could be placed in '") +
                                                     relation_name(relation) + "'");
          }
          --t;
          continue;
        }
        std::vector<Scene> scenes = {reference};
        for (const Placed& p : placed) scenes.push_back(p.scene);
        for (std::size_t i : first_of_class) {
          for (double deg : options.turn_degrees) scenes.push_back(turned(placed[i].scene, deg));
        }
        // The pose check's scenes: per change the reference and the first
        // right placement, both unchanged (squared for kTurned) and changed.
        std::vector<int> pose_changes;  // the changes checked, in order
        const std::size_t pose_first = scenes.size();
        if (options.pose_check) {
          const auto right = std::find_if(placed.begin(), placed.end(), [&](const Placed& p) {
            return p.relation == relation && p.base == ref_base;
          });
          const int moved_ref = metric::placed_object(ref_base, reference);
          const int moved_test = metric::placed_object(ref_base, right->scene);
          const bool beside = metric::stands_beside(relation);
          for (int k = 0; k < metric::kNumPoseChanges; ++k) {
            const auto change = static_cast<metric::PoseChange>(k);
            if (!(metric::pose_changes_of(relation) & (1u << k))) continue;
            if (change == metric::PoseChange::kTurned &&
                !(metric::can_turn(reference, moved_ref) && metric::can_turn(right->scene, moved_test))) {
              continue;
            }
            if (!metric::change_is_visible(reference, moved_ref, change) ||
                !metric::change_is_visible(right->scene, moved_test, change)) {
              continue;
            }
            // Its own stream, so that the cases are those of a run without it.
            const std::uint64_t pose_seed = core::mix_seed(core::mix_seed(options.seed, 0x706f7365ULL),
                                                           static_cast<std::uint64_t>(c * 100'003 + r));
            core::Random prng(core::mix_seed(pose_seed, static_cast<std::uint64_t>(t * metric::kNumPoseChanges + k)));
            Scene pair[2] = {reference, right->scene};
            const int moved[2] = {moved_ref, moved_test};
            for (int s = 0; s < 2; ++s) {
              if (change == metric::PoseChange::kTurned) metric::square_yaw(&pair[s], moved[s], beside, prng);
              scenes.push_back(pair[s]);
              metric::change_pose(&pair[s], moved[s], change, beside, prng);
              scenes.push_back(pair[s]);
            }
            pose_changes.push_back(k);
          }
        }
        bool first_correct = false;
        for (std::size_t mi = 0; mi < models.size(); ++mi) {
          RankingSummary& summary = summaries[mi];
          const Eigen::MatrixXf e = metric::embed_scenes(models[mi]->network, projectors[mi], scenes,
                                                         options.precision);
          const Eigen::Index n = static_cast<Eigen::Index>(placed.size());
          std::vector<std::pair<double, int>> order;
          for (Eigen::Index i = 0; i < n; ++i) order.emplace_back((e.col(1 + i) - e.col(0)).norm(), static_cast<int>(i));
          std::sort(order.begin(), order.end());
          RankingCase rc;
          rc.reference = pair_name(reference);
          rc.test = pair_name(placed.front().scene);
          rc.relation = relation;
          rc.base = ref_base;
          rc.placements = static_cast<int>(n);
          const Placed& top = placed[static_cast<std::size_t>(order.front().second)];
          rc.top_relation = top.relation;
          rc.top_base = top.base;
          rc.correct = top.relation == relation && top.base == ref_base;
          for (std::size_t k = 0; k < order.size(); ++k) {
            const Placed& p = placed[static_cast<std::size_t>(order[k].second)];
            if (p.relation == relation && p.base == ref_base) {
              rc.rank_of_right = static_cast<int>(k);
              break;
            }
          }
          ++summary.cases_per_class[static_cast<std::size_t>(c)];
          if (rc.correct) ++summary.correct_per_class[static_cast<std::size_t>(c)];
          if (!rc.correct && top.relation == relation) ++summary.roles_swapped;
          ++summary.confusion[static_cast<std::size_t>(c)][static_cast<std::size_t>(top.relation)];
          summary.cases.push_back(rc);
          // The turn check.
          Eigen::Index col = 1 + n;
          for (std::size_t i : first_of_class) {
            const Placed& p = placed[i];
            const Eigen::VectorXf own = e.col(1 + static_cast<Eigen::Index>(i));
            for (std::size_t d = 0; d < options.turn_degrees.size(); ++d, ++col) {
              const Eigen::VectorXf turn = e.col(col);
              double nearest_other = std::numeric_limits<double>::infinity();
              for (Eigen::Index j = 0; j < n; ++j) {
                const Placed& q = placed[static_cast<std::size_t>(j)];
                if (q.relation == p.relation && q.base == p.base) continue;
                nearest_other = std::min({nearest_other, static_cast<double>((e.col(1 + j) - own).norm()),
                                          static_cast<double>((e.col(1 + j) - turn).norm())});
              }
              ++summary.turn_checks;
              if ((turn - own).norm() < nearest_other) ++summary.turn_holds;
            }
          }
          // The pose check: columns (reference, reference', test, test').
          for (std::size_t k = 0; k < pose_changes.size(); ++k) {
            const Eigen::Index at = static_cast<Eigen::Index>(pose_first + 4 * k);
            auto d = [&](Eigen::Index a, Eigen::Index b) { return (e.col(at + a) - e.col(at + b)).norm(); };
            const bool holds = d(1, 3) < d(1, 2) && d(0, 2) < d(0, 3);
            const std::size_t slot = static_cast<std::size_t>(pose_changes[k]);
            ++summary.pose_checks[slot];
            if (holds) ++summary.pose_holds[slot];
          }
          if (mi == 0) first_correct = rc.correct;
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
