// Checkpoints and policy files: safetensors files that PyTorch and NumPy users can read
// without dener.
//
// Policy file ("dener-policy-v1"): per unit u and layer l, "actor.<u>.w<l>" (F32 [out, in],
// row-major like torch.nn.Linear.weight) and "actor.<u>.b<l>" (F32 [out]); __metadata__ holds
// "format", "dener_version", "world_config" (JSON) and "units" (JSON: agents, obs_dim, sizes).
// Checkpoint ("dener-checkpoint-v1"): the same actors plus targets, critics, Adam moments,
// counters, RNG states, the worlds' states and (optionally) the replay buffer, in the file or in
// a log of segment files next to it (storage_log.hpp), and
// "trainer_config". Writes are atomic. The learner writes and reads its own tensors (networks,
// optimiser state, storage: Learner::save / load through tensor_io.hpp); the counters
// ("trainer.*"), RNG states and worlds ("worlds.*") are the trainer's, written here.
#pragma once

#include <memory>
#include <string>

#include "dener/core/learn/storage_log.hpp"
#include "dener/core/learn/trainer.hpp"

namespace dener::core::learn {

inline constexpr const char* kPolicyFormat = "dener-policy-v1";
inline constexpr const char* kCheckpointFormat = "dener-checkpoint-v1";

// One self-contained file: the storage (replay ring) in it as tensors, or left out.
// __metadata__ "replay" is "included" or "omitted".
void save_checkpoint(const Trainer& trainer, const std::string& path, bool include_replay);
// A run's checkpoint: the storage in `log` (storage_log.hpp), to which only the rows stored
// since its previous commit are appended; __metadata__ "replay" is "log" and "replay_log" lists
// the segments. Crash-safe at every point (see storage_log.hpp). A learner whose storage is not
// records (Learner::storage_as_records) is saved as by save_checkpoint(..., true).
void save_checkpoint(const Trainer& trainer, const std::string& path, StorageLog& log);
// The log of a checkpoint at `path` for a trainer of config cfg.
StorageLog checkpoint_log(const std::string& path, const TrainerConfig& cfg);

// Any checkpoint of this or an older version (replay included, omitted or in a log next to it).
// `make` builds the learner the file's configs ask for (as Trainer's constructor); the learner
// then reads its own tensors. log (may be null) gets the file's committed log, to append to.
std::unique_ptr<Trainer> load_checkpoint(const std::string& path, const LearnerFactory& make = make_learner,
                                         StorageLog* log = nullptr);

void export_policy(const Trainer& trainer, const std::string& path);

}  // namespace dener::core::learn
