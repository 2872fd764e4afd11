// assess_feasibility: the whole check and the Bullet simulation
// alone, on a stable stack of two boxes and a can in a bowl, at the default
// step (1/120 s) and at 1/240 s, and at 8 and 12 cells per axis. The
// counters report the simulated time (the simulation stops once both
// objects rest) and the boxes of the compounds.
#include <benchmark/benchmark.h>

#include "spatialrel/feasibility.hpp"
#include "spatialrel/io.hpp"
#include "synth/catalog.hpp"

namespace {

using namespace spatialrel;

ObjectCloud sampled(const TriangleMesh& mesh) {
  ObjectCloud o;
  o.name = "object";
  o.points = sample_surface(mesh, 0.003, 1);
  return o;
}

// Bounding-box bottom centre at (x, y, bottom).
Pose at(const ObjectCloud& o, double x, double y, double bottom) {
  const Eigen::Vector3d lo = o.points.cast<double>().rowwise().minCoeff();
  const Eigen::Vector3d hi = o.points.cast<double>().rowwise().maxCoeff();
  Pose p;
  p.translation = Eigen::Vector3d(x - 0.5 * (lo.x() + hi.x()), y - 0.5 * (lo.y() + hi.y()), bottom - lo.z());
  return p;
}

Scene scene(int which) {
  Scene s;
  if (which == 0) {
    s.objects = {sampled(synth::make_box({0.2, 0.2, 0.1})), sampled(synth::make_box({0.08, 0.08, 0.08}))};
    s.poses = {at(s.objects[0], 0, 0, 0), at(s.objects[1], 0.03, -0.02, 0.1005)};
  } else {
    s.objects = {sampled(load_mesh(SPATIALREL_SOURCE_DIR "/data/objects/bowl.obj")),
                 sampled(load_mesh(SPATIALREL_SOURCE_DIR "/data/objects/can.obj"))};
    s.poses = {at(s.objects[0], 0, 0, 0), at(s.objects[1], 0, 0, 0.0045)};
  }
  return s;
}

// Arguments: scene (0 stack, 1 can in bowl), 1 / time step, cells per axis.
void BM_Feasibility(benchmark::State& state) {
  const Scene s = scene(static_cast<int>(state.range(0)));
  FeasibilityOptions o;
  o.time_step = 1.0 / static_cast<double>(state.range(1));
  o.max_cells_per_axis = static_cast<int>(state.range(2));
  FeasibilitySummary r;
  double simulation = 0;
  for (auto _ : state) {
    r = assess_feasibility(s, o);
    simulation += r.simulation_wall_seconds;
    benchmark::DoNotOptimize(r.feasible);
  }
  state.counters["sim_ms"] = 1000 * simulation / static_cast<double>(state.iterations());
  state.counters["simulated_s"] = r.simulated_seconds;
  state.counters["boxes"] = r.shape_boxes[0] + r.shape_boxes[1];
  state.counters["feasible"] = r.feasible;
}
BENCHMARK(BM_Feasibility)
    ->ArgsProduct({{0, 1}, {120, 240}, {8, 12}})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(0.5);

}  // namespace

BENCHMARK_MAIN();
