// Geometry of the imitator that is not the metric: the contact stage that
// sets objects onto their support, the gauge that anchors the result on the
// table, and the start arrangements.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "spatialrel/scene.hpp"

namespace spatialrel::imitation {

// Lowers the objects of `scene` straight down (translations in z only): the
// object whose lowest point is lower first, onto the table (z = table_z);
// then the other onto the table or onto the first object, whichever it meets
// first. The first object is seen as a height field: in each cell of a
// horizontal grid (side `cell`) the highest of its points; an empty cell next
// to occupied ones takes their highest, so that sampling gaps do not let
// points fall through. Points of the
// moving object that lie below the height field
// are beside or under the other object (a side contact, a handle), not over
// it, and do not rest on it. `fixed_object` (0, 1 or -1 for none) does not
// move; it is the first.
void settle(Scene* scene, double table_z, double cell, int fixed_object = -1);

// The gauge of the result: the metric sees neither a common translation nor
// a common scale of the scene, so the optimiser's common drift is removed -
// both objects move so that `anchor_object`'s centroid keeps the horizontal
// position it has in `initial` and the lowest point lies at `table_z`.
void anchor(Scene* scene, const Scene& initial, int anchor_object, double table_z);

struct StartArrangement {
  std::string name;
  std::array<Pose, 2> poses;
};

// Candidate starts for `test` (see ImitationOptions::starts): the given
// arrangement, then each object lowered onto the other (centred, over its
// corner, tilted by 20 degrees), object 1 touching, 4 `gap`s beside and
// leaning on object 0, and object 0 leaning on object 1, along +x, -x, +y,
// -y. Every candidate but "given" is settled (touching and leaning ones slid
// into contact); candidates that coincide with an earlier one are dropped.
// `steep_leans_deg`: further leaning arrangements at these tilts (the
// feasible imitation adds 35 degrees: a squat object leaning by 20 degrees
// has its centroid over its own base and rights itself in the drop).
std::vector<StartArrangement> start_arrangements(const Scene& test, double table_z, double gap,
                                                 double cell, const std::vector<double>& steep_leans_deg = {});

// Lowest z over both objects in their poses.
double lowest_point(const Scene& scene);

}  // namespace spatialrel::imitation
