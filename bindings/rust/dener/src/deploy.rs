//! `Deploy`: the deployment controller (dener_deploy_*), exported pursuers flying real drones
//! without DDS. It borrows its [`Policy`] exclusively, as dener.h requires ("the policy must
//! outlive the controller and must not be used elsewhere while the controller ticks").
use crate::error::{check, Result};
use crate::policy::Policy;
use crate::{count, index, sys};
use std::marker::PhantomData;
use std::mem::size_of;
use std::ops::{Deref, DerefMut};
use std::ptr::NonNull;

/// `dener_deploy_pose`: a drone's pose with its time stamp (seconds, metres, radians).
pub type Pose = sys::dener_deploy_pose;
/// `dener_deploy_setpoint`: one pursuer's setpoint of a tick.
pub type Setpoint = sys::dener_deploy_setpoint;
/// `dener_deploy_status`: counters and the number of pursuers in each mode.
pub type DeployStatus = sys::dener_deploy_status;

/// `dener_deploy_mode` of a pursuer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(i32)]
pub enum DeployMode {
    Waiting = sys::DENER_DEPLOY_WAITING,
    Takeoff = sys::DENER_DEPLOY_TAKEOFF,
    Chase = sys::DENER_DEPLOY_CHASE,
    Hold = sys::DENER_DEPLOY_HOLD,
    Land = sys::DENER_DEPLOY_LAND,
    Landed = sys::DENER_DEPLOY_LANDED,
    Estop = sys::DENER_DEPLOY_ESTOP,
}

impl DeployMode {
    /// The mode of a C value (e.g. `Setpoint::mode`), None for an unknown one.
    pub fn from_raw(mode: i32) -> Option<DeployMode> {
        Some(match mode {
            sys::DENER_DEPLOY_WAITING => DeployMode::Waiting,
            sys::DENER_DEPLOY_TAKEOFF => DeployMode::Takeoff,
            sys::DENER_DEPLOY_CHASE => DeployMode::Chase,
            sys::DENER_DEPLOY_HOLD => DeployMode::Hold,
            sys::DENER_DEPLOY_LAND => DeployMode::Land,
            sys::DENER_DEPLOY_LANDED => DeployMode::Landed,
            sys::DENER_DEPLOY_ESTOP => DeployMode::Estop,
            _ => return None,
        })
    }
}

/// `dener_deploy_config` from `dener_deploy_config_default` (for a policy:
/// `dener_policy_deploy_config_get`, whose arena sets the default geofence), with builder
/// methods; `DerefMut` reaches every C field.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DeployConfig {
    raw: sys::dener_deploy_config,
}

macro_rules! setters {
    ($($field:ident: $ty:ty),* $(,)?) => {$(
        #[doc = concat!("Sets `", stringify!($field), "` (see dener.h).")]
        pub fn $field(mut self, value: $ty) -> Self {
            self.raw.$field = value;
            self
        }
    )*};
}

impl DeployConfig {
    /// The defaults for `policy` (its arena sets the fence: `dener_policy_deploy_config_get`;
    /// None: `dener_deploy_config_default`, a fence for arena half size 1).
    pub fn new(policy: Option<&Policy>) -> Result<DeployConfig> {
        crate::check_abi()?;
        // Numbers only: zero is a valid bit pattern, and the library sets every field.
        let mut raw: sys::dener_deploy_config = unsafe { std::mem::zeroed() };
        let size = size_of::<sys::dener_deploy_config>();
        check(match policy {
            None => unsafe { sys::dener_deploy_config_default(&mut raw, size) },
            Some(p) => {
                raw.struct_size = size as u32;
                unsafe { sys::dener_policy_deploy_config_get(p.as_ptr(), &mut raw) }
            }
        })?;
        Ok(DeployConfig { raw })
    }

    setters! {
        rate_hz: f64, altitude: f64, world_scale: f64, fence_min: [f64; 3], fence_max: [f64; 3],
        max_step: f64, stale_hold_s: f64, stale_land_s: f64, takeoff_speed: f64, land_speed: f64,
        pose_margin: f64, horizon_steps: i32, max_pose_lead_s: f64, max_pose_speed: f64,
        max_tracking_error: f64, tracking_timeout_s: f64, landed_z: f64,
    }
}

impl Deref for DeployConfig {
    type Target = sys::dener_deploy_config;
    fn deref(&self) -> &sys::dener_deploy_config {
        &self.raw
    }
}

impl DerefMut for DeployConfig {
    fn deref_mut(&mut self) -> &mut sys::dener_deploy_config {
        &mut self.raw
    }
}

/// A deployment controller (owns its dener_deploy; destroyed on drop) over a policy it borrows
/// exclusively for its whole life. `Send` like its policy, not `Sync`.
#[derive(Debug)]
pub struct Deploy<'p> {
    raw: NonNull<sys::dener_deploy>,
    counts: (usize, usize, usize),
    _policy: PhantomData<&'p mut Policy>,
}

// Safety: the controller and its exclusively borrowed policy move together; dener.h allows
// distinct handles on distinct threads, one thread at a time (kept by !Sync).
unsafe impl Send for Deploy<'_> {}

impl<'p> Deploy<'p> {
    /// A controller for `policy`; every pursuer starts WAITING.
    pub fn new(policy: &'p mut Policy, cfg: &DeployConfig) -> Result<Deploy<'p>> {
        crate::check_abi()?;
        let mut raw = std::ptr::null_mut();
        check(unsafe { sys::dener_deploy_create(policy.as_ptr(), &cfg.raw, &mut raw) })?;
        let raw = NonNull::new(raw).expect("dener_deploy_create returned DENER_OK and NULL");
        let mut d = Deploy { raw, counts: (0, 0, 0), _policy: PhantomData };
        let (mut p, mut e, mut o) = (0i32, 0i32, 0i32);
        check(unsafe { sys::dener_deploy_counts_get(d.raw.as_ptr(), &mut p, &mut e, &mut o) })?;
        d.counts = (count(p), count(e), count(o));
        Ok(d)
    }

    /// (pursuers, evaders, obstacles) the controller expects; drones are pursuers, then evaders.
    pub fn counts(&self) -> (usize, usize, usize) {
        self.counts
    }

    /// The latest pose of drone `drone`. Rejected poses (bad index, NaN/Inf, outside the fence
    /// by more than pose_margin, time going backwards) are errors and are counted.
    pub fn set_pose(&mut self, drone: usize, pose: &Pose) -> Result<()> {
        check(unsafe { sys::dener_deploy_pose_set(self.raw.as_ptr(), index(drone), pose) })
    }

    /// Obstacle positions, `[n_obstacles][2]` metres.
    pub fn set_obstacles(&mut self, xy: &[f64]) -> Result<()> {
        check(unsafe { sys::dener_deploy_obstacles_set(self.raw.as_ptr(), xy.as_ptr(), xy.len()) })
    }

    /// Every WAITING or LANDED pursuer takes off at its next fresh pose.
    pub fn takeoff(&mut self) -> Result<()> {
        check(unsafe { sys::dener_deploy_takeoff(self.raw.as_ptr()) })
    }

    /// Lands every pursuer in the air; cancels pending takeoffs.
    pub fn land(&mut self) -> Result<()> {
        check(unsafe { sys::dener_deploy_land(self.raw.as_ptr()) })
    }

    /// Engages (true) or releases (false) the emergency stop.
    pub fn estop(&mut self, engaged: bool) -> Result<()> {
        check(unsafe { sys::dener_deploy_estop(self.raw.as_ptr(), engaged as i32) })
    }

    /// One control tick at time `now`: fills `setpoints[..n_pursuers]`, each from that pursuer's
    /// own observation and actor, clamped to the geofence and max_step. Allocates nothing.
    pub fn tick(&mut self, now: f64, setpoints: &mut [Setpoint]) -> Result<()> {
        check(unsafe {
            sys::dener_deploy_tick(self.raw.as_ptr(), now, setpoints.as_mut_ptr(), setpoints.len())
        })
    }

    /// Counters and modes.
    pub fn status(&self) -> Result<DeployStatus> {
        let mut s = DeployStatus { struct_size: size_of::<DeployStatus>() as u32, ..Default::default() };
        check(unsafe { sys::dener_deploy_status_get(self.raw.as_ptr(), &mut s) })?;
        Ok(s)
    }
}

impl Drop for Deploy<'_> {
    fn drop(&mut self) {
        unsafe { sys::dener_deploy_destroy(self.raw.as_ptr()) }
    }
}
