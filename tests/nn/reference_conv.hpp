// Plain reference layers for the tests: direct loops over dense NCHW
// tensors, written for obviousness, not speed. The fast kernels must match.
#pragma once

#include <vector>

namespace spatialrel::nn::reference {

// SAME padding, TensorFlow/PyTorch rule: pad_before = (k - 1) / 2.
template <typename S>
void conv2d_forward(int ci, int co, int k, int H, int W, const S* in, const S* w, const S* b,
                    S* out) {
  const int pb = (k - 1) / 2;
  for (int o = 0; o < co; ++o)
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        S sum = b != nullptr ? b[o] : S(0);
        for (int i = 0; i < ci; ++i)
          for (int u = 0; u < k; ++u)
            for (int v = 0; v < k; ++v) {
              const int yy = y + u - pb, xx = x + v - pb;
              if (yy < 0 || yy >= H || xx < 0 || xx >= W) continue;
              sum += w[((o * ci + i) * k + u) * k + v] * in[(i * H + yy) * W + xx];
            }
        out[(o * H + y) * W + x] = sum;
      }
}

// Gradients (set, not accumulated) of sum(dout .* out) w.r.t. in, w, b.
template <typename S>
void conv2d_backward(int ci, int co, int k, int H, int W, const S* in, const S* w, const S* dout,
                     S* din, S* dw, S* db) {
  const int pb = (k - 1) / 2;
  for (int i = 0; i < ci * H * W; ++i) din[i] = 0;
  for (int i = 0; i < co * ci * k * k; ++i) dw[i] = 0;
  for (int o = 0; o < co; ++o) db[o] = 0;
  for (int o = 0; o < co; ++o)
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const S g = dout[(o * H + y) * W + x];
        db[o] += g;
        for (int i = 0; i < ci; ++i)
          for (int u = 0; u < k; ++u)
            for (int v = 0; v < k; ++v) {
              const int yy = y + u - pb, xx = x + v - pb;
              if (yy < 0 || yy >= H || xx < 0 || xx >= W) continue;
              dw[((o * ci + i) * k + u) * k + v] += g * in[(i * H + yy) * W + xx];
              din[(i * H + yy) * W + xx] += g * w[((o * ci + i) * k + u) * k + v];
            }
      }
}

}  // namespace spatialrel::nn::reference
