#pragma once
// splitmix64 (Steele, Lea, Flood 2014; Vigna's reference constants): the one pseudo-random
// generator of aer. Its own arithmetic, not std::shuffle or the std distributions, so that
// generated models and region-growing orders are the same bytes on every standard library.
#include <cstdint>

namespace aer {

class SplitMix64 {
 public:
  explicit SplitMix64(uint64_t seed) : state_(seed) {}
  uint64_t next() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, n), n > 0: rejection of the low 2^64 mod n values, then modulo (no bias).
  // The bound 2^64 mod n is below n, so a draw of n or more passes without it: one division a
  // call instead of two, the same values (the base patches' seed order shuffles 10M faces).
  uint64_t below(uint64_t n) {
    for (;;) {
      const uint64_t r = next();
      if (r >= n || r >= (0 - n) % n) return r % n;
    }
  }
  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Integer in [lo, hi] by multiply-shift of the high 32 bits (bias below 2^-32 per value).
  uint32_t integer(uint32_t lo, uint32_t hi) {
    return lo + static_cast<uint32_t>(((next() >> 32) * (uint64_t{hi - lo} + 1)) >> 32);
  }

 private:
  uint64_t state_;
};

}  // namespace aer
