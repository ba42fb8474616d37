// Conversions between the C ABI's structs and core's types.
#pragma once

#include "dener/core/config.hpp"
#include "guard.hpp"
#include "dener/dener.h"

namespace dener::capi {

// sizeof(dener_world_config) in ABI 1.0: the smallest struct_size accepted.
inline constexpr size_t kWorldConfigV1Size = sizeof(dener_world_config);
inline constexpr size_t kWorldInfoV1Size = sizeof(dener_world_info);
inline constexpr size_t kNetworkStatsV1Size = sizeof(dener_network_stats);
inline constexpr size_t kVecenvConfigV1Size = sizeof(dener_vecenv_config);

dener_world_config to_c(const WorldConfig& cfg);
// Reads the caller's struct (struct_size checked) and validates it; throws on error.
WorldConfig from_c(const dener_world_config* cfg);

}  // namespace dener::capi
