// Projection rho, forward and backward, for a scene of 2 x 50,000 points at
// H = 100 on one core (figures: docs/results/projection.md).
// Run: build/bench/projection_bench --benchmark_counters_tabular=true
#include <random>

#include <benchmark/benchmark.h>
#include <omp.h>

#include "spatialrel/projection.hpp"

namespace {

using spatialrel::Projection;
using spatialrel::Projector;
using spatialrel::Scene;

// Points on the surfaces of two boxes (a 0.3 m box and a 0.1 m can-sized
// box on top of it), uniformly at random.
Eigen::Matrix3Xf box_cloud(const Eigen::Vector3f& size, int n, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  std::uniform_int_distribution<int> face(0, 5);
  Eigen::Matrix3Xf pts(3, n);
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3f p(u(rng), u(rng), u(rng));
    const int f = face(rng);
    p[f / 2] = (f % 2) ? 0.5f : -0.5f;
    pts.col(i) = p.cwiseProduct(size);
  }
  return pts;
}

Scene make_scene(int points_per_object) {
  std::mt19937 rng(7);
  Scene s;
  s.objects[0].points = box_cloud({0.3f, 0.2f, 0.25f}, points_per_object, rng);
  s.objects[1].points = box_cloud({0.07f, 0.07f, 0.12f}, points_per_object, rng);
  s.poses[0].translation = {0, 0, 0.125};
  s.poses[1] = spatialrel::Pose::FromAxisAngle({0.2, 0.1, 1.0}, 0.4, {0.05, 0.02, 0.31});
  return s;
}

void BM_ProjectForward(benchmark::State& state) {
  omp_set_num_threads(1);
  const Scene scene = make_scene(static_cast<int>(state.range(0)));
  const Projector projector;
  std::vector<float> out(projector.image_size());
  for (auto _ : state) {
    projector.project_images(scene, out.data());
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["points"] = 2.0 * state.range(0);
}

void BM_ProjectForwardWithTape(benchmark::State& state) {
  const Scene scene = make_scene(static_cast<int>(state.range(0)));
  const Projector projector;
  for (auto _ : state) {
    Projection p = projector.project(scene);
    benchmark::DoNotOptimize(p.images().data());
  }
  state.counters["points"] = 2.0 * state.range(0);
}

void BM_ProjectBackward(benchmark::State& state) {
  const Scene scene = make_scene(static_cast<int>(state.range(0)));
  spatialrel::ProjectionOptions o;
  o.differentiate_normalization = state.range(1) != 0;
  const Projector projector(o);
  const Projection p = projector.project(scene);
  Eigen::VectorXf grad(static_cast<Eigen::Index>(projector.image_size()));
  std::mt19937 rng(3);
  std::normal_distribution<float> n(0.0f, 1.0f);
  for (float& g : grad) g = n(rng);
  for (auto _ : state) {
    auto g = projector.backward(scene, p, grad);
    benchmark::DoNotOptimize(g.translation[0].data());
  }
  state.counters["points"] = 2.0 * state.range(0);
}

void BM_ProjectBatch(benchmark::State& state) {
  const Scene scene = make_scene(20000);
  const std::vector<Scene> scenes(64, scene);
  const Projector projector;
  std::vector<float> out(scenes.size() * projector.image_size());
  omp_set_num_threads(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    projector.project_batch(scenes, out.data());
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["scenes/s"] =
      benchmark::Counter(static_cast<double>(scenes.size()), benchmark::Counter::kIsIterationInvariantRate);
  omp_set_num_threads(1);
}

}  // namespace

BENCHMARK(BM_ProjectForward)->Arg(50000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ProjectForwardWithTape)->Arg(50000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ProjectBackward)->Args({50000, 0})->Args({50000, 1})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ProjectBatch)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
