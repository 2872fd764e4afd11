// A reproducible random stream for the generator. std::mt19937_64's output
// sequence is fixed by the standard, but the std:: distributions are not (they
// differ between standard libraries), so the few distributions needed are
// written out here: the same seed gives the same dataset everywhere.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace spatialrel::synth {

// SplitMix64 (Steele et al. 2014): mixes a seed and a stream index into an
// independent seed, so each scene draws from its own stream and the result
// does not depend on the order (or thread) in which scenes are made.
inline std::uint64_t mix_seed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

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
