// Speed and memory of the metric network G_W (the paper's network at
// 100 x 100 unless SPATIALREL_BENCH_RESOLUTION says otherwise), the four
// figures bench/torch_reference.py measures for PyTorch, each in both
// precisions (P = fp32 or bf16):
//   forward/P/1, forward/P/64   inference, ms per scene
//   train_step/P/32             32 triplets (96 scenes): forward, backward, SGD update
//   imitation_step/P            batch 1: forward + gradient w.r.t. the input images
//   amx_peak                    the AMX ceiling: TDPBF16PS on register-resident
//                               tiles on every OpenMP thread (AMX machines only)
// Counters: ms_per_scene (or ms_per_step), GFLOP/s of the useful work, and
// peak_rss_MiB of the process so far (run one benchmark per process, e.g.
// --benchmark_filter=^forward/bf16/1/, for per-task peaks). The label is
// the kernel set that ran (bf16 falls back to fp32 without AMX).
#include <benchmark/benchmark.h>
#include <omp.h>
#include <sys/resource.h>

#include <cstdlib>
#include <random>

#include "nn/kernels.hpp"
#include "spatialrel/network.hpp"
#include "spatialrel/optimizer.hpp"

#ifdef SPATIALREL_BENCH_AMX_PEAK
namespace spatialrel_bench {
double amx_peak_flops(long reps, int threads);
}
#endif

namespace {

using spatialrel::ForwardTape;
using spatialrel::Network;
using spatialrel::NetworkArchitecture;
using spatialrel::Precision;

NetworkArchitecture bench_architecture() {
  const char* r = std::getenv("SPATIALREL_BENCH_RESOLUTION");
  return NetworkArchitecture::Paper(r != nullptr ? std::atoi(r) : 100);
}

const Network& bench_network() {
  static const Network net(bench_architecture(), 1);
  return net;
}

Eigen::MatrixXf random_scenes(int n) {
  const NetworkArchitecture a = bench_architecture();
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0, 1);
  Eigen::MatrixXf s(a.input_size(), n);
  for (Eigen::Index i = 0; i < s.size(); ++i) s.data()[i] = u(rng) < 0.3f ? 100 + 98 * u(rng) : 0;
  return s;
}

double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;  // Linux reports KiB
}

// FLOPs of one conv layer stack over all views, and of the first conv.
double first_conv_flops() {
  const NetworkArchitecture a = bench_architecture();
  NetworkArchitecture first = a;
  first.view_layers = {a.view_layers.front()};
  first.fusion_layers = {spatialrel::LayerSpec::Dense(1)};
  return first.forward_flops() - 2.0 * first.embedding_size();
}

void set_counters(benchmark::State& state, double scenes_per_iter, double flops_per_iter,
                  const char* per, Precision precision) {
  const double iters = static_cast<double>(state.iterations());
  state.counters[per] = benchmark::Counter(iters * scenes_per_iter * 1e-3,
                                           benchmark::Counter::kIsRate |
                                               benchmark::Counter::kInvert);
  state.counters["GFLOP/s"] =
      benchmark::Counter(iters * flops_per_iter * 1e-9, benchmark::Counter::kIsRate);
  state.counters["peak_rss_MiB"] = peak_rss_mib();
  state.SetLabel(Network::kernel_isa(precision));
}

void forward(benchmark::State& state, Precision precision) {
  const Network& net = bench_network();
  const int batch = static_cast<int>(state.range(0));
  const Eigen::MatrixXf scenes = random_scenes(batch);
  for (auto _ : state) benchmark::DoNotOptimize(net.embed(scenes, precision));
  set_counters(state, batch, batch * net.architecture().forward_flops(), "ms_per_scene", precision);
}
BENCHMARK_CAPTURE(forward, fp32, Precision::kFp32)->Arg(1)->Arg(64)
    ->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK_CAPTURE(forward, bf16, Precision::kBf16)->Arg(1)->Arg(64)
    ->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

void train_step(benchmark::State& state, Precision precision) {
  Network net = bench_network();
  const int triplets = static_cast<int>(state.range(0));
  const Eigen::MatrixXf scenes = random_scenes(3 * triplets);
  // The loop repeats one batch: at the default rate (1e-3) the paper's
  // loss then diverges within about eight steps in either precision (the
  // weights become non-finite and set_parameters refuses them). A small
  // rate keeps the weights finite; a step does the same work at any rate.
  spatialrel::OptimizerOptions oo;
  oo.learning_rate = 1e-5;
  spatialrel::Optimizer opt(oo, net.parameter_count());
  spatialrel::TrainStepOptions to;
  to.precision = precision;
  std::uint64_t seed = 0;
  ForwardTape workspace;  // a trainer keeps one across steps
  for (auto _ : state) spatialrel::train_step(scenes, to, ++seed, &net, &opt, &workspace);
  // forward + weight gradients (as many FLOPs as the forward pass) + input
  // gradients of every layer but the first.
  const double fwd = net.architecture().forward_flops();
  set_counters(state, 3.0 * triplets, 3.0 * triplets * (3 * fwd - first_conv_flops()),
               "ms_per_scene", precision);
}
BENCHMARK_CAPTURE(train_step, fp32, Precision::kFp32)->Arg(32)
    ->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(5.0);
BENCHMARK_CAPTURE(train_step, bf16, Precision::kBf16)->Arg(32)
    ->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(5.0);

void imitation_step(benchmark::State& state, Precision precision) {
  const Network& net = bench_network();
  const Eigen::MatrixXf scene = random_scenes(1);
  const Eigen::VectorXf reference = Eigen::VectorXf::Random(net.architecture().embedding_size());
  ForwardTape tape;  // the imitator keeps one across its steps
  for (auto _ : state) {
    const Eigen::MatrixXf e = net.embed(scene, &tape, precision);
    const Eigen::VectorXf diff = e.col(0) - reference;
    const Eigen::MatrixXf grad = net.input_gradient(tape, diff / diff.norm());
    benchmark::DoNotOptimize(grad.data());
  }
  set_counters(state, 1, 2 * net.architecture().forward_flops(), "ms_per_step", precision);
}
BENCHMARK_CAPTURE(imitation_step, fp32, Precision::kFp32)
    ->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK_CAPTURE(imitation_step, bf16, Precision::kBf16)
    ->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

#ifdef SPATIALREL_BENCH_AMX_PEAK
void amx_peak(benchmark::State& state) {
  if (!spatialrel::nn::cpu_supports(spatialrel::nn::Isa::kAmx)) {
    state.SkipWithError("no AMX on this machine");
    return;
  }
  const int threads = omp_get_max_threads();
  double flops = 0;
  // The best of the repetitions: other processes can only slow it down.
  for (auto _ : state) flops = std::max(flops, spatialrel_bench::amx_peak_flops(20000000, threads));
  state.counters["GFLOP/s"] = flops * 1e-9;
  state.counters["threads"] = threads;
}
BENCHMARK(amx_peak)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
#endif

}  // namespace

BENCHMARK_MAIN();
