#include "imitation/feasibility_cost.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "relation/cloud_model.hpp"
#include "relation/search.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/transform.hpp"

namespace spatialrel::imitation {
namespace {

// (w, -x, -y, -z): the conjugate, whose rotation is R^T.
Eigen::Vector4d conjugate(const Eigen::Vector4d& q) { return Eigen::Vector4d(q[0], -q[1], -q[2], -q[3]); }

// Depth inside the material and distance to the nearest sample, on a grid
// over the object's bounding box (3 cells of margin) in its own frame.
void build_fields(const Eigen::Matrix3Xf& points, GridField* depth, GridField* distance) {
  const relation::Backend backend = relation::library_backend();
  const SamplingOptions sampling;
  const relation::CloudModel model(points, backend, sampling, 0.0);
  const Eigen::Vector3d lo = points.rowwise().minCoeff().cast<double>(), hi = points.rowwise().maxCoeff().cast<double>();
  // 32 cells along the largest side, but not finer than the solid model.
  const double cell = std::max((hi - lo).maxCoeff() / 32.0, 0.5 * model.voxel_size());
  const Eigen::Vector3d origin = lo - Eigen::Vector3d::Constant(3 * cell);
  const Eigen::Array3i dims = (((hi - lo).array() / cell).ceil().cast<int>() + 7).max(2);
  std::vector<float> d(static_cast<std::size_t>(dims.prod())), u(d.size());
  relation::QueryScratch scratch;
  for (int k = 0; k < dims[2]; ++k)
    for (int j = 0; j < dims[1]; ++j)
      for (int i = 0; i < dims[0]; ++i) {
        const Eigen::Vector3f q = (origin + cell * Eigen::Vector3d(i, j, k)).cast<float>();
        const std::size_t at = (static_cast<std::size_t>(k) * dims[1] + j) * dims[0] + i;
        u[at] = std::sqrt(model.nearest_sq(q, std::numeric_limits<float>::infinity()));
        const relation::Region region = model.region(q);
        d[at] = region == relation::Region::kExterior ? 0.0f
                                                      : static_cast<float>(model.depth_inside(q, model.surface(q, &scratch)));
      }
  *depth = GridField(origin, cell, dims, std::move(d), 0.0);
  *distance = GridField(origin, cell, dims, std::move(u), 1.0);
}

}  // namespace

GridField::GridField(Eigen::Vector3d origin, double cell, Eigen::Array3i dims, std::vector<float> values,
                     double outside_slope)
    : origin_(std::move(origin)), cell_(cell), dims_(dims), values_(std::move(values)), outside_slope_(outside_slope) {
  SPATIALREL_CHECK((dims_ >= 2).all() && values_.size() == static_cast<std::size_t>(dims_.prod()),
                   "grid field: bad dimensions");
}

double GridField::at(int i, int j, int k) const {
  return values_[(static_cast<std::size_t>(k) * dims_[1] + j) * dims_[0] + i];
}

double GridField::value(const Eigen::Vector3d& x, Eigen::Vector3d* gradient) const {
  const Eigen::Vector3d u = (x - origin_) / cell_;
  const Eigen::Vector3d top = (dims_ - 1).cast<double>().matrix();
  const Eigen::Vector3d c = u.cwiseMax(0.0).cwiseMin(top);
  int i0[3];
  double f[3];
  for (int a = 0; a < 3; ++a) {
    i0[a] = std::min(static_cast<int>(std::floor(c[a])), dims_[a] - 2);
    f[a] = c[a] - i0[a];
  }
  // Trilinear interpolation and its derivative in the cell's coordinates.
  double v = 0;
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  for (int corner = 0; corner < 8; ++corner) {
    const int b[3] = {corner & 1, (corner >> 1) & 1, (corner >> 2) & 1};
    double w[3], dw[3];
    for (int a = 0; a < 3; ++a) {
      w[a] = b[a] ? f[a] : 1 - f[a];
      dw[a] = b[a] ? 1.0 : -1.0;
    }
    const double value = at(i0[0] + b[0], i0[1] + b[1], i0[2] + b[2]);
    v += w[0] * w[1] * w[2] * value;
    g[0] += dw[0] * w[1] * w[2] * value;
    g[1] += w[0] * dw[1] * w[2] * value;
    g[2] += w[0] * w[1] * dw[2] * value;
  }
  g /= cell_;
  // Clamped axes do not change the interpolant; outside the grid the value
  // grows with the distance to it.
  for (int a = 0; a < 3; ++a)
    if (u[a] != c[a]) g[a] = 0;
  const Eigen::Vector3d out = (u - c) * cell_;
  const double distance_out = out.norm();
  if (distance_out > 0 && outside_slope_ != 0) {
    v += outside_slope_ * distance_out;
    g += outside_slope_ * out / distance_out;
  }
  if (gradient) *gradient = g;
  return v;
}

FeasibilityCost::FeasibilityCost(const Scene& test, double table_z, double length_scale,
                                 const ImitationOptions& options)
    : table_z_(table_z),
      scale_(length_scale),
      w_pen_(options.ranking.penetration_weight),
      w_sup_(options.ranking.support_weight),
      w_up_(options.ranking.upright_weight) {
  for (int i = 0; i < 2; ++i) {
    points_[i] = test.objects[i].points.cast<double>();
    if (w_pen_ > 0 || w_sup_ > 0) {
      build_fields(test.objects[i].points, &depth_[i], &distance_[i]);
      slack_[i] = 0.5 * depth_[i].cell();
    }
    // The object-frame direction that is up in the test scene as given.
    up_[i] = test.poses[i].rotation_matrix().transpose() * Eigen::Vector3d::UnitZ();
  }
}

FeasibilityTerms FeasibilityCost::evaluate(const std::array<Pose, 2>& poses, PoseGradient* gradient) const {
  FeasibilityTerms e;
  std::array<Eigen::Matrix3d, 2> R;
  for (int i = 0; i < 2; ++i) R[i] = poses[i].rotation_matrix();
  const double s2 = scale_ * scale_;
  // E_pen: points of object i inside object j.
  if (w_pen_ > 0) {
    for (int i = 0; i < 2; ++i) {
      const int j = 1 - i;
      const Eigen::Matrix3Xd& p = points_[i];
      const double n = static_cast<double>(p.cols());
      Eigen::Matrix3Xd g_world, g_local, local_offset;  // per point: dE/dw, dE/dx, w - t_j
      if (gradient) {
        g_world.setZero(3, p.cols());
        g_local.setZero(3, p.cols());
        local_offset.resize(3, p.cols());
      }
      double sum = 0;
      for (Eigen::Index k = 0; k < p.cols(); ++k) {
        const Eigen::Vector3d w = R[i] * p.col(k) + poses[i].translation;
        const Eigen::Vector3d y = w - poses[j].translation;
        const Eigen::Vector3d x = R[j].transpose() * y;
        Eigen::Vector3d dD;
        const double D = std::max(0.0, depth_[j].value(x, gradient ? &dD : nullptr) - slack_[j]);
        sum += D * D;
        if (gradient) {
          local_offset.col(k) = y;
          if (D != 0) {
            const Eigen::Vector3d dx = (w_pen_ * 2 * D / (s2 * n)) * dD;
            g_local.col(k) = dx;
            g_world.col(k) = R[j] * dx;
          }
        }
      }
      e.penetration += sum / (s2 * n);
      if (gradient) {
        // Object i through w = R_i p + t_i; object j through
        // x = R(conj q_j) (w - t_j).
        accumulate_pose_gradient(poses[i].wxyz(), p, g_world, &gradient->translation[i], &gradient->rotation[i]);
        gradient->translation[j] -= g_world.rowwise().sum();
        Eigen::Vector3d unused = Eigen::Vector3d::Zero();
        Eigen::Vector4d d_conj = Eigen::Vector4d::Zero();
        accumulate_pose_gradient(conjugate(poses[j].wxyz()), local_offset, g_local, &unused, &d_conj);
        gradient->rotation[j] += conjugate(d_conj);  // d conj(q) / d q = diag(1, -1, -1, -1)
      }
    }
  }
  // E_sup: each object rests on the table or on the other. Of the points
  // within one cell of the object's lowest (its bottom: on a flat face which
  // point is lowest is arbitrary), the one nearest to a support; where the
  // lowest point is below the table, that point, which is to come up.
  if (w_sup_ > 0) {
    for (int i = 0; i < 2; ++i) {
      const int j = 1 - i;
      const Eigen::RowVectorXd z = R[i].row(2) * points_[i];
      Eigen::Index lowest = 0;
      const double z_min = z.minCoeff(&lowest) + poses[i].translation.z();
      const double slab = 2 * slack_[i];
      Eigen::Index best = -1;
      bool on_table = false;
      double g = std::numeric_limits<double>::infinity(), to_other = 0;
      Eigen::Vector3d dU = Eigen::Vector3d::Zero(), y = Eigen::Vector3d::Zero();
      for (Eigen::Index k = 0; k < points_[i].cols(); ++k) {
        if (z_min < table_z_ ? k != lowest : z[k] + poses[i].translation.z() > z_min + slab) continue;
        const Eigen::Vector3d w = R[i] * points_[i].col(k) + poses[i].translation;
        const double table = w.z() - table_z_;
        const Eigen::Vector3d yk = w - poses[j].translation;
        Eigen::Vector3d dUk;
        const double other = std::max(0.0, distance_[j].value(R[j].transpose() * yk, &dUk) - slack_[j]);
        const bool table_k = table <= other;
        const double gk = table_k ? table : other;
        if (best >= 0 && std::abs(gk) >= std::abs(g)) continue;
        best = k;
        on_table = table_k;
        g = gk;
        to_other = other;
        dU = dUk;
        y = yk;
      }
      const Eigen::Vector3d p = points_[i].col(best);
      e.support += g * g / s2;
      if (gradient) {
        const double c = w_sup_ * 2 * g / s2;
        // dE/dw at that point, then through w = R_i p + t_i.
        if (to_other == 0) dU.setZero();  // in the slack
        const Eigen::Vector3d dw = on_table ? Eigen::Vector3d(0, 0, c) : Eigen::Vector3d(R[j] * (c * dU));
        gradient->translation[i] += dw;
        gradient->rotation[i] += Dpoint_Dq(poses[i].wxyz(), p).transpose() * dw;
        if (!on_table) {
          gradient->translation[j] -= dw;
          gradient->rotation[j] +=
              conjugate(Dpoint_Dq(conjugate(poses[j].wxyz()), y).transpose() * (c * dU));
        }
      }
    }
  }
  // E_up.
  if (w_up_ > 0) {
    for (int i = 0; i < 2; ++i) {
      e.upright += 1.0 - (R[i] * up_[i]).z();
      if (gradient)
        gradient->rotation[i] -= w_up_ * Dpoint_Dq(poses[i].wxyz(), up_[i]).transpose() * Eigen::Vector3d::UnitZ();
    }
  }
  e.total = w_pen_ * e.penetration + w_sup_ * e.support + w_up_ * e.upright;
  return e;
}

}  // namespace spatialrel::imitation
