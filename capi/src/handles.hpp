// The opaque handle types behind dener.h.
#pragma once

#include <memory>
#include <vector>

#include "dener/core/learn/policy.hpp"
#include "dener/core/learn/trainer.hpp"
#include "dener/core/run/run.hpp"
#include "dener/core/vecenv.hpp"
#include "dener/core/world.hpp"
#include "dener/dener.h"

// A world the caller owns, or one borrowed from a vecenv (destroying that one does nothing).
struct dener_world {
  explicit dener_world(std::unique_ptr<dener::core::World> w) : owned(std::move(w)), ptr(owned.get()) {}
  explicit dener_world(dener::core::World* borrowed) : ptr(borrowed), is_borrowed(true) {}

  dener::core::World& get() { return *ptr; }
  const dener::core::World& get() const { return *ptr; }

  std::unique_ptr<dener::core::World> owned;
  dener::core::World* ptr;
  bool is_borrowed = false;
};

struct dener_vecenv {
  explicit dener_vecenv(std::unique_ptr<dener::core::VecEnv> e) : env(std::move(e)) {
    views.reserve(static_cast<size_t>(env->n_worlds()));
    for (int32_t b = 0; b < env->n_worlds(); ++b) views.emplace_back(&env->world(b));
  }
  std::unique_ptr<dener::core::VecEnv> env;
  std::vector<dener_world> views;  // borrowed handles for dener_vecenv_world_get
};

// A trainer the caller owns, or the one a run owns and lends (dener_run_trainer_get): destroying
// that one does nothing, and training it is refused (the run trains it, keeping its files).
struct dener_trainer {
  explicit dener_trainer(std::unique_ptr<dener::core::learn::Trainer> t) : owned(std::move(t)), ptr(owned.get()) {}
  explicit dener_trainer(dener::core::learn::Trainer* borrowed) : ptr(borrowed), is_borrowed(true) {}

  std::unique_ptr<dener::core::learn::Trainer> owned;
  dener::core::learn::Trainer* ptr;
  bool is_borrowed = false;
};

// A run directory (run_api.cpp) and the view of its trainer it lends.
struct dener_run {
  explicit dener_run(std::unique_ptr<dener::core::run::Run> r) : run(std::move(r)), trainer(&run->trainer()) {}
  std::unique_ptr<dener::core::run::Run> run;
  dener_trainer trainer;
};

// Exported actors (trainer_api.cpp loads them, deploy_api.cpp borrows them).
struct dener_policy {
  dener::core::learn::Policy p;
};

namespace dener::capi {
void world_info(const dener::core::World& w, dener_world_info* info);
}
