//! `Policy`: exported actors, for evaluation and for embedding in a control loop.
use crate::config::WorldConfig;
use crate::error::{check, Result};
use crate::{c_path, index, sys};
use std::path::Path;
use std::ptr::NonNull;

/// Loaded actors (owns its dener_policy; destroyed on drop). `Send`, not `Sync`: one policy per
/// control thread.
#[derive(Debug)]
pub struct Policy {
    raw: NonNull<sys::dener_policy>,
}

// Safety: as for World (a distinct handle may move between threads; !Sync keeps one at a time).
unsafe impl Send for Policy {}

impl Policy {
    /// Loads a policy file (or the actors of a checkpoint). Truncated, corrupt, wrong-version or
    /// wrong-shape files are `DENER_ERR_FORMAT` with a message saying what is wrong.
    pub fn load(path: impl AsRef<Path>) -> Result<Policy> {
        crate::check_abi()?;
        let path = c_path(path.as_ref())?;
        let mut raw = std::ptr::null_mut();
        check(unsafe { sys::dener_policy_load(path.as_ptr(), &mut raw) })?;
        Ok(Policy { raw: NonNull::new(raw).expect("dener_policy_load returned DENER_OK and NULL") })
    }

    /// The world config the policy was trained in (its observation layout must be reproduced).
    pub fn world_config(&self) -> Result<WorldConfig> {
        let mut cfg = WorldConfig::new()?;
        check(unsafe { sys::dener_policy_world_config_get(self.raw.as_ptr(), &mut *cfg) })?;
        Ok(cfg)
    }

    /// The deterministic action u of agent `agent` for its own observation alone (`obs` holds at
    /// least obs_dim(agent) values, e.g. its row of [`World::observe`](crate::World::observe)).
    /// Allocates nothing.
    pub fn act(&mut self, agent: usize, obs: &[f64]) -> Result<[f64; 2]> {
        let mut u = [0.0; 2];
        check(unsafe {
            sys::dener_policy_act(
                self.raw.as_ptr(),
                index(agent),
                obs.as_ptr(),
                obs.len(),
                u.as_mut_ptr(),
                u.len(),
            )
        })?;
        Ok(u)
    }

    /// The C handle (still owned by this Policy).
    pub fn as_ptr(&self) -> *mut sys::dener_policy {
        self.raw.as_ptr()
    }
}

impl Drop for Policy {
    fn drop(&mut self) {
        unsafe { sys::dener_policy_destroy(self.raw.as_ptr()) }
    }
}
