// The backward pass of rho (docs/method.md §3): signs and axes of the approximate
// image-axis gradients, the exact depth-axis path, the kernels, and the
// optional differentiation through the scene normalisation.
//
// The image axes are discrete, so these gradients cannot be compared with
// finite differences. Instead each test builds L = sum (U - U_target)^2
// between a scene and the same scene with one object moved by a few pixels,
// and checks that the descent direction -dL/d(pose) points toward the move.
#include <cmath>
#include <numeric>

#include <gtest/gtest.h>

#include "projection/projection_test_util.hpp"
#include "spatialrel/projection.hpp"
#include "spatialrel/transform.hpp"

namespace spatialrel {
namespace {

using testing::as_vector;
using testing::box_surface;
using testing::scene_from_world;

// dL/dU of L = sum (U - target)^2.
std::vector<float> ssd_gradient(const Projection& p, const std::vector<float>& target) {
  std::vector<float> g(p.images().size());
  for (std::size_t k = 0; k < g.size(); ++k) g[k] = 2.0f * (p.images()[k] - target[k]);
  return g;
}

double cosine(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const double n = a.norm() * b.norm();
  return n > 0 ? a.dot(b) / n : 0.0;
}

// The descent direction for the translation of `object` when the target is
// `scene` with that object moved by `move` (world units).
Eigen::Vector3d translation_descent(const Projector& projector, const Scene& scene, int object,
                                    const Eigen::Vector3d& move) {
  Scene target = scene;
  target.poses[object].translation += move;
  const std::vector<float> goal = projector.project(target).images();
  const Projection p = projector.project(scene);
  const std::vector<float> g = ssd_gradient(p, goal);
  return -projector.backward(scene, p, as_vector(g)).translation[object];
}

// Object `mover` is a 0.3 x 0.2 x 0.15 box inside the hollow frame of a
// unit box (the other object), so moving it leaves the scene's extent alone.
Scene box_in_frame(int mover) {
  const Eigen::Matrix3Xf frame = box_surface({0, 0, 0}, {1, 1, 1}, 0.02f);
  const Eigen::Matrix3Xf box = box_surface({0.35f, 0.4f, 0.42f}, {0.65f, 0.6f, 0.57f}, 0.01f);
  return mover == 1 ? scene_from_world(frame, box) : scene_from_world(box, frame);
}

// Two boxes side by side along y; each defines part of the scene's extent
// (object 0 the x extent and the top, object 1 the far end in y). Sampled at
// 5 mm, finer than a pixel (the scene spans 0.7 m, so 1 px = 7.1 mm).
Scene side_by_side() {
  return scene_from_world(box_surface({0, 0, 0}, {0.3f, 0.3f, 0.4f}, 0.005f),
                          box_surface({0.05f, 0.45f, 0}, {0.25f, 0.7f, 0.25f}, 0.005f));
}

constexpr double kPixel = 1.0 / 98.0;  // one pixel for scenes spanning 1 unit

struct MoveCase {
  int object, axis;
  double pixels;
};

std::vector<MoveCase> all_moves() {
  std::vector<MoveCase> cases;
  for (int object = 0; object < 2; ++object)
    for (int axis = 0; axis < 3; ++axis)
      for (double px : {2.0, -3.0, 5.0}) cases.push_back({object, axis, px});
  return cases;
}

TEST(ProjectionGradient, TranslationDescentPointsTowardTheShift) {
  // Normalisation held constant (the reference's setting): valid whenever the
  // moved object does not set the scene's extent.
  const Projector projector;
  for (const MoveCase& m : all_moves()) {
    const Scene scene = box_in_frame(m.object);
    const Eigen::Vector3d move = Eigen::Vector3d::Unit(m.axis) * m.pixels * kPixel;
    const Eigen::Vector3d descent = translation_descent(projector, scene, m.object, move);
    EXPECT_GT(cosine(descent, move), 0.9)
        << "object " << m.object << " axis " << m.axis << " pixels " << m.pixels
        << " descent " << descent.transpose();
  }
}

TEST(ProjectionGradient, SobelKernelGivesTheSameDirections) {
  ProjectionOptions o;
  o.gradient_kernel = GradientKernel::kSobel;
  o.gradient_kernel_size = 3;
  const Projector projector(o);
  for (const MoveCase& m : all_moves()) {
    const Scene scene = box_in_frame(m.object);
    const Eigen::Vector3d move = Eigen::Vector3d::Unit(m.axis) * m.pixels * kPixel;
    EXPECT_GT(cosine(translation_descent(projector, scene, m.object, move), move), 0.9)
        << "object " << m.object << " axis " << m.axis << " pixels " << m.pixels;
  }
}

TEST(ProjectionGradient, DifferentiatedNormalizationHandlesObjectsThatSetTheExtent) {
  ProjectionOptions o;
  o.differentiate_normalization = true;
  const Projector projector(o);
  // The frame scenes, now also moving the frame, which sets every extent.
  for (const MoveCase& m : all_moves()) {
    for (int mover : {0, 1}) {
      const Scene scene = box_in_frame(mover);
      const Eigen::Vector3d move = Eigen::Vector3d::Unit(m.axis) * m.pixels * kPixel;
      EXPECT_GT(cosine(translation_descent(projector, scene, m.object, move), move), 0.9)
          << "box in frame, object " << m.object << " axis " << m.axis << " px " << m.pixels;
    }
  }
  // Side by side. Moves along x and z keep the scale and must point right;
  // moves along y (the longest side) change the scale s as well, which couples
  // y with the other axes in L, so there the bound is looser.
  const Scene scene = side_by_side();
  for (const MoveCase& m : all_moves()) {
    const Eigen::Vector3d move = Eigen::Vector3d::Unit(m.axis) * m.pixels * (1.0 / 140.0);
    const double c = cosine(translation_descent(projector, scene, m.object, move), move);
    EXPECT_GT(c, m.axis == 1 ? 0.6 : 0.9)
        << "side by side, object " << m.object << " axis " << m.axis << " px " << m.pixels;
  }
}

TEST(ProjectionGradient, ConstantNormalizationLosesObjectsThatSetTheExtent) {
  // The failure the option exists for. Moving the object that spans the
  // extent moves the extent with it: after re-normalisation the object itself
  // lands on the same pixels and it is the other object that appears to move,
  // so with s and c held constant the mover gets no usable gradient at all.
  const Projector fixed;
  ProjectionOptions o;
  o.differentiate_normalization = true;
  const Projector differentiated(o);
  struct Case {
    Scene scene;
    int object;
    Eigen::Vector3d move;
  };
  const Case cases[] = {
      {box_in_frame(1), 0, Eigen::Vector3d(4 * kPixel, 0, 0)},   // the frame, along x
      {box_in_frame(0), 1, Eigen::Vector3d(0, 0, -3 * kPixel)},  // the frame, along z
      {side_by_side(), 0, Eigen::Vector3d(3.0 / 140, 0, 0)},     // object 0 sets the x extent
  };
  for (const Case& k : cases) {
    const Eigen::Vector3d lost = translation_descent(fixed, k.scene, k.object, k.move);
    const Eigen::Vector3d kept = translation_descent(differentiated, k.scene, k.object, k.move);
    EXPECT_GT(cosine(kept, k.move), 0.9);
    EXPECT_LT(lost.norm(), 1e-3 * kept.norm()) << lost.transpose() << " vs " << kept.transpose();
  }
}

// The descent direction for a small rotation of `object` about `axis`, as an
// angular vector: at identity dq/dω = (0, I/2), so dL/dω = dL/dq_xyz / 2.
Eigen::Vector3d rotation_descent(const Projector& projector, const Scene& scene, int object,
                                 const Eigen::Vector3d& axis, double angle) {
  Scene target = scene;
  target.poses[object].rotation = Pose::FromAxisAngle(axis, angle).rotation;
  const std::vector<float> goal = projector.project(target).images();
  const Projection p = projector.project(scene);
  const std::vector<float> g = ssd_gradient(p, goal);
  const Eigen::Vector4d dq = projector.backward(scene, p, as_vector(g)).rotation[object];
  return -0.5 * dq.tail<3>();
}

TEST(ProjectionGradient, RotationDescentTurnsTowardTheTarget) {
  const Projector projector;
  for (int object = 0; object < 2; ++object)
    for (int axis = 0; axis < 3; ++axis)
      for (double degrees : {-8.0, 6.0}) {
        const Scene scene = box_in_frame(object);
        const Eigen::Vector3d a = Eigen::Vector3d::Unit(axis);
        const Eigen::Vector3d descent =
            rotation_descent(projector, scene, object, a, degrees * M_PI / 180.0);
        EXPECT_GT(cosine(descent, a * degrees), 0.9)
            << "object " << object << " axis " << axis << " degrees " << degrees
            << " descent " << descent.transpose();
      }
}

// With dL/dU constant over one channel the image-axis estimates vanish
// inside the object (the kernels are antisymmetric), so only the exact
// depth path is left: L = c * sum U_channel and moving the object along
// the view's depth axis by e changes L by c * pixels * s * e * sign.
// `pixel` is one pixel in world units at the options' scale.
void expect_depth_path_matches_finite_differences(const ProjectionOptions& options, double pixel) {
  const Projector projector(options);
  for (int view = 0; view < 3; ++view) {
    const Scene scene = box_in_frame(1);
    const Projection p = projector.project(scene);
    const int channel = 2 * view + 1;
    const std::size_t plane = 100 * 100;
    std::vector<float> g(p.images().size(), 0.0f);
    std::fill(g.begin() + channel * plane, g.begin() + (channel + 1) * plane, 0.5f);
    const Eigen::Vector3d analytic = projector.backward(scene, p, as_vector(g)).translation[1];
    auto loss = [&](const Scene& s) {
      const Projection q = projector.project(s);
      double sum = 0;
      for (std::size_t k = 0; k < plane; ++k) sum += 0.5 * q.images()[channel * plane + k];
      return sum;
    };
    const int depth_axis = view == 0 ? 2 : (view == 1 ? 1 : 0);
    const double e = 1e-3 * pixel;  // far below a pixel: no pixel changes
    Scene plus = scene, minus = scene;
    plus.poses[1].translation[depth_axis] += e;
    minus.poses[1].translation[depth_axis] -= e;
    const double numeric = (loss(plus) - loss(minus)) / (2 * e);
    ASSERT_GT(std::abs(numeric), 0.0) << "view " << view;
    EXPECT_NEAR(analytic[depth_axis], numeric, 1e-2 * std::abs(numeric)) << "view " << view;
    for (int a = 0; a < 3; ++a) {
      if (a != depth_axis) {
        EXPECT_NEAR(analytic[a], 0.0, 1e-6 * std::abs(numeric)) << "view " << view;
      }
    }
  }
}

TEST(ProjectionGradient, DepthAxisPathMatchesFiniteDifferences) {
  expect_depth_path_matches_finite_differences(ProjectionOptions(), kPixel);
}

TEST(ProjectionGradient, MetricSpanKeepsTheDescentDirections) {
  // A fixed metric scale (1.5 m cube: 1 px = 1.5 / 98 m): the same descent
  // checks, including moving the frame, which sets every extent and so moves
  // the centre c - the differentiated centring carries that move.
  ProjectionOptions o;
  o.metric_span = 1.5;
  o.differentiate_normalization = true;
  const Projector projector(o);
  const double pixel = 1.5 / 98.0;
  for (const MoveCase& m : all_moves()) {
    for (int mover : {0, 1}) {
      const Scene scene = box_in_frame(mover);
      const Eigen::Vector3d move = Eigen::Vector3d::Unit(m.axis) * m.pixels * pixel;
      EXPECT_GT(cosine(translation_descent(projector, scene, m.object, move), move), 0.9)
          << "object " << m.object << " axis " << m.axis << " px " << m.pixels << " mover " << mover;
    }
  }
}

TEST(ProjectionGradient, MetricSpanDepthAxisPathMatchesFiniteDifferences) {
  // The same at a metric scale of 1.5 m (1 px = 1.5 / 98 m).
  ProjectionOptions o;
  o.metric_span = 1.5;
  expect_depth_path_matches_finite_differences(o, 1.5 / 98.0);
}

TEST(ProjectionGradient, ImageAxisKernelSignsAndEmptyPixelMask) {
  // One object pixel row; an impulse of dL/dU right of a pixel means moving
  // that pixel's content one step along +x raises L: positive x estimate.
  Scene s = box_in_frame(1);
  const Projector projector;
  const Projection p = projector.project(s);
  int r = -1, c = -1;
  for (int row = 0; row < 100 && r < 0; ++row)
    for (int col = 1; col < 99; ++col)
      if (p.at(1, row, col) > 0 && p.at(1, row, col + 1) > 0 && p.at(1, row + 1, col) > 0) {
        r = row;
        c = col;
        break;
      }
  ASSERT_GE(r, 0);
  std::vector<float> g(p.images().size(), 0.0f);
  const std::size_t plane = 100 * 100;
  g[1 * plane + r * 100 + (c + 1)] = 1.0f;
  const ImageAxisGradients ig = projector.image_axis_gradients(p, as_vector(g));
  EXPECT_FLOAT_EQ(ig.along_x[1 * plane + r * 100 + c], 1.0f);   // dx = +1: 1 / 1
  EXPECT_FLOAT_EQ(ig.along_y[1 * plane + r * 100 + c], 0.0f);   // same row
  g.assign(g.size(), 0.0f);
  g[1 * plane + (r + 1) * 100 + c] = 1.0f;
  const ImageAxisGradients iy = projector.image_axis_gradients(p, as_vector(g));
  EXPECT_FLOAT_EQ(iy.along_y[1 * plane + r * 100 + c], 1.0f);
  // Empty pixels get nothing, even next to the impulse.
  for (std::size_t k = 0; k < ig.along_x.size(); ++k) {
    if (p.images()[k] <= 0.5f) {
      ASSERT_EQ(ig.along_x[k], 0.0f);
      ASSERT_EQ(iy.along_y[k], 0.0f);
    }
  }
}

TEST(ProjectionGradient, PointGradientsChainToThePose) {
  // backward() must return the pose gradient implied by its own point
  // gradients through psi: dL/dt = sum g_i, dL/dq = sum (dp_i/dq)^T g_i.
  Scene s = box_in_frame(0);
  s.poses[0].rotation = Eigen::Quaterniond(0.9, 0.2, -0.3, 0.1);
  const Projector projector;
  const Projection p = projector.project(s);
  Scene target = s;
  target.poses[0].translation += Eigen::Vector3d(0.03, -0.02, 0.01);
  const std::vector<float> g = ssd_gradient(p, projector.project(target).images());
  const ProjectionGradient grad = projector.backward(s, p, as_vector(g));
  Eigen::Vector3d dt = Eigen::Vector3d::Zero();
  Eigen::Vector4d dq = Eigen::Vector4d::Zero();
  for (Eigen::Index i = 0; i < s.objects[0].size(); ++i) {
    const Eigen::Vector3d gi = grad.world_points.col(i).cast<double>();
    dt += gi;
    dq += Dpoint_Dq<double>(s.poses[0].wxyz(), s.objects[0].points.col(i).cast<double>())
              .transpose() * gi;
  }
  ASSERT_GT(dt.norm(), 0.0);
  EXPECT_LT((dt - grad.translation[0]).norm(), 1e-4 * dt.norm());
  EXPECT_LT((dq - grad.rotation[0]).norm(), 1e-4 * dq.norm());
}

}  // namespace
}  // namespace spatialrel
