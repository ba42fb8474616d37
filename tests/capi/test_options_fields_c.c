/*
 * The front ends' options described by their own libraries, from plain C99:
 * dener_render_options_field_count / _field_info_get (libdener_render) and, when it is built,
 * dener_dds_options_field_count / _field_info_get (libdener_dds).
 *  - every member of the struct in render.h / dds.h is listed, in order, with the offset and
 *    size this compiler gives it (offsetof, sizeof), its type and element count;
 *  - the defaults reported are the bytes *_options_default writes, and those are the defaults
 *    the headers document;
 *  - each bounded field is refused just past its bounds, with a message naming the field;
 *  - a bad index, a NULL pointer and a wrong struct_size are refused with their statuses and
 *    nothing is written.
 * Exit status 0 = pass.
 */
#include <math.h>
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

/* What this compiler says of one member, and what it must be described as. */
typedef struct expected_field {
  const char* name;
  size_t offset;
  size_t size;
  int32_t type;
  int32_t count;
} expected_field;

#define MEMBER(S, f, type, count) {#f, offsetof(S, f), sizeof(((S*)0)->f), type, count}

/* One library's reflection. */
typedef struct reflection {
  const char* what;
  dener_status (*count)(int32_t*);
  dener_status (*info)(int32_t, dener_config_field_info*);
  last_error_fn last;
  const expected_field* fields;
  int32_t n_fields;
} reflection;

static int get_info(const reflection* r, int32_t i, dener_config_field_info* f) {
  memset(f, 0, sizeof *f);
  f->struct_size = sizeof *f;
  return r->info(i, f) == DENER_OK;
}

/* Element k of the member a field describes, in a struct at base, as a double. */
static double element(const void* base, const dener_config_field_info* f, int32_t k) {
  const unsigned char* p = (const unsigned char*)base + f->offset;
  int32_t i32;
  uint32_t u32;
  double d;
  switch (f->value_type) {
    case DENER_FIELD_INT32:
    case DENER_FIELD_BOOL:
    case DENER_FIELD_ENUM:
      memcpy(&i32, p + (size_t)k * sizeof i32, sizeof i32);
      return (double)i32;
    case DENER_FIELD_UINT32:
      memcpy(&u32, p + (size_t)k * sizeof u32, sizeof u32);
      return (double)u32;
    case DENER_FIELD_UINT8:
      return (double)p[k];
    case DENER_FIELD_DOUBLE:
      memcpy(&d, p + (size_t)k * sizeof d, sizeof d);
      return d;
    default:
      return NAN;
  }
}

/* The pointer a STRING / STRING_LIST field holds in a struct at base. */
static const void* pointer(const void* base, const dener_config_field_info* f) {
  const void* v;
  memcpy(&v, (const unsigned char*)base + f->offset, sizeof v);
  return v;
}

/* Every member in order with this compiler's offset and size; the reported defaults are the
 * ones in `defaults` (what *_options_default wrote). */
static void check_fields(const reflection* r, const void* defaults) {
  int32_t n = -1, i, k;
  dener_config_field_info f;
  CHECK_OK(r->count(&n));
  if (!CHECK(n == r->n_fields)) fprintf(stderr, "    %s: %d fields, expected %d\n", r->what, n, r->n_fields);
  for (i = 0; i < n && i < r->n_fields; ++i) {
    const expected_field* e = &r->fields[i];
    if (!CHECK(get_info(r, i, &f))) continue;
    if (!CHECK(strcmp(f.name, e->name) == 0 && f.offset == e->offset && f.size == e->size &&
               f.value_type == e->type && f.count == e->count))
      fprintf(stderr, "    %s field %d: %s at %u (%u bytes, type %d x %d), expected %s at %u (%u, %d x %d)\n", r->what,
              i, f.name, f.offset, f.size, f.value_type, f.count, e->name, (unsigned)e->offset, (unsigned)e->size,
              e->type, e->count);
    CHECK(f.struct_size == sizeof f && f.doc != NULL && f.doc[0] != '\0' && f.default_value != NULL);
    CHECK(f.size % (uint32_t)f.count == 0);
    if (f.value_type == DENER_FIELD_STRING || f.value_type == DENER_FIELD_STRING_LIST) {
      CHECK(f.default_value[0] == 0.0 && pointer(defaults, &f) == NULL);
      continue;
    }
    for (k = 0; k < f.count; ++k)
      if (!CHECK(element(defaults, &f, k) == f.default_value[k]))
        fprintf(stderr, "    %s.%s[%d]: default %g reported, %g written\n", r->what, f.name, k, f.default_value[k],
                element(defaults, &f, k));
  }
}

/* Bad indices, NULL and struct_size: the status, a message naming the argument, nothing written. */
static void check_errors(const reflection* r) {
  int32_t n = 0;
  dener_config_field_info f, before;
  CHECK_OK(r->count(&n));
  CHECK_LIB_ERROR(r->count(NULL), DENER_ERR_NULL_POINTER, r->last, "count");
  memset(&f, 0x5A, sizeof f);
  f.struct_size = sizeof f;
  before = f;
  CHECK_LIB_ERROR(r->info(n, &f), DENER_ERR_INVALID_ARGUMENT, r->last, "index");
  CHECK_LIB_ERROR(r->info(-1, &f), DENER_ERR_INVALID_ARGUMENT, r->last, "index");
  CHECK_LIB_ERROR(r->info(INT32_MAX, &f), DENER_ERR_INVALID_ARGUMENT, r->last, "index");
  CHECK(memcmp(&f, &before, sizeof f) == 0);
  CHECK_LIB_ERROR(r->info(0, NULL), DENER_ERR_NULL_POINTER, r->last, "info");
  f.struct_size = 3;
  before = f;
  CHECK_LIB_ERROR(r->info(0, &f), DENER_ERR_STRUCT_SIZE, r->last, "struct_size");
  f.struct_size = sizeof f + 8;
  CHECK_LIB_ERROR(r->info(0, &f), DENER_ERR_STRUCT_SIZE, r->last, "struct_size");
  f.struct_size = 3;
  CHECK(memcmp(&f, &before, sizeof f) == 0);
  CHECK(get_info(r, n - 1, &f));
  CHECK(strcmp(r->last(), "") == 0); /* a success clears the message */
}

/* Stores v into element 0 of the member f describes (a numeric field) in a struct at base. */
static void store(void* base, const dener_config_field_info* f, double v) {
  unsigned char* p = (unsigned char*)base + f->offset;
  int32_t i32;
  uint32_t u32;
  switch (f->value_type) {
    case DENER_FIELD_INT32:
    case DENER_FIELD_BOOL:
    case DENER_FIELD_ENUM:
      i32 = (int32_t)v;
      memcpy(p, &i32, sizeof i32);
      break;
    case DENER_FIELD_UINT32:
      u32 = (uint32_t)v;
      memcpy(p, &u32, sizeof u32);
      break;
    case DENER_FIELD_DOUBLE:
      memcpy(p, &v, sizeof v);
      break;
    default:
      break;
  }
}

/* Sets field f past `bound` in a copy of good and expects `check` to refuse it naming f. */
static void expect_refused(const reflection* r, const void* good, size_t size, const dener_config_field_info* f,
                           dener_status (*check)(const void*), double value, const char* which) {
  unsigned char opts[512];
  memcpy(opts, good, size);
  store(opts, f, value);
  if (!CHECK_LIB_ERROR(check(opts), DENER_ERR_INVALID_ARGUMENT, r->last, f->name))
    fprintf(stderr, "    %s.%s = %g (%s its range [%g, %g])\n", r->what, f->name, value, which, f->min, f->max);
}

/* Each bounded numeric field, set just past each of its bounds (and to NaN for reals) in a copy
 * of `good`, is refused by `check` with a message naming the field; `good` itself gives
 * good_status. */
static void check_bounds(const reflection* r, const void* good, size_t size, dener_status (*check)(const void*),
                         dener_status good_status) {
  int32_t n = 0, i;
  dener_config_field_info f;
  if (!CHECK(size <= 512)) return;
  CHECK_OK(r->count(&n));
  CHECK(check(good) == good_status);
  for (i = 0; i < n; ++i) {
    if (!get_info(r, i, &f) || f.value_type == DENER_FIELD_UINT8 || f.value_type == DENER_FIELD_STRING ||
        f.value_type == DENER_FIELD_STRING_LIST || f.range == DENER_RANGE_ANY)
      continue;
    if (!isinf(f.max))
      expect_refused(r, good, size, &f, check, f.value_type == DENER_FIELD_DOUBLE ? f.max * 2 + 1 : f.max + 1,
                     "above");
    if (!(f.value_type == DENER_FIELD_UINT32 && f.min == 0))
      expect_refused(r, good, size, &f, check, f.range == DENER_RANGE_ABOVE ? f.min : f.min - 1, "below");
    if (f.value_type == DENER_FIELD_DOUBLE) expect_refused(r, good, size, &f, check, NAN, "not in");
  }
}

/* ----- libdener_render ----------------------------------------------------------------------- */

#define R(f, type, count) MEMBER(dener_render_options, f, type, count)
static const expected_field kRenderFields[] = {
    R(width, DENER_FIELD_INT32, 1),           R(height, DENER_FIELD_INT32, 1),
    R(margin, DENER_FIELD_INT32, 1),          R(view_half_size, DENER_FIELD_DOUBLE, 1),
    R(view_center, DENER_FIELD_DOUBLE, 2),    R(show_edges, DENER_FIELD_BOOL, 1),
    R(show_cr_circles, DENER_FIELD_BOOL, 1),  R(show_scale_bar, DENER_FIELD_BOOL, 1),
    R(show_legend, DENER_FIELD_BOOL, 1),      R(show_arena, DENER_FIELD_BOOL, 1),
    R(show_time, DENER_FIELD_BOOL, 1),        R(highlight_evader, DENER_FIELD_BOOL, 1),
    R(line_thickness, DENER_FIELD_INT32, 1),  R(font_scale, DENER_FIELD_DOUBLE, 1),
    R(title, DENER_FIELD_STRING, 1),          R(pursuer_rgb, DENER_FIELD_UINT8, 3),
    R(evader_rgb, DENER_FIELD_UINT8, 3),      R(obstacle_rgb, DENER_FIELD_UINT8, 3),
    R(edge_rgb, DENER_FIELD_UINT8, 3),        R(background_rgb, DENER_FIELD_UINT8, 3),
    R(text_rgb, DENER_FIELD_UINT8, 3),
};
#undef R

static dener_status render_validate(const void* opts) {
  return dener_render_options_validate((const dener_render_options*)opts);
}

/* A field by name. */
static int find(const reflection* r, const char* name, dener_config_field_info* f) {
  int32_t n = 0, i;
  if (r->count(&n) != DENER_OK) return 0;
  for (i = 0; i < n; ++i)
    if (get_info(r, i, f) && strcmp(f->name, name) == 0) return 1;
  return 0;
}

static void test_render(void) {
  const reflection r = {"dener_render_options", dener_render_options_field_count,
                        dener_render_options_field_info_get, dener_render_last_error, kRenderFields,
                        (int32_t)(sizeof kRenderFields / sizeof kRenderFields[0])};
  dener_render_options o;
  dener_config_field_info f;
  char long_title[1100];

  CHECK(dener_render_options_default(&o, sizeof o) == DENER_OK);
  /* The defaults render.h documents. */
  CHECK(o.width == 800 && o.height == 800 && o.margin == 56 && o.view_half_size == 0.0 && o.view_center[0] == 0.0 &&
        o.view_center[1] == 0.0);
  CHECK(o.show_edges == 1 && o.show_cr_circles == 1 && o.show_scale_bar == 1 && o.show_legend == 1 &&
        o.show_arena == 1 && o.show_time == 1 && o.highlight_evader == 1);
  CHECK(o.line_thickness == 2 && o.font_scale == 1.0 && o.title == NULL);
  CHECK(o.pursuer_rgb[0] == 214 && o.pursuer_rgb[1] == 39 && o.pursuer_rgb[2] == 40);
  CHECK(o.text_rgb[0] == 30 && o.background_rgb[2] == 255 && o.edge_rgb[1] == 90 && o.obstacle_rgb[0] == 128 &&
        o.evader_rgb[1] == 160);

  check_fields(&r, &o);
  check_errors(&r);

  /* The bounds render.h documents, as the reflection reports them. */
  CHECK(find(&r, "width", &f) && f.range == DENER_RANGE_CLOSED && f.min == 16 && f.max == 8192);
  CHECK(find(&r, "line_thickness", &f) && f.min == 1 && f.max == 64);
  CHECK(find(&r, "font_scale", &f) && f.range == DENER_RANGE_ABOVE && f.min == 0 && f.max == 16);
  CHECK(find(&r, "show_edges", &f) && f.range == DENER_RANGE_CLOSED && f.min == 0 && f.max == 1);
  CHECK(find(&r, "title", &f) && f.range == DENER_RANGE_CLOSED && f.max == 1023);
  CHECK(find(&r, "pursuer_rgb", &f) && f.default_value[0] == 214 && f.default_value[2] == 40);

  check_bounds(&r, &o, sizeof o, render_validate, DENER_OK);
  /* The rule between fields, after the table's: the margin against the image. */
  o.width = 100;
  o.margin = 47;
  CHECK_LIB_ERROR(dener_render_options_validate(&o), DENER_ERR_INVALID_ARGUMENT, dener_render_last_error, "margin");
  o.margin = 46;
  CHECK_OK(dener_render_options_validate(&o));
  memset(long_title, 'x', sizeof long_title - 1);
  long_title[sizeof long_title - 1] = '\0';
  o.title = long_title;
  CHECK_LIB_ERROR(dener_render_options_validate(&o), DENER_ERR_INVALID_ARGUMENT, dener_render_last_error, "title");
  long_title[1023] = '\0';
  CHECK_OK(dener_render_options_validate(&o));
}

/* ----- libdener_dds -------------------------------------------------------------------------- */

#ifdef DENER_TEST_DDS
#define D(f, type, count) MEMBER(dener_dds_options, f, type, count)
static const expected_field kDdsFields[] = {
    D(mode, DENER_FIELD_ENUM, 1),          D(role, DENER_FIELD_ENUM, 1),
    D(setpoint_type, DENER_FIELD_ENUM, 1), D(domain_id, DENER_FIELD_UINT32, 1),
    D(config, DENER_FIELD_STRING, 1),      D(drone_names, DENER_FIELD_STRING_LIST, 1),
    D(n_drones, DENER_FIELD_INT32, 1),     D(frame_id, DENER_FIELD_STRING, 1),
    D(security, DENER_FIELD_STRING, 1),    D(pose_source, DENER_FIELD_ENUM, 1),
    D(mocap_topic, DENER_FIELD_STRING, 1), D(clock_source, DENER_FIELD_ENUM, 1),
    D(ros_node_name, DENER_FIELD_STRING, 1), D(services, DENER_FIELD_ENUM, 1),
};
#undef D

/* dds has no validate call: dener_dds_node_create checks every option before it touches DDS.
 * The options given here carry a configuration Cyclone refuses, so options that pass the checks
 * end in DENER_ERR_IO from dds_create_domain and never make a participant. */
static const char kBadConfig[] = "<CycloneDDS><Domain><General><NoSuchElement/></General></Domain></CycloneDDS>";

static dener_status dds_check(const void* opts) {
  dener_dds_node* node = NULL;
  const dener_status st = dener_dds_node_create((const dener_dds_options*)opts, &node);
  dener_dds_node_destroy(node); /* NULL unless the configuration was taken after all */
  return st;
}

static void test_dds(void) {
  static const char* const names[] = {"cf1"};
  const reflection r = {"dener_dds_options", dener_dds_options_field_count, dener_dds_options_field_info_get,
                        dener_dds_last_error, kDdsFields, (int32_t)(sizeof kDdsFields / sizeof kDdsFields[0])};
  dener_dds_options o;
  dener_config_field_info f;
  char frame[300];

  CHECK(dener_dds_options_default(&o, sizeof o) == DENER_OK);
  /* The defaults dds.h documents. */
  CHECK(o.mode == DENER_DDS_NATIVE && o.role == DENER_DDS_GROUND && o.setpoint_type == DENER_DDS_SETPOINT_POSITION &&
        o.domain_id == 0 && o.config == NULL && o.drone_names == NULL && o.n_drones == 0 && o.frame_id == NULL &&
        o.security == NULL && o.pose_source == DENER_DDS_POSES_PER_DRONE && o.mocap_topic == NULL &&
        o.clock_source == DENER_DDS_CLOCK_SYSTEM && o.ros_node_name == NULL && o.services == DENER_DDS_SERVICES_NONE);

  check_fields(&r, &o);
  check_errors(&r);

  CHECK(find(&r, "mode", &f) && f.n_names == 2 && strcmp(f.names[DENER_DDS_ROS2], "ros2") == 0 && f.max == 1);
  CHECK(find(&r, "role", &f) && strcmp(f.names[DENER_DDS_PROXY], "proxy") == 0);
  CHECK(find(&r, "setpoint_type", &f) && strcmp(f.names[DENER_DDS_SETPOINT_FULL_STATE], "full_state") == 0);
  CHECK(find(&r, "domain_id", &f) && f.range == DENER_RANGE_CLOSED && f.min == 0 && f.max == 232);
  CHECK(find(&r, "n_drones", &f) && f.min == 1 && f.max == 1024);
  CHECK(find(&r, "drone_names", &f) && f.min == 1 && f.max == 63);
  CHECK(find(&r, "frame_id", &f) && f.range == DENER_RANGE_CLOSED && f.max == 255);
  CHECK(find(&r, "security", &f) && f.range == DENER_RANGE_CLOSED && f.max == 4095);
  CHECK(find(&r, "pose_source", &f) && f.n_names == 2 && strcmp(f.names[DENER_DDS_POSES_PER_DRONE], "per_drone") == 0 &&
        strcmp(f.names[DENER_DDS_POSES_MOCAP], "mocap") == 0);
  CHECK(find(&r, "mocap_topic", &f) && f.range == DENER_RANGE_CLOSED && f.min == 1 && f.max == 255);
  CHECK(find(&r, "ros_node_name", &f) && f.range == DENER_RANGE_CLOSED && f.min == 1 && f.max == 255);
  CHECK(find(&r, "clock_source", &f) && f.n_names == 2 && strcmp(f.names[DENER_DDS_CLOCK_SYSTEM], "system") == 0 &&
        strcmp(f.names[DENER_DDS_CLOCK_ROS], "ros") == 0);
  CHECK(find(&r, "services", &f) && f.n_names == 2 && strcmp(f.names[DENER_DDS_SERVICES_NONE], "none") == 0 &&
        strcmp(f.names[DENER_DDS_SERVICES_CRAZYSWARM2], "crazyswarm2") == 0);

  o.drone_names = names;
  o.n_drones = 1;
  o.config = kBadConfig;
  check_bounds(&r, &o, sizeof o, dds_check, DENER_ERR_IO);
  memset(frame, 'w', sizeof frame - 1);
  frame[sizeof frame - 1] = '\0';
  o.frame_id = frame;
  CHECK_LIB_ERROR(dds_check(&o), DENER_ERR_INVALID_ARGUMENT, dener_dds_last_error, "frame_id");
  frame[255] = '\0';
  CHECK(dds_check(&o) == DENER_ERR_IO);
  o.frame_id = NULL;
  /* mocap poses: a ROS 2 topic name, and ros2 mode (the rules after the table's). */
  o.pose_source = DENER_DDS_POSES_MOCAP;
  CHECK_LIB_ERROR(dds_check(&o), DENER_ERR_INVALID_ARGUMENT, dener_dds_last_error, "pose_source = mocap needs mode");
  o.mode = DENER_DDS_ROS2;
  CHECK(dds_check(&o) == DENER_ERR_IO);
  o.mocap_topic = "";
  CHECK_LIB_ERROR(dds_check(&o), DENER_ERR_INVALID_ARGUMENT, dener_dds_last_error, "mocap_topic");
  o.mocap_topic = "/mocap//poses";
  CHECK_LIB_ERROR(dds_check(&o), DENER_ERR_INVALID_ARGUMENT, dener_dds_last_error, "mocap_topic");
  o.mocap_topic = "/mocap/2poses";
  CHECK_LIB_ERROR(dds_check(&o), DENER_ERR_INVALID_ARGUMENT, dener_dds_last_error, "mocap_topic");
  o.mocap_topic = "/poses/";
  CHECK_LIB_ERROR(dds_check(&o), DENER_ERR_INVALID_ARGUMENT, dener_dds_last_error, "mocap_topic");
  o.mocap_topic = "/po-ses";
  CHECK_LIB_ERROR(dds_check(&o), DENER_ERR_INVALID_ARGUMENT, dener_dds_last_error, "mocap_topic");
  o.mocap_topic = "/";
  CHECK_LIB_ERROR(dds_check(&o), DENER_ERR_INVALID_ARGUMENT, dener_dds_last_error, "mocap_topic");
  o.mocap_topic = "/lab_2/poses";
  CHECK(dds_check(&o) == DENER_ERR_IO);
  o.mocap_topic = "poses";
  CHECK(dds_check(&o) == DENER_ERR_IO);
  /* services: ROS 2 services, so ros2 mode only. */
  o.mocap_topic = NULL;
  o.services = DENER_DDS_SERVICES_CRAZYSWARM2;
  CHECK(dds_check(&o) == DENER_ERR_IO);
  o.mode = DENER_DDS_NATIVE;
  o.pose_source = DENER_DDS_POSES_PER_DRONE;
  CHECK_LIB_ERROR(dds_check(&o), DENER_ERR_INVALID_ARGUMENT, dener_dds_last_error, "services = crazyswarm2 needs mode");
}
#endif

int main(void) {
  test_render();
#ifdef DENER_TEST_DDS
  test_dds();
#endif
  printf("%d checks passed, %d failed\n", g_passed, g_failed);
  return g_failed ? 1 : 0;
}
