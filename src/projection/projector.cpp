#include "spatialrel/projection.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "geometry/scene_checks.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/transform.hpp"

namespace spatialrel {
namespace {

// How one view reads a scaled point p' (docs/method.md §2). `axis` is the world axis
// and `inverted` says whether the view uses inv(v) = H - 1 - v of it.
struct AxisUse {
  int axis;
  bool inverted;
};
struct ViewAxes {
  AxisUse image_x, image_y, depth;
};
constexpr std::array<ViewAxes, 3> kViews = {{
    {{1, false}, {0, false}, {2, true}},   // U0 top:  x = y,      y = x,      d = inv(z)
    {{0, false}, {2, true}, {1, false}},   // U1 side: x = x,      y = inv(z), d = y
    {{1, true}, {2, true}, {0, false}},    // U2 side: x = inv(y), y = inv(z), d = x
}};

// d(image coordinate)/d(p'_axis): -1 for inverted axes.
inline float axis_sign(const AxisUse& a) { return a.inverted ? -1.0f : 1.0f; }

Eigen::MatrixXf make_kernel_x(GradientKernel kind, int size) {
  Eigen::MatrixXf k(size, size);
  if (kind == GradientKernel::kSobel) {
    // Correlation form: positive on the right, so the result estimates
    // +d/dx (the paper's S_x applied as a true convolution).
    k << -1, 0, 1, -2, 0, 2, -1, 0, 1;
    return k;
  }
  const int c = size / 2;
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      const int dx = x - c, dy = y - c;
      k(y, x) = (dx == 0 && dy == 0) ? 0.0f : static_cast<float>(dx) / (dx * dx + dy * dy);
    }
  }
  return k;
}

// The scene normalisation of docs/method.md §2 computed on the world points.
struct Normalization {
  float scale;
  // A fixed metric scale: points outside the cube are not drawn.
  bool clip;
  Eigen::Vector3f shift, min, max;
  std::array<Eigen::Index, 3> argmin, argmax;
};

Normalization normalize(const Eigen::Matrix3Xf& pts, const ProjectionOptions& o) {
  Normalization n{};
  // One pass over the columns (the matrix is column-major).
  Eigen::Vector3f lo = pts.col(0), hi = pts.col(0);
  n.argmin = {0, 0, 0};
  n.argmax = {0, 0, 0};
  for (Eigen::Index i = 1; i < pts.cols(); ++i) {
    for (int a = 0; a < 3; ++a) {
      const float v = pts(a, i);
      if (v < lo[a]) {
        lo[a] = v;
        n.argmin[a] = i;
      }
      if (v > hi[a]) {
        hi[a] = v;
        n.argmax[a] = i;
      }
    }
  }
  for (int a = 0; a < 3; ++a) {
    if (o.extent_quantum > 0.0) {
      // Truncation toward zero, as the reference's cast to int32 does; the
      // arithmetic stays in float to reproduce its rounding.
      const float inv = static_cast<float>(1.0 / o.extent_quantum);
      lo[a] = std::trunc(lo[a] * inv) / inv;
      hi[a] = std::trunc(hi[a] * inv) / inv;
    }
    n.min[a] = lo[a];
    n.max[a] = hi[a];
  }
  const Eigen::Vector3f span = n.max - n.min;
  const float max_span = span.maxCoeff();
  if (!(max_span > 0.0f) || !std::isfinite(max_span)) {
    throw DataError("all points coincide; the scene has no extent to project");
  }
  const float cube = static_cast<float>(o.resolution - 2);
  n.clip = o.metric_span > 0.0;
  n.scale = n.clip ? static_cast<float>(cube / o.metric_span) : cube / max_span;
  for (int a = 0; a < 3; ++a) {
    n.shift[a] = -n.min[a] * n.scale + (cube - span[a] * n.scale) / 2.0f;
  }
  return n;
}

Eigen::Matrix3Xf gather_world_points(const Scene& scene, std::array<Eigen::Index, 2>* sizes) {
  geometry::check_objects_and_poses(scene, std::string());
  const Eigen::Index n0 = scene.objects[0].points.cols(), n1 = scene.objects[1].points.cols();
  Eigen::Matrix3Xf pts(3, n0 + n1);
  for (int i = 0; i < 2; ++i) {
    const Eigen::Matrix3f r = scene.poses[i].rotation_matrix().cast<float>();
    const Eigen::Vector3f t = scene.poses[i].translation.cast<float>();
    auto dst = pts.middleCols(i == 0 ? 0 : n0, i == 0 ? n0 : n1);
    dst.noalias() = r * scene.objects[i].points;
    dst.colwise() += t;
  }
  if (!pts.allFinite()) throw DataError("a point has a NaN or infinite coordinate");
  (*sizes)[0] = n0;
  (*sizes)[1] = n1;
  return pts;
}

// Where a point with scaled coordinates q lands in view v, and its depth
// value. Forward and backward both use this, so the backward pass recomputes
// exactly the forward's pixels instead of storing them.
struct Landing {
  int pixel;  // row * H + col
  float value;
};
constexpr int kNotDrawn = -1;
// Whether a scaled point lies outside the cube [0, H - 2]^3 (metric scale
// only; with the scene's own scale every point is inside).
inline bool outside(const float* q, int H) {
  const float hi = static_cast<float>(H - 2);
  return !(q[0] >= 0.0f && q[0] <= hi && q[1] >= 0.0f && q[1] <= hi && q[2] >= 0.0f && q[2] <= hi);
}
inline Landing land(const ViewAxes& va, const float* q, int H, float depth_bias) {
  const float inv_base = static_cast<float>(H - 1);
  auto read = [&](const AxisUse& a) { return a.inverted ? inv_base - q[a.axis] : q[a.axis]; };
  auto to_index = [H](float v) {
    // Round half to even (the default FE_TONEAREST mode), like tf.round.
    const long r = std::lrint(v);
    return static_cast<int>(std::clamp<long>(r, 0, H - 1));
  };
  return {to_index(read(va.image_y)) * H + to_index(read(va.image_x)), read(va.depth) + depth_bias};
}

inline void scaled_point(const Eigen::Matrix3Xf& pts, Eigen::Index i, const Normalization& n,
                         float* q) {
  // Same operation order as the reference: p * s, then + shift.
  for (int a = 0; a < 3; ++a) q[a] = pts(a, i) * n.scale + n.shift[a];
}

// The forward pass shared by project() (with the z-buffer winners as tape)
// and project_images().
template <bool kTape>
void forward(const ProjectionOptions& o, const Eigen::Matrix3Xf& pts,
             const std::array<Eigen::Index, 2>& sizes, const Normalization& n, float* images,
             std::vector<std::int32_t>* winner) {
  const int H = o.resolution;
  const std::size_t plane = static_cast<std::size_t>(H) * H;
  constexpr float kEmpty = std::numeric_limits<float>::infinity();
  std::fill(images, images + 6 * plane, kEmpty);
  if constexpr (kTape) winner->assign(6 * plane, -1);
  for (int object = 0; object < 2; ++object) {
    const Eigen::Index begin = object == 0 ? 0 : sizes[0];
    const Eigen::Index end = begin + sizes[object];
    float* const views[3] = {images + object * plane, images + (2 + object) * plane,
                             images + (4 + object) * plane};
    for (Eigen::Index i = begin; i < end; ++i) {
      float q[3];
      scaled_point(pts, i, n, q);
      if (n.clip && outside(q, H)) continue;
      for (int v = 0; v < 3; ++v) {
        const Landing l = land(kViews[v], q, H, o.depth_bias);
        float& cell = views[v][l.pixel];
        if constexpr (kTape) {
          if (l.value < cell) {
            cell = l.value;
            (*winner)[(2 * v + object) * plane + l.pixel] = static_cast<std::int32_t>(i);
          }
        } else {
          cell = std::min(cell, l.value);
        }
      }
    }
  }
  for (std::size_t k = 0; k < 6 * plane; ++k) {
    if (images[k] == kEmpty) images[k] = 0.0f;
  }
}

}  // namespace

bool ProjectionOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (resolution < 8 || resolution > 4096) return fail("resolution must be in [8, 4096]");
  if (!std::isfinite(depth_bias) || depth_bias <= 0.0f) return fail("depth_bias must be > 0");
  if (!(extent_quantum >= 0.0) || !std::isfinite(extent_quantum)) {
    return fail("extent_quantum must be >= 0");
  }
  if (gradient_kernel_size < 3 || gradient_kernel_size % 2 == 0 || gradient_kernel_size > 31) {
    return fail("gradient_kernel_size must be odd and in [3, 31]");
  }
  if (gradient_kernel == GradientKernel::kSobel && gradient_kernel_size != 3) {
    return fail("the Sobel gradient kernel is 3 x 3 only");
  }
  if (!std::isfinite(image_axis_gain) || image_axis_gain <= 0.0f) {
    return fail("image_axis_gain must be > 0");
  }
  if (!std::isfinite(empty_threshold) || empty_threshold < 0.0f || empty_threshold >= depth_bias) {
    return fail("empty_threshold must be in [0, depth_bias)");
  }
  if (!(metric_span >= 0.0) || !(metric_span <= 100.0)) {
    return fail("metric_span must be 0 (each scene's own scale) or a side in (0, 100] m");
  }
  return true;
}

Projector::Projector(const ProjectionOptions& options) : options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) throw OptionsError("projection options: " + why);
  kernel_x_ = make_kernel_x(options_.gradient_kernel, options_.gradient_kernel_size);
}

std::size_t Projector::image_size() const {
  return 6 * static_cast<std::size_t>(options_.resolution) * options_.resolution;
}

Projection Projector::project(const Scene& scene) const {
  Projection p;
  p.resolution_ = options_.resolution;
  p.world_points_ = gather_world_points(scene, &p.object_sizes_);
  p.poses_ = scene.poses;
  const Normalization n = normalize(p.world_points_, options_);
  p.scale_ = n.scale;
  p.shift_ = n.shift;
  p.extent_min_ = n.min;
  p.extent_max_ = n.max;
  p.argmin_ = n.argmin;
  p.argmax_ = n.argmax;
  p.images_.resize(image_size());
  forward<true>(options_, p.world_points_, p.object_sizes_, n, p.images_.data(), &p.winner_);
  return p;
}

void Projector::project_images(const Scene& scene, float* out) const {
  std::array<Eigen::Index, 2> sizes{};
  const Eigen::Matrix3Xf pts = gather_world_points(scene, &sizes);
  const Normalization n = normalize(pts, options_);
  forward<false>(options_, pts, sizes, n, out, nullptr);
}

void Projector::project_batch(const std::vector<Scene>& scenes, float* out) const {
  const long count = static_cast<long>(scenes.size());
  const std::size_t stride = image_size();
  // Exceptions must not leave an OpenMP region: keep the first and rethrow.
  std::string first_error;
  long failed_scene = -1;
#pragma omp parallel for schedule(dynamic, 1)
  for (long k = 0; k < count; ++k) {
    try {
      project_images(scenes[static_cast<std::size_t>(k)], out + static_cast<std::size_t>(k) * stride);
    } catch (const std::exception& e) {
#pragma omp critical(spatialrel_project_batch)
      if (failed_scene < 0 || k < failed_scene) {
        failed_scene = k;
        first_error = e.what();
      }
    }
  }
  if (failed_scene >= 0) {
    throw DataError("scene " + std::to_string(failed_scene) + " of the batch: " + first_error);
  }
}

void Projector::check_image_gradient(const Projection& projection,
                                     const Eigen::Ref<const Eigen::VectorXf>& dL_dU) const {
  if (projection.resolution() != options_.resolution) {
    throw DataError("the projection is " + std::to_string(projection.resolution()) + " px, this projector's " +
                    std::to_string(options_.resolution) + " px");
  }
  if (static_cast<std::size_t>(dL_dU.size()) != image_size()) {
    throw DataError("the image gradient has " + std::to_string(dL_dU.size()) + " values, the projection " +
                    std::to_string(image_size()) + " (6 x " + std::to_string(options_.resolution) + " x " +
                    std::to_string(options_.resolution) + ")");
  }
}

ImageAxisGradients Projector::image_axis_gradients(const Projection& projection,
                                                   const Eigen::Ref<const Eigen::VectorXf>& dL_dU) const {
  check_image_gradient(projection, dL_dU);
  const int H = options_.resolution;
  const std::size_t plane = static_cast<std::size_t>(H) * H;
  ImageAxisGradients g;
  g.along_x.resize(6 * plane);
  g.along_y.resize(6 * plane);
  cv::Mat kx(kernel_x_.rows(), kernel_x_.cols(), CV_32F);
  for (int r = 0; r < kx.rows; ++r)
    for (int c = 0; c < kx.cols; ++c) kx.at<float>(r, c) = kernel_x_(r, c);
  const cv::Mat ky = kx.t();
  for (int ch = 0; ch < 6; ++ch) {
    // filter2D is a correlation with zero padding (SAME), like the
    // reference's depthwise_conv2d.
    const cv::Mat grad(H, H, CV_32F, const_cast<float*>(dL_dU.data() + ch * plane));
    cv::Mat gx(H, H, CV_32F, g.along_x.data() + ch * plane);
    cv::Mat gy(H, H, CV_32F, g.along_y.data() + ch * plane);
    cv::filter2D(grad, gx, CV_32F, kx, cv::Point(-1, -1), 0.0, cv::BORDER_CONSTANT);
    cv::filter2D(grad, gy, CV_32F, ky, cv::Point(-1, -1), 0.0, cv::BORDER_CONSTANT);
    const float* img = projection.images().data() + ch * plane;
    float* px = g.along_x.data() + ch * plane;
    float* py = g.along_y.data() + ch * plane;
    for (std::size_t k = 0; k < plane; ++k) {
      if (img[k] <= options_.empty_threshold) {
        px[k] = py[k] = 0.0f;
      } else {
        px[k] *= options_.image_axis_gain;
        py[k] *= options_.image_axis_gain;
      }
    }
  }
  return g;
}

ProjectionGradient Projector::backward(const Scene& scene, const Projection& projection,
                                       const Eigen::Ref<const Eigen::VectorXf>& dL_dU) const {
  const Eigen::Index total = projection.world_points_.cols();
  check_image_gradient(projection, dL_dU);
  for (int i = 0; i < 2; ++i) {
    // The pose Jacobians are taken at scene.poses: they must be the poses the
    // tape's points were transformed with.
    if (scene.objects[i].points.cols() != projection.object_sizes_[i] ||
        scene.poses[i] != projection.poses_[i]) {
      throw DataError("backward() needs the scene the projection was made from (object " +
                      std::to_string(i) + " differs)");
    }
  }
  const int H = options_.resolution;
  const std::size_t plane = static_cast<std::size_t>(H) * H;
  const ImageAxisGradients axis_grad = image_axis_gradients(projection, dL_dU);

  // dL/dp' for every point (scaled frame).
  Eigen::Matrix3Xf g_scaled = Eigen::Matrix3Xf::Zero(3, total);
  Normalization n{};
  n.scale = projection.scale_;
  n.shift = projection.shift_;
  n.clip = options_.metric_span > 0.0;
  const Eigen::Index n0 = projection.object_sizes_[0];
  std::vector<std::int32_t> pixel_of(static_cast<std::size_t>(total));
  std::vector<std::int32_t> count(2 * plane);
  for (int v = 0; v < 3; ++v) {
    const ViewAxes& va = kViews[v];
    // Each pixel's image-axis gradient is shared by the points that land in
    // it: count them first.
    std::fill(count.begin(), count.end(), 0);
    for (Eigen::Index i = 0; i < total; ++i) {
      float q[3];
      scaled_point(projection.world_points_, i, n, q);
      if (n.clip && outside(q, H)) {
        pixel_of[static_cast<std::size_t>(i)] = kNotDrawn;
        continue;
      }
      const int pixel = land(va, q, H, options_.depth_bias).pixel;
      pixel_of[static_cast<std::size_t>(i)] = pixel;
      ++count[(i < n0 ? 0 : plane) + pixel];
    }
    const float sx = axis_sign(va.image_x), sy = axis_sign(va.image_y);
    const float* gx = axis_grad.along_x.data() + 2 * v * plane;  // both objects' channels
    const float* gy = axis_grad.along_y.data() + 2 * v * plane;
    for (Eigen::Index i = 0; i < total; ++i) {
      if (pixel_of[static_cast<std::size_t>(i)] == kNotDrawn) continue;
      const std::size_t slot = (i < n0 ? 0 : plane) + pixel_of[static_cast<std::size_t>(i)];
      const float share = 1.0f / static_cast<float>(count[slot]);
      g_scaled(va.image_x.axis, i) += sx * share * gx[slot];
      g_scaled(va.image_y.axis, i) += sy * share * gy[slot];
    }
    // Depth axis: the z-buffer winner of each pixel.
    const float sd = axis_sign(va.depth);
    for (std::size_t k = 2 * v * plane; k < 2 * (v + 1) * plane; ++k) {
      const std::int32_t w = projection.winner_[k];
      if (w >= 0) g_scaled(va.depth.axis, w) += sd * dL_dU[static_cast<Eigen::Index>(k)];
    }
  }

  ProjectionGradient out;
  out.world_points = projection.scale_ * g_scaled;
  if (options_.differentiate_normalization) {
    // p' = s (p - c) + (H - 2) / 2; see the header for the derivation.
    const float s = projection.scale_;
    const Eigen::Vector3f c = (projection.extent_min_ + projection.extent_max_) / 2.0f;
    const Eigen::Vector3f sum_g = g_scaled.rowwise().sum();
    const float dL_ds =
        (g_scaled.array() * (projection.world_points_.colwise() - c).array()).sum();
    const Eigen::Vector3f dL_dc = -s * sum_g;
    const Eigen::Vector3f span = projection.extent_max_ - projection.extent_min_;
    Eigen::Index major = 0;
    span.maxCoeff(&major);
    for (int a = 0; a < 3; ++a) {
      out.world_points(a, projection.argmin_[a]) += 0.5f * dL_dc[a];
      out.world_points(a, projection.argmax_[a]) += 0.5f * dL_dc[a];
    }
    if (options_.metric_span <= 0.0) {  // a metric scale does not depend on the points
      out.world_points(major, projection.argmax_[major]) += dL_ds * (-s / span[major]);
      out.world_points(major, projection.argmin_[major]) += dL_ds * (s / span[major]);
    }
  }

  for (int i = 0; i < 2; ++i) {
    const Eigen::Index begin = i == 0 ? 0 : n0;
    accumulate_pose_gradient<double>(scene.poses[i].wxyz(), scene.objects[i].points,
                                     out.world_points.middleCols(begin, projection.object_sizes_[i]),
                                     &out.translation[i], &out.rotation[i]);
  }
  return out;
}

}  // namespace spatialrel
