// dener C++ example: 64 worlds of 10 pursuers, 1 evader and 3 obstacles, stepped for one
// episode with a hand-written chase heuristic (pursuers head for the evader, the evader runs
// from its nearest pursuer). Prints the mean reward per term and the mean pursuer-evader
// distance. Uses only dener.hpp, the C++ wrapper over libdener's C ABI.
#include <array>
#include <cmath>
#include <cstdio>
#include <exception>
#include <vector>

#include <dener/dener.hpp>

namespace {

// The actions of every agent of every world from their MPE observations, [B][A][2].
// In the MPE layout an agent sees its velocity (2), position (2), the obstacles (2 each),
// then every other agent relative to itself (2 each, in agent order, skipping itself).
void chase(const dener_world_info& info, size_t n_worlds, const std::vector<double>& obs, std::vector<double>& u) {
  const auto A = static_cast<size_t>(info.n_agents), P = static_cast<size_t>(info.n_pursuers);
  const auto stride = static_cast<size_t>(info.obs_stride);
  const size_t others = 4 + 2 * static_cast<size_t>(info.n_obstacles);
  for (size_t row = 0; row < n_worlds * A; ++row) {
    const double* o = &obs[row * stride];
    const bool pursuer = row % A < P;
    double dx = 0.0, dy = 0.0;
    if (pursuer) {  // the evader is the last agent, so the last "other" entry
      dx = o[others + 2 * (A - 2)];
      dy = o[others + 2 * (A - 2) + 1];
    } else {  // flee from the nearest pursuer
      double best = INFINITY;
      for (size_t j = 0; j < P; ++j) {
        const double d = std::hypot(o[others + 2 * j], o[others + 2 * j + 1]);
        if (d < best) {
          best = d;
          dx = -o[others + 2 * j];
          dy = -o[others + 2 * j + 1];
        }
      }
    }
    const double len = std::hypot(dx, dy) + 1e-9;
    u[2 * row] = dx / len;  // |u| = 1: full thrust, as tanh actors can give
    u[2 * row + 1] = dy / len;
  }
}

int run() {
  dener::check_abi();  // refuse a libdener of another ABI than the headers

  dener::WorldConfig cfg;
  cfg->n_pursuers = 10;
  cfg->n_evaders = 1;
  cfg->n_obstacles = 3;
  cfg->seed = 1;
  dener::VecEnvConfig vec;
  vec->n_worlds = 64;
  vec->auto_reset = 0;  // one episode only: keep the last observation of it

  dener::VecEnv env(cfg, vec);
  const dener_world_info info = env.info();
  const auto B = static_cast<size_t>(env.n_worlds()), A = static_cast<size_t>(info.n_agents);
  const auto P = static_cast<size_t>(info.n_pursuers), T = static_cast<size_t>(DENER_TERM_COUNT);
  const size_t stride = static_cast<size_t>(info.obs_stride);
  const size_t evader_rel = 4 + 2 * static_cast<size_t>(info.n_obstacles) + 2 * (A - 2);

  std::vector<double> obs(B * A * stride), actions(B * A * 2), rewards(B * A), terms(B * A * T);
  env.reset(cfg->seed, obs);

  std::array<double, DENER_TERM_COUNT> pursuer_terms{}, evader_terms{};
  double distance = 0.0;
  for (int32_t t = 0; t < info.episode_length; ++t) {
    chase(info, B, obs, actions);
    env.step(actions, {.obs = obs, .rewards = rewards, .terms = terms});
    for (size_t row = 0; row < B * A; ++row) {
      auto& sum = row % A < P ? pursuer_terms : evader_terms;
      for (size_t k = 0; k < T; ++k) sum[k] += terms[row * T + k];
      if (row % A < P) distance += std::hypot(obs[row * stride + evader_rel], obs[row * stride + evader_rel + 1]);
    }
  }

  const double steps = info.episode_length * static_cast<double>(B);
  const char* names[DENER_TERM_COUNT] = {"bound", "collision", "capture", "distance", "network"};
  std::printf("dener %s: %zu worlds x %d steps, %zu pursuers, 1 evader, %d obstacles\n",
              dener::version().data(), B, info.episode_length, P, info.n_obstacles);
  std::printf("%-10s %12s %12s\n", "term", "pursuer", "evader");
  for (size_t k = 0; k < T; ++k)
    std::printf("%-10s %12.4f %12.4f\n", names[k], pursuer_terms[k] / (steps * static_cast<double>(P)),
                evader_terms[k] / (steps * static_cast<double>(A - P)));
  std::printf("mean pursuer-evader distance: %.4f m\n", distance / (steps * static_cast<double>(P)));
  return 0;
}

}  // namespace

int main() {
  try {
    return run();
  } catch (const dener::Error& e) {
    std::fprintf(stderr, "dener error %s: %s\n", e.status_name(), e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
  }
  return 1;
}
