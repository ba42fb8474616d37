#include "dener/core/learn/trainer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "dener/core/error.hpp"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace dener::core::learn {
namespace {

AgentLayout layout_of(const World& w, const TrainerConfig& cfg) {
  AgentLayout l;
  l.n_agents = w.n_agents();
  l.n_pursuers = w.n_pursuers();
  l.obs_stride = w.obs_stride();
  for (int32_t i = 0; i < w.n_agents(); ++i) l.obs_dim.push_back(w.obs_dim(i));
  l.state_len = cfg.critic_input == CriticInput::state ? state_len(w.config()) : w.n_agents() * w.obs_stride();
  l.episode_length = w.config().episode_length;
  return l;
}

VecEnvOptions env_options(const TrainerConfig& cfg) {
  VecEnvOptions o;
  o.n_worlds = cfg.n_worlds;
  o.n_threads = cfg.n_threads;
  o.auto_reset = false;  // the trainer needs the final state before it resets a world
  return o;
}

WorldConfig seeded(WorldConfig w, const TrainerConfig& cfg) {
  w.seed = derive_seed(cfg.seed, 0x5EED);
  return w;
}

const TrainerConfig& validated(const TrainerConfig& cfg) {
  validate(cfg);
  return cfg;
}

// Eigen allocates its GEMM blocking workspace on every large product. With glibc's default
// thresholds those blocks are mmapped and unmapped (or the heap trimmed) each time, and the page
// faults cost about half of an update round (measured: 5.6 s instead of 11.9 s for 1,500 episodes
// of 10 + 1 agents). Keeping freed memory in the heap avoids that. This is process-wide, so it
// is done once, when the first trainer is made; it only changes when memory returns to the OS.
void keep_freed_memory_in_heap() {
#if defined(__GLIBC__)
  static const bool done = [] {
    mallopt(M_MMAP_THRESHOLD, 256 << 20);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    return true;
  }();
  (void)done;
#endif
}

// The layout of the worlds (validating the world config), before any learner is made.
AgentLayout probe_layout(const WorldConfig& world_cfg, const TrainerConfig& cfg) {
  keep_freed_memory_in_heap();
  const World probe(world_cfg);
  return layout_of(probe, cfg);
}

}  // namespace

StepStats step_stats(const World& w) {
  StepStats s;
  const int32_t np = w.n_pursuers();
  const auto& pos = w.positions();
  const double contact = w.config().pursuer_radius + w.config().evader_radius;
  s.dist_min = 1e300;
  s.dist_max = 0.0;
  for (int32_t p = 0; p < np; ++p) {
    double best = 1e300;
    for (int32_t e = np; e < w.n_agents(); ++e) {
      const double d = dist(pos[p], pos[e]);
      best = std::min(best, d);
      if (d <= contact) ++s.captures;
    }
    s.dist_min = std::min(s.dist_min, best);
    s.dist_max = std::max(s.dist_max, best);
    s.dist_mean += best;
  }
  s.dist_mean /= np;
  return s;
}

int32_t state_len(const WorldConfig& cfg) { return 4 * cfg.n_agents() + 2 * cfg.n_obstacles; }

void write_state(const World& w, double* out) {
  for (int32_t i = 0; i < w.n_agents(); ++i) {
    *out++ = w.positions()[i].x;
    *out++ = w.positions()[i].y;
    *out++ = w.velocities()[i].x;
    *out++ = w.velocities()[i].y;
  }
  for (const Vec2& o : w.obstacles()) {
    *out++ = o.x;
    *out++ = o.y;
  }
}

AgentLayout Trainer::layout_for(const WorldConfig& world_cfg, const TrainerConfig& cfg) {
  return probe_layout(world_cfg, cfg);
}

Trainer::Trainer(const WorldConfig& world_cfg, const TrainerConfig& cfg, const LearnerFactory& make)
    : world_cfg_(world_cfg),
      cfg_(validated(cfg)),
      env_(seeded(world_cfg, cfg), env_options(cfg)),
      layout_(probe_layout(world_cfg, cfg)),
      learner_(make(layout_, cfg)),
      rng_(derive_seed(cfg.seed, 2)),
      act_rng_(derive_seed(cfg.seed, 3)) {
  const size_t w = static_cast<size_t>(cfg.n_worlds), a = static_cast<size_t>(layout_.n_agents);
  obs_.assign(w * a * layout_.obs_stride, 0.0);
  next_obs_.assign(obs_.size(), 0.0);
  actions_.assign(w * a * 2, 0.0);
  act_out_.assign(a * 2, 0.0);
  rewards_.assign(w * a, 0.0);
  terms_.assign(w * a * kRewardTerms, 0.0);
  if (learner_->needs_state()) {
    const size_t sl = static_cast<size_t>(state_len(world_cfg));
    state_.assign(w * sl, 0.0);
    next_state_.assign(w * sl, 0.0);
  }
  done_.assign(w, 0);
  terminated_.assign(w, 0);
  reward_sum_.assign(w * a, 0.0);
  term_sum_.assign(w * a * kRewardTerms, 0.0);
  for (auto* v : {&dist_min_, &dist_mean_, &dist_max_, &captures_, &degree_, &reach_}) v->assign(w, 0.0);
  steps_in_episode_.assign(w, 0);
  for (int32_t b = 0; b < env_.n_worlds(); ++b)
    env_.world(b).observe(obs_.data() + static_cast<size_t>(b) * a * layout_.obs_stride, layout_.obs_stride);
}

// An actor whose parameters overflowed in the update rounds (training diverged) acts NaN/Inf:
// that is the trainer's state, not a bad argument to the world; it stops training, and act()
// never hands such an action out.
void Trainer::require_finite_actions(const std::vector<double>& actions, bool in_training) {
  const auto n_agents = static_cast<size_t>(layout_.n_agents);
  for (size_t i = 0; i < actions.size(); ++i) {
    if (std::isfinite(actions[i])) continue;
    if (in_training) diverged_ = true;
    const std::string where = in_training ? " in world " + std::to_string(i / 2 / n_agents) : std::string();
    fail(Errc::state, "training diverged: the actor of agent " + std::to_string(i / 2 % n_agents) +
                          " gave a non-finite action" + where + " at episode " + std::to_string(episodes_) +
                          " (its parameters are no longer finite or overflow float32)");
  }
}

void Trainer::act(const double* obs, double* actions, bool explore) {
  learner_->act(obs, 1, explore ? ActMode::explore : ActMode::deterministic, episodes_, act_rng_, act_out_.data());
  require_finite_actions(act_out_, false);
  std::copy(act_out_.begin(), act_out_.end(), actions);
}

void Trainer::train(int64_t episodes, const EpisodeCallback& callback) {
  if (episodes <= 0) invalid("episodes = " + std::to_string(episodes) + " must be > 0");
  const auto start = Clock::now();
  const int32_t nw = env_.n_worlds();
  const size_t sl = state_.empty() ? 0 : state_.size() / static_cast<size_t>(nw);
  // Saturate: train(INT64_MAX) means "until the callback stops it".
  const int64_t target =
      episodes > std::numeric_limits<int64_t>::max() - episodes_ ? std::numeric_limits<int64_t>::max() : episodes_ + episodes;
  stop_.requested = stop_.stopped = false;
  stop_.next_poll = stop_.measured_from = start;  // the first check polls
  stop_.measured_steps = steps_in_episode_[0];
  const bool polled = static_cast<bool>(stop_.poll);
  // A train() that paused between update rounds left the rest of that step to do.
  if (tail_pending_ && finish_step(callback, start) != Tail::done) return;
  while (episodes_ < target) {
    if (steps_in_episode_[0] == 0) batch_episode_ = episodes_;  // exploration is fixed per episode
    if (polled && stop_now(steps_in_episode_[0] == 0)) return;
    Clock::time_point mark = Clock::now();
    learner_->act(obs_.data(), nw, ActMode::rollout, batch_episode_, rng_, actions_.data());
    require_finite_actions(actions_, true);
    lap(time_.act, mark);
    if (sl > 0)
      for (int32_t b = 0; b < nw; ++b) write_state(env_.world(b), state_.data() + b * sl);
    env_.step(actions_.data(),
              VecStepOutput{nullptr, rewards_.data(), terms_.data(), done_.data(), next_obs_.data()});
    if (sl > 0)
      for (int32_t b = 0; b < nw; ++b) write_state(env_.world(b), next_state_.data() + b * sl);
    lap(time_.env, mark);
    // Every episode ends by the time limit: a truncation (done_), never a terminal state.
    learner_->store(VecTransition{nw, obs_.data(), actions_.data(), rewards_.data(), next_obs_.data(),
                                  sl ? state_.data() : nullptr, sl ? next_state_.data() : nullptr,
                                  terminated_.data(), done_.data()});
    lap(time_.store, mark);
    env_steps_ += nw;
    record_step();
    lap(time_.episode, mark);
    tail_pending_ = true;
    if (finish_step(callback, start) != Tail::done) return;
  }
}

// The rest of a vector step after its transitions are stored: the update rounds due (the stop
// poll is asked before each; paused: the rest waits for the next train()), then the finished
// episodes. stopped: the callback asked to stop.
Trainer::Tail Trainer::finish_step(const EpisodeCallback& callback, Clock::time_point start) {
  const bool polled = static_cast<bool>(stop_.poll);
  while (learner_->update_ready()) {
    if (polled && stop_now(false)) return Tail::paused;
    // Timed per round (a round takes milliseconds), so the stop poll is in no phase.
    Clock::time_point mark = Clock::now();
    learner_->update(rng_, env_.pool());
    lap(time_.update, mark);
  }
  tail_pending_ = false;
  std::swap(obs_, next_obs_);
  const size_t obs_w = static_cast<size_t>(layout_.n_agents) * layout_.obs_stride;
  bool stop = false;
  for (int32_t b = 0; b < env_.n_worlds(); ++b) {
    if (!done_[b]) continue;
    Clock::time_point mark = Clock::now();
    const double seconds = std::chrono::duration<double>(mark - start).count();
    const EpisodeMetrics m = finish_episode(b, seconds);
    // Every finished episode is reported, also those that finish together with the one whose
    // callback asked to stop (all worlds end their episodes at the same step).
    if (callback && callback(m)) stop = true;
    lap(time_.episode, mark);
    World& w = env_.world(b);
    w.reset();
    w.observe(obs_.data() + b * obs_w, layout_.obs_stride);
    lap(time_.env, mark);
  }
  return stop ? Tail::stopped : Tail::done;
}

// Whether train() stops here: at_boundary between two episodes, else mid-episode (between vector
// steps or update rounds). Polls at most every poll_seconds. Once a stop is asked for, it is
// taken at the episode boundary if that is estimated within grace_seconds (from this episode's
// pace in this call) and comes within twice that; otherwise at once, mid-episode.
bool Trainer::stop_now(bool at_boundary) {
  const Clock::time_point now = Clock::now();
  const auto seconds = [](Clock::duration d) { return std::chrono::duration<double>(d).count(); };
  if (at_boundary) {  // the pace of the episode starting now is measured from here
    stop_.measured_from = now;
    stop_.measured_steps = 0;
  }
  if (!stop_.requested) {
    if (now < stop_.next_poll) return false;
    stop_.next_poll = now + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(stop_.timing.poll_seconds));
    if (!stop_.poll()) return false;
    stop_.requested = true;
    stop_.requested_at = now;
    if (!at_boundary) {
      const int64_t done = steps_in_episode_[0], measured = done - stop_.measured_steps;
      const int64_t left = std::max<int64_t>(world_cfg_.episode_length - done, 0);
      const double per_step = measured > 0 ? seconds(now - stop_.measured_from) / static_cast<double>(measured) : 0.0;
      if (per_step * static_cast<double>(left) < stop_.timing.grace_seconds) return false;  // finish the episode
    }
  } else if (!at_boundary && seconds(now - stop_.requested_at) <= 2 * stop_.timing.grace_seconds) {
    return false;
  }
  stop_.stopped = true;
  return true;
}

void Trainer::record_step() {
  const int32_t nw = env_.n_worlds(), na = layout_.n_agents;
  const bool network = world_cfg_.protocol != Protocol::none;
  for (int32_t b = 0; b < nw; ++b) {
    const World& w = env_.world(b);
    for (size_t k = 0; k < static_cast<size_t>(na); ++k) reward_sum_[b * na + k] += rewards_[b * na + k];
    for (size_t k = 0; k < static_cast<size_t>(na) * kRewardTerms; ++k)
      term_sum_[b * na * kRewardTerms + k] += terms_[b * na * kRewardTerms + k];
    const StepStats s = step_stats(w);
    dist_min_[b] += s.dist_min;
    dist_mean_[b] += s.dist_mean;
    dist_max_[b] += s.dist_max;
    captures_[b] += static_cast<double>(s.captures);
    if (network) {
      const NetworkStats ns = w.network_stats();
      degree_[b] += ns.mean_degree;
      reach_[b] += ns.reach_share;
    }
    ++steps_in_episode_[b];
  }
}

EpisodeMetrics Trainer::finish_episode(int32_t b, double seconds) {
  const int32_t na = layout_.n_agents, np = layout_.n_pursuers, ne = na - np;
  const double steps = static_cast<double>(std::max<int64_t>(steps_in_episode_[b], 1));
  EpisodeMetrics m;
  m.episode = episodes_;
  m.env_steps = env_steps_;
  const LearnerProgress progress = learner_->progress();
  m.update_rounds = progress.rounds;
  for (int32_t i = 0; i < na; ++i) {
    const bool evader = i >= np;
    (evader ? m.evader_reward : m.pursuer_reward) += reward_sum_[b * na + i] / (evader ? ne : np);
    for (int32_t t = 0; t < kRewardTerms; ++t)
      (evader ? m.evader_terms : m.pursuer_terms)[t] +=
          term_sum_[(static_cast<size_t>(b) * na + i) * kRewardTerms + t] / (evader ? ne : np);
  }
  m.dist_min = dist_min_[b] / steps;
  m.dist_mean = dist_mean_[b] / steps;
  m.dist_max = dist_max_[b] / steps;
  m.captures = captures_[b];
  m.mean_degree = degree_[b] / steps;
  m.reach_share = reach_[b] / steps;
  m.critic_loss = progress.losses.critic;
  m.actor_loss = progress.losses.actor;
  m.noise_std = learner_->noise_std(batch_episode_);
  m.elapsed_seconds = seconds;

  std::fill_n(reward_sum_.begin() + static_cast<size_t>(b) * na, na, 0.0);
  std::fill_n(term_sum_.begin() + static_cast<size_t>(b) * na * kRewardTerms, na * kRewardTerms, 0.0);
  for (auto* v : {&dist_min_, &dist_mean_, &dist_max_, &captures_, &degree_, &reach_}) (*v)[b] = 0.0;
  steps_in_episode_[b] = 0;
  ++episodes_;
  return m;
}

Trainer::Counters Trainer::counters() const {
  const LearnerProgress p = learner_->progress();
  Counters c;
  c.episodes = episodes_;
  c.env_steps = env_steps_;
  c.since_update = p.since_update;
  c.update_rounds = p.rounds;
  c.rng = rng_.state();
  c.act_rng = act_rng_.state();
  c.critic_loss = p.losses.critic;
  c.actor_loss = p.losses.actor;
  return c;
}

void Trainer::restore(const Counters& c) {
  learner_->restore_progress(LearnerProgress{c.since_update, c.update_rounds, Losses{c.critic_loss, c.actor_loss}});
  episodes_ = c.episodes;
  env_steps_ = c.env_steps;
  rng_.set_state(c.rng);
  act_rng_.set_state(c.act_rng);
  const size_t obs_w = static_cast<size_t>(layout_.n_agents) * layout_.obs_stride;
  for (int32_t b = 0; b < env_.n_worlds(); ++b) env_.world(b).observe(obs_.data() + b * obs_w, layout_.obs_stride);
}

}  // namespace dener::core::learn
