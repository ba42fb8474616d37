// The project's own PRNG. std::*_distribution is never used: its output differs between
// standard libraries, and dener promises bit-identical results for the same seed.
#pragma once

#include <cmath>
#include <cstdint>

namespace dener::core {

// splitmix64 (Steele, Lea, Flood 2014): one 64-bit state, full period, passes BigCrush.
class Rng {
 public:
  explicit Rng(uint64_t seed = 0) : state_(seed) {}

  uint64_t next_u64() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }

  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

  // Standard normal by Box-Muller. Only the cosine branch is used, so the generator's whole
  // state is the one 64-bit word (checkpoints restore it exactly).
  double normal() {
    double u1 = uniform();
    while (u1 <= 0.0) u1 = uniform();
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586476925 * u2);
  }

  uint64_t state() const { return state_; }
  void set_state(uint64_t s) { state_ = s; }

 private:
  uint64_t state_;
};

// A seed for stream `index` of a base seed: independent streams for world b of a batch.
inline uint64_t derive_seed(uint64_t base, uint64_t index) {
  Rng r(base ^ (0xD1B54A32D192ED03ull * (index + 1)));
  r.next_u64();
  return r.next_u64();
}

}  // namespace dener::core
