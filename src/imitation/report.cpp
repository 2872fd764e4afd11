// Stage 7 of the imitator: the result put in its gauge (gauge.hpp), its
// feasibility, the oracle's verdicts (reporting only) and the summary.
#include <sstream>

#include "imitation/gauge.hpp"
#include "imitation/pipeline.hpp"

namespace spatialrel::imitation {

namespace {

// The kind of placement that shows `relation` (with a base), and what it is
// called in a note; kGiven for the relations whose placements stand by
// construction (on top, inside).
Placement::Kind kind_showing(Relation relation, const char** what) {
  switch (relation) {
    case Relation::kInclined: *what = "lean"; return Placement::Kind::kLean;
    case Relation::kInsideInclined: *what = "lean inside"; return Placement::Kind::kLeanIn;
    case Relation::kOnTopCorner: *what = "overhang"; return Placement::Kind::kOverEdge;
    default: *what = ""; return Placement::Kind::kGiven;
  }
}

std::string centimetres(double metres) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(1);
  s << 100 * metres << " cm";
  return s.str();
}

// What the physics showed of the placements of the reference's relation
// when the result does not show it: none settled, every one settled fell
// (with the sizes that decide it), or some stood but the metric kept
// another.
std::string physics_note(const Context& c, const ImitationSummary& summary, Relation relation, int base) {
  const char* what = "";
  const Placement::Kind kind = kind_showing(relation, &what);
  if (kind == Placement::Kind::kGiven) return "";
  const int mover = 1 - base;
  int tried = 0, stood = 0;
  for (std::size_t k = 0; k < c.settled_kinds.size() && k < summary.settled.size(); ++k)
    if (c.settled_kinds[k].first == kind && c.settled_kinds[k].second == mover) {
      ++tried;
      stood += summary.settled[k].feasible;
    }
  std::ostringstream note;
  if (tried == 0) {
    note << "no " << what << " of object " << mover << " on object " << base << " was among the "
         << summary.settled.size() << " results settled: the metric ranked others closer";
    return note.str();
  }
  if (stood > 0) {
    note << stood << " of " << tried << " settled " << what << " (object " << mover << " on object " << base
         << ") stood; the metric found another result closer";
    return note.str();
  }
  const Eigen::Matrix3Xf pb = c.test.world_points(base), pm = c.test.world_points(mover);
  const Eigen::Vector3f base_size = pb.rowwise().maxCoeff() - pb.rowwise().minCoeff();
  const Eigen::Vector3f mover_size = pm.rowwise().maxCoeff() - pm.rowwise().minCoeff();
  note << "every " << what << " settled (" << tried << ") fell: ";
  if (kind == Placement::Kind::kOverEdge) {
    note << "the base's top is " << centimetres(base_size.x()) << " x " << centimetres(base_size.y())
         << ", the other object " << centimetres(mover_size.x()) << " x " << centimetres(mover_size.y());
  } else {
    note << "the base is " << centimetres(base_size.z()) << " high, the " << (kind == Placement::Kind::kLean ? "leaning " : "")
         << "object " << centimetres(mover_size.maxCoeff()) << " long";
  }
  return note.str();
}

// Notes on roles the test objects cannot take (ImitationSummary::notes): for
// a lean or an overhang what the physics showed of its placements, for the
// other relations with a base what the shapes lack (role_obstacle).
std::vector<std::string> role_notes(const Context& c, const ImitationSummary& summary, const RelationSummary& wanted,
                                    const RelationSummary& got) {
  std::vector<std::string> notes;
  if (!relation_has_base(wanted.relation) || wanted.base < 0) return notes;
  const int other = 1 - wanted.base;
  const bool shown = relation_matches(wanted.relation, wanted.base, got);
  const char* what = "";
  if (kind_showing(wanted.relation, &what) != Placement::Kind::kGiven) {
    const std::string note = shown ? "" : physics_note(c, summary, wanted.relation, wanted.base);
    if (!note.empty()) notes.push_back(note);
  } else {
    const std::string obstacle = role_obstacle(c.test, wanted.relation, wanted.base);
    if (!obstacle.empty()) notes.push_back(obstacle + ", in the reference's roles");
  }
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
  const std::vector<std::string> roles = role_notes(*c, *summary, wanted, summary->result_relation);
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
