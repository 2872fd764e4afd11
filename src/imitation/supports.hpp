// What rests on what (docs/method.md §11, "Roles"): the imitation keeps the
// reference's supports - an object that rests on the other object in the
// reference rests on it in the result, and where both stand on the table
// both stay there (Filters::keep_supports). This is the reference's
// geometry, not a relation: the metric still decides how the object rests
// (on top, at a corner, inside, leaning inside; beside, leaning on it).
#pragma once

#include "spatialrel/scene.hpp"

namespace spatialrel::imitation {

// A resting object when the supports are not asked for (the candidates and
// the settling take every kind of placement).
inline constexpr int kAnySupport = -2;

// 0 or 1: that object rests on the other; -1: neither does (both stand on
// the table). Object a rests on object b when the centre of a's bottom (its
// points within 2 mm of its lowest) lies within b's horizontal bounding
// box, a's lowest point is not below b's (by more than 1 mm), and b carries
// it: lifted more than 2.5 mm above the table, a has points of b below its
// bottom within 1 cm horizontally of it; at the table's level, a point of b
// as low lies within 5 mm of its bottom's centre (a tray's floor of one
// sheet of points). Where each rests so on the other, the higher one, or of
// two level ones the one of the smaller footprint. Scenes are in metres
// (docs/method.md §11, "Supports").
int resting_object(const Scene& scene);

// 0 or 1: where both stand on the table, that object leans on the other -
// the other holds it up: its centroid (xy) lies more than 5 mm outside the
// convex hull of its ground contacts (its points within 2 mm of the
// table), and it comes within 1 cm of the other; -1: neither does, or both.
// An object on a face has its centroid over that face; one resting on an
// edge or a rim, tilted, has it beside the edge, where only the other keeps
// it from falling (docs/method.md §11, "Supports").
int leaning_object(const Scene& scene);

}  // namespace spatialrel::imitation
