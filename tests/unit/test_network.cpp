// Networks (CR, kNN) and the DeNeR reward R^NP (paper eq. 1).
//
// Expectations come from two independent sources only: the brute-force reference file
// tests/data/network_reward.json, and the plain O(N^2) neighbour loops + literal triple sums of
// eq. 1 + BFS written out below. Nothing here is computed with the code under test.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "dener/core/network.hpp"

namespace {

using dener::core::build_network;
using dener::core::Network;
using dener::core::network_reward;
using dener::core::network_stats;
using dener::core::NetworkParams;
using dener::core::NetworkScratch;
using dener::core::NetworkStats;
using dener::core::NpParams;
using dener::core::NpSemantics;
using dener::core::Protocol;
using dener::core::Vec2;

using Sets = std::vector<std::vector<int32_t>>;

// ---------------------------------------------------------------------------------------------
// Brute force, written as plainly as the definitions read.

double bf_dist(Vec2 a, Vec2 b) {
  const double dx = a.x - b.x, dy = a.y - b.y;
  return std::sqrt(dx * dx + dy * dy);
}

// CR: ascending index. kNN: the min(k, n-1) first of all others sorted by (distance, index).
Sets bf_neighbours(Protocol protocol, double d_cr, int32_t k, const std::vector<Vec2>& pos) {
  const int32_t n = static_cast<int32_t>(pos.size());
  Sets out(static_cast<size_t>(n));
  if (protocol == Protocol::none) return out;
  for (int32_t i = 0; i < n; ++i) {
    if (protocol == Protocol::cr) {
      for (int32_t j = 0; j < n; ++j)
        if (j != i && bf_dist(pos[i], pos[j]) <= d_cr) out[i].push_back(j);
    } else {
      std::vector<std::pair<double, int32_t>> all;
      for (int32_t j = 0; j < n; ++j)
        if (j != i) all.emplace_back(bf_dist(pos[i], pos[j]), j);
      std::sort(all.begin(), all.end());
      const size_t take = std::min(all.size(), static_cast<size_t>(std::max(k, 0)));
      for (size_t r = 0; r < take; ++r) out[i].push_back(all[r].second);
    }
  }
  return out;
}

// Eq. 1 literally: walk counts with the exclusions k != i and l != i only.
double bf_walks(const Sets& nb, int32_t n_pursuers, int32_t hops, const std::array<double, 3>& c, int32_t i) {
  auto target = [&](int32_t a) { return a >= n_pursuers; };
  int64_t t1 = 0, t2 = 0, t3 = 0;
  for (int32_t j : nb[i]) {
    if (target(j)) ++t1;
    for (int32_t k : nb[j]) {
      if (k == i) continue;
      if (target(k)) ++t2;
      for (int32_t l : nb[k]) {
        if (l == i) continue;
        if (target(l)) ++t3;
      }
    }
  }
  double r = c[0] * static_cast<double>(t1);
  if (hops >= 2) r += c[1] * static_cast<double>(t2);
  if (hops >= 3) r += c[2] * static_cast<double>(t3);
  return r;
}

// Fewest hops from i to a target along the directed sets (BFS), 0 when not within max_hops.
int32_t bf_hops(const Sets& nb, int32_t n_pursuers, int32_t max_hops, int32_t i) {
  std::vector<int32_t> depth(nb.size(), -1);
  std::vector<int32_t> frontier{i};
  depth[static_cast<size_t>(i)] = 0;
  for (int32_t h = 1; h <= max_hops; ++h) {
    std::vector<int32_t> next;
    for (int32_t a : frontier) {
      for (int32_t b : nb[a]) {
        if (b >= n_pursuers) return h;
        if (depth[static_cast<size_t>(b)] < 0) {
          depth[static_cast<size_t>(b)] = h;
          next.push_back(b);
        }
      }
    }
    frontier = std::move(next);
  }
  return 0;
}

double bf_shortest(const Sets& nb, int32_t n_pursuers, int32_t hops, const std::array<double, 3>& c, int32_t i) {
  const int32_t h = bf_hops(nb, n_pursuers, hops, i);
  return h == 0 ? 0.0 : c[static_cast<size_t>(h - 1)];
}

Sets sets_of(const Network& net) {
  Sets out(static_cast<size_t>(net.n_nodes()));
  for (int32_t i = 0; i < net.n_nodes(); ++i)
    out[i].assign(net.indices.begin() + net.offsets[i], net.indices.begin() + net.offsets[i + 1]);
  return out;
}

Sets sorted_sets(Sets s) {
  for (auto& v : s) std::sort(v.begin(), v.end());
  return s;
}

Protocol protocol_of(const std::string& s) {
  if (s == "cr") return Protocol::cr;
  if (s == "knn") return Protocol::knn;
  if (s == "none") return Protocol::none;
  ADD_FAILURE() << "unknown protocol " << s;
  return Protocol::none;
}

const char* name_of(Protocol p) {
  return p == Protocol::cr ? "cr" : p == Protocol::knn ? "knn" : "none";
}

std::vector<double> rewards(const NpParams& np, const Network& net, int32_t n_pursuers, NetworkScratch& s) {
  std::vector<double> r(static_cast<size_t>(n_pursuers), -12345.0);
  network_reward(np, net, n_pursuers, r.data(), s);
  return r;
}

// ---------------------------------------------------------------------------------------------
// 1. The 60 cases of the independent reference.

TEST(NetworkReference, ReproducesAllSixtyCases) {
  const std::string path = std::string(DENER_TEST_DATA_DIR) + "/network_reward.json";
  std::ifstream f(path);
  ASSERT_TRUE(f.good()) << "cannot open " << path;
  const nlohmann::json doc = nlohmann::json::parse(f);
  ASSERT_EQ(doc.at("format").get<std::string>(), "dener-network-reward-v1");
  const auto& cases = doc.at("cases");
  ASSERT_EQ(cases.size(), 60u);

  Network net;
  NetworkScratch scratch;  // shared by every case: stale buffers must not leak between them
  int n_checked = 0;
  for (const auto& cs : cases) {
    const std::string name = cs.at("name").get<std::string>();
    SCOPED_TRACE(name);
    std::vector<Vec2> pos;
    for (const auto& p : cs.at("pursuers")) pos.push_back(Vec2{p.at(0).get<double>(), p.at(1).get<double>()});
    const int32_t n_pursuers = static_cast<int32_t>(pos.size());
    pos.push_back(Vec2{cs.at("evader").at(0).get<double>(), cs.at("evader").at(1).get<double>()});

    NetworkParams params;
    params.protocol = protocol_of(cs.at("protocol").get<std::string>());
    params.d_cr = cs.at("d_cr").get<double>();
    params.knn_k = cs.at("k").get<int32_t>();
    NpParams np;
    np.hops = cs.at("hops").get<int32_t>();
    const auto c = cs.at("c").get<std::vector<double>>();
    ASSERT_EQ(c.size(), 3u);
    np.weights = {c[0], c[1], c[2]};

    build_network(params, pos.data(), static_cast<int32_t>(pos.size()), net, scratch);
    ASSERT_EQ(net.n_nodes(), static_cast<int32_t>(pos.size()));
    ASSERT_EQ(net.offsets.front(), 0);
    ASSERT_EQ(static_cast<int64_t>(net.offsets.back()), net.n_edges());

    const auto expected_sets = cs.at("expected").at("neighbours").get<Sets>();
    // The reference lists each set in increasing index; kNN's own order is (distance, index).
    EXPECT_EQ(sorted_sets(sets_of(net)), sorted_sets(expected_sets));

    const auto exp_walks = cs.at("expected").at("r_np").get<std::vector<double>>();
    const auto exp_short = cs.at("expected").at("r_np_shortest").get<std::vector<double>>();
    ASSERT_EQ(exp_walks.size(), static_cast<size_t>(n_pursuers));
    ASSERT_EQ(exp_short.size(), static_cast<size_t>(n_pursuers));

    np.semantics = NpSemantics::walks;
    const auto walks = rewards(np, net, n_pursuers, scratch);
    np.semantics = NpSemantics::shortest;
    const auto shortest = rewards(np, net, n_pursuers, scratch);
    for (int32_t i = 0; i < n_pursuers; ++i) {
      EXPECT_NEAR(walks[i], exp_walks[i], 1e-12) << "walks, pursuer " << i;
      EXPECT_NEAR(shortest[i], exp_short[i], 1e-12) << "shortest, pursuer " << i;
    }

    // Statistics from the reference's own numbers: edges, degree, reach (c > 0 here, so a
    // pursuer reaches the target within `hops` iff its shortest reward is non-zero).
    int64_t edges = 0;
    for (const auto& s : expected_sets) edges += static_cast<int64_t>(s.size());
    int32_t reached = 0;
    double walk_sum = 0.0;
    for (int32_t i = 0; i < n_pursuers; ++i) {
      reached += exp_short[i] != 0.0 ? 1 : 0;
      walk_sum += exp_walks[i];
    }
    np.semantics = NpSemantics::walks;
    const NetworkStats st = network_stats(np, net, n_pursuers, scratch);
    EXPECT_EQ(st.n_edges, edges);
    EXPECT_DOUBLE_EQ(st.mean_degree, static_cast<double>(edges) / static_cast<double>(pos.size()));
    EXPECT_DOUBLE_EQ(st.reach_share, static_cast<double>(reached) / n_pursuers);
    EXPECT_NEAR(st.mean_r_np, walk_sum / n_pursuers, 1e-12);
    ++n_checked;
  }
  EXPECT_EQ(n_checked, 60);
}

// ---------------------------------------------------------------------------------------------
// 2. Fast path against brute force on random worlds.

class Gen {
 public:
  explicit Gen(uint64_t seed) : eng_(seed) {}
  double uniform() { return static_cast<double>(eng_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  int32_t integer(int32_t lo, int32_t hi) {  // inclusive
    return lo + static_cast<int32_t>(eng_() % static_cast<uint64_t>(hi - lo + 1));
  }
  bool chance(double p) { return uniform() < p; }

 private:
  std::mt19937_64 eng_;
};

enum class Layout { uniform, clustered, duplicates, lattice, same_point, collinear, straggler, count };

const char* layout_name(Layout l) {
  static const char* names[] = {"uniform", "clustered", "duplicates", "lattice", "same_point", "collinear", "straggler"};
  return names[static_cast<int>(l)];
}

std::vector<Vec2> make_layout(Gen& g, Layout layout, int32_t n, double half) {
  std::vector<Vec2> pos(static_cast<size_t>(n));
  switch (layout) {
    case Layout::uniform:
      for (auto& p : pos) p = {g.uniform(-half, half), g.uniform(-half, half)};
      break;
    case Layout::clustered: {
      const int32_t m = g.integer(1, 5);
      std::vector<Vec2> centres(static_cast<size_t>(m));
      for (auto& c : centres) c = {g.uniform(-half, half), g.uniform(-half, half)};
      const double spread = half * g.uniform(0.01, 0.2);
      for (auto& p : pos) {
        const Vec2 c = centres[static_cast<size_t>(g.integer(0, m - 1))];
        p = {c.x + g.uniform(-spread, spread), c.y + g.uniform(-spread, spread)};
      }
      break;
    }
    case Layout::duplicates:  // exact copies: distance 0 and identical distances to everyone
      for (auto& p : pos) p = {g.uniform(-half, half), g.uniform(-half, half)};
      for (int32_t r = 0; r < n / 3; ++r) pos[static_cast<size_t>(g.integer(0, n - 1))] = pos[static_cast<size_t>(g.integer(0, n - 1))];
      break;
    case Layout::lattice: {  // small integer lattice scaled by a power of two: many exact ties
      const int32_t side = std::max(2, static_cast<int32_t>(std::sqrt(static_cast<double>(n))));
      const double step = std::ldexp(1.0, g.integer(-3, 1));
      for (auto& p : pos) p = {step * g.integer(-side / 2, side / 2), step * g.integer(-side / 2, side / 2)};
      break;
    }
    case Layout::same_point: {
      const Vec2 c{g.uniform(-half, half), g.uniform(-half, half)};
      for (auto& p : pos) p = c;
      break;
    }
    case Layout::collinear: {
      const double y = g.uniform(-half, half);
      for (auto& p : pos) p = {0.25 * g.integer(-2 * n, 2 * n) * half / std::max(n, 1), y};
      break;
    }
    case Layout::straggler:  // a tight crowd and a few agents far away (skews the grid)
      for (auto& p : pos) p = {g.uniform(-0.05, 0.05) * half, g.uniform(-0.05, 0.05) * half};
      for (int32_t r = 0; r < std::max(1, n / 50); ++r)
        pos[static_cast<size_t>(g.integer(0, n - 1))] = {g.uniform(-100, 100) * half, g.uniform(-100, 100) * half};
      break;
    case Layout::count:
      break;
  }
  return pos;
}

// Work of the literal triple loop: sum over pursuers i, j in N_i, k in N_j of |N_k|; counting
// stops once it passes `limit`.
int64_t triple_loop_cost(const Sets& nb, int32_t n_pursuers, int64_t limit) {
  int64_t cost = 0;
  for (int32_t i = 0; i < n_pursuers; ++i) {
    for (int32_t j : nb[i]) {
      for (int32_t k : nb[j]) cost += static_cast<int64_t>(nb[k].size());
      if (cost > limit) return cost;
    }
  }
  return cost;
}

struct Checked {
  int worlds = 0;
  int64_t edges = 0;
  int64_t reached = 0;
  int64_t nonzero_walks = 0;
};

// Builds with the fast path and checks sets (with their order), both semantics, every hop
// count and the statistics against brute force.
void check_world(const std::vector<Vec2>& pos, int32_t n_pursuers, const NetworkParams& params, const Sets& expected,
                 const std::array<double, 3>& c, Network& net, NetworkScratch& scratch, Checked& tally) {
  const int32_t n = static_cast<int32_t>(pos.size());
  build_network(params, pos.data(), n, net, scratch);
  ASSERT_EQ(net.n_nodes(), n);
  ASSERT_EQ(net.offsets.front(), 0);
  ASSERT_EQ(static_cast<int64_t>(net.offsets.back()), net.n_edges());
  ASSERT_EQ(sets_of(net), expected);
  tally.edges += net.n_edges();
  for (int32_t hops = 1; hops <= 3; ++hops) {
    for (NpSemantics sem : {NpSemantics::walks, NpSemantics::shortest}) {
      SCOPED_TRACE(std::string("hops ") + std::to_string(hops) + (sem == NpSemantics::walks ? " walks" : " shortest"));
      NpParams np{hops, sem, c};
      const auto got = rewards(np, net, n_pursuers, scratch);
      double sum = 0.0;
      int32_t reached = 0;
      for (int32_t i = 0; i < n_pursuers; ++i) {
        const double want = sem == NpSemantics::walks ? bf_walks(expected, n_pursuers, hops, c, i)
                                                      : bf_shortest(expected, n_pursuers, hops, c, i);
        ASSERT_NEAR(got[i], want, 1e-12 * std::max(1.0, std::abs(want))) << "pursuer " << i;
        sum += want;
        reached += bf_hops(expected, n_pursuers, hops, i) > 0 ? 1 : 0;
        if (sem == NpSemantics::walks && hops == 3 && want != 0.0) ++tally.nonzero_walks;
      }
      if (sem == NpSemantics::shortest && hops == 3) tally.reached += reached;
      const NetworkStats st = network_stats(np, net, n_pursuers, scratch);
      int64_t edges = 0;
      for (const auto& s : expected) edges += static_cast<int64_t>(s.size());
      EXPECT_EQ(st.n_edges, edges);
      EXPECT_DOUBLE_EQ(st.mean_degree, n > 0 ? static_cast<double>(edges) / n : 0.0);
      EXPECT_DOUBLE_EQ(st.reach_share, static_cast<double>(reached) / n_pursuers);
      EXPECT_NEAR(st.mean_r_np, sum / n_pursuers, 1e-12 * std::max(1.0, std::abs(sum / n_pursuers)));
    }
  }
  ++tally.worlds;
}

TEST(NetworkBruteForce, RandomWorldsMatchTripleLoop) {
  Gen g(20240611);
  Network net;
  NetworkScratch scratch;  // reused across worlds of every size, as World does
  Checked tally;
  const int kWorlds = 480;
  int per_layout[static_cast<int>(Layout::count)] = {};
  int per_protocol[3] = {};
  for (int w = 0; w < kWorlds; ++w) {
    const auto layout = static_cast<Layout>(w % static_cast<int>(Layout::count));
    // N pursuers from 1 to 300 (often small), 1-3 evaders after them.
    int32_t n_p = g.chance(0.3) ? g.integer(1, 12) : g.integer(1, 300);
    if (layout == Layout::same_point) n_p = std::min(n_p, 40);  // a complete graph however small d_cr
    const int32_t n_e = g.chance(0.8) ? 1 : g.integer(2, 3);
    const int32_t n = n_p + n_e;
    const double half = g.uniform(0.5, 10.0);
    const auto pos = make_layout(g, layout, n, half);

    NetworkParams params;
    params.protocol = g.chance(0.05) ? Protocol::none : (g.chance(0.5) ? Protocol::cr : Protocol::knn);
    const double spacing = 2.0 * half / std::sqrt(static_cast<double>(n));
    params.d_cr = spacing * g.uniform(0.2, 2.5);
    if (layout == Layout::lattice && g.chance(0.5))  // exactly on lattice distances
      params.d_cr = std::ldexp(1.0, g.integer(-3, 1)) * g.integer(1, 3);
    params.knn_k = g.chance(0.1) ? g.integer(n - 1, n + 5) : g.integer(1, 8);  // incl. k >= others
    const std::array<double, 3> c =
        g.chance(0.5) ? std::array<double, 3>{1.0, 0.7, 0.4}
                      : std::array<double, 3>{g.uniform(0.1, 2.0), g.uniform(0.1, 2.0), g.uniform(0.1, 2.0)};

    // Keep the literal triple loop affordable: shrink the range (or k) until it is.
    Sets expected = bf_neighbours(params.protocol, params.d_cr, params.knn_k, pos);
    constexpr int64_t kBudget = 4'000'000;
    for (int shrink = 0; triple_loop_cost(expected, n_p, kBudget) > kBudget; ++shrink) {
      ASSERT_LT(shrink, 40) << "world " << w << " stays too dense for the triple loop";
      params.d_cr *= 0.6;
      params.knn_k = std::max(1, params.knn_k / 2);
      expected = bf_neighbours(params.protocol, params.d_cr, params.knn_k, pos);
    }
    SCOPED_TRACE("world " + std::to_string(w) + " " + layout_name(layout) + " " + name_of(params.protocol) +
                 " n_p=" + std::to_string(n_p) + " n_e=" + std::to_string(n_e) + " d_cr=" +
                 std::to_string(params.d_cr) + " k=" + std::to_string(params.knn_k));
    check_world(pos, n_p, params, expected, c, net, scratch, tally);
    if (HasFatalFailure()) return;
    ++per_layout[static_cast<int>(layout)];
    ++per_protocol[static_cast<int>(params.protocol)];
  }
  EXPECT_EQ(tally.worlds, kWorlds);
  // The sample must exercise what it claims to: every layout and protocol, real edges, and
  // pursuers that do reach a target (otherwise comparing zeros proves little).
  for (int l = 0; l < static_cast<int>(Layout::count); ++l) EXPECT_GT(per_layout[l], 50) << layout_name(static_cast<Layout>(l));
  EXPECT_GT(per_protocol[1], 150);
  EXPECT_GT(per_protocol[2], 150);
  EXPECT_GT(tally.edges, 100000);
  EXPECT_GT(tally.reached, 2000);
  EXPECT_GT(tally.nonzero_walks, 2000);
}

// Larger worlds (grid with many cells and rings) against the O(N^2) neighbour loops.
TEST(NetworkBruteForce, LargeWorldsNeighbourSets) {
  Gen g(7);
  Network net;
  NetworkScratch scratch;
  for (Layout layout : {Layout::uniform, Layout::clustered, Layout::duplicates, Layout::lattice, Layout::straggler}) {
    const int32_t n = 1500;
    const auto pos = make_layout(g, layout, n, 25.0);
    // Every agent's others sorted by (distance, index) once; kNN for each k is a prefix.
    const Sets all_sorted = bf_neighbours(Protocol::knn, 0.0, n, pos);
    for (Protocol protocol : {Protocol::cr, Protocol::knn}) {
      for (int32_t k : {1, 2, 7, 40, 150, n - 2, n - 1}) {  // 40 and up: selection, not insertion
        if (protocol == Protocol::cr && k != 2) continue;
        if (k >= 150 && layout != Layout::uniform) continue;
        NetworkParams params{protocol, 1.0, k};
        SCOPED_TRACE(std::string(layout_name(layout)) + " " + name_of(protocol) + " k=" + std::to_string(k));
        Sets expected;
        if (protocol == Protocol::cr) {
          expected = bf_neighbours(protocol, params.d_cr, k, pos);
        } else {
          for (const auto& others : all_sorted)
            expected.emplace_back(others.begin(), others.begin() + std::min<ptrdiff_t>(k, std::ssize(others)));
        }
        build_network(params, pos.data(), n, net, scratch);
        ASSERT_EQ(sets_of(net), expected);
        // Rewards too, where the literal loop stays cheap.
        if (triple_loop_cost(expected, n - 1, 20'000'000) < 20'000'000) {
          NpParams np;
          const auto got = rewards(np, net, n - 1, scratch);
          for (int32_t i = 0; i < n - 1; ++i) ASSERT_NEAR(got[i], bf_walks(expected, n - 1, 3, np.weights, i), 1e-9);
        }
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// 3. Edge cases, with expectations worked out by hand.

TEST(NetworkEdgeCases, EmptyAndSingleAgent) {
  Network net;
  NetworkScratch scratch;
  for (Protocol p : {Protocol::none, Protocol::cr, Protocol::knn}) {
    build_network(NetworkParams{p, 1.0, 3}, nullptr, 0, net, scratch);
    EXPECT_EQ(net.offsets, std::vector<int32_t>{0});
    EXPECT_EQ(net.n_edges(), 0);
    const Vec2 one{0.5, -0.5};
    build_network(NetworkParams{p, 1.0, 3}, &one, 1, net, scratch);
    EXPECT_EQ(net.offsets, (std::vector<int32_t>{0, 0}));
    EXPECT_EQ(net.n_edges(), 0);
    // A lone pursuer without any target.
    double r = -1.0;
    network_reward(NpParams{}, net, 1, &r, scratch);
    EXPECT_EQ(r, 0.0);
    const NetworkStats st = network_stats(NpParams{}, net, 1, scratch);
    EXPECT_EQ(st.reach_share, 0.0);
    EXPECT_EQ(st.mean_degree, 0.0);
  }
}

TEST(NetworkEdgeCases, SinglePursuerAndEvader) {
  Network net;
  NetworkScratch scratch;
  const std::vector<Vec2> pos{{0.0, 0.0}, {0.5, 0.0}};
  for (Protocol p : {Protocol::cr, Protocol::knn}) {
    build_network(NetworkParams{p, 1.0, 2}, pos.data(), 2, net, scratch);
    EXPECT_EQ(sets_of(net), (Sets{{1}, {0}}));
    for (int32_t hops = 1; hops <= 3; ++hops) {
      // term1 = 1; term2: 0 -> 1 -> 0 is excluded (k = i); term3 needs a k != i: none.
      double r = -1.0;
      network_reward(NpParams{hops, NpSemantics::walks, {1.0, 0.7, 0.4}}, net, 1, &r, scratch);
      EXPECT_EQ(r, 1.0);
      network_reward(NpParams{hops, NpSemantics::shortest, {0.9, 0.7, 0.4}}, net, 1, &r, scratch);
      EXPECT_EQ(r, 0.9);
    }
    const NetworkStats st = network_stats(NpParams{}, net, 1, scratch);
    EXPECT_EQ(st.n_edges, 2);
    EXPECT_EQ(st.mean_degree, 1.0);
    EXPECT_EQ(st.reach_share, 1.0);
    EXPECT_EQ(st.mean_r_np, 1.0);
  }
  // Out of range.
  build_network(NetworkParams{Protocol::cr, 0.25, 2}, pos.data(), 2, net, scratch);
  EXPECT_EQ(net.n_edges(), 0);
  double r = -1.0;
  network_reward(NpParams{}, net, 1, &r, scratch);
  EXPECT_EQ(r, 0.0);
}

TEST(NetworkEdgeCases, KLargerThanOthersMeansAllOthers) {
  Network net;
  NetworkScratch scratch;
  // Distances from 0: to 1 is 2, to 2 is 1, to 3 is 3.
  const std::vector<Vec2> pos{{0.0, 0.0}, {2.0, 0.0}, {0.0, 1.0}, {-3.0, 0.0}};
  for (int32_t k : {3, 4, 100, 1 << 20}) {
    build_network(NetworkParams{Protocol::knn, 1.0, k}, pos.data(), 4, net, scratch);
    // Each set holds all three others by (distance, index).
    // 1: to 0 = 2, to 2 = sqrt 5, to 3 = 5.   2: to 0 = 1, to 1 = sqrt 5, to 3 = sqrt 10.
    // 3: to 0 = 3, to 2 = sqrt 10, to 1 = 5.
    EXPECT_EQ(sets_of(net), (Sets{{2, 1, 3}, {0, 2, 3}, {0, 1, 3}, {0, 2, 1}})) << "k=" << k;
  }
  build_network(NetworkParams{Protocol::knn, 1.0, 2}, pos.data(), 4, net, scratch);
  EXPECT_EQ(sets_of(net), (Sets{{2, 1}, {0, 2}, {0, 1}, {0, 2}}));
}

TEST(NetworkEdgeCases, EveryoneAtTheSamePoint) {
  Network net;
  NetworkScratch scratch;
  const std::vector<Vec2> pos(6, Vec2{1.25, -3.5});  // 5 pursuers, the evader is 5
  // kNN: all distances tie at 0, so N_i is the k lowest indices other than i.
  build_network(NetworkParams{Protocol::knn, 1.0, 2}, pos.data(), 6, net, scratch);
  EXPECT_EQ(sets_of(net), (Sets{{1, 2}, {0, 2}, {0, 1}, {0, 1}, {0, 1}, {0, 1}}));
  std::vector<double> r(5, -1.0);
  network_reward(NpParams{}, net, 5, r.data(), scratch);
  for (double v : r) EXPECT_EQ(v, 0.0);  // nobody lists the evader

  // CR: the complete graph K6. For pursuer i: term1 = 1; term2 = 4 (via each other pursuer);
  // term3 = 16 ((j, k) pairs with k not in {i, j} and k a pursuer: 4 with j = 5, 3 x 4 else).
  for (double d_cr : {1.0, 0.0}) {  // d_cr = 0 still links coincident agents (dist 0 <= 0)
    build_network(NetworkParams{Protocol::cr, d_cr, 2}, pos.data(), 6, net, scratch);
    EXPECT_EQ(sets_of(net), (Sets{{1, 2, 3, 4, 5}, {0, 2, 3, 4, 5}, {0, 1, 3, 4, 5}, {0, 1, 2, 4, 5},
                                  {0, 1, 2, 3, 5}, {0, 1, 2, 3, 4}}));
    network_reward(NpParams{}, net, 5, r.data(), scratch);
    for (double v : r) EXPECT_DOUBLE_EQ(v, 1.0 + 0.7 * 4 + 0.4 * 16);
    network_reward(NpParams{2, NpSemantics::walks, {1.0, 0.7, 0.4}}, net, 5, r.data(), scratch);
    for (double v : r) EXPECT_DOUBLE_EQ(v, 1.0 + 0.7 * 4);
    network_reward(NpParams{3, NpSemantics::shortest, {1.0, 0.7, 0.4}}, net, 5, r.data(), scratch);
    for (double v : r) EXPECT_EQ(v, 1.0);
  }
}

TEST(NetworkEdgeCases, CrRangeIsInclusive) {
  Network net;
  NetworkScratch scratch;
  const std::vector<Vec2> pos{{0.0, 0.0}, {0.75, 1.0}};  // distance exactly 1.25
  build_network(NetworkParams{Protocol::cr, 1.25, 1}, pos.data(), 2, net, scratch);
  EXPECT_EQ(sets_of(net), (Sets{{1}, {0}}));
  build_network(NetworkParams{Protocol::cr, std::nextafter(1.25, 0.0), 1}, pos.data(), 2, net, scratch);
  EXPECT_EQ(sets_of(net), (Sets{{}, {}}));
}

TEST(NetworkEdgeCases, KnnTiesByLowerIndex) {
  Network net;
  NetworkScratch scratch;
  // Agent 0 at the centre, four agents at distance 1; the two lowest indices win the tie,
  // whatever cell order the grid visits them in.
  const std::vector<Vec2> pos{{0.0, 0.0}, {0.0, 1.0}, {1.0, 0.0}, {0.0, -1.0}, {-1.0, 0.0}};
  build_network(NetworkParams{Protocol::knn, 1.0, 2}, pos.data(), 5, net, scratch);
  const Sets got = sets_of(net);
  EXPECT_EQ(got[0], (std::vector<int32_t>{1, 2}));
  EXPECT_EQ(got[3], (std::vector<int32_t>{0, 2}));  // 0 at 1, 2 and 4 at sqrt 2: 2 wins
}

// Ties exactly on the boundary of the searched block of grid cells. The kNN grid sizes its
// cells so that one holds about k agents of the bounding box (cell = W sqrt(k / n) for a W x W
// box); with n = W^2 k the cells are exactly 1 wide and start at the box corner, so agents on
// half-integer coordinates sit exactly at the block's clearance. Expectations are the
// definition (lowest index among equal distances); the layout only makes the search work for it.
TEST(NetworkEdgeCases, KnnTiesOnCellBoundaries) {
  Network net;
  NetworkScratch scratch;
  {
    // 81 agents in [0, 9]^2 (more than the all-pairs cut-off, so the grid is used). Agent 2
    // at (4.5, 4.5): agent 1 at distance 1.5 lies in the first ring around its cell, agent 0
    // at the same distance lies just outside it. k = 1 must pick agent 0.
    std::vector<Vec2> pos{{6.0, 4.5}, {3.0, 4.5}, {4.5, 4.5}};
    while (pos.size() < 81) pos.push_back(pos.size() % 2 ? Vec2{0.0, 0.0} : Vec2{9.0, 9.0});
    build_network(NetworkParams{Protocol::knn, 1.0, 1}, pos.data(), 81, net, scratch);
    EXPECT_EQ(sets_of(net)[2], (std::vector<int32_t>{0}));
    EXPECT_EQ(sets_of(net), bf_neighbours(Protocol::knn, 1.0, 1, pos));
  }
  // Random worlds of the same construction: half-integer lattice in [0, W]^2 with both
  // corners occupied and n = W^2 k agents.
  Gen g(4242);
  int worlds = 0;
  for (int w = 0; w < 300; ++w) {
    const int32_t k = g.integer(1, 4);
    const int32_t side = g.integer(2, 10);
    const int32_t n = side * side * k;
    if (n < 3) continue;
    std::vector<Vec2> pos(static_cast<size_t>(n));
    for (auto& p : pos) p = {0.5 * g.integer(0, 2 * side), 0.5 * g.integer(0, 2 * side)};
    pos[static_cast<size_t>(g.integer(0, n - 1))] = {0.0, 0.0};
    pos[static_cast<size_t>(g.integer(0, n - 1))] = {static_cast<double>(side), static_cast<double>(side)};
    pos.front() = {0.0, 0.0};
    pos.back() = {static_cast<double>(side), static_cast<double>(side)};
    SCOPED_TRACE("world " + std::to_string(w) + " k=" + std::to_string(k) + " side=" + std::to_string(side));
    build_network(NetworkParams{Protocol::knn, 1.0, k}, pos.data(), n, net, scratch);
    ASSERT_EQ(sets_of(net), bf_neighbours(Protocol::knn, 1.0, k, pos));
    const double d_cr = 0.5 * g.integer(1, 4);  // lattice distances: boundary cases of dist <= d_cr
    build_network(NetworkParams{Protocol::cr, d_cr, k}, pos.data(), n, net, scratch);
    ASSERT_EQ(sets_of(net), bf_neighbours(Protocol::cr, d_cr, k, pos));
    ++worlds;
  }
  EXPECT_GT(worlds, 250);
}

// Agents on a circle around one agent: their distances to it are all the radius up to a few
// ulps, so many are equal after rounding while their squared distances differ. The definition
// orders by the rounded distance, then index; a selection on squared distances alone, or a CR
// test on d2 <= d_cr^2, gets these wrong. Small (all-pairs) and large (grid) worlds.
TEST(NetworkEdgeCases, NearTiesOnACircle) {
  Gen g(2718);
  Network net;
  NetworkScratch scratch;
  int64_t ties_seen = 0;
  for (int w = 0; w < 120; ++w) {
    const int32_t n = w % 2 ? g.integer(6, 64) : g.integer(65, 300);
    const double radius = g.chance(0.5) ? 1.0 : g.uniform(0.5, 4.0);
    const int32_t centre = g.integer(0, n - 1);
    std::vector<Vec2> pos(static_cast<size_t>(n));
    const Vec2 c{g.chance(0.5) ? 0.0 : g.uniform(-3, 3), g.chance(0.5) ? 0.0 : g.uniform(-3, 3)};
    for (int32_t a = 0; a < n; ++a) {
      const double t = g.uniform(0.0, 6.283185307179586);
      pos[a] = a == centre ? c : Vec2{c.x + radius * std::cos(t), c.y + radius * std::sin(t)};
    }
    // How often the rounded distances to the centre tie while d2 differs (the hard case).
    for (int32_t a = 0; a < n; ++a)
      for (int32_t b = a + 1; b < n; ++b) {
        if (a == centre || b == centre) continue;
        const double da = bf_dist(pos[centre], pos[a]), db = bf_dist(pos[centre], pos[b]);
        const Vec2 ea = pos[a] - pos[centre], eb = pos[b] - pos[centre];
        if (da == db && ea.x * ea.x + ea.y * ea.y != eb.x * eb.x + eb.y * eb.y) ++ties_seen;
      }
    for (int32_t k : {1, 2, 3, 4, 7}) {
      SCOPED_TRACE("world " + std::to_string(w) + " n=" + std::to_string(n) + " k=" + std::to_string(k));
      build_network(NetworkParams{Protocol::knn, 1.0, k}, pos.data(), n, net, scratch);
      ASSERT_EQ(sets_of(net), bf_neighbours(Protocol::knn, 1.0, k, pos));
    }
    SCOPED_TRACE("world " + std::to_string(w) + " cr");
    build_network(NetworkParams{Protocol::cr, radius, 1}, pos.data(), n, net, scratch);
    ASSERT_EQ(sets_of(net), bf_neighbours(Protocol::cr, radius, 1, pos));
  }
  EXPECT_GT(ties_seen, 500);
}

// Two agents whose squared distances to agent 0 are adjacent doubles a < b that round to the
// same distance sqrt(a) == sqrt(b), b starting a new block of 64 representable values (as a
// selection on truncated squared distances would see it). The distances tie, so the lower
// index wins: N_0 = {1} for k = 1, though agent 2 has the smaller squared distance.
// Positions are found by search with the project's own dist2 (vec2.hpp), so the construction
// holds whatever the compiler's floating-point contraction.
TEST(NetworkEdgeCases, RoundedDistanceTieAcrossSquaredBlocks) {
  using dener::core::dist;
  using dener::core::dist2;
  double a = 0.0, b = 0.0;
  for (uint64_t bits = std::bit_cast<uint64_t>(2.0) + 64;; bits += 64) {
    b = std::bit_cast<double>(bits);
    a = std::nextafter(b, 0.0);
    if (std::sqrt(a) == std::sqrt(b)) break;
    ASSERT_LT(bits, std::bit_cast<uint64_t>(2.0) + (uint64_t{64} << 20)) << "no such pair found";
  }
  auto point_at = [&](double target) {
    for (int yi = 0; yi < 4096; ++yi) {
      const double y = std::ldexp(static_cast<double>(yi), -28);
      double x = std::sqrt(target - y * y);
      for (int s = 0; s < 64; ++s) x = std::nextafter(x, 0.0);
      for (int s = 0; s < 128; ++s, x = std::nextafter(x, 10.0))
        if (dist2(Vec2{0.0, 0.0}, Vec2{x, y}) == target) return Vec2{x, y};
    }
    ADD_FAILURE() << "no point at squared distance " << target;
    return Vec2{0.0, 0.0};
  };
  const Vec2 pb = point_at(b), pa = point_at(a);
  ASSERT_EQ(dist2(Vec2{}, pb), b);
  ASSERT_EQ(dist2(Vec2{}, pa), a);
  ASSERT_EQ(dist(Vec2{}, pb), dist(Vec2{}, pa));  // a tie in the definition's distance
  Network net;
  NetworkScratch scratch;
  for (int32_t n : {8, 120}) {  // all pairs, then the grid
    std::vector<Vec2> pos{{0.0, 0.0}, pb, pa};
    for (int32_t f = 3; f < n; ++f) pos.push_back(Vec2{20.0 + 3.0 * f, (f % 2 ? 1.0 : -1.0) * 20.0});
    SCOPED_TRACE("n=" + std::to_string(n));
    build_network(NetworkParams{Protocol::knn, 1.0, 1}, pos.data(), n, net, scratch);
    EXPECT_EQ(sets_of(net)[0], (std::vector<int32_t>{1}));
    build_network(NetworkParams{Protocol::knn, 1.0, 2}, pos.data(), n, net, scratch);
    EXPECT_EQ(sets_of(net)[0], (std::vector<int32_t>{1, 2}));
    // CR at exactly that distance takes both.
    build_network(NetworkParams{Protocol::cr, dist(Vec2{}, pa), 1}, pos.data(), n, net, scratch);
    EXPECT_EQ(sets_of(net)[0], (std::vector<int32_t>{1, 2}));
  }
}

// Coordinates whose differences overflow to infinity: no grid arithmetic, same definition.
TEST(NetworkEdgeCases, OverflowingDistances) {
  Gen g(8);
  Network net;
  NetworkScratch scratch;
  for (int32_t n : {10, 90}) {
    std::vector<Vec2> pos(static_cast<size_t>(n));
    for (auto& p : pos) p = {g.chance(0.5) ? 1.5e308 : -1.5e308, g.uniform(-1.0, 1.0)};
    pos[3] = pos[5];  // one exact duplicate: distance 0
    for (int32_t k : {1, 2, 5, 40}) {
      build_network(NetworkParams{Protocol::knn, 1.0, k}, pos.data(), n, net, scratch);
      ASSERT_EQ(sets_of(net), bf_neighbours(Protocol::knn, 1.0, k, pos)) << "n=" << n << " k=" << k;
    }
    build_network(NetworkParams{Protocol::cr, 1.0, 1}, pos.data(), n, net, scratch);
    ASSERT_EQ(sets_of(net), bf_neighbours(Protocol::cr, 1.0, 1, pos)) << "n=" << n;
  }
}

TEST(NetworkEdgeCases, DirectedThirdTermExclusion) {
  // A directed chain where k = i would matter: 0 <-> 1, 1 -> 2 (evader 2 is 1's neighbour).
  // kNN k = 1 on a line: 0 at 0, 1 at 1, evader 2 at 2.1. N_0 = {1}, N_1 = {0}, N_2 = {1}.
  Network net;
  NetworkScratch scratch;
  const std::vector<Vec2> pos{{0.0, 0.0}, {1.0, 0.0}, {2.1, 0.0}};
  build_network(NetworkParams{Protocol::knn, 1.0, 1}, pos.data(), 3, net, scratch);
  EXPECT_EQ(sets_of(net), (Sets{{1}, {0}, {1}}));
  std::vector<double> r(2, -1.0);
  network_reward(NpParams{}, net, 2, r.data(), scratch);
  EXPECT_EQ(r[0], 0.0);
  EXPECT_EQ(r[1], 0.0);
  // With k = 2: N_0 = {1, 2}, N_1 = {0, 2}, N_2 = {1, 0}.
  // Pursuer 0: term1 = 1 (2); term2: j = 1 -> {2} (0 excluded) = 1, j = 2 -> {1} = 0;
  // term3: j = 1 -> k = 2 -> l in {1, 0}: 0; j = 2 -> k = 1 -> l in {0, 2}, l != 0: 1.
  build_network(NetworkParams{Protocol::knn, 1.0, 2}, pos.data(), 3, net, scratch);
  EXPECT_EQ(sets_of(net), (Sets{{1, 2}, {0, 2}, {1, 0}}));
  network_reward(NpParams{}, net, 2, r.data(), scratch);
  EXPECT_DOUBLE_EQ(r[0], 1.0 + 0.7 * 1 + 0.4 * 1);
  EXPECT_DOUBLE_EQ(r[1], 1.0 + 0.7 * 1 + 0.4 * 1);
}

TEST(NetworkEdgeCases, NoneProtocolIsEmpty) {
  Network net;
  NetworkScratch scratch;
  const std::vector<Vec2> pos{{0.0, 0.0}, {0.1, 0.0}, {0.2, 0.0}};
  build_network(NetworkParams{Protocol::none, 1.0, 2}, pos.data(), 3, net, scratch);
  EXPECT_EQ(net.offsets, (std::vector<int32_t>{0, 0, 0, 0}));
  std::vector<double> r(2, -1.0);
  network_reward(NpParams{}, net, 2, r.data(), scratch);
  EXPECT_EQ(r, (std::vector<double>{0.0, 0.0}));
}

// Once the buffers have grown, rebuilding the same world must not reallocate anything.
TEST(NetworkEdgeCases, RebuildReusesBuffers) {
  Gen g(99);
  // A sparse large world, and a dense one (degrees above the direct-scan limit of eq. 1's
  // reciprocal count, so the transposed graph is built too).
  const std::vector<std::vector<Vec2>> worlds{make_layout(g, Layout::uniform, 2000, 22.0),
                                              make_layout(g, Layout::uniform, 300, 1.5)};
  for (const auto& pos : worlds) {
    for (Protocol p : {Protocol::cr, Protocol::knn}) {
      Network net;
      NetworkScratch s;
      const auto n = static_cast<int32_t>(pos.size());
      auto run = [&] {
        build_network(NetworkParams{p, 1.0, 2}, pos.data(), n, net, s);
        for (NpSemantics sem : {NpSemantics::walks, NpSemantics::shortest})
          network_stats(NpParams{3, sem, {1.0, 0.7, 0.4}}, net, n - 1, s);
      };
      run();
      const auto* offsets = net.offsets.data();
      const auto* indices = net.indices.data();
      auto capacities = [&] {
        return std::vector<size_t>{net.offsets.capacity(),  net.indices.capacity(),     s.walk1.capacity(),
                                   s.walk2.capacity(),      s.walk3.capacity(),         s.hops_to_target.capacity(),
                                   s.queue.capacity(),      s.candidates.capacity(),    s.in_offsets.capacity(),
                                   s.in_indices.capacity(), s.stamp.capacity(),         s.r_np.capacity(),
                                   s.order.capacity(),      s.segment_start.capacity(), s.segment_indices.capacity(),
                                   s.ordered_pos.capacity()};
      };
      const auto caps = capacities();
      for (int rep = 0; rep < 3; ++rep) run();
      EXPECT_EQ(net.offsets.data(), offsets);
      EXPECT_EQ(net.indices.data(), indices);
      const auto caps2 = capacities();
      EXPECT_EQ(caps2, caps) << name_of(p) << " n=" << n;
    }
  }
}

}  // namespace
