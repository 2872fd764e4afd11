// rho (paper Sec. IV-A, IV-B, Fig. 3 and 5; docs/method.md §2, §3): the orthogonal depth
// projection of a two-object scene to three views, and its hand-written
// backward pass from dL/d(images) to dL/d(points) and on to dL/d(pose).
//
// Forward (docs/method.md §2). One scale for the whole scene: with min/max per axis over
// the points of both objects, span = max - min and
//     s = (H - 2) / max(span),   p' = s p + shift,
//     shift = -min s + ((H - 2) - span s) / 2,
// i.e. p' = s (p - c) + (H - 2) / 2 with c = (min + max) / 2: the scene sits
// centred in the cube [0, H-2]^3. Three views, inv(v) = H - 1 - v:
//
//     view     image x    image y    depth
//     U0 top   y          x          inv(z)   (higher points are nearer)
//     U1 side  x          inv(z)     y
//     U2 side  inv(y)     inv(z)     x
//
// pixel = (round(image y), round(image x)) with round half to even. Six
// channels, channel = 2 * view + object: [U0 o0, U0 o1, U1 o0, U1 o1, U2 o0,
// U2 o1]. A pixel keeps the smallest depth among its points (z-buffer) plus
// the depth bias (100); an empty pixel is 0. Images are row-major, channel
// after channel: value(c, row, col) = data[(c * H + row) * H + col].
//
// Backward (docs/method.md §3). Given G = dL/dU:
//  * depth axis: G at a pixel goes to the point that won its z-buffer, along
//    the view's depth axis (with the sign of the table);
//  * image axes: G is correlated with a derivative kernel K_x (K_y its
//    transpose) to estimate how L changes when the pixel's content moves by
//    one pixel along image x (y); the result is set to 0 at empty pixels
//    (value <= 0.5), mapped to its world axis with the table's sign, and
//    shared equally by the points that fall into the pixel - the object is
//    treated as solid, every point of the pixel's column moves with it, and
//    the shares sum to the pixel's value so the pose gradient does not
//    depend on the sampling density;
//  * every point sums what it receives from the three views, the sum is
//    multiplied by s (dp'/dp) and chained through psi (transform.hpp).
// The scene normalisation (s, c) is a constant by default, as in the
// reference implementation. With differentiate_normalization = true its
// derivative is added as well: the points that define the extent receive
//     dL/dc_a = -s sum_i dL/dp'_ia          (half each to the min and max point)
//     dL/ds   = sum_i dL/dp'_i . (p_i - c)   (through s = (H-2)/span_A of the
//                                             largest axis A: -s/span_A to its
//                                             max point, +s/span_A to its min)
// which matters when the object that moves is the one that sets the extent.
//
// Metric scale (metric_span > 0). The paper's s makes every scene fill the
// cube, so the images show sizes and gaps only relative to the scene: two
// boxes 10 cm apart look like two boxes of half the size 5 cm apart. With a
// metric span S (m) the scale is fixed instead,
//     s = (H - 2) / S,   p' = s (p - c) + (H - 2) / 2,
// c the centre of the scene's box as above: one pixel is S / (H - 2) metres
// in every scene, so the images keep absolute size and distance. Points with
// a scaled coordinate outside [0, H - 2] (further than S / 2 from c along
// some axis) are not drawn and get no gradient. dL/ds is then 0 and only
// the centring term dL/dc of differentiate_normalization remains.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "spatialrel/scene.hpp"

namespace spatialrel {

enum class GradientKernel {
  // g[y][x] = dx / (dx^2 + dy^2) (0 at the centre) for any odd size; the
  // reference implementation's choice (5 x 5).
  kInverseDistance,
  // The 3 x 3 Sobel kernel of the paper ([1 2 1] smoothing, [-1 0 1] derivative).
  kSobel,
};

struct ProjectionOptions {
  // H = W of every view. The network expects the size it was trained with.
  int resolution = 100;
  // Added to the depth of every object pixel so objects stand apart from the
  // empty background (0).
  float depth_bias = 100.0f;
  // The reference implementation truncates coordinates to multiples of
  // 1e-4 (0.1 mm for metres) before it takes the scene's min and max; the
  // golden projections only match pixel for pixel with the same rule. 0 uses
  // the exact extremes.
  double extent_quantum = 1e-4;

  GradientKernel gradient_kernel = GradientKernel::kInverseDistance;
  // Odd, >= 3; must be 3 for kSobel.
  int gradient_kernel_size = 5;
  // Pixels whose value is <= this are empty: no image-axis gradient there.
  float empty_threshold = 0.5f;
  // Multiplier of the image-axis estimate at an object pixel, relative to the
  // exact depth-axis path. 1 is the reference's plain mask. The first-order
  // change of L when a view's content moves by d pixels is
  //     dL/dd = -sum_x U'(x) dU/dx(x) = sum_x U(x) (K * U')(x)
  // for an antisymmetric difference kernel K, i.e. the masked estimate
  // weighted by the pixel value U (100..H+100); `image_axis_gain` stands in
  // for that factor (docs/method.md §3; measurements of the backward pass:
  // docs/results/projection.md).
  float image_axis_gain = 1.0f;
  // Also differentiate through the scene's scale and centring (see above).
  bool differentiate_normalization = false;
  // The side of the cube the views show, in metres: 0 scales each scene to
  // its own extent (the paper's normalisation); > 0 a fixed metric scale
  // that keeps absolute size (see above). A model records which it was
  // trained with.
  double metric_span = 0.0;

  bool IsValid(std::string* why) const;
};

// The forward result together with what the backward pass needs (the "tape").
// Cheap to move; copying copies the tape.
class Projection {
 public:
  static constexpr int kViews = 3;
  static constexpr int kChannels = 6;

  int resolution() const { return resolution_; }
  // 6 x H x H values, layout as documented above.
  const std::vector<float>& images() const { return images_; }
  float at(int channel, int row, int col) const {
    return images_[(static_cast<std::size_t>(channel) * resolution_ + row) * resolution_ + col];
  }
  // The normalisation p' = scale * p + shift that was applied.
  float scale() const { return scale_; }
  const Eigen::Vector3f& shift() const { return shift_; }
  // World-frame points of both objects, object 0 first (3 x (N0 + N1)).
  const Eigen::Matrix3Xf& world_points() const { return world_points_; }
  std::array<Eigen::Index, 2> object_sizes() const { return object_sizes_; }

 private:
  friend class Projector;
  int resolution_ = 0;
  std::vector<float> images_;
  float scale_ = 0.0f;
  Eigen::Vector3f shift_ = Eigen::Vector3f::Zero();
  Eigen::Vector3f extent_min_ = Eigen::Vector3f::Zero();
  Eigen::Vector3f extent_max_ = Eigen::Vector3f::Zero();
  std::array<Eigen::Index, 3> argmin_{};  // point defining min per world axis
  std::array<Eigen::Index, 3> argmax_{};
  Eigen::Matrix3Xf world_points_;
  std::array<Eigen::Index, 2> object_sizes_{};
  std::array<Pose, 2> poses_;  // of the projected scene, checked by backward()
  // [channel][pixel]: index of the point that won the z-buffer, -1 if empty.
  // The pixel of every point is recomputed in backward(), not stored.
  std::vector<std::int32_t> winner_;
};

// dL/d(pose) of both objects and dL/d(world points), from one backward pass.
struct ProjectionGradient {
  std::array<Eigen::Vector3d, 2> translation{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  // With respect to the raw (w, x, y, z) quaternion, through its normalisation.
  std::array<Eigen::Vector4d, 2> rotation{Eigen::Vector4d::Zero(), Eigen::Vector4d::Zero()};
  // 3 x (N0 + N1), world frame, object 0 first.
  Eigen::Matrix3Xf world_points;
};

// Image-axis gradient maps (docs/method.md §3), each 6 x H x H like the images.
struct ImageAxisGradients {
  std::vector<float> along_x;
  std::vector<float> along_y;
};

// Stateless apart from its options: all methods are const and safe to call
// from several threads at once.
class Projector {
 public:
  // Throws OptionsError when !options.IsValid().
  explicit Projector(const ProjectionOptions& options = ProjectionOptions());

  const ProjectionOptions& options() const { return options_; }
  int resolution() const { return options_.resolution; }
  // Number of floats of one scene's images: 6 * H * H.
  std::size_t image_size() const;

  // Forward pass with the tape for backward(). Throws DataError when an
  // object is empty, a coordinate or pose is not finite, or all points
  // coincide.
  Projection project(const Scene& scene) const;
  // Forward only: writes image_size() floats to `out`.
  void project_images(const Scene& scene, float* out) const;
  // Forward only for many scenes, in parallel (OpenMP); scene k goes to
  // out + k * image_size().
  void project_batch(const std::vector<Scene>& scenes, float* out) const;

  // The image-axis gradients of dL/dU, masked at the empty pixels of
  // `projection`. dL_dU has image_size() values in the layout of the images,
  // e.g. a column of Network::input_gradient. Throws DataError when its size
  // or the projection's resolution differs from this projector's.
  ImageAxisGradients image_axis_gradients(const Projection& projection,
                                          const Eigen::Ref<const Eigen::VectorXf>& dL_dU) const;
  // Full backward pass to the points and the poses of `scene`, which must be
  // the scene `projection` was made from (same point counts and poses;
  // DataError otherwise, as for a gradient of the wrong size).
  ProjectionGradient backward(const Scene& scene, const Projection& projection,
                              const Eigen::Ref<const Eigen::VectorXf>& dL_dU) const;

 private:
  void check_image_gradient(const Projection& projection,
                            const Eigen::Ref<const Eigen::VectorXf>& dL_dU) const;
  ProjectionOptions options_;
  Eigen::MatrixXf kernel_x_;  // correlation kernel for d/d(image x)
};

}  // namespace spatialrel
