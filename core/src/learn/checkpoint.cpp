#include "dener/core/learn/checkpoint.hpp"

#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>

#include "dener/core/error.hpp"
#include "dener/core/learn/config_json.hpp"
#include "dener/core/learn/policy.hpp"
#include "dener/core/learn/safetensors.hpp"
#include "dener/core/learn/tensor_io.hpp"
#include "../kill_point.hpp"
#include "dener/core/version.hpp"

namespace dener::core::learn {
namespace {

using nlohmann::json;

std::string units_json(const std::vector<ActorUnit>& units) {
  json out = json::array();
  for (const ActorUnit& u : units) out.push_back({{"agents", u.agents}, {"obs_dim", u.obs_dim}, {"sizes", u.sizes}});
  return out.dump();
}

std::string unit_name(size_t u) { return std::to_string(u); }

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

// The dener version that wrote a file, for messages about keys it has and this one does not.
std::string written_by(const SafetensorsFile& f) {
  return f.metadata().count("dener_version") ? f.metadata_value("dener_version") : "";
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

// Checks that the file's units are the learner's (same agents, observation and layer sizes).
void check_units(const SafetensorsFile& f, const std::vector<ActorUnit>& units) {
  const json j = parse_units(f);
  if (j.size() != units.size())
    fail(Errc::format, f.source() + ": has " + std::to_string(j.size()) + " actor units, the config makes " +
                           std::to_string(units.size()));
  for (size_t u = 0; u < j.size(); ++u) {
    const ActorUnit& unit = units[u];
    try {
      if (j[u].at("agents").get<std::vector<int32_t>>() != unit.agents || j[u].at("obs_dim").get<int32_t>() != unit.obs_dim ||
          j[u].at("sizes").get<std::vector<int32_t>>() != unit.sizes)
        fail(Errc::format, f.source() + ": actor unit " + std::to_string(u) +
                               " does not match the shapes its own config makes (wrong-shape file)");
    } catch (const json::exception& e) {
      fail(Errc::format, f.source() + ": unit " + std::to_string(u) + " is malformed: " + e.what());
    }
  }
}

// A checkpoint's embedded configs size the Trainer it makes (worlds, networks, buffers): the file
// must hold the tensors of those sizes before any of that is allocated, so that a small file
// cannot ask for gigabytes (fuzzing: 3.9 GB for a 13 KB file). worlds.pos bounds worlds x agents
// by the file's size before the probe world is made; the learner's tensors bound its networks.
void check_declared_shapes(const SafetensorsFile& f, const WorldConfig& wc, const TrainerConfig& tc,
                           const LearnerFactory& make) {
  const int64_t nw = tc.n_worlds, na = wc.n_agents(), no = wc.n_obstacles;
  const std::vector<TensorSpec> own = {
      {"worlds.pos", Dtype::F64, {nw, na, 2}},      {"worlds.vel", Dtype::F64, {nw, na, 2}},
      {"worlds.obstacles", Dtype::F64, {nw, no, 2}}, {"worlds.counters", Dtype::I64, {nw, 2}},
      {"worlds.rng", Dtype::U64, {nw}},              {"trainer.counters", Dtype::I64, {4}},
      {"trainer.rng", Dtype::U64, {2}},              {"trainer.losses", Dtype::F64, {2}}};
  try {
    for (const TensorSpec& s : own) f.check(s.name, s.dtype, s.shape);
    // learner_tensors knows the library's own learners; a caller's factory (a test of the seam)
    // makes a learner whose load checks its tensors itself.
    using Make = std::unique_ptr<Learner> (*)(const AgentLayout&, const TrainerConfig&);
    const Make* fn = make.target<Make>();
    if (fn && *fn == &make_learner)
      for (const TensorSpec& s : learner_tensors(Trainer::layout_for(wc, tc), tc)) f.check(s.name, s.dtype, s.shape);
  } catch (const Error& e) {
    if (e.code() != Errc::format) throw;
    fail(Errc::format, std::string(e.what()) + " (a wrong-shape file: its own configs make that shape)");
  }
}

// A policy's 'units' metadata declares its layer sizes: the tensors must be in the file with
// those shapes before the networks are allocated (fuzzing: a 1,664-byte policy reached 2.1 GB).
void check_actor_tensors(const SafetensorsFile& f, const std::string& prefix, const std::vector<int32_t>& sizes) {
  for (size_t l = 0; l + 1 < sizes.size(); ++l) {
    const std::string k = std::to_string(l);
    f.check(prefix + ".w" + k, Dtype::F32, {sizes[l + 1], sizes[l]});
    f.check(prefix + ".b" + k, Dtype::F32, {sizes[l + 1]});
  }
}

// The trainer's own tensors: counters (its own and the learner's progress) and RNG states.
void write_counters(TensorWriter& w, const Trainer::Counters& c) {
  w.add<int64_t>("trainer.counters", {4}, {c.episodes, c.env_steps, c.since_update, c.update_rounds});
  w.add<uint64_t>("trainer.rng", {2}, {c.rng, c.act_rng});
  w.add<double>("trainer.losses", {2}, {c.critic_loss, c.actor_loss});
}

Trainer::Counters read_counters(const TensorReader& r) {
  const auto tc4 = r.read<int64_t>("trainer.counters", {4});
  const auto trng = r.read<uint64_t>("trainer.rng", {2});
  const auto losses = r.read<double>("trainer.losses", {2});
  Trainer::Counters c;
  c.episodes = tc4[0];
  c.env_steps = tc4[1];
  c.since_update = tc4[2];
  c.update_rounds = tc4[3];
  c.rng = trng[0];
  c.act_rng = trng[1];
  c.critic_loss = losses[0];
  c.actor_loss = losses[1];
  return c;
}

// Restored counters drive loops and arithmetic: `while (since_update >= update_every)` updates,
// a world runs until its steps reach episode_length, train's target is episodes + n. A file's
// values are therefore checked against what training can produce, before any of them is used.
[[noreturn]] void bad_counter(const std::string& source, const char* tensor, const std::string& what, int64_t value,
                              const std::string& rule) {
  fail(Errc::format, source + ": tensor '" + tensor + "' " + what + " = " + std::to_string(value) + " " + rule);
}

void check_counters(const std::string& source, const Trainer::Counters& c, const TrainerConfig& tc) {
  const char* t = "trainer.counters";
  if (c.episodes < 0) bad_counter(source, t, "episodes", c.episodes, "is negative");
  if (c.episodes % tc.n_worlds != 0)
    bad_counter(source, t, "episodes", c.episodes,
                "is not a multiple of n_worlds = " + std::to_string(tc.n_worlds) + " (all worlds finish together)");
  if (c.env_steps < 0) bad_counter(source, t, "env_steps", c.env_steps, "is negative");
  // The learner's restore_progress checks since_update against its own schedule; whatever that
  // is, only stored transitions count towards it, and every round follows at least one.
  if (c.since_update < 0 || c.since_update > c.env_steps)
    bad_counter(source, t, "since_update", c.since_update, "is outside [0, env_steps = " + std::to_string(c.env_steps) + "]");
  if (c.update_rounds < 0 || c.update_rounds > c.env_steps)
    bad_counter(source, t, "update_rounds", c.update_rounds,
                "is outside [0, env_steps = " + std::to_string(c.env_steps) + "]");
}

// The worlds step together: all at the same step of their episodes, whose count sums to the
// trainer's, and every vector step adds n_worlds env steps.
void check_world_counters(const std::string& source, const std::vector<int64_t>& counters, const Trainer::Counters& c,
                          const WorldConfig& wc, int32_t n_worlds) {
  const char* t = "worlds.counters";
  const int64_t steps = counters[0];
  int64_t episode_sum = 0;
  for (int32_t b = 0; b < n_worlds; ++b) {
    const std::string world = "world " + std::to_string(b);
    const int64_t s = counters[static_cast<size_t>(2 * b)], e = counters[static_cast<size_t>(2 * b + 1)];
    if (s < 0 || s >= wc.episode_length)
      bad_counter(source, t, world + " steps", s, "is outside [0, episode_length = " + std::to_string(wc.episode_length) + ")");
    if (s != steps) bad_counter(source, t, world + " steps", s, "differs from world 0's " + std::to_string(steps));
    if (e < 0 || e > c.episodes - episode_sum)
      bad_counter(source, t, world + " episode", e,
                  "does not fit the trainer's episodes = " + std::to_string(c.episodes));
    episode_sum += e;
  }
  if (episode_sum != c.episodes)
    bad_counter(source, t, "the worlds' episodes sum", episode_sum,
                "differs from 'trainer.counters' episodes = " + std::to_string(c.episodes));
  int64_t done_steps = 0, total = 0;
  if (__builtin_mul_overflow(c.episodes, int64_t{wc.episode_length}, &done_steps) ||
      __builtin_add_overflow(done_steps, steps * n_worlds, &total) || c.env_steps != total)
    bad_counter(source, "trainer.counters", "env_steps", c.env_steps,
                "differs from episodes x episode_length + n_worlds x steps = " + std::to_string(c.episodes) + " x " +
                    std::to_string(wc.episode_length) + " + " + std::to_string(n_worlds) + " x " + std::to_string(steps));
}

void write_worlds(TensorWriter& w, const VecEnv& env, int64_t n_obstacles) {
  const int64_t nw = env.n_worlds(), na = env.n_agents();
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
  w.add<double>("worlds.obstacles", {nw, n_obstacles, 2}, std::move(obstacles));
  w.add<int64_t>("worlds.counters", {nw, 2}, std::move(counters));
  w.add<uint64_t>("worlds.rng", {nw}, std::move(rng));
}

void read_worlds(const TensorReader& r, VecEnv& env, const WorldConfig& wc, const Trainer::Counters& c) {
  const int64_t nw = env.n_worlds(), na = env.n_agents(), no = wc.n_obstacles;
  const auto pos = r.read<double>("worlds.pos", {nw, na, 2});
  const auto vel = r.read<double>("worlds.vel", {nw, na, 2});
  const auto obstacles = r.read<double>("worlds.obstacles", {nw, no, 2});
  const auto counters = r.read<int64_t>("worlds.counters", {nw, 2});
  const auto rng = r.read<uint64_t>("worlds.rng", {nw});
  check_world_counters(r.source(), counters, c, wc, env.n_worlds());
  for (int32_t b = 0; b < env.n_worlds(); ++b) {
    World& wd = env.world(b);
    const auto* p = reinterpret_cast<const Vec2*>(pos.data() + static_cast<size_t>(b) * na * 2);
    const auto* v = reinterpret_cast<const Vec2*>(vel.data() + static_cast<size_t>(b) * na * 2);
    const auto* o = reinterpret_cast<const Vec2*>(obstacles.data() + static_cast<size_t>(b) * no * 2);
    try {
      wd.set_state(p, v, no > 0 ? o : nullptr);
    } catch (const Error& e) {
      fail(Errc::format, r.source() + ": world " + std::to_string(b) + " state is invalid: " + e.what());
    }
    wd.restore_counters(counters[static_cast<size_t>(2 * b)], counters[static_cast<size_t>(2 * b + 1)],
                        rng[static_cast<size_t>(b)]);
  }
}

}  // namespace

namespace {

// Checkpoints hold whole episodes of a trainer that can train on; nothing is written else.
void require_saveable(const Trainer& t) {
  if (t.diverged())
    fail(Errc::state, "training diverged (an actor gave a non-finite action): the trainer's parameters are no longer "
                      "finite and a checkpoint of them would not load; nothing was written");
  if (t.mid_episode())
    fail(Errc::state, "the trainer is paused mid-episode (its stop callback stopped it there) and a checkpoint holds "
                      "whole episodes only: train on to the episode's end, or keep the previous checkpoint");
}

void write_checkpoint(const Trainer& t, const std::string& path, const TensorWriter& w, const char* replay,
                      const std::string* log_json) {
  std::map<std::string, std::string> meta = {{"format", kCheckpointFormat},
                                             {"dener_version", kVersion},
                                             {"world_config", to_json(t.world_config())},
                                             {"trainer_config", to_json(t.config())},
                                             {"units", units_json(t.learner().actor_units())},
                                             {"replay", replay}};
  if (log_json) meta["replay_log"] = *log_json;
  save_safetensors(path, w.views(), meta);
}

}  // namespace

StorageLog checkpoint_log(const std::string& path, const TrainerConfig& cfg) {
  // About 8 live segments for a full ring: a checkpoint appends to the newest, and a segment
  // goes once the ring has moved past all of its rows.
  return StorageLog(path, std::max<int64_t>(cfg.replay_capacity / 8, 1));
}

void save_checkpoint(const Trainer& t, const std::string& path, bool include_replay) {
  require_saveable(t);
  TensorWriter w;
  t.learner().save(w, include_replay);
  write_counters(w, t.counters());
  write_worlds(w, t.env(), t.world_config().n_obstacles);
  write_checkpoint(t, path, w, include_replay ? "included" : "omitted", nullptr);
}

void save_checkpoint(const Trainer& t, const std::string& path, StorageLog& log) {
  const Learner& learner = t.learner();
  if (!learner.storage_as_records()) return save_checkpoint(t, path, true);
  require_saveable(t);
  const std::string listed = log.append(learner);
  TensorWriter w;
  learner.save(w, false);
  learner.save_storage_tail(w);
  write_counters(w, t.counters());
  write_worlds(w, t.env(), t.world_config().n_obstacles);
  write_checkpoint(t, path, w, "log", &listed);
  kill_point("checkpoint-committed");
  log.commit();
}

std::unique_ptr<Trainer> load_checkpoint(const std::string& path, const LearnerFactory& make, StorageLog* log_out) {
  const SafetensorsFile f = load_safetensors(path);
  require_format(f, {kCheckpointFormat});
  const std::string by = written_by(f);
  const WorldConfig wc = world_config_from_json(f.metadata_value("world_config"), path, by);
  const TrainerConfig tc = trainer_config_from_json(f.metadata_value("trainer_config"), path, by);
  check_declared_shapes(f, wc, tc, make);
  auto t = std::make_unique<Trainer>(wc, tc, make);
  check_units(f, t->learner().actor_units());
  const TensorReader reader(f);
  const Trainer::Counters counters = read_counters(reader);
  check_counters(path, counters, tc);
  StorageLog log = checkpoint_log(path, tc);
  const bool logged = f.metadata().count("replay") && f.metadata_value("replay") == "log";
  if (logged) {
    if (!f.metadata().count("replay_log"))
      fail(Errc::format, path + ": its replay is in a log ('replay' = 'log') but __metadata__ has no 'replay_log'");
    log.set_committed(f.metadata_value("replay_log"), path);
    log.read_into(t->learner());
  }
  t->learner().load(reader);
  read_worlds(reader, t->env(), wc, counters);
  try {
    t->restore(counters);
  } catch (const Error& e) {
    if (e.code() != Errc::format) throw;
    fail(Errc::format, path + ": " + e.what());
  }
  if (log_out) *log_out = std::move(log);
  return t;
}

void export_policy(const Trainer& t, const std::string& path) {
  TensorWriter w;
  t.learner().save_actors(w);
  save_safetensors(path, w.views(),
                   {{"format", kPolicyFormat},
                    {"dener_version", kVersion},
                    {"world_config", to_json(t.world_config())},
                    {"units", units_json(t.learner().actor_units())}});
}

// ---------------------------------------------------------------------------------------------

Policy Policy::load(const std::string& path) {
  const SafetensorsFile f = load_safetensors(path);
  require_format(f, {kPolicyFormat, kCheckpointFormat});
  Policy p;
  p.world_cfg_ = world_config_from_json(f.metadata_value("world_config"), path, written_by(f));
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
    if (unit.agents.empty()) fail(Errc::format, path + ": unit " + std::to_string(u) + " names no agent");
    check_actor_tensors(f, "actor." + unit_name(u), sizes);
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
