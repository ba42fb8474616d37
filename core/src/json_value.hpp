// A config field's value as JSON, the way run.json and eval.json write it (the layout of the
// TOML config files): enums by name, flags as booleans, arrays as arrays, and 64-bit integers as
// JSON numbers (nlohmann keeps them exact; policy and checkpoint files write seeds as strings
// instead, learn/config_json.cpp). Internal to core (nlohmann is not part of its interface).
#pragma once

#include <nlohmann/json.hpp>

#include <type_traits>

#include "dener/core/field.hpp"

namespace dener::core {

template <class T>
nlohmann::ordered_json json_value(const T& v, Names names) {
  if constexpr (std::is_enum_v<T>) {
    const auto i = static_cast<size_t>(v);
    return i < names.size() ? nlohmann::ordered_json(names[i]) : nlohmann::ordered_json(static_cast<int64_t>(i));
  } else if constexpr (std::is_same_v<T, int32_t>) {
    return nlohmann::ordered_json(static_cast<int64_t>(v));
  } else {
    return nlohmann::ordered_json(v);  // bool, int64_t, uint64_t, double, Real3 (an array)
  }
}

}  // namespace dener::core
