//! `World` (owns a dener_world), and `WorldView` / `WorldMut` (worlds borrowed from a VecEnv or
//! a World). All three share the C calls through the macros below.
use crate::config::WorldConfig;
use crate::error::{check, Result};
use crate::{count, index, opt_mut, opt_ref, sys};
use std::marker::PhantomData;
use std::mem::size_of;
use std::ptr::NonNull;

/// `dener_world_info`: a world's sizes, step counter and episode.
pub type WorldInfo = sys::dener_world_info;
/// `dener_network_stats` of the current state.
pub type NetworkStats = sys::dener_network_stats;
/// `dener_step_metrics`: pursuer-evader distances and captures of the current state.
pub type StepMetrics = sys::dener_step_metrics;

/// A world's fixed sizes, for sizing buffers (they never change after creation).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Dims {
    /// n_pursuers + n_evaders: pursuers first.
    pub n_agents: usize,
    pub n_pursuers: usize,
    pub n_evaders: usize,
    pub n_obstacles: usize,
    /// 2: the force command u per agent.
    pub action_dim: usize,
    /// The row length of observation buffers (the largest observation).
    pub obs_stride: usize,
    /// DENER_TERM_COUNT.
    pub n_reward_terms: usize,
    pub episode_length: usize,
}

impl Dims {
    pub(crate) fn from_info(i: &WorldInfo) -> Dims {
        Dims {
            n_agents: count(i.n_agents),
            n_pursuers: count(i.n_pursuers),
            n_evaders: count(i.n_evaders),
            n_obstacles: count(i.n_obstacles),
            action_dim: count(i.action_dim),
            obs_stride: count(i.obs_stride),
            n_reward_terms: count(i.n_reward_terms),
            episode_length: count(i.episode_length),
        }
    }
}

/// A copy of a world's state, row-major `[n][2]` like the C API.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct State {
    /// `[n_agents][2]`
    pub agent_pos: Vec<f64>,
    /// `[n_agents][2]`
    pub agent_vel: Vec<f64>,
    /// `[n_obstacles][2]`
    pub obstacle_pos: Vec<f64>,
}

/// The network N_i of every agent in CSR form (dener_world_neighbours_get).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Neighbours {
    /// n_agents + 1 entries.
    pub offsets: Vec<i32>,
    /// The neighbours of agent i are `indices[offsets[i] .. offsets[i + 1]]`.
    pub indices: Vec<i32>,
}

impl Neighbours {
    /// N_i of `agent`. Panics if `agent >= n_agents`, like slice indexing.
    pub fn of(&self, agent: usize) -> &[i32] {
        let begin = count(self.offsets[agent]);
        let end = count(self.offsets[agent + 1]);
        &self.indices[begin..end]
    }
}

pub(crate) fn info_of(w: *const sys::dener_world) -> Result<WorldInfo> {
    let mut info = WorldInfo { struct_size: size_of::<WorldInfo>() as u32, ..Default::default() };
    check(unsafe { sys::dener_world_info_get(w, &mut info) })?;
    Ok(info)
}

/// The calls that read a world (the C functions taking `const dener_world*`).
macro_rules! world_read_methods {
    () => {
        /// The world's fixed sizes (cached at creation).
        pub fn dims(&self) -> &Dims {
            &self.dims
        }

        /// Sizes plus the current step counter and episode.
        pub fn info(&self) -> Result<WorldInfo> {
            info_of(self.raw.as_ptr())
        }

        /// A copy of the config the world runs with.
        pub fn config(&self) -> Result<WorldConfig> {
            let mut cfg = WorldConfig::new()?;
            check(unsafe { sys::dener_world_config_get(self.raw.as_ptr(), &mut *cfg) })?;
            Ok(cfg)
        }

        /// Every agent's observation into `obs`, `[n_agents][obs_stride]` (rows zero-padded).
        pub fn observe(&self, obs: &mut [f64]) -> Result<()> {
            check(unsafe { sys::dener_world_observe(self.raw.as_ptr(), obs.as_mut_ptr(), obs.len()) })
        }

        /// The observations in a new `Vec`, `[n_agents][obs_stride]`.
        pub fn observe_vec(&self) -> Result<Vec<f64>> {
            let mut obs = vec![0.0; self.dims.n_agents * self.dims.obs_stride];
            self.observe(&mut obs)?;
            Ok(obs)
        }

        /// The size of agent `agent`'s observation (<= obs_stride).
        pub fn obs_dim(&self, agent: usize) -> Result<usize> {
            let mut dim = 0i32;
            check(unsafe { sys::dener_world_obs_dim_get(self.raw.as_ptr(), index(agent), &mut dim) })?;
            Ok(count(dim))
        }

        /// The last step's reward per agent into `out`, `[n_agents]`.
        pub fn rewards(&self, out: &mut [f64]) -> Result<()> {
            check(unsafe { sys::dener_world_rewards_get(self.raw.as_ptr(), out.as_mut_ptr(), out.len()) })
        }

        /// The last step's rewards in a new `Vec`.
        pub fn rewards_vec(&self) -> Result<Vec<f64>> {
            let mut out = vec![0.0; self.dims.n_agents];
            self.rewards(&mut out)?;
            Ok(out)
        }

        /// The last step's reward terms into `out`, `[n_agents][DENER_TERM_COUNT]` (order of
        /// [`TERM_NAMES`](crate::TERM_NAMES)); each row sums to the agent's reward.
        pub fn reward_terms(&self, out: &mut [f64]) -> Result<()> {
            check(unsafe { sys::dener_world_reward_terms_get(self.raw.as_ptr(), out.as_mut_ptr(), out.len()) })
        }

        /// The last step's reward terms in a new `Vec`.
        pub fn reward_terms_vec(&self) -> Result<Vec<f64>> {
            let mut out = vec![0.0; self.dims.n_agents * self.dims.n_reward_terms];
            self.reward_terms(&mut out)?;
            Ok(out)
        }

        /// Copies the parts that are `Some`: agent positions and velocities `[n_agents][2]`,
        /// obstacle positions `[n_obstacles][2]`.
        pub fn get_state(
            &self,
            agent_pos: Option<&mut [f64]>,
            agent_vel: Option<&mut [f64]>,
            obstacle_pos: Option<&mut [f64]>,
        ) -> Result<()> {
            let (p, np) = opt_mut(agent_pos);
            let (v, nv) = opt_mut(agent_vel);
            let (o, no) = opt_mut(obstacle_pos);
            check(unsafe { sys::dener_world_state_get(self.raw.as_ptr(), p, np, v, nv, o, no) })
        }

        /// The whole state in new `Vec`s.
        pub fn state(&self) -> Result<State> {
            let mut s = State {
                agent_pos: vec![0.0; 2 * self.dims.n_agents],
                agent_vel: vec![0.0; 2 * self.dims.n_agents],
                obstacle_pos: vec![0.0; 2 * self.dims.n_obstacles],
            };
            self.get_state(Some(&mut s.agent_pos), Some(&mut s.agent_vel), Some(&mut s.obstacle_pos))?;
            Ok(s)
        }

        /// The network of the current positions (two calls, as the C API intends: the first
        /// learns the edge count).
        pub fn neighbours(&self) -> Result<Neighbours> {
            let w = self.raw.as_ptr();
            let mut n_edges = 0usize;
            check(unsafe {
                sys::dener_world_neighbours_get(w, std::ptr::null_mut(), 0, std::ptr::null_mut(), 0, &mut n_edges)
            })?;
            let mut n = Neighbours { offsets: vec![0; self.dims.n_agents + 1], indices: vec![0; n_edges] };
            let indices = if n_edges == 0 { std::ptr::null_mut() } else { n.indices.as_mut_ptr() };
            check(unsafe {
                sys::dener_world_neighbours_get(
                    w,
                    n.offsets.as_mut_ptr(),
                    n.offsets.len(),
                    indices,
                    n.indices.len(),
                    &mut n_edges,
                )
            })?;
            Ok(n)
        }

        /// Edges, mean degree, reach share and mean R^NP of the current network.
        pub fn network_stats(&self) -> Result<NetworkStats> {
            let mut s = NetworkStats { struct_size: size_of::<NetworkStats>() as u32, ..Default::default() };
            check(unsafe { sys::dener_world_network_stats_get(self.raw.as_ptr(), &mut s) })?;
            Ok(s)
        }

        /// Pursuer-evader distances (min, mean, max) and captures of the current state.
        pub fn metrics(&self) -> Result<StepMetrics> {
            let mut m = StepMetrics { struct_size: size_of::<StepMetrics>() as u32, ..Default::default() };
            check(unsafe { sys::dener_world_metrics_get(self.raw.as_ptr(), &mut m) })?;
            Ok(m)
        }
    };
}

/// The calls that change a world.
macro_rules! world_write_methods {
    () => {
        /// Starts the next episode from the world's own seed stream.
        pub fn reset(&mut self) -> Result<()> {
            check(unsafe { sys::dener_world_reset(self.raw.as_ptr()) })
        }

        /// Restarts the seed stream at `seed`, then resets: the same seed gives the same episode.
        pub fn reset_seeded(&mut self, seed: u64) -> Result<()> {
            check(unsafe { sys::dener_world_reset_seeded(self.raw.as_ptr(), seed) })
        }

        /// One step. `actions` is u for every agent, `[n_agents][2]`, finite.
        pub fn step(&mut self, actions: &[f64]) -> Result<()> {
            check(unsafe { sys::dener_world_step(self.raw.as_ptr(), actions.as_ptr(), actions.len()) })
        }

        /// Injects the parts that are `Some` (finite values); on error nothing changes.
        pub fn set_state(
            &mut self,
            agent_pos: Option<&[f64]>,
            agent_vel: Option<&[f64]>,
            obstacle_pos: Option<&[f64]>,
        ) -> Result<()> {
            let (p, np) = opt_ref(agent_pos);
            let (v, nv) = opt_ref(agent_vel);
            let (o, no) = opt_ref(obstacle_pos);
            check(unsafe { sys::dener_world_state_set(self.raw.as_ptr(), p, np, v, nv, o, no) })
        }

        /// Injects a whole [`State`].
        pub fn set_full_state(&mut self, s: &State) -> Result<()> {
            self.set_state(Some(&s.agent_pos), Some(&s.agent_vel), Some(&s.obstacle_pos))
        }

        /// Restores the counters of a [`WorldInfo`] (steps, episode, the reset stream's
        /// `rng_state`): with [`set_full_state`](Self::set_full_state) a copy continues
        /// bit-identically. Negative steps or episode are an error.
        pub fn set_counters(&mut self, steps: i64, episode: i64, rng_state: u64) -> Result<()> {
            check(unsafe { sys::dener_world_counters_set(self.raw.as_ptr(), steps, episode, rng_state) })
        }
    };
}

/// One simulated arena (owns its dener_world; destroyed on drop).
///
/// `Send` (the C ABI allows distinct worlds on distinct threads) but not `Sync` (one world is
/// used by one thread at a time).
#[derive(Debug)]
pub struct World {
    raw: NonNull<sys::dener_world>,
    dims: Dims,
}

// Safety: dener.h: "distinct handles may be used from distinct threads at once; one handle must
// be used by one thread at a time". Moving the sole owner to another thread is the former; not
// being Sync keeps the latter.
unsafe impl Send for World {}

impl World {
    /// Makes a world and resets it to episode 0 of `cfg.seed`.
    pub fn new(cfg: &WorldConfig) -> Result<World> {
        crate::check_abi()?;
        let mut raw = std::ptr::null_mut();
        check(unsafe { sys::dener_world_create(cfg.as_raw(), &mut raw) })?;
        let raw = NonNull::new(raw).expect("dener_world_create returned DENER_OK and NULL");
        // Owned from here on: an error below drops (destroys) it.
        let mut world = World { raw, dims: Dims::from_info(&WorldInfo::default()) };
        world.dims = Dims::from_info(&info_of(raw.as_ptr())?);
        Ok(world)
    }

    /// A borrowed view, e.g. for the renderer.
    pub fn view(&self) -> WorldView<'_> {
        WorldView { raw: self.raw, dims: self.dims, _borrow: PhantomData }
    }

    /// The C handle (still owned by this World).
    pub fn as_ptr(&self) -> *mut sys::dener_world {
        self.raw.as_ptr()
    }

    world_read_methods!();
    world_write_methods!();
}

impl Drop for World {
    fn drop(&mut self) {
        unsafe { sys::dener_world_destroy(self.raw.as_ptr()) }
    }
}

/// A world someone else owns (a [`World`] or a [`VecEnv`](crate::VecEnv)), for reading. It
/// cannot outlive the owner, is not `Send` (the owner's thread uses it), and while it exists
/// the owner cannot step.
#[derive(Clone, Copy, Debug)]
pub struct WorldView<'a> {
    raw: NonNull<sys::dener_world>,
    dims: Dims,
    // The borrow of the owner, and a raw-pointer marker making the view !Send and !Sync.
    _borrow: PhantomData<(&'a (), *mut ())>,
}

impl<'a> WorldView<'a> {
    /// Safety: `raw` is a valid world that outlives 'a and is used by this thread only.
    pub(crate) unsafe fn borrowed(raw: NonNull<sys::dener_world>) -> Result<WorldView<'a>> {
        let dims = Dims::from_info(&info_of(raw.as_ptr())?);
        Ok(WorldView { raw, dims, _borrow: PhantomData })
    }

    /// The C handle (borrowed).
    pub fn as_ptr(&self) -> *const sys::dener_world {
        self.raw.as_ptr()
    }

    world_read_methods!();
}

impl<'a> From<&'a World> for WorldView<'a> {
    fn from(w: &'a World) -> WorldView<'a> {
        w.view()
    }
}

/// A world borrowed mutably from a [`VecEnv`](crate::VecEnv) (e.g. to inject a state). Like
/// [`WorldView`] it cannot outlive or leave its owner, and holds it exclusively.
#[derive(Debug)]
pub struct WorldMut<'a> {
    raw: NonNull<sys::dener_world>,
    dims: Dims,
    _borrow: PhantomData<(&'a mut (), *mut ())>,
}

impl<'a> WorldMut<'a> {
    /// Safety: as [`WorldView::borrowed`], and nothing else uses the world during 'a.
    pub(crate) unsafe fn borrowed(raw: NonNull<sys::dener_world>) -> Result<WorldMut<'a>> {
        let dims = Dims::from_info(&info_of(raw.as_ptr())?);
        Ok(WorldMut { raw, dims, _borrow: PhantomData })
    }

    /// A read-only view of the same world for as long as this borrow.
    pub fn view(&self) -> WorldView<'_> {
        WorldView { raw: self.raw, dims: self.dims, _borrow: PhantomData }
    }

    /// The C handle (borrowed).
    pub fn as_ptr(&self) -> *mut sys::dener_world {
        self.raw.as_ptr()
    }

    world_read_methods!();
    world_write_methods!();
}

impl<'a, 'b> From<&'a WorldMut<'b>> for WorldView<'a> {
    fn from(w: &'a WorldMut<'b>) -> WorldView<'a> {
        w.view()
    }
}
