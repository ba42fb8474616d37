// Exported actors, for evaluation and for embedding in a control loop: act() computes one
// agent's deterministic action from its own observation and allocates nothing.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dener/core/config.hpp"
#include "dener/core/learn/mlp.hpp"

namespace dener::core::learn {

class Policy {
 public:
  // Reads a policy file or the actors of a checkpoint (Errc::format / Errc::io on failure).
  static Policy load(const std::string& path);

  const WorldConfig& world_config() const { return world_cfg_; }
  int32_t n_agents() const { return static_cast<int32_t>(unit_of_agent_.size()); }
  int32_t obs_dim(int32_t agent) const { return units_[static_cast<size_t>(unit_of_agent_[static_cast<size_t>(agent)])].obs_dim; }

  // obs: obs_dim(agent) values; action: 2 values in [-1, 1]. No heap allocation.
  void act(int32_t agent, const double* obs, double* action);

  struct Unit {
    std::vector<int32_t> agents;
    int32_t obs_dim = 0;
    MlpParams actor;
    std::vector<Vec> act;  // per-layer activations of one sample, sized at load
  };

 private:
  WorldConfig world_cfg_;
  std::vector<Unit> units_;
  std::vector<int32_t> unit_of_agent_;
};

}  // namespace dener::core::learn
