#include "spatialrel/imitation.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>

#include <Eigen/Geometry>

#include "imitation/candidates.hpp"
#include "imitation/contact.hpp"
#include "imitation/feasibility_cost.hpp"
#include "imitation/gauge.hpp"
#include "imitation/metric_cost.hpp"
#include "imitation/ranking.hpp"
#include "imitation/refinement.hpp"
#include "imitation/selection.hpp"
#include "imitation/settling.hpp"
#include "imitation/supports.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/relation.hpp"

namespace spatialrel {

namespace {

using imitation::Clock;
using imitation::MetricCost;

// Sets the calling thread's OpenMP team size for the duration of a call
// (an ICV of the calling thread only, restored on return).
class ThreadScope {
 public:
  explicit ThreadScope(int threads) : previous_(omp_get_max_threads()), active_(threads > 0) {
    if (active_) omp_set_num_threads(threads);
  }
  ~ThreadScope() {
    if (active_) omp_set_num_threads(previous_);
  }
  ThreadScope(const ThreadScope&) = delete;
  ThreadScope& operator=(const ThreadScope&) = delete;

 private:
  int previous_;
  bool active_;
};

const char* termination_name(ImitationSummary::Termination t) {
  switch (t) {
    case ImitationSummary::Termination::kConverged: return "converged";
    case ImitationSummary::Termination::kMaxIterations: return "iteration limit";
    case ImitationSummary::Termination::kTimeLimit: return "time limit";
    case ImitationSummary::Termination::kUserStop: return "stopped by the callback";
  }
  return "?";
}

Projector imitation_projector(const ModelFile& model, const ImitationOptions& options) {
  ProjectionOptions p = model.projection;
  if (p.resolution != model.network.architecture().resolution) {
    throw DataError("the model's projection is " + std::to_string(p.resolution) +
                    " px but its network takes " +
                    std::to_string(model.network.architecture().resolution) + " px");
  }
  p.gradient_kernel = options.gradient_kernel;
  p.gradient_kernel_size = options.gradient_kernel_size;
  p.image_axis_gain = options.image_axis_gain;
  p.differentiate_normalization = options.differentiate_normalization;
  return Projector(p);
}

// The reference's embedding turned about the vertical through its centre
// by 360 k / reference_turns degrees, k = 0 .. reference_turns - 1, one per
// column (docs/method.md §10).
Eigen::MatrixXf reference_embeddings(const ModelFile& model, const Projector& projector, const Scene& reference,
                                     const ImitationOptions& options) {
  const int turns = options.reference_turns;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (int i = 0; i < 2; ++i) {
    const Eigen::Matrix3Xf p = reference.world_points(i);
    centre += ((p.rowwise().minCoeff() + p.rowwise().maxCoeff()) / 4).cast<double>();
  }
  std::vector<Scene> turned(static_cast<std::size_t>(turns), reference);
  for (int k = 0; k < turns; ++k) {
    const Eigen::Isometry3d about = Eigen::Translation3d(centre) *
                                    Eigen::AngleAxisd(2 * M_PI * k / turns, Eigen::Vector3d::UnitZ()) *
                                    Eigen::Translation3d(-centre);
    for (Pose& pose : turned[static_cast<std::size_t>(k)].poses) pose = Pose::FromIsometry(about * pose.isometry());
  }
  Eigen::MatrixXf images(static_cast<Eigen::Index>(projector.image_size()), turns);
  projector.project_batch(turned, images.data());
  return model.network.embed(images, options.precision);
}

// One possible result: a ranked candidate or a refined start.
struct PoolEntry {
  std::string name;
  std::string family;  // Placement::family
  std::array<Pose, 2> poses;
  double distance = 0, score = 0;
  int start = -1;  // the refined start it came from, or -1
  std::vector<double> distances;
  std::vector<std::array<Pose, 2>> trajectory;
};

// Notes on roles the test objects cannot take (ImitationSummary::notes).
std::vector<std::string> role_notes(const RelationSummary& wanted, const RelationSummary& got, const Scene& test) {
  std::vector<std::string> notes;
  if (!relation_has_base(wanted.relation) || wanted.base < 0) return notes;
  const int other = 1 - wanted.base;
  const std::string obstacle = role_obstacle(test, wanted.relation, wanted.base);
  if (!obstacle.empty()) notes.push_back(obstacle + ", in the reference's roles");
  if (got.relation == wanted.relation && got.base == other) {
    notes.push_back(std::string("the result shows '") + relation_name(wanted.relation) + "' with object " +
                    std::to_string(other) + " as the base: the roles are swapped");
  }
  return notes;
}

}  // namespace

bool ImitationOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (max_iterations < 0) return fail("max_iterations must be >= 0");
  if (!(max_seconds >= 0) || !std::isfinite(max_seconds)) return fail("max_seconds must be >= 0");
  if (starts < 1) return fail("starts must be >= 1");
  if (!(adam_translation_rate >= 0) || !(adam_rotation_rate >= 0) ||
      !std::isfinite(adam_translation_rate) || !std::isfinite(adam_rotation_rate))
    return fail("Adam rates must be finite and >= 0");
  if (!(image_axis_gain > 0) || !std::isfinite(image_axis_gain))
    return fail("image_axis_gain must be > 0");
  if (threads < 0) return fail("threads must be >= 0");
  if (reference_turns < 1 || reference_turns > 36) return fail("reference_turns must be in [1, 36]");
  {
    const Candidates& c = candidates;
    if (c.yaw_steps < 1 || c.yaw_steps > 360) return fail("candidates.yaw_steps must be in [1, 360]");
    if (c.footprint_grid < 1 || c.footprint_grid > 15) return fail("candidates.footprint_grid must be in [1, 15]");
    if (c.directions < 1 || c.directions > 360) return fail("candidates.directions must be in [1, 360]");
    for (double d : c.distances)
      if (!(d >= 0 && d <= 1)) return fail("candidates.distances must be in [0, 1] m");
    for (double t : c.lean_deg)
      if (!(t > 0 && t < 90)) return fail("candidates.lean_deg must be in (0, 90) degrees");
    for (double t : c.first_lean_deg)
      if (!(t > 0 && t < 90)) return fail("candidates.first_lean_deg must be in (0, 90) degrees");
    if (c.random < 0 || c.random > 10000) return fail("candidates.random must be in [0, 10000]");
    if (c.local_best < 0 || c.local_best > 100) return fail("candidates.local_best must be in [0, 100]");
  }
  {
    const Feasibility& f = feasibility;
    auto weight = [](double w) { return w >= 0 && std::isfinite(w); };
    if (!weight(f.penetration_weight) || !weight(f.support_weight) || !weight(f.upright_weight))
      return fail("feasibility weights must be finite and >= 0");
    if (!(f.length_scale > 0) || !std::isfinite(f.length_scale)) return fail("feasibility length_scale must be > 0");
    if (f.candidates < 1) return fail("feasibility candidates must be >= 1");
    if (f.per_family < 0) return fail("feasibility per_family must be >= 0");
    std::string inner;
    if (!f.check.IsValid(&inner)) return fail("feasibility check: " + inner);
  }
  bool any = false;
  for (const ObjectFreedom& f : objects)
    any = any || f.translate || f.rotation != ObjectFreedom::Rotation::kFixed;
  if (!any) return fail("no object may move: nothing to optimise");
  ProjectionOptions p;
  p.gradient_kernel = gradient_kernel;
  p.gradient_kernel_size = gradient_kernel_size;
  std::string inner;
  if (!p.IsValid(&inner)) return fail(inner);
  return true;
}

Pose motion_between(const Pose& from, const Pose& to) {
  const Eigen::Quaterniond r = to.quaternion() * from.quaternion().conjugate();
  return Pose::FromQuaternion(r, to.translation - r.toRotationMatrix() * from.translation);
}

double metric_distance(const ModelFile& model, const Scene& reference, const Scene& scene, Precision precision,
                       int reference_turns) {
  ImitationOptions o;
  o.precision = precision;
  o.reference_turns = reference_turns;
  std::string why;
  if (!o.IsValid(&why)) throw OptionsError("metric_distance: " + why);
  const Projector projector = imitation_projector(model, o);
  const Eigen::MatrixXf references = reference_embeddings(model, projector, reference, o);
  const Eigen::VectorXf b = model.network.embed(projector.project(scene), nullptr, precision);
  double sum = 0;
  for (Eigen::Index k = 0; k < references.cols(); ++k) sum += (references.col(k) - b).cast<double>().norm();
  return sum / static_cast<double>(references.cols()) / model.network.distance_mean();
}

ImitationSummary imitate(const ModelFile& model, const Scene& reference, const Scene& test,
                         const ImitationOptions& options) {
  const Clock::time_point began = Clock::now();
  std::string why;
  if (!options.IsValid(&why)) throw OptionsError("imitation options: " + why);
  reference.validate("reference scene");
  test.validate("test scene");
  check_tabletop_extent(reference, "reference scene");
  check_tabletop_extent(test, "test scene");
  const ThreadScope threads(options.threads);
  const Projector projector = imitation_projector(model, options);

  MetricCost cost(model.network, projector, reference_embeddings(model, projector, reference, options), test,
                  options.precision);
  const int H = projector.resolution();
  const double span = test.extent();
  const double unit = span / (H - 2);  // one pixel of the test scene at the start
  const double table_z = imitation::lowest_point(test);
  // The contact stage's grid: 2.5 mm in a 30 cm scene (finer than a pixel:
  // on a sloping wall an object rests up to a cell's rise too high), scaled
  // with the scene.
  const double cell = 0.0025 * span / 0.3;
  const int pinned = !options.objects[0].translate ? 0 : !options.objects[1].translate ? 1 : -1;

  ImitationSummary summary;
  summary.initial_poses = test.poses;
  summary.oracle_assisted = options.feasibility.enabled && options.feasibility.relation_check;
  std::unique_ptr<imitation::FeasibilityCost> feasibility;
  if (options.feasibility.enabled) {
    feasibility = std::make_unique<imitation::FeasibilityCost>(
        test, table_z, options.feasibility.length_scale * span / 0.3, options);
  }
  auto penalty = [&](const std::array<Pose, 2>& poses) {
    return feasibility ? feasibility->evaluate(poses, nullptr).total : 0.0;
  };

  // ---- 1, 2: candidates, ranked by the metric; a second round around the best
  Clock::time_point stage_began = Clock::now();
  // The reference's supports (supports.hpp): what the candidates keep.
  int resting = options.keep_supports ? imitation::resting_object(reference) : imitation::kAnySupport;
  std::vector<std::string> notes;
  std::optional<imitation::CandidateGenerator> generator;
  generator.emplace(test, table_z, cell, options.candidates, options.objects, resting);
  std::vector<imitation::Candidate> first = generator->first_round(options.seed);
  if (first.size() <= 1 && resting != imitation::kAnySupport && options.candidates.enabled) {
    // Only the given scene: the freedoms allow no placement that keeps the supports.
    notes.push_back("no placement the freedoms allow keeps the reference's supports; every kind was tried");
    resting = imitation::kAnySupport;
    generator.emplace(test, table_z, cell, options.candidates, options.objects, resting);
    first = generator->first_round(options.seed);
  }
  std::vector<imitation::RankedCandidate> ranked = imitation::rank_candidates(&cost, feasibility.get(), first);
  for (const auto& r : ranked)
    if (r.candidate.placement.kind == imitation::Placement::Kind::kGiven) summary.initial_distance = r.distance;
  if (options.candidates.enabled && options.candidates.local_best > 0) {
    std::vector<imitation::Candidate> more;
    int seeds = 0;
    for (const auto& r : ranked) {
      if (seeds == options.candidates.local_best) break;
      if (r.candidate.placement.kind == imitation::Placement::Kind::kGiven) continue;
      const std::vector<imitation::Candidate> around = generator->around(r.candidate.placement);
      more.insert(more.end(), around.begin(), around.end());
      ++seeds;
    }
    ranked = imitation::merge_ranked(std::move(ranked), imitation::rank_candidates(&cost, feasibility.get(), more));
  }
  summary.ranking_seconds = std::chrono::duration<double>(Clock::now() - stage_began).count();
  stage_began = Clock::now();
  summary.candidates = cost.batch_requests();
  summary.unique_candidates = cost.batch_unique();
  const int yaw_steps = options.candidates.yaw_steps;

  std::vector<PoolEntry> pool;
  for (const auto& r : ranked)
    pool.push_back({r.candidate.placement.name(yaw_steps), r.candidate.placement.family(), r.candidate.poses,
                    r.distance, r.score, -1, {r.distance}, {r.candidate.poses}});

  // ---- 3: refinement of the best `starts` candidates
  bool any_limit = false, user_stop = false, out_of_time = false;
  const std::size_t starts = std::min<std::size_t>(ranked.size(), static_cast<std::size_t>(options.starts));
  for (std::size_t k = 0; k < starts && !user_stop && !out_of_time; ++k) {
    const imitation::RankedCandidate& start = ranked[k];
    imitation::Recorder recorder(options, began, static_cast<int>(k));
    imitation::RunResult run;
    if (options.max_iterations == 0) {
      recorder.record(0, start.distance, start.candidate.poses, &run);  // no refinement: the start, once
    } else {
      run = imitation::refine(&cost, feasibility.get(), start.candidate.poses, unit, options, &recorder);
    }
    any_limit = any_limit || run.hit_iteration_limit;
    user_stop = run.stopped_by_user;
    out_of_time = run.out_of_time;
    ImitationStartSummary s;
    s.name = pool[k].name;
    s.initial_distance = start.distance;
    s.iterations = static_cast<int>(run.distances.size()) - 1;
    s.optimized_distance = run.distances.back();
    s.settled_distance = s.optimized_distance;
    if (options.max_iterations > 0) {
      Scene candidate = test;
      candidate.poses = run.trajectory.back();
      // The solver's common drift removed, the objects set onto their support.
      if (pinned < 0) imitation::anchor(&candidate, test, 0, table_z);
      if (options.settle) imitation::settle(&candidate, table_z, cell, pinned);
      s.settled_distance = cost.evaluate(candidate.poses, nullptr);
      PoolEntry e{s.name + " (refined)", pool[k].family + " (refined)", candidate.poses, s.settled_distance,
                  s.settled_distance + penalty(candidate.poses), static_cast<int>(k), run.distances, run.trajectory};
      e.distances.push_back(s.settled_distance);
      e.trajectory.push_back(candidate.poses);
      pool.push_back(std::move(e));
    } else {
      pool[k].start = static_cast<int>(k);
    }
    summary.starts.push_back(s);
  }
  std::stable_sort(pool.begin(), pool.end(), [](const PoolEntry& a, const PoolEntry& b) { return a.score < b.score; });
  for (std::size_t k = 0; k < std::min<std::size_t>(pool.size(), 10); ++k)
    summary.ranked.push_back({pool[k].name, pool[k].family, pool[k].distance, pool[k].score});
  summary.refinement_seconds = std::chrono::duration<double>(Clock::now() - stage_began).count();
  stage_began = Clock::now();

  // ---- 4, 5: settling and selection
  FeasibilityOptions check = options.feasibility.check;
  check.fixed_table = true;
  check.table_z = table_z;
  PoolEntry chosen = pool.front();
  std::array<Pose, 2> result_poses = chosen.poses;
  RelationSummary wanted;
  const bool judge_reference = options.report_relations || summary.oracle_assisted;
  if (judge_reference) wanted = judge_relation(reference);
  if (feasibility && !user_stop) {
    std::vector<std::string> families;
    for (const PoolEntry& e : pool) families.push_back(e.family);
    const std::vector<std::size_t> picked =
        imitation::pick_to_settle(families, options.feasibility.candidates, options.feasibility.per_family);
    std::vector<imitation::ResultToSettle> to_settle;
    for (std::size_t k : picked) to_settle.push_back({pool[k].name, pool[k].poses, pool[k].distance});
    std::vector<FeasibilitySummary> reports;
    summary.settled = imitation::settle_results(test, table_z, to_settle, options, check, &cost, &reports,
                                                resting);
    const imitation::Selection sel = imitation::select_result(summary.settled, options, [&](int k) {
      Scene s = test;
      s.poses = summary.settled[static_cast<std::size_t>(k)].poses;
      return relation_matches(wanted.relation, wanted.base, judge_relation(s));
    });
    summary.selection = sel.log;
    if (sel.supports_given_up)
      notes.push_back(resting >= 0 ? "no feasible settled result has object " + std::to_string(resting) +
                                         " resting on the other, as in the reference"
                                   : "no feasible settled result has both objects on the table, as in the reference");
    chosen = pool[picked[static_cast<std::size_t>(sel.index)]];
    result_poses = sel.settled ? summary.settled[static_cast<std::size_t>(sel.index)].poses : chosen.poses;
    if (sel.settled && summary.settled[static_cast<std::size_t>(sel.index)].dropped) {
      chosen.distances.push_back(summary.settled[static_cast<std::size_t>(sel.index)].distance);
      chosen.trajectory.push_back(result_poses);
    }
  } else {
    summary.selection = "the best ranked result" + std::string(feasibility ? " (stopped before the settling)" : "");
  }

  summary.settling_seconds = std::chrono::duration<double>(Clock::now() - stage_began).count();

  // ---- the gauge: one object stays, the other lies in the reference's direction
  Scene result = test;
  result.poses = result_poses;
  if (pinned < 0) {
    const int anchor = imitation::least_moved(result, test);
    imitation::anchor(&result, test, anchor, table_z);
    const bool may_turn = options.objects[0].rotation != ObjectFreedom::Rotation::kFixed &&
                          options.objects[1].rotation != ObjectFreedom::Rotation::kFixed;
    if (may_turn) imitation::align_direction(&result, reference, anchor);
  }
  if (feasibility) {
    summary.feasibility = assess_feasibility(result, check);
    summary.feasibility_checked = true;
    summary.feasibility_cost = penalty(result.poses);
  }
  summary.final_distance = cost.evaluate(result.poses, nullptr);
  chosen.distances.push_back(summary.final_distance);
  chosen.trajectory.push_back(result.poses);
  summary.chosen = chosen.name;
  summary.best_start = chosen.start;
  summary.distances = chosen.distances;
  summary.trajectory = chosen.trajectory;
  summary.final_poses = result.poses;
  for (int i = 0; i < 2; ++i) summary.motions[i] = motion_between(test.poses[i], result.poses[i]);
  summary.result = result;

  if (options.report_relations) {
    summary.relations_reported = true;
    summary.reference_relation = wanted;
    summary.result_relation = judge_relation(result);
    summary.roles_kept = relation_matches(wanted.relation, wanted.base, summary.result_relation);
    const std::vector<std::string> roles = role_notes(wanted, summary.result_relation, test);
    notes.insert(notes.end(), roles.begin(), roles.end());
  }
  summary.notes = notes;
  summary.cost_evaluations = cost.cost_evaluations();
  summary.gradient_evaluations = cost.gradient_evaluations();
  summary.termination = user_stop     ? ImitationSummary::Termination::kUserStop
                        : out_of_time ? ImitationSummary::Termination::kTimeLimit
                        : any_limit   ? ImitationSummary::Termination::kMaxIterations
                                      : ImitationSummary::Termination::kConverged;
  std::ostringstream msg;
  msg << termination_name(summary.termination) << (options.max_iterations == 0 ? " (no refinement)" : "")
      << "; kept '" << summary.chosen << "' (" << summary.candidates << " candidates ranked, "
      << summary.unique_candidates << " distinct, " << summary.starts.size() << " refined, " << summary.settled.size()
      << " settled" << (summary.oracle_assisted ? ", oracle-assisted" : "") << ")";
  summary.message = msg.str();
  summary.seconds = std::chrono::duration<double>(Clock::now() - began).count();
  return summary;
}

std::string ImitationSummary::BriefReport() const {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(3);
  s << "distance " << initial_distance << " -> " << final_distance << " in " << seconds << " s, "
    << cost_evaluations << " evaluations (" << gradient_evaluations << " with gradient), " << message;
  return s.str();
}

std::string ImitationSummary::FullReport() const {
  std::ostringstream s;
  s << BriefReport() << "\n";
  s.setf(std::ios::fixed);
  s.precision(3);
  s << "stages: ranking " << ranking_seconds << " s, refinement " << refinement_seconds << " s, settling "
    << settling_seconds << " s\n";
  s.precision(4);
  for (std::size_t k = 0; k < starts.size(); ++k) {
    const ImitationStartSummary& st = starts[k];
    s << (static_cast<int>(k) == best_start ? "* " : "  ") << "start " << k << " '" << st.name
      << "': " << st.initial_distance << " -> " << st.optimized_distance << " (settled " << st.settled_distance
      << ") in " << st.iterations << " iterations\n";
  }
  for (std::size_t k = 0; k < ranked.size(); ++k) {
    s << "ranked " << k + 1 << " '" << ranked[k].name << "': distance " << ranked[k].distance << ", score "
      << ranked[k].score << "\n";
  }
  for (const SettledCandidate& c : settled) {
    s << (c.name == chosen ? "* " : "  ") << "settled '" << c.name << "': " << c.distance_before << " -> "
      << c.distance << (c.dropped ? ", dropped" : "") << (c.feasible ? ", feasible" : ", infeasible") << "\n";
  }
  if (!selection.empty()) s << "selection: " << selection << "\n";
  for (int i = 0; i < 2; ++i) {
    const Pose& m = motions[i];
    s << "object " << i << " motion: translate " << m.translation.transpose() << ", rotate (w x y z) "
      << m.wxyz().transpose() << "\n";
  }
  if (feasibility_checked) {
    s << "feasibility terms at the result " << feasibility_cost << "\n";
    s << "feasibility of the result: " << feasibility.BriefReport() << "\n";
  }
  if (relations_reported) {
    s << "oracle (reporting only): reference " << reference_relation.BriefReport() << "; result "
      << result_relation.BriefReport() << "; " << (roles_kept ? "same relation and base" : "not the same") << "\n";
  }
  for (const std::string& n : notes) s << "note: " << n << "\n";
  return s.str();
}

}  // namespace spatialrel
