#include "spatialrel/imitation.hpp"

#include <sstream>

#include <Eigen/Geometry>

#include "imitation/local_search.hpp"
#include "imitation/pipeline.hpp"
#include "spatialrel/error.hpp"

namespace spatialrel {

Pose motion_between(const Pose& from, const Pose& to) {
  const Eigen::Quaterniond r = to.quaternion() * from.quaternion().conjugate();
  return Pose::FromQuaternion(r, to.translation - r.toRotationMatrix() * from.translation);
}

const char* termination_name(ImitationSummary::Termination termination) {
  using T = ImitationSummary::Termination;
  switch (termination) {
    case T::kConverged: return "converged";
    case T::kMaxIterations: return "max_iterations";
    case T::kTimeLimit: return "time_limit";
    case T::kUserStop: return "user_stop";
  }
  return "unknown";
}

FeasibilityOptions imitation_check(const Scene& test, FeasibilityOptions check) {
  check.fixed_table = true;
  check.table_z = test.lowest_z();
  return check;
}

double metric_distance(const ModelFile& model, const Scene& reference, const Scene& scene, Precision precision,
                       int reference_turns) {
  ImitationOptions o;
  o.ranking.reference_turns = reference_turns;
  std::string why;
  if (!o.ranking.IsValid(&why)) throw OptionsError("metric_distance: " + why);
  const Projector projector = imitation::imitation_projector(model, o);
  const Eigen::MatrixXf references =
      imitation::reference_embeddings(model, projector, reference, reference_turns, precision);
  const Eigen::VectorXf b = model.network.embed(projector.project(scene), nullptr, precision);
  double sum = 0;
  for (Eigen::Index k = 0; k < references.cols(); ++k) sum += (references.col(k) - b).cast<double>().norm();
  return sum / static_cast<double>(references.cols()) / model.network.distance_mean();
}

// The pipeline of pipeline.hpp, stage by stage.
ImitationSummary imitate(const ModelFile& model, const Scene& reference, const Scene& test,
                         const ImitationOptions& options) {
  imitation::Context context(model, reference, test, options);
  ImitationSummary summary;
  const std::vector<imitation::Candidate> first = imitation::generate(&context, &summary);
  std::vector<imitation::Hypothesis> pool = imitation::rank(&context, first, &summary);
  imitation::refine(&context, &pool, &summary);
  const std::vector<std::size_t> settled = imitation::settle(&context, pool, &summary);
  imitation::Choice choice = imitation::select(&context, pool, settled, &summary);
  imitation::local_search(&context, &choice, choice.hypothesis.mover, &summary);
  imitation::report(&context, std::move(choice), &summary);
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
  for (const FilterReport& f : filters)
    s << "filter '" << f.name << "': " << f.removed << " of " << f.seen << " removed\n";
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
