// Stage 7 of the imitator: the result put in its gauge (gauge.hpp), its
// feasibility, the oracle's verdicts (reporting only) and the summary.
#include <sstream>

#include "imitation/gauge.hpp"
#include "imitation/pipeline.hpp"

namespace spatialrel::imitation {

namespace {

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

// One object stays, the lowest point rests on the table, and the other
// object lies in the reference's direction from it.
Scene gauged(const Context& c, const std::array<Pose, 2>& poses) {
  Scene result = c.test;
  result.poses = poses;
  if (c.pinned >= 0) return result;
  const int anchor_object = least_moved(result, c.test);
  anchor(&result, c.test, anchor_object, c.table_z);
  const bool may_turn = c.options.objects[0].rotation != ObjectFreedom::Rotation::kFixed &&
                        c.options.objects[1].rotation != ObjectFreedom::Rotation::kFixed;
  if (may_turn) align_direction(&result, c.reference, anchor_object);
  return result;
}

void report_relations(Context* c, ImitationSummary* summary) {
  summary->relations_reported = true;
  summary->reference_relation = c->reference_relation();
  summary->result_relation = judge_relation(summary->result);
  const RelationSummary& wanted = summary->reference_relation;
  summary->roles_kept = relation_matches(wanted.relation, wanted.base, summary->result_relation);
  const std::vector<std::string> roles = role_notes(wanted, summary->result_relation, c->test);
  summary->notes.insert(summary->notes.end(), roles.begin(), roles.end());
}

std::string message_of(const ImitationSummary& s, bool refined) {
  std::ostringstream msg;
  msg << termination_name(s.termination) << (refined ? "" : " (no refinement)") << "; kept '" << s.chosen << "' ("
      << s.placements_ranked << " placements ranked, " << s.placements_distinct << " distinct, " << s.starts.size()
      << " refined, " << s.settled.size() << " settled" << (s.oracle_assisted ? ", oracle-assisted" : "") << ")";
  return msg.str();
}

}  // namespace

void report(Context* c, Choice choice, ImitationSummary* summary) {
  const ImitationOptions& o = c->options;
  summary->initial_poses = c->test.poses;
  summary->oracle_assisted = o.settling.enabled && o.selection.relation_check;
  summary->result = gauged(*c, choice.poses);
  const std::array<Pose, 2>& poses = summary->result.poses;
  if (o.settling.enabled) {
    summary->feasibility = assess_feasibility(summary->result, c->check);
    summary->feasibility_checked = true;
    summary->feasibility_cost = c->penalty(poses);
  }
  summary->final_distance = c->cost.evaluate(poses, nullptr);
  Hypothesis& h = choice.hypothesis;
  h.distances.push_back(summary->final_distance);
  h.trajectory.push_back(poses);
  summary->chosen = h.name;
  summary->best_start = h.start;
  summary->distances = std::move(h.distances);
  summary->trajectory = std::move(h.trajectory);
  summary->final_poses = poses;
  for (int i = 0; i < 2; ++i) summary->motions[i] = motion_between(c->test.poses[i], poses[i]);
  if (o.execution.report_relations) report_relations(c, summary);
  summary->cost_evaluations = c->cost.cost_evaluations();
  summary->gradient_evaluations = c->cost.gradient_evaluations();
  summary->termination = c->stopped_by_user       ? ImitationSummary::Termination::kUserStop
                         : c->out_of_time         ? ImitationSummary::Termination::kTimeLimit
                         : c->hit_iteration_limit ? ImitationSummary::Termination::kMaxIterations
                                                  : ImitationSummary::Termination::kConverged;
  summary->message = message_of(*summary, o.refinement.max_iterations > 0);
  summary->seconds = std::chrono::duration<double>(Clock::now() - c->began).count();
}

}  // namespace spatialrel::imitation
