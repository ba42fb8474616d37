#include "config_file.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <filesystem>
#include <optional>
#include <limits>
#include <span>
#include <sstream>
#include <tuple>
#include <utility>

#include "errors.hpp"
#include "toml_file.hpp"
#include "toml_guard.hpp"

namespace dener_cli {
namespace {

// ---------------------------------------------------------------------------------------------
// The mapping: every key is a field of one of the library's config structs, read from its
// reflection (dener_config_field_info_get), so a field added to dener.h and its table is a key
// here with no change to this file. dener_run_config's fields go to [train], or to [eval] when
// their name is eval_<key> (the rule dener.h documents at dener_run_config).

enum class Kind { i32, i64, u64, f64, f64_array, boolean, enumeration };

struct Choice {
  std::string name;
  int32_t value;
};

struct Field {
  std::string name;
  Kind kind;
  size_t offset;                 // from the start of Config
  int32_t count = 1;             // Kind::f64_array: elements
  std::vector<Choice> choices;   // Kind::enumeration only
  bool run_field = false;        // of dener_run_config: a resumed run may change it
};

// A section is a top-level table; its fields point into Config.
struct Section {
  std::string name;
  std::vector<Field> fields;
};

Kind kind_of(const dener_config_field_info& i) {
  switch (i.value_type) {
    case DENER_FIELD_INT32: return Kind::i32;
    case DENER_FIELD_INT64: return Kind::i64;
    case DENER_FIELD_UINT64: return Kind::u64;
    case DENER_FIELD_DOUBLE: return i.count == 1 ? Kind::f64 : Kind::f64_array;
    case DENER_FIELD_BOOL: return Kind::boolean;
    case DENER_FIELD_ENUM: return Kind::enumeration;
    default: throw RuntimeError("the library reports field '" + std::string(i.name) + "' of unknown type " + std::to_string(i.value_type));
  }
}

constexpr std::string_view kEvalPrefix = "eval_";

// The table of a dener_run_config field and its key there: ("eval", "seed") for eval_seed.
std::pair<std::string_view, std::string_view> run_key(std::string_view field) {
  if (field.substr(0, kEvalPrefix.size()) == kEvalPrefix) return {"eval", field.substr(kEvalPrefix.size())};
  return {"train", field};
}

// The fields of one library struct that starts at `base` bytes into Config. For the run config
// only those of table `table`, named by their key there.
void add_library_fields(std::vector<Field>& out, dener_config_kind kind, size_t base, std::string_view table = {}) {
  for (const dener_config_field_info& i : dener::config_fields(kind)) {
    std::string name = i.name;
    if (kind == DENER_CONFIG_RUN) {
      const auto [t, key] = run_key(name);
      if (t != table) continue;
      name = std::string(key);
    }
    Field f{name, kind_of(i), base + i.offset, i.count, {}, kind == DENER_CONFIG_RUN};
    for (int32_t v = 0; v < i.n_names; ++v) f.choices.push_back({i.names[v], v});
    out.push_back(std::move(f));
  }
}

const std::vector<Section>& sections() {
  static const std::vector<Section> all = [] {
    std::vector<Section> s{{"world", {}}, {"train", {}}, {"eval", {}}};
    add_library_fields(s[0].fields, DENER_CONFIG_WORLD, offsetof(Config, world));
    // The run's length and checkpoints, then dener_trainer_config in order.
    add_library_fields(s[1].fields, DENER_CONFIG_RUN, offsetof(Config, run), "train");
    add_library_fields(s[1].fields, DENER_CONFIG_TRAINER, offsetof(Config, trainer));
    add_library_fields(s[2].fields, DENER_CONFIG_RUN, offsetof(Config, run), "eval");
    return s;
  }();
  return all;
}

// Keys that moved or that people are likely to guess, with the key they mean.
struct Hint {
  const char* key;
  const char* means;
};
constexpr Hint kHints[] = {
    {"train.eval_episodes", "eval.episodes"},
    {"train.eval_seed", "eval.seed"},
    {"eval.eval_episodes", "eval.episodes"},
    {"eval.eval_seed", "eval.seed"},  // dener_run_config's C name of eval.seed
    {"train.n_episodes", "train.episodes"},
};

// ---------------------------------------------------------------------------------------------
// Helpers

const Section* find_section(std::string_view name) {
  for (const Section& s : sections())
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
  for (const Hint& h : kHints)
    if (key == h.key) return std::string(" (did you mean '") + h.means + "'?)";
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
  for (const Section& s : sections()) {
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
  for (const Section& s : sections()) {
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
    case Kind::i64:
      if (!n.is_integer()) fail(at, k + " must be an integer, not " + type_name(n));
      store(base, f.offset, n.as_integer()->get());
      return;
    case Kind::u64: {
      // TOML integers are 64-bit signed: a seed of 2^63 or more is written as a decimal string.
      if (n.is_string()) {
        const std::string& s = n.as_string()->get();
        uint64_t v = 0;
        const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
        if (s.empty() || r.ec != std::errc{} || r.ptr != s.data() + s.size())
          fail(at, k + " must be an integer in 0 .. 2^64-1, not " + type_name(n));
        store(base, f.offset, v);
        return;
      }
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
    case Kind::f64_array: {
      const size_t count = static_cast<size_t>(f.count);
      const toml::array* a = n.as_array();
      if (!a) fail(at, k + " must be an array of " + std::to_string(count) + " numbers, not " + type_name(n));
      if (a->size() != count)
        fail(at, k + " must have " + std::to_string(count) + " numbers, not " + std::to_string(a->size()));
      for (size_t i = 0; i < count; ++i) {
        const toml::node& e = *a->get(i);
        if (!is_number(e))
          fail(at, k + "[" + std::to_string(i) + "] must be a number, not " + type_name(e));
        store(base, f.offset + i * sizeof(double), number_of(e));
      }
      return;
    }
    case Kind::boolean:
      // true / false; 0 and 1 too, since the C field is an int32_t.
      if (n.is_integer() && (n.as_integer()->get() == 0 || n.as_integer()->get() == 1)) {
        store(base, f.offset, static_cast<int32_t>(n.as_integer()->get()));
        return;
      }
      if (!n.is_boolean()) fail(at, k + " must be true or false, not " + type_name(n));
      store(base, f.offset, static_cast<int32_t>(n.as_boolean()->get() ? 1 : 0));
      return;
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
  set_field(*f, &cfg, n, key, at);
}

FieldValue value_of(const Config& cfg, const Field& f) {
  switch (f.kind) {
    case Kind::i32: return FieldValue{static_cast<int64_t>(load<int32_t>(&cfg, f.offset))};
    case Kind::i64: return FieldValue{load<int64_t>(&cfg, f.offset)};
    case Kind::u64: return FieldValue{load<uint64_t>(&cfg, f.offset)};
    case Kind::f64: return FieldValue{load<double>(&cfg, f.offset)};
    case Kind::f64_array: {
      std::vector<double> v(static_cast<size_t>(f.count));
      for (size_t i = 0; i < v.size(); ++i) v[i] = load<double>(&cfg, f.offset + i * sizeof(double));
      return FieldValue{std::move(v)};
    }
    case Kind::boolean: return FieldValue{load<int32_t>(&cfg, f.offset) != 0};
    case Kind::enumeration: {
      const int32_t v = load<int32_t>(&cfg, f.offset);
      for (const Choice& c : f.choices)
        if (c.value == v) return FieldValue{c.name};
      return FieldValue{std::string("?")};
    }
  }
  return FieldValue{std::string("?")};
}

std::string double_text(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest text that reads back exactly
  std::string s(buf, r.ptr);
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

Config default_config() {
  return Config{dener::WorldConfig{}.c(), dener::TrainerConfig{}.c(), dener::RunConfig{}.c()};
}

std::vector<std::string> known_keys() {
  std::vector<std::string> keys;
  for (const Section& s : sections())
    for (const Field& f : s.fields) keys.push_back(s.name + "." + f.name);
  return keys;
}

namespace {

// A run config is a few kB; a larger file is a mistake (a checkpoint given as the config).
}  // namespace

void load_config_file(const std::string& path, Config& cfg) {
  const toml::table doc = read_toml_file(path, "config");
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
    // A value the guard refuses (a NUL, non-ASCII outside quotes) is not TOML: a bare word.
    if (!toml_guard(doc)) {
      parsed = toml::parse(std::string_view(doc), std::string_view("--set"));
      ok = parsed.size() == 1 && parsed.contains("v");
    }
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

std::optional<std::string> config_error_from_library(const std::string& msg, const std::string& origin) {
  // The library's messages name the field: "dener_world_config_validate: world config:
  // n_pursuers = 0 is outside [1, 10000]", "dener_trainer_create: trainer config: batch_size = 0
  // is outside [1, 1048576]", "run config: eval_episodes = -1 ...". Say which key that is (and
  // call a run field by its key: "episodes = -1" for eval.episodes).
  for (const char* marker : {"world config: ", "trainer config: ", "run config: "}) {
    const size_t at = msg.find(marker);
    if (at == std::string::npos) continue;
    std::string detail = msg.substr(at + std::strlen(marker));
    const std::string field = detail.substr(0, detail.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_"));
    std::string_view table = marker[0] == 'w' ? "world" : "train";
    std::string_view key = field;
    if (marker[0] == 'r') {
      std::tie(table, key) = run_key(field);
      detail = std::string(key) + detail.substr(field.size());
    }
    const Section* s = find_section(table);
    if (s && find_field(*s, key))
      return "config: " + origin + ": invalid value of key '" + std::string(table) + "." + std::string(key) +
             "': " + detail;
  }
  return std::nullopt;
}

void validate_config(const Config& cfg, const std::string& origin) {
  try {
    dener::WorldConfig(cfg.world).validate();
    dener::TrainerConfig(cfg.trainer).validate();
    dener::RunConfig(cfg.run).validate();
  } catch (const dener::Error& e) {
    if (auto named = config_error_from_library(e.what(), origin)) throw UsageError(*named);
    throw UsageError("config: " + origin + ": " + e.what());
  }
}

void for_each_world_field(const dener_world_config& cfg,
                          const std::function<void(std::string_view, const FieldValue&)>& fn) {
  Config c{};
  c.world = cfg;
  for (const Field& f : find_section("world")->fields) fn(f.name, value_of(c, f));
}

std::string world_enum_name(std::string_view key, int32_t value) {
  for (const Field& f : find_section("world")->fields) {
    if (key != f.name) continue;
    for (const Choice& c : f.choices)
      if (c.value == value) return c.name;
  }
  return "?";
}

std::string toml_text(const FieldValue& v) {
  struct Visitor {
    std::string operator()(int64_t x) const { return std::to_string(x); }
    std::string operator()(uint64_t x) const {
      const std::string s = std::to_string(x);
      return x > static_cast<uint64_t>(std::numeric_limits<int64_t>::max()) ? "\"" + s + "\"" : s;
    }
    std::string operator()(double x) const { return double_text(x); }
    std::string operator()(const std::string& x) const { return "\"" + x + "\""; }  // enum names: no escapes
    std::string operator()(const std::vector<double>& x) const {
      std::string s = "[";
      for (size_t i = 0; i < x.size(); ++i) s += (i ? ", " : "") + double_text(x[i]);
      return s + "]";
    }
    std::string operator()(bool x) const { return x ? "true" : "false"; }
  };
  return std::visit(Visitor{}, v);
}

std::string first_library_difference(const Config& a, const Config& b, const std::string& b_name) {
  for (const Section& s : sections()) {
    for (const Field& f : s.fields) {
      if (f.run_field) continue;
      const FieldValue va = value_of(a, f), vb = value_of(b, f);
      if (va != vb)
        return s.name + "." + f.name + " = " + toml_text(va) + " (" + b_name + " has " + toml_text(vb) + ")";
    }
  }
  return "";
}

}  // namespace dener_cli
