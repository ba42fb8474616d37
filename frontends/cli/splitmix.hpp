// splitmix64: the CLI's own PRNG for its scripted policies, benchmark commands and simulated
// start positions (never std::*_distribution, whose output differs between standard libraries,
// so the same seed gives the same run everywhere).
#pragma once

#include <cstdint>

namespace dener_cli {

class SplitMix64 {
 public:
  explicit SplitMix64(uint64_t seed) : state_(seed) {}
  uint64_t next() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [lo, hi) with 53 random bits.
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * (static_cast<double>(next() >> 11) * 0x1.0p-53);
  }

 private:
  uint64_t state_;
};

}  // namespace dener_cli
