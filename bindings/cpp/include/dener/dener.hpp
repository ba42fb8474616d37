// dener.hpp - a header-only C++20 wrapper over the C ABI in dener/dener.h.
//
// It adds RAII handles, std::span buffers and exceptions, and nothing else: every call goes
// through the exported dener_* functions, so a program using this header depends only on the
// stable ABI of libdener (never on the library's internals, which it cannot see).
//
// Conventions:
//  - Every failing C call throws dener::Error, which carries the dener_status and the C
//    message (dener_last_error(), copied at once because the next dener call overwrites it).
//  - Buffers are std::span and are always passed with their element counts, so the library's
//    size checks apply: a span that is too small throws DENER_ERR_BUFFER_TOO_SMALL.
//  - Where the C API accepts NULL ("skip this output", "keep this part"), an empty span means
//    NULL. Where it does not, an empty span is reported as too small (not as NULL).
//  - Thread safety is the C API's: one handle (World, VecEnv, WorldView, Trainer, TrainerView,
//    Policy, Run, Deployment) per thread at a time.
//  - Callbacks (Trainer::train, Run::train, Policy::evaluate, Run::evaluate) may throw: the
//    exception is caught before it reaches the C library, the call is stopped, and the
//    exception is rethrown once the C call has returned.
#ifndef DENER_DENER_HPP
#define DENER_DENER_HPP

#include <array>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <functional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "dener/dener.h"

namespace dener {

// The ABI this header was written against. If dener.h moves to a new ABI major, this wrapper
// must be reviewed before it compiles again.
inline constexpr int32_t kWrapperAbiVersion = 2;
static_assert(DENER_ABI_VERSION == kWrapperAbiVersion,
              "dener.hpp was written for DENER_ABI_VERSION 2; review it for the new ABI");

// ---------------------------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------------------------

// A failed dener call. what() is the library's message, which names the C function and the
// offending field or buffer (e.g. "dener_world_create: ... n_pursuers ...").
class Error : public std::runtime_error {
 public:
  Error(dener_status status, const std::string& message) : std::runtime_error(message), status_(status) {}

  dener_status status() const noexcept { return status_; }
  // The constant's name, e.g. "DENER_ERR_BUFFER_TOO_SMALL".
  const char* status_name() const noexcept { return dener_status_name(status_); }

 private:
  dener_status status_;
};

// Throws Error for any status other than DENER_OK.
inline void check(dener_status status) {
  if (status == DENER_OK) return;
  // Copy the message before any other dener call can replace it.
  std::string message = dener_last_error();
  if (message.empty()) message = dener_status_name(status);
  throw Error(status, message);
}

// ---------------------------------------------------------------------------------------------
// Versions
// ---------------------------------------------------------------------------------------------

// The loaded library's version, e.g. "0.2.0".
inline std::string_view version() noexcept { return dener_version(); }

// The loaded library's ABI major.
inline int32_t abi_version() noexcept { return dener_abi_version(); }

// Throws unless the loaded libdener has the ABI this program was compiled against (the header
// is checked at compile time above; this catches a mismatched shared library at run time).
// `expected` exists so the failure path can be exercised; callers normally omit it.
inline void check_abi(int32_t expected = DENER_ABI_VERSION) {
  const int32_t actual = dener_abi_version();
  if (actual != expected)
    throw Error(DENER_ERR_STATE, "libdener has ABI version " + std::to_string(actual) + " (" +
                                     std::string(dener_version()) + "), but this program needs ABI version " +
                                     std::to_string(expected));
}

namespace detail {

// A span the C API requires: never pass NULL for it, even when empty, so that an empty span is
// reported as "holds 0 elements, needs N" rather than "is NULL". The library checks the count
// before touching the buffer, so the placeholder is never read or written.
template <class T>
T* required(std::span<T> s) noexcept {
  static std::remove_const_t<T> placeholder{};
  return s.data() != nullptr ? s.data() : &placeholder;
}

// A span the C API accepts as NULL: empty means "skip it".
template <class T>
T* optional(std::span<T> s) noexcept {
  return s.empty() ? nullptr : s.data();
}

inline size_t to_size(int64_t n) noexcept { return static_cast<size_t>(n); }

// Scalar fields of a C config struct, for the chained set() of the config classes. Arrays (e.g.
// np_weights) are set through c(); struct_size is never set by hand (the _default call owns it).
template <class T>
concept ScalarField = std::is_arithmetic_v<T>;

}  // namespace detail

// ---------------------------------------------------------------------------------------------
// Configuration
// ---------------------------------------------------------------------------------------------

// A dener_world_config filled with the library's defaults (so struct_size is right). Set any
// field through c() or ->, e.g. `cfg->n_pursuers = 10;`. The field list and meanings are in
// dener.h; this class deliberately does not duplicate them.
class WorldConfig {
 public:
  WorldConfig() { check(dener_world_config_default(&c_, sizeof c_)); }
  // Adopts a C config, e.g. one read with dener_world_config_get.
  explicit WorldConfig(const dener_world_config& c) noexcept : c_(c) {}

  dener_world_config& c() noexcept { return c_; }
  const dener_world_config& c() const noexcept { return c_; }
  dener_world_config* operator->() noexcept { return &c_; }
  const dener_world_config* operator->() const noexcept { return &c_; }

  // Chained setter, e.g. WorldConfig{}.set(&dener_world_config::n_pursuers, 10)
  //                                    .set(&dener_world_config::protocol, DENER_PROTOCOL_CR);
  // The value converts to the field's own type (as an assignment would); nothing is checked
  // until validate() or the World / Trainer constructor.
  template <detail::ScalarField T>
  WorldConfig& set(T dener_world_config::*field, std::type_identity_t<T> value) noexcept {
    c_.*field = value;
    return *this;
  }

  // Throws Error naming the first offending field, without making a world.
  void validate() const { check(dener_world_config_validate(&c_)); }

 private:
  dener_world_config c_{};
};

// A dener_vecenv_config with the library's defaults (1 world, one thread per core, auto-reset).
class VecEnvConfig {
 public:
  VecEnvConfig() { check(dener_vecenv_config_default(&c_, sizeof c_)); }
  explicit VecEnvConfig(const dener_vecenv_config& c) noexcept : c_(c) {}

  dener_vecenv_config& c() noexcept { return c_; }
  const dener_vecenv_config& c() const noexcept { return c_; }
  dener_vecenv_config* operator->() noexcept { return &c_; }
  const dener_vecenv_config* operator->() const noexcept { return &c_; }

  template <detail::ScalarField T>
  VecEnvConfig& set(T dener_vecenv_config::*field, std::type_identity_t<T> value) noexcept {
    c_.*field = value;
    return *this;
  }

 private:
  dener_vecenv_config c_{};
};

// A dener_trainer_config with the library's defaults (openai/maddpg's MADDPG settings), e.g.
//   auto t = TrainerConfig{}.set(&dener_trainer_config::hidden, 32)
//                           .set(&dener_trainer_config::batch_size, 128);
class TrainerConfig {
 public:
  TrainerConfig() { check(dener_trainer_config_default(&c_, sizeof c_)); }
  explicit TrainerConfig(const dener_trainer_config& c) noexcept : c_(c) {}

  dener_trainer_config& c() noexcept { return c_; }
  const dener_trainer_config& c() const noexcept { return c_; }
  dener_trainer_config* operator->() noexcept { return &c_; }
  const dener_trainer_config* operator->() const noexcept { return &c_; }

  template <detail::ScalarField T>
  TrainerConfig& set(T dener_trainer_config::*field, std::type_identity_t<T> value) noexcept {
    c_.*field = value;
    return *this;
  }

  // Throws Error naming the first offending field, without making a trainer.
  void validate() const { check(dener_trainer_config_validate(&c_)); }

 private:
  dener_trainer_config c_{};
};

// A dener_eval_config with the library's defaults (100 episodes from seed 12345), e.g.
//   auto e = EvalConfig{}.set(&dener_eval_config::episodes, 20);
class EvalConfig {
 public:
  EvalConfig() { check(dener_eval_config_default(&c_, sizeof c_)); }
  explicit EvalConfig(const dener_eval_config& c) noexcept : c_(c) {}

  dener_eval_config& c() noexcept { return c_; }
  const dener_eval_config& c() const noexcept { return c_; }
  dener_eval_config* operator->() noexcept { return &c_; }
  const dener_eval_config* operator->() const noexcept { return &c_; }

  template <detail::ScalarField T>
  EvalConfig& set(T dener_eval_config::*field, std::type_identity_t<T> value) noexcept {
    c_.*field = value;
    return *this;
  }

 private:
  dener_eval_config c_{};
};

// A dener_run_config with the library's defaults (60000 episodes, a checkpoint every 1000, 100
// evaluation episodes from seed 12345), e.g.
//   auto r = RunConfig{}.set(&dener_run_config::episodes, 2000);
class RunConfig {
 public:
  RunConfig() { check(dener_run_config_default(&c_, sizeof c_)); }
  explicit RunConfig(const dener_run_config& c) noexcept : c_(c) {}

  dener_run_config& c() noexcept { return c_; }
  const dener_run_config& c() const noexcept { return c_; }
  dener_run_config* operator->() noexcept { return &c_; }
  const dener_run_config* operator->() const noexcept { return &c_; }

  template <detail::ScalarField T>
  RunConfig& set(T dener_run_config::*field, std::type_identity_t<T> value) noexcept {
    c_.*field = value;
    return *this;
  }

  // Throws Error naming the first offending field.
  void validate() const { check(dener_run_config_validate(&c_)); }

 private:
  dener_run_config c_{};
};

// A dener_deploy_config with the library's defaults (dener_deploy_config_default: 20 Hz, z 0.5 m,
// the fence of an arena half size 1). Policy::deploy_config() gives the defaults with the fence
// of the policy's arena.
class DeployConfig {
 public:
  DeployConfig() { check(dener_deploy_config_default(&c_, sizeof c_)); }
  explicit DeployConfig(const dener_deploy_config& c) noexcept : c_(c) {}

  dener_deploy_config& c() noexcept { return c_; }
  const dener_deploy_config& c() const noexcept { return c_; }
  dener_deploy_config* operator->() noexcept { return &c_; }
  const dener_deploy_config* operator->() const noexcept { return &c_; }

  template <detail::ScalarField T>
  DeployConfig& set(T dener_deploy_config::*field, std::type_identity_t<T> value) noexcept {
    c_.*field = value;
    return *this;
  }

 private:
  dener_deploy_config c_{};
};

// The fields of config struct `kind` as the library describes them (dener_config_field_info_get),
// in the struct's order: name, type, offset, count, default, range, enum names, doc. Their
// strings are the library's and live as long as it is loaded. The dener program's config-file
// keys and --set come from it, so they always match the library it runs with.
inline std::vector<dener_config_field_info> config_fields(dener_config_kind kind) {
  int32_t n = 0;
  check(dener_config_field_count(kind, &n));
  std::vector<dener_config_field_info> fields(detail::to_size(n));
  for (int32_t k = 0; k < n; ++k) {
    dener_config_field_info& f = fields[detail::to_size(k)];
    f.struct_size = sizeof f;
    check(dener_config_field_info_get(kind, k, &f));
  }
  return fields;
}

// ---------------------------------------------------------------------------------------------
// World
// ---------------------------------------------------------------------------------------------

// A copy of a world's state, row-major [n][2] like the C API.
struct State {
  std::vector<double> agent_pos;     // [n_agents][2]
  std::vector<double> agent_vel;     // [n_agents][2]
  std::vector<double> obstacle_pos;  // [n_obstacles][2]
};

// The communication network N_i of every agent in CSR form (see dener_world_neighbours_get).
struct Neighbours {
  std::vector<int32_t> offsets;  // n_agents + 1 entries
  std::vector<int32_t> indices;  // offsets.back() entries

  // N_i of agent i, 0 <= agent < n_agents (unchecked, like operator[]).
  std::span<const int32_t> of(int32_t agent) const {
    const auto begin = static_cast<size_t>(offsets[static_cast<size_t>(agent)]);
    const auto end = static_cast<size_t>(offsets[static_cast<size_t>(agent) + 1]);
    return std::span<const int32_t>(indices).subspan(begin, end - begin);
  }
};

namespace detail {

// Every operation on a dener_world*, shared by the owning World and the borrowing WorldView.
// Its copy operations are protected so that an owning World can never be overwritten through a
// reference to this base. A null handle is allowed: the C API then reports
// DENER_ERR_NULL_POINTER, which is thrown like any other error.
class WorldOps {
 public:
  dener_world* get() const noexcept { return w_; }
  explicit operator bool() const noexcept { return w_ != nullptr; }

  dener_world_info info() const {
    dener_world_info info{};
    info.struct_size = sizeof info;
    check(dener_world_info_get(w_, &info));
    return info;
  }

  WorldConfig config() const {
    dener_world_config c{};
    c.struct_size = sizeof c;
    check(dener_world_config_get(w_, &c));
    return WorldConfig(c);
  }

  // The next episode from the world's own seed stream.
  void reset() { check(dener_world_reset(w_)); }
  // Restart the seed stream: the same seed always gives the same episode.
  void reset(uint64_t seed) { check(dener_world_reset_seeded(w_, seed)); }

  // actions: [n_agents][2].
  void step(std::span<const double> actions) {
    check(dener_world_step(w_, required(actions), actions.size()));
  }

  // obs: [n_agents][obs_stride], rows zero-padded past each agent's obs_dim.
  void observe(std::span<double> obs) const { check(dener_world_observe(w_, required(obs), obs.size())); }
  std::vector<double> observe() const {
    const dener_world_info i = info();
    std::vector<double> obs(to_size(i.n_agents) * to_size(i.obs_stride));
    observe(obs);
    return obs;
  }

  int32_t obs_dim(int32_t agent) const {
    int32_t dim = 0;
    check(dener_world_obs_dim_get(w_, agent, &dim));
    return dim;
  }

  // The last step's reward per agent, [n_agents].
  void rewards(std::span<double> out) const { check(dener_world_rewards_get(w_, required(out), out.size())); }
  std::vector<double> rewards() const {
    std::vector<double> out(to_size(info().n_agents));
    rewards(out);
    return out;
  }

  // The last step's reward terms, [n_agents][DENER_TERM_COUNT]; each row sums to the reward.
  void reward_terms(std::span<double> out) const {
    check(dener_world_reward_terms_get(w_, required(out), out.size()));
  }
  std::vector<double> reward_terms() const {
    std::vector<double> out(to_size(info().n_agents) * static_cast<size_t>(DENER_TERM_COUNT));
    reward_terms(out);
    return out;
  }

  // Copies the parts whose span is non-empty; an empty span skips that part.
  void get_state(std::span<double> agent_pos, std::span<double> agent_vel = {},
                 std::span<double> obstacle_pos = {}) const {
    check(dener_world_state_get(w_, optional(agent_pos), agent_pos.size(), optional(agent_vel), agent_vel.size(),
                                optional(obstacle_pos), obstacle_pos.size()));
  }
  State get_state() const {
    const dener_world_info i = info();
    State s{std::vector<double>(to_size(i.n_agents) * 2), std::vector<double>(to_size(i.n_agents) * 2),
            std::vector<double>(to_size(i.n_obstacles) * 2)};
    get_state(s.agent_pos, s.agent_vel, s.obstacle_pos);
    return s;
  }

  // Injects the parts whose span is non-empty; an empty span keeps that part. On error (a short
  // span, NaN/Inf) nothing changes.
  void set_state(std::span<const double> agent_pos, std::span<const double> agent_vel = {},
                 std::span<const double> obstacle_pos = {}) {
    check(dener_world_state_set(w_, optional(agent_pos), agent_pos.size(), optional(agent_vel), agent_vel.size(),
                                optional(obstacle_pos), obstacle_pos.size()));
  }
  void set_state(const State& s) { set_state(s.agent_pos, s.agent_vel, s.obstacle_pos); }

  // Restores the counters of a dener_world_info (steps, episode, rng_state): with set_state a
  // copy continues bit-identically. Negative steps or episode throw; nothing changes then.
  void set_counters(int64_t steps, int64_t episode, uint64_t rng_state) {
    check(dener_world_counters_set(w_, steps, episode, rng_state));
  }

  // The network of the current positions. Two calls, as the C API intends: the first learns
  // the edge count, the second fills offsets and indices sized from it.
  Neighbours neighbours() const {
    size_t n_edges = 0;
    check(dener_world_neighbours_get(w_, nullptr, 0, nullptr, 0, &n_edges));
    Neighbours n{std::vector<int32_t>(to_size(info().n_agents) + 1), std::vector<int32_t>(n_edges)};
    check(dener_world_neighbours_get(w_, n.offsets.data(), n.offsets.size(), optional(std::span<int32_t>(n.indices)),
                                 n.indices.size(), &n_edges));
    return n;
  }

  dener_network_stats network_stats() const {
    dener_network_stats s{};
    s.struct_size = sizeof s;
    check(dener_world_network_stats_get(w_, &s));
    return s;
  }

  // Pursuit statistics of the current state: distances of the pursuers to the nearest evader
  // (min / mean / max) and contacts, as evaluation and training report them per step.
  dener_step_metrics metrics() const {
    dener_step_metrics m{};
    m.struct_size = sizeof m;
    check(dener_world_metrics_get(w_, &m));
    return m;
  }

 protected:
  explicit WorldOps(dener_world* w) noexcept : w_(w) {}
  WorldOps(const WorldOps&) = default;
  WorldOps(WorldOps&&) = default;
  WorldOps& operator=(const WorldOps&) = default;
  WorldOps& operator=(WorldOps&&) = default;
  ~WorldOps() = default;

  dener_world* w_;
};

}  // namespace detail

// A world someone else owns: one borrowed from a VecEnv (VecEnv::world), or a view of a World.
// Copying it copies the pointer; it never destroys anything. It must not outlive the owner.
class WorldView : public detail::WorldOps {
 public:
  WorldView() noexcept : WorldOps(nullptr) {}
  explicit WorldView(dener_world* borrowed) noexcept : WorldOps(borrowed) {}
};

// Owns one dener_world (created from a WorldConfig, destroyed with it). Move-only; a moved-from
// World is empty, and calls on it throw DENER_ERR_NULL_POINTER.
class World : public detail::WorldOps {
 public:
  // Makes the world and resets it to episode 0 of cfg->seed.
  explicit World(const WorldConfig& cfg) : WorldOps(nullptr) { check(dener_world_create(&cfg.c(), &w_)); }
  // Takes ownership of a world made with dener_world_create (not one borrowed from a vecenv).
  static World adopt(dener_world* owned) noexcept { return World(owned); }

  ~World() { dener_world_destroy(w_); }
  World(World&& other) noexcept : WorldOps(std::exchange(other.w_, nullptr)) {}
  World& operator=(World&& other) noexcept {
    if (this != &other) {
      dener_world_destroy(w_);
      w_ = std::exchange(other.w_, nullptr);
    }
    return *this;
  }
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // Gives up ownership; the caller must dener_world_destroy the result.
  [[nodiscard]] dener_world* release() noexcept { return std::exchange(w_, nullptr); }

  // A non-owning view, e.g. to pass an owned world where a WorldView is taken. Not available on
  // a temporary World, whose view would dangle at once.
  WorldView view() const& noexcept { return WorldView(w_); }
  WorldView view() && = delete;
  operator WorldView() const& noexcept { return view(); }  // NOLINT(google-explicit-constructor)
  operator WorldView() && = delete;

 private:
  explicit World(dener_world* owned) noexcept : WorldOps(owned) {}
};

// ---------------------------------------------------------------------------------------------
// Vector environment
// ---------------------------------------------------------------------------------------------

// Output buffers of VecEnv::step; any left empty is not written (NULL to the C API).
struct StepOutputs {
  std::span<double> obs{};        // [B][n_agents][obs_stride], after auto-reset
  std::span<double> rewards{};    // [B][n_agents]
  std::span<double> terms{};      // [B][n_agents][DENER_TERM_COUNT]
  std::span<uint8_t> done{};      // [B]
  std::span<double> final_obs{};  // [B][n_agents][obs_stride], before auto-reset
};

// Owns a dener_vecenv: B worlds stepped in parallel. Move-only, like World.
class VecEnv {
 public:
  VecEnv(const WorldConfig& world_cfg, const VecEnvConfig& vec_cfg = VecEnvConfig{}) {
    check(dener_vecenv_create(&world_cfg.c(), &vec_cfg.c(), &env_));
  }
  ~VecEnv() { dener_vecenv_destroy(env_); }
  VecEnv(VecEnv&& other) noexcept : env_(std::exchange(other.env_, nullptr)) {}
  VecEnv& operator=(VecEnv&& other) noexcept {
    if (this != &other) {
      dener_vecenv_destroy(env_);
      env_ = std::exchange(other.env_, nullptr);
    }
    return *this;
  }
  VecEnv(const VecEnv&) = delete;
  VecEnv& operator=(const VecEnv&) = delete;

  dener_vecenv* get() const noexcept { return env_; }
  explicit operator bool() const noexcept { return env_ != nullptr; }

  // The sizes of one world (steps and episode are world 0's).
  dener_world_info info() const { return query().first; }
  int32_t n_worlds() const { return query().second; }

  // Resets every world (stream b restarts from (seed, b)) and writes the first observations,
  // [B][n_agents][obs_stride], unless obs is empty.
  void reset(uint64_t seed, std::span<double> obs = {}) {
    check(dener_vecenv_reset(env_, seed, detail::optional(obs), obs.size()));
  }

  // actions: [B][n_agents][2]. On an invalid action nothing is stepped.
  void step(std::span<const double> actions, const StepOutputs& out = {}) {
    check(dener_vecenv_step(env_, detail::required(actions), actions.size(), detail::optional(out.obs),
                            out.obs.size(), detail::optional(out.rewards), out.rewards.size(),
                            detail::optional(out.terms), out.terms.size(), detail::optional(out.done),
                            out.done.size(), detail::optional(out.final_obs), out.final_obs.size()));
  }

  // World b, borrowed: valid until this VecEnv is destroyed; do not use it during step().
  // Non-const like the C call: the view can change the world (e.g. set_state).
  WorldView world(int32_t b) {
    dener_world* w = nullptr;
    check(dener_vecenv_world_get(env_, b, &w));
    return WorldView(w);
  }

 private:
  std::pair<dener_world_info, int32_t> query() const {
    dener_world_info info{};
    info.struct_size = sizeof info;
    int32_t n = 0;
    check(dener_vecenv_info_get(env_, &info, &n));
    return {info, n};
  }

  dener_vecenv* env_ = nullptr;
};

// ---------------------------------------------------------------------------------------------
// Learner
// ---------------------------------------------------------------------------------------------

// What an episode callback tells the trainer.
enum class TrainControl { proceed, stop };

// Called after every finished episode with its metrics (see dener_episode_metrics in dener.h).
// Returning TrainControl::stop ends training once every episode of that step has been reported.
// It may throw: training then stops and Trainer::train rethrows the exception.
using EpisodeCallback = std::function<TrainControl(const dener_episode_metrics&)>;

// The trainer's counters (dener_trainer_progress_get).
struct TrainerProgress {
  int64_t episodes = 0;       // finished episodes, all worlds
  int64_t env_steps = 0;      // transitions stored
  int64_t update_rounds = 0;  // update rounds run
};

namespace detail {

// The C side of a train call: the user's callback and the first exception it threw. The C
// library calls train_trampoline, which never lets an exception out (it would unwind through C
// frames: undefined behaviour). After an exception it asks to stop and does not call the user
// again, even for the other worlds of the same step.
struct TrainCall {
  const EpisodeCallback* callback;
  std::exception_ptr error;
};

inline int32_t train_trampoline(const dener_episode_metrics* metrics, void* user) noexcept {
  auto* call = static_cast<TrainCall*>(user);
  if (call->error) return 1;
  try {
    return (*call->callback)(*metrics) == TrainControl::stop ? 1 : 0;
  } catch (...) {
    call->error = std::current_exception();
    return 1;
  }
}

inline std::string path_string(const std::filesystem::path& path) { return path.string(); }

}  // namespace detail

namespace detail {

// Every operation on a dener_trainer* but training, shared by the owning Trainer and the
// borrowing TrainerView (a run's trainer, which only the run trains). As WorldOps: protected
// copies, and a null handle throws DENER_ERR_NULL_POINTER.
class TrainerOps {
 public:
  dener_trainer* get() const noexcept { return t_; }
  explicit operator bool() const noexcept { return t_ != nullptr; }

  TrainerProgress progress() const {
    TrainerProgress p;
    check(dener_trainer_progress_get(t_, &p.episodes, &p.env_steps, &p.update_rounds));
    return p;
  }

  // Actions of every agent for the observations of one world: obs [n_agents][obs_stride],
  // actions [n_agents][2]. explore = false: the deterministic actors.
  void act(std::span<const double> obs, std::span<double> actions, bool explore = false) {
    check(dener_trainer_act(t_, required(obs), obs.size(), required(actions), actions.size(), explore ? 1 : 0));
  }
  std::vector<double> act(std::span<const double> obs, bool explore = false) {
    const WorldConfig w = world_config();
    std::vector<double> actions((to_size(w->n_pursuers) + to_size(w->n_evaders)) * 2);
    act(obs, actions, explore);
    return actions;
  }

  WorldConfig world_config() const {
    dener_world_config c{};
    c.struct_size = sizeof c;
    check(dener_trainer_config_get(t_, &c, nullptr));
    return WorldConfig(c);
  }
  TrainerConfig config() const {
    dener_trainer_config c{};
    c.struct_size = sizeof c;
    check(dener_trainer_config_get(t_, nullptr, &c));
    return TrainerConfig(c);
  }

  // A checkpoint (atomic write). include_replay = false leaves the replay buffer out: smaller,
  // but a resumed run is then no longer bit-identical.
  void save(const std::filesystem::path& path, bool include_replay = true) const {
    check(dener_trainer_save(t_, path_string(path).c_str(), include_replay ? 1 : 0));
  }
  // The actors and the world config as a policy file for Policy (atomic write).
  void export_policy(const std::filesystem::path& path) const {
    check(dener_trainer_export_policy(t_, path_string(path).c_str()));
  }

 protected:
  explicit TrainerOps(dener_trainer* t) noexcept : t_(t) {}
  TrainerOps(const TrainerOps&) = default;
  TrainerOps(TrainerOps&&) = default;
  TrainerOps& operator=(const TrainerOps&) = default;
  TrainerOps& operator=(TrainerOps&&) = default;
  ~TrainerOps() = default;

  dener_trainer* t_;
};

}  // namespace detail

// A trainer someone else owns: a run's (Run::trainer), valid while the run lives. Copying it
// copies the pointer; it never destroys anything. The run trains it (Run::train), so a view
// has no train().
class TrainerView : public detail::TrainerOps {
 public:
  TrainerView() noexcept : TrainerOps(nullptr) {}
  explicit TrainerView(dener_trainer* borrowed) noexcept : TrainerOps(borrowed) {}
};

// Owns a dener_trainer: MADDPG over n_worlds worlds with a learning evader. Move-only; a
// moved-from Trainer is empty, and calls on it throw DENER_ERR_NULL_POINTER.
class Trainer : public detail::TrainerOps {
 public:
  Trainer(const WorldConfig& world_cfg, const TrainerConfig& trainer_cfg = TrainerConfig{}) : TrainerOps(nullptr) {
    check(dener_trainer_create(&world_cfg.c(), &trainer_cfg.c(), &t_));
  }
  // A trainer restored from a checkpoint written by save(): training continues where it stopped.
  static Trainer load(const std::filesystem::path& checkpoint) {
    dener_trainer* t = nullptr;
    check(dener_trainer_load(detail::path_string(checkpoint).c_str(), &t));
    return Trainer(t);
  }

  ~Trainer() { dener_trainer_destroy(t_); }
  Trainer(Trainer&& other) noexcept : TrainerOps(std::exchange(other.t_, nullptr)) {}
  Trainer& operator=(Trainer&& other) noexcept {
    if (this != &other) {
      dener_trainer_destroy(t_);
      t_ = std::exchange(other.t_, nullptr);
    }
    return *this;
  }
  Trainer(const Trainer&) = delete;
  Trainer& operator=(const Trainer&) = delete;

  // Trains until at least `episodes` (> 0) more episodes have finished (the count can overshoot
  // to the next multiple of n_worlds). An empty callback is allowed. If the callback throws,
  // training stops after the current step and the exception is rethrown here; the trainer stays
  // usable (its counters include the episodes that were run).
  void train(int64_t episodes, const EpisodeCallback& callback = {}) {
    if (!callback) {
      check(dener_trainer_train(t_, episodes, nullptr, nullptr));
      return;
    }
    detail::TrainCall call{&callback, nullptr};
    const dener_status status = dener_trainer_train(t_, episodes, &detail::train_trampoline, &call);
    if (call.error) std::rethrow_exception(call.error);
    check(status);
  }

 private:
  explicit Trainer(dener_trainer* owned) noexcept : TrainerOps(owned) {}
};

// What an evaluation callback tells dener_policy_evaluate.
enum class EvalControl { proceed, stop };

// Called before episode `episode` (0 .. episodes-1) of an evaluation. Returning
// EvalControl::stop ends it: Policy::evaluate then throws Error(DENER_ERR_STATE). It may throw:
// the evaluation stops and Policy::evaluate rethrows the exception.
using EvalCallback = std::function<EvalControl(int64_t episode, int64_t episodes)>;

// The result of Policy::evaluate: the summary (means and standard deviations over episodes,
// capture rate; see dener_eval_report in dener.h) and one row per episode (row k: the episode
// from seed + k).
struct EvalReport {
  dener_eval_report summary{};
  std::vector<dener_eval_episode> episodes;
};

namespace detail {

// As TrainCall: the user's callback and the first exception it threw, never unwinding into C.
struct EvalCall {
  const EvalCallback* callback;
  std::exception_ptr error;
};

inline int32_t eval_trampoline(int64_t episode, int64_t episodes, void* user) noexcept {
  auto* call = static_cast<EvalCall*>(user);
  if (call->error) return 1;
  try {
    return (*call->callback)(episode, episodes) == EvalControl::stop ? 1 : 0;
  } catch (...) {
    call->error = std::current_exception();
    return 1;
  }
}

}  // namespace detail

// Owns a dener_policy: the exported actors, to act in an evaluation or a control loop. Move-only.
class Policy {
 public:
  // Loads a policy file (or a checkpoint's actors). Corrupt or mismatched files throw
  // DENER_ERR_FORMAT, unreadable ones DENER_ERR_IO.
  explicit Policy(const std::filesystem::path& path) {
    check(dener_policy_load(detail::path_string(path).c_str(), &p_));
  }
  ~Policy() { dener_policy_destroy(p_); }
  Policy(Policy&& other) noexcept : p_(std::exchange(other.p_, nullptr)) {}
  Policy& operator=(Policy&& other) noexcept {
    if (this != &other) {
      dener_policy_destroy(p_);
      p_ = std::exchange(other.p_, nullptr);
    }
    return *this;
  }
  Policy(const Policy&) = delete;
  Policy& operator=(const Policy&) = delete;

  dener_policy* get() const noexcept { return p_; }
  explicit operator bool() const noexcept { return p_ != nullptr; }

  // The world config the policy was trained in: make the World from it so that observations
  // have the layout the actors expect.
  WorldConfig world_config() const {
    dener_world_config c{};
    c.struct_size = sizeof c;
    check(dener_policy_world_config_get(p_, &c));
    return WorldConfig(c);
  }

  // The deployment defaults for this policy (dener_policy_deploy_config_get): DeployConfig's,
  // with the fence of the policy's arena, (-L, -L, 0) .. (L, L, 1.5).
  DeployConfig deploy_config() const {
    dener_deploy_config c{};
    c.struct_size = sizeof c;
    check(dener_policy_deploy_config_get(p_, &c));
    return DeployConfig(c);
  }

  // The deterministic action of `agent` for its own observation (obs_dim(agent) values; a row
  // of World::observe() may be passed whole). Allocates nothing.
  void act(int32_t agent, std::span<const double> obs, std::span<double> action) {
    check(dener_policy_act(p_, agent, detail::required(obs), obs.size(), detail::required(action), action.size()));
  }
  std::array<double, 2> act(int32_t agent, std::span<const double> obs) {
    std::array<double, 2> u{};
    act(agent, obs, u);
    return u;
  }

  // The paper's Table II evaluation (dener_policy_evaluate) in the world the policy was trained
  // in: cfg->episodes episodes, episode k from seed + k, deterministic actors, each agent on its
  // own observation. An empty callback is allowed.
  EvalReport evaluate(const EvalConfig& cfg = EvalConfig{}, const EvalCallback& callback = {}) {
    return run_evaluation(nullptr, cfg, callback);
  }
  // The same in another world whose observation layout is the policy's (same agents, obs_mode
  // and observation sizes; the arena, physics, protocol or episode length may differ).
  EvalReport evaluate(const WorldConfig& world, const EvalConfig& cfg = EvalConfig{},
                      const EvalCallback& callback = {}) {
    return run_evaluation(&world.c(), cfg, callback);
  }

 private:
  EvalReport run_evaluation(const dener_world_config* world, const EvalConfig& cfg, const EvalCallback& callback) {
    EvalReport r;
    r.summary.struct_size = sizeof r.summary;
    // Rows for a count dener.h allows (1 .. 1e8); any other is left for the library to reject
    // (DENER_ERR_INVALID_ARGUMENT) rather than allocated here.
    constexpr int64_t kMaxEpisodes = 100000000;
    if (cfg->episodes > 0 && cfg->episodes <= kMaxEpisodes) r.episodes.resize(detail::to_size(cfg->episodes));
    dener_eval_episode* rows = r.episodes.empty() ? nullptr : r.episodes.data();
    if (!callback) {
      check(dener_policy_evaluate(p_, world, &cfg.c(), &r.summary, rows, r.episodes.size(), nullptr, nullptr));
      return r;
    }
    detail::EvalCall call{&callback, nullptr};
    const dener_status status =
        dener_policy_evaluate(p_, world, &cfg.c(), &r.summary, rows, r.episodes.size(), &detail::eval_trampoline, &call);
    if (call.error) std::rethrow_exception(call.error);
    check(status);
    return r;
  }

  dener_policy* p_ = nullptr;
};

// The JSON report of an evaluation (dener_eval_report_json), the format of a run's eval.json
// and of `dener eval`: "policy" is policy_name, "world" the fields of `world` (the world
// evaluated in), then the summary's means and standard deviations and the per-episode arrays
// of report.episodes (at least report.summary.episodes rows). Ends with a newline.
inline std::string eval_report_json(const std::string& policy_name, const WorldConfig& world,
                                    const EvalReport& report) {
  const std::span<const dener_eval_episode> rows(report.episodes);
  size_t length = 0;
  check(dener_eval_report_json(policy_name.c_str(), &world.c(), &report.summary, detail::required(rows), rows.size(),
                               nullptr, 0, &length));
  std::string text(length + 1, '\0');  // the library writes the terminating NUL too
  check(dener_eval_report_json(policy_name.c_str(), &world.c(), &report.summary, detail::required(rows), rows.size(),
                               text.data(), text.size(), nullptr));
  text.resize(length);
  return text;
}

// ---------------------------------------------------------------------------------------------
// Runs
// ---------------------------------------------------------------------------------------------

// Owns a dener_run: a training run in a directory (config.toml, run.json, metrics.csv,
// checkpoints, the policy, eval.json; see dener.h's "Runs"). Move-only; the files stay when it
// is destroyed, and Run::open continues the run exactly where it stopped.
class Run {
 public:
  // A new run in `dir`; note_json (may be empty) is a JSON object whose keys run.json gets.
  static Run create(const std::filesystem::path& dir, const WorldConfig& world, const TrainerConfig& trainer = {},
                    const RunConfig& cfg = {}, const std::string& note_json = {}) {
    dener_run* r = nullptr;
    check(dener_run_create(detail::path_string(dir).c_str(), &world.c(), &trainer.c(), &cfg.c(),
                           note_json.empty() ? nullptr : note_json.c_str(), &r));
    return Run(r);
  }
  // The run in `dir`, from its checkpoint; cfg null: the run config run.json records.
  static Run open(const std::filesystem::path& dir, const RunConfig* cfg = nullptr, const std::string& note_json = {}) {
    dener_run* r = nullptr;
    check(dener_run_open(detail::path_string(dir).c_str(), cfg ? &cfg->c() : nullptr,
                         note_json.empty() ? nullptr : note_json.c_str(), &r));
    return Run(r);
  }

  ~Run() { dener_run_destroy(r_); }
  Run(Run&& other) noexcept : r_(std::exchange(other.r_, nullptr)) {}
  Run& operator=(Run&& other) noexcept {
    if (this != &other) {
      dener_run_destroy(r_);
      r_ = std::exchange(other.r_, nullptr);
    }
    return *this;
  }
  Run(const Run&) = delete;
  Run& operator=(const Run&) = delete;

  dener_run* get() const noexcept { return r_; }
  explicit operator bool() const noexcept { return r_ != nullptr; }

  // Trains until `until` episodes of the run have finished (<= 0: the run config's episodes),
  // then writes the final checkpoint and the policy, also when the callback stops it (see
  // info().stopped) or throws (rethrown here).
  dener_run_info train(int64_t until = 0, const EpisodeCallback& callback = {}) {
    if (!callback) {
      check(dener_run_train(r_, until, nullptr, nullptr));
      return info();
    }
    detail::TrainCall call{&callback, nullptr};
    const dener_status status = dener_run_train(r_, until, &detail::train_trampoline, &call);
    if (call.error) std::rethrow_exception(call.error);
    check(status);
    return info();
  }

  // Evaluates the run's policy and writes eval.json; cfg null: the run config's eval_episodes
  // and eval_seed. The callback (may be empty) is polled before every episode, as in
  // Policy::evaluate: EvalControl::stop throws Error(DENER_ERR_STATE) and writes no eval.json.
  dener_eval_report evaluate(const EvalConfig* cfg = nullptr, const EvalCallback& callback = {}) {
    dener_eval_report r{};
    r.struct_size = sizeof r;
    const dener_eval_config* c = cfg ? &cfg->c() : nullptr;
    if (!callback) {
      check(dener_run_evaluate(r_, c, &r, nullptr, nullptr));
      return r;
    }
    detail::EvalCall call{&callback, nullptr};
    const dener_status status = dener_run_evaluate(r_, c, &r, &detail::eval_trampoline, &call);
    if (call.error) std::rethrow_exception(call.error);
    check(status);
    return r;
  }

  // The run's state; info().dir is valid while the run lives.
  dener_run_info info() const {
    dener_run_info i{};
    i.struct_size = sizeof i;
    check(dener_run_info_get(r_, &i));
    return i;
  }
  RunConfig config() const {
    dener_run_config c{};
    c.struct_size = sizeof c;
    check(dener_run_config_get(r_, &c));
    return RunConfig(c);
  }
  // The run's trainer, borrowed (valid while the run lives; the run trains it with train()).
  TrainerView trainer() const {
    dener_trainer* t = nullptr;
    check(dener_run_trainer_get(r_, &t));
    return TrainerView(t);
  }

 private:
  explicit Run(dener_run* owned) noexcept : r_(owned) {}

  dener_run* r_ = nullptr;
};

// ---------------------------------------------------------------------------------------------
// Deployment controller
// ---------------------------------------------------------------------------------------------

// The sizes a deployment controller expects (dener_deploy_counts_get): poses come for
// n_pursuers + n_evaders drones, pursuers first; obstacles are n_obstacles (x, y) pairs.
struct DeployCounts {
  int32_t n_pursuers = 0;
  int32_t n_evaders = 0;
  int32_t n_obstacles = 0;
};

// Owns a dener_deploy: the exported pursuers flying real drones (see dener.h's "Deployment
// controller"). It borrows its Policy, which must outlive it and must not be used elsewhere
// while it ticks. Move-only; a moved-from Deployment is empty, and calls on it throw
// DENER_ERR_NULL_POINTER. tick() allocates nothing.
class Deployment {
 public:
  // An invalid config throws DENER_ERR_INVALID_ARGUMENT naming the field.
  Deployment(Policy& policy, const DeployConfig& cfg) { check(dener_deploy_create(policy.get(), &cfg.c(), &d_)); }
  // The defaults for the policy (Policy::deploy_config).
  explicit Deployment(Policy& policy) : Deployment(policy, policy.deploy_config()) {}

  ~Deployment() { dener_deploy_destroy(d_); }
  Deployment(Deployment&& other) noexcept : d_(std::exchange(other.d_, nullptr)) {}
  Deployment& operator=(Deployment&& other) noexcept {
    if (this != &other) {
      dener_deploy_destroy(d_);
      d_ = std::exchange(other.d_, nullptr);
    }
    return *this;
  }
  Deployment(const Deployment&) = delete;
  Deployment& operator=(const Deployment&) = delete;

  dener_deploy* get() const noexcept { return d_; }
  explicit operator bool() const noexcept { return d_ != nullptr; }

  DeployCounts counts() const {
    DeployCounts n;
    check(dener_deploy_counts_get(d_, &n.n_pursuers, &n.n_evaders, &n.n_obstacles));
    return n;
  }

  // The latest pose of `drone` (pursuers first, then evaders). A rejected pose (a bad index,
  // NaN/Inf, out of range, time going backwards) throws DENER_ERR_INVALID_ARGUMENT with the
  // reason, is counted in status().poses_rejected and changes nothing else: a control loop
  // catches it, logs what() and goes on.
  void set_pose(int32_t drone, const dener_deploy_pose& pose) { check(dener_deploy_pose_set(d_, drone, &pose)); }

  // Obstacle positions, [n_obstacles][2] metres. Until the first call the pursuers see none.
  void set_obstacles(std::span<const double> xy) {
    check(dener_deploy_obstacles_set(d_, detail::required(xy), xy.size()));
  }

  // Takeoff throws DENER_ERR_STATE while the emergency stop is engaged.
  void takeoff() { check(dener_deploy_takeoff(d_)); }
  void land() { check(dener_deploy_land(d_)); }
  void estop(bool engaged = true) { check(dener_deploy_estop(d_, engaged ? 1 : 0)); }

  // One control tick at time `now` (the poses' clock): one setpoint per pursuer into
  // setpoints[0 .. n_pursuers). On error nothing changes.
  void tick(double now, std::span<dener_deploy_setpoint> setpoints) {
    check(dener_deploy_tick(d_, now, detail::required(setpoints), setpoints.size()));
  }

  // The counters and the number of pursuers in each dener_deploy_mode.
  dener_deploy_status status() const {
    dener_deploy_status s{};
    s.struct_size = sizeof s;
    check(dener_deploy_status_get(d_, &s));
    return s;
  }

 private:
  dener_deploy* d_ = nullptr;
};

}  // namespace dener

#endif  // DENER_DENER_HPP
