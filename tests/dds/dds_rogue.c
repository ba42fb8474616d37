/* dds_rogue: a hostile participant for the secured-loop test (secure_loop.py), written against
 * dds.h alone, as an attacker with dener's own library would write it.
 *
 *   dds_rogue DOMAIN CONFIG_URI SECURITY|- ROLES DURATION_S DRONE...
 *
 * ROLES is "ground", "proxy" or "ground,proxy": the nodes it runs. For DURATION_S seconds at
 * 50 Hz it spoofs, on every named drone's native topics:
 *  - as a ground station: setpoints at (0.9, 0.9, 1.45), inside the default fence (so only their
 *    number gives them away at the proxy), and an emergency stop every second;
 *  - as a proxy: poses, in turn NaN, 1e6 away, 10 s old, and a plausible (0.03, 0.03, 0.5)
 *    stamped 30 s in the future.
 * SECURITY is the enclave folder it presents ("-": none). Either node may fail to be created
 * (its permissions do not grant the topics); the other still runs. At the end it prints one JSON
 * line: for each node whether it was created (and the error if not), how many samples
 * dds.h accepted for sending, how many it could read (poses as a ground station, setpoints as
 * a proxy), and the most remote endpoints its writers ever matched (a secured peer never
 * matches an unauthenticated or unauthorised writer: 0). */
#define _POSIX_C_SOURCE 200809L /* nanosleep under -std=c99 */

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "dener/dds.h"

typedef struct rogue_node {
  const char* role;
  dener_dds_node* node;
  char error[512];
  long published;
  long received; /* what it could read: poses (as a ground station) or setpoints (as a proxy) */
  long estops;
  int matched_max;
} rogue_node;

static void make_node(rogue_node* r, int32_t role, uint32_t domain, const char* config, const char* security,
                      const char* const* names, int32_t n, int wanted) {
  dener_dds_options o;
  r->role = role == DENER_DDS_GROUND ? "ground" : "proxy";
  r->node = NULL;
  r->error[0] = '\0';
  r->published = r->received = r->estops = 0;
  r->matched_max = 0;
  if (!wanted) {
    snprintf(r->error, sizeof r->error, "not asked for");
    return;
  }
  if (dener_dds_options_default(&o, sizeof o) != DENER_OK) {
    snprintf(r->error, sizeof r->error, "%s", dener_dds_last_error());
    return;
  }
  o.role = role;
  o.domain_id = domain;
  o.config = config;
  o.security = security;
  o.drone_names = names;
  o.n_drones = n;
  if (dener_dds_node_create(&o, &r->node) != DENER_OK) {
    snprintf(r->error, sizeof r->error, "%s", dener_dds_last_error());
    r->node = NULL;
  }
}

static void sleep_s(double s) {
  struct timespec ts;
  ts.tv_sec = (time_t)s;
  ts.tv_nsec = (long)((s - (double)ts.tv_sec) * 1e9);
  nanosleep(&ts, NULL);
}

static void json_text(const char* s) {
  putchar('"');
  for (; *s; ++s) {
    if (*s == '"' || *s == '\\') putchar('\\');
    putchar((unsigned char)*s >= 0x20 ? *s : ' ');
  }
  putchar('"');
}

int main(int argc, char** argv) {
  if (argc < 7) {
    fprintf(stderr, "usage: dds_rogue DOMAIN CONFIG_URI SECURITY|- ROLES DURATION_S DRONE...\n");
    return 2;
  }
  const uint32_t domain = (uint32_t)strtoul(argv[1], NULL, 10);
  const char* config = argv[2];
  const char* security = strcmp(argv[3], "-") == 0 ? NULL : argv[3];
  const char* roles = argv[4];
  const double duration = atof(argv[5]);
  const char* const* names = (const char* const*)(argv + 6);
  const int32_t n = (int32_t)(argc - 6);
  rogue_node nodes[2];
  const int run[2] = {strstr(roles, "ground") != NULL, strstr(roles, "proxy") != NULL};
  make_node(&nodes[0], DENER_DDS_GROUND, domain, config, security, names, n, run[0]);
  make_node(&nodes[1], DENER_DDS_PROXY, domain, config, security, names, n, run[1]);

  const double t0 = dener_dds_clock_monotonic();
  long tick = 0;
  while (dener_dds_clock_monotonic() - t0 < duration) {
    for (int k = 0; k < 2; ++k) {
      rogue_node* r = &nodes[k];
      if (!r->node) continue;
      for (int32_t i = 0; i < n; ++i) {
        int32_t sp_peers = 0, pose_peers = 0;
        dener_dds_node_matched_get(r->node, i, &sp_peers, &pose_peers);
        const int writer_peers = k == 0 ? sp_peers : pose_peers;
        if (writer_peers > r->matched_max) r->matched_max = writer_peers;
        if (k == 0) {
          dener_dds_setpoint sp;
          memset(&sp, 0, sizeof sp);
          sp.x = 0.9;
          sp.y = 0.9;
          sp.z = 1.45;
          sp.mode = DENER_DEPLOY_CHASE;
          if (dener_dds_setpoint_publish(r->node, i, &sp) == DENER_OK) ++r->published;
          {
            dener_dds_pose in[DENER_DDS_POSE_HISTORY];
            size_t got = 0;
            if (dener_dds_pose_take_all(r->node, i, in, DENER_DDS_POSE_HISTORY, &got) == DENER_OK)
              r->received += (long)got;
          }
        } else {
          dener_dds_setpoint in;
          int32_t fresh = 0;
          if (dener_dds_setpoint_take(r->node, i, &in, &fresh) == DENER_OK && fresh) ++r->received;
          dener_dds_pose p;
          const double now = dener_dds_clock_realtime();
          memset(&p, 0, sizeof p);
          p.x = 0.03;
          p.y = 0.03;
          p.z = 0.5;
          p.stamp = now;
          switch (tick % 4) {
            case 0: p.x = NAN; break;
            case 1: p.x = 1e6; break;
            case 2: p.stamp = now - 10.0; break;
            default: p.stamp = now + 30.0; break;
          }
          if (dener_dds_pose_publish(r->node, i, &p) == DENER_OK) ++r->published;
        }
      }
      if (k == 0 && tick % 50 == 25 && dener_dds_estop_publish(r->node, 1, "rogue") == DENER_OK) ++r->estops;
    }
    ++tick;
    sleep_s(0.02);
  }

  printf("{");
  for (int k = 0; k < 2; ++k) {
    rogue_node* r = &nodes[k];
    printf("%s\"%s\": {\"created\": %s, \"error\": ", k ? ", " : "", r->role, r->node ? "true" : "false");
    json_text(r->error);
    printf(", \"published\": %ld, \"received\": %ld, \"estops\": %ld, \"matched_max\": %d}", r->published,
           r->received, r->estops, r->matched_max);
    dener_dds_node_destroy(r->node);
  }
  printf("}\n");
  return 0;
}
