#include "dener/core/run/run_files.hpp"

#include <algorithm>
#include <utility>
#include <charconv>
#include <chrono>
#include <cmath>
#include <ctime>
#include <limits>
#include <type_traits>
#include <vector>

#include "../json_value.hpp"
#include "dener/core/config_visit.hpp"
#include "dener/core/error.hpp"
#include "dener/core/version.hpp"

namespace dener::core::run {
namespace {

using nlohmann::ordered_json;

// ----- the tables ------------------------------------------------------------------------------

// f(table, key, value, names) for every key of the config files, table by table.
template <class F>
void visit_tables(const Configs& cfg, F&& f) {
  visit_fields(cfg.world, [&](const char* name, const auto& v, Names names) { f("world", name, v, names); });
  visit_fields(cfg.run, [&](const char* name, const auto& v, Names names) {
    if (const TableKey k = table_key(name); k.table == "train") f("train", k.key, v, names);
  });
  visit_fields(cfg.trainer, [&](const char* name, const auto& v, Names names) { f("train", name, v, names); });
  visit_fields(cfg.run, [&](const char* name, const auto& v, Names names) {
    if (const TableKey k = table_key(name); k.table == "eval") f("eval", k.key, v, names);
  });
}

ordered_json config_json(const Configs& cfg) {
  ordered_json j = {{"world", ordered_json::object()}, {"train", ordered_json::object()}, {"eval", ordered_json::object()}};
  visit_tables(cfg, [&](std::string_view table, std::string_view key, const auto& v, Names names) {
    j[std::string(table)][std::string(key)] = json_value(v, names);
  });
  return j;
}

// ----- TOML values ---------------------------------------------------------------------------

std::string double_text(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);  // the shortest text that reads back exactly
  std::string s(buf, r.ptr);
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

template <class T>
std::string toml_value(const T& v, Names names) {
  if constexpr (std::is_enum_v<T>) {
    const auto i = static_cast<size_t>(v);
    return i < names.size() ? "\"" + std::string(names[i]) + "\"" : std::to_string(i);  // names need no escapes
  } else if constexpr (std::is_same_v<T, bool>) {
    return v ? "true" : "false";
  } else if constexpr (std::is_same_v<T, Real3>) {
    return "[" + double_text(v[0]) + ", " + double_text(v[1]) + ", " + double_text(v[2]) + "]";
  } else if constexpr (std::is_same_v<T, double>) {
    return double_text(v);
  } else if constexpr (std::is_same_v<T, uint64_t>) {
    // TOML integers are 64-bit signed: larger seeds are written as decimal strings.
    const std::string s = std::to_string(v);
    return v > static_cast<uint64_t>(std::numeric_limits<int64_t>::max()) ? "\"" + s + "\"" : s;
  } else {
    return std::to_string(v);
  }
}

// ----- run.json --------------------------------------------------------------------------------

void put_state(ordered_json& j, const Configs& cfg) {
  j["seed"] = {{"world", cfg.world.seed}, {"train", cfg.trainer.seed}, {"eval", cfg.run.eval_seed}};
  j["episodes"] = cfg.run.episodes;
  j["config"] = config_json(cfg);
}

void put_note(ordered_json& j, const std::string& note) {
  if (note.empty()) return;
  const ordered_json n = ordered_json::parse(note);  // named: items() would outlive a temporary
  for (const auto& [key, value] : n.items()) j[key] = value;
}

ordered_json new_object(const Session& s) {
  ordered_json j = ordered_json::object();
  j["dener_version"] = kVersion;
  j["abi_version"] = kAbiVersion;
  j["run_dir"] = s.dir;
  j["start_time"] = s.start_time;
  return j;
}

// ----- reading run.json's config ---------------------------------------------------------------

template <class F>
void visit_mutable(WorldConfig& c, F&& f) {
  DENER_WORLD_FIELDS(DENER_FIELD_VISIT)
}
template <class F>
void visit_mutable(learn::TrainerConfig& c, F&& f) {
  using namespace learn;  // the table's enum names
  DENER_TRAINER_FIELDS(DENER_FIELD_VISIT)
}

// v from a value json_value wrote (enums by name).
template <class T>
void from_json_value(const ordered_json& j, T& v, Names names, const std::string& what) {
  if constexpr (std::is_enum_v<T>) {
    const std::string s = j.get<std::string>();
    const auto at = std::find(names.begin(), names.end(), s);
    if (at == names.end()) fail(Errc::format, what + " has unknown value '" + s + "'");
    v = static_cast<T>(at - names.begin());
  } else if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    // nlohmann converts a float to an integer by static_cast, undefined out of range (1e308
    // for a seed: found by fuzz_run_json): only JSON integers, and only in T's range.
    const bool fits = j.is_number_unsigned()  ? std::in_range<T>(j.get<uint64_t>())
                      : j.is_number_integer() ? std::in_range<T>(j.get<int64_t>())
                                              : false;
    if (!fits) fail(Errc::format, what + " is not an integer in range");
    v = j.is_number_unsigned() ? static_cast<T>(j.get<uint64_t>()) : static_cast<T>(j.get<int64_t>());
  } else {
    v = j.get<T>();
  }
}

// Reads the keys of `table` into cfg; a key cfg does not have is refused.
template <class Cfg>
void read_table(const ordered_json& tables, const char* table, Cfg& cfg, const std::string& source,
                std::span<const std::string_view> also = {}) {
  const auto t = tables.find(table);
  if (t == tables.end()) return;
  if (!t->is_object()) fail(Errc::format, source + ": config." + table + " is not an object");
  size_t known = 0;
  visit_mutable(cfg, [&](const char* name, auto& v, Names names) {
    const auto it = t->find(name);
    if (it == t->end()) return;
    ++known;
    const std::string what = source + ": config." + table + "." + name;
    try {
      from_json_value(*it, v, names, what);
    } catch (const ordered_json::exception&) {
      fail(Errc::format, what + " has the wrong type");
    }
  });
  for (const auto& item : t->items())
    if (std::find(also.begin(), also.end(), item.key()) != also.end()) ++known;
  if (known != t->size())
    fail(Errc::format, source + ": config." + table + " has a key this dener (" + std::string(kVersion) + ") does not know");
}

}  // namespace

Configs configs_from_run_json(const std::string& text, const std::string& source) {
  Configs c;
  c.run = run_config_from_run_json(text, source);
  try {
    const ordered_json j = ordered_json::parse(text);
    const ordered_json& tables = j.at("config");
    if (!tables.is_object()) fail(Errc::format, source + ": \"config\" is not an object");
    read_table(tables, "world", c.world, source);
    std::vector<std::string_view> run_train_keys;  // [train] also holds the run config's train keys
    visit_fields(c.run, [&](const char* name, const auto&, Names) {
      if (const TableKey k = table_key(name); k.table == "train") run_train_keys.push_back(k.key);
    });
    read_table(tables, "train", c.trainer, source, run_train_keys);
  } catch (const ordered_json::exception& e) {
    fail(Errc::format, source + ": has no readable config (" + e.what() + ")");
  }
  try {
    validate(c.world);
    learn::validate(c.trainer);
  } catch (const Error& e) {
    fail(Errc::format, source + ": " + e.what());
  }
  return c;
}

std::string config_toml(const Configs& cfg, const std::vector<std::string>& comment) {
  std::string out;
  for (const std::string& line : comment) out += "# " + line + "\n";
  std::string_view table;
  visit_tables(cfg, [&](std::string_view t, std::string_view key, const auto& v, Names names) {
    if (t != table) out += std::string(out.empty() ? "" : "\n") + "[" + std::string(t) + "]\n";
    table = t;
    out += std::string(key) + " = " + toml_value(v, names) + "\n";
  });
  return out;
}

void check_note(const std::string& note, std::span<const std::string_view> reserved, const char* arg) {
  if (note.empty()) return;
  ordered_json j;
  try {
    j = ordered_json::parse(note);
  } catch (const ordered_json::exception& e) {
    invalid(std::string(arg) + ": not valid JSON: " + e.what());
  }
  if (!j.is_object()) invalid(std::string(arg) + ": must be a JSON object ({...}), not " + j.type_name());
  for (const auto& item : j.items())
    if (std::find(reserved.begin(), reserved.end(), item.key()) != reserved.end())
      invalid(std::string(arg) + ": key '" + item.key() + "' is one the library writes itself");
}

std::string new_run_json(const Session& s, const Configs& cfg, const std::string& previous) {
  ordered_json j = new_object(s);
  put_note(j, s.note);
  j["resumes"] = ordered_json::array();
  put_state(j, cfg);
  if (!previous.empty()) {
    ordered_json old;
    try {
      old = ordered_json::parse(previous);
    } catch (const ordered_json::exception&) {
      old = nullptr;
    }
    if (old.is_object()) j["restarted_from"] = std::move(old);
  }
  return j.dump(2) + "\n";
}

std::string resumed_run_json(const std::string& existing, const Session& s, const Configs& cfg) {
  ordered_json j;
  try {
    j = ordered_json::parse(existing);
  } catch (const ordered_json::exception&) {
    j = nullptr;
  }
  if (!j.is_object()) j = new_object(s);  // a missing or unreadable run.json starts again
  if (!j.contains("resumes") || !j["resumes"].is_array()) j["resumes"] = ordered_json::array();
  ordered_json entry = {{"dener_version", kVersion}, {"start_time", s.start_time}, {"from_episode", s.from_episode}};
  put_note(entry, s.note);
  j["resumes"].push_back(std::move(entry));
  put_state(j, cfg);
  return j.dump(2) + "\n";
}

void check_run_json(const std::string& text, const std::string& source) {
  std::string why = "not a JSON object";
  try {
    if (ordered_json::parse(text).is_object()) return;
  } catch (const ordered_json::exception& e) {
    why = std::string("not valid JSON: ") + e.what();
  }
  fail(Errc::format, source + ": is " + why + " (a damaged run.json: repair or remove it to continue the run)");
}

RunConfig run_config_from_run_json(const std::string& text, const std::string& source) {
  RunConfig c;
  try {
    const ordered_json j = ordered_json::parse(text);
    const ordered_json& tables = j.at("config");
    if (!tables.is_object()) fail(Errc::format, source + ": \"config\" is not an object");
    auto get = [&](const char* name, auto& out) {
      const TableKey k = table_key(name);
      const auto t = tables.find(std::string(k.table));
      if (t == tables.end()) return;
      if (const auto it = t->find(std::string(k.key)); it != t->end())
        from_json_value(*it, out, Names{}, source + ": config." + std::string(k.table) + "." + std::string(k.key));
    };
#define DENER_FIELD_READ(type, name, def, lo, hi, range, names, doc) get(#name, c.name);
    DENER_RUN_FIELDS(DENER_FIELD_READ)
#undef DENER_FIELD_READ
  } catch (const ordered_json::exception& e) {
    fail(Errc::format, source + ": has no readable run config (" + e.what() + ")");
  }
  try {
    validate(c);
  } catch (const Error& e) {
    fail(Errc::format, source + ": " + e.what());
  }
  return c;
}

std::string utc_now() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace dener::core::run
