/*
 * test_run_c.c - the run entry points (dener_run_*) and dener_eval_report_json from plain C99:
 * every error path, with what a rejected call must leave as it was (no directory or file made,
 * outputs not written, the run's state), and the contract of the happy paths (the files a run
 * writes, that open only reads, the borrowed trainer, eval.json equal to
 * dener_eval_report_json's text, dener_run_info's time_*_seconds). test_run_resume_c.c checks
 * that resuming is exact.
 *
 * Usage: dener_run_c_test <scratch dir>   (run directories are made and removed there)
 * Compiled with -std=c99 -Wall -Wextra -pedantic -Werror; links only libdener (and libm).
 * The last line of the output is "N passed, M failed"; the exit status is non-zero on failure.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dener/dener.h"

#include "check.h"
#include "run_common.h"

static const unsigned char kFill = 0xA5; /* the bytes a rejected call must leave in outputs */

static void write_text(const char* path, const char* text) {
  FILE* f = fopen(path, "wb");
  if (CHECK(f != NULL)) {
    fputs(text, f);
    fclose(f);
  }
}

/* =============================================================================================
 * dener_run_config_default, dener_run_config_validate, the reflection of the run config
 * =========================================================================================== */

static void test_config(void) {
  dener_run_config c, bad;
  unsigned char ref[sizeof c];
  const char* name = NULL;
  size_t size = 0;
  int32_t n = 0;
  memset(&c, kFill, sizeof c);
  memset(ref, kFill, sizeof ref);
  CHECK_ERROR(dener_run_config_default(NULL, sizeof c), DENER_ERR_NULL_POINTER, "cfg");
  CHECK_ERROR(dener_run_config_default(&c, 0), DENER_ERR_STRUCT_SIZE, "struct_size");
  CHECK_ERROR(dener_run_config_default(&c, sizeof c - 8), DENER_ERR_STRUCT_SIZE, "struct_size");
  CHECK_ERROR(dener_run_config_default(&c, sizeof c + 8), DENER_ERR_STRUCT_SIZE, "struct_size");
  CHECK(memcmp(&c, ref, sizeof c) == 0);
  CHECK_OK(dener_run_config_default(&c, sizeof c));
  CHECK(c.struct_size == sizeof c && c.episodes == 60000 && c.checkpoint_every == 1000);
  CHECK(c.eval_episodes == 100 && c.eval_seed == 12345);

  CHECK_ERROR(dener_run_config_validate(NULL), DENER_ERR_NULL_POINTER, "run config");
  bad = c;
  bad.episodes = 0;
  CHECK_ERROR(dener_run_config_validate(&bad), DENER_ERR_INVALID_ARGUMENT, "episodes");
  CHECK(bad.episodes == 0); /* not changed */
  bad = c;
  bad.checkpoint_every = -1;
  CHECK_ERROR(dener_run_config_validate(&bad), DENER_ERR_INVALID_ARGUMENT, "checkpoint_every");
  bad = c;
  bad.eval_episodes = INT64_C(100000001);
  CHECK_ERROR(dener_run_config_validate(&bad), DENER_ERR_INVALID_ARGUMENT, "eval_episodes");
  bad = c;
  bad.episodes = (INT64_C(1) << 40) + 1;
  CHECK_ERROR(dener_run_config_validate(&bad), DENER_ERR_INVALID_ARGUMENT, "episodes");
  bad = c;
  bad.struct_size = 4;
  CHECK_ERROR(dener_run_config_validate(&bad), DENER_ERR_STRUCT_SIZE, "struct_size");
  bad = c;
  bad.eval_episodes = 0;
  bad.checkpoint_every = 0;
  CHECK_OK(dener_run_config_validate(&bad));

  CHECK_OK(dener_config_kind_get(DENER_CONFIG_RUN, &name, &size));
  CHECK(name != NULL && strcmp(name, "run") == 0 && size == sizeof(dener_run_config));
  CHECK_OK(dener_config_field_count(DENER_CONFIG_RUN, &n));
  CHECK(n == 4);
  CHECK(DENER_CONFIG_KIND_COUNT == DENER_CONFIG_RUN + 1);
}

/* =============================================================================================
 * dener_run_create
 * =========================================================================================== */

/* The call must fail with `code` naming `field`, set *out to NULL and make no run directory. */
#define EXPECT_NO_RUN(call, out, dir, code, field)                                                 \
  do {                                                                                             \
    out = (dener_run*)&out; /* not NULL, so that the reset to NULL is seen */                      \
    CHECK_ERROR(call, code, field);                                                                \
    check_impl(out == NULL, "*out is NULL after " #call, __FILE__, __LINE__);                      \
    check_impl(!file_exists(path_in(dir, "config.toml")) && !file_exists(path_in(dir, "run.json")), \
               "no file written by " #call, __FILE__, __LINE__);                                   \
  } while (0)

static void test_create_arguments(void) {
  const dener_world_config w = tiny_world();
  const dener_trainer_config t = run_trainer();
  const dener_run_config c = tiny_run();
  dener_world_config bw = w;
  dener_trainer_config bt = t;
  dener_run_config bc = c;
  const char* dir = run_dir("never_made");
  dener_run* out = NULL;
  remove_run(dir);

  CHECK_ERROR(dener_run_create(dir, &w, &t, &c, NULL, NULL), DENER_ERR_NULL_POINTER, "out");
  EXPECT_NO_RUN(dener_run_create(NULL, &w, &t, &c, NULL, &out), out, dir, DENER_ERR_NULL_POINTER, "dir");
  EXPECT_NO_RUN(dener_run_create("", &w, &t, &c, NULL, &out), out, dir, DENER_ERR_INVALID_ARGUMENT, "dir");
  EXPECT_NO_RUN(dener_run_create(dir, NULL, &t, &c, NULL, &out), out, dir, DENER_ERR_NULL_POINTER, "world config");
  EXPECT_NO_RUN(dener_run_create(dir, &w, NULL, &c, NULL, &out), out, dir, DENER_ERR_NULL_POINTER, "trainer config");
  EXPECT_NO_RUN(dener_run_create(dir, &w, &t, NULL, NULL, &out), out, dir, DENER_ERR_NULL_POINTER, "run config");
  bw.n_pursuers = 0;
  EXPECT_NO_RUN(dener_run_create(dir, &bw, &t, &c, NULL, &out), out, dir, DENER_ERR_INVALID_ARGUMENT, "n_pursuers");
  bt.batch_size = 0;
  EXPECT_NO_RUN(dener_run_create(dir, &w, &bt, &c, NULL, &out), out, dir, DENER_ERR_INVALID_ARGUMENT, "batch_size");
  bc.episodes = 0;
  EXPECT_NO_RUN(dener_run_create(dir, &w, &t, &bc, NULL, &out), out, dir, DENER_ERR_INVALID_ARGUMENT, "episodes");
  bc = c;
  bc.struct_size = 12;
  EXPECT_NO_RUN(dener_run_create(dir, &w, &t, &bc, NULL, &out), out, dir, DENER_ERR_STRUCT_SIZE, "struct_size");
  EXPECT_NO_RUN(dener_run_create(dir, &w, &t, &c, "{\"argv\": [", &out), out, dir, DENER_ERR_INVALID_ARGUMENT,
                "note_json");
  EXPECT_NO_RUN(dener_run_create(dir, &w, &t, &c, "[1, 2]", &out), out, dir, DENER_ERR_INVALID_ARGUMENT, "note_json");
  EXPECT_NO_RUN(dener_run_create(dir, &w, &t, &c, "{\"config\": 1}", &out), out, dir, DENER_ERR_INVALID_ARGUMENT,
                "config");
  {
    /* A path that is a file. */
    const char* file = run_dir("a_file");
    write_text(file, "not a directory\n");
    EXPECT_NO_RUN(dener_run_create(file, &w, &t, &c, NULL, &out), out, file, DENER_ERR_IO, "dir");
    remove(file);
  }
}

static void test_create_refuses_a_run(void) {
  const dener_world_config w = tiny_world();
  const dener_trainer_config t = run_trainer();
  const dener_run_config c = tiny_run();
  dener_run* r = new_run("twice");
  dener_run* out = NULL;
  char* before = NULL;
  char* after = NULL;
  if (!r) return;
  dener_run_destroy(r);
  /* A run stopped before its first checkpoint (run.json, metrics.csv, no checkpoint) holds
   * nothing to continue: a new run starts over there, keeping the old record in run.json. */
  if (!CHECK_OK(dener_run_create(run_dir("twice"), &w, &t, &c, "{\"who\": \"second\"}", &out))) return;
  before = read_all(path_in(run_dir("twice"), "run.json"), NULL);
  CHECK(before && strstr(before, "\"restarted_from\"") != NULL && strstr(before, "\"who\": \"second\"") != NULL);
  free(before);
  CHECK_OK(dener_run_train(out, EVERY, NULL, NULL));
  dener_run_destroy(out);
  out = (dener_run*)&out;
  before = read_all(path_in(run_dir("twice"), "run.json"), NULL);
  /* A checkpoint makes a run. */
  CHECK_ERROR(dener_run_create(run_dir("twice"), &w, &t, &c, NULL, &out), DENER_ERR_STATE, "dir");
  CHECK(out == NULL);
  after = read_all(path_in(run_dir("twice"), "run.json"), NULL);
  CHECK(before && after && strcmp(before, after) == 0);
  CHECK(strstr(dener_last_error(), "already holds a run") != NULL);
  free(before);
  free(after);
  remove_run(run_dir("twice"));
}

/* =============================================================================================
 * dener_run_open
 * =========================================================================================== */

static void test_open_arguments(const char* dir) {
  dener_run_config c = tiny_run();
  dener_run* out = NULL;
  const char* missing = run_dir("no_such_run");
  CHECK_ERROR(dener_run_open(dir, NULL, NULL, NULL), DENER_ERR_NULL_POINTER, "out");
  out = (dener_run*)&out;
  CHECK_ERROR(dener_run_open(NULL, NULL, NULL, &out), DENER_ERR_NULL_POINTER, "dir");
  CHECK(out == NULL);
  CHECK_ERROR(dener_run_open("", NULL, NULL, &out), DENER_ERR_INVALID_ARGUMENT, "dir");
  CHECK_ERROR(dener_run_open(missing, NULL, NULL, &out), DENER_ERR_IO, "dir");
  CHECK(strstr(dener_last_error(), "checkpoint.safetensors") != NULL);
  c.episodes = -1;
  CHECK_ERROR(dener_run_open(dir, &c, NULL, &out), DENER_ERR_INVALID_ARGUMENT, "episodes");
  c = tiny_run();
  c.struct_size = 0;
  CHECK_ERROR(dener_run_open(dir, &c, NULL, &out), DENER_ERR_STRUCT_SIZE, "struct_size");
  CHECK_ERROR(dener_run_open(dir, NULL, "{\"from_episode\": 3}", &out), DENER_ERR_INVALID_ARGUMENT, "from_episode");
  CHECK_ERROR(dener_run_open(dir, NULL, "3", &out), DENER_ERR_INVALID_ARGUMENT, "note_json");
  CHECK(out == NULL);
}

/* run.json and metrics.csv that open refuses; each file is put back afterwards. */
static void test_open_bad_files(const char* dir) {
  dener_run* out = NULL;
  const dener_run_config c = tiny_run();
  char* run_json = read_all(path_in(dir, "run.json"), NULL);
  char* metrics = read_all(path_in(dir, "metrics.csv"), NULL);
  if (!CHECK(run_json && metrics)) return;

  remove(path_in(dir, "run.json"));
  CHECK_ERROR(dener_run_open(dir, NULL, NULL, &out), DENER_ERR_IO, "run.json");
  write_text(path_in(dir, "run.json"), "{\"config\": 3}");
  CHECK_ERROR(dener_run_open(dir, NULL, NULL, &out), DENER_ERR_FORMAT, "run.json");
  write_text(path_in(dir, "run.json"), "{\"config\": {\"train\": {\"episodes\": 0}}}");
  CHECK_ERROR(dener_run_open(dir, NULL, NULL, &out), DENER_ERR_FORMAT, "episodes");
  /* With a run config, a run.json with a broken config is no obstacle (the first train writes
   * a new config into it)... */
  CHECK_OK(dener_run_open(dir, &c, NULL, &out));
  dener_run_destroy(out);
  /* ...but one that is not a JSON object at all is refused, not silently replaced: it holds the
   * run's history. */
  write_text(path_in(dir, "run.json"), "garbage{");
  out = (dener_run*)&out;
  CHECK_ERROR(dener_run_open(dir, &c, NULL, &out), DENER_ERR_FORMAT, "run.json");
  CHECK(out == NULL);
  write_text(path_in(dir, "run.json"), "[1, 2]");
  CHECK_ERROR(dener_run_open(dir, &c, NULL, &out), DENER_ERR_FORMAT, "not a JSON object");
  write_text(path_in(dir, "run.json"), run_json);

  write_text(path_in(dir, "metrics.csv"), "episode,steps\n0,10\n");
  out = (dener_run*)&out;
  CHECK_ERROR(dener_run_open(dir, NULL, NULL, &out), DENER_ERR_FORMAT, "metrics.csv");
  CHECK(out == NULL);
  write_text(path_in(dir, "metrics.csv"), metrics);
  free(run_json);
  free(metrics);
}

/* A truncated checkpoint is refused. */
static void test_open_corrupt_checkpoint(const char* dir) {
  dener_run* out = NULL;
  size_t n = 0;
  char* ckpt = read_all(path_in(dir, "checkpoint.safetensors"), &n);
  FILE* f;
  if (!CHECK(ckpt && n > 100)) return;
  f = fopen(path_in(dir, "checkpoint.safetensors"), "wb");
  if (CHECK(f != NULL)) {
    fwrite(ckpt, 1, n - 10, f);
    fclose(f);
  }
  CHECK_ERROR(dener_run_open(dir, NULL, NULL, &out), DENER_ERR_FORMAT, "checkpoint.safetensors");
  f = fopen(path_in(dir, "checkpoint.safetensors"), "wb");
  if (CHECK(f != NULL)) {
    fwrite(ckpt, 1, n, f);
    fclose(f);
  }
  free(ckpt);
}

/* Opening reads only: every file is byte for byte as it was after open and destroy, even a
 * metrics.csv with a torn row, which the first train would cut. */
static void test_open_only_reads(const char* dir) {
  size_t i;
  char* before[6];
  dener_run* r = NULL;
  append_text(path_in(dir, "metrics.csv"), "99,1,2");
  for (i = 0; i < 6; ++i) before[i] = read_all(path_in(dir, kRunFiles[i]), NULL);
  if (CHECK_OK(dener_run_open(dir, NULL, "{\"who\": \"reader\"}", &r))) {
    const dener_run_info info = run_info(r);
    CHECK(info.episodes == EVERY && info.start_episode == EVERY && info.metrics_rows == EVERY);
    CHECK(info.checkpoint_episode == EVERY && info.checkpoint_replay == -1 && info.stopped == 0);
    CHECK(strcmp(info.dir, dir) == 0 && info.elapsed_seconds >= 0);
  }
  dener_run_destroy(r);
  for (i = 0; i < 6; ++i) {
    char* after = read_all(path_in(dir, kRunFiles[i]), NULL);
    check_impl((before[i] == NULL && after == NULL) || (before[i] && after && strcmp(before[i], after) == 0),
               kRunFiles[i], __FILE__, __LINE__);
    free(before[i]);
    free(after);
  }
}


/* =============================================================================================
 * dener_run_train, dener_run_info_get, dener_run_config_get, dener_run_trainer_get
 * =========================================================================================== */

static int32_t g_calls = 0;
static int32_t g_info_ok = 0;

/* Counts calls; checks that dener_run_info_get works from inside the callback. */
static int32_t count_episode(const dener_episode_metrics* m, void* user) {
  dener_run_info info;
  memset(&info, 0, sizeof info);
  info.struct_size = sizeof info;
  if (dener_run_info_get((const dener_run*)user, &info) == DENER_OK && info.metrics_rows == m->episode + 1) ++g_info_ok;
  ++g_calls;
  return 0;
}

static void test_train_arguments(dener_run* r) {
  const dener_run_info before = run_info(r);
  CHECK_ERROR(dener_run_train(NULL, 0, NULL, NULL), DENER_ERR_NULL_POINTER, "run");
  CHECK_ERROR(dener_run_train(r, TOTAL + 1, NULL, NULL), DENER_ERR_INVALID_ARGUMENT, "until");
  {
    const dener_run_info after = run_info(r);
    CHECK(after.episodes == before.episodes && after.metrics_rows == before.metrics_rows);
  }
}

static void test_getters(dener_run* r) {
  dener_run_info info;
  dener_run_config c;
  dener_trainer* t = NULL;
  int64_t episodes = -1;
  memset(&info, kFill, sizeof info);
  info.struct_size = 8;
  CHECK_ERROR(dener_run_info_get(r, &info), DENER_ERR_STRUCT_SIZE, "info");
  CHECK_ERROR(dener_run_info_get(NULL, &info), DENER_ERR_NULL_POINTER, "run");
  CHECK_ERROR(dener_run_info_get(r, NULL), DENER_ERR_NULL_POINTER, "info");
  memset(&c, kFill, sizeof c);
  c.struct_size = 8;
  CHECK_ERROR(dener_run_config_get(r, &c), DENER_ERR_STRUCT_SIZE, "cfg");
  CHECK_ERROR(dener_run_config_get(NULL, &c), DENER_ERR_NULL_POINTER, "run");
  c.struct_size = sizeof c;
  CHECK_OK(dener_run_config_get(r, &c));
  CHECK(c.episodes == TOTAL && c.checkpoint_every == EVERY && c.eval_episodes == 3 && c.eval_seed == 5);
  CHECK_ERROR(dener_run_trainer_get(NULL, &t), DENER_ERR_NULL_POINTER, "run");
  CHECK_ERROR(dener_run_trainer_get(r, NULL), DENER_ERR_NULL_POINTER, "trainer");
  CHECK_OK(dener_run_trainer_get(r, &t));
  CHECK_OK(dener_trainer_progress_get(t, &episodes, NULL, NULL));
  CHECK(episodes == run_info(r).episodes);
  /* The borrowed trainer is the run's to train, and the run's to free. */
  CHECK_ERROR(dener_trainer_train(t, 2, NULL, NULL), DENER_ERR_STATE, "dener_run_train");
  dener_trainer_destroy(t);
  CHECK_OK(dener_trainer_progress_get(t, &episodes, NULL, NULL));
  CHECK(episodes == run_info(r).episodes);
}

/* The first run: create, then 4 episodes; the files a run writes. */
static dener_run* make_first_run(void) {
  dener_run* r = new_run("errors");
  const char* dir = run_dir("errors");
  char* run_json;
  if (!r) return NULL;
  CHECK(file_exists(path_in(dir, "config.toml")) && file_exists(path_in(dir, "metrics.csv")));
  CHECK(!file_exists(path_in(dir, "checkpoint.safetensors")) && run_info(r).checkpoint_episode == -1);
  run_json = read_all(path_in(dir, "run.json"), NULL);
  CHECK(run_json && strstr(run_json, "\"by\": \"test\"") && strstr(run_json, "\"resumes\": []"));
  free(run_json);
  g_calls = g_info_ok = 0;
  CHECK_OK(dener_run_train(r, EVERY, count_episode, r));
  CHECK(g_calls == EVERY && g_info_ok == EVERY);
  {
    const dener_run_info info = run_info(r);
    CHECK(info.episodes == EVERY && info.metrics_rows == EVERY && info.checkpoint_episode == EVERY);
    CHECK(info.checkpoint_replay == 1 && info.stopped == 0 && info.start_episode == 0);
  }
  CHECK(file_exists(path_in(dir, "checkpoint.safetensors")) && file_exists(path_in(dir, "policy.safetensors")));
  return r;
}

/* =============================================================================================
 * dener_run_evaluate and dener_eval_report_json
 * =========================================================================================== */

static int32_t stop_at_1(int64_t episode, int64_t episodes, void* user) {
  (void)episodes;
  (void)user;
  return episode == 1;
}

static void test_evaluate_arguments(dener_run* r, dener_run* fresh) {
  dener_eval_report rep;
  dener_eval_config c;
  unsigned char ref[sizeof rep];
  const char* json = path_in(run_dir("errors"), "eval.json");
  CHECK_OK(dener_eval_config_default(&c, sizeof c));
  memset(&rep, kFill, sizeof rep);
  rep.struct_size = sizeof rep;
  memcpy(ref, &rep, sizeof rep);
  CHECK_ERROR(dener_run_evaluate(NULL, NULL, &rep, NULL, NULL), DENER_ERR_NULL_POINTER, "run");
  c.episodes = 0;
  CHECK_ERROR(dener_run_evaluate(r, &c, &rep, NULL, NULL), DENER_ERR_INVALID_ARGUMENT, "episodes");
  c.episodes = 2;
  c.struct_size = 3;
  CHECK_ERROR(dener_run_evaluate(r, &c, &rep, NULL, NULL), DENER_ERR_STRUCT_SIZE, "struct_size");
  c.struct_size = sizeof c;
  rep.struct_size = 5;
  CHECK_ERROR(dener_run_evaluate(r, &c, &rep, NULL, NULL), DENER_ERR_STRUCT_SIZE, "report");
  rep.struct_size = sizeof rep;
  CHECK_ERROR(dener_run_evaluate(r, NULL, &rep, stop_at_1, NULL), DENER_ERR_STATE, "callback");
  CHECK(memcmp(&rep, ref, sizeof rep) == 0 && !file_exists(json));
  /* A new run has no policy yet. */
  CHECK_ERROR(dener_run_evaluate(fresh, NULL, &rep, NULL, NULL), DENER_ERR_STATE, "policy.safetensors");
  CHECK(memcmp(&rep, ref, sizeof rep) == 0);
}

/* eval.json is dener_eval_report_json's text for the same evaluation of the run's policy. */
static void test_evaluate_writes_eval_json(dener_run* r) {
  const char* dir = run_dir("errors");
  const char* policy_path = path_in(dir, "policy.safetensors");
  dener_eval_report rep, direct;
  dener_eval_episode rows[3];
  dener_eval_config c;
  dener_world_config w;
  dener_policy* p = NULL;
  size_t length = 0;
  char* file;
  char* text = NULL;
  const char* at;
  memset(&rep, 0, sizeof rep);
  rep.struct_size = sizeof rep;
  CHECK_OK(dener_run_evaluate(r, NULL, &rep, NULL, NULL)); /* the run config's 3 episodes from seed 5 */
  CHECK(rep.episodes == 3 && rep.seed == 5);
  CHECK_OK(dener_run_evaluate(r, NULL, NULL, NULL, NULL)); /* report may be NULL */
  if (!CHECK_OK(dener_policy_load(policy_path, &p))) return;
  CHECK_OK(dener_eval_config_default(&c, sizeof c));
  c.episodes = 3;
  c.seed = 5;
  memset(&direct, 0, sizeof direct);
  direct.struct_size = sizeof direct;
  w.struct_size = sizeof w;
  CHECK_OK(dener_policy_world_config_get(p, &w));
  CHECK_OK(dener_policy_evaluate(p, NULL, &c, &direct, rows, 3, NULL, NULL));
  CHECK(direct.dist_mean_mean == rep.dist_mean_mean && direct.capture_rate == rep.capture_rate);
  file = read_all(path_in(dir, "eval.json"), NULL);
  at = file ? strstr(file, "\"seconds\": ") : NULL;
  if (CHECK(at != NULL)) {
    /* The file's seconds (written exactly), so that the texts must be equal byte for byte. */
    direct.seconds = strtod(at + 11, NULL);
    CHECK_OK(dener_eval_report_json(policy_path, &w, &direct, rows, 3, NULL, 0, &length));
    text = (char*)malloc(length + 1);
    if (text && CHECK_OK(dener_eval_report_json(policy_path, &w, &direct, rows, 3, text, length + 1, NULL)))
      CHECK(strlen(text) == length && strcmp(text, file) == 0);
  }
  free(text);
  free(file);
  dener_policy_destroy(p);
}

static void test_report_json_arguments(void) {
  dener_world_config w = tiny_world();
  dener_eval_report rep;
  dener_eval_episode rows[2];
  char text[64];
  size_t length = 7;
  memset(&rep, 0, sizeof rep);
  memset(rows, 0, sizeof rows);
  rep.struct_size = sizeof rep;
  rep.episodes = 2;
  memset(text, 'x', sizeof text);
  CHECK_ERROR(dener_eval_report_json(NULL, &w, &rep, rows, 2, NULL, 0, &length), DENER_ERR_NULL_POINTER, "policy_name");
  CHECK_ERROR(dener_eval_report_json("p", NULL, &rep, rows, 2, NULL, 0, &length), DENER_ERR_NULL_POINTER,
              "world config");
  CHECK_ERROR(dener_eval_report_json("p", &w, NULL, rows, 2, NULL, 0, &length), DENER_ERR_NULL_POINTER, "report");
  CHECK_ERROR(dener_eval_report_json("p", &w, &rep, NULL, 2, NULL, 0, &length), DENER_ERR_NULL_POINTER, "episodes");
  CHECK_ERROR(dener_eval_report_json("p", &w, &rep, rows, 1, NULL, 0, &length), DENER_ERR_BUFFER_TOO_SMALL, "episodes");
  CHECK_ERROR(dener_eval_report_json("p", &w, &rep, rows, 2, text, sizeof text, &length), DENER_ERR_BUFFER_TOO_SMALL,
              "text");
  CHECK(length == 7 && text[0] == 'x' && text[sizeof text - 1] == 'x');
  rep.struct_size = 4;
  CHECK_ERROR(dener_eval_report_json("p", &w, &rep, rows, 2, NULL, 0, &length), DENER_ERR_STRUCT_SIZE, "report");
  rep.struct_size = sizeof rep;
  rep.episodes = 0;
  CHECK_ERROR(dener_eval_report_json("p", &w, &rep, rows, 2, NULL, 0, &length), DENER_ERR_INVALID_ARGUMENT,
              "episodes");
  rep.episodes = 2;
  w.n_pursuers = 0;
  CHECK_ERROR(dener_eval_report_json("p", &w, &rep, rows, 2, NULL, 0, &length), DENER_ERR_INVALID_ARGUMENT,
              "n_pursuers");
  CHECK(length == 7);
  w = tiny_world();
  CHECK_OK(dener_eval_report_json("p", &w, &rep, rows, 2, NULL, 0, &length));
  CHECK(length > sizeof text);
}

/* =============================================================================================
 * The rest of a run's life: a second session records its resume; a finished run trains nothing.
 * =========================================================================================== */

static void test_resume_records(const char* dir) {
  dener_run* r = NULL;
  char* run_json;
  char* metrics;
  dener_run_config more = tiny_run();
  more.eval_episodes = 0;
  /* The temp file of a checkpoint write that a kill -9 interrupted (pid 2147483647 is beyond
   * any pid_max): the session that continues the run removes it. */
  write_text(path_in(dir, "checkpoint.safetensors.tmp.2147483647.0"), "torn");
  if (!CHECK_OK(dener_run_open(dir, &more, "{\"who\": \"second\"}", &r))) return;
  CHECK_ERROR(dener_run_evaluate(r, NULL, NULL, NULL, NULL), DENER_ERR_STATE, "eval_episodes");
  CHECK(file_exists(path_in(dir, "checkpoint.safetensors.tmp.2147483647.0"))); /* open only reads */
  CHECK_OK(dener_run_train(r, 0, NULL, NULL));
  CHECK(!file_exists(path_in(dir, "checkpoint.safetensors.tmp.2147483647.0")));
  {
    const dener_run_info info = run_info(r);
    CHECK(info.episodes == TOTAL && info.metrics_rows == TOTAL && info.checkpoint_episode == TOTAL);
  }
  run_json = read_all(path_in(dir, "run.json"), NULL);
  CHECK(run_json && strstr(run_json, "\"who\": \"second\"") && strstr(run_json, "\"from_episode\": 4"));
  CHECK(run_json && strstr(run_json, "\"by\": \"test\""));
  free(run_json);
  metrics = read_all(path_in(dir, "metrics.csv"), NULL);
  CHECK(metrics && strstr(metrics, "\n99,") == NULL); /* the torn row is gone */
  free(metrics);
  /* Nothing to train: no new checkpoint. */
  CHECK_OK(dener_run_train(r, 0, NULL, NULL));
  CHECK(run_info(r).checkpoint_episode == TOTAL && run_info(r).checkpoint_replay == 1);
  dener_run_destroy(r);
}

/* =============================================================================================
 * dener_run_info's time_*_seconds: where a handle's training time went
 * =========================================================================================== */

static double time_sum(const dener_run_info* i) {
  return i->time_act_seconds + i->time_env_seconds + i->time_store_seconds + i->time_update_seconds +
         i->time_episode_seconds + i->time_checkpoint_seconds + i->time_logging_seconds;
}

static int time_all_zero(const dener_run_info* i) {
  return i->time_act_seconds == 0.0 && i->time_env_seconds == 0.0 && i->time_store_seconds == 0.0 &&
         i->time_update_seconds == 0.0 && i->time_episode_seconds == 0.0 && i->time_checkpoint_seconds == 0.0 &&
         i->time_logging_seconds == 0.0;
}

/* Structural facts only (no timing thresholds): zero on a new handle, every phase >= 0 after
 * training, update rounds, the worlds and the checkpoints > 0, the sum within elapsed_seconds;
 * the struct_size without the fields is accepted and they are left alone; an opened handle
 * starts at zero again. */
static void test_time_profile(void) {
  const char* dir = run_dir("profile");
  dener_run* r = new_run("profile");
  dener_run* opened = NULL;
  dener_trainer* t = NULL;
  int64_t rounds = 0;
  dener_run_info info, old;
  const size_t old_size = offsetof(dener_run_info, time_act_seconds);
  unsigned char fill[sizeof old];
  if (!r) return;
  info = run_info(r);
  CHECK(time_all_zero(&info));
  CHECK_OK(dener_run_train(r, 0, NULL, NULL));
  CHECK_OK(dener_run_trainer_get(r, &t));
  CHECK_OK(dener_trainer_progress_get(t, NULL, NULL, &rounds));
  CHECK(rounds > 0);
  info = run_info(r);
  CHECK(info.episodes == TOTAL && info.checkpoint_episode == TOTAL);
  CHECK(info.time_act_seconds >= 0.0 && info.time_env_seconds >= 0.0 && info.time_store_seconds >= 0.0 &&
        info.time_update_seconds >= 0.0 && info.time_episode_seconds >= 0.0 &&
        info.time_checkpoint_seconds >= 0.0 && info.time_logging_seconds >= 0.0);
  CHECK(info.time_update_seconds > 0.0 && info.time_env_seconds > 0.0);
  /* TOTAL / EVERY checkpoints: the total holds the newest. */
  CHECK(info.time_checkpoint_seconds >= info.checkpoint_seconds && info.checkpoint_seconds > 0.0);
  CHECK(time_sum(&info) <= info.elapsed_seconds + 1e-9);

  /* The first published size ends at checkpoint_seconds: accepted, and nothing past it written. */
  memset(&old, kFill, sizeof old);
  old.struct_size = (uint32_t)old_size;
  memcpy(fill, &old, sizeof old);
  CHECK_OK(dener_run_info_get(r, &old));
  CHECK(old.struct_size == old_size && old.episodes == TOTAL && old.checkpoint_seconds == info.checkpoint_seconds);
  CHECK(memcmp((const unsigned char*)&old + old_size, fill + old_size, sizeof old - old_size) == 0);
  dener_run_destroy(r);

  /* The profile is the handle's: an opened run starts at zero, its elapsed_seconds does not. */
  if (CHECK_OK(dener_run_open(dir, NULL, NULL, &opened))) {
    info = run_info(opened);
    CHECK(time_all_zero(&info) && info.elapsed_seconds > 0.0);
  }
  dener_run_destroy(opened);
  remove_run(dir);
}

int main(int argc, char** argv) {
  dener_run* r;
  dener_run* fresh;
  if (argc < 2) {
    fprintf(stderr, "usage: %s <scratch dir>\n", argv[0]);
    return 2;
  }
  g_scratch = argv[1];
  test_config();
  test_create_arguments();
  test_create_refuses_a_run();
  test_report_json_arguments();
  test_time_profile();
  r = make_first_run();
  fresh = new_run("fresh");
  if (r && fresh) {
    test_train_arguments(r);
    test_getters(r);
    test_evaluate_arguments(r, fresh);
    test_evaluate_writes_eval_json(r);
  }
  dener_run_destroy(r);
  dener_run_destroy(fresh);
  if (r) {
    test_open_arguments(run_dir("errors"));
    test_open_bad_files(run_dir("errors"));
    test_open_corrupt_checkpoint(run_dir("errors"));
    test_open_only_reads(run_dir("errors"));
    test_resume_records(run_dir("errors"));
  }
  remove_run(run_dir("errors"));
  remove_run(run_dir("fresh"));
  printf("%d passed, %d failed\n", g_passed, g_failed);
  return g_failed == 0 && r != NULL ? EXIT_SUCCESS : EXIT_FAILURE;
}
