/* render.h from plain C99: it compiles with -std=c99 -pedantic, and the basic calls work.
 * Exit status 0 on success. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dener/dener.h"
#include "dener/render.h"

static int failures = 0;
#define CHECK(cond)                                               \
  do {                                                            \
    if (!(cond)) {                                                \
      fprintf(stderr, "%s:%d: CHECK(%s) failed: %s\n", __FILE__, \
              __LINE__, #cond, dener_render_last_error());        \
      ++failures;                                                 \
    }                                                             \
  } while (0)

int main(void) {
  dener_world_config cfg;
  dener_world* world = NULL;
  dener_render_options opts;
  dener_render_recorder* rec = NULL;
  const double agents[8] = {-0.5, 0.5, 0.5, 0.5, -0.5, -0.5, 0.25, -0.25};
  uint8_t* rgb;
  size_t n;
  long u, v;
  double s;

  CHECK(dener_render_abi_version() == DENER_RENDER_ABI_VERSION);
  CHECK(dener_world_config_default(&cfg, sizeof cfg) == DENER_OK);
  CHECK(dener_world_create(&cfg, &world) == DENER_OK);
  CHECK(dener_world_state_set(world, agents, 8, NULL, 0, NULL, 0) == DENER_OK);
  CHECK(dener_render_options_default(&opts, sizeof opts) == DENER_OK);
  opts.width = 200;
  opts.height = 160;
  opts.margin = 12;
  opts.title = "C99";

  n = (size_t)opts.width * (size_t)opts.height * 3;
  rgb = (uint8_t*)malloc(n);
  CHECK(rgb != NULL);
  CHECK(dener_render_snapshot_rgb(world, &opts, rgb, n) == DENER_OK);
  /* The evader (agent 3) at (0.25, -0.25) is green at its pixel. */
  s = (160.0 - 24.0) / (2.0 * 1.1);
  u = (long)(199.0 / 2.0 + s * 0.25 + 0.5);
  v = (long)(159.0 / 2.0 + s * 0.25 + 0.5);
  CHECK(rgb[(v * 200 + u) * 3 + 0] == opts.evader_rgb[0]);
  CHECK(rgb[(v * 200 + u) * 3 + 1] == opts.evader_rgb[1]);
  CHECK(rgb[(v * 200 + u) * 3 + 2] == opts.evader_rgb[2]);
  CHECK(dener_render_snapshot_rgb(world, &opts, rgb, n - 1) == DENER_ERR_BUFFER_TOO_SMALL);
  CHECK(strlen(dener_render_last_error()) > 0);
  CHECK(dener_render_snapshot_rgb(NULL, &opts, rgb, n) == DENER_ERR_NULL_POINTER);
  CHECK(dener_render_snapshot_png(world, &opts, "/nonexistent/dir/x.png") == DENER_ERR_IO);

  CHECK(dener_render_recorder_create(world, &opts, &rec) == DENER_OK);
  CHECK(dener_render_recorder_capture(rec, world) == DENER_OK);
  CHECK(dener_render_recorder_trajectory_rgb(rec, rgb, n) == DENER_OK);
  CHECK(strcmp(dener_render_last_error(), "") == 0);
  dener_render_recorder_destroy(rec);
  dener_render_recorder_destroy(NULL);

  free(rgb);
  dener_world_destroy(world);
  if (failures) fprintf(stderr, "%d check(s) failed\n", failures);
  return failures ? 1 : 0;
}
