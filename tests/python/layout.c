/* Prints sizeof and offsetof of every field of every struct in dener.h and render.h as JSON,
 * for test_layout.py to compare with the Python binding's ctypes mirrors. */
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
  BEGIN(dener_world_config);
  F(dener_world_config, struct_size); F(dener_world_config, n_pursuers); F(dener_world_config, n_evaders);
  F(dener_world_config, n_obstacles); F(dener_world_config, arena_half_size);
  F(dener_world_config, pursuer_radius); F(dener_world_config, pursuer_accel);
  F(dener_world_config, pursuer_max_speed); F(dener_world_config, evader_radius);
  F(dener_world_config, evader_accel); F(dener_world_config, evader_max_speed);
  F(dener_world_config, obstacle_radius); F(dener_world_config, dt); F(dener_world_config, damping);
  F(dener_world_config, mass); F(dener_world_config, contact_force); F(dener_world_config, contact_margin);
  F(dener_world_config, episode_length); F(dener_world_config, obs_mode);
  F(dener_world_config, local_k_obstacles); F(dener_world_config, local_k_agents);
  F(dener_world_config, sensing_range); F(dener_world_config, seed); F(dener_world_config, reward_mode);
  F(dener_world_config, protocol); F(dener_world_config, d_cr); F(dener_world_config, knn_k);
  F(dener_world_config, hops); F(dener_world_config, np_semantics); F(dener_world_config, np_weights);
  F(dener_world_config, bound_form); F(dener_world_config, bound_cap); F(dener_world_config, w_collision);
  F(dener_world_config, w_capture); F(dener_world_config, capture_mode); F(dener_world_config, w_distance);
  END();
  BEGIN(dener_world_info);
  F(dener_world_info, struct_size); F(dener_world_info, n_agents); F(dener_world_info, n_pursuers);
  F(dener_world_info, n_evaders); F(dener_world_info, n_obstacles); F(dener_world_info, action_dim);
  F(dener_world_info, obs_stride); F(dener_world_info, obs_dim_pursuer); F(dener_world_info, obs_dim_evader);
  F(dener_world_info, n_reward_terms); F(dener_world_info, episode_length); F(dener_world_info, steps);
  F(dener_world_info, episode);
  END();
  BEGIN(dener_network_stats);
  F(dener_network_stats, struct_size); F(dener_network_stats, n_edges); F(dener_network_stats, mean_degree);
  F(dener_network_stats, reach_share); F(dener_network_stats, mean_r_np);
  END();
  BEGIN(dener_step_metrics);
  F(dener_step_metrics, struct_size); F(dener_step_metrics, dist_min); F(dener_step_metrics, dist_mean);
  F(dener_step_metrics, dist_max); F(dener_step_metrics, captures);
  END();
  BEGIN(dener_vecenv_config);
  F(dener_vecenv_config, struct_size); F(dener_vecenv_config, n_worlds); F(dener_vecenv_config, n_threads);
  F(dener_vecenv_config, auto_reset);
  END();
  BEGIN(dener_trainer_config);
  F(dener_trainer_config, struct_size); F(dener_trainer_config, hidden); F(dener_trainer_config, layers);
  F(dener_trainer_config, actor_lr); F(dener_trainer_config, critic_lr); F(dener_trainer_config, gamma);
  F(dener_trainer_config, tau); F(dener_trainer_config, batch_size); F(dener_trainer_config, update_every);
  F(dener_trainer_config, learning_starts); F(dener_trainer_config, replay_capacity);
  F(dener_trainer_config, grad_clip); F(dener_trainer_config, actor_reg); F(dener_trainer_config, noise_start);
  F(dener_trainer_config, noise_end); F(dener_trainer_config, noise_decay_episodes);
  F(dener_trainer_config, critic_input); F(dener_trainer_config, share_pursuers);
  F(dener_trainer_config, twin_critics); F(dener_trainer_config, target_noise);
  F(dener_trainer_config, target_noise_clip); F(dener_trainer_config, policy_delay);
  F(dener_trainer_config, n_worlds); F(dener_trainer_config, n_threads); F(dener_trainer_config, seed);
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
  BEGIN(dener_deploy_config);
  F(dener_deploy_config, struct_size); F(dener_deploy_config, rate_hz); F(dener_deploy_config, altitude);
  F(dener_deploy_config, world_scale); F(dener_deploy_config, fence_min); F(dener_deploy_config, fence_max);
  F(dener_deploy_config, max_step); F(dener_deploy_config, stale_hold_s); F(dener_deploy_config, stale_land_s);
  F(dener_deploy_config, takeoff_speed); F(dener_deploy_config, land_speed); F(dener_deploy_config, pose_margin);
  F(dener_deploy_config, horizon_steps);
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
  END();
  BEGIN(dener_render_options);
  F(dener_render_options, struct_size); F(dener_render_options, width); F(dener_render_options, height);
  F(dener_render_options, margin); F(dener_render_options, view_half_size); F(dener_render_options, view_center);
  F(dener_render_options, show_edges); F(dener_render_options, show_cr_circles);
  F(dener_render_options, show_scale_bar); F(dener_render_options, show_legend);
  F(dener_render_options, show_arena); F(dener_render_options, show_time);
  F(dener_render_options, highlight_evader); F(dener_render_options, line_thickness);
  F(dener_render_options, font_scale); F(dener_render_options, title); F(dener_render_options, pursuer_rgb);
  F(dener_render_options, evader_rgb); F(dener_render_options, obstacle_rgb); F(dener_render_options, edge_rgb);
  F(dener_render_options, background_rgb); F(dener_render_options, text_rgb);
  END();
  BEGIN(dener_render_layout);
  F(dener_render_layout, struct_size); F(dener_render_layout, width); F(dener_render_layout, height);
  F(dener_render_layout, view_half_size); F(dener_render_layout, pixels_per_metre);
  F(dener_render_layout, center_col); F(dener_render_layout, center_row);
  F(dener_render_layout, scale_bar_metres); F(dener_render_layout, scale_bar_pixels);
  F(dener_render_layout, scale_bar_col); F(dener_render_layout, scale_bar_row);
  END();
  printf("}\n");
  return 0;
}
