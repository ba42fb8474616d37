/*
 * test_eval_c.c - the evaluation entry points (dener_eval_config_default, dener_policy_evaluate)
 * from plain C99.
 *
 * Every error path: NULL policy, cfg and report, wrong struct sizes, episode counts out of
 * range, a per-episode buffer one row short, an invalid world config, world configs whose
 * observation layout differs from the policy's (agents, obs_mode, obstacles), and a callback
 * that stops. After every rejected call the report and the rows hold the bytes they held
 * before and the policy acts as before. The happy paths only as far as the contract goes:
 * NULL rows, a larger buffer (rows past cfg->episodes untouched), the callback's arguments,
 * row k being the episode from seed + k, repeatability, and a compatible other world. That the
 * numbers are the right ones is tests/cpp/test_eval.cpp's job.
 *
 * Usage: dener_eval_c_test <scratch dir>   (the policy file is written there and removed)
 * Compiled with -std=c99 -Wall -Wextra -pedantic -Werror; links only libdener (and libm).
 * The last line of the output is "N passed, M failed"; the exit status is non-zero on failure.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dener/dener.h"

#include "check.h"
#include "tiny_configs.h"

enum { N_AGENTS = 3, MAX_STRIDE = 32, EPISODES = 4, SPARE = 2 };

static char g_policy_path[4096];
static const unsigned char kFill = 0xA5; /* the bytes a rejected call must leave in outputs */


/* Trains a few update rounds and exports the actors; returns the loaded policy. */
static dener_policy* make_policy(const char* dir) {
  dener_world_config w = tiny_world();
  dener_trainer_config t = tiny_trainer();
  dener_trainer* tr = NULL;
  dener_policy* p = NULL;
  snprintf(g_policy_path, sizeof g_policy_path, "%s/eval_c_policy.safetensors", dir);
  if (!CHECK_OK(dener_trainer_create(&w, &t, &tr))) return NULL;
  CHECK_OK(dener_trainer_train(tr, 8, NULL, NULL));
  CHECK_OK(dener_trainer_export_policy(tr, g_policy_path));
  dener_trainer_destroy(tr);
  CHECK_OK(dener_policy_load(g_policy_path, &p));
  return p;
}

static dener_eval_config eval_config(int64_t episodes, uint64_t seed) {
  dener_eval_config c;
  memset(&c, 0, sizeof c);
  CHECK_OK(dener_eval_config_default(&c, sizeof c));
  c.episodes = episodes;
  c.seed = seed;
  return c;
}

/* The outputs of one call, pre-filled with kFill (report->struct_size set). */
typedef struct outputs {
  dener_eval_report report;
  dener_eval_episode rows[EPISODES + SPARE];
} outputs;

static void fill_outputs(outputs* o) {
  memset(o, kFill, sizeof *o);
  o->report.struct_size = sizeof o->report;
}

static int untouched(const outputs* o) {
  outputs ref;
  fill_outputs(&ref);
  return memcmp(o, &ref, sizeof ref) == 0;
}

/* Deterministic actions of every agent for the first observation of the tiny world. */
typedef struct actions {
  double u[2 * N_AGENTS];
} actions;

static actions act_all(dener_policy* p) {
  dener_world_config c = tiny_world();
  dener_world* w = NULL;
  dener_world_info info;
  double obs[N_AGENTS * MAX_STRIDE];
  actions a;
  int32_t i;
  memset(&a, 0, sizeof a);
  memset(&info, 0, sizeof info);
  info.struct_size = sizeof info;
  if (!CHECK_OK(dener_world_create(&c, &w))) return a;
  CHECK_OK(dener_world_info_get(w, &info));
  if (CHECK(info.n_agents == N_AGENTS && info.obs_stride <= MAX_STRIDE)) {
    const size_t stride = (size_t)info.obs_stride;
    CHECK_OK(dener_world_observe(w, obs, N_AGENTS * stride));
    for (i = 0; i < N_AGENTS; ++i) CHECK_OK(dener_policy_act(p, i, obs + (size_t)i * stride, stride, a.u + 2 * i, 2));
  }
  dener_world_destroy(w);
  return a;
}

/* The call must fail with `code`, name `field`, write nothing into o and leave the policy as it
 * was. */
#define EXPECT_REJECTED(p, o, call, code, field)                                                           \
  do {                                                                                                     \
    const actions before_ = act_all(p);                                                                    \
    actions after_;                                                                                        \
    fill_outputs(o);                                                                                       \
    CHECK_ERROR(call, code, field);                                                                        \
    check_impl(untouched(o), "outputs untouched after " #call, __FILE__, __LINE__);                        \
    after_ = act_all(p);                                                                                   \
    check_impl(memcmp(&before_, &after_, sizeof before_) == 0, "policy unchanged after " #call, __FILE__, \
               __LINE__);                                                                                  \
  } while (0)

/* =============================================================================================
 * dener_eval_config_default
 * =========================================================================================== */

static void test_config_default(void) {
  dener_eval_config c;
  memset(&c, kFill, sizeof c);
  CHECK_ERROR(dener_eval_config_default(NULL, sizeof c), DENER_ERR_NULL_POINTER, "cfg");
  CHECK_ERROR(dener_eval_config_default(&c, sizeof c - 1), DENER_ERR_STRUCT_SIZE, "struct_size");
  CHECK_ERROR(dener_eval_config_default(&c, sizeof c + 8), DENER_ERR_STRUCT_SIZE, "struct_size");
  CHECK_ERROR(dener_eval_config_default(&c, 0), DENER_ERR_STRUCT_SIZE, "struct_size");
  {
    unsigned char ref[sizeof c];
    memset(ref, kFill, sizeof ref);
    CHECK(memcmp(&c, ref, sizeof c) == 0); /* not written by the rejected calls */
  }
  CHECK_OK(dener_eval_config_default(&c, sizeof c));
  CHECK(c.struct_size == sizeof c && c.episodes == 100 && c.seed == 12345);
  CHECK(strcmp(dener_last_error(), "") == 0);
}

/* =============================================================================================
 * dener_policy_evaluate: arguments
 * =========================================================================================== */

static void test_bad_arguments(dener_policy* p) {
  outputs o;
  dener_eval_config cfg = eval_config(EPISODES, 1);
  dener_eval_config bad;

  EXPECT_REJECTED(p, &o, dener_policy_evaluate(NULL, NULL, &cfg, &o.report, o.rows, EPISODES, NULL, NULL),
                  DENER_ERR_NULL_POINTER, "policy");
  EXPECT_REJECTED(p, &o, dener_policy_evaluate(p, NULL, NULL, &o.report, o.rows, EPISODES, NULL, NULL),
                  DENER_ERR_NULL_POINTER, "cfg");
  EXPECT_REJECTED(p, &o, dener_policy_evaluate(p, NULL, &cfg, NULL, o.rows, EPISODES, NULL, NULL),
                  DENER_ERR_NULL_POINTER, "report");

  bad = cfg;
  bad.struct_size = 0;
  EXPECT_REJECTED(p, &o, dener_policy_evaluate(p, NULL, &bad, &o.report, o.rows, EPISODES, NULL, NULL),
                  DENER_ERR_STRUCT_SIZE, "struct_size");
  bad.struct_size = sizeof bad + 8;
  EXPECT_REJECTED(p, &o, dener_policy_evaluate(p, NULL, &bad, &o.report, o.rows, EPISODES, NULL, NULL),
                  DENER_ERR_STRUCT_SIZE, "struct_size");

  bad = cfg;
  bad.episodes = 0;
  EXPECT_REJECTED(p, &o, dener_policy_evaluate(p, NULL, &bad, &o.report, o.rows, EPISODES, NULL, NULL),
                  DENER_ERR_INVALID_ARGUMENT, "episodes");
  bad.episodes = -3;
  EXPECT_REJECTED(p, &o, dener_policy_evaluate(p, NULL, &bad, &o.report, NULL, 0, NULL, NULL),
                  DENER_ERR_INVALID_ARGUMENT, "episodes");
  bad.episodes = INT64_C(100000001);
  EXPECT_REJECTED(p, &o, dener_policy_evaluate(p, NULL, &bad, &o.report, NULL, 0, NULL, NULL),
                  DENER_ERR_INVALID_ARGUMENT, "episodes");

  fill_outputs(&o);
  o.report.struct_size = sizeof o.report - 8;
  CHECK_ERROR(dener_policy_evaluate(p, NULL, &cfg, &o.report, o.rows, EPISODES, NULL, NULL), DENER_ERR_STRUCT_SIZE,
              "struct_size");
  o.report.struct_size = sizeof o.report; /* the only byte the caller changed */
  CHECK(untouched(&o));
  fill_outputs(&o);
  o.report.struct_size = sizeof o.report + 8;
  CHECK_ERROR(dener_policy_evaluate(p, NULL, &cfg, &o.report, o.rows, EPISODES, NULL, NULL), DENER_ERR_STRUCT_SIZE,
              "struct_size");

  /* The per-episode buffer: one row short, or none, is too small (NULL skips the rows). */
  EXPECT_REJECTED(p, &o, dener_policy_evaluate(p, NULL, &cfg, &o.report, o.rows, EPISODES - 1, NULL, NULL),
                  DENER_ERR_BUFFER_TOO_SMALL, "episodes");
  EXPECT_REJECTED(p, &o, dener_policy_evaluate(p, NULL, &cfg, &o.report, o.rows, 0, NULL, NULL),
                  DENER_ERR_BUFFER_TOO_SMALL, "episodes");
}

/* =============================================================================================
 * dener_policy_evaluate: world configs
 * =========================================================================================== */

static void test_bad_worlds(dener_policy* p) {
  outputs o;
  const dener_eval_config cfg = eval_config(EPISODES, 1);
  dener_world_config w = tiny_world();

  w.struct_size = 4;
  EXPECT_REJECTED(p, &o, dener_policy_evaluate(p, &w, &cfg, &o.report, o.rows, EPISODES, NULL, NULL),
                  DENER_ERR_STRUCT_SIZE, "struct_size");
  w = tiny_world();
  w.n_pursuers = 0; /* invalid in itself */
  EXPECT_REJECTED(p, &o, dener_policy_evaluate(p, &w, &cfg, &o.report, o.rows, EPISODES, NULL, NULL),
                  DENER_ERR_INVALID_ARGUMENT, "n_pursuers");
  w = tiny_world();
  w.dt = NAN;
  EXPECT_REJECTED(p, &o, dener_policy_evaluate(p, &w, &cfg, &o.report, o.rows, EPISODES, NULL, NULL),
                  DENER_ERR_INVALID_ARGUMENT, "dt");

  /* Valid worlds whose observation layout is not the policy's. */
  w = tiny_world();
  w.n_pursuers = 3;
  EXPECT_REJECTED(p, &o, dener_policy_evaluate(p, &w, &cfg, &o.report, o.rows, EPISODES, NULL, NULL),
                  DENER_ERR_INVALID_ARGUMENT, "world_cfg");
  w = tiny_world();
  w.n_evaders = 2;
  EXPECT_REJECTED(p, &o, dener_policy_evaluate(p, &w, &cfg, &o.report, o.rows, EPISODES, NULL, NULL),
                  DENER_ERR_INVALID_ARGUMENT, "world_cfg");
  w = tiny_world();
  w.obs_mode = DENER_OBS_LOCAL;
  EXPECT_REJECTED(p, &o, dener_policy_evaluate(p, &w, &cfg, &o.report, o.rows, EPISODES, NULL, NULL),
                  DENER_ERR_INVALID_ARGUMENT, "obs_mode");
  w = tiny_world();
  w.n_obstacles = 2; /* the simple_tag observation has 2 values per obstacle */
  EXPECT_REJECTED(p, &o, dener_policy_evaluate(p, &w, &cfg, &o.report, o.rows, EPISODES, NULL, NULL),
                  DENER_ERR_INVALID_ARGUMENT, "n_obstacles");
}

/* =============================================================================================
 * dener_policy_evaluate: the callback
 * =========================================================================================== */

typedef struct calls {
  int32_t n;
  int64_t episode[16], episodes[16];
  int64_t stop_before; /* -1: never */
} calls;

static int32_t record_call(int64_t episode, int64_t episodes, void* user) {
  calls* c = (calls*)user;
  if (c->n < 16) {
    c->episode[c->n] = episode;
    c->episodes[c->n] = episodes;
  }
  ++c->n;
  return episode == c->stop_before ? 1 : 0;
}

static void test_callback(dener_policy* p) {
  outputs o;
  const dener_eval_config cfg = eval_config(EPISODES, 1);
  calls c;
  int32_t k;

  memset(&c, 0, sizeof c);
  c.stop_before = 2;
  EXPECT_REJECTED(p, &o, dener_policy_evaluate(p, NULL, &cfg, &o.report, o.rows, EPISODES, record_call, &c),
                  DENER_ERR_STATE, "callback");
  CHECK(c.n == 3 && c.episode[0] == 0 && c.episode[2] == 2 && c.episodes[2] == EPISODES);

  memset(&c, 0, sizeof c);
  c.stop_before = 0; /* before any episode */
  EXPECT_REJECTED(p, &o, dener_policy_evaluate(p, NULL, &cfg, &o.report, NULL, 0, record_call, &c),
                  DENER_ERR_STATE, "callback");
  CHECK(c.n == 1);

  /* Once before every episode, with (k, episodes); the user pointer is passed unchanged. */
  memset(&c, 0, sizeof c);
  c.stop_before = -1;
  fill_outputs(&o);
  CHECK_OK(dener_policy_evaluate(p, NULL, &cfg, &o.report, o.rows, EPISODES, record_call, &c));
  CHECK(c.n == EPISODES);
  for (k = 0; k < EPISODES && k < c.n; ++k) CHECK(c.episode[k] == k && c.episodes[k] == EPISODES);
}

/* =============================================================================================
 * dener_policy_evaluate: what a successful call writes
 * =========================================================================================== */

static int same_row(const dener_eval_episode* a, const dener_eval_episode* b) {
  return memcmp(a, b, sizeof *a) == 0;
}

/* Every field but the wall time, which differs from call to call (field by field: the struct
 * has padding, whose bytes mean nothing). */
static int same_report(const dener_eval_report* a, const dener_eval_report* b) {
  return a->struct_size == b->struct_size && a->episodes == b->episodes && a->seed == b->seed &&
         a->steps_per_episode == b->steps_per_episode && a->dist_min_mean == b->dist_min_mean &&
         a->dist_min_std == b->dist_min_std && a->dist_mean_mean == b->dist_mean_mean &&
         a->dist_mean_std == b->dist_mean_std && a->dist_max_mean == b->dist_max_mean &&
         a->dist_max_std == b->dist_max_std && a->capture_rate == b->capture_rate &&
         a->captures_mean == b->captures_mean && a->captures_std == b->captures_std &&
         a->mean_degree_mean == b->mean_degree_mean && a->mean_degree_std == b->mean_degree_std &&
         a->reach_share_mean == b->reach_share_mean && a->reach_share_std == b->reach_share_std;
}

static void test_success(dener_policy* p) {
  outputs o, again, single;
  const dener_eval_config cfg = eval_config(EPISODES, 77);
  dener_eval_config one = eval_config(1, 77 + 2);
  dener_world_config w;
  int32_t k;

  fill_outputs(&o);
  CHECK_OK(dener_policy_evaluate(p, NULL, &cfg, &o.report, o.rows, EPISODES + SPARE, NULL, NULL));
  CHECK(strcmp(dener_last_error(), "") == 0);
  CHECK(o.report.struct_size == sizeof o.report && o.report.episodes == EPISODES && o.report.seed == 77);
  CHECK(o.report.steps_per_episode == 10);
  CHECK(o.report.dist_min_mean > 0.0 && o.report.dist_min_mean <= o.report.dist_mean_mean &&
        o.report.dist_mean_mean <= o.report.dist_max_mean);
  CHECK(o.report.capture_rate >= 0.0 && o.report.capture_rate <= 1.0 && o.report.seconds >= 0.0);
  CHECK(o.report.reach_share_mean >= 0.0 && o.report.reach_share_mean <= 1.0);
  for (k = 0; k < EPISODES; ++k) CHECK(o.rows[k].dist_min > 0.0 && o.rows[k].dist_min <= o.rows[k].dist_max);
  {
    outputs ref;
    fill_outputs(&ref);
    CHECK(memcmp(&o.rows[EPISODES], &ref.rows[EPISODES], SPARE * sizeof o.rows[0]) == 0); /* past the count */
  }

  /* The same call again: the same numbers. Without rows: the same summary. */
  fill_outputs(&again);
  CHECK_OK(dener_policy_evaluate(p, NULL, &cfg, &again.report, again.rows, EPISODES, NULL, NULL));
  CHECK(same_report(&o.report, &again.report));
  for (k = 0; k < EPISODES; ++k) CHECK(same_row(&o.rows[k], &again.rows[k]));
  fill_outputs(&again);
  CHECK_OK(dener_policy_evaluate(p, NULL, &cfg, &again.report, NULL, 0, NULL, NULL));
  CHECK(same_report(&o.report, &again.report));
  CHECK(!same_row(&o.rows[0], &o.rows[1])); /* different seeds, different episodes */

  /* Row k is the episode from seed + k. */
  fill_outputs(&single);
  CHECK_OK(dener_policy_evaluate(p, NULL, &one, &single.report, single.rows, 1, NULL, NULL));
  CHECK(same_row(&single.rows[0], &o.rows[2]));
  CHECK(single.report.dist_mean_std == 0.0 && single.report.dist_mean_mean == o.rows[2].dist_mean);

  /* The policy's own world config, passed explicitly: the same as NULL. */
  memset(&w, 0, sizeof w);
  w.struct_size = sizeof w;
  CHECK_OK(dener_policy_world_config_get(p, &w));
  fill_outputs(&again);
  CHECK_OK(dener_policy_evaluate(p, &w, &cfg, &again.report, again.rows, EPISODES, NULL, NULL));
  CHECK(same_report(&o.report, &again.report));

  /* Another arena, protocol and episode length, with the policy's observation layout: accepted. */
  w.arena_half_size = 2.0;
  w.protocol = DENER_PROTOCOL_CR;
  w.episode_length = 4;
  fill_outputs(&again);
  CHECK_OK(dener_policy_evaluate(p, &w, &cfg, &again.report, again.rows, EPISODES, NULL, NULL));
  CHECK(again.report.steps_per_episode == 4 && again.report.dist_mean_mean > 0.0);
  CHECK(!same_report(&o.report, &again.report));
}

int main(int argc, char** argv) {
  dener_policy* p;
  if (argc < 2) {
    fprintf(stderr, "usage: %s <scratch dir>\n", argv[0]);
    return 2;
  }
  test_config_default();
  p = make_policy(argv[1]);
  if (p) {
    test_bad_arguments(p);
    test_bad_worlds(p);
    test_callback(p);
    test_success(p);
  }
  dener_policy_destroy(p);
  remove(g_policy_path);
  printf("%d passed, %d failed\n", g_passed, g_failed);
  return g_failed == 0 && p != NULL ? EXIT_SUCCESS : EXIT_FAILURE;
}
