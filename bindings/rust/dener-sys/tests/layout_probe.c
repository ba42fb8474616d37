/*
 * layout_probe.c - what the C compiler makes of dener.h and render.h, for tests/layout.rs.
 *
 * Prints one line per struct ("struct NAME SIZE ALIGN"), per field ("field STRUCT.FIELD OFFSET
 * SIZE") and per integer constant ("const NAME VALUE"). layout.rs compares every line with the
 * Rust mirrors in dener-sys and checks, by reading the headers, that no struct field or constant
 * is missing here. Plain C99; it only includes the headers and links nothing.
 */
#include <stddef.h>
#include <stdio.h>

#include "dener/dener.h"
#include "dener/render.h"

/* C99 has no _Alignof: the offset of a T after a lone char is T's alignment. */
#define ALIGNOF(T) offsetof(struct { char c; T t; }, t)
#define STRUCT(T) printf("struct %s %zu %zu\n", #T, sizeof(T), ALIGNOF(T))
#define FIELD(T, f) printf("field %s.%s %zu %zu\n", #T, #f, offsetof(T, f), sizeof(((T*)0)->f))
#define CONST(c) printf("const %s %ld\n", #c, (long)(c))

int main(void) {
  /* The config structs (world, vecenv, trainer, deploy, run) are not printed: layout.rs checks them
   * against the library's reflection, which convert.cpp ties to dener.h at compile time. */
  STRUCT(dener_config_field_info);
  FIELD(dener_config_field_info, struct_size);
  FIELD(dener_config_field_info, name);
  FIELD(dener_config_field_info, doc);
  FIELD(dener_config_field_info, value_type);
  FIELD(dener_config_field_info, count);
  FIELD(dener_config_field_info, offset);
  FIELD(dener_config_field_info, size);
  FIELD(dener_config_field_info, range);
  FIELD(dener_config_field_info, min);
  FIELD(dener_config_field_info, max);
  FIELD(dener_config_field_info, default_value);
  FIELD(dener_config_field_info, n_names);
  FIELD(dener_config_field_info, names);

  STRUCT(dener_world_info);
  FIELD(dener_world_info, struct_size);
  FIELD(dener_world_info, n_agents);
  FIELD(dener_world_info, n_pursuers);
  FIELD(dener_world_info, n_evaders);
  FIELD(dener_world_info, n_obstacles);
  FIELD(dener_world_info, action_dim);
  FIELD(dener_world_info, obs_stride);
  FIELD(dener_world_info, obs_dim_pursuer);
  FIELD(dener_world_info, obs_dim_evader);
  FIELD(dener_world_info, n_reward_terms);
  FIELD(dener_world_info, episode_length);
  FIELD(dener_world_info, steps);
  FIELD(dener_world_info, episode);
  FIELD(dener_world_info, rng_state);

  STRUCT(dener_network_stats);
  FIELD(dener_network_stats, struct_size);
  FIELD(dener_network_stats, n_edges);
  FIELD(dener_network_stats, mean_degree);
  FIELD(dener_network_stats, reach_share);
  FIELD(dener_network_stats, mean_r_np);

  STRUCT(dener_step_metrics);
  FIELD(dener_step_metrics, struct_size);
  FIELD(dener_step_metrics, dist_min);
  FIELD(dener_step_metrics, dist_mean);
  FIELD(dener_step_metrics, dist_max);
  FIELD(dener_step_metrics, captures);

  STRUCT(dener_episode_metrics);
  FIELD(dener_episode_metrics, struct_size);
  FIELD(dener_episode_metrics, episode);
  FIELD(dener_episode_metrics, env_steps);
  FIELD(dener_episode_metrics, update_rounds);
  FIELD(dener_episode_metrics, pursuer_reward);
  FIELD(dener_episode_metrics, evader_reward);
  FIELD(dener_episode_metrics, pursuer_terms);
  FIELD(dener_episode_metrics, evader_terms);
  FIELD(dener_episode_metrics, dist_min);
  FIELD(dener_episode_metrics, dist_mean);
  FIELD(dener_episode_metrics, dist_max);
  FIELD(dener_episode_metrics, captures);
  FIELD(dener_episode_metrics, mean_degree);
  FIELD(dener_episode_metrics, reach_share);
  FIELD(dener_episode_metrics, critic_loss);
  FIELD(dener_episode_metrics, actor_loss);
  FIELD(dener_episode_metrics, noise_std);
  FIELD(dener_episode_metrics, elapsed_seconds);

  STRUCT(dener_eval_config);
  FIELD(dener_eval_config, struct_size);
  FIELD(dener_eval_config, episodes);
  FIELD(dener_eval_config, seed);

  STRUCT(dener_eval_episode);
  FIELD(dener_eval_episode, dist_min);
  FIELD(dener_eval_episode, dist_mean);
  FIELD(dener_eval_episode, dist_max);
  FIELD(dener_eval_episode, captures);
  FIELD(dener_eval_episode, mean_degree);
  FIELD(dener_eval_episode, reach_share);

  STRUCT(dener_eval_report);
  FIELD(dener_eval_report, struct_size);
  FIELD(dener_eval_report, episodes);
  FIELD(dener_eval_report, seed);
  FIELD(dener_eval_report, steps_per_episode);
  FIELD(dener_eval_report, dist_min_mean);
  FIELD(dener_eval_report, dist_min_std);
  FIELD(dener_eval_report, dist_mean_mean);
  FIELD(dener_eval_report, dist_mean_std);
  FIELD(dener_eval_report, dist_max_mean);
  FIELD(dener_eval_report, dist_max_std);
  FIELD(dener_eval_report, capture_rate);
  FIELD(dener_eval_report, captures_mean);
  FIELD(dener_eval_report, captures_std);
  FIELD(dener_eval_report, mean_degree_mean);
  FIELD(dener_eval_report, mean_degree_std);
  FIELD(dener_eval_report, reach_share_mean);
  FIELD(dener_eval_report, reach_share_std);
  FIELD(dener_eval_report, seconds);

  STRUCT(dener_deploy_pose);
  FIELD(dener_deploy_pose, t);
  FIELD(dener_deploy_pose, x);
  FIELD(dener_deploy_pose, y);
  FIELD(dener_deploy_pose, z);
  FIELD(dener_deploy_pose, yaw);

  STRUCT(dener_deploy_setpoint);
  FIELD(dener_deploy_setpoint, drone);
  FIELD(dener_deploy_setpoint, mode);
  FIELD(dener_deploy_setpoint, x);
  FIELD(dener_deploy_setpoint, y);
  FIELD(dener_deploy_setpoint, z);
  FIELD(dener_deploy_setpoint, yaw);
  FIELD(dener_deploy_setpoint, vx);
  FIELD(dener_deploy_setpoint, vy);

  STRUCT(dener_deploy_status);
  FIELD(dener_deploy_status, struct_size);
  FIELD(dener_deploy_status, ticks);
  FIELD(dener_deploy_status, poses_accepted);
  FIELD(dener_deploy_status, poses_rejected);
  FIELD(dener_deploy_status, estop);
  FIELD(dener_deploy_status, n_mode);
  FIELD(dener_deploy_status, setpoints_rejected);
  FIELD(dener_deploy_status, tracking_failures);

  STRUCT(dener_run_info);
  FIELD(dener_run_info, struct_size);
  FIELD(dener_run_info, dir);
  FIELD(dener_run_info, episodes);
  FIELD(dener_run_info, start_episode);
  FIELD(dener_run_info, metrics_rows);
  FIELD(dener_run_info, checkpoint_episode);
  FIELD(dener_run_info, checkpoint_replay);
  FIELD(dener_run_info, stopped);
  FIELD(dener_run_info, elapsed_seconds);
  FIELD(dener_run_info, checkpoint_seconds);
  FIELD(dener_run_info, time_act_seconds);
  FIELD(dener_run_info, time_env_seconds);
  FIELD(dener_run_info, time_store_seconds);
  FIELD(dener_run_info, time_update_seconds);
  FIELD(dener_run_info, time_episode_seconds);
  FIELD(dener_run_info, time_checkpoint_seconds);
  FIELD(dener_run_info, time_logging_seconds);

  STRUCT(dener_render_options);
  FIELD(dener_render_options, struct_size);
  FIELD(dener_render_options, width);
  FIELD(dener_render_options, height);
  FIELD(dener_render_options, margin);
  FIELD(dener_render_options, view_half_size);
  FIELD(dener_render_options, view_center);
  FIELD(dener_render_options, show_edges);
  FIELD(dener_render_options, show_cr_circles);
  FIELD(dener_render_options, show_scale_bar);
  FIELD(dener_render_options, show_legend);
  FIELD(dener_render_options, show_arena);
  FIELD(dener_render_options, show_time);
  FIELD(dener_render_options, highlight_evader);
  FIELD(dener_render_options, line_thickness);
  FIELD(dener_render_options, font_scale);
  FIELD(dener_render_options, title);
  FIELD(dener_render_options, pursuer_rgb);
  FIELD(dener_render_options, evader_rgb);
  FIELD(dener_render_options, obstacle_rgb);
  FIELD(dener_render_options, edge_rgb);
  FIELD(dener_render_options, background_rgb);
  FIELD(dener_render_options, text_rgb);

  STRUCT(dener_render_layout);
  FIELD(dener_render_layout, struct_size);
  FIELD(dener_render_layout, width);
  FIELD(dener_render_layout, height);
  FIELD(dener_render_layout, view_half_size);
  FIELD(dener_render_layout, pixels_per_metre);
  FIELD(dener_render_layout, center_col);
  FIELD(dener_render_layout, center_row);
  FIELD(dener_render_layout, scale_bar_metres);
  FIELD(dener_render_layout, scale_bar_pixels);
  FIELD(dener_render_layout, scale_bar_col);
  FIELD(dener_render_layout, scale_bar_row);

  CONST(DENER_VERSION_MAJOR);
  CONST(DENER_VERSION_MINOR);
  CONST(DENER_VERSION_PATCH);
  CONST(DENER_ABI_VERSION);
  CONST(DENER_OK);
  CONST(DENER_ERR_INVALID_ARGUMENT);
  CONST(DENER_ERR_NULL_POINTER);
  CONST(DENER_ERR_BUFFER_TOO_SMALL);
  CONST(DENER_ERR_STRUCT_SIZE);
  CONST(DENER_ERR_OUT_OF_MEMORY);
  CONST(DENER_ERR_IO);
  CONST(DENER_ERR_FORMAT);
  CONST(DENER_ERR_STATE);
  CONST(DENER_ERR_INTERNAL);
  CONST(DENER_OBS_MPE);
  CONST(DENER_OBS_LOCAL);
  CONST(DENER_REWARD_MPE);
  CONST(DENER_REWARD_DENER);
  CONST(DENER_PROTOCOL_NONE);
  CONST(DENER_PROTOCOL_CR);
  CONST(DENER_PROTOCOL_KNN);
  CONST(DENER_NP_WALKS);
  CONST(DENER_NP_SHORTEST);
  CONST(DENER_BOUND_EXP);
  CONST(DENER_BOUND_MPE_SCALED);
  CONST(DENER_CAPTURE_SHARED);
  CONST(DENER_CAPTURE_INDIVIDUAL);
  CONST(DENER_INTEGRATION_OPENAI);
  CONST(DENER_INTEGRATION_MPE2);
  CONST(DENER_TERM_BOUND);
  CONST(DENER_TERM_COLLISION);
  CONST(DENER_TERM_CAPTURE);
  CONST(DENER_TERM_DISTANCE);
  CONST(DENER_TERM_NETWORK);
  CONST(DENER_TERM_COUNT);
  CONST(DENER_CRITIC_STATE);
  CONST(DENER_CRITIC_OBS);
  CONST(DENER_ALGORITHM_MADDPG);
  CONST(DENER_ALGORITHM_MAPPO);
  CONST(DENER_CONFIG_WORLD);
  CONST(DENER_CONFIG_VECENV);
  CONST(DENER_CONFIG_TRAINER);
  CONST(DENER_CONFIG_DEPLOY);
  CONST(DENER_CONFIG_RUN);
  CONST(DENER_CONFIG_KIND_COUNT);
  CONST(DENER_FIELD_INT32);
  CONST(DENER_FIELD_INT64);
  CONST(DENER_FIELD_UINT64);
  CONST(DENER_FIELD_DOUBLE);
  CONST(DENER_FIELD_BOOL);
  CONST(DENER_FIELD_ENUM);
  CONST(DENER_FIELD_UINT8);
  CONST(DENER_FIELD_UINT32);
  CONST(DENER_FIELD_STRING);
  CONST(DENER_FIELD_STRING_LIST);
  CONST(DENER_RANGE_ANY);
  CONST(DENER_RANGE_CLOSED);
  CONST(DENER_RANGE_ABOVE);
  CONST(DENER_DEPLOY_WAITING);
  CONST(DENER_DEPLOY_TAKEOFF);
  CONST(DENER_DEPLOY_CHASE);
  CONST(DENER_DEPLOY_HOLD);
  CONST(DENER_DEPLOY_LAND);
  CONST(DENER_DEPLOY_LANDED);
  CONST(DENER_DEPLOY_ESTOP);
  CONST(DENER_DEPLOY_MODE_COUNT);
  CONST(DENER_RENDER_ABI_VERSION);
  CONST(DENER_VIDEO_MP4);
  CONST(DENER_VIDEO_AVI_MJPG);
  return 0;
}
