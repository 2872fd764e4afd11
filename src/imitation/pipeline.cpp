#include "imitation/pipeline.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "imitation/contact.hpp"
#include "imitation/gauge.hpp"
#include "imitation/ranking.hpp"
#include "imitation/selection.hpp"
#include "imitation/settling.hpp"
#include "imitation/supports.hpp"
#include "spatialrel/error.hpp"

namespace spatialrel::imitation {

namespace {

// The contact stage's grid in a 30 cm scene (m), scaled with the scene.
constexpr double kContactCell = 0.0025;
// The scene size that the length scales of the options refer to (m).
constexpr double kReferenceSpan = 0.3;
// How many of the best hypotheses the summary lists (ImitationSummary::ranked).
constexpr std::size_t kRankedListed = 10;

bool check_inputs(const Scene& reference, const Scene& test, const ImitationOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw OptionsError("imitation options: " + why);
  reference.validate("reference scene");
  test.validate("test scene");
  check_tabletop_extent(reference, "reference scene");
  check_tabletop_extent(test, "test scene");
  return true;
}

int pinned_object(const ImitationOptions& options) {
  return !options.objects[0].translate ? 0 : !options.objects[1].translate ? 1 : -1;
}

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

Hypothesis hypothesis_of(const RankedCandidate& r, int yaw_steps) {
  const Placement& p = r.candidate.placement;
  return {p.name(yaw_steps), p.family(), r.candidate.poses, r.distance, r.score, -1, {r.distance},
          {r.candidate.poses}, p.kind, p.mover};
}

}  // namespace

Projector imitation_projector(const ModelFile& model, const ImitationOptions& options) {
  ProjectionOptions p = model.projection;
  if (p.resolution != model.network.architecture().resolution) {
    throw DataError("the model's projection is " + std::to_string(p.resolution) +
                    " px but its network takes " +
                    std::to_string(model.network.architecture().resolution) + " px");
  }
  p.gradient_kernel = options.refinement.gradient_kernel;
  p.gradient_kernel_size = options.refinement.gradient_kernel_size;
  p.image_axis_gain = options.refinement.image_axis_gain;
  p.differentiate_normalization = options.refinement.differentiate_normalization;
  return Projector(p);
}

Eigen::MatrixXf reference_embeddings(const ModelFile& model, const Projector& projector, const Scene& reference,
                                     int turns, Precision precision) {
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
  return model.network.embed(images, precision);
}

Context::Context(const ModelFile& model_, const Scene& reference_, const Scene& test_,
                 const ImitationOptions& options_)
    : model(model_),
      reference(reference_),
      test(test_),
      options(options_),
      began(Clock::now()),
      checked_(check_inputs(reference_, test_, options_)),
      threads(options_.execution.threads),
      projector(imitation_projector(model_, options_)),
      cost(model_.network, projector,
           reference_embeddings(model_, projector, reference_, options_.ranking.reference_turns,
                                options_.execution.precision),
           test_, options_.execution.precision),
      span(test_.extent()),
      unit(span / (projector.resolution() - 2)),
      table_z(test_.lowest_z()),
      cell(kContactCell * span / kReferenceSpan),
      pinned(pinned_object(options_)),
      feasibility(options_.ranking.feasibility_terms
                      ? std::make_unique<FeasibilityCost>(test_, table_z,
                                                          options_.ranking.length_scale * span / kReferenceSpan,
                                                          options_)
                      : nullptr),
      check(imitation_check(test_, options_.settling.check)),
      resting(options_.filters.keep_supports ? resting_object(reference_) : kAnySupport),
      leaning(options_.filters.keep_supports ? leaning_object(reference_) : -1) {}

double Context::penalty(const std::array<Pose, 2>& poses) const {
  return feasibility ? feasibility->evaluate(poses, nullptr).total : 0.0;
}

double Context::score(const std::array<Pose, 2>& poses, double distance) const { return distance + penalty(poses); }

const RelationSummary& Context::reference_relation() {
  if (!reference_relation_) reference_relation_ = judge_relation(reference);
  return *reference_relation_;
}

std::vector<Candidate> generate(Context* c, ImitationSummary* summary) {
  const ImitationOptions& o = c->options;
  auto make = [&] {
    c->filter_log = FilterLog();
    c->generator.emplace(c->test, c->table_z, c->cell, o.candidates, o.objects,
                         PlacementFilters(c->test, o.filters, c->resting, c->leaning));
    return c->generator->first_round(o.execution.seed, &c->filter_log);
  };
  std::vector<Candidate> first = make();
  if (first.size() <= 1 && c->resting != kAnySupport && o.candidates.enabled) {
    // Only the given scene: the freedoms allow no placement that keeps the supports.
    summary->notes.push_back("no placement the freedoms allow keeps the reference's supports; every kind was tried");
    c->resting = kAnySupport;
    c->leaning = -1;
    first = make();
  }
  return first;
}

std::vector<Hypothesis> rank(Context* c, const std::vector<Candidate>& first, ImitationSummary* summary) {
  const Clock::time_point began = Clock::now();
  const ImitationOptions::Candidates& o = c->options.candidates;
  std::vector<RankedCandidate> ranked = rank_candidates(&c->cost, c->feasibility.get(), first);
  for (const RankedCandidate& r : ranked)
    if (r.candidate.placement.kind == Placement::Kind::kGiven) summary->initial_distance = r.distance;
  if (o.enabled && o.local_best > 0) {
    std::vector<Candidate> more;
    int seeds = 0;
    for (const RankedCandidate& r : ranked) {
      if (seeds == o.local_best) break;
      if (r.candidate.placement.kind == Placement::Kind::kGiven) continue;
      const std::vector<Candidate> around = c->generator->around(r.candidate.placement, &c->filter_log);
      more.insert(more.end(), around.begin(), around.end());
      ++seeds;
    }
    ranked = merge_ranked(std::move(ranked), rank_candidates(&c->cost, c->feasibility.get(), more));
  }
  summary->filters = c->filter_log.reports();
  summary->placements_ranked = c->cost.batch_requests();
  summary->placements_distinct = c->cost.batch_unique();
  std::vector<Hypothesis> pool;
  for (const RankedCandidate& r : ranked) pool.push_back(hypothesis_of(r, o.yaw_steps));
  summary->ranking_seconds = seconds_since(began);
  return pool;
}

void refine(Context* c, std::vector<Hypothesis>* pool, ImitationSummary* summary) {
  const Clock::time_point began = Clock::now();
  const ImitationOptions::Refinement& o = c->options.refinement;
  const std::size_t starts = std::min<std::size_t>(pool->size(), static_cast<std::size_t>(o.starts));
  for (std::size_t k = 0; k < starts && !c->stopped_by_user && !c->out_of_time; ++k) {
    const Hypothesis start = (*pool)[k];
    Recorder recorder(c->options, c->began, static_cast<int>(k));
    RunResult run;
    if (o.max_iterations == 0) {
      recorder.record(0, start.distance, start.poses, &run);  // no refinement: the start, once
    } else {
      run = imitation::refine(&c->cost, c->feasibility.get(), start.poses, c->unit, c->options, &recorder);
    }
    c->hit_iteration_limit = c->hit_iteration_limit || run.hit_iteration_limit;
    c->stopped_by_user = run.stopped_by_user;
    c->out_of_time = run.out_of_time;
    ImitationStartSummary s{start.name, start.distance, run.distances.back(), run.distances.back(),
                            static_cast<int>(run.distances.size()) - 1};
    if (o.max_iterations > 0) {
      Scene refined = c->test;
      refined.poses = run.trajectory.back();
      // The solver's common drift removed, the objects set onto their support.
      if (c->pinned < 0) anchor(&refined, c->test, 0, c->table_z);
      if (o.contact) rest_on_supports(&refined, c->table_z, c->cell, c->pinned);
      s.settled_distance = c->cost.evaluate(refined.poses, nullptr);
      Hypothesis h{s.name + " (refined)", start.family + " (refined)", refined.poses, s.settled_distance,
                   c->score(refined.poses, s.settled_distance), static_cast<int>(k), run.distances, run.trajectory,
                   start.kind, start.mover};
      h.distances.push_back(s.settled_distance);
      h.trajectory.push_back(refined.poses);
      pool->push_back(std::move(h));
    } else {
      (*pool)[k].start = static_cast<int>(k);
    }
    summary->starts.push_back(s);
  }
  std::stable_sort(pool->begin(), pool->end(),
                   [](const Hypothesis& a, const Hypothesis& b) { return a.score < b.score; });
  for (std::size_t k = 0; k < std::min(pool->size(), kRankedListed); ++k) {
    const Hypothesis& h = (*pool)[k];
    summary->ranked.push_back({h.name, h.family, h.distance, h.score});
  }
  summary->refinement_seconds = seconds_since(began);
}

std::vector<std::size_t> settle(Context* c, const std::vector<Hypothesis>& pool, ImitationSummary* summary) {
  const Clock::time_point began = Clock::now();
  const ImitationOptions::Settling& o = c->options.settling;
  if (!o.enabled || c->stopped_by_user) return {};
  std::vector<std::string> families;
  for (const Hypothesis& h : pool) families.push_back(h.family);
  const std::vector<std::size_t> picked = pick_to_settle(families, o.count, o.per_family);
  std::vector<ResultToSettle> to_settle;
  for (std::size_t k : picked) to_settle.push_back({pool[k].name, pool[k].poses, pool[k].distance});
  std::vector<FeasibilitySummary> reports;
  summary->settled = settle_results(c->test, c->table_z, to_settle, c->options, c->check, &c->cost, &reports,
                                    c->resting);
  summary->settling_seconds = seconds_since(began);
  for (std::size_t k = 0; k < summary->settled.size(); ++k)
    c->settled_kinds.emplace_back(pool[picked[k]].kind, pool[picked[k]].mover);
  return std::vector<std::size_t>(picked.begin(), picked.begin() + static_cast<std::ptrdiff_t>(summary->settled.size()));
}

Choice select(Context* c, const std::vector<Hypothesis>& pool, const std::vector<std::size_t>& settled,
              ImitationSummary* summary) {
  if (settled.empty()) {
    summary->selection = "the best ranked result" + std::string(c->options.settling.enabled ? " (stopped before the settling)" : "");
    return {pool.front(), pool.front().poses};
  }
  const Clock::time_point began = Clock::now();
  const Selection sel = select_result(summary->settled, c->options, [&](int k) {
    Scene s = c->test;
    s.poses = summary->settled[static_cast<std::size_t>(k)].poses;
    const RelationSummary& wanted = c->reference_relation();
    return relation_matches(wanted.relation, wanted.base, judge_relation(s));
  });
  summary->selection = sel.log;
  if (sel.supports_given_up)
    summary->notes.push_back(c->resting >= 0 ? "no feasible settled result has object " + std::to_string(c->resting) +
                                                   " resting on the other, as in the reference"
                                             : "no feasible settled result has both objects on the table, as in the reference");
  const SettledCandidate& s = summary->settled[static_cast<std::size_t>(sel.index)];
  Choice choice{pool[settled[static_cast<std::size_t>(sel.index)]], {}};
  choice.poses = sel.settled ? s.poses : choice.hypothesis.poses;
  choice.feasible = sel.settled && s.feasible;
  if (sel.settled && s.dropped) {
    choice.hypothesis.distances.push_back(s.distance);
    choice.hypothesis.trajectory.push_back(choice.poses);
  }
  summary->settling_seconds += seconds_since(began);
  return choice;
}

}  // namespace spatialrel::imitation
