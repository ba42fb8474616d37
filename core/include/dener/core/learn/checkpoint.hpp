// Checkpoints and policy files: safetensors files that PyTorch and NumPy users can read
// without dener.
//
// Policy file ("dener-policy-v1"): per unit u and layer l, "actor.<u>.w<l>" (F32 [out, in],
// row-major like torch.nn.Linear.weight) and "actor.<u>.b<l>" (F32 [out]); __metadata__ holds
// "format", "dener_version", "world_config" (JSON) and "units" (JSON: agents, obs_dim, sizes).
// Checkpoint ("dener-checkpoint-v1"): the same actors plus targets, critics, Adam moments,
// counters, RNG states, the worlds' states and (optionally) the replay buffer, and
// "trainer_config". Writes are atomic. The learner writes and reads its own tensors (networks,
// optimiser state, storage: Learner::save / load through tensor_io.hpp); the counters
// ("trainer.*"), RNG states and worlds ("worlds.*") are the trainer's, written here.
#pragma once

#include <memory>
#include <string>

#include "dener/core/learn/trainer.hpp"

namespace dener::core::learn {

inline constexpr const char* kPolicyFormat = "dener-policy-v1";
inline constexpr const char* kCheckpointFormat = "dener-checkpoint-v1";

void save_checkpoint(const Trainer& trainer, const std::string& path, bool include_replay);
// `make` builds the learner the file's configs ask for (as Trainer's constructor); the learner
// then reads its own tensors.
std::unique_ptr<Trainer> load_checkpoint(const std::string& path, const LearnerFactory& make = make_learner);

void export_policy(const Trainer& trainer, const std::string& path);

}  // namespace dener::core::learn
