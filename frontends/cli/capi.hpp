// A tiny local helper over the C ABI for the dener program: status checks that throw with
// dener_last_error(), and RAII owners for the handles. The CLI uses only dener.h (front ends
// use only the C ABI); bindings/cpp's dener.hpp can take its place.
#pragma once

#include <dener/dener.h>

#include <memory>
#include <stdexcept>
#include <string>

namespace dener_cli {

// A failure of the library at run time (exit status 1).
class RuntimeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Bad input from the user: options, config files, --set (exit status 2).
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws RuntimeError("<what>: <dener_last_error()>") unless status is DENER_OK.
inline void check(dener_status status, const char* what) {
  if (status == DENER_OK) return;
  std::string msg = dener_last_error();
  if (msg.empty()) msg = dener_status_name(status);
  throw RuntimeError(std::string(what) + ": " + msg);
}

struct WorldDeleter {
  void operator()(dener_world* w) const { dener_world_destroy(w); }
};
struct VecEnvDeleter {
  void operator()(dener_vecenv* e) const { dener_vecenv_destroy(e); }
};
struct TrainerDeleter {
  void operator()(dener_trainer* t) const { dener_trainer_destroy(t); }
};
struct PolicyDeleter {
  void operator()(dener_policy* p) const { dener_policy_destroy(p); }
};
struct RunDeleter {
  void operator()(dener_run* r) const { dener_run_destroy(r); }
};
using WorldPtr = std::unique_ptr<dener_world, WorldDeleter>;
using VecEnvPtr = std::unique_ptr<dener_vecenv, VecEnvDeleter>;
using TrainerPtr = std::unique_ptr<dener_trainer, TrainerDeleter>;
using PolicyPtr = std::unique_ptr<dener_policy, PolicyDeleter>;
using RunPtr = std::unique_ptr<dener_run, RunDeleter>;

inline dener_world_config default_world_config() {
  dener_world_config cfg{};
  check(dener_world_config_default(&cfg, sizeof cfg), "dener_world_config_default");
  return cfg;
}

inline dener_trainer_config default_trainer_config() {
  dener_trainer_config cfg{};
  check(dener_trainer_config_default(&cfg, sizeof cfg), "dener_trainer_config_default");
  return cfg;
}

inline WorldPtr make_world(const dener_world_config& cfg) {
  dener_world* w = nullptr;
  check(dener_world_create(&cfg, &w), "dener_world_create");
  return WorldPtr(w);
}

inline VecEnvPtr make_vecenv(const dener_world_config& wcfg, int32_t n_worlds, int32_t n_threads) {
  dener_vecenv_config vcfg{};
  check(dener_vecenv_config_default(&vcfg, sizeof vcfg), "dener_vecenv_config_default");
  vcfg.n_worlds = n_worlds;
  vcfg.n_threads = n_threads;
  dener_vecenv* e = nullptr;
  check(dener_vecenv_create(&wcfg, &vcfg, &e), "dener_vecenv_create");
  return VecEnvPtr(e);
}

inline dener_world_info world_info(const dener_world* w) {
  dener_world_info info{};
  info.struct_size = sizeof info;
  check(dener_world_info_get(w, &info), "dener_world_info_get");
  return info;
}

// The configs a trainer runs with (from dener_trainer_config_get).
inline void trainer_configs(const dener_trainer* t, dener_world_config& world, dener_trainer_config& trainer) {
  world = dener_world_config{};
  world.struct_size = sizeof world;
  trainer = dener_trainer_config{};
  trainer.struct_size = sizeof trainer;
  check(dener_trainer_config_get(t, &world, &trainer), "dener_trainer_config_get");
}

struct Progress {
  int64_t episodes = 0, env_steps = 0, update_rounds = 0;
};
inline Progress trainer_progress(const dener_trainer* t) {
  Progress p;
  check(dener_trainer_progress_get(t, &p.episodes, &p.env_steps, &p.update_rounds), "dener_trainer_progress_get");
  return p;
}

// splitmix64: the CLI's own PRNG (never std::*_distribution, whose output differs between
// standard libraries).
class SplitMix64 {
 public:
  explicit SplitMix64(uint64_t seed) : state_(seed) {}
  uint64_t next() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [lo, hi) with 53 random bits.
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * (static_cast<double>(next() >> 11) * 0x1.0p-53);
  }

 private:
  uint64_t state_;
};

}  // namespace dener_cli
