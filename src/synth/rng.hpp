// A reproducible random stream for the generator. std::mt19937_64's output
// sequence is fixed by the standard, but the std:: distributions are not (they
// differ between standard libraries), so the few distributions needed are
// written out here: the same seed gives the same dataset everywhere.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

#include "core/random.hpp"

namespace spatialrel::synth {

// Each scene draws from its own stream (core::mix_seed), so the result does
// not depend on the order (or thread) in which scenes are made.
using core::mix_seed;

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  // Uniform in [0, 1): the top 53 bits of one draw.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Uniform integer in [0, n), n > 0.
  int index(int n) {
    const int i = static_cast<int>(uniform() * n);
    return i < n ? i : n - 1;
  }
  bool chance(double p) { return uniform() < p; }
  double angle() { return uniform(-M_PI, M_PI); }
  std::uint64_t next() { return engine_(); }

 private:
  std::mt19937_64 engine_;
};

}  // namespace spatialrel::synth
