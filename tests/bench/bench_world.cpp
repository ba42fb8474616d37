// World and vector-environment throughput through the C ABI (dener.h), the figures of issue 2
// item 9. Items are env steps (one step of one world) or agent-steps (BM_WorldStepPerAgent).
// The design yardstick: >= 800,000 env steps/s per core for 10 pursuers + 1 evader + 3
// obstacles, 1000x the original Python MPE (~800 steps/s on this machine); the per-agent cost
// must stay flat from N = 100 to 10,000 (the world uses grids above 64 entities).
// `dener bench` prints the same loops for users without Google Benchmark.
#include <benchmark/benchmark.h>
#include <dener/dener.h>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

namespace {

void check(benchmark::State& state, dener_status s, const char* what) {
  if (s != DENER_OK) state.SkipWithError((std::string(what) + ": " + dener_last_error()).c_str());
}

// splitmix64 commands in [-1, 1]: a few sets, cycled, so the loop times the world, not a PRNG.
std::vector<std::vector<double>> random_actions(size_t per_step, uint64_t seed) {
  std::vector<std::vector<double>> sets(8, std::vector<double>(per_step));
  uint64_t s = seed;
  for (auto& set : sets) {
    for (double& x : set) {
      uint64_t z = (s += 0x9E3779B97F4A7C15ull);
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
      z ^= z >> 31;
      x = -1.0 + 2.0 * (static_cast<double>(z >> 11) * 0x1.0p-53);
    }
  }
  return sets;
}

// 10 pursuers + 1 evader + 3 obstacles in 2 m x 2 m (simple_tag's bodies and physics).
//   setting 0, "mpe":   what the original Python MPE computes: mpe observation, MPE's
//                       unshaped reward, no network (the 800 steps/s yardstick's work)
//   setting 1, "paper": examples/configs/paper_2m_knn.toml: mpe observation, Table I reward,
//                       kNN (k = 2) network and R^NP (walks, 3 hops) every step
dener_world_config paper_config(int64_t setting) {
  dener_world_config cfg{};
  dener_world_config_default(&cfg, sizeof cfg);
  cfg.n_pursuers = 10;
  cfg.n_evaders = 1;
  cfg.n_obstacles = 3;
  cfg.obs_mode = DENER_OBS_MPE;
  if (setting == 0) {
    cfg.reward_mode = DENER_REWARD_MPE;
    cfg.protocol = DENER_PROTOCOL_NONE;
  } else {
    cfg.reward_mode = DENER_REWARD_DENER;
    cfg.protocol = DENER_PROTOCOL_KNN;
    cfg.knn_k = 2;
  }
  return cfg;
}

const char* setting_label(int64_t setting) {
  return setting == 0 ? "mpe: mpe obs+reward, no network" : "paper: mpe obs, DeNeR reward, kNN k=2";
}

// One world: step + observe + rewards per iteration, reset at the episode length.
void run_world(benchmark::State& state, const dener_world_config& cfg, int64_t items_per_step) {
  dener_world* w = nullptr;
  check(state, dener_world_create(&cfg, &w), "dener_world_create");
  if (!w) return;
  dener_world_info info{};
  info.struct_size = sizeof info;
  check(state, dener_world_info_get(w, &info), "dener_world_info_get");
  const auto actions = random_actions(static_cast<size_t>(info.n_agents) * 2, 1);
  std::vector<double> obs(static_cast<size_t>(info.n_agents) * info.obs_stride);
  std::vector<double> rewards(static_cast<size_t>(info.n_agents));
  size_t i = 0;
  int32_t t = 0;
  for (auto _ : state) {
    const std::vector<double>& u = actions[i++ % actions.size()];
    dener_status s = dener_world_step(w, u.data(), u.size());
    s |= dener_world_observe(w, obs.data(), obs.size());
    s |= dener_world_rewards_get(w, rewards.data(), rewards.size());
    if (++t == info.episode_length) {
      t = 0;
      s |= dener_world_reset(w);
    }
    if (s != DENER_OK) {
      state.SkipWithError(dener_last_error());
      break;
    }
    benchmark::DoNotOptimize(obs.data());
    benchmark::DoNotOptimize(rewards.data());
  }
  state.SetItemsProcessed(state.iterations() * items_per_step);
  dener_world_destroy(w);
}

// 10 pursuers + 1 evader + 3 obstacles, one world, one thread. Items: env steps.
void BM_WorldStep(benchmark::State& state) {
  run_world(state, paper_config(state.range(0)), 1);
  state.SetLabel(setting_label(state.range(0)));
}
BENCHMARK(BM_WorldStep)->ArgName("setting")->Arg(0)->Arg(1);

// A vecenv of n_worlds worlds of 10+1+3 on n_threads threads of its pool, with its action sets
// and output buffers (observations, rewards, terms, done; auto-reset), as the vecenv
// benchmarks step it. env is null (and the benchmark skipped) if it could not be made.
struct BenchVecEnv {
  dener_vecenv* env = nullptr;
  size_t n_worlds = 0;
  std::vector<std::vector<double>> actions;
  std::vector<double> obs, rewards, terms;
  std::vector<uint8_t> done;

  BenchVecEnv(benchmark::State& state, int64_t setting, int32_t worlds, int32_t n_threads, uint64_t action_seed) {
    const dener_world_config cfg = paper_config(setting);
    dener_vecenv_config vcfg{};
    dener_vecenv_config_default(&vcfg, sizeof vcfg);
    vcfg.n_worlds = worlds;
    vcfg.n_threads = n_threads;
    check(state, dener_vecenv_create(&cfg, &vcfg, &env), "dener_vecenv_create");
    if (!env) return;
    dener_world_info info{};
    info.struct_size = sizeof info;
    int32_t b = 0;
    check(state, dener_vecenv_info_get(env, &info, &b), "dener_vecenv_info_get");
    n_worlds = static_cast<size_t>(b);
    const size_t na = static_cast<size_t>(info.n_agents);
    actions = random_actions(n_worlds * na * 2, action_seed);
    obs.resize(n_worlds * na * info.obs_stride);
    rewards.resize(n_worlds * na);
    terms.resize(n_worlds * na * DENER_TERM_COUNT);
    done.resize(n_worlds);
    check(state, dener_vecenv_reset(env, 0, obs.data(), obs.size()), "dener_vecenv_reset");
  }
  ~BenchVecEnv() { dener_vecenv_destroy(env); }
  BenchVecEnv(const BenchVecEnv&) = delete;
  BenchVecEnv& operator=(const BenchVecEnv&) = delete;

  // One step with action set i (cycled).
  dener_status step(size_t i) {
    const std::vector<double>& u = actions[i % actions.size()];
    return dener_vecenv_step(env, u.data(), u.size(), obs.data(), obs.size(), rewards.data(), rewards.size(),
                             terms.data(), terms.size(), done.data(), done.size(), nullptr, 0);
  }
};

// n_worlds worlds per call on n_threads threads of the vecenv's pool. Items: env steps
// (n_worlds per call).
void step_vecenv(benchmark::State& state, int64_t setting, int32_t n_worlds, int32_t n_threads) {
  BenchVecEnv v(state, setting, n_worlds, n_threads, 2);
  if (!v.env) return;
  size_t i = 0;
  for (auto _ : state) {
    if (v.step(i++) != DENER_OK) {
      state.SkipWithError(dener_last_error());
      break;
    }
    benchmark::DoNotOptimize(v.obs.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(v.n_worlds));
  state.SetLabel(setting_label(setting));
}

// B = 256 worlds on a pool of 1 or 2 threads.
void BM_VecEnvStep(benchmark::State& state) {
  step_vecenv(state, state.range(1), 256, static_cast<int32_t>(state.range(0)));
}
// Real time: the work runs on the pool's threads, not only on the calling one.
BENCHMARK(BM_VecEnvStep)->ArgNames({"threads", "setting"})->ArgsProduct({{1, 2}, {0, 1}})->UseRealTime();

// The ceiling BM_VecEnvStep/threads:2 is measured against: the same 256 worlds as two
// independent vecenvs of 128, one per benchmark thread, each on its own calling thread (no pool,
// nothing shared, no hand-off). On this shared VM the two cores are not always equally fast
// (two single-thread processes at once ran 127 and 170-180 µs a step in one minute), so the
// pool's own efficiency is BM_VecEnvStep/threads:2 over this, taken in the same run.
void BM_VecEnvStepApart(benchmark::State& state) { step_vecenv(state, state.range(0), 128, 1); }
BENCHMARK(BM_VecEnvStepApart)->ArgName("setting")->Arg(0)->Arg(1)->Threads(2)->UseRealTime();

// What a synchronous step of those 256 worlds on two threads can reach: the same two independent
// 128-world vecenvs as BM_VecEnvStepApart, each with its own outputs and on its own thread, but
// stepped in lockstep, each step ending when both have finished (a spin barrier), as
// BM_VecEnvStep/threads:2's does. Apart lets each thread run ahead; when the two cores slow each
// other down while both work (some minutes on this VM), the lockstep pair loses as much as the
// pool's step. Items: env steps (256 per iteration).
void BM_VecEnvStepLockstep(benchmark::State& state) {
  BenchVecEnv half0(state, state.range(0), 128, 1, 2), half1(state, state.range(0), 128, 1, 3);
  if (!half0.env || !half1.env) return;
  // Step i starts when `started` reaches i; the helper counts its finished steps in `finished`.
  std::atomic<int64_t> started{0}, finished{0};
  std::atomic<bool> stop{false}, failed{false};
  std::thread helper([&] {
    for (int64_t i = 1;; ++i) {
      while (started.load(std::memory_order_acquire) < i)
        if (stop.load(std::memory_order_relaxed)) return;
      if (half1.step(static_cast<size_t>(i)) != DENER_OK) failed.store(true);
      finished.store(i, std::memory_order_release);
    }
  });
  int64_t i = 0;
  for (auto _ : state) {
    started.store(++i, std::memory_order_release);
    const dener_status s = half0.step(static_cast<size_t>(i));
    while (finished.load(std::memory_order_acquire) < i) {
    }
    if (s != DENER_OK || failed.load()) {
      state.SkipWithError(dener_last_error());
      break;
    }
    benchmark::DoNotOptimize(half0.obs.data());
  }
  stop.store(true);
  helper.join();
  state.SetItemsProcessed(state.iterations() * 256);
  state.SetLabel(setting_label(state.range(0)));
}
BENCHMARK(BM_VecEnvStepLockstep)->ArgName("setting")->Arg(0)->Arg(1)->UseRealTime();

// N pursuers + 1 evader + 3 obstacles at constant density (L = 50 sqrt(N / 10000): 10,000
// agents in 100 m x 100 m), local observations, no network. Items: agent-steps, so the
// per-agent cost is the reciprocal of items/s and must stay flat as N grows.
void BM_WorldStepPerAgent(benchmark::State& state) {
  const int32_t n = static_cast<int32_t>(state.range(0));
  dener_world_config cfg = paper_config(1);
  cfg.n_pursuers = n;
  cfg.arena_half_size = 50.0 * std::sqrt(n / 10000.0);
  cfg.obs_mode = DENER_OBS_LOCAL;
  cfg.protocol = DENER_PROTOCOL_NONE;  // DeNeR reward without R^NP
  run_world(state, cfg, n + cfg.n_evaders);
}
BENCHMARK(BM_WorldStepPerAgent)->ArgName("N")->Arg(100)->Arg(1000)->Arg(10000);

}  // namespace
