// Clouds for the perception tests: flat squares, boxes on a table patch,
// and the generator's scenes rendered by the depth camera.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "spatialrel/io.hpp"
#include "spatialrel/perception.hpp"
#include "spatialrel/scene.hpp"
#include "synth/catalog.hpp"

namespace spatialrel::testing {

// A square of side `side` in the plane z = 0 of its frame, sampled on a grid.
inline Eigen::Matrix3Xf square(double side, double spacing) {
  const int m = static_cast<int>(side / spacing) + 1;
  Eigen::Matrix3Xf p(3, m * m);
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < m; ++j) {
      p.col(i * m + j) = Eigen::Vector3f(static_cast<float>(-0.5 * side + i * spacing),
                                         static_cast<float>(-0.5 * side + j * spacing), 0.0f);
    }
  }
  return p;
}

// The surface of a box standing on z = 0 at (x, y), without its bottom.
inline Eigen::Matrix3Xf box_on_table(const Eigen::Vector3d& size, double x, double y, std::uint64_t seed) {
  Eigen::Matrix3Xf p = sample_surface(synth::make_box(size), 0.003, seed);
  p.colwise() += Eigen::Vector3f(static_cast<float>(x), static_cast<float>(y), static_cast<float>(0.5 * size.z()));
  std::vector<int> keep;
  for (Eigen::Index i = 0; i < p.cols(); ++i) {
    if (p(2, i) > 1e-4f) keep.push_back(static_cast<int>(i));
  }
  Eigen::Matrix3Xf out(3, static_cast<Eigen::Index>(keep.size()));
  for (std::size_t k = 0; k < keep.size(); ++k) out.col(static_cast<Eigen::Index>(k)) = p.col(keep[k]);
  return out;
}

// A 60 x 60 cm table patch at z = 0 and the given clouds on it.
inline Eigen::Matrix3Xf table_with(const std::vector<Eigen::Matrix3Xf>& objects, double side = 0.6) {
  const Eigen::Matrix3Xf table = square(side, 0.004);
  Eigen::Index n = table.cols();
  for (const auto& o : objects) n += o.cols();
  Eigen::Matrix3Xf all(3, n);
  all.leftCols(table.cols()) = table;
  Eigen::Index at = table.cols();
  for (const auto& o : objects) {
    all.middleCols(at, o.cols()) = o;
    at += o.cols();
  }
  return all;
}

// Two boxes on the table at z = 0 of the world: 12 x 10 x 14 cm at x = 0.1,
// 6 x 6 x 7 cm at x = -0.1.
inline Scene two_boxes() {
  Scene s;
  s.objects[0].points = box_on_table({0.12, 0.1, 0.14}, 0.1, 0.0, 1);
  s.objects[1].points = box_on_table({0.06, 0.06, 0.07}, -0.1, 0.02, 2);
  return s;
}

// A camera on -y looking along +y (world -x on the image's left).
inline CameraOptions from_minus_y() {
  CameraOptions c;
  c.min_azimuth_deg = c.max_azimuth_deg = -90.0;
  return c;
}

// A scan of the big box alone: two_boxes() seen from -y without the points
// of the small one.
inline Scan one_box_scan() {
  const Scan both = render_view(two_boxes(), from_minus_y(), 5);
  Scan one = both;
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < both.size(); ++i) {
    if (both.labels[static_cast<std::size_t>(i)] != 1) keep.push_back(i);
  }
  one.points.resize(3, static_cast<Eigen::Index>(keep.size()));
  one.labels.clear();
  one.pixels.clear();
  for (std::size_t k = 0; k < keep.size(); ++k) {
    one.points.col(static_cast<Eigen::Index>(k)) = both.points.col(keep[k]);
    one.labels.push_back(both.labels[static_cast<std::size_t>(keep[k])]);
    one.pixels.push_back(both.pixels[static_cast<std::size_t>(keep[k])]);
  }
  return one;
}

}  // namespace spatialrel::testing
