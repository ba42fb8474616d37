#include "dener/core/learn/checkpoint.hpp"

#include <map>
#include <nlohmann/json.hpp>

#include "dener/core/error.hpp"
#include "dener/core/learn/config_json.hpp"
#include "dener/core/learn/policy.hpp"
#include "dener/core/learn/safetensors.hpp"
#include "dener/core/learn/tensor_io.hpp"
#include "dener/core/version.hpp"

namespace dener::core::learn {
namespace {

using nlohmann::json;

std::vector<int32_t> layer_sizes(const MlpParams& p) {
  std::vector<int32_t> s{p.in_dim()};
  for (const Mat& w : p.w) s.push_back(static_cast<int32_t>(w.rows()));
  return s;
}

std::string units_json(const Maddpg& m) {
  json units = json::array();
  for (const Unit& u : m.units())
    units.push_back({{"agents", u.agents}, {"obs_dim", u.obs_dim}, {"sizes", layer_sizes(u.actor)}});
  return units.dump();
}

std::string unit_name(size_t u) { return std::to_string(u); }

void write_actors(TensorWriter& w, const Maddpg& m) {
  for (size_t u = 0; u < m.units().size(); ++u) w.add_mlp("actor." + unit_name(u), m.units()[u].actor);
}

void require_format(const SafetensorsFile& f, std::initializer_list<const char*> accepted) {
  if (!f.metadata().count("format"))
    fail(Errc::format, f.source() + ": not a dener file (no 'format' in __metadata__)");
  const std::string& got = f.metadata_value("format");
  for (const char* a : accepted)
    if (got == a) return;
  std::string list;
  for (const char* a : accepted) list += (list.empty() ? "" : " or ") + std::string(a);
  fail(Errc::format, f.source() + ": format is '" + got + "', expected " + list +
                         " (a file from another dener version?)");
}

json parse_units(const SafetensorsFile& f) {
  try {
    json j = json::parse(f.metadata_value("units"));
    if (!j.is_array()) throw std::runtime_error("not an array");
    return j;
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    fail(Errc::format, f.source() + ": __metadata__ 'units' is not a valid unit list: " + e.what());
  }
}

// Checks that the file's units are the ones `m` has (same agents, observation and layer sizes).
void check_units(const SafetensorsFile& f, const Maddpg& m) {
  const json j = parse_units(f);
  if (j.size() != m.units().size())
    fail(Errc::format, f.source() + ": has " + std::to_string(j.size()) + " actor units, the config makes " +
                           std::to_string(m.units().size()));
  for (size_t u = 0; u < j.size(); ++u) {
    const Unit& unit = m.units()[u];
    try {
      if (j[u].at("agents").get<std::vector<int32_t>>() != unit.agents || j[u].at("obs_dim").get<int32_t>() != unit.obs_dim ||
          j[u].at("sizes").get<std::vector<int32_t>>() != layer_sizes(unit.actor))
        fail(Errc::format, f.source() + ": actor unit " + std::to_string(u) +
                               " does not match the shapes its own config makes (wrong-shape file)");
    } catch (const json::exception& e) {
      fail(Errc::format, f.source() + ": unit " + std::to_string(u) + " is malformed: " + e.what());
    }
  }
}

}  // namespace

void save_checkpoint(const Trainer& t, const std::string& path, bool include_replay) {
  const Maddpg& m = t.learner();
  TensorWriter w;
  for (size_t u = 0; u < m.units().size(); ++u) {
    const Unit& unit = m.units()[u];
    const std::string n = unit_name(u);
    w.add_mlp("actor." + n, unit.actor);
    w.add_mlp("actor_target." + n, unit.actor_target);
    w.add_mlp("adam.actor." + n + ".m", unit.actor_opt[0].m);
    w.add_mlp("adam.actor." + n + ".v", unit.actor_opt[0].v);
    w.add<int64_t>("adam.actor." + n + ".t", {}, {unit.actor_opt[0].t});
    for (size_t c = 0; c < unit.critic.size(); ++c) {
      const std::string nc = n + "." + std::to_string(c);
      w.add_mlp("critic." + nc, unit.critic[c]);
      w.add_mlp("critic_target." + nc, unit.critic_target[c]);
      w.add_mlp("adam.critic." + nc + ".m", unit.critic_opt[c].m);
      w.add_mlp("adam.critic." + nc + ".v", unit.critic_opt[c].v);
      w.add<int64_t>("adam.critic." + nc + ".t", {}, {unit.critic_opt[c].t});
    }
  }
  const Trainer::Counters c = t.counters();
  w.add<int64_t>("trainer.counters", {4}, {c.episodes, c.env_steps, c.since_update, c.update_rounds});
  w.add<uint64_t>("trainer.rng", {2}, {c.rng, c.act_rng});
  w.add<double>("trainer.losses", {2}, {c.critic_loss, c.actor_loss});

  const VecEnv& env = t.env();
  const int64_t nw = env.n_worlds(), na = env.n_agents(), no = t.world_config().n_obstacles;
  std::vector<double> pos, vel, obstacles;
  std::vector<int64_t> counters;
  std::vector<uint64_t> rng;
  for (int32_t b = 0; b < env.n_worlds(); ++b) {
    const World& wd = env.world(b);
    for (const Vec2& p : wd.positions()) pos.insert(pos.end(), {p.x, p.y});
    for (const Vec2& v : wd.velocities()) vel.insert(vel.end(), {v.x, v.y});
    for (const Vec2& o : wd.obstacles()) obstacles.insert(obstacles.end(), {o.x, o.y});
    counters.insert(counters.end(), {wd.steps(), wd.episode()});
    rng.push_back(wd.rng_state());
  }
  w.add<double>("worlds.pos", {nw, na, 2}, std::move(pos));
  w.add<double>("worlds.vel", {nw, na, 2}, std::move(vel));
  w.add<double>("worlds.obstacles", {nw, no, 2}, std::move(obstacles));
  w.add<int64_t>("worlds.counters", {nw, 2}, std::move(counters));
  w.add<uint64_t>("worlds.rng", {nw}, std::move(rng));

  const ReplayBuffer& r = t.replay();
  if (include_replay) {
    const ReplayShape& s = r.shape();
    const int64_t n = r.size();
    w.add<int64_t>("replay.cursor", {2}, {r.size(), r.next()});
    w.add_view<float>("replay.obs", {n, s.obs_len}, std::span<const float>(r.raw_obs(), static_cast<size_t>(n * s.obs_len)));
    w.add_view<float>("replay.next_obs", {n, s.obs_len}, std::span<const float>(r.raw_next_obs(), static_cast<size_t>(n * s.obs_len)));
    w.add_view<float>("replay.act", {n, s.act_len}, std::span<const float>(r.raw_act(), static_cast<size_t>(n * s.act_len)));
    w.add_view<float>("replay.rew", {n, s.rew_len}, std::span<const float>(r.raw_rew(), static_cast<size_t>(n * s.rew_len)));
    if (s.state_len > 0) {
      w.add_view<float>("replay.state", {n, s.state_len}, std::span<const float>(r.raw_state(), static_cast<size_t>(n * s.state_len)));
      w.add_view<float>("replay.next_state", {n, s.state_len}, std::span<const float>(r.raw_next_state(), static_cast<size_t>(n * s.state_len)));
    }
    w.add_view<float>("replay.done", {n}, std::span<const float>(r.raw_done(), static_cast<size_t>(n)));
  }

  save_safetensors(path, w.views(), {{"format", kCheckpointFormat},
                {"dener_version", kVersion},
                {"world_config", to_json(t.world_config())},
                {"trainer_config", to_json(t.config())},
                {"units", units_json(m)},
                {"replay", include_replay ? "included" : "omitted"}});
}

std::unique_ptr<Trainer> load_checkpoint(const std::string& path) {
  const SafetensorsFile f = load_safetensors(path);
  require_format(f, {kCheckpointFormat});
  const WorldConfig wc = world_config_from_json(f.metadata_value("world_config"), path);
  const TrainerConfig tc = trainer_config_from_json(f.metadata_value("trainer_config"), path);
  auto t = std::make_unique<Trainer>(wc, tc);
  Maddpg& m = t->learner();
  check_units(f, m);
  const TensorReader reader(f);
  for (size_t u = 0; u < m.units().size(); ++u) {
    Unit& unit = m.units()[u];
    const std::string n = unit_name(u);
    reader.read_mlp("actor." + n, unit.actor);
    reader.read_mlp("actor_target." + n, unit.actor_target);
    reader.read_mlp("adam.actor." + n + ".m", unit.actor_opt[0].m);
    reader.read_mlp("adam.actor." + n + ".v", unit.actor_opt[0].v);
    unit.actor_opt[0].t = f.i64("adam.actor." + n + ".t", {})[0];
    for (size_t c = 0; c < unit.critic.size(); ++c) {
      const std::string nc = n + "." + std::to_string(c);
      reader.read_mlp("critic." + nc, unit.critic[c]);
      reader.read_mlp("critic_target." + nc, unit.critic_target[c]);
      reader.read_mlp("adam.critic." + nc + ".m", unit.critic_opt[c].m);
      reader.read_mlp("adam.critic." + nc + ".v", unit.critic_opt[c].v);
      unit.critic_opt[c].t = f.i64("adam.critic." + nc + ".t", {})[0];
    }
  }

  VecEnv& env = t->env();
  const int64_t nw = env.n_worlds(), na = env.n_agents(), no = wc.n_obstacles;
  const auto pos = f.f64("worlds.pos", {nw, na, 2});
  const auto vel = f.f64("worlds.vel", {nw, na, 2});
  const auto obstacles = f.f64("worlds.obstacles", {nw, no, 2});
  const auto counters = f.i64("worlds.counters", {nw, 2});
  const auto rng = f.u64("worlds.rng", {nw});
  for (int32_t b = 0; b < env.n_worlds(); ++b) {
    World& wd = env.world(b);
    const auto* p = reinterpret_cast<const Vec2*>(pos.data() + static_cast<size_t>(b) * na * 2);
    const auto* v = reinterpret_cast<const Vec2*>(vel.data() + static_cast<size_t>(b) * na * 2);
    const auto* o = reinterpret_cast<const Vec2*>(obstacles.data() + static_cast<size_t>(b) * no * 2);
    try {
      wd.set_state(p, v, no > 0 ? o : nullptr);
    } catch (const Error& e) {
      fail(Errc::format, path + ": world " + std::to_string(b) + " state is invalid: " + e.what());
    }
    wd.restore_counters(counters[static_cast<size_t>(2 * b)], counters[static_cast<size_t>(2 * b + 1)],
                        rng[static_cast<size_t>(b)]);
  }

  if (f.has("replay.cursor")) {
    ReplayBuffer& r = t->replay();
    const ReplayShape& s = r.shape();
    const auto cursor = f.i64("replay.cursor", {2});
    const int64_t n = cursor[0];
    if (n < 0 || n > r.capacity())
      fail(Errc::format, path + ": replay holds " + std::to_string(n) + " rows, capacity is " +
                             std::to_string(r.capacity()));
    auto rows = [&](const char* name, float* dst, int32_t len) {
      if (len == 0) return;
      f.read_into<float>(name, {n, len}, std::span<float>(dst, static_cast<size_t>(n * len)));
    };
    rows("replay.obs", r.raw_obs(), s.obs_len);
    rows("replay.next_obs", r.raw_next_obs(), s.obs_len);
    rows("replay.act", r.raw_act(), s.act_len);
    rows("replay.rew", r.raw_rew(), s.rew_len);
    rows("replay.state", r.raw_state(), s.state_len);
    rows("replay.next_state", r.raw_next_state(), s.state_len);
    f.read_into<float>("replay.done", {n}, std::span<float>(r.raw_done(), static_cast<size_t>(n)));
    r.restore_cursor(n, cursor[1]);
  }

  const auto tc4 = f.i64("trainer.counters", {4});
  const auto trng = f.u64("trainer.rng", {2});
  const auto losses = f.f64("trainer.losses", {2});
  Trainer::Counters c;
  c.episodes = tc4[0];
  c.env_steps = tc4[1];
  c.since_update = tc4[2];
  c.update_rounds = tc4[3];
  c.rng = trng[0];
  c.act_rng = trng[1];
  c.critic_loss = losses[0];
  c.actor_loss = losses[1];
  t->restore(c);
  return t;
}

void export_policy(const Trainer& t, const std::string& path) {
  TensorWriter w;
  write_actors(w, t.learner());
  save_safetensors(path, w.views(), {{"format", kPolicyFormat},
                {"dener_version", kVersion},
                {"world_config", to_json(t.world_config())},
                {"units", units_json(t.learner())}});
}

// ---------------------------------------------------------------------------------------------

Policy Policy::load(const std::string& path) {
  const SafetensorsFile f = load_safetensors(path);
  require_format(f, {kPolicyFormat, kCheckpointFormat});
  Policy p;
  p.world_cfg_ = world_config_from_json(f.metadata_value("world_config"), path);
  const World probe(p.world_cfg_);
  const json units = parse_units(f);
  const TensorReader reader(f);
  p.unit_of_agent_.assign(static_cast<size_t>(probe.n_agents()), -1);
  for (size_t u = 0; u < units.size(); ++u) {
    Unit unit;
    std::vector<int32_t> sizes;
    try {
      unit.agents = units[u].at("agents").get<std::vector<int32_t>>();
      unit.obs_dim = units[u].at("obs_dim").get<int32_t>();
      sizes = units[u].at("sizes").get<std::vector<int32_t>>();
    } catch (const json::exception& e) {
      fail(Errc::format, path + ": unit " + std::to_string(u) + " is malformed: " + e.what());
    }
    if (sizes.size() < 2 || sizes.front() != unit.obs_dim || sizes.back() != 2)
      fail(Errc::format, path + ": unit " + std::to_string(u) + " has layer sizes that do not map obs_dim to 2");
    for (int32_t s : sizes)
      if (s < 1 || s > 65536) fail(Errc::format, path + ": unit " + std::to_string(u) + " has a layer of size " + std::to_string(s));
    for (int32_t a : unit.agents) {
      if (a < 0 || a >= probe.n_agents() || p.unit_of_agent_[static_cast<size_t>(a)] != -1)
        fail(Errc::format, path + ": unit " + std::to_string(u) + " names agent " + std::to_string(a) +
                               " which is out of range or already taken");
      if (probe.obs_dim(a) != unit.obs_dim)
        fail(Errc::format, path + ": unit " + std::to_string(u) + " expects observations of size " +
                               std::to_string(unit.obs_dim) + ", the world config gives agent " + std::to_string(a) +
                               " size " + std::to_string(probe.obs_dim(a)));
      p.unit_of_agent_[static_cast<size_t>(a)] = static_cast<int32_t>(u);
    }
    for (size_t l = 0; l + 1 < sizes.size(); ++l) {
      unit.actor.w.emplace_back(Mat::Zero(sizes[l + 1], sizes[l]));
      unit.actor.b.emplace_back(Vec::Zero(sizes[l + 1]));
    }
    reader.read_mlp("actor." + unit_name(u), unit.actor);
    for (size_t l = 1; l < sizes.size(); ++l) unit.act.emplace_back(Vec::Zero(sizes[l]));
    unit.act.insert(unit.act.begin(), Vec::Zero(sizes[0]));
    p.units_.push_back(std::move(unit));
  }
  for (size_t a = 0; a < p.unit_of_agent_.size(); ++a)
    if (p.unit_of_agent_[a] < 0) fail(Errc::format, path + ": no actor for agent " + std::to_string(a));
  return p;
}

void Policy::act(int32_t agent, const double* obs, double* action) {
  Unit& u = units_[static_cast<size_t>(unit_of_agent_[static_cast<size_t>(agent)])];
  for (int32_t d = 0; d < u.obs_dim; ++d) u.act[0][d] = static_cast<float>(obs[d]);
  const int32_t n = u.actor.n_layers();
  for (int32_t l = 0; l < n; ++l) {
    Vec& out = u.act[static_cast<size_t>(l + 1)];
    out.noalias() = u.actor.w[static_cast<size_t>(l)] * u.act[static_cast<size_t>(l)];
    out += u.actor.b[static_cast<size_t>(l)];
    if (l + 1 < n) out = out.cwiseMax(0.0f);
  }
  const Vec& y = u.act.back();
  action[0] = std::tanh(static_cast<double>(y[0]));
  action[1] = std::tanh(static_cast<double>(y[1]));
}

}  // namespace dener::core::learn
