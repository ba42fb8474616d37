// Table I rewards (reward_mode dener) through dener::core::World.
//
// Every expectation is computed here from the formulas (Table I / DESIGN.md "Rewards", eq. 1)
// on the positions the world reports after its step, with plain loops; nothing comes from the
// code under test. Hand-placed layouts use contact_force = 0, so a step with zero actions and
// zero velocities leaves the bodies where they were put (checked), and overlaps stay overlaps.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "dener/core/config.hpp"
#include "dener/core/network.hpp"
#include "dener/core/world.hpp"

namespace {

using namespace dener::core;

using Sets = std::vector<std::vector<int32_t>>;

double bf_dist(Vec2 a, Vec2 b) {
  const double dx = a.x - b.x, dy = a.y - b.y;
  return std::sqrt(dx * dx + dy * dy);
}

double term(const World& w, int32_t agent, int32_t t) {
  return w.terms()[static_cast<size_t>(agent) * kRewardTerms + static_cast<size_t>(t)];
}

// The reward of every agent is the sum of its terms.
void expect_terms_sum_to_reward(const World& w) {
  for (int32_t a = 0; a < w.n_agents(); ++a) {
    double sum = 0.0;
    for (int32_t t = 0; t < kRewardTerms; ++t) sum += term(w, a, t);
    EXPECT_NEAR(w.rewards()[a], sum, 1e-12 * std::max(1.0, std::abs(sum))) << "agent " << a;
  }
}

WorldConfig still_config(int32_t n_pursuers, int32_t n_evaders, int32_t n_obstacles) {
  WorldConfig cfg;
  cfg.n_pursuers = n_pursuers;
  cfg.n_evaders = n_evaders;
  cfg.n_obstacles = n_obstacles;
  cfg.reward_mode = RewardMode::dener;
  cfg.protocol = Protocol::none;
  cfg.contact_force = 0.0;  // bodies stay where they are put, overlapping or not
  // Radii that make touching distances exact in binary.
  cfg.pursuer_radius = 0.125;
  cfg.evader_radius = 0.0625;
  cfg.obstacle_radius = 0.25;
  return cfg;
}

// Places the state, steps once with zero actions from rest, and checks nothing moved.
void place_and_step(World& w, const std::vector<Vec2>& agents, const std::vector<Vec2>& obstacles) {
  ASSERT_EQ(agents.size(), static_cast<size_t>(w.n_agents()));
  ASSERT_EQ(obstacles.size(), static_cast<size_t>(w.n_obstacles()));
  const std::vector<Vec2> zero(agents.size());
  w.set_state(agents.data(), zero.data(), obstacles.empty() ? nullptr : obstacles.data());
  const std::vector<double> u(agents.size() * 2, 0.0);
  w.step(u.data());
  for (size_t a = 0; a < agents.size(); ++a) {
    ASSERT_EQ(w.positions()[a].x, agents[a].x) << "agent " << a << " moved";
    ASSERT_EQ(w.positions()[a].y, agents[a].y) << "agent " << a << " moved";
  }
}

// ---------------------------------------------------------------------------------------------
// Brute-force expectations.

// C: teammates (same role) and obstacles overlapping, dist <= r_i + r_j, each one counted.
std::vector<int32_t> bf_overlaps(const World& w) {
  const auto& p = w.positions();
  const auto& o = w.obstacles();
  std::vector<int32_t> count(static_cast<size_t>(w.n_agents()), 0);
  for (int32_t i = 0; i < w.n_agents(); ++i) {
    for (int32_t j = 0; j < w.n_agents(); ++j)
      if (j != i && w.is_evader(i) == w.is_evader(j) && bf_dist(p[i], p[j]) <= w.radius(i) + w.radius(j)) ++count[i];
    for (const Vec2& ob : o)
      if (bf_dist(p[i], ob) <= w.radius(i) + w.config().obstacle_radius) ++count[i];
  }
  return count;
}

// Pursuer-evader contacts per agent (dist <= r_p + r_e).
std::vector<int32_t> bf_contacts(const World& w) {
  const auto& p = w.positions();
  std::vector<int32_t> count(static_cast<size_t>(w.n_agents()), 0);
  for (int32_t i = 0; i < w.n_pursuers(); ++i)
    for (int32_t e = w.n_pursuers(); e < w.n_agents(); ++e)
      if (bf_dist(p[i], p[e]) <= w.radius(i) + w.radius(e)) {
        ++count[i];
        ++count[e];
      }
  return count;
}

// Neighbour sets by definition (CR ascending; kNN by (distance, index)).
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
      for (size_t r = 0; r < std::min(all.size(), static_cast<size_t>(k)); ++r) out[i].push_back(all[r].second);
    }
  }
  return out;
}

// Eq. 1 literally (walks), or c_h for the fewest hops to a target (shortest).
double bf_r_np(const Sets& nb, int32_t n_p, int32_t hops, NpSemantics sem, const std::array<double, 3>& c, int32_t i) {
  auto target = [&](int32_t a) { return a >= n_p; };
  if (sem == NpSemantics::walks) {
    int64_t t1 = 0, t2 = 0, t3 = 0;
    for (int32_t j : nb[i]) {
      if (target(j)) ++t1;
      for (int32_t k : nb[j]) {
        if (k == i) continue;
        if (target(k)) ++t2;
        for (int32_t l : nb[k])
          if (l != i && target(l)) ++t3;
      }
    }
    return c[0] * static_cast<double>(t1) + (hops >= 2 ? c[1] * static_cast<double>(t2) : 0.0) +
           (hops >= 3 ? c[2] * static_cast<double>(t3) : 0.0);
  }
  std::vector<int32_t> frontier{i};
  std::vector<bool> seen(nb.size(), false);
  seen[static_cast<size_t>(i)] = true;
  for (int32_t h = 1; h <= hops; ++h) {
    std::vector<int32_t> next;
    for (int32_t a : frontier)
      for (int32_t b : nb[a]) {
        if (target(b)) return c[static_cast<size_t>(h - 1)];
        if (!seen[static_cast<size_t>(b)]) {
          seen[static_cast<size_t>(b)] = true;
          next.push_back(b);
        }
      }
    frontier = std::move(next);
  }
  return 0.0;
}

// simple_tag's bound(): 0 below 0.9, linear to 1, then exponential, capped at 10.
double mpe_bound(double x) {
  if (x < 0.9) return 0.0;
  if (x < 1.0) return (x - 0.9) * 10.0;
  return std::min(std::exp(2.0 * x - 2.0), 10.0);
}

// ---------------------------------------------------------------------------------------------
// B: bounding to the arena.

TEST(RewardDener, BoundExpFormIsTableI) {
  // Table I at L = 5: B = -sum over x, y of min(exp(5 k - 25), c).
  for (double cap : {10.0, 3.5}) {
    WorldConfig cfg = still_config(4, 1, 0);
    cfg.arena_half_size = 5.0;
    cfg.bound_form = BoundForm::exp;
    cfg.bound_cap = cap;
    World w(cfg);
    const std::vector<Vec2> agents{{0.0, 0.0}, {4.5, -4.9}, {-5.2, 1.0}, {5.0, 30.0}, {-7.0, -6.0}};
    place_and_step(w, agents, {});
    for (int32_t a = 0; a < w.n_agents(); ++a) {
      const double kx = std::abs(agents[a].x), ky = std::abs(agents[a].y);
      const double want = -(std::min(std::exp(5.0 * kx - 25.0), cap) + std::min(std::exp(5.0 * ky - 25.0), cap));
      EXPECT_NEAR(term(w, a, kTermBound), want, 1e-12 * std::max(1.0, std::abs(want))) << "cap " << cap << " agent " << a;
    }
    EXPECT_DOUBLE_EQ(term(w, 3, kTermBound), -(1.0 + cap));  // |x| = L gives exp(0) = 1
    expect_terms_sum_to_reward(w);
  }
  // Another arena size: exp(5 (|x| - L)).
  WorldConfig cfg = still_config(2, 1, 0);
  cfg.arena_half_size = 1.0;
  World w(cfg);
  const std::vector<Vec2> agents{{0.3, -0.95}, {1.1, 1.0}, {-2.0, 0.0}};
  place_and_step(w, agents, {});
  for (int32_t a = 0; a < 3; ++a) {
    double want = 0.0;
    for (double k : {std::abs(agents[a].x), std::abs(agents[a].y)}) want -= std::min(std::exp(5.0 * (k - 1.0)), 10.0);
    EXPECT_NEAR(term(w, a, kTermBound), want, 1e-12 * std::max(1.0, std::abs(want)));
  }
}

TEST(RewardDener, BoundMpeScaledForm) {
  // MPE's bound() applied to |x| / L: zero inside 0.9 L.
  WorldConfig cfg = still_config(4, 1, 0);
  cfg.arena_half_size = 5.0;
  cfg.bound_form = BoundForm::mpe_scaled;
  World w(cfg);
  // |x| / L = 0, 0.5; 0.95, 0.99; 1.2, 0.1; 3, 0.92; 0.8, 1.0
  const std::vector<Vec2> agents{{0.0, 2.5}, {-4.75, 4.95}, {6.0, -0.5}, {-15.0, 4.6}, {4.0, -5.0}};
  place_and_step(w, agents, {});
  const double L = 5.0;
  for (int32_t a = 0; a < w.n_agents(); ++a) {
    const double want = -(mpe_bound(std::abs(agents[a].x) / L) + mpe_bound(std::abs(agents[a].y) / L));
    EXPECT_NEAR(term(w, a, kTermBound), want, 1e-12) << "agent " << a;
  }
  EXPECT_EQ(term(w, 0, kTermBound), 0.0);
  EXPECT_NEAR(term(w, 1, kTermBound), -(0.5 + 0.9), 1e-12);
  EXPECT_NEAR(term(w, 3, kTermBound), -(10.0 + 0.2), 1e-12);
  expect_terms_sum_to_reward(w);
}

// ---------------------------------------------------------------------------------------------
// C: collisions with teammates and obstacles.

TEST(RewardDener, CollisionCountsTeammatesAndObstacles) {
  for (double wc : {1.0, 2.5}) {
    WorldConfig cfg = still_config(8, 2, 2);
    cfg.w_collision = wc;
    World w(cfg);
    const double eps = std::ldexp(1.0, -30);
    const std::vector<Vec2> agents{
        {0.0, 0.0},           // 0: touches 1 exactly (0.25 = 0.125 + 0.125); touches evader 8 (capture)
        {0.25, 0.0},          // 1
        {3.0, 0.0},           // 2: 3 is 2^-30 too far
        {3.25 + eps, 0.0},    // 3
        {-3.0, 0.0},          // 4: touches obstacle 0 exactly (0.375); obstacle 1 is 0.5 away
        {0.0, 3.0},           // 5: same point as 6, 0.1 from 7
        {0.0, 3.0},           // 6
        {0.1, 3.0},           // 7
        {0.0, -0.1875},       // evader 8: touches pursuer 0 (capture, not collision) and evader 9
        {0.0, -0.3125},       // evader 9: 0.125 = 0.0625 + 0.0625 from 8
    };
    const std::vector<Vec2> obstacles{{-3.0, 0.375}, {-3.0, -0.5}};
    place_and_step(w, agents, obstacles);
    const std::vector<int32_t> hand{1, 1, 0, 0, 1, 2, 2, 2, 1, 1};
    EXPECT_EQ(bf_overlaps(w), hand);
    for (int32_t a = 0; a < w.n_agents(); ++a)
      EXPECT_EQ(term(w, a, kTermCollision), -wc * hand[a]) << "agent " << a;
    expect_terms_sum_to_reward(w);
  }
}

// ---------------------------------------------------------------------------------------------
// CR_P / CR_E: captures, shared or individual.

TEST(RewardDener, CaptureSharedAndIndividual) {
  // Pursuer 0 touches both evaders, pursuer 1 touches evader 3, pursuer 2 touches nobody.
  const std::vector<Vec2> agents{{0.1875, 0.0}, {-0.125, 0.0}, {3.0, 3.0}, {0.0, 0.0}, {0.375, 0.0}};
  for (CaptureMode mode : {CaptureMode::shared, CaptureMode::individual}) {
    for (double wcap : {10.0, 4.0}) {
      WorldConfig cfg = still_config(3, 2, 0);
      cfg.capture_mode = mode;
      cfg.w_capture = wcap;
      World w(cfg);
      place_and_step(w, agents, {});
      const std::vector<int32_t> contacts = bf_contacts(w);
      EXPECT_EQ(contacts, (std::vector<int32_t>{2, 1, 0, 2, 1}));
      const int32_t total = 3;
      for (int32_t p = 0; p < 3; ++p) {
        const double want = wcap * (mode == CaptureMode::shared ? total : contacts[p]);
        EXPECT_EQ(term(w, p, kTermCapture), want) << "pursuer " << p;
      }
      EXPECT_EQ(term(w, 3, kTermCapture), -2.0 * wcap);
      EXPECT_EQ(term(w, 4, kTermCapture), -1.0 * wcap);
      // Pursuer-evader contacts are captures, not collisions.
      for (int32_t a = 0; a < 5; ++a) EXPECT_EQ(term(w, a, kTermCollision), 0.0) << "agent " << a;
      expect_terms_sum_to_reward(w);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// DR_P: distance to the nearest evader.

TEST(RewardDener, DistanceTermIsNearestEvader) {
  for (double wd : {0.1, 0.35}) {
    WorldConfig cfg = still_config(3, 2, 0);
    cfg.w_distance = wd;
    World w(cfg);
    const std::vector<Vec2> agents{{0.0, 0.0}, {3.0, 4.0}, {-1.5, 0.5}, {0.6, 0.8}, {3.0, 5.5}};
    place_and_step(w, agents, {});
    // Nearest evader: 0 -> 3 at 1; 1 -> 4 at 1.5; 2 -> 3 at sqrt(2.1^2 + 0.3^2) = sqrt(4.5).
    const std::array<double, 3> nearest{1.0, 1.5, std::sqrt(4.5)};
    for (int32_t p = 0; p < 3; ++p) {
      const double d = std::min(bf_dist(agents[p], agents[3]), bf_dist(agents[p], agents[4]));
      EXPECT_NEAR(d, nearest[p], 1e-12);
      EXPECT_NEAR(term(w, p, kTermDistance), -wd * d, 1e-12) << "pursuer " << p;
    }
    EXPECT_EQ(term(w, 3, kTermDistance), 0.0);
    EXPECT_EQ(term(w, 4, kTermDistance), 0.0);
    expect_terms_sum_to_reward(w);
  }
}

// ---------------------------------------------------------------------------------------------
// R^NP: the network term.

TEST(RewardDener, NetworkTermIsEquationOne) {
  std::mt19937_64 eng(31337);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * (static_cast<double>(eng() >> 11) * 0x1.0p-53); };
  int checked = 0, nonzero = 0;
  for (int rep = 0; rep < 48; ++rep) {
    WorldConfig cfg;
    cfg.n_pursuers = 3 + rep % 17;
    cfg.n_evaders = 1 + rep % 2;
    cfg.n_obstacles = rep % 4;
    cfg.arena_half_size = 1.0;
    cfg.reward_mode = RewardMode::dener;
    cfg.protocol = rep % 2 ? Protocol::knn : Protocol::cr;
    cfg.d_cr = 0.3 + 0.1 * (rep % 5);
    cfg.knn_k = 1 + rep % 3;
    cfg.hops = 1 + rep % 3;
    cfg.np_semantics = (rep / 3) % 2 ? NpSemantics::shortest : NpSemantics::walks;
    cfg.np_weights = {1.0, 0.7, 0.4};
    if (rep % 5 == 4) cfg.np_weights = {0.9, 0.5, 0.25};
    cfg.seed = static_cast<uint64_t>(rep);
    World w(cfg);
    std::vector<double> u(static_cast<size_t>(w.n_agents()) * 2);
    for (int s = 0; s < 3; ++s) {
      for (double& x : u) x = uniform(-1.0, 1.0);
      w.step(u.data());
      const Sets nb = bf_neighbours(cfg.protocol, cfg.d_cr, cfg.knn_k, w.positions());
      // Also the same as the library's network functions on the same positions.
      Network net;
      NetworkScratch scratch;
      build_network(NetworkParams{cfg.protocol, cfg.d_cr, cfg.knn_k}, w.positions().data(), w.n_agents(), net, scratch);
      std::vector<double> lib(static_cast<size_t>(w.n_pursuers()));
      network_reward(NpParams{cfg.hops, cfg.np_semantics, cfg.np_weights}, net, w.n_pursuers(), lib.data(), scratch);
      for (int32_t p = 0; p < w.n_pursuers(); ++p) {
        const double want = bf_r_np(nb, w.n_pursuers(), cfg.hops, cfg.np_semantics, cfg.np_weights, p);
        EXPECT_NEAR(term(w, p, kTermNetwork), want, 1e-12 * std::max(1.0, want)) << "rep " << rep << " pursuer " << p;
        EXPECT_EQ(term(w, p, kTermNetwork), lib[p]);
        nonzero += want != 0.0 ? 1 : 0;
        ++checked;
      }
      for (int32_t e = w.n_pursuers(); e < w.n_agents(); ++e) EXPECT_EQ(term(w, e, kTermNetwork), 0.0);
      expect_terms_sum_to_reward(w);
    }
  }
  EXPECT_GT(checked, 1000);
  EXPECT_GT(nonzero, 200);  // the network term must actually be exercised
}

TEST(RewardDener, NoNetworkTermWithoutProtocol) {
  WorldConfig cfg;
  cfg.n_pursuers = 6;
  cfg.reward_mode = RewardMode::dener;
  cfg.protocol = Protocol::none;
  World w(cfg);
  const std::vector<double> u(static_cast<size_t>(w.n_agents()) * 2, 0.1);
  w.step(u.data());
  for (int32_t a = 0; a < w.n_agents(); ++a) EXPECT_EQ(term(w, a, kTermNetwork), 0.0);
  expect_terms_sum_to_reward(w);
}

// Each pursuer's reward is B + C + CR_P - DR_P + R^NP, the evader's B + C - CR_E, in one
// hand-placed layout where every term is non-zero somewhere.
TEST(RewardDener, TermsAddUpOnAHandPlacedLayout) {
  WorldConfig cfg = still_config(3, 1, 1);
  cfg.arena_half_size = 1.0;
  cfg.protocol = Protocol::cr;
  cfg.d_cr = 0.5;
  World w(cfg);
  // Pursuers 0 and 1 overlap, 0 touches the evader (exactly r_p + r_e); 2 is 0.5 from 1 (a CR
  // link at exactly d_cr) and touches the obstacle.
  const std::vector<Vec2> agents{{0.0, 0.0}, {0.125, 0.0}, {0.625, 0.0}, {-0.1875, 0.0}};
  const std::vector<Vec2> obstacles{{0.625, 0.375}};
  place_and_step(w, agents, obstacles);
  // N_0 = {1, 3}, N_1 = {0, 2, 3}, N_2 = {1}, N_3 = {0, 1}. R(0): term1 1; term2: via 1 -> 3: 1;
  // via 3 -> 1: 0; term3: 0 -> 1 -> 2 -> 1: 0; 0 -> 1 -> 3 -> 1: 0 (l = 1 no target, l = 0 excluded);
  // 0 -> 3 -> 1 -> {2, 3}: 1 (3). So 1 + 0.7 + 0.4.
  const std::array<double, 3> c{1.0, 0.7, 0.4};
  const Sets nb = bf_neighbours(Protocol::cr, 0.5, 0, w.positions());
  EXPECT_EQ(nb, (Sets{{1, 3}, {0, 2, 3}, {1}, {0, 1}}));
  EXPECT_NEAR(term(w, 0, kTermNetwork), 1.0 + 0.7 + 0.4, 1e-12);
  const auto overlaps = bf_overlaps(w);
  const auto contacts = bf_contacts(w);
  EXPECT_EQ(overlaps, (std::vector<int32_t>{1, 1, 1, 0}));
  EXPECT_EQ(contacts, (std::vector<int32_t>{1, 0, 0, 1}));
  for (int32_t a = 0; a < 4; ++a) {
    const Vec2 p = agents[a];
    const double b = -(std::min(std::exp(5.0 * (std::abs(p.x) - 1.0)), 10.0) + std::min(std::exp(5.0 * (std::abs(p.y) - 1.0)), 10.0));
    const double coll = -cfg.w_collision * overlaps[a];
    double want;
    if (a < 3) {
      const double capture = cfg.w_capture * 1.0;  // shared: the team's one contact
      const double dr = cfg.w_distance * bf_dist(p, agents[3]);
      want = b + coll + capture - dr + bf_r_np(nb, 3, 3, NpSemantics::walks, c, a);
    } else {
      want = b + coll - cfg.w_capture * contacts[a];
    }
    EXPECT_NEAR(w.rewards()[a], want, 1e-12) << "agent " << a;
  }
  expect_terms_sum_to_reward(w);
}

// ---------------------------------------------------------------------------------------------
// A large world (the grid paths in World) against brute force.

TEST(RewardDener, LargeWorldMatchesBruteForce) {
  WorldConfig cfg;
  cfg.n_pursuers = 1960;
  cfg.n_evaders = 40;
  cfg.n_obstacles = 30;
  cfg.arena_half_size = 3.0;  // dense: several overlaps per agent
  cfg.reward_mode = RewardMode::dener;
  cfg.protocol = Protocol::knn;
  cfg.knn_k = 2;
  cfg.capture_mode = CaptureMode::individual;
  cfg.seed = 5;
  World w(cfg);
  ASSERT_EQ(w.n_agents(), 2000);
  std::mt19937_64 eng(77);
  std::vector<double> u(static_cast<size_t>(w.n_agents()) * 2);
  int64_t total_overlaps = 0, total_contacts = 0;
  for (int s = 0; s < 2; ++s) {
    for (double& x : u) x = static_cast<double>(eng() >> 11) * 0x1.0p-52 - 1.0;
    w.step(u.data());
    const auto overlaps = bf_overlaps(w);
    const auto contacts = bf_contacts(w);
    const Sets nb = bf_neighbours(Protocol::knn, cfg.d_cr, cfg.knn_k, w.positions());
    const auto& pos = w.positions();
    for (int32_t a = 0; a < w.n_agents(); ++a) {
      SCOPED_TRACE("step " + std::to_string(s) + " agent " + std::to_string(a));
      ASSERT_EQ(term(w, a, kTermCollision), -cfg.w_collision * overlaps[a]);
      if (w.is_evader(a)) {
        ASSERT_EQ(term(w, a, kTermCapture), -cfg.w_capture * contacts[a]);
        ASSERT_EQ(term(w, a, kTermDistance), 0.0);
        ASSERT_EQ(term(w, a, kTermNetwork), 0.0);
      } else {
        ASSERT_EQ(term(w, a, kTermCapture), cfg.w_capture * contacts[a]);
        double d = 1e300;
        for (int32_t e = w.n_pursuers(); e < w.n_agents(); ++e) d = std::min(d, bf_dist(pos[a], pos[e]));
        ASSERT_NEAR(term(w, a, kTermDistance), -cfg.w_distance * d, 1e-12);
        ASSERT_NEAR(term(w, a, kTermNetwork),
                    bf_r_np(nb, w.n_pursuers(), cfg.hops, cfg.np_semantics, cfg.np_weights, a), 1e-12);
      }
      total_overlaps += overlaps[a];
      total_contacts += contacts[a];
    }
    expect_terms_sum_to_reward(w);
  }
  EXPECT_GT(total_overlaps, 2000);  // the layout does exercise the terms
  EXPECT_GT(total_contacts, 20);
}

}  // namespace
