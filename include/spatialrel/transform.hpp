// psi (paper eq. 3; docs/method.md §1): rotate an object's points by its normalised
// quaternion about the object origin, then translate - with the analytic
// Jacobians the imitator and the projection's backward pass need.
//
// Everything here is templated on the scalar so the same code runs in float
// (production), double (finite-difference tests) and ceres::Jet.
//
// Conventions: q = (w, x, y, z) - Pose::wxyz() - not necessarily unit;
// q_hat = q / |q| = (w, v). Points and translations in metres, as everywhere
// in the library (the maps are linear in length, so any one unit works).
// For a unit quaternion,
//     R(q_hat) x = x + 2 w (v × x) + 2 v × (v × x).
// Jacobians (x fixed):
//     d p / d t     = I
//     d p / d w     = 2 (v × x)
//     d p / d v     = -2 w [x]_× + 2 (v·x) I + 2 v xᵀ - 4 x vᵀ
//     d q_hat / d q = (I - q_hat q_hatᵀ) / |q|
// so d p / d q = [d p / d w, d p / d v] (I - q_hat q_hatᵀ) / |q|.
#pragma once

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace spatialrel {

template <typename T>
Eigen::Matrix<T, 3, 1> rotate_point(const Eigen::Matrix<T, 4, 1>& q_wxyz,
                                    const Eigen::Matrix<T, 3, 1>& x) {
  using std::sqrt;
  const T norm = sqrt(q_wxyz.squaredNorm());
  const T w = q_wxyz[0] / norm;
  const Eigen::Matrix<T, 3, 1> v = q_wxyz.template tail<3>() / norm;
  const Eigen::Matrix<T, 3, 1> vx = v.cross(x);
  return x + T(2) * w * vx + T(2) * v.cross(vx);
}

// p = R(q / |q|) x + t.
template <typename T>
Eigen::Matrix<T, 3, 1> transform_point(const Eigen::Matrix<T, 4, 1>& q_wxyz,
                                       const Eigen::Matrix<T, 3, 1>& t,
                                       const Eigen::Matrix<T, 3, 1>& x) {
  return rotate_point(q_wxyz, x) + t;
}

// d q_hat / d q for q_hat = q / |q|: (I - q_hat q_hatᵀ) / |q|.
template <typename T>
Eigen::Matrix<T, 4, 4> Dnormalized_Dq(const Eigen::Matrix<T, 4, 1>& q_wxyz) {
  using std::sqrt;
  const T norm = sqrt(q_wxyz.squaredNorm());
  const Eigen::Matrix<T, 4, 1> qh = q_wxyz / norm;
  return (Eigen::Matrix<T, 4, 4>::Identity() - qh * qh.transpose()) / norm;
}

// d (R(q_hat) x) / d q_hat at a unit q_hat = (w, v); 3 x 4, columns (w, x, y, z).
template <typename T>
Eigen::Matrix<T, 3, 4> Drotated_Dunit_q(const Eigen::Matrix<T, 4, 1>& q_hat,
                                        const Eigen::Matrix<T, 3, 1>& x) {
  const T w = q_hat[0];
  const Eigen::Matrix<T, 3, 1> v = q_hat.template tail<3>();
  Eigen::Matrix<T, 3, 3> x_cross;
  x_cross << T(0), -x[2], x[1], x[2], T(0), -x[0], -x[1], x[0], T(0);
  Eigen::Matrix<T, 3, 4> J;
  J.col(0) = T(2) * v.cross(x);
  J.template rightCols<3>() = T(-2) * w * x_cross +
                              T(2) * v.dot(x) * Eigen::Matrix<T, 3, 3>::Identity() +
                              T(2) * v * x.transpose() - T(4) * x * v.transpose();
  return J;
}

// d p / d q for p = R(q / |q|) x + t, q not necessarily unit; 3 x 4.
template <typename T>
Eigen::Matrix<T, 3, 4> Dpoint_Dq(const Eigen::Matrix<T, 4, 1>& q_wxyz,
                                 const Eigen::Matrix<T, 3, 1>& x) {
  using std::sqrt;
  const Eigen::Matrix<T, 4, 1> q_hat = q_wxyz / sqrt(q_wxyz.squaredNorm());
  return Drotated_Dunit_q(q_hat, x) * Dnormalized_Dq(q_wxyz);
}

// Pulls point gradients back to the pose: given g_i = dL/dp_i for the
// transformed points p_i = R(q/|q|) x_i + t of one object, returns
// dL/dt = sum g_i and dL/dq = sum (dp_i/dq)ᵀ g_i. Costs O(N) and evaluates
// the 3x4 Jacobian only once per object through the linearity in x:
// (d p/d q_hat)ᵀ g is linear in x for fixed g, so it is accumulated directly.
template <typename T, typename PointsDerived, typename GradDerived>
void accumulate_pose_gradient(const Eigen::Matrix<T, 4, 1>& q_wxyz,
                              const Eigen::MatrixBase<PointsDerived>& object_points,
                              const Eigen::MatrixBase<GradDerived>& point_gradients,
                              Eigen::Matrix<T, 3, 1>* dL_dt, Eigen::Matrix<T, 4, 1>* dL_dq) {
  using std::sqrt;
  const T norm = sqrt(q_wxyz.squaredNorm());
  const Eigen::Matrix<T, 4, 1> q_hat = q_wxyz / norm;
  const T w = q_hat[0];
  const Eigen::Matrix<T, 3, 1> v = q_hat.template tail<3>();
  // With J(x) = Drotated_Dunit_q(q_hat, x), J(x)ᵀ g term by term:
  // d/dw part: 2 gᵀ (v × x) = 2 v · (x × g).
  // d/dv part: (-2 w [x]_×)ᵀ g = 2 w (x × g);  (2 (v·x) I)ᵀ g = 2 (v·x) g;
  //            (2 v xᵀ)ᵀ g = 2 x (v·g);        (-4 x vᵀ)ᵀ g = -4 v (x·g).
  // Sums over points only need  Σ x×g,  Σ (v·x) g,  Σ x (v·g),  Σ (x·g).
  Eigen::Matrix<T, 3, 1> sum_g = Eigen::Matrix<T, 3, 1>::Zero();
  Eigen::Matrix<T, 3, 1> sum_x_cross_g = Eigen::Matrix<T, 3, 1>::Zero();
  Eigen::Matrix<T, 3, 3> sum_x_gT = Eigen::Matrix<T, 3, 3>::Zero();  // Σ x gᵀ
  for (Eigen::Index i = 0; i < object_points.cols(); ++i) {
    const Eigen::Matrix<T, 3, 1> x = object_points.col(i).template cast<T>();
    const Eigen::Matrix<T, 3, 1> g = point_gradients.col(i).template cast<T>();
    sum_g += g;
    sum_x_gT.noalias() += x * g.transpose();
  }
  // Σ x × g from the antisymmetric part of Σ x gᵀ.
  sum_x_cross_g << sum_x_gT(1, 2) - sum_x_gT(2, 1), sum_x_gT(2, 0) - sum_x_gT(0, 2),
      sum_x_gT(0, 1) - sum_x_gT(1, 0);
  const T sum_x_dot_g = sum_x_gT.trace();
  Eigen::Matrix<T, 4, 1> dL_dqhat;
  dL_dqhat[0] = T(2) * v.dot(sum_x_cross_g);
  dL_dqhat.template tail<3>() = T(2) * w * sum_x_cross_g +
                                T(2) * sum_x_gT.transpose() * v +  // Σ (v·x) g
                                T(2) * sum_x_gT * v -              // Σ x (v·g)
                                T(4) * v * sum_x_dot_g;
  *dL_dt += sum_g;
  *dL_dq += Dnormalized_Dq(q_wxyz).transpose() * dL_dqhat;
}

}  // namespace spatialrel
