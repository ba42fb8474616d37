#pragma once

namespace dener::core {
// The library version; capi's DENER_VERSION must equal it (a test checks).
inline constexpr const char* kVersion = "0.1.0";
}  // namespace dener::core
