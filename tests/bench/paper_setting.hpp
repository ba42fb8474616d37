// The paper's setting for the benchmarks that measure at its scale: 10 pursuers, 1 evader and
// 3 obstacles with simple_tag's (mpe) observations; the rest is the library's defaults.
#pragma once

#include "dener/core/config.hpp"

namespace dener::bench {

inline core::WorldConfig paper_world() {
  core::WorldConfig w;
  w.n_pursuers = 10;
  w.n_evaders = 1;
  w.n_obstacles = 3;
  w.obs_mode = core::ObsMode::mpe;
  return w;
}

}  // namespace dener::bench
