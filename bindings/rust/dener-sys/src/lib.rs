//! Raw declarations of dener's C ABI: `dener/dener.h` and, with the `render` feature (on by
//! default), `dener/render.h`. Written by hand, one item per C item and with the C names, so
//! the header stays the documentation: read it for what every call does and checks.
//!
//! - Handles are opaque, zero-sized `#[repr(C)]` types that are neither `Send` nor `Sync`
//!   (the C ABI lets one thread use a handle at a time; the safe `dener` crate decides where
//!   moving a handle between threads is allowed).
//! - Structs are `#[repr(C)]` mirrors, field for field; `tests/layout.rs` checks every size,
//!   alignment and field offset against a C program compiled from the headers.
//! - C enums and `#define`s are constants (`i32`, the type of the fields that hold them).
//!
//! Everything here is `unsafe` to call; use the `dener` crate for a safe API.
#![allow(non_camel_case_types)]

use std::ffi::c_void;
use std::marker::{PhantomData, PhantomPinned};

// std::os::raw, not core::ffi: core::ffi::c_char is newer than Debian 12's rustc 1.63.
pub use std::os::raw::c_char;

// ---------------------------------------------------------------------------------------------
// Versions
// ---------------------------------------------------------------------------------------------

pub const DENER_VERSION_MAJOR: i32 = 0;
pub const DENER_VERSION_MINOR: i32 = 2;
pub const DENER_VERSION_PATCH: i32 = 0;
/// `DENER_VERSION`, NUL-terminated like the C string literal.
pub const DENER_VERSION: &[u8] = b"0.2.0\0";
/// The ABI major these declarations were written for (`DENER_ABI_VERSION` of dener.h).
pub const DENER_ABI_VERSION: i32 = 2;

// ---------------------------------------------------------------------------------------------
// Status codes
// ---------------------------------------------------------------------------------------------

pub type dener_status = i32;

pub const DENER_OK: dener_status = 0;
pub const DENER_ERR_INVALID_ARGUMENT: dener_status = -1;
pub const DENER_ERR_NULL_POINTER: dener_status = -2;
pub const DENER_ERR_BUFFER_TOO_SMALL: dener_status = -3;
pub const DENER_ERR_STRUCT_SIZE: dener_status = -4;
pub const DENER_ERR_OUT_OF_MEMORY: dener_status = -5;
pub const DENER_ERR_IO: dener_status = -6;
pub const DENER_ERR_FORMAT: dener_status = -7;
pub const DENER_ERR_STATE: dener_status = -8;
pub const DENER_ERR_INTERNAL: dener_status = -9;

// ---------------------------------------------------------------------------------------------
// Enums (the config fields that hold them are int32_t)
// ---------------------------------------------------------------------------------------------

pub type dener_obs_mode = i32;
pub const DENER_OBS_MPE: dener_obs_mode = 0;
pub const DENER_OBS_LOCAL: dener_obs_mode = 1;

pub type dener_reward_mode = i32;
pub const DENER_REWARD_MPE: dener_reward_mode = 0;
pub const DENER_REWARD_DENER: dener_reward_mode = 1;

pub type dener_protocol = i32;
pub const DENER_PROTOCOL_NONE: dener_protocol = 0;
pub const DENER_PROTOCOL_CR: dener_protocol = 1;
pub const DENER_PROTOCOL_KNN: dener_protocol = 2;

pub type dener_np_semantics = i32;
pub const DENER_NP_WALKS: dener_np_semantics = 0;
pub const DENER_NP_SHORTEST: dener_np_semantics = 1;

pub type dener_bound_form = i32;
pub const DENER_BOUND_EXP: dener_bound_form = 0;
pub const DENER_BOUND_MPE_SCALED: dener_bound_form = 1;

pub type dener_capture_mode = i32;
pub const DENER_CAPTURE_SHARED: dener_capture_mode = 0;
pub const DENER_CAPTURE_INDIVIDUAL: dener_capture_mode = 1;

pub type dener_integration = i32;
pub const DENER_INTEGRATION_OPENAI: dener_integration = 0;
pub const DENER_INTEGRATION_MPE2: dener_integration = 1;

/// Indices of the per-term reward breakdown.
pub const DENER_TERM_BOUND: i32 = 0;
pub const DENER_TERM_COLLISION: i32 = 1;
pub const DENER_TERM_CAPTURE: i32 = 2;
pub const DENER_TERM_DISTANCE: i32 = 3;
pub const DENER_TERM_NETWORK: i32 = 4;
pub const DENER_TERM_COUNT: i32 = 5;
/// `DENER_TERM_COUNT` as an array length.
pub const DENER_TERM_COUNT_USIZE: usize = DENER_TERM_COUNT as usize;

pub type dener_critic_input = i32;
pub const DENER_CRITIC_STATE: dener_critic_input = 0;
pub const DENER_CRITIC_OBS: dener_critic_input = 1;

pub type dener_algorithm = i32;
pub const DENER_ALGORITHM_MADDPG: dener_algorithm = 0;
pub const DENER_ALGORITHM_MAPPO: dener_algorithm = 1;

pub type dener_config_kind = i32;
pub const DENER_CONFIG_WORLD: dener_config_kind = 0;
pub const DENER_CONFIG_VECENV: dener_config_kind = 1;
pub const DENER_CONFIG_TRAINER: dener_config_kind = 2;
pub const DENER_CONFIG_DEPLOY: dener_config_kind = 3;
pub const DENER_CONFIG_RUN: dener_config_kind = 4;
pub const DENER_CONFIG_KIND_COUNT: i32 = 5;

pub type dener_field_type = i32;
pub const DENER_FIELD_INT32: dener_field_type = 0;
pub const DENER_FIELD_INT64: dener_field_type = 1;
pub const DENER_FIELD_UINT64: dener_field_type = 2;
pub const DENER_FIELD_DOUBLE: dener_field_type = 3;
pub const DENER_FIELD_BOOL: dener_field_type = 4;
pub const DENER_FIELD_ENUM: dener_field_type = 5;
pub const DENER_FIELD_UINT8: dener_field_type = 6;
pub const DENER_FIELD_UINT32: dener_field_type = 7;
pub const DENER_FIELD_STRING: dener_field_type = 8;
pub const DENER_FIELD_STRING_LIST: dener_field_type = 9;

pub type dener_field_range = i32;
pub const DENER_RANGE_ANY: dener_field_range = 0;
pub const DENER_RANGE_CLOSED: dener_field_range = 1;
pub const DENER_RANGE_ABOVE: dener_field_range = 2;

pub type dener_deploy_mode = i32;
pub const DENER_DEPLOY_WAITING: dener_deploy_mode = 0;
pub const DENER_DEPLOY_TAKEOFF: dener_deploy_mode = 1;
pub const DENER_DEPLOY_CHASE: dener_deploy_mode = 2;
pub const DENER_DEPLOY_HOLD: dener_deploy_mode = 3;
pub const DENER_DEPLOY_LAND: dener_deploy_mode = 4;
pub const DENER_DEPLOY_LANDED: dener_deploy_mode = 5;
pub const DENER_DEPLOY_ESTOP: dener_deploy_mode = 6;
pub const DENER_DEPLOY_MODE_COUNT: i32 = 7;
/// `DENER_DEPLOY_MODE_COUNT` as an array length.
pub const DENER_DEPLOY_MODE_COUNT_USIZE: usize = DENER_DEPLOY_MODE_COUNT as usize;

// ---------------------------------------------------------------------------------------------
// Opaque handles
// ---------------------------------------------------------------------------------------------

macro_rules! opaque {
    ($($(#[$doc:meta])* $name:ident;)*) => {$(
        $(#[$doc])*
        // Zero-sized and unconstructible outside this crate; the raw-pointer marker makes it
        // !Send and !Sync, PhantomPinned makes it !Unpin (the C side owns its address).
        #[repr(C)]
        pub struct $name {
            _data: [u8; 0],
            _marker: PhantomData<(*mut u8, PhantomPinned)>,
        }
    )*};
}

opaque! {
    /// One simulated arena.
    dener_world;
    /// B worlds stepped in parallel.
    dener_vecenv;
    /// MADDPG trainer.
    dener_trainer;
    /// Exported actors.
    dener_policy;
    /// Deployment controller (borrows a dener_policy).
    dener_deploy;
    /// A training run in a directory (owns its dener_trainer).
    dener_run;
}

// ---------------------------------------------------------------------------------------------
// Structs
// ---------------------------------------------------------------------------------------------

/// A struct the libraries describe by reflection (dener_config_field_info_get,
/// dener_render_options_field_info_get): the `#[repr(C)]` mirror and `field_layout()` listing its
/// members, so that tests/layout.rs checks it against the library's own description with no
/// second list of fields to keep.
macro_rules! reflected_struct {
    ($(#[$attr:meta])* $name:ident => { $($(#[$fattr:meta])* pub $field:ident: $ty:ty,)* }) => {
        $(#[$attr])*
        #[repr(C)]
        pub struct $name {
            pub struct_size: u32,
            $($(#[$fattr])* pub $field: $ty,)*
        }

        impl $name {
            /// (name, offset, size) of every member after struct_size, in order.
            pub fn field_layout() -> Vec<(&'static str, usize, usize)> {
                let value = std::mem::MaybeUninit::<$name>::uninit();
                let base = value.as_ptr();
                vec![$({
                    // addr_of! makes no reference: nothing uninitialised is read.
                    let field = unsafe { std::ptr::addr_of!((*base).$field) };
                    (stringify!($field), field as usize - base as usize, std::mem::size_of::<$ty>())
                }),*]
            }
        }
    };
}

/// A config struct of libdener: a reflected_struct! with its `dener_config_kind`.
macro_rules! config_struct {
    ($(#[$attr:meta])* $name:ident = $kind:expr => { $(pub $field:ident: $ty:ty,)* }) => {
        reflected_struct! { $(#[$attr])* $name => { $(pub $field: $ty,)* } }

        impl $name {
            /// Its `dener_config_kind`.
            pub const CONFIG_KIND: dener_config_kind = $kind;
        }
    };
}

/// `dener_config_field_info`: one field of a config struct, as the library describes it.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct dener_config_field_info {
    pub struct_size: u32,
    pub name: *const c_char,
    pub doc: *const c_char,
    pub value_type: i32,
    pub count: i32,
    pub offset: u32,
    pub size: u32,
    pub range: i32,
    pub min: f64,
    pub max: f64,
    pub default_value: *const f64,
    pub n_names: i32,
    pub names: *const *const c_char,
}

config_struct! {
    #[derive(Clone, Copy, Debug, PartialEq)]
    dener_world_config = DENER_CONFIG_WORLD => {
        pub n_pursuers: i32,
        pub n_evaders: i32,
        pub n_obstacles: i32,
        pub arena_half_size: f64,
        pub pursuer_radius: f64,
        pub pursuer_accel: f64,
        pub pursuer_max_speed: f64,
        pub evader_radius: f64,
        pub evader_accel: f64,
        pub evader_max_speed: f64,
        pub obstacle_radius: f64,
        pub dt: f64,
        pub damping: f64,
        pub mass: f64,
        pub contact_force: f64,
        pub contact_margin: f64,
        pub episode_length: i32,
        pub obs_mode: i32,
        pub local_k_obstacles: i32,
        pub local_k_agents: i32,
        pub sensing_range: f64,
        pub seed: u64,
        pub reward_mode: i32,
        pub protocol: i32,
        pub d_cr: f64,
        pub knn_k: i32,
        pub hops: i32,
        pub np_semantics: i32,
        pub np_weights: [f64; 3],
        pub bound_form: i32,
        pub bound_cap: f64,
        pub w_collision: f64,
        pub w_capture: f64,
        pub capture_mode: i32,
        pub w_distance: f64,
        pub integration: i32,
    }
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct dener_world_info {
    pub struct_size: u32,
    pub n_agents: i32,
    pub n_pursuers: i32,
    pub n_evaders: i32,
    pub n_obstacles: i32,
    pub action_dim: i32,
    pub obs_stride: i32,
    pub obs_dim_pursuer: i32,
    pub obs_dim_evader: i32,
    pub n_reward_terms: i32,
    pub episode_length: i32,
    pub steps: i64,
    pub episode: i64,
    pub rng_state: u64,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct dener_network_stats {
    pub struct_size: u32,
    pub n_edges: i64,
    pub mean_degree: f64,
    pub reach_share: f64,
    pub mean_r_np: f64,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct dener_step_metrics {
    pub struct_size: u32,
    pub dist_min: f64,
    pub dist_mean: f64,
    pub dist_max: f64,
    pub captures: i64,
}

config_struct! {
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
    dener_vecenv_config = DENER_CONFIG_VECENV => {
        pub n_worlds: i32,
        pub n_threads: i32,
        pub auto_reset: i32,
    }
}

config_struct! {
    #[derive(Clone, Copy, Debug, PartialEq)]
    dener_trainer_config = DENER_CONFIG_TRAINER => {
        pub hidden: i32,
        pub layers: i32,
        pub actor_lr: f64,
        pub critic_lr: f64,
        pub gamma: f64,
        pub tau: f64,
        pub batch_size: i32,
        pub update_every: i32,
        pub learning_starts: i64,
        pub replay_capacity: i64,
        pub grad_clip: f64,
        pub actor_reg: f64,
        pub noise_start: f64,
        pub noise_end: f64,
        pub noise_decay_episodes: i64,
        pub critic_input: i32,
        pub share_pursuers: i32,
        pub twin_critics: i32,
        pub target_noise: f64,
        pub target_noise_clip: f64,
        pub policy_delay: i32,
        pub n_worlds: i32,
        pub n_threads: i32,
        pub seed: u64,
        pub algorithm: i32,
        pub ppo_actor_lr: f64,
        pub ppo_critic_lr: f64,
        pub ppo_gamma: f64,
        pub ppo_gae_lambda: f64,
        pub ppo_clip: f64,
        pub ppo_entropy_coef: f64,
        pub ppo_value_coef: f64,
        pub ppo_huber_delta: f64,
        pub ppo_max_grad_norm: f64,
        pub ppo_log_std_init: f64,
        pub ppo_rollout_length: i32,
        pub ppo_epochs: i32,
        pub ppo_minibatches: i32,
        pub ppo_clip_value: i32,
        pub ppo_value_norm: i32,
        pub ppo_share: i32,
    }
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct dener_episode_metrics {
    pub struct_size: u32,
    pub episode: i64,
    pub env_steps: i64,
    pub update_rounds: i64,
    pub pursuer_reward: f64,
    pub evader_reward: f64,
    pub pursuer_terms: [f64; DENER_TERM_COUNT_USIZE],
    pub evader_terms: [f64; DENER_TERM_COUNT_USIZE],
    pub dist_min: f64,
    pub dist_mean: f64,
    pub dist_max: f64,
    pub captures: f64,
    pub mean_degree: f64,
    pub reach_share: f64,
    pub critic_loss: f64,
    pub actor_loss: f64,
    pub noise_std: f64,
    pub elapsed_seconds: f64,
}

/// Return 0 to go on, non-zero to stop. Must not unwind (a Rust panic must be caught first).
pub type dener_episode_callback =
    Option<unsafe extern "C" fn(metrics: *const dener_episode_metrics, user: *mut c_void) -> i32>;
pub type dener_stop_callback = Option<unsafe extern "C" fn(user: *mut c_void) -> i32>;

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct dener_eval_config {
    pub struct_size: u32,
    pub episodes: i64,
    pub seed: u64,
}

/// One evaluation episode (a row of dener_policy_evaluate's output; a fixed layout, no
/// struct_size).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct dener_eval_episode {
    pub dist_min: f64,
    pub dist_mean: f64,
    pub dist_max: f64,
    pub captures: f64,
    pub mean_degree: f64,
    pub reach_share: f64,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct dener_eval_report {
    pub struct_size: u32,
    pub episodes: i64,
    pub seed: u64,
    pub steps_per_episode: i64,
    pub dist_min_mean: f64,
    pub dist_min_std: f64,
    pub dist_mean_mean: f64,
    pub dist_mean_std: f64,
    pub dist_max_mean: f64,
    pub dist_max_std: f64,
    pub capture_rate: f64,
    pub captures_mean: f64,
    pub captures_std: f64,
    pub mean_degree_mean: f64,
    pub mean_degree_std: f64,
    pub reach_share_mean: f64,
    pub reach_share_std: f64,
    pub seconds: f64,
}

/// Polled before every evaluation episode; return 0 to go on, non-zero to stop. Must not unwind.
pub type dener_eval_callback =
    Option<unsafe extern "C" fn(episode: i64, episodes: i64, user: *mut c_void) -> i32>;

config_struct! {
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
    dener_run_config = DENER_CONFIG_RUN => {
        pub episodes: i64,
        pub checkpoint_every: i64,
        pub eval_episodes: i64,
        pub eval_seed: u64,
    }
}

/// `dener_run_info`: a run's state (`dir` is owned by the run).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct dener_run_info {
    pub struct_size: u32,
    pub dir: *const c_char,
    pub episodes: i64,
    pub start_episode: i64,
    pub metrics_rows: i64,
    pub checkpoint_episode: i64,
    pub checkpoint_replay: i32,
    pub stopped: i32,
    pub elapsed_seconds: f64,
    pub checkpoint_seconds: f64,
    // Where this handle's training time went (dener.h: time_*_seconds).
    pub time_act_seconds: f64,
    pub time_env_seconds: f64,
    pub time_store_seconds: f64,
    pub time_update_seconds: f64,
    pub time_episode_seconds: f64,
    pub time_checkpoint_seconds: f64,
    pub time_logging_seconds: f64,
}

config_struct! {
    #[derive(Clone, Copy, Debug, PartialEq)]
    dener_deploy_config = DENER_CONFIG_DEPLOY => {
        pub rate_hz: f64,
        pub altitude: f64,
        pub world_scale: f64,
        pub fence_min: [f64; 3],
        pub fence_max: [f64; 3],
        pub max_step: f64,
        pub stale_hold_s: f64,
        pub stale_land_s: f64,
        pub takeoff_speed: f64,
        pub land_speed: f64,
        pub pose_margin: f64,
        pub horizon_steps: i32,
        pub max_pose_lead_s: f64,
        pub max_pose_speed: f64,
        pub max_tracking_error: f64,
        pub tracking_timeout_s: f64,
        pub landed_z: f64,
    }
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct dener_deploy_pose {
    pub t: f64,
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub yaw: f64,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct dener_deploy_setpoint {
    pub drone: i32,
    pub mode: i32,
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub yaw: f64,
    pub vx: f64,
    pub vy: f64,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct dener_deploy_status {
    pub struct_size: u32,
    pub ticks: i64,
    pub poses_accepted: i64,
    pub poses_rejected: i64,
    pub estop: i32,
    pub n_mode: [i32; DENER_DEPLOY_MODE_COUNT_USIZE],
    pub setpoints_rejected: i64,
    pub tracking_failures: i64,
}

// ---------------------------------------------------------------------------------------------
// Functions of libdener (dener.h)
// ---------------------------------------------------------------------------------------------

extern "C" {
    pub fn dener_version() -> *const c_char;
    pub fn dener_abi_version() -> i32;

    pub fn dener_last_error() -> *const c_char;
    pub fn dener_status_name(status: dener_status) -> *const c_char;

    pub fn dener_world_config_default(cfg: *mut dener_world_config, struct_size: usize) -> dener_status;
    pub fn dener_world_config_validate(cfg: *const dener_world_config) -> dener_status;

    pub fn dener_world_create(cfg: *const dener_world_config, out: *mut *mut dener_world) -> dener_status;
    pub fn dener_world_destroy(world: *mut dener_world);
    pub fn dener_world_config_get(world: *const dener_world, cfg: *mut dener_world_config) -> dener_status;
    pub fn dener_world_info_get(world: *const dener_world, info: *mut dener_world_info) -> dener_status;
    pub fn dener_world_reset(world: *mut dener_world) -> dener_status;
    pub fn dener_world_reset_seeded(world: *mut dener_world, seed: u64) -> dener_status;
    pub fn dener_world_step(world: *mut dener_world, actions: *const f64, n_actions: usize) -> dener_status;
    pub fn dener_world_observe(world: *const dener_world, obs: *mut f64, n_obs: usize) -> dener_status;
    pub fn dener_world_obs_dim_get(world: *const dener_world, agent: i32, dim: *mut i32) -> dener_status;
    pub fn dener_world_rewards_get(
        world: *const dener_world,
        rewards: *mut f64,
        n_rewards: usize,
    ) -> dener_status;
    pub fn dener_world_reward_terms_get(
        world: *const dener_world,
        terms: *mut f64,
        n_terms: usize,
    ) -> dener_status;
    pub fn dener_world_state_get(
        world: *const dener_world,
        agent_pos: *mut f64,
        n_agent_pos: usize,
        agent_vel: *mut f64,
        n_agent_vel: usize,
        obstacle_pos: *mut f64,
        n_obstacle_pos: usize,
    ) -> dener_status;
    pub fn dener_world_state_set(
        world: *mut dener_world,
        agent_pos: *const f64,
        n_agent_pos: usize,
        agent_vel: *const f64,
        n_agent_vel: usize,
        obstacle_pos: *const f64,
        n_obstacle_pos: usize,
    ) -> dener_status;
    pub fn dener_world_counters_set(
        world: *mut dener_world,
        steps: i64,
        episode: i64,
        rng_state: u64,
    ) -> dener_status;

    pub fn dener_world_neighbours_get(
        world: *const dener_world,
        offsets: *mut i32,
        n_offsets: usize,
        indices: *mut i32,
        n_indices: usize,
        n_edges: *mut usize,
    ) -> dener_status;
    pub fn dener_world_network_stats_get(
        world: *const dener_world,
        stats: *mut dener_network_stats,
    ) -> dener_status;
    pub fn dener_world_metrics_get(world: *const dener_world, metrics: *mut dener_step_metrics) -> dener_status;

    pub fn dener_vecenv_config_default(cfg: *mut dener_vecenv_config, struct_size: usize) -> dener_status;
    pub fn dener_vecenv_create(
        world_cfg: *const dener_world_config,
        vec_cfg: *const dener_vecenv_config,
        out: *mut *mut dener_vecenv,
    ) -> dener_status;
    pub fn dener_vecenv_destroy(env: *mut dener_vecenv);
    pub fn dener_vecenv_info_get(
        env: *const dener_vecenv,
        info: *mut dener_world_info,
        n_worlds: *mut i32,
    ) -> dener_status;
    pub fn dener_vecenv_reset(env: *mut dener_vecenv, seed: u64, obs: *mut f64, n_obs: usize)
        -> dener_status;
    pub fn dener_vecenv_step(
        env: *mut dener_vecenv,
        actions: *const f64,
        n_actions: usize,
        obs: *mut f64,
        n_obs: usize,
        rewards: *mut f64,
        n_rewards: usize,
        terms: *mut f64,
        n_terms: usize,
        done: *mut u8,
        n_done: usize,
        final_obs: *mut f64,
        n_final_obs: usize,
    ) -> dener_status;
    pub fn dener_vecenv_world_get(env: *mut dener_vecenv, b: i32, world: *mut *mut dener_world) -> dener_status;

    pub fn dener_config_field_count(kind: dener_config_kind, count: *mut i32) -> dener_status;
    pub fn dener_config_field_info_get(
        kind: dener_config_kind,
        index: i32,
        info: *mut dener_config_field_info,
    ) -> dener_status;
    pub fn dener_config_kind_get(
        kind: dener_config_kind,
        name: *mut *const c_char,
        struct_size: *mut usize,
    ) -> dener_status;
    pub fn dener_trainer_config_default(cfg: *mut dener_trainer_config, struct_size: usize) -> dener_status;
    pub fn dener_trainer_config_validate(cfg: *const dener_trainer_config) -> dener_status;
    pub fn dener_trainer_create(
        world_cfg: *const dener_world_config,
        trainer_cfg: *const dener_trainer_config,
        out: *mut *mut dener_trainer,
    ) -> dener_status;
    pub fn dener_trainer_destroy(trainer: *mut dener_trainer);
    pub fn dener_trainer_train(
        trainer: *mut dener_trainer,
        episodes: i64,
        callback: dener_episode_callback,
        user: *mut c_void,
    ) -> dener_status;
    pub fn dener_trainer_stop_callback_set(
        trainer: *mut dener_trainer,
        callback: dener_stop_callback,
        user: *mut c_void,
    ) -> dener_status;
    pub fn dener_trainer_progress_get(
        trainer: *const dener_trainer,
        episodes: *mut i64,
        env_steps: *mut i64,
        update_rounds: *mut i64,
    ) -> dener_status;
    pub fn dener_trainer_act(
        trainer: *mut dener_trainer,
        obs: *const f64,
        n_obs: usize,
        actions: *mut f64,
        n_actions: usize,
        explore: i32,
    ) -> dener_status;
    pub fn dener_trainer_config_get(
        trainer: *const dener_trainer,
        world_cfg: *mut dener_world_config,
        trainer_cfg: *mut dener_trainer_config,
    ) -> dener_status;
    pub fn dener_trainer_save(
        trainer: *const dener_trainer,
        path: *const c_char,
        include_replay: i32,
    ) -> dener_status;
    pub fn dener_trainer_load(path: *const c_char, out: *mut *mut dener_trainer) -> dener_status;
    pub fn dener_trainer_export_policy(trainer: *const dener_trainer, path: *const c_char) -> dener_status;

    pub fn dener_policy_load(path: *const c_char, out: *mut *mut dener_policy) -> dener_status;
    pub fn dener_policy_destroy(policy: *mut dener_policy);
    pub fn dener_policy_world_config_get(
        policy: *const dener_policy,
        cfg: *mut dener_world_config,
    ) -> dener_status;
    pub fn dener_policy_act(
        policy: *mut dener_policy,
        agent: i32,
        obs: *const f64,
        n_obs: usize,
        action: *mut f64,
        n_action: usize,
    ) -> dener_status;

    pub fn dener_eval_config_default(cfg: *mut dener_eval_config, struct_size: usize) -> dener_status;
    pub fn dener_policy_evaluate(
        policy: *mut dener_policy,
        world_cfg: *const dener_world_config,
        cfg: *const dener_eval_config,
        report: *mut dener_eval_report,
        episodes: *mut dener_eval_episode,
        n_episodes: usize,
        callback: dener_eval_callback,
        user: *mut c_void,
    ) -> dener_status;

    pub fn dener_eval_report_json(
        policy_name: *const c_char,
        world_cfg: *const dener_world_config,
        report: *const dener_eval_report,
        episodes: *const dener_eval_episode,
        n_episodes: usize,
        text: *mut c_char,
        capacity: usize,
        length: *mut usize,
    ) -> dener_status;

    pub fn dener_run_config_default(cfg: *mut dener_run_config, struct_size: usize) -> dener_status;
    pub fn dener_run_config_validate(cfg: *const dener_run_config) -> dener_status;
    pub fn dener_run_create(
        dir: *const c_char,
        world_cfg: *const dener_world_config,
        trainer_cfg: *const dener_trainer_config,
        cfg: *const dener_run_config,
        note_json: *const c_char,
        out: *mut *mut dener_run,
    ) -> dener_status;
    pub fn dener_run_open(
        dir: *const c_char,
        cfg: *const dener_run_config,
        note_json: *const c_char,
        out: *mut *mut dener_run,
    ) -> dener_status;
    pub fn dener_run_destroy(run: *mut dener_run);
    pub fn dener_run_train(
        run: *mut dener_run,
        until: i64,
        callback: dener_episode_callback,
        user: *mut c_void,
    ) -> dener_status;
    pub fn dener_run_evaluate(
        run: *mut dener_run,
        cfg: *const dener_eval_config,
        report: *mut dener_eval_report,
        callback: dener_eval_callback,
        user: *mut c_void,
    ) -> dener_status;
    pub fn dener_run_info_get(run: *const dener_run, info: *mut dener_run_info) -> dener_status;
    pub fn dener_run_config_get(run: *const dener_run, cfg: *mut dener_run_config) -> dener_status;
    pub fn dener_run_trainer_get(run: *mut dener_run, trainer: *mut *mut dener_trainer) -> dener_status;

    pub fn dener_deploy_config_default(cfg: *mut dener_deploy_config, struct_size: usize) -> dener_status;
    pub fn dener_policy_deploy_config_get(
        policy: *const dener_policy,
        cfg: *mut dener_deploy_config,
    ) -> dener_status;
    pub fn dener_deploy_create(
        policy: *mut dener_policy,
        cfg: *const dener_deploy_config,
        out: *mut *mut dener_deploy,
    ) -> dener_status;
    pub fn dener_deploy_destroy(deploy: *mut dener_deploy);
    pub fn dener_deploy_counts_get(
        deploy: *const dener_deploy,
        n_pursuers: *mut i32,
        n_evaders: *mut i32,
        n_obstacles: *mut i32,
    ) -> dener_status;
    pub fn dener_deploy_pose_set(
        deploy: *mut dener_deploy,
        drone: i32,
        pose: *const dener_deploy_pose,
    ) -> dener_status;
    pub fn dener_deploy_obstacles_set(deploy: *mut dener_deploy, xy: *const f64, n: usize) -> dener_status;
    pub fn dener_deploy_takeoff(deploy: *mut dener_deploy) -> dener_status;
    pub fn dener_deploy_land(deploy: *mut dener_deploy) -> dener_status;
    pub fn dener_deploy_estop(deploy: *mut dener_deploy, engaged: i32) -> dener_status;
    pub fn dener_deploy_tick(
        deploy: *mut dener_deploy,
        now: f64,
        setpoints: *mut dener_deploy_setpoint,
        n_setpoints: usize,
    ) -> dener_status;
    pub fn dener_deploy_status_get(
        deploy: *const dener_deploy,
        status: *mut dener_deploy_status,
    ) -> dener_status;
}

// ---------------------------------------------------------------------------------------------
// libdener_render (render.h)
// ---------------------------------------------------------------------------------------------

#[cfg(feature = "render")]
mod render;
#[cfg(feature = "render")]
pub use render::*;
