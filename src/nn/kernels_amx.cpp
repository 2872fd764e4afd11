// The AMX-BF16 kernels of the network (contracts and layouts in amx.hpp),
// compiled with -mamx-tile -mamx-bf16 -mavx512f -mavx512bw -mavx512vl
// -mavx512dq -mavx512bf16 (src/nn/CMakeLists.txt) and run only where
// kernels_dispatch.cpp found the instructions and the tile state.
//
// As in kernels_impl.hpp, nothing here may be an out-of-line inline function
// or template shared with other translation units (the linker could keep
// this copy, with instructions other CPUs lack): no standard-library
// templates, everything in an anonymous namespace but the table getter.
//
// Tile registers, the same in every kernel: tmm0-3 accumulate a 2 x 2 block
// of C tiles (tmm0 = C[0][0], tmm1 = C[0][1], tmm2 = C[1][0], tmm3 =
// C[1][1]), tmm4-5 hold the two A tiles, tmm6-7 the two B tiles. Each K
// step loads 4 tiles for 4 products. The tile intrinsics take the register
// number as a literal, hence the spelled-out variants below.
//
// The tile intrinsics of GCC are volatile asm statements without a memory
// clobber: the compiler does not know that they read or write memory.
// Every kernel is reached through a function pointer and keeps ordinary
// loads and stores away from the buffers its tiles touch, and a compiler
// barrier at entry and exit keeps it that way.
#include <immintrin.h>

#include "nn/amx.hpp"

namespace spatialrel::nn::isa_amx {
namespace {

using Index = std::ptrdiff_t;

inline void compiler_barrier() { __asm__ volatile("" ::: "memory"); }

// The 64-byte operand of LDTILECONFIG (palette 1).
struct TileConfig {
  std::uint8_t palette;
  std::uint8_t start_row;
  std::uint8_t reserved[14];
  std::uint16_t colsb[16];  // bytes per row of each tile register
  std::uint8_t rows[16];
};

// C and A tiles of `rows` rows (the M of the products), B tiles of 16 rows
// (K = 32 bf16 values in pairs); every row 64 bytes.
void configure_tiles(int rows) {
  TileConfig cfg;
  __builtin_memset(&cfg, 0, sizeof(cfg));
  cfg.palette = 1;
  for (int t = 0; t < 8; ++t) {
    cfg.colsb[t] = 64;
    cfg.rows[t] = static_cast<std::uint8_t>(t < 6 ? rows : 16);
  }
  _tile_loadconfig(&cfg);
}

inline Index min_index(Index a, Index b) { return a < b ? a : b; }

// ---------------------------------------------------------------- convolution
// One block of MB x NB C tiles: positions p0 .. p0 + 16 * MB, output tiles
// n0 .. n0 + NB. The A tile of position tile m at kernel row ky, chunk c
// starts at in + (p0 + 16 m + ky * row) * C + 32 c; its 16 rows (positions)
// are C values apart.
template <int MB, int NB>
inline __attribute__((always_inline)) void conv_block(const AmxConvArgs& a, Index p0, int n0) {
  _tile_zero(0);
  if constexpr (NB > 1) _tile_zero(1);
  if constexpr (MB > 1) {
    _tile_zero(2);
    if constexpr (NB > 1) _tile_zero(3);
  }
  const Index C = a.channels;
  const Index astride = 2 * C;  // bytes from one position to the next
  const Index wstep = static_cast<Index>(a.ntiles) * kTileValues;
  const bf16* w = a.weights + static_cast<Index>(n0) * kTileValues;
  for (int ky = 0; ky < a.kernel; ++ky) {
    const bf16* x = a.in + (p0 + static_cast<Index>(ky) * a.row) * C;
    for (int c = 0; c < a.chunks; ++c, x += kTileK, w += wstep) {
      _tile_loadd(4, x, astride);
      if constexpr (MB > 1) _tile_loadd(5, x + 16 * C, astride);
      _tile_loadd(6, w, 64);
      if constexpr (NB > 1) _tile_loadd(7, w + kTileValues, 64);
      _tile_dpbf16ps(0, 4, 6);
      if constexpr (NB > 1) _tile_dpbf16ps(1, 4, 7);
      if constexpr (MB > 1) {
        _tile_dpbf16ps(2, 5, 6);
        if constexpr (NB > 1) _tile_dpbf16ps(3, 5, 7);
      }
    }
  }
  const Index ostride = static_cast<Index>(a.ntiles) * kTileN;
  float* o = a.out + p0 * ostride + static_cast<Index>(n0) * kTileN;
  _tile_stored(0, o, ostride * 4);
  if constexpr (NB > 1) _tile_stored(1, o + 16, ostride * 4);
  if constexpr (MB > 1) {
    _tile_stored(2, o + 16 * ostride, ostride * 4);
    if constexpr (NB > 1) _tile_stored(3, o + 16 * ostride + 16, ostride * 4);
  }
}

void conv(const AmxConvArgs& a) {
  const Index mtiles = a.positions / kTileM;
  const Index mblocks = (mtiles + 1) / 2;
  compiler_barrier();
#pragma omp parallel if (a.parallel)
  {
    configure_tiles(16);
#pragma omp for schedule(static)
    for (Index b = 0; b < mblocks; ++b) {
      const Index p0 = b * 2 * kTileM;
      const bool two = 2 * b + 1 < mtiles;
      int n = 0;
      for (; n + 2 <= a.ntiles; n += 2) {
        if (two) conv_block<2, 2>(a, p0, n); else conv_block<1, 2>(a, p0, n);
      }
      if (n < a.ntiles) {
        if (two) conv_block<2, 1>(a, p0, n); else conv_block<1, 1>(a, p0, n);
      }
    }
    _tile_release();
  }
  compiler_barrier();
}

// ------------------------------------------------------------ weight gradient
inline Index group_base(const AmxWeightGradArgs& a, int g) {
  const int k = a.kernel;
  if (a.channel_groups) {
    const int cg = g % a.cgroups, t = g / a.cgroups;
    return static_cast<Index>(16 * cg) * a.plane + static_cast<Index>(t / k) * a.row + t % k;
  }
  return static_cast<Index>(g / k) * a.plane + static_cast<Index>(g % k) * a.row;
}

// GB groups x NB output tiles; the C tiles are loaded from and stored back
// to the accumulators, the sum over the positions runs in the tiles. The A
// tile of a group at positions p .. p + 31: row r = 32 consecutive input
// values from base + r * stride + p; the B tile: 16 position pairs.
template <int GB, int NB>
inline __attribute__((always_inline)) void weight_grad_block(const AmxWeightGradArgs& a, int g0,
                                                             int n0) {
  float* acc0 = a.acc + (static_cast<Index>(g0) * a.ntiles + n0) * 256;
  float* acc1 = acc0 + static_cast<Index>(a.ntiles) * 256;
  _tile_loadd(0, acc0, 64);
  if constexpr (NB > 1) _tile_loadd(1, acc0 + 256, 64);
  if constexpr (GB > 1) {
    _tile_loadd(2, acc1, 64);
    if constexpr (NB > 1) _tile_loadd(3, acc1 + 256, 64);
  }
  const Index xstride = 2 * (a.channel_groups ? a.plane : 1);  // bytes
  const bf16* x0 = a.in + group_base(a, g0);
  const bf16* x1 = GB > 1 ? a.in + group_base(a, g0 + 1) : x0;
  const Index pair_row = static_cast<Index>(a.ntiles) * 2 * kTileN;  // values per position pair
  const bf16* d = a.dout + static_cast<Index>(n0) * 2 * kTileN;
  for (Index p = 0; p < a.positions; p += kTileK, d += 16 * pair_row) {
    _tile_loadd(4, x0 + p, xstride);
    if constexpr (GB > 1) _tile_loadd(5, x1 + p, xstride);
    _tile_loadd(6, d, 2 * pair_row);
    if constexpr (NB > 1) _tile_loadd(7, d + 2 * kTileN, 2 * pair_row);
    _tile_dpbf16ps(0, 4, 6);
    if constexpr (NB > 1) _tile_dpbf16ps(1, 4, 7);
    if constexpr (GB > 1) {
      _tile_dpbf16ps(2, 5, 6);
      if constexpr (NB > 1) _tile_dpbf16ps(3, 5, 7);
    }
  }
  _tile_stored(0, acc0, 64);
  if constexpr (NB > 1) _tile_stored(1, acc0 + 256, 64);
  if constexpr (GB > 1) {
    _tile_stored(2, acc1, 64);
    if constexpr (NB > 1) _tile_stored(3, acc1 + 256, 64);
  }
}

void weight_grad(const AmxWeightGradArgs& a) {
  const int rows = a.channel_groups ? 16 : a.kernel;
  const int gblocks = (a.groups + 1) / 2;
  compiler_barrier();
#pragma omp parallel if (a.parallel)
  {
    configure_tiles(rows);
#pragma omp for schedule(static)
    for (int b = 0; b < gblocks; ++b) {
      const int g0 = 2 * b;
      const bool two = g0 + 1 < a.groups;
      int n = 0;
      for (; n + 2 <= a.ntiles; n += 2) {
        if (two) weight_grad_block<2, 2>(a, g0, n); else weight_grad_block<1, 2>(a, g0, n);
      }
      if (n < a.ntiles) {
        if (two) weight_grad_block<2, 1>(a, g0, n); else weight_grad_block<1, 1>(a, g0, n);
      }
    }
    _tile_release();
  }
  compiler_barrier();
}

// ------------------------------------------------------------------ GEMM
template <int MB, int NB>
inline __attribute__((always_inline)) void gemm_block(const AmxGemmArgs& a, int i0, int j0) {
  const Index ldc = a.ldc;
  float* c0 = a.c + static_cast<Index>(i0) * ldc + static_cast<Index>(j0) * kTileN;
  float* c1 = c0 + 16 * ldc;
  if (a.accumulate) {
    _tile_loadd(0, c0, ldc * 4);
    if constexpr (NB > 1) _tile_loadd(1, c0 + 16, ldc * 4);
    if constexpr (MB > 1) {
      _tile_loadd(2, c1, ldc * 4);
      if constexpr (NB > 1) _tile_loadd(3, c1 + 16, ldc * 4);
    }
  } else {
    _tile_zero(0);
    if constexpr (NB > 1) _tile_zero(1);
    if constexpr (MB > 1) {
      _tile_zero(2);
      if constexpr (NB > 1) _tile_zero(3);
    }
  }
  const int ntiles = a.n / kTileN;
  const bf16* x0 = a.a + static_cast<Index>(i0) * a.lda;
  const bf16* x1 = x0 + 16 * a.lda;
  for (int l = 0; l < a.k / kTileK; ++l) {
    const bf16* w = a.b + (static_cast<Index>(l) * ntiles + j0) * kTileValues;
    _tile_loadd(4, x0 + l * kTileK, a.lda * 2);
    if constexpr (MB > 1) _tile_loadd(5, x1 + l * kTileK, a.lda * 2);
    _tile_loadd(6, w, 64);
    if constexpr (NB > 1) _tile_loadd(7, w + kTileValues, 64);
    _tile_dpbf16ps(0, 4, 6);
    if constexpr (NB > 1) _tile_dpbf16ps(1, 4, 7);
    if constexpr (MB > 1) {
      _tile_dpbf16ps(2, 5, 6);
      if constexpr (NB > 1) _tile_dpbf16ps(3, 5, 7);
    }
  }
  _tile_stored(0, c0, ldc * 4);
  if constexpr (NB > 1) _tile_stored(1, c0 + 16, ldc * 4);
  if constexpr (MB > 1) {
    _tile_stored(2, c1, ldc * 4);
    if constexpr (NB > 1) _tile_stored(3, c1 + 16, ldc * 4);
  }
}

void gemm(const AmxGemmArgs& a) {
  compiler_barrier();
  configure_tiles(16);
  const int mt = a.m / kTileM, nt = a.n / kTileN;
  for (int i = 0; i < mt; i += 2) {
    const bool two = i + 1 < mt;
    int j = 0;
    for (; j + 2 <= nt; j += 2) {
      if (two) gemm_block<2, 2>(a, 16 * i, j); else gemm_block<1, 2>(a, 16 * i, j);
    }
    if (j < nt) {
      if (two) gemm_block<2, 1>(a, 16 * i, j); else gemm_block<1, 1>(a, 16 * i, j);
    }
  }
  _tile_release();
  compiler_barrier();
}

// ------------------------------------------------------- vector helpers
inline __mmask16 channel_mask(int remaining) {
  return remaining >= 16 ? static_cast<__mmask16>(0xFFFF)
                         : static_cast<__mmask16>((1u << remaining) - 1u);
}

// ELU (alpha = 1) of 16 values. For x <= 0, exp(x) = 2^n e^r with
// n = round(x / ln 2) and r = x - n ln 2 in [-ln2 / 2, ln2 / 2] (ln 2 split
// in a short high part, exact in n * hi, and the rest); e^r by its Taylor
// polynomial of degree 7, whose truncation error is below
// (ln2 / 2)^8 / 8! < 5e-9; the scaling by 2^n is VSCALEFPS.
inline __m512 elu16(__m512 x) {
  const __m512 t = _mm512_min_ps(x, _mm512_setzero_ps());
  const __m512 n = _mm512_roundscale_ps(_mm512_mul_ps(t, _mm512_set1_ps(1.44269504088896341f)),
                                        _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  __m512 r = _mm512_fnmadd_ps(n, _mm512_set1_ps(0.693145751953125f), t);
  r = _mm512_fnmadd_ps(n, _mm512_set1_ps(1.428606765330187e-6f), r);
  __m512 p = _mm512_set1_ps(1.0f / 5040.0f);
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.0f / 720.0f));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.0f / 120.0f));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.0f / 24.0f));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.0f / 6.0f));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(0.5f));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.0f));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.0f));
  const __m512 em1 = _mm512_sub_ps(_mm512_scalef_ps(p, n), _mm512_set1_ps(1.0f));
  const __mmask16 positive = _mm512_cmp_ps_mask(x, _mm512_setzero_ps(), _CMP_GT_OQ);
  return _mm512_mask_blend_ps(positive, em1, x);
}

// d(ELU)/dx from the ELU's output y: 1 for y > 0, y + 1 = e^x otherwise.
inline __m512 elu_derivative16(__m512 y) {
  const __m512 one = _mm512_set1_ps(1.0f);
  const __mmask16 positive = _mm512_cmp_ps_mask(y, _mm512_setzero_ps(), _CMP_GT_OQ);
  return _mm512_mask_blend_ps(positive, _mm512_add_ps(y, one), one);
}

inline __m256i pack16(__m512 v) { return (__m256i)_mm512_cvtneps_pbh(v); }

inline __m512 unpack16(__m256i v) {
  return _mm512_castsi512_ps(_mm512_slli_epi32(_mm512_cvtepu16_epi32(v), 16));
}

// ------------------------------------------------------- after a convolution
void forward_post(const AmxForwardPostArgs& a) {
  const int C = a.channels;
  const int H = a.height, W = a.width;
  const int Ho = a.pool ? (H + 1) / 2 : H, Wo = a.pool ? (W + 1) / 2 : W;
  const Index cs = a.cstride;
  const __m512i lane = _mm512_set_epi32(15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
  for (int i = 0; i < Ho; ++i) {
    for (int j = 0; j < Wo; ++j) {
      for (int c0 = 0; c0 < C; c0 += 16) {
        const __mmask16 m = channel_mask(C - c0);
        __m512 best;
        __m512i which = _mm512_setzero_si512();
        if (a.pool) {
          // The window's rows 2i, 2i + 1 and columns 2j, 2j + 1, clipped
          // at the border by repeating the last row / column; with the
          // strict '>' a repeated element never wins, so the winner is the
          // first maximum in row-major order, as in the fp32 engine.
          const Index y0 = 2 * i, y1 = min_index(2 * i + 1, H - 1);
          const Index x0 = 2 * j, x1 = min_index(2 * j + 1, W - 1);
          const float* base = a.conv + c0;
          const __m512 v0 = _mm512_loadu_ps(base + (y0 * a.row + x0) * cs);
          const __m512 v1 = _mm512_loadu_ps(base + (y0 * a.row + x1) * cs);
          const __m512 v2 = _mm512_loadu_ps(base + (y1 * a.row + x0) * cs);
          const __m512 v3 = _mm512_loadu_ps(base + (y1 * a.row + x1) * cs);
          best = v0;
          __mmask16 gt = _mm512_cmp_ps_mask(v1, best, _CMP_GT_OQ);
          which = _mm512_mask_mov_epi32(which, gt, _mm512_set1_epi32(1));
          best = _mm512_max_ps(best, v1);
          gt = _mm512_cmp_ps_mask(v2, best, _CMP_GT_OQ);
          which = _mm512_mask_mov_epi32(which, gt, _mm512_set1_epi32(2));
          best = _mm512_max_ps(best, v2);
          gt = _mm512_cmp_ps_mask(v3, best, _CMP_GT_OQ);
          which = _mm512_mask_mov_epi32(which, gt, _mm512_set1_epi32(3));
          best = _mm512_max_ps(best, v3);
          _mm512_mask_cvtepi32_storeu_epi8(a.argmax + (static_cast<Index>(i) * Wo + j) * C + c0,
                                           m, which);
        } else {
          best = _mm512_loadu_ps(a.conv + (static_cast<Index>(i) * a.row + j) * cs + c0);
        }
        // max(x + b) = max(x) + b: the bias after the pooling.
        __m512 v = _mm512_add_ps(best, _mm512_maskz_loadu_ps(m, a.bias + c0));
        if (a.elu) v = elu16(v);
        if (a.next != nullptr) {
          bf16* o = a.next + ((static_cast<Index>(i) + a.next_pad) * a.next_row + j + a.next_pad) * C + c0;
          _mm256_mask_storeu_epi16(o, m, pack16(v));
        } else {
          const Index plane = static_cast<Index>(Ho) * Wo;
          const __m512i idx = _mm512_mullo_epi32(_mm512_add_epi32(lane, _mm512_set1_epi32(c0)),
                                                 _mm512_set1_epi32(static_cast<int>(plane)));
          _mm512_mask_i32scatter_ps(a.features + static_cast<Index>(i) * Wo + j, m, idx, v, 4);
        }
      }
    }
  }
}

// --------------------------------------------------- before the backward convs
void backward_prep(const AmxBackwardPrepArgs& a) {
  const int C = a.channels;
  const int H = a.height, W = a.width;
  const int Ho = a.pool ? (H + 1) / 2 : H, Wo = a.pool ? (W + 1) / 2 : W;
  __builtin_memset(a.g, 0, static_cast<std::size_t>(a.g_size) * sizeof(bf16));
  const __m512i lane = _mm512_set_epi32(15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
  // Where pixel (y, x) of the conv output lives in the CL plane of G.
  const auto g_at = [&](Index y, Index x) {
    return a.g + ((y + a.g_pad) * a.row + x + a.g_pad) * C;
  };
  for (int i = 0; i < Ho; ++i) {
    for (int j = 0; j < Wo; ++j) {
      for (int c0 = 0; c0 < C; c0 += 16) {
        const __mmask16 m = channel_mask(C - c0);
        const float* dn = a.dnext + i * a.dn_row + j * a.dn_col + c0 * a.dn_channel;
        __m512 d;
        if (a.dn_channel == 1) {
          d = _mm512_maskz_loadu_ps(m, dn);
        } else {
          const __m512i idx = _mm512_mullo_epi32(lane, _mm512_set1_epi32(static_cast<int>(a.dn_channel)));
          d = _mm512_mask_i32gather_ps(_mm512_setzero_ps(), m, idx, dn, 4);
        }
        if (a.elu) {
          __m512 y;
          if (a.out16 != nullptr) {
            const bf16* o = a.out16 + ((static_cast<Index>(i) + a.out16_pad) * a.out16_row + j + a.out16_pad) * C + c0;
            y = unpack16(_mm256_maskz_loadu_epi16(m, o));
          } else {
            const Index plane = static_cast<Index>(Ho) * Wo;
            const __m512i idx = _mm512_mullo_epi32(lane, _mm512_set1_epi32(static_cast<int>(plane)));
            y = _mm512_mask_i32gather_ps(_mm512_setzero_ps(), m,  idx,
                                         a.out32 + (static_cast<Index>(c0) * Ho + i) * Wo + j, 4);
          }
          d = _mm512_mul_ps(d, elu_derivative16(y));
        }
        if (a.dbias != nullptr) {
          _mm512_mask_storeu_ps(a.dbias + c0, m,
                                _mm512_add_ps(_mm512_maskz_loadu_ps(m, a.dbias + c0), d));
        }
        const __m256i d16 = pack16(d);
        if (a.pool) {
          const __m512i which = _mm512_cvtepu8_epi32(_mm_maskz_loadu_epi8(
              m, a.argmax + (static_cast<Index>(i) * Wo + j) * C + c0));
          for (int w = 0; w < 4; ++w) {
            const Index y = min_index(2 * i + (w >> 1), H - 1), x = min_index(2 * j + (w & 1), W - 1);
            const __mmask16 mw = m & _mm512_cmpeq_epi32_mask(which, _mm512_set1_epi32(w));
            _mm256_mask_storeu_epi16(g_at(y, x) + c0, mw, d16);
          }
        } else {
          _mm256_mask_storeu_epi16(g_at(i, j) + c0, m, d16);
        }
      }
    }
  }
  if (a.pairs == nullptr) return;
  // Position pairs from the CL plane: position p = y * row + x is pixel
  // p + g_pad * (row + 1) of the plane, so consecutive positions are
  // consecutive pixels, and the garbage columns x >= W land on the zero
  // padding. Pair row q interleaves the channels of positions 2q and 2q + 1.
  const __m512i interleave = _mm512_set_epi16(
      47, 15, 46, 14, 45, 13, 44, 12, 43, 11, 42, 10, 41, 9, 40, 8,
      39, 7, 38, 6, 37, 5, 36, 4, 35, 3, 34, 2, 33, 1, 32, 0);
  const bf16* first = a.g + static_cast<Index>(a.g_pad) * (a.row + 1) * C;
  const Index pair_row = static_cast<Index>(a.pair_ntiles) * 2 * kTileN;
  for (Index q = 0; q < a.pair_positions / 2; ++q) {
    const bf16* p0 = first + 2 * q * C;
    const bf16* p1 = p0 + C;
    bf16* out = a.pairs + q * pair_row;
    for (int t = 0; t < a.pair_ntiles; ++t) {
      const int c0 = 16 * t;
      const __mmask16 m = c0 < C ? channel_mask(C - c0) : static_cast<__mmask16>(0);
      const __m512i v0 = _mm512_castsi256_si512(_mm256_maskz_loadu_epi16(m, p0 + c0));
      const __m512i v1 = _mm512_castsi256_si512(_mm256_maskz_loadu_epi16(m, p1 + c0));
      _mm512_storeu_si512(out + 2 * c0, _mm512_permutex2var_epi16(v0, interleave, v1));
    }
  }
}

// ------------------------------------------------------------- conversions
void to_bf16(const float* x, Index n, bf16* y) {
  Index i = 0;
  for (; i + 16 <= n; i += 16) _mm256_storeu_si256(reinterpret_cast<__m256i*>(y + i), pack16(_mm512_loadu_ps(x + i)));
  if (i < n) {
    const __mmask16 m = channel_mask(static_cast<int>(n - i));
    _mm256_mask_storeu_epi16(y + i, m, pack16(_mm512_maskz_loadu_ps(m, x + i)));
  }
}

void cl_to_planar(const bf16* in, int channels, Index pixels, int cplanes, Index plane, bf16* out) {
  for (int c = 0; c < cplanes; ++c) {
    bf16* o = out + c * plane;
    if (c >= channels) {
      __builtin_memset(o, 0, static_cast<std::size_t>(plane) * sizeof(bf16));
      continue;
    }
    for (Index q = 0; q < pixels; ++q) o[q] = in[q * channels + c];
    __builtin_memset(o + pixels, 0, static_cast<std::size_t>(plane - pixels) * sizeof(bf16));
  }
}

}  // namespace

const AmxKernels& table() {
  static const AmxKernels t{"amx-bf16", &conv, &weight_grad, &gemm, &forward_post,
                            &backward_prep, &to_bf16, &cl_to_planar};
  return t;
}

}  // namespace spatialrel::nn::isa_amx
