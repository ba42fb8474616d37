/*
 * examples/c/main.c - train, evaluate and draw a tiny swarm with dener from C99.
 *
 * 3 pursuers chase 1 evader (30% faster, learning too) among 2 obstacles in a 2 m x 2 m arena
 * under kNN-DeNeR (k = 2). MADDPG trains on 4 worlds for 200 episodes (seconds; far too few to
 * learn a good chase: the point is the workflow). Then the exported policy is loaded and
 * evaluated by the library (dener_policy_evaluate) for 5 episodes with deterministic actors,
 * each agent on its own observation: the mean over episodes of the per-step min / average / max
 * pursuer-evader distance (the paper's Table II quantities) and each episode's row are printed.
 * The last evaluation episode is played once more, step by step, and its final state is drawn
 * to a PNG.
 *
 * Usage: dener_example_c [out_dir]     (default "."; writes policy.safetensors, snapshot.png)
 *
 * Build against an installed dener:
 *   cmake -S . -B build -DCMAKE_PREFIX_PATH=<prefix> && cmake --build build
 *   cc -std=c99 main.c $(pkg-config --cflags --libs dener) -ldener_render -o dener_example_c
 */
#include <stdio.h>
#include <stdlib.h>

#include "dener/dener.h"
#include "dener/render.h"

/* Every dener call returns a status; on failure print its name and message, and stop.
 * libdener_render keeps its own message (dener_render_last_error). */
#define TRY(call) try_impl((call), #call, dener_last_error)
#define TRY_RENDER(call) try_impl((call), #call, dener_render_last_error)

static void try_impl(dener_status st, const char* what, const char* (*message)(void)) {
  if (st == DENER_OK) return;
  fprintf(stderr, "%s failed: %s: %s\n", what, dener_status_name(st), message());
  exit(EXIT_FAILURE);
}

enum { TRAIN_EPISODES = 200, EVAL_EPISODES = 5, IMAGE_WIDTH = 480, IMAGE_HEIGHT = 360 };

/* The train callback: a progress line every 50 episodes. Returning non-zero would stop. */
static int32_t on_episode(const dener_episode_metrics* m, void* user) {
  (void)user;
  if ((m->episode + 1) % 50 == 0)
    printf("  episode %4lld: pursuer reward %8.2f, mean distance %.3f m, %lld update rounds\n",
           (long long)m->episode + 1, m->pursuer_reward, m->dist_mean, (long long)m->update_rounds);
  return 0;
}

/* Centre the view on the agents' bounding box, at least the arena, with a 15% border. */
static void fit_view(const dener_world* world, const dener_world_info* info, double arena, dener_render_options* opts) {
  double pos[2 * 64], lo[2], hi[2], half = 1.1 * arena;
  int a, d;
  if (info->n_agents > 64) return;
  TRY(dener_world_state_get(world, pos, 2 * (size_t)info->n_agents, NULL, 0, NULL, 0));
  for (d = 0; d < 2; ++d) lo[d] = hi[d] = pos[d];
  for (a = 1; a < info->n_agents; ++a)
    for (d = 0; d < 2; ++d) {
      if (pos[2 * a + d] < lo[d]) lo[d] = pos[2 * a + d];
      if (pos[2 * a + d] > hi[d]) hi[d] = pos[2 * a + d];
    }
  for (d = 0; d < 2; ++d) {
    lo[d] = lo[d] < -arena ? lo[d] : -arena;
    hi[d] = hi[d] > arena ? hi[d] : arena;
    opts->view_center[d] = 0.5 * (lo[d] + hi[d]);
    if (1.15 * 0.5 * (hi[d] - lo[d]) > half) half = 1.15 * 0.5 * (hi[d] - lo[d]);
  }
  opts->view_half_size = half;
}

/* One episode from `seed` in a new world of *cfg, step by step, as dener_policy_evaluate plays
 * it (every agent on its own observation row); returns the world at its last step. */
static dener_world* replay_episode(dener_policy* policy, const dener_world_config* cfg, uint64_t seed,
                                   dener_world_info* info) {
  dener_world* world = NULL;
  double *obs, *actions;
  int t, a;
  TRY(dener_world_create(cfg, &world));
  info->struct_size = sizeof *info;
  TRY(dener_world_info_get(world, info));
  obs = malloc(sizeof(double) * (size_t)info->n_agents * (size_t)info->obs_stride);
  actions = malloc(sizeof(double) * 2 * (size_t)info->n_agents);
  if (!obs || !actions) {
    fprintf(stderr, "out of memory\n");
    exit(EXIT_FAILURE);
  }
  TRY(dener_world_reset_seeded(world, seed));
  for (t = 0; t < info->episode_length; ++t) {
    TRY(dener_world_observe(world, obs, (size_t)info->n_agents * (size_t)info->obs_stride));
    for (a = 0; a < info->n_agents; ++a) { /* row a, its first obs_dim(a) values: own view only */
      int32_t dim;
      TRY(dener_world_obs_dim_get(world, a, &dim));
      TRY(dener_policy_act(policy, a, obs + (size_t)a * (size_t)info->obs_stride, (size_t)dim, actions + 2 * a, 2));
    }
    TRY(dener_world_step(world, actions, 2 * (size_t)info->n_agents));
  }
  free(actions);
  free(obs);
  return world;
}

int main(int argc, char** argv) {
  const char* out_dir = argc > 1 ? argv[1] : ".";
  char policy_path[4096], png_path[4096];
  dener_world_config world_cfg;
  dener_trainer_config train_cfg;
  dener_trainer* trainer = NULL;
  dener_policy* policy = NULL;
  dener_world* world = NULL;
  dener_world_info info;
  dener_render_options opts;
  dener_eval_config eval_cfg;
  dener_eval_report report;
  dener_eval_episode rows[EVAL_EPISODES];
  int captured = 0, k;

  if (dener_abi_version() != DENER_ABI_VERSION || dener_render_abi_version() != DENER_RENDER_ABI_VERSION) {
    fprintf(stderr, "libdener / libdener_render have ABI %d / %d, this program was built for %d / %d\n",
            (int)dener_abi_version(), (int)dener_render_abi_version(), DENER_ABI_VERSION, DENER_RENDER_ABI_VERSION);
    return EXIT_FAILURE;
  }
  snprintf(policy_path, sizeof policy_path, "%s/policy.safetensors", out_dir);
  snprintf(png_path, sizeof png_path, "%s/snapshot.png", out_dir);

  /* The world: dener_world_config_default, then change what differs from the defaults. */
  TRY(dener_world_config_default(&world_cfg, sizeof world_cfg));
  world_cfg.n_pursuers = 3;
  world_cfg.n_evaders = 1;
  world_cfg.n_obstacles = 2;
  world_cfg.protocol = DENER_PROTOCOL_KNN;
  world_cfg.knn_k = 2;
  world_cfg.seed = 1;

  /* A small learner: updates start after 40 episodes' worth of transitions. */
  TRY(dener_trainer_config_default(&train_cfg, sizeof train_cfg));
  train_cfg.hidden = 32;
  train_cfg.batch_size = 256;
  train_cfg.learning_starts = 1000;
  train_cfg.replay_capacity = 50000;
  train_cfg.update_every = 25;
  train_cfg.noise_decay_episodes = TRAIN_EPISODES;
  train_cfg.n_worlds = 4;
  train_cfg.n_threads = 1;
  train_cfg.seed = 1;

  printf("dener %s: training %d episodes of %d pursuers, %d evader, %d obstacles\n", dener_version(),
         TRAIN_EPISODES, world_cfg.n_pursuers, world_cfg.n_evaders, world_cfg.n_obstacles);
  TRY(dener_trainer_create(&world_cfg, &train_cfg, &trainer));
  TRY(dener_trainer_train(trainer, TRAIN_EPISODES, on_episode, NULL));
  TRY(dener_trainer_export_policy(trainer, policy_path));
  dener_trainer_destroy(trainer);

  /* Evaluate the exported policy in the world config it was trained in (NULL): episode k from
   * seed 1000 + k. The rows are optional (NULL, 0 skips them). */
  TRY(dener_policy_load(policy_path, &policy));
  TRY(dener_eval_config_default(&eval_cfg, sizeof eval_cfg));
  eval_cfg.episodes = EVAL_EPISODES;
  eval_cfg.seed = 1000;
  report.struct_size = sizeof report;
  TRY(dener_policy_evaluate(policy, NULL, &eval_cfg, &report, rows, EVAL_EPISODES, NULL, NULL));
  for (k = 0; k < EVAL_EPISODES; ++k) {
    printf("  episode %d (seed %d): distance min %.3f avg %.3f max %.3f m, %.0f contacts\n", k, 1000 + k,
           rows[k].dist_min, rows[k].dist_mean, rows[k].dist_max, rows[k].captures);
    captured += rows[k].captures > 0.0;
  }
  printf("evaluation, %d episodes (deterministic actors): distance to the evader min=%.4f avg=%.4f max=%.4f m, "
         "captured in %d\n",
         EVAL_EPISODES, report.dist_min_mean, report.dist_mean_mean, report.dist_max_mean, captured);

  /* For the picture, the last evaluation episode once more. */
  world_cfg.struct_size = sizeof world_cfg;
  TRY(dener_policy_world_config_get(policy, &world_cfg));
  world = replay_episode(policy, &world_cfg, eval_cfg.seed + EVAL_EPISODES - 1, &info);

  /* The final state of the last evaluation episode, with its kNN network, in a view that holds
   * every agent (barely trained agents drift out of the arena: no walls, only a reward). */
  TRY_RENDER(dener_render_options_default(&opts, sizeof opts));
  opts.width = IMAGE_WIDTH;
  opts.height = IMAGE_HEIGHT;
  opts.margin = 26; /* about 7% of the shorter side (render.h) */
  fit_view(world, &info, world_cfg.arena_half_size, &opts);
  opts.title = "dener example (C): after 200 episodes";
  TRY_RENDER(dener_render_snapshot_png(world, &opts, png_path));
  printf("wrote %s (%dx%d) and %s\n", png_path, IMAGE_WIDTH, IMAGE_HEIGHT, policy_path);

  dener_world_destroy(world);
  dener_policy_destroy(policy);
  return EXIT_SUCCESS;
}
