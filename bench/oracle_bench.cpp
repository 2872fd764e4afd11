// The relation oracle on realistic scenes (two objects of 4,000 to 40,000
// points), each timed with the hand-written kd-tree and hull, with PCL's
// kd-tree, CGAL's hull, and both, in the same run (PCL's search and the
// hand-written hull live in bench/baseline/). The parts that differ are
// timed on their own too. The figures are in docs/results/oracle.md.
// Run:
//   build/bench/oracle_bench --benchmark_enable_random_interleaving=true
//       --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// (one command line; interleaving the repetitions spreads the load of a
// shared machine over both implementations).
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <Eigen/Geometry>

#include "baseline/alternatives.hpp"
#include "relation/analysis.hpp"
#include "spatialrel/io.hpp"
#include "synth/catalog.hpp"

namespace {

using spatialrel::TriangleMesh;
namespace relation = spatialrel::relation;

TriangleMesh bundled(const std::string& name) {
  return spatialrel::load_mesh(std::string(SPATIALREL_SOURCE_DIR) + "/data/objects/" + name);
}

// `mesh` sampled at `spacing`, rotated by r, lowest point at z = bottom,
// bounding-box centre at xy.
Eigen::Matrix3Xf place(const TriangleMesh& mesh, double spacing, const Eigen::Vector2d& xy, double bottom,
                       const Eigen::Matrix3d& r = Eigen::Matrix3d::Identity()) {
  const Eigen::Matrix3Xd rotated = r * mesh.vertices;
  const Eigen::Vector3d lo = rotated.rowwise().minCoeff(), hi = rotated.rowwise().maxCoeff();
  const Eigen::Vector3d shift(xy.x() - 0.5 * (lo.x() + hi.x()), xy.y() - 0.5 * (lo.y() + hi.y()), bottom - lo.z());
  const Eigen::Matrix3Xf local = spatialrel::sample_surface(mesh, spacing, 3);
  return (r.cast<float>() * local).colwise() + shift.cast<float>();
}

struct BenchScene {
  std::string name;
  Eigen::Matrix3Xf a, b;
};

std::vector<BenchScene> make_scenes() {
  const TriangleMesh can = bundled("can.obj"), bowl = bundled("bowl.obj"), box = bundled("box.obj");
  const TriangleMesh block = spatialrel::synth::make_box({0.2, 0.2, 0.1});
  const TriangleMesh tall = spatialrel::synth::make_box({0.2, 0.14, 0.25});
  const TriangleMesh post = spatialrel::synth::make_box({0.04, 0.04, 0.2});
  std::vector<BenchScene> s;
  // The reported case: 4,000 points each.
  s.push_back({"can_on_block_4000pts", place(block, std::sqrt(block.surface_area() / 4000), {0, 0}, 0),
               place(can, std::sqrt(can.surface_area() / 4000), {0, 0}, 0.1005)});
  // 40,000 + 8,000 points at 2 mm.
  s.push_back({"can_on_block_2mm", place(block, 0.002, {0, 0}, 0), place(can, 0.002, {0.01, 0}, 0.1005)});
  // 30,100 + 32,100 points at 1.5 / 1 mm.
  s.push_back({"can_in_bowl", place(bowl, 0.0015, {0, 0}, 0), place(can, 0.001, {0, 0}, 0.0045)});
  // 36,200 + 5,600 points at 2.5 mm: a 20 cm post leaning 25 degrees on a box.
  {
    const double t = 25 * M_PI / 180;
    const double half = 0.5 * (0.04 * std::cos(t) + 0.2 * std::sin(t));
    s.push_back({"post_leaning_on_box", place(tall, 0.0025, {0, 0}, 0),
                 place(post, 0.0025, {0.1 + 0.0005 + half, 0}, 0,
                       Eigen::AngleAxisd(-t, Eigen::Vector3d::UnitY()).matrix())});
  }
  // 40,000 + 15,800 points at 2 mm, 3 cm apart.
  s.push_back({"box_next_to_block", place(block, 0.002, {0, 0}, 0), place(box, 0.002, {0.1 + 0.03 + 0.08, 0}, 0)});
  // 40,000 + 8,000 points: the can sunk 6 cm into the block.
  s.push_back({"can_sunk_into_block", place(block, 0.002, {0, 0}, 0), place(can, 0.002, {0, 0}, 0.04)});
  return s;
}

const std::vector<BenchScene>& scenes() {
  static const std::vector<BenchScene> s = make_scenes();
  return s;
}

// 0: the hand-written kd-tree and hull, 1: PCL's kd-tree with the
// hand-written hull, 2: the hand-written kd-tree with CGAL's hull (the
// library's choice), 3: PCL and CGAL. 1 and 2 isolate each replacement.
constexpr int kBackends = 4;
relation::Backend backend(int which) {
  const relation::Backend lib = relation::library_backend();
  return relation::Backend{(which & 1) ? &spatialrel::bench::make_pcl_search : lib.make_search,
                           (which & 2) ? lib.convex_hull : &spatialrel::bench::monotone_chain_hull,
                           (which & 2) ? lib.signed_distance_to_hull : &spatialrel::bench::monotone_chain_signed_distance};
}
const char* backend_name(int which) {
  static const char* const names[kBackends] = {"handwritten", "pcl_kdtree", "cgal_hull", "pcl_cgal"};
  return names[which];
}

void BM_Judge(benchmark::State& state, int scene, int which) {
  const BenchScene& s = scenes()[static_cast<std::size_t>(scene)];
  const relation::Backend b = backend(which);
  const spatialrel::RelationOptions options;
  std::string label;
  for (auto _ : state) {
    const spatialrel::RelationSummary r = relation::judge_relation(b, s.a, s.b, options);
    label = spatialrel::relation_name(r.relation);
    benchmark::DoNotOptimize(r.surface_gap);
  }
  state.SetLabel(label);
  state.counters["points"] = static_cast<double>(s.a.cols() + s.b.cols());
}

// Building a search structure over the larger cloud of a scene.
void BM_BuildSearch(benchmark::State& state, int which) {
  const relation::Backend b = backend(which);
  const Eigen::Matrix3Xf& p = scenes()[1].a;
  for (auto _ : state) benchmark::DoNotOptimize(b.make_search(p));
  state.counters["points"] = static_cast<double>(p.cols());
}

// Ten nearest neighbours (the plane fits) of every point of the can in the
// block's tree.
void BM_NearestTen(benchmark::State& state, int which) {
  const relation::Backend b = backend(which);
  const auto search = b.make_search(scenes()[1].a);
  const Eigen::Matrix3Xf& q = scenes()[1].b;
  std::vector<int> idx;
  std::vector<float> d2;
  for (auto _ : state) {
    for (Eigen::Index i = 0; i < q.cols(); ++i) search->nearest_k(q.col(i), 10, &idx, &d2);
    benchmark::DoNotOptimize(d2.data());
  }
  state.counters["queries"] = benchmark::Counter(static_cast<double>(q.cols()), benchmark::Counter::kIsIterationInvariantRate);
}

// Bounded nearest-point queries (the closest-pair and contact loops).
void BM_NearestBounded(benchmark::State& state, int which) {
  const relation::Backend b = backend(which);
  const auto search = b.make_search(scenes()[1].a);
  const Eigen::Matrix3Xf& q = scenes()[1].b;
  for (auto _ : state) {
    float sum = 0;
    for (Eigen::Index i = 0; i < q.cols(); ++i) sum += search->nearest_sq(q.col(i), 0.01f * 0.01f);
    benchmark::DoNotOptimize(sum);
  }
  state.counters["queries"] = benchmark::Counter(static_cast<double>(q.cols()), benchmark::Counter::kIsIterationInvariantRate);
}

// Bounded nearest-point queries from deep inside the block (the
// penetration loop): the can sunk into it, bound 5 cm.
void BM_NearestDeep(benchmark::State& state, int which) {
  const relation::Backend b = backend(which);
  const auto search = b.make_search(scenes()[5].a);
  const Eigen::Matrix3Xf& q = scenes()[5].b;
  for (auto _ : state) {
    float sum = 0;
    for (Eigen::Index i = 0; i < q.cols(); ++i) sum += search->nearest_sq(q.col(i), 0.05f * 0.05f);
    benchmark::DoNotOptimize(sum);
  }
  state.counters["queries"] = benchmark::Counter(static_cast<double>(q.cols()), benchmark::Counter::kIsIterationInvariantRate);
}

// The xy hull of the 40,000-point block and a signed distance per can point.
void BM_Hull(benchmark::State& state, int which) {
  const relation::Backend b = backend(which);
  std::vector<Eigen::Vector2d> xy;
  for (Eigen::Index i = 0; i < scenes()[1].a.cols(); ++i) xy.push_back(scenes()[1].a.col(i).head<2>().cast<double>());
  const Eigen::Matrix3Xf& q = scenes()[1].b;
  for (auto _ : state) {
    const std::vector<Eigen::Vector2d> hull = b.convex_hull(xy);
    double sum = 0;
    for (Eigen::Index i = 0; i < q.cols(); ++i) sum += b.signed_distance_to_hull(hull, q.col(i).head<2>().cast<double>());
    benchmark::DoNotOptimize(sum);
  }
}

void add(const std::string& name, void (*fn)(benchmark::State&, int), int which) {
  benchmark::RegisterBenchmark((name + "/" + backend_name(which)).c_str(), fn, which)->Unit(benchmark::kMillisecond);
}

const int kRegistered = [] {
  for (int which = 0; which < kBackends; ++which) {
    for (int s = 0; s < static_cast<int>(scenes().size()); ++s) {
      benchmark::RegisterBenchmark(
          ("judge_relation/" + scenes()[static_cast<std::size_t>(s)].name + "/" + backend_name(which)).c_str(),
          BM_Judge, s, which)
          ->Unit(benchmark::kMillisecond);
    }
  }
  // The parts: the search structures (backends 0 and 1), the hulls (0 and 2).
  for (int which : {0, 1}) {
    add("build_search/40000pts", BM_BuildSearch, which);
    add("nearest_10/8000_queries", BM_NearestTen, which);
    add("nearest_bounded/8000_queries", BM_NearestBounded, which);
    add("nearest_deep/8000_queries", BM_NearestDeep, which);
  }
  for (int which : {0, 2}) add("hull_and_distances/40000pts", BM_Hull, which);
  return 0;
}();

}  // namespace

BENCHMARK_MAIN();
