/*
 * dener.h - the stable C ABI of dener.
 *
 * dener simulates N pursuer drones chasing a faster evader in a 2-D particle world (the physics
 * of openai/multiagent-particle-envs "simple_tag"), builds the pursuers' communication network
 * (coverage range or k nearest neighbours) and computes the DeNeR networking reward of
 * "Multi-Agent Dynamically Networked and Decentralized Pursuit-Evasion" (eq. 1, Table I).
 *
 * Conventions (MuJoCo / Box2D v3 / libgit2 style):
 *  - Every function returns a dener_status: DENER_OK (0) or a negative error code. On error,
 *    dener_last_error() holds a message for the calling thread, and no state was changed.
 *  - Errors any function may return, not repeated at each one: DENER_ERR_NULL_POINTER for a
 *    NULL handle or a NULL pointer it needs (the message names the argument),
 *    DENER_ERR_OUT_OF_MEMORY, and DENER_ERR_INTERNAL (a bug in dener: please report it). Each
 *    function's comment lists the other statuses it returns.
 *  - Strings (paths) are NUL-terminated and only read during the call; strings the library
 *    returns are owned by it.
 *  - Handles are opaque, made by dener_<noun>_create and freed by dener_<noun>_destroy;
 *    destroy(NULL) does nothing.
 *  - Config structs begin with uint32_t struct_size. Fill them with dener_<noun>_config_default
 *    (which sets struct_size), then change fields. Fields are only ever appended; the library
 *    reads only the bytes struct_size covers. The library describes every config field itself
 *    (name, type, offset, default, range, enum names, doc): dener_config_field_info_get.
 *  - Files (policies, checkpoints) written by an older dener keep loading: a config field the
 *    file lacks takes its default. A file from a newer dener that has fields this one does not
 *    know is refused (DENER_ERR_FORMAT naming the field).
 *  - Bulk data passes through caller-owned contiguous buffers with explicit element counts
 *    (doubles, row-major). A buffer that is too small is an error, never an overrun.
 *  - Thread safety: distinct handles may be used from distinct threads at once; one handle
 *    must be used by one thread at a time.
 *  - Agents are indexed pursuers first (0 .. n_pursuers-1), then evaders.
 *  - Units: metres, seconds, MPE force units (mass 1).
 */
#ifndef DENER_DENER_H
#define DENER_DENER_H

#include <stddef.h>
#include <stdint.h>

#if defined(_WIN32)
#  if defined(DENER_BUILDING_LIBRARY)
#    define DENER_API __declspec(dllexport)
#  else
#    define DENER_API __declspec(dllimport)
#  endif
#elif defined(__GNUC__)
#  define DENER_API __attribute__((visibility("default")))
#else
#  define DENER_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------------------------------------
 * Versions
 * ------------------------------------------------------------------------------------------- */

#define DENER_VERSION_MAJOR 0
#define DENER_VERSION_MINOR 2
#define DENER_VERSION_PATCH 0
#define DENER_VERSION "0.2.0"

/* The ABI major. It equals the shared library's SOVERSION and changes only on an incompatible
 * change. A binding compares dener_abi_version() with the value it was written for. */
#define DENER_ABI_VERSION 2

/* The library's version string, e.g. "0.2.0" (DENER_VERSION of the library that was built).
 * Static storage; never NULL. */
DENER_API const char* dener_version(void);

/* The library's ABI major (DENER_ABI_VERSION of the library that was built). */
DENER_API int32_t dener_abi_version(void);

/* ---------------------------------------------------------------------------------------------
 * Status and errors
 * ------------------------------------------------------------------------------------------- */

typedef int32_t dener_status;

enum {
  DENER_OK = 0,
  DENER_ERR_INVALID_ARGUMENT = -1, /* a value out of range, NaN/Inf, an unknown enum */
  DENER_ERR_NULL_POINTER = -2,     /* a required pointer or handle was NULL */
  DENER_ERR_BUFFER_TOO_SMALL = -3, /* a caller buffer holds fewer elements than needed */
  DENER_ERR_STRUCT_SIZE = -4,      /* struct_size is not one this library knows */
  DENER_ERR_OUT_OF_MEMORY = -5,
  DENER_ERR_IO = -6,       /* a file could not be read or written */
  DENER_ERR_FORMAT = -7,   /* a file is truncated, corrupt, or of the wrong version or shape */
  DENER_ERR_STATE = -8,    /* the call is not valid in the handle's current state, or a
                            * callback asked a long call to stop (dener_policy_evaluate) */
  DENER_ERR_INTERNAL = -9  /* a bug in dener; please report it with the message */
};

/* The message of the calling thread's last call that returned a dener_status: why it failed
 * (naming the function and the offending argument or field), or "" if it succeeded. Owned by
 * the library, valid until the next dener call on this thread; never NULL. libdener_render
 * keeps its own (dener_render_last_error). */
DENER_API const char* dener_last_error(void);

/* The constant's name for a status, e.g. "DENER_ERR_NULL_POINTER"; "DENER_ERR_UNKNOWN" for a
 * value that is not a dener_status. Static storage; never NULL. */
DENER_API const char* dener_status_name(dener_status status);

/* ---------------------------------------------------------------------------------------------
 * Config reflection: every field of every config struct, described by the library itself
 *
 * The library keeps one table per config struct (name, type, offset, default, range, enum names
 * and a one-line doc of every field, in the struct's order). Bindings build their config classes
 * from it, config files and `--set` name fields by it, and a program can list or check fields
 * without knowing this header's version. Strings and arrays it returns are static.
 * ------------------------------------------------------------------------------------------- */

typedef enum dener_config_kind {
  DENER_CONFIG_WORLD = 0,   /* dener_world_config */
  DENER_CONFIG_VECENV = 1,  /* dener_vecenv_config */
  DENER_CONFIG_TRAINER = 2, /* dener_trainer_config */
  DENER_CONFIG_DEPLOY = 3,  /* dener_deploy_config (defaults for an arena half size of 1) */
  DENER_CONFIG_RUN = 4      /* dener_run_config (appended in 0.2) */
} dener_config_kind;

#define DENER_CONFIG_KIND_COUNT 5

/* The type of one element of a field. Values are only ever appended. The structs of this header
 * use INT32 .. ENUM; the others describe render.h's and dds.h's options (their libraries report
 * them with the same dener_config_field_info: dener_render_options_field_info_get,
 * dener_dds_options_field_info_get). */
typedef enum dener_field_type {
  DENER_FIELD_INT32 = 0,
  DENER_FIELD_INT64 = 1,
  DENER_FIELD_UINT64 = 2,
  DENER_FIELD_DOUBLE = 3,
  DENER_FIELD_BOOL = 4,       /* an int32_t member: 0 or non-zero when range is DENER_RANGE_ANY;
                               * 0 or 1 only when it is DENER_RANGE_CLOSED (min 0, max 1) */
  DENER_FIELD_ENUM = 5,       /* an int32_t member taking 0 .. n_names-1 */
  DENER_FIELD_UINT8 = 6,      /* a uint8_t (render.h's colours: count 3) */
  DENER_FIELD_UINT32 = 7,     /* a uint32_t */
  DENER_FIELD_STRING = 8,     /* a const char* member: a NUL-terminated string, or NULL; read during
                               * the call only. min and max bound its length in bytes when range
                               * is DENER_RANGE_CLOSED (NULL always passes). */
  DENER_FIELD_STRING_LIST = 9 /* a const char* const* member: an array of NUL-terminated strings
                               * whose length is the INT32 field right after it (dds.h's
                               * drone_names and n_drones); min and max bound each string's
                               * length in bytes. */
} dener_field_type;

typedef enum dener_field_range {
  DENER_RANGE_ANY = 0,    /* any value (reals: any finite value) */
  DENER_RANGE_CLOSED = 1, /* min <= value <= max (reals also finite) */
  DENER_RANGE_ABOVE = 2   /* min < value <= max, finite */
} dener_field_range;

typedef struct dener_config_field_info {
  uint32_t struct_size; /* set by the caller to sizeof(dener_config_field_info) */
  const char* name;     /* the member's name, e.g. "n_pursuers": also the key of config files */
  const char* doc;      /* one line: what the field is */
  int32_t value_type;   /* dener_field_type of one element */
  int32_t count;        /* elements: 1, or the length of an array member (np_weights: 3); 1 for
                         * STRING and STRING_LIST (one pointer) */
  uint32_t offset;      /* offsetof(struct, member) */
  uint32_t size;        /* sizeof the member (all its elements) */
  int32_t range;        /* dener_field_range; ENUM fields: DENER_RANGE_CLOSED; BOOL: see above */
  double min, max;      /* the range's bounds (max may be +Inf); ENUM: 0 and n_names - 1;
                         * STRING, STRING_LIST: bounds of a string's length in bytes */
  const double* default_value; /* count values: the default of each element (a UINT64 or INT64
                                * default is exact up to 2^53); STRING and STRING_LIST: one 0,
                                * their default is NULL */
  int32_t n_names;            /* ENUM: the number of values; else 0 */
  const char* const* names;   /* ENUM: names[value], e.g. "mpe", "local"; else NULL */
} dener_config_field_info;

/* *count receives the number of fields of a config struct (struct_size not counted).
 * Errors: DENER_ERR_INVALID_ARGUMENT for an unknown kind. */
DENER_API dener_status dener_config_field_count(int32_t kind, int32_t* count);

/* Field `index` (0 .. count-1, in the struct's order) of config struct `kind` into *info; the
 * caller sets info->struct_size. Errors: DENER_ERR_INVALID_ARGUMENT for an unknown kind or an
 * index out of range, DENER_ERR_STRUCT_SIZE. */
DENER_API dener_status dener_config_field_info_get(int32_t kind, int32_t index, dener_config_field_info* info);

/* *name receives the struct's name ("world", "vecenv", "trainer", "deploy", "run") and *struct_size
 * its size in this library (either pointer may be NULL). Errors: DENER_ERR_INVALID_ARGUMENT for
 * an unknown kind. */
DENER_API dener_status dener_config_kind_get(int32_t kind, const char** name, size_t* struct_size);

/* ---------------------------------------------------------------------------------------------
 * World configuration
 * ------------------------------------------------------------------------------------------- */

typedef enum dener_obs_mode {
  /* simple_tag's exact observation. Agent a (pursuer or evader) sees, in this order:
   *   own velocity (2), own position (2),
   *   every obstacle's position relative to a (2 per obstacle, in obstacle order),
   *   every other agent's position relative to a (2 per agent, agent order, skipping a),
   *   every evader's velocity, skipping a itself (2 per evader).
   * A pursuer's size is 4 + 2M + 2(A-1) + 2E; an evader's is 2 smaller (A agents, E evaders,
   * M obstacles). It grows with N: use DENER_OBS_LOCAL for large swarms. */
  DENER_OBS_MPE = 0,
  /* Fixed size 4 + 3*K_o + 3*K_a + 5, independent of N (K_o = local_k_obstacles,
   * K_a = local_k_agents, sensing radius s = sensing_range):
   *   own velocity (2), own position (2),
   *   K_o nearest obstacles within s: (dx, dy, visible) each, nearest first,
   *   K_a nearest agents of the *other role set* within s: for a pursuer its nearest
   *       teammates (other pursuers), for an evader its nearest pursuers: (dx, dy, visible),
   *   the target: for a pursuer the nearest evader, for an evader the nearest pursuer
   *       (excluding those already listed is NOT done: it is the nearest one),
   *       as (dx, dy, vx, vy, visible) with the target's absolute velocity.
   * Slots with nothing visible are all zeros (visible = 0). "Within s" is distance <= s
   * between centres. Relative positions are other minus own. */
  DENER_OBS_LOCAL = 1
} dener_obs_mode;

typedef enum dener_reward_mode {
  /* simple_tag's unshaped reward: every pursuer gets +10 per (evader, pursuer) contact of
   * the whole team; an evader gets -10 per pursuer touching it minus sum over axes of
   * bound(|x|) (0 below 0.9, 10(x-0.9) below 1, else min(exp(2x-2), 10)). Contact is
   * dist < r_a + r_b. Networking fields are ignored for the reward. */
  DENER_REWARD_MPE = 0,
  /* The paper's Table I plus eq. 1:
   *   pursuer: B + C + CR_P - DR_P + R^NP,  evader: B + C - CR_E. See the fields below. */
  DENER_REWARD_DENER = 1
} dener_reward_mode;

typedef enum dener_protocol {
  DENER_PROTOCOL_NONE = 0, /* no network: N_i is empty, R^NP = 0 */
  DENER_PROTOCOL_CR = 1,   /* coverage range: j in N_i iff dist(i, j) <= d_cr */
  DENER_PROTOCOL_KNN = 2   /* the knn_k nearest other agents, ties by lower index; all others
                            * when fewer than knn_k exist */
} dener_protocol;

typedef enum dener_np_semantics {
  /* eq. 1 literally: c1 * (#evaders in N_i) + c2 * (#walks i->j->k to an evader, k != i)
   * + c3 * (#walks i->j->k->l to an evader, k != i, l != i). Grows with density^3. */
  DENER_NP_WALKS = 0,
  /* c_h for the fewest hops h <= hops along the directed network that reach an evader,
   * else 0. Bounded by c1. */
  DENER_NP_SHORTEST = 1
} dener_np_semantics;

typedef enum dener_bound_form {
  /* -sum over axes of min(exp(5(|x| - L)), bound_cap): the paper's exp(5x - 25) at L = 5 */
  DENER_BOUND_EXP = 0,
  /* -sum over axes of bound(|x| / L) with simple_tag's bound() (0 inside 0.9 L) */
  DENER_BOUND_MPE_SCALED = 1
} dener_bound_form;

typedef enum dener_capture_mode {
  DENER_CAPTURE_SHARED = 0,    /* every pursuer gets w_capture times the team's contacts (MPE) */
  DENER_CAPTURE_INDIVIDUAL = 1 /* a pursuer gets w_capture times its own contacts */
} dener_capture_mode;

/* The order of one step's integration (dener_world_config.integration). Both compute the force
 * F = accel * u + the contact forces from the positions the step starts from. */
typedef enum dener_integration {
  /* openai/multiagent-particle-envs (core.py, what the paper used; the MPE reference vectors):
   *   v <- v (1 - damping) + F/m dt, |v| clamped to max_speed, then p <- p + v dt (the new v). */
  DENER_INTEGRATION_OPENAI = 0,
  /* MPE2's and PettingZoo 1.25 mpe's integrate_state (simple_tag_v3): p <- p + v dt with the
   * velocity the step starts from FIRST, then v <- v (1 - damping) + F/m dt, |v| clamped. */
  DENER_INTEGRATION_MPE2 = 1
} dener_integration;

/* Indices of the per-term reward breakdown (dener_world_reward_terms_get). The terms of an agent
 * sum to its reward. In DENER_REWARD_MPE mode only BOUND and CAPTURE are non-zero. */
enum {
  DENER_TERM_BOUND = 0,     /* B: bounding to the arena (<= 0) */
  DENER_TERM_COLLISION = 1, /* C: collisions with teammates and obstacles (<= 0) */
  DENER_TERM_CAPTURE = 2,   /* +CR_P for pursuers, -CR_E for evaders */
  DENER_TERM_DISTANCE = 3,  /* -DR_P: minus w_distance times distance to the nearest evader */
  DENER_TERM_NETWORK = 4,   /* R^NP (pursuers only) */
  DENER_TERM_COUNT = 5
};

typedef struct dener_world_config {
  uint32_t struct_size; /* set by dener_world_config_default */

  /* Population. Agents are the pursuers then the evaders; obstacles are immovable discs. */
  int32_t n_pursuers;  /* 1 .. 10000; default 3 (simple_tag) */
  int32_t n_evaders;   /* 1 .. 10000; default 1 */
  int32_t n_obstacles; /* 0 .. 10000; default 2 (simple_tag) */

  /* Arena half-size L in metres, in (0, 1e6]: reset draws agents in [-L, L]^2 and obstacles in
   * [-0.9L, 0.9L]^2. There are no walls; the bounding reward keeps agents in. Default 1. */
  double arena_half_size;

  /* Bodies (simple_tag's values by default). Radii in (0, 1e6] m, accel in [0, 1e6],
   * max_speed in (0, 1e6] m/s. The physics' bounds keep every step finite (see dener_world_step). */
  double pursuer_radius;    /* 0.075 */
  double pursuer_accel;     /* 3.0: force = accel * u */
  double pursuer_max_speed; /* 1.0 */
  double evader_radius;     /* 0.05 */
  double evader_accel;      /* 4.0 */
  double evader_max_speed;  /* 1.3: 30% faster, as in the paper */
  double obstacle_radius;   /* 0.2 */

  /* Physics (MPE's values by default). */
  double dt;             /* 0.1 s, in (0, 1e3] */
  double damping;        /* 0.25, in [0, 1] */
  double mass;           /* 1.0, in [1e-6, 1e6] */
  double contact_force;  /* 100, in [0, 1e9] */
  double contact_margin; /* 1e-3, in [1e-9, 1e6]: softness k of the contact force k*softplus(-gap/k) */

  /* Episode length in steps (> 0). Default 25 (MPE); scale it with L (about 25 L). It is used
   * by the vector environment's auto-reset and reported by dener_world_info. */
  int32_t episode_length; /* 1 .. 1e8 */

  /* Observation (dener_obs_mode) and its DENER_OBS_LOCAL parameters. */
  int32_t obs_mode;          /* default DENER_OBS_MPE */
  int32_t local_k_obstacles; /* K_o in 0 .. 64; default 3 */
  int32_t local_k_agents;    /* K_a in 0 .. 64; default 2 */
  double sensing_range;      /* s > 0 metres; default 1.0 */

  /* Seed of the reset stream. Same seed and config give bit-identical episodes. Default 0. */
  uint64_t seed;

  /* Reward (dener_reward_mode); default DENER_REWARD_DENER. */
  int32_t reward_mode;

  /* Network (paper section IV). */
  int32_t protocol;     /* dener_protocol; default DENER_PROTOCOL_KNN */
  double d_cr;          /* CR range in metres (> 0); default 1.0 */
  int32_t knn_k;        /* k in 1 .. 20000; default 2 (the paper's kNN-DeNeR); k at least the
                         * number of other agents means "all others" */
  int32_t hops;         /* terms of eq. 1 used, 1 .. 3; default 3 */
  int32_t np_semantics; /* dener_np_semantics; default DENER_NP_WALKS */
  double np_weights[3]; /* c1, c2, c3, each in [-1e6, 1e6]; default 1, 0.7, 0.4 */

  /* Table I weights, each in [-1e6, 1e6] (so that no reward can overflow). */
  int32_t bound_form;   /* dener_bound_form; default DENER_BOUND_EXP */
  double bound_cap;     /* per-axis cap of the exp form, 0 .. 1e6; default 10 */
  double w_collision;   /* C = -w_collision per overlapping teammate or obstacle; default 1 */
  double w_capture;     /* CR per pursuer-evader contact; default 10 */
  int32_t capture_mode; /* dener_capture_mode; default DENER_CAPTURE_SHARED */
  double w_distance;    /* DR_P = w_distance * distance to the nearest evader; default 0.1 */

  /* Appended in 0.3: a caller compiled against 0.2's header passes the smaller struct_size and
   * gets the default. */
  int32_t integration; /* dener_integration; default DENER_INTEGRATION_OPENAI */
} dener_world_config;

/* Fill *cfg with the defaults (the values listed at each field above). struct_size must be
 * sizeof(dener_world_config) as the caller compiled it; cfg->struct_size is set to it.
 * Errors: DENER_ERR_STRUCT_SIZE if struct_size is not a size of dener_world_config this
 * library knows (*cfg is not written). */
DENER_API dener_status dener_world_config_default(dener_world_config* cfg, size_t struct_size);

/* Check a config without making a world; *cfg is not changed. Errors: DENER_ERR_INVALID_ARGUMENT
 * for a value outside the range documented at its field, NaN/Inf or an unknown enum value (the
 * message names the first offending field), DENER_ERR_STRUCT_SIZE for an unknown
 * cfg->struct_size. */
DENER_API dener_status dener_world_config_validate(const dener_world_config* cfg);

/* ---------------------------------------------------------------------------------------------
 * World: one simulated arena
 * ------------------------------------------------------------------------------------------- */

typedef struct dener_world dener_world;

/* Sizes of a world, for sizing buffers. */
typedef struct dener_world_info {
  uint32_t struct_size; /* set by the caller to sizeof(dener_world_info) */
  int32_t n_agents;     /* n_pursuers + n_evaders */
  int32_t n_pursuers;   /* agents 0 .. n_pursuers-1 */
  int32_t n_evaders;    /* agents n_pursuers .. n_agents-1 */
  int32_t n_obstacles;  /* rows of obstacle_pos in get_state / set_state */
  int32_t action_dim;      /* 2: the force command u per agent */
  int32_t obs_stride;      /* the largest observation size: the row length of obs buffers */
  int32_t obs_dim_pursuer; /* a pursuer's observation size (<= obs_stride) */
  int32_t obs_dim_evader;  /* an evader's observation size (<= obs_stride); rows are zero-padded */
  int32_t n_reward_terms;  /* DENER_TERM_COUNT */
  int32_t episode_length; /* the config's episode_length (1 .. 1e8) */
  int64_t steps;   /* steps since the last reset */
  int64_t episode; /* episodes started since create or the last reset_seeded (which starts
                   * episode 0 again); create starts episode 0 */
  /* Appended in 0.3 (a caller compiled against 0.2's header passes the smaller struct_size and
   * does not get it). */
  uint64_t rng_state; /* the reset stream's state: what the next dener_world_reset draws from
                       * (dener_world_counters_set restores it) */
} dener_world_info;

/* Make a world from *cfg (copied: cfg need not outlive the call) and reset it (episode 0 from
 * cfg->seed). *out receives the handle; free it with dener_world_destroy. Errors: those of
 * dener_world_config_validate; on error *out is set to NULL. */
DENER_API dener_status dener_world_create(const dener_world_config* cfg, dener_world** out);

/* Free a world made by dener_world_create. NULL, and worlds borrowed from a vecenv
 * (dener_vecenv_world_get), are ignored. */
DENER_API void dener_world_destroy(dener_world* world);

/* Copy the world's config into *cfg. The caller sets cfg->struct_size (sizeof as it compiled
 * dener_world_config); only that many bytes are written. Errors: DENER_ERR_STRUCT_SIZE. */
DENER_API dener_status dener_world_config_get(const dener_world* world, dener_world_config* cfg);

/* Fill *info with the world's sizes and counters; the caller sets info->struct_size.
 * Errors: DENER_ERR_STRUCT_SIZE. */
DENER_API dener_status dener_world_info_get(const dener_world* world, dener_world_info* info);

/* Start the next episode from the world's own seed stream: new positions (see
 * arena_half_size), zero velocities, steps = 0, zero rewards, episode + 1. */
DENER_API dener_status dener_world_reset(dener_world* world);

/* Restart the seed stream at `seed`, then reset: the same seed always gives the same episode.
 * The episode counter restarts at 0. */
DENER_API dener_status dener_world_reset_seeded(dener_world* world, uint64_t seed);

/* Advance one step. actions holds u for every agent, [n_agents][2], each in [-1e6, 1e6] (MPE
 * does not clip u; the trainer's actors give u in [-1, 1]). n_actions >= 2 * n_agents. After the
 * call the rewards and reward terms of this step are available. Within the bounds of the config,
 * the state (dener_world_state_set) and the actions, no step can make a state, observation or
 * reward NaN/Inf. Errors: DENER_ERR_BUFFER_TOO_SMALL, DENER_ERR_INVALID_ARGUMENT for a NaN/Inf
 * action or |u| > 1e6 (the message gives its index). The world is not stepped then. (Were a
 * non-finite state to arise anyway, the step would be DENER_ERR_STATE naming the agent, the
 * world unchanged: a guard, not expected.) */
DENER_API dener_status dener_world_step(dener_world* world, const double* actions, size_t n_actions);

/* Write every agent's observation into obs, [n_agents][obs_stride] (rows zero-padded; the
 * layout is that of the config's obs_mode, see dener_obs_mode). n_obs >= n_agents * obs_stride.
 * Errors: DENER_ERR_BUFFER_TOO_SMALL. */
DENER_API dener_status dener_world_observe(const dener_world* world, double* obs, size_t n_obs);

/* *dim receives the size of agent `agent`'s observation (0 <= agent < n_agents).
 * Errors: DENER_ERR_INVALID_ARGUMENT for an agent out of range. */
DENER_API dener_status dener_world_obs_dim_get(const dener_world* world, int32_t agent, int32_t* dim);

/* The last step's reward per agent, [n_agents] (n_rewards >= n_agents); zeros after a reset or
 * set_state. Errors: DENER_ERR_BUFFER_TOO_SMALL. */
DENER_API dener_status dener_world_rewards_get(const dener_world* world, double* rewards, size_t n_rewards);

/* The last step's reward terms, [n_agents][DENER_TERM_COUNT] in DENER_TERM_* order
 * (n_terms >= n_agents * DENER_TERM_COUNT); each row sums to the agent's reward.
 * Errors: DENER_ERR_BUFFER_TOO_SMALL. */
DENER_API dener_status dener_world_reward_terms_get(const dener_world* world, double* terms, size_t n_terms);

/* Copy the state out: positions in metres, velocities in m/s. Each pointer may be NULL to skip
 * it; otherwise its count must cover it: agent_pos and agent_vel [n_agents][2], obstacle_pos
 * [n_obstacles][2]. Errors: DENER_ERR_BUFFER_TOO_SMALL (nothing is written then). */
DENER_API dener_status dener_world_state_get(const dener_world* world,
                                             double* agent_pos, size_t n_agent_pos,
                                             double* agent_vel, size_t n_agent_vel,
                                             double* obstacle_pos, size_t n_obstacle_pos);

/* Inject a state (tests, deployment, replays). Each pointer may be NULL to keep that part.
 * Every value must be finite and at most 1e150 in magnitude (so that squared distances stay
 * finite); |velocity| is not clamped here (the next step clamps it). The step counter is kept;
 * rewards become zero. Errors: DENER_ERR_BUFFER_TOO_SMALL, DENER_ERR_INVALID_ARGUMENT for a
 * NaN/Inf or too large value (the message names it); on error nothing changes. */
DENER_API dener_status dener_world_state_set(dener_world* world,
                                             const double* agent_pos, size_t n_agent_pos,
                                             const double* agent_vel, size_t n_agent_vel,
                                             const double* obstacle_pos, size_t n_obstacle_pos);

/* Restore the counters dener_world_info_get reports: the step counter `steps` (>= 0), the
 * episode counter `episode` (>= 0) and the reset stream's state `rng_state`; positions,
 * velocities and rewards are kept. Together with dener_world_state_set this copies a world: one
 * made from another's config (dener_world_config_get), given its state (dener_world_state_get)
 * and these counters (dener_world_info's steps, episode and rng_state) continues
 * bit-identically, with the same observations and rewards after the same actions and the same
 * next dener_world_reset. (Until its first step the copy's rewards are zero, as after any
 * dener_world_state_set.) Errors: DENER_ERR_INVALID_ARGUMENT for a steps or episode outside
 * 0 .. 2^53 (so that stepping on cannot overflow them; the message names it); on error nothing
 * changes. */
DENER_API dener_status dener_world_counters_set(dener_world* world, int64_t steps, int64_t episode,
                                                uint64_t rng_state);

/* ---------------------------------------------------------------------------------------------
 * The network of the current state (paper section IV-A)
 * ------------------------------------------------------------------------------------------- */

/* Neighbour sets N_i of every agent, CSR style: the neighbours of agent i are
 * indices[offsets[i] .. offsets[i+1]) in increasing distance (ties by index) for kNN and in
 * increasing index for CR. offsets has n_agents + 1 entries. *n_edges (if not NULL) receives
 * the number of indices; call with indices = NULL and n_indices = 0 to learn it. The network
 * is the world's configured protocol evaluated on the current positions. Any of the three
 * pointers may be NULL, not all. Errors: DENER_ERR_NULL_POINTER if all are NULL,
 * DENER_ERR_BUFFER_TOO_SMALL if n_offsets < n_agents + 1 or n_indices < the number of edges
 * (nothing is written then). */
DENER_API dener_status dener_world_neighbours_get(const dener_world* world,
                                              int32_t* offsets, size_t n_offsets,
                                              int32_t* indices, size_t n_indices,
                                              size_t* n_edges);

typedef struct dener_network_stats {
  uint32_t struct_size;   /* set by the caller to sizeof(dener_network_stats) */
  int64_t n_edges;        /* directed edges: sum of |N_i| over all agents */
  double mean_degree;     /* n_edges / n_agents */
  double reach_share;     /* share of pursuers with an evader within `hops` hops */
  double mean_r_np;       /* mean R^NP over pursuers (in the configured semantics) */
} dener_network_stats;

/* Statistics of the network of the current positions into *stats (the caller sets
 * stats->struct_size). Errors: DENER_ERR_STRUCT_SIZE. */
DENER_API dener_status dener_world_network_stats_get(const dener_world* world, dener_network_stats* stats);

/* Pursuit statistics of the current state: what evaluation and training report per step. */
typedef struct dener_step_metrics {
  uint32_t struct_size; /* set by the caller to sizeof(dener_step_metrics) */
  double dist_min;      /* over pursuers, of the distance to the nearest evader, metres */
  double dist_mean;     /* the mean over pursuers of the same distance */
  double dist_max;      /* the largest */
  int64_t captures;     /* pursuer-evader pairs in contact (dist <= r_p + r_e) */
} dener_step_metrics;

/* The pursuit statistics of the current state into *metrics (the caller sets
 * metrics->struct_size). Errors: DENER_ERR_STRUCT_SIZE. */
DENER_API dener_status dener_world_metrics_get(const dener_world* world, dener_step_metrics* metrics);

/* ---------------------------------------------------------------------------------------------
 * Vector environment: B worlds stepped in parallel threads
 * ------------------------------------------------------------------------------------------- */

typedef struct dener_vecenv dener_vecenv;

typedef struct dener_vecenv_config {
  uint32_t struct_size; /* set by dener_vecenv_config_default */
  int32_t n_worlds;     /* B, 1 .. 65536; default 1 */
  int32_t n_threads;    /* worker threads 0 .. 1024, 0 = one per core; default 0. Results do not depend
                         * on it: world b always draws from its own seed stream. */
  int32_t auto_reset;   /* non-zero: a world that reaches episode_length steps is reset inside
                         * step, and its returned observation is the new episode's first.
                         * Default 1. */
} dener_vecenv_config;

/* Fill *cfg with the defaults (1 world, one thread per core, auto-reset), as
 * dener_world_config_default does. Errors: DENER_ERR_STRUCT_SIZE. */
DENER_API dener_status dener_vecenv_config_default(dener_vecenv_config* cfg, size_t struct_size);

/* Make B worlds from one world config (both configs are copied). World b's seed stream is
 * derived from (cfg->seed, b). Errors: those of dener_world_config_validate,
 * DENER_ERR_INVALID_ARGUMENT for n_worlds or n_threads out of range, DENER_ERR_STRUCT_SIZE;
 * on error *out is set to NULL. */
DENER_API dener_status dener_vecenv_create(const dener_world_config* world_cfg,
                                           const dener_vecenv_config* vec_cfg,
                                           dener_vecenv** out);
/* Free a vecenv and its worlds (pointers from dener_vecenv_world_get become invalid). NULL is
 * ignored. */
DENER_API void dener_vecenv_destroy(dener_vecenv* env);

/* The sizes of one world into *info (steps and episode of world 0; the caller sets
 * info->struct_size) and the number of worlds B into *n_worlds. Errors: DENER_ERR_STRUCT_SIZE. */
DENER_API dener_status dener_vecenv_info_get(const dener_vecenv* env, dener_world_info* info,
                                             int32_t* n_worlds);

/* Reset every world; seed stream b restarts from (seed, b). Writes the first observations
 * into obs ([B][n_agents][obs_stride]) unless obs is NULL. Errors: DENER_ERR_BUFFER_TOO_SMALL
 * (nothing is reset then). */
DENER_API dener_status dener_vecenv_reset(dener_vecenv* env, uint64_t seed, double* obs, size_t n_obs);

/* Step every world. actions [B][n_agents][2], each in [-1e6, 1e6]. Outputs (any may be NULL):
 *   obs       [B][n_agents][obs_stride]: observations after the step (after auto-reset: the
 *             new episode's first observation)
 *   rewards   [B][n_agents]
 *   terms     [B][n_agents][DENER_TERM_COUNT]
 *   done      [B]: 1 where the episode reached episode_length at this step, else 0
 *   final_obs [B][n_agents][obs_stride]: the observation at the end of the step, before any
 *             auto-reset (what a replay buffer stores as the next observation)
 * Errors: DENER_ERR_BUFFER_TOO_SMALL for actions or a given output whose count is short,
 * DENER_ERR_INVALID_ARGUMENT for a NaN/Inf action or |u| > 1e6 (the message gives its index and
 * world): every action is checked before any world steps, so no world is stepped then. */
DENER_API dener_status dener_vecenv_step(dener_vecenv* env,
                                         const double* actions, size_t n_actions,
                                         double* obs, size_t n_obs,
                                         double* rewards, size_t n_rewards,
                                         double* terms, size_t n_terms,
                                         uint8_t* done, size_t n_done,
                                         double* final_obs, size_t n_final_obs);

/* Borrow world b (0 <= b < B) to read its state, network or info. The pointer stays valid
 * until the vecenv is destroyed; dener_world_destroy on it does nothing; do not use it while
 * vecenv_step runs. Errors: DENER_ERR_INVALID_ARGUMENT for b out of range (*world is NULL). */
DENER_API dener_status dener_vecenv_world_get(dener_vecenv* env, int32_t b, dener_world** world);

/* ---------------------------------------------------------------------------------------------
 * Learner: MADDPG (centralised critics, decentralised actors) with a learning evader
 * ------------------------------------------------------------------------------------------- */

typedef enum dener_critic_input {
  DENER_CRITIC_STATE = 0, /* the global state: every agent's position and velocity, then the
                           * obstacles' positions (4A + 2M values) */
  DENER_CRITIC_OBS = 1    /* every agent's observation, concatenated (as openai/maddpg) */
} dener_critic_input;

typedef enum dener_algorithm {
  DENER_ALGORITHM_MADDPG = 0, /* MADDPG with the sharing and TD3 options below */
  DENER_ALGORITHM_MAPPO = 1   /* MAPPO (PPO with centralised value networks), the ppo_* fields */
} dener_algorithm;

typedef struct dener_trainer_config {
  uint32_t struct_size; /* set by dener_trainer_config_default */

  /* Networks: `layers` hidden layers of `hidden` ReLU units; actors end in tanh (u in [-1,1]^2),
   * critics in one linear unit. float32. */
  int32_t hidden; /* units per hidden layer, 1 .. 4096; default 64 */
  int32_t layers; /* 1 .. 4; default 2 */

  /* Optimisation (openai/maddpg's defaults). */
  double actor_lr;          /* Adam learning rate of the actors (finite, >= 0); default 1e-2 */
  double critic_lr;         /* of the critics (finite, >= 0); default 1e-2 */
  double gamma;             /* discount in [0, 1]; default 0.95 */
  double tau;               /* Polyak rate of the target networks in (0, 1]; default 0.01 */
  int32_t batch_size;       /* transitions per update, 1 .. 2^20; default 1024 */
  int32_t update_every;     /* one update round per this many env steps (>= 1); default 100 */
  int64_t learning_starts;  /* transitions stored before the first update, 0 .. replay_capacity;
                             * default 25600 */
  int64_t replay_capacity;  /* transitions kept (ring), >= batch_size; default 1000000 */
  double grad_clip;         /* per-tensor gradient-norm clip (finite), <= 0 disables; default 0.5 */
  double actor_reg;         /* weight (>= 0) of mean(pre-tanh^2) in the actor loss; default 1e-3 */

  /* Exploration: Gaussian noise on u (then clipped to [-1,1]) with a standard deviation that
   * decays linearly from noise_start to noise_end over noise_decay_episodes episodes. */
  double noise_start;           /* std at episode 0 (finite, >= 0); default 0.3 */
  double noise_end;             /* std from noise_decay_episodes on (finite, >= 0); default 0.05 */
  int64_t noise_decay_episodes; /* >= 0 (0: noise_end from the start); default 20000 */

  /* Variants. */
  int32_t critic_input;   /* dener_critic_input; default DENER_CRITIC_STATE */
  int32_t share_pursuers; /* non-zero: one actor and one critic for all pursuers (parameter
                           * sharing; the critic also sees the agent's own observation);
                           * default 0 */
  int32_t twin_critics;   /* non-zero: TD3's clipped double-Q; default 0 */
  double target_noise;    /* TD3 target smoothing std (>= 0, 0 = off); default 0 */
  double target_noise_clip; /* the smoothing noise is clipped to +-this (>= 0); default 0.5 */
  int32_t policy_delay;   /* actors and targets update every this many rounds, 1 .. 1000;
                           * default 1 */

  /* Parallel worlds feeding one replay buffer, and the threads stepping them and running the
   * update rounds (the agents' networks are updated in parallel). Results are bit-identical
   * for the same seed and config whatever n_threads is. */
  int32_t n_worlds;  /* 1 .. 65536; default 1 */
  int32_t n_threads; /* 0 .. 1024, 0 = one per core; default 0 */

  uint64_t seed; /* network initialisation, noise and replay sampling; default 0 */

  /* The learning algorithm (dener_algorithm); default DENER_ALGORITHM_MADDPG. Appended in 0.2:
   * a caller compiled against 0.1's dener.h gets the default. */
  int32_t algorithm;

  /* MAPPO (algorithm = DENER_ALGORITHM_MAPPO; MADDPG ignores them). Appended in 0.3 (a caller
   * compiled against 0.2's header passes the smaller struct_size and gets the defaults, which
   * are the MAPPO paper's MPE settings, Yu et al. 2022). Per agent a Gaussian on the pre-tanh
   * action, mean from an actor of `layers` x `hidden` ReLU units, a learned state-independent
   * log-std, u = tanh(z); a value network of the same size on the critic_input (with sharing
   * also the agent's own observation). Rollouts of ppo_rollout_length vector steps of all
   * n_worlds worlds; then GAE and ppo_epochs epochs of ppo_minibatches minibatches each (one
   * update round per epoch) of the clipped surrogate loss minus the entropy bonus (advantages
   * normalised per rollout) and the (clipped) Huber value loss; one Adam step per minibatch
   * and network. The pursuers and the evaders learn at once. The doubles come first, so that
   * no new member lies in the padding after `algorithm` (inside 0.2's struct size). */
  double ppo_actor_lr;        /* Adam learning rate of the actors and log-stds (finite, >= 0);
                               * default 7e-4 (Adam eps 1e-5 for both networks) */
  double ppo_critic_lr;       /* of the value networks (finite, >= 0); default 7e-4 */
  double ppo_gamma;           /* discount in [0, 1]; default 0.99 */
  double ppo_gae_lambda;      /* GAE lambda in [0, 1]; default 0.95 */
  double ppo_clip;            /* clip range of the probability ratio in (0, 1]; default 0.2 */
  double ppo_entropy_coef;    /* weight (>= 0) of the Gaussian's entropy bonus; default 0.01 */
  double ppo_value_coef;      /* weight (>= 0) of the value loss; default 1 */
  double ppo_huber_delta;     /* Huber threshold of the value loss (> 0); default 10 */
  double ppo_max_grad_norm;   /* global gradient-norm clip of each network (finite), <= 0
                               * disables; default 10 */
  double ppo_log_std_init;    /* initial log-std of the pre-tanh Gaussian in [-20, 2]; default 0 */
  int32_t ppo_rollout_length; /* vector steps per rollout, 1 .. 2^20; default 800 (3,200
                               * transitions per agent with 4 worlds, as MAPPO's 128 x 25) */
  int32_t ppo_epochs;         /* epochs per rollout, 1 .. 1000, <= ppo_rollout_length x
                               * n_worlds; default 10 */
  int32_t ppo_minibatches;    /* minibatches per epoch, 1 .. ppo_rollout_length x n_worlds;
                               * default 1 */
  int32_t ppo_clip_value;     /* non-zero: the value change is clipped to +-ppo_clip too
                               * (the larger of the two losses); default 1 */
  int32_t ppo_value_norm;     /* non-zero: value targets normalised by a running mean/std
                               * (MAPPO's ValueNorm); default 1 */
  int32_t ppo_share;          /* non-zero: one actor and value network per team (pursuers,
                               * evaders), whose value network also sees the agent's own
                               * observation; zero: per agent; default 1 */
} dener_trainer_config;

/* Fill *cfg with the defaults (openai/maddpg's, listed at each field), as
 * dener_world_config_default does. Errors: DENER_ERR_STRUCT_SIZE (*cfg is not written). */
DENER_API dener_status dener_trainer_config_default(dener_trainer_config* cfg, size_t struct_size);

/* Check a trainer config without making a trainer; *cfg is not changed. Errors:
 * DENER_ERR_INVALID_ARGUMENT for a value outside its documented range, NaN/Inf or an unknown
 * critic_input (the message names the first offending field), DENER_ERR_STRUCT_SIZE. */
DENER_API dener_status dener_trainer_config_validate(const dener_trainer_config* cfg);

/* Per-episode metrics of one world's finished episode, given to the train callback. */
typedef struct dener_episode_metrics {
  uint32_t struct_size;     /* set by the library to the size it filled: a caller built against
                             * a newer dener.h reads only the fields below it */
  int64_t episode;          /* 0-based count of finished episodes (all worlds) */
  int64_t env_steps;        /* transitions stored so far */
  int64_t update_rounds;    /* update rounds so far */
  double pursuer_reward;    /* the episode's summed reward, averaged over pursuers */
  double evader_reward;     /* summed reward, averaged over evaders */
  double pursuer_terms[DENER_TERM_COUNT]; /* the same, per term (DENER_TERM_* order) */
  double evader_terms[DENER_TERM_COUNT];  /* the evaders' summed reward per term */
  double dist_min;          /* per step min/mean/max over pursuers of the distance to the */
  double dist_mean;         /* nearest evader (metres), averaged over the episode's steps */
  double dist_max;          /* (dener_step_metrics per step) */
  double captures;          /* pursuer-evader contacts summed over the episode */
  double mean_degree;       /* network statistics (dener_network_stats) averaged over the */
  double reach_share;       /* episode's steps */
  double critic_loss;       /* the latest update round's mean critic loss (0 before the first) */
  double actor_loss;        /* and mean actor loss */
  double noise_std;         /* exploration noise used in this episode (MAPPO: the policies'
                             * mean standard deviation of the pre-tanh action) */
  double elapsed_seconds;   /* wall time since this train call began */
} dener_episode_metrics;

/* Called after every finished episode. Return 0 to go on, non-zero to stop. All worlds finish
 * their episodes at the same step, so training stops once every episode of that step has been
 * reported (dener_trainer_train then returns DENER_OK). It runs on the thread that called
 * dener_trainer_train; *metrics is valid during the call only; user is train's `user`. Do not
 * use the trainer being trained from inside the callback (no save or export: it is between
 * worlds there); save after dener_trainer_train returns. It must not unwind (longjmp or a C++
 * exception) through the library: dener.hpp catches and rethrows after the call. */
typedef int32_t (*dener_episode_callback)(const dener_episode_metrics* metrics, void* user);

typedef struct dener_trainer dener_trainer;

/* Make a trainer of trainer_cfg->algorithm for n_worlds worlds of *world_cfg with *trainer_cfg
 * (both copied): for MADDPG an actor and a critic per agent (one pair for all pursuers with
 * share_pursuers), for MAPPO an actor and a value network per team (per agent without
 * ppo_share), randomly initialised from trainer_cfg->seed; nothing is trained yet. Errors: those of
 * dener_world_config_validate and dener_trainer_config_validate (the message names the field);
 * on error *out is set to NULL. */
DENER_API dener_status dener_trainer_create(const dener_world_config* world_cfg,
                                            const dener_trainer_config* trainer_cfg,
                                            dener_trainer** out);

/* Free a trainer (NULL, and the trainer borrowed from a run by dener_run_trainer_get, are ignored).
 * Files it wrote are kept. */
DENER_API void dener_trainer_destroy(dener_trainer* trainer);

/* Train until at least `episodes` (> 0) more episodes have finished, counted over all worlds:
 * episodes finish n_worlds at a time, so the count can overshoot to the next multiple of
 * n_worlds. Blocks until then, or until the callback (may be NULL) asks to stop, or the stop
 * callback (dener_trainer_stop_callback_set) does; user is passed to the episode callback
 * unchanged. Errors: DENER_ERR_INVALID_ARGUMENT for episodes <= 0 (nothing runs),
 * DENER_ERR_STATE for a run's trainer (dener_run_trainer_get: train it with dener_run_train). */
DENER_API dener_status dener_trainer_train(dener_trainer* trainer, int64_t episodes,
                                           dener_episode_callback callback, void* user);

/* Polled while training runs (dener_trainer_train, dener_run_train), to stop it within about a
 * second however long an episode is: return 0 to go on, non-zero to stop. It runs on the
 * training thread, between vector steps and between update rounds, at most every 0.05 s; user
 * is dener_trainer_stop_callback_set's. It must not call the library on this trainer or its run,
 * nor unwind through it. Ctrl-C handling is its use: a signal handler sets a flag, this returns it. */
typedef int32_t (*dener_stop_callback)(void* user);

/* Set (callback not NULL) or clear (NULL) the trainer's stop callback for the training calls to
 * come; also on a run's trainer (dener_run_trainer_get), for dener_run_train. Without a stop
 * request training is unchanged, bit for bit. When the callback asks to stop:
 *  - between two episodes, training stops there, as if the episode callback had asked;
 *  - mid-episode, if the episodes' end is estimated within 0.5 s (from their pace so far) it is
 *    trained to and training stops there (unless it has not come 1 s after the request);
 *  - otherwise training stops at once, between two vector steps or two update rounds (so the
 *    delay is at most about a second plus one update round). The trainer is then paused
 *    mid-episode: a later dener_trainer_train continues the episode exactly where it paused (the
 *    results are those of an uninterrupted call), but dener_trainer_save is DENER_ERR_STATE until
 *    the episode ends, since a checkpoint holds whole episodes (paused mid-episode: env_steps !=
 *    episodes x episode_length in dener_trainer_progress_get); dener_trainer_export_policy
 *    works. dener_run_train writes no checkpoint or policy then.
 * Each training call polls anew (a callback that keeps returning non-zero stops every call at
 * once). dener_run_train does not poll while it writes a checkpoint: a stop asked for then
 * takes effect once the file is complete. Errors: only a NULL trainer. */
DENER_API dener_status dener_trainer_stop_callback_set(dener_trainer* trainer, dener_stop_callback callback,
                                                       void* user);

/* Counters: finished episodes, stored transitions, update rounds (any pointer may be NULL).
 * Only a NULL trainer is an error. */
DENER_API dener_status dener_trainer_progress_get(const dener_trainer* trainer, int64_t* episodes,
                                              int64_t* env_steps, int64_t* update_rounds);

/* Actions of every agent for the observations of one world: obs [n_agents][obs_stride],
 * actions [n_agents][2]. explore = 0: deterministic actors; non-zero: with the current
 * exploration noise (drawn from a stream separate from training's). n_obs >= n_agents *
 * obs_stride, n_actions >= 2 * n_agents; obs must be finite. Errors: DENER_ERR_BUFFER_TOO_SMALL,
 * DENER_ERR_INVALID_ARGUMENT for a NaN/Inf observation, DENER_ERR_STATE if an actor's action is
 * NaN/Inf (its parameters overflowed: training diverged; the message names the agent); actions
 * is not written then. */
DENER_API dener_status dener_trainer_act(dener_trainer* trainer, const double* obs, size_t n_obs,
                                         double* actions, size_t n_actions, int32_t explore);

/* Copies of the configs the trainer runs with (struct_size set by the caller). Either pointer
 * may be NULL, not both. Errors: DENER_ERR_NULL_POINTER if both are NULL,
 * DENER_ERR_STRUCT_SIZE for either (then neither is written). */
DENER_API dener_status dener_trainer_config_get(const dener_trainer* trainer,
                                                dener_world_config* world_cfg,
                                                dener_trainer_config* trainer_cfg);

/* Checkpoint: every network, optimiser state, counter, RNG state and both configs, as a
 * safetensors file. The write is atomic (temp file, fsync, rename): a crash leaves the old
 * file or the new one, never a torn one. The replay buffer is saved too, inside the file,
 * unless include_replay = 0 (then a resumed run refills it and is no longer bit-identical); the
 * file is self-contained (a run's checkpoints, dener_run_train's, keep the buffer in segment
 * files next to theirs instead, so that each writes only what is new). The directory must
 * exist. Errors: DENER_ERR_INVALID_ARGUMENT for an empty path, DENER_ERR_IO
 * when the file cannot be written (the message has the system's reason; an existing file is
 * kept as it was), DENER_ERR_STATE with nothing written when training diverged (a
 * dener_trainer_train stopped on "training diverged", or a parameter is no longer finite: the
 * message names the tensor; the file would not load) or the trainer is paused mid-episode
 * (dener_trainer_stop_callback_set). */
DENER_API dener_status dener_trainer_save(const dener_trainer* trainer, const char* path,
                                          int32_t include_replay);

/* Make a trainer from a checkpoint (dener_trainer_save's, or a run's checkpoint.safetensors,
 * whose replay segments are read from the checkpoint.replay directory beside it; any older
 * version's): training continues exactly where it stopped. Errors: DENER_ERR_INVALID_ARGUMENT
 * for an empty path, DENER_ERR_IO for a missing or unreadable file (or replay segment) or one
 * that is not a regular file, DENER_ERR_FORMAT for a truncated or corrupt file (a segment whose
 * CRC-32 differs), a policy file or another format version (the message says which); on error
 * *out is set to NULL. */
DENER_API dener_status dener_trainer_load(const char* path, dener_trainer** out);

/* Write the actors (and the world config) as a policy file, safetensors, atomically (see
 * dener_policy_load). Errors: as dener_trainer_save, except that a trainer paused mid-episode
 * exports its actors as they are, and a diverged one is refused only if a parameter is no longer
 * finite (the message names the tensor). */
DENER_API dener_status dener_trainer_export_policy(const dener_trainer* trainer, const char* path);

/* ---------------------------------------------------------------------------------------------
 * Policy: exported actors, for evaluation and for embedding in a control loop
 * ------------------------------------------------------------------------------------------- */

typedef struct dener_policy dener_policy;

/* Load a policy file (or the actors of a checkpoint). Truncated, corrupt, wrong-version or
 * wrong-shape files are DENER_ERR_FORMAT with a message saying what is wrong; a missing or
 * unreadable file is DENER_ERR_IO, an empty path DENER_ERR_INVALID_ARGUMENT. On error *out is
 * set to NULL. */
DENER_API dener_status dener_policy_load(const char* path, dener_policy** out);

/* Free a policy (NULL is ignored). Destroy the deployment controllers borrowing it first. */
DENER_API void dener_policy_destroy(dener_policy* policy);

/* The world config the policy was trained in (its observation layout must be reproduced: make
 * the world that feeds dener_policy_act from it). The caller sets cfg->struct_size.
 * Errors: DENER_ERR_STRUCT_SIZE. */
DENER_API dener_status dener_policy_world_config_get(const dener_policy* policy, dener_world_config* cfg);

/* The deterministic action of agent `agent` (0 .. n_agents-1) for its own observation alone:
 * obs has obs_dim(agent) values (n_obs >= that; a whole obs_stride row may be passed), finite;
 * action receives u in [-1, 1]^2 (n_action >= 2). Allocates nothing: safe in a real-time control
 * loop (one handle per thread). Errors: DENER_ERR_INVALID_ARGUMENT for an agent out of range or
 * a NaN/Inf observation, DENER_ERR_BUFFER_TOO_SMALL, DENER_ERR_STATE if the actor's arithmetic
 * overflows into a NaN/Inf action (finite but huge weights; the message names the agent);
 * action is not written then. */
DENER_API dener_status dener_policy_act(dener_policy* policy, int32_t agent, const double* obs,
                                        size_t n_obs, double* action, size_t n_action);

/* ---------------------------------------------------------------------------------------------
 * Evaluation: the paper's Table II measure of a policy
 *
 * Episode k (k = 0 .. episodes-1) starts from dener_world_reset_seeded(seed + k) and runs
 * episode_length steps in which every agent acts with its deterministic actor on its own
 * observation alone (dener_policy_act on its row of dener_world_observe: decentralised
 * execution). After every step (not after the reset) the library takes dener_world_metrics_get and
 * dener_world_network_stats_get; an episode's row averages them over its steps (the contacts are
 * summed). The summary is the mean and the standard deviation over episodes of every column
 * (population form: sqrt(sum (x - mean)^2 / episodes); 0 for a single episode) and the capture
 * rate. The same policy, world config, episodes and seed give bit-identical numbers: this is
 * what `dener eval` and the evaluation at the end of `dener train` print and write to eval.json.
 * ------------------------------------------------------------------------------------------- */

typedef struct dener_eval_config {
  uint32_t struct_size; /* set by dener_eval_config_default */
  int64_t episodes;     /* 1 .. 100000000; default 100 */
  uint64_t seed;        /* episode k starts from seed + k (modulo 2^64); default 12345 */
} dener_eval_config;

/* One evaluation episode: a row of the per-episode output of dener_policy_evaluate. Rows form
 * an array, so this layout is fixed (no struct_size): new columns would come in a new struct. */
typedef struct dener_eval_episode {
  double dist_min;    /* per step: the smallest distance of a pursuer to its nearest evader, */
  double dist_mean;   /* the mean over pursuers of that distance, and the largest (metres, as */
  double dist_max;    /* dener_step_metrics), each averaged over the episode's steps */
  double captures;    /* pursuer-evader contacts summed over the steps (a whole number) */
  double mean_degree; /* dener_network_stats averaged over the steps */
  double reach_share; /* (in [0, 1]) */
} dener_eval_episode;

/* The summary of an evaluation: *_mean and *_std are the mean and standard deviation over
 * episodes of the dener_eval_episode column of the same name. */
typedef struct dener_eval_report {
  uint32_t struct_size;      /* set by the caller to sizeof(dener_eval_report) */
  int64_t episodes;          /* episodes run (cfg->episodes) */
  uint64_t seed;             /* cfg->seed: episode k ran from seed + k */
  int64_t steps_per_episode; /* the world config's episode_length */
  double dist_min_mean, dist_min_std;   /* metres: Table II's "Min" */
  double dist_mean_mean, dist_mean_std; /* "Ave" */
  double dist_max_mean, dist_max_std;   /* "Max" */
  double capture_rate;                  /* share of episodes with at least one contact, [0, 1] */
  double captures_mean, captures_std;   /* contacts per episode */
  double mean_degree_mean, mean_degree_std;
  double reach_share_mean, reach_share_std;
  double seconds; /* wall time of the call (making the world included) */
} dener_eval_report;

/* Polled once per episode, before episode `episode` (0 .. episodes-1) starts, so `episode`
 * episodes have finished. Return 0 to go on, non-zero to stop: dener_policy_evaluate then
 * returns DENER_ERR_STATE and writes no report. It runs on the calling thread; user is
 * dener_policy_evaluate's `user`. Do not use the policy from inside it, and do not unwind
 * (longjmp or a C++ exception) through the library. */
typedef int32_t (*dener_eval_callback)(int64_t episode, int64_t episodes, void* user);

/* Fill *cfg with the defaults (100 episodes from seed 12345), as dener_world_config_default
 * does. Errors: DENER_ERR_STRUCT_SIZE (*cfg is not written). */
DENER_API dener_status dener_eval_config_default(dener_eval_config* cfg, size_t struct_size);

/* Evaluate `policy` for cfg->episodes episodes (see the section's comment) in a world made from
 * *world_cfg, or, when world_cfg is NULL, from the config the policy was trained in
 * (dener_policy_world_config_get). A given world_cfg may change the arena, the physics, the
 * protocol, the sensing range, the episode length or the rewards, but not what the actors read:
 * it must have the policy's n_pursuers, n_evaders and obs_mode, and every agent's observation
 * size must be the policy's.
 *
 * Writes the summary into *report (the caller sets report->struct_size; only that many bytes
 * are written) and, unless `episodes` is NULL, one row per episode into
 * episodes[0 .. cfg->episodes) (n_episodes >= cfg->episodes; row k is the episode from
 * seed + k). `callback` (may be NULL) is polled before every episode. The policy is used
 * throughout: it must not be used elsewhere, nor by a deployment controller, during the call.
 * Allocates one world and its buffers; runs on the calling thread.
 *
 * Errors (all found before any episode runs, except the callback's stop):
 *   DENER_ERR_STRUCT_SIZE for cfg, report or world_cfg;
 *   DENER_ERR_INVALID_ARGUMENT for cfg->episodes out of range, a world_cfg that
 *     dener_world_config_validate rejects, or one whose observation layout differs from the
 *     policy's (the message says what differs);
 *   DENER_ERR_BUFFER_TOO_SMALL if episodes is not NULL and n_episodes < cfg->episodes;
 *   DENER_ERR_STATE if the callback asked to stop (the message says before which episode).
 * On error *report and episodes are not written. */
DENER_API dener_status dener_policy_evaluate(dener_policy* policy, const dener_world_config* world_cfg,
                                             const dener_eval_config* cfg, dener_eval_report* report,
                                             dener_eval_episode* episodes, size_t n_episodes,
                                             dener_eval_callback callback, void* user);

/* The JSON report of an evaluation, in the format of a run's eval.json and of `dener eval`:
 * an indented object with "command", "dener_version", "abi_version", "policy" (policy_name),
 * "episodes", "seed", "steps_per_episode", "seconds", "world" (every field of *world_cfg, the
 * world evaluated in, by name, enums by their names), "distance" ({"min", "ave", "max"}, each
 * {"mean", "std"}), "capture_rate", "captures_per_episode", "mean_degree", "reach_share" (each
 * {"mean", "std"} but capture_rate) and "per_episode" (one array per dener_eval_episode column,
 * episode k at index k), then a newline. report and episodes are what dener_policy_evaluate
 * wrote (episodes holds n_episodes >= report->episodes rows; the first report->episodes are
 * used). The text and its terminating NUL go into text[0 .. capacity); *length (may be NULL)
 * receives the text's length without the NUL. Call with text = NULL and capacity = 0 to learn
 * the length. Errors: DENER_ERR_STRUCT_SIZE for report or world_cfg, DENER_ERR_INVALID_ARGUMENT
 * for report->episodes outside [1, 100000000] or a world_cfg that dener_world_config_validate
 * rejects, DENER_ERR_BUFFER_TOO_SMALL for n_episodes < report->episodes or (text not NULL)
 * capacity < length + 1; text is not written then. */
DENER_API dener_status dener_eval_report_json(const char* policy_name, const dener_world_config* world_cfg,
                                              const dener_eval_report* report, const dener_eval_episode* episodes,
                                              size_t n_episodes, char* text, size_t capacity, size_t* length);

/* ---------------------------------------------------------------------------------------------
 * Runs: a training run in a directory, crash-safe and resumable
 *
 * A run directory holds what a training run leaves behind (the files `dener train` writes):
 *   config.toml              the effective config: [world] (dener_world_config), [train]
 *                            (dener_run_config's episodes and checkpoint_every, then
 *                            dener_trainer_config) and [eval] (dener_run_config's eval_* fields
 *                            without the prefix: eval.episodes, eval.seed). Every key is listed;
 *                            `dener train` and `dener sim` load it.
 *   run.json                 "dener_version", "abi_version", "run_dir", "start_time", the keys of
 *                            dener_run_create's note, "resumes" (one object per dener_run_open
 *                            session that trained: "dener_version", "start_time", "from_episode"
 *                            and the keys of its note), "seed" ({"world", "train", "eval"}),
 *                            "episodes" and "config" (config.toml's tables as JSON objects)
 *   metrics.csv              a header line, then one row per finished episode, in order: the
 *                            fields of dener_episode_metrics from episode to noise_std (the term
 *                            arrays as pursuer_<term> and evader_<term> columns, terms bound,
 *                            collision, capture, distance, network), then elapsed_seconds (the
 *                            run's training time, over all sessions)
 *   checkpoint.safetensors   the trainer's checkpoint (as dener_trainer_load reads), every
 *                            checkpoint_every episodes and at the end of every dener_run_train
 *   checkpoint.replay/       its replay buffer: segment files to which every checkpoint appends
 *                            only the transitions stored since the previous one (a checkpoint of
 *                            a full 1e6-row buffer writes tens of MB, not GBs); the checkpoint
 *                            file names the segments with their lengths and CRC-32s, so a
 *                            checkpoint is complete only with them (copy the two together)
 *   policy.safetensors       dener_trainer_export_policy's file, at the end of dener_run_train
 *   eval.json                dener_run_evaluate's report (dener_eval_report_json's format)
 * Whole files are replaced atomically (temp file, fsync, rename); replay segments are appended
 * to and synced before the checkpoint file that counts them replaces the old one, so a crash at
 * any moment leaves the previous checkpoint or the new one. metrics.csv rows are appended
 * and flushed every few rows and at least once a second, so a crash loses at most a few rows
 * (and may leave a torn last line); every checkpoint is written after the rows it counts.
 * dener_run_open continues from the checkpoint: the run goes on bit for bit as if it had never
 * stopped (the same checkpoint, policy and metrics.csv rows but elapsed_seconds), whatever the
 * size of the replay buffer. A run's handle is used by one thread at a time.
 * ------------------------------------------------------------------------------------------- */

typedef struct dener_run dener_run;

/* How long a run trains, how often it checkpoints and how it is evaluated. A field named
 * eval_<key> is the key <key> of config files' [eval] table; every other field is a [train]
 * key of the same name. */
typedef struct dener_run_config {
  uint32_t struct_size;     /* set by dener_run_config_default */
  int64_t episodes;         /* the run's total episodes over all worlds, 1 .. 2^40; default 60000 */
  int64_t checkpoint_every; /* episodes between checkpoints, 0 .. 2^40 (0: only at the end of
                             * dener_run_train); default 1000 */
  int64_t eval_episodes;    /* episodes of dener_run_evaluate, 0 .. 100000000 (0: none);
                             * default 100 */
  uint64_t eval_seed;       /* evaluation episode k starts from eval_seed + k; default 12345 */
} dener_run_config;

/* The state of a run (dener_run_info_get). */
typedef struct dener_run_info {
  uint32_t struct_size;        /* set by the caller to sizeof(dener_run_info) */
  const char* dir;             /* the directory as given to create/open (owned by the run) */
  int64_t episodes;            /* finished episodes of the run */
  int64_t start_episode;       /* episodes when the handle was made: 0 after dener_run_create,
                                * the checkpoint's after dener_run_open */
  int64_t metrics_rows;        /* rows metrics.csv holds; after dener_run_open the rows of the
                                * checkpoint's episodes it keeps (fewer than start_episode if
                                * the file was short or missing) */
  int64_t checkpoint_episode;  /* episodes of checkpoint.safetensors (-1: none yet) */
  int32_t checkpoint_replay;   /* the newest checkpoint this handle wrote: 1 with the replay
                                * buffer (always, since 0.2; 0.1 left it out above 1 GiB and
                                * said 0); -1 if it wrote none */
  int32_t stopped;             /* 1 if the last dener_run_train ended because its callback asked
                                * to stop, else 0 */
  double elapsed_seconds;      /* the run's training wall time over all sessions */
  double checkpoint_seconds;   /* wall time of writing the newest checkpoint this handle wrote */
  /* Where the training wall time went: seconds over this handle's dener_run_train calls (0
   * after dener_run_create or dener_run_open; runs do not save them). The phases do not overlap,
   * so their sum is at most the part of elapsed_seconds this handle trained; the rest (run.json,
   * policy.safetensors, the stop callback, the loop around the phases) is in none of them.
   * Appended after checkpoint_seconds: a caller whose struct_size ends there (a dener.h without
   * them) is accepted and gets the fields above only. */
  double time_act_seconds;        /* the actors choosing the actions of every world's agents */
  double time_env_seconds;        /* the worlds' steps, the critics' global state before and after
                                   * each, and resetting the worlds whose episodes ended */
  double time_store_seconds;      /* storing the transitions in the replay buffer */
  double time_update_seconds;     /* update rounds (the critics' and actors' training) */
  double time_episode_seconds;    /* episode bookkeeping: each step's metrics summed per world, the
                                   * finished episodes' metrics, and dener_run_train's callback
                                   * (its time is in here) */
  double time_checkpoint_seconds; /* writing every checkpoint (checkpoint_seconds: the newest) */
  double time_logging_seconds;    /* appending metrics.csv's rows and flushing them */
} dener_run_info;

/* Fill *cfg with the defaults (60000 episodes, a checkpoint every 1000, 100 evaluation episodes
 * from seed 12345), as dener_world_config_default does. Errors: DENER_ERR_STRUCT_SIZE. */
DENER_API dener_status dener_run_config_default(dener_run_config* cfg, size_t struct_size);

/* Check a run config; *cfg is not changed. Errors: DENER_ERR_INVALID_ARGUMENT naming the first
 * field outside its range, DENER_ERR_STRUCT_SIZE. */
DENER_API dener_status dener_run_config_validate(const dener_run_config* cfg);

/* Start a new run in directory `dir` (made, with its parents, if it does not exist): a trainer
 * made as dener_trainer_create makes it, config.toml, run.json and metrics.csv's header.
 * note_json (may be NULL) is a JSON object whose keys are added to run.json's top level (a
 * front end's command line and machine, say); it may not use the keys the library writes.
 * Nothing is trained yet. A directory with run files but no checkpoint (a run interrupted
 * before its first checkpoint: killed, a full disk, or stopped mid-episode) is started over:
 * config.toml, metrics.csv and run.json are replaced (run.json keeps the old one's record under
 * "restarted_from"), stale temporary files removed. Errors (found before anything is made or
 * written):
 *   those of dener_world_config_validate, dener_trainer_config_validate and
 *   dener_run_config_validate (the message names the config and the field);
 *   DENER_ERR_INVALID_ARGUMENT for an empty dir, or a note_json that is not a JSON object or
 *     uses a key of the library's;
 *   DENER_ERR_STATE if dir already holds a run (a checkpoint.safetensors): continue it with
 *     dener_run_open;
 *   DENER_ERR_IO if dir is a file, or the directory or a file cannot be made.
 * On error *out is set to NULL. */
DENER_API dener_status dener_run_create(const char* dir, const dener_world_config* world_cfg,
                                        const dener_trainer_config* trainer_cfg, const dener_run_config* cfg,
                                        const char* note_json, dener_run** out);

/* Open the run in `dir` to continue it: its trainer is loaded from checkpoint.safetensors (the
 * world and trainer configs are the checkpoint's); cfg gives the run config (episodes may grow,
 * checkpoint_every and the evaluation may change), or, when NULL, the one run.json records.
 * Opening only reads: the caller may look at the run (dener_run_info_get, dener_run_trainer_get)
 * and destroy it, leaving no trace. The first dener_run_train then cuts metrics.csv to the rows
 * of the checkpoint's episodes 0, 1, ... (up to the first torn, malformed or out-of-order row),
 * rewrites config.toml, and adds a resume entry (with note_json's keys, may be NULL) to
 * run.json (a missing run.json is started anew). A directory without a checkpoint
 * but with a run.json (a run interrupted before its first checkpoint) starts over from episode 0
 * with the world and trainer configs run.json records: it trains as a new run of that seed
 * would (its first dener_run_train restarts metrics.csv and adds a resume entry with
 * from_episode 0). Loading a checkpoint reads the whole file and cannot be interrupted (it takes
 * time in proportion to the file's size). Errors:
 *   DENER_ERR_STRUCT_SIZE / DENER_ERR_INVALID_ARGUMENT for cfg (as dener_run_config_validate);
 *   DENER_ERR_INVALID_ARGUMENT for an empty dir or a bad note_json (as dener_run_create);
 *   DENER_ERR_IO if dir has neither checkpoint.safetensors nor a readable run.json, or cfg is
 *     NULL and dir has no readable run.json, or a file cannot be read, or one of its files is
 *     not a regular file (a FIFO, a directory: refused before it is opened, never waited on);
 *   DENER_ERR_FORMAT for a checkpoint dener_trainer_load refuses, a metrics.csv that does not
 *     start with the header this library writes, a run.json that is not a JSON object, or one
 *     without a valid run config (cfg NULL) or, without a checkpoint, without valid world and
 *     trainer configs (the message names the file).
 * On error *out is set to NULL. */
DENER_API dener_status dener_run_open(const char* dir, const dener_run_config* cfg, const char* note_json,
                                      dener_run** out);

/* Free a run (NULL is ignored): its files stay, the trainer borrowed from it becomes invalid.
 * A run that was not trained to its end continues with dener_run_open. */
DENER_API void dener_run_destroy(dener_run* run);

/* Train until `until` episodes of the run have finished (the run config's episodes when
 * until <= 0), one checkpoint interval at a time: a checkpoint whenever the count reaches a
 * multiple of checkpoint_every, then, at the end, the final checkpoint (unless the newest is
 * already at this count) and policy.safetensors. Every finished episode is appended to
 * metrics.csv, then passed to `callback` (may be NULL) with elapsed_seconds set to the run's
 * (metrics.csv's) value; returning non-zero stops training after that step's episodes (all
 * worlds finish theirs together; each is written and reported), and the final checkpoint and
 * policy are written all the same: the call returns DENER_OK and dener_run_info_get reports
 * stopped = 1. Inside the callback only dener_run_info_get may be called on this run (to see a
 * new checkpoint, say); it runs on the calling thread and must not unwind through the library.
 * A run already at `until` trains nothing and writes the policy. The trainer's stop callback
 * (dener_trainer_stop_callback_set on dener_run_trainer_get's trainer) stops it within about a
 * second: at an episode boundary it ends as the callback's stop does (final checkpoint, policy,
 * stopped = 1); mid-episode the partial episode is not saved: no checkpoint or policy is
 * written, so the files stay those of the newest checkpoint (the last consistent state) and
 * stopped = 1 (the trainer's env_steps != episodes x episode_length tells). dener_run_open then
 * continues from that checkpoint (without one, from episode 0) and trains the episodes after it
 * again, to the same results. Errors:
 *   DENER_ERR_INVALID_ARGUMENT for until > the run config's episodes (nothing runs);
 *   DENER_ERR_IO when a file cannot be written (training stops at the end of the step; the rows
 *     and the checkpoint already written stay valid: dener_run_open continues from them). */
DENER_API dener_status dener_run_train(dener_run* run, int64_t until, dener_episode_callback callback,
                                       void* user);

/* Evaluate the run's policy.safetensors (dener_policy_evaluate in the world it was trained in)
 * and write eval.json (dener_eval_report_json's text, policy = DIR/policy.safetensors, seconds =
 * loading the policy and evaluating it). cfg (may be NULL) gives the episodes and the seed;
 * NULL: the run config's eval_episodes and eval_seed. The summary goes into *report unless it is
 * NULL (the caller sets report->struct_size; seconds as in eval.json). callback and user as in
 * dener_policy_evaluate. Errors:
 *   DENER_ERR_STRUCT_SIZE for cfg or report; DENER_ERR_INVALID_ARGUMENT for cfg->episodes out of
 *     range;
 *   DENER_ERR_STATE if the run has no policy.safetensors yet (train it first), if cfg is NULL
 *     and the run config's eval_episodes is 0, or if the callback asked to stop (eval.json and
 *     *report are then not written);
 *   DENER_ERR_FORMAT / DENER_ERR_IO for a policy file that cannot be loaded or an eval.json that
 *     cannot be written. */
DENER_API dener_status dener_run_evaluate(dener_run* run, const dener_eval_config* cfg, dener_eval_report* report,
                                          dener_eval_callback callback, void* user);

/* The run's state into *info; the caller sets info->struct_size. Errors: DENER_ERR_STRUCT_SIZE. */
DENER_API dener_status dener_run_info_get(const dener_run* run, dener_run_info* info);

/* Copy the run config into *cfg (the caller sets cfg->struct_size; only that many bytes are
 * written). Errors: DENER_ERR_STRUCT_SIZE. */
DENER_API dener_status dener_run_config_get(const dener_run* run, dener_run_config* cfg);

/* Borrow the run's trainer, to read its configs and progress, act, save or export: *trainer
 * stays valid until the run is destroyed; dener_trainer_destroy on it does nothing, and
 * dener_trainer_train on it is DENER_ERR_STATE (a run trains with dener_run_train, which keeps
 * metrics.csv and the checkpoints in step). */
DENER_API dener_status dener_run_trainer_get(dener_run* run, dener_trainer** trainer);

/* ---------------------------------------------------------------------------------------------
 * Deployment controller: exported pursuers flying real drones, without DDS
 *
 * For any control stack: feed the latest pose of every drone (pursuers, then evaders) and the
 * obstacles, call dener_deploy_tick at a fixed rate, and send each pursuer's setpoint to it.
 * Each setpoint comes from that pursuer's own observation, built from the poses exactly as the
 * policy's world builds it (velocities are finite differences of a drone's two latest poses,
 * unfiltered), and its own actor. With DENER_OBS_LOCAL a pursuer sees only what lies within its
 * sensing range (decentralised); a DENER_OBS_MPE policy is accepted, but its observation holds
 * every drone, so it is not decentralised.
 *
 * Action to setpoint: the actor's u in [-1, 1]^2 is the MPE force command; the setpoint is where
 * the policy's world would put the pursuer after horizon_steps world steps of u from its
 * measured position and velocity (its damping, accel, mass, max_speed and dt; contact forces
 * left out), in metres via world_scale, at z = altitude, then clamped to the geofence and to
 * max_step from the previous setpoint.
 *
 * Safety, per pursuer (dener_deploy_mode):
 *  - every setpoint lies inside [fence_min, fence_max] and moves at most max_step (3-D) from
 *    the previous one; the first is the drone's pose (clamped to the fence);
 *  - a pose older than stale_hold_s: HOLD (the last commanded position); older than
 *    stale_land_s: LAND. A drone that landed this way does not take off again by itself when its
 *    poses return: only a dener_deploy_takeoff call made while its pose is fresh re-arms it;
 *  - NaN/Inf poses, poses more than pose_margin outside the fence, time stamps older than the
 *    drone's previous pose or far in the future (later than the latest tick's now +
 *    stale_hold_s + max_pose_lead_s), and poses farther from the drone's previous accepted pose
 *    than max_pose_speed times the time between their stamps (whatever the gap: after a long
 *    one the drone may have flown farther, never faster; so a spoofed pose cannot teleport a
 *    drone, and a true source rejected for a while is accepted again once the gap covers the
 *    distance) are rejected with a message and counted; nothing else changes;
 *  - the controller's clock is the ticks' now, and a caller sets the poses before the tick
 *    whose now it has read, perhaps after its loop stalled: so each tick drops a pose stamped
 *    later than its own now + max_pose_lead_s (the drone keeps the pose the previous tick used,
 *    or none before the first tick, when pose_set has no clock to compare with), counted in
 *    poses_rejected; such a pose never counts as fresh;
 *  - tracking: the poses say what the drones do, the setpoints only what they were told. A
 *    CHASE pursuer whose fresh pose stays farther than max_tracking_error from its last setpoint
 *    for longer than tracking_timeout_s, or a TAKEOFF/CHASE pursuer whose fresh pose is still on
 *    the ground (z <= fence_min[2] + landed_z) once the takeoff ramp's time plus
 *    tracking_timeout_s has passed since its takeoff began, fails: HOLD on that tick, LAND from
 *    the next, counted in tracking_failures;
 *  - LAND becomes LANDED only when the ramp has reached the ground AND a fresh pose says the
 *    drone is on it; with stale poses it stays LAND (setpoint on the ground) however long;
 *  - a setpoint is never NaN/Inf: a non-finite CHASE target (the policy's action NaN/Inf) is
 *    HOLD at the last setpoint for that tick, counted in setpoints_rejected;
 *  - dener_deploy_estop(d, 1): every pursuer is ESTOP at once, no chase setpoint until the
 *    stop is released and dener_deploy_takeoff is called again. The release makes a pursuer
 *    whose fresh pose is on the ground LANDED; one whose pose is airborne or stale LAND (see
 *    dener_deploy_estop) until a fresh pose says it is down;
 *  - takeoff and landing stream setpoints: z ramps at takeoff_speed / land_speed (x, y held)
 *    between the ground (fence_min[2]) and altitude. Crazyswarm2's takeoff/land are ROS
 *    services, so a setpoint stream is how the controller does both (`dener deploy
 *    --use-services` calls those services instead and does not send these setpoints).
 *
 * Units: metres, seconds, radians. Frames: the policy's world is 2-D with arena [-L, L]^2 in
 * world units; world_scale metres per world unit maps it to the flight area. One thread at a
 * time per handle; dener_deploy_tick allocates nothing.
 * ------------------------------------------------------------------------------------------- */

typedef enum dener_deploy_mode {
  DENER_DEPLOY_WAITING = 0, /* no valid pose yet for this drone: no setpoint should be sent   */
  DENER_DEPLOY_TAKEOFF = 1, /* ramping z up to the altitude at takeoff_speed, x/y held         */
  DENER_DEPLOY_CHASE = 2,   /* the policy's setpoint (clamped)                                 */
  DENER_DEPLOY_HOLD = 3,    /* pose stale (> stale_hold_s), or the tick of a tracking failure
                             * (LAND next): hold the last commanded position                   */
  DENER_DEPLOY_LAND = 4,    /* pose stale (> stale_land_s), land requested, a tracking failure
                             * or an e-stop release while airborne: ramp z down, then stay on
                             * the ground until a fresh pose says the drone is down            */
  DENER_DEPLOY_LANDED = 5,  /* on the ground by its pose (or has a pose but was never flown):
                             * send nothing more, or a stop setpoint                           */
  DENER_DEPLOY_ESTOP = 6    /* emergency stop engaged: no chase setpoint ever; caller sends stop */
} dener_deploy_mode;

#define DENER_DEPLOY_MODE_COUNT 7

typedef struct dener_deploy_config {
  uint32_t struct_size; /* set by dener_deploy_config_default (or by the caller for
                         * dener_policy_deploy_config_get) */
  double rate_hz;       /* tick rate (0, 1000]; ramps advance speed / rate_hz per tick, and vx/vy
                         * use it. Default 20 (stream at >= 10 Hz: the Crazyflie's commander
                         * watchdog levels out after 500 ms) */
  double altitude;      /* flight z in metres, above fence_min[2] and <= fence_max[2]; default 0.5 */
  double world_scale;   /* metres per world unit (> 0); default 1. The default fence uses 1:
                         * set the fence again after changing it */
  double fence_min[3];  /* geofence box in metres; default (-L, -L, 0) with L = 1, or the
                         * policy's arena half size (dener_policy_deploy_config_get).
                         * fence_min[2] is the ground that LAND ramps down to */
  double fence_max[3];  /* default (L, L, 1.5); each > the matching fence_min */
  double max_step;      /* largest change of a setpoint per tick (3-D), metres (> 0); default 0.1 */
  double stale_hold_s;  /* pose older than this (> 0) -> HOLD; default 0.3 */
  double stale_land_s;  /* pose older than this (>= stale_hold_s) -> LAND; default 1.5 */
  double takeoff_speed; /* m/s of the z ramp up (> 0); default 0.3 */
  double land_speed;    /* m/s of the z ramp down (> 0); default 0.3 */
  double pose_margin;   /* poses farther than this outside the fence are rejected (>= 0); default 1.0 */
  int32_t horizon_steps; /* world steps of the prediction, 1 .. 1000; default 1 */
  /* Appended in 0.3: a caller compiled against 0.2's header passes the smaller struct_size and
   * these keep their defaults. */
  double max_pose_lead_s;    /* a tick drops a pose stamped later than its now + this (>= 0,
                              * seconds); dener_deploy_pose_set refuses one later than the latest
                              * tick's now + stale_hold_s + this; default 0.05 */
  double max_pose_speed;     /* a pose farther (3-D) from the drone's previous accepted pose than
                              * this * (the time between their stamps) is rejected (> 0, m/s);
                              * default 5 (a Crazyflie flies at most ~3 m/s) */
  double max_tracking_error; /* a CHASE pursuer whose pose stays farther (3-D) than this from its
                              * setpoint for longer than tracking_timeout_s fails (> 0, metres);
                              * default 0.3 */
  double tracking_timeout_s; /* that time; also the slack after the takeoff ramp's time by which
                              * a pursuer's pose must have left the ground (> 0, s); default 1 */
  double landed_z;           /* a pose at most this above fence_min[2] is on the ground (> 0,
                              * fence_min[2] + landed_z < altitude, metres); default 0.1 */
} dener_deploy_config;

typedef struct dener_deploy_pose {
  double t;      /* the pose's time stamp in seconds (any monotonic clock, the same as tick's now) */
  double x, y, z; /* metres */
  double yaw;    /* radians */
} dener_deploy_pose;

typedef struct dener_deploy_setpoint {
  int32_t drone; /* the pursuer's index, 0 .. n_pursuers-1 */
  int32_t mode;  /* dener_deploy_mode: send (x, y, z) for TAKEOFF, CHASE, HOLD and LAND only */
  double x, y, z; /* metres, inside the geofence: the last commanded position (for WAITING and
                  * LANDED before any flight: the pose clamped to the fence, or zeros) */
  double yaw;    /* radians: always 0 (the caller may set its own) */
  double vx, vy; /* the velocity the setpoint stream implies, (this - previous) * rate_hz, m/s,
                  * for full-state setpoints; 0 when the setpoint did not move */
} dener_deploy_setpoint;

typedef struct dener_deploy_status {
  uint32_t struct_size;   /* set by the caller to sizeof(dener_deploy_status) */
  int64_t ticks;          /* successful dener_deploy_tick calls so far */
  int64_t poses_accepted; /* dener_deploy_pose_set calls that succeeded */
  int64_t poses_rejected; /* bad drone index, NaN/Inf, out of range, time going backwards or
                           * into the future, a move faster than max_pose_speed */
  int32_t estop;          /* non-zero while engaged */
  int32_t n_mode[DENER_DEPLOY_MODE_COUNT]; /* pursuers in each dener_deploy_mode now (after
                                            * the last tick, takeoff, land or estop call) */
  /* Appended in 0.2 (a caller compiled against 0.1's header passes the smaller struct_size and
   * does not get it). */
  int64_t setpoints_rejected; /* CHASE setpoints that were not finite (a policy whose action is
                               * NaN/Inf): that tick the pursuer reports HOLD at its last
                               * finite setpoint instead; one per pursuer and tick */
  /* Appended in 0.3 (a caller compiled against 0.2's header passes the smaller struct_size and
   * does not get it). */
  int64_t tracking_failures; /* pursuers that did not follow their setpoints (see Tracking
                              * above): each went HOLD, then LAND; one per failure */
} dener_deploy_status;

typedef struct dener_deploy dener_deploy;

/* Fill *cfg with the defaults (struct_size as the caller compiled it), the fence for an arena
 * half size L = 1. For a policy's arena: dener_policy_deploy_config_get. */
DENER_API dener_status dener_deploy_config_default(dener_deploy_config* cfg, size_t struct_size);

/* The defaults of dener_deploy_config_default with the fence of the policy's world: (-L, -L, 0)
 * .. (L, L, 1.5) with L its arena_half_size. The caller sets cfg->struct_size (only that many
 * bytes are written). Errors: DENER_ERR_NULL_POINTER for policy or cfg, DENER_ERR_STRUCT_SIZE;
 * on error *cfg is unchanged. */
DENER_API dener_status dener_policy_deploy_config_get(const dener_policy* policy, dener_deploy_config* cfg);

/* Make a controller for `policy`, which it borrows: the policy must outlive the controller and
 * must not be used elsewhere while the controller ticks. All pursuers start WAITING. Invalid
 * configs are DENER_ERR_INVALID_ARGUMENT naming the field; on error *out is NULL. */
DENER_API dener_status dener_deploy_create(dener_policy* policy, const dener_deploy_config* cfg,
                                           dener_deploy** out);
/* Free a controller (NULL is ignored); the policy it borrows is not freed. */
DENER_API void dener_deploy_destroy(dener_deploy* deploy);

/* Number of drones the controller expects (n_pursuers + n_evaders, from the policy's world)
 * and of obstacles. Each output pointer may be NULL. */
DENER_API dener_status dener_deploy_counts_get(const dener_deploy* deploy, int32_t* n_pursuers,
                                           int32_t* n_evaders, int32_t* n_obstacles);

/* The latest pose of drone `drone` (0 .. n_pursuers + n_evaders - 1). A bad index, NaN/Inf,
 * a position more than pose_margin outside the fence, a time stamp older than the drone's
 * previous pose or later than the latest tick's now + stale_hold_s + max_pose_lead_s (and the
 * next tick drops one later than its now + max_pose_lead_s, see above), or a move
 * from the previous accepted pose faster than max_pose_speed (distance > max_pose_speed * the
 * time between the stamps, so an equal stamp must repeat the position) ->
 * DENER_ERR_INVALID_ARGUMENT with a message, counted in poses_rejected, nothing else changed.
 * An equal time stamp replaces the pose and keeps the velocity; after a gap longer than
 * stale_hold_s the velocity restarts at 0. */
DENER_API dener_status dener_deploy_pose_set(dener_deploy* deploy, int32_t drone,
                                             const dener_deploy_pose* pose);

/* Obstacle positions (x, y in metres, finite), n = 2 * n_obstacles values. Until the first
 * call the obstacles are invisible to the pursuers. */
DENER_API dener_status dener_deploy_obstacles_set(dener_deploy* deploy, const double* xy, size_t n);

/* Start flying: every WAITING pursuer, and every LANDED one whose pose is fresh (at most
 * stale_hold_s old at the latest tick's now), takes off on the first tick at which its pose is
 * fresh (TAKEOFF from its pose, then CHASE at altitude). A LANDED pursuer whose pose is stale is
 * not armed (call again once its pose is back: nothing takes off by itself when a lost pose
 * source returns). Pursuers already in the air or landing are not affected. DENER_ERR_STATE
 * while the emergency stop is engaged. */
DENER_API dener_status dener_deploy_takeoff(dener_deploy* deploy);

/* Land all: TAKEOFF/CHASE/HOLD pursuers -> LAND -> LANDED; pending takeoffs are cancelled. */
DENER_API dener_status dener_deploy_land(dener_deploy* deploy);

/* Engage (non-zero) or release (0) the emergency stop. Engaging makes every pursuer ESTOP at
 * once. Releasing makes each pursuer LANDED if its pose is fresh (at the latest tick's now) and
 * on the ground (z <= fence_min[2] + landed_z), WAITING without a pose, and otherwise LAND, never
 * LANDED on the setpoints' word: a fresh airborne pose ramps down from where the drone is, a
 * stale one gets its setpoint on the ground at its last x, y (a frozen source over a drone that
 * is down must not lift it); LAND ends in LANDED once a fresh pose says it is down.
 * dener_deploy_takeoff is needed to fly again. */
DENER_API dener_status dener_deploy_estop(dener_deploy* deploy, int32_t engaged);

/* One control tick at time `now` (finite, the poses' clock, not earlier than the previous
 * tick's): fills setpoints[0 .. n_pursuers) (n_setpoints >= n_pursuers), each computed only from
 * that pursuer's own observation and its own actor, then clamped (geofence, max_step). On
 * error nothing changes. Allocates nothing. */
DENER_API dener_status dener_deploy_tick(dener_deploy* deploy, double now,
                                         dener_deploy_setpoint* setpoints, size_t n_setpoints);

/* The controller's counters and the pursuers' modes into *status; status->struct_size must be
 * set by the caller. Errors: DENER_ERR_STRUCT_SIZE. */
DENER_API dener_status dener_deploy_status_get(const dener_deploy* deploy, dener_deploy_status* status);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* DENER_DENER_H */
