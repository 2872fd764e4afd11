// Stage 2 of the imitator: the named rules that remove placements before
// the metric sees them (ImitationOptions::Filters; docs/method.md §11). Each
// rule is counted (FilterLog), so that the summary says what it removed:
//   "supports kept"    the reference's supports (supports.hpp): the object
//                      that rests on the other there is placed over it, or
//                      both stay on the table;
//   "room to lean in"  a lean inside only a base with a cavity that can take
//                      the mover so (role_obstacle for inside_inclined; the
//                      generator's rule, off by default);
//   "room to lean on"  a lean on only a base that can be leaned on so
//                      (role_obstacle for inclined; off by default);
// and, as the generator realises a placement, "freedoms" (a pinned object
// would move, an object that may only turn about the vertical would tilt),
// "into the base" (a lean inside whose mover, lowered, does not reach below
// the base's top: there is nothing to lean in) and "duplicates" (the same
// poses as a placement already kept).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "imitation/supports.hpp"
#include "spatialrel/imitation.hpp"

namespace spatialrel::imitation {

struct Placement;

// How many placements reached each rule and how many it removed, in the
// order the rules were first met.
class FilterLog {
 public:
  // Counts one placement that reached rule `name`; returns `removed`.
  bool count(const char* name, bool removed);
  const std::vector<FilterReport>& reports() const { return reports_; }

 private:
  std::vector<FilterReport> reports_;
};

class PlacementFilters {
 public:
  // Removes nothing.
  PlacementFilters() = default;
  // The rules `options` switches on, for the objects of `test`; `resting` is
  // the reference's resting object (resting_object()), which "supports
  // kept" asks for when options.keep_supports is on.
  // `leaning` is the reference's leaning object (leaning_object()): where
  // both stand on the table and one leans on the other, "supports kept"
  // keeps only leans of that one (-1: either).
  PlacementFilters(const Scene& test, const ImitationOptions::Filters& options, int resting, int leaning = -1);

  // Whether `p` passes every rule; each rule met is counted in `log` (may
  // be null). The test scene as given always passes.
  bool keeps(const Placement& p, FilterLog* log) const;
  // The resting object asked for (kAnySupport: "supports kept" is off).
  int resting() const { return resting_; }

 private:
  int resting_ = kAnySupport;
  int leaning_ = -1;
  bool lean_in_rule_ = false, lean_on_rule_ = false;
  // Whether object b may be leaned into and leaned on.
  std::array<bool, 2> lean_in_base_{{true, true}}, lean_on_base_{{true, true}};
};

}  // namespace spatialrel::imitation
