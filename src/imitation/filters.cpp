#include "imitation/filters.hpp"

#include "imitation/candidates.hpp"
#include "spatialrel/relation.hpp"

namespace spatialrel::imitation {

bool FilterLog::count(const char* name, bool removed) {
  for (FilterReport& r : reports_)
    if (r.name == name) {
      ++r.seen;
      r.removed += removed;
      return removed;
    }
  reports_.push_back({name, 1, removed ? 1 : 0});
  return removed;
}

PlacementFilters::PlacementFilters(const Scene& test, const ImitationOptions::Filters& options, int resting,
                                   int leaning)
    : resting_(options.keep_supports ? resting : kAnySupport),
      leaning_(options.keep_supports && resting == -1 ? leaning : -1),
      lean_in_rule_(options.lean_in_needs_room),
      lean_on_rule_(options.lean_on_needs_room) {
  for (int b = 0; b < 2; ++b) {
    if (lean_in_rule_)
      lean_in_base_[static_cast<std::size_t>(b)] = role_obstacle(test, Relation::kInsideInclined, b).empty();
    if (lean_on_rule_)
      lean_on_base_[static_cast<std::size_t>(b)] = role_obstacle(test, Relation::kInclined, b).empty();
  }
}

bool PlacementFilters::keeps(const Placement& p, FilterLog* log) const {
  if (p.kind == Placement::Kind::kGiven) return true;
  FilterLog ignored;
  FilterLog& l = log ? *log : ignored;
  if (resting_ != kAnySupport) {
    const bool over = placed_over(p.kind);
    const bool kept = resting_ >= 0 ? over && p.mover == resting_
                                     : !over && (p.kind != Placement::Kind::kLean || leaning_ < 0 || p.mover == leaning_);
    if (l.count("supports kept", !kept)) return false;
  }
  const std::size_t base = static_cast<std::size_t>(1 - p.mover);
  if (lean_in_rule_ && p.kind == Placement::Kind::kLeanIn && l.count("room to lean in", !lean_in_base_[base]))
    return false;
  if (lean_on_rule_ && p.kind == Placement::Kind::kLean && l.count("room to lean on", !lean_on_base_[base]))
    return false;
  return true;
}

}  // namespace spatialrel::imitation
