// The gauge of the imitator's result (docs/method.md §10, §11). The
// metric is blind to a common translation of both objects (the projection
// centres the scene) and, trained on scenes turned about the vertical at
// random, nearly blind to a common turn about it. Both are fixed here so
// that a robot moves as little as the relation needs: one object keeps its
// horizontal place, the lowest point rests on the table, and the scene is
// turned so that the other object lies in the reference's direction.
#pragma once

#include "spatialrel/scene.hpp"

namespace spatialrel::imitation {

// Both objects move so that `anchor_object`'s centroid keeps the horizontal
// position it has in `initial` and the scene's lowest point lies at
// `table_z`.
void anchor(Scene* scene, const Scene& initial, int anchor_object, double table_z);

// The object of `scene` whose centroid moved less (horizontally) from
// `initial`: the one a robot leaves in place.
int least_moved(const Scene& scene, const Scene& initial);

// Turns the whole scene about the vertical through `anchor_object`'s
// centroid by the angle that takes the horizontal direction from that
// object's centroid to the other's onto the same direction in `reference`.
// Nothing is turned (false) when either offset is shorter than `min_share`
// of the anchor object's largest horizontal half extent: an object centred
// on or in another has no direction to keep.
bool align_direction(Scene* scene, const Scene& reference, int anchor_object, double min_share = 0.25);

}  // namespace spatialrel::imitation
