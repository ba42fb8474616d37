/*
 * run_common.h - what the C99 tests of the run entry points share (test_run_c.c,
 * test_run_resume_c.c): tiny configs, run directories in a scratch directory, and files read
 * back whole. Included once per test program after check.h (its functions are static).
 */
#ifndef DENER_TESTS_CAPI_RUN_COMMON_H
#define DENER_TESTS_CAPI_RUN_COMMON_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dener/dener.h"

#include "check.h"
#include "tiny_configs.h"

enum { TOTAL = 12, EVERY = 4, N_WORLDS = 2 };

static const char* g_scratch = ".";



/* tiny_trainer's updates in two worlds. */
static dener_trainer_config run_trainer(void) {
  dener_trainer_config t = tiny_trainer();
  t.n_worlds = N_WORLDS;
  return t;
}

/* TOTAL episodes, a checkpoint every EVERY, 3 evaluation episodes from seed 5. */
static dener_run_config tiny_run(void) {
  dener_run_config r;
  memset(&r, 0, sizeof r);
  CHECK_OK(dener_run_config_default(&r, sizeof r));
  r.episodes = TOTAL;
  r.checkpoint_every = EVERY;
  r.eval_episodes = 3;
  r.eval_seed = 5;
  return r;
}

/* scratch/name (static storage: one of four rotating buffers). */
static const char* path_in(const char* dir, const char* name) {
  static char buf[4][4096];
  static int next = 0;
  char* p = buf[next++ % 4];
  snprintf(p, sizeof buf[0], "%s/%s", dir, name);
  return p;
}

static const char* run_dir(const char* name) {
  static char buf[4][4096];
  static int next = 0;
  char* p = buf[next++ % 4];
  snprintf(p, sizeof buf[0], "%s/%s", g_scratch, name);
  return p;
}

static const char* const kRunFiles[] = {"config.toml", "run.json", "metrics.csv", "checkpoint.safetensors",
                                        "policy.safetensors", "eval.json"};

/* Removes a run directory left by an earlier test run (glibc's remove() removes empty
 * directories too). */
static void remove_run(const char* dir) {
  size_t i;
  for (i = 0; i < sizeof kRunFiles / sizeof kRunFiles[0]; ++i) remove(path_in(dir, kRunFiles[i]));
  remove(dir);
}

static int file_exists(const char* path) {
  FILE* f = fopen(path, "rb");
  if (!f) return 0;
  fclose(f);
  return 1;
}

/* The whole file (NUL-terminated, caller frees) and its size; NULL if it cannot be read. */
static char* read_all(const char* path, size_t* size) {
  FILE* f = fopen(path, "rb");
  char* data = NULL;
  size_t n = 0, cap = 0, got;
  if (!f) return NULL;
  do {
    if (n + 4096 + 1 > cap) {
      char* grown;
      cap = 2 * cap + 4096 + 1;
      grown = (char*)realloc(data, cap);
      if (!grown) {
        free(data);
        fclose(f);
        return NULL;
      }
      data = grown;
    }
    got = fread(data + n, 1, 4096, f);
    n += got;
  } while (got > 0);
  fclose(f);
  data[n] = '\0';
  if (size) *size = n;
  return data;
}

static void append_text(const char* path, const char* text) {
  FILE* f = fopen(path, "ab");
  if (CHECK(f != NULL)) {
    fputs(text, f);
    fclose(f);
  }
}

static dener_run_info run_info(const dener_run* r) {
  dener_run_info i;
  memset(&i, 0, sizeof i);
  i.struct_size = sizeof i;
  CHECK_OK(dener_run_info_get(r, &i));
  return i;
}

/* A new run of the tiny configs in scratch/name (removed first); NULL on failure. */
static dener_run* new_run(const char* name) {
  const dener_world_config w = tiny_world();
  const dener_trainer_config t = run_trainer();
  const dener_run_config c = tiny_run();
  dener_run* r = NULL;
  remove_run(run_dir(name));
  CHECK_OK(dener_run_create(run_dir(name), &w, &t, &c, "{\"by\": \"test\"}", &r));
  return r;
}

#endif /* DENER_TESTS_CAPI_RUN_COMMON_H */
