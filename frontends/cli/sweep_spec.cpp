#include "sweep_spec.hpp"

#include <algorithm>
#include <filesystem>
#include <set>
#include <sstream>
#include <tuple>

#include "config_file.hpp"
#include "errors.hpp"
#include "toml_file.hpp"

namespace dener_cli {
namespace {

namespace fs = std::filesystem;

struct Entry {
  std::string key;
  const toml::node* node;
  toml::source_position at;
};

[[noreturn]] void fail(const std::string& at, const std::string& msg) { throw UsageError("sweep spec: " + at + ": " + msg); }

// The keys of a table as "a.b" paths, dotted and quoted keys alike ("world.protocol" = [...]
// and world.protocol = [...], or a [axes.world] table), in the file's order.
void flatten(const toml::table& t, const std::string& prefix, std::vector<Entry>& out) {
  for (auto&& [k, node] : t) {
    const std::string key = prefix + std::string(k.str());
    if (const toml::table* sub = node.as_table())
      flatten(*sub, key + ".", out);
    else
      out.push_back(Entry{key, &node, k.source().begin});
  }
}

std::vector<Entry> entries_of(const toml::table& t) {
  std::vector<Entry> e;
  flatten(t, "", e);
  std::stable_sort(e.begin(), e.end(), [](const Entry& a, const Entry& b) {
    return std::tie(a.at.line, a.at.column) < std::tie(b.at.line, b.at.column);
  });
  return e;
}

std::string toml_text_of(const toml::node& n) {
  std::ostringstream s;
  s << toml::toml_formatter(n, toml::format_flags::none);
  return s.str();
}

// A value for a point's name and folder: strings without their quotes.
std::string short_text(const toml::node& n) {
  if (const auto* s = n.as_string()) return std::string(s->get());
  return toml_text_of(n);
}

std::string folder_safe(const std::string& s) {
  std::string out;
  for (char c : s) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-') ? c : '_';
  return out.substr(0, 40);
}

std::string last_part(const std::string& key) { return key.substr(key.rfind('.') + 1); }

}  // namespace

SweepSpec read_sweep_spec(const std::string& path) {
  const toml::table doc = read_toml_file(path, "sweep spec");
  SweepSpec spec;
  std::error_code ec;
  spec.spec_path = fs::absolute(path, ec).lexically_normal().string();
  const toml::table* axes = nullptr;
  const toml::table* set = nullptr;
  for (auto&& [k, node] : doc) {
    const std::string key(k.str()), at = toml_where(path, node.source());
    if (key == "base") {
      const auto* s = node.as_string();
      if (!s) fail(at, "'base' must be a string: the path of a run config");
      fs::path base(s->get());
      if (base.is_relative()) base = fs::path(spec.spec_path).parent_path() / base;
      spec.base = base.lexically_normal().string();
    } else if (key == "axes" || key == "set") {
      const toml::table* t = node.as_table();
      if (!t) fail(at, "'" + key + "' must be a table ([" + key + "])");
      (key == "axes" ? axes : set) = t;
    } else if (key != "description") {
      fail(at, "unknown key '" + key + "' (a spec has base, [axes], [set] and description)");
    }
  }
  if (spec.base.empty()) fail(path, "no 'base': the run config every point starts from");
  if (!fs::is_regular_file(spec.base, ec)) fail(path, "base '" + spec.base + "' is not a file");

  // Per axis and value: its overrides ("key=value") and the name points show for it.
  std::vector<std::vector<std::vector<std::string>>> axis_overrides;
  std::vector<std::vector<std::string>> axis_names;
  std::set<std::string> axis_set;
  if (axes)
    for (const Entry& e : entries_of(*axes)) {
      const std::string at = toml_where(path, e.node->source());
      const toml::array* a = e.node->as_array();
      if (!a || a->empty()) fail(at, "axis '" + e.key + "' must be a non-empty array of values");
      const bool grouped = a->front().is_table();
      spec.axis_keys.push_back(e.key);
      std::vector<std::string> texts, names;
      std::vector<std::vector<std::string>> overrides;
      for (size_t k = 0; k < a->size(); ++k) {
        const toml::node& v = *a->get(k);
        if (v.is_table() != grouped)
          fail(at, "axis '" + e.key + "' mixes tables and values: a grouped axis is a list of tables of keys");
        std::vector<std::string> o;
        std::string name;
        if (grouped) {
          // A grouped axis: each value is a table of keys set together ({ name = "10m",
          // "world.arena_half_size" = 5.0, "world.episode_length" = 125 }); `name` names it.
          for (const Entry& g : entries_of(*v.as_table())) {
            if (g.key == "name") {
              if (!g.node->is_string()) fail(at, "axis '" + e.key + "': 'name' must be a string");
              name = std::string(g.node->as_string()->get());
              continue;
            }
            if (axis_set.count(g.key)) fail(at, "'" + g.key + "' is set by two axes");
            o.push_back(g.key + "=" + toml_text_of(*g.node));
          }
          if (o.empty()) fail(at, "axis '" + e.key + "': value " + std::to_string(k) + " sets no key");
          if (name.empty()) name = std::to_string(k);
        } else {
          if (axis_set.count(e.key)) fail(at, "'" + e.key + "' is set by two axes");
          o.push_back(e.key + "=" + toml_text_of(v));
          name = short_text(v);
        }
        const std::string text = grouped ? name : toml_text_of(v);
        if (std::find(texts.begin(), texts.end(), text) != texts.end())
          fail(at, "axis '" + e.key + "' lists " + (grouped ? "the name '" + text + "'" : text) + " twice");
        texts.push_back(text);
        names.push_back(name);
        overrides.push_back(std::move(o));
      }
      for (const auto& o : overrides)
        for (const std::string& kv : o) axis_set.insert(kv.substr(0, kv.find('=')));
      spec.axis_values.push_back(std::move(texts));
      axis_names.push_back(std::move(names));
      axis_overrides.push_back(std::move(overrides));
    }
  if (set)
    for (const Entry& e : entries_of(*set)) {
      if (axis_set.count(e.key))
        fail(toml_where(path, e.node->source()), "'" + e.key + "' is both an axis and in [set]");
      spec.set.push_back(e.key + "=" + toml_text_of(*e.node));
    }

  // Every combination, the last axis fastest.
  int64_t n = 1;
  for (const auto& v : spec.axis_values) n *= static_cast<int64_t>(v.size());
  if (n > 100000) fail(path, std::to_string(n) + " points: more than 100,000");
  const int width = std::max<int>(3, static_cast<int>(std::to_string(n - 1).size()));
  for (int64_t i = 0; i < n; ++i) {
    SweepPoint p;
    p.index = i;
    p.overrides = spec.set;
    std::string folder;
    int64_t rest = i;
    std::vector<size_t> pick(spec.axis_keys.size());
    for (size_t a = spec.axis_keys.size(); a-- > 0;) {
      pick[a] = static_cast<size_t>(rest % static_cast<int64_t>(spec.axis_values[a].size()));
      rest /= static_cast<int64_t>(spec.axis_values[a].size());
    }
    for (size_t a = 0; a < spec.axis_keys.size(); ++a) {
      const std::string& shown = axis_names[a][pick[a]];
      p.values.push_back(spec.axis_values[a][pick[a]]);
      for (const std::string& o : axis_overrides[a][pick[a]]) p.overrides.push_back(o);
      p.name += (a ? " " : "") + last_part(spec.axis_keys[a]) + "=" + shown;
      folder += (a ? "_" : "") + folder_safe(last_part(spec.axis_keys[a]) + "-" + shown);
    }
    std::string number = std::to_string(i);
    number.insert(0, static_cast<size_t>(std::max(0, width - static_cast<int>(number.size()))), '0');
    p.dir = "points/" + number + (folder.empty() ? "" : "-" + folder);
    if (p.name.empty()) p.name = "the base config";
    // The point's config, checked as `dener train` will build it.
    try {
      Config cfg = default_config();
      load_config_file(spec.base, cfg);
      for (const std::string& o : p.overrides) apply_override(o, cfg);
      validate_config(cfg, spec.base + " with point " + std::to_string(i) + " (" + p.name + ")");
    } catch (const UsageError& e) {
      fail(path, "point " + std::to_string(i) + " (" + p.name + "): " + e.what());
    }
    spec.points.push_back(std::move(p));
  }
  return spec;
}

}  // namespace dener_cli
