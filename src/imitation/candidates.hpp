// Stage 1 of the imitator: candidate placements over the relative pose of
// the two test objects (ImitationOptions::Candidates; docs/method.md,
// "Imitation"). A placement puts one object, the mover, relative to the
// other, its base or neighbour, which keeps its pose (lowered onto the
// table): over it (landing on its top or in its cavity), over its edge or
// corner, leaning inside it, beside it, or leaning on it; the mover turned
// first - upright, upside down or on one of
// its sides, then about the vertical.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "imitation/filters.hpp"
#include "imitation/supports.hpp"
#include "spatialrel/imitation.hpp"
#include "spatialrel/scene.hpp"

namespace spatialrel::imitation {

// The parameters of one placement.
struct Placement {
  enum class Kind {
    kGiven,   // the test scene as it is
    kOver,      // the mover above the base, lowered onto it
    kOverEdge,  // the same over an edge or a corner, part of it overhanging
    kLeanIn,    // the mover tilted, lowered into the base, slid to its wall
    kBeside,    // both on the table, `distance` apart along `direction`
    kLean,      // the mover tilted towards the base and slid against it
  };
  Kind kind = Kind::kGiven;
  int mover = 1;
  // 0 upright (as given), 1 upside down, 2 and 3 on the side of its +y / -y
  // axis... turned by +-90 degrees about world x, 4 and 5 about world y.
  int up = 0;
  // Turn about the vertical: yaw * 360 / yaw_steps degrees.
  int yaw = 0;
  // kOver: the mover's centre offset from the base's, in units of the room
  // its footprint leaves on the base's (the difference of their half
  // extents along x, y): within [-1, 1] it stays wholly over the base.
  // kOverEdge: the edge (u or v in {-1, 1}, the other 0) or corner (both)
  // the mover overhangs, by `share` of the overhang that holds (overhang.hpp:
  // from its edge level with the base's top, 0, to its centroid a margin
  // inside the top's hull, 1).
  double u = 0, v = 0;
  double share = 0.5;
  // kBeside, kLean: direction from the base to the mover; kLeanIn: the
  // direction the mover leans in (radians from +x).
  double direction = 0;
  // kBeside: the gap between the objects (m).
  double distance = 0;
  // kOver, kLean, kLeanIn: the mover's tilt (degrees); kOver and kLeanIn
  // tilt its top towards `direction`, kLean towards the base. A lean on a
  // base too low to hold it at this tilt is made at the least tilt that
  // holds (overhang.hpp, least_lean_tilt_deg), which the realised
  // candidate's placement records.
  double tilt_deg = 0;

  // E.g. "1 over 0 at (0.6, 0.6), upside down, yaw 45".
  std::string name(int yaw_steps) const;
  // The placement but for the mover's turn (up, yaw), for leaning its tilt,
  // and, where the gauge turns the result into the reference's direction
  // anyway, its direction (docs/method.md §10): results of one family that
  // the physics refuses mostly fail alike, so the settling takes few of each.
  std::string family() const;
};

// The kinds that put the mover over the other object: on it, at its edge or
// corner, or leaning inside it.
bool placed_over(Placement::Kind kind);

struct Candidate {
  Placement placement;
  std::array<Pose, 2> poses;
};

class CandidateGenerator {
 public:
  // `table_z`: the test scene's table; `cell`: the contact stage's grid;
  // `filters`: the rules a placement must pass (filters.hpp; the default
  // removes nothing).
  CandidateGenerator(const Scene& test, double table_z, double cell, const ImitationOptions::Candidates& options,
                     const std::array<ObjectFreedom, 2>& freedom, PlacementFilters filters = {});

  // The first round: the given scene first, then the structured placements
  // (both roles over and leaning, beside with object 1 as the mover) and
  // `options.random` random ones drawn with `seed`. Placements a filter or
  // the freedoms remove, and duplicates, are left out and counted in `log`
  // (may be null).
  std::vector<Candidate> first_round(std::uint64_t seed, FilterLog* log = nullptr) const;
  // The second round around `p`: each factor varied alone over all its
  // values, and the roles swapped (Candidates::local_factors kAll); or
  // only the mover's yaw, up state, tilt and gap (kPose).
  std::vector<Candidate> around(const Placement& p, FilterLog* log = nullptr) const;
  // The placement's poses, set onto their support; nullopt when the
  // freedoms forbid it (a pinned object would move, an object that may only
  // turn about the vertical would tilt). The filters are not asked. The
  // candidate's placement is `p` but for a lean's tilt raised to the least
  // that holds.
  std::optional<Candidate> realize(const Placement& p) const;
  // The tilt (degrees) a lean of object `mover` in up state `up` on the
  // other is made at when `tilt_deg` is asked: at least the least tilt at
  // which the other's top edge holds it above its centroid
  // (least_lean_tilt_deg), at most kMaxLeanDeg.
  double lean_tilt_deg(int mover, int up, double tilt_deg) const;
  // The steepest tilt a lean is raised to (degrees): the generator leans
  // plates by up to 70.
  static constexpr double kMaxLeanDeg = 70.0;

  const ImitationOptions::Candidates& options() const { return options_; }

 private:
  bool allowed(const std::array<Pose, 2>& poses) const;
  void add(const Placement& p, std::vector<Candidate>* out, FilterLog* log) const;

  Scene test_;
  double table_z_, cell_;
  ImitationOptions::Candidates options_;
  std::array<ObjectFreedom, 2> freedom_;
  PlacementFilters filters_;
};

}  // namespace spatialrel::imitation
