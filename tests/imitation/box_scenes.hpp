// Scenes of boxes for the imitator's tests: a 20 x 20 x 10 cm base box with
// a small box beside it, on it, or in it (the base then open at the top).
#pragma once

#include <Eigen/Core>

#include "projection/projection_test_util.hpp"
#include "support/fixtures.hpp"

namespace spatialrel::testing {

// A box's surface without its top face: an open container.
inline Eigen::Matrix3Xf open_box(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, float step) {
  const Eigen::Matrix3Xf all = box_surface(lo, hi, step);
  Eigen::Matrix3Xf out(3, all.cols());
  Eigen::Index n = 0;
  for (Eigen::Index i = 0; i < all.cols(); ++i)
    if (all(2, i) < hi.z() - 1e-6f) out.col(n++) = all.col(i);
  return out.leftCols(n);
}

inline const Eigen::Vector3f kBaseLo(0, 0, 0), kBaseHi(0.2f, 0.2f, 0.1f);

inline Scene side_by_side() {
  return scene_from_world(box_surface(kBaseLo, kBaseHi, 0.005f),
                          box_surface({0.25f, 0.06f, 0}, {0.33f, 0.14f, 0.08f}, 0.005f));
}
inline Scene stacked() {
  return scene_from_world(box_surface(kBaseLo, kBaseHi, 0.005f),
                          box_surface({0.06f, 0.06f, 0.1f}, {0.14f, 0.14f, 0.18f}, 0.005f));
}
inline Scene inside() {
  return scene_from_world(open_box(kBaseLo, kBaseHi, 0.005f),
                          box_surface({0.06f, 0.06f, 0.0f}, {0.14f, 0.14f, 0.08f}, 0.005f));
}

}  // namespace spatialrel::testing
