// `dener bench`: a few timed loops through the C ABI, so a user without Google Benchmark sees
// the figures (tests/bench/bench_world.cpp has the same loops under Google Benchmark).
// Timings are printed, never asserted.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <dener/dener.hpp>
#include <unistd.h>  // getpid: a scratch run directory of its own

#include "commands.hpp"
#include "splitmix.hpp"

namespace dener_cli {
namespace {

using Clock = std::chrono::steady_clock;

// How much longer than the other figures' `seconds` the vecenv rows and the training rows are timed:
// they vary more from one moment to the next.
constexpr double kVecEnvSeconds = 3.0, kTrainingSeconds = 2.0;

// The original Python MPE on this machine (DESIGN.md): simple_tag, 10 pursuers + 3 obstacles.
constexpr double kPythonMpeStepsPerSecond = 800.0;

// A few sets of random commands in [-1, 1], cycled so the loop times the world, not the PRNG.
struct Actions {
  Actions(size_t per_step, uint64_t seed) {
    SplitMix64 rng(seed);
    for (auto& set : sets) {
      set.resize(per_step);
      for (double& x : set) x = rng.uniform(-1.0, 1.0);
    }
  }
  const std::vector<double>& next() { return sets[i++ % sets.size()]; }
  std::vector<std::vector<double>> sets = std::vector<std::vector<double>>(8);
  size_t i = 0;
};

// Runs `chunk` until `seconds` have passed; returns the calls per second.
template <typename F>
double time_loop(double seconds, int64_t batch, F&& chunk) {
  chunk();  // warm up (first touches of the buffers, the grids' allocations)
  int64_t calls = 0;
  const auto start = Clock::now();
  double elapsed = 0.0;
  do {
    for (int64_t i = 0; i < batch; ++i) chunk();
    calls += batch;
    elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  } while (elapsed < seconds);
  return static_cast<double>(calls) / elapsed;
}

// 10 pursuers + 1 evader + 3 obstacles in 2 m x 2 m. `mpe`: what the original Python MPE
// computes (mpe observation, MPE's unshaped reward, no network), the yardstick's work. `paper`:
// paper_2m_knn.toml (Table I reward, kNN k = 2 network and R^NP every step).
dener::WorldConfig paper_world(bool networked) {
  dener::WorldConfig cfg;
  cfg->n_pursuers = 10;
  cfg->n_evaders = 1;
  cfg->n_obstacles = 3;
  cfg->obs_mode = DENER_OBS_MPE;
  cfg->reward_mode = networked ? DENER_REWARD_DENER : DENER_REWARD_MPE;
  cfg->protocol = networked ? DENER_PROTOCOL_KNN : DENER_PROTOCOL_NONE;
  cfg->knn_k = 2;
  return cfg;
}

// One world: step + observe + rewards, reset at the episode length.
double world_steps_per_second(const dener::WorldConfig& cfg, double seconds) {
  dener::World w(cfg);
  const dener_world_info info = w.info();
  Actions actions(static_cast<size_t>(info.n_agents) * 2, 1);
  std::vector<double> obs(static_cast<size_t>(info.n_agents) * info.obs_stride);
  std::vector<double> rewards(static_cast<size_t>(info.n_agents));
  int32_t t = 0;
  const int64_t batch = std::max<int64_t>(1, 20000 / info.n_agents);
  return time_loop(seconds, batch, [&] {
    w.step(actions.next());
    w.observe(obs);
    w.rewards(rewards);
    if (++t == info.episode_length) {
      t = 0;
      w.reset();
    }
  });
}

// B worlds stepped in a loop (observations, rewards, terms, done; auto-reset), to be timed in
// slices: one vecenv kept across them, so each slice times the step, not the creation.
class VecEnvLoop {
 public:
  VecEnvLoop(const dener::WorldConfig& cfg, int32_t n_worlds, int32_t n_threads)
      : env_(cfg, dener::VecEnvConfig{}
                      .set(&dener_vecenv_config::n_worlds, n_worlds)
                      .set(&dener_vecenv_config::n_threads, n_threads)),
        info_(env_.info()),
        actions_(worlds() * agents() * 2, 2),
        obs_(worlds() * agents() * static_cast<size_t>(info_.obs_stride)),
        rewards_(worlds() * agents()),
        terms_(worlds() * agents() * DENER_TERM_COUNT),
        done_(worlds()) {
    env_.reset(cfg->seed, obs_);
  }
  // Steps for `seconds` (after one warm-up step: the other loops ran in between); env steps/s.
  double steps_per_second(double seconds) {
    const dener::StepOutputs out{.obs = obs_, .rewards = rewards_, .terms = terms_, .done = done_};
    return time_loop(seconds, 20, [&] { env_.step(actions_.next(), out); }) * static_cast<double>(worlds());
  }

 private:
  size_t worlds() const { return static_cast<size_t>(env_.n_worlds()); }
  size_t agents() const { return static_cast<size_t>(info_.n_agents); }

  dener::VecEnv env_;
  dener_world_info info_;
  Actions actions_;
  std::vector<double> obs_, rewards_, terms_;
  std::vector<uint8_t> done_;
};

// The vecenv's 2-thread scaling, B = kWorlds: one thread, two threads, and their ceiling in the same
// moments, the same worlds as two independent vecenvs of half as many stepped at once, each on its
// own thread (no pool, nothing shared, no barrier). On a shared VM what two busy cores deliver
// changes from one second to the next (two single-thread processes, one per core, have given
// anything from 2.0x to 1.3x one core's rate within a minute), so the three are interleaved in
// rounds of short slices and each round's ratios are taken within it.
struct VecEnvScaling {
  static constexpr int kRounds = 10;
  static constexpr int32_t kWorlds = 256;
  std::vector<double> one, two, apart;  // env steps/s, one per round
};
// `seconds`: each row's time, over all rounds.
VecEnvScaling vecenv_scaling(const dener::WorldConfig& cfg, double seconds) {
  constexpr int32_t B = VecEnvScaling::kWorlds;
  VecEnvLoop one(cfg, B, 1), two(cfg, B, 2), half0(cfg, B / 2, 1), half1(cfg, B / 2, 1);
  const double slice = seconds / VecEnvScaling::kRounds;
  VecEnvScaling out;
  for (int r = 0; r < VecEnvScaling::kRounds; ++r) {
    out.one.push_back(one.steps_per_second(slice));
    out.two.push_back(two.steps_per_second(slice));
    double other_rate = 0.0;
    std::exception_ptr other_error;
    std::thread other([&] {
      try {
        other_rate = half1.steps_per_second(slice);
      } catch (...) {
        other_error = std::current_exception();
      }
    });
    double rate = 0.0;
    std::exception_ptr error;
    try {
      rate = half0.steps_per_second(slice);
    } catch (...) {
      error = std::current_exception();
    }
    other.join();
    if (error) std::rethrow_exception(error);
    if (other_error) std::rethrow_exception(other_error);
    out.apart.push_back(rate + other_rate);
  }
  return out;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Per-round a[r] / b[r]: the median and the range, as "1.95x 1 thread, 1.87-2.39 by round".
std::string ratio_summary(const std::vector<double>& a, const std::vector<double>& b, const char* what) {
  std::vector<double> r;
  for (size_t i = 0; i < a.size(); ++i) r.push_back(a[i] / b[i]);
  const auto [lo, hi] = std::minmax_element(r.begin(), r.end());
  char buf[128];
  std::snprintf(buf, sizeof buf, "%.2f%s, %.2f-%.2f by round", median(r), what, *lo, *hi);
  return buf;
}

// Training in the paper's 2 m kNN setting (paper_2m_knn.toml's trainer: 11 units of 2 x 64,
// batch 1024, a round every 100 steps), with `n_threads` threads: episodes per second once
// learning has started, and the update rounds per second within them.
struct TrainingRate {
  double episodes_per_second = 0.0, rounds_per_second = 0.0;
};
TrainingRate training_rate(int32_t n_threads, double seconds) {
  const auto tcfg = dener::TrainerConfig{}
                        .set(&dener_trainer_config::hidden, 64)
                        .set(&dener_trainer_config::batch_size, 1024)
                        .set(&dener_trainer_config::update_every, 100)
                        .set(&dener_trainer_config::learning_starts, 1024)
                        .set(&dener_trainer_config::replay_capacity, 100000)
                        .set(&dener_trainer_config::n_threads, n_threads);
  dener::Trainer trainer(paper_world(true), tcfg);
  trainer.train(48);  // past learning_starts: every call below has its update rounds
  const dener::TrainerProgress p0 = trainer.progress();
  const auto start = Clock::now();
  double elapsed = 0.0;
  do {
    trainer.train(8);  // 200 steps: 2 update rounds
    elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  } while (elapsed < seconds);
  const dener::TrainerProgress p1 = trainer.progress();
  return TrainingRate{static_cast<double>(p1.episodes - p0.episodes) / elapsed,
                      static_cast<double>(p1.update_rounds - p0.update_rounds) / elapsed};
}

// MAPPO training on quick_knn's world (the defaults: 3 pursuers, 1 evader, 2 obstacles, kNN
// k = 2) with MAPPO's defaults on 4 worlds (rollouts of 800 steps, 10 epochs), in a scratch run
// (its time profile says where the time went): env steps per second over whole rollouts and
// their updates, and the update rounds' share of the training phases' time.
struct MappoRate {
  double steps_per_second = 0.0, update_share = 0.0;
};
MappoRate mappo_rate(int32_t n_threads, double seconds) {
  const auto tcfg = dener::TrainerConfig{}
                        .set(&dener_trainer_config::algorithm, DENER_ALGORITHM_MAPPO)
                        .set(&dener_trainer_config::n_worlds, 4)
                        .set(&dener_trainer_config::n_threads, n_threads);
  const dener::WorldConfig wcfg;
  const int64_t per_rollout = int64_t{tcfg->ppo_rollout_length} * tcfg->n_worlds / wcfg->episode_length;
  const auto rcfg = dener::RunConfig{}
                        .set(&dener_run_config::episodes, int64_t{1} << 40)
                        .set(&dener_run_config::checkpoint_every, 0)
                        .set(&dener_run_config::eval_episodes, 0);
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("dener-bench-mappo-" + std::to_string(::getpid()) + "-" + std::to_string(n_threads));
  std::filesystem::remove_all(dir);
  MappoRate out;
  {
    dener::Run run = dener::Run::create(dir, wcfg, tcfg, rcfg);
    int64_t until = per_rollout;
    dener_run_info info = run.train(until);  // warm-up: the first rollout and its update
    const auto steps = [&](const dener_run_info& i) { return static_cast<double>(i.episodes * wcfg->episode_length); };
    const double steps0 = steps(info);
    const auto phases = [](const dener_run_info& i) {
      return i.time_act_seconds + i.time_env_seconds + i.time_store_seconds + i.time_update_seconds +
             i.time_episode_seconds;
    };
    const double t0 = phases(info), u0 = info.time_update_seconds;
    do {
      until += per_rollout;
      info = run.train(until);
    } while (phases(info) - t0 < seconds);
    out.steps_per_second = (steps(info) - steps0) / (phases(info) - t0);
    out.update_share = (info.time_update_seconds - u0) / (phases(info) - t0);
  }
  std::filesystem::remove_all(dir);
  return out;
}

std::string grouped(double v) {
  std::string s = std::to_string(static_cast<long long>(std::llround(v)));
  for (int i = static_cast<int>(s.size()) - 3; i > 0; i -= 3) s.insert(static_cast<size_t>(i), ",");
  return s;
}

}  // namespace

int run_bench(const BenchOptions& opt) {
  const double seconds = opt.quick ? 0.2 : 1.0;
  const std::string version(dener::version());
  std::printf("dener bench: library %s (ABI %d), timed loops through the C ABI, %.1f s each\n", version.c_str(),
              dener::abi_version(), seconds);
  std::printf("(timings only; the original Python MPE steps 10+1+3 at about %.0f steps/s on one core;\n"
              " the three vecenv rows are timed for %.1f s each in %d interleaved rounds: medians, and ratios\n"
              " within a round; training for %.1f s each)\n\n",
              kPythonMpeStepsPerSecond, kVecEnvSeconds * seconds, VecEnvScaling::kRounds, kTrainingSeconds * seconds);
  std::fflush(stdout);

  for (bool networked : {false, true}) {
    const dener::WorldConfig cfg = paper_world(networked);
    std::printf("10 pursuers + 1 evader + 3 obstacles, %s:\n",
                networked ? "paper (DeNeR reward, kNN k=2 network and R^NP)" : "mpe (MPE reward, no network)");
    const double single = world_steps_per_second(cfg, seconds);
    std::printf("  %-44s %12s env steps/s  (%.2f us/step, %.0fx Python MPE)\n",
                "one world, step+observe+rewards, 1 thread", grouped(single).c_str(), 1e6 / single,
                single / kPythonMpeStepsPerSecond);
    std::fflush(stdout);
    const VecEnvScaling v = vecenv_scaling(cfg, kVecEnvSeconds * seconds);
    const double one = median(v.one), two = median(v.two), apart = median(v.apart);
    const double us_per_call = 1e6 * VecEnvScaling::kWorlds;  // over env steps/s
    const std::string B = std::to_string(VecEnvScaling::kWorlds);
    const std::string half = std::to_string(VecEnvScaling::kWorlds / 2);
    std::printf("  %-44s %12s env steps/s  (%.1f us a vecenv step)\n", ("vecenv B=" + B + ", 1 thread").c_str(),
                grouped(one).c_str(), us_per_call / one);
    std::printf("  %-44s %12s env steps/s  (%.1f us a vecenv step; %s)\n", ("vecenv B=" + B + ", 2 threads").c_str(),
                grouped(two).c_str(), us_per_call / two, ratio_summary(v.two, v.one, "x 1 thread").c_str());
    std::printf("  %-44s %12s env steps/s  (%s; the 2-thread row is %s)\n",
                ("ceiling: 2 vecenvs of " + half + " apart, 2 threads").c_str(), grouped(apart).c_str(),
                ratio_summary(v.apart, v.one, "x 1 thread").c_str(), ratio_summary(v.two, v.apart, " of it").c_str());
    std::fflush(stdout);
    std::printf("\n");
  }

  std::printf("training, paper 2 m kNN setting (11 units of 2 x 64, batch 1024, a round per 100 steps):\n");
  for (int32_t threads : {1, 2}) {
    const TrainingRate r = training_rate(threads, kTrainingSeconds * seconds);
    const std::string label = std::to_string(threads) + (threads == 1 ? " thread" : " threads");
    std::printf("  %-44s %12.1f episodes/s  (%.1f update rounds/s, %.1f ms/round with its steps)\n", label.c_str(),
                r.episodes_per_second, r.rounds_per_second, 1e3 / r.rounds_per_second);
    std::fflush(stdout);
  }
  std::printf("\n");

  std::printf("MAPPO training, quick_knn world (3 + 1 agents, 2 x 64, rollouts of 800 steps x 4 worlds, 10 epochs):\n");
  for (int32_t threads : {1, 2}) {
    const MappoRate r = mappo_rate(threads, kTrainingSeconds * seconds);
    const std::string label = std::to_string(threads) + (threads == 1 ? " thread" : " threads");
    std::printf("  %-44s %12s env steps/s  (update rounds %.0f%% of the time)\n", label.c_str(),
                grouped(r.steps_per_second).c_str(), 100.0 * r.update_share);
    std::fflush(stdout);
  }
  std::printf("\n");

  std::printf("per-agent cost at constant density (L = 50 sqrt(N/10000)), local obs, DeNeR reward, no network:\n");
  for (int32_t n : {100, 1000, 10000}) {
    dener::WorldConfig cfg;
    cfg->n_pursuers = n;
    cfg->n_obstacles = 3;
    cfg->arena_half_size = 50.0 * std::sqrt(n / 10000.0);
    cfg->obs_mode = DENER_OBS_LOCAL;
    cfg->protocol = DENER_PROTOCOL_NONE;
    const double steps = world_steps_per_second(cfg, seconds);
    const double agent_steps = steps * (n + 1);
    const std::string label = "N = " + std::to_string(n) + " pursuers + 1 evader";
    std::printf("  %-44s %12s agent-steps/s (%.1f ns/agent-step)\n", label.c_str(), grouped(agent_steps).c_str(),
                1e9 / agent_steps);
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace dener_cli
