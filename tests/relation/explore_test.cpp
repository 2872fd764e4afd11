#include <chrono>
#include <iostream>
#include <gtest/gtest.h>
#include "relation/scenes.hpp"
#include "spatialrel/relation.hpp"

namespace spatialrel {
namespace {
using namespace testing;

void show(const char* what, const Eigen::Matrix3Xf& a, const Eigen::Matrix3Xf& b, bool full = false) {
  const RelationReport r = judge_relation(a, b);
  std::cout << what << " [" << a.cols() << "," << b.cols() << "]: " << r.BriefReport() << " | gap " << r.surface_gap
            << " min " << r.min_distance << " | " << r.plausibility.BriefReport() << "\n";
  if (full) std::cout << r.FullReport();
}

TEST(Explore, Timing) {
  const TriangleMesh can = bundled("can.obj");
  const TriangleMesh block = synth::make_box({0.2, 0.2, 0.1});
  for (double s : {0.001, 0.003, 0.006}) {
    auto t0 = std::chrono::steady_clock::now();
    auto a = place(block, s, {0, 0}, 0); auto b = place(can, s, {0, 0}, 0.1005, Eigen::Matrix3d::Identity(), 2);
    auto t1 = std::chrono::steady_clock::now();
    const RelationReport r = judge_relation(a, b);
    auto t2 = std::chrono::steady_clock::now();
    std::cout << s << " sample " << std::chrono::duration<double>(t1 - t0).count() << " judge " << std::chrono::duration<double>(t2 - t1).count() << " spacing " << r.objects[0].spacing << " " << r.objects[1].spacing << " voxel? " << "\n";
  }
}

TEST(Explore, Scenes) {
  const TriangleMesh can = bundled("can.obj"), boxm = bundled("box.obj"), bowl = bundled("bowl.obj");
  const TriangleMesh block = synth::make_box({0.2, 0.2, 0.1});
  const TriangleMesh tall = synth::make_box({0.2, 0.14, 0.25});
  const TriangleMesh post = synth::make_box({0.06, 0.06, 0.12});
  const TriangleMesh cube = synth::make_box({0.08, 0.08, 0.08});
  for (double s : {0.001, 0.003, 0.006}) {
    std::cout << "---- spacing " << s << "\n";
    show("can on block", place(block, s, {0, 0}, 0), place(can, s, {0, 0}, 0.1005, Eigen::Matrix3d::Identity(), 2));
    show("post touching block", place(block, s, {0, 0}, 0), place(post, s, {0.1 + 0.0005 + 0.03, 0.02}, 0));
    show("can touching block", place(block, s, {0, 0}, 0), place(can, s, {0.1 + 0.0005 + 0.033, 0.02}, 0));
    show("post 8mm from block", place(block, s, {0, 0}, 0), place(post, s, {0.1 + 0.008 + 0.03, 0.02}, 0));
    show("can 8mm from block", place(block, s, {0, 0}, 0), place(can, s, {0.1 + 0.008 + 0.033, 0.02}, 0));
    {
      const double t = 25;
      const Eigen::Matrix3d r = about_y(-t);
      const Eigen::Vector3d size(0.04, 0.04, 0.2);
      const double half_left = 0.5 * (size.x() * std::cos(t * M_PI / 180) + size.z() * std::sin(t * M_PI / 180));
      show("leaning box", place(tall, s, {0, 0}, 0), place(synth::make_box(size), s, {0.1 + 0.0005 + half_left, 0}, 0, r));
    }
    show("can sunk into block", place(block, s, {0, 0}, 0), place(can, s, {0, 0}, 0.04));
    show("can sunk into box.obj", place(boxm, s, {0, 0}, 0), place(can, s, {0, 0}, 0.03));
    show("can in bowl", place(bowl, s, {0, 0}, 0), place(can, s, {0, 0}, 0.0045));
    show("cube on edge", place(cube, s, {0, 0}, 0, about_x(45)), place(block, s, {0.5, 0}, 0));
    show("floating cube", place(cube, s, {0, 0}, 0.03), place(block, s, {0.3, 0}, 0));
    show("boxes overlap 2cm", place(block, s, {0, 0}, 0), place(post, s, {0.1 - 0.02 + 0.03, 0}, 0));
    show("stack", place(block, s, {0, 0}, 0), place(cube, s, {0.02, 0}, 0.1005));
  }
}

}  // namespace
}  // namespace spatialrel

#include <chrono>
#include "spatialrel/dataset.hpp"
#include "spatialrel/synth.hpp"
#include "synth/test_util.hpp"
namespace spatialrel {
namespace {
TEST(Explore, GeneratedPlausible) {
  SynthOptions o;
  o.seed = 11;
  o.num_scenes = 140;
  o.num_splits = 2;
  o.write_examples = false;
  const testing::TempDir dir("explore");
  generate_dataset(dir.path(), o);
  DatasetLoadOptions lo;
  lo.num_splits = 2;
  const Dataset d = load_dataset(dir.path(), lo);
  int plausible = 0;
  double total = 0;
  for (std::size_t i = 0; i < d.scenes.size(); ++i) {
    const Scene s = d.make_scene(i);
    auto t0 = std::chrono::steady_clock::now();
    const RelationReport r = judge_relation(s);
    total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    plausible += r.plausibility.plausible;
    if (!r.plausibility.plausible) {
      const Eigen::Matrix3Xf a = s.world_points(0), b = s.world_points(1);
      const double cz = a.row(2).mean();
      double best = 1e9; Eigen::Vector3f at;
      for (int k = 0; k < a.cols(); ++k) { if (a(2,k) < cz) continue; for (int l = 0; l < b.cols(); ++l) { double d = (a.col(k)-b.col(l)).norm(); if (d < best) { best = d; at = a.col(k);} } }
      std::cout << "upper nearest " << best << " at " << at.transpose() << " centroid z " << cz << " spacing " << r.objects[0].spacing << " " << r.objects[1].spacing << "\n";
    }
    if (!r.plausibility.plausible) std::cout << d.scenes[i].name << " " << relation_name(r.relation) << ": " << r.plausibility.FullReport() << "\n";
  }
  std::cout << plausible << " of " << d.scenes.size() << " plausible; oracle " << 1000 * total / d.scenes.size() << " ms per scene\n";
}
}  // namespace
}  // namespace spatialrel
