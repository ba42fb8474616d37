#include "dener/core/eval/report_json.hpp"

#include <vector>

#include "../json_value.hpp"
#include "dener/core/config_visit.hpp"
#include "dener/core/version.hpp"

namespace dener::core::eval {
namespace {

using nlohmann::ordered_json;

ordered_json stat(const Stat& s) { return ordered_json{{"mean", s.mean}, {"std", s.std}}; }

// The per-episode values of one column.
std::vector<double> column(const std::vector<EpisodeResult>& rows, double EpisodeResult::*field) {
  std::vector<double> v;
  v.reserve(rows.size());
  for (const EpisodeResult& e : rows) v.push_back(e.*field);
  return v;
}

}  // namespace

std::string report_json(const Report& r, const WorldConfig& world, const std::string& policy_name) {
  const Summary& s = r.summary;
  ordered_json j;
  j["command"] = "eval";
  j["dener_version"] = kVersion;
  j["abi_version"] = kAbiVersion;
  j["policy"] = policy_name;
  j["episodes"] = r.episodes;
  j["seed"] = r.seed;
  j["steps_per_episode"] = r.steps_per_episode;
  j["seconds"] = r.seconds;
  ordered_json w = ordered_json::object();
  visit_fields(world, [&](const char* name, const auto& v, Names names) { w[name] = json_value(v, names); });
  j["world"] = std::move(w);
  j["distance"] = {{"min", stat(s.dist_min)}, {"ave", stat(s.dist_mean)}, {"max", stat(s.dist_max)}};
  j["capture_rate"] = s.capture_rate;
  j["captures_per_episode"] = stat(s.captures);
  j["mean_degree"] = stat(s.mean_degree);
  j["reach_share"] = stat(s.reach_share);
  using E = EpisodeResult;
  j["per_episode"] = {{"dist_min", column(r.rows, &E::dist_min)},       {"dist_mean", column(r.rows, &E::dist_mean)},
                      {"dist_max", column(r.rows, &E::dist_max)},       {"captures", column(r.rows, &E::captures)},
                      {"mean_degree", column(r.rows, &E::mean_degree)}, {"reach_share", column(r.rows, &E::reach_share)}};
  return j.dump(2) + "\n";
}

}  // namespace dener::core::eval
