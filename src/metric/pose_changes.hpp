// Changes of the placed object's pose within a relation (docs/method.md §6,
// "Pose contrasts"): upside down, on a side, turned 45 degrees against the
// other object, farther away. Training contrasts them
// (TrainingOptions::pose_contrast_probability) and the ranking benchmark
// checks that the metric tells them apart (RankingSummary::pose_checks).
#pragma once

#include "core/random.hpp"
#include "spatialrel/relation.hpp"
#include "spatialrel/scene.hpp"

namespace spatialrel::metric {

enum class PoseChange { kUpsideDown = 0, kOnSide = 1, kTurned = 2, kFarther = 3 };
constexpr int kNumPoseChanges = 4;

const char* pose_change_name(PoseChange change);  // "upside down", ...

// The changes a relation allows, one bit per PoseChange: on_top and
// on_top_corner the first three, touching those and next_to all four; the
// others (in a cavity, leaning) none.
unsigned pose_changes_of(Relation relation);
// Whether the placed object of `relation` stands beside the other (next_to,
// touching): a change keeps its gap along their horizontal offset.
bool stands_beside(Relation relation);

// The object whose pose a change moves: the non-base one (base 0 or 1), or
// where the relation has no base (-1) the one with the smaller bounding box.
int placed_object(int base, const Scene& scene);

// Whether kTurned applies: both objects upright (z axis within 10 degrees
// of vertical) and neither round (the bounding rectangle of its own-frame
// footprint changes by more than 10 % when turned by 45 degrees).
bool can_turn(const Scene& scene, int placed);

// Whether `change` makes object `placed` look different at all: its
// own-frame points turned by pi (kUpsideDown) or pi/2 (kOnSide) about its x
// axis must differ from themselves, under every turn about its z axis by a
// multiple of 15 degrees, by a mean nearest-point distance (both ways, of
// 128 points to 1,536, to spare time in training) above
// 3 % of its largest side. A box or a can upside down, a cube on a side are
// the same shape: a contrast of them would ask the metric to tell a scene
// from itself. kTurned (can_turn) and kFarther always do.
bool change_is_visible(const Scene& scene, int placed, PoseChange change);

// Sets the relative yaw (heading of `placed` minus the other's, frames' x
// axes) to 0 or 180 degrees at random: the unchanged scene of a kTurned
// contrast.
void square_yaw(Scene* scene, int placed, bool beside, core::Random& rng);

// Applies `change` to object `placed`: turned about its centroid (about a
// horizontal axis of random direction for kUpsideDown and kOnSide; to a
// relative yaw of 45 or 225 degrees for kTurned), set back on its support
// (its lowest point at its old height) and, `beside`, back at its gap from
// the other object along their horizontal centroid offset; kFarther moves it
// U(5, 10) cm farther along that offset.
void change_pose(Scene* scene, int placed, PoseChange change, bool beside, core::Random& rng);

}  // namespace spatialrel::metric
