#include "nn/layers.hpp"

#include <algorithm>
#include <vector>

#include "spatialrel/error.hpp"

namespace spatialrel::nn {

ConvGeometry::ConvGeometry(int ci_, int co_, int k_, int H_, int W_)
    : ci(ci_), co(co_), k(k_), H(H_), W(W_) {
  pad_before = (k - 1) / 2;
  pad_after = k - 1 - pad_before;
  Hp = H + k - 1;
  Wp = W + k - 1;
  in_plane = round_up(static_cast<std::ptrdiff_t>(Hp) * Wp + plane_tail(k), 16);
  positions = round_up(static_cast<std::ptrdiff_t>(H) * Wp, kPositionAlign);
}

template <typename S>
void maxpool_forward(const S* x, PlaneLayout lx, int C, int H, int W, S* y, PlaneLayout ly) {
  const int Ho = pooled_size(H), Wo = pooled_size(W);
  for (int c = 0; c < C; ++c) {
    for (int i = 0; i < Ho; ++i) {
      const S* r0 = x + lx.at(c, 2 * i, 0);
      const S* r1 = 2 * i + 1 < H ? r0 + lx.row : r0;
      S* out = y + ly.at(c, i, 0);
      for (int j = 0; j < Wo; ++j) {
        const int x0 = 2 * j, x1 = std::min(2 * j + 1, W - 1);
        out[j] = std::max(std::max(r0[x0], r0[x1]), std::max(r1[x0], r1[x1]));
      }
    }
  }
}

template <typename S>
void maxpool_backward(const S* x, PlaneLayout lx, int C, int H, int W, const S* dy,
                      PlaneLayout ldy, S* dx, PlaneLayout ldx, bool elu) {
  const int Ho = pooled_size(H), Wo = pooled_size(W);
  const std::ptrdiff_t col = ldx.col;
  // Window rows outermost: with the transposed target (col = channels) one
  // pair of rows of all channels stays in L1 while every channel writes it.
  for (int i = 0; i < Ho; ++i) {
    for (int c = 0; c < C; ++c) {
      // A clipped window repeats its last row/column; with the strict '>'
      // below a repeated element never wins, so the argmax is the first
      // maximum in row-major order, as in forward.
      const int y0 = 2 * i, y1 = std::min(2 * i + 1, H - 1);
      const S* r0 = x + lx.at(c, y0, 0);
      const S* r1 = x + lx.at(c, y1, 0);
      S* d0 = dx + ldx.at(c, y0, 0);
      S* d1 = dx + ldx.at(c, y1, 0);
      const S* g = dy + ldy.at(c, i, 0);
      for (int j = 0; j < Wo; ++j) {
        const int x0 = 2 * j, x1 = std::min(2 * j + 1, W - 1);
        // Branch-free: which element wins is data-dependent and would defeat
        // the branch predictor. k = 0..3 numbers the window in row-major order.
        const S a = r0[x0], b = r0[x1], e = r1[x0], f = r1[x1];
        int k = static_cast<int>(b > a);
        S best = std::max(a, b);
        k += static_cast<int>(e > best) * (2 - k);
        best = std::max(best, e);
        k += static_cast<int>(f > best) * (3 - k);
        best = std::max(best, f);
        S* target = d0 + x0 * col + (k & 1) * (x1 - x0) * col + (k >> 1) * (d1 - d0);
        const S factor = !elu || best > S(0) ? S(1) : best + S(1);
        *target += g[j] * factor;
      }
    }
  }
}

template <typename S>
void copy_planes(const S* x, PlaneLayout lx, int C, int H, int W, S* y, PlaneLayout ly) {
  SPATIALREL_CHECK(lx.col == 1 && ly.col == 1, "copy_planes needs contiguous rows");
  for (int c = 0; c < C; ++c)
    for (int i = 0; i < H; ++i) std::copy_n(x + lx.at(c, i, 0), W, y + ly.at(c, i, 0));
}

template <typename S>
void elu_forward(S* x, std::ptrdiff_t n) {
  kernels<S>().elu(x, n);
}

template <typename S>
void elu_backward_inplace(const S* y, PlaneLayout ly, int C, int H, int W, S* g, PlaneLayout lg) {
  for (int c = 0; c < C; ++c) {
    for (int i = 0; i < H; ++i) {
      const S* yr = y + ly.at(c, i, 0);
      S* gr = g + lg.at(c, i, 0);
      for (int j = 0; j < W; ++j) gr[j] *= yr[j] > S(0) ? S(1) : yr[j] + S(1);
    }
  }
}

template <typename S>
void elu_backward_inplace(const S* y, S* g, std::ptrdiff_t n) {
  for (std::ptrdiff_t i = 0; i < n; ++i) g[i] *= y[i] > S(0) ? S(1) : y[i] + S(1);
}

template <typename S>
void transpose_output_gradient(const S* g, PlaneLayout lg, int C, int H, int W, S* dout_t) {
  const int stride = co_stride(C);
  // Row by row: the rows of dout_t being written stay in cache while every
  // channel fills its column.
  for (int y = 0; y < H; ++y) {
    S* o = dout_t + static_cast<std::ptrdiff_t>(y) * W * stride;
    for (int c = 0; c < C; ++c) {
      const S* r = g + lg.at(c, y, 0);
      for (int x = 0; x < W; ++x) o[x * stride + c] = r[x];
    }
    if (stride > C)
      for (int x = 0; x < W; ++x) std::fill_n(o + x * stride + C, stride - C, S(0));
  }
}

template <typename S>
void add_transposed_weight_gradient(const S* dwt, int co, int taps, S* dw) {
  const int stride = co_stride(co);
  for (int o = 0; o < co; ++o)
    for (int t = 0; t < taps; ++t) dw[static_cast<std::ptrdiff_t>(o) * taps + t] += dwt[t * stride + o];
}

template <typename S>
void conv2d_forward(const ConvGeometry& g, const S* in, const S* w, const S* b, S* out,
                    const KernelTable<S>* table, bool channel_vector) {
  if (table == nullptr) table = &kernels<S>();
  std::vector<S> pad(g.ci * g.in_plane, S(0)), res(g.co * g.positions);
  std::vector<S> packed(channel_vector ? packed_transposed_size(g.co, g.ci, g.k)
                                       : packed_conv_size(g.co, g.ci, g.k));
  if (channel_vector) {
    pack_conv_weights_transposed(w, g.co, g.ci, g.k, false, packed.data());
  } else {
    pack_conv_weights(w, g.co, g.ci, g.k, false, packed.data());
  }
  copy_planes(in, dense_layout(g.H, g.W), g.ci, g.H, g.W, pad.data(), g.input_layout());
  ConvArgs<S> a;
  a.in = pad.data();
  a.in_plane = g.in_plane;
  a.ci = g.ci;
  a.kernel = g.k;
  a.row = g.Wp;
  a.packed_w = packed.data();
  a.bias = b;
  a.co = g.co;
  a.out = res.data();
  a.out_plane = g.positions;
  a.positions = g.positions;
  a.height = g.H;
  a.width = g.W;
  (channel_vector ? table->conv_cv : table->conv)(a);
  copy_planes(res.data(), g.output_layout(), g.co, g.H, g.W, out, dense_layout(g.H, g.W));
}

template <typename S>
void conv2d_backward(const ConvGeometry& g, const S* in, const S* w, const S* dout, S* din, S* dw,
                     S* db, const KernelTable<S>* table, bool channel_vector) {
  if (table == nullptr) table = &kernels<S>();
  std::vector<S> pad(g.ci * g.in_plane, S(0)), dpad(g.co * g.in_plane, S(0));
  copy_planes(in, dense_layout(g.H, g.W), g.ci, g.H, g.W, pad.data(), g.input_layout());
  copy_planes(dout, dense_layout(g.H, g.W), g.co, g.H, g.W, dpad.data(), g.dout_layout());
  if (db != nullptr) {
    for (int o = 0; o < g.co; ++o)
      for (std::ptrdiff_t p = 0; p < static_cast<std::ptrdiff_t>(g.H) * g.W; ++p)
        db[o] += dout[o * static_cast<std::ptrdiff_t>(g.H) * g.W + p];
  }
  const int taps = g.ci * g.k * g.k;
  std::vector<S> dout_t(g.dout_t_size()), dwt(taps * co_stride(g.co), S(0));
  transpose_output_gradient(dout, dense_layout(g.H, g.W), g.co, g.H, g.W, dout_t.data());
  WeightGradArgs<S> wa;
  wa.in = pad.data();
  wa.in_plane = g.in_plane;
  wa.ci = g.ci;
  wa.kernel = g.k;
  wa.row = g.Wp;
  wa.dout_t = dout_t.data();
  wa.co = g.co;
  wa.height = g.H;
  wa.width = g.W;
  wa.dwt = dwt.data();
  table->weight_grad(wa);
  add_transposed_weight_gradient(dwt.data(), g.co, taps, dw);
  if (din == nullptr) return;
  std::vector<S> packed(channel_vector ? packed_transposed_size(g.ci, g.co, g.k)
                                       : packed_conv_size(g.ci, g.co, g.k));
  std::vector<S> res(g.ci * g.positions);
  if (channel_vector) {
    pack_conv_weights_transposed(w, g.co, g.ci, g.k, true, packed.data());
  } else {
    pack_conv_weights(w, g.co, g.ci, g.k, true, packed.data());
  }
  ConvArgs<S> a;
  a.in = dpad.data();
  a.in_plane = g.in_plane;
  a.ci = g.co;
  a.kernel = g.k;
  a.row = g.Wp;
  a.packed_w = packed.data();
  a.co = g.ci;
  a.out = res.data();
  a.out_plane = g.positions;
  a.positions = g.positions;
  a.height = g.H;
  a.width = g.W;
  (channel_vector ? table->conv_cv : table->conv)(a);
  const PlaneLayout lo = g.output_layout();
  for (int c = 0; c < g.ci; ++c)
    for (int y = 0; y < g.H; ++y)
      for (int x = 0; x < g.W; ++x) din[(c * g.H + y) * g.W + x] += res[lo.at(c, y, x)];
}

#define SPATIALREL_NN_INSTANTIATE(S)                                                           \
  template void maxpool_forward<S>(const S*, PlaneLayout, int, int, int, S*, PlaneLayout);    \
  template void maxpool_backward<S>(const S*, PlaneLayout, int, int, int, const S*,           \
                                    PlaneLayout, S*, PlaneLayout, bool);                      \
  template void copy_planes<S>(const S*, PlaneLayout, int, int, int, S*, PlaneLayout);        \
  template void elu_forward<S>(S*, std::ptrdiff_t);                                           \
  template void elu_backward_inplace<S>(const S*, PlaneLayout, int, int, int, S*,             \
                                        PlaneLayout);                                         \
  template void elu_backward_inplace<S>(const S*, S*, std::ptrdiff_t);                        \
  template void transpose_output_gradient<S>(const S*, PlaneLayout, int, int, int, S*);      \
  template void add_transposed_weight_gradient<S>(const S*, int, int, S*);                    \
  template void conv2d_forward<S>(const ConvGeometry&, const S*, const S*, const S*, S*,      \
                                  const KernelTable<S>*, bool);                               \
  template void conv2d_backward<S>(const ConvGeometry&, const S*, const S*, const S*, S*, S*, \
                                   S*, const KernelTable<S>*, bool);
SPATIALREL_NN_INSTANTIATE(float)
SPATIALREL_NN_INSTANTIATE(double)
#undef SPATIALREL_NN_INSTANTIATE

}  // namespace spatialrel::nn
