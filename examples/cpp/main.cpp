// examples/cpp/main.cpp - train, evaluate and draw a tiny swarm with dener from C++20.
//
// The scalable set-up of the paper's larger arenas, in miniature: 4 pursuers with the `local`
// observation (only what lies within 1 m, a fixed size whatever N is) and one shared actor and
// critic (parameter sharing), chasing 1 learning evader among 2 obstacles under kNN-DeNeR.
// MADDPG trains on 4 worlds for 200 episodes (seconds; the point is the workflow), a C++
// callback prints progress; the library evaluates the exported policy (Policy::evaluate, i.e.
// dener_policy_evaluate) for 5 episodes with deterministic actors, each pursuer on its own
// observation, and the mean per-step min / average / max pursuer-evader distance is printed;
// the last evaluation episode is played again, recorded, and drawn as a snapshot and a
// trajectory.
//
// Usage: dener_example_cpp [out_dir]   (default "."; writes policy.safetensors, snapshot.png,
//                                       trajectory.png)
// Uses only dener.hpp and render.hpp, the C++ wrappers over the C ABIs.
#include <cstdio>
#include <exception>
#include <filesystem>
#include <span>
#include <vector>

#include <dener/dener.hpp>
#include <dener/render.hpp>

namespace {

constexpr int64_t kTrainEpisodes = 200;
constexpr int64_t kEvalEpisodes = 5;

// One step of the world with every agent acting on its own observation (decentralised: the
// policy sees row a of the observations and nothing else).
void policy_step(dener::Policy& policy, dener::World& world) {
  const dener_world_info info = world.info();
  const auto stride = static_cast<size_t>(info.obs_stride);
  const std::vector<double> obs = world.observe();
  std::vector<double> actions(2 * static_cast<size_t>(info.n_agents));
  for (int32_t a = 0; a < info.n_agents; ++a) {
    const auto row = std::span<const double>(obs).subspan(static_cast<size_t>(a) * stride,
                                                          static_cast<size_t>(world.obs_dim(a)));
    policy.act(a, row, std::span<double>(actions).subspan(2 * static_cast<size_t>(a), 2));
  }
  world.step(actions);
}

int run(const std::filesystem::path& out_dir) {
  dener::check_abi();  // refuse libraries of another ABI than the headers
  dener::render::check_abi();

  const auto world_cfg = dener::WorldConfig{}
                             .set(&dener_world_config::n_pursuers, 4)
                             .set(&dener_world_config::n_obstacles, 2)
                             .set(&dener_world_config::obs_mode, DENER_OBS_LOCAL)
                             .set(&dener_world_config::sensing_range, 1.0)
                             .set(&dener_world_config::seed, 2);
  const auto train_cfg = dener::TrainerConfig{}
                             .set(&dener_trainer_config::hidden, 32)
                             .set(&dener_trainer_config::batch_size, 256)
                             .set(&dener_trainer_config::learning_starts, 1000)
                             .set(&dener_trainer_config::replay_capacity, 50000)
                             .set(&dener_trainer_config::update_every, 25)
                             .set(&dener_trainer_config::noise_decay_episodes, kTrainEpisodes)
                             .set(&dener_trainer_config::share_pursuers, 1)
                             .set(&dener_trainer_config::n_worlds, 4)
                             .set(&dener_trainer_config::n_threads, 1)
                             .set(&dener_trainer_config::seed, 2);

  std::printf("dener %s: training %lld episodes, 4 pursuers (local observation, one shared actor)\n",
              dener::version().data(), static_cast<long long>(kTrainEpisodes));
  dener::Trainer trainer(world_cfg, train_cfg);
  trainer.train(kTrainEpisodes, [](const dener_episode_metrics& m) {
    if ((m.episode + 1) % 50 == 0)
      std::printf("  episode %4lld: pursuer reward %8.2f, mean distance %.3f m\n",
                  static_cast<long long>(m.episode + 1), m.pursuer_reward, m.dist_mean);
    return dener::TrainControl::proceed;  // TrainControl::stop would end training here
  });
  const auto policy_path = out_dir / "policy.safetensors";
  trainer.export_policy(policy_path);

  // Episode k from seed 2000 + k, in the world config the policy was trained in; a callback
  // could report progress or stop the evaluation (EvalControl::stop).
  dener::Policy policy(policy_path);
  const dener::EvalReport report = policy.evaluate(dener::EvalConfig{}
                                                       .set(&dener_eval_config::episodes, kEvalEpisodes)
                                                       .set(&dener_eval_config::seed, 2000));
  const dener_eval_report& s = report.summary;
  std::printf("evaluation, %d episodes (deterministic actors): distance to the evader min=%.4f avg=%.4f max=%.4f m, "
              "capture rate %.0f%% (%.2f +- %.2f contacts per episode)\n",
              static_cast<int>(kEvalEpisodes), s.dist_min_mean, s.dist_mean_mean, s.dist_max_mean, 100.0 * s.capture_rate,
              s.captures_mean, s.captures_std);

  // The last episode again, recorded: its final state as a snapshot, its paths as a trajectory.
  auto opts = dener::render::Options{}
                  .set(&dener_render_options::width, 480)
                  .set(&dener_render_options::height, 360)
                  .set(&dener_render_options::margin, 26)  // about 7% of the shorter side
                  .set(&dener_render_options::view_half_size, 2.5)
                  .title("dener example (C++): after 200 episodes");
  dener::World world(policy.world_config());  // the observation layout the actors expect
  dener::render::Recorder recorder(world, opts);
  world.reset(static_cast<uint64_t>(2000 + kEvalEpisodes - 1));
  recorder.capture(world);
  for (int32_t t = 0; t < world.info().episode_length; ++t) {
    policy_step(policy, world);
    recorder.capture(world);
  }
  dener::render::snapshot_png(world, out_dir / "snapshot.png", opts);
  recorder.trajectory_png(out_dir / "trajectory.png");
  std::printf("wrote %s, %s (480x360) and %s\n", (out_dir / "snapshot.png").string().c_str(),
              (out_dir / "trajectory.png").string().c_str(), policy_path.string().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc > 1 ? argv[1] : ".");
  } catch (const dener::Error& e) {
    std::fprintf(stderr, "dener error %s: %s\n", e.status_name(), e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
  }
  return 1;
}
