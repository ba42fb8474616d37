#include "dener/core/world.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <type_traits>

#include "dener/core/error.hpp"
#include "nearest_lanes.hpp"

namespace dener::core {
namespace {

// Below this many entities the all-pairs loop beats building a grid.
constexpr int32_t kBruteForceEntities = 64;
// Contact pairs farther apart than this many contact margins exert < 1e-22 of force.
constexpr double kContactCutoffMargins = 50.0;

// numpy.logaddexp(0, x), computed the stable way numpy does.
double softplus(double x) { return std::max(x, 0.0) + std::log1p(std::exp(-std::abs(x))); }

// simple_tag's bound(): 0 inside 0.9, linear to 1, then exponential, capped at 10.
double mpe_bound(double x) {
  if (x < 0.9) return 0.0;
  if (x < 1.0) return (x - 0.9) * 10.0;
  return std::min(std::exp(2.0 * x - 2.0), 10.0);
}

std::string short_num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// Every value finite and |v| <= bound (NaN fails the comparison too).
void require_bounded(const double* v, size_t n, const char* what, double bound) {
  if (all_within(v, n, bound)) return;
  for (size_t i = 0; i < n; ++i) {
    if (std::abs(v[i]) <= bound) continue;
    if (!std::isfinite(v[i]))
      invalid(std::string(what) + "[" + std::to_string(i) + "] is not finite (" + std::to_string(v[i]) + ")");
    char msg[96];
    std::snprintf(msg, sizeof msg, "] = %.9g is outside [%.9g, %.9g]", v[i], -bound, bound);
    invalid(std::string(what) + "[" + std::to_string(i) + msg);
  }
}

}  // namespace

World::World(const WorldConfig& cfg)
    : cfg_(cfg), n_agents_(0), rng_(cfg.seed), brute_force_limit_(kBruteForceEntities) {
  validate(cfg_);
  n_agents_ = cfg_.n_agents();
  pos_.resize(static_cast<size_t>(n_agents_));
  vel_.resize(static_cast<size_t>(n_agents_));
  force_.resize(static_cast<size_t>(n_agents_));
  next_pos_.resize(static_cast<size_t>(n_agents_));
  next_vel_.resize(static_cast<size_t>(n_agents_));
  obstacles_.resize(static_cast<size_t>(cfg_.n_obstacles));
  entities_.resize(static_cast<size_t>(n_agents_ + cfg_.n_obstacles));
  rewards_.assign(static_cast<size_t>(n_agents_), 0.0);
  terms_.assign(static_cast<size_t>(n_agents_) * kRewardTerms, 0.0);
  r_np_.assign(static_cast<size_t>(cfg_.n_pursuers), 0.0);
  contacts_.assign(static_cast<size_t>(n_agents_), 0);
  overlaps_.assign(static_cast<size_t>(n_agents_), 0);
  reset();
}

void World::reset() {
  const double l = cfg_.arena_half_size;
  for (auto& p : pos_) {
    p.x = rng_.uniform(-l, l);
    p.y = rng_.uniform(-l, l);
  }
  for (auto& v : vel_) v = Vec2{};
  for (auto& o : obstacles_) {
    o.x = rng_.uniform(-0.9 * l, 0.9 * l);
    o.y = rng_.uniform(-0.9 * l, 0.9 * l);
  }
  steps_ = 0;
  ++episode_;
  clear_rewards();
  invalidate_caches();
}

void World::reset_seeded(uint64_t seed) {
  rng_.set_state(seed);
  episode_ = -1;
  reset();
}

void World::clear_rewards() {
  std::fill(rewards_.begin(), rewards_.end(), 0.0);
  std::fill(terms_.begin(), terms_.end(), 0.0);
}

bool World::use_grid() const { return n_agents_ + cfg_.n_obstacles > brute_force_limit_; }

void World::step(const double* u) {
  require_bounded(u, static_cast<size_t>(n_agents_) * 2, "actions", kMaxAction);
  for (int32_t i = 0; i < n_agents_; ++i) {
    const double accel = is_evader(i) ? cfg_.evader_accel : cfg_.pursuer_accel;
    force_[i] = Vec2{u[2 * i] * accel, u[2 * i + 1] * accel};
  }
  apply_contact_forces();
  integrate();  // throws before anything of the world's state has changed
  pos_.swap(next_pos_);
  vel_.swap(next_vel_);
  ++steps_;
  invalidate_caches();
  compute_rewards();
}

void World::apply_contact_forces() {
  const double k = cfg_.contact_margin;
  const double cutoff = kContactCutoffMargins * k;
  const double cf = cfg_.contact_force;
  const int32_t na = n_agents_;
  auto entity_radius = [&](int32_t e) { return e < na ? radius(e) : cfg_.obstacle_radius; };
  // The force between entities a < b; b may be an obstacle (immovable).
  auto pair = [&](int32_t a, int32_t b, Vec2 pa, Vec2 pb, double ra, double rb) {
    const Vec2 delta = pa - pb;
    const double d2 = delta.x * delta.x + delta.y * delta.y;
    const double reach = ra + rb + cutoff;
    if (d2 >= reach * reach || d2 == 0.0) return;  // far apart, or coincident (MPE gives NaN)
    const double d = std::sqrt(d2);
    const double penetration = softplus(-(d - (ra + rb)) / k) * k;
    const double s = cf * penetration / d;
    const Vec2 f{s * delta.x, s * delta.y};
    force_[a] = f + force_[a];
    if (b < na) force_[b] = Vec2{-f.x, -f.y} + force_[b];
  };

  if (!use_grid()) {
    for (int32_t a = 0; a < na; ++a) {
      const double ra = radius(a);
      for (int32_t b = a + 1; b < na; ++b) pair(a, b, pos_[a], pos_[b], ra, radius(b));
      for (int32_t o = 0; o < cfg_.n_obstacles; ++o)
        pair(a, na + o, pos_[a], obstacles_[o], ra, cfg_.obstacle_radius);
    }
    return;
  }

  const int32_t ne = na + cfg_.n_obstacles;
  std::copy(pos_.begin(), pos_.end(), entities_.begin());
  std::copy(obstacles_.begin(), obstacles_.end(), entities_.begin() + na);
  const double rmax = std::max({cfg_.pursuer_radius, cfg_.evader_radius, cfg_.obstacle_radius});
  const double reach = 2.0 * rmax + cutoff;
  contact_grid_.build(entities_.data(), ne, reach);
  for (int32_t a = 0; a < na; ++a) {
    const double ra = radius(a);
    const Vec2 pa = entities_[a];
    contact_grid_.for_each_candidate(pa, reach, [&](int32_t b) {
      if (b > a) pair(a, b, pa, entities_[b], ra, entity_radius(b));
    });
  }
}

void World::integrate_agent(const WorldConfig& cfg, bool evader, Vec2 force, Vec2& pos, Vec2& vel) {
  // MPE2's integrate_state moves the position with the velocity the step starts from.
  const bool position_first = cfg.integration == Integration::mpe2;
  if (position_first) {
    pos.x += vel.x * cfg.dt;
    pos.y += vel.y * cfg.dt;
  }
  const double keep = 1.0 - cfg.damping;
  vel.x = vel.x * keep;
  vel.y = vel.y * keep;
  vel.x += (force.x / cfg.mass) * cfg.dt;
  vel.y += (force.y / cfg.mass) * cfg.dt;
  const double max_speed = evader ? cfg.evader_max_speed : cfg.pursuer_max_speed;
  const double speed = std::sqrt(vel.x * vel.x + vel.y * vel.y);
  if (speed > max_speed) {
    if (std::isinf(speed)) {
      // |v| beyond ~1e154 overflows the square: normalise by the larger component first, so a
      // huge but finite velocity keeps its direction instead of becoming 0 (v / Inf). An Inf
      // component gives NaN here, which the step's finiteness check reports.
      const double m = std::max(std::abs(vel.x), std::abs(vel.y));
      vel.x /= m;
      vel.y /= m;
      const double n = std::sqrt(vel.x * vel.x + vel.y * vel.y);
      vel.x = vel.x / n * max_speed;
      vel.y = vel.y / n * max_speed;
    } else {
      vel.x = vel.x / speed * max_speed;
      vel.y = vel.y / speed * max_speed;
    }
  }
  if (!position_first) {
    pos.x += vel.x * cfg.dt;
    pos.y += vel.y * cfg.dt;
  }
}

void World::integrate() {
  // One sum instead of a branch per element: NaN and Inf propagate through it, so a finite sum
  // means a finite state (an overflowing sum of finite values is sorted out in the cold path).
  double sum = 0.0;
  for (int32_t i = 0; i < n_agents_; ++i) {
    Vec2 p = pos_[i], v = vel_[i];
    integrate_agent(cfg_, is_evader(i), force_[i], p, v);
    next_pos_[i] = p;
    next_vel_[i] = v;
    sum += (p.x + p.y) + (v.x + v.y);
  }
  if (!std::isfinite(sum)) check_next_state();
}

// The cold path of integrate(): throws naming the first agent whose new position or velocity is
// not finite (returns if they all are, the sum alone overflowed). With every config value in its
// bounds (config.hpp) only an absurdly large action gets here; the world has not changed, so the
// caller may go on with other actions.
void World::check_next_state() const {
  for (int32_t i = 0; i < n_agents_; ++i) {
    const Vec2 p = next_pos_[i], v = next_vel_[i];
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(v.x) && std::isfinite(v.y)) continue;
    const Vec2 f = force_[i];
    fail(Errc::state, "world step: agent " + std::to_string(i) + "'s " +
                          (std::isfinite(v.x) && std::isfinite(v.y) ? "position" : "velocity") +
                          " would not be finite (force (" + short_num(f.x) + ", " + short_num(f.y) + "), mass " +
                          short_num(cfg_.mass) + ", dt " + short_num(cfg_.dt) +
                          "): the actions are too large for the physics; the world was not stepped");
  }
}

void World::ensure_grids() const {
  if (grids_valid_) return;
  const double rmax = std::max(cfg_.pursuer_radius, cfg_.evader_radius);
  agent_grid_.build(pos_.data(), n_agents_, std::max(2.0 * rmax, 1e-3));
  obstacle_grid_.build(obstacles_.data(), cfg_.n_obstacles,
                       std::max(rmax + cfg_.obstacle_radius, 1e-3));
  grids_valid_ = true;
}

void World::compute_rewards() {
  clear_rewards();
  if (cfg_.reward_mode == RewardMode::mpe)
    compute_rewards_mpe();
  else
    compute_rewards_dener();
  for (int32_t i = 0; i < n_agents_; ++i) {
    double sum = 0.0;
    for (int32_t t = 0; t < kRewardTerms; ++t) sum += terms_[static_cast<size_t>(i) * kRewardTerms + t];
    rewards_[i] = sum;
  }
}

void World::compute_rewards_mpe() {
  const int32_t np = cfg_.n_pursuers;
  const double rsum = cfg_.pursuer_radius + cfg_.evader_radius;
  int64_t team_contacts = 0;
  for (int32_t e = np; e < n_agents_; ++e) {
    int64_t touching = 0;
    for (int32_t p = 0; p < np; ++p) {
      if (dist(pos_[p], pos_[e]) < rsum) ++touching;  // MPE: strictly closer than the radii
    }
    team_contacts += touching;
    double* t = &terms_[static_cast<size_t>(e) * kRewardTerms];
    t[kTermCapture] = -10.0 * static_cast<double>(touching);
    t[kTermBound] = -(mpe_bound(std::abs(pos_[e].x)) + mpe_bound(std::abs(pos_[e].y)));
  }
  for (int32_t p = 0; p < np; ++p)
    terms_[static_cast<size_t>(p) * kRewardTerms + kTermCapture] = 10.0 * static_cast<double>(team_contacts);
}

void World::compute_rewards_dener() {
  const int32_t np = cfg_.n_pursuers;
  const double l = cfg_.arena_half_size;
  const bool grid = use_grid();
  if (grid) ensure_grids();

  // B: bounding to the arena.
  for (int32_t i = 0; i < n_agents_; ++i) {
    double b = 0.0;
    for (double x : {std::abs(pos_[i].x), std::abs(pos_[i].y)}) {
      b += cfg_.bound_form == BoundForm::exp ? std::min(std::exp(5.0 * (x - l)), cfg_.bound_cap)
                                             : mpe_bound(x / l);
    }
    terms_[static_cast<size_t>(i) * kRewardTerms + kTermBound] = -b;
  }

  // C: overlaps with teammates (same role) and obstacles; capture contacts between roles.
  int32_t* const own_contacts = contacts_.data();
  int32_t* const overlaps = overlaps_.data();
  std::fill(contacts_.begin(), contacts_.end(), 0);
  std::fill(overlaps_.begin(), overlaps_.end(), 0);
  int64_t team_contacts = 0;
  const double rmax = std::max(cfg_.pursuer_radius, cfg_.evader_radius);
  if (grid) {
    for (int32_t i = 0; i < n_agents_; ++i) {
      const double ri = radius(i);
      auto visit_agent = [&](int32_t j) {
        if (j == i) return;
        const double rr = ri + radius(j);
        if (dist2(pos_[i], pos_[j]) > rr * rr) return;
        if (is_evader(j) == is_evader(i)) {
          ++overlaps[i];
        } else if (!is_evader(i)) {  // count each pursuer-evader contact once, from the pursuer
          ++own_contacts[i];
          ++own_contacts[j];
          ++team_contacts;
        }
      };
      agent_grid_.for_each_candidate(pos_[i], ri + rmax, visit_agent);
      obstacle_grid_.for_each_candidate(pos_[i], ri + cfg_.obstacle_radius, [&](int32_t o) {
        const double rr = ri + cfg_.obstacle_radius;
        if (dist2(pos_[i], obstacles_[o]) <= rr * rr) ++overlaps[i];
      });
    }
  } else {
    // Each pair once (i < j), which counts what the grid's per-agent visits count: the test is
    // symmetric bit for bit (the differences only change sign), and a pair of roles is always
    // (pursuer i, evader j), pursuers coming first. Half the distances of visiting all j per i.
    const Vec2* const pos = pos_.data();
    for (int32_t i = 0; i < n_agents_; ++i) {
      const double ri = radius(i);
      const Vec2 pi = pos[i];
      const bool evader_i = is_evader(i);
      int32_t overlaps_i = 0;
      for (int32_t j = i + 1; j < n_agents_; ++j) {
        const double rr = ri + radius(j);
        if (dist2(pi, pos[j]) > rr * rr) continue;
        if (is_evader(j) == evader_i) {
          ++overlaps_i;
          ++overlaps[j];
        } else {
          ++own_contacts[i];
          ++own_contacts[j];
          ++team_contacts;
        }
      }
      const double ro = ri + cfg_.obstacle_radius;
      for (int32_t o = 0; o < cfg_.n_obstacles; ++o)
        if (dist2(pi, obstacles_[o]) <= ro * ro) ++overlaps_i;
      overlaps[i] += overlaps_i;
    }
  }
  for (int32_t i = 0; i < n_agents_; ++i)
    terms_[static_cast<size_t>(i) * kRewardTerms + kTermCollision] = -cfg_.w_collision * overlaps[i];

  for (int32_t i = 0; i < n_agents_; ++i) {
    double* t = &terms_[static_cast<size_t>(i) * kRewardTerms];
    if (is_evader(i)) {
      t[kTermCapture] = -cfg_.w_capture * own_contacts[i];
    } else {
      const double contacts =
          cfg_.capture_mode == CaptureMode::shared ? static_cast<double>(team_contacts) : own_contacts[i];
      t[kTermCapture] = cfg_.w_capture * contacts;
      // DR_P: distance to the nearest evader (O(N E); E is small).
      double best = 1e300;
      for (int32_t e = np; e < n_agents_; ++e) best = std::min(best, dist2(pos_[i], pos_[e]));
      t[kTermDistance] = -cfg_.w_distance * std::sqrt(best);
    }
  }

  // R^NP.
  if (cfg_.protocol != Protocol::none) {
    const Network& net = network();
    network_reward(NpParams{cfg_.hops, cfg_.np_semantics, cfg_.np_weights}, net, np, r_np_.data(),
                   net_scratch_);
    for (int32_t p = 0; p < np; ++p) terms_[static_cast<size_t>(p) * kRewardTerms + kTermNetwork] = r_np_[p];
  }
}

const Network& World::network() const {
  if (!network_valid_) {
    build_network(NetworkParams{cfg_.protocol, cfg_.d_cr, cfg_.knn_k}, pos_.data(), n_agents_, network_,
                  net_scratch_);
    network_valid_ = true;
  }
  return network_;
}

NetworkStats World::network_stats() const {
  return dener::core::network_stats(NpParams{cfg_.hops, cfg_.np_semantics, cfg_.np_weights}, network(),
                              cfg_.n_pursuers, net_scratch_);
}

void World::set_state(const Vec2* pos, const Vec2* vel, const Vec2* obstacles) {
  if (pos) require_bounded(&pos->x, static_cast<size_t>(n_agents_) * 2, "agent_pos", kMaxState);
  if (vel) require_bounded(&vel->x, static_cast<size_t>(n_agents_) * 2, "agent_vel", kMaxState);
  if (obstacles) require_bounded(&obstacles->x, static_cast<size_t>(cfg_.n_obstacles) * 2, "obstacle_pos", kMaxState);
  if (pos) std::copy(pos, pos + n_agents_, pos_.begin());
  if (vel) std::copy(vel, vel + n_agents_, vel_.begin());
  if (obstacles) std::copy(obstacles, obstacles + cfg_.n_obstacles, obstacles_.begin());
  clear_rewards();
  invalidate_caches();
}

// ---------------------------------------------------------------------------------------------
// Observations

int32_t World::obs_dim(int32_t agent) const {
  if (cfg_.obs_mode == ObsMode::local) return 4 + 3 * cfg_.local_k_obstacles + 3 * cfg_.local_k_agents + 5;
  const int32_t base = 4 + 2 * cfg_.n_obstacles + 2 * (n_agents_ - 1);
  return base + 2 * (is_evader(agent) ? cfg_.n_evaders - 1 : cfg_.n_evaders);
}

int32_t World::obs_stride() const { return obs_dim(0); }  // pursuers' rows are the longest

void World::observe(double* out, int32_t stride) const {
  if (cfg_.obs_mode == ObsMode::local && !use_grid()) {
    observe_local_all(out, stride);
    return;
  }
  for (int32_t a = 0; a < n_agents_; ++a) {
    double* row = out + static_cast<size_t>(a) * stride;
    const int32_t d = obs_dim(a);
    observe_agent(a, row);
    std::fill(row + d, row + stride, 0.0);
  }
}

void World::observe_agent(int32_t agent, double* out) const {
  if (cfg_.obs_mode == ObsMode::local)
    observe_local(agent, out);
  else
    observe_mpe(agent, out);
}

void World::observe_mpe(int32_t a, double* out) const {
  const Vec2 p = pos_[a];
  *out++ = vel_[a].x;
  *out++ = vel_[a].y;
  *out++ = p.x;
  *out++ = p.y;
  for (const Vec2& o : obstacles_) {
    *out++ = o.x - p.x;
    *out++ = o.y - p.y;
  }
  const auto relative = [&](int32_t from, int32_t to) {  // the others before a, then after it
    for (int32_t j = from; j < to; ++j) {
      *out++ = pos_[j].x - p.x;
      *out++ = pos_[j].y - p.y;
    }
  };
  relative(0, a);
  relative(a + 1, n_agents_);
  for (int32_t e = cfg_.n_pursuers; e < n_agents_; ++e) {
    if (e == a) continue;
    *out++ = vel_[e].x;
    *out++ = vel_[e].y;
  }
}

namespace {

// (d2, index) order of the local observation's slots: nearer first, ties by lower index.
bool nearer(double da, int32_t ia, double db, int32_t ib) { return da < db || (da == db && ia < ib); }

// The k nearest (d2, index) offered so far, ascending. A fixed array with insertion: k <= 64
// (validated) and typically 2-3. Candidates may arrive in any order (the grid visits cells).
struct Nearest {
  double d2[kMaxLocalK];  // left uninitialised: only [0, count) is ever read
  int32_t index[kMaxLocalK];
  int32_t k, count = 0;
  explicit Nearest(int32_t k_ = 0) : k(k_) {}
  void offer(double d, int32_t j) {
    if (k == 0 || (count == k && !nearer(d, j, d2[k - 1], index[k - 1]))) return;
    int32_t r = count < k ? count++ : k - 1;
    for (; r > 0 && nearer(d, j, d2[r - 1], index[r - 1]); --r) {
      d2[r] = d2[r - 1];
      index[r] = index[r - 1];
    }
    d2[r] = d;
    index[r] = j;
  }
};

// Small worlds: all-pairs, kLanes agents at a time (nearest_lanes.hpp).
using lanes::kFar;
using lanes::kLanes;

// Lane l's list into near (k <= K).
template <int K>
void lane_to_nearest(const lanes::Nearest<K>& ln, int l, int32_t index_base, Nearest& near) {
  near.count = 0;
  for (int r = 0; r < near.k && ln.d2[r][l] < kFar; ++r) {
    near.d2[r] = ln.d2[r][l];
    near.index[r] = index_base + static_cast<int32_t>(ln.index[r][l]);
    near.count = r + 1;
  }
}

// For every lane of q, the k nearest of pts[0..n) within range, not the lane's self (stored as
// index_base + j): fixed K up to 4, the insertion lists beyond.
void nearest_group(const Vec2* pts, int32_t n, int32_t index_base, const lanes::Queries& q, double s2,
                   Nearest* const* near /* [kLanes]; repeats allowed */) {
  auto fixed = [&](auto k_tag) {
    constexpr int K = decltype(k_tag)::value;
    lanes::Nearest<K> ln;
    lanes::nearest<K>(pts, n, q, s2, ln);
    for (int l = 0; l < kLanes; ++l) lane_to_nearest(ln, l, index_base, *near[l]);
  };
  switch (near[0]->k) {
    case 0: for (int l = 0; l < kLanes; ++l) near[l]->count = 0; return;
    case 1: fixed(std::integral_constant<int, 1>{}); return;
    case 2: fixed(std::integral_constant<int, 2>{}); return;
    case 3: fixed(std::integral_constant<int, 3>{}); return;
    case 4: fixed(std::integral_constant<int, 4>{}); return;
    default:
      for (int l = 0; l < kLanes; ++l) {
        Nearest& nl = *near[l];
        nl.count = 0;
        for (int32_t j = 0; j < n; ++j) {
          const double d2 = dist2(Vec2{q.x[l], q.y[l]}, pts[j]);
          if (d2 <= s2 && j != q.self[l]) nl.offer(d2, index_base + j);
        }
      }
  }
}

}  // namespace

// The slots of a local observation: the nearest obstacles, the nearest pursuers other than the
// agent (a pursuer's teammates, an evader's threats) and the target, the nearest agent of the
// other role (-1: none), all within sensing range.
struct World::ObsSlots {
  Nearest obstacles, pursuers;
  int32_t target = -1;
  ObsSlots() = default;
  ObsSlots(int32_t k_obstacles, int32_t k_agents) : obstacles(k_obstacles), pursuers(k_agents) {}
};

// The slots of agents[0..kLanes) in a small world, into *slots[l]. Repeats are allowed (one
// agent alone: all lanes the same agent and the same slots).
void World::observe_local_group(const int32_t* agents, ObsSlots* const* slots) const {
  const double s2 = cfg_.sensing_range * cfg_.sensing_range;
  const int32_t np = cfg_.n_pursuers;
  lanes::Queries q, no_self;
  Nearest* obstacles[kLanes];
  Nearest* pursuers[kLanes];
  Nearest targets[kLanes];
  Nearest* target[kLanes];
  for (int l = 0; l < kLanes; ++l) {
    const Vec2 p = pos_[static_cast<size_t>(agents[l])];
    q.x[l] = no_self.x[l] = p.x;
    q.y[l] = no_self.y[l] = p.y;
    q.self[l] = static_cast<double>(agents[l]);
    no_self.self[l] = -1.0;
    obstacles[l] = &slots[l]->obstacles;
    pursuers[l] = &slots[l]->pursuers;
    targets[l].k = 1;
    target[l] = &targets[l];
  }
  nearest_group(obstacles_.data(), cfg_.n_obstacles, 0, no_self, s2, obstacles);
  // Pursuers other than the lane's agent: a pursuer's teammates, an evader's threats.
  nearest_group(pos_.data(), np, 0, q, s2, pursuers);
  // The target, the nearest agent of the other role: for a pursuer the nearest evader (a
  // search over the evaders alone), for an evader the nearest pursuer, which is its first
  // pursuer slot when it has one.
  bool any_evader = false;
  for (int l = 0; l < kLanes; ++l) any_evader = any_evader || is_evader(agents[l]);
  nearest_group(pos_.data() + np, n_agents_ - np, np, no_self, s2, target);
  for (int l = 0; l < kLanes; ++l) slots[l]->target = targets[l].count > 0 ? targets[l].index[0] : -1;
  if (any_evader) {
    if (cfg_.local_k_agents == 0) nearest_group(pos_.data(), np, 0, no_self, s2, target);
    for (int l = 0; l < kLanes; ++l) {
      if (!is_evader(agents[l])) continue;
      const Nearest& near = cfg_.local_k_agents == 0 ? targets[l] : slots[l]->pursuers;
      slots[l]->target = near.count > 0 ? near.index[0] : -1;
    }
  }
}

// Large worlds: the grid's candidates, in cell order, into the insertion lists.
void World::observe_local_grid(int32_t a, ObsSlots& slots) const {
  ensure_grids();
  const Vec2 p = pos_[a];
  const double s = cfg_.sensing_range, s2 = s * s;
  const bool evader = is_evader(a);
  double target_d2 = 0.0;
  obstacle_grid_.for_each_candidate(p, s, [&](int32_t o) {
    const double d2 = dist2(p, obstacles_[o]);
    if (d2 <= s2) slots.obstacles.offer(d2, o);
  });
  agent_grid_.for_each_candidate(p, s, [&](int32_t j) {
    if (j == a) return;
    const double d2 = dist2(p, pos_[j]);
    if (d2 > s2) return;
    if (is_evader(j) != evader && (slots.target < 0 || nearer(d2, j, target_d2, slots.target))) {
      slots.target = j;
      target_d2 = d2;
    }
    if (!is_evader(j)) slots.pursuers.offer(d2, j);  // teammates of a pursuer; threats of an evader
  });
}

void World::observe_local(int32_t a, double* out) const {
  ObsSlots slots(cfg_.local_k_obstacles, cfg_.local_k_agents);
  if (use_grid()) {
    observe_local_grid(a, slots);
  } else {
    int32_t agents[kLanes];
    ObsSlots* all[kLanes];
    std::fill(agents, agents + kLanes, a);
    std::fill(all, all + kLanes, &slots);
    observe_local_group(agents, all);
  }
  write_local(a, slots, out);
}

void World::write_local(int32_t a, const ObsSlots& slots, double* out) const {
  const Vec2 p = pos_[a];
  *out++ = vel_[a].x;
  *out++ = vel_[a].y;
  *out++ = p.x;
  *out++ = p.y;
  // Each slot list as (dx, dy, 1) rows, nearest first, then (0, 0, 0) rows up to k.
  auto emit = [&](const Nearest& near, const std::vector<Vec2>& pts) {
    for (int32_t r = 0; r < near.k; ++r) {
      if (r < near.count) {
        const Vec2 q = pts[static_cast<size_t>(near.index[r])];
        *out++ = q.x - p.x;
        *out++ = q.y - p.y;
        *out++ = 1.0;
      } else {
        *out++ = 0.0;
        *out++ = 0.0;
        *out++ = 0.0;
      }
    }
  };
  emit(slots.obstacles, obstacles_);
  emit(slots.pursuers, pos_);
  if (slots.target >= 0) {
    const int32_t t = slots.target;
    *out++ = pos_[t].x - p.x;
    *out++ = pos_[t].y - p.y;
    *out++ = vel_[t].x;
    *out++ = vel_[t].y;
    *out++ = 1.0;
  } else {
    for (int r = 0; r < 5; ++r) *out++ = 0.0;
  }
}

// Every agent's local observation of a small world, kLanes agents at a time.
void World::observe_local_all(double* out, int32_t stride) const {
  for (int32_t a0 = 0; a0 < n_agents_; a0 += kLanes) {
    const int32_t lanes = std::min<int32_t>(kLanes, n_agents_ - a0);
    int32_t agents[kLanes];
    ObsSlots slots[kLanes];
    ObsSlots* ptrs[kLanes];
    for (int l = 0; l < kLanes; ++l) {
      slots[l].obstacles.k = cfg_.local_k_obstacles;
      slots[l].pursuers.k = cfg_.local_k_agents;
      agents[l] = a0 + std::min(l, lanes - 1);  // a short last group repeats its last agent
      ptrs[l] = &slots[std::min(l, lanes - 1)];
    }
    observe_local_group(agents, ptrs);
    for (int l = 0; l < lanes; ++l) {
      double* row = out + static_cast<size_t>(a0 + l) * static_cast<size_t>(stride);
      write_local(a0 + l, slots[l], row);
      std::fill(row + obs_dim(a0 + l), row + stride, 0.0);
    }
  }
}

}  // namespace dener::core
