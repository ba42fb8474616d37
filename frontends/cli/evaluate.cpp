// `dener eval` and the evaluation of `dener train`: deterministic actors, fixed seeds, every
// agent on its own observation; the paper's Table II (min / ave / max distance to the target).
#include "evaluate.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "config_file.hpp"
#include "errors.hpp"
#include "policy_file.hpp"
#include "render_episode.hpp"
#include "text_file.hpp"

namespace dener_cli {
namespace fs = std::filesystem;

namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

}  // namespace

dener_run_config run_eval_settings(const std::string& path) {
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
  return cfg.run;
}

EvalReport evaluate_policy(const std::string& policy_path, int64_t episodes, uint64_t seed,
                           const std::function<bool()>& interrupted) {
  if (episodes < 1) throw UsageError("evaluation needs at least 1 episode, not " + std::to_string(episodes));
  const auto start = std::chrono::steady_clock::now();
  dener::Policy policy = load_policy(policy_path);

  EvalReport r;
  r.policy_path = policy_path;
  r.world = policy.world_config();
  const auto cfg = dener::EvalConfig{}.set(&dener_eval_config::episodes, episodes).set(&dener_eval_config::seed, seed);
  dener::EvalCallback poll;  // empty: not polled
  if (interrupted)
    poll = [&](int64_t, int64_t) { return interrupted() ? dener::EvalControl::stop : dener::EvalControl::proceed; };
  try {
    // The policy's own world: its observation layout is the one the actors were trained on.
    r.result = policy.evaluate(cfg, poll);
  } catch (const dener::Error& e) {
    if (e.status() == DENER_ERR_STATE && interrupted && interrupted()) throw RuntimeError("evaluation interrupted");
    throw;
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

void print_eval_table(std::ostream& out, const EvalReport& r) {
  const dener_world_config& w = r.world.c();
  const dener_eval_report& s = r.result.summary;
  std::string proto = world_enum_name("protocol", w.protocol);
  if (w.protocol == DENER_PROTOCOL_KNN) proto += " (k = " + std::to_string(w.knn_k) + ")";
  if (w.protocol == DENER_PROTOCOL_CR) proto += " (d_cr = " + fmt("%g", w.d_cr) + " m)";
  const std::string side = fmt("%g", 2 * w.arena_half_size);
  char line[160];
  out << "dener eval: " << r.policy_path << "\n"
      << "  " << w.n_pursuers << " pursuers, " << w.n_evaders << (w.n_evaders == 1 ? " evader, " : " evaders, ")
      << w.n_obstacles << " obstacles; arena " << side << " m x " << side << " m; " << s.steps_per_episode
      << " steps per episode; protocol " << proto << "; obs " << world_enum_name("obs_mode", w.obs_mode) << "\n"
      << "  " << s.episodes << (s.episodes == 1 ? " episode" : " episodes") << ", seeds " << s.seed << " .. "
      << s.seed + static_cast<uint64_t>(s.episodes - 1)
      << "; deterministic actors, each agent on its own observation\n\n";
  std::snprintf(line, sizeof line, "  %-28s %10s %10s\n", "distance to target (m)", "mean", "std");
  out << line;
  auto row = [&](const char* name, double mean, double std, const char* f) {
    std::snprintf(line, sizeof line, "  %-28s %10s %10s\n", name, fmt(f, mean).c_str(), fmt(f, std).c_str());
    out << line;
  };
  row("Min", s.dist_min_mean, s.dist_min_std, "%.4f");
  row("Ave", s.dist_mean_mean, s.dist_mean_std, "%.4f");
  row("Max", s.dist_max_mean, s.dist_max_std, "%.4f");
  out << "\n";
  std::snprintf(line, sizeof line, "  %-28s %9.1f%%\n", "capture rate (episodes)", 100.0 * s.capture_rate);
  out << line;
  row("captures per episode", s.captures_mean, s.captures_std, "%.3f");
  row("network mean degree", s.mean_degree_mean, s.mean_degree_std, "%.3f");
  row("reach share", s.reach_share_mean, s.reach_share_std, "%.3f");
  out << std::flush;
}

std::string eval_json_text(const EvalReport& r) {
  dener::EvalReport report = r.result;
  report.summary.seconds = r.seconds;  // loading the policy included, as `dener train`'s eval.json has it
  return dener::eval_report_json(r.policy_path, r.world, report);
}

int run_eval(const EvalOptions& opt) {
  const std::string policy_path = resolve_policy_path(opt.path);
  // Defaults: the run's [eval] table when given a run directory, else the CLI's.
  const dener_run_config settings = run_eval_settings(opt.path);
  // A run trained with eval.episodes = 0 (no evaluation after training) still evaluates here.
  const int64_t episodes = opt.episodes.value_or(settings.eval_episodes > 0 ? settings.eval_episodes : 100);
  const uint64_t seed = opt.seed.value_or(settings.eval_seed);
  if (episodes < 1) throw UsageError("--episodes must be >= 1");

  const EvalReport r = evaluate_policy(policy_path, episodes, seed);
  std::ostream& out = opt.json_path == "-" ? std::cerr : std::cout;
  print_eval_table(out, r);

  std::string json_path = opt.json_path;
  if (json_path.empty()) json_path = (fs::path(policy_path).parent_path() / "eval.json").string();
  write_text_file(json_path, eval_json_text(r));
  if (json_path != "-") out << "\nwrote " << json_path << "\n" << std::flush;
  // The pictures of evaluation episode 0 go next to the policy (the run folder).
  leave_episode_images(policy_path, seed, fs::path(policy_path).parent_path().string(),
                       opt.json_path == "-" ? stderr : stdout);
  return 0;
}

}  // namespace dener_cli
