/* dds.h from plain C99 (-pedantic, no extensions), linking libdener_dds and libdener only: the
 * options, an error path, and a native setpoint from a ground node to a proxy node in this
 * process (loopback config, a domain from the PID). Exit status 0 = pass. */
#define _POSIX_C_SOURCE 200809L
#include <dener/dds.h>

#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "test_domain.h"

static int failures = 0;

#define CHECK(cond)                                                     \
  do {                                                                  \
    if (!(cond)) {                                                      \
      fprintf(stderr, "%s:%d: CHECK(%s) failed: %s\n", __FILE__, __LINE__, #cond, \
              dener_dds_last_error());                                  \
      ++failures;                                                       \
    }                                                                   \
  } while (0)

static void sleep_ms(long ms) {
  struct timespec ts;
  ts.tv_sec = ms / 1000;
  ts.tv_nsec = (ms % 1000) * 1000000L;
  nanosleep(&ts, NULL);
}

int main(void) {
  static const char* const names[] = {"cf1", "cf2"};
  char config[1024];
  dener_dds_options o;
  dener_dds_node* ground = NULL;
  dener_dds_node* proxy = NULL;
  dener_dds_node* node = NULL;
  dener_dds_setpoint sp, got;
  int32_t fresh = 0;
  int i;

  CHECK(dener_dds_abi_version() == DENER_DDS_ABI_VERSION);
  CHECK(dener_dds_options_default(&o, sizeof o) == DENER_OK);
  CHECK(o.struct_size == sizeof o);
  /* No drones: rejected, *out cleared, a message. */
  ground = (dener_dds_node*)&o;
  CHECK(dener_dds_node_create(&o, &ground) == DENER_ERR_INVALID_ARGUMENT);
  CHECK(ground == NULL);
  CHECK(strstr(dener_dds_last_error(), "n_drones") != NULL);

  snprintf(config, sizeof config, "file://%s", DENER_DDS_LOOPBACK_XML);
  o.domain_id = dener_test_domain(100, 199);
  o.config = config;
  o.drone_names = names;
  o.n_drones = 2;
  CHECK(dener_dds_node_create(&o, &ground) == DENER_OK);
  o.role = DENER_DDS_PROXY;
  CHECK(dener_dds_node_create(&o, &proxy) == DENER_OK);
  if (!ground || !proxy) return 1;

  memset(&sp, 0, sizeof sp);
  sp.x = 0.5;
  sp.y = -0.5;
  sp.z = 0.25;
  sp.mode = DENER_DEPLOY_CHASE;
  memset(&got, 0, sizeof got);
  for (i = 0; i < 500 && !fresh; ++i) { /* until discovery has matched them: at most 5 s */
    CHECK(dener_dds_setpoint_publish(ground, 1, &sp) == DENER_OK);
    sleep_ms(10);
    CHECK(dener_dds_setpoint_take(proxy, 1, &got, &fresh) == DENER_OK);
  }
  CHECK(fresh == 1);
  CHECK(got.x == 0.5 && got.y == -0.5 && got.z == 0.25);
  CHECK(got.mode == DENER_DEPLOY_CHASE);
  CHECK(got.seq >= 1);
  /* A native proxy has per-drone poses: no NamedPoseArray frames (pose_source, appended in 0.3). */
  CHECK(o.pose_source == DENER_DDS_POSES_PER_DRONE && o.mocap_topic == NULL);
  CHECK(dener_dds_mocap_publish(proxy, NULL, NULL, 0, 0.0) == DENER_ERR_STATE);
  /* Services (appended in 0.3): none by default, and native mode has none to offer. */
  CHECK(o.services == DENER_DDS_SERVICES_NONE);
  CHECK(dener_dds_service_ready_get(proxy, DENER_DDS_SERVICE_TAKEOFF, &fresh) == DENER_ERR_STATE);
  CHECK(strcmp(dener_dds_service_name(DENER_DDS_SERVICE_EMERGENCY), "/all/emergency") == 0);
  CHECK(dener_dds_service_name(DENER_DDS_SERVICE_COUNT) == NULL);
  o.services = DENER_DDS_SERVICES_CRAZYSWARM2;
  CHECK(dener_dds_node_create(&o, &node) == DENER_ERR_INVALID_ARGUMENT && node == NULL);

  dener_dds_node_destroy(proxy);
  dener_dds_node_destroy(ground);
  dener_dds_node_destroy(NULL);
  if (failures) fprintf(stderr, "%d check(s) failed\n", failures);
  return failures ? 1 : 0;
}
