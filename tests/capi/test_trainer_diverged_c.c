/*
 * test_trainer_diverged_c.c - a trainer whose training diverged, from plain C99 (issue 12,
 * found by tests/fuzz/fuzz_checkpoint_load).
 *
 * The checkpoint tests/fuzz/regressions/fuzz_checkpoint_load/diverging_huge_parameters.safetensors
 * has finite parameters and Adam moments up to 1e37: it loads, and its first update rounds
 * overflow into NaN actor weights. dener_trainer_train stops with DENER_ERR_STATE ("training
 * diverged"). After that no call may hand out a NaN as DENER_OK or write a
 * file the library refuses to load: dener_trainer_act is DENER_ERR_STATE (actions unwritten),
 * dener_trainer_save and dener_trainer_export_policy are DENER_ERR_STATE and write nothing.
 *
 * Usage: dener_trainer_diverged_c_test <checkpoint> <scratch dir>
 * Compiled with -std=c99 -Wall -Wextra -pedantic -Werror; links only libdener (and libm).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dener/dener.h"

#include "check.h"

static int file_exists(const char* path) {
  FILE* f = fopen(path, "rb");
  if (!f) return 0;
  fclose(f);
  return 1;
}

int main(int argc, char** argv) {
  dener_trainer* t = NULL;
  dener_world_config wc;
  dener_trainer_config tc;
  dener_world* world = NULL;
  dener_world_info info;
  double* obs;
  double u[64];
  size_t n_obs, i;
  int explore;
  char saved[4096], policy[4096];
  if (argc != 3) {
    fprintf(stderr, "usage: %s CHECKPOINT SCRATCH_DIR\n", argv[0]);
    return 2;
  }
  snprintf(saved, sizeof saved, "%s/test_trainer_diverged_c.safetensors", argv[2]);
  snprintf(policy, sizeof policy, "%s/test_trainer_diverged_c_policy.safetensors", argv[2]);
  remove(saved);
  remove(policy);

  if (!CHECK_OK(dener_trainer_load(argv[1], &t))) return 1;
  /* Training stops once the diverged actors act, as the trainer's state (not a bad action). */
  CHECK_ERROR(dener_trainer_train(t, 2, NULL, NULL), DENER_ERR_STATE, "training diverged");

  wc.struct_size = sizeof wc;
  tc.struct_size = sizeof tc;
  CHECK_OK(dener_trainer_config_get(t, &wc, &tc));
  CHECK_OK(dener_world_create(&wc, &world));
  info.struct_size = sizeof info;
  CHECK_OK(dener_world_info_get(world, &info));
  CHECK(2 * info.n_agents <= 64);
  n_obs = (size_t)info.n_agents * (size_t)info.obs_stride;
  obs = (double*)calloc(n_obs, sizeof *obs);
  if (!obs) return 1;
  CHECK_OK(dener_world_observe(world, obs, n_obs));
  for (explore = 0; explore <= 1; ++explore) {
    for (i = 0; i < 64; ++i) u[i] = 7.0;
    CHECK_ERROR(dener_trainer_act(t, obs, n_obs, u, 2 * (size_t)info.n_agents, explore), DENER_ERR_STATE, "agent");
    for (i = 0; i < 2 * (size_t)info.n_agents; ++i) CHECK(u[i] == 7.0);
  }
  CHECK_ERROR(dener_trainer_save(t, saved, 1), DENER_ERR_STATE, "training diverged");
  CHECK(!file_exists(saved));
  CHECK_ERROR(dener_trainer_save(t, saved, 0), DENER_ERR_STATE, "training diverged");
  CHECK(!file_exists(saved));
  CHECK_ERROR(dener_trainer_export_policy(t, policy), DENER_ERR_STATE, "actor.0.w0");
  CHECK(!file_exists(policy));

  free(obs);
  dener_world_destroy(world);
  dener_trainer_destroy(t);
  printf("%d passed, %d failed\n", g_passed, g_failed);
  return g_failed == 0 ? 0 : 1;
}
