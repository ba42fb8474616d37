/*
 * tiny_configs.h - the small world and trainer the C99 tests train: a few seconds per run, with
 * update rounds from the fifth episode on. Include after check.h (failures count in g_failed).
 */
#ifndef DENER_TESTS_CAPI_TINY_CONFIGS_H
#define DENER_TESTS_CAPI_TINY_CONFIGS_H

#include <string.h>

#include "check.h"
#include "dener/dener.h"

/* 2 pursuers, 1 evader, 1 obstacle, 10-step episodes, the simple_tag observation. */
static inline dener_world_config tiny_world(void) {
  dener_world_config c;
  memset(&c, 0, sizeof c);
  CHECK_OK(dener_world_config_default(&c, sizeof c));
  c.n_pursuers = 2;
  c.n_evaders = 1;
  c.n_obstacles = 1;
  c.episode_length = 10;
  c.seed = 5;
  return c;
}

/* Updates start after 4 episodes (40 transitions), one round every 10 steps, one thread. */
static inline dener_trainer_config tiny_trainer(void) {
  dener_trainer_config c;
  memset(&c, 0, sizeof c);
  CHECK_OK(dener_trainer_config_default(&c, sizeof c));
  c.hidden = 16;
  c.batch_size = 32;
  c.learning_starts = 40;
  c.replay_capacity = 1000;
  c.update_every = 10;
  c.n_threads = 1;
  c.seed = 9;
  return c;
}

#endif /* DENER_TESTS_CAPI_TINY_CONFIGS_H */
