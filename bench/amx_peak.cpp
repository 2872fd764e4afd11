// The ceiling of the AMX-BF16 unit: TDPBF16PS on tiles that never leave the
// registers (4 independent accumulators, A and B loaded once), so nothing
// but the tile multiplier limits it. Compiled with -mamx-tile -mamx-bf16
// (bench/CMakeLists.txt) and run only where the CPU and the kernel allow
// AMX. One product is 16 x 16 x 32 multiply-adds.
#include <immintrin.h>
#include <omp.h>

#include <chrono>
#include <cstdint>
#include <cstring>

namespace spatialrel_bench {

// FLOP/s of `reps` x 4 products on each of `threads` threads.
double amx_peak_flops(long reps, int threads) {
  struct {
    std::uint8_t palette, start_row, reserved[14];
    std::uint16_t colsb[16];
    std::uint8_t rows[16];
  } cfg;
  std::memset(&cfg, 0, sizeof(cfg));
  cfg.palette = 1;
  for (int t = 0; t < 8; ++t) {
    cfg.colsb[t] = 64;
    cfg.rows[t] = 16;
  }
  alignas(64) std::uint16_t operand[16 * 32];
  for (std::uint16_t& v : operand) v = 0x3c00;  // bf16 2^-7: the sums stay finite
  const auto start = std::chrono::steady_clock::now();
#pragma omp parallel num_threads(threads)
  {
    _tile_loadconfig(&cfg);
    _tile_zero(0);
    _tile_zero(1);
    _tile_zero(2);
    _tile_zero(3);
    _tile_loadd(4, operand, 64);
    _tile_loadd(5, operand, 64);
    _tile_loadd(6, operand, 64);
    _tile_loadd(7, operand, 64);
    for (long i = 0; i < reps; ++i) {
      _tile_dpbf16ps(0, 4, 6);
      _tile_dpbf16ps(1, 4, 7);
      _tile_dpbf16ps(2, 5, 6);
      _tile_dpbf16ps(3, 5, 7);
    }
    _tile_release();
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return 4.0 * reps * threads * 16 * 16 * 32 * 2 / seconds;
}

}  // namespace spatialrel_bench
