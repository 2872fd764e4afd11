// Judging one imitation of the benchmark (judging.hpp).
#include "benchmark/judging.hpp"

#include <algorithm>

#include "spatialrel/feasibility.hpp"
#include "spatialrel/relation.hpp"

namespace spatialrel::benchmark {

namespace {

// The relative pose with and without the objects' symmetries.
void judge_by_pose(const ImitationCombination& c, const Scene& result, ImitationOutcome* out) {
  const RelativePoseMatch m = compare_relative_poses(c.reference_scene, result, c.tolerances);
  out->success = m.matches;
  out->pose_match = m.BriefReport();
  RelativePoseTolerances frames = c.tolerances;
  frames.symmetries = false;
  out->by_frames = compare_relative_poses(c.reference_scene, result, frames).matches;
}

void judge_feasibility(const ImitationCombination& c, const Scene& result, double through_tolerance,
                       ImitationOutcome* out) {
  FeasibilityOptions fo;
  fo.fixed_table = true;
  fo.table_z = std::min(c.test_scene.world_points(0).row(2).minCoeff(), c.test_scene.world_points(1).row(2).minCoeff());
  const FeasibilitySummary fr = assess_feasibility(result, fo);
  out->below_table = fo.table_z - result.lowest_z();
  out->penetration = std::max(fr.statics.penetration_depth[0], fr.statics.penetration_depth[1]);
  out->through_table = out->below_table > through_tolerance;
  out->through_other = out->penetration > through_tolerance;
  out->feasible = fr.feasible;
  out->interpenetrating = fr.interpenetrating;
  out->floating = fr.unsupported[0] || fr.unsupported[1] || fr.off_table;
  out->unstable = fr.unstable[0] || fr.unstable[1] || fr.stack_unstable;
  out->moved = fr.moved[0] || fr.moved[1];
  out->no_shape = !fr.shape_problem[0].empty() || !fr.shape_problem[1].empty();
  for (std::size_t k = 0; k < fr.reasons.size(); ++k) out->reasons += (k ? "; " : "") + fr.reasons[k];
}

}  // namespace

ImitationOutcome judge_imitation(const ImitationCombination& combination, const std::string& variant,
                                 const ImitationSummary& r, double through_tolerance, bool on_complete) {
  ImitationOutcome out;
  out.variant = variant;
  Scene result = r.result;
  if (on_complete) {
    result = combination.test_scene;
    result.poses = r.result.poses;
  }
  const RelationSummary judged = judge_relation(result);
  out.relation = judged.relation;
  out.plausible = judged.plausibility.plausible;
  if (combination.by_pose) {
    judge_by_pose(combination, result, &out);
  } else {
    out.success = relation_matches(static_cast<Relation>(combination.label), combination.base, judged);
    out.roles_swapped = !out.success && static_cast<int>(out.relation) == combination.label;
  }
  judge_feasibility(combination, result, through_tolerance, &out);
  out.seconds = r.seconds;
  out.ranking_seconds = r.ranking_seconds;
  out.settling_seconds = r.settling_seconds;
  out.initial_distance = r.initial_distance;
  out.final_distance = r.final_distance;
  out.evaluations = r.cost_evaluations;
  out.settled = static_cast<int>(r.settled.size());
  return out;
}

}  // namespace spatialrel::benchmark
