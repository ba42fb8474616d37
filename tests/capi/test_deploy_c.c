/*
 * test_deploy_c.c - the deployment controller's C ABI (dener_deploy_*) from plain C99.
 *
 * Every entry point: the happy path and every error path (NULL handles and pointers, wrong
 * struct_size, a setpoint buffer one short, bad config fields, NaN/Inf and out-of-range poses,
 * time going backwards, bad obstacle counts, takeoff during an emergency stop). Each rejected call
 * must return the documented status, name the argument in dener_last_error(), and leave the
 * controller as it was: a twin controller fed the same good calls ticks to bit-identical setpoints.
 * Last, dener_deploy_tick and dener_deploy_pose_set allocate nothing, counted at the malloc level.
 *
 * The policy is made here: dener_trainer_create + dener_trainer_export_policy (an untrained
 * actor is enough for the mechanics) in a temporary directory.
 *
 * Compiled with -std=c99 -Wall -Wextra -pedantic -Werror; links only libdener (and libm).
 * The last line of the output is "N passed, M failed"; the exit status is non-zero on failure.
 */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "dener/dener.h"

/* =============================================================================================
 * Allocation counter (whole process, malloc level): under AddressSanitizer its malloc hook;
 * with glibc otherwise, malloc/calloc/realloc/free defined here forward to glibc's __libc_* entry
 * points (the executable's definitions interpose libc's for libdener and libstdc++ too).
 * =========================================================================================== */

static volatile int g_counting = 0;
static volatile long g_allocations = 0;
static void note_allocation(void) {
  if (g_counting) ++g_allocations;
}

#if defined(__SANITIZE_ADDRESS__)
int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, size_t),
                                              void (*free_hook)(const volatile void*));
static void count_malloc_hook(const volatile void* p, size_t n) {
  (void)p;
  (void)n;
  note_allocation();
}
static void count_free_hook(const volatile void* p) { (void)p; }
static int install_counter(void) {
  return __sanitizer_install_malloc_and_free_hooks(count_malloc_hook, count_free_hook) != 0;
}
#elif defined(__GLIBC__)
/* Default visibility: the build compiles with -fvisibility=hidden, and a hidden malloc would
 * interpose nothing outside this executable. */
#define DENER_TEST_EXPORT __attribute__((visibility("default")))
void* __libc_malloc(size_t n);
void* __libc_calloc(size_t n, size_t m);
void* __libc_realloc(void* p, size_t n);
void __libc_free(void* p);
DENER_TEST_EXPORT void* malloc(size_t n) {
  note_allocation();
  return __libc_malloc(n);
}
DENER_TEST_EXPORT void* calloc(size_t n, size_t m) {
  note_allocation();
  return __libc_calloc(n, m);
}
DENER_TEST_EXPORT void* realloc(void* p, size_t n) {
  note_allocation();
  return __libc_realloc(p, n);
}
DENER_TEST_EXPORT void free(void* p) { __libc_free(p); }
static int install_counter(void) { return 1; }
#else
static int install_counter(void) { return 0; }
#endif

/* =============================================================================================
 * Harness: tests/capi/check.h
 * =========================================================================================== */

#include "check.h"


/* =============================================================================================
 * Fixture: a policy file (3 pursuers, 1 evader, 2 obstacles, local observation, arena L = 2)
 * =========================================================================================== */

enum { NP = 3, NE = 1, NO = 2, ND = NP + NE };

static char g_dir[512];
static char g_policy_path[600];

static int make_policy_file(void) {
  dener_world_config wc;
  dener_trainer_config tc;
  dener_trainer* t = NULL;
  const char* tmp = getenv("TMPDIR");
  int ok;
  snprintf(g_dir, sizeof g_dir, "%s/dener_deploy_c_XXXXXX", (tmp && tmp[0]) ? tmp : "/tmp");
  if (mkdtemp(g_dir) == NULL) return 0;
  snprintf(g_policy_path, sizeof g_policy_path, "%s/policy.safetensors", g_dir);
  dener_world_config_default(&wc, sizeof wc);
  wc.obs_mode = DENER_OBS_LOCAL;
  wc.arena_half_size = 2.0;
  wc.sensing_range = 1.0;
  dener_trainer_config_default(&tc, sizeof tc);
  tc.hidden = 16;
  tc.n_worlds = 1;
  tc.n_threads = 1;
  tc.replay_capacity = 200;
  tc.batch_size = 8;
  tc.learning_starts = 8;
  ok = CHECK_OK(dener_trainer_create(&wc, &tc, &t)) && CHECK_OK(dener_trainer_export_policy(t, g_policy_path));
  dener_trainer_destroy(t);
  return ok;
}

static void remove_policy_file(void) {
  remove(g_policy_path);
  rmdir(g_dir);
}

static dener_deploy_config default_cfg(const dener_policy* p) {
  dener_deploy_config c;
  memset(&c, 0, sizeof c);
  c.struct_size = sizeof c;
  dener_policy_deploy_config_get(p, &c);
  return c;
}

/* The drones' heights: on the ground at first; follow() makes each pursuer's the z of its last
 * setpoint (drones that do what they are told: the controller checks that they do). */
static double g_z[ND] = {0.05, 0.05, 0.05, 0.5};
static void follow(const dener_deploy_setpoint* sp) {
  int i;
  for (i = 0; i < NP; ++i) g_z[i] = sp[i].z > 0.05 ? sp[i].z : 0.05;
}

/* Drone i's pose at time t: pursuers on a circle that turns slowly, the evader crossing. */
static dener_deploy_pose pose_at(int i, double t) {
  dener_deploy_pose p;
  const double a = 0.4 * t + 2.1 * i;
  p.t = t;
  p.x = i < NP ? 1.2 * cos(a) : -1.5 + 0.2 * t;
  p.y = i < NP ? 1.2 * sin(a) : 0.2;
  p.z = g_z[i];
  p.yaw = 0.0;
  return p;
}

static int feed_all(dener_deploy* d, double t) {
  int i, ok = 1;
  for (i = 0; i < ND; ++i) {
    const dener_deploy_pose p = pose_at(i, t);
    ok = ok && dener_deploy_pose_set(d, i, &p) == DENER_OK;
  }
  return ok;
}

/* Both controllers get the same poses and tick at t: are their setpoints bit-identical? */
static int same_tick(dener_deploy* a, dener_deploy* b, double t) {
  dener_deploy_setpoint sa[NP], sb[NP];
  memset(sa, 0, sizeof sa);
  memset(sb, 0, sizeof sb);
  if (!feed_all(a, t) || !feed_all(b, t)) return 0;
  if (dener_deploy_tick(a, t, sa, NP) != DENER_OK || dener_deploy_tick(b, t, sb, NP) != DENER_OK) return 0;
  follow(sa);
  return memcmp(sa, sb, sizeof sa) == 0;
}

static dener_deploy_status status_of(const dener_deploy* d) {
  dener_deploy_status s;
  memset(&s, 0, sizeof s);
  s.struct_size = sizeof s;
  dener_deploy_status_get(d, &s);
  return s;
}

/* =============================================================================================
 * Tests
 * =========================================================================================== */

static void test_config_default(void) {
  dener_deploy_config c;
  memset(&c, 0, sizeof c);
  CHECK_ERROR(dener_deploy_config_default(NULL, sizeof c), DENER_ERR_NULL_POINTER, "cfg");
  CHECK_ERROR(dener_deploy_config_default(&c, sizeof c - 1), DENER_ERR_STRUCT_SIZE, "struct_size");
  CHECK_ERROR(dener_deploy_config_default(&c, sizeof c + 8), DENER_ERR_STRUCT_SIZE, "struct_size");
  CHECK(c.struct_size == 0); /* untouched by the failed calls */

  CHECK_OK(dener_deploy_config_default(&c, sizeof c));
  CHECK(c.struct_size == sizeof c);
  CHECK(c.rate_hz == 20.0 && c.altitude == 0.5 && c.world_scale == 1.0);
  CHECK(c.fence_min[0] == -1.0 && c.fence_min[1] == -1.0 && c.fence_min[2] == 0.0); /* L = 1 */
  CHECK(c.fence_max[0] == 1.0 && c.fence_max[1] == 1.0 && c.fence_max[2] == 1.5);
  CHECK(c.max_step == 0.1 && c.stale_hold_s == 0.3 && c.stale_land_s == 1.5);
  CHECK(c.takeoff_speed == 0.3 && c.land_speed == 0.3 && c.pose_margin == 1.0 && c.horizon_steps == 1);
}

/* dener_policy_deploy_config_get: the defaults, with the fence of the policy's arena. */
static void test_policy_config(const dener_policy* p) {
  dener_deploy_config c, defaults, before;
  dener_world_config w;
  memset(&w, 0, sizeof w);
  w.struct_size = sizeof w;
  CHECK_OK(dener_policy_world_config_get(p, &w));
  CHECK(w.arena_half_size == 2.0); /* make_policy_file's world */
  memset(&defaults, 0, sizeof defaults);
  CHECK_OK(dener_deploy_config_default(&defaults, sizeof defaults));

  /* Errors: *cfg is left as it was. */
  memset(&c, 0x5a, sizeof c);
  c.struct_size = sizeof c;
  memcpy(&before, &c, sizeof c); /* padding included */
  CHECK_ERROR(dener_policy_deploy_config_get(NULL, &c), DENER_ERR_NULL_POINTER, "policy");
  CHECK_ERROR(dener_policy_deploy_config_get(p, NULL), DENER_ERR_NULL_POINTER, "cfg");
  CHECK(memcmp(&c, &before, sizeof c) == 0);
  c.struct_size = 0;
  CHECK_ERROR(dener_policy_deploy_config_get(p, &c), DENER_ERR_STRUCT_SIZE, "cfg->struct_size");
  c.struct_size = (uint32_t)sizeof c - 1;
  CHECK_ERROR(dener_policy_deploy_config_get(p, &c), DENER_ERR_STRUCT_SIZE, "cfg->struct_size");
  c.struct_size = (uint32_t)sizeof c + 8;
  CHECK_ERROR(dener_policy_deploy_config_get(p, &c), DENER_ERR_STRUCT_SIZE, "cfg->struct_size");
  c.struct_size = sizeof c;
  CHECK(memcmp(&c, &before, sizeof c) == 0);

  c.struct_size = sizeof c;
  CHECK_OK(dener_policy_deploy_config_get(p, &c));
  CHECK(c.struct_size == sizeof c);
  CHECK(c.fence_min[0] == -w.arena_half_size && c.fence_min[1] == -w.arena_half_size && c.fence_min[2] == 0.0);
  CHECK(c.fence_max[0] == w.arena_half_size && c.fence_max[1] == w.arena_half_size && c.fence_max[2] == 1.5);
  /* Every other field is dener_deploy_config_default's. */
  CHECK(c.rate_hz == defaults.rate_hz && c.altitude == defaults.altitude && c.world_scale == defaults.world_scale);
  CHECK(c.max_step == defaults.max_step && c.stale_hold_s == defaults.stale_hold_s &&
        c.stale_land_s == defaults.stale_land_s);
  CHECK(c.takeoff_speed == defaults.takeoff_speed && c.land_speed == defaults.land_speed &&
        c.pose_margin == defaults.pose_margin && c.horizon_steps == defaults.horizon_steps);
}

static void test_create(dener_policy* p) {
  dener_deploy_config c = default_cfg(p);
  dener_deploy* d = (dener_deploy*)&c; /* garbage: create must overwrite it on error */
  int32_t np = -1, ne = -1, no = -1;

  CHECK_ERROR(dener_deploy_create(p, &c, NULL), DENER_ERR_NULL_POINTER, "out");
  CHECK_ERROR(dener_deploy_create(NULL, &c, &d), DENER_ERR_NULL_POINTER, "policy");
  CHECK(d == NULL);
  CHECK_ERROR(dener_deploy_create(p, NULL, &d), DENER_ERR_NULL_POINTER, "cfg");
  c.struct_size = 8;
  CHECK_ERROR(dener_deploy_create(p, &c, &d), DENER_ERR_STRUCT_SIZE, "cfg");
  CHECK(d == NULL);

#define BAD_FIELD(field_expr, value, name)                                          \
  do {                                                                              \
    c = default_cfg(p);                                                             \
    c.field_expr = (value);                                                         \
    CHECK_ERROR(dener_deploy_create(p, &c, &d), DENER_ERR_INVALID_ARGUMENT, name);  \
    CHECK(d == NULL);                                                               \
  } while (0)
  BAD_FIELD(rate_hz, 0.0, "rate_hz");
  BAD_FIELD(rate_hz, NAN, "rate_hz");
  BAD_FIELD(altitude, 1.6, "altitude");
  BAD_FIELD(altitude, -0.1, "altitude");
  BAD_FIELD(world_scale, 0.0, "world_scale");
  BAD_FIELD(fence_max[1], -2.0, "fence_max");
  BAD_FIELD(fence_min[0], INFINITY, "fence_min");
  BAD_FIELD(max_step, -0.1, "max_step");
  BAD_FIELD(stale_hold_s, 0.0, "stale_hold_s");
  BAD_FIELD(stale_land_s, 0.2, "stale_land_s");
  BAD_FIELD(takeoff_speed, 0.0, "takeoff_speed");
  BAD_FIELD(land_speed, -1.0, "land_speed");
  BAD_FIELD(pose_margin, NAN, "pose_margin");
  BAD_FIELD(horizon_steps, 0, "horizon_steps");
  BAD_FIELD(horizon_steps, 1001, "horizon_steps");
  BAD_FIELD(max_pose_lead_s, -0.5, "max_pose_lead_s");
  BAD_FIELD(max_pose_speed, 0.0, "max_pose_speed");
  BAD_FIELD(max_tracking_error, INFINITY, "max_tracking_error");
  BAD_FIELD(tracking_timeout_s, -1.0, "tracking_timeout_s");
  BAD_FIELD(landed_z, 0.5, "landed_z"); /* not below the altitude 0.5 */
#undef BAD_FIELD

  c = default_cfg(p);
  CHECK_OK(dener_deploy_create(p, &c, &d));
  CHECK(d != NULL);
  CHECK_ERROR(dener_deploy_counts_get(NULL, &np, &ne, &no), DENER_ERR_NULL_POINTER, "deploy");
  CHECK_OK(dener_deploy_counts_get(d, &np, &ne, &no));
  CHECK(np == NP && ne == NE && no == NO);
  CHECK_OK(dener_deploy_counts_get(d, NULL, NULL, NULL));
  dener_deploy_destroy(d);
  dener_deploy_destroy(NULL);
}

/* A caller compiled against 0.2's header passes the struct up to horizon_steps:
 * accepted by every call that takes the config, the bytes past it neither read nor written, and
 * the appended fields (max_pose_lead_s .. landed_z) take their defaults. */
static void test_config_of_0_2(dener_policy* p) {
  const size_t old_size = offsetof(dener_deploy_config, max_pose_lead_s);
  dener_deploy_config c, ref;
  dener_deploy* d = NULL;
  dener_deploy_setpoint sp[NP];
  dener_deploy_pose pose;
  int i;
  /* dener_deploy_config_default and dener_policy_deploy_config_get write only old_size bytes. */
  memset(&c, 0xAB, sizeof c);
  CHECK_OK(dener_deploy_config_default(&c, old_size));
  CHECK(c.struct_size == old_size && c.rate_hz == 20.0 && c.horizon_steps == 1);
  memset(&ref, 0xAB, sizeof ref);
  CHECK(memcmp(&c.max_pose_lead_s, &ref.max_pose_lead_s, sizeof c - old_size) == 0);
  memset(&c, 0xAB, sizeof c);
  c.struct_size = (uint32_t)old_size;
  CHECK_OK(dener_policy_deploy_config_get(p, &c));
  CHECK(c.struct_size == old_size && c.fence_max[0] == 2.0);
  CHECK(memcmp(&c.max_pose_lead_s, &ref.max_pose_lead_s, sizeof c - old_size) == 0);
  /* Create: the bytes past old_size are garbage (landed_z NaN, max_pose_speed -1 would be
   * refused if read); the defaults apply. */
  c.max_pose_speed = -1.0;
  c.landed_z = NAN;
  if (!CHECK_OK(dener_deploy_create(p, &c, &d))) return;
  /* The default max_pose_speed (5 m/s) is in force: 0.3 m in 0.05 s (6 m/s) is rejected,
   * 0.2 m (4 m/s) accepted. */
  for (i = 0; i < ND; ++i) {
    pose = pose_at(i, 0.0);
    CHECK_OK(dener_deploy_pose_set(d, i, &pose));
  }
  CHECK_OK(dener_deploy_tick(d, 0.0, sp, NP));
  pose = pose_at(0, 0.0);
  pose.t = 0.05;
  pose.x += 0.3;
  CHECK_ERROR(dener_deploy_pose_set(d, 0, &pose), DENER_ERR_INVALID_ARGUMENT, "max_pose_speed");
  pose.x -= 0.1;
  CHECK_OK(dener_deploy_pose_set(d, 0, &pose));
  dener_deploy_destroy(d);
  /* A size between the old and today's is none the library knows. */
  c.struct_size = (uint32_t)old_size + 8;
  CHECK_ERROR(dener_deploy_create(p, &c, &d), DENER_ERR_STRUCT_SIZE, "cfg");
  CHECK(d == NULL);
}

/* Every rejected call on `a` leaves it the twin of `b`. */
static void test_rejections(dener_policy* p) {
  dener_deploy_config c = default_cfg(p);
  dener_deploy *a = NULL, *b = NULL;
  dener_deploy_setpoint sp[NP];
  dener_deploy_pose pose;
  dener_deploy_status sa, sb;
  const double obstacles[2 * NO] = {0.5, 0.5, -0.5, -0.5};
  double bad_obstacles[2 * NO] = {0.5, 0.5, -0.5, -0.5};
  double t = 0.0;
  int k;
  if (!CHECK_OK(dener_deploy_create(p, &c, &a)) || !CHECK_OK(dener_deploy_create(p, &c, &b))) goto done;
  CHECK_OK(dener_deploy_obstacles_set(a, obstacles, 2 * NO));
  CHECK_OK(dener_deploy_obstacles_set(b, obstacles, 2 * NO));
  CHECK_OK(dener_deploy_takeoff(a));
  CHECK_OK(dener_deploy_takeoff(b));
  for (k = 0; k < 60; ++k, t += 0.05) CHECK(same_tick(a, b, t));
  sa = status_of(a);
  CHECK(sa.n_mode[DENER_DEPLOY_CHASE] == NP);

  /* set_pose */
  pose = pose_at(0, t);
  CHECK_ERROR(dener_deploy_pose_set(NULL, 0, &pose), DENER_ERR_NULL_POINTER, "deploy");
  CHECK_ERROR(dener_deploy_pose_set(a, 0, NULL), DENER_ERR_NULL_POINTER, "pose");
  CHECK_ERROR(dener_deploy_pose_set(a, -1, &pose), DENER_ERR_INVALID_ARGUMENT, "drone");
  CHECK_ERROR(dener_deploy_pose_set(a, ND, &pose), DENER_ERR_INVALID_ARGUMENT, "drone");
  pose.x = NAN;
  CHECK_ERROR(dener_deploy_pose_set(a, 0, &pose), DENER_ERR_INVALID_ARGUMENT, "x");
  pose = pose_at(1, t);
  pose.z = -INFINITY;
  CHECK_ERROR(dener_deploy_pose_set(a, 1, &pose), DENER_ERR_INVALID_ARGUMENT, "z");
  pose = pose_at(1, t);
  pose.yaw = NAN;
  CHECK_ERROR(dener_deploy_pose_set(a, 1, &pose), DENER_ERR_INVALID_ARGUMENT, "yaw");
  pose = pose_at(1, t);
  pose.t = INFINITY;
  CHECK_ERROR(dener_deploy_pose_set(a, 1, &pose), DENER_ERR_INVALID_ARGUMENT, "t");
  pose = pose_at(2, t);
  pose.y = 3.0 + 1e-9; /* fence 2 + margin 1 */
  CHECK_ERROR(dener_deploy_pose_set(a, 2, &pose), DENER_ERR_INVALID_ARGUMENT, "y");
  pose = pose_at(2, t);
  pose.z = 2.6; /* fence 1.5 + margin 1 */
  CHECK_ERROR(dener_deploy_pose_set(a, 2, &pose), DENER_ERR_INVALID_ARGUMENT, "z");
  pose = pose_at(3, t - 0.1); /* the evader's previous pose is at t - 0.05 */
  CHECK_ERROR(dener_deploy_pose_set(a, 3, &pose), DENER_ERR_INVALID_ARGUMENT, "t");
  /* Issue 15: a stamp 30 s ahead of the controller's clock; a teleport (1 m in 0.05 s). */
  pose = pose_at(0, t + 30.0);
  CHECK_ERROR(dener_deploy_pose_set(a, 0, &pose), DENER_ERR_INVALID_ARGUMENT, "max_pose_lead_s");
  pose = pose_at(0, t);
  pose.x += 1.0;
  CHECK_ERROR(dener_deploy_pose_set(a, 0, &pose), DENER_ERR_INVALID_ARGUMENT, "max_pose_speed");
  sa = status_of(a);
  sb = status_of(b);
  CHECK(sa.poses_rejected == sb.poses_rejected + 11); /* every rejection with a handle counts */
  CHECK(sa.poses_accepted == sb.poses_accepted);
  CHECK(same_tick(a, b, t));
  t += 0.05;

  /* set_obstacles */
  CHECK_ERROR(dener_deploy_obstacles_set(NULL, obstacles, 2 * NO), DENER_ERR_NULL_POINTER, "deploy");
  CHECK_ERROR(dener_deploy_obstacles_set(a, NULL, 2 * NO), DENER_ERR_NULL_POINTER, "xy");
  CHECK_ERROR(dener_deploy_obstacles_set(a, obstacles, 2 * NO - 1), DENER_ERR_INVALID_ARGUMENT, "n");
  CHECK_ERROR(dener_deploy_obstacles_set(a, obstacles, 2 * NO + 2), DENER_ERR_INVALID_ARGUMENT, "n");
  bad_obstacles[3] = NAN;
  CHECK_ERROR(dener_deploy_obstacles_set(a, bad_obstacles, 2 * NO), DENER_ERR_INVALID_ARGUMENT, "xy");
  CHECK(same_tick(a, b, t));
  t += 0.05;

  /* tick */
  CHECK_ERROR(dener_deploy_tick(NULL, t, sp, NP), DENER_ERR_NULL_POINTER, "deploy");
  CHECK_ERROR(dener_deploy_tick(a, t, NULL, NP), DENER_ERR_NULL_POINTER, "setpoints");
  CHECK_ERROR(dener_deploy_tick(a, t, sp, NP - 1), DENER_ERR_BUFFER_TOO_SMALL, "setpoints");
  CHECK_ERROR(dener_deploy_tick(a, NAN, sp, NP), DENER_ERR_INVALID_ARGUMENT, "now");
  CHECK_ERROR(dener_deploy_tick(a, INFINITY, sp, NP), DENER_ERR_INVALID_ARGUMENT, "now");
  CHECK_ERROR(dener_deploy_tick(a, t - 0.1, sp, NP), DENER_ERR_INVALID_ARGUMENT, "now"); /* before the last tick */
  CHECK(status_of(a).ticks == status_of(b).ticks);
  CHECK(same_tick(a, b, t));
  t += 0.05;

  /* takeoff, land, estop, status */
  CHECK_ERROR(dener_deploy_takeoff(NULL), DENER_ERR_NULL_POINTER, "deploy");
  CHECK_ERROR(dener_deploy_land(NULL), DENER_ERR_NULL_POINTER, "deploy");
  CHECK_ERROR(dener_deploy_estop(NULL, 1), DENER_ERR_NULL_POINTER, "deploy");
  CHECK_ERROR(dener_deploy_status_get(NULL, &sa), DENER_ERR_NULL_POINTER, "deploy");
  CHECK_ERROR(dener_deploy_status_get(a, NULL), DENER_ERR_NULL_POINTER, "status");
  sa.struct_size = 4;
  CHECK_ERROR(dener_deploy_status_get(a, &sa), DENER_ERR_STRUCT_SIZE, "status");
  /* 0.1's struct, without the appended setpoints_rejected, is accepted and that field not written. */
  memset(&sa, 0xAB, sizeof sa);
  sa.struct_size = (uint32_t)offsetof(dener_deploy_status, setpoints_rejected);
  CHECK_OK(dener_deploy_status_get(a, &sa));
  memset(&sb, 0xAB, sizeof sb);
  CHECK(memcmp(&sa.setpoints_rejected, &sb.setpoints_rejected, sizeof sa.setpoints_rejected) == 0);
  CHECK(sa.ticks == status_of(a).ticks);
  /* 0.2's struct, without tracking_failures: accepted, that field not written. */
  memset(&sa, 0xAB, sizeof sa);
  sa.struct_size = (uint32_t)offsetof(dener_deploy_status, tracking_failures);
  CHECK_OK(dener_deploy_status_get(a, &sa));
  CHECK(sa.setpoints_rejected == 0);
  CHECK(memcmp(&sa.tracking_failures, &sb.tracking_failures, sizeof sa.tracking_failures) == 0);
  sa.struct_size = (uint32_t)offsetof(dener_deploy_status, tracking_failures) + 4; /* no such size */
  CHECK_ERROR(dener_deploy_status_get(a, &sa), DENER_ERR_STRUCT_SIZE, "status");
  CHECK(same_tick(a, b, t));
  t += 0.05;

  /* The emergency stop on both; takeoff is refused while it is engaged. */
  CHECK_OK(dener_deploy_estop(a, 1));
  CHECK_OK(dener_deploy_estop(b, 1));
  CHECK_ERROR(dener_deploy_takeoff(a), DENER_ERR_STATE, "emergency");
  CHECK(same_tick(a, b, t));
done:
  dener_deploy_destroy(a);
  dener_deploy_destroy(b);
}

/* The flight through the C ABI: takeoff, chase inside the fence, estop at once, stale pose. */
static void test_flight(dener_policy* p) {
  dener_deploy_config c = default_cfg(p);
  dener_deploy* d = NULL;
  dener_deploy_setpoint sp[NP + 2], prev[NP];
  dener_deploy_status s;
  double t = 0.0;
  int k, i, chase_ticks = 0, fence_ok = 1, step_ok = 1, have_prev = 0;
  memset(prev, 0, sizeof prev);
  c.fence_min[0] = -1.0; /* tighter than the poses (radius 1.2 circle): the clamp must act */
  c.fence_max[0] = 1.0;
  c.max_step = 0.05;
  if (!CHECK_OK(dener_deploy_create(p, &c, &d))) return;
  for (i = 0; i < NP; ++i) g_z[i] = 0.05;

  /* WAITING until a pose; nothing flies before takeoff. */
  CHECK_OK(dener_deploy_tick(d, t, sp, NP + 2));
  CHECK(sp[0].mode == DENER_DEPLOY_WAITING && sp[0].drone == 0 && sp[2].drone == 2);
  CHECK(feed_all(d, t));
  CHECK_OK(dener_deploy_tick(d, t, sp, NP));
  CHECK(sp[0].mode == DENER_DEPLOY_LANDED);
  s = status_of(d);
  CHECK(s.ticks == 2 && s.poses_accepted == ND && s.poses_rejected == 0 && s.estop == 0 && s.setpoints_rejected == 0 &&
        s.tracking_failures == 0);
  CHECK(s.n_mode[DENER_DEPLOY_LANDED] == NP);

  CHECK_OK(dener_deploy_takeoff(d));
  for (k = 0; k < 150; ++k) {
    t += 0.05;
    CHECK(feed_all(d, t));
    CHECK_OK(dener_deploy_tick(d, t, sp, NP));
    follow(sp);
    for (i = 0; i < NP; ++i) {
      if (sp[i].x < c.fence_min[0] || sp[i].x > c.fence_max[0] || sp[i].z < 0.0 || sp[i].z > 1.5) fence_ok = 0;
      if (have_prev) {
        const double dx = sp[i].x - prev[i].x, dy = sp[i].y - prev[i].y, dz = sp[i].z - prev[i].z;
        if (sqrt(dx * dx + dy * dy + dz * dz) > c.max_step * (1 + 1e-12)) step_ok = 0;
      }
      prev[i] = sp[i];
    }
    have_prev = 1;
    if (sp[0].mode == DENER_DEPLOY_CHASE) ++chase_ticks;
  }
  CHECK(fence_ok);
  CHECK(step_ok);
  CHECK(chase_ticks > 100);
  CHECK(sp[0].z == c.altitude);

  /* The emergency stop acts at once, before the next tick. */
  CHECK_OK(dener_deploy_estop(d, 1));
  s = status_of(d);
  CHECK(s.estop != 0 && s.n_mode[DENER_DEPLOY_ESTOP] == NP && s.n_mode[DENER_DEPLOY_CHASE] == 0);
  t += 0.05;
  CHECK(feed_all(d, t));
  CHECK_OK(dener_deploy_tick(d, t, sp, NP));
  CHECK(sp[0].mode == DENER_DEPLOY_ESTOP && sp[1].mode == DENER_DEPLOY_ESTOP && sp[2].mode == DENER_DEPLOY_ESTOP);
  /* Released while the poses say airborne: LAND, not LANDED (no chase either). */
  CHECK_OK(dener_deploy_estop(d, 0));
  s = status_of(d);
  CHECK(s.n_mode[DENER_DEPLOY_LAND] == NP && s.n_mode[DENER_DEPLOY_LANDED] == 0);
  /* The drones follow the landing ramp down: LANDED once their poses are on the ground. */
  for (k = 0; k < 60; ++k) {
    t += 0.05;
    CHECK(feed_all(d, t));
    CHECK_OK(dener_deploy_tick(d, t, sp, NP));
    follow(sp);
    CHECK(sp[0].mode == DENER_DEPLOY_LAND || sp[0].mode == DENER_DEPLOY_LANDED);
  }
  CHECK(sp[0].mode == DENER_DEPLOY_LANDED); /* no chase until takeoff again */

  /* Fly again, then pursuer 0's pose stops: HOLD after stale_hold_s. */
  CHECK_OK(dener_deploy_takeoff(d));
  for (k = 0; k < 60; ++k) {
    t += 0.05;
    CHECK(feed_all(d, t));
    CHECK_OK(dener_deploy_tick(d, t, sp, NP));
    follow(sp);
  }
  CHECK(sp[0].mode == DENER_DEPLOY_CHASE);
  for (k = 0; k < 8; ++k) { /* 0.4 s > 0.3 s */
    t += 0.05;
    for (i = 1; i < ND; ++i) {
      const dener_deploy_pose ps = pose_at(i, t);
      CHECK_OK(dener_deploy_pose_set(d, i, &ps));
    }
    CHECK_OK(dener_deploy_tick(d, t, sp, NP));
    follow(sp);
  }
  CHECK(sp[0].mode == DENER_DEPLOY_HOLD && sp[1].mode == DENER_DEPLOY_CHASE);
  CHECK(status_of(d).tracking_failures == 0);
  CHECK(sp[0].vx == 0.0 && sp[0].vy == 0.0);
  CHECK_OK(dener_deploy_land(d));
  CHECK(status_of(d).n_mode[DENER_DEPLOY_LAND] == NP);
  dener_deploy_destroy(d);
}

/* dener_deploy_tick and dener_deploy_pose_set allocate nothing, in every mode. */
static void test_no_allocation(dener_policy* p) {
  dener_deploy_config c = default_cfg(p);
  dener_deploy* d = NULL;
  dener_deploy_setpoint sp[NP];
  double t = 0.0;
  int k, i, ok = 1, modes_seen = 0;
  void* volatile probe;
  if (!install_counter()) {
    printf("allocation test skipped: no malloc counter on this platform\n");
    return;
  }
  /* The counter sees libdener's allocations too (create allocates its buffers). */
  g_allocations = 0;
  g_counting = 1;
  ok = dener_deploy_create(p, &c, &d) == DENER_OK;
  g_counting = 0;
  if (!CHECK(ok)) return;
  CHECK(g_allocations >= 3);
  CHECK_OK(dener_deploy_takeoff(d));
  for (i = 0; i < NP; ++i) g_z[i] = 0.05;
  /* Warm-up outside the window: the first call on this thread sets up its error string. */
  ok = feed_all(d, t) && dener_deploy_tick(d, t, sp, NP) == DENER_OK;
  follow(sp);

  g_allocations = 0;
  g_counting = 1;
  probe = malloc(64); /* the counter works: a control allocation is seen */
  g_counting = 0;
  free(probe);
  CHECK(g_allocations >= 1);

  g_allocations = 0;
  g_counting = 1;
  for (k = 0; k < 150; ++k) {
    t += 0.05;
    /* Pursuer 0's pose stops after tick 100: HOLD, then LAND inside the window. */
    for (i = (k < 100 ? 0 : 1); i < ND; ++i) {
      const dener_deploy_pose ps = pose_at(i, t);
      ok = ok && dener_deploy_pose_set(d, i, &ps) == DENER_OK;
    }
    ok = ok && dener_deploy_tick(d, t, sp, NP) == DENER_OK;
    follow(sp);
    modes_seen |= 1 << sp[0].mode;
  }
  g_counting = 0;
  CHECK(ok);
  CHECK(g_allocations == 0);
  if (g_allocations != 0) fprintf(stderr, "    %ld allocations in 150 ticks\n", g_allocations);
  CHECK(modes_seen & (1 << DENER_DEPLOY_TAKEOFF));
  CHECK(modes_seen & (1 << DENER_DEPLOY_CHASE));
  CHECK(modes_seen & (1 << DENER_DEPLOY_HOLD));
  CHECK(modes_seen & (1 << DENER_DEPLOY_LAND));
  dener_deploy_destroy(d);
}

int main(void) {
  dener_policy* p = NULL;
  if (make_policy_file() && CHECK_OK(dener_policy_load(g_policy_path, &p))) {
    test_config_default();
    test_policy_config(p);
    test_create(p);
    test_config_of_0_2(p);
    test_rejections(p);
    test_flight(p);
    test_no_allocation(p);
  }
  dener_policy_destroy(p);
  remove_policy_file();
  printf("%d passed, %d failed\n", g_passed, g_failed);
  return g_failed == 0 ? 0 : 1;
}
