// The K nearest points of kLanes query points at once, for small worlds (internal to core).
//
// Whether a point is within range, or nearer than the current k-th, is a coin toss in a small
// world, so per-query insertion branches mispredict. Here every point goes, for all lanes at
// once, through a fixed insertion network of K compare-and-swap steps: blends, no data-dependent
// branch, the lists in registers. Points come in index order and a new point only goes before
// strictly farther ones, so equal d2 stay in index order: the exact (d2, index) order. Indices
// travel as doubles (exact below 2^53).
//
// GCC/Clang vector extensions: AVX2 registers under -march=native, SSE2 pairs otherwise (the
// auto-vectoriser does not manage the insertion network).
#pragma once

#include <cstdint>
#include <limits>

#include "dener/core/vec2.hpp"

namespace dener::core::lanes {

// Eight lanes where AVX-512 holds them in one register, else four (one AVX2 register, or two
// SSE2 ones).
#ifdef __AVX512F__
inline constexpr int kLanes = 8;
#else
inline constexpr int kLanes = 4;
#endif
inline constexpr double kFar = std::numeric_limits<double>::infinity();
using Lanes = double __attribute__((vector_size(kLanes * sizeof(double))));
using LaneMask = int64_t __attribute__((vector_size(kLanes * sizeof(int64_t))));

// Per lane, the K smallest (d2, index) admitted so far; unfilled slots hold (kFar, -1).
template <int K>
struct Nearest {
  Lanes d2[K], index[K];
};

// The query points of one call: kLanes positions, each with the index of pts it must not list
// (itself; -1: none).
struct Queries {
  Lanes x, y, self;
};

// The K nearest pts[j], j in [0, n), with d2 <= s2 and j != self, per lane. (Vectors pass by
// reference only: by value they would change the psABI without AVX.)
template <int K>
void nearest(const Vec2* pts, int32_t n, const Queries& q, double s2, Nearest<K>& out) {
  for (int r = 0; r < K; ++r) {
    out.d2[r] = Lanes{} + kFar;
    out.index[r] = Lanes{} - 1.0;
  }
  for (int32_t j = 0; j < n; ++j) {
    const auto jd = static_cast<double>(j);
    const Lanes dx = q.x - pts[j].x, dy = q.y - pts[j].y;
    const Lanes d = dx * dx + dy * dy;
    const LaneMask in = (d <= s2) & (q.self != jd);
    Lanes xk = in ? d : Lanes{} + kFar;
    Lanes xi = Lanes{} + jd;
    // Once the new point has taken a slot, the entry it displaced moves down every later slot
    // (it was sorted before them, ties included), so the swap condition sticks.
    LaneMask shift = LaneMask{};
    for (int r = 0; r < K; ++r) {
      shift |= xk < out.d2[r];
      const Lanes keep_d = shift ? xk : out.d2[r], keep_i = shift ? xi : out.index[r];
      xk = shift ? out.d2[r] : xk;
      xi = shift ? out.index[r] : xi;
      out.d2[r] = keep_d;
      out.index[r] = keep_i;
    }
  }
}

}  // namespace dener::core::lanes
