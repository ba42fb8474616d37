#include "dener/core/world.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "dener/core/error.hpp"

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

void require_finite(const double* v, size_t n, const char* what) {
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(v[i]))
      invalid(std::string(what) + "[" + std::to_string(i) + "] is not finite (" + std::to_string(v[i]) + ")");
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
  obstacles_.resize(static_cast<size_t>(cfg_.n_obstacles));
  entities_.resize(static_cast<size_t>(n_agents_ + cfg_.n_obstacles));
  rewards_.assign(static_cast<size_t>(n_agents_), 0.0);
  terms_.assign(static_cast<size_t>(n_agents_) * kRewardTerms, 0.0);
  r_np_.assign(static_cast<size_t>(cfg_.n_pursuers), 0.0);
  contacts_.assign(static_cast<size_t>(n_agents_), 0);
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
  require_finite(u, static_cast<size_t>(n_agents_) * 2, "actions");
  for (int32_t i = 0; i < n_agents_; ++i) {
    const double accel = is_evader(i) ? cfg_.evader_accel : cfg_.pursuer_accel;
    force_[i] = Vec2{u[2 * i] * accel, u[2 * i + 1] * accel};
  }
  apply_contact_forces();
  integrate();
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

void World::integrate() {
  const double keep = 1.0 - cfg_.damping;
  for (int32_t i = 0; i < n_agents_; ++i) {
    Vec2& v = vel_[i];
    v.x = v.x * keep;
    v.y = v.y * keep;
    v.x += (force_[i].x / cfg_.mass) * cfg_.dt;
    v.y += (force_[i].y / cfg_.mass) * cfg_.dt;
    const double max_speed = is_evader(i) ? cfg_.evader_max_speed : cfg_.pursuer_max_speed;
    const double speed = std::sqrt(v.x * v.x + v.y * v.y);
    if (speed > max_speed) {
      v.x = v.x / speed * max_speed;
      v.y = v.y / speed * max_speed;
    }
    pos_[i].x += v.x * cfg_.dt;
    pos_[i].y += v.y * cfg_.dt;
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
  std::vector<int32_t>& own_contacts = contacts_;
  std::fill(own_contacts.begin(), own_contacts.end(), 0);
  int64_t team_contacts = 0;
  const double rmax = std::max(cfg_.pursuer_radius, cfg_.evader_radius);
  for (int32_t i = 0; i < n_agents_; ++i) {
    const double ri = radius(i);
    int32_t overlaps = 0;
    auto visit_agent = [&](int32_t j) {
      if (j == i) return;
      const double rr = ri + radius(j);
      if (dist2(pos_[i], pos_[j]) > rr * rr) return;
      if (is_evader(j) == is_evader(i)) {
        ++overlaps;
      } else if (!is_evader(i)) {  // count each pursuer-evader contact once, from the pursuer
        ++own_contacts[i];
        ++own_contacts[j];
        ++team_contacts;
      }
    };
    auto visit_obstacle = [&](int32_t o) {
      const double rr = ri + cfg_.obstacle_radius;
      if (dist2(pos_[i], obstacles_[o]) <= rr * rr) ++overlaps;
    };
    if (grid) {
      agent_grid_.for_each_candidate(pos_[i], ri + rmax, visit_agent);
      obstacle_grid_.for_each_candidate(pos_[i], ri + cfg_.obstacle_radius, visit_obstacle);
    } else {
      for (int32_t j = 0; j < n_agents_; ++j) visit_agent(j);
      for (int32_t o = 0; o < cfg_.n_obstacles; ++o) visit_obstacle(o);
    }
    terms_[static_cast<size_t>(i) * kRewardTerms + kTermCollision] = -cfg_.w_collision * overlaps;
  }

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
  if (pos) require_finite(&pos->x, static_cast<size_t>(n_agents_) * 2, "agent_pos");
  if (vel) require_finite(&vel->x, static_cast<size_t>(n_agents_) * 2, "agent_vel");
  if (obstacles) require_finite(&obstacles->x, static_cast<size_t>(cfg_.n_obstacles) * 2, "obstacle_pos");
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
  for (int32_t j = 0; j < n_agents_; ++j) {
    if (j == a) continue;
    *out++ = pos_[j].x - p.x;
    *out++ = pos_[j].y - p.y;
  }
  for (int32_t e = cfg_.n_pursuers; e < n_agents_; ++e) {
    if (e == a) continue;
    *out++ = vel_[e].x;
    *out++ = vel_[e].y;
  }
}

void World::observe_local(int32_t a, double* out) const {
  const Vec2 p = pos_[a];
  const double s = cfg_.sensing_range, s2 = s * s;
  const bool grid = use_grid();
  if (grid) ensure_grids();
  auto& cand = obs_candidates_;

  *out++ = vel_[a].x;
  *out++ = vel_[a].y;
  *out++ = p.x;
  *out++ = p.y;

  // Writes the nearest `k` candidates as (dx, dy, 1) rows, nearest first, ties by index.
  auto emit_nearest = [&](int32_t k, const std::vector<Vec2>& pts) {
    const int32_t take = std::min<int32_t>(k, static_cast<int32_t>(cand.size()));
    std::partial_sort(cand.begin(), cand.begin() + take, cand.end());
    for (int32_t r = 0; r < k; ++r) {
      if (r < take) {
        const Vec2 q = pts[cand[r].second];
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

  cand.clear();
  auto see_obstacle = [&](int32_t o) {
    const double d2 = dist2(p, obstacles_[o]);
    if (d2 <= s2) cand.emplace_back(d2, o);
  };
  if (grid)
    obstacle_grid_.for_each_candidate(p, s, see_obstacle);
  else
    for (int32_t o = 0; o < cfg_.n_obstacles; ++o) see_obstacle(o);
  emit_nearest(cfg_.local_k_obstacles, obstacles_);

  // Pursuers list their teammates; an evader lists the pursuers. The target slot holds the
  // nearest agent of the other role.
  const bool evader = is_evader(a);
  int32_t target = -1;
  double target_d2 = 0.0;
  cand.clear();
  auto see_agent = [&](int32_t j) {
    if (j == a) return;
    const double d2 = dist2(p, pos_[j]);
    if (d2 > s2) return;
    const bool other_role = is_evader(j) != evader;
    if (other_role && (target < 0 || d2 < target_d2 || (d2 == target_d2 && j < target))) {
      target = j;
      target_d2 = d2;
    }
    if (!is_evader(j)) cand.emplace_back(d2, j);  // teammates of a pursuer; threats of an evader
  };
  if (grid)
    agent_grid_.for_each_candidate(p, s, see_agent);
  else
    for (int32_t j = 0; j < n_agents_; ++j) see_agent(j);
  emit_nearest(cfg_.local_k_agents, pos_);

  if (target >= 0) {
    *out++ = pos_[target].x - p.x;
    *out++ = pos_[target].y - p.y;
    *out++ = vel_[target].x;
    *out++ = vel_[target].y;
    *out++ = 1.0;
  } else {
    for (int r = 0; r < 5; ++r) *out++ = 0.0;
  }
}

}  // namespace dener::core
