// ImitationOptions' checks, one per group (imitation_options.hpp).
#include <cmath>

#include "spatialrel/imitation_options.hpp"

namespace spatialrel {

namespace {

// Sets *why (when given) and returns false.
bool fail(std::string* why, const std::string& message) {
  if (why) *why = message;
  return false;
}

bool finite_at_least(double x, double low) { return std::isfinite(x) && x >= low; }

}  // namespace

bool ImitationOptions::Candidates::IsValid(std::string* why) const {
  if (yaw_steps < 1 || yaw_steps > 360) return fail(why, "candidates.yaw_steps must be in [1, 360]");
  if (footprint_grid < 1 || footprint_grid > 15) return fail(why, "candidates.footprint_grid must be in [1, 15]");
  if (directions < 1 || directions > 360) return fail(why, "candidates.directions must be in [1, 360]");
  for (double d : distances)
    if (!(d >= 0 && d <= 1)) return fail(why, "candidates.distances must be in [0, 1] m");
  for (double t : lean_deg)
    if (!(t > 0 && t < 90)) return fail(why, "candidates.lean_deg must be in (0, 90) degrees");
  for (double t : first_lean_deg)
    if (!(t > 0 && t < 90)) return fail(why, "candidates.first_lean_deg must be in (0, 90) degrees");
  if (overhang_shares.empty()) return fail(why, "candidates.overhang_shares must not be empty");
  for (double t : overhang_shares)
    if (!(t >= 0 && t <= 1)) return fail(why, "candidates.overhang_shares must be in [0, 1]");
  if (random < 0 || random > 10000) return fail(why, "candidates.random must be in [0, 10000]");
  if (local_best < 0 || local_best > 100) return fail(why, "candidates.local_best must be in [0, 100]");
  return true;
}

bool ImitationOptions::Filters::IsValid(std::string*) const { return true; }

bool ImitationOptions::Ranking::IsValid(std::string* why) const {
  if (reference_turns < 1 || reference_turns > 36) return fail(why, "ranking.reference_turns must be in [1, 36]");
  if (!finite_at_least(penetration_weight, 0) || !finite_at_least(support_weight, 0) ||
      !finite_at_least(upright_weight, 0))
    return fail(why, "ranking: the feasibility weights must be finite and >= 0");
  if (!(length_scale > 0) || !std::isfinite(length_scale)) return fail(why, "ranking.length_scale must be > 0");
  return true;
}

bool ImitationOptions::Refinement::IsValid(std::string* why) const {
  if (max_iterations < 0) return fail(why, "refinement.max_iterations must be >= 0");
  if (starts < 1) return fail(why, "refinement.starts must be >= 1");
  if (!finite_at_least(adam_translation_rate, 0) || !finite_at_least(adam_rotation_rate, 0))
    return fail(why, "refinement: the Adam rates must be finite and >= 0");
  if (!(image_axis_gain > 0) || !std::isfinite(image_axis_gain))
    return fail(why, "refinement.image_axis_gain must be > 0");
  ProjectionOptions p;
  p.gradient_kernel = gradient_kernel;
  p.gradient_kernel_size = gradient_kernel_size;
  std::string inner;
  if (!p.IsValid(&inner)) return fail(why, "refinement: " + inner);
  return true;
}

bool ImitationOptions::Settling::IsValid(std::string* why) const {
  if (count < 1) return fail(why, "settling.count must be >= 1");
  if (per_family < 0) return fail(why, "settling.per_family must be >= 0");
  if (check.fixed_table || check.table_z != 0)
    return fail(why, "settling.check: the table is the test scene's lowest point; leave fixed_table and table_z unset");
  std::string inner;
  if (!check.IsValid(&inner)) return fail(why, "settling.check: " + inner);
  return true;
}

bool ImitationOptions::Selection::IsValid(std::string* why) const {
  if (local_search_rounds < 0 || local_search_rounds > 100)
    return fail(why, "selection.local_search_rounds must be in [0, 100]");
  if (!(local_step > 0) || !std::isfinite(local_step)) return fail(why, "selection.local_step must be > 0");
  if (!(local_turn_deg >= 0 && local_turn_deg <= 180))
    return fail(why, "selection.local_turn_deg must be in [0, 180] degrees");
  return true;
}

bool ImitationOptions::Execution::IsValid(std::string* why) const {
  if (threads < 0) return fail(why, "execution.threads must be >= 0");
  if (!finite_at_least(max_seconds, 0)) return fail(why, "execution.max_seconds must be >= 0");
  return true;
}

bool ImitationOptions::IsValid(std::string* why) const {
  if (!candidates.IsValid(why) || !filters.IsValid(why) || !ranking.IsValid(why) || !refinement.IsValid(why) ||
      !settling.IsValid(why) || !selection.IsValid(why) || !execution.IsValid(why))
    return false;
  for (const ObjectFreedom& f : objects)
    if (f.translate || f.rotation != ObjectFreedom::Rotation::kFixed) return true;
  return fail(why, "no object may move: nothing to optimise");
}

}  // namespace spatialrel
