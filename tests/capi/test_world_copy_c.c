/*
 * test_world_copy_c.c - copying a world through the C ABI, from plain C99 (issue 16: a Python
 * copy or pickle of an env must continue identically), and the two structs that grew in 0.3 for
 * it.
 *
 *  - dener_world_counters_set: its errors (NULL world, negative steps or episode), which change
 *    nothing;
 *  - a second world given the first's config (dener_world_config_get), state
 *    (dener_world_state_get / _set) and counters (dener_world_info's steps, episode, rng_state ->
 *    dener_world_counters_set) gives bit-identical observations and rewards after the same
 *    steps, the same next dener_world_reset (positions), and the same steps after it; under both
 *    integration orders;
 *  - dener_world_info at 0.2's size (it ended at episode) is filled up to there only;
 *    dener_world_config at 0.2's size (it ended at w_distance) gets integration's default;
 *  - integration's range, its reflection and that a world keeps it (config_get).
 *
 * Compiled with -std=c99 -Wall -Wextra -pedantic -Werror; links only libdener (and libm).
 */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "dener/dener.h"

#include "check.h"

enum { N_AGENTS = 4, N_OBSTACLES = 2, MAX_STRIDE = 32 };

static dener_world_config small_config(int32_t integration) {
  dener_world_config c;
  memset(&c, 0, sizeof c);
  if (dener_world_config_default(&c, sizeof c) != DENER_OK) ++g_failed;
  c.n_pursuers = 3;
  c.n_evaders = 1;
  c.n_obstacles = N_OBSTACLES;
  c.seed = 42;
  c.protocol = DENER_PROTOCOL_KNN;
  c.integration = integration;
  return c;
}

static dener_world_info info_of(const dener_world* w) {
  dener_world_info info;
  memset(&info, 0, sizeof info);
  info.struct_size = sizeof info;
  CHECK_OK(dener_world_info_get(w, &info));
  return info;
}

/* Deterministic actions in [-1, 1] for step t. */
static void actions_at(int t, double* u) {
  int k;
  for (k = 0; k < 2 * N_AGENTS; ++k) u[k] = sin(0.7 * t + 1.3 * k);
}

static int step_both(dener_world* a, dener_world* b, int t) {
  double u[2 * N_AGENTS];
  actions_at(t, u);
  return CHECK_OK(dener_world_step(a, u, 2 * N_AGENTS)) && CHECK_OK(dener_world_step(b, u, 2 * N_AGENTS));
}

typedef struct view {
  double obs[N_AGENTS * MAX_STRIDE];
  double rewards[N_AGENTS];
  double pos[2 * N_AGENTS], vel[2 * N_AGENTS], obstacles[2 * N_OBSTACLES];
} view;

static void view_of(const dener_world* w, view* v) {
  const dener_world_info info = info_of(w);
  memset(v, 0, sizeof *v);
  if (!CHECK(info.n_agents == N_AGENTS && info.obs_stride <= MAX_STRIDE)) return;
  CHECK_OK(dener_world_observe(w, v->obs, (size_t)(N_AGENTS * info.obs_stride)));
  CHECK_OK(dener_world_rewards_get(w, v->rewards, N_AGENTS));
  CHECK_OK(dener_world_state_get(w, v->pos, 2 * N_AGENTS, v->vel, 2 * N_AGENTS, v->obstacles, 2 * N_OBSTACLES));
}

/* Bit for bit the same observations, rewards and state, and the same counters. */
static int same_world(const dener_world* a, const dener_world* b) {
  view va, vb;
  const dener_world_info ia = info_of(a), ib = info_of(b);
  view_of(a, &va);
  view_of(b, &vb);
  return memcmp(&va, &vb, sizeof va) == 0 && ia.steps == ib.steps && ia.episode == ib.episode &&
         ia.rng_state == ib.rng_state;
}

/* b := a, through the C ABI only: state, then counters. */
static void copy_into(const dener_world* a, dener_world* b) {
  double pos[2 * N_AGENTS], vel[2 * N_AGENTS], obstacles[2 * N_OBSTACLES];
  const dener_world_info info = info_of(a);
  CHECK_OK(dener_world_state_get(a, pos, 2 * N_AGENTS, vel, 2 * N_AGENTS, obstacles, 2 * N_OBSTACLES));
  CHECK_OK(dener_world_state_set(b, pos, 2 * N_AGENTS, vel, 2 * N_AGENTS, obstacles, 2 * N_OBSTACLES));
  CHECK_OK(dener_world_counters_set(b, info.steps, info.episode, info.rng_state));
}

static void test_counters_set_errors(void) {
  const dener_world_config c = small_config(DENER_INTEGRATION_OPENAI);
  dener_world* w = NULL;
  dener_world_info before, after;
  view vb, va;
  double u[2 * N_AGENTS];
  if (!CHECK_OK(dener_world_create(&c, &w))) return;
  actions_at(0, u);
  CHECK_OK(dener_world_step(w, u, 2 * N_AGENTS));
  CHECK_OK(dener_world_reset(w));
  CHECK_OK(dener_world_step(w, u, 2 * N_AGENTS));
  before = info_of(w);
  view_of(w, &vb);
  CHECK(before.steps == 1 && before.episode == 1);

  CHECK_ERROR(dener_world_counters_set(NULL, 0, 0, 0), DENER_ERR_NULL_POINTER, "world");
  CHECK(strstr(dener_last_error(), "dener_world_counters_set") != NULL);
  CHECK_ERROR(dener_world_counters_set(w, -1, 0, 1), DENER_ERR_INVALID_ARGUMENT, "steps");
  CHECK_ERROR(dener_world_counters_set(w, INT64_MIN, 3, 1), DENER_ERR_INVALID_ARGUMENT, "steps");
  CHECK_ERROR(dener_world_counters_set(w, 5, -1, 1), DENER_ERR_INVALID_ARGUMENT, "episode");
  CHECK_ERROR(dener_world_counters_set(w, 0, INT64_MIN, 1), DENER_ERR_INVALID_ARGUMENT, "episode");
  after = info_of(w);
  view_of(w, &va);
  /* nothing changed, the counters neither */
  CHECK(after.steps == before.steps && after.episode == before.episode && after.rng_state == before.rng_state);
  CHECK(memcmp(&vb, &va, sizeof vb) == 0);

  /* Accepted: 0 .. 2^53; the counters read back; the state and rewards are kept. */
  CHECK_OK(dener_world_counters_set(w, 0, 0, 0));
  after = info_of(w);
  CHECK(after.steps == 0 && after.episode == 0 && after.rng_state == 0);
  CHECK(strcmp(dener_last_error(), "") == 0);
  CHECK_OK(dener_world_counters_set(w, (int64_t)1 << 53, (int64_t)1 << 53, UINT64_MAX));
  after = info_of(w);
  CHECK(after.steps == (int64_t)1 << 53 && after.episode == (int64_t)1 << 53 && after.rng_state == UINT64_MAX);
  /* Beyond 2^53 a later step or reset could overflow the counters: refused, nothing changes. */
  CHECK_ERROR(dener_world_counters_set(w, ((int64_t)1 << 53) + 1, 0, 1), DENER_ERR_INVALID_ARGUMENT, "steps");
  CHECK_ERROR(dener_world_counters_set(w, 0, INT64_MAX, 1), DENER_ERR_INVALID_ARGUMENT, "episode");
  after = info_of(w);
  CHECK(after.steps == (int64_t)1 << 53 && after.rng_state == UINT64_MAX);
  view_of(w, &va);
  CHECK(memcmp(&vb, &va, sizeof vb) == 0);
  dener_world_destroy(w);
}

static void test_copy_continues_identically(int32_t integration) {
  const dener_world_config c = small_config(integration);
  dener_world_config got;
  dener_world *a = NULL, *b = NULL, *state_only = NULL;
  dener_world_info ia, ib;
  view va, vs;
  int t;
  printf("copy, integration %d\n", (int)integration);
  if (!CHECK_OK(dener_world_create(&c, &a))) return;
  /* Away from a fresh world's counters: into episode 2, 3 steps in. */
  for (t = 0; t < 5; ++t) {
    double u[2 * N_AGENTS];
    actions_at(t, u);
    CHECK_OK(dener_world_step(a, u, 2 * N_AGENTS));
    if (t == 1 || t == 2) CHECK_OK(dener_world_reset(a));
  }
  ia = info_of(a);
  CHECK(ia.episode == 2 && ia.steps == 2);

  /* The copy's world from a's own config. */
  memset(&got, 0, sizeof got);
  got.struct_size = sizeof got;
  CHECK_OK(dener_world_config_get(a, &got));
  CHECK(got.integration == integration);
  if (!CHECK_OK(dener_world_create(&got, &b)) || !CHECK_OK(dener_world_create(&got, &state_only))) {
    dener_world_destroy(a);
    dener_world_destroy(b);
    return;
  }
  ib = info_of(b);
  CHECK(ib.episode == 0 && ib.rng_state != ia.rng_state); /* not a copy yet: the test can fail */

  copy_into(a, b);
  {
    double pos[2 * N_AGENTS], vel[2 * N_AGENTS], obstacles[2 * N_OBSTACLES];
    CHECK_OK(dener_world_state_get(a, pos, 2 * N_AGENTS, vel, 2 * N_AGENTS, obstacles, 2 * N_OBSTACLES));
    CHECK_OK(dener_world_state_set(state_only, pos, 2 * N_AGENTS, vel, 2 * N_AGENTS, obstacles, 2 * N_OBSTACLES));
  }
  ib = info_of(b);
  CHECK(ib.steps == ia.steps && ib.episode == ia.episode && ib.rng_state == ia.rng_state);

  /* The same further steps: bit-identical observations and rewards. */
  for (t = 10; t < 16; ++t) {
    if (!step_both(a, b, t)) break;
    if (!CHECK(same_world(a, b))) fprintf(stderr, "    step %d after the copy differs\n", t);
  }
  /* The next reset draws the same episode (positions, obstacles), and it goes on the same. */
  CHECK_OK(dener_world_reset(a));
  CHECK_OK(dener_world_reset(b));
  CHECK_OK(dener_world_reset(state_only));
  view_of(a, &va);
  CHECK(same_world(a, b));
  CHECK(info_of(b).episode == 3);
  view_of(state_only, &vs);
  /* Without the counters the next episode is another one. */
  CHECK(memcmp(va.pos, vs.pos, sizeof va.pos) != 0);
  for (t = 20; t < 45; ++t) {
    if (!step_both(a, b, t)) break;
    if (!CHECK(same_world(a, b))) fprintf(stderr, "    step %d after the reset differs\n", t);
  }
  dener_world_destroy(a);
  dener_world_destroy(b);
  dener_world_destroy(state_only);
}

/* The two orders give other trajectories from the same state: the copy test above would notice
 * a copy that lost its integration. */
static void test_integration_orders_differ(void) {
  const dener_world_config co = small_config(DENER_INTEGRATION_OPENAI);
  const dener_world_config cm = small_config(DENER_INTEGRATION_MPE2);
  dener_world *o = NULL, *m = NULL;
  view vo, vm;
  int t;
  if (!CHECK_OK(dener_world_create(&co, &o)) || !CHECK_OK(dener_world_create(&cm, &m))) {
    dener_world_destroy(o);
    return;
  }
  view_of(o, &vo);
  view_of(m, &vm);
  CHECK(memcmp(vo.pos, vm.pos, sizeof vo.pos) == 0); /* the same reset: only the steps differ */
  for (t = 0; t < 3; ++t) step_both(o, m, t);
  view_of(o, &vo);
  view_of(m, &vm);
  CHECK(memcmp(vo.pos, vm.pos, sizeof vo.pos) != 0);
  dener_world_destroy(o);
  dener_world_destroy(m);
}

#define PATTERN 0xA5

static int bytes_are(const unsigned char* p, size_t from, size_t to, unsigned char value) {
  size_t i;
  for (i = from; i < to; ++i)
    if (p[i] != value) return 0;
  return 1;
}

static void test_old_struct_sizes(void) {
  const size_t info_02 = offsetof(dener_world_info, rng_state);
  const size_t config_02 = offsetof(dener_world_config, integration);
  union {
    dener_world_info info;
    dener_world_config cfg;
    unsigned char bytes[sizeof(dener_world_info) + sizeof(dener_world_config)];
  } buf;
  dener_world_config c = small_config(DENER_INTEGRATION_OPENAI), back;
  dener_world* w = NULL;
  dener_world_info full;

  /* dener_world_info as 0.2 had it: written up to episode, not beyond. */
  CHECK(info_02 == sizeof(int64_t) * 8 && info_02 < sizeof(dener_world_info));
  if (!CHECK_OK(dener_world_create(&c, &w))) return;
  CHECK_OK(dener_world_counters_set(w, 7, 3, UINT64_C(0x0123456789ABCDEF)));
  full = info_of(w);
  memset(&buf, PATTERN, sizeof buf);
  buf.info.struct_size = (uint32_t)info_02;
  CHECK_OK(dener_world_info_get(w, &buf.info));
  CHECK(buf.info.struct_size == info_02);
  CHECK(buf.info.steps == 7 && buf.info.episode == 3 && buf.info.n_agents == N_AGENTS);
  CHECK(buf.info.n_pursuers == full.n_pursuers && buf.info.n_evaders == full.n_evaders &&
        buf.info.n_obstacles == full.n_obstacles && buf.info.action_dim == full.action_dim &&
        buf.info.obs_stride == full.obs_stride && buf.info.obs_dim_pursuer == full.obs_dim_pursuer &&
        buf.info.obs_dim_evader == full.obs_dim_evader && buf.info.n_reward_terms == full.n_reward_terms &&
        buf.info.episode_length == full.episode_length);
  CHECK(bytes_are(buf.bytes, info_02, sizeof buf, PATTERN));
  CHECK(full.rng_state == UINT64_C(0x0123456789ABCDEF) && full.struct_size == sizeof full);
  /* A size between the two is refused, nothing written. */
  memset(&buf, PATTERN, sizeof buf);
  buf.info.struct_size = (uint32_t)(info_02 + 4);
  CHECK_ERROR(dener_world_info_get(w, &buf.info), DENER_ERR_STRUCT_SIZE, "struct_size");
  CHECK(bytes_are(buf.bytes, sizeof buf.info.struct_size, sizeof buf, PATTERN));
  dener_world_destroy(w);
  w = NULL;

  /* dener_world_config as 0.2 had it: _default fills it up to w_distance ... */
  CHECK(config_02 < sizeof(dener_world_config));
  memset(&buf, PATTERN, sizeof buf);
  CHECK_OK(dener_world_config_default(&buf.cfg, config_02));
  CHECK(buf.cfg.struct_size == config_02 && buf.cfg.w_distance == 0.1);
  CHECK(bytes_are(buf.bytes, config_02, sizeof buf, PATTERN));
  /* ... and a world made from it runs with integration's default, whatever lies past its size. */
  buf.cfg.n_pursuers = 3;
  CHECK_OK(dener_world_config_validate(&buf.cfg)); /* the bytes past it (0xA5A5A5A5) are not read */
  if (!CHECK_OK(dener_world_create(&buf.cfg, &w))) return;
  memset(&back, 0, sizeof back);
  back.struct_size = sizeof back;
  CHECK_OK(dener_world_config_get(w, &back));
  CHECK(back.integration == DENER_INTEGRATION_OPENAI);
  /* config_get at 0.2's size writes up to w_distance only. */
  memset(&buf, PATTERN, sizeof buf);
  buf.cfg.struct_size = (uint32_t)config_02;
  CHECK_OK(dener_world_config_get(w, &buf.cfg));
  CHECK(buf.cfg.w_distance == 0.1 && bytes_are(buf.bytes, config_02, sizeof buf, PATTERN));
  dener_world_destroy(w);
}

static void test_integration_field(void) {
  dener_world_config c = small_config(DENER_INTEGRATION_OPENAI), back;
  dener_world* w = NULL;
  dener_config_field_info f;
  int32_t n = 0;
  CHECK(c.integration == DENER_INTEGRATION_OPENAI); /* the default */
  c.integration = -1;
  CHECK_ERROR(dener_world_config_validate(&c), DENER_ERR_INVALID_ARGUMENT, "integration");
  c.integration = 2;
  CHECK_ERROR(dener_world_create(&c, &w), DENER_ERR_INVALID_ARGUMENT, "integration");
  CHECK(w == NULL);
  c.integration = DENER_INTEGRATION_MPE2;
  if (CHECK_OK(dener_world_create(&c, &w))) {
    memset(&back, 0, sizeof back);
    back.struct_size = sizeof back;
    CHECK_OK(dener_world_config_get(w, &back));
    CHECK(back.integration == DENER_INTEGRATION_MPE2);
    dener_world_destroy(w);
  }

  /* The reflection: the last field of the world config, an enum of two names. */
  CHECK_OK(dener_config_field_count(DENER_CONFIG_WORLD, &n));
  memset(&f, 0, sizeof f);
  f.struct_size = sizeof f;
  if (!CHECK_OK(dener_config_field_info_get(DENER_CONFIG_WORLD, n - 1, &f))) return;
  CHECK(strcmp(f.name, "integration") == 0);
  CHECK(f.value_type == DENER_FIELD_ENUM && f.count == 1);
  CHECK(f.offset == offsetof(dener_world_config, integration) && f.size == sizeof c.integration);
  CHECK(f.default_value[0] == DENER_INTEGRATION_OPENAI);
  CHECK(f.n_names == 2 && strcmp(f.names[DENER_INTEGRATION_OPENAI], "openai") == 0 &&
        strcmp(f.names[DENER_INTEGRATION_MPE2], "mpe2") == 0);
}

int main(void) {
  test_counters_set_errors();
  test_copy_continues_identically(DENER_INTEGRATION_OPENAI);
  test_copy_continues_identically(DENER_INTEGRATION_MPE2);
  test_integration_orders_differ();
  test_old_struct_sizes();
  test_integration_field();
  printf("%d passed, %d failed\n", g_passed, g_failed);
  return g_failed == 0 ? 0 : 1;
}
