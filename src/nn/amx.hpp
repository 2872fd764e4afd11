// The bf16 path of the metric network on Intel AMX (Advanced Matrix
// Extensions): the kernels of kernels_amx.cpp, compiled with -mamx-tile
// -mamx-bf16 -mavx512bf16 in their own translation unit and reached only
// through the table below, which kernels_dispatch.cpp hands out when the CPU
// has the instructions, the kernel has granted this process the tile state
// and SPATIALREL_ISA does not forbid it.
//
// The matrix unit. A tile register holds up to 16 rows of 64 bytes. One
// TDPBF16PS computes C[16 x 16] (fp32) += A[16 x 32] (bf16) * B[32 x 16]
// (bf16), with B stored "VNNI style": its 32 rows in 16 pairs, each tile row
// holding the 16 columns of one pair of rows interleaved,
//   Btile[r][2 * n + e] = B[2 * r + e][n],  r < 16, n < 16, e < 2.
// Every product of two bf16 values is exact in fp32 (8 + 8 significand
// bits), so the only rounding is that of the inputs to bf16 and of the fp32
// accumulation.
//
// Layouts of the bf16 path (the fp32 engine's are in kernels.hpp):
//  * Channels-last padded planes ("CL"): the flattened padded plane of
//    kernels.hpp (Hp rows of Wp pixels, pixel q = y * Wp + x), with the C
//    channels of a pixel next to each other: value (q, c) at q * C + c. For
//    a k x k convolution the k * C values of one kernel row at one output
//    position, (kx, c) for kx < k, c < C, are then contiguous:
//    in[(p + ky * Wp) * C + kx * C + c]. The convolution is an implicit GEMM
//    out[p][o] = sum_ky sum_j in[(p + ky * Wp) * C + j] * w_ky[j][o] whose A
//    tiles are loaded straight from the activations: 16 positions, rows C
//    values apart, 32 values of one kernel row each. K runs over chunks of 32
//    of each kernel row; the last chunk reads up to 31 values past the row,
//    which meet zero weights.
//  * Planar bf16 planes (weight gradient): value (c, q) at c * plane + q,
//    planes rounded up to a multiple of 16 (zero planes).
//  * Position pairs (weight gradient): an output gradient as the B operand
//    of dW[tap][o] = sum_p X(tap, p) * G(p, o): value (p, o) at
//    (p / 2) * 2 * Cp + 2 * o + p % 2, Cp = channels rounded up to 16.
#pragma once

#include <cstddef>
#include <cstdint>

namespace spatialrel::nn {

using bf16 = std::uint16_t;  // the bits of a bfloat16 (the top half of a float)

inline constexpr int kTileM = 16;     // rows of an A / C tile
inline constexpr int kTileK = 32;     // bf16 values along K per tile product
inline constexpr int kTileN = 16;     // fp32 columns of a C tile
inline constexpr int kTileValues = 512;  // bf16 values of one packed B tile

// out[p][o] (p in [0, positions), o < 16 * ntiles, row stride 16 * ntiles)
// = sum_ky sum_{j < 32 * chunks} in[(p + ky * row) * channels + j] *
//   B_(ky, j / 32, o / 16)[(j % 32) / 2][2 * (o % 16) + j % 2].
// `weights` holds the packed B tiles in the order [ky][chunk][ntile].
struct AmxConvArgs {
  const bf16* in = nullptr;  // CL plane
  int channels = 0;
  int row = 0;     // Wp
  int kernel = 0;  // k
  int chunks = 0;  // ceil(k * channels / 32)
  const bf16* weights = nullptr;
  int ntiles = 0;
  float* out = nullptr;
  std::ptrdiff_t positions = 0;  // a multiple of 16
  bool parallel = false;         // split the positions over the OpenMP team
};

// acc_(g, n)[r][o] += sum_{p < positions} in[base(g) + r * stride + p] *
// dout(p, 16 * n + o), for the weight-gradient "groups" g: sets of `rows`
// taps whose inputs lie `stride` values apart in the planar input -
//  * channel groups (rows = 16): channels 16 * cg + r at one (ky, kx);
//    g = (ky * k + kx) * cgroups + cg, base = 16 * cg * plane + ky * row + kx,
//    stride = plane;
//  * column groups (rows = k, for few input channels): kx = r at one
//    (c, ky); g = c * k + ky, base = c * plane + ky * row, stride = 1.
// acc holds a 16 x 16 fp32 block per (g, n), block (g, n) at
// acc + (g * ntiles + n) * 256; rows >= `rows` are left untouched.
struct AmxWeightGradArgs {
  const bf16* in = nullptr;  // planar planes
  std::ptrdiff_t plane = 0;
  int row = 0;
  int kernel = 0;
  bool channel_groups = true;
  int groups = 0;
  int cgroups = 0;  // channel groups per (ky, kx)
  const bf16* dout = nullptr;  // position pairs, 16 * ntiles channels
  int ntiles = 0;
  std::ptrdiff_t positions = 0;  // a multiple of 32
  float* acc = nullptr;
  bool parallel = false;  // split the groups over the OpenMP team
};

// c[i][j] (+)= sum_l a[i][l] * B[l][j] for i < m, j < n, l < k: a bf16
// row-major (lda values per row), B packed in tiles [k / 32][n / 16], c fp32
// row-major (ldc). m a multiple of 16, n of 16, k of 32.
struct AmxGemmArgs {
  const bf16* a = nullptr;
  std::ptrdiff_t lda = 0;
  const bf16* b = nullptr;
  int m = 0, n = 0, k = 0;
  float* c = nullptr;
  std::ptrdiff_t ldc = 0;
  bool accumulate = false;
};

// After a convolution: bias, optional 2x2 max-pooling (SAME, ceil), optional
// ELU - pooled before the ELU, which is the same because the ELU is
// increasing - and the result written as the next convolution's bf16 CL
// input or as fp32 planar features.
struct AmxForwardPostArgs {
  const float* conv = nullptr;  // [y * row + x][cstride]
  int cstride = 0;
  int row = 0;
  int height = 0, width = 0, channels = 0;
  const float* bias = nullptr;
  bool elu = false, pool = false;
  // Either the next CL plane, result (y, x, c) at ((y + pad) * next_row + x + pad) * channels + c
  bf16* next = nullptr;
  int next_row = 0, next_pad = 0;
  // or planar features, (c, y, x) at (c * Ho + y) * Wo + x.
  float* features = nullptr;
  // With pooling: which window element won (0..3, row-major; the first
  // maximum), (y, x, c) at (y * Wo + x) * channels + c.
  std::uint8_t* argmax = nullptr;
};

// Before the backward convolutions of a block: from dL/d(block output)
// (after pooling and ELU) to G = dL/d(conv output) (without the bias), in
// bf16, in the CL layout with the mirrored padding of the input-gradient
// convolution and, when wanted, in position pairs; dL/dbias += sum of G.
struct AmxBackwardPrepArgs {
  int height = 0, width = 0, channels = 0;  // the conv output
  bool elu = false, pool = false;
  // dL/d(block output) (y, x, c) at y * dn_row + x * dn_col + c * dn_channel
  const float* dnext = nullptr;
  std::ptrdiff_t dn_row = 0, dn_col = 0, dn_channel = 0;
  // The block output for the ELU derivative: a CL plane as in
  // AmxForwardPostArgs::next, or planar fp32 as ::features.
  const bf16* out16 = nullptr;
  int out16_row = 0, out16_pad = 0;
  const float* out32 = nullptr;
  const std::uint8_t* argmax = nullptr;
  // G in CL: (y, x, c) at ((y + g_pad) * row + x + g_pad) * channels + c;
  // the `g_size` values are zeroed first.
  bf16* g = nullptr;
  int row = 0, g_pad = 0;
  std::ptrdiff_t g_size = 0;
  // G in position pairs (null to skip), p = y * row + x < pair_positions
  // (a multiple of 32), 16 * pair_ntiles channels.
  bf16* pairs = nullptr;
  std::ptrdiff_t pair_positions = 0;
  int pair_ntiles = 0;
  float* dbias = nullptr;  // accumulated into; null to skip
};

struct AmxKernels {
  const char* isa = "";
  void (*conv)(const AmxConvArgs&) = nullptr;
  void (*weight_grad)(const AmxWeightGradArgs&) = nullptr;
  void (*gemm)(const AmxGemmArgs&) = nullptr;
  void (*forward_post)(const AmxForwardPostArgs&) = nullptr;
  void (*backward_prep)(const AmxBackwardPrepArgs&) = nullptr;
  // y[i] = bf16(x[i]), rounded to nearest even.
  void (*to_bf16)(const float* x, std::ptrdiff_t n, bf16* y) = nullptr;
  // Planar copy of `channels` CL channels of `pixels` pixels:
  // out[c * plane + q] = in[q * channels + c]; planes channels..cplanes-1
  // and the values from `pixels` to `plane` are zeroed.
  void (*cl_to_planar)(const bf16* in, int channels, std::ptrdiff_t pixels, int cplanes,
                       std::ptrdiff_t plane, bf16* out) = nullptr;
};

// The AMX table, or null where the CPU, the operating system or
// SPATIALREL_ISA rules it out (kernels_dispatch.cpp; decided once).
const AmxKernels* amx_kernels();

}  // namespace spatialrel::nn
