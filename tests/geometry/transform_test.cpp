// psi: conventions of the quaternion (w, x, y, z) and the analytic Jacobians
// dp/dt and dp/dq (through the normalisation of q), checked against central
// finite differences in double precision and against ceres::Jet autodiff.
#include <cmath>
#include <random>

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include "spatialrel/error.hpp"
#include "spatialrel/scene.hpp"
#include "spatialrel/transform.hpp"
#include "support/finite_difference.hpp"

namespace spatialrel {
namespace {

using testing::CheckGradient;
using testing::CheckJacobian;

Eigen::Vector4d random_quaternion(std::mt19937& rng, double scale) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Vector4d q(n(rng), n(rng), n(rng), n(rng));
  return q.normalized() * scale;  // deliberately not unit
}

TEST(Transform, QuaternionOrderIsWxyzAndRotatesCounterClockwise) {
  // 90 degrees about +z: x -> y, y -> -x.
  const double h = std::sqrt(0.5);
  const Eigen::Vector4d q(h, 0, 0, h);
  EXPECT_TRUE(rotate_point<double>(q, {1, 0, 0}).isApprox(Eigen::Vector3d(0, 1, 0), 1e-12));
  EXPECT_TRUE(rotate_point<double>(q, {0, 1, 0}).isApprox(Eigen::Vector3d(-1, 0, 0), 1e-12));
  // 90 degrees about +x: y -> z.
  EXPECT_TRUE(rotate_point<double>({h, h, 0, 0}, {0, 1, 0}).isApprox(Eigen::Vector3d(0, 0, 1), 1e-12));
  // Scaling q changes nothing.
  EXPECT_TRUE(rotate_point<double>(q * 3.7, {0.3, -2, 1})
                  .isApprox(rotate_point<double>(q, {0.3, -2, 1}), 1e-12));
}

TEST(Transform, AgreesWithEigenQuaternion) {
  std::mt19937 rng(1);
  for (int k = 0; k < 20; ++k) {
    const Eigen::Vector4d q = random_quaternion(rng, 0.3 + k * 0.2);
    const Eigen::Quaterniond e(q[0], q[1], q[2], q[3]);  // Eigen's constructor takes w first
    const Eigen::Vector3d x(0.1 * k, -0.5, 1.0 - 0.05 * k);
    EXPECT_TRUE(rotate_point<double>(q, x).isApprox(e.normalized() * x, 1e-12));
    Pose p;
    p = Pose::FromWxyz(q);
    EXPECT_TRUE(p.rotation_matrix().isApprox(e.normalized().toRotationMatrix(), 1e-12));
  }
}

TEST(Transform, FromAxisAngleMatchesEigen) {
  const Pose p = Pose::FromAxisAngle({1, 2, -1}, 0.7, {1, 2, 3});
  const Eigen::AngleAxisd aa(0.7, Eigen::Vector3d(1, 2, -1).normalized());
  EXPECT_TRUE(p.rotation_matrix().isApprox(aa.toRotationMatrix(), 1e-12));
  EXPECT_EQ(p.translation, Eigen::Vector3d(1, 2, 3));
  EXPECT_THROW(Pose::FromAxisAngle({0, 0, 0}, 1.0), Error);
}

// Files, gradients and transform.hpp order a quaternion (w, x, y, z);
// Eigen stores (x, y, z, w). FromWxyz and wxyz() are the one crossing.
TEST(Transform, WxyzIsReadAndWrittenWFirst) {
  const Pose p = Pose::FromWxyz(Eigen::Vector4d(0.5, 0.1, 0.2, 0.3), {1, 2, 3});
  EXPECT_EQ(p.rotation.w(), 0.5);
  EXPECT_EQ(p.rotation.x(), 0.1);
  EXPECT_EQ(p.rotation.y(), 0.2);
  EXPECT_EQ(p.rotation.z(), 0.3);
  EXPECT_EQ(p.wxyz(), Eigen::Vector4d(0.5, 0.1, 0.2, 0.3));
  EXPECT_EQ(p.translation, Eigen::Vector3d(1, 2, 3));
  // Half a turn about z, w first: (0, 0, 0, 1).
  EXPECT_TRUE((Pose::FromWxyz(Eigen::Vector4d(0, 0, 0, 1)).isometry() * Eigen::Vector3d(1, 0, 0))
                  .isApprox(Eigen::Vector3d(-1, 0, 0), 1e-12));
  EXPECT_THROW(Pose::FromWxyz(Eigen::Vector4d::Zero()), OptionsError);
  EXPECT_THROW(Pose::FromWxyz(Eigen::Vector4d(1, 0, NAN, 0)), OptionsError);
  // Equality is of the coefficients, not the rotation.
  EXPECT_EQ(p, p);
  EXPECT_NE(Pose::FromWxyz(Eigen::Vector4d(1, 0, 0, 0)), Pose::FromWxyz(Eigen::Vector4d(-1, 0, 0, 0)));
}

TEST(Transform, PoseConvertsToAndFromEigenQuaternionAndIsometry) {
  // Golden: 90 degrees about +z is Eigen's Quaterniond(w, x, y, z) =
  // (sqrt(1/2), 0, 0, sqrt(1/2)), stored by Pose as (w, x, y, z).
  const double h = std::sqrt(0.5);
  const Pose z90 = Pose::FromQuaternion(Eigen::Quaterniond(h, 0, 0, h), {1, 2, 3});
  EXPECT_TRUE(z90.wxyz().isApprox(Eigen::Vector4d(h, 0, 0, h), 1e-15));
  EXPECT_TRUE((z90.isometry() * Eigen::Vector3d(1, 0, 0)).isApprox(Eigen::Vector3d(1, 3, 3), 1e-12));
  std::mt19937 rng(3);
  for (int k = 0; k < 10; ++k) {
    Pose p;
    p.rotation = Pose::FromWxyz(random_quaternion(rng, 0.4 + 0.3 * k)).rotation;  // not unit
    p.translation = Eigen::Vector3d(0.1 * k, -0.2, 0.05 * k);
    // quaternion() is the normalised rotation; the isometry applies the pose
    // as Scene::world_points does.
    EXPECT_NEAR(p.quaternion().norm(), 1.0, 1e-12);
    EXPECT_TRUE(p.quaternion().toRotationMatrix().isApprox(p.rotation_matrix(), 1e-12));
    const Eigen::Vector3d x(0.3, -1.0, 0.7);
    EXPECT_TRUE((p.isometry() * x).isApprox(p.rotation_matrix() * x + p.translation, 1e-12));
    // Round trips through Eigen's types give the same rigid motion.
    const Pose back = Pose::FromIsometry(p.isometry());
    EXPECT_TRUE(back.isometry().matrix().isApprox(p.isometry().matrix(), 1e-12));
    EXPECT_TRUE(Pose::FromQuaternion(p.quaternion(), p.translation).rotation_matrix().isApprox(p.rotation_matrix(), 1e-12));
  }
  EXPECT_THROW(Pose::FromQuaternion(Eigen::Quaterniond(0, 0, 0, 0)), OptionsError);
  EXPECT_THROW(Pose::FromQuaternion(Eigen::Quaterniond(std::nan(""), 0, 0, 1)), OptionsError);
}

TEST(Transform, JacobianWrtQuaternionMatchesFiniteDifferences) {
  std::mt19937 rng(2);
  for (int k = 0; k < 25; ++k) {
    const Eigen::Vector4d q = random_quaternion(rng, 0.2 + 0.3 * k);
    const Eigen::Vector3d x(std::sin(k), 0.4 * k - 3, std::cos(2.0 * k));
    const Eigen::Vector3d t(0.5, -1, 2);
    auto f = [&](const Eigen::VectorXd& qv) -> Eigen::VectorXd {
      return transform_point<double>(qv.head<4>(), t, x);
    };
    const auto report = CheckJacobian(f, q, Dpoint_Dq<double>(q, x));
    EXPECT_TRUE(report.ok) << report.log;
  }
}

TEST(Transform, JacobianWrtTranslationIsIdentity) {
  const Eigen::Vector4d q(0.3, -0.2, 0.9, 0.1);
  const Eigen::Vector3d x(1, 2, 3);
  auto f = [&](const Eigen::VectorXd& t) -> Eigen::VectorXd {
    return transform_point<double>(q, t.head<3>(), x);
  };
  const auto report = CheckJacobian(f, Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Matrix3d::Identity());
  EXPECT_TRUE(report.ok) << report.log;
}

TEST(Transform, JacobianIsOrthogonalToQuaternion) {
  // p depends on q / |q| only, so scaling q along itself changes nothing:
  // (dp/dq) q = 0.
  const Eigen::Vector4d q(0.4, 1.2, -0.3, 0.8);
  EXPECT_LT((Dpoint_Dq<double>(q, {0.3, -1, 2}) * q).norm(), 1e-12);
}

TEST(Transform, MatchesCeresJetAutodiff) {
  using Jet = ceres::Jet<double, 4>;
  const Eigen::Vector4d q(0.9, -0.3, 0.2, 0.5);
  const Eigen::Vector3d x(0.25, -0.75, 1.5);
  Eigen::Matrix<Jet, 4, 1> qj;
  for (int i = 0; i < 4; ++i) qj[i] = Jet(q[i], i);
  const Eigen::Matrix<Jet, 3, 1> p =
      transform_point<Jet>(qj, Eigen::Matrix<Jet, 3, 1>::Zero(), x.cast<Jet>());
  Eigen::Matrix<double, 3, 4> autodiff;
  for (int r = 0; r < 3; ++r) autodiff.row(r) = p[r].v.transpose();
  EXPECT_TRUE(autodiff.isApprox(Dpoint_Dq<double>(q, x), 1e-12));
}

TEST(Transform, PoseGradientAccumulationMatchesPerPointJacobians) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  const int N = 50;
  Eigen::Matrix3Xf pts(3, N), grads(3, N);
  for (int i = 0; i < N; ++i) {
    pts.col(i) = Eigen::Vector3f(n(rng), n(rng), n(rng));
    grads.col(i) = Eigen::Vector3f(n(rng), n(rng), n(rng));
  }
  const Eigen::Vector4d q = random_quaternion(rng, 1.7);
  Eigen::Vector3d dt = Eigen::Vector3d::Zero();
  Eigen::Vector4d dq = Eigen::Vector4d::Zero();
  accumulate_pose_gradient<double>(q, pts, grads, &dt, &dq);
  // L(q, t) = sum_i g_i . p_i(q, t) has exactly these derivatives.
  auto loss = [&](const Eigen::VectorXd& v) {
    double sum = 0;
    for (int i = 0; i < N; ++i) {
      sum += grads.col(i).cast<double>().dot(
          transform_point<double>(v.head<4>(), v.tail<3>(), pts.col(i).cast<double>()));
    }
    return sum;
  };
  Eigen::VectorXd v(7), analytic(7);
  v << q, 0.2, -0.1, 0.3;
  analytic << dq, dt;
  testing::FiniteDifferenceOptions o;
  o.relative_tolerance = 1e-5;  // the points are float
  const auto report = CheckGradient(loss, v, analytic, o);
  EXPECT_TRUE(report.ok) << report.log;
}

TEST(Transform, SceneWorldPointsApplyThePose) {
  Scene s;
  s.objects[0].points = Eigen::Matrix3Xf::Identity(3, 3);
  s.objects[1].points = Eigen::Matrix3Xf::Zero(3, 1);
  s.poses[0] = Pose::FromAxisAngle({0, 0, 1}, M_PI / 2, {1, 0, 0});
  const Eigen::Matrix3Xf w = s.world_points(0);
  EXPECT_LT((w.col(0) - Eigen::Vector3f(1, 1, 0)).norm(), 1e-6f);  // x -> y, then +x
  EXPECT_LT((w.col(1) - Eigen::Vector3f(0, 0, 0)).norm(), 1e-6f);  // y -> -x, then +x
  EXPECT_LT((w.col(2) - Eigen::Vector3f(1, 0, 1)).norm(), 1e-6f);  // z stays, then +x
}

// A scene's shared geometry: bounds, lowest point and centroid in the
// world frame, and pose pairs compared with tolerances.
TEST(SceneGeometry, BoundsLowestPointAndCentroidAreThoseOfTheWorldPoints) {
  Scene s;
  s.objects[0].points = (Eigen::Matrix3Xf(3, 2) << 0, 1, 0, 2, 0, 3).finished();
  s.objects[1].points = (Eigen::Matrix3Xf(3, 2) << -1, 1, -1, 1, -1, 1).finished();
  s.poses[1] = Pose::FromAxisAngle(Eigen::Vector3d::UnitZ(), M_PI / 2, Eigen::Vector3d(5, 0, 2));
  const auto [lo0, hi0] = s.bounds(0);
  EXPECT_TRUE(lo0.isApprox(Eigen::Vector3d(0, 0, 0)));
  EXPECT_TRUE(hi0.isApprox(Eigen::Vector3d(1, 2, 3)));
  const auto [lo, hi] = s.bounds();
  EXPECT_NEAR(lo.x(), 0, 1e-6);
  EXPECT_NEAR(hi.x(), 6, 1e-6);
  EXPECT_NEAR(lo.z(), 0, 1e-6);
  EXPECT_NEAR(hi.z(), 3, 1e-6);
  EXPECT_NEAR(s.lowest_z(1), 1, 1e-6);
  EXPECT_NEAR(s.lowest_z(), 0, 1e-6);
  EXPECT_TRUE(s.centroid(1).isApprox(Eigen::Vector3d(5, 0, 2), 1e-6));
  EXPECT_NEAR((hi - lo).maxCoeff(), s.extent(), 1e-6);
}

TEST(SceneGeometry, SamePosesHaveTolerancesAndCountQAndMinusQAlike) {
  std::array<Pose, 2> a{Pose(), Pose::FromAxisAngle(Eigen::Vector3d::UnitX(), 0.3, Eigen::Vector3d(0.1, 0, 0))};
  std::array<Pose, 2> b = a;
  b[1].rotation.coeffs() *= -1;  // the same rotation
  EXPECT_TRUE(same_poses(a, b));
  b[1].translation.x() += 1e-4;
  EXPECT_FALSE(same_poses(a, b));
  EXPECT_TRUE(same_poses(a, b, 2e-4));
  b = a;
  b[0] = Pose::FromAxisAngle(Eigen::Vector3d::UnitZ(), 0.01);
  EXPECT_FALSE(same_poses(a, b));
  EXPECT_TRUE(same_poses(a, b, 1e-9, 1e-4));
}

}  // namespace
}  // namespace spatialrel
