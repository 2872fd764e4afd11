// Stage 3 of the imitator: gradient refinement of a candidate
// (ImitationOptions::Refinement). The cost is the metric
// distance plus the feasibility terms; its gradient is analytic (the chain
// G_W -> rho's backward pass -> psi's Jacobians, metric_cost.hpp). Ceres'
// GradientProblemSolver on R^3 x S^3 per object (restricted by the
// freedoms), or the paper's Adam loop.
#pragma once

#include <array>
#include <chrono>
#include <vector>

#include "imitation/feasibility_cost.hpp"
#include "imitation/metric_cost.hpp"
#include "spatialrel/imitation.hpp"

namespace spatialrel::imitation {

using Clock = std::chrono::steady_clock;

struct RunResult {
  std::vector<double> distances;
  std::vector<std::array<Pose, 2>> trajectory;
  bool hit_iteration_limit = false;
  bool stopped_by_user = false;
  bool out_of_time = false;
};

// Records every iteration of one start, calls the user's callback and
// watches the time limit (shared by both solvers).
class Recorder {
 public:
  Recorder(const ImitationOptions& options, Clock::time_point start, int start_index)
      : options_(options), start_(start), index_(start_index) {}
  // false: stop.
  bool record(int iteration, double distance, const std::array<Pose, 2>& poses, RunResult* run) {
    run->distances.push_back(distance);
    run->trajectory.push_back(poses);
    if (options_.execution.callback) {
      ImitationIteration it;
      it.start = index_;
      it.iteration = iteration;
      it.distance = distance;
      it.seconds = elapsed();
      it.poses = poses;
      if (options_.execution.callback(it) == CallbackResult::kStop) {
        run->stopped_by_user = true;
        return false;
      }
    }
    if (options_.execution.max_seconds > 0 && elapsed() >= options_.execution.max_seconds) {
      run->out_of_time = true;
      return false;
    }
    return true;
  }
  double elapsed() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

 private:
  const ImitationOptions& options_;
  Clock::time_point start_;
  int index_;
};

// Refines `start`: translations in units `unit` (the test scene's pixel
// size), so that a unit step of translation and of rotation move points by
// comparable numbers of pixels. The returned trajectory ends at the best
// iterate.
RunResult refine(MetricCost* cost, const FeasibilityCost* feasibility, const std::array<Pose, 2>& start, double unit,
                 const ImitationOptions& options, Recorder* recorder);

}  // namespace spatialrel::imitation
