"""ctypes mirrors of every struct in dener.h and render.h, field for field and in order.

struct_size is always set from ctypes.sizeof, and the library rejects a size it does not
know, so a mirror that is too short or too long fails loudly; tests/python/test_layout.py
compares every field's offset with a C program compiled against the headers.
"""
import ctypes as C

TERM_COUNT = 5  # DENER_TERM_COUNT


class WorldConfig(C.Structure):
    _fields_ = [
        ("struct_size", C.c_uint32),
        ("n_pursuers", C.c_int32),
        ("n_evaders", C.c_int32),
        ("n_obstacles", C.c_int32),
        ("arena_half_size", C.c_double),
        ("pursuer_radius", C.c_double),
        ("pursuer_accel", C.c_double),
        ("pursuer_max_speed", C.c_double),
        ("evader_radius", C.c_double),
        ("evader_accel", C.c_double),
        ("evader_max_speed", C.c_double),
        ("obstacle_radius", C.c_double),
        ("dt", C.c_double),
        ("damping", C.c_double),
        ("mass", C.c_double),
        ("contact_force", C.c_double),
        ("contact_margin", C.c_double),
        ("episode_length", C.c_int32),
        ("obs_mode", C.c_int32),
        ("local_k_obstacles", C.c_int32),
        ("local_k_agents", C.c_int32),
        ("sensing_range", C.c_double),
        ("seed", C.c_uint64),
        ("reward_mode", C.c_int32),
        ("protocol", C.c_int32),
        ("d_cr", C.c_double),
        ("knn_k", C.c_int32),
        ("hops", C.c_int32),
        ("np_semantics", C.c_int32),
        ("np_weights", C.c_double * 3),
        ("bound_form", C.c_int32),
        ("bound_cap", C.c_double),
        ("w_collision", C.c_double),
        ("w_capture", C.c_double),
        ("capture_mode", C.c_int32),
        ("w_distance", C.c_double),
    ]


class WorldInfo(C.Structure):
    _fields_ = [
        ("struct_size", C.c_uint32),
        ("n_agents", C.c_int32),
        ("n_pursuers", C.c_int32),
        ("n_evaders", C.c_int32),
        ("n_obstacles", C.c_int32),
        ("action_dim", C.c_int32),
        ("obs_stride", C.c_int32),
        ("obs_dim_pursuer", C.c_int32),
        ("obs_dim_evader", C.c_int32),
        ("n_reward_terms", C.c_int32),
        ("episode_length", C.c_int32),
        ("steps", C.c_int64),
        ("episode", C.c_int64),
    ]


class NetworkStats(C.Structure):
    _fields_ = [
        ("struct_size", C.c_uint32),
        ("n_edges", C.c_int64),
        ("mean_degree", C.c_double),
        ("reach_share", C.c_double),
        ("mean_r_np", C.c_double),
    ]


class StepMetrics(C.Structure):
    _fields_ = [
        ("struct_size", C.c_uint32),
        ("dist_min", C.c_double),
        ("dist_mean", C.c_double),
        ("dist_max", C.c_double),
        ("captures", C.c_int64),
    ]


class VecEnvConfig(C.Structure):
    _fields_ = [
        ("struct_size", C.c_uint32),
        ("n_worlds", C.c_int32),
        ("n_threads", C.c_int32),
        ("auto_reset", C.c_int32),
    ]


class TrainerConfig(C.Structure):
    _fields_ = [
        ("struct_size", C.c_uint32),
        ("hidden", C.c_int32),
        ("layers", C.c_int32),
        ("actor_lr", C.c_double),
        ("critic_lr", C.c_double),
        ("gamma", C.c_double),
        ("tau", C.c_double),
        ("batch_size", C.c_int32),
        ("update_every", C.c_int32),
        ("learning_starts", C.c_int64),
        ("replay_capacity", C.c_int64),
        ("grad_clip", C.c_double),
        ("actor_reg", C.c_double),
        ("noise_start", C.c_double),
        ("noise_end", C.c_double),
        ("noise_decay_episodes", C.c_int64),
        ("critic_input", C.c_int32),
        ("share_pursuers", C.c_int32),
        ("twin_critics", C.c_int32),
        ("target_noise", C.c_double),
        ("target_noise_clip", C.c_double),
        ("policy_delay", C.c_int32),
        ("n_worlds", C.c_int32),
        ("n_threads", C.c_int32),
        ("seed", C.c_uint64),
    ]


class EpisodeMetrics(C.Structure):
    _fields_ = [
        ("struct_size", C.c_uint32),
        ("episode", C.c_int64),
        ("env_steps", C.c_int64),
        ("update_rounds", C.c_int64),
        ("pursuer_reward", C.c_double),
        ("evader_reward", C.c_double),
        ("pursuer_terms", C.c_double * TERM_COUNT),
        ("evader_terms", C.c_double * TERM_COUNT),
        ("dist_min", C.c_double),
        ("dist_mean", C.c_double),
        ("dist_max", C.c_double),
        ("captures", C.c_double),
        ("mean_degree", C.c_double),
        ("reach_share", C.c_double),
        ("critic_loss", C.c_double),
        ("actor_loss", C.c_double),
        ("noise_std", C.c_double),
        ("elapsed_seconds", C.c_double),
    ]


DEPLOY_MODE_COUNT = 7  # DENER_DEPLOY_MODE_COUNT


class DeployConfig(C.Structure):
    _fields_ = [
        ("struct_size", C.c_uint32),
        ("rate_hz", C.c_double),
        ("altitude", C.c_double),
        ("world_scale", C.c_double),
        ("fence_min", C.c_double * 3),
        ("fence_max", C.c_double * 3),
        ("max_step", C.c_double),
        ("stale_hold_s", C.c_double),
        ("stale_land_s", C.c_double),
        ("takeoff_speed", C.c_double),
        ("land_speed", C.c_double),
        ("pose_margin", C.c_double),
        ("horizon_steps", C.c_int32),
    ]


class DeployPose(C.Structure):  # no struct_size: a plain value type
    _fields_ = [
        ("t", C.c_double),
        ("x", C.c_double),
        ("y", C.c_double),
        ("z", C.c_double),
        ("yaw", C.c_double),
    ]


class DeploySetpoint(C.Structure):  # no struct_size: a plain value type
    _fields_ = [
        ("drone", C.c_int32),
        ("mode", C.c_int32),
        ("x", C.c_double),
        ("y", C.c_double),
        ("z", C.c_double),
        ("yaw", C.c_double),
        ("vx", C.c_double),
        ("vy", C.c_double),
    ]


class DeployStatus(C.Structure):
    _fields_ = [
        ("struct_size", C.c_uint32),
        ("ticks", C.c_int64),
        ("poses_accepted", C.c_int64),
        ("poses_rejected", C.c_int64),
        ("estop", C.c_int32),
        ("n_mode", C.c_int32 * DEPLOY_MODE_COUNT),
    ]


class RenderOptions(C.Structure):
    _fields_ = [
        ("struct_size", C.c_uint32),
        ("width", C.c_int32),
        ("height", C.c_int32),
        ("margin", C.c_int32),
        ("view_half_size", C.c_double),
        ("view_center", C.c_double * 2),
        ("show_edges", C.c_int32),
        ("show_cr_circles", C.c_int32),
        ("show_scale_bar", C.c_int32),
        ("show_legend", C.c_int32),
        ("show_arena", C.c_int32),
        ("show_time", C.c_int32),
        ("highlight_evader", C.c_int32),
        ("line_thickness", C.c_int32),
        ("font_scale", C.c_double),
        ("title", C.c_char_p),
        ("pursuer_rgb", C.c_uint8 * 3),
        ("evader_rgb", C.c_uint8 * 3),
        ("obstacle_rgb", C.c_uint8 * 3),
        ("edge_rgb", C.c_uint8 * 3),
        ("background_rgb", C.c_uint8 * 3),
        ("text_rgb", C.c_uint8 * 3),
    ]


class RenderLayout(C.Structure):
    _fields_ = [
        ("struct_size", C.c_uint32),
        ("width", C.c_int32),
        ("height", C.c_int32),
        ("view_half_size", C.c_double),
        ("pixels_per_metre", C.c_double),
        ("center_col", C.c_double),
        ("center_row", C.c_double),
        ("scale_bar_metres", C.c_double),
        ("scale_bar_pixels", C.c_int32),
        ("scale_bar_col", C.c_int32),
        ("scale_bar_row", C.c_int32),
    ]


# The C name of each mirror, for messages and the layout test.
C_NAMES = {
    WorldConfig: "dener_world_config",
    WorldInfo: "dener_world_info",
    NetworkStats: "dener_network_stats",
    StepMetrics: "dener_step_metrics",
    VecEnvConfig: "dener_vecenv_config",
    TrainerConfig: "dener_trainer_config",
    EpisodeMetrics: "dener_episode_metrics",
    DeployConfig: "dener_deploy_config",
    DeployPose: "dener_deploy_pose",
    DeploySetpoint: "dener_deploy_setpoint",
    DeployStatus: "dener_deploy_status",
    RenderOptions: "dener_render_options",
    RenderLayout: "dener_render_layout",
}


def sized(struct_type):
    """A zeroed struct with struct_size set (for output structs the caller sizes)."""
    s = struct_type()
    s.struct_size = C.sizeof(struct_type)
    return s


# -- Evaluation (dener_policy_evaluate) ---------------------------------------------------------

class EvalConfig(C.Structure):
    _fields_ = [
        ("struct_size", C.c_uint32),
        ("episodes", C.c_int64),
        ("seed", C.c_uint64),
    ]


class EvalEpisode(C.Structure):
    _fields_ = [
        ("dist_min", C.c_double),
        ("dist_mean", C.c_double),
        ("dist_max", C.c_double),
        ("captures", C.c_double),
        ("mean_degree", C.c_double),
        ("reach_share", C.c_double),
    ]


class EvalReport(C.Structure):
    _fields_ = [
        ("struct_size", C.c_uint32),
        ("episodes", C.c_int64),
        ("seed", C.c_uint64),
        ("steps_per_episode", C.c_int64),
        ("dist_min_mean", C.c_double),
        ("dist_min_std", C.c_double),
        ("dist_mean_mean", C.c_double),
        ("dist_mean_std", C.c_double),
        ("dist_max_mean", C.c_double),
        ("dist_max_std", C.c_double),
        ("capture_rate", C.c_double),
        ("captures_mean", C.c_double),
        ("captures_std", C.c_double),
        ("mean_degree_mean", C.c_double),
        ("mean_degree_std", C.c_double),
        ("reach_share_mean", C.c_double),
        ("reach_share_std", C.c_double),
        ("seconds", C.c_double),
    ]


C_NAMES.update({
    EvalConfig: "dener_eval_config",
    EvalEpisode: "dener_eval_episode",
    EvalReport: "dener_eval_report",
})
