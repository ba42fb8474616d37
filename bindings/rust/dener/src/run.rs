//! `Run`: a training run in a directory, by the library (dener_run_*), as `dener train` makes it:
//! config.toml, run.json, metrics.csv, checkpoints, the policy and eval.json, crash-safe; a run
//! continued with [`Run::open`] goes on exactly as if it had not stopped.
use crate::config::{RunConfig, TrainerConfig, WorldConfig};
use crate::error::{check, Error, Result};
use crate::eval::EvalSummary;
use crate::trainer::{trampoline, CallbackState, EpisodeMetrics, Progress};
use crate::{c_path, sys};
use std::ffi::{c_void, CStr, CString};
use std::mem::size_of;
use std::ops::ControlFlow;
use std::panic;
use std::path::{Path, PathBuf};
use std::ptr::NonNull;

/// `dener_run_info`: where a run is.
#[derive(Clone, Debug, PartialEq)]
pub struct RunInfo {
    /// The directory as given to create or open.
    pub dir: PathBuf,
    /// Finished episodes.
    pub episodes: i64,
    /// Episodes when the handle was made (0 after create, the checkpoint's after open).
    pub start_episode: i64,
    /// Rows metrics.csv holds (after open: those of the checkpoint's episodes it keeps).
    pub metrics_rows: i64,
    /// Episodes of checkpoint.safetensors; -1 before the first.
    pub checkpoint_episode: i64,
    /// The newest checkpoint this handle wrote: `Some(true)` with the replay buffer.
    pub checkpoint_replay: Option<bool>,
    /// The last `train` stopped because its closure asked.
    pub stopped: bool,
    /// The run's training wall time over all sessions.
    pub elapsed_seconds: f64,
    /// Wall time of the newest checkpoint this handle wrote.
    pub checkpoint_seconds: f64,
    /// Where this handle's training time went, in seconds over its `train` calls (0 after
    /// create or open); the `time_*` phases do not overlap, so their sum is at most the
    /// handle's share of `elapsed_seconds`. This one: the actors choosing the actions.
    pub time_act_seconds: f64,
    /// The worlds' steps, the critics' global state, resetting the worlds.
    pub time_env_seconds: f64,
    /// Storing the transitions in the replay buffer.
    pub time_store_seconds: f64,
    /// Update rounds.
    pub time_update_seconds: f64,
    /// Episode bookkeeping, the `train` closure included.
    pub time_episode_seconds: f64,
    /// Writing every checkpoint.
    pub time_checkpoint_seconds: f64,
    /// Appending and flushing metrics.csv's rows.
    pub time_logging_seconds: f64,
}

/// A run directory's handle (destroyed on drop; the files stay). `Send`, not `Sync`.
#[derive(Debug)]
pub struct Run {
    raw: NonNull<sys::dener_run>,
    trainer: NonNull<sys::dener_trainer>, // borrowed from the run
}

// Safety: as for Trainer (a distinct handle may move between threads; !Sync keeps one at a time).
unsafe impl Send for Run {}

fn c_note(note: Option<&str>) -> Result<Option<CString>> {
    note.map(|n| {
        CString::new(n)
            .map_err(|_| Error::new(sys::DENER_ERR_INVALID_ARGUMENT, "note_json contains a NUL byte"))
    })
    .transpose()
}

fn note_ptr(note: &Option<CString>) -> *const std::os::raw::c_char {
    note.as_ref().map_or(std::ptr::null(), |n| n.as_ptr())
}

impl Run {
    /// A new run in `dir` (made if needed); `note_json`, a JSON object whose keys run.json gets.
    /// A directory that already holds a run is `DENER_ERR_STATE`.
    pub fn create(
        dir: impl AsRef<Path>,
        world: &WorldConfig,
        trainer: &TrainerConfig,
        cfg: &RunConfig,
        note_json: Option<&str>,
    ) -> Result<Run> {
        crate::check_abi()?;
        let dir = c_path(dir.as_ref())?;
        let note = c_note(note_json)?;
        let mut raw = std::ptr::null_mut();
        check(unsafe {
            sys::dener_run_create(
                dir.as_ptr(),
                world.as_raw(),
                trainer.as_raw(),
                cfg.as_raw(),
                note_ptr(&note),
                &mut raw,
            )
        })?;
        Run::adopt(raw)
    }

    /// The run in `dir`, to continue from its checkpoint; `cfg` `None`: the run config run.json
    /// records. Opening writes nothing until [`train`](Run::train).
    pub fn open(dir: impl AsRef<Path>, cfg: Option<&RunConfig>, note_json: Option<&str>) -> Result<Run> {
        crate::check_abi()?;
        let dir = c_path(dir.as_ref())?;
        let note = c_note(note_json)?;
        let cfg = cfg.map_or(std::ptr::null(), |c| c.as_raw() as *const sys::dener_run_config);
        let mut raw = std::ptr::null_mut();
        check(unsafe { sys::dener_run_open(dir.as_ptr(), cfg, note_ptr(&note), &mut raw) })?;
        Run::adopt(raw)
    }

    fn adopt(raw: *mut sys::dener_run) -> Result<Run> {
        let raw = NonNull::new(raw).expect("dener_run_create/open returned DENER_OK and NULL");
        let mut trainer = std::ptr::null_mut();
        let status = unsafe { sys::dener_run_trainer_get(raw.as_ptr(), &mut trainer) };
        if let Err(e) = check(status) {
            unsafe { sys::dener_run_destroy(raw.as_ptr()) };
            return Err(e);
        }
        Ok(Run { raw, trainer: NonNull::new(trainer).expect("dener_run_trainer_get returned DENER_OK and NULL") })
    }

    /// Trains until `until` episodes of the run have finished (`None`: the run config's
    /// episodes), checkpointing on the way, then writes the final checkpoint and the policy.
    /// `on_episode` sees every finished episode (its row already in metrics.csv;
    /// elapsed_seconds is the run's); `ControlFlow::Break(())` stops after that step's episodes
    /// and the final files are written all the same (`info().stopped`). A panic in the closure
    /// stops training too and is resumed here after the C call has returned.
    pub fn train<F>(&mut self, until: Option<u64>, on_episode: F) -> Result<RunInfo>
    where
        F: FnMut(&EpisodeMetrics) -> ControlFlow<()>,
    {
        let mut state = CallbackState { on_episode, stopped: false, panic: None };
        let until = match until {
            None => 0,
            Some(n) if n > i64::MAX as u64 => i64::MAX,
            Some(n) => n as i64,
        };
        let status = unsafe {
            sys::dener_run_train(
                self.raw.as_ptr(),
                until,
                Some(trampoline::<F>),
                &mut state as *mut CallbackState<F> as *mut c_void,
            )
        };
        // Read the message before anything else can call into the library.
        let result = check(status);
        if let Some(payload) = state.panic {
            panic::resume_unwind(payload);
        }
        result?;
        self.info()
    }

    /// Evaluates policy.safetensors and writes eval.json: `episodes` episodes from `seed`, or,
    /// for `None`, the run config's eval_episodes and eval_seed.
    pub fn evaluate(&mut self, episodes_and_seed: Option<(u64, u64)>) -> Result<EvalSummary> {
        let mut cfg = sys::dener_eval_config::default();
        let cfg_ptr = match episodes_and_seed {
            None => std::ptr::null(),
            Some((episodes, seed)) => {
                check(unsafe {
                    sys::dener_eval_config_default(&mut cfg, size_of::<sys::dener_eval_config>())
                })?;
                cfg.episodes = if episodes > i64::MAX as u64 { i64::MAX } else { episodes as i64 };
                cfg.seed = seed;
                &cfg as *const sys::dener_eval_config
            }
        };
        let mut summary = EvalSummary { struct_size: size_of::<EvalSummary>() as u32, ..Default::default() };
        check(unsafe {
            sys::dener_run_evaluate(self.raw.as_ptr(), cfg_ptr, &mut summary, None, std::ptr::null_mut())
        })?;
        Ok(summary)
    }

    /// The run's state.
    pub fn info(&self) -> Result<RunInfo> {
        let mut i: sys::dener_run_info = unsafe { std::mem::zeroed() };
        i.struct_size = size_of::<sys::dener_run_info>() as u32;
        check(unsafe { sys::dener_run_info_get(self.raw.as_ptr(), &mut i) })?;
        let dir = if i.dir.is_null() { "" } else { unsafe { CStr::from_ptr(i.dir) }.to_str().unwrap_or("") };
        Ok(RunInfo {
            dir: PathBuf::from(dir),
            episodes: i.episodes,
            start_episode: i.start_episode,
            metrics_rows: i.metrics_rows,
            checkpoint_episode: i.checkpoint_episode,
            checkpoint_replay: if i.checkpoint_replay < 0 { None } else { Some(i.checkpoint_replay != 0) },
            stopped: i.stopped != 0,
            elapsed_seconds: i.elapsed_seconds,
            checkpoint_seconds: i.checkpoint_seconds,
            time_act_seconds: i.time_act_seconds,
            time_env_seconds: i.time_env_seconds,
            time_store_seconds: i.time_store_seconds,
            time_update_seconds: i.time_update_seconds,
            time_episode_seconds: i.time_episode_seconds,
            time_checkpoint_seconds: i.time_checkpoint_seconds,
            time_logging_seconds: i.time_logging_seconds,
        })
    }

    /// The run config it trains with.
    pub fn config(&self) -> Result<RunConfig> {
        let mut c = RunConfig::new()?;
        check(unsafe { sys::dener_run_config_get(self.raw.as_ptr(), &mut *c) })?;
        Ok(c)
    }

    /// The world and trainer configs of its trainer (the checkpoint's after open).
    pub fn configs(&self) -> Result<(WorldConfig, TrainerConfig)> {
        let mut w = WorldConfig::new()?;
        let mut t = TrainerConfig::new()?;
        check(unsafe { sys::dener_trainer_config_get(self.trainer.as_ptr(), &mut *w, &mut *t) })?;
        Ok((w, t))
    }

    /// Its trainer's counters.
    pub fn progress(&self) -> Result<Progress> {
        let mut p = Progress::default();
        check(unsafe {
            sys::dener_trainer_progress_get(
                self.trainer.as_ptr(),
                &mut p.episodes,
                &mut p.env_steps,
                &mut p.update_rounds,
            )
        })?;
        Ok(p)
    }

    /// The C handle (still owned by this Run).
    pub fn as_ptr(&self) -> *mut sys::dener_run {
        self.raw.as_ptr()
    }
}

impl Drop for Run {
    fn drop(&mut self) {
        unsafe { sys::dener_run_destroy(self.raw.as_ptr()) }
    }
}
