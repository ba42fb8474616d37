//! Safe Rust API of dener over its C ABI (`dener/dener.h`, through the `dener-sys` crate).
//!
//! dener simulates N pursuer drones chasing a faster evader in a 2-D particle world (the physics
//! of MPE's simple_tag), builds the pursuers' communication network (coverage range or k nearest
//! neighbours), computes the DeNeR networking reward, and trains pursuers and evader with MADDPG.
//!
//! - [`World`], [`VecEnv`], [`Trainer`], [`Policy`], [`Deploy`], [`Run`] (and, with the `render`
//!   feature, the [`render`] module) own their C handles and free them on drop.
//! - Every failing call returns [`Error`], which carries the C status and dener_last_error()'s
//!   message.
//! - Configs start from the library's defaults (`*_config_default`): `WorldConfig::new()?` or
//!   `WorldConfig::default()`; set fields with the builder methods or directly
//!   (`cfg.n_pursuers = 10`, through `DerefMut` to the C struct, whose fields dener.h documents).
//! - Bulk data goes through slices, row-major like the C API (`actions`: `[n_agents][2]`,
//!   observations: `[n_agents][obs_stride]`), so nothing is copied on the way.
//! - Threads: the owning types are `Send` (the C ABI allows distinct handles on distinct threads)
//!   but not `Sync` (one handle is used by one thread at a time). A world borrowed from a
//!   `VecEnv` ([`WorldView`], [`WorldMut`]) is neither: it cannot leave the thread or outlive
//!   its `VecEnv`.
//! - The first constructor call checks that the loaded libdener has the ABI this crate was
//!   written for ([`check_abi`]) and refuses to go on otherwise.
//!
//! ```
//! use dener::{World, WorldConfig};
//!
//! # fn main() -> Result<(), dener::Error> {
//! let cfg = WorldConfig::new()?.n_pursuers(4).n_obstacles(1).seed(7);
//! let mut world = World::new(&cfg)?;
//! let n = world.dims().n_agents;
//! world.step(&vec![0.5; 2 * n])?;
//! let rewards = world.rewards_vec()?;
//! assert_eq!(rewards.len(), n);
//! # Ok(())
//! # }
//! ```
//!
//! The borrow rules carry the C ABI's thread rules: a `World` is not `Sync`, and a world
//! borrowed from a `VecEnv` cannot be sent to another thread.
//!
//! ```compile_fail,E0277
//! fn shared<T: Sync>() {}
//! shared::<dener::World>();
//! ```
//!
//! ```compile_fail,E0277
//! fn sent<T: Send>(_: T) {}
//! fn leak(env: &dener::VecEnv) {
//!     sent(env.world(0).unwrap());
//! }
//! ```
//!
//! ```compile_fail,E0515
//! // A borrowed world cannot outlive its VecEnv...
//! fn escape(cfg: &dener::WorldConfig) -> dener::WorldView<'static> {
//!     let env = dener::VecEnv::new(cfg, &dener::VecEnvConfig::default()).unwrap();
//!     env.world(0).unwrap()
//! }
//! ```
//!
//! ```compile_fail,E0502
//! // ... nor be used while the VecEnv steps.
//! fn overlap(env: &mut dener::VecEnv, actions: &[f64]) {
//!     let view = env.world(0).unwrap();
//!     env.step(actions, dener::StepOutputs::default()).unwrap();
//!     view.info().unwrap();
//! }
//! ```
//!
//! ```compile_fail,E0499
//! // A deployment controller holds its policy exclusively while it exists.
//! fn twice(policy: &mut dener::Policy, cfg: &dener::DeployConfig, obs: &[f64]) {
//!     let mut deploy = dener::Deploy::new(policy, cfg).unwrap();
//!     policy.act(0, obs).unwrap();
//!     deploy.takeoff().unwrap();
//! }
//! ```

mod config;
mod deploy;
mod error;
mod eval;
mod policy;
mod run;
mod trainer;
mod vecenv;
mod world;

#[cfg(feature = "render")]
pub mod render;

pub use config::{
    Algorithm, BoundForm, CaptureMode, CriticInput, Integration, NpSemantics, ObsMode, Protocol, RewardMode,
    RunConfig, TrainerConfig, VecEnvConfig, WorldConfig,
};
pub use deploy::{Deploy, DeployConfig, DeployMode, DeployStatus, Pose, Setpoint};
pub use error::{Error, Result};
pub use eval::{EvalEpisode, EvalOptions, EvalReport, EvalSummary};
pub use policy::Policy;
pub use run::{Run, RunInfo};
pub use trainer::{EpisodeMetrics, Progress, Trainer};
pub use vecenv::{StepOutputs, VecEnv};
pub use world::{Dims, Neighbours, NetworkStats, State, StepMetrics, World, WorldInfo, WorldMut, WorldView};

/// The raw C declarations this crate is built on.
pub use dener_sys as sys;

use std::ffi::{CStr, CString};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

/// Per-agent reward terms, in the order of the reward-term buffers (`DENER_TERM_*`).
pub const TERM_NAMES: [&str; sys::DENER_TERM_COUNT_USIZE] =
    ["bound", "collision", "capture", "distance", "network"];

/// The loaded libdener's version, e.g. "0.2.0".
pub fn version() -> String {
    let v = unsafe { sys::dener_version() };
    if v.is_null() {
        return String::new();
    }
    unsafe { CStr::from_ptr(v) }.to_string_lossy().into_owned()
}

/// The loaded libdener's ABI major.
pub fn abi_version() -> i32 {
    unsafe { sys::dener_abi_version() }
}

static ABI_CHECKED: AtomicBool = AtomicBool::new(false);

/// `Ok` if the loaded libdener has the ABI this crate was written for
/// (`dener_sys::DENER_ABI_VERSION`), else an error with status `DENER_ERR_STATE` naming both.
/// Every constructor calls it (the library is asked once per process).
pub fn check_abi() -> Result<()> {
    if ABI_CHECKED.load(Ordering::Relaxed) {
        return Ok(());
    }
    check_abi_for(sys::DENER_ABI_VERSION)?;
    ABI_CHECKED.store(true, Ordering::Relaxed);
    Ok(())
}

/// [`check_abi`] against an ABI of the caller's choice; it exists so that the refusal can be
/// exercised without a second library.
pub fn check_abi_for(expected: i32) -> Result<()> {
    let actual = abi_version();
    if actual == expected {
        Ok(())
    } else {
        Err(Error::new(
            sys::DENER_ERR_STATE,
            format!(
                "libdener {} has ABI version {}, but this binding was written for ABI version {}",
                version(),
                actual,
                expected
            ),
        ))
    }
}

// ---------------------------------------------------------------------------------------------
// Helpers shared by the modules
// ---------------------------------------------------------------------------------------------

/// An optional output slice as the C API's (pointer or NULL, count).
pub(crate) fn opt_mut(s: Option<&mut [f64]>) -> (*mut f64, usize) {
    match s {
        Some(s) => (s.as_mut_ptr(), s.len()),
        None => (std::ptr::null_mut(), 0),
    }
}

/// An optional input slice as the C API's (pointer or NULL, count).
pub(crate) fn opt_ref(s: Option<&[f64]>) -> (*const f64, usize) {
    match s {
        Some(s) => (s.as_ptr(), s.len()),
        None => (std::ptr::null(), 0),
    }
}

/// An index for an int32_t parameter. Indices past i32::MAX are out of range for every handle
/// (the library allows at most 20,000 agents and 65,536 worlds), so they become i32::MAX and
/// the library rejects them with its own message.
pub(crate) fn index(i: usize) -> i32 {
    if i > i32::MAX as usize {
        i32::MAX
    } else {
        i as i32
    }
}

/// A count the library reported (never negative) as usize.
pub(crate) fn count(n: impl Into<i64>) -> usize {
    let n = n.into();
    if n < 0 {
        0
    } else {
        n as usize
    }
}

/// A path as the NUL-terminated bytes the C API takes.
pub(crate) fn c_path(path: &Path) -> Result<CString> {
    #[cfg(unix)]
    let bytes = {
        use std::os::unix::ffi::OsStrExt;
        path.as_os_str().as_bytes().to_vec()
    };
    #[cfg(not(unix))]
    let bytes = match path.to_str() {
        Some(s) => s.as_bytes().to_vec(),
        None => {
            return Err(Error::new(
                sys::DENER_ERR_INVALID_ARGUMENT,
                format!("path {:?} is not valid Unicode", path),
            ))
        }
    };
    CString::new(bytes).map_err(|_| {
        Error::new(sys::DENER_ERR_INVALID_ARGUMENT, format!("path {:?} contains a NUL byte", path))
    })
}
