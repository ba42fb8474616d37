#pragma once

namespace dener::core {
// The library version; capi's DENER_VERSION must equal it (a test checks).
inline constexpr const char* kVersion = "0.2.0";
// The ABI major (DENER_ABI_VERSION; capi checks that they agree), written into run.json and
// eval.json.
inline constexpr int kAbiVersion = 2;
}  // namespace dener::core
