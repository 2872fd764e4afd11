#include <iostream>
#include <gtest/gtest.h>
#include "spatialrel/io.hpp"
#include "spatialrel/relation.hpp"
#include "support/fixtures.hpp"
#include "synth/catalog.hpp"

namespace spatialrel {
namespace {

Eigen::Matrix3Xf sample(const TriangleMesh& m, double spacing, const Eigen::Vector3d& at, int seed) {
  return sample_surface(m, spacing, seed).colwise() + at.cast<float>();
}

TEST(Density, Explore) {
  const TriangleMesh can = load_mesh(testing::source_path("data/objects/can.obj"));
  const TriangleMesh block = synth::make_box({0.2, 0.2, 0.1});
  for (double s : {0.001, 0.003, 0.006}) {
    auto b = sample(block, s, {0, 0, 0.05}, 1);
    auto c = sample(can, s, {0, 0, 0.1005}, 2);
    auto r = judge_relation(b, c);
    std::cout << s << " " << b.cols() << " " << c.cols() << " " << r.BriefReport() << "\n";
  }
  const double sb = std::sqrt(block.surface_area() / 4000), sc = std::sqrt(can.surface_area() / 4000);
  auto b = sample(block, sb, {0, 0, 0.05}, 1);
  auto c = sample(can, sc, {0, 0, 0.1005}, 2);
  std::cout << sb << " " << sc << " " << judge_relation(b, c).BriefReport() << "\n";
}

}  // namespace
}  // namespace spatialrel
