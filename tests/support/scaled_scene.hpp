// A scene with every coordinate multiplied by one factor: the same scene
// written in another unit (x 1000: millimetres read as metres).
#pragma once

#include "spatialrel/scene.hpp"

namespace spatialrel::testing {

inline Scene scaled(Scene s, double factor) {
  for (Pose& p : s.poses) p.translation *= factor;
  for (ObjectCloud& o : s.objects) o.points *= static_cast<float>(factor);
  return s;
}

}  // namespace spatialrel::testing
