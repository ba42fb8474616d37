/* Built by install_and_build_examples.sh against the installed libdener_dds with nothing but
 * `pkg-config --cflags --libs dener-dds`: dds.h compiles as C99, the library loads, its ABI is
 * the header's, and a ground-station node comes up on the installed loopback configuration
 * (`pkg-config --variable=loopback_config dener-dds`: the lo interface only, no multicast) and
 * goes again. Nothing is published.
 * usage: dds_pkgconfig LOOPBACK_XML DOMAIN */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <dener/dds.h>

#define TRY(call)                                                               \
  do {                                                                          \
    if ((call) != DENER_OK) {                                                   \
      fprintf(stderr, "%s failed: %s\n", #call, dener_dds_last_error());        \
      return 1;                                                                 \
    }                                                                           \
  } while (0)

int main(int argc, char** argv) {
  static const char* const names[] = {"pc_install"};
  char uri[4200];
  char topic[128];
  dener_dds_options opts;
  dener_dds_node* node = NULL;
  int32_t n_drones = 0, mode = -1, role = -1;
  if (argc != 3) {
    fprintf(stderr, "usage: %s LOOPBACK_XML DOMAIN\n", argv[0]);
    return 2;
  }
  if (dener_dds_abi_version() != DENER_DDS_ABI_VERSION) {
    fprintf(stderr, "libdener_dds has ABI %d, dds.h says %d\n", (int)dener_dds_abi_version(), DENER_DDS_ABI_VERSION);
    return 1;
  }
  snprintf(uri, sizeof uri, "file://%s", argv[1]);
  TRY(dener_dds_options_default(&opts, sizeof opts));
  opts.mode = DENER_DDS_ROS2;
  opts.role = DENER_DDS_GROUND;
  opts.domain_id = (uint32_t)strtoul(argv[2], NULL, 10);
  opts.config = uri;
  opts.drone_names = names;
  opts.n_drones = 1;
  TRY(dener_dds_node_create(&opts, &node));
  TRY(dener_dds_node_info_get(node, &n_drones, &mode, &role));
  TRY(dener_dds_node_topic_name_get(node, DENER_DDS_TOPIC_POSE, 0, topic, sizeof topic, NULL));
  dener_dds_node_destroy(node);
  if (n_drones != 1 || mode != DENER_DDS_ROS2 || role != DENER_DDS_GROUND || strcmp(topic, "rt/pc_install/pose") != 0) {
    fprintf(stderr, "node info %d %d %d, pose topic '%s'\n", (int)n_drones, (int)mode, (int)role, topic);
    return 1;
  }
  printf("libdener_dds ABI %d: a ros2 ground node on %s (domain %u) reads %s\n", (int)dener_dds_abi_version(), argv[1],
         (unsigned)opts.domain_id, topic);
  return 0;
}
