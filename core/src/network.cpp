// The communication network (CR / kNN over a uniform grid) and the DeNeR reward R^NP (eq. 1).
//
// Exactness: a distance is always std::sqrt(dx*dx + dy*dy) (dener::core::dist), the CR test is
// dist <= d_cr on that value, and kNN orders by (dist, index), so the fast paths agree with a
// plain O(N^2) loop bit for bit, ties included. Positions must be finite.
#include "dener/core/network.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#include "nearest_lanes.hpp"

namespace dener::core {
namespace {

constexpr int32_t kUnreached = std::numeric_limits<int32_t>::max();
// Up to this out-degree, eq. 1's reciprocal-edge count scans the neighbour sets directly;
// above it goes through the transposed graph (O(edges) either way).
constexpr int32_t kMaxScanDegree = 32;

struct Extent {
  double xmin = 0.0, xmax = 0.0, ymin = 0.0, ymax = 0.0;
  double width() const { return xmax - xmin; }
  double height() const { return ymax - ymin; }
  double max_abs() const { return std::max({std::abs(xmin), std::abs(xmax), std::abs(ymin), std::abs(ymax)}); }
};

Extent extent_of(const Vec2* pos, int32_t n) {
  Extent e;
  if (n == 0) return e;
  e.xmin = e.xmax = pos[0].x;
  e.ymin = e.ymax = pos[0].y;
  for (int32_t i = 1; i < n; ++i) {
    e.xmin = std::min(e.xmin, pos[i].x);
    e.xmax = std::max(e.xmax, pos[i].x);
    e.ymin = std::min(e.ymin, pos[i].y);
    e.ymax = std::max(e.ymax, pos[i].y);
  }
  return e;
}

void build_empty(int32_t n, Network& net) {
  net.offsets.assign(static_cast<size_t>(n) + 1, 0);
  net.indices.clear();
}

constexpr double kInf = std::numeric_limits<double>::infinity();
// Up to this many agents, all pairs are cheaper than a grid.
constexpr int32_t kSmallN = 64;
// Up to this k the k best are kept by insertion into a sorted array; above, by selection.
constexpr int32_t kMaxInsertK = 32;

using Candidate = std::pair<double, int32_t>;  // (distance, agent): the kNN order, ties by index

// Orders the agents by grid cell (rows of cells, index ascending within a cell) into
// s.order / s.ordered_pos and rebuilds s.grid over the reordered copy: a query's candidates,
// and the queries of consecutive agents, then read contiguous memory. Grid slot q holds agent
// s.order[q]; distances between the copies are bit-identical to those between the originals.
void order_by_cell(const Vec2* pos, int32_t n, double cell, NetworkScratch& s) {
  s.grid.build(pos, n, cell);
  s.order.clear();
  s.grid.for_each_candidate(pos[0], kInf, [&](int32_t j) { s.order.push_back(j); });
  s.ordered_pos.resize(static_cast<size_t>(n));
  for (int32_t q = 0; q < n; ++q) s.ordered_pos[q] = pos[s.order[q]];
  s.grid.build(s.ordered_pos.data(), n, cell);
}

// CR: j in N_i iff dist(i, j) <= d_cr, N_i ascending. Grid cells of width d_cr: the candidates
// of i lie in the 3x3 block around its cell.
void build_cr(double d_cr, const Vec2* pos, int32_t n, Network& net, NetworkScratch& s) {
  net.offsets.assign(static_cast<size_t>(n) + 1, 0);
  net.indices.clear();
  if (!(d_cr >= 0.0)) return;  // negative or NaN: nobody is within range
  // The test is on the rounded distance itself, sqrt(dx^2 + dy^2) <= d_cr, exactly as the
  // definition reads (a squared comparison can differ in the last bit).

  const Extent e = extent_of(pos, n);
  if (n > kSmallN && !std::isfinite(e.width() + e.height())) {
    // Coordinates so far apart that their differences overflow: no grid, plain pairs.
    for (int32_t i = 0; i < n; ++i) {
      for (int32_t j = 0; j < n; ++j)
        if (j != i && std::sqrt(dist2(pos[i], pos[j])) <= d_cr) net.indices.push_back(j);
      net.offsets[static_cast<size_t>(i) + 1] = static_cast<int32_t>(net.indices.size());
    }
    return;
  }
  if (n <= kSmallN) {
    // Adjacency bit masks (n <= 64): each pair once, without branches; sets come out ascending.
    static_assert(kSmallN <= 64, "one 64-bit mask per agent");
    uint64_t mask[kSmallN] = {};
    for (int32_t i = 0; i < n; ++i) {
      for (int32_t j = i + 1; j < n; ++j) {
        const auto l = static_cast<uint64_t>(std::sqrt(dist2(pos[i], pos[j])) <= d_cr);
        mask[i] |= l << j;
        mask[j] |= l << i;
      }
    }
    for (int32_t i = 0; i < n; ++i) {
      for (uint64_t m = mask[i]; m != 0; m &= m - 1) net.indices.push_back(std::countr_zero(m));
      net.offsets[static_cast<size_t>(i) + 1] = static_cast<int32_t>(net.indices.size());
    }
    return;
  }

  double cell = d_cr;
  if (!(cell > 0.0)) cell = 1.0;     // d_cr = 0: only coincident points; any cell works
  if (!(cell < 1e300)) cell = 1e300;  // infinite range: one cell
  order_by_cell(pos, n, cell, s);
  const Vec2* op = s.ordered_pos.data();
  const int32_t* order = s.order.data();
  auto& seg = s.segment_indices;
  if (seg.size() < 64) seg.resize(64);
  s.segment_start.resize(static_cast<size_t>(n));
  size_t len = 0;  // seg[0, len) holds the sets found so far, slot by slot
  for (int32_t q = 0; q < n; ++q) {
    const int32_t i = order[q];
    const Vec2 p = op[q];
    const size_t begin = len;
    // Branch-free acceptance (whether a candidate is in range is a coin flip for the branch
    // predictor): always write, advance only when linked.
    s.grid.for_each_candidate(p, d_cr, [&](int32_t r) {
      if (len == seg.size()) seg.resize(2 * seg.size());
      seg[len] = order[r];
      len += static_cast<size_t>((r != q) & (std::sqrt(dist2(p, op[r])) <= d_cr));
    });
    std::sort(seg.begin() + static_cast<std::ptrdiff_t>(begin), seg.begin() + static_cast<std::ptrdiff_t>(len));
    s.segment_start[i] = static_cast<int32_t>(begin);
    net.offsets[static_cast<size_t>(i) + 1] = static_cast<int32_t>(len - begin);  // degree for now
  }
  for (int32_t i = 0; i < n; ++i) net.offsets[i + 1] += net.offsets[i];
  net.indices.resize(len);
  for (int32_t i = 0; i < n; ++i)
    std::copy_n(seg.begin() + s.segment_start[i], net.offsets[i + 1] - net.offsets[i],
                net.indices.begin() + net.offsets[i]);
}

// The k best (distance, index) pairs seen so far, sorted, by insertion: for small k.
class TopK {
 public:
  TopK(std::vector<Candidate>& buf, int32_t k) : buf_(buf), k_(k) { buf_.resize(static_cast<size_t>(k)); }
  void clear() {
    size_ = 0;
    reject_d2_ = kInf;
  }
  void offer(double d2, int32_t j) {
    if (d2 > reject_d2_) return;  // surely farther than the k-th: skip the square root
    const Candidate c{std::sqrt(d2), j};
    int32_t at;
    if (size_ == k_) {
      if (!(c < buf_[static_cast<size_t>(k_ - 1)])) return;
      at = k_ - 1;
    } else {
      at = size_++;
    }
    while (at > 0 && c < buf_[static_cast<size_t>(at - 1)]) {
      buf_[static_cast<size_t>(at)] = buf_[static_cast<size_t>(at - 1)];
      --at;
    }
    buf_[static_cast<size_t>(at)] = c;
    if (size_ == k_) {
      const double kth = buf_[static_cast<size_t>(k_ - 1)].first;
      // d2 above kth^2 (1 + 1e-9) has sqrt(d2) > kth for sure; kth = 0 admits only d2 = 0.
      reject_d2_ = kth == 0.0 ? 0.0 : (kth > 1e-150 && kth < 1e150) ? kth * kth * (1.0 + 1e-9) : kInf;
    }
  }
  bool full() const { return size_ == k_; }
  double kth() const { return buf_[static_cast<size_t>(k_ - 1)].first; }
  void write(int32_t* out) const {
    for (int32_t r = 0; r < k_; ++r) out[r] = buf_[static_cast<size_t>(r)].second;
  }

 private:
  std::vector<Candidate>& buf_;
  int32_t k_;
  int32_t size_ = 0;
  double reject_d2_ = kInf;
};

// The K nearest others of one agent among all others (ascending j), exactly: by insertion.
void knn_row_exact(const Vec2* pos, int32_t n, int32_t i, int32_t k, std::vector<Candidate>& buf, int32_t* out) {
  TopK best(buf, k);
  best.clear();
  for (int32_t j = 0; j < n; ++j)
    if (j != i) best.offer(dist2(pos[i], pos[j]), j);
  best.write(out);
}

// The K nearest others of every agent by all pairs, K <= 4 fixed, for small worlds (n <= 64),
// kLanes agents at a time through nearest_lanes.hpp's insertion network, which yields the
// K + 1 nearest in exact (d2, index) order. The network's order is (distance, index), distance
// = sqrt(d2): the two agree unless two of the K + 1 have d2 within a relative 1e-12 (then their
// square roots might round together and the index decide). Such rows, and rows with
// duplicates or overflowing distances, are redone exactly.
template <int K>
void knn_all_pairs_lanes(const Vec2* pos, int32_t n, int32_t* out, std::vector<Candidate>& buf) {
  using lanes::kLanes;
  for (int32_t i0 = 0; i0 < n; i0 += kLanes) {
    const int32_t count = std::min<int32_t>(kLanes, n - i0);
    lanes::Queries q;
    for (int l = 0; l < kLanes; ++l) {
      const int32_t i = i0 + std::min(l, count - 1);  // a short last group repeats its last agent
      q.x[l] = pos[i].x;
      q.y[l] = pos[i].y;
      q.self[l] = static_cast<double>(i);
    }
    lanes::Nearest<K + 1> near;
    lanes::nearest<K + 1>(pos, n, q, lanes::kFar, near);
    for (int l = 0; l < count; ++l) {
      const int32_t i = i0 + l;
      int32_t* row = out + static_cast<size_t>(i) * K;
      bool exact = near.d2[K - 1][l] < lanes::kFar;  // the K nearest are finite and distinct
      for (int r = 0; exact && r < K; ++r) {
        const double a = near.d2[r][l], b = near.d2[r + 1][l];
        exact = b > a * (1.0 + 1e-12) && b > 0.0;
      }
      if (!exact) {
        knn_row_exact(pos, n, i, K, buf, row);
        continue;
      }
      for (int r = 0; r < K; ++r) row[r] = static_cast<int32_t>(near.index[r][l]);
    }
  }
}

// Orders cand so that its first k are the k best, ascending, and writes their indices.
void select_and_write(std::vector<Candidate>& cand, int32_t k, int32_t* out) {
  const auto keep = static_cast<std::ptrdiff_t>(k);
  if (cand.size() > static_cast<size_t>(k)) std::nth_element(cand.begin(), cand.begin() + keep - 1, cand.end());
  std::sort(cand.begin(), cand.begin() + keep);
  for (int32_t r = 0; r < k; ++r) out[r] = cand[static_cast<size_t>(r)].second;
}

// net's kNN shape: every set holds exactly k_eff agents, so the offsets are i * k_eff.
void size_knn_network(int32_t n, int32_t k_eff, Network& net) {
  net.offsets.resize(static_cast<size_t>(n) + 1);
  for (int32_t i = 0; i <= n; ++i) net.offsets[i] = i * k_eff;  // n * k_eff < 2^31: n <= 2 * kMaxAgents
  net.indices.resize(static_cast<size_t>(n) * static_cast<size_t>(k_eff));
}

// Agent i's row of a kNN output with k entries per agent.
int32_t* knn_row(int32_t* out, int32_t i, int32_t k) { return out + static_cast<size_t>(i) * static_cast<size_t>(k); }

// Grid cells sized so that one holds about k agents at the mean density of the bounding box.
double knn_cell_size(const Extent& e, int32_t n, int32_t k_eff) {
  const double w = e.width(), h = e.height();
  double cell = std::max(std::sqrt(w * h * k_eff / n), std::max(w, h) * k_eff / n);
  if (!(cell > 0.0)) cell = 1.0;  // all agents at one point
  return cell;
}

// The kNN of every agent by all pairs: small k through the lanes, up to kMaxInsertK by
// insertion, else (and for k_eff = n - 1, where every other agent is kept) by selection.
void knn_all_pairs(int32_t k_eff, const Vec2* pos, int32_t n, int32_t* out, std::vector<Candidate>& cand) {
  if (n <= kSmallN && k_eff < n - 1 && k_eff <= 4) {
    switch (k_eff) {
      case 1: knn_all_pairs_lanes<1>(pos, n, out, cand); break;
      case 2: knn_all_pairs_lanes<2>(pos, n, out, cand); break;
      case 3: knn_all_pairs_lanes<3>(pos, n, out, cand); break;
      default: knn_all_pairs_lanes<4>(pos, n, out, cand); break;
    }
  } else if (k_eff <= kMaxInsertK && k_eff < n - 1) {
    TopK best(cand, k_eff);
    for (int32_t i = 0; i < n; ++i) {
      best.clear();
      for (int32_t j = 0; j < n; ++j)
        if (j != i) best.offer(dist2(pos[i], pos[j]), j);
      best.write(knn_row(out, i, k_eff));
    }
  } else {
    for (int32_t i = 0; i < n; ++i) {
      cand.clear();
      for (int32_t j = 0; j < n; ++j)
        if (j != i) cand.emplace_back(dist(pos[i], pos[j]), j);
      select_and_write(cand, k_eff, knn_row(out, i, k_eff));
    }
  }
}

// The agents reordered by grid cell (order_by_cell) and what the ring search needs of them.
struct CellOrder {
  const SpatialGrid& grid;
  const Vec2* pos;       // pos[q]: the position of the agent in slot q
  const int32_t* agent;  // agent[q]: its index
  double slack;          // the stopping margin of the ring search
};

// Rings 0, 1, ... around slot q's cell until the k-th best is strictly nearer than everything
// not visited yet: an unvisited agent can then neither be nearer nor tie. offer(d2, j) takes
// each candidate, kth_or_inf() gives the k-th best distance so far (infinity while fewer).
template <class Offer, class KthOrInf>
void search_rings(const CellOrder& c, int32_t q, Offer&& offer, KthOrInf&& kth_or_inf) {
  const Vec2 p = c.pos[q];
  for (int32_t ring = 0;; ++ring) {
    const bool inside = c.grid.for_each_in_ring(p, ring, [&](int32_t r) {
      if (r != q) offer(dist2(p, c.pos[r]), c.agent[r]);
    });
    if (!inside) return;  // the earlier rings covered the whole grid
    if (kth_or_inf() + c.slack < c.grid.ring_clearance(p, ring)) return;
  }
}

// The kNN of every agent through the grid, the k best kept by insertion (k <= kMaxInsertK).
void knn_grid_insert(const CellOrder& c, int32_t n, int32_t k_eff, int32_t* out, std::vector<Candidate>& cand) {
  TopK best(cand, k_eff);
  for (int32_t q = 0; q < n; ++q) {
    best.clear();
    search_rings(
        c, q, [&](double d2, int32_t j) { best.offer(d2, j); }, [&] { return best.full() ? best.kth() : kInf; });
    best.write(knn_row(out, c.agent[q], k_eff));
  }
}

// The kNN of every agent through the grid, the k best kept by selection (large k).
void knn_grid_select(const CellOrder& c, int32_t n, int32_t k_eff, int32_t* out, std::vector<Candidate>& cand) {
  const auto keep = static_cast<std::ptrdiff_t>(k_eff);
  for (int32_t q = 0; q < n; ++q) {
    cand.clear();
    double kth = kInf;
    search_rings(
        c, q, [&](double d2, int32_t j) { cand.emplace_back(std::sqrt(d2), j); },
        [&] {
          // Keep only the k_eff best so far; the k-th of them bounds what still matters.
          if (cand.size() < static_cast<size_t>(k_eff)) return kInf;
          if (cand.size() > static_cast<size_t>(k_eff)) {
            std::nth_element(cand.begin(), cand.begin() + keep - 1, cand.end());
            cand.resize(static_cast<size_t>(k_eff));
            kth = cand.back().first;
          } else if (kth == kInf) {
            kth = std::max_element(cand.begin(), cand.end())->first;
          }
          return kth;
        });
    select_and_write(cand, k_eff, knn_row(out, c.agent[q], k_eff));
  }
}

// kNN: the k_eff = min(k, n - 1) nearest others of every agent, in increasing (dist, index).
void build_knn(int32_t k, const Vec2* pos, int32_t n, Network& net, NetworkScratch& s) {
  const int32_t k_eff = std::max<int32_t>(0, std::min<int32_t>(k, n - 1));
  size_knn_network(n, k_eff, net);
  if (k_eff == 0) return;
  int32_t* out = net.indices.data();

  const Extent e = extent_of(pos, n);
  const double cell = knn_cell_size(e, n, k_eff);
  // All pairs for small worlds, for k_eff = n - 1 (the output is n (n - 1) anyway), and for
  // coordinates so far apart that the grid's arithmetic would overflow.
  if (k_eff == n - 1 || n <= kSmallN || !std::isfinite(cell) || !std::isfinite(e.width() + e.height())) {
    knn_all_pairs(k_eff, pos, n, out, s.candidates);
    return;
  }

  order_by_cell(pos, n, cell, s);
  // ring_clearance and the cell assignment are computed in floating point, so an unvisited
  // agent may sit a few ulps closer than the clearance; stop only with a margin far above that.
  const double slack = 1e-10 * (e.max_abs() + e.width() + e.height() + cell);
  const CellOrder c{s.grid, s.ordered_pos.data(), s.order.data(), slack};
  if (k_eff <= kMaxInsertK)
    knn_grid_insert(c, n, k_eff, out, s.candidates);
  else
    knn_grid_select(c, n, k_eff, out, s.candidates);
}

// hops_to_target[i]: fewest hops from i along the directed N to a target (index >= n_pursuers),
// kUnreached beyond max_hops. One sweep over the edges per hop: O(max_hops * edges).
void hops_to_targets(const Network& net, int32_t n_pursuers, int32_t max_hops, std::vector<int32_t>& d) {
  const int32_t n = net.n_nodes();
  const int32_t np = std::min(n_pursuers, n);
  d.assign(static_cast<size_t>(n), 0);
  for (int32_t i = 0; i < np; ++i) d[i] = kUnreached;
  const int32_t* off = net.offsets.data();
  const int32_t* idx = net.indices.data();
  for (int32_t h = 1; h <= max_hops; ++h) {
    bool changed = false;
    for (int32_t i = 0; i < np; ++i) {
      // Branch-light: whether a neighbour is at h - 1 is unpredictable. Nodes set during this
      // sweep hold h, never h - 1, so one sweep advances exactly one hop.
      bool next = false;
      for (int32_t e = off[i]; e < off[i + 1]; ++e) next |= d[idx[e]] == h - 1;
      next &= d[i] == kUnreached;
      d[i] = next ? h : d[i];
      changed |= next;
    }
    if (!changed) break;
  }
}

// R^NP, `shortest`: c_h for the fewest hops h <= hops from pursuer i to a target, else 0.
void shortest_reward(const Network& net, int32_t np, int32_t hops, const std::array<double, 3>& c, double* r_np,
                     NetworkScratch& s) {
  hops_to_targets(net, np, hops, s.hops_to_target);
  for (int32_t i = 0; i < np; ++i) {
    const int32_t h = s.hops_to_target[i];
    r_np[i] = h <= hops ? c[static_cast<size_t>(h - 1)] : 0.0;
  }
}

// term1 of every node: w1 = A t, the targets among its neighbours.
void one_hop_walks(const Network& net, int32_t np, std::vector<int64_t>& w1) {
  const int32_t n = net.n_nodes();
  const int32_t* off = net.offsets.data();
  const int32_t* idx = net.indices.data();
  w1.resize(static_cast<size_t>(n));
  for (int32_t j = 0; j < n; ++j) {
    int64_t t = 0;
    for (int32_t e = off[j]; e < off[j + 1]; ++e) t += idx[e] >= np ? 1 : 0;
    w1[j] = t;
  }
}

// term2 of nodes [0, n_nodes): w2 = A w1 (the rest of w2 keeps its size, not its values).
void two_hop_walks(const Network& net, int32_t n_nodes, const std::vector<int64_t>& w1, std::vector<int64_t>& w2) {
  const int32_t* off = net.offsets.data();
  const int32_t* idx = net.indices.data();
  w2.resize(static_cast<size_t>(net.n_nodes()));
  for (int32_t j = 0; j < n_nodes; ++j) {
    int64_t t = 0;
    for (int32_t e = off[j]; e < off[j + 1]; ++e) t += w1[idx[e]];
    w2[j] = t;
  }
}

int32_t max_out_degree(const Network& net) {
  const int32_t n = net.n_nodes();
  const int32_t* off = net.offsets.data();
  int32_t max_degree = 0;
  for (int32_t j = 0; j < n; ++j) max_degree = std::max(max_degree, off[j + 1] - off[j]);
  return max_degree;
}

// term3 of the pursuers, w3 = A w2 - back * w1, for sparse sets: back_i only matters when
// (A t)_i > 0; then look for i in each N_j directly: at most kMaxScanDegree checks per edge.
void three_hop_walks_by_scan(const Network& net, int32_t np, NetworkScratch& s) {
  const int32_t* off = net.offsets.data();
  const int32_t* idx = net.indices.data();
  const auto& w1 = s.walk1;
  const auto& w2 = s.walk2;
  auto& w3 = s.walk3;
  for (int32_t i = 0; i < np; ++i) {
    int64_t t = 0, back = 0;
    for (int32_t e = off[i]; e < off[i + 1]; ++e) t += w2[idx[e]];
    if (w1[i] > 0) {
      for (int32_t e = off[i]; e < off[i + 1]; ++e) {
        const int32_t j = idx[e];
        for (int32_t f = off[j]; f < off[j + 1]; ++f) back += idx[f] == i ? 1 : 0;
      }
    }
    w3[i] = t - back * w1[i];
  }
}

// The transposed graph into s.in_offsets / s.in_indices: the in-edges of every node, sources
// ascending (a counting sort of the edges by target).
void transpose(const Network& net, NetworkScratch& s) {
  const int32_t n = net.n_nodes();
  const int32_t* off = net.offsets.data();
  const int32_t* idx = net.indices.data();
  auto& in_off = s.in_offsets;
  auto& in_idx = s.in_indices;
  auto& cursor = s.queue;
  in_off.assign(static_cast<size_t>(n) + 1, 0);
  for (int64_t e = 0; e < net.n_edges(); ++e) ++in_off[static_cast<size_t>(idx[e]) + 1];
  for (int32_t j = 0; j < n; ++j) in_off[j + 1] += in_off[j];
  cursor.assign(in_off.begin(), in_off.end() - 1);
  in_idx.resize(static_cast<size_t>(net.n_edges()));
  for (int32_t i = 0; i < n; ++i)
    for (int32_t e = off[i]; e < off[i + 1]; ++e) in_idx[static_cast<size_t>(cursor[idx[e]]++)] = i;
}

// term3 of the pursuers for dense sets: back_i = |N_i intersect In_i|, by stamping N_i and
// scanning the in-edges of i.
void three_hop_walks_by_transpose(const Network& net, int32_t np, NetworkScratch& s) {
  transpose(net, s);
  const int32_t* off = net.offsets.data();
  const int32_t* idx = net.indices.data();
  const auto& in_off = s.in_offsets;
  const auto& in_idx = s.in_indices;
  const auto& w1 = s.walk1;
  const auto& w2 = s.walk2;
  auto& w3 = s.walk3;
  auto& stamp = s.stamp;
  stamp.assign(static_cast<size_t>(net.n_nodes()), -1);
  for (int32_t i = 0; i < np; ++i) {
    int64_t t = 0;
    for (int32_t e = off[i]; e < off[i + 1]; ++e) {
      t += w2[idx[e]];
      stamp[idx[e]] = i;
    }
    int64_t back = 0;
    if (w1[i] > 0)
      for (int32_t e = in_off[i]; e < in_off[i + 1]; ++e) back += stamp[in_idx[e]] == i ? 1 : 0;
    w3[i] = t - back * w1[i];
  }
}

// term3 of the pursuers into s.walk3 (needs walk1 and walk2 of every node).
void three_hop_walks(const Network& net, int32_t np, NetworkScratch& s) {
  s.walk3.resize(static_cast<size_t>(np));
  if (max_out_degree(net) <= kMaxScanDegree)
    three_hop_walks_by_scan(net, np, s);
  else
    three_hop_walks_by_transpose(net, np, s);
}

// r_np = c_1 term1 + c_2 term2 + c_3 term3, the terms up to `hops`.
void weigh_walks(const std::array<double, 3>& c, int32_t hops, int32_t np, const NetworkScratch& s, double* r_np) {
  const auto& w1 = s.walk1;
  const auto& w2 = s.walk2;
  const auto& w3 = s.walk3;
  for (int32_t i = 0; i < np; ++i) {
    double r = c[0] * static_cast<double>(w1[i]);
    if (hops >= 2) r += c[1] * static_cast<double>(w2[i]);
    if (hops >= 3) r += c[2] * static_cast<double>(w3[i]);
    r_np[i] = r;
  }
}

// R^NP, `walks`: with adjacency A and target indicator t (t_i = 0 for every pursuer i),
//   term1 = (A t)_i, term2 = (A A t)_i (k = i would contribute t_i = 0),
//   term3 = (A A A t)_i - back_i (A t)_i, back_i = #{j in N_i : i in N_j}: the walks
//   i -> j -> i -> l that k != i removes; l = i contributes t_i = 0.
void walks_reward(const Network& net, int32_t np, int32_t hops, const std::array<double, 3>& c, double* r_np,
                  NetworkScratch& s) {
  if (hops == 0) {
    for (int32_t i = 0; i < np; ++i) r_np[i] = 0.0;
    return;
  }
  one_hop_walks(net, np, s.walk1);
  if (hops >= 2) two_hop_walks(net, hops >= 3 ? net.n_nodes() : np, s.walk1, s.walk2);  // term3 needs all of walk2
  if (hops >= 3) three_hop_walks(net, np, s);
  weigh_walks(c, hops, np, s, r_np);
}

}  // namespace

void build_network(const NetworkParams& params, const Vec2* pos, int32_t n_agents, Network& net,
                   NetworkScratch& scratch) {
  const int32_t n = std::max<int32_t>(0, n_agents);
  switch (params.protocol) {
    case Protocol::cr:
      build_cr(params.d_cr, pos, n, net, scratch);
      return;
    case Protocol::knn:
      build_knn(params.knn_k, pos, n, net, scratch);
      return;
    case Protocol::none:
    default:
      build_empty(n, net);
      return;
  }
}

void network_reward(const NpParams& params, const Network& net, int32_t n_pursuers, double* r_np,
                    NetworkScratch& s) {
  const int32_t n = net.n_nodes();
  const int32_t np_all = std::max<int32_t>(0, n_pursuers);
  const int32_t np = std::min(np_all, n);
  for (int32_t i = np; i < np_all; ++i) r_np[i] = 0.0;  // pursuers the network does not know
  const int32_t hops = std::clamp<int32_t>(params.hops, 0, 3);
  if (params.semantics == NpSemantics::shortest)
    shortest_reward(net, np, hops, params.weights, r_np, s);
  else
    walks_reward(net, np, hops, params.weights, r_np, s);
}

NetworkStats network_stats(const NpParams& params, const Network& net, int32_t n_pursuers,
                           NetworkScratch& scratch) {
  NetworkStats st;
  const int32_t n = net.n_nodes();
  const int32_t np = std::max<int32_t>(0, n_pursuers);
  st.n_edges = net.n_edges();
  st.mean_degree = n > 0 ? static_cast<double>(st.n_edges) / n : 0.0;
  if (np == 0) return st;
  const int32_t hops = std::clamp<int32_t>(params.hops, 0, 3);
  hops_to_targets(net, np, hops, scratch.hops_to_target);
  int64_t reached = 0;
  for (int32_t i = 0; i < std::min(np, n); ++i) reached += scratch.hops_to_target[i] <= hops ? 1 : 0;
  st.reach_share = static_cast<double>(reached) / np;
  scratch.r_np.resize(static_cast<size_t>(np));
  network_reward(params, net, np, scratch.r_np.data(), scratch);
  double sum = 0.0;
  for (double r : scratch.r_np) sum += r;
  st.mean_r_np = sum / np;
  return st;
}

}  // namespace dener::core
