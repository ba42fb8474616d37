/*
 * examples/c/main.c - one episode of dener from C.
 *
 * 10 pursuers chase 1 evader among 3 obstacles for 25 steps (one MPE episode). Each pursuer
 * steers straight at the evader; the evader steers straight away from the nearest pursuer.
 * Prints the mean pursuer-evader distance at the start and the end, the mean of every reward
 * term, and the network statistics of the final state.
 *
 * Build against an installed dener:
 *   cmake -S . -B build -DCMAKE_PREFIX_PATH=<prefix> && cmake --build build
 *   cc -std=c99 main.c $(pkg-config --cflags --libs dener) -lm -o dener_example_c
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "dener/dener.h"

/* Every dener call returns a status; on failure print its name and message, and stop. */
#define TRY(call)                                                                             \
  do {                                                                                        \
    dener_status st_ = (call);                                                                \
    if (st_ != DENER_OK) {                                                                    \
      fprintf(stderr, "%s failed: %s: %s\n", #call, dener_status_name(st_), dener_last_error()); \
      exit(EXIT_FAILURE);                                                                     \
    }                                                                                         \
  } while (0)

static double clip(double x) { return x < -1.0 ? -1.0 : (x > 1.0 ? 1.0 : x); }

/* u = the unit vector along (dx, dy), each component clipped to [-1, 1]. */
static void steer(double dx, double dy, double* u) {
  const double norm = sqrt(dx * dx + dy * dy);
  u[0] = norm > 0.0 ? clip(dx / norm) : 0.0;
  u[1] = norm > 0.0 ? clip(dy / norm) : 0.0;
}

/* The mean distance of the pursuers to the evader (the last agent). */
static double mean_distance(const double* pos, int n_pursuers) {
  const double* e = pos + 2 * n_pursuers;
  double sum = 0.0;
  int i;
  for (i = 0; i < n_pursuers; ++i) sum += hypot(e[0] - pos[2 * i], e[1] - pos[2 * i + 1]);
  return sum / n_pursuers;
}

int main(void) {
  static const char* term_names[DENER_TERM_COUNT] = {"bound", "collision", "capture", "distance", "network"};
  dener_world_config cfg;
  dener_world_info info;
  dener_network_stats stats;
  dener_world* world = NULL;
  double *pos, *actions, *terms;
  double pursuer_terms[DENER_TERM_COUNT] = {0}, evader_terms[DENER_TERM_COUNT] = {0};
  double start_distance;
  int n, np, step, i, k;

  printf("dener %s (ABI %d)\n", dener_version(), (int)dener_abi_version());
  if (dener_abi_version() != DENER_ABI_VERSION) {
    fprintf(stderr, "libdener has ABI %d, this program was built for %d\n", (int)dener_abi_version(),
            DENER_ABI_VERSION);
    return EXIT_FAILURE;
  }

  TRY(dener_world_config_default(&cfg, sizeof cfg));
  cfg.n_pursuers = 10;
  cfg.n_evaders = 1;
  cfg.n_obstacles = 3;
  cfg.seed = 1;
  TRY(dener_world_create(&cfg, &world));

  info.struct_size = sizeof info;
  TRY(dener_world_info_get(world, &info));
  n = info.n_agents;
  np = info.n_pursuers;
  pos = malloc(sizeof(double) * 2 * (size_t)n);
  actions = malloc(sizeof(double) * 2 * (size_t)n);
  terms = malloc(sizeof(double) * DENER_TERM_COUNT * (size_t)n);
  if (!pos || !actions || !terms) {
    fprintf(stderr, "out of memory\n");
    return EXIT_FAILURE;
  }

  TRY(dener_world_get_state(world, pos, 2 * (size_t)n, NULL, 0, NULL, 0));
  start_distance = mean_distance(pos, np);

  for (step = 0; step < info.episode_length; ++step) {
    const double* e = pos + 2 * np;
    int nearest = 0;
    double nearest_d2 = HUGE_VAL;
    for (i = 0; i < np; ++i) { /* pursuers: toward the evader */
      const double dx = e[0] - pos[2 * i], dy = e[1] - pos[2 * i + 1];
      steer(dx, dy, actions + 2 * i);
      if (dx * dx + dy * dy < nearest_d2) {
        nearest_d2 = dx * dx + dy * dy;
        nearest = i;
      }
    }
    /* the evader: away from the nearest pursuer */
    steer(e[0] - pos[2 * nearest], e[1] - pos[2 * nearest + 1], actions + 2 * np);

    TRY(dener_world_step(world, actions, 2 * (size_t)n));
    TRY(dener_world_reward_terms(world, terms, DENER_TERM_COUNT * (size_t)n));
    for (i = 0; i < n; ++i)
      for (k = 0; k < DENER_TERM_COUNT; ++k) {
        if (i < np)
          pursuer_terms[k] += terms[i * DENER_TERM_COUNT + k] / (np * info.episode_length);
        else
          evader_terms[k] += terms[i * DENER_TERM_COUNT + k] / ((n - np) * info.episode_length);
      }
    TRY(dener_world_get_state(world, pos, 2 * (size_t)n, NULL, 0, NULL, 0));
  }

  printf("%d pursuers, %d evader, %d obstacles, %d steps\n", np, n - np, info.n_obstacles, info.episode_length);
  printf("mean pursuer-evader distance: start %.3f m, end %.3f m\n", start_distance, mean_distance(pos, np));
  printf("mean reward per step:   %10s %10s\n", "pursuer", "evader");
  for (k = 0; k < DENER_TERM_COUNT; ++k)
    printf("  %-20s %10.4f %10.4f\n", term_names[k], pursuer_terms[k], evader_terms[k]);

  stats.struct_size = sizeof stats;
  TRY(dener_world_network_stats(world, &stats));
  printf("network (kNN, k = %d): %lld edges, mean degree %.2f, reach share %.2f, mean R^NP %.3f\n", cfg.knn_k,
         (long long)stats.n_edges, stats.mean_degree, stats.reach_share, stats.mean_r_np);

  free(terms);
  free(actions);
  free(pos);
  dener_world_destroy(world);
  return EXIT_SUCCESS;
}
