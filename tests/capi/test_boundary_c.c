/*
 * One C ABI boundary for the three libraries, from plain C99: libdener (dener.h),
 * libdener_render (render.h) and, when it is built, libdener_dds (dds.h).
 *  - struct_size: every *_default call, every output struct and every input struct of each
 *    library follows the same rule: sizeof - 1, sizeof + 8 and 0 are DENER_ERR_STRUCT_SIZE with
 *    a message naming struct_size and nothing written; the published sizes (the first one and
 *    today's) are accepted, and only that many bytes are written.
 *  - last errors: a failing call of one library sets its own last error ("function: ...") and
 *    leaves the other two libraries' as they were; a successful call clears only its own.
 * Exit status 0 = pass.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "check.h"
#include "dener/dener.h"
#include "dener/render.h"
#ifdef DENER_TEST_DDS
#include "dener/dds.h"
#endif

/* ----- scratch memory, larger than any struct, with a pattern to see what was written ----- */

#define SCRATCH_BYTES 1024
#define PATTERN 0xAB

static union {
  double d;
  uint64_t u;
  void* p;
  unsigned char bytes[SCRATCH_BYTES];
} g_buf, g_before;

static void fill_pattern(void) { memset(g_buf.bytes, PATTERN, SCRATCH_BYTES); }

static uint32_t struct_size_of_buf(void) {
  uint32_t s;
  memcpy(&s, g_buf.bytes, sizeof s);
  return s;
}

static void set_struct_size_of_buf(size_t n) {
  const uint32_t s = (uint32_t)n;
  memcpy(g_buf.bytes, &s, sizeof s);
}

/* Are the bytes of g_buf from `from` on still the pattern? */
static int untouched_from(size_t from) {
  size_t i;
  for (i = from; i < SCRATCH_BYTES; ++i)
    if (g_buf.bytes[i] != PATTERN) return 0;
  return 1;
}

/* ----- the structs under test ------------------------------------------------------------ */

/* A struct_size-first struct, the sizes its library has published for it, whose last error. */
typedef struct sized {
  const char* name;
  size_t size;       /* sizeof as this test compiled it: today's published size */
  size_t first_size; /* the first published size (0.1.0's header) */
  last_error_fn last;
  size_t between_size; /* a struct that grew twice: the size in between (0.2's); 0: none */
} sized;

/* The rejected sizes, and the accepted ones of s. */
static size_t bad_size(const sized* s, int k) { return k == 0 ? s->size - 1 : k == 1 ? s->size + 8 : 0; }
#define N_BAD 3
static size_t good_size(const sized* s, int k) {
  return k == 0 ? s->first_size : k == 1 && s->between_size != 0 ? s->between_size : s->size;
}
#define N_GOOD 3

static void report(const sized* s, size_t n, const char* what) {
  fprintf(stderr, "    (%s, struct_size %u: %s)\n", s->name, (unsigned)n, what);
}

/* ----- *_default(out, struct_size) ----- */

typedef dener_status (*default_fn)(void* out, size_t struct_size);

static dener_status world_default(void* p, size_t n) { return dener_world_config_default(p, n); }
static dener_status vecenv_default(void* p, size_t n) { return dener_vecenv_config_default(p, n); }
static dener_status trainer_default(void* p, size_t n) { return dener_trainer_config_default(p, n); }
static dener_status eval_default(void* p, size_t n) { return dener_eval_config_default(p, n); }
static dener_status deploy_default(void* p, size_t n) { return dener_deploy_config_default(p, n); }
static dener_status render_default(void* p, size_t n) { return dener_render_options_default(p, n); }
#ifdef DENER_TEST_DDS
static dener_status dds_default(void* p, size_t n) { return dener_dds_options_default(p, n); }
#endif

static void check_default(const sized* s, default_fn fn) {
  int k;
  for (k = 0; k < N_BAD; ++k) {
    const size_t n = bad_size(s, k);
    fill_pattern();
    if (!CHECK_LIB_ERROR(fn(g_buf.bytes, n), DENER_ERR_STRUCT_SIZE, s->last, "struct_size")) report(s, n, "default");
    if (!CHECK(untouched_from(0))) report(s, n, "written although rejected");
  }
  for (k = 0; k < N_GOOD; ++k) {
    const size_t n = good_size(s, k);
    fill_pattern();
    if (!CHECK(fn(g_buf.bytes, n) == DENER_OK)) report(s, n, s->last());
    if (!CHECK(struct_size_of_buf() == n)) report(s, n, "struct_size not set to the caller's size");
    if (!CHECK(untouched_from(n))) report(s, n, "written past struct_size");
  }
}

/* ----- output structs: the caller sets struct_size, the library fills that many bytes ----- */

typedef dener_status (*output_fn)(const void* ctx, void* out);

static dener_status world_info(const void* w, void* out) { return dener_world_info_get(w, out); }
static dener_status world_config(const void* w, void* out) { return dener_world_config_get(w, out); }
static dener_status network_stats(const void* w, void* out) { return dener_world_network_stats_get(w, out); }
static dener_status step_metrics(const void* w, void* out) { return dener_world_metrics_get(w, out); }
static dener_status field_info(const void* unused, void* out) {
  (void)unused;
  return dener_config_field_info_get(DENER_CONFIG_WORLD, 0, out);
}
static dener_status trainer_world_config(const void* t, void* out) { return dener_trainer_config_get(t, out, NULL); }
static dener_status trainer_config(const void* t, void* out) { return dener_trainer_config_get(t, NULL, out); }
static dener_status render_layout(const void* w, void* out) { return dener_render_layout_get(w, NULL, out); }

static void check_output(const sized* s, output_fn fn, const void* ctx) {
  int k;
  for (k = 0; k < N_BAD; ++k) {
    const size_t n = bad_size(s, k);
    fill_pattern();
    set_struct_size_of_buf(n);
    memcpy(g_before.bytes, g_buf.bytes, SCRATCH_BYTES);
    if (!CHECK_LIB_ERROR(fn(ctx, g_buf.bytes), DENER_ERR_STRUCT_SIZE, s->last, "struct_size")) report(s, n, "output");
    if (!CHECK(memcmp(g_before.bytes, g_buf.bytes, SCRATCH_BYTES) == 0)) report(s, n, "written although rejected");
  }
  for (k = 0; k < N_GOOD; ++k) {
    const size_t n = good_size(s, k);
    fill_pattern();
    set_struct_size_of_buf(n);
    if (!CHECK(fn(ctx, g_buf.bytes) == DENER_OK)) report(s, n, s->last());
    if (!CHECK(struct_size_of_buf() == n)) report(s, n, "struct_size changed");
    if (!CHECK(untouched_from(n))) report(s, n, "written past struct_size");
  }
}

/* ----- input structs: filled by *_default, read up to their struct_size ----- */

typedef dener_status (*input_fn)(const void* in);

static dener_status world_validate(const void* in) { return dener_world_config_validate(in); }
static dener_status trainer_validate(const void* in) { return dener_trainer_config_validate(in); }
static dener_status render_validate(const void* in) { return dener_render_options_validate(in); }
#ifdef DENER_TEST_DDS
/* The defaults name no drones: a struct whose size was accepted fails on n_drones instead. */
static dener_status dds_create(const void* in) {
  dener_dds_node* node = NULL;
  const dener_status st = dener_dds_node_create(in, &node);
  dener_dds_node_destroy(node);
  return st;
}
#endif

/* accepted / field: what an accepted size gives (DENER_OK, or the error of the defaults). */
static void check_input(const sized* s, default_fn fill, input_fn fn, dener_status accepted, const char* field) {
  int k;
  for (k = 0; k < N_BAD + N_GOOD; ++k) {
    const size_t n = k < N_BAD ? bad_size(s, k) : good_size(s, k - N_BAD);
    fill_pattern();
    if (!CHECK(fill(g_buf.bytes, s->size) == DENER_OK)) report(s, s->size, s->last());
    set_struct_size_of_buf(n);
    if (k < N_BAD) {
      if (!CHECK_LIB_ERROR(fn(g_buf.bytes), DENER_ERR_STRUCT_SIZE, s->last, "struct_size")) report(s, n, "input");
    } else if (accepted == DENER_OK) {
      if (!CHECK(fn(g_buf.bytes) == DENER_OK)) report(s, n, s->last());
    } else if (!CHECK_LIB_ERROR(fn(g_buf.bytes), accepted, s->last, field)) {
      report(s, n, "input of an accepted size");
    }
  }
}

/* ----- the test programs' fixtures ----- */

static dener_world_config small_world(void) {
  dener_world_config c;
  memset(&c, 0, sizeof c);
  if (dener_world_config_default(&c, sizeof c) != DENER_OK) ++g_failed;
  c.n_pursuers = 3;
  c.n_evaders = 1;
  c.n_obstacles = 1;
  c.protocol = DENER_PROTOCOL_KNN;
  c.seed = 3;
  return c;
}

static dener_trainer_config small_trainer(void) {
  dener_trainer_config c;
  memset(&c, 0, sizeof c);
  if (dener_trainer_config_default(&c, sizeof c) != DENER_OK) ++g_failed;
  c.hidden = 16;
  c.batch_size = 32;
  c.learning_starts = 40;
  c.replay_capacity = 1000;
  c.n_threads = 1;
  return c;
}

static void test_struct_sizes(void) {
  /* libdener's structs. The trainer config has grown twice (algorithm in 0.2, the ppo_* fields
   * in 0.3), the world config and info in 0.3 (integration, rng_state). */
  const sized world_cfg = {"dener_world_config", sizeof(dener_world_config),
                           offsetof(dener_world_config, integration), dener_last_error, 0};
  const sized vecenv_cfg = {"dener_vecenv_config", sizeof(dener_vecenv_config), sizeof(dener_vecenv_config),
                            dener_last_error, 0};
  const sized trainer_cfg = {"dener_trainer_config", sizeof(dener_trainer_config),
                             offsetof(dener_trainer_config, algorithm), dener_last_error,
                             offsetof(dener_trainer_config, ppo_actor_lr)};
  const sized eval_cfg = {"dener_eval_config", sizeof(dener_eval_config), sizeof(dener_eval_config),
                          dener_last_error, 0};
  const sized deploy_cfg = {"dener_deploy_config", sizeof(dener_deploy_config), sizeof(dener_deploy_config),
                            dener_last_error, 0};
  const sized info = {"dener_world_info", sizeof(dener_world_info), offsetof(dener_world_info, rng_state),
                      dener_last_error, 0};
  const sized stats = {"dener_network_stats", sizeof(dener_network_stats), sizeof(dener_network_stats),
                       dener_last_error, 0};
  const sized metrics = {"dener_step_metrics", sizeof(dener_step_metrics), sizeof(dener_step_metrics),
                         dener_last_error, 0};
  const sized finfo = {"dener_config_field_info", sizeof(dener_config_field_info), sizeof(dener_config_field_info),
                       dener_last_error, 0};
  /* libdener_render's. */
  const sized ropts = {"dener_render_options", sizeof(dener_render_options), sizeof(dener_render_options),
                       dener_render_last_error, 0};
  const sized layout = {"dener_render_layout", sizeof(dener_render_layout), sizeof(dener_render_layout),
                        dener_render_last_error, 0};
  dener_world_config wc = small_world();
  dener_trainer_config tc = small_trainer();
  dener_world* world = NULL;
  dener_trainer* trainer = NULL;

  CHECK(sizeof(dener_trainer_config) <= SCRATCH_BYTES && sizeof(dener_world_config) <= SCRATCH_BYTES - 8);
  check_default(&world_cfg, world_default);
  check_default(&vecenv_cfg, vecenv_default);
  check_default(&trainer_cfg, trainer_default);
  check_default(&eval_cfg, eval_default);
  check_default(&deploy_cfg, deploy_default);
  check_default(&ropts, render_default);

  check_input(&world_cfg, world_default, world_validate, DENER_OK, "");
  check_input(&trainer_cfg, trainer_default, trainer_validate, DENER_OK, "");
  check_input(&ropts, render_default, render_validate, DENER_OK, "");

  if (!CHECK_OK(dener_world_create(&wc, &world))) return;
  if (!CHECK_OK(dener_trainer_create(&wc, &tc, &trainer))) {
    dener_world_destroy(world);
    return;
  }
  check_output(&info, world_info, world);
  check_output(&world_cfg, world_config, world);
  check_output(&stats, network_stats, world);
  check_output(&metrics, step_metrics, world);
  check_output(&finfo, field_info, NULL);
  check_output(&world_cfg, trainer_world_config, trainer);
  check_output(&trainer_cfg, trainer_config, trainer);
  check_output(&layout, render_layout, world);
  dener_trainer_destroy(trainer);
  dener_world_destroy(world);

#ifdef DENER_TEST_DDS
  {
    const sized dopts = {"dener_dds_options", sizeof(dener_dds_options), sizeof(dener_dds_options),
                         dener_dds_last_error, 0};
    check_default(&dopts, dds_default);
    check_input(&dopts, dds_default, dds_create, DENER_ERR_INVALID_ARGUMENT, "n_drones");
  }
#endif
}

/* ----- last errors ----------------------------------------------------------------------- */

#define MSG_BYTES 512

typedef struct saved {
  char capi[MSG_BYTES], render[MSG_BYTES], dds[MSG_BYTES];
} saved;

static void copy_msg(char* to, const char* from) {
  strncpy(to, from, MSG_BYTES - 1);
  to[MSG_BYTES - 1] = '\0';
}

static const char* dds_last(void) {
#ifdef DENER_TEST_DDS
  return dener_dds_last_error();
#else
  return "";
#endif
}

static saved save_all(void) {
  saved s;
  copy_msg(s.capi, dener_last_error());
  copy_msg(s.render, dener_render_last_error());
  copy_msg(s.dds, dds_last());
  return s;
}

/* The message begins "function: ". */
static int from_function(const char* msg, const char* function) {
  const size_t n = strlen(function);
  return strncmp(msg, function, n) == 0 && msg[n] == ':' && msg[n + 1] == ' ';
}

/* After a call of one library, the other two libraries' messages are those of `before`. */
static void check_others(const saved* before, const char* lib, const char* call) {
  const saved now = save_all();
  if (strcmp(lib, "capi") != 0 && !CHECK(strcmp(now.capi, before->capi) == 0))
    fprintf(stderr, "    %s changed dener_last_error() to \"%s\"\n", call, now.capi);
  if (strcmp(lib, "render") != 0 && !CHECK(strcmp(now.render, before->render) == 0))
    fprintf(stderr, "    %s changed dener_render_last_error() to \"%s\"\n", call, now.render);
  if (strcmp(lib, "dds") != 0 && !CHECK(strcmp(now.dds, before->dds) == 0))
    fprintf(stderr, "    %s changed dener_dds_last_error() to \"%s\"\n", call, now.dds);
}

static void test_last_errors(void) {
  dener_world_config wc;
  dener_render_options ro;
  saved before;

  /* One message in each library, each from its own failing call. */
  CHECK_ERROR(dener_world_config_default(NULL, sizeof wc), DENER_ERR_NULL_POINTER, "cfg");
  CHECK(from_function(dener_last_error(), "dener_world_config_default"));
  before = save_all();
  CHECK_LIB_ERROR(dener_render_options_default(NULL, sizeof ro), DENER_ERR_NULL_POINTER, dener_render_last_error,
                  "opts");
  CHECK(from_function(dener_render_last_error(), "dener_render_options_default"));
  check_others(&before, "render", "dener_render_options_default");
#ifdef DENER_TEST_DDS
  {
    dener_dds_options o;
    before = save_all();
    CHECK_LIB_ERROR(dener_dds_options_default(&o, sizeof o + 8), DENER_ERR_STRUCT_SIZE, dener_dds_last_error,
                    "struct_size");
    CHECK(from_function(dener_dds_last_error(), "dener_dds_options_default"));
    check_others(&before, "dds", "dener_dds_options_default");
    before = save_all();
    CHECK_LIB_ERROR(dener_dds_node_info_get(NULL, NULL, NULL, NULL), DENER_ERR_NULL_POINTER, dener_dds_last_error, "node");
    CHECK(from_function(dener_dds_last_error(), "dener_dds_node_info_get"));
    check_others(&before, "dds", "dener_dds_node_info_get");
  }
#endif

  /* Another failure in each: only its own library's message changes. */
  before = save_all();
  CHECK_ERROR(dener_world_info_get(NULL, NULL), DENER_ERR_NULL_POINTER, "world");
  CHECK(from_function(dener_last_error(), "dener_world_info_get"));
  check_others(&before, "capi", "dener_world_info_get");
  before = save_all();
  CHECK_LIB_ERROR(dener_render_options_validate(NULL), DENER_ERR_NULL_POINTER, dener_render_last_error, "opts");
  CHECK(from_function(dener_render_last_error(), "dener_render_options_validate"));
  check_others(&before, "render", "dener_render_options_validate");

  /* A success clears its own library's message only. */
  before = save_all();
  CHECK_OK(dener_render_options_default(&ro, sizeof ro));
  CHECK(strcmp(dener_render_last_error(), "") == 0);
  check_others(&before, "render", "dener_render_options_default (success)");
  before = save_all();
  CHECK_OK(dener_world_config_default(&wc, sizeof wc));
  CHECK(strcmp(dener_last_error(), "") == 0);
  check_others(&before, "capi", "dener_world_config_default (success)");
#ifdef DENER_TEST_DDS
  {
    dener_dds_options o;
    before = save_all();
    CHECK(dener_dds_options_default(&o, sizeof o) == DENER_OK);
    CHECK(strcmp(dener_dds_last_error(), "") == 0);
    check_others(&before, "dds", "dener_dds_options_default (success)");
  }
#endif
}

int main(void) {
  test_struct_sizes();
  test_last_errors();
  printf("%d checks passed, %d failed\n", g_passed, g_failed);
  return g_failed == 0 ? 0 : 1;
}
