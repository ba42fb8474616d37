//! Configs filled by the library's `*_config_default` (so struct_size and every default are the
//! library's), with builder methods. Each also dereferences to its C struct, so every field of
//! dener.h can be read and set by its C name, including fields newer than these builders; the
//! library validates them all. (dener-sys's tests check the C structs against the library's own
//! description of them, dener_config_field_info_get.)
use crate::error::{check, Result};
use crate::sys;
use std::mem::size_of;
use std::ops::{Deref, DerefMut};

macro_rules! enum_i32 {
    ($(#[$doc:meta])* $name:ident { $($(#[$vdoc:meta])* $variant:ident = $value:path,)* }) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        #[repr(i32)]
        pub enum $name {
            $($(#[$vdoc])* $variant = $value,)*
        }
    };
}

enum_i32! {
    /// `dener_obs_mode`.
    ObsMode {
        /// simple_tag's exact observation (grows with N).
        Mpe = sys::DENER_OBS_MPE,
        /// Fixed size, independent of N: only what lies within `sensing_range`.
        Local = sys::DENER_OBS_LOCAL,
    }
}
enum_i32! {
    /// `dener_reward_mode`.
    RewardMode {
        /// simple_tag's unshaped reward.
        Mpe = sys::DENER_REWARD_MPE,
        /// The paper's Table I plus the DeNeR reward R^NP.
        Dener = sys::DENER_REWARD_DENER,
    }
}
enum_i32! {
    /// `dener_protocol`: how the network N_i is built.
    Protocol {
        None = sys::DENER_PROTOCOL_NONE,
        /// Coverage range: j in N_i iff dist(i, j) <= d_cr.
        Cr = sys::DENER_PROTOCOL_CR,
        /// The knn_k nearest other agents.
        Knn = sys::DENER_PROTOCOL_KNN,
    }
}
enum_i32! {
    /// `dener_np_semantics`: how R^NP counts.
    NpSemantics {
        /// eq. 1 literally (walk counts).
        Walks = sys::DENER_NP_WALKS,
        /// c_h for the fewest hops that reach an evader.
        Shortest = sys::DENER_NP_SHORTEST,
    }
}
enum_i32! {
    /// `dener_bound_form`.
    BoundForm {
        Exp = sys::DENER_BOUND_EXP,
        MpeScaled = sys::DENER_BOUND_MPE_SCALED,
    }
}
enum_i32! {
    /// `dener_capture_mode`.
    CaptureMode {
        Shared = sys::DENER_CAPTURE_SHARED,
        Individual = sys::DENER_CAPTURE_INDIVIDUAL,
    }
}
enum_i32! {
    /// `dener_integration`: the order of a step's integration.
    Integration {
        /// openai/multiagent-particle-envs: velocity, then position with the new velocity.
        Openai = sys::DENER_INTEGRATION_OPENAI,
        /// MPE2 / PettingZoo's mpe: position with the old velocity first, then velocity.
        Mpe2 = sys::DENER_INTEGRATION_MPE2,
    }
}
enum_i32! {
    /// `dener_algorithm`: the learner.
    Algorithm {
        /// MADDPG, with the sharing and TD3 options of the config.
        Maddpg = sys::DENER_ALGORITHM_MADDPG,
        /// MAPPO: PPO with centralised value networks (the `ppo_*` fields).
        Mappo = sys::DENER_ALGORITHM_MAPPO,
    }
}
enum_i32! {
    /// `dener_critic_input`.
    CriticInput {
        /// The global state.
        State = sys::DENER_CRITIC_STATE,
        /// Every agent's observation, concatenated.
        Obs = sys::DENER_CRITIC_OBS,
    }
}

/// Builder methods that set one C field each and return the config.
macro_rules! setters {
    ($($field:ident: $ty:ty),* $(,)?) => {$(
        #[doc = concat!("Sets `", stringify!($field), "` (see dener.h).")]
        pub fn $field(mut self, value: $ty) -> Self {
            self.raw.$field = value;
            self
        }
    )*};
}

/// Typed builder methods for the int32_t fields that hold a C enum or a flag.
macro_rules! typed_setters {
    ($($field:ident: $ty:ty => |$v:ident| $conv:expr),* $(,)?) => {$(
        #[doc = concat!("Sets `", stringify!($field), "` (see dener.h).")]
        pub fn $field(mut self, $v: $ty) -> Self {
            self.raw.$field = $conv;
            self
        }
    )*};
}

macro_rules! config_type {
    ($(#[$doc:meta])* $name:ident, $raw:ty, $default_fn:path) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct $name {
            raw: $raw,
        }

        impl $name {
            #[doc = concat!("The library's defaults (`", stringify!($default_fn), "`).")]
            pub fn new() -> Result<Self> {
                crate::check_abi()?;
                // Zeroed, then filled: every field is a number, for which zero is a valid bit
                // pattern (the library overwrites them all).
                let mut raw: $raw = unsafe { std::mem::zeroed() };
                check(unsafe { $default_fn(&mut raw, size_of::<$raw>()) })?;
                Ok($name { raw })
            }

            /// Adopts a C config (its struct_size is kept as it is).
            pub fn from_raw(raw: $raw) -> Self {
                $name { raw }
            }

            /// The C struct.
            pub fn as_raw(&self) -> &$raw {
                &self.raw
            }
        }

        impl Default for $name {
            /// The library's defaults.
            ///
            /// # Panics
            /// If the library refuses them, which happens only when the loaded libdener has
            /// another ABI or does not know this struct's size; use `new()` to get that as an
            /// `Error`.
            fn default() -> Self {
                match $name::new() {
                    Ok(c) => c,
                    Err(e) => panic!("{}::default: {}", stringify!($name), e),
                }
            }
        }

        impl Deref for $name {
            type Target = $raw;
            fn deref(&self) -> &$raw {
                &self.raw
            }
        }

        impl DerefMut for $name {
            fn deref_mut(&mut self) -> &mut $raw {
                &mut self.raw
            }
        }
    };
}

config_type! {
    /// `dener_world_config`: population, arena, bodies, physics, observation, network, reward.
    WorldConfig, sys::dener_world_config, sys::dener_world_config_default
}

impl WorldConfig {
    /// Checks the config without making a world; the error names the first offending field.
    pub fn validate(&self) -> Result<()> {
        check(unsafe { sys::dener_world_config_validate(&self.raw) })
    }

    setters! {
        n_pursuers: i32, n_evaders: i32, n_obstacles: i32, arena_half_size: f64,
        pursuer_radius: f64, pursuer_accel: f64, pursuer_max_speed: f64,
        evader_radius: f64, evader_accel: f64, evader_max_speed: f64, obstacle_radius: f64,
        dt: f64, damping: f64, mass: f64, contact_force: f64, contact_margin: f64,
        episode_length: i32, local_k_obstacles: i32, local_k_agents: i32, sensing_range: f64,
        seed: u64, d_cr: f64, knn_k: i32, hops: i32, np_weights: [f64; 3], bound_cap: f64,
        w_collision: f64, w_capture: f64, w_distance: f64,
    }

    typed_setters! {
        obs_mode: ObsMode => |v| v as i32,
        reward_mode: RewardMode => |v| v as i32,
        protocol: Protocol => |v| v as i32,
        np_semantics: NpSemantics => |v| v as i32,
        bound_form: BoundForm => |v| v as i32,
        capture_mode: CaptureMode => |v| v as i32,
        integration: Integration => |v| v as i32,
    }
}

config_type! {
    /// `dener_vecenv_config`: number of worlds, threads, auto-reset.
    VecEnvConfig, sys::dener_vecenv_config, sys::dener_vecenv_config_default
}

impl VecEnvConfig {
    setters! { n_worlds: i32, n_threads: i32 }
    typed_setters! { auto_reset: bool => |v| v as i32 }
}

config_type! {
    /// `dener_trainer_config`: networks, optimisation, exploration, variants, parallel worlds.
    TrainerConfig, sys::dener_trainer_config, sys::dener_trainer_config_default
}

impl TrainerConfig {
    /// Checks the config without making a trainer; the error names the first offending field.
    pub fn validate(&self) -> Result<()> {
        check(unsafe { sys::dener_trainer_config_validate(&self.raw) })
    }

    setters! {
        hidden: i32, layers: i32, actor_lr: f64, critic_lr: f64, gamma: f64, tau: f64,
        batch_size: i32, update_every: i32, learning_starts: i64, replay_capacity: i64,
        grad_clip: f64, actor_reg: f64, noise_start: f64, noise_end: f64,
        noise_decay_episodes: i64, target_noise: f64, target_noise_clip: f64,
        policy_delay: i32, n_worlds: i32, n_threads: i32, seed: u64,
        ppo_rollout_length: i32, ppo_epochs: i32, ppo_minibatches: i32, ppo_actor_lr: f64,
        ppo_critic_lr: f64, ppo_gamma: f64, ppo_gae_lambda: f64, ppo_clip: f64,
        ppo_entropy_coef: f64, ppo_value_coef: f64, ppo_huber_delta: f64,
        ppo_max_grad_norm: f64, ppo_log_std_init: f64,
    }

    typed_setters! {
        critic_input: CriticInput => |v| v as i32,
        algorithm: Algorithm => |v| v as i32,
        share_pursuers: bool => |v| v as i32,
        twin_critics: bool => |v| v as i32,
        ppo_clip_value: bool => |v| v as i32,
        ppo_value_norm: bool => |v| v as i32,
        ppo_share: bool => |v| v as i32,
    }
}

config_type! {
    /// `dener_run_config`: a run's total episodes, checkpoint interval and evaluation (config
    /// files call the eval_* fields eval.episodes and eval.seed).
    RunConfig, sys::dener_run_config, sys::dener_run_config_default
}

impl RunConfig {
    /// Checks the config; the error names the first offending field.
    pub fn validate(&self) -> Result<()> {
        check(unsafe { sys::dener_run_config_validate(&self.raw) })
    }

    setters! { episodes: i64, checkpoint_every: i64, eval_episodes: i64, eval_seed: u64 }
}
