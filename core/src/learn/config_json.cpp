// JSON of the config structs, row by row from their tables (field.hpp).
#include "dener/core/learn/config_json.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>

#include "dener/core/error.hpp"
#include "dener/core/version.hpp"

namespace dener::core::learn {
namespace {

using nlohmann::json;

// ----- writing -------------------------------------------------------------------------------

template <class T>
void put(json& j, const char* key, const T& v, Names names) {
  if constexpr (std::is_enum_v<T>) {
    const auto i = static_cast<size_t>(v);
    j[key] = i < names.size() ? json(names[i]) : json(static_cast<int64_t>(i));
  } else if constexpr (std::is_same_v<T, uint64_t>) {
    j[key] = std::to_string(v);  // as text: JSON numbers lose 64-bit integers
  } else {
    j[key] = v;
  }
}

#define DENER_FIELD_PUT(type, name, def, lo, hi, range, names, doc) put(j, #name, c.name, names);

// ----- reading -------------------------------------------------------------------------------

class Reader {
 public:
  Reader(const std::string& text, const std::string& source, const std::string& written_by)
      : source_(source), written_by_(written_by) {
    try {
      j_ = json::parse(text);
    } catch (const json::exception& e) {
      fail(Errc::format, source_ + ": config is not valid JSON: " + e.what());
    }
    if (!j_.is_object()) fail(Errc::format, source_ + ": config is not a JSON object");
  }

  // Reads j[key] into out if the file has the key; a missing key keeps out's default.
  template <class T>
  void get(const char* key, T& out, Names names) const {
    const auto it = j_.find(key);
    if (it == j_.end()) return;
    try {
      if constexpr (std::is_enum_v<T>) {
        const std::string s = it->get<std::string>();
        const auto at = std::find(names.begin(), names.end(), s);
        if (at == names.end()) fail(Errc::format, source_ + ": config key '" + key + "' has unknown value '" + s + "'");
        out = static_cast<T>(at - names.begin());
      } else if constexpr (std::is_same_v<T, uint64_t>) {
        out = parse_u64(key, it->get<std::string>());
      } else {
        out = it->get<T>();
      }
    } catch (const json::exception&) {
      fail(Errc::format, source_ + ": config key '" + key + "' has the wrong type");
    }
  }

  // Refuses keys outside `known`: a file from a newer dener whose fields this one cannot honour.
  void refuse_unknown(std::initializer_list<const char*> known) const {
    for (const auto& item : j_.items()) {
      const std::string& key = item.key();
      if (std::none_of(known.begin(), known.end(), [&](const char* k) { return key == k; }))
        fail(Errc::format, source_ + ": config key '" + key + "' is not known to dener " + kVersion + " (the file was written by dener " +
                               (written_by_.empty() ? std::string("of an unknown version") : written_by_) +
                               "; a newer dener reads it)");
    }
  }

  template <class Cfg>
  Cfg validated(const Cfg& c) const {
    try {
      validate(c);
    } catch (const Error& e) {
      fail(Errc::format, source_ + ": " + e.what());
    }
    return c;
  }

 private:
  uint64_t parse_u64(const char* key, const std::string& s) const {
    try {
      size_t used = 0;
      const unsigned long long v = std::stoull(s, &used);
      if (used != s.size() || s.empty() || s[0] == '-') throw std::invalid_argument(s);
      return v;
    } catch (const std::exception&) {
      fail(Errc::format, source_ + ": config key '" + key + "' is not an unsigned integer: '" + s + "'");
    }
  }

  std::string source_, written_by_;
  json j_;
};

#define DENER_FIELD_GET(type, name, def, lo, hi, range, names, doc) r.get(#name, c.name, names);
#define DENER_FIELD_KEY(type, name, def, lo, hi, range, names, doc) #name,

}  // namespace

std::string to_json(const WorldConfig& c) {
  json j;
  DENER_WORLD_FIELDS(DENER_FIELD_PUT)
  return j.dump();
}

std::string to_json(const TrainerConfig& c) {
  json j;
  DENER_TRAINER_FIELDS(DENER_FIELD_PUT)
  return j.dump();
}

WorldConfig world_config_from_json(const std::string& text, const std::string& source, const std::string& written_by) {
  const Reader r(text, source, written_by);
  r.refuse_unknown({DENER_WORLD_FIELDS(DENER_FIELD_KEY)});
  WorldConfig c;
  DENER_WORLD_FIELDS(DENER_FIELD_GET)
  return r.validated(c);
}

TrainerConfig trainer_config_from_json(const std::string& text, const std::string& source,
                                       const std::string& written_by) {
  const Reader r(text, source, written_by);
  r.refuse_unknown({DENER_TRAINER_FIELDS(DENER_FIELD_KEY)});
  TrainerConfig c;
  DENER_TRAINER_FIELDS(DENER_FIELD_GET)
  return r.validated(c);
}

}  // namespace dener::core::learn
