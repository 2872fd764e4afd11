// Relations that no class names: one object placed relative to another by a
// turn, an up state and a gap ("a bowl upside down on a box", "a can 10 cm
// in front of a box, turned 45 degrees"), the continuous spectrum of
// relations the paper's metric is meant to generalise over (Sec. I, V-C).
// The generator's seven classes are points of it; compose_relation makes
// any other, and the imitation benchmark's "beyond" set is made of them,
// judged by the relative pose (compare_relative_poses in relation.hpp).
//
// Frames. Each object is given in its own frame with z up (the frame
// compare_relative_poses reads its up axis from). Object 0 (the base or the
// neighbour) stays at the identity pose with its box's bottom centre at the
// origin; object 1 (the placed object) is turned and set on object 0's top
// or beside it on the table (z = object 0's lowest point). Lengths in
// metres.
#pragma once

#include <string>

#include "spatialrel/relation.hpp"
#include "spatialrel/scene.hpp"

namespace spatialrel {

struct ContinuousRelation {
  enum class Support {
    kOnTop,   // object 1 over the centre of object 0's box, resting on its highest point
    kBeside,  // object 1 on the table beside object 0, `gap` apart along `direction_deg`
  };
  Support support = Support::kBeside;
  // Object 1's up state: upright, upside down (half a turn about its x
  // axis) or on its side (a quarter turn about its y axis).
  enum class Up { kUpright, kUpsideDown, kOnSide };
  Up up = Up::kUpright;
  // Object 1's turn about the vertical relative to object 0 (degrees), after
  // the up state.
  double yaw_deg = 0.0;
  // Beside: the horizontal direction from object 0 to object 1 (degrees; 0
  // along +x, 90 along +y) and the gap between the objects' extremes along
  // it (m; 0: touching).
  double direction_deg = 0.0;
  double gap = 0.0;

  // The relation in words: "upside down on", "turned 45 deg on", "10 cm at
  // 270 deg of", "on its side 5 cm at 0 deg of, turned 45 deg".
  std::string name() const;
  // The pose tolerances it is judged by: a gap within 2 cm, each up axis
  // within 40 degrees, the direction within 20 degrees, and the turn within
  // 15 degrees (modulo half a turn, under which a box looks the same) when
  // yaw_deg is not a multiple of 180 - otherwise any turn.
  RelativePoseTolerances tolerances() const;
  // Finite angles, 0 <= gap <= 1 m, and no gap on top.
  bool IsValid(std::string* why) const;
};

// The scene of `relation` with `base` as object 0 and `placed` as object 1.
// Each cloud is first put into the frame above: its points shifted so that
// its bounding box's bottom centre is the origin. Throws OptionsError for an
// invalid relation and DataError (naming the object) for an empty or
// non-finite cloud.
Scene compose_relation(const ObjectCloud& base, const ObjectCloud& placed, const ContinuousRelation& relation);

// Parses "on" or "beside" followed by comma-separated settings: up=upright|
// upside-down|side, yaw=DEG, direction=DEG, gap=M (e.g.
// "beside,gap=0.1,direction=270,yaw=45"). Throws OptionsError naming the
// part it cannot read.
ContinuousRelation parse_continuous_relation(const std::string& text);

}  // namespace spatialrel
