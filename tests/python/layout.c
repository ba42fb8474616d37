/* Prints sizeof and offsetof of every field of the structs in dener.h and render.h that the
 * Python binding writes out as ctypes mirrors, as JSON, for test_layout.py to compare. (The
 * config structs are built from the library's reflection and checked against it instead.) */
#include <stddef.h>
#include <stdio.h>

#include "dener/dener.h"
#include "dener/render.h"

static int n_structs = 0;
static int n_fields = 0;

#define BEGIN(T)                                                                           \
  do {                                                                                     \
    printf("%s\"%s\": {\"size\": %zu, \"fields\": {", n_structs++ ? ",\n" : "", #T, sizeof(T)); \
    n_fields = 0;                                                                          \
  } while (0)
#define F(T, f) printf("%s\"%s\": %zu", n_fields++ ? ", " : "", #f, offsetof(T, f))
#define END() printf("}}")

int main(void) {
  printf("{");
  BEGIN(dener_config_field_info);
  F(dener_config_field_info, struct_size); F(dener_config_field_info, name); F(dener_config_field_info, doc);
  F(dener_config_field_info, value_type); F(dener_config_field_info, count); F(dener_config_field_info, offset);
  F(dener_config_field_info, size); F(dener_config_field_info, range); F(dener_config_field_info, min);
  F(dener_config_field_info, max); F(dener_config_field_info, default_value); F(dener_config_field_info, n_names);
  F(dener_config_field_info, names);
  END();
  BEGIN(dener_world_info);
  F(dener_world_info, struct_size); F(dener_world_info, n_agents); F(dener_world_info, n_pursuers);
  F(dener_world_info, n_evaders); F(dener_world_info, n_obstacles); F(dener_world_info, action_dim);
  F(dener_world_info, obs_stride); F(dener_world_info, obs_dim_pursuer); F(dener_world_info, obs_dim_evader);
  F(dener_world_info, n_reward_terms); F(dener_world_info, episode_length); F(dener_world_info, steps);
  F(dener_world_info, episode); F(dener_world_info, rng_state);
  END();
  BEGIN(dener_network_stats);
  F(dener_network_stats, struct_size); F(dener_network_stats, n_edges); F(dener_network_stats, mean_degree);
  F(dener_network_stats, reach_share); F(dener_network_stats, mean_r_np);
  END();
  BEGIN(dener_step_metrics);
  F(dener_step_metrics, struct_size); F(dener_step_metrics, dist_min); F(dener_step_metrics, dist_mean);
  F(dener_step_metrics, dist_max); F(dener_step_metrics, captures);
  END();
  BEGIN(dener_episode_metrics);
  F(dener_episode_metrics, struct_size); F(dener_episode_metrics, episode); F(dener_episode_metrics, env_steps);
  F(dener_episode_metrics, update_rounds); F(dener_episode_metrics, pursuer_reward);
  F(dener_episode_metrics, evader_reward); F(dener_episode_metrics, pursuer_terms);
  F(dener_episode_metrics, evader_terms); F(dener_episode_metrics, dist_min); F(dener_episode_metrics, dist_mean);
  F(dener_episode_metrics, dist_max); F(dener_episode_metrics, captures); F(dener_episode_metrics, mean_degree);
  F(dener_episode_metrics, reach_share); F(dener_episode_metrics, critic_loss);
  F(dener_episode_metrics, actor_loss); F(dener_episode_metrics, noise_std);
  F(dener_episode_metrics, elapsed_seconds);
  END();
  BEGIN(dener_eval_config);
  F(dener_eval_config, struct_size); F(dener_eval_config, episodes); F(dener_eval_config, seed);
  END();
  BEGIN(dener_eval_episode);
  F(dener_eval_episode, dist_min); F(dener_eval_episode, dist_mean); F(dener_eval_episode, dist_max);
  F(dener_eval_episode, captures); F(dener_eval_episode, mean_degree); F(dener_eval_episode, reach_share);
  END();
  BEGIN(dener_eval_report);
  F(dener_eval_report, struct_size); F(dener_eval_report, episodes); F(dener_eval_report, seed);
  F(dener_eval_report, steps_per_episode); F(dener_eval_report, dist_min_mean); F(dener_eval_report, dist_min_std);
  F(dener_eval_report, dist_mean_mean); F(dener_eval_report, dist_mean_std); F(dener_eval_report, dist_max_mean);
  F(dener_eval_report, dist_max_std); F(dener_eval_report, capture_rate); F(dener_eval_report, captures_mean);
  F(dener_eval_report, captures_std); F(dener_eval_report, mean_degree_mean); F(dener_eval_report, mean_degree_std);
  F(dener_eval_report, reach_share_mean); F(dener_eval_report, reach_share_std); F(dener_eval_report, seconds);
  END();
  BEGIN(dener_deploy_pose);
  F(dener_deploy_pose, t); F(dener_deploy_pose, x); F(dener_deploy_pose, y); F(dener_deploy_pose, z);
  F(dener_deploy_pose, yaw);
  END();
  BEGIN(dener_deploy_setpoint);
  F(dener_deploy_setpoint, drone); F(dener_deploy_setpoint, mode); F(dener_deploy_setpoint, x);
  F(dener_deploy_setpoint, y); F(dener_deploy_setpoint, z); F(dener_deploy_setpoint, yaw);
  F(dener_deploy_setpoint, vx); F(dener_deploy_setpoint, vy);
  END();
  BEGIN(dener_deploy_status);
  F(dener_deploy_status, struct_size); F(dener_deploy_status, ticks); F(dener_deploy_status, poses_accepted);
  F(dener_deploy_status, poses_rejected); F(dener_deploy_status, estop); F(dener_deploy_status, n_mode);
  F(dener_deploy_status, setpoints_rejected); F(dener_deploy_status, tracking_failures);
  END();
  BEGIN(dener_render_layout);
  F(dener_render_layout, struct_size); F(dener_render_layout, width); F(dener_render_layout, height);
  F(dener_render_layout, view_half_size); F(dener_render_layout, pixels_per_metre);
  F(dener_render_layout, center_col); F(dener_render_layout, center_row);
  F(dener_render_layout, scale_bar_metres); F(dener_render_layout, scale_bar_pixels);
  F(dener_render_layout, scale_bar_col); F(dener_render_layout, scale_bar_row);
  END();
  BEGIN(dener_run_info);
  F(dener_run_info, struct_size); F(dener_run_info, dir); F(dener_run_info, episodes);
  F(dener_run_info, start_episode); F(dener_run_info, metrics_rows); F(dener_run_info, checkpoint_episode);
  F(dener_run_info, checkpoint_replay); F(dener_run_info, stopped); F(dener_run_info, elapsed_seconds);
  F(dener_run_info, checkpoint_seconds); F(dener_run_info, time_act_seconds); F(dener_run_info, time_env_seconds);
  F(dener_run_info, time_store_seconds); F(dener_run_info, time_update_seconds);
  F(dener_run_info, time_episode_seconds); F(dener_run_info, time_checkpoint_seconds);
  F(dener_run_info, time_logging_seconds);
  END();
  printf("}\n");
  return 0;
}
