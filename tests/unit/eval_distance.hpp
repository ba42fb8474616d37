// The pursuers' mean distance to the evader over the steps of `episodes` fixed evaluation
// episodes (World::reset_seeded(1000 + k)) with the trainer's deterministic actors: the
// measure of the "it learns" tests of every learner (test_trainer.cpp, test_mappo.cpp).
#pragma once

#include <cstdint>
#include <vector>

#include "dener/core/learn/trainer.hpp"
#include "dener/core/world.hpp"

namespace dener::test {

inline double eval_mean_distance(core::learn::Trainer& t, int episodes) {
  const core::WorldConfig wc = t.world_config();
  core::World w(wc);
  const int32_t na = w.n_agents(), stride = w.obs_stride();
  std::vector<double> obs(static_cast<size_t>(na * stride)), act(static_cast<size_t>(2 * na));
  double sum = 0.0;
  int64_t n = 0;
  for (int k = 0; k < episodes; ++k) {
    w.reset_seeded(1000 + static_cast<uint64_t>(k));
    for (int s = 0; s < wc.episode_length; ++s) {
      w.observe(obs.data(), stride);
      t.act(obs.data(), act.data(), false);
      w.step(act.data());
      sum += core::learn::step_stats(w).dist_mean;
      ++n;
    }
  }
  return sum / static_cast<double>(n);
}

}  // namespace dener::test
