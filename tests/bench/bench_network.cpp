// Cost of the communication network and R^NP as the swarm grows, and of one World step with
// and without networking (issue 3, items 4 and 5).
//
// Network benchmarks: N agents (N - 1 pursuers, one evader) uniform in a square of half-size
// L = 50 sqrt(N / 10000) m: the density of 10,000 agents in 100 m x 100 m at every N. CR with
// d_cr = 1 m, kNN with k = 2. items/s counts agents, so flat items/s means linear cost.
//   dener_bench --benchmark_filter='Network|WorldStep' --benchmark_min_time=0.2
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "dener/core/network.hpp"
#include "dener/core/rng.hpp"
#include "dener/core/world.hpp"

namespace {

using namespace dener::core;

// Many distinct worlds per N, cycled: timing one world over and over lets the branch predictor
// learn its exact branch sequence, which a simulation, whose positions change every step, never
// gets (measured here: CR build at N = 1,000 looked 4x cheaper on one repeated world than on 16
// cycled ones; R^NP shortest at N = 1,000 still 2x cheaper on 16 worlds than on 128). The
// pattern to learn grows with N, so fewer worlds suffice at large N.
int worlds_for(int32_t n) { return std::clamp(200000 / n, 16, 256); }

std::vector<std::vector<Vec2>> uniform_swarms(int32_t n, uint64_t seed) {
  const double l = 50.0 * std::sqrt(n / 10000.0);
  Rng rng(seed);
  std::vector<std::vector<Vec2>> worlds(static_cast<size_t>(worlds_for(n)), std::vector<Vec2>(static_cast<size_t>(n)));
  for (auto& w : worlds)
    for (auto& p : w) p = Vec2{rng.uniform(-l, l), rng.uniform(-l, l)};
  return worlds;
}

NetworkParams params_for(int64_t protocol) {
  NetworkParams p;
  p.protocol = protocol == 0 ? Protocol::cr : Protocol::knn;
  p.d_cr = 1.0;
  p.knn_k = 2;
  return p;
}

const char* protocol_label(int64_t protocol) { return protocol == 0 ? "cr d_cr=1" : "knn k=2"; }

// build_network alone.
void BM_NetworkBuild(benchmark::State& state) {
  const auto n = static_cast<int32_t>(state.range(0));
  const NetworkParams params = params_for(state.range(1));
  const auto worlds = uniform_swarms(n, 1);
  Network net;
  NetworkScratch scratch;
  size_t w = 0;
  for (auto _ : state) {
    build_network(params, worlds[w++ % worlds.size()].data(), n, net, scratch);
    benchmark::DoNotOptimize(net.indices.data());
  }
  state.SetItemsProcessed(state.iterations() * n);
  state.counters["mean_degree"] = static_cast<double>(net.n_edges()) / n;
  state.SetLabel(protocol_label(state.range(1)));
}

// network_reward alone, on a prebuilt network.
void BM_NetworkReward(benchmark::State& state) {
  const auto n = static_cast<int32_t>(state.range(0));
  const NetworkParams params = params_for(state.range(1));
  const auto semantics = state.range(2) == 0 ? NpSemantics::walks : NpSemantics::shortest;
  const auto worlds = uniform_swarms(n, 1);
  std::vector<Network> nets(worlds.size());
  NetworkScratch scratch;
  for (size_t w = 0; w < worlds.size(); ++w) build_network(params, worlds[w].data(), n, nets[w], scratch);
  std::vector<double> r(static_cast<size_t>(n - 1));
  const NpParams np{3, semantics, {1.0, 0.7, 0.4}};
  size_t w = 0;
  for (auto _ : state) {
    network_reward(np, nets[w++ % nets.size()], n - 1, r.data(), scratch);
    benchmark::DoNotOptimize(r.data());
  }
  state.SetItemsProcessed(state.iterations() * n);
  state.SetLabel(std::string(protocol_label(state.range(1))) + (semantics == NpSemantics::walks ? " walks" : " shortest"));
}

// What World does every step: build the network, then R^NP (3 hops).
void BM_NetworkBuildAndReward(benchmark::State& state) {
  const auto n = static_cast<int32_t>(state.range(0));
  const NetworkParams params = params_for(state.range(1));
  const auto semantics = state.range(2) == 0 ? NpSemantics::walks : NpSemantics::shortest;
  const auto worlds = uniform_swarms(n, 1);
  Network net;
  NetworkScratch scratch;
  std::vector<double> r(static_cast<size_t>(n - 1));
  const NpParams np{3, semantics, {1.0, 0.7, 0.4}};
  size_t w = 0;
  for (auto _ : state) {
    build_network(params, worlds[w++ % worlds.size()].data(), n, net, scratch);
    network_reward(np, net, n - 1, r.data(), scratch);
    benchmark::DoNotOptimize(r.data());
  }
  state.SetItemsProcessed(state.iterations() * n);
  state.SetLabel(std::string(protocol_label(state.range(1))) + (semantics == NpSemantics::walks ? " walks" : " shortest"));
}

void network_args(benchmark::internal::Benchmark* b, bool with_semantics) {
  for (int64_t n : {100, 1000, 10000})
    for (int64_t protocol : {0, 1}) {
      if (with_semantics) {
        for (int64_t sem : {0, 1}) b->Args({n, protocol, sem});
      } else {
        b->Args({n, protocol});
      }
    }
}

BENCHMARK(BM_NetworkBuild)->Apply([](benchmark::internal::Benchmark* b) { network_args(b, false); })->ArgNames({"N", "proto"});
BENCHMARK(BM_NetworkReward)->Apply([](benchmark::internal::Benchmark* b) { network_args(b, true); })->ArgNames({"N", "proto", "sem"});
BENCHMARK(BM_NetworkBuildAndReward)
    ->Apply([](benchmark::internal::Benchmark* b) { network_args(b, true); })
    ->ArgNames({"N", "proto", "sem"});

// One World step of the paper's setting (10 pursuers, 1 evader, 3 obstacles, 2 m x 2 m),
// plus the observation of every agent, which is what a training step consumes.
//   arg 0: obs mpe,   protocol none (no networking)
//   arg 1: obs local, protocol knn (k = 2, walks, 3 hops)
void BM_NetWorldStep(benchmark::State& state) {
  WorldConfig cfg;
  cfg.n_pursuers = 10;
  cfg.n_evaders = 1;
  cfg.n_obstacles = 3;
  cfg.arena_half_size = 1.0;
  cfg.reward_mode = RewardMode::dener;
  const bool networked = state.range(0) == 1;
  cfg.obs_mode = networked ? ObsMode::local : ObsMode::mpe;
  cfg.protocol = networked ? Protocol::knn : Protocol::none;
  World world(cfg);
  const int32_t na = world.n_agents();
  Rng rng(3);
  std::vector<double> actions(static_cast<size_t>(na) * 2 * 64);
  for (auto& a : actions) a = rng.uniform(-1.0, 1.0);
  std::vector<double> obs(static_cast<size_t>(na) * static_cast<size_t>(world.obs_stride()));
  int64_t t = 0;
  for (auto _ : state) {
    world.step(actions.data() + static_cast<size_t>(t % 64) * static_cast<size_t>(na) * 2);
    world.observe(obs.data(), world.obs_stride());
    benchmark::DoNotOptimize(obs.data());
    benchmark::DoNotOptimize(world.rewards().data());
    if (++t % cfg.episode_length == 0) world.reset();
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(networked ? "obs local + knn reward" : "obs mpe + no network");
}
BENCHMARK(BM_NetWorldStep)->Arg(0)->Arg(1)->ArgName("networked");

// The step alone (no observation).
void BM_NetWorldStepOnly(benchmark::State& state) {
  WorldConfig cfg;
  cfg.n_pursuers = 10;
  cfg.n_evaders = 1;
  cfg.n_obstacles = 3;
  const bool networked = state.range(0) == 1;
  cfg.obs_mode = networked ? ObsMode::local : ObsMode::mpe;
  cfg.protocol = networked ? Protocol::knn : Protocol::none;
  World world(cfg);
  const int32_t na = world.n_agents();
  Rng rng(3);
  std::vector<double> actions(static_cast<size_t>(na) * 2 * 64);
  for (auto& a : actions) a = rng.uniform(-1.0, 1.0);
  int64_t t = 0;
  for (auto _ : state) {
    world.step(actions.data() + static_cast<size_t>(t % 64) * static_cast<size_t>(na) * 2);
    benchmark::DoNotOptimize(world.rewards().data());
    if (++t % cfg.episode_length == 0) world.reset();
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(networked ? "obs local + knn reward" : "obs mpe + no network");
}
BENCHMARK(BM_NetWorldStepOnly)->Arg(0)->Arg(1)->ArgName("networked");

}  // namespace
