#include "config_file.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>
#include <span>
#include <sstream>

#include "capi.hpp"

namespace dener_cli {
namespace {

// ---------------------------------------------------------------------------------------------
// The mapping: one row per config field. Adding a field to dener_world_config means adding a
// row here (the static_assert below is the tripwire).

enum class Kind { i32, u64, f64, f64x3, enumeration };

struct Choice {
  const char* name;
  int32_t value;
};

struct Field {
  const char* name;
  Kind kind;
  size_t offset;
  std::span<const Choice> choices = {};  // Kind::enumeration only
};

constexpr Choice kObsModes[] = {{"mpe", DENER_OBS_MPE}, {"local", DENER_OBS_LOCAL}};
constexpr Choice kRewardModes[] = {{"mpe", DENER_REWARD_MPE}, {"dener", DENER_REWARD_DENER}};
constexpr Choice kProtocols[] = {
    {"none", DENER_PROTOCOL_NONE}, {"cr", DENER_PROTOCOL_CR}, {"knn", DENER_PROTOCOL_KNN}};
constexpr Choice kNpSemantics[] = {{"walks", DENER_NP_WALKS}, {"shortest", DENER_NP_SHORTEST}};
constexpr Choice kBoundForms[] = {{"exp", DENER_BOUND_EXP}, {"mpe_scaled", DENER_BOUND_MPE_SCALED}};
constexpr Choice kCaptureModes[] = {
    {"shared", DENER_CAPTURE_SHARED}, {"individual", DENER_CAPTURE_INDIVIDUAL}};

#define DENER_FIELD(name, kind) Field{#name, Kind::kind, offsetof(dener_world_config, name)}
#define DENER_ENUM(name, choices) \
  Field{#name, Kind::enumeration, offsetof(dener_world_config, name), std::span<const Choice>(choices)}

const Field kWorldFields[] = {
    DENER_FIELD(n_pursuers, i32),
    DENER_FIELD(n_evaders, i32),
    DENER_FIELD(n_obstacles, i32),
    DENER_FIELD(arena_half_size, f64),
    DENER_FIELD(pursuer_radius, f64),
    DENER_FIELD(pursuer_accel, f64),
    DENER_FIELD(pursuer_max_speed, f64),
    DENER_FIELD(evader_radius, f64),
    DENER_FIELD(evader_accel, f64),
    DENER_FIELD(evader_max_speed, f64),
    DENER_FIELD(obstacle_radius, f64),
    DENER_FIELD(dt, f64),
    DENER_FIELD(damping, f64),
    DENER_FIELD(mass, f64),
    DENER_FIELD(contact_force, f64),
    DENER_FIELD(contact_margin, f64),
    DENER_FIELD(episode_length, i32),
    DENER_ENUM(obs_mode, kObsModes),
    DENER_FIELD(local_k_obstacles, i32),
    DENER_FIELD(local_k_agents, i32),
    DENER_FIELD(sensing_range, f64),
    DENER_FIELD(seed, u64),
    DENER_ENUM(reward_mode, kRewardModes),
    DENER_ENUM(protocol, kProtocols),
    DENER_FIELD(d_cr, f64),
    DENER_FIELD(knn_k, i32),
    DENER_FIELD(hops, i32),
    DENER_ENUM(np_semantics, kNpSemantics),
    DENER_FIELD(np_weights, f64x3),
    DENER_ENUM(bound_form, kBoundForms),
    DENER_FIELD(bound_cap, f64),
    DENER_FIELD(w_collision, f64),
    DENER_FIELD(w_capture, f64),
    DENER_ENUM(capture_mode, kCaptureModes),
    DENER_FIELD(w_distance, f64),
};

#undef DENER_FIELD
#undef DENER_ENUM

// The last field of dener_world_config this table knows. If dener.h appends a field, this
// fails: add a row above (and move the check to the new last field).
static_assert(sizeof(dener_world_config) == offsetof(dener_world_config, w_distance) + sizeof(double),
              "dener_world_config grew: add the new field to kWorldFields in config_file.cpp");

// A section is a top-level table mapped onto one config struct inside Config.
struct Section {
  const char* name;
  std::span<const Field> fields;
  void* (*target)(Config&);
};

const Section kSections[] = {
    {"world", std::span<const Field>(kWorldFields), [](Config& c) -> void* { return &c.world; }},
    // {"train", kTrainFields, ...} and {"eval", ...} join here (issue 4).
};

// ---------------------------------------------------------------------------------------------
// Helpers

const Section* find_section(std::string_view name) {
  for (const Section& s : kSections)
    if (name == s.name) return &s;
  return nullptr;
}

const Field* find_field(const Section& s, std::string_view name) {
  for (const Field& f : s.fields)
    if (name == f.name) return &f;
  return nullptr;
}

size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string_view leaf_of(std::string_view key) {
  const size_t dot = key.rfind('.');
  return dot == std::string_view::npos ? key : key.substr(dot + 1);
}

// " (did you mean 'world.n_pursuers'?)" for a near miss among the known keys, else "".
std::string suggest_key(std::string_view key) {
  std::string best;
  size_t best_d = std::numeric_limits<size_t>::max();
  for (const std::string& k : known_keys()) {
    size_t d = edit_distance(key, k);
    if (leaf_of(key) == leaf_of(k)) d = 0;  // the right key in the wrong table
    if (d < best_d) {
      best_d = d;
      best = k;
    }
  }
  const size_t limit = std::max<size_t>(2, key.size() / 4);
  if (best.empty() || best_d > limit) return "";
  return " (did you mean '" + best + "'?)";
}

std::string suggest_table(std::string_view name) {
  std::string best;
  size_t best_d = std::numeric_limits<size_t>::max();
  for (const Section& s : kSections) {
    const size_t d = edit_distance(name, s.name);
    if (d < best_d) {
      best_d = d;
      best = s.name;
    }
  }
  if (best.empty() || best_d > std::max<size_t>(2, name.size() / 3)) return "";
  return " (did you mean [" + best + "]?)";
}

std::string known_tables() {
  std::string out;
  for (const Section& s : kSections) {
    if (!out.empty()) out += ", ";
    out.append("[").append(s.name).append("]");
  }
  return out;
}

std::string choices_of(const Field& f) {
  std::string out;
  for (const Choice& c : f.choices) {
    if (!out.empty()) out += ", ";
    out.append("\"").append(c.name).append("\"");
  }
  return out;
}

std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string (\"" + std::string(n.as_string()->get()) + "\")";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a float";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    case toml::node_type::date_time: return "a date-time";
    default: return "nothing";
  }
}

// "FILE:LINE:COL" of a node, or the fallback (e.g. "--set world.x=1").
std::string where(const std::string& origin, const toml::source_region& src, bool with_position) {
  if (!with_position || src.begin.line == 0) return origin;
  return origin + ":" + std::to_string(src.begin.line) + ":" + std::to_string(src.begin.column);
}

[[noreturn]] void fail(const std::string& at, const std::string& msg) {
  throw UsageError("config: " + at + ": " + msg);
}

bool is_number(const toml::node& n) { return n.is_integer() || n.is_floating_point(); }
double number_of(const toml::node& n) {
  return n.is_integer() ? static_cast<double>(n.as_integer()->get()) : n.as_floating_point()->get();
}

template <typename T>
void store(void* base, size_t offset, T v) {
  std::memcpy(static_cast<char*>(base) + offset, &v, sizeof v);
}
template <typename T>
T load(const void* base, size_t offset) {
  T v;
  std::memcpy(&v, static_cast<const char*>(base) + offset, sizeof v);
  return v;
}

// Writes a TOML value into one field, checking its type (and the integer range of its C type).
void set_field(const Field& f, void* base, const toml::node& n, const std::string& key, const std::string& at) {
  const std::string k = "key '" + key + "'";
  switch (f.kind) {
    case Kind::i32: {
      if (!n.is_integer()) fail(at, k + " must be an integer, not " + type_name(n));
      const int64_t v = n.as_integer()->get();
      if (v < std::numeric_limits<int32_t>::min() || v > std::numeric_limits<int32_t>::max())
        fail(at, k + " = " + std::to_string(v) + " does not fit a 32-bit integer");
      store(base, f.offset, static_cast<int32_t>(v));
      return;
    }
    case Kind::u64: {
      if (!n.is_integer()) fail(at, k + " must be an integer, not " + type_name(n));
      const int64_t v = n.as_integer()->get();
      if (v < 0) fail(at, k + " = " + std::to_string(v) + " must be >= 0");
      store(base, f.offset, static_cast<uint64_t>(v));
      return;
    }
    case Kind::f64:
      if (!is_number(n)) fail(at, k + " must be a number, not " + type_name(n));
      store(base, f.offset, number_of(n));
      return;
    case Kind::f64x3: {
      const toml::array* a = n.as_array();
      if (!a) fail(at, k + " must be an array of 3 numbers, not " + type_name(n));
      if (a->size() != 3) fail(at, k + " must have 3 numbers, not " + std::to_string(a->size()));
      for (size_t i = 0; i < 3; ++i) {
        const toml::node& e = *a->get(i);
        if (!is_number(e))
          fail(at, k + "[" + std::to_string(i) + "] must be a number, not " + type_name(e));
        store(base, f.offset + i * sizeof(double), number_of(e));
      }
      return;
    }
    case Kind::enumeration: {
      if (!n.is_string()) fail(at, k + " must be one of " + choices_of(f) + ", not " + type_name(n));
      const std::string& s = n.as_string()->get();
      for (const Choice& c : f.choices) {
        if (s == c.name) {
          store(base, f.offset, c.value);
          return;
        }
      }
      fail(at, k + " = \"" + s + "\" is not one of " + choices_of(f));
    }
  }
}

// Applies `key = node` of table `section_name`; shared by the file loader and --set.
void apply_key(Config& cfg, std::string_view section_name, std::string_view leaf, const toml::node& n,
               const std::string& at) {
  const std::string key = std::string(section_name) + "." + std::string(leaf);
  const Section* s = find_section(section_name);
  if (!s) fail(at, "unknown table [" + std::string(section_name) + "]" + suggest_table(section_name) +
                       "; known tables: " + known_tables());
  const Field* f = find_field(*s, leaf);
  if (!f) fail(at, "unknown key '" + key + "'" + suggest_key(key));
  set_field(*f, s->target(cfg), n, key, at);
}

}  // namespace

// ---------------------------------------------------------------------------------------------

Config default_config() {
  Config c{};
  c.world = default_world_config();
  return c;
}

std::vector<std::string> known_keys() {
  std::vector<std::string> keys;
  for (const Section& s : kSections)
    for (const Field& f : s.fields) keys.push_back(std::string(s.name) + "." + f.name);
  return keys;
}

void load_config_file(const std::string& path, Config& cfg) {
  toml::table doc;
  try {
    doc = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    // toml++ reports a missing file as a parse error at line 0.
    fail(where(path, e.source(), true), std::string(e.description()));
  }
  for (auto&& [name, node] : doc) {
    const std::string at = where(path, node.source(), true);
    const std::string_view sname = name.str();
    const Section* s = find_section(sname);
    if (!s) {
      if (!node.is_table()) fail(at, "unknown key '" + std::string(sname) + "'" + suggest_key(sname));
      fail(at, "unknown table [" + std::string(sname) + "]" + suggest_table(sname) +
                   "; known tables: " + known_tables());
    }
    const toml::table* t = node.as_table();
    if (!t) fail(at, "'" + std::string(sname) + "' must be a table ([" + std::string(sname) + "]), not " +
                         type_name(node));
    for (auto&& [key, value] : *t) apply_key(cfg, sname, key.str(), value, where(path, value.source(), true));
  }
}

void apply_override(const std::string& assignment, Config& cfg) {
  const std::string at = "--set " + assignment;
  const size_t eq = assignment.find('=');
  auto trim = [](std::string_view s) {
    const size_t b = s.find_first_not_of(" \t");
    if (b == std::string_view::npos) return std::string_view{};
    return s.substr(b, s.find_last_not_of(" \t") - b + 1);
  };
  if (eq == std::string::npos)
    fail(at, "expected key=value, e.g. --set world.n_pursuers=10");
  const std::string_view key = trim(std::string_view(assignment).substr(0, eq));
  const std::string value(trim(std::string_view(assignment).substr(eq + 1)));
  if (key.empty()) fail(at, "expected key=value, e.g. --set world.n_pursuers=10");
  if (value.empty()) fail(at, "no value for key '" + std::string(key) + "'");

  const size_t dot = key.find('.');
  if (dot == std::string_view::npos || key.find('.', dot + 1) != std::string_view::npos)
    fail(at, "unknown key '" + std::string(key) + "'" + suggest_key(key));

  // The value as TOML; a bare word (knn) is a string.
  toml::table parsed;
  bool ok = false;
  try {
    const std::string doc = "v = " + value;
    parsed = toml::parse(std::string_view(doc), std::string_view("--set"));
    ok = parsed.size() == 1 && parsed.contains("v");
  } catch (const toml::parse_error&) {
    ok = false;
  }
  if (ok) {
    apply_key(cfg, key.substr(0, dot), key.substr(dot + 1), *parsed.get("v"), at);
  } else {
    const toml::value<std::string> s(value);
    apply_key(cfg, key.substr(0, dot), key.substr(dot + 1), s, at);
  }
}

void validate_config(const Config& cfg, const std::string& origin) {
  if (dener_world_config_validate(&cfg.world) == DENER_OK) return;
  // The library's message names the field ("...world config: n_pursuers = 0 is outside
  // [1, 10000]"); say which key that is. Any other message is passed on as it is.
  const std::string msg = dener_last_error();
  const std::string marker = "world config: ";
  const size_t at = msg.find(marker);
  if (at != std::string::npos) {
    const std::string detail = msg.substr(at + marker.size());
    const std::string field = detail.substr(0, detail.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_"));
    if (find_field(kSections[0], field))
      throw UsageError("config: " + origin + ": invalid value of key 'world." + field + "': " + detail);
  }
  throw UsageError("config: " + origin + ": " + msg);
}

void for_each_world_field(const dener_world_config& cfg,
                          const std::function<void(std::string_view, const FieldValue&)>& fn) {
  for (const Field& f : kWorldFields) {
    switch (f.kind) {
      case Kind::i32: fn(f.name, FieldValue{static_cast<int64_t>(load<int32_t>(&cfg, f.offset))}); break;
      case Kind::u64: fn(f.name, FieldValue{load<uint64_t>(&cfg, f.offset)}); break;
      case Kind::f64: fn(f.name, FieldValue{load<double>(&cfg, f.offset)}); break;
      case Kind::f64x3: {
        std::vector<double> v(3);
        for (size_t i = 0; i < 3; ++i) v[i] = load<double>(&cfg, f.offset + i * sizeof(double));
        fn(f.name, FieldValue{std::move(v)});
        break;
      }
      case Kind::enumeration: {
        const int32_t v = load<int32_t>(&cfg, f.offset);
        fn(f.name, FieldValue{world_enum_name(f.name, v)});
        break;
      }
    }
  }
}

std::string world_enum_name(std::string_view key, int32_t value) {
  for (const Field& f : kWorldFields) {
    if (key != f.name) continue;
    for (const Choice& c : f.choices)
      if (c.value == value) return c.name;
  }
  return "?";
}

}  // namespace dener_cli
