// The C++ side of bench/python_overhead.py: times the two calls the Python
// bindings are measured on, done directly on the library -
//   embed:   Model.embed of 64 scenes = Projector::project_batch with the
//            model's projection + Network::embed, in the default precision;
//   imitate: imitate(model, reference, test) with the default options and
//            `threads` OpenMP threads.
// Prints one line per repetition, "embed <seconds>" or "imitate <seconds>
// <final distance>", so the Python script can interleave runs of both sides.
//
//   spatialrel_python_overhead_bench MODEL REF.pcd TEST.pcd REPEATS THREADS [embed|imitate|both|parts|tiny]
// (parts: the projection and the network of embed, timed apart; tiny: the
// medians of 2000 projections of 64 scenes of 8 points at 8 px and of one
// with its tape, where the library has almost nothing to do)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "spatialrel/error.hpp"
#include "spatialrel/imitation.hpp"
#include "spatialrel/io.hpp"
#include "spatialrel/model_file.hpp"
#include "spatialrel/projection.hpp"

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 6) {
    std::cerr << "usage: " << argv[0] << " MODEL REF.pcd TEST.pcd REPEATS THREADS [embed|imitate|both|parts|tiny]\n";
    return 2;
  }
  try {
    const spatialrel::ModelFile model = spatialrel::load_model(argv[1]);
    const spatialrel::Scene reference = spatialrel::load_scene(argv[2]);
    const spatialrel::Scene test = spatialrel::load_scene(argv[3]);
    const int repeats = std::atoi(argv[4]);
    const int threads = std::atoi(argv[5]);
    const std::string what = argc > 6 ? argv[6] : "both";

    // 64 scenes: the reference and the test scene, alternating.
    std::vector<spatialrel::Scene> scenes;
    for (int k = 0; k < 64; ++k) scenes.push_back(k % 2 == 0 ? reference : test);
    spatialrel::ImitationOptions options;
    options.execution.threads = threads;

    for (int r = 0; r < repeats; ++r) {
      if (what == "embed" || what == "both") {
        const auto start = std::chrono::steady_clock::now();
        const spatialrel::Projector projector(model.projection);
        Eigen::MatrixXf batch(model.network.architecture().input_size(), static_cast<Eigen::Index>(scenes.size()));
        projector.project_batch(scenes, batch.data());
        const Eigen::MatrixXf e = model.network.embed(batch);
        const double s = seconds_since(start);
        std::printf("embed %.6f %.6f\n", s, static_cast<double>(e(0, 0)));
      }
      if (what == "parts") {  // the two halves of embed, timed apart
        const spatialrel::Projector projector(model.projection);
        Eigen::MatrixXf batch(model.network.architecture().input_size(), static_cast<Eigen::Index>(scenes.size()));
        auto start = std::chrono::steady_clock::now();
        projector.project_batch(scenes, batch.data());
        const double project_s = seconds_since(start);
        start = std::chrono::steady_clock::now();
        const Eigen::MatrixXf e = model.network.embed(batch);
        std::printf("project %.6f 0\nnetwork %.6f %.6f\n", project_s, seconds_since(start), static_cast<double>(e(0, 0)));
      }
      if (what == "tiny") {  // the fixed cost of a call: 64 scenes of 8 points at 8 px, and one with its tape
        spatialrel::Scene tiny;
        tiny.objects[0].points.resize(3, 4);
        tiny.objects[0].points << 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1;
        tiny.objects[1].points = tiny.objects[0].points;
        tiny.poses[1].translation = Eigen::Vector3d(2, 0, 0);
        const std::vector<spatialrel::Scene> batch(64, tiny);
        spatialrel::ProjectionOptions o;
        o.resolution = 8;
        std::vector<double> batch_s, single_s;
        for (int k = 0; k < 2000; ++k) {
          auto start = std::chrono::steady_clock::now();
          const spatialrel::Projector projector(o);
          std::vector<float> images(batch.size() * projector.image_size());
          projector.project_batch(batch, images.data());
          batch_s.push_back(seconds_since(start));
          start = std::chrono::steady_clock::now();
          const spatialrel::Projection p = projector.project(tiny);
          single_s.push_back(seconds_since(start) + 0 * p.scale());
        }
        std::sort(batch_s.begin(), batch_s.end());
        std::sort(single_s.begin(), single_s.end());
        std::printf("tiny_batch %.9f 0\ntiny_single %.9f 0\n", batch_s[batch_s.size() / 2], single_s[single_s.size() / 2]);
      }
      if (what == "imitate" || what == "both") {
        const auto start = std::chrono::steady_clock::now();
        const spatialrel::ImitationSummary summary = spatialrel::imitate(model, reference, test, options);
        const double s = seconds_since(start);
        std::printf("imitate %.6f %.17g\n", s, summary.final_distance);
      }
      std::fflush(stdout);
    }
  } catch (const spatialrel::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
