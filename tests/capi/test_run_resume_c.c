/*
 * test_run_resume_c.c - a run stopped and continued is the run trained in one go, from plain C99.
 *
 *   straight  dener_run_create, then dener_run_train to the end (12 episodes, a checkpoint every 4)
 *   resumed   2 intervals (8 episodes), destroy; a row past the checkpoint and a torn row are
 *             appended to metrics.csv (a crash between checkpoints, a crash inside a write);
 *             dener_run_open (run config from run.json), dener_run_train to the end
 *   stopped   the callback asks to stop at episode 5 (the two worlds end episodes 4 and 5
 *             together: 6 episodes); the call returns DENER_OK with stopped = 1 and the final
 *             checkpoint and policy at 6; destroy, open, train to the end
 * checkpoint.safetensors and policy.safetensors must be byte-identical to straight's, and
 * metrics.csv the same rows but the elapsed_seconds column.
 *
 * Usage: dener_run_resume_c_test <scratch dir>   (run directories are made and removed there)
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dener/dener.h"

#include "check.h"
#include "run_common.h"

/* The two files are byte for byte the same. */
static void check_same_file(const char* a, const char* b) {
  size_t na = 0, nb = 0;
  char* da = read_all(a, &na);
  char* db = read_all(b, &nb);
  const int same = da && db && na == nb && memcmp(da, db, na) == 0;
  if (!check_impl(same, "byte-identical files", __FILE__, __LINE__)) fprintf(stderr, "    %s\n    %s\n", a, b);
  free(da);
  free(db);
}

/* Cuts every line of a CSV text before its last comma (the elapsed_seconds column), in place;
 * returns the number of lines. */
static int drop_last_column(char* text) {
  char* out = text;
  const char* in = text;
  int lines = 0;
  while (*in) {
    const char* end = strchr(in, '\n');
    const char* comma = NULL;
    const char* p;
    if (!end) end = in + strlen(in);
    for (p = in; p < end; ++p)
      if (*p == ',') comma = p;
    if (!comma) comma = end;
    memmove(out, in, (size_t)(comma - in));
    out += comma - in;
    *out++ = '\n';
    ++lines;
    in = *end ? end + 1 : end;
  }
  *out = '\0';
  return lines;
}

/* metrics.csv holds the header and `rows` rows equal to straight's but for elapsed_seconds. */
static void check_same_rows(const char* dir, const char* straight, int rows) {
  char* a = read_all(path_in(dir, "metrics.csv"), NULL);
  char* b = read_all(path_in(straight, "metrics.csv"), NULL);
  if (CHECK(a && b)) {
    const int na = drop_last_column(a), nb = drop_last_column(b);
    CHECK(na == rows + 1 && nb == rows + 1);
    if (!CHECK(strcmp(a, b) == 0)) fprintf(stderr, "    %s/metrics.csv differs from %s's\n", dir, straight);
  }
  free(a);
  free(b);
}

static void check_same_run(const char* dir, const char* straight) {
  check_same_file(path_in(dir, "checkpoint.safetensors"), path_in(straight, "checkpoint.safetensors"));
  check_same_file(path_in(dir, "policy.safetensors"), path_in(straight, "policy.safetensors"));
  check_same_rows(dir, straight, TOTAL);
}

/* Opens the run in dir with the run config run.json records and trains it to the end. */
static void continue_run(const char* dir, int64_t expect_start, int64_t expect_rows) {
  dener_run* r = NULL;
  if (!CHECK_OK(dener_run_open(dir, NULL, "{\"session\": 2}", &r))) return;
  {
    const dener_run_info info = run_info(r);
    CHECK(info.start_episode == expect_start && info.metrics_rows == expect_rows);
  }
  /* A rejected call changes nothing (the files are compared with straight's afterwards). */
  CHECK_ERROR(dener_run_train(r, TOTAL + 1, NULL, NULL), DENER_ERR_INVALID_ARGUMENT, "until");
  CHECK_OK(dener_run_train(r, 0, NULL, NULL));
  {
    const dener_run_info info = run_info(r);
    CHECK(info.episodes == TOTAL && info.metrics_rows == TOTAL && info.checkpoint_episode == TOTAL);
    CHECK(info.stopped == 0 && info.start_episode == expect_start);
  }
  dener_run_destroy(r);
}

static void test_straight(void) {
  dener_run* r = new_run("straight");
  if (!r) return;
  CHECK_OK(dener_run_train(r, 0, NULL, NULL));
  CHECK(run_info(r).episodes == TOTAL && run_info(r).checkpoint_episode == TOTAL);
  dener_run_destroy(r);
}

static void test_resumed(void) {
  const char* dir = run_dir("resumed");
  dener_run* r = new_run("resumed");
  char row[512];
  int k;
  if (!r) return;
  CHECK_OK(dener_run_train(r, 2 * EVERY, NULL, NULL));
  CHECK(run_info(r).checkpoint_episode == 2 * EVERY);
  dener_run_destroy(r);
  /* A whole row past the checkpoint (all 25 columns), then a row torn in the middle. */
  snprintf(row, sizeof row, "%d", 2 * EVERY);
  for (k = 1; k < 25; ++k) strcat(row, ",0");
  strcat(row, "\n");
  append_text(path_in(dir, "metrics.csv"), row);
  append_text(path_in(dir, "metrics.csv"), "9,1000,3,0.5");
  continue_run(dir, 2 * EVERY, 2 * EVERY);
  check_same_run(dir, run_dir("straight"));
}

static int32_t g_seen = 0;

static int32_t stop_at_5(const dener_episode_metrics* m, void* user) {
  (void)user;
  ++g_seen;
  return m->episode == 5;
}

static void test_stopped(void) {
  const char* dir = run_dir("stopped");
  dener_run* r = new_run("stopped");
  if (!r) return;
  g_seen = 0;
  CHECK_OK(dener_run_train(r, 0, stop_at_5, NULL));
  {
    const dener_run_info info = run_info(r);
    CHECK(g_seen == 6 && info.episodes == 6 && info.stopped == 1);
    CHECK(info.metrics_rows == 6 && info.checkpoint_episode == 6);
  }
  CHECK(file_exists(path_in(dir, "policy.safetensors")));
  dener_run_destroy(r);
  continue_run(dir, 6, 6);
  check_same_run(dir, run_dir("straight"));
}

int main(int argc, char** argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: %s <scratch dir>\n", argv[0]);
    return 2;
  }
  g_scratch = argv[1];
  test_straight();
  test_resumed();
  test_stopped();
  remove_run(run_dir("straight"));
  remove_run(run_dir("resumed"));
  remove_run(run_dir("stopped"));
  printf("%d passed, %d failed\n", g_passed, g_failed);
  return g_failed == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
