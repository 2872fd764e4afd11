#include "imitation/local_search.hpp"

#include <algorithm>
#include <numeric>
#include <sstream>

#include <Eigen/Geometry>

#include "imitation/contact.hpp"
#include "imitation/supports.hpp"

namespace spatialrel::imitation {

namespace {

// Variants whose distance is below the result's that are checked in the
// physics per round, closest first.
constexpr std::size_t kChecksPerRound = 2;

}  // namespace

void local_search(Context* c, Choice* choice, int mover, ImitationSummary* summary) {
  const ImitationOptions::Selection& o = c->options.selection;
  if (o.local_search_rounds <= 0 || !choice->feasible || mover < 0 || mover > 1) return;
  if (!c->options.objects[static_cast<std::size_t>(mover)].translate) return;
  const bool may_turn = c->options.objects[static_cast<std::size_t>(mover)].rotation != ObjectFreedom::Rotation::kFixed;
  double step = o.local_step * c->span / 0.3;
  const double turn = o.local_turn_deg * M_PI / 180;
  double best = c->cost.evaluate(choice->poses, nullptr);
  const double start = best;
  int kept = 0, checked = 0;
  for (int round = 0; round < o.local_search_rounds; ++round) {
    std::vector<std::array<Pose, 2>> variants;
    const Scene at = [&] {
      Scene s = c->test;
      s.poses = choice->poses;
      return s;
    }();
    const Eigen::Vector3d centroid = at.centroid(mover);
    for (const Eigen::Vector3d& move : {Eigen::Vector3d(step, 0, 0), Eigen::Vector3d(-step, 0, 0),
                                        Eigen::Vector3d(0, step, 0), Eigen::Vector3d(0, -step, 0)}) {
      Scene s = at;
      s.poses[static_cast<std::size_t>(mover)].translation += move;
      rest_on_supports(&s, c->table_z, c->cell, 1 - mover);
      variants.push_back(s.poses);
    }
    if (may_turn && turn > 0)
      for (double a : {turn, -turn}) {
        Scene s = at;
        const Eigen::Isometry3d about = Eigen::Translation3d(centroid) *
                                        Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()) *
                                        Eigen::Translation3d(-centroid);
        Pose& p = s.poses[static_cast<std::size_t>(mover)];
        p = Pose::FromIsometry(about * p.isometry());
        rest_on_supports(&s, c->table_z, c->cell, 1 - mover);
        variants.push_back(s.poses);
      }
    const std::vector<double> d = c->cost.evaluate_batch(variants);
    std::vector<std::size_t> order(variants.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return d[a] < d[b]; });
    bool moved = false;
    for (std::size_t k = 0; k < std::min(kChecksPerRound, order.size()); ++k) {
      const std::size_t v = order[k];
      if (!(d[v] < best)) break;
      Scene s = c->test;
      s.poses = variants[v];
      ++checked;
      if (!assess_feasibility(s, c->check).feasible) continue;
      if (c->resting != kAnySupport && resting_object(s) != c->resting) continue;
      choice->poses = variants[v];
      best = d[v];
      moved = true;
      ++kept;
      break;
    }
    if (!moved) step /= 2;
  }
  if (kept > 0) {
    choice->hypothesis.distances.push_back(best);
    choice->hypothesis.trajectory.push_back(choice->poses);
  }
  std::ostringstream log;
  log.setf(std::ios::fixed);
  log.precision(4);
  log << "; local search: " << kept << " of " << o.local_search_rounds << " rounds moved, " << checked
      << " variants checked, distance " << start << " -> " << best;
  summary->selection += log.str();
}

}  // namespace spatialrel::imitation
