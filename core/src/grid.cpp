#include "dener/core/grid.hpp"

namespace dener::core {
namespace {

// Cells along one axis, ceil(extent / cell) within [1, max_cells]. Points spread over more than
// DBL_MAX (set_state's extreme finite positions) make the extent Inf and the ratio NaN or Inf:
// they get one cell or max_cells, never a double -> int32 conversion out of range (UB).
int32_t axis_cells(double extent, double cell, double max_cells) {
  const double c = std::ceil(extent / cell);
  if (!(c >= 1.0)) return 1;  // also NaN
  return static_cast<int32_t>(std::min(c, max_cells));
}

}  // namespace

void SpatialGrid::build(const Vec2* points, int32_t n, double cell) {
  n_ = n;
  if (n == 0) {
    nx_ = ny_ = 1;
    start_.assign(2, 0);
    return;
  }
  double xmin = points[0].x, xmax = points[0].x, ymin = points[0].y, ymax = points[0].y;
  for (int32_t i = 1; i < n; ++i) {
    xmin = std::min(xmin, points[i].x);
    xmax = std::max(xmax, points[i].x);
    ymin = std::min(ymin, points[i].y);
    ymax = std::max(ymax, points[i].y);
  }
  const double w = std::max(xmax - xmin, cell), h = std::max(ymax - ymin, cell);
  // Cap the cell count near 2n: a far-away straggler must not make the grid huge.
  const double max_cells = 2.0 * n + 16.0;
  double cw = cell, ch = cell;
  const double cells = std::ceil(w / cw) * std::ceil(h / ch);
  if (cells > max_cells) {
    const double scale = std::sqrt(cells / max_cells);
    cw *= scale;
    ch *= scale;
  }
  nx_ = axis_cells(w, cw, max_cells);
  ny_ = axis_cells(h, ch, max_cells);
  while (static_cast<double>(nx_) * ny_ > 4.0 * max_cells) {  // guard against rounding
    nx_ = std::max(1, nx_ / 2);
    ny_ = std::max(1, ny_ / 2);
  }
  cw_ = std::max(cw, w / nx_);
  ch_ = std::max(ch, h / ny_);
  inv_cw_ = 1.0 / cw_;
  inv_ch_ = 1.0 / ch_;
  x0_ = xmin;
  y0_ = ymin;

  const int32_t nc = nx_ * ny_;
  start_.assign(static_cast<size_t>(nc) + 1, 0);
  cell_of_.resize(static_cast<size_t>(n));
  items_.resize(static_cast<size_t>(n));
  for (int32_t i = 0; i < n; ++i) {
    const int32_t c = cell_y(points[i].y) * nx_ + cell_x(points[i].x);
    cell_of_[i] = c;
    ++start_[c + 1];
  }
  for (int32_t c = 0; c < nc; ++c) start_[c + 1] += start_[c];
  // Stable placement: indices stay ascending within each cell. start_[c] is used as the
  // fill cursor and restored afterwards.
  for (int32_t i = 0; i < n; ++i) items_[start_[cell_of_[i]]++] = i;
  for (int32_t c = nc; c > 0; --c) start_[c] = start_[c - 1];
  start_[0] = 0;
}

double SpatialGrid::ring_clearance(Vec2 p, int32_t ring) const {
  // Distance from p to the outside of the (2 ring + 1)^2 block of cells around its cell.
  const int32_t px = cell_x(p.x), py = cell_y(p.y);
  const double left = p.x - (x0_ + (px - ring) * cw_);
  const double right = (x0_ + (px + ring + 1) * cw_) - p.x;
  const double down = p.y - (y0_ + (py - ring) * ch_);
  const double up = (y0_ + (py + ring + 1) * ch_) - p.y;
  // A side that lies beyond the grid has no points behind it.
  const double inf = 1e300;
  const double l = (px - ring <= 0) ? inf : left;
  const double r = (px + ring >= nx_ - 1) ? inf : right;
  const double d = (py - ring <= 0) ? inf : down;
  const double u = (py + ring >= ny_ - 1) ? inf : up;
  return std::min(std::min(l, r), std::min(d, u));
}

}  // namespace dener::core
