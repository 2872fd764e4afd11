// How far an object's cloud is from itself turned about its centroid: the
// mean nearest-point distance, both ways, of 128 points spread through the
// cloud to 1,536 (the surface sample's spacing stays well below the
// thresholds it is compared with). 0 for a turn under which the shape is
// the same (a box upside down, a can about its axis).
#pragma once

#include <Eigen/Core>

namespace spatialrel::core {

class SelfMatch {
 public:
  // `points`: the object's cloud in its own frame (at least one point);
  // `probes` and `surface`: the sample sizes (fewer for a quick look).
  explicit SelfMatch(const Eigen::Matrix3Xf& points, Eigen::Index probes = 128, Eigen::Index surface = 1536);
  // The mean nearest-point distance between the cloud and itself turned by
  // `turn` (an own-frame rotation) about its centroid, in the cloud's units.
  float mismatch(const Eigen::Matrix3f& turn) const;
  // The cloud's largest side.
  float side() const { return side_; }

 private:
  Eigen::Matrix3Xf probes_, surface_;  // centred on the centroid
  float side_ = 0;
};

}  // namespace spatialrel::core
