/*
 * test_capi.c - the C ABI of dener from plain C99.
 *
 * Calls every entry point of dener.h: the happy paths and every error path (NULL handles and
 * buffers, buffers one element short, wrong struct_size, out-of-range enums, bad counts, negative
 * sizes, NaN/Inf). For every rejected call it checks the documented status, that
 * dener_last_error() names the offending field or argument, and that the world (or every world
 * of a vecenv) is bit for bit unchanged afterwards.
 *
 * Compiled with -std=c99 -Wall -Wextra -pedantic -Werror; links only libdener (and libm).
 * The last line of the output is "N passed, M failed"; the exit status is non-zero on failure.
 */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "dener/dener.h"

/* =============================================================================================
 * Harness: tests/capi/check.h
 * =========================================================================================== */

#include "check.h"

static int close_to(double a, double b, double tol) { return fabs(a - b) <= tol; }

/* =============================================================================================
 * Snapshots: everything observable about a world, to prove a rejected call changed nothing
 * =========================================================================================== */

enum { MAX_AGENTS = 16, MAX_OBSTACLES = 8, MAX_STRIDE = 64, MAX_WORLDS = 4 };

typedef struct snapshot {
  int ok; /* every query succeeded */
  int64_t steps, episode;
  double pos[2 * MAX_AGENTS], vel[2 * MAX_AGENTS], obstacles[2 * MAX_OBSTACLES];
  double rewards[MAX_AGENTS], terms[MAX_AGENTS * DENER_TERM_COUNT], obs[MAX_AGENTS * MAX_STRIDE];
} snapshot;

static void take_snapshot(const dener_world* w, snapshot* s) {
  dener_world_info info;
  size_t na, no;
  memset(s, 0, sizeof *s);
  memset(&info, 0, sizeof info);
  info.struct_size = sizeof info;
  if (dener_world_info_get(w, &info) != DENER_OK) return;
  if (info.n_agents > MAX_AGENTS || info.n_obstacles > MAX_OBSTACLES || info.obs_stride > MAX_STRIDE) return;
  na = (size_t)info.n_agents;
  no = (size_t)info.n_obstacles;
  s->steps = info.steps;
  s->episode = info.episode;
  s->ok = dener_world_state_get(w, s->pos, 2 * na, s->vel, 2 * na, s->obstacles, 2 * no) == DENER_OK &&
          dener_world_rewards_get(w, s->rewards, na) == DENER_OK &&
          dener_world_reward_terms_get(w, s->terms, na * DENER_TERM_COUNT) == DENER_OK &&
          dener_world_observe(w, s->obs, na * (size_t)info.obs_stride) == DENER_OK;
}

/* The same physical state, observations, rewards and step count (the episode counter aside). */
static int same_state(const snapshot* a, const snapshot* b) {
  return a->ok && b->ok && a->steps == b->steps && memcmp(a->pos, b->pos, sizeof a->pos) == 0 &&
         memcmp(a->vel, b->vel, sizeof a->vel) == 0 &&
         memcmp(a->obstacles, b->obstacles, sizeof a->obstacles) == 0 &&
         memcmp(a->rewards, b->rewards, sizeof a->rewards) == 0 &&
         memcmp(a->terms, b->terms, sizeof a->terms) == 0 && memcmp(a->obs, b->obs, sizeof a->obs) == 0;
}

static int same_snapshot(const snapshot* a, const snapshot* b) { return same_state(a, b) && a->episode == b->episode; }

/* The call must fail with `code`, name `field`, and leave world w bit for bit as it was. */
#define EXPECT_REJECTED(w, call, code, field)                                                       \
  do {                                                                                              \
    snapshot before_, after_;                                                                       \
    take_snapshot((w), &before_);                                                                   \
    CHECK_ERROR(call, code, field);                                                                 \
    take_snapshot((w), &after_);                                                                    \
    check_impl(same_snapshot(&before_, &after_), "world unchanged after " #call, __FILE__, __LINE__); \
  } while (0)

typedef struct vec_snapshot {
  int n;
  snapshot worlds[MAX_WORLDS];
} vec_snapshot;

static void take_vec_snapshot(dener_vecenv* env, vec_snapshot* s) {
  dener_world_info info;
  int32_t b, n_worlds = 0;
  memset(&info, 0, sizeof info);
  info.struct_size = sizeof info;
  s->n = -1;
  if (dener_vecenv_info_get(env, &info, &n_worlds) != DENER_OK || n_worlds > MAX_WORLDS) return;
  s->n = n_worlds;
  for (b = 0; b < n_worlds; ++b) {
    dener_world* w = NULL;
    if (dener_vecenv_world_get(env, b, &w) != DENER_OK) {
      s->n = -1;
      return;
    }
    take_snapshot(w, &s->worlds[b]);
  }
}

static int same_vec_snapshot(const vec_snapshot* a, const vec_snapshot* b) {
  int i;
  if (a->n <= 0 || a->n != b->n) return 0;
  for (i = 0; i < a->n; ++i)
    if (!same_snapshot(&a->worlds[i], &b->worlds[i])) return 0;
  return 1;
}

/* The call must fail with `code`, name `field`, and leave every world of env unchanged. */
#define EXPECT_VEC_REJECTED(env, call, code, field)                                                  \
  do {                                                                                               \
    vec_snapshot before_, after_;                                                                    \
    take_vec_snapshot((env), &before_);                                                              \
    CHECK_ERROR(call, code, field);                                                                  \
    take_vec_snapshot((env), &after_);                                                               \
    check_impl(same_vec_snapshot(&before_, &after_), "vecenv unchanged after " #call, __FILE__, __LINE__); \
  } while (0)

/* =============================================================================================
 * Fixtures
 * =========================================================================================== */

static dener_world_config default_config(void) {
  dener_world_config c;
  memset(&c, 0, sizeof c);
  if (dener_world_config_default(&c, sizeof c) != DENER_OK) {
    fprintf(stderr, "dener_world_config_default failed: %s\n", dener_last_error());
    ++g_failed;
  }
  return c;
}

static dener_world_info world_info(const dener_world* w) {
  dener_world_info info;
  memset(&info, 0, sizeof info);
  info.struct_size = sizeof info;
  if (dener_world_info_get(w, &info) != DENER_OK) {
    fprintf(stderr, "dener_world_info_get failed: %s\n", dener_last_error());
    ++g_failed;
  }
  return info;
}

/* A deterministic, non-trivial action pattern in [-1, 1] for step t. */
static void fill_actions(double* u, size_t n, int t) {
  size_t i;
  for (i = 0; i < n; ++i) u[i] = sin(0.7 * (double)i + 0.3 * (double)t + 0.1);
}

/* A world with the default config (3 pursuers, 1 evader, 2 obstacles), stepped a few times so
 * that velocities and rewards are non-zero. */
static dener_world* make_stepped_world(uint64_t seed, int steps) {
  dener_world_config c = default_config();
  dener_world* w = NULL;
  double u[2 * MAX_AGENTS];
  int t;
  c.seed = seed;
  if (dener_world_create(&c, &w) != DENER_OK) {
    fprintf(stderr, "dener_world_create failed: %s\n", dener_last_error());
    ++g_failed;
    return NULL;
  }
  for (t = 0; t < steps; ++t) {
    fill_actions(u, 8, t);
    if (dener_world_step(w, u, 8) != DENER_OK) ++g_failed;
  }
  return w;
}

/* The name of the first field where a and b differ (byte for byte), or NULL if they are equal.
 * The fields come from the library's reflection, so a field added to dener.h is compared too. */
static const char* config_diff(const dener_world_config* a, const dener_world_config* b) {
  int32_t n = 0, i;
  if (a->struct_size != b->struct_size) return "struct_size";
  if (dener_config_field_count(DENER_CONFIG_WORLD, &n) != DENER_OK || n < 30) return "(reflection failed)";
  for (i = 0; i < n; ++i) {
    dener_config_field_info f;
    f.struct_size = sizeof f;
    if (dener_config_field_info_get(DENER_CONFIG_WORLD, i, &f) != DENER_OK) return "(reflection failed)";
    if (f.offset + f.size > sizeof *a) return "(a field beyond the struct)";
    if (memcmp((const char*)a + f.offset, (const char*)b + f.offset, f.size) != 0) return f.name;
  }
  return NULL;
}

static int all_bytes(const void* p, size_t n, unsigned char value) {
  const unsigned char* b = (const unsigned char*)p;
  size_t i;
  for (i = 0; i < n; ++i)
    if (b[i] != value) return 0;
  return 1;
}

static const double kSentinel = -12345.678;

/* =============================================================================================
 * Versions, status names, last error
 * =========================================================================================== */

static void test_versions(void) {
  char expect[32];
  /* Nothing has failed yet on this thread. */
  CHECK(dener_last_error() != NULL && dener_last_error()[0] == '\0');
  CHECK(dener_abi_version() == DENER_ABI_VERSION);
  CHECK(dener_version() != NULL && strcmp(dener_version(), DENER_VERSION) == 0);
  snprintf(expect, sizeof expect, "%d.%d.%d", DENER_VERSION_MAJOR, DENER_VERSION_MINOR, DENER_VERSION_PATCH);
  CHECK(strcmp(expect, DENER_VERSION) == 0);
}

static void test_status_names(void) {
  static const struct {
    dener_status code;
    const char* name;
  } k[] = {
      {DENER_OK, "DENER_OK"},
      {DENER_ERR_INVALID_ARGUMENT, "DENER_ERR_INVALID_ARGUMENT"},
      {DENER_ERR_NULL_POINTER, "DENER_ERR_NULL_POINTER"},
      {DENER_ERR_BUFFER_TOO_SMALL, "DENER_ERR_BUFFER_TOO_SMALL"},
      {DENER_ERR_STRUCT_SIZE, "DENER_ERR_STRUCT_SIZE"},
      {DENER_ERR_OUT_OF_MEMORY, "DENER_ERR_OUT_OF_MEMORY"},
      {DENER_ERR_IO, "DENER_ERR_IO"},
      {DENER_ERR_FORMAT, "DENER_ERR_FORMAT"},
      {DENER_ERR_STATE, "DENER_ERR_STATE"},
      {DENER_ERR_INTERNAL, "DENER_ERR_INTERNAL"},
  };
  static const dener_status unknown[] = {1, 7, -10, -100, INT32_MIN, INT32_MAX};
  size_t i;
  for (i = 0; i < sizeof k / sizeof k[0]; ++i) {
    const char* got = dener_status_name(k[i].code);
    if (!CHECK(got != NULL && strcmp(got, k[i].name) == 0))
      fprintf(stderr, "    dener_status_name(%d) = \"%s\", want \"%s\"\n", (int)k[i].code, got ? got : "(null)",
              k[i].name);
  }
  for (i = 0; i < sizeof unknown / sizeof unknown[0]; ++i) {
    const char* got = dener_status_name(unknown[i]);
    CHECK(got != NULL && got[0] != '\0');
  }
}

/* =============================================================================================
 * dener_world_config_default, dener_vecenv_config_default
 * =========================================================================================== */

static void test_config_default(void) {
  dener_world_config c;
  struct {
    dener_world_config c;
    unsigned char tail[16];
  } big;
  const size_t bad_sizes[] = {0, sizeof(dener_world_config) - 1, sizeof(dener_world_config) + 8};
  size_t i;

  memset(&c, 0x5A, sizeof c);
  CHECK_OK(dener_world_config_default(&c, sizeof c));
  CHECK(c.struct_size == sizeof c);
  /* The defaults the header documents. */
  CHECK(c.n_pursuers == 3);
  CHECK(c.n_evaders == 1);
  CHECK(c.n_obstacles == 2);
  CHECK(c.arena_half_size == 1.0);
  CHECK(c.pursuer_radius == 0.075);
  CHECK(c.pursuer_accel == 3.0);
  CHECK(c.pursuer_max_speed == 1.0);
  CHECK(c.evader_radius == 0.05);
  CHECK(c.evader_accel == 4.0);
  CHECK(c.evader_max_speed == 1.3);
  CHECK(c.obstacle_radius == 0.2);
  CHECK(c.dt == 0.1);
  CHECK(c.damping == 0.25);
  CHECK(c.mass == 1.0);
  CHECK(c.contact_force == 100.0);
  CHECK(c.contact_margin == 1e-3);
  CHECK(c.episode_length == 25);
  CHECK(c.obs_mode == DENER_OBS_MPE);
  CHECK(c.local_k_obstacles == 3);
  CHECK(c.local_k_agents == 2);
  CHECK(c.sensing_range == 1.0);
  CHECK(c.seed == 0);
  CHECK(c.reward_mode == DENER_REWARD_DENER);
  CHECK(c.protocol == DENER_PROTOCOL_KNN);
  CHECK(c.d_cr == 1.0);
  CHECK(c.knn_k == 2);
  CHECK(c.hops == 3);
  CHECK(c.np_semantics == DENER_NP_WALKS);
  CHECK(c.np_weights[0] == 1.0 && c.np_weights[1] == 0.7 && c.np_weights[2] == 0.4);
  CHECK(c.bound_form == DENER_BOUND_EXP);
  CHECK(c.bound_cap == 10.0);
  CHECK(c.w_collision == 1.0);
  CHECK(c.w_capture == 10.0);
  CHECK(c.capture_mode == DENER_CAPTURE_SHARED);
  CHECK(c.w_distance == 0.1);
  CHECK(c.integration == DENER_INTEGRATION_OPENAI);
  CHECK_OK(dener_world_config_validate(&c));

  /* Errors: nothing is written into the caller's struct. */
  CHECK_ERROR(dener_world_config_default(NULL, sizeof c), DENER_ERR_NULL_POINTER, "cfg");
  for (i = 0; i < sizeof bad_sizes / sizeof bad_sizes[0]; ++i) {
    memset(&big, 0x5A, sizeof big);
    CHECK_ERROR(dener_world_config_default(&big.c, bad_sizes[i]), DENER_ERR_STRUCT_SIZE, "struct_size");
    CHECK(all_bytes(&big, sizeof big, 0x5A));
  }
}

static void test_vecenv_config_default(void) {
  dener_vecenv_config v;
  struct {
    dener_vecenv_config v;
    unsigned char tail[16];
  } big;
  const size_t bad_sizes[] = {0, sizeof(dener_vecenv_config) - 1, sizeof(dener_vecenv_config) + 8};
  size_t i;

  memset(&v, 0x5A, sizeof v);
  CHECK_OK(dener_vecenv_config_default(&v, sizeof v));
  CHECK(v.struct_size == sizeof v);
  CHECK(v.n_worlds == 1);
  CHECK(v.n_threads == 0);
  CHECK(v.auto_reset == 1);

  CHECK_ERROR(dener_vecenv_config_default(NULL, sizeof v), DENER_ERR_NULL_POINTER, "cfg");
  for (i = 0; i < sizeof bad_sizes / sizeof bad_sizes[0]; ++i) {
    memset(&big, 0x5A, sizeof big);
    CHECK_ERROR(dener_vecenv_config_default(&big.v, bad_sizes[i]), DENER_ERR_STRUCT_SIZE, "struct_size");
    CHECK(all_bytes(&big, sizeof big, 0x5A));
  }
}

/* =============================================================================================
 * dener_world_config_validate (and the same configs through the two create calls)
 * =========================================================================================== */

static char g_handle_sentinel;

/* A bad config is rejected by validate, by dener_world_create (setting *out to NULL) and by
 * dener_vecenv_create, each with `code` and a message naming `field`. */
static void check_bad_config(const dener_world_config* c, dener_status code, const char* field, const char* what,
                             int line) {
  char label[256];
  dener_world* w = (dener_world*)(void*)&g_handle_sentinel;
  dener_vecenv* v = (dener_vecenv*)(void*)&g_handle_sentinel;
  dener_vecenv_config vc;
  memset(&vc, 0, sizeof vc);
  dener_vecenv_config_default(&vc, sizeof vc);

  snprintf(label, sizeof label, "dener_world_config_validate after %s", what);
  check_error_impl(dener_world_config_validate(c), code, field, label, __FILE__, line);
  snprintf(label, sizeof label, "dener_world_create after %s", what);
  check_error_impl(dener_world_create(c, &w), code, field, label, __FILE__, line);
  snprintf(label, sizeof label, "dener_world_create sets *out = NULL after %s", what);
  check_impl(w == NULL, label, __FILE__, line);
  if (w != NULL && w != (dener_world*)(void*)&g_handle_sentinel) dener_world_destroy(w);
  snprintf(label, sizeof label, "dener_vecenv_create after %s", what);
  check_error_impl(dener_vecenv_create(c, &vc, &v), code, field, label, __FILE__, line);
  snprintf(label, sizeof label, "dener_vecenv_create sets *out = NULL after %s", what);
  check_impl(v == NULL, label, __FILE__, line);
  if (v != NULL && v != (dener_vecenv*)(void*)&g_handle_sentinel) dener_vecenv_destroy(v);
}

#define BAD_CONFIG(code, field, stmt)                          \
  do {                                                         \
    dener_world_config c_ = base;                              \
    stmt;                                                      \
    check_bad_config(&c_, (code), (field), #stmt, __LINE__);   \
  } while (0)

#define BAD_FIELD(field, stmt) BAD_CONFIG(DENER_ERR_INVALID_ARGUMENT, field, stmt)

static void test_config_validate(void) {
  const dener_world_config base = default_config();
  struct {
    dener_world_config c;
    unsigned char tail[16];
  } big;
  dener_world_config ok;

  CHECK_OK(dener_world_config_validate(&base));
  CHECK_ERROR(dener_world_config_validate(NULL), DENER_ERR_NULL_POINTER, "world config");

  /* The documented inclusive bounds are accepted. */
  ok = base;
  ok.n_pursuers = 10000;
  ok.n_evaders = 10000;
  ok.n_obstacles = 0;
  ok.damping = 1.0;
  ok.pursuer_accel = 0.0;
  ok.contact_force = 0.0;
  ok.local_k_obstacles = 0;
  ok.local_k_agents = 0;
  ok.hops = 1;
  ok.bound_cap = 0.0;
  CHECK_OK(dener_world_config_validate(&ok));
  ok = base; /* the physics' bounds, inclusive */
  ok.pursuer_accel = ok.evader_accel = 1e6;
  ok.pursuer_max_speed = ok.evader_max_speed = 1e6;
  ok.arena_half_size = ok.pursuer_radius = ok.evader_radius = ok.obstacle_radius = 1e6;
  ok.dt = 1e3;
  ok.mass = 1e-6;
  ok.contact_force = 1e9;
  ok.contact_margin = 1e-9;
  CHECK_OK(dener_world_config_validate(&ok));
  ok.mass = 1e6;
  ok.contact_margin = 1e6;
  CHECK_OK(dener_world_config_validate(&ok));
  ok = base;
  ok.obs_mode = DENER_OBS_LOCAL;
  ok.reward_mode = DENER_REWARD_MPE;
  ok.protocol = DENER_PROTOCOL_NONE;
  ok.np_semantics = DENER_NP_SHORTEST;
  ok.bound_form = DENER_BOUND_MPE_SCALED;
  ok.capture_mode = DENER_CAPTURE_INDIVIDUAL;
  ok.w_collision = -2.0; /* weights only need to be finite */
  CHECK_OK(dener_world_config_validate(&ok));

  /* struct_size */
  BAD_CONFIG(DENER_ERR_STRUCT_SIZE, "struct_size", c_.struct_size = 0);
  BAD_CONFIG(DENER_ERR_STRUCT_SIZE, "struct_size", c_.struct_size = sizeof(dener_world_config) - 1);
  memset(&big, 0, sizeof big);
  big.c = base;
  big.c.struct_size = sizeof(dener_world_config) + 8;
  check_bad_config(&big.c, DENER_ERR_STRUCT_SIZE, "struct_size", "struct_size = sizeof + 8", __LINE__);

  /* Population */
  BAD_FIELD("n_pursuers", c_.n_pursuers = 0);
  BAD_FIELD("n_pursuers", c_.n_pursuers = -1);
  BAD_FIELD("n_pursuers", c_.n_pursuers = 10001);
  BAD_FIELD("n_evaders", c_.n_evaders = 0);
  BAD_FIELD("n_evaders", c_.n_evaders = 10001);
  BAD_FIELD("n_obstacles", c_.n_obstacles = -1);
  BAD_FIELD("n_obstacles", c_.n_obstacles = 10001);

  /* Arena and bodies */
  BAD_FIELD("arena_half_size", c_.arena_half_size = -1.0);
  BAD_FIELD("arena_half_size", c_.arena_half_size = 0.0);
  BAD_FIELD("arena_half_size", c_.arena_half_size = NAN);
  BAD_FIELD("arena_half_size", c_.arena_half_size = INFINITY);
  BAD_FIELD("pursuer_radius", c_.pursuer_radius = -0.075);
  BAD_FIELD("pursuer_radius", c_.pursuer_radius = 0.0);
  BAD_FIELD("evader_radius", c_.evader_radius = -0.05);
  BAD_FIELD("obstacle_radius", c_.obstacle_radius = -0.2);
  BAD_FIELD("obstacle_radius", c_.obstacle_radius = NAN);
  BAD_FIELD("pursuer_accel", c_.pursuer_accel = -3.0);
  BAD_FIELD("evader_accel", c_.evader_accel = NAN);
  BAD_FIELD("pursuer_max_speed", c_.pursuer_max_speed = 0.0);
  BAD_FIELD("evader_max_speed", c_.evader_max_speed = -INFINITY);

  /* Physics */
  BAD_FIELD("dt", c_.dt = 0.0);
  BAD_FIELD("damping", c_.damping = -0.1);
  BAD_FIELD("damping", c_.damping = 1.5);
  BAD_FIELD("mass", c_.mass = 0.0);
  BAD_FIELD("contact_force", c_.contact_force = -100.0);
  BAD_FIELD("contact_margin", c_.contact_margin = 0.0);
  /* The physics is bounded so that no valid config can overflow a step (issue 12's finds). */
  BAD_FIELD("pursuer_accel", c_.pursuer_accel = 1e308);
  BAD_FIELD("evader_accel", c_.evader_accel = 2e6);
  BAD_FIELD("mass", c_.mass = 1e-310);
  BAD_FIELD("mass", c_.mass = 1e7);
  BAD_FIELD("dt", c_.dt = 1e4);
  BAD_FIELD("pursuer_max_speed", c_.pursuer_max_speed = 1e300);
  BAD_FIELD("arena_half_size", c_.arena_half_size = 1e7);
  BAD_FIELD("obstacle_radius", c_.obstacle_radius = 1e7);
  BAD_FIELD("contact_force", c_.contact_force = 1e10);
  BAD_FIELD("contact_margin", c_.contact_margin = 1e-10);
  BAD_FIELD("episode_length", c_.episode_length = 0);

  /* Observation */
  BAD_FIELD("obs_mode", c_.obs_mode = -1);
  BAD_FIELD("obs_mode", c_.obs_mode = 2);
  BAD_FIELD("local_k_obstacles", c_.local_k_obstacles = -1);
  BAD_FIELD("local_k_agents", c_.local_k_agents = -1);
  BAD_FIELD("sensing_range", c_.sensing_range = 0.0);
  BAD_FIELD("sensing_range", c_.sensing_range = INFINITY);

  /* Reward and network */
  BAD_FIELD("reward_mode", c_.reward_mode = -1);
  BAD_FIELD("reward_mode", c_.reward_mode = 2);
  BAD_FIELD("protocol", c_.protocol = -1);
  BAD_FIELD("protocol", c_.protocol = 3);
  BAD_FIELD("d_cr", c_.d_cr = -1.0);
  BAD_FIELD("knn_k", c_.knn_k = 0);
  BAD_FIELD("hops", c_.hops = 0);
  BAD_FIELD("hops", c_.hops = 4);
  BAD_FIELD("np_semantics", c_.np_semantics = -1);
  BAD_FIELD("np_semantics", c_.np_semantics = 2);
  BAD_FIELD("np_weights", c_.np_weights[0] = NAN);
  BAD_FIELD("np_weights", c_.np_weights[2] = INFINITY);
  BAD_FIELD("bound_form", c_.bound_form = -1);
  BAD_FIELD("bound_form", c_.bound_form = 2);
  BAD_FIELD("bound_cap", c_.bound_cap = -1.0);
  BAD_FIELD("w_collision", c_.w_collision = NAN);
  BAD_FIELD("w_capture", c_.w_capture = INFINITY);
  BAD_FIELD("capture_mode", c_.capture_mode = -1);
  BAD_FIELD("capture_mode", c_.capture_mode = 2);
  BAD_FIELD("w_distance", c_.w_distance = -INFINITY);
  BAD_FIELD("integration", c_.integration = -1);
  BAD_FIELD("integration", c_.integration = 2);
  /* Bounded so that no reward can overflow (issue 12: a weight of 1e308 made rewards Inf). */
  BAD_FIELD("np_weights", c_.np_weights[1] = -2e6);
  BAD_FIELD("bound_cap", c_.bound_cap = 1e300);
  BAD_FIELD("w_collision", c_.w_collision = 1e308);
  BAD_FIELD("w_capture", c_.w_capture = -1e7);
  BAD_FIELD("w_distance", c_.w_distance = 2e6);
}

/* =============================================================================================
 * dener_world_create, dener_world_destroy, dener_world_config_get
 * =========================================================================================== */

static void test_world_create(void) {
  dener_world_config c = default_config();
  dener_world* a = NULL;
  dener_world* b = (dener_world*)(void*)&g_handle_sentinel;
  snapshot sa, sb;

  CHECK_ERROR(dener_world_create(NULL, &b), DENER_ERR_NULL_POINTER, "world config");
  CHECK(b == NULL);
  CHECK_ERROR(dener_world_create(&c, NULL), DENER_ERR_NULL_POINTER, "out");

  c.seed = 99;
  CHECK_OK(dener_world_create(&c, &a));
  CHECK_OK(dener_world_create(&c, &b));
  CHECK(a != NULL && b != NULL && a != b);
  /* Same seed and config: the same first episode, bit for bit. */
  take_snapshot(a, &sa);
  take_snapshot(b, &sb);
  CHECK(same_snapshot(&sa, &sb));
  dener_world_destroy(a);
  dener_world_destroy(b);
}

static void test_world_get_config(void) {
  dener_world_config c = default_config(), got;
  dener_world* w = NULL;
  const char* diff;
  struct {
    dener_world_config c;
    unsigned char tail[16];
  } big;

  /* Non-default values everywhere, to prove every field round-trips. */
  c.n_pursuers = 5;
  c.n_evaders = 2;
  c.n_obstacles = 3;
  c.arena_half_size = 1.5;
  c.pursuer_radius = 0.08;
  c.pursuer_accel = 2.5;
  c.pursuer_max_speed = 0.9;
  c.evader_radius = 0.06;
  c.evader_accel = 3.5;
  c.evader_max_speed = 1.2;
  c.obstacle_radius = 0.15;
  c.dt = 0.05;
  c.damping = 0.3;
  c.mass = 1.5;
  c.contact_force = 90.0;
  c.contact_margin = 2e-3;
  c.episode_length = 40;
  c.obs_mode = DENER_OBS_LOCAL;
  c.local_k_obstacles = 2;
  c.local_k_agents = 3;
  c.sensing_range = 0.75;
  c.seed = 0x0123456789ABCDEFull;
  c.reward_mode = DENER_REWARD_MPE;
  c.protocol = DENER_PROTOCOL_CR;
  c.d_cr = 0.6;
  c.knn_k = 3;
  c.hops = 2;
  c.np_semantics = DENER_NP_SHORTEST;
  c.np_weights[0] = 0.9;
  c.np_weights[1] = 0.6;
  c.np_weights[2] = 0.3;
  c.bound_form = DENER_BOUND_MPE_SCALED;
  c.bound_cap = 8.0;
  c.w_collision = 2.0;
  c.w_capture = 12.0;
  c.capture_mode = DENER_CAPTURE_INDIVIDUAL;
  c.w_distance = 0.2;
  if (!CHECK_OK(dener_world_create(&c, &w))) return;

  memset(&got, 0, sizeof got);
  got.struct_size = sizeof got;
  CHECK_OK(dener_world_config_get(w, &got));
  diff = config_diff(&c, &got);
  if (!CHECK(diff == NULL)) fprintf(stderr, "    get_config differs in field %s\n", diff);

  EXPECT_REJECTED(w, dener_world_config_get(NULL, &got), DENER_ERR_NULL_POINTER, "world");
  EXPECT_REJECTED(w, dener_world_config_get(w, NULL), DENER_ERR_NULL_POINTER, "cfg");
  got.struct_size = 0;
  EXPECT_REJECTED(w, dener_world_config_get(w, &got), DENER_ERR_STRUCT_SIZE, "struct_size");
  got.struct_size = sizeof got - 1;
  EXPECT_REJECTED(w, dener_world_config_get(w, &got), DENER_ERR_STRUCT_SIZE, "struct_size");
  memset(&big, 0x5A, sizeof big);
  big.c.struct_size = sizeof big.c + 8;
  EXPECT_REJECTED(w, dener_world_config_get(w, &big.c), DENER_ERR_STRUCT_SIZE, "struct_size");
  CHECK(all_bytes(big.tail, sizeof big.tail, 0x5A));
  dener_world_destroy(w);
}

/* =============================================================================================
 * dener_world_info_get
 * =========================================================================================== */

static void test_world_info(void) {
  dener_world_config c = default_config();
  dener_world* w = NULL;
  dener_world_info info;
  struct {
    dener_world_info i;
    unsigned char tail[16];
  } big;
  double u[2 * 10];

  c.n_pursuers = 6;
  c.n_evaders = 2;
  c.n_obstacles = 3;
  c.episode_length = 30;
  if (!CHECK_OK(dener_world_create(&c, &w))) return;
  memset(&info, 0, sizeof info);
  info.struct_size = sizeof info;
  CHECK_OK(dener_world_info_get(w, &info));
  CHECK(info.struct_size == sizeof info);
  CHECK(info.n_agents == 8 && info.n_pursuers == 6 && info.n_evaders == 2 && info.n_obstacles == 3);
  CHECK(info.action_dim == 2);
  CHECK(info.obs_dim_pursuer == 4 + 2 * 3 + 2 * (8 - 1) + 2 * 2); /* 4 + 2M + 2(A-1) + 2E */
  CHECK(info.obs_dim_evader == info.obs_dim_pursuer - 2);
  CHECK(info.obs_stride == info.obs_dim_pursuer);
  CHECK(info.n_reward_terms == DENER_TERM_COUNT);
  CHECK(info.episode_length == 30);
  CHECK(info.steps == 0 && info.episode == 0);
  fill_actions(u, 16, 0);
  CHECK_OK(dener_world_step(w, u, 16));
  CHECK_OK(dener_world_step(w, u, 16));
  info = world_info(w);
  CHECK(info.steps == 2 && info.episode == 0);

  EXPECT_REJECTED(w, dener_world_info_get(NULL, &info), DENER_ERR_NULL_POINTER, "world");
  EXPECT_REJECTED(w, dener_world_info_get(w, NULL), DENER_ERR_NULL_POINTER, "info");
  info.struct_size = 0;
  EXPECT_REJECTED(w, dener_world_info_get(w, &info), DENER_ERR_STRUCT_SIZE, "struct_size");
  info.struct_size = sizeof info - 1;
  EXPECT_REJECTED(w, dener_world_info_get(w, &info), DENER_ERR_STRUCT_SIZE, "struct_size");
  memset(&big, 0x5A, sizeof big);
  big.i.struct_size = sizeof big.i + 8;
  EXPECT_REJECTED(w, dener_world_info_get(w, &big.i), DENER_ERR_STRUCT_SIZE, "struct_size");
  CHECK(all_bytes(big.tail, sizeof big.tail, 0x5A));
  dener_world_destroy(w);
}

/* =============================================================================================
 * dener_world_step
 * =========================================================================================== */

static void test_world_step(void) {
  dener_world* w = make_stepped_world(3, 3);
  double u[8], pos0[8], pos1[8];
  dener_world_info info;
  if (!CHECK(w != NULL)) return;

  info = world_info(w);
  CHECK(info.steps == 3);
  CHECK_OK(dener_world_state_get(w, pos0, 8, NULL, 0, NULL, 0));
  fill_actions(u, 8, 3);
  CHECK_OK(dener_world_step(w, u, 8));
  CHECK_OK(dener_world_state_get(w, pos1, 8, NULL, 0, NULL, 0));
  CHECK(memcmp(pos0, pos1, sizeof pos0) != 0);
  CHECK(world_info(w).steps == 4);
  /* MPE does not clip u: any finite value is accepted. */
  u[0] = 1e6;
  u[7] = -1e6;
  CHECK_OK(dener_world_step(w, u, 8));

  fill_actions(u, 8, 7);
  EXPECT_REJECTED(w, dener_world_step(NULL, u, 8), DENER_ERR_NULL_POINTER, "world");
  EXPECT_REJECTED(w, dener_world_step(w, NULL, 8), DENER_ERR_NULL_POINTER, "actions");
  EXPECT_REJECTED(w, dener_world_step(w, u, 7), DENER_ERR_BUFFER_TOO_SMALL, "actions");
  EXPECT_REJECTED(w, dener_world_step(w, u, 0), DENER_ERR_BUFFER_TOO_SMALL, "actions");
  u[0] = NAN;
  EXPECT_REJECTED(w, dener_world_step(w, u, 8), DENER_ERR_INVALID_ARGUMENT, "actions");
  u[0] = 0.5;
  u[7] = INFINITY;
  EXPECT_REJECTED(w, dener_world_step(w, u, 8), DENER_ERR_INVALID_ARGUMENT, "actions");
  u[7] = 0.5;
  u[3] = -INFINITY;
  EXPECT_REJECTED(w, dener_world_step(w, u, 8), DENER_ERR_INVALID_ARGUMENT, "actions");
  dener_world_destroy(w);
}

/* =============================================================================================
 * dener_world_observe, dener_world_obs_dim_get
 * =========================================================================================== */

/* simple_tag's layout as dener.h documents it, from the world's state. Returns the size. */
static int32_t expected_mpe_obs(int32_t a, int32_t np, int32_t na, int32_t no, const double* pos, const double* vel,
                                const double* obst, double* out) {
  int32_t k = 0, j;
  out[k++] = vel[2 * a];
  out[k++] = vel[2 * a + 1];
  out[k++] = pos[2 * a];
  out[k++] = pos[2 * a + 1];
  for (j = 0; j < no; ++j) {
    out[k++] = obst[2 * j] - pos[2 * a];
    out[k++] = obst[2 * j + 1] - pos[2 * a + 1];
  }
  for (j = 0; j < na; ++j) {
    if (j == a) continue;
    out[k++] = pos[2 * j] - pos[2 * a];
    out[k++] = pos[2 * j + 1] - pos[2 * a + 1];
  }
  for (j = np; j < na; ++j) {
    if (j == a) continue;
    out[k++] = vel[2 * j];
    out[k++] = vel[2 * j + 1];
  }
  return k;
}

static void test_world_observe_mpe(void) {
  dener_world_config c = default_config();
  dener_world* w = NULL;
  dener_world_info info;
  double u[2 * MAX_AGENTS], pos[2 * MAX_AGENTS], vel[2 * MAX_AGENTS], obst[2 * MAX_OBSTACLES];
  double obs[MAX_AGENTS * MAX_STRIDE + 1], expect[MAX_STRIDE];
  size_t n_obs;
  int32_t a, k, dim;
  int layout_ok = 1, dims_ok = 1;

  c.n_pursuers = 5;
  c.n_evaders = 2;
  c.n_obstacles = 3;
  c.seed = 5;
  if (!CHECK_OK(dener_world_create(&c, &w))) return;
  info = world_info(w);
  fill_actions(u, 14, 0);
  CHECK_OK(dener_world_step(w, u, 14));
  CHECK_OK(dener_world_state_get(w, pos, 14, vel, 14, obst, 6));

  n_obs = (size_t)info.n_agents * (size_t)info.obs_stride;
  obs[n_obs] = kSentinel;
  CHECK_OK(dener_world_observe(w, obs, n_obs));
  CHECK(obs[n_obs] == kSentinel);
  for (a = 0; a < info.n_agents; ++a) {
    const double* row = obs + (size_t)a * (size_t)info.obs_stride;
    const int32_t want_dim = a < info.n_pursuers ? info.obs_dim_pursuer : info.obs_dim_evader;
    const int32_t n = expected_mpe_obs(a, 5, 7, 3, pos, vel, obst, expect);
    dim = -1;
    if (dener_world_obs_dim_get(w, a, &dim) != DENER_OK || dim != want_dim || dim != n) dims_ok = 0;
    for (k = 0; k < n; ++k)
      if (!close_to(row[k], expect[k], 1e-12)) layout_ok = 0;
    for (k = n; k < info.obs_stride; ++k)
      if (row[k] != 0.0) layout_ok = 0; /* zero padding of evader rows */
  }
  CHECK(dims_ok);
  CHECK(layout_ok);

  /* Errors */
  EXPECT_REJECTED(w, dener_world_observe(NULL, obs, n_obs), DENER_ERR_NULL_POINTER, "world");
  EXPECT_REJECTED(w, dener_world_observe(w, NULL, n_obs), DENER_ERR_NULL_POINTER, "obs");
  obs[n_obs - 1] = kSentinel;
  EXPECT_REJECTED(w, dener_world_observe(w, obs, n_obs - 1), DENER_ERR_BUFFER_TOO_SMALL, "obs");
  CHECK(obs[n_obs - 1] == kSentinel); /* never an overrun */

  dim = -7;
  EXPECT_REJECTED(w, dener_world_obs_dim_get(NULL, 0, &dim), DENER_ERR_NULL_POINTER, "world");
  EXPECT_REJECTED(w, dener_world_obs_dim_get(w, 0, NULL), DENER_ERR_NULL_POINTER, "dim");
  EXPECT_REJECTED(w, dener_world_obs_dim_get(w, -1, &dim), DENER_ERR_INVALID_ARGUMENT, "agent");
  EXPECT_REJECTED(w, dener_world_obs_dim_get(w, info.n_agents, &dim), DENER_ERR_INVALID_ARGUMENT, "agent");
  EXPECT_REJECTED(w, dener_world_obs_dim_get(w, INT32_MIN, &dim), DENER_ERR_INVALID_ARGUMENT, "agent");
  CHECK(dim == -7);
  dener_world_destroy(w);
}

/* DENER_OBS_LOCAL on a hand-made state whose every slot can be worked out by hand. */
static void test_world_observe_local(void) {
  dener_world_config c = default_config();
  dener_world* w = NULL;
  dener_world_info info;
  /* Pursuers P0 (0,0), P1 (0.5,0), P2 (3,3); evader E (0,0.6). Obstacles (0,-0.3), (2,2). */
  const double pos[8] = {0.0, 0.0, 0.5, 0.0, 3.0, 3.0, 0.0, 0.6};
  const double vel[8] = {0.3, 0.4, 0.0, 0.0, 0.0, 0.0, 0.1, -0.2};
  const double obst[4] = {0.0, -0.3, 2.0, 2.0};
  double obs[4 * 24];
  double want_p0[24], want_e[24], want_p2[24];
  int32_t a, dim;
  int k, ok_p0 = 1, ok_e = 1, ok_p2 = 1, dims_ok = 1;

  c.obs_mode = DENER_OBS_LOCAL;
  c.local_k_obstacles = 3;
  c.local_k_agents = 2;
  c.sensing_range = 1.0;
  if (!CHECK_OK(dener_world_create(&c, &w))) return;
  info = world_info(w);
  CHECK(info.obs_stride == 4 + 3 * 3 + 3 * 2 + 5);
  CHECK(info.obs_dim_pursuer == 24 && info.obs_dim_evader == 24);
  for (a = 0; a < info.n_agents; ++a)
    if (dener_world_obs_dim_get(w, a, &dim) != DENER_OK || dim != 24) dims_ok = 0;
  CHECK(dims_ok);
  CHECK_OK(dener_world_state_set(w, pos, 8, vel, 8, obst, 4));
  CHECK_OK(dener_world_observe(w, obs, sizeof obs / sizeof obs[0]));

  memset(want_p0, 0, sizeof want_p0);
  memset(want_e, 0, sizeof want_e);
  memset(want_p2, 0, sizeof want_p2);
  /* P0: own vel, pos; obstacle (0,-0.3) visible; teammate P1 visible; target E visible. */
  want_p0[0] = 0.3, want_p0[1] = 0.4, want_p0[2] = 0.0, want_p0[3] = 0.0;
  want_p0[4] = obst[0] - pos[0], want_p0[5] = obst[1] - pos[1], want_p0[6] = 1.0;
  want_p0[13] = pos[2] - pos[0], want_p0[14] = pos[3] - pos[1], want_p0[15] = 1.0;
  want_p0[19] = pos[6] - pos[0], want_p0[20] = pos[7] - pos[1], want_p0[21] = 0.1, want_p0[22] = -0.2,
  want_p0[23] = 1.0;
  /* E: obstacle (0,-0.3) at 0.9; pursuers P0 (0.6) then P1 (0.78); target P0. */
  want_e[0] = 0.1, want_e[1] = -0.2, want_e[2] = 0.0, want_e[3] = 0.6;
  want_e[4] = obst[0] - pos[6], want_e[5] = obst[1] - pos[7], want_e[6] = 1.0;
  want_e[13] = pos[0] - pos[6], want_e[14] = pos[1] - pos[7], want_e[15] = 1.0;
  want_e[16] = pos[2] - pos[6], want_e[17] = pos[3] - pos[7], want_e[18] = 1.0;
  want_e[19] = pos[0] - pos[6], want_e[20] = pos[1] - pos[7], want_e[21] = 0.3, want_e[22] = 0.4, want_e[23] = 1.0;
  /* P2 at (3,3) sees nothing: only its own velocity and position. */
  want_p2[2] = 3.0, want_p2[3] = 3.0;
  for (k = 0; k < 24; ++k) {
    if (!close_to(obs[0 * 24 + k], want_p0[k], 1e-12)) ok_p0 = 0;
    if (!close_to(obs[2 * 24 + k], want_p2[k], 1e-12)) ok_p2 = 0;
    if (!close_to(obs[3 * 24 + k], want_e[k], 1e-12)) ok_e = 0;
  }
  CHECK(ok_p0);
  CHECK(ok_p2);
  CHECK(ok_e);
  dener_world_destroy(w);
}

/* =============================================================================================
 * dener_world_rewards_get, dener_world_reward_terms_get
 * =========================================================================================== */

static void test_world_rewards(void) {
  dener_world* w = make_stepped_world(11, 4);
  dener_world_config c = default_config();
  dener_world* mpe = NULL;
  double rewards[5], terms[4 * DENER_TERM_COUNT + 1], pos[8], u[8];
  int32_t a, k;
  int sums_ok = 1, distance_ok = 1, signs_ok = 1, nonzero = 0, mpe_ok = 1, zeros_ok = 1;
  if (!CHECK(w != NULL)) return;

  rewards[4] = kSentinel;
  terms[4 * DENER_TERM_COUNT] = kSentinel;
  CHECK_OK(dener_world_rewards_get(w, rewards, 4));
  CHECK_OK(dener_world_reward_terms_get(w, terms, 4 * DENER_TERM_COUNT));
  CHECK(rewards[4] == kSentinel && terms[4 * DENER_TERM_COUNT] == kSentinel);
  CHECK_OK(dener_world_state_get(w, pos, 8, NULL, 0, NULL, 0));
  for (a = 0; a < 4; ++a) {
    double sum = 0.0;
    const double* t = terms + a * DENER_TERM_COUNT;
    for (k = 0; k < DENER_TERM_COUNT; ++k) sum += t[k];
    if (!close_to(sum, rewards[a], 1e-12)) sums_ok = 0;
    if (rewards[a] != 0.0) nonzero = 1;
    if (t[DENER_TERM_BOUND] > 0.0 || t[DENER_TERM_COLLISION] > 0.0) signs_ok = 0;
    if (a < 3) { /* pursuers: -w_distance * distance to the (only) evader */
      const double dx = pos[6] - pos[2 * a], dy = pos[7] - pos[2 * a + 1];
      if (!close_to(t[DENER_TERM_DISTANCE], -0.1 * sqrt(dx * dx + dy * dy), 1e-12)) distance_ok = 0;
    } else if (t[DENER_TERM_NETWORK] != 0.0 || t[DENER_TERM_DISTANCE] != 0.0) {
      distance_ok = 0; /* the evader has no R^NP and no DR_P */
    }
  }
  CHECK(sums_ok);
  CHECK(nonzero);
  CHECK(signs_ok);
  CHECK(distance_ok);

  /* Errors */
  EXPECT_REJECTED(w, dener_world_rewards_get(NULL, rewards, 4), DENER_ERR_NULL_POINTER, "world");
  EXPECT_REJECTED(w, dener_world_rewards_get(w, NULL, 4), DENER_ERR_NULL_POINTER, "rewards");
  rewards[3] = kSentinel;
  EXPECT_REJECTED(w, dener_world_rewards_get(w, rewards, 3), DENER_ERR_BUFFER_TOO_SMALL, "rewards");
  CHECK(rewards[3] == kSentinel);
  EXPECT_REJECTED(w, dener_world_reward_terms_get(NULL, terms, 20), DENER_ERR_NULL_POINTER, "world");
  EXPECT_REJECTED(w, dener_world_reward_terms_get(w, NULL, 20), DENER_ERR_NULL_POINTER, "terms");
  terms[19] = kSentinel;
  EXPECT_REJECTED(w, dener_world_reward_terms_get(w, terms, 19), DENER_ERR_BUFFER_TOO_SMALL, "terms");
  CHECK(terms[19] == kSentinel);

  /* After a reset the rewards are zero. */
  CHECK_OK(dener_world_reset(w));
  CHECK_OK(dener_world_rewards_get(w, rewards, 4));
  CHECK_OK(dener_world_reward_terms_get(w, terms, 20));
  for (k = 0; k < 4; ++k)
    if (rewards[k] != 0.0) zeros_ok = 0;
  for (k = 0; k < 20; ++k)
    if (terms[k] != 0.0) zeros_ok = 0;
  CHECK(zeros_ok);
  dener_world_destroy(w);

  /* DENER_REWARD_MPE: only BOUND and CAPTURE are non-zero, and terms still sum to rewards. */
  c.reward_mode = DENER_REWARD_MPE;
  c.seed = 4;
  if (!CHECK_OK(dener_world_create(&c, &mpe))) return;
  for (k = 0; k < 5; ++k) {
    fill_actions(u, 8, k);
    CHECK_OK(dener_world_step(mpe, u, 8));
    CHECK_OK(dener_world_rewards_get(mpe, rewards, 4));
    CHECK_OK(dener_world_reward_terms_get(mpe, terms, 20));
    for (a = 0; a < 4; ++a) {
      const double* t = terms + a * DENER_TERM_COUNT;
      if (t[DENER_TERM_COLLISION] != 0.0 || t[DENER_TERM_DISTANCE] != 0.0 || t[DENER_TERM_NETWORK] != 0.0)
        mpe_ok = 0;
      if (!close_to(t[DENER_TERM_BOUND] + t[DENER_TERM_CAPTURE], rewards[a], 1e-12)) mpe_ok = 0;
    }
  }
  CHECK(mpe_ok);
  dener_world_destroy(mpe);
}

/* =============================================================================================
 * dener_world_state_get, dener_world_state_set
 * =========================================================================================== */

static void test_world_state(void) {
  dener_world* w = make_stepped_world(21, 3);
  double pos[9], vel[9], obst[5], pos2[8], vel2[8], obst2[4], rewards[4], bad[8];
  const double new_pos[8] = {0.1, -0.2, 0.3, 0.4, -0.5, 0.6, 0.7, -0.8};
  const double new_vel[8] = {5.0, 0.0, -0.25, 0.5, 0.0, 0.0, 1.0, 1.0}; /* 5.0 > max_speed */
  const double new_obst[4] = {0.25, 0.25, -0.75, 0.5};
  snapshot s;
  int i, zeros = 1;
  if (!CHECK(w != NULL)) return;

  /* get_state: every part, with sentinels one past the end; any part may be skipped. */
  pos[8] = vel[8] = obst[4] = kSentinel;
  CHECK_OK(dener_world_state_get(w, pos, 8, vel, 8, obst, 4));
  CHECK(pos[8] == kSentinel && vel[8] == kSentinel && obst[4] == kSentinel);
  CHECK_OK(dener_world_state_get(w, NULL, 0, NULL, 0, NULL, 0));
  CHECK_OK(dener_world_state_get(w, NULL, 0, vel2, 8, NULL, 0));
  CHECK(memcmp(vel, vel2, sizeof vel2) == 0);

  /* set_state round trip, bit for bit; steps kept; rewards zero; no clamp of |v|. */
  CHECK_OK(dener_world_state_set(w, new_pos, 8, new_vel, 8, new_obst, 4));
  CHECK_OK(dener_world_state_get(w, pos2, 8, vel2, 8, obst2, 4));
  CHECK(memcmp(pos2, new_pos, sizeof pos2) == 0);
  CHECK(memcmp(vel2, new_vel, sizeof vel2) == 0);
  CHECK(memcmp(obst2, new_obst, sizeof obst2) == 0);
  CHECK(world_info(w).steps == 3);
  CHECK_OK(dener_world_rewards_get(w, rewards, 4));
  for (i = 0; i < 4; ++i)
    if (rewards[i] != 0.0) zeros = 0;
  CHECK(zeros);
  /* A NULL part is kept. */
  CHECK_OK(dener_world_state_set(w, NULL, 0, vel, 8, NULL, 0));
  CHECK_OK(dener_world_state_get(w, pos2, 8, vel2, 8, obst2, 4));
  CHECK(memcmp(pos2, new_pos, sizeof pos2) == 0 && memcmp(vel2, vel, sizeof vel2) == 0 &&
        memcmp(obst2, new_obst, sizeof obst2) == 0);
  CHECK_OK(dener_world_state_set(w, NULL, 0, NULL, 0, NULL, 0));

  /* Give the world non-zero rewards again, so a faulty reject that zeroes them is caught. */
  fill_actions(bad, 8, 1);
  CHECK_OK(dener_world_step(w, bad, 8));
  take_snapshot(w, &s);
  CHECK(s.ok && (s.rewards[0] != 0.0 || s.rewards[3] != 0.0));

  /* get_state errors */
  EXPECT_REJECTED(w, dener_world_state_get(NULL, pos, 8, NULL, 0, NULL, 0), DENER_ERR_NULL_POINTER, "world");
  pos[7] = kSentinel;
  EXPECT_REJECTED(w, dener_world_state_get(w, pos, 7, NULL, 0, NULL, 0), DENER_ERR_BUFFER_TOO_SMALL, "agent_pos");
  CHECK(pos[7] == kSentinel);
  vel[7] = kSentinel;
  EXPECT_REJECTED(w, dener_world_state_get(w, NULL, 0, vel, 7, NULL, 0), DENER_ERR_BUFFER_TOO_SMALL, "agent_vel");
  CHECK(vel[7] == kSentinel);
  obst[3] = kSentinel;
  EXPECT_REJECTED(w, dener_world_state_get(w, NULL, 0, NULL, 0, obst, 3), DENER_ERR_BUFFER_TOO_SMALL,
                  "obstacle_pos");
  CHECK(obst[3] == kSentinel);

  /* set_state errors: short buffers, NaN/Inf anywhere; a bad part keeps the good parts out too. */
  EXPECT_REJECTED(w, dener_world_state_set(NULL, new_pos, 8, NULL, 0, NULL, 0), DENER_ERR_NULL_POINTER, "world");
  EXPECT_REJECTED(w, dener_world_state_set(w, new_pos, 7, NULL, 0, NULL, 0), DENER_ERR_BUFFER_TOO_SMALL,
                  "agent_pos");
  EXPECT_REJECTED(w, dener_world_state_set(w, NULL, 0, new_vel, 7, NULL, 0), DENER_ERR_BUFFER_TOO_SMALL,
                  "agent_vel");
  EXPECT_REJECTED(w, dener_world_state_set(w, NULL, 0, NULL, 0, new_obst, 3), DENER_ERR_BUFFER_TOO_SMALL,
                  "obstacle_pos");
  memcpy(bad, new_pos, sizeof bad);
  bad[0] = NAN;
  EXPECT_REJECTED(w, dener_world_state_set(w, bad, 8, NULL, 0, NULL, 0), DENER_ERR_INVALID_ARGUMENT, "agent_pos");
  bad[0] = 0.0;
  bad[7] = -INFINITY;
  EXPECT_REJECTED(w, dener_world_state_set(w, bad, 8, NULL, 0, NULL, 0), DENER_ERR_INVALID_ARGUMENT, "agent_pos");
  memcpy(bad, new_vel, sizeof bad);
  bad[5] = INFINITY;
  EXPECT_REJECTED(w, dener_world_state_set(w, new_pos, 8, bad, 8, new_obst, 4), DENER_ERR_INVALID_ARGUMENT,
                  "agent_vel");
  memcpy(bad, new_obst, 4 * sizeof bad[0]);
  bad[3] = NAN;
  EXPECT_REJECTED(w, dener_world_state_set(w, new_pos, 8, new_vel, 8, bad, 4), DENER_ERR_INVALID_ARGUMENT,
                  "obstacle_pos");
  dener_world_destroy(w);
}

/* =============================================================================================
 * dener_world_reset, dener_world_reset_seeded
 * =========================================================================================== */

/* Issue 12: pursuer_accel = 1e308 with u = 10 made positions Inf/NaN while dener_world_step
 * returned DENER_OK. Now such configs are refused (test_config_validate); at the bounds' extremes
 * every step, reward and observation stays finite for actions up to |u| = 1e6; a larger action
 * is DENER_ERR_INVALID_ARGUMENT naming it, and the world is left as it was. */
static int world_finite(const dener_world* w) {
  snapshot s;
  size_t k;
  take_snapshot(w, &s);
  if (!s.ok) return 0;
  for (k = 0; k < 2 * MAX_AGENTS; ++k)
    if (!isfinite(s.pos[k]) || !isfinite(s.vel[k])) return 0;
  for (k = 0; k < MAX_AGENTS; ++k)
    if (!isfinite(s.rewards[k])) return 0;
  for (k = 0; k < MAX_AGENTS * MAX_STRIDE; ++k)
    if (!isfinite(s.obs[k])) return 0;
  return 1;
}

static void test_world_finite(void) {
  dener_world_config c = default_config();
  dener_world* w = NULL;
  double u[8], vel[8];
  const double sizes[4] = {10.0, -1e6, 1e6, 0.5};
  int i, t, k;
  c.pursuer_accel = c.evader_accel = 1e6;
  c.pursuer_max_speed = c.evader_max_speed = 1e6;
  c.mass = 1e-6;
  c.dt = 1e3;
  c.contact_force = 1e9;
  c.contact_margin = 1e-9;
  if (!CHECK_OK(dener_world_create(&c, &w))) return;
  for (i = 0; i < 4; ++i) {
    for (k = 0; k < 8; ++k) u[k] = (k % 3 == 0) ? -sizes[i] : sizes[i];
    for (t = 0; t < 5; ++t) CHECK_OK(dener_world_step(w, u, 8));
    CHECK(world_finite(w));
    if (CHECK_OK(dener_world_state_get(w, NULL, 0, vel, 8, NULL, 0)))
      CHECK(close_to(hypot(vel[0], vel[1]), 1e6, 1.0)); /* cut to the max speed, not to 0 */
  }
  for (k = 0; k < 8; ++k) u[k] = 0.5;
  u[5] = 1e300; /* agent 2: u * accel / mass * dt would overflow */
  EXPECT_REJECTED(w, dener_world_step(w, u, 8), DENER_ERR_INVALID_ARGUMENT, "actions[5]");
  u[5] = -1.000001e6;
  CHECK_ERROR(dener_world_step(w, u, 8), DENER_ERR_INVALID_ARGUMENT, "dener_world_step");
  CHECK(strstr(dener_last_error(), "actions[5] = -1000001 is outside [-1000000, 1000000]") != NULL);
  u[5] = 0.5;
  CHECK_OK(dener_world_step(w, u, 8));
  CHECK(world_finite(w));
  dener_world_destroy(w);
}

static void test_world_reset(void) {
  dener_world_config c = default_config();
  dener_world* w = NULL;
  dener_world* fresh = NULL;
  snapshot first, again, other, created;
  dener_world_info info;
  double u[8];
  int t;

  c.seed = 42;
  if (!CHECK_OK(dener_world_create(&c, &w))) return;
  take_snapshot(w, &created);
  for (t = 0; t < 3; ++t) {
    fill_actions(u, 8, t);
    CHECK_OK(dener_world_step(w, u, 8));
  }
  /* reset_seeded: the same seed gives the same state, twice; the same as a fresh create. */
  CHECK_OK(dener_world_reset_seeded(w, 42));
  take_snapshot(w, &first);
  CHECK(same_state(&first, &created));
  CHECK(first.steps == 0);
  for (t = 0; t < 5; ++t) {
    fill_actions(u, 8, t + 10);
    CHECK_OK(dener_world_step(w, u, 8));
  }
  CHECK_OK(dener_world_reset_seeded(w, 42));
  take_snapshot(w, &again);
  CHECK(same_snapshot(&first, &again));
  CHECK_OK(dener_world_reset_seeded(w, 43));
  take_snapshot(w, &other);
  CHECK(other.ok && memcmp(other.pos, first.pos, sizeof first.pos) != 0);

  /* reset: the next episode of the stream, a new state, episode + 1, steps 0. */
  CHECK_OK(dener_world_reset_seeded(w, 42));
  info = world_info(w);
  fill_actions(u, 8, 0);
  CHECK_OK(dener_world_step(w, u, 8));
  CHECK_OK(dener_world_reset(w));
  take_snapshot(w, &other);
  CHECK(other.ok && memcmp(other.pos, first.pos, sizeof first.pos) != 0);
  CHECK(other.steps == 0 && other.episode == info.episode + 1);
  /* ... and the stream is deterministic: a second world does the same. */
  if (CHECK_OK(dener_world_create(&c, &fresh))) {
    CHECK_OK(dener_world_reset(fresh));
    take_snapshot(fresh, &again);
    CHECK(memcmp(again.pos, other.pos, sizeof other.pos) == 0 && memcmp(again.obstacles, other.obstacles,
                                                                        sizeof other.obstacles) == 0);
    dener_world_destroy(fresh);
  }

  EXPECT_REJECTED(w, dener_world_reset(NULL), DENER_ERR_NULL_POINTER, "world");
  EXPECT_REJECTED(w, dener_world_reset_seeded(NULL, 42), DENER_ERR_NULL_POINTER, "world");
  dener_world_destroy(w);
}

/* =============================================================================================
 * dener_world_neighbours_get
 * =========================================================================================== */

/* Pursuers P0 (0,0), P1 (0.8,0), P2 (5,5), evader E (1.6,0); CR with d_cr = 1:
 * N_0 = {1}, N_1 = {0, 3}, N_2 = {}, N_3 = {1}. */
static const double kChainPos[8] = {0.0, 0.0, 0.8, 0.0, 5.0, 5.0, 1.6, 0.0};

static dener_world* make_chain_world(int32_t hops, int32_t semantics) {
  dener_world_config c = default_config();
  dener_world* w = NULL;
  c.n_obstacles = 0;
  c.protocol = DENER_PROTOCOL_CR;
  c.d_cr = 1.0;
  c.hops = hops;
  c.np_semantics = semantics;
  if (dener_world_create(&c, &w) != DENER_OK) {
    fprintf(stderr, "chain world: %s\n", dener_last_error());
    ++g_failed;
    return NULL;
  }
  if (dener_world_state_set(w, kChainPos, 8, NULL, 0, NULL, 0) != DENER_OK) ++g_failed;
  return w;
}

static void test_world_neighbours(void) {
  dener_world* w = make_stepped_world(8, 2);
  dener_world* chain = make_chain_world(3, DENER_NP_WALKS);
  int32_t offsets[6], indices[32];
  const int32_t chain_offsets[5] = {0, 1, 3, 3, 4}, chain_indices[4] = {1, 0, 3, 1};
  double pos[8];
  size_t n_edges = 12345, n2 = 0;
  int32_t a, k;
  int monotone = 1, valid = 1, sorted = 1;
  if (!CHECK(w != NULL && chain != NULL)) return;

  /* kNN with k = 2 on 4 agents: 2 neighbours each, by increasing distance, never itself. */
  offsets[5] = -99;
  CHECK_OK(dener_world_neighbours_get(w, offsets, 5, NULL, 0, &n_edges));
  CHECK(n_edges == 8);
  CHECK(offsets[5] == -99);
  CHECK_OK(dener_world_neighbours_get(w, NULL, 0, NULL, 0, &n2));
  CHECK(n2 == n_edges);
  indices[8] = -99;
  CHECK_OK(dener_world_neighbours_get(w, offsets, 5, indices, 8, &n2));
  CHECK(indices[8] == -99);
  CHECK_OK(dener_world_state_get(w, pos, 8, NULL, 0, NULL, 0));
  CHECK(offsets[0] == 0 && offsets[4] == (int32_t)n_edges);
  for (a = 0; a < 4; ++a) {
    double last = -1.0;
    if (offsets[a + 1] < offsets[a]) monotone = 0;
    if (offsets[a + 1] - offsets[a] != 2) valid = 0;
    for (k = offsets[a]; k < offsets[a + 1] && k < 8; ++k) {
      const int32_t j = indices[k];
      double dx, dy, d2;
      if (j < 0 || j >= 4 || j == a) {
        valid = 0;
        continue;
      }
      dx = pos[2 * j] - pos[2 * a];
      dy = pos[2 * j + 1] - pos[2 * a + 1];
      d2 = dx * dx + dy * dy;
      if (d2 < last) sorted = 0;
      last = d2;
    }
  }
  CHECK(monotone);
  CHECK(valid);
  CHECK(sorted);

  /* CR on the hand-made chain: exact sets, increasing index. */
  CHECK_OK(dener_world_neighbours_get(chain, NULL, 0, NULL, 0, &n_edges));
  CHECK(n_edges == 4);
  CHECK_OK(dener_world_neighbours_get(chain, offsets, 5, indices, 4, NULL));
  CHECK(memcmp(offsets, chain_offsets, sizeof chain_offsets) == 0);
  CHECK(memcmp(indices, chain_indices, sizeof chain_indices) == 0);

  /* Errors */
  EXPECT_REJECTED(w, dener_world_neighbours_get(NULL, offsets, 5, indices, 8, &n2), DENER_ERR_NULL_POINTER, "world");
  EXPECT_REJECTED(w, dener_world_neighbours_get(w, NULL, 0, NULL, 0, NULL), DENER_ERR_NULL_POINTER, "offsets");
  offsets[4] = -99;
  EXPECT_REJECTED(w, dener_world_neighbours_get(w, offsets, 4, NULL, 0, &n2), DENER_ERR_BUFFER_TOO_SMALL, "offsets");
  CHECK(offsets[4] == -99);
  indices[7] = -99;
  EXPECT_REJECTED(w, dener_world_neighbours_get(w, offsets, 5, indices, 7, &n2), DENER_ERR_BUFFER_TOO_SMALL, "indices");
  CHECK(indices[7] == -99);
  dener_world_destroy(chain);
  dener_world_destroy(w);
}

/* =============================================================================================
 * dener_world_network_stats_get
 * =========================================================================================== */

static void test_world_network_stats(void) {
  dener_world* walks3 = make_chain_world(3, DENER_NP_WALKS);
  dener_world* shortest3 = make_chain_world(3, DENER_NP_SHORTEST);
  dener_world* walks1 = make_chain_world(1, DENER_NP_WALKS);
  dener_network_stats s;
  struct {
    dener_network_stats s;
    unsigned char tail[16];
  } big;
  if (!CHECK(walks3 != NULL && shortest3 != NULL && walks1 != NULL)) return;

  /* Chain P0 - P1 - E, P2 alone. hops 3: P0 reaches E in 2 hops, P1 in 1, P2 never.
   * Walks: R_0 = c2 (0->1->3) = 0.7, R_1 = c1 = 1, R_2 = 0. Shortest gives the same here. */
  memset(&s, 0, sizeof s);
  s.struct_size = sizeof s;
  CHECK_OK(dener_world_network_stats_get(walks3, &s));
  CHECK(s.struct_size == sizeof s);
  CHECK(s.n_edges == 4);
  CHECK(close_to(s.mean_degree, 1.0, 1e-12));
  CHECK(close_to(s.reach_share, 2.0 / 3.0, 1e-12));
  CHECK(close_to(s.mean_r_np, 1.7 / 3.0, 1e-12));
  memset(&s, 0, sizeof s);
  s.struct_size = sizeof s;
  CHECK_OK(dener_world_network_stats_get(shortest3, &s));
  CHECK(close_to(s.reach_share, 2.0 / 3.0, 1e-12) && close_to(s.mean_r_np, 1.7 / 3.0, 1e-12));
  /* hops 1: only P1 counts. */
  memset(&s, 0, sizeof s);
  s.struct_size = sizeof s;
  CHECK_OK(dener_world_network_stats_get(walks1, &s));
  CHECK(close_to(s.reach_share, 1.0 / 3.0, 1e-12) && close_to(s.mean_r_np, 1.0 / 3.0, 1e-12));

  EXPECT_REJECTED(walks3, dener_world_network_stats_get(NULL, &s), DENER_ERR_NULL_POINTER, "world");
  EXPECT_REJECTED(walks3, dener_world_network_stats_get(walks3, NULL), DENER_ERR_NULL_POINTER, "stats");
  s.struct_size = 0;
  EXPECT_REJECTED(walks3, dener_world_network_stats_get(walks3, &s), DENER_ERR_STRUCT_SIZE, "struct_size");
  s.struct_size = sizeof s - 1;
  EXPECT_REJECTED(walks3, dener_world_network_stats_get(walks3, &s), DENER_ERR_STRUCT_SIZE, "struct_size");
  memset(&big, 0x5A, sizeof big);
  big.s.struct_size = sizeof big.s + 8;
  EXPECT_REJECTED(walks3, dener_world_network_stats_get(walks3, &big.s), DENER_ERR_STRUCT_SIZE, "struct_size");
  CHECK(all_bytes(big.tail, sizeof big.tail, 0x5A));
  dener_world_destroy(walks1);
  dener_world_destroy(shortest3);
  dener_world_destroy(walks3);
}

/* =============================================================================================
 * dener_vecenv_create, dener_vecenv_destroy
 * =========================================================================================== */

static void test_vecenv_create(void) {
  const dener_world_config wc = default_config();
  dener_vecenv_config vc, bad;
  dener_vecenv* v = (dener_vecenv*)(void*)&g_handle_sentinel;
  struct {
    dener_vecenv_config v;
    unsigned char tail[16];
  } big;
  int32_t n_worlds = 0;
  dener_world_info info;

  memset(&vc, 0, sizeof vc);
  dener_vecenv_config_default(&vc, sizeof vc);

  CHECK_ERROR(dener_vecenv_create(NULL, &vc, &v), DENER_ERR_NULL_POINTER, "world config");
  CHECK(v == NULL);
  v = (dener_vecenv*)(void*)&g_handle_sentinel;
  CHECK_ERROR(dener_vecenv_create(&wc, NULL, &v), DENER_ERR_NULL_POINTER, "vecenv config");
  CHECK(v == NULL);
  CHECK_ERROR(dener_vecenv_create(&wc, &vc, NULL), DENER_ERR_NULL_POINTER, "out");

#define BAD_VECENV(code, field, stmt)                       \
  do {                                                      \
    bad = vc;                                               \
    stmt;                                                   \
    v = (dener_vecenv*)(void*)&g_handle_sentinel;           \
    CHECK_ERROR(dener_vecenv_create(&wc, &bad, &v), code, field); \
    CHECK(v == NULL);                                       \
  } while (0)
  BAD_VECENV(DENER_ERR_INVALID_ARGUMENT, "n_worlds", bad.n_worlds = 0);
  BAD_VECENV(DENER_ERR_INVALID_ARGUMENT, "n_worlds", bad.n_worlds = -1);
  BAD_VECENV(DENER_ERR_INVALID_ARGUMENT, "n_worlds", bad.n_worlds = 65537);
  BAD_VECENV(DENER_ERR_INVALID_ARGUMENT, "n_threads", bad.n_threads = -1);
  BAD_VECENV(DENER_ERR_STRUCT_SIZE, "struct_size", bad.struct_size = 0);
  BAD_VECENV(DENER_ERR_STRUCT_SIZE, "struct_size", bad.struct_size = sizeof bad - 1);
#undef BAD_VECENV
  memset(&big, 0, sizeof big);
  big.v = vc;
  big.v.struct_size = sizeof big.v + 8;
  v = (dener_vecenv*)(void*)&g_handle_sentinel;
  CHECK_ERROR(dener_vecenv_create(&wc, &big.v, &v), DENER_ERR_STRUCT_SIZE, "struct_size");
  CHECK(v == NULL);

  v = NULL;
  if (!CHECK_OK(dener_vecenv_create(&wc, &vc, &v))) return;
  CHECK(v != NULL);
  memset(&info, 0, sizeof info);
  info.struct_size = sizeof info;
  CHECK_OK(dener_vecenv_info_get(v, &info, &n_worlds));
  CHECK(n_worlds == 1 && info.n_agents == 4);
  dener_vecenv_destroy(v);
}

/* =============================================================================================
 * dener_vecenv_info_get, dener_vecenv_reset, dener_vecenv_step, dener_vecenv_world_get
 * =========================================================================================== */

enum { VB = 3, VA = 4, VSTRIDE = 16, VLEN = 25 };
enum { V_OBS = VB * VA * VSTRIDE, V_ACT = VB * VA * 2, V_REW = VB * VA, V_TERMS = VB * VA * DENER_TERM_COUNT };

static dener_vecenv* make_vecenv(int32_t n_threads, int32_t auto_reset) {
  dener_world_config wc = default_config();
  dener_vecenv_config vc;
  dener_vecenv* v = NULL;
  wc.seed = 17;
  memset(&vc, 0, sizeof vc);
  dener_vecenv_config_default(&vc, sizeof vc);
  vc.n_worlds = VB;
  vc.n_threads = n_threads;
  vc.auto_reset = auto_reset;
  if (dener_vecenv_create(&wc, &vc, &v) != DENER_OK) {
    fprintf(stderr, "dener_vecenv_create: %s\n", dener_last_error());
    ++g_failed;
    return NULL;
  }
  return v;
}

typedef struct vec_outputs {
  double obs[V_OBS + 1], rewards[V_REW + 1], terms[V_TERMS + 1], final_obs[V_OBS + 1];
  uint8_t done[VB + 1];
} vec_outputs;

static void test_vecenv_run(void) {
  dener_vecenv* v = make_vecenv(2, 1);
  dener_vecenv* v1 = make_vecenv(1, 1);
  static vec_outputs o, o1;
  double u[V_ACT], world_obs[VA * VSTRIDE], world_rew[VA];
  dener_world* worlds[VB];
  dener_world_info info;
  int32_t n_worlds = 0, b;
  int64_t episode0;
  int t, i;
  int reset_obs_ok = 1, same_threads = 1, done_ok = 1, final_ok = 1, sums_ok = 1, rewards_ok = 1, differs = 1;
  if (!CHECK(v != NULL && v1 != NULL)) return;

  memset(&info, 0, sizeof info);
  info.struct_size = sizeof info;
  CHECK_OK(dener_vecenv_info_get(v, &info, &n_worlds));
  CHECK(n_worlds == VB && info.n_agents == VA && info.obs_stride == VSTRIDE && info.episode_length == VLEN);
  CHECK(info.steps == 0 && info.episode == 0);
  for (b = 0; b < VB; ++b) {
    worlds[b] = NULL;
    CHECK_OK(dener_vecenv_world_get(v, b, &worlds[b]));
  }
  CHECK(worlds[0] != NULL && worlds[0] != worlds[1] && worlds[1] != worlds[2]);

  /* reset writes every world's first observation; the worlds differ from each other. */
  o.obs[V_OBS] = kSentinel;
  CHECK_OK(dener_vecenv_reset(v, 1234, o.obs, V_OBS));
  CHECK_OK(dener_vecenv_reset(v1, 1234, o1.obs, V_OBS));
  CHECK(o.obs[V_OBS] == kSentinel);
  CHECK(memcmp(o.obs, o1.obs, sizeof(double) * V_OBS) == 0);
  for (b = 0; b < VB; ++b) {
    if (dener_world_observe(worlds[b], world_obs, VA * VSTRIDE) != DENER_OK ||
        memcmp(world_obs, o.obs + b * VA * VSTRIDE, sizeof world_obs) != 0)
      reset_obs_ok = 0;
  }
  CHECK(reset_obs_ok);
  CHECK(memcmp(o.obs, o.obs + VA * VSTRIDE, sizeof world_obs) != 0);
  CHECK_OK(dener_vecenv_reset(v, 1234, NULL, 0));

  episode0 = world_info(worlds[0]).episode;
  /* One episode with every output; a second vecenv with one thread gives the same bits. */
  o.rewards[V_REW] = o.terms[V_TERMS] = o.final_obs[V_OBS] = kSentinel;
  o.done[VB] = 77;
  for (t = 1; t <= VLEN; ++t) {
    fill_actions(u, V_ACT, t);
    CHECK_OK(dener_vecenv_step(v, u, V_ACT, o.obs, V_OBS, o.rewards, V_REW, o.terms, V_TERMS, o.done, VB,
                               o.final_obs, V_OBS));
    CHECK_OK(dener_vecenv_step(v1, u, V_ACT, o1.obs, V_OBS, o1.rewards, V_REW, o1.terms, V_TERMS, o1.done, VB,
                               o1.final_obs, V_OBS));
    if (memcmp(o.obs, o1.obs, sizeof(double) * V_OBS) != 0 ||
        memcmp(o.rewards, o1.rewards, sizeof(double) * V_REW) != 0 ||
        memcmp(o.terms, o1.terms, sizeof(double) * V_TERMS) != 0 || memcmp(o.done, o1.done, VB) != 0 ||
        memcmp(o.final_obs, o1.final_obs, sizeof(double) * V_OBS) != 0)
      same_threads = 0;
    for (i = 0; i < V_REW; ++i) {
      double sum = 0.0;
      int k;
      for (k = 0; k < DENER_TERM_COUNT; ++k) sum += o.terms[i * DENER_TERM_COUNT + k];
      if (!close_to(sum, o.rewards[i], 1e-12)) sums_ok = 0;
    }
    for (b = 0; b < VB; ++b) {
      const int want_done = t == VLEN;
      const int same = memcmp(o.obs + b * VA * VSTRIDE, o.final_obs + b * VA * VSTRIDE, sizeof world_obs) == 0;
      if (o.done[b] != want_done) done_ok = 0;
      if (want_done ? same : !same) final_ok = 0;
      if (!want_done) { /* the borrowed world holds this step's rewards */
        if (dener_world_rewards_get(worlds[b], world_rew, VA) != DENER_OK ||
            memcmp(world_rew, o.rewards + b * VA, sizeof world_rew) != 0)
          rewards_ok = 0;
      }
    }
  }
  CHECK(same_threads);
  CHECK(sums_ok);
  CHECK(done_ok);
  CHECK(final_ok);
  CHECK(rewards_ok);
  CHECK(o.rewards[V_REW] == kSentinel && o.terms[V_TERMS] == kSentinel && o.final_obs[V_OBS] == kSentinel &&
        o.done[VB] == 77);
  /* After the auto-reset: step 0 of episode 1, and obs is that episode's first observation. */
  for (b = 0; b < VB; ++b) {
    const dener_world_info wi = world_info(worlds[b]);
    if (wi.steps != 0 || wi.episode != episode0 + 1) differs = 0;
    if (dener_world_observe(worlds[b], world_obs, VA * VSTRIDE) != DENER_OK ||
        memcmp(world_obs, o.obs + b * VA * VSTRIDE, sizeof world_obs) != 0)
      differs = 0;
  }
  CHECK(differs);
  /* Every output may be NULL. */
  fill_actions(u, V_ACT, 0);
  CHECK_OK(dener_vecenv_step(v, u, V_ACT, NULL, 0, NULL, 0, NULL, 0, NULL, 0, NULL, 0));
  CHECK(world_info(worlds[0]).steps == 1);

  /* A borrowed world survives dener_world_destroy: the call does nothing. */
  dener_world_destroy(worlds[1]);
  {
    dener_world* again = NULL;
    CHECK_OK(dener_vecenv_world_get(v, 1, &again));
    CHECK(again == worlds[1]);
    CHECK(world_info(again).n_agents == VA);
    CHECK_OK(dener_vecenv_step(v, u, V_ACT, o.obs, V_OBS, NULL, 0, NULL, 0, NULL, 0, NULL, 0));
    CHECK(world_info(again).steps == 2);
  }
  dener_vecenv_destroy(v1);
  dener_vecenv_destroy(v);
}

static void test_vecenv_no_auto_reset(void) {
  dener_vecenv* v = make_vecenv(0, 0);
  static vec_outputs o;
  double u[V_ACT];
  dener_world* w0 = NULL;
  int t;
  if (!CHECK(v != NULL)) return;
  CHECK_OK(dener_vecenv_reset(v, 9, NULL, 0));
  for (t = 1; t <= VLEN; ++t) {
    fill_actions(u, V_ACT, t);
    CHECK_OK(dener_vecenv_step(v, u, V_ACT, o.obs, V_OBS, NULL, 0, NULL, 0, o.done, VB, o.final_obs, V_OBS));
  }
  CHECK(o.done[0] == 1 && o.done[1] == 1 && o.done[2] == 1);
  CHECK(memcmp(o.obs, o.final_obs, sizeof(double) * V_OBS) == 0);
  CHECK_OK(dener_vecenv_world_get(v, 0, &w0));
  CHECK(world_info(w0).steps == VLEN);
  dener_vecenv_destroy(v);
}

static void test_vecenv_errors(void) {
  dener_vecenv* v = make_vecenv(2, 1);
  static vec_outputs o;
  double u[V_ACT];
  dener_world_info info;
  struct {
    dener_world_info i;
    unsigned char tail[16];
  } big;
  dener_world* w = NULL;
  int32_t n_worlds = 0;
  int t;
  if (!CHECK(v != NULL)) return;
  /* Step a little so that the state is not a fresh reset. */
  for (t = 0; t < 3; ++t) {
    fill_actions(u, V_ACT, t);
    CHECK_OK(dener_vecenv_step(v, u, V_ACT, NULL, 0, NULL, 0, NULL, 0, NULL, 0, NULL, 0));
  }

  /* info_get */
  memset(&info, 0, sizeof info);
  info.struct_size = sizeof info;
  EXPECT_VEC_REJECTED(v, dener_vecenv_info_get(NULL, &info, &n_worlds), DENER_ERR_NULL_POINTER, "env");
  EXPECT_VEC_REJECTED(v, dener_vecenv_info_get(v, NULL, &n_worlds), DENER_ERR_NULL_POINTER, "info");
  EXPECT_VEC_REJECTED(v, dener_vecenv_info_get(v, &info, NULL), DENER_ERR_NULL_POINTER, "n_worlds");
  info.struct_size = 0;
  EXPECT_VEC_REJECTED(v, dener_vecenv_info_get(v, &info, &n_worlds), DENER_ERR_STRUCT_SIZE, "struct_size");
  info.struct_size = sizeof info - 1;
  EXPECT_VEC_REJECTED(v, dener_vecenv_info_get(v, &info, &n_worlds), DENER_ERR_STRUCT_SIZE, "struct_size");
  memset(&big, 0x5A, sizeof big);
  big.i.struct_size = sizeof big.i + 8;
  EXPECT_VEC_REJECTED(v, dener_vecenv_info_get(v, &big.i, &n_worlds), DENER_ERR_STRUCT_SIZE, "struct_size");
  CHECK(all_bytes(big.tail, sizeof big.tail, 0x5A));

  /* reset */
  EXPECT_VEC_REJECTED(v, dener_vecenv_reset(NULL, 1, o.obs, V_OBS), DENER_ERR_NULL_POINTER, "env");
  o.obs[V_OBS - 1] = kSentinel;
  EXPECT_VEC_REJECTED(v, dener_vecenv_reset(v, 1, o.obs, V_OBS - 1), DENER_ERR_BUFFER_TOO_SMALL, "obs");
  CHECK(o.obs[V_OBS - 1] == kSentinel);

  /* step: handles, actions, then every output buffer one element short */
  fill_actions(u, V_ACT, 5);
#define STEP_ARGS_AFTER_ACTIONS o.obs, V_OBS, o.rewards, V_REW, o.terms, V_TERMS, o.done, VB, o.final_obs, V_OBS
  EXPECT_VEC_REJECTED(v, dener_vecenv_step(NULL, u, V_ACT, STEP_ARGS_AFTER_ACTIONS), DENER_ERR_NULL_POINTER, "env");
  EXPECT_VEC_REJECTED(v, dener_vecenv_step(v, NULL, V_ACT, STEP_ARGS_AFTER_ACTIONS), DENER_ERR_NULL_POINTER,
                      "actions");
  EXPECT_VEC_REJECTED(v, dener_vecenv_step(v, u, V_ACT - 1, STEP_ARGS_AFTER_ACTIONS), DENER_ERR_BUFFER_TOO_SMALL,
                      "actions");
  /* A bad action in the last world: no world is stepped, not even the first. */
  u[V_ACT - 1] = NAN;
  EXPECT_VEC_REJECTED(v, dener_vecenv_step(v, u, V_ACT, STEP_ARGS_AFTER_ACTIONS), DENER_ERR_INVALID_ARGUMENT,
                      "actions");
  u[V_ACT - 1] = 0.0;
  u[VA * 2 + 1] = INFINITY;
  EXPECT_VEC_REJECTED(v, dener_vecenv_step(v, u, V_ACT, STEP_ARGS_AFTER_ACTIONS), DENER_ERR_INVALID_ARGUMENT,
                      "actions");
  u[VA * 2 + 1] = 0.0;
#undef STEP_ARGS_AFTER_ACTIONS
  o.obs[V_OBS - 1] = o.rewards[V_REW - 1] = o.terms[V_TERMS - 1] = o.final_obs[V_OBS - 1] = kSentinel;
  o.done[VB - 1] = 77;
  EXPECT_VEC_REJECTED(v, dener_vecenv_step(v, u, V_ACT, o.obs, V_OBS - 1, NULL, 0, NULL, 0, NULL, 0, NULL, 0),
                      DENER_ERR_BUFFER_TOO_SMALL, "obs");
  EXPECT_VEC_REJECTED(v, dener_vecenv_step(v, u, V_ACT, NULL, 0, o.rewards, V_REW - 1, NULL, 0, NULL, 0, NULL, 0),
                      DENER_ERR_BUFFER_TOO_SMALL, "rewards");
  EXPECT_VEC_REJECTED(v, dener_vecenv_step(v, u, V_ACT, NULL, 0, NULL, 0, o.terms, V_TERMS - 1, NULL, 0, NULL, 0),
                      DENER_ERR_BUFFER_TOO_SMALL, "terms");
  EXPECT_VEC_REJECTED(v, dener_vecenv_step(v, u, V_ACT, NULL, 0, NULL, 0, NULL, 0, o.done, VB - 1, NULL, 0),
                      DENER_ERR_BUFFER_TOO_SMALL, "done");
  EXPECT_VEC_REJECTED(v, dener_vecenv_step(v, u, V_ACT, NULL, 0, NULL, 0, NULL, 0, NULL, 0, o.final_obs, V_OBS - 1),
                      DENER_ERR_BUFFER_TOO_SMALL, "final_obs");
  CHECK(o.obs[V_OBS - 1] == kSentinel && o.rewards[V_REW - 1] == kSentinel && o.terms[V_TERMS - 1] == kSentinel &&
        o.final_obs[V_OBS - 1] == kSentinel && o.done[VB - 1] == 77);

  /* world */
  EXPECT_VEC_REJECTED(v, dener_vecenv_world_get(NULL, 0, &w), DENER_ERR_NULL_POINTER, "env");
  EXPECT_VEC_REJECTED(v, dener_vecenv_world_get(v, 0, NULL), DENER_ERR_NULL_POINTER, "world");
  EXPECT_VEC_REJECTED(v, dener_vecenv_world_get(v, -1, &w), DENER_ERR_INVALID_ARGUMENT, "b");
  EXPECT_VEC_REJECTED(v, dener_vecenv_world_get(v, VB, &w), DENER_ERR_INVALID_ARGUMENT, "b");
  dener_vecenv_destroy(v);
}

/* =============================================================================================
 * destroy(NULL)
 * =========================================================================================== */

static void test_destroy_null(void) {
  /* No-ops; a crash here fails the test. */
  dener_world_destroy(NULL);
  dener_vecenv_destroy(NULL);
}

/* =============================================================================================
 * Config reflection
 * =========================================================================================== */

static const dener_config_field_info* find_field(int32_t kind, const char* name, dener_config_field_info* f) {
  int32_t n = 0, i;
  CHECK_OK(dener_config_field_count(kind, &n));
  for (i = 0; i < n; ++i) {
    f->struct_size = sizeof *f;
    CHECK_OK(dener_config_field_info_get(kind, i, f));
    if (strcmp(f->name, name) == 0) return f;
  }
  return NULL;
}

static void test_config_reflection(void) {
  static const size_t sizes[DENER_CONFIG_KIND_COUNT] = {sizeof(dener_world_config), sizeof(dener_vecenv_config),
                                                        sizeof(dener_trainer_config), sizeof(dener_deploy_config),
                                                        sizeof(dener_run_config)};
  static const char* const names[DENER_CONFIG_KIND_COUNT] = {"world", "vecenv", "trainer", "deploy", "run"};
  dener_config_field_info f;
  dener_world_config w;
  int32_t kind, n = -1;
  const char* name = NULL;
  size_t size = 0;

  for (kind = 0; kind < DENER_CONFIG_KIND_COUNT; ++kind) {
    int32_t i;
    uint32_t end = 4; /* struct_size */
    CHECK_OK(dener_config_kind_get(kind, &name, &size));
    CHECK(strcmp(name, names[kind]) == 0 && size == sizes[kind]);
    CHECK_OK(dener_config_field_count(kind, &n));
    CHECK(n >= 3);
    /* The fields tile the struct in order: each starts at or after the previous one's end (only
     * padding between), and the last ends inside it. */
    for (i = 0; i < n; ++i) {
      f.struct_size = sizeof f;
      CHECK_OK(dener_config_field_info_get(kind, i, &f));
      CHECK(f.offset >= end && f.offset - end < 8);
      CHECK(f.count >= 1 && f.size % (uint32_t)f.count == 0);
      CHECK(f.name[0] != '\0' && f.doc[0] != '\0' && f.default_value != NULL);
      end = f.offset + f.size;
    }
    CHECK(end <= size && size - end < 8);
  }
  /* What the C compiler says of a few members. */
  CHECK(find_field(DENER_CONFIG_WORLD, "n_pursuers", &f) && f.offset == offsetof(dener_world_config, n_pursuers) &&
        f.value_type == DENER_FIELD_INT32 && f.range == DENER_RANGE_CLOSED && f.min == 1 && f.max == 10000);
  CHECK(find_field(DENER_CONFIG_WORLD, "np_weights", &f) && f.offset == offsetof(dener_world_config, np_weights) &&
        f.count == 3 && f.size == sizeof w.np_weights && f.default_value[1] == 0.7);
  CHECK(find_field(DENER_CONFIG_WORLD, "protocol", &f) && f.value_type == DENER_FIELD_ENUM && f.n_names == 3 &&
        strcmp(f.names[DENER_PROTOCOL_KNN], "knn") == 0 && f.max == 2);
  CHECK(find_field(DENER_CONFIG_WORLD, "dt", &f) && f.range == DENER_RANGE_ABOVE && f.min == 0 && f.max == 1e3);
  CHECK(find_field(DENER_CONFIG_WORLD, "mass", &f) && f.range == DENER_RANGE_CLOSED && f.min == 1e-6 && f.max == 1e6);
  CHECK(find_field(DENER_CONFIG_TRAINER, "share_pursuers", &f) && f.value_type == DENER_FIELD_BOOL);
  CHECK(find_field(DENER_CONFIG_TRAINER, "algorithm", &f) && f.offset == offsetof(dener_trainer_config, algorithm) &&
        strcmp(f.names[DENER_ALGORITHM_MADDPG], "maddpg") == 0);
  CHECK(find_field(DENER_CONFIG_VECENV, "auto_reset", &f) && f.default_value[0] == 1.0);
  CHECK(find_field(DENER_CONFIG_RUN, "eval_seed", &f) && f.offset == offsetof(dener_run_config, eval_seed) &&
        f.value_type == DENER_FIELD_UINT64 && f.default_value[0] == 12345.0);
  /* The defaults it reports are the ones dener_world_config_default writes. */
  CHECK_OK(dener_world_config_default(&w, sizeof w));
  CHECK(find_field(DENER_CONFIG_WORLD, "w_distance", &f) && f.default_value[0] == w.w_distance);
  CHECK(find_field(DENER_CONFIG_WORLD, "knn_k", &f) && f.default_value[0] == (double)w.knn_k);

  /* Errors. */
  CHECK_ERROR(dener_config_field_count(-1, &n), DENER_ERR_INVALID_ARGUMENT, "kind");
  CHECK_ERROR(dener_config_field_count(DENER_CONFIG_KIND_COUNT, &n), DENER_ERR_INVALID_ARGUMENT, "kind");
  CHECK_ERROR(dener_config_field_count(0, NULL), DENER_ERR_NULL_POINTER, "count");
  CHECK_ERROR(dener_config_kind_get(7, &name, &size), DENER_ERR_INVALID_ARGUMENT, "kind");
  CHECK_OK(dener_config_kind_get(0, NULL, NULL));
  CHECK_OK(dener_config_field_count(0, &n));
  f.struct_size = sizeof f;
  CHECK_ERROR(dener_config_field_info_get(0, n, &f), DENER_ERR_INVALID_ARGUMENT, "index");
  CHECK_ERROR(dener_config_field_info_get(0, -1, &f), DENER_ERR_INVALID_ARGUMENT, "index");
  CHECK_ERROR(dener_config_field_info_get(0, 0, NULL), DENER_ERR_NULL_POINTER, "info");
  f.struct_size = 3;
  CHECK_ERROR(dener_config_field_info_get(0, 0, &f), DENER_ERR_STRUCT_SIZE, "struct_size");
}

int main(void) {
  test_versions(); /* first: checks that dener_last_error() starts empty */
  test_status_names();
  test_config_default();
  test_vecenv_config_default();
  test_config_validate();
  test_world_create();
  test_world_get_config();
  test_world_info();
  test_world_step();
  test_world_observe_mpe();
  test_world_observe_local();
  test_world_rewards();
  test_world_state();
  test_world_finite();
  test_world_reset();
  test_world_neighbours();
  test_world_network_stats();
  test_vecenv_create();
  test_vecenv_run();
  test_vecenv_no_auto_reset();
  test_vecenv_errors();
  test_destroy_null();
  test_config_reflection();
  printf("%d passed, %d failed\n", g_passed, g_failed);
  return g_failed == 0 ? 0 : 1;
}
