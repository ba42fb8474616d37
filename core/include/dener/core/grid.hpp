// A uniform grid over a set of points, rebuilt every step: near-linear neighbour queries for
// contacts, CR networks, kNN networks and local observations at any swarm size.
//
// Within a cell, points keep increasing index order (the build is a stable counting sort),
// so queries that break ties by index are easy to make deterministic.
// build() allocates only when the number of points or cells grows past what it has seen.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "dener/core/vec2.hpp"

namespace dener::core {

class SpatialGrid {
 public:
  // Index `n` points with cells at least `cell` wide (cells widen when the points spread over
  // an area that would need more than about 2n + 16 cells).
  void build(const Vec2* points, int32_t n, double cell);

  int32_t size() const { return n_; }

  // Calls f(index) for every point whose cell overlaps the square [p - r, p + r]; the caller
  // checks the exact distance. Cells are visited row by row, indices ascending within a cell.
  template <class F>
  void for_each_candidate(Vec2 p, double r, F&& f) const {
    if (n_ == 0) return;
    const int32_t x0 = cell_x(p.x - r), x1 = cell_x(p.x + r);
    const int32_t y0 = cell_y(p.y - r), y1 = cell_y(p.y + r);
    for (int32_t cy = y0; cy <= y1; ++cy) {
      for (int32_t cx = x0; cx <= x1; ++cx) {
        const int32_t c = cy * nx_ + cx;
        for (int32_t k = start_[c]; k < start_[c + 1]; ++k) f(items_[k]);
      }
    }
  }

  // Calls f(index) for the points in the cells at Chebyshev ring `ring` around p's cell
  // (ring 0 is p's own cell). Returns false when the ring lies wholly outside the grid.
  template <class F>
  bool for_each_in_ring(Vec2 p, int32_t ring, F&& f) const {
    const int32_t px = cell_x(p.x), py = cell_y(p.y);
    const int32_t x0 = px - ring, x1 = px + ring, y0 = py - ring, y1 = py + ring;
    if (x0 < 0 && x1 >= nx_ && y0 < 0 && y1 >= ny_ && ring > 0) {
      // Entire grid already covered by earlier rings.
      return false;
    }
    for (int32_t cy = std::max(y0, 0); cy <= std::min(y1, ny_ - 1); ++cy) {
      const bool edge_row = (cy == y0 || cy == y1);
      for (int32_t cx = std::max(x0, 0); cx <= std::min(x1, nx_ - 1); ++cx) {
        if (!edge_row && cx != x0 && cx != x1) continue;
        const int32_t c = cy * nx_ + cx;
        for (int32_t k = start_[c]; k < start_[c + 1]; ++k) f(items_[k]);
      }
    }
    return true;
  }

  // Every point not yet visited after rings 0..ring is farther than this from p.
  double ring_clearance(Vec2 p, int32_t ring) const;

  double cell_width() const { return cw_; }
  double cell_height() const { return ch_; }

 private:
  int32_t cell_x(double x) const {
    const double f = (x - x0_) * inv_cw_;
    if (!(f > 0.0)) return 0;  // also catches NaN
    return f >= nx_ ? nx_ - 1 : static_cast<int32_t>(f);
  }
  int32_t cell_y(double y) const {
    const double f = (y - y0_) * inv_ch_;
    if (!(f > 0.0)) return 0;
    return f >= ny_ ? ny_ - 1 : static_cast<int32_t>(f);
  }

  int32_t n_ = 0;
  int32_t nx_ = 1, ny_ = 1;
  double x0_ = 0.0, y0_ = 0.0;
  double cw_ = 1.0, ch_ = 1.0, inv_cw_ = 1.0, inv_ch_ = 1.0;
  std::vector<int32_t> start_;  // nx*ny + 1 offsets into items_
  std::vector<int32_t> items_;  // point indices sorted by cell, ascending within a cell
  std::vector<int32_t> cell_of_;
};

}  // namespace dener::core
