//! `Policy::evaluate`: the paper's Table II evaluation, by the library (dener_policy_evaluate).
//!
//! Episode k starts from `World::reset(seed + k)`; every agent acts with its deterministic actor
//! on its own observation; per-step distances and network statistics are averaged over each
//! episode's steps, then summarised over episodes (mean, population standard deviation). The
//! numbers are those `dener eval` prints, to the last bit.
use crate::config::WorldConfig;
use crate::error::{check, Result};
use crate::policy::Policy;
use crate::sys;
use std::any::Any;
use std::ffi::c_void;
use std::mem::size_of;
use std::ops::ControlFlow;
use std::panic::{self, AssertUnwindSafe};

/// `dener_eval_episode`: one evaluation episode (distances in metres averaged over its steps,
/// contacts summed, network statistics averaged).
pub type EvalEpisode = sys::dener_eval_episode;

/// `dener_eval_report`: means and standard deviations over episodes, capture rate, seconds.
pub type EvalSummary = sys::dener_eval_report;

/// What to evaluate: `episodes` episodes (1 ..= 100,000,000) from `seed` (episode k from
/// seed + k), in `world` (whose observation layout must be the policy's) or, when `None`, in the
/// world config the policy was trained in. The default is dener_eval_config_default's: 100
/// episodes from seed 12345, in the policy's own world.
#[derive(Clone, Copy, Debug)]
pub struct EvalOptions<'a> {
    pub episodes: u64,
    pub seed: u64,
    pub world: Option<&'a WorldConfig>,
}

impl Default for EvalOptions<'_> {
    fn default() -> Self {
        EvalOptions { episodes: 100, seed: 12345, world: None }
    }
}

/// The result of [`Policy::evaluate`]: the summary and one row per episode (row k: the episode
/// from seed + k).
#[derive(Clone, Debug, PartialEq)]
pub struct EvalReport {
    pub summary: EvalSummary,
    pub episodes: Vec<EvalEpisode>,
}

/// The largest episode count dener.h allows.
const MAX_EPISODES: u64 = 100_000_000;

impl Policy {
    /// Evaluates the policy (see the module's documentation). Errors are the library's:
    /// `DENER_ERR_INVALID_ARGUMENT` for an episode count out of range or a world whose
    /// observation layout differs from the policy's (the message says what differs).
    pub fn evaluate(&mut self, opts: &EvalOptions) -> Result<EvalReport> {
        self.evaluate_with(opts, |_, _| ControlFlow::Continue(()))
    }

    /// The same, calling `progress(episode, episodes)` before every episode;
    /// `ControlFlow::Break(())` stops the evaluation, which then fails with `DENER_ERR_STATE`. A
    /// panic in the closure stops it too, and is resumed here after the C call has returned.
    pub fn evaluate_with<F>(&mut self, opts: &EvalOptions, progress: F) -> Result<EvalReport>
    where
        F: FnMut(u64, u64) -> ControlFlow<()>,
    {
        let mut cfg = sys::dener_eval_config::default();
        check(unsafe { sys::dener_eval_config_default(&mut cfg, size_of::<sys::dener_eval_config>()) })?;
        // Counts past i64::MAX become i64::MAX, which the library rejects with its own message.
        cfg.episodes = if opts.episodes > i64::MAX as u64 { i64::MAX } else { opts.episodes as i64 };
        cfg.seed = opts.seed;
        let mut summary = EvalSummary { struct_size: size_of::<EvalSummary>() as u32, ..Default::default() };
        // Rows only for a count the library accepts: it rejects the others before writing any.
        let n = if (1..=MAX_EPISODES).contains(&opts.episodes) { opts.episodes as usize } else { 0 };
        let mut rows = vec![EvalEpisode::default(); n];
        let rows_ptr = if n == 0 { std::ptr::null_mut() } else { rows.as_mut_ptr() };
        let world = opts.world.map_or(std::ptr::null(), |w| w.as_raw() as *const sys::dener_world_config);
        let mut state = ProgressState { progress, panic: None };
        let status = unsafe {
            sys::dener_policy_evaluate(
                self.as_ptr(),
                world,
                &cfg,
                &mut summary,
                rows_ptr,
                rows.len(),
                Some(trampoline::<F>),
                &mut state as *mut ProgressState<F> as *mut c_void,
            )
        };
        // Read the message before anything else can call into the library.
        let result = check(status);
        if let Some(payload) = state.panic {
            panic::resume_unwind(payload);
        }
        result.map(|()| EvalReport { summary, episodes: rows })
    }
}

struct ProgressState<F> {
    progress: F,
    panic: Option<Box<dyn Any + Send + 'static>>,
}

/// The C callback: runs the closure, never lets a panic cross into C.
unsafe extern "C" fn trampoline<F>(episode: i64, episodes: i64, user: *mut c_void) -> i32
where
    F: FnMut(u64, u64) -> ControlFlow<()>,
{
    let outcome = panic::catch_unwind(AssertUnwindSafe(|| {
        let state = &mut *(user as *mut ProgressState<F>);
        if state.panic.is_some() {
            return 1;
        }
        match (state.progress)(episode.max(0) as u64, episodes.max(0) as u64) {
            ControlFlow::Continue(()) => 0,
            ControlFlow::Break(()) => 1,
        }
    }));
    match outcome {
        Ok(stop) => stop,
        Err(payload) => {
            (*(user as *mut ProgressState<F>)).panic = Some(payload);
            1
        }
    }
}
