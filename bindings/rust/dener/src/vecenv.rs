//! `VecEnv`: B worlds stepped in parallel threads into caller-owned slices.
use crate::config::{VecEnvConfig, WorldConfig};
use crate::error::{check, Result};
use crate::world::{Dims, WorldInfo, WorldMut, WorldView};
use crate::{count, index, opt_mut, sys};
use std::mem::size_of;
use std::ptr::NonNull;

/// Output slices of [`VecEnv::step`]; a `None` is not written (NULL to the C API).
#[derive(Debug, Default)]
pub struct StepOutputs<'a> {
    /// `[B][n_agents][obs_stride]`: after the step (after an auto-reset: the new episode's first).
    pub obs: Option<&'a mut [f64]>,
    /// `[B][n_agents]`
    pub rewards: Option<&'a mut [f64]>,
    /// `[B][n_agents][DENER_TERM_COUNT]`
    pub terms: Option<&'a mut [f64]>,
    /// `[B]`: 1 where the episode reached episode_length at this step.
    pub done: Option<&'a mut [u8]>,
    /// `[B][n_agents][obs_stride]`: at the end of the step, before any auto-reset.
    pub final_obs: Option<&'a mut [f64]>,
}

/// B worlds of one config, stepped in parallel (owns its dener_vecenv; destroyed on drop).
/// `Send`, not `Sync`, like [`World`](crate::World).
#[derive(Debug)]
pub struct VecEnv {
    raw: NonNull<sys::dener_vecenv>,
    n_worlds: usize,
    dims: Dims,
}

// Safety: as for World: a distinct handle may move to another thread; !Sync keeps one thread
// at a time on it. Its worker threads are the library's own, joined inside every call.
unsafe impl Send for VecEnv {}

impl VecEnv {
    /// Makes `vec_cfg.n_worlds` worlds from one world config; world b's seed stream is derived
    /// from (`world_cfg.seed`, b).
    pub fn new(world_cfg: &WorldConfig, vec_cfg: &VecEnvConfig) -> Result<VecEnv> {
        crate::check_abi()?;
        let mut raw = std::ptr::null_mut();
        check(unsafe { sys::dener_vecenv_create(world_cfg.as_raw(), vec_cfg.as_raw(), &mut raw) })?;
        let raw = NonNull::new(raw).expect("dener_vecenv_create returned DENER_OK and NULL");
        let mut env = VecEnv { raw, n_worlds: 0, dims: Dims::from_info(&WorldInfo::default()) };
        let (info, n) = env.query()?;
        env.dims = Dims::from_info(&info);
        env.n_worlds = count(n);
        Ok(env)
    }

    fn query(&self) -> Result<(WorldInfo, i32)> {
        let mut info = WorldInfo { struct_size: size_of::<WorldInfo>() as u32, ..Default::default() };
        let mut n = 0i32;
        check(unsafe { sys::dener_vecenv_info_get(self.raw.as_ptr(), &mut info, &mut n) })?;
        Ok((info, n))
    }

    /// The sizes of one world (cached at creation).
    pub fn dims(&self) -> &Dims {
        &self.dims
    }

    /// B.
    pub fn n_worlds(&self) -> usize {
        self.n_worlds
    }

    /// The sizes of one world, with world 0's step counter and episode.
    pub fn info(&self) -> Result<WorldInfo> {
        Ok(self.query()?.0)
    }

    /// Resets every world (stream b restarts from (seed, b)) and, if `obs` is given, writes the
    /// first observations into it, `[B][n_agents][obs_stride]`.
    pub fn reset(&mut self, seed: u64, obs: Option<&mut [f64]>) -> Result<()> {
        let (o, n) = opt_mut(obs);
        check(unsafe { sys::dener_vecenv_reset(self.raw.as_ptr(), seed, o, n) })
    }

    /// Steps every world. `actions` is `[B][n_agents][2]`, finite; on an invalid action nothing
    /// is stepped.
    pub fn step(&mut self, actions: &[f64], out: StepOutputs<'_>) -> Result<()> {
        let (obs, n_obs) = opt_mut(out.obs);
        let (rewards, n_rewards) = opt_mut(out.rewards);
        let (terms, n_terms) = opt_mut(out.terms);
        let (done, n_done) = match out.done {
            Some(d) => (d.as_mut_ptr(), d.len()),
            None => (std::ptr::null_mut(), 0),
        };
        let (final_obs, n_final) = opt_mut(out.final_obs);
        check(unsafe {
            sys::dener_vecenv_step(
                self.raw.as_ptr(),
                actions.as_ptr(),
                actions.len(),
                obs,
                n_obs,
                rewards,
                n_rewards,
                terms,
                n_terms,
                done,
                n_done,
                final_obs,
                n_final,
            )
        })
    }

    /// World `b` (0 <= b < B), borrowed for reading.
    pub fn world(&self, b: usize) -> Result<WorldView<'_>> {
        // dener_vecenv_world_get only reads the vecenv; its parameter is non-const in the header.
        let w = self.borrow_world(b)?;
        // Safety: the world lives as long as the vecenv, which &self keeps alive and unstepped.
        unsafe { WorldView::borrowed(w) }
    }

    /// World `b`, borrowed exclusively (e.g. to inject a state with `set_state`).
    pub fn world_mut(&mut self, b: usize) -> Result<WorldMut<'_>> {
        let w = self.borrow_world(b)?;
        // Safety: &mut self keeps every other use of the vecenv out for the borrow's lifetime.
        unsafe { WorldMut::borrowed(w) }
    }

    fn borrow_world(&self, b: usize) -> Result<NonNull<sys::dener_world>> {
        let mut w = std::ptr::null_mut();
        check(unsafe { sys::dener_vecenv_world_get(self.raw.as_ptr(), index(b), &mut w) })?;
        Ok(NonNull::new(w).expect("dener_vecenv_world_get returned DENER_OK and NULL"))
    }

    /// The C handle (still owned by this VecEnv).
    pub fn as_ptr(&self) -> *mut sys::dener_vecenv {
        self.raw.as_ptr()
    }
}

impl Drop for VecEnv {
    fn drop(&mut self) {
        unsafe { sys::dener_vecenv_destroy(self.raw.as_ptr()) }
    }
}
