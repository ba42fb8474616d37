/*
 * test_trainer_c.c - the learner's C ABI (dener_trainer_*, dener_policy_*) from plain C99.
 *
 * The error paths of every trainer and policy entry point: NULL handles, pointers and paths,
 * buffers one element short, wrong struct_size, every trainer config field out of range (the
 * message must name the field), non-finite observations, missing / unreadable files
 * (DENER_ERR_IO) and truncated, corrupt or wrong-kind files (DENER_ERR_FORMAT). After every
 * rejected call the handle must be unchanged: the same counters, the same configs and
 * bit-identical deterministic actions; output structs and buffers are not written; *out
 * handles are NULL. The happy paths are exercised only as far as the error checks need them
 * (the learner itself is tested in tests/unit).
 *
 * Usage: dener_trainer_c_test <scratch dir>   (files are created there and removed again)
 * Compiled with -std=c99 -Wall -Wextra -pedantic -Werror; links only libdener (and libm).
 * The last line of the output is "N passed, M failed"; the exit status is non-zero on failure.
 */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "dener/dener.h"

/* =============================================================================================
 * Harness: tests/capi/check.h
 * =========================================================================================== */

#include "check.h"
#include "tiny_configs.h"

static int all_bytes(const void* p, size_t n, unsigned char value) {
  const unsigned char* b = (const unsigned char*)p;
  size_t i;
  for (i = 0; i < n; ++i)
    if (b[i] != value) return 0;
  return 1;
}

static const double kSentinel = -12345.678;
static char g_handle_sentinel; /* its address stands for "a handle the call must overwrite" */

/* =============================================================================================
 * Fixtures: a tiny world and learner, files in the scratch directory
 * =========================================================================================== */

enum { N_AGENTS = 3, MAX_STRIDE = 32 };

static const char* g_dir = ".";
static char g_checkpoint[4096], g_policy[4096];

static void scratch_path(char* out, size_t n, const char* name) { snprintf(out, n, "%s/%s", g_dir, name); }



/* A fixed observation of every agent: the first observation of the tiny world. */
static double g_obs[N_AGENTS * MAX_STRIDE];
static int32_t g_stride, g_obs_dim[N_AGENTS];

static void make_observation(void) {
  dener_world_config c = tiny_world();
  dener_world* w = NULL;
  dener_world_info info;
  int32_t a;
  memset(&info, 0, sizeof info);
  info.struct_size = sizeof info;
  if (!CHECK_OK(dener_world_create(&c, &w))) return;
  CHECK_OK(dener_world_info_get(w, &info));
  CHECK(info.n_agents == N_AGENTS && info.obs_stride <= MAX_STRIDE);
  g_stride = info.obs_stride;
  CHECK_OK(dener_world_observe(w, g_obs, (size_t)N_AGENTS * (size_t)g_stride));
  for (a = 0; a < N_AGENTS; ++a) CHECK_OK(dener_world_obs_dim_get(w, a, &g_obs_dim[a]));
  dener_world_destroy(w);
}

static size_t n_obs(void) { return (size_t)N_AGENTS * (size_t)g_stride; }

/* A trainer past its first update rounds, so its networks differ from their initialisation. */
static dener_trainer* make_trained(void) {
  dener_world_config w = tiny_world();
  dener_trainer_config t = tiny_trainer();
  dener_trainer* tr = NULL;
  if (!CHECK_OK(dener_trainer_create(&w, &t, &tr))) return NULL;
  CHECK_OK(dener_trainer_train(tr, 8, NULL, NULL));
  return tr;
}

/* Writes n bytes of data to path; returns 1 on success. */
static int write_file(const char* path, const void* data, size_t n) {
  FILE* f = fopen(path, "wb");
  int ok;
  if (!f) return 0;
  ok = fwrite(data, 1, n, f) == n;
  return fclose(f) == 0 && ok;
}

/* Reads at most cap bytes of path into buf; returns the count, or 0 on failure. */
static size_t read_file(const char* path, unsigned char* buf, size_t cap) {
  FILE* f = fopen(path, "rb");
  size_t n;
  if (!f) return 0;
  n = fread(buf, 1, cap, f);
  fclose(f);
  return n;
}

static int file_exists(const char* path) {
  FILE* f = fopen(path, "rb");
  if (!f) return 0;
  fclose(f);
  return 1;
}

/* =============================================================================================
 * Snapshots: everything observable about a trainer / policy, to prove a rejected call changed
 * nothing
 * =========================================================================================== */

typedef struct trainer_snapshot {
  int ok;
  int64_t episodes, env_steps, update_rounds;
  dener_world_config world;
  dener_trainer_config trainer;
  double actions[2 * N_AGENTS];
} trainer_snapshot;

static void take_trainer_snapshot(dener_trainer* t, trainer_snapshot* s) {
  memset(s, 0, sizeof *s);
  s->world.struct_size = sizeof s->world;
  s->trainer.struct_size = sizeof s->trainer;
  s->ok = dener_trainer_progress_get(t, &s->episodes, &s->env_steps, &s->update_rounds) == DENER_OK &&
          dener_trainer_config_get(t, &s->world, &s->trainer) == DENER_OK &&
          dener_trainer_act(t, g_obs, n_obs(), s->actions, 2 * N_AGENTS, 0) == DENER_OK;
}

static int same_trainer(const trainer_snapshot* a, const trainer_snapshot* b) {
  return a->ok && b->ok && memcmp(a, b, sizeof *a) == 0;
}

/* The call must fail with `code`, name `field`, and leave trainer t unchanged. */
#define EXPECT_TRAINER_REJECTED(t, call, code, field)                                                 \
  do {                                                                                                \
    trainer_snapshot before_, after_;                                                                 \
    take_trainer_snapshot((t), &before_);                                                             \
    CHECK_ERROR(call, code, field);                                                                   \
    take_trainer_snapshot((t), &after_);                                                              \
    check_impl(same_trainer(&before_, &after_), "trainer unchanged after " #call, __FILE__, __LINE__); \
  } while (0)

typedef struct policy_snapshot {
  int ok;
  dener_world_config world;
  double actions[2 * N_AGENTS];
} policy_snapshot;

static void take_policy_snapshot(dener_policy* p, policy_snapshot* s) {
  int32_t a;
  memset(s, 0, sizeof *s);
  s->world.struct_size = sizeof s->world;
  s->ok = dener_policy_world_config_get(p, &s->world) == DENER_OK;
  for (a = 0; a < N_AGENTS && s->ok; ++a)
    s->ok = dener_policy_act(p, a, g_obs + a * g_stride, (size_t)g_obs_dim[a], s->actions + 2 * a, 2) == DENER_OK;
}

#define EXPECT_POLICY_REJECTED(p, call, code, field)                                                  \
  do {                                                                                                \
    policy_snapshot before_, after_;                                                                  \
    take_policy_snapshot((p), &before_);                                                              \
    CHECK_ERROR(call, code, field);                                                                   \
    take_policy_snapshot((p), &after_);                                                               \
    check_impl(before_.ok && after_.ok && memcmp(&before_, &after_, sizeof before_) == 0,             \
               "policy unchanged after " #call, __FILE__, __LINE__);                                  \
  } while (0)

/* =============================================================================================
 * Trainer config
 * =========================================================================================== */

static void test_trainer_config_default(void) {
  dener_trainer_config c;
  CHECK_ERROR(dener_trainer_config_default(NULL, sizeof c), DENER_ERR_NULL_POINTER, "cfg");

  memset(&c, 0xAB, sizeof c);
  CHECK_ERROR(dener_trainer_config_default(&c, 0), DENER_ERR_STRUCT_SIZE, "struct_size");
  CHECK(all_bytes(&c, sizeof c, 0xAB));
  CHECK_ERROR(dener_trainer_config_default(&c, sizeof c - 1), DENER_ERR_STRUCT_SIZE, "struct_size");
  CHECK_ERROR(dener_trainer_config_default(&c, sizeof c + 8), DENER_ERR_STRUCT_SIZE, "struct_size");
  CHECK(all_bytes(&c, sizeof c, 0xAB));

  /* The documented defaults (openai/maddpg's values, dener.h). */
  CHECK_OK(dener_trainer_config_default(&c, sizeof c));
  CHECK(c.struct_size == sizeof c);
  CHECK(c.hidden == 64 && c.layers == 2);
  CHECK(c.actor_lr == 1e-2 && c.critic_lr == 1e-2 && c.gamma == 0.95 && c.tau == 0.01);
  CHECK(c.batch_size == 1024 && c.update_every == 100 && c.learning_starts == 25600);
  CHECK(c.replay_capacity == 1000000 && c.grad_clip == 0.5 && c.actor_reg == 1e-3);
  CHECK(c.critic_input == DENER_CRITIC_STATE && c.share_pursuers == 0 && c.twin_critics == 0);
  CHECK(c.policy_delay == 1 && c.n_worlds == 1 && c.n_threads == 0 && c.seed == 0);
  CHECK(c.algorithm == DENER_ALGORITHM_MADDPG);
  /* MAPPO's (the MAPPO paper's MPE settings). */
  CHECK(c.ppo_rollout_length == 800 && c.ppo_epochs == 10 && c.ppo_minibatches == 1);
  CHECK(c.ppo_actor_lr == 7e-4 && c.ppo_critic_lr == 7e-4 && c.ppo_gamma == 0.99 && c.ppo_gae_lambda == 0.95);
  CHECK(c.ppo_clip == 0.2 && c.ppo_clip_value == 1 && c.ppo_entropy_coef == 0.01 && c.ppo_value_coef == 1.0);
  CHECK(c.ppo_huber_delta == 10.0 && c.ppo_max_grad_norm == 10.0 && c.ppo_log_std_init == 0.0);
  CHECK(c.ppo_value_norm == 1 && c.ppo_share == 1);
  CHECK_OK(dener_trainer_config_validate(&c));
}

/* cfg must be rejected with `code` naming `field`, by validate and by create (which leaves
 * *out NULL), and validate must not write to it. */
static void check_bad_trainer_config(const dener_trainer_config* c, dener_status code, const char* field,
                                     const char* what, int line) {
  dener_world_config w = tiny_world();
  dener_trainer_config copy = *c;
  dener_trainer* t = (dener_trainer*)(void*)&g_handle_sentinel;
  if (!check_error_impl(dener_trainer_config_validate(c), code, field, what, __FILE__, line)) return;
  check_impl(memcmp(&copy, c, sizeof copy) == 0, "validate left the config as it was", __FILE__, line);
  check_error_impl(dener_trainer_create(&w, c, &t), code, field, what, __FILE__, line);
  check_impl(t == NULL, "create set *out to NULL", __FILE__, line);
}

#define BAD_TRAINER(assign, field)              \
  do {                                          \
    dener_trainer_config c_ = tiny_trainer();   \
    c_.assign;                                  \
    check_bad_trainer_config(&c_, DENER_ERR_INVALID_ARGUMENT, field, #assign, __LINE__); \
  } while (0)

static void test_trainer_config_validate(void) {
  dener_trainer_config c = tiny_trainer();
  CHECK_OK(dener_trainer_config_validate(&c));
  CHECK_ERROR(dener_trainer_config_validate(NULL), DENER_ERR_NULL_POINTER, "trainer config");

  c.struct_size = 0;
  check_bad_trainer_config(&c, DENER_ERR_STRUCT_SIZE, "struct_size", "struct_size = 0", __LINE__);
  c.struct_size = (uint32_t)sizeof c + 8;
  check_bad_trainer_config(&c, DENER_ERR_STRUCT_SIZE, "struct_size", "struct_size too big", __LINE__);

  BAD_TRAINER(hidden = 0, "hidden");
  BAD_TRAINER(hidden = 4097, "hidden");
  BAD_TRAINER(layers = 0, "layers");
  BAD_TRAINER(layers = 5, "layers");
  BAD_TRAINER(actor_lr = -1e-3, "actor_lr");
  BAD_TRAINER(actor_lr = NAN, "actor_lr");
  BAD_TRAINER(critic_lr = INFINITY, "critic_lr");
  BAD_TRAINER(gamma = 1.5, "gamma");
  BAD_TRAINER(gamma = -0.1, "gamma");
  BAD_TRAINER(tau = 0.0, "tau");
  BAD_TRAINER(tau = 1.5, "tau");
  BAD_TRAINER(batch_size = 0, "batch_size");
  BAD_TRAINER(update_every = 0, "update_every");
  BAD_TRAINER(learning_starts = -1, "learning_starts");
  BAD_TRAINER(learning_starts = 1001, "learning_starts"); /* > replay_capacity: no update ever */
  BAD_TRAINER(replay_capacity = 0, "replay_capacity");
  BAD_TRAINER(replay_capacity = 16, "replay_capacity"); /* < batch_size */
  BAD_TRAINER(grad_clip = NAN, "grad_clip");
  BAD_TRAINER(actor_reg = -1.0, "actor_reg");
  BAD_TRAINER(noise_start = -0.1, "noise_start");
  BAD_TRAINER(noise_end = NAN, "noise_end");
  BAD_TRAINER(noise_decay_episodes = -1, "noise_decay_episodes");
  BAD_TRAINER(critic_input = 2, "critic_input");
  BAD_TRAINER(critic_input = -1, "critic_input");
  BAD_TRAINER(target_noise = -1.0, "target_noise");
  BAD_TRAINER(target_noise_clip = INFINITY, "target_noise_clip");
  BAD_TRAINER(policy_delay = 0, "policy_delay");
  BAD_TRAINER(n_worlds = 0, "n_worlds");
  BAD_TRAINER(n_worlds = 65537, "n_worlds");
  BAD_TRAINER(n_threads = -1, "n_threads");
  BAD_TRAINER(n_threads = 1025, "n_threads");
  BAD_TRAINER(algorithm = 2, "algorithm");
  BAD_TRAINER(ppo_rollout_length = 0, "ppo_rollout_length");
  BAD_TRAINER(ppo_epochs = 0, "ppo_epochs");
  BAD_TRAINER(ppo_minibatches = 0, "ppo_minibatches");
  BAD_TRAINER(ppo_actor_lr = NAN, "ppo_actor_lr");
  BAD_TRAINER(ppo_gamma = 1.5, "ppo_gamma");
  BAD_TRAINER(ppo_gae_lambda = -0.1, "ppo_gae_lambda");
  BAD_TRAINER(ppo_clip = 0.0, "ppo_clip");
  BAD_TRAINER(ppo_entropy_coef = -1.0, "ppo_entropy_coef");
  BAD_TRAINER(ppo_huber_delta = 0.0, "ppo_huber_delta");
  BAD_TRAINER(ppo_log_std_init = 3.0, "ppo_log_std_init");
  {
    /* MAPPO's rules between fields: every minibatch and update round needs a transition. */
    dener_trainer_config c2 = tiny_trainer();
    c2.algorithm = DENER_ALGORITHM_MAPPO;
    c2.ppo_rollout_length = 3;
    c2.ppo_minibatches = 4;
    check_bad_trainer_config(&c2, DENER_ERR_INVALID_ARGUMENT, "ppo_minibatches", "minibatches > T W", __LINE__);
    c2.ppo_minibatches = 1;
    c2.ppo_epochs = 4;
    check_bad_trainer_config(&c2, DENER_ERR_INVALID_ARGUMENT, "ppo_epochs", "epochs > T W", __LINE__);
  }
}

/* MAPPO through the C ABI: trains, saves and loads, and exports actors that dener_policy_load
 * reads and that act as the trainer's deterministic actors. */
static void test_mappo_trainer(void) {
  dener_world_config w = tiny_world();
  dener_trainer_config c = tiny_trainer();
  dener_trainer *t = NULL, *back = NULL;
  dener_policy* p = NULL;
  int64_t rounds = -1;
  double actions[2 * N_AGENTS], u[2];
  int32_t a;
  char ckpt[4096], pol[4096];
  c.algorithm = DENER_ALGORITHM_MAPPO;
  c.n_worlds = 2;
  c.ppo_rollout_length = 15;
  c.ppo_epochs = 2;
  scratch_path(ckpt, sizeof ckpt, "test_trainer_c_mappo_checkpoint.safetensors");
  scratch_path(pol, sizeof pol, "test_trainer_c_mappo_policy.safetensors");
  if (!CHECK_OK(dener_trainer_create(&w, &c, &t))) return;
  CHECK_OK(dener_trainer_train(t, 8, NULL, NULL)); /* 40 steps: 2 rollouts, 4 rounds */
  if (CHECK_OK(dener_trainer_progress_get(t, NULL, NULL, &rounds))) CHECK(rounds == 4);
  CHECK_OK(dener_trainer_save(t, ckpt, 1));
  if (CHECK_OK(dener_trainer_load(ckpt, &back))) dener_trainer_destroy(back);
  CHECK_OK(dener_trainer_export_policy(t, pol));
  CHECK_OK(dener_trainer_act(t, g_obs, n_obs(), actions, 2 * N_AGENTS, 0));
  if (CHECK_OK(dener_policy_load(pol, &p))) {
    for (a = 0; a < N_AGENTS; ++a) {
      CHECK_OK(dener_policy_act(p, a, g_obs + a * g_stride, (size_t)g_obs_dim[a], u, 2));
      CHECK(fabs(u[0] - actions[2 * a]) < 1e-6 && fabs(u[1] - actions[2 * a + 1]) < 1e-6);
    }
    dener_policy_destroy(p);
  }
  dener_trainer_destroy(t);
  remove(ckpt);
  remove(pol);
}

/* =============================================================================================
 * Trainer
 * =========================================================================================== */

static void test_trainer_create(void) {
  dener_world_config w = tiny_world();
  dener_trainer_config t = tiny_trainer();
  dener_trainer* out = (dener_trainer*)(void*)&g_handle_sentinel;

  CHECK_ERROR(dener_trainer_create(&w, &t, NULL), DENER_ERR_NULL_POINTER, "out");
  CHECK_ERROR(dener_trainer_create(NULL, &t, &out), DENER_ERR_NULL_POINTER, "world config");
  CHECK(out == NULL);
  out = (dener_trainer*)(void*)&g_handle_sentinel;
  CHECK_ERROR(dener_trainer_create(&w, NULL, &out), DENER_ERR_NULL_POINTER, "trainer config");
  CHECK(out == NULL);

  /* A bad world config is reported by its field, like dener_world_create does. */
  w.n_pursuers = 0;
  out = (dener_trainer*)(void*)&g_handle_sentinel;
  CHECK_ERROR(dener_trainer_create(&w, &t, &out), DENER_ERR_INVALID_ARGUMENT, "n_pursuers");
  CHECK(out == NULL);
  w = tiny_world();
  w.struct_size = 4;
  CHECK_ERROR(dener_trainer_create(&w, &t, &out), DENER_ERR_STRUCT_SIZE, "struct_size");

  w = tiny_world();
  if (CHECK_OK(dener_trainer_create(&w, &t, &out))) dener_trainer_destroy(out);
}

static int32_t g_calls;

static int32_t stop_at_second(const dener_episode_metrics* m, void* user) {
  ++g_calls;
  CHECK(user == (void*)&g_calls);
  CHECK(m->struct_size == sizeof *m);
  return g_calls >= 2;
}

static int32_t never_called(const dener_episode_metrics* m, void* user) {
  (void)m;
  (void)user;
  ++g_calls;
  return 0;
}

static void test_trainer_train(dener_trainer* t) {
  int64_t before = -1, after = -1;
  EXPECT_TRAINER_REJECTED(t, dener_trainer_train(t, 0, NULL, NULL), DENER_ERR_INVALID_ARGUMENT, "episodes");
  g_calls = 0;
  EXPECT_TRAINER_REJECTED(t, dener_trainer_train(t, -5, never_called, &g_calls), DENER_ERR_INVALID_ARGUMENT,
                          "episodes");
  CHECK(g_calls == 0);
  CHECK_ERROR(dener_trainer_train(NULL, 1, NULL, NULL), DENER_ERR_NULL_POINTER, "trainer");

  /* A callback that asks to stop at its second episode (one world: one episode per step). */
  CHECK_OK(dener_trainer_progress_get(t, &before, NULL, NULL));
  g_calls = 0;
  CHECK_OK(dener_trainer_train(t, 100, stop_at_second, &g_calls));
  CHECK_OK(dener_trainer_progress_get(t, &after, NULL, NULL));
  CHECK(g_calls == 2);
  CHECK(after == before + 2);
}

static void test_trainer_progress_and_config(dener_trainer* t) {
  dener_world_config w;
  dener_trainer_config c;
  int64_t e = -1;
  CHECK_ERROR(dener_trainer_progress_get(NULL, &e, NULL, NULL), DENER_ERR_NULL_POINTER, "trainer");
  CHECK(e == -1);
  CHECK_OK(dener_trainer_progress_get(t, NULL, NULL, NULL)); /* every output may be NULL */

  CHECK_ERROR(dener_trainer_config_get(NULL, &w, &c), DENER_ERR_NULL_POINTER, "trainer");
  EXPECT_TRAINER_REJECTED(t, dener_trainer_config_get(t, NULL, NULL), DENER_ERR_NULL_POINTER, "world_cfg");

  /* One bad struct_size: neither output is written. */
  memset(&w, 0xCD, sizeof w);
  memset(&c, 0xCD, sizeof c);
  w.struct_size = 4;
  c.struct_size = sizeof c;
  CHECK_ERROR(dener_trainer_config_get(t, &w, &c), DENER_ERR_STRUCT_SIZE, "world_cfg");
  CHECK(all_bytes((const unsigned char*)&c + sizeof c.struct_size, sizeof c - sizeof c.struct_size, 0xCD));
  CHECK(all_bytes((const unsigned char*)&w + sizeof w.struct_size, sizeof w - sizeof w.struct_size, 0xCD));
  w.struct_size = sizeof w;
  c.struct_size = (uint32_t)sizeof c + 8;
  CHECK_ERROR(dener_trainer_config_get(t, &w, &c), DENER_ERR_STRUCT_SIZE, "trainer_cfg");
  CHECK(all_bytes((const unsigned char*)&w + sizeof w.struct_size, sizeof w - sizeof w.struct_size, 0xCD));

  /* And the configs it reports are the ones it was made with. */
  c.struct_size = sizeof c;
  if (CHECK_OK(dener_trainer_config_get(t, &w, &c))) {
    dener_world_config w0 = tiny_world();
    dener_trainer_config c0 = tiny_trainer();
    CHECK(memcmp(&w, &w0, sizeof w) == 0);
    CHECK(memcmp(&c, &c0, sizeof c) == 0);
  }
}

static void test_trainer_act(dener_trainer* t) {
  double u[2 * N_AGENTS], bad[N_AGENTS * MAX_STRIDE];
  size_t i;
  for (i = 0; i < 2 * N_AGENTS; ++i) u[i] = kSentinel;

  CHECK_ERROR(dener_trainer_act(NULL, g_obs, n_obs(), u, 2 * N_AGENTS, 0), DENER_ERR_NULL_POINTER, "trainer");
  EXPECT_TRAINER_REJECTED(t, dener_trainer_act(t, NULL, n_obs(), u, 2 * N_AGENTS, 0), DENER_ERR_NULL_POINTER, "obs");
  EXPECT_TRAINER_REJECTED(t, dener_trainer_act(t, g_obs, n_obs(), NULL, 2 * N_AGENTS, 0), DENER_ERR_NULL_POINTER,
                          "actions");
  EXPECT_TRAINER_REJECTED(t, dener_trainer_act(t, g_obs, n_obs() - 1, u, 2 * N_AGENTS, 0),
                          DENER_ERR_BUFFER_TOO_SMALL, "obs");
  EXPECT_TRAINER_REJECTED(t, dener_trainer_act(t, g_obs, n_obs(), u, 2 * N_AGENTS - 1, 0),
                          DENER_ERR_BUFFER_TOO_SMALL, "actions");
  memcpy(bad, g_obs, sizeof bad);
  bad[g_stride + 1] = NAN;
  EXPECT_TRAINER_REJECTED(t, dener_trainer_act(t, bad, n_obs(), u, 2 * N_AGENTS, 0), DENER_ERR_INVALID_ARGUMENT,
                          "obs");
  bad[g_stride + 1] = -INFINITY;
  EXPECT_TRAINER_REJECTED(t, dener_trainer_act(t, bad, n_obs(), u, 2 * N_AGENTS, 1), DENER_ERR_INVALID_ARGUMENT,
                          "obs");
  for (i = 0; i < 2 * N_AGENTS; ++i) CHECK(u[i] == kSentinel);

  CHECK_OK(dener_trainer_act(t, g_obs, n_obs(), u, 2 * N_AGENTS, 0));
  for (i = 0; i < 2 * N_AGENTS; ++i) CHECK(u[i] >= -1.0 && u[i] <= 1.0);
}

static void test_trainer_files(dener_trainer* t) {
  char missing_dir[4096], path[4096];
  unsigned char* bytes = malloc(1 << 20);
  size_t n;
  dener_trainer* out = (dener_trainer*)(void*)&g_handle_sentinel;
  if (!CHECK(bytes != NULL)) return;
  scratch_path(missing_dir, sizeof missing_dir, "no_such_dir/ckpt.safetensors");

  /* save / export_policy */
  CHECK_ERROR(dener_trainer_save(NULL, g_checkpoint, 1), DENER_ERR_NULL_POINTER, "trainer");
  EXPECT_TRAINER_REJECTED(t, dener_trainer_save(t, NULL, 1), DENER_ERR_NULL_POINTER, "path");
  EXPECT_TRAINER_REJECTED(t, dener_trainer_save(t, "", 1), DENER_ERR_INVALID_ARGUMENT, "path");
  EXPECT_TRAINER_REJECTED(t, dener_trainer_save(t, missing_dir, 1), DENER_ERR_IO, "no_such_dir");
  CHECK_ERROR(dener_trainer_export_policy(NULL, g_policy), DENER_ERR_NULL_POINTER, "trainer");
  EXPECT_TRAINER_REJECTED(t, dener_trainer_export_policy(t, NULL), DENER_ERR_NULL_POINTER, "path");
  EXPECT_TRAINER_REJECTED(t, dener_trainer_export_policy(t, ""), DENER_ERR_INVALID_ARGUMENT, "path");
  EXPECT_TRAINER_REJECTED(t, dener_trainer_export_policy(t, missing_dir), DENER_ERR_IO, "no_such_dir");
  CHECK(!file_exists(missing_dir));
  CHECK_OK(dener_trainer_save(t, g_checkpoint, 1));
  CHECK_OK(dener_trainer_export_policy(t, g_policy));

  /* load */
  CHECK_ERROR(dener_trainer_load(g_checkpoint, NULL), DENER_ERR_NULL_POINTER, "out");
  CHECK_ERROR(dener_trainer_load(NULL, &out), DENER_ERR_NULL_POINTER, "path");
  CHECK(out == NULL);
  out = (dener_trainer*)(void*)&g_handle_sentinel;
  CHECK_ERROR(dener_trainer_load("", &out), DENER_ERR_INVALID_ARGUMENT, "path");
  CHECK(out == NULL);
  scratch_path(path, sizeof path, "missing.safetensors");
  out = (dener_trainer*)(void*)&g_handle_sentinel;
  CHECK_ERROR(dener_trainer_load(path, &out), DENER_ERR_IO, "missing.safetensors");
  CHECK(out == NULL);
  out = (dener_trainer*)(void*)&g_handle_sentinel;
  CHECK_ERROR(dener_trainer_load(g_dir, &out), DENER_ERR_IO, "regular"); /* a directory */
  CHECK(out == NULL);

  /* A policy file is not a checkpoint: the message says what was expected. */
  out = (dener_trainer*)(void*)&g_handle_sentinel;
  CHECK_ERROR(dener_trainer_load(g_policy, &out), DENER_ERR_FORMAT, "format");
  CHECK(out == NULL);

  /* Truncated and corrupt checkpoints. */
  n = read_file(g_checkpoint, bytes, 1 << 20);
  CHECK(n > 1000 && n < (1 << 20));
  scratch_path(path, sizeof path, "bad.safetensors");
  if (CHECK(write_file(path, bytes, n / 2))) {
    out = (dener_trainer*)(void*)&g_handle_sentinel;
    CHECK_ERROR(dener_trainer_load(path, &out), DENER_ERR_FORMAT, "bad.safetensors");
    CHECK(out == NULL);
  }
  if (CHECK(write_file(path, bytes, 7))) /* shorter than the 8-byte header length */
    CHECK_ERROR(dener_trainer_load(path, &out), DENER_ERR_FORMAT, "bad.safetensors");
  bytes[9] = '!'; /* inside the JSON header, which starts at byte 8 with '{' */
  if (CHECK(write_file(path, bytes, n)))
    CHECK_ERROR(dener_trainer_load(path, &out), DENER_ERR_FORMAT, "bad.safetensors");
  CHECK(out == NULL);
  remove(path);

  /* The good one loads and acts like the original. */
  if (CHECK_OK(dener_trainer_load(g_checkpoint, &out))) {
    trainer_snapshot a, b;
    take_trainer_snapshot(t, &a);
    take_trainer_snapshot(out, &b);
    CHECK(same_trainer(&a, &b));
    dener_trainer_destroy(out);
  }
  free(bytes);
}

/* =============================================================================================
 * Policy
 * =========================================================================================== */

static void test_policy_load(void) {
  char path[4096];
  unsigned char* bytes = malloc(1 << 20);
  size_t n;
  dener_policy* out = (dener_policy*)(void*)&g_handle_sentinel;
  if (!CHECK(bytes != NULL)) return;

  CHECK_ERROR(dener_policy_load(g_policy, NULL), DENER_ERR_NULL_POINTER, "out");
  CHECK_ERROR(dener_policy_load(NULL, &out), DENER_ERR_NULL_POINTER, "path");
  CHECK(out == NULL);
  out = (dener_policy*)(void*)&g_handle_sentinel;
  CHECK_ERROR(dener_policy_load("", &out), DENER_ERR_INVALID_ARGUMENT, "path");
  CHECK(out == NULL);
  scratch_path(path, sizeof path, "missing.safetensors");
  out = (dener_policy*)(void*)&g_handle_sentinel;
  CHECK_ERROR(dener_policy_load(path, &out), DENER_ERR_IO, "missing.safetensors");
  CHECK(out == NULL);
  out = (dener_policy*)(void*)&g_handle_sentinel;
  CHECK_ERROR(dener_policy_load(g_dir, &out), DENER_ERR_IO, "regular");
  CHECK(out == NULL);

  n = read_file(g_policy, bytes, 1 << 20);
  CHECK(n > 100 && n < (1 << 20));
  scratch_path(path, sizeof path, "bad_policy.safetensors");
  if (CHECK(write_file(path, bytes, 0))) {
    out = (dener_policy*)(void*)&g_handle_sentinel;
    CHECK_ERROR(dener_policy_load(path, &out), DENER_ERR_FORMAT, "bad_policy.safetensors");
    CHECK(out == NULL);
  }
  if (CHECK(write_file(path, bytes, n - 4))) /* the last tensor cut short */
    CHECK_ERROR(dener_policy_load(path, &out), DENER_ERR_FORMAT, "bad_policy.safetensors");
  if (CHECK(write_file(path, "not a safetensors file at all", 29)))
    CHECK_ERROR(dener_policy_load(path, &out), DENER_ERR_FORMAT, "bad_policy.safetensors");
  bytes[8] = '['; /* the JSON header must be an object */
  if (CHECK(write_file(path, bytes, n)))
    CHECK_ERROR(dener_policy_load(path, &out), DENER_ERR_FORMAT, "bad_policy.safetensors");
  CHECK(out == NULL);
  remove(path);
  free(bytes);

  /* A checkpoint's actors load as a policy. */
  if (CHECK_OK(dener_policy_load(g_checkpoint, &out))) dener_policy_destroy(out);
}

/* Tensor `name`'s data_offsets [*begin, *end) in the file's bytes (absolute); 0 if not found. */
static int tensor_range(const unsigned char* bytes, size_t n, const char* name, size_t* begin, size_t* end) {
  char key[64], *header, *at;
  uint64_t len = 0;
  unsigned long b = 0, e = 0;
  int k, ok = 0;
  for (k = 7; k >= 0; --k) len = (len << 8) | bytes[k];
  if (len == 0 || 8 + len > n) return 0;
  header = malloc((size_t)len + 1);
  if (!header) return 0;
  memcpy(header, bytes + 8, (size_t)len);
  header[len] = '\0';
  snprintf(key, sizeof key, "\"%s\"", name);
  at = strstr(header, key);
  if (at) at = strstr(at, "\"data_offsets\"");
  if (at) at = strchr(at, '[');
  if (at && sscanf(at, "[%lu,%lu", &b, &e) == 2 && 8 + len + e <= n) {
    *begin = 8 + (size_t)len + (size_t)b;
    *end = 8 + (size_t)len + (size_t)e;
    ok = 1;
  }
  free(header);
  return ok;
}

static void fill_floats(unsigned char* bytes, size_t begin, size_t end, float a, float b) {
  size_t i;
  for (i = 0; begin + (i + 1) * sizeof(float) <= end; ++i) {
    const float v = (i % 2 == 0) ? a : b;
    memcpy(bytes + begin + i * sizeof v, &v, sizeof v);
  }
}

/* Finite weights that overflow float32 (FLT_MAX hidden units, then FLT_MAX * FLT_MAX = Inf, an
 * output layer summing +Inf and -Inf) gave a NaN action with DENER_OK: now DENER_ERR_STATE naming
 * the agent, the action not written. */
static void test_policy_overflowing_act(void) {
  char path[4096], name[32];
  unsigned char* bytes = malloc(1 << 20);
  size_t n, b, e;
  int l, n_layers = 0, ok = 1;
  const float big = FLT_MAX;
  dener_policy* p = NULL;
  double u[2] = {kSentinel, kSentinel};
  if (!CHECK(bytes != NULL)) return;
  n = read_file(g_policy, bytes, 1 << 20);
  for (l = 0; l < 16; ++l) {
    snprintf(name, sizeof name, "actor.0.w%d", l);
    if (!tensor_range(bytes, n, name, &b, &e)) break;
    n_layers = l + 1;
  }
  for (l = 0; l < n_layers && ok; ++l) {
    snprintf(name, sizeof name, "actor.0.w%d", l);
    ok = tensor_range(bytes, n, name, &b, &e);
    if (ok) fill_floats(bytes, b, e, l == 0 ? 0.0f : big, l == 0 ? 0.0f : (l + 1 == n_layers ? -big : big));
    snprintf(name, sizeof name, "actor.0.b%d", l);
    ok = ok && tensor_range(bytes, n, name, &b, &e);
    if (ok) fill_floats(bytes, b, e, l == 0 ? big : 0.0f, l == 0 ? big : 0.0f);
  }
  scratch_path(path, sizeof path, "overflow_policy.safetensors");
  if (CHECK(n_layers >= 2 && ok) && CHECK(write_file(path, bytes, n)) && CHECK_OK(dener_policy_load(path, &p))) {
    CHECK_ERROR(dener_policy_act(p, 0, g_obs, n_obs(), u, 2), DENER_ERR_STATE, "agent");
    CHECK(u[0] == kSentinel && u[1] == kSentinel);
    /* the evader's own actor still acts */
    CHECK_OK(dener_policy_act(p, N_AGENTS - 1, g_obs + (size_t)(N_AGENTS - 1) * (size_t)g_stride, (size_t)g_stride, u, 2));
    CHECK(isfinite(u[0]) && isfinite(u[1]));
    dener_policy_destroy(p);
  }
  remove(path);
  free(bytes);
}

/* A policy with one NaN weight loaded and acted NaN with DENER_OK (issue 12): it is refused at
 * load, naming the file and the tensor. */
static void test_policy_non_finite(void) {
  char path[4096];
  unsigned char* bytes = malloc(1 << 20);
  size_t n, at = 0, end = 0;
  const float nan = (float)NAN;
  dener_policy* out = (dener_policy*)(void*)&g_handle_sentinel;
  if (!CHECK(bytes != NULL)) return;
  n = read_file(g_policy, bytes, 1 << 20);
  if (CHECK(tensor_range(bytes, n, "actor.0.w0", &at, &end) && at + 2 * sizeof nan <= end)) {
    memcpy(bytes + at + sizeof nan, &nan, sizeof nan); /* element 1 of the first weight */
    scratch_path(path, sizeof path, "nan_policy.safetensors");
    if (CHECK(write_file(path, bytes, n))) {
      CHECK_ERROR(dener_policy_load(path, &out), DENER_ERR_FORMAT, "actor.0.w0");
      CHECK(out == NULL);
      CHECK(strstr(dener_last_error(), "nan_policy.safetensors") != NULL);
      CHECK(strstr(dener_last_error(), "NaN") != NULL);
    }
    remove(path);
  }
  free(bytes);
}

static void test_policy_calls(void) {
  dener_policy* p = NULL;
  dener_world_config w;
  double u[2] = {kSentinel, kSentinel}, bad[MAX_STRIDE];
  if (!CHECK_OK(dener_policy_load(g_policy, &p))) return;

  /* world_config */
  CHECK_ERROR(dener_policy_world_config_get(NULL, &w), DENER_ERR_NULL_POINTER, "policy");
  EXPECT_POLICY_REJECTED(p, dener_policy_world_config_get(p, NULL), DENER_ERR_NULL_POINTER, "cfg");
  memset(&w, 0xEF, sizeof w);
  w.struct_size = 8;
  EXPECT_POLICY_REJECTED(p, dener_policy_world_config_get(p, &w), DENER_ERR_STRUCT_SIZE, "struct_size");
  CHECK(all_bytes((const unsigned char*)&w + sizeof w.struct_size, sizeof w - sizeof w.struct_size, 0xEF));
  w.struct_size = sizeof w;
  if (CHECK_OK(dener_policy_world_config_get(p, &w))) {
    dener_world_config w0 = tiny_world();
    CHECK(memcmp(&w, &w0, sizeof w) == 0);
  }

  /* act */
  CHECK_ERROR(dener_policy_act(NULL, 0, g_obs, (size_t)g_obs_dim[0], u, 2), DENER_ERR_NULL_POINTER, "policy");
  EXPECT_POLICY_REJECTED(p, dener_policy_act(p, -1, g_obs, (size_t)g_obs_dim[0], u, 2), DENER_ERR_INVALID_ARGUMENT,
                         "agent");
  EXPECT_POLICY_REJECTED(p, dener_policy_act(p, N_AGENTS, g_obs, (size_t)g_obs_dim[0], u, 2),
                         DENER_ERR_INVALID_ARGUMENT, "agent");
  EXPECT_POLICY_REJECTED(p, dener_policy_act(p, 0, NULL, (size_t)g_obs_dim[0], u, 2), DENER_ERR_NULL_POINTER, "obs");
  EXPECT_POLICY_REJECTED(p, dener_policy_act(p, 0, g_obs, (size_t)g_obs_dim[0], NULL, 2), DENER_ERR_NULL_POINTER,
                         "action");
  EXPECT_POLICY_REJECTED(p, dener_policy_act(p, 0, g_obs, (size_t)g_obs_dim[0] - 1, u, 2), DENER_ERR_BUFFER_TOO_SMALL,
                         "obs");
  EXPECT_POLICY_REJECTED(p, dener_policy_act(p, 2, g_obs + 2 * g_stride, (size_t)g_obs_dim[2] - 1, u, 2),
                         DENER_ERR_BUFFER_TOO_SMALL, "obs"); /* the evader's own, smaller size */
  EXPECT_POLICY_REJECTED(p, dener_policy_act(p, 0, g_obs, (size_t)g_obs_dim[0], u, 1), DENER_ERR_BUFFER_TOO_SMALL,
                         "action");
  memcpy(bad, g_obs, sizeof bad);
  bad[0] = NAN;
  EXPECT_POLICY_REJECTED(p, dener_policy_act(p, 0, bad, (size_t)g_obs_dim[0], u, 2), DENER_ERR_INVALID_ARGUMENT,
                         "obs");
  CHECK(u[0] == kSentinel && u[1] == kSentinel);

  dener_policy_destroy(p);
}

static void test_destroy_null(void) {
  /* No-ops; a crash here fails the test. */
  dener_trainer_destroy(NULL);
  dener_policy_destroy(NULL);
}

/* dener_trainer_stop_callback_set: the n-th poll asks to stop. Each poll busy-waits 100 ms of
 * CPU time, longer than the 0.05 s between polls, so every check polls and the episode's pace
 * looks slow (its end over 0.5 s away): a stop mid-episode pauses there. */
typedef struct {
  int calls, stop_at;
} stop_state;

static int32_t stop_at_call(void* user) {
  stop_state* s = (stop_state*)user;
  const clock_t end = clock() + (clock_t)(CLOCKS_PER_SEC / 10);
  while (clock() < end) {
  }
  return ++s->calls >= s->stop_at ? 1 : 0;
}

static void test_trainer_stop_callback(void) {
  dener_world_config w = tiny_world();
  dener_trainer_config tc = tiny_trainer();
  dener_trainer* t = NULL;
  stop_state s = {0, 1};
  int64_t episodes = -1, steps = -1;
  char ckpt[4096];
  scratch_path(ckpt, sizeof ckpt, "test_trainer_c_paused.safetensors");
  remove(ckpt);
  CHECK_ERROR(dener_trainer_stop_callback_set(NULL, stop_at_call, &s), DENER_ERR_NULL_POINTER, "trainer");
  if (!CHECK_OK(dener_trainer_create(&w, &tc, &t))) return;
  /* The first check is at an episode boundary: nothing runs. */
  CHECK_OK(dener_trainer_stop_callback_set(t, stop_at_call, &s));
  CHECK_OK(dener_trainer_train(t, 4, NULL, NULL));
  CHECK_OK(dener_trainer_progress_get(t, &episodes, &steps, NULL));
  CHECK(episodes == 0 && steps == 0 && s.calls == 1);
  /* The third check is at the start of step 2 of 10: training pauses mid-episode. */
  s.calls = 0;
  s.stop_at = 3;
  CHECK_OK(dener_trainer_train(t, 4, NULL, NULL));
  CHECK_OK(dener_trainer_progress_get(t, &episodes, &steps, NULL));
  CHECK(episodes == 0 && steps == 2 && s.calls == 3);
  CHECK_ERROR(dener_trainer_save(t, ckpt, 1), DENER_ERR_STATE, "mid-episode");
  CHECK(!file_exists(ckpt));
  CHECK_OK(dener_trainer_export_policy(t, g_policy));
  /* Cleared, training goes on from the paused step; whole episodes can be saved again. */
  CHECK_OK(dener_trainer_stop_callback_set(t, NULL, NULL));
  CHECK_OK(dener_trainer_train(t, 1, NULL, NULL));
  CHECK_OK(dener_trainer_progress_get(t, &episodes, &steps, NULL));
  CHECK(episodes == 1 && steps == 10);
  CHECK_OK(dener_trainer_save(t, ckpt, 1));
  dener_trainer_destroy(t);
  remove(ckpt);
}

int main(int argc, char** argv) {
  dener_trainer* t;
  if (argc > 1) g_dir = argv[1];
  scratch_path(g_checkpoint, sizeof g_checkpoint, "test_trainer_c_checkpoint.safetensors");
  scratch_path(g_policy, sizeof g_policy, "test_trainer_c_policy.safetensors");

  make_observation();
  test_trainer_config_default();
  test_trainer_config_validate();
  test_trainer_create();
  t = make_trained();
  if (t) {
    test_trainer_train(t);
    test_trainer_progress_and_config(t);
    test_trainer_act(t);
    test_trainer_files(t);
    dener_trainer_destroy(t);
    test_policy_load();
    test_policy_non_finite();
    test_policy_overflowing_act();
    test_policy_calls();
  }
  test_trainer_stop_callback();
  test_mappo_trainer();
  test_destroy_null();
  remove(g_checkpoint);
  remove(g_policy);
  printf("%d passed, %d failed\n", g_passed, g_failed);
  return g_failed == 0 ? 0 : 1;
}
