// One MADDPG update round (issue 4, item 8) next to plain Eigen sgemm on the same GEMM shapes,
// in the same binary (same compiler flags, same Eigen).
//
// Setting: 10 pursuers + 1 evader + 3 obstacles, mpe observations (pursuers 32 values, the
// evader 30), critic on the global state (4A + 2M = 50) plus all actions (2A = 22), batch 1024,
// 2 hidden layers of 64. BM_UpdateRound: one actor and one critic per agent (11 units);
// BM_UpdateRoundShared: parameter sharing (one pursuer unit over 10 x 1024 columns, whose critic
// also sees the own observation, and the evader's unit).
//
// FLOP count (GEMMs only; elementwise work -- ReLU, tanh, Adam, Polyak, gathers -- is not
// counted). For an MLP with layer sizes s_0 .. s_L on C columns, a forward pass is the GEMMs
// Z_l = W_l H_l: (m, n, k) = (s_{l+1}, C, s_l); a backward pass is, per layer from the top,
// dW_l = dZ_l H_l^T: (s_{l+1}, s_l, C) when parameter gradients are wanted, and
// dH_l = W_l^T dZ_l: (s_l, C, s_{l+1}) for l > 0 (and for l = 0 when dL/dx is wanted). Each
// GEMM is 2 m n k FLOPs. With F(net) = sum_l 2 s_l s_{l+1} C, one round does, per unit
// (C = agents in the unit x batch), as Maddpg::update does:
//   target actor forward on o'                        F(actor)
//   target critic forward on (s', a')                 F(critic)            (x2 with twins)
//   critic forward + backward (grads, no dx)          F + (2F - 2 s_0 s_1 C) (critic)
//   actor forward, critic forward on (s, mu(o))       F(actor) + F(critic)
//   critic backward to the actions (dx, no grads)     F(critic)
//   actor backward (grads, no dx)                     2F - 2 s_0 s_1 C     (actor)
// i.e. 4 F(actor) - 2 d_o h C + 6 F(critic) - 2 d_c h C per unit. gemm_list() below builds the
// exact (m, n, k, transpose) list in that order; both benchmarks count FLOPs from it.
// Without sharing that is ~1.6 GFLOP per round, with sharing ~1.8. The batches come from a
// 50,000-row buffer; BM_UpdateRoundFullBuffer takes them from a paper-scale one (1e6 rows
// stored by 256 worlds, as a training run stores them), where every row is a cache and TLB
// miss. The rounds and BM_LargeSgemm run on 1 and 2 threads and are timed in wall time;
// BM_EigenSgemm* (one thread) in CPU time, which equals wall time on a quiet machine.
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "dener/core/config.hpp"
#include "dener/core/learn/maddpg/maddpg.hpp"
#include "dener/core/learn/maddpg/replay.hpp"
#include "dener/core/learn/trainer.hpp"
#include "dener/core/rng.hpp"
#include "paper_setting.hpp"
#include "dener/core/thread_pool.hpp"
#include "dener/core/world.hpp"

namespace {

using dener::core::Rng;
using dener::core::World;
using dener::core::WorldConfig;
using namespace dener::core::learn;
using namespace dener::core::learn::maddpg;

constexpr int32_t kBatch = 1024;

using dener::bench::paper_world;

TrainerConfig paper_trainer(bool share) {
  TrainerConfig c;  // defaults: 2 x 64, batch 1024, critic on the state
  c.share_pursuers = share;
  c.critic_input = CriticInput::state;
  return c;
}

AgentLayout layout_of(const WorldConfig& wc) {
  const World w(wc);
  AgentLayout l;
  l.n_agents = w.n_agents();
  l.n_pursuers = w.n_pursuers();
  l.obs_stride = w.obs_stride();
  for (int32_t i = 0; i < w.n_agents(); ++i) l.obs_dim.push_back(w.obs_dim(i));
  l.state_len = state_len(wc);
  return l;
}

// ---------------------------------------------------------------------------------------------
// The GEMMs of one round.

enum class Op { nn, nt, tn };  // C = A B, C = A B^T, C = A^T B
struct Gemm {
  int64_t m, n, k;
  Op op;
};

std::vector<int64_t> sizes_of(const MlpParams& p) {
  std::vector<int64_t> s{p.in_dim()};
  for (const Mat& w : p.w) s.push_back(w.rows());
  return s;
}
void forward(std::vector<Gemm>& g, const std::vector<int64_t>& s, int64_t cols) {
  for (size_t l = 0; l + 1 < s.size(); ++l) g.push_back({s[l + 1], cols, s[l], Op::nn});
}
void backward(std::vector<Gemm>& g, const std::vector<int64_t>& s, int64_t cols, bool grads, bool dx) {
  for (size_t l = s.size() - 1; l-- > 0;) {
    if (grads) g.push_back({s[l + 1], s[l], cols, Op::nt});
    if (l > 0 || dx) g.push_back({s[l], cols, s[l + 1], Op::tn});
  }
}

std::vector<Gemm> gemm_list(const Maddpg& m, int64_t batch) {
  std::vector<Gemm> g;
  for (const Unit& u : m.units()) forward(g, sizes_of(u.actor_target), static_cast<int64_t>(u.agents.size()) * batch);
  for (const Unit& u : m.units()) {
    const int64_t cols = static_cast<int64_t>(u.agents.size()) * batch;
    for (const MlpParams& c : u.critic_target) forward(g, sizes_of(c), cols);
    for (const MlpParams& c : u.critic) {
      forward(g, sizes_of(c), cols);
      backward(g, sizes_of(c), cols, true, false);
    }
    forward(g, sizes_of(u.actor), cols);
    forward(g, sizes_of(u.critic[0]), cols);
    backward(g, sizes_of(u.critic[0]), cols, false, true);
    backward(g, sizes_of(u.actor), cols, true, false);
  }
  return g;
}

double flops(const std::vector<Gemm>& g) {
  double f = 0.0;
  for (const Gemm& x : g) f += 2.0 * static_cast<double>(x.m) * static_cast<double>(x.n) * static_cast<double>(x.k);
  return f;
}

// ---------------------------------------------------------------------------------------------

struct Bench {
  AgentLayout layout;
  TrainerConfig cfg;
  std::unique_ptr<Maddpg> learner;
  std::unique_ptr<ReplayBuffer> replay;
};

// rows: transitions in the replay buffer. worlds = 1: each stored with add() (its next
// observation kept with it); worlds > 1: as a training run stores them, add_step() of that many
// worlds per vector step, episodes of 25 steps, so a row's next observation is the row `worlds`
// later.
Bench make_bench(bool share, int64_t rows, int32_t worlds = 1) {
  // A Trainer sets the process's allocator up for training (trainer.cpp keeps freed memory in
  // the heap, so Eigen's GEMM workspaces are not mmapped and unmapped per product); make one
  // so that both benchmarks run under the conditions a training run has.
  static const bool trainer_made = [] {
    TrainerConfig c;
    c.replay_capacity = c.batch_size;
    c.learning_starts = 0;
    const Trainer t(paper_world(), c);
    return t.episodes() == 0;
  }();
  benchmark::DoNotOptimize(trainer_made);
  Bench b;
  const WorldConfig wc = paper_world();
  b.layout = layout_of(wc);
  b.cfg = paper_trainer(share);
  Rng init(1);
  b.learner = std::make_unique<Maddpg>(b.layout, b.cfg, init);
  const ReplayShape shape{b.layout.n_agents * b.layout.obs_stride, 2 * b.layout.n_agents, b.layout.n_agents,
                          b.layout.state_len, worlds};
  b.replay = std::make_unique<ReplayBuffer>(rows, shape);
  Rng rng(2);
  const size_t w = static_cast<size_t>(worlds);
  std::vector<double> obs(w * static_cast<size_t>(shape.obs_len)), nobs(obs.size()),
      act(w * static_cast<size_t>(shape.act_len)), rew(w * static_cast<size_t>(shape.rew_len)),
      st(w * static_cast<size_t>(shape.state_len)), nst(st.size());
  std::vector<uint8_t> done(w, 0), ended(w, 0);
  for (int64_t r = 0; r < rows; r += worlds) {
    for (auto* v : {&obs, &nobs, &st, &nst})
      for (double& x : *v) x = rng.uniform(-1.0, 1.0);
    for (double& x : act) x = rng.uniform(-1.0, 1.0);
    for (double& x : rew) x = rng.uniform(-2.0, 0.5);
    if (worlds == 1) {
      b.replay->add(obs.data(), act.data(), rew.data(), nobs.data(), st.data(), nst.data(), false);
      continue;
    }
    std::fill(ended.begin(), ended.end(), static_cast<uint8_t>((r / worlds) % 25 == 24));
    b.replay->add_step(obs.data(), act.data(), rew.data(), nobs.data(), st.data(), nst.data(), done.data(),
                       ended.data());
  }
  return b;
}

// state.range(0): threads of the round (the Trainer's pool; units are updated in parallel).
void update_round(benchmark::State& state, bool share, int64_t rows = 50000, int32_t worlds = 1) {
  Bench b = make_bench(share, rows, worlds);
  const double f = flops(gemm_list(*b.learner, kBatch));
  dener::core::ThreadPool pool(static_cast<int32_t>(state.range(0)));
  Rng rng(3);
  std::vector<int64_t> idx;
  // Warm-up: scratch matrices reach their sizes.
  b.replay->sample(rng, kBatch, idx);
  b.learner->update(*b.replay, idx, rng, pool);
  for (auto _ : state) {
    b.replay->sample(rng, kBatch, idx);
    const Maddpg::Losses l = b.learner->update(*b.replay, idx, rng, pool);
    benchmark::DoNotOptimize(l);
  }
  state.counters["GFLOP/round"] = f / 1e9;
  state.counters["GFLOP/s"] = benchmark::Counter(f / 1e9, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["units"] = static_cast<double>(b.learner->units().size());
  state.counters["threads"] = static_cast<double>(pool.size());
}

void BM_UpdateRound(benchmark::State& state) { update_round(state, false); }
void BM_UpdateRoundShared(benchmark::State& state) { update_round(state, true); }
// A paper-scale run's buffer: 1e6 rows (3.3 GB) stored by 256 worlds. Its batches' rows are
// scattered over far more memory than the caches and the TLB reach, as in training.
void BM_UpdateRoundFullBuffer(benchmark::State& state) { update_round(state, false, 1000000, 256); }

// The hardware's reference: one large sgemm C = A B (1024^3), its columns split over
// state.range(0) threads of a ThreadPool (Eigen runs single-threaded in dener). Issue 13's goal
// is a round whose useful FLOP rate is >= 70% of this one with 2 threads.
void BM_LargeSgemm(benchmark::State& state) {
  constexpr Eigen::Index n = 1024;
  dener::core::ThreadPool pool(static_cast<int32_t>(state.range(0)));
  Rng rng(5);
  Mat a(n, n), b(n, n), c = Mat::Zero(n, n);
  for (Mat* m : {&a, &b})
    for (Eigen::Index k = 0; k < m->size(); ++k) m->data()[k] = static_cast<float>(rng.uniform(-1.0, 1.0));
  const int64_t parts = pool.size();
  for (auto _ : state) {
    pool.parallel_for(parts, [&](int64_t p) {
      const Eigen::Index begin = n * p / parts, end = n * (p + 1) / parts;
      c.middleCols(begin, end - begin).noalias() = a * b.middleCols(begin, end - begin);
    });
    benchmark::DoNotOptimize(c.data());
    benchmark::ClobberMemory();
  }
  const double f = 2.0 * static_cast<double>(n) * static_cast<double>(n) * static_cast<double>(n);
  state.counters["GFLOP/s"] = benchmark::Counter(f / 1e9, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["threads"] = static_cast<double>(pool.size());
}

// The same (m, n, k, transpose) products with plain Eigen float matrices.
void eigen_sgemm(benchmark::State& state, bool share) {
  Bench b = make_bench(share, 1);
  const std::vector<Gemm> list = gemm_list(*b.learner, kBatch);
  const double f = flops(list);
  struct Operands {
    Mat a, b, c;
  };
  std::vector<Operands> ops;
  Rng rng(4);
  auto random = [&](int64_t r, int64_t c) {
    Mat m(r, c);
    for (Eigen::Index k = 0; k < m.size(); ++k) m.data()[k] = static_cast<float>(rng.uniform(-1.0, 1.0));
    return m;
  };
  for (const Gemm& g : list) {
    Operands o;
    switch (g.op) {
      case Op::nn: o.a = random(g.m, g.k), o.b = random(g.k, g.n); break;
      case Op::nt: o.a = random(g.m, g.k), o.b = random(g.n, g.k); break;
      case Op::tn: o.a = random(g.k, g.m), o.b = random(g.k, g.n); break;
    }
    o.c = Mat::Zero(g.m, g.n);
    ops.push_back(std::move(o));
  }
  for (auto _ : state) {
    for (size_t i = 0; i < list.size(); ++i) {
      Operands& o = ops[i];
      switch (list[i].op) {
        case Op::nn: o.c.noalias() = o.a * o.b; break;
        case Op::nt: o.c.noalias() = o.a * o.b.transpose(); break;
        case Op::tn: o.c.noalias() = o.a.transpose() * o.b; break;
      }
      benchmark::DoNotOptimize(o.c.data());
    }
    benchmark::ClobberMemory();
  }
  state.counters["GFLOP/round"] = f / 1e9;
  state.counters["GFLOP/s"] = benchmark::Counter(f / 1e9, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["gemms"] = static_cast<double>(list.size());
}

void BM_EigenSgemm(benchmark::State& state) { eigen_sgemm(state, false); }
void BM_EigenSgemmShared(benchmark::State& state) { eigen_sgemm(state, true); }

// Wall time (UseRealTime): with 2 threads the CPU time of the calling thread alone says nothing.
BENCHMARK(BM_UpdateRound)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EigenSgemm)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_UpdateRoundShared)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EigenSgemmShared)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_UpdateRoundFullBuffer)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LargeSgemm)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace
