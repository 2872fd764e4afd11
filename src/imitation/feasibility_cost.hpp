// The imitator's feasibility terms (docs/method.md §12; ImitationOptions::Ranking
// in imitation_options.hpp), a smooth stand-in for assess_feasibility that the
// optimiser and the ranking can afford at every evaluation:
//
//   E = w_pen E_pen + w_sup E_sup + w_up E_up
//
//   E_pen = sum over the ordered pairs (i, j) of mean_k (D_j(x_k) / s)^2:
//           x_k is point k of object i in object j's frame,
//           x_k = R_j^T (R_i p_k + t_i - t_j), and D_j the depth inside j's
//           material (0 outside), a grid precomputed once per object in its
//           own frame and interpolated trilinearly, so psi's Jacobians
//           (transform.hpp) carry its gradient to both poses;
//   E_sup = sum over objects of (g_i / s)^2, g_i = min over y in B_i of
//           min(z(y) - z_table, U_j(y)): B_i object i's bottom, its points
//           (in the world) within one cell of its lowest, z their height and
//           U_j the distance to object j's nearest sample, another grid in
//           j's frame - some point of the bottom rests on the table or on the
//           other object (which point of a flat bottom is the lowest is
//           arbitrary, and an object overhanging a narrow base rests on a few
//           of them); where the lowest point is below the table, g_i is its
//           height;
//   E_up  = sum over objects of 1 - z . R_i u_i, u_i the object-frame
//           direction that is up in the test scene as given (an optional
//           prior: the inclined relations need tilts).
//
// Both fields are interpolated between grid nodes, which overestimates a
// distance near its zero by up to about half a cell c: D and U enter as
// max(0, D - c/2) and max(0, U - c/2), so an object resting on the other
// costs nothing.
//
// s is a length scale (1 cm in a 30 cm scene, scaled with the scene), so the
// terms are dimensionless like the metric distance. The gradient is that of
// the interpolants (piecewise smooth: D, U and the choice of the lowest point
// change at cell faces and where another point becomes the lowest).
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>

#include "imitation/metric_cost.hpp"
#include "spatialrel/imitation.hpp"

namespace spatialrel::imitation {

// A scalar field on a regular grid in an object's frame, trilinearly
// interpolated; outside the grid it takes the value at the nearest grid
// point plus `outside_slope` times the distance to the grid.
class GridField {
 public:
  GridField() = default;
  GridField(Eigen::Vector3d origin, double cell, Eigen::Array3i dims, std::vector<float> values,
            double outside_slope);
  // The value at x and, if `gradient` is not null, its gradient.
  double value(const Eigen::Vector3d& x, Eigen::Vector3d* gradient) const;
  double cell() const { return cell_; }

 private:
  double at(int i, int j, int k) const;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  double cell_ = 1.0;
  Eigen::Array3i dims_ = Eigen::Array3i::Zero();
  std::vector<float> values_;
  double outside_slope_ = 0.0;
};

struct FeasibilityTerms {
  double penetration = 0, support = 0, upright = 0;
  double total = 0;  // weighted sum
};

class FeasibilityCost {
 public:
  // `test`: the objects (own frames) and their poses as given; table_z the
  // table height; `length_scale` s (m).
  FeasibilityCost(const Scene& test, double table_z, double length_scale, const ImitationOptions& options);
  // E at `poses`; adds dE/d(pose) to `gradient` when it is not null.
  FeasibilityTerms evaluate(const std::array<Pose, 2>& poses, PoseGradient* gradient) const;

 private:
  std::array<Eigen::Matrix3Xd, 2> points_;  // object frames
  std::array<GridField, 2> depth_, distance_;
  std::array<double, 2> slack_{{0.0, 0.0}};  // half a cell of each object's fields
  std::array<Eigen::Vector3d, 2> up_;
  double table_z_, scale_;
  double w_pen_, w_sup_, w_up_;
};

}  // namespace spatialrel::imitation
