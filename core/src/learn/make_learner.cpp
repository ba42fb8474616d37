// The one place that knows every learner: TrainerConfig::algorithm picks the implementation.
#include <string>

#include "dener/core/error.hpp"
#include "dener/core/learn/learner.hpp"
#include "dener/core/learn/maddpg/maddpg_learner.hpp"
#include "dener/core/learn/mappo/mappo_learner.hpp"

namespace dener::core::learn {

std::unique_ptr<Learner> make_learner(const AgentLayout& layout, const TrainerConfig& cfg) {
  switch (cfg.algorithm) {
    case Algorithm::maddpg:
      return std::make_unique<maddpg::MaddpgLearner>(layout, cfg);
    case Algorithm::mappo:
      return std::make_unique<mappo::MappoLearner>(layout, cfg);
  }
  invalid("algorithm = " + std::to_string(static_cast<int32_t>(cfg.algorithm)) + " is not a known algorithm");
}

void add_mlp_specs(std::vector<TensorSpec>& out, const std::string& prefix, const std::vector<int32_t>& sizes) {
  for (size_t l = 0; l + 1 < sizes.size(); ++l) {
    out.push_back({prefix + ".w" + std::to_string(l), Dtype::F32, {sizes[l + 1], sizes[l]}});
    out.push_back({prefix + ".b" + std::to_string(l), Dtype::F32, {sizes[l + 1]}});
  }
}

std::vector<TensorSpec> learner_tensors(const AgentLayout& layout, const TrainerConfig& cfg) {
  switch (cfg.algorithm) {
    case Algorithm::maddpg:
      return maddpg::MaddpgLearner::tensors(layout, cfg);
    case Algorithm::mappo:
      return mappo::MappoLearner::tensors(layout, cfg);
  }
  invalid("algorithm = " + std::to_string(static_cast<int32_t>(cfg.algorithm)) + " is not a known algorithm");
}

}  // namespace dener::core::learn
