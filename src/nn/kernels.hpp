// The hot loops of the metric network: the direct convolution (used for the
// forward pass and, with flipped weights, for the input gradient), its
// channel-vector variant for images of few positions, the weight-gradient
// GEMM and the ELU. They are compiled several times with different target
// flags (kernels_generic.cpp, kernels_avx2.cpp, kernels_avx512.cpp, each
// inside its own namespace) and one table of function pointers is chosen at
// run time from what the CPU supports, so a portable build of the library
// still runs AVX-512 code on a machine that has it (the speed of each set:
// docs/results/network_speed.md).
//
// Layout contract ("flattened padded planes", shared by every caller):
//  * A padded input plane of a k x k SAME convolution of an H x W image has
//    Hp = H + k - 1 rows of Wp = W + k - 1 values; the image sits at row
//    pad_before, column pad_before (pad_before = (k - 1) / 2, the
//    TensorFlow/PyTorch 'same' rule), the border is 0. Planes are
//    `in_plane` values apart and include at least plane_tail(k) zero values
//    after the last row, so that vector loads may run past it.
//  * Output position p = y * Wp + x (x < W valid; columns x >= W are garbage
//    that callers ignore) and out(co, p) = sum_{ci,ky,kx}
//    w(co, ci, ky, kx) * in(ci, p + ky * Wp + kx). Computing the garbage
//    columns too turns the 2-D convolution into a 1-D one over p, which
//    vectorises along p for every image width.
//  * Output planes are `out_plane` values apart, out_plane >= positions,
//    and `positions` is a multiple of kPositionAlign.
//  * Weight gradients are accumulated transposed, dwt(tap, co) with tap =
//    (ci * k + ky) * k + kx and rows co_stride apart, from the output
//    gradient transposed and compacted to the valid outputs, dout_t(y * W +
//    x, co) (rows co_stride apart, 0 in the padding channels): a GEMM whose
//    inner loop broadcasts one input value and multiplies whole vectors of
//    output channels, with no horizontal sums and no garbage columns.
#pragma once

#include <cstddef>

namespace spatialrel::nn {

// Output channels computed together by one conv micro-kernel; weights are
// packed in blocks of this many output channels (zero-padded). Convolutions
// with at most 2 output channels (the input gradient of the first layer)
// use blocks of 2 and longer runs of positions instead.
inline constexpr int conv_co_block(int co) { return co <= 2 ? 2 : 6; }
// Positions are processed in multiples of this (every vector width divides it).
inline constexpr int kPositionAlign = 16;
// Row stride of dout_t / dwt: a multiple of every vector width.
inline constexpr int co_stride(int co) { return (co + 15) / 16 * 16; }

inline constexpr std::ptrdiff_t round_up(std::ptrdiff_t n, std::ptrdiff_t m) {
  return (n + m - 1) / m * m;
}
// Zero values every padded buffer needs after its last plane.
inline constexpr std::ptrdiff_t plane_tail(int kernel) { return 2 * kPositionAlign + kernel; }

template <typename Scalar>
struct ConvArgs {
  const Scalar* in = nullptr;    // ci planes, in_plane apart
  std::ptrdiff_t in_plane = 0;
  int ci = 0;
  int kernel = 0;
  int row = 0;                   // Wp, the padded row length
  const Scalar* packed_w = nullptr;  // pack_conv_weights() layout
  const Scalar* bias = nullptr;  // co values, or null for none
  int co = 0;
  Scalar* out = nullptr;         // co planes, out_plane apart
  std::ptrdiff_t out_plane = 0;
  std::ptrdiff_t positions = 0;  // multiple of kPositionAlign
  bool parallel = false;         // use an OpenMP team inside the call
  int height = 0, width = 0;     // H, W: read by conv_cv only
};

// dwt(tap, co) += sum_{y < H, x < W} in(ci, y * Wp + x + ky * Wp + kx) *
// dout_t(y * W + x, co), for tap = (ci * k + ky) * k + kx.
template <typename Scalar>
struct WeightGradArgs {
  const Scalar* in = nullptr;
  std::ptrdiff_t in_plane = 0;
  int ci = 0;
  int kernel = 0;
  int row = 0;                     // Wp
  const Scalar* dout_t = nullptr;  // H * W x co_stride(co)
  int co = 0;
  int height = 0, width = 0;       // H, W
  Scalar* dwt = nullptr;           // ci * k * k x co_stride(co), accumulated into
  bool parallel = false;
};

template <typename Scalar>
struct KernelTable {
  const char* isa = "";
  void (*conv)(const ConvArgs<Scalar>&) = nullptr;
  void (*weight_grad)(const WeightGradArgs<Scalar>&) = nullptr;
  // The channel-vector convolution, for images of few positions where the
  // garbage columns and the rounding of `positions` would waste most of
  // conv: the same outputs, computed for the valid positions only and
  // vectorised over output channels (out_t = Col * wt, like weight_grad),
  // with packed_w from pack_conv_weights_transposed(). Reads height/width;
  // writes 0 at the garbage columns and the tail of `out`.
  void (*conv_cv)(const ConvArgs<Scalar>&) = nullptr;
  // x <- elu(x) = x > 0 ? x : exp(x) - 1, in place.
  void (*elu)(Scalar* x, std::ptrdiff_t n) = nullptr;
};

// Kernel sets in increasing order. kAmx has no fp32 table: it is the bf16
// path of amx.hpp, which needs AVX-512 besides the tiles.
enum class Isa { kGeneric, kAvx2, kAvx512, kAmx };

// The table for the best fp32 ISA this CPU supports. The environment
// variable SPATIALREL_ISA=generic|avx2|avx512|amx lowers the choice (for
// measurements and to switch the bf16 path off); it is read once.
template <typename Scalar>
const KernelTable<Scalar>& kernels();

// A specific fp32 table; null when the CPU lacks the instructions (and for
// kAmx).
template <typename Scalar>
const KernelTable<Scalar>* kernels_for(Isa isa);

// The highest kernel set a value of SPATIALREL_ISA allows: "generic",
// "avx2", "avx512", "amx"; null or anything else allows every set.
Isa isa_limit(const char* value);
// Whether this CPU and operating system can run a kernel set. For kAmx:
// AMX-TILE, AMX-BF16, AVX512-BF16 and the AVX-512 set of kAvx512, the tile
// state enabled in XCR0 and granted to this process by the kernel
// (arch_prctl(ARCH_REQ_XCOMP_PERM), asked for once).
bool cpu_supports(Isa isa);

// Packs w (co x ci x k x k, PyTorch OIHW order) for ConvArgs::packed_w:
// blocks of B = conv_co_block(co) output channels, inside a block
// [ci][ky][kx][B].
// `packed` must hold packed_conv_size(co, ci, k) values. With flip = true it
// packs instead the weights of the input-gradient convolution: output
// channel = ci, input channel = co, kernel rotated by 180 degrees.
template <typename Scalar>
void pack_conv_weights(const Scalar* w, int co, int ci, int k, bool flip, Scalar* packed);
std::ptrdiff_t packed_conv_size(int co, int ci, int k);

// Packs w for KernelTable::conv_cv: wt(tap, o), rows co_stride(o-count)
// apart, zero in the padding columns; flip as in pack_conv_weights.
template <typename Scalar>
void pack_conv_weights_transposed(const Scalar* w, int co, int ci, int k, bool flip,
                                  Scalar* packed);
// Values of that packing for a convolution with `co` outputs, `ci` inputs.
std::ptrdiff_t packed_transposed_size(int co, int ci, int k);

}  // namespace spatialrel::nn
