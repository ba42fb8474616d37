// fuzz_world: the world and the vector environment from any world config. Every field of
// dener_world_config comes from the input (doubles as any bit pattern: huge, denormal, NaN,
// Inf; enums and counts in and around their ranges), then dener_world_create and a sequence of
// steps with input actions, dener_world_state_set, observe, rewards, reward terms, state_get,
// metrics, network stats, reset; then the same config in a vecenv (create, reset, step).
// Counts are kept small (<= 12 pursuers, 4 evaders, 8 obstacles, episodes <= 64 steps) so one
// input stays fast; the ranges beyond are the validators' business, not the physics'.
// Asserts: when a call returns DENER_OK, every observation, reward, reward term, state value
// and metric it produced is finite.
// Reward weights, bound_cap and injected states are not limited here: the world's own bounds
// (core/config.hpp: weights 1e6, states 1e150) must refuse whatever would overflow.
#include <vector>

#include "fuzz_common.hpp"

using namespace dener_fuzz;

namespace {

// A double field: mostly near its default, sometimes any bit pattern.
double field(Input& in, double def) {
  const uint8_t sel = in.byte();
  if (sel < 96) return def;
  if (sel < 170) return def * std::ldexp(1.0, in.int_in(-8, 8)) * (1.0 + static_cast<double>(in.raw<int8_t>()) / 128.0);
  if (sel < 200) return in.finite_double(1.0);
  if (sel < 240) return in.extreme_double();
  return in.any_double();
}

// An integer field: 0 keeps the default, anything else picks a value in [lo, hi] (the valid
// range and one beyond each end).
int32_t pick(Input& in, int32_t def, int32_t lo, int32_t hi) {
  const uint8_t v = in.byte();
  if (v == 0) return def;
  return lo + static_cast<int32_t>((v - 1u) % static_cast<uint32_t>(hi - lo + 1));
}

int32_t enum_field(Input& in, int32_t def, int32_t count) { return pick(in, def, -1, count); }

dener_world_config make_config(Input& in) {
  dener_world_config c{};
  must(dener_world_config_default(&c, sizeof c), "dener_world_config_default");
  c.n_pursuers = pick(in, c.n_pursuers, 0, 12);
  c.n_evaders = pick(in, c.n_evaders, 0, 4);
  c.n_obstacles = pick(in, c.n_obstacles, -1, 8);
  c.arena_half_size = field(in, c.arena_half_size);
  c.pursuer_radius = field(in, c.pursuer_radius);
  c.pursuer_accel = field(in, c.pursuer_accel);
  c.pursuer_max_speed = field(in, c.pursuer_max_speed);
  c.evader_radius = field(in, c.evader_radius);
  c.evader_accel = field(in, c.evader_accel);
  c.evader_max_speed = field(in, c.evader_max_speed);
  c.obstacle_radius = field(in, c.obstacle_radius);
  c.dt = field(in, c.dt);
  c.damping = field(in, c.damping);
  c.mass = field(in, c.mass);
  c.contact_force = field(in, c.contact_force);
  c.contact_margin = field(in, c.contact_margin);
  c.episode_length = pick(in, c.episode_length, 0, 64);
  c.obs_mode = enum_field(in, c.obs_mode, 2);
  c.local_k_obstacles = pick(in, c.local_k_obstacles, -1, 65);
  c.local_k_agents = pick(in, c.local_k_agents, -1, 65);
  c.sensing_range = field(in, c.sensing_range);
  c.seed = in.raw<uint32_t>();
  c.reward_mode = enum_field(in, c.reward_mode, 2);
  c.protocol = enum_field(in, c.protocol, 3);
  c.d_cr = field(in, c.d_cr);
  c.knn_k = pick(in, c.knn_k, 0, 40);
  c.hops = pick(in, c.hops, 0, 4);
  c.np_semantics = enum_field(in, c.np_semantics, 2);
  for (double& w : c.np_weights) w = field(in, w);
  c.bound_form = enum_field(in, c.bound_form, 2);
  c.bound_cap = field(in, c.bound_cap);
  c.w_collision = field(in, c.w_collision);
  c.w_capture = field(in, c.w_capture);
  c.capture_mode = enum_field(in, c.capture_mode, 2);
  c.w_distance = field(in, c.w_distance);
  return c;
}

void all_finite(const std::vector<double>& v, const char* what) {
  for (double x : v) require_finite(x, what);
}

void world_ops(dener_world* w, const dener_world_info& info, Input& in) {
  const size_t na = static_cast<size_t>(info.n_agents), no = static_cast<size_t>(info.n_obstacles);
  std::vector<double> u(2 * na), obs(na * static_cast<size_t>(info.obs_stride)), r(na), terms(na * DENER_TERM_COUNT);
  std::vector<double> pos(2 * na), vel(2 * na), opos(2 * no);
  for (int op = 0; op < 48 && in.left(); ++op) {
    switch (in.byte() % 6) {
      case 0:
      case 1:
        for (double& x : u) x = in.byte() < 240 ? in.finite_double(1.0) : in.any_double();
        if (dener_world_step(w, u.data(), u.size()) == DENER_OK) {
          must(dener_world_rewards_get(w, r.data(), r.size()), "dener_world_rewards_get");
          all_finite(r, "dener_world_step gave DENER_OK and a non-finite reward");
          must(dener_world_reward_terms_get(w, terms.data(), terms.size()), "dener_world_reward_terms_get");
          all_finite(terms, "dener_world_step gave DENER_OK and a non-finite reward term");
        }
        break;
      case 2: {
        const bool set_obstacles = in.flag();
        for (double& x : pos) x = in.finite_double(2.0);
        for (double& x : vel) x = in.finite_double(1.0);
        for (double& x : opos) x = in.finite_double(2.0);
        (void)dener_world_state_set(w, pos.data(), pos.size(), vel.data(), vel.size(),
                                    set_obstacles ? opos.data() : nullptr, opos.size());
        break;
      }
      case 3:
        (void)dener_world_reset_seeded(w, in.raw<uint64_t>());
        break;
      default:
        break;
    }
    if (dener_world_observe(w, obs.data(), obs.size()) == DENER_OK)
      all_finite(obs, "dener_world_observe gave DENER_OK and a non-finite observation");
    if (dener_world_state_get(w, pos.data(), pos.size(), vel.data(), vel.size(), opos.data(), opos.size()) == DENER_OK) {
      all_finite(pos, "dener_world_state_get gave DENER_OK and a non-finite position");
      all_finite(vel, "dener_world_state_get gave DENER_OK and a non-finite velocity");
      all_finite(opos, "dener_world_state_get gave DENER_OK and a non-finite obstacle position");
    }
    dener_step_metrics m{};
    m.struct_size = sizeof m;
    if (dener_world_metrics_get(w, &m) == DENER_OK)
      for (double x : {m.dist_min, m.dist_mean, m.dist_max})
        require_finite(x, "dener_world_metrics_get gave DENER_OK and a non-finite distance");
    dener_network_stats s{};
    s.struct_size = sizeof s;
    (void)dener_world_network_stats_get(w, &s);
  }
}

void vecenv_ops(const dener_world_config& c, Input& in) {
  dener_vecenv_config vc{};
  must(dener_vecenv_config_default(&vc, sizeof vc), "dener_vecenv_config_default");
  vc.n_worlds = in.int_in(1, 3);
  vc.n_threads = in.int_in(1, 2);
  vc.auto_reset = in.flag() ? 1 : 0;
  dener_vecenv* env = nullptr;
  if (dener_vecenv_create(&c, &vc, &env) != DENER_OK) return;
  dener_world_info info{};
  info.struct_size = sizeof info;
  int32_t b = 0;
  must(dener_vecenv_info_get(env, &info, &b), "dener_vecenv_info_get");
  const size_t na = static_cast<size_t>(info.n_agents) * static_cast<size_t>(b);
  std::vector<double> u(2 * na), obs(na * static_cast<size_t>(info.obs_stride)), fin(obs.size()), r(na),
      terms(na * DENER_TERM_COUNT);
  std::vector<uint8_t> done(static_cast<size_t>(b));
  if (dener_vecenv_reset(env, in.raw<uint64_t>(), obs.data(), obs.size()) == DENER_OK)
    all_finite(obs, "dener_vecenv_reset gave DENER_OK and a non-finite observation");
  for (int step = 0; step < 24 && in.left(); ++step) {
    for (double& x : u) x = in.byte() < 250 ? in.finite_double(1.0) : in.any_double();
    if (dener_vecenv_step(env, u.data(), u.size(), obs.data(), obs.size(), r.data(), r.size(), terms.data(),
                          terms.size(), done.data(), done.size(), fin.data(), fin.size()) != DENER_OK)
      continue;
    all_finite(obs, "dener_vecenv_step gave DENER_OK and a non-finite observation");
    all_finite(fin, "dener_vecenv_step gave DENER_OK and a non-finite final observation");
    all_finite(r, "dener_vecenv_step gave DENER_OK and a non-finite reward");
    all_finite(terms, "dener_vecenv_step gave DENER_OK and a non-finite reward term");
  }
  dener_vecenv_destroy(env);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Input in(data, size);
  const dener_world_config c = make_config(in);
  dener_world* w = nullptr;
  const dener_status s = dener_world_create(&c, &w);
  if (s != DENER_OK) {
    if (w != nullptr) finding("dener_world_create failed but set *out");
    if (dener_world_config_validate(&c) == DENER_OK) finding("dener_world_create refused a config validate accepts", dener_last_error());
    return 0;
  }
  dener_world_info info{};
  info.struct_size = sizeof info;
  must(dener_world_info_get(w, &info), "dener_world_info_get");
  std::vector<double> obs(static_cast<size_t>(info.n_agents) * static_cast<size_t>(info.obs_stride));
  if (dener_world_observe(w, obs.data(), obs.size()) == DENER_OK)
    all_finite(obs, "dener_world_observe after create gave a non-finite observation");
  Input ops(in.data(), in.left());
  world_ops(w, info, ops);
  dener_world_destroy(w);
  Input vec(in.data(), in.left());  // the same tail again, read differently
  vecenv_ops(c, vec);
  return 0;
}
