// `dener sim`: episodes of the world under a scripted policy, with the evaluation metrics of
// DESIGN.md (distance of the pursuers to the evader, captures, per-term rewards, network).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include "commands.hpp"
#include "config_file.hpp"
#include "errors.hpp"
#include "splitmix.hpp"

namespace dener_cli {
namespace {

constexpr std::array<const char*, DENER_TERM_COUNT> kTermNames = {"bound", "collision", "capture", "distance",
                                                                  "network"};
static_assert(DENER_TERM_BOUND == 0 && DENER_TERM_COLLISION == 1 && DENER_TERM_CAPTURE == 2 &&
              DENER_TERM_DISTANCE == 3 && DENER_TERM_NETWORK == 4 && DENER_TERM_COUNT == 5);

// Mean reward per agent and step of one role, per term and in total.
struct RoleRewards {
  std::array<double, DENER_TERM_COUNT> terms{};
  double total = 0.0;
};

struct EpisodeStats {
  int64_t steps = 0;
  // Per step: min / mean / max over pursuers of the distance to the nearest evader; averaged
  // over the episode's steps (the paper's Table II measure).
  double dist_min = 0.0, dist_mean = 0.0, dist_max = 0.0;
  int64_t contacts = 0;             // pursuer-evader contacts summed over steps
  int64_t first_contact_step = -1;  // 1-based step of the first contact, -1 if none
  RoleRewards pursuer, evader;
  double mean_degree = 0.0, reach_share = 0.0, mean_r_np = 0.0;  // averaged over steps
};

// Scripted policies over positions (the CLI has no learned actors yet).
class Policy {
 public:
  Policy(std::string kind, const dener_world_info& info, double half_size, uint64_t seed)
      : kind_(std::move(kind)), np_(info.n_pursuers), na_(info.n_agents), half_(half_size), rng_(seed) {}

  // pos: [n_agents][2]; writes u: [n_agents][2].
  void act(const std::vector<double>& pos, std::vector<double>& u) {
    if (kind_ == "random") {
      for (double& x : u) x = rng_.uniform(-1.0, 1.0);
      return;
    }
    // chase: pursuers at full command toward the nearest evader; an evader at full command
    // away from its nearest pursuer, turned inwards near the arena's edge.
    for (int32_t i = 0; i < na_; ++i) {
      const bool evader = i >= np_;
      const int32_t lo = evader ? 0 : np_, hi = evader ? np_ : na_;
      int32_t best = -1;
      double best_d2 = std::numeric_limits<double>::infinity();
      for (int32_t j = lo; j < hi; ++j) {
        const double dx = pos[2 * j] - pos[2 * i], dy = pos[2 * j + 1] - pos[2 * i + 1];
        const double d2 = dx * dx + dy * dy;
        if (d2 < best_d2) {
          best_d2 = d2;
          best = j;
        }
      }
      if (best < 0) {  // no finite distance: stand still
        u[2 * i] = u[2 * i + 1] = 0.0;
        continue;
      }
      double dx = pos[2 * best] - pos[2 * i], dy = pos[2 * best + 1] - pos[2 * i + 1];
      double d = std::sqrt(best_d2);
      if (evader) {
        // Away from the pursuer, but turned back inwards near the edge: the bounding reward
        // punishes leaving the arena, and an evader that runs off to infinity says nothing.
        dx = d > 0.0 ? -dx / d : 0.0;
        dy = d > 0.0 ? -dy / d : 0.0;
        dx -= wall_push(pos[2 * i]);
        dy -= wall_push(pos[2 * i + 1]);
        d = std::hypot(dx, dy);
      }
      u[2 * i] = d > 0.0 ? dx / d : 0.0;
      u[2 * i + 1] = d > 0.0 ? dy / d : 0.0;
    }
  }

 private:
  // Zero inside 0.8 L, then growing to 2 (twice the flee command) at the edge, signed outwards.
  double wall_push(double x) const {
    const double excess = std::abs(x) / half_ - 0.8;
    return excess > 0.0 ? std::copysign(10.0 * excess, x) : 0.0;
  }

  std::string kind_;
  int32_t np_, na_;
  double half_;
  SplitMix64 rng_;
};

EpisodeStats run_episode(dener::World& w, const dener_world_config& cfg, const dener_world_info& info,
                         Policy& policy) {
  const int32_t na = info.n_agents, np = info.n_pursuers;
  const size_t n2 = static_cast<size_t>(na) * 2;
  std::vector<double> pos(n2), u(n2), terms(static_cast<size_t>(na) * DENER_TERM_COUNT);
  // MPE's unshaped reward counts a contact when strictly closer than the radii; Table I's
  // collision and capture terms when overlapping or touching (dist <= r_a + r_b).
  const bool strict = cfg.reward_mode == DENER_REWARD_MPE;
  const double rsum = cfg.pursuer_radius + cfg.evader_radius;
  EpisodeStats s;
  const int64_t T = info.episode_length;
  for (int64_t t = 0; t < T; ++t) {
    w.get_state(pos);
    policy.act(pos, u);
    w.step(u);
    w.get_state(pos);
    w.reward_terms(terms);
    const dener_network_stats ns = w.network_stats();

    double dmin = std::numeric_limits<double>::infinity(), dmax = 0.0, dsum = 0.0;
    int64_t contacts = 0;
    for (int32_t p = 0; p < np; ++p) {
      double nearest = std::numeric_limits<double>::infinity();
      for (int32_t e = np; e < na; ++e) {
        const double d = std::hypot(pos[2 * e] - pos[2 * p], pos[2 * e + 1] - pos[2 * p + 1]);
        nearest = std::min(nearest, d);
        if (strict ? d < rsum : d <= rsum) ++contacts;
      }
      dmin = std::min(dmin, nearest);
      dmax = std::max(dmax, nearest);
      dsum += nearest;
    }
    s.dist_min += dmin;
    s.dist_mean += dsum / np;
    s.dist_max += dmax;
    s.contacts += contacts;
    if (contacts > 0 && s.first_contact_step < 0) s.first_contact_step = t + 1;
    for (int32_t a = 0; a < na; ++a) {
      RoleRewards& r = a < np ? s.pursuer : s.evader;
      for (int k = 0; k < DENER_TERM_COUNT; ++k) {
        const double v = terms[static_cast<size_t>(a) * DENER_TERM_COUNT + k];
        r.terms[k] += v;
        r.total += v;
      }
    }
    s.mean_degree += ns.mean_degree;
    s.reach_share += ns.reach_share;
    s.mean_r_np += ns.mean_r_np;
  }
  s.steps = T;
  const double inv_t = 1.0 / static_cast<double>(T);
  s.dist_min *= inv_t;
  s.dist_mean *= inv_t;
  s.dist_max *= inv_t;
  s.mean_degree *= inv_t;
  s.reach_share *= inv_t;
  s.mean_r_np *= inv_t;
  auto normalise = [&](RoleRewards& r, int32_t agents) {
    const double k = inv_t / agents;
    for (double& v : r.terms) v *= k;
    r.total *= k;
  };
  normalise(s.pursuer, np);
  normalise(s.evader, info.n_evaders);
  return s;
}

// The mean over episodes (contacts become contacts per episode; first_contact_step unused).
EpisodeStats mean_of(const std::vector<EpisodeStats>& eps) {
  EpisodeStats m;
  const double k = 1.0 / static_cast<double>(eps.size());
  auto add = [k](RoleRewards& into, const RoleRewards& r) {
    for (int t = 0; t < DENER_TERM_COUNT; ++t) into.terms[t] += k * r.terms[t];
    into.total += k * r.total;
  };
  for (const EpisodeStats& e : eps) {
    m.steps += e.steps;
    m.dist_min += k * e.dist_min;
    m.dist_mean += k * e.dist_mean;
    m.dist_max += k * e.dist_max;
    add(m.pursuer, e.pursuer);
    add(m.evader, e.evader);
    m.mean_degree += k * e.mean_degree;
    m.reach_share += k * e.reach_share;
    m.mean_r_np += k * e.mean_r_np;
  }
  return m;
}

double mean_contacts(const std::vector<EpisodeStats>& eps) {
  double c = 0.0;
  for (const EpisodeStats& e : eps) c += static_cast<double>(e.contacts);
  return c / static_cast<double>(eps.size());
}

double capture_rate(const std::vector<EpisodeStats>& eps) {
  double c = 0.0;
  for (const EpisodeStats& e : eps) c += e.contacts > 0 ? 1.0 : 0.0;
  return c / static_cast<double>(eps.size());
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

void print_tables(std::ostream& out, const std::vector<EpisodeStats>& eps) {
  const EpisodeStats m = mean_of(eps);
  char line[256];
  out << "\ndistance of the pursuers to the evader (m, averaged over steps), captures, network\n";
  std::snprintf(line, sizeof line, "%8s %10s %10s %10s %9s %9s %8s %8s\n", "episode", "min", "mean", "max",
                "contacts", "captured", "degree", "reach");
  out << line;
  for (size_t i = 0; i < eps.size(); ++i) {
    const EpisodeStats& e = eps[i];
    std::snprintf(line, sizeof line, "%8zu %10.4f %10.4f %10.4f %9lld %9s %8.3f %8.3f\n", i, e.dist_min,
                  e.dist_mean, e.dist_max, static_cast<long long>(e.contacts), e.contacts > 0 ? "yes" : "no",
                  e.mean_degree, e.reach_share);
    out << line;
  }
  std::snprintf(line, sizeof line, "%8s %10.4f %10.4f %10.4f %9.2f %8.0f%% %8.3f %8.3f\n", "mean", m.dist_min,
                m.dist_mean, m.dist_max, mean_contacts(eps), 100.0 * capture_rate(eps), m.mean_degree,
                m.reach_share);
  out << line;

  out << "\nmean reward per agent and step, by term\n";
  std::snprintf(line, sizeof line, "%8s  %-8s", "episode", "role");
  out << line;
  for (const char* t : kTermNames) {
    std::snprintf(line, sizeof line, " %10s", t);
    out << line;
  }
  std::snprintf(line, sizeof line, " %10s\n", "total");
  out << line;
  auto row = [&](const std::string& label, const char* role, const RoleRewards& r) {
    std::snprintf(line, sizeof line, "%8s  %-8s", label.c_str(), role);
    out << line;
    for (double v : r.terms) out << " " << fmt("%10.4f", v);
    out << " " << fmt("%10.4f", r.total) << "\n";
  };
  for (size_t i = 0; i < eps.size(); ++i) {
    row(std::to_string(i), "pursuer", eps[i].pursuer);
    row("", "evader", eps[i].evader);
  }
  row("mean", "pursuer", m.pursuer);
  row("", "evader", m.evader);
}

nlohmann::ordered_json role_json(const RoleRewards& r) {
  nlohmann::ordered_json j;
  for (int t = 0; t < DENER_TERM_COUNT; ++t) j[kTermNames[static_cast<size_t>(t)]] = r.terms[static_cast<size_t>(t)];
  j["total"] = r.total;
  return j;
}

nlohmann::ordered_json stats_json(const EpisodeStats& e) {
  nlohmann::ordered_json j;
  j["distance"] = {{"min", e.dist_min}, {"mean", e.dist_mean}, {"max", e.dist_max}};
  j["network"] = {{"mean_degree", e.mean_degree}, {"reach_share", e.reach_share}, {"mean_r_np", e.mean_r_np}};
  j["reward"] = {{"pursuer", role_json(e.pursuer)}, {"evader", role_json(e.evader)}};
  return j;
}

nlohmann::ordered_json config_json(const dener_world_config& cfg) {
  nlohmann::ordered_json w = nlohmann::ordered_json::object();
  for_each_world_field(cfg, [&](std::string_view key, const FieldValue& v) {
    std::visit([&](const auto& x) { w[std::string(key)] = x; }, v);
  });
  return {{"world", w}};
}

nlohmann::ordered_json report_json(const SimOptions& opt, const dener_world_config& cfg,
                                   const std::vector<EpisodeStats>& eps) {
  nlohmann::ordered_json j;
  j["command"] = "sim";
  j["dener_version"] = std::string(dener::version());
  j["abi_version"] = dener::abi_version();
  j["config_file"] = opt.config_path.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(opt.config_path);
  j["overrides"] = opt.overrides;
  j["policy"] = opt.policy;
  j["seed"] = cfg.seed;
  j["episodes"] = eps.size();
  j["config"] = config_json(cfg);
  nlohmann::ordered_json per = nlohmann::ordered_json::array();
  for (size_t i = 0; i < eps.size(); ++i) {
    nlohmann::ordered_json e;
    e["episode"] = i;
    e["steps"] = eps[i].steps;
    e["contacts"] = eps[i].contacts;
    e["captured"] = eps[i].contacts > 0;
    e["first_contact_step"] =
        eps[i].first_contact_step < 0 ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(eps[i].first_contact_step);
    e.update(stats_json(eps[i]));
    per.push_back(std::move(e));
  }
  j["per_episode"] = std::move(per);
  nlohmann::ordered_json m;
  m["contacts"] = mean_contacts(eps);
  m["capture_rate"] = capture_rate(eps);
  m.update(stats_json(mean_of(eps)));
  j["mean"] = std::move(m);
  return j;
}

void write_json(const std::string& path, const nlohmann::ordered_json& j) {
  const std::string text = j.dump(2) + "\n";
  if (path == "-") {
    std::cout << text << std::flush;
    return;
  }
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) throw RuntimeError("cannot open '" + path + "' for writing");
  f << text;
  f.close();
  if (!f) throw RuntimeError("cannot write '" + path + "'");
}

}  // namespace

int run_sim(const SimOptions& opt) {
  Config cfg = default_config();
  if (!opt.config_path.empty()) load_config_file(opt.config_path, cfg);
  for (const std::string& s : opt.overrides) apply_override(s, cfg);
  if (opt.seed) cfg.world.seed = *opt.seed;
  std::string origin = opt.config_path.empty() ? "defaults" : opt.config_path;
  if (!opt.overrides.empty()) origin += " with --set";
  validate_config(cfg, origin);
  if (opt.policy != "chase" && opt.policy != "random")
    throw UsageError("--policy: '" + opt.policy + "' is not one of chase, random");
  if (opt.episodes < 1) throw UsageError("--episodes must be >= 1");

  const dener_world_config& wc = cfg.world;
  dener::World world{dener::WorldConfig(wc)};
  const dener_world_info info = world.info();
  // The random policy's stream is derived from the seed, apart from the world's reset stream.
  Policy policy(opt.policy, info, wc.arena_half_size, wc.seed ^ 0x5DEECE66D2545F49ull);

  std::vector<EpisodeStats> eps;
  for (int64_t e = 0; e < opt.episodes; ++e) {
    if (e > 0) world.reset();
    eps.push_back(run_episode(world, wc, info, policy));
  }

  // Human-readable summary on stdout, unless the JSON goes there.
  std::ostream& out = opt.json_path == "-" ? std::cerr : std::cout;
  std::string proto = world_enum_name("protocol", wc.protocol);
  if (wc.protocol == DENER_PROTOCOL_KNN) proto += " (k = " + std::to_string(wc.knn_k) + ")";
  if (wc.protocol == DENER_PROTOCOL_CR) proto += " (d_cr = " + fmt("%g", wc.d_cr) + " m)";
  out << "dener sim: " << (opt.config_path.empty() ? "default config" : opt.config_path) << "\n"
      << "  " << wc.n_pursuers << " pursuers, " << wc.n_evaders << (wc.n_evaders == 1 ? " evader, " : " evaders, ")
      << wc.n_obstacles << " obstacles; arena " << fmt("%g", 2 * wc.arena_half_size) << " m x "
      << fmt("%g", 2 * wc.arena_half_size) << " m; " << wc.episode_length << " steps per episode\n"
      << "  protocol " << proto << "; reward " << world_enum_name("reward_mode", wc.reward_mode) << "; obs "
      << world_enum_name("obs_mode", wc.obs_mode) << "; policy " << opt.policy << "; seed " << wc.seed << "; "
      << opt.episodes << (opt.episodes == 1 ? " episode\n" : " episodes\n");
  print_tables(out, eps);
  out << std::flush;

  if (!opt.json_path.empty()) write_json(opt.json_path, report_json(opt, wc, eps));
  return 0;
}

}  // namespace dener_cli
