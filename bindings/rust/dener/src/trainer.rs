//! `Trainer`: MADDPG with a learning evader; `train` calls a Rust closure after every episode.
use crate::config::{TrainerConfig, WorldConfig};
use crate::error::{check, Result};
use crate::world::Dims;
use crate::{c_path, count, sys};
use std::any::Any;
use std::ffi::c_void;
use std::mem::size_of;
use std::ops::ControlFlow;
use std::panic::{self, AssertUnwindSafe};
use std::path::Path;
use std::ptr::NonNull;

/// `dener_episode_metrics`: one finished episode of one world, given to the train closure.
pub type EpisodeMetrics = sys::dener_episode_metrics;

/// Counters of a trainer.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Progress {
    /// Finished episodes (all worlds).
    pub episodes: i64,
    /// Stored transitions.
    pub env_steps: i64,
    pub update_rounds: i64,
}

/// A MADDPG trainer (owns its dener_trainer; destroyed on drop). `Send`, not `Sync`.
#[derive(Debug)]
pub struct Trainer {
    raw: NonNull<sys::dener_trainer>,
    dims: Dims,
}

// Safety: as for World (a distinct handle may move between threads; !Sync keeps one at a time).
unsafe impl Send for Trainer {}

impl Trainer {
    /// A new trainer (networks initialised from `trainer_cfg.seed`).
    pub fn new(world_cfg: &WorldConfig, trainer_cfg: &TrainerConfig) -> Result<Trainer> {
        crate::check_abi()?;
        let mut raw = std::ptr::null_mut();
        check(unsafe { sys::dener_trainer_create(world_cfg.as_raw(), trainer_cfg.as_raw(), &mut raw) })?;
        Trainer::adopt(raw)
    }

    /// A trainer from a checkpoint ([`save`](Trainer::save)): training continues exactly where
    /// it stopped.
    pub fn load(path: impl AsRef<Path>) -> Result<Trainer> {
        crate::check_abi()?;
        let path = c_path(path.as_ref())?;
        let mut raw = std::ptr::null_mut();
        check(unsafe { sys::dener_trainer_load(path.as_ptr(), &mut raw) })?;
        Trainer::adopt(raw)
    }

    fn adopt(raw: *mut sys::dener_trainer) -> Result<Trainer> {
        let raw = NonNull::new(raw).expect("dener_trainer_create/load returned DENER_OK and NULL");
        let mut t = Trainer { raw, dims: Dims::from_info(&Default::default()) };
        // Sizes for act's buffers: those of a world made from the trainer's world config.
        let (world_cfg, _) = t.configs()?;
        let world = crate::World::new(&world_cfg)?;
        t.dims = *world.dims();
        Ok(t)
    }

    /// The sizes of the trainer's worlds.
    pub fn dims(&self) -> &Dims {
        &self.dims
    }

    /// Trains until at least `episodes` (> 0) more episodes have finished over all worlds
    /// (episodes finish n_worlds at a time, so the count can overshoot to the next multiple).
    ///
    /// `on_episode` is called after every finished episode; `ControlFlow::Break(())` stops
    /// training once every episode of that step has been reported (the closure is not called
    /// again after it breaks). A panic in the closure stops training too, and is resumed here
    /// after the C call has returned (it never unwinds through the library); the trainer stays
    /// usable.
    pub fn train<F>(&mut self, episodes: u64, on_episode: F) -> Result<()>
    where
        F: FnMut(&EpisodeMetrics) -> ControlFlow<()>,
    {
        let mut state = CallbackState { on_episode, stopped: false, panic: None };
        let episodes = if episodes > i64::MAX as u64 { i64::MAX } else { episodes as i64 };
        let status = unsafe {
            sys::dener_trainer_train(
                self.raw.as_ptr(),
                episodes,
                Some(trampoline::<F>),
                &mut state as *mut CallbackState<F> as *mut c_void,
            )
        };
        // Read the message before anything else can call into the library.
        let result = check(status);
        if let Some(payload) = state.panic {
            panic::resume_unwind(payload);
        }
        result
    }

    /// Finished episodes, stored transitions, update rounds.
    pub fn progress(&self) -> Result<Progress> {
        let mut p = Progress::default();
        check(unsafe {
            sys::dener_trainer_progress_get(
                self.raw.as_ptr(),
                &mut p.episodes,
                &mut p.env_steps,
                &mut p.update_rounds,
            )
        })?;
        Ok(p)
    }

    /// Actions of every agent for the observations of one world: `obs` `[n_agents][obs_stride]`,
    /// `actions` `[n_agents][2]`. `explore`: add the current exploration noise.
    pub fn act(&mut self, obs: &[f64], actions: &mut [f64], explore: bool) -> Result<()> {
        check(unsafe {
            sys::dener_trainer_act(
                self.raw.as_ptr(),
                obs.as_ptr(),
                obs.len(),
                actions.as_mut_ptr(),
                actions.len(),
                explore as i32,
            )
        })
    }

    /// Copies of the world and trainer configs the trainer runs with.
    pub fn configs(&self) -> Result<(WorldConfig, TrainerConfig)> {
        let mut w = WorldConfig::new()?;
        let mut t = TrainerConfig::new()?;
        check(unsafe { sys::dener_trainer_config_get(self.raw.as_ptr(), &mut *w, &mut *t) })?;
        Ok((w, t))
    }

    /// Writes a checkpoint (atomic: temp file, fsync, rename). Without the replay buffer a
    /// resumed run refills it and is no longer bit-identical.
    pub fn save(&self, path: impl AsRef<Path>, include_replay: bool) -> Result<()> {
        let path = c_path(path.as_ref())?;
        check(unsafe { sys::dener_trainer_save(self.raw.as_ptr(), path.as_ptr(), include_replay as i32) })
    }

    /// Writes the actors (and the world config) as a policy file, for [`Policy::load`](crate::Policy::load).
    pub fn export_policy(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = c_path(path.as_ref())?;
        check(unsafe { sys::dener_trainer_export_policy(self.raw.as_ptr(), path.as_ptr()) })
    }

    /// The C handle (still owned by this Trainer).
    pub fn as_ptr(&self) -> *mut sys::dener_trainer {
        self.raw.as_ptr()
    }
}

impl Drop for Trainer {
    fn drop(&mut self) {
        unsafe { sys::dener_trainer_destroy(self.raw.as_ptr()) }
    }
}

/// What the episode callback's `user` points to (shared with `Run::train`).
pub(crate) struct CallbackState<F> {
    pub(crate) on_episode: F,
    pub(crate) stopped: bool,
    pub(crate) panic: Option<Box<dyn Any + Send + 'static>>,
}

/// The C callback: runs the closure, never lets a panic cross into C.
pub(crate) unsafe extern "C" fn trampoline<F>(
    metrics: *const sys::dener_episode_metrics,
    user: *mut c_void,
) -> i32
where
    F: FnMut(&EpisodeMetrics) -> ControlFlow<()>,
{
    // Nothing in here may unwind: every step that could panic runs inside catch_unwind.
    let outcome = panic::catch_unwind(AssertUnwindSafe(|| {
        let state = &mut *(user as *mut CallbackState<F>);
        if state.stopped || metrics.is_null() {
            return 1;
        }
        let m = read_metrics(metrics);
        match (state.on_episode)(&m) {
            ControlFlow::Continue(()) => 0,
            ControlFlow::Break(()) => {
                state.stopped = true;
                1
            }
        }
    }));
    match outcome {
        Ok(stop) => stop,
        Err(payload) => {
            let state = &mut *(user as *mut CallbackState<F>);
            state.stopped = true;
            state.panic = Some(payload);
            1
        }
    }
}

/// A copy of the library's metrics. A library older than this crate may pass a smaller struct
/// (fields are only appended): copy what its struct_size covers and leave the rest zero.
unsafe fn read_metrics(p: *const sys::dener_episode_metrics) -> EpisodeMetrics {
    let mut m = EpisodeMetrics::default();
    let n = count((*p).struct_size).min(size_of::<EpisodeMetrics>());
    std::ptr::copy_nonoverlapping(p as *const u8, &mut m as *mut EpisodeMetrics as *mut u8, n);
    m.struct_size = size_of::<EpisodeMetrics>() as u32;
    m
}
