// The bf16 path of the network engine (Precision::kBf16): every convolution
// (forward, input gradient, weight gradient) and every dense layer runs on
// the AMX tiles of amx.hpp with bf16 operands and fp32 accumulation; the
// bias, max-pooling, ELU, dropout, the loss, the gradients handed between
// layers before their rounding, the weight gradients and the optimiser stay
// fp32, and the master weights are the fp32 parameters (packed to bf16 anew
// on every set_parameters).
//
// Per view image the tape keeps each convolution's input as a bf16 CL plane
// (amx.hpp) and, for pooled blocks, which window element won (one byte per
// pooled value): about a sixth of the fp32 engine's tape. The ELU
// derivative in backward comes from the block's output, i.e. from the next
// convolution's bf16 input (the last block's from the fp32 features).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>
#include <vector>

#include <Eigen/Core>

#include "nn/amx.hpp"
#include "nn/plan.hpp"

namespace spatialrel::nn {

// A copyable buffer aligned to 64 bytes (tile rows and cache lines), left
// uninitialised on allocation.
template <typename T>
class AlignedBuffer {
 public:
  AlignedBuffer() = default;
  explicit AlignedBuffer(std::size_t n) { resize(n); }
  AlignedBuffer(const AlignedBuffer& o) : AlignedBuffer(o.size_) {
    if (size_ > 0) std::copy(o.data(), o.data() + size_, data());
  }
  AlignedBuffer& operator=(const AlignedBuffer& o) {
    if (this != &o) {
      resize(o.size_);
      if (size_ > 0) std::copy(o.data(), o.data() + size_, data());
    }
    return *this;
  }
  AlignedBuffer(AlignedBuffer&&) noexcept = default;
  AlignedBuffer& operator=(AlignedBuffer&&) noexcept = default;

  // Keeps the memory when it is large enough (the contents are then stale).
  void resize(std::size_t n) {
    if (n > capacity_) {
      const std::size_t bytes = (n * sizeof(T) + 63) / 64 * 64;
      p_.reset(static_cast<T*>(std::aligned_alloc(64, bytes)));
      if (p_ == nullptr) throw std::bad_alloc();
      capacity_ = n;
    }
    size_ = n;
  }
  T* data() { return p_.get(); }
  const T* data() const { return p_.get(); }
  std::size_t size() const { return size_; }

 private:
  struct Free {
    void operator()(T* p) const { std::free(p); }
  };
  std::unique_ptr<T, Free> p_;
  std::size_t size_ = 0, capacity_ = 0;
};

// One conv stage in the bf16 layouts.
struct Bf16Stage {
  int ci = 0, co = 0, k = 0, H = 0, W = 0, Wp = 0;
  int pad_before = 0, pad_after = 0;
  bool elu = false, pool = false;
  int out_h = 0, out_w = 0;
  std::ptrdiff_t plane = 0;      // pixels of one CL / planar plane, tail included
  std::ptrdiff_t positions = 0;  // computed output positions, a multiple of 32
  int chunks_fwd = 0, ntiles_fwd = 0;  // forward conv: K chunks per kernel row, output tiles
  int chunks_bwd = 0, ntiles_bwd = 0;  // input-gradient conv
  std::ptrdiff_t weight_offset = 0, bias_offset = 0;  // into the fp32 parameters
  std::ptrdiff_t packed_fwd = 0, packed_bwd = 0;      // into the packed bf16 weights
  std::ptrdiff_t tape_in = 0, tape_argmax = 0;        // bytes into one image's tape
  // Weight gradient (AmxWeightGradArgs): groups of taps and where their
  // accumulators start (floats into one thread's accumulators).
  bool channel_groups = true;
  int groups = 0, cgroups = 0, planes = 0;  // planes of the planar input copy
  std::ptrdiff_t acc_offset = 0;
};

struct Bf16DenseStage {
  int in = 0, out = 0;
  int in_k = 0, in_n = 0;    // `in` rounded up to 32 (K of forward) and to 16 (N of backward)
  int out_k = 0, out_n = 0;  // `out` rounded up to 32 and to 16
  std::ptrdiff_t weight_offset = 0;
  std::ptrdiff_t packed_fwd = 0, packed_bwd = 0;
};

class Bf16Path {
 public:
  Bf16Path() = default;
  Bf16Path(const NetworkArchitecture& arch, const Plan& plan);

  // Packs the weights of `params` (the fp32 parameter vector).
  void set_parameters(const float* params);

  std::ptrdiff_t tape_bytes() const { return tape_bytes_; }

  // Per-thread work buffers, grown on first use.
  struct Scratch {
    AlignedBuffer<std::uint8_t> image;  // a tape image when the pass keeps none
    AlignedBuffer<float> f32a, f32b;    // conv outputs / input gradients
    AlignedBuffer<bf16> g, pairs, planar;
  };

  // One view image: raw planar input -> its `view_features` fp32 features
  // (planar c, y, x); the activations go to `image` (tape_bytes()).
  void forward_image(const AmxKernels& K, const float* params, const float* raw,
                     std::uint8_t* image, float* features, Scratch* s, bool parallel) const;
  // From dL/d(features) of the image: dL/d(raw input) into `draw` (null to
  // skip), bias gradients added to `dparams` and conv weight gradients to
  // `acc` (both null to skip the weight gradients).
  void backward_image(const AmxKernels& K, const std::uint8_t* image, const float* features,
                      const float* dfeatures, float* draw, float* dparams, float* acc, Scratch* s,
                      bool parallel) const;
  // Floats of one thread's weight-gradient accumulators, and their addition
  // to the weight gradients in the parameter order.
  std::ptrdiff_t accumulator_size() const { return acc_size_; }
  void add_weight_gradients(const float* acc, float* dparams) const;

  // Dense stage i without bias: z = W x for the columns of x.
  void dense_forward(const AmxKernels& K, int i, const Eigen::MatrixXf& x, Eigen::MatrixXf* z) const;
  // dx = W^T dz (null to skip); dW += dz x^T into dparams (null to skip).
  void dense_backward(const AmxKernels& K, int i, const Eigen::MatrixXf& dz,
                      const Eigen::MatrixXf& x, Eigen::MatrixXf* dx, float* dparams) const;

 public:
  bool empty() const { return conv_.empty(); }
  const std::vector<Bf16Stage>& stages() const { return conv_; }

 private:
  std::vector<Bf16Stage> conv_;
  std::vector<Bf16DenseStage> dense_;
  AlignedBuffer<bf16> packed_;
  std::ptrdiff_t tape_bytes_ = 0, acc_size_ = 0;
  int resolution_ = 0, channels_ = 0;
  float input_scale_ = 1, input_offset_ = 0;
};

// The geometry of a conv stage in the bf16 layouts (offsets left 0).
Bf16Stage make_bf16_stage(const ConvGeometry& g, bool elu, bool pool);

// The layer-level bf16 operations on dense NCHW tensors (one image), for the
// tests: the same packing, layouts and kernels as the engine.
//   out(o, y, x) = b(o) + sum_{i, u, v} w(o, i, u, v) in(i, y + u - pb, x + v - pb)
// with zeros outside the image (SAME, stride 1).
void conv2d_forward_bf16(const AmxKernels& K, const ConvGeometry& g, const float* in,
                         const float* w, const float* b, float* out);
// Of L = sum(dout .* out): din = dL/din (null to skip), dw = dL/dw and
// db = dL/db, all set, not accumulated.
void conv2d_backward_bf16(const AmxKernels& K, const ConvGeometry& g, const float* in,
                          const float* w, const float* dout, float* din, float* dw, float* db);
// z = W x, dx = W^T dz, dW = dz x^T for a dense layer without bias, W out x
// in, batches of column vectors.
Eigen::MatrixXf dense_forward_bf16(const AmxKernels& K, const Eigen::MatrixXf& w,
                                   const Eigen::MatrixXf& x);
void dense_backward_bf16(const AmxKernels& K, const Eigen::MatrixXf& w, const Eigen::MatrixXf& x,
                         const Eigen::MatrixXf& dz, Eigen::MatrixXf* dx, Eigen::MatrixXf* dw);

}  // namespace spatialrel::nn
