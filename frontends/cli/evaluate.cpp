// `dener eval` and the evaluation of `dener train`: deterministic actors, fixed seeds, every
// agent on its own observation; the paper's Table II (min / ave / max distance to the target).
#include "evaluate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numeric>

#include "capi.hpp"
#include "commands.hpp"
#include "config_file.hpp"
#include "render_episode.hpp"

namespace dener_cli {
namespace fs = std::filesystem;

namespace {

double mean_of(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

// The standard deviation over episodes (population form; 0 for fewer than 2 episodes).
double std_of(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  const double m = mean_of(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size()));
}

double capture_rate(const EvalReport& r) {
  if (r.captures.empty()) return 0.0;
  const auto hit = std::count_if(r.captures.begin(), r.captures.end(), [](double c) { return c > 0.0; });
  return static_cast<double>(hit) / static_cast<double>(r.captures.size());
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

}  // namespace

std::string resolve_policy_path(const std::string& path) {
  std::error_code ec;
  if (!fs::is_directory(path, ec)) return path;
  const fs::path dir(path);
  if (fs::exists(dir / "policy.safetensors", ec)) return (dir / "policy.safetensors").string();
  if (fs::exists(dir / "checkpoint.safetensors", ec)) return (dir / "checkpoint.safetensors").string();
  throw RuntimeError("'" + path + "' is a directory without policy.safetensors or checkpoint.safetensors");
}

void play_episode(dener_policy* policy, dener_world* world, uint64_t seed,
                  const std::function<void(int32_t)>& after_step) {
  const dener_world_info info = world_info(world);
  const int32_t na = info.n_agents, stride = info.obs_stride;
  std::vector<int32_t> dims(static_cast<size_t>(na));
  for (int32_t a = 0; a < na; ++a) check(dener_world_obs_dim(world, a, &dims[static_cast<size_t>(a)]), "dener_world_obs_dim");
  std::vector<double> obs(static_cast<size_t>(na) * static_cast<size_t>(stride)), act(static_cast<size_t>(na) * 2);
  check(dener_world_reset_seeded(world, seed), "dener_world_reset_seeded");
  after_step(0);
  for (int32_t t = 0; t < info.episode_length; ++t) {
    check(dener_world_observe(world, obs.data(), obs.size()), "dener_world_observe");
    for (int32_t a = 0; a < na; ++a) {
      const size_t ua = static_cast<size_t>(a);
      check(dener_policy_act(policy, a, obs.data() + ua * static_cast<size_t>(stride), static_cast<size_t>(dims[ua]),
                             act.data() + 2 * ua, 2),
            "dener_policy_act");
    }
    check(dener_world_step(world, act.data(), act.size()), "dener_world_step");
    after_step(t + 1);
  }
}

EvalSettings run_eval_settings(const std::string& path) {
  Config cfg = default_config();
  std::error_code ec;
  if (fs::is_directory(path, ec) && fs::exists(fs::path(path) / "config.toml", ec)) {
    try {
      load_config_file((fs::path(path) / "config.toml").string(), cfg);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "dener: warning: ignoring the run's config.toml (%s); using the default [eval] settings\n",
                   e.what());
      cfg = default_config();
    }
  }
  return cfg.eval;
}

EvalReport evaluate_policy(const std::string& policy_path, int64_t episodes, uint64_t seed,
                           const std::function<bool()>& interrupted) {
  if (episodes < 1) throw UsageError("evaluation needs at least 1 episode, not " + std::to_string(episodes));
  const auto start = std::chrono::steady_clock::now();
  dener_policy* raw = nullptr;
  check(dener_policy_load(policy_path.c_str(), &raw), ("cannot load the policy '" + policy_path + "'").c_str());
  const PolicyPtr policy(raw);

  EvalReport r;
  r.policy_path = policy_path;
  r.episodes = episodes;
  r.seed = seed;
  r.world.struct_size = sizeof r.world;
  check(dener_policy_world_config(policy.get(), &r.world), "dener_policy_world_config");
  const WorldPtr world = make_world(r.world);
  const dener_world_info info = world_info(world.get());
  r.steps_per_episode = info.episode_length;

  const double inv_t = 1.0 / static_cast<double>(info.episode_length);
  for (int64_t k = 0; k < episodes; ++k) {
    if (interrupted && interrupted()) throw RuntimeError("evaluation interrupted");
    double dmin = 0.0, dmean = 0.0, dmax = 0.0, caps = 0.0, degree = 0.0, reach = 0.0;
    play_episode(policy.get(), world.get(), seed + static_cast<uint64_t>(k), [&](int32_t t) {
      if (t == 0) return;
      dener_step_metrics m{};
      m.struct_size = sizeof m;
      check(dener_world_metrics(world.get(), &m), "dener_world_metrics");
      dener_network_stats ns{};
      ns.struct_size = sizeof ns;
      check(dener_world_network_stats(world.get(), &ns), "dener_world_network_stats");
      dmin += m.dist_min;
      dmean += m.dist_mean;
      dmax += m.dist_max;
      caps += static_cast<double>(m.captures);
      degree += ns.mean_degree;
      reach += ns.reach_share;
    });
    r.dist_min.push_back(dmin * inv_t);
    r.dist_mean.push_back(dmean * inv_t);
    r.dist_max.push_back(dmax * inv_t);
    r.captures.push_back(caps);
    r.mean_degree.push_back(degree * inv_t);
    r.reach_share.push_back(reach * inv_t);
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

void print_eval_table(std::ostream& out, const EvalReport& r) {
  const dener_world_config& w = r.world;
  std::string proto = world_enum_name("protocol", w.protocol);
  if (w.protocol == DENER_PROTOCOL_KNN) proto += " (k = " + std::to_string(w.knn_k) + ")";
  if (w.protocol == DENER_PROTOCOL_CR) proto += " (d_cr = " + fmt("%g", w.d_cr) + " m)";
  const std::string side = fmt("%g", 2 * w.arena_half_size);
  char line[160];
  out << "dener eval: " << r.policy_path << "\n"
      << "  " << w.n_pursuers << " pursuers, " << w.n_evaders << (w.n_evaders == 1 ? " evader, " : " evaders, ")
      << w.n_obstacles << " obstacles; arena " << side << " m x " << side << " m; " << r.steps_per_episode
      << " steps per episode; protocol " << proto << "; obs " << world_enum_name("obs_mode", w.obs_mode) << "\n"
      << "  " << r.episodes << (r.episodes == 1 ? " episode" : " episodes") << ", seeds " << r.seed << " .. "
      << r.seed + static_cast<uint64_t>(r.episodes - 1)
      << "; deterministic actors, each agent on its own observation\n\n";
  std::snprintf(line, sizeof line, "  %-28s %10s %10s\n", "distance to target (m)", "mean", "std");
  out << line;
  auto row = [&](const char* name, const std::vector<double>& v, const char* f) {
    std::snprintf(line, sizeof line, "  %-28s %10s %10s\n", name, fmt(f, mean_of(v)).c_str(), fmt(f, std_of(v)).c_str());
    out << line;
  };
  row("Min", r.dist_min, "%.4f");
  row("Ave", r.dist_mean, "%.4f");
  row("Max", r.dist_max, "%.4f");
  out << "\n";
  std::snprintf(line, sizeof line, "  %-28s %9.1f%%\n", "capture rate (episodes)", 100.0 * capture_rate(r));
  out << line;
  row("captures per episode", r.captures, "%.3f");
  row("network mean degree", r.mean_degree, "%.3f");
  row("reach share", r.reach_share, "%.3f");
  out << std::flush;
}

nlohmann::ordered_json eval_json(const EvalReport& r) {
  nlohmann::ordered_json j;
  j["command"] = "eval";
  j["dener_version"] = dener_version();
  j["abi_version"] = dener_abi_version();
  j["policy"] = r.policy_path;
  j["episodes"] = r.episodes;
  j["seed"] = r.seed;
  j["steps_per_episode"] = r.steps_per_episode;
  j["seconds"] = r.seconds;
  nlohmann::ordered_json world = nlohmann::ordered_json::object();
  for_each_world_field(r.world, [&](std::string_view key, const FieldValue& v) {
    std::visit([&](const auto& x) { world[std::string(key)] = x; }, v);
  });
  j["world"] = std::move(world);
  auto stat = [](const std::vector<double>& v) {
    return nlohmann::ordered_json{{"mean", mean_of(v)}, {"std", std_of(v)}};
  };
  j["distance"] = {{"min", stat(r.dist_min)}, {"ave", stat(r.dist_mean)}, {"max", stat(r.dist_max)}};
  j["capture_rate"] = capture_rate(r);
  j["captures_per_episode"] = stat(r.captures);
  j["mean_degree"] = stat(r.mean_degree);
  j["reach_share"] = stat(r.reach_share);
  j["per_episode"] = {{"dist_min", r.dist_min},       {"dist_mean", r.dist_mean},
                      {"dist_max", r.dist_max},       {"captures", r.captures},
                      {"mean_degree", r.mean_degree}, {"reach_share", r.reach_share}};
  return j;
}

void write_text_file(const std::string& path, const std::string& text) {
  if (path == "-") {
    std::cout << text << std::flush;
    return;
  }
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw RuntimeError("cannot open '" + tmp + "' for writing");
    f << text;
    f.close();
    if (!f) throw RuntimeError("cannot write '" + tmp + "'");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw RuntimeError("cannot rename '" + tmp + "' to '" + path + "': " + ec.message());
}

int run_eval(const EvalOptions& opt) {
  const std::string policy_path = resolve_policy_path(opt.path);
  // Defaults: the run's [eval] table when given a run directory, else the CLI's.
  const EvalSettings settings = run_eval_settings(opt.path);
  // A run trained with eval.episodes = 0 (no evaluation after training) still evaluates here.
  const int64_t episodes = opt.episodes.value_or(settings.episodes > 0 ? settings.episodes : 100);
  const uint64_t seed = opt.seed.value_or(settings.seed);
  if (episodes < 1) throw UsageError("--episodes must be >= 1");

  const EvalReport r = evaluate_policy(policy_path, episodes, seed);
  std::ostream& out = opt.json_path == "-" ? std::cerr : std::cout;
  print_eval_table(out, r);

  std::string json_path = opt.json_path;
  if (json_path.empty()) json_path = (fs::path(policy_path).parent_path() / "eval.json").string();
  write_text_file(json_path, eval_json(r).dump(2) + "\n");
  if (json_path != "-") out << "\nwrote " << json_path << "\n" << std::flush;
  // The pictures of evaluation episode 0 go next to the policy (the run folder).
  leave_episode_images(policy_path, seed, fs::path(policy_path).parent_path().string(),
                       opt.json_path == "-" ? stderr : stdout);
  return 0;
}

}  // namespace dener_cli
