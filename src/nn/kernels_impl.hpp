// Body of the ISA-specific kernels; included once by each kernels_<isa>.cpp,
// which defines before the include:
//   SPATIALREL_NN_ISA_NS     the namespace to put everything in
//   SPATIALREL_NN_ISA_NAME   a string for KernelTable::isa
//   SPATIALREL_NN_VEC_BYTES  the vector width in bytes (16, 32 or 64)
//   SPATIALREL_NN_CONV_RP    vectors of positions per conv micro-tile
//   SPATIALREL_NN_WG_RC      vectors of output channels per weight-gradient
//                            micro-tile (at most 4)
//   SPATIALREL_NN_WG_ACC     accumulator registers per weight-gradient tile
// The same source compiled with different -m flags must not emit any
// out-of-line inline function or template shared with other translation
// units (the linker would keep one arbitrary copy, possibly with
// instructions the CPU lacks). Hence: no standard-library templates here,
// GCC builtins only, everything in the ISA namespace with internal linkage
// except the table getter.
#include "nn/kernels.hpp"

namespace spatialrel::nn::SPATIALREL_NN_ISA_NS {
namespace {

using Index = std::ptrdiff_t;
constexpr int kVecBytes = SPATIALREL_NN_VEC_BYTES;

template <typename S>
struct Vec;
template <>
struct Vec<float> {
  typedef float type __attribute__((vector_size(kVecBytes)));
  typedef int itype __attribute__((vector_size(kVecBytes)));
};
template <>
struct Vec<double> {
  typedef double type __attribute__((vector_size(kVecBytes)));
};

template <typename S>
constexpr int lanes() { return kVecBytes / static_cast<int>(sizeof(S)); }

template <typename V, typename S>
inline __attribute__((always_inline)) V load(const S* p) {
  V v;
  __builtin_memcpy(&v, p, sizeof(V));
  return v;
}
template <typename V, typename S>
inline __attribute__((always_inline)) void store(S* p, V v) {
  __builtin_memcpy(p, &v, sizeof(V));
}

inline int imin(int a, int b) { return a < b ? a : b; }

// ---------------------------------------------------------------- convolution
// Same rule as conv_co_block() in kernels.hpp (repeated here so this file
// calls no inline function shared with other translation units).
inline int co_block_of(int co) { return co <= 2 ? 2 : 6; }

// One micro-tile: RP vectors of consecutive positions starting at p0 times the
// CB output channels of one packed weight block. The accumulators
// (RP * CB vectors) stay in registers for the whole ci * k * k sweep; each
// step loads RP input vectors and broadcasts CB weights.
template <typename S, int RP, int CB>
inline __attribute__((always_inline)) void conv_tile(const ConvArgs<S>& a, const S* wblock,
                                                     int co0, Index p0) {
  using V = typename Vec<S>::type;
  constexpr int L = lanes<S>();
  V acc[RP][CB];
  const int nco = imin(CB, a.co - co0);
#pragma GCC unroll 16
  for (int j = 0; j < CB; ++j) {
    const S b = (a.bias != nullptr && j < nco) ? a.bias[co0 + j] : S(0);
#pragma GCC unroll 16
    for (int r = 0; r < RP; ++r) acc[r][j] = V{} + b;
  }
  const S* w = wblock;
  const int k = a.kernel;
  for (int c = 0; c < a.ci; ++c) {
    const S* plane = a.in + c * a.in_plane + p0;
    for (int ky = 0; ky < k; ++ky) {
      const S* x = plane + ky * a.row;
      for (int kx = 0; kx < k; ++kx, w += CB) {
        V xv[RP];
#pragma GCC unroll 16
        for (int r = 0; r < RP; ++r) xv[r] = load<V>(x + kx + r * L);
#pragma GCC unroll 16
        for (int j = 0; j < CB; ++j) {
          const S wj = w[j];
#pragma GCC unroll 16
          for (int r = 0; r < RP; ++r) acc[r][j] += xv[r] * wj;
        }
      }
    }
  }
  for (int j = 0; j < nco; ++j) {
    S* o = a.out + (co0 + j) * a.out_plane + p0;
#pragma GCC unroll 16
    for (int r = 0; r < RP; ++r) store(o + r * L, acc[r][j]);
  }
}

// Positions [t0 * tile, t1 * tile) with full tiles; `tail` adds the
// one-vector tiles after the last full one.
template <typename S, int RP, int CB>
void conv_run(const ConvArgs<S>& a, const S* wblock, int co0, Index t0, Index t1, bool tail) {
  constexpr Index tile = RP * lanes<S>();
  for (Index t = t0; t < t1; ++t) conv_tile<S, RP, CB>(a, wblock, co0, t * tile);
  if (tail) {
    for (Index p = t1 * tile; p < a.positions; p += lanes<S>())
      conv_tile<S, 1, CB>(a, wblock, co0, p);
  }
}

template <typename S, int RP, int CB>
void conv_blocks(const ConvArgs<S>& a) {
  constexpr Index tile = RP * lanes<S>();
  const int blocks = (a.co + CB - 1) / CB;
  const Index tiles = a.positions / tile;
  const Index block_size = static_cast<Index>(a.ci) * a.kernel * a.kernel * CB;
  // Work items: (weight block, run of tiles). Consecutive items share the
  // weight block, which stays in L1/L2 while the positions stream by.
  Index run = tiles > 0 ? tiles : 1;
  if (a.parallel) run = tiles / 8 > 0 ? tiles / 8 : 1;
  const Index runs = tiles > 0 ? (tiles + run - 1) / run : 1;
  const Index items = blocks * runs;
#pragma omp parallel for schedule(static) if (a.parallel)
  for (Index item = 0; item < items; ++item) {
    const int b = static_cast<int>(item / runs);
    const Index r = item % runs;
    const Index t0 = r * run;
    const Index t1 = t0 + run < tiles ? t0 + run : tiles;
    conv_run<S, RP, CB>(a, a.packed_w + b * block_size, b * CB, t0, t1, r == runs - 1);
  }
}

template <typename S>
void conv(const ConvArgs<S>& a) {
  constexpr int RP = SPATIALREL_NN_CONV_RP;
  if (co_block_of(a.co) == 2) {
    conv_blocks<S, 2 * RP, 2>(a);
  } else {
    conv_blocks<S, RP, 6>(a);
  }
}

// ------------------------------------------------------------ weight gradient
// dwt(taps, co) += Col(taps, P) * dout_t(P, co), Col(tap, p) = in(off(tap) + p)
// over the valid positions p = y * Wp + x:
// a GEMM with RK taps x RC vectors of output channels held in registers;
// each step broadcasts RK input values and loads RC vectors of dout_t.
// Tap blocks at the end repeat the last tap (its extra results are dropped).
template <typename S, int RC, int RK>
void weight_grad_block(const WeightGradArgs<S>& a, int taps, int cv0, int t0) {
  using V = typename Vec<S>::type;
  constexpr int L = lanes<S>();
  const int stride = (a.co + 15) / 16 * 16;
  const int kk = a.kernel * a.kernel;
  const S* x[RK];
#pragma GCC unroll 16
  for (int j = 0; j < RK; ++j) {
    const int t = imin(t0 + j, taps - 1);
    const int c = t / kk;
    const int ky = (t % kk) / a.kernel;
    const int kx = t % a.kernel;
    x[j] = a.in + c * a.in_plane + ky * a.row + kx;
  }
  V acc[RK][RC];
#pragma GCC unroll 16
  for (int j = 0; j < RK; ++j)
#pragma GCC unroll 16
    for (int i = 0; i < RC; ++i) acc[j][i] = V{};
  const S* d = a.dout_t + cv0 * L;
  for (int y = 0; y < a.height; ++y) {
    const Index r = static_cast<Index>(y) * a.row;
    for (int px = 0; px < a.width; ++px, d += stride) {
      V dv[RC];
#pragma GCC unroll 16
      for (int i = 0; i < RC; ++i) dv[i] = load<V>(d + i * L);
#pragma GCC unroll 16
      for (int j = 0; j < RK; ++j) {
        const S xv = x[j][r + px];
#pragma GCC unroll 16
        for (int i = 0; i < RC; ++i) acc[j][i] += dv[i] * xv;
      }
    }
  }
  const int nt = imin(RK, taps - t0);
  for (int j = 0; j < nt; ++j) {
    S* o = a.dwt + static_cast<Index>(t0 + j) * stride + cv0 * L;
#pragma GCC unroll 16
    for (int i = 0; i < RC; ++i) store(o + i * L, load<V>(o + i * L) + acc[j][i]);
  }
}

template <typename S, int RC, int RK>
void weight_grad_rc(const WeightGradArgs<S>& a, int cv0) {
  const int taps = a.ci * a.kernel * a.kernel;
  const int blocks = (taps + RK - 1) / RK;
#pragma omp parallel for schedule(static) if (a.parallel)
  for (int b = 0; b < blocks; ++b) weight_grad_block<S, RC, RK>(a, taps, cv0, b * RK);
}

template <typename S>
void weight_grad(const WeightGradArgs<S>& a) {
  constexpr int L = lanes<S>();
  constexpr int maxv = SPATIALREL_NN_WG_RC;  // vectors of channels per tile
  constexpr int acc = SPATIALREL_NN_WG_ACC;  // accumulator registers per tile
  const int vectors = (a.co + 15) / 16 * 16 / L;
  int cv = 0;
  for (; cv + maxv <= vectors; cv += maxv) weight_grad_rc<S, maxv, acc / maxv>(a, cv);
  switch (vectors - cv) {
    case 0: break;
    case 1: weight_grad_rc<S, 1, (acc / 2 < 12 ? acc / 2 : 12)>(a, cv); break;
    case 2: weight_grad_rc<S, 2, acc / 2>(a, cv); break;
    default: weight_grad_rc<S, 3, acc / 3>(a, cv); break;
  }
  // (maxv <= 4, so at most 3 vectors remain.)
}

// ------------------------------------------------- channel-vector convolution
// out_t(p, co) = sum_tap Col(p, tap) wt(tap, co) over the valid positions
// q = y * W + x (p = y * Wp + x): RK positions x RC vectors of channels in
// registers; each tap loads RC weight vectors and broadcasts RK inputs.
template <typename S, int RC, int RK>
void conv_cv_block(const ConvArgs<S>& a, int cv0, int q0) {
  using V = typename Vec<S>::type;
  constexpr int L = lanes<S>();
  const int stride = (a.co + 15) / 16 * 16;
  const int count = a.height * a.width;
  Index pos[RK];
#pragma GCC unroll 16
  for (int j = 0; j < RK; ++j) {
    const int q = imin(q0 + j, count - 1);
    pos[j] = static_cast<Index>(q / a.width) * a.row + q % a.width;
  }
  V acc[RK][RC];
#pragma GCC unroll 16
  for (int j = 0; j < RK; ++j)
#pragma GCC unroll 16
    for (int i = 0; i < RC; ++i) acc[j][i] = V{};
  const S* w = a.packed_w + cv0 * L;
  const int k = a.kernel;
  for (int c = 0; c < a.ci; ++c) {
    for (int ky = 0; ky < k; ++ky) {
      const S* x = a.in + c * a.in_plane + ky * a.row;
      for (int kx = 0; kx < k; ++kx, w += stride) {
        V wv[RC];
#pragma GCC unroll 16
        for (int i = 0; i < RC; ++i) wv[i] = load<V>(w + i * L);
#pragma GCC unroll 16
        for (int j = 0; j < RK; ++j) {
          const S xv = x[kx + pos[j]];
#pragma GCC unroll 16
          for (int i = 0; i < RC; ++i) acc[j][i] += wv[i] * xv;
        }
      }
    }
  }
  const int nq = imin(RK, count - q0);
  for (int i = 0; i < RC; ++i) {
    for (int l = 0; l < L; ++l) {
      const int ch = (cv0 + i) * L + l;
      if (ch >= a.co) break;
      const S b = a.bias != nullptr ? a.bias[ch] : S(0);
      S* o = a.out + ch * a.out_plane;
      for (int j = 0; j < nq; ++j) o[pos[j]] = acc[j][i][l] + b;
      if (q0 == 0) {
        // The first block of positions also zeroes the channel's garbage
        // columns and tail, so the plane holds no indeterminate values.
        for (int y = 0; y < a.height; ++y)
          for (int x = a.width; x < a.row; ++x) o[static_cast<Index>(y) * a.row + x] = S(0);
        for (Index p = static_cast<Index>(a.height) * a.row; p < a.positions; ++p) o[p] = S(0);
      }
    }
  }
}

template <typename S, int RC, int RK>
void conv_cv_rc(const ConvArgs<S>& a, int cv0, int vectors) {
  const int count = a.height * a.width;
  const int qblocks = (count + RK - 1) / RK;
  const int cblocks = (vectors - cv0) / RC;
  const int items = qblocks * cblocks;
#pragma omp parallel for schedule(static) if (a.parallel)
  for (int item = 0; item < items; ++item)
    conv_cv_block<S, RC, RK>(a, cv0 + (item / qblocks) * RC, (item % qblocks) * RK);
}

template <typename S>
void conv_cv(const ConvArgs<S>& a) {
  constexpr int L = lanes<S>();
  constexpr int maxv = SPATIALREL_NN_WG_RC;
  constexpr int acc = SPATIALREL_NN_WG_ACC;
  const int vectors = (a.co + 15) / 16 * 16 / L;
  const int full = vectors / maxv * maxv;
  if (full > 0) conv_cv_rc<S, maxv, acc / maxv>(a, 0, full);
  switch (vectors - full) {
    case 0: break;
    case 1: conv_cv_rc<S, 1, (acc / 2 < 12 ? acc / 2 : 12)>(a, full, vectors); break;
    case 2: conv_cv_rc<S, 2, acc / 2>(a, full, vectors); break;
    default: conv_cv_rc<S, 3, acc / 3>(a, full, vectors); break;
  }
}

// ------------------------------------------------------------------------ ELU
// float: exp by Cody-Waite range reduction x = n ln2 + r and the Cephes
// degree-6 polynomial for exp(r) on |r| <= ln2 / 2 (relative error ~1e-7),
// vectorised; double (used by the gradient tests): the libm expm1.
void elu_float(float* x, Index n) {
  using V = Vec<float>::type;
  using VI = Vec<float>::itype;
  constexpr int L = lanes<float>();
  Index i = 0;
  for (; i + L <= n; i += L) {
    const V v = load<V>(x + i);
    V t = v < 0.0f ? v : V{};
    t = t > -87.0f ? t : V{} - 87.0f;
    const V shifted = t * 1.44269504088896341f + 12582912.0f;  // round via 1.5 * 2^23
    const V nf = shifted - 12582912.0f;
    V r = t - nf * 0.693359375f;
    r = r - nf * -2.12194440e-4f;
    V p = V{} + 1.9875691500e-4f;
    p = p * r + 1.3981999507e-3f;
    p = p * r + 8.3334519073e-3f;
    p = p * r + 4.1665795894e-2f;
    p = p * r + 1.6666665459e-1f;
    p = p * r + 5.0000001201e-1f;
    const V e = p * r * r + r + 1.0f;
    const VI bits = (__builtin_convertvector(nf, VI) + 127) << 23;
    const V scale = (V)bits;  // same-size vector cast: a bit cast
    const V em1 = e * scale - 1.0f;
    store(x + i, v > 0.0f ? v : em1);
  }
  for (; i < n; ++i) x[i] = x[i] > 0.0f ? x[i] : __builtin_expm1f(x[i]);
}

void elu_double(double* x, Index n) {
  for (Index i = 0; i < n; ++i) x[i] = x[i] > 0.0 ? x[i] : __builtin_expm1(x[i]);
}

}  // namespace

const KernelTable<float>& table_float() {
  static const KernelTable<float> t{SPATIALREL_NN_ISA_NAME, &conv<float>, &weight_grad<float>,
                                    &conv_cv<float>, &elu_float};
  return t;
}
const KernelTable<double>& table_double() {
  static const KernelTable<double> t{SPATIALREL_NN_ISA_NAME, &conv<double>, &weight_grad<double>,
                                     &conv_cv<double>, &elu_double};
  return t;
}

}  // namespace spatialrel::nn::SPATIALREL_NN_ISA_NS
