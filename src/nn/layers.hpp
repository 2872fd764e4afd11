// Layers of the metric network, as functions on strided channel planes.
//
// Contract, once for all layers: every layer is a pair forward/backward.
// forward maps its input x to y; backward receives dL/dy and produces dL/dx
// (and dL/dparameters where there are any). Gradients are ADDED to the
// output buffers of backward (callers zero them first), so contributions of
// several images or views accumulate without extra copies.
//
// A tensor of C planes of H x W is addressed through a PlaneLayout:
// element (c, y, x) lives at offset + c * plane + y * row + x * col. The network
// keeps its activations in the padded layouts of kernels.hpp and passes the
// matching layouts; tests use the dense layout {0, W, H * W}.
#pragma once

#include <cstddef>

#include "nn/kernels.hpp"

namespace spatialrel::nn {

struct PlaneLayout {
  std::ptrdiff_t offset = 0;
  std::ptrdiff_t row = 0;
  std::ptrdiff_t plane = 0;
  std::ptrdiff_t col = 1;  // only max-pooling accepts col != 1
  std::ptrdiff_t at(int c, int y, int x) const { return offset + c * plane + y * row + x * col; }
};
inline PlaneLayout dense_layout(int H, int W) {
  return {0, W, static_cast<std::ptrdiff_t>(H) * W};
}

// Output size of 2x2 max-pooling with stride 2 and SAME (ceil) border: the
// last window of an odd size covers one row/column only.
inline int pooled_size(int n) { return (n + 1) / 2; }

// y(c, i, j) = max over the window rows 2i..2i+1, columns 2j..2j+1 (clipped).
template <typename S>
void maxpool_forward(const S* x, PlaneLayout lx, int C, int H, int W, S* y, PlaneLayout ly);
// dx at each window's argmax (the first maximum in row-major window order,
// the element forward returned) += dy. Other elements get nothing.
// With elu = true, x is the output of an ELU and dx gets dL/d(ELU input)
// instead: dy * ELU'(x_max) (the fused conv -> ELU -> pool backward; the
// other elements of a window have zero gradient through both).
template <typename S>
void maxpool_backward(const S* x, PlaneLayout lx, int C, int H, int W, const S* dy,
                      PlaneLayout ldy, S* dx, PlaneLayout ldx, bool elu = false);

// Copies C planes between layouts (y = x).
template <typename S>
void copy_planes(const S* x, PlaneLayout lx, int C, int H, int W, S* y, PlaneLayout ly);

// ELU (alpha = 1): y = x for x > 0, exp(x) - 1 otherwise; in place.
template <typename S>
void elu_forward(S* x, std::ptrdiff_t n);
// Backward from the OUTPUT y: dy/dx = 1 for y > 0, y + 1 = exp(x) otherwise.
// Multiplies g (holding dL/dy) in place by dy/dx, so g becomes dL/dx.
template <typename S>
void elu_backward_inplace(const S* y, PlaneLayout ly, int C, int H, int W, S* g, PlaneLayout lg);
template <typename S>
void elu_backward_inplace(const S* y, S* g, std::ptrdiff_t n);

// dout_t(y * W + x, c) = g(c, y, x), and 0 for the padding channels
// c in [C, co_stride(C)) (the weight-gradient input of kernels.hpp).
template <typename S>
void transpose_output_gradient(const S* g, PlaneLayout lg, int C, int H, int W, S* dout_t);
// dw(o, tap) += dwt(tap, o): back from the transposed weight gradient.
template <typename S>
void add_transposed_weight_gradient(const S* dwt, int co, int taps, S* dw);

// Geometry of one stride-1 SAME k x k convolution on H x W images in the
// flattened padded layout of kernels.hpp.
struct ConvGeometry {
  int ci = 0, co = 0, k = 0, H = 0, W = 0;
  int pad_before = 0;  // (k - 1) / 2, TensorFlow / PyTorch 'same'
  int pad_after = 0;   // k - 1 - pad_before
  int Hp = 0, Wp = 0;
  std::ptrdiff_t in_plane = 0;   // padded plane incl. tail
  std::ptrdiff_t positions = 0;  // computed output positions per plane
  ConvGeometry() = default;
  ConvGeometry(int ci, int co, int k, int H, int W);
  // The forward input: image at (pad_before, pad_before).
  PlaneLayout input_layout() const { return {pad_before * (Wp + 1), Wp, in_plane}; }
  // Conv outputs (and input gradients): position y * Wp + x.
  PlaneLayout output_layout() const { return {0, Wp, positions}; }
  // The input of the input-gradient convolution: dL/dout at (pad_after,
  // pad_after), the padding mirrored.
  PlaneLayout dout_layout() const { return {pad_after * (Wp + 1), Wp, in_plane}; }
  std::ptrdiff_t dout_t_size() const {
    return static_cast<std::ptrdiff_t>(H) * W * co_stride(co);
  }
  std::ptrdiff_t flops() const { return 2LL * ci * co * k * k * H * W; }
};

// Convenience wrappers on dense NCHW tensors (one image) over the fast
// kernels, used by tests and as the documented meaning of the kernels:
//   out(o, y, x) = b(o) + sum_{i, u, v} w(o, i, u, v) in(i, y + u - pb, x + v - pb)
// with zeros outside the image. `table` null means kernels<S>().
// `channel_vector` selects KernelTable::conv_cv instead of conv.
template <typename S>
void conv2d_forward(const ConvGeometry& g, const S* in, const S* w, const S* b, S* out,
                    const KernelTable<S>* table = nullptr, bool channel_vector = false);
// din += dL/din (null to skip), dw += dL/dw, db += dL/db (null to skip).
template <typename S>
void conv2d_backward(const ConvGeometry& g, const S* in, const S* w, const S* dout, S* din, S* dw,
                     S* db, const KernelTable<S>* table = nullptr, bool channel_vector = false);

}  // namespace spatialrel::nn
