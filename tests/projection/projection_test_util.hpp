// Scene builders and small helpers shared by the projection tests.
#pragma once

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "spatialrel/projection.hpp"
#include "spatialrel/scene.hpp"

namespace spatialrel::testing {

// A std::vector of image values as the Eigen vector Projector::backward takes.
inline Eigen::Map<const Eigen::VectorXf> as_vector(const std::vector<float>& v) {
  return Eigen::Map<const Eigen::VectorXf>(v.data(), static_cast<Eigen::Index>(v.size()));
}


// Points of a solid axis-aligned box on a regular grid of `step`.
inline Eigen::Matrix3Xf solid_box(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, float step) {
  const Eigen::Array3i n = (((hi - lo) / step).array().round().cast<int>() + 1).max(1);
  Eigen::Matrix3Xf pts(3, n.prod());
  Eigen::Index k = 0;
  for (int i = 0; i < n[0]; ++i)
    for (int j = 0; j < n[1]; ++j)
      for (int l = 0; l < n[2]; ++l)
        pts.col(k++) = lo + Eigen::Vector3f(i, j, l) * step;
  return pts;
}

// Points on the surface of an axis-aligned box, sampled on a grid of `step`.
inline Eigen::Matrix3Xf box_surface(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, float step) {
  std::vector<Eigen::Vector3f> out;
  const Eigen::Array3i n = (((hi - lo) / step).array().round().cast<int>() + 1).max(2);
  for (int i = 0; i < n[0]; ++i)
    for (int j = 0; j < n[1]; ++j)
      for (int l = 0; l < n[2]; ++l) {
        if (i == 0 || j == 0 || l == 0 || i == n[0] - 1 || j == n[1] - 1 || l == n[2] - 1) {
          const Eigen::Vector3f f(float(i) / (n[0] - 1), float(j) / (n[1] - 1), float(l) / (n[2] - 1));
          out.push_back(lo + (hi - lo).cwiseProduct(f));
        }
      }
  Eigen::Matrix3Xf pts(3, static_cast<Eigen::Index>(out.size()));
  for (std::size_t k = 0; k < out.size(); ++k) pts.col(static_cast<Eigen::Index>(k)) = out[k];
  return pts;
}

// A scene whose objects are given in the world frame, each object's frame at
// its centroid (so rotations turn it about its centre).
inline Scene scene_from_world(const Eigen::Matrix3Xf& a, const Eigen::Matrix3Xf& b) {
  Scene s;
  const Eigen::Matrix3Xf* src[2] = {&a, &b};
  for (int i = 0; i < 2; ++i) {
    const Eigen::Vector3f c = src[i]->rowwise().mean();
    s.objects[i].name = i == 0 ? "a" : "b";
    s.objects[i].points = src[i]->colwise() - c;
    s.poses[i].translation = c.cast<double>();
  }
  return s;
}

// Mean (row, col) and mean value over the non-empty pixels of one channel.
struct ChannelStats {
  double row = 0, col = 0, value = 0;
  int pixels = 0;
};
inline ChannelStats channel_stats(const Projection& p, int channel) {
  ChannelStats s;
  const int H = p.resolution();
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < H; ++c) {
      const float v = p.at(channel, r, c);
      if (v > 0) {
        s.row += r;
        s.col += c;
        s.value += v;
        ++s.pixels;
      }
    }
  if (s.pixels) {
    s.row /= s.pixels;
    s.col /= s.pixels;
    s.value /= s.pixels;
  }
  return s;
}

}  // namespace spatialrel::testing
