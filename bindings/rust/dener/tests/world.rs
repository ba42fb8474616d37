//! World through the safe API: errors, buffers, state, physics, network, configs.
use dener::sys;
use dener::{Error, Integration, ObsMode, Protocol, World, WorldConfig};

fn small() -> WorldConfig {
    WorldConfig::new().unwrap().n_pursuers(3).n_evaders(1).n_obstacles(2).seed(11)
}

#[test]
fn abi_is_checked_and_a_mismatch_refused() {
    assert_eq!(dener::abi_version(), sys::DENER_ABI_VERSION);
    dener::check_abi().unwrap();
    let e = dener::check_abi_for(sys::DENER_ABI_VERSION + 1).unwrap_err();
    assert_eq!(e.status(), sys::DENER_ERR_STATE);
    assert!(e.message().contains(&format!("ABI version {}", sys::DENER_ABI_VERSION + 1)), "{}", e);
    assert!(!dener::version().is_empty());
}

#[test]
fn a_bad_config_is_an_error_with_the_c_status_and_message() {
    let cfg = small().n_pursuers(0);
    let e: Error = World::new(&cfg).unwrap_err();
    assert_eq!(e.status(), sys::DENER_ERR_INVALID_ARGUMENT);
    assert_eq!(e.status_name(), "DENER_ERR_INVALID_ARGUMENT");
    assert!(e.message().contains("n_pursuers"), "message: {}", e.message());
    // Display is "NAME: message"; it is a std::error::Error.
    assert_eq!(e.to_string(), format!("DENER_ERR_INVALID_ARGUMENT: {}", e.message()));
    let boxed: Box<dyn std::error::Error> = Box::new(e.clone());
    assert_eq!(boxed.to_string(), e.to_string());
    assert_eq!(cfg.validate().unwrap_err().status(), sys::DENER_ERR_INVALID_ARGUMENT);
    small().validate().unwrap();
}

#[test]
fn too_small_buffers_are_errors_not_overruns() {
    let mut w = World::new(&small()).unwrap();
    let n = w.dims().n_agents;
    let e = w.step(&vec![0.0; 2 * n - 1]).unwrap_err();
    assert_eq!(e.status(), sys::DENER_ERR_BUFFER_TOO_SMALL, "{}", e);
    assert_eq!(w.step(&[]).unwrap_err().status(), sys::DENER_ERR_BUFFER_TOO_SMALL);
    let mut obs = vec![0.0; n * w.dims().obs_stride - 1];
    assert_eq!(w.observe(&mut obs).unwrap_err().status(), sys::DENER_ERR_BUFFER_TOO_SMALL);
    assert_eq!(w.obs_dim(n).unwrap_err().status(), sys::DENER_ERR_INVALID_ARGUMENT);
    assert_eq!(w.obs_dim(usize::MAX).unwrap_err().status(), sys::DENER_ERR_INVALID_ARGUMENT);
    let e = w.step(&vec![f64::NAN; 2 * n]).unwrap_err();
    assert_eq!(e.status(), sys::DENER_ERR_INVALID_ARGUMENT);
    assert_eq!(w.info().unwrap().steps, 0, "a failed step changed the world");
}

#[test]
fn dims_follow_the_config() {
    let w = World::new(&small()).unwrap();
    let d = *w.dims();
    assert_eq!((d.n_agents, d.n_pursuers, d.n_evaders, d.n_obstacles), (4, 3, 1, 2));
    assert_eq!((d.action_dim, d.n_reward_terms, d.episode_length), (2, 5, 25));
    // simple_tag's observation: pursuer 4 + 2M + 2(A-1) + 2E, evader 2 less.
    assert_eq!(w.obs_dim(0).unwrap(), 4 + 2 * 2 + 2 * 3 + 2);
    assert_eq!(w.obs_dim(3).unwrap(), 4 + 2 * 2 + 2 * 3);
    assert_eq!(d.obs_stride, 16);
    let local = World::new(&small().obs_mode(ObsMode::Local)).unwrap();
    assert_eq!(local.dims().obs_stride, 4 + 3 * 3 + 3 * 2 + 5);
}

/// One step of MPE physics from rest, far from every contact: v = accel * u * dt / mass,
/// then p += v * dt, so the row-major action and state slices must line up agent by agent.
#[test]
fn one_step_moves_each_agent_by_its_own_action() {
    let mut w = World::new(&small()).unwrap();
    let pos = [-3.0, -3.0, 3.0, -3.0, -3.0, 3.0, 3.0, 3.0];
    let obstacles = [10.0, 10.0, -10.0, 10.0];
    w.set_state(Some(&pos), Some(&[0.0; 8]), Some(&obstacles)).unwrap();
    let u = [1.0, 0.0, 0.0, -0.5, 0.25, 0.25, -1.0, 0.5];
    w.step(&u).unwrap();
    let s = w.state().unwrap();
    let accel = [3.0, 3.0, 3.0, 4.0]; // pursuers, then the evader (simple_tag)
    for a in 0..4 {
        for k in 0..2 {
            let v = accel[a] * u[2 * a + k] * 0.1;
            assert!((s.agent_vel[2 * a + k] - v).abs() < 1e-12, "agent {} vel {:?}", a, s.agent_vel);
            assert!((s.agent_pos[2 * a + k] - (pos[2 * a + k] + 0.1 * v)).abs() < 1e-12);
        }
    }
    assert_eq!(s.obstacle_pos, obstacles.to_vec());
    // Own velocity and position open every agent's observation row.
    let obs = w.observe_vec().unwrap();
    let stride = w.dims().obs_stride;
    for a in 0..4 {
        assert_eq!(&obs[a * stride..a * stride + 2], &s.agent_vel[2 * a..2 * a + 2]);
        assert_eq!(&obs[a * stride + 2..a * stride + 4], &s.agent_pos[2 * a..2 * a + 2]);
    }
}

#[test]
fn reward_terms_sum_to_the_rewards() {
    let mut w = World::new(&small()).unwrap();
    let n = w.dims().n_agents;
    w.step(&vec![0.3; 2 * n]).unwrap();
    let r = w.rewards_vec().unwrap();
    let t = w.reward_terms_vec().unwrap();
    assert_eq!((r.len(), t.len()), (n, 5 * n));
    for a in 0..n {
        let sum: f64 = t[5 * a..5 * a + 5].iter().sum();
        assert!((sum - r[a]).abs() < 1e-9, "agent {}: terms {:?} reward {}", a, &t[5 * a..5 * a + 5], r[a]);
    }
    assert!(r.iter().any(|&x| x != 0.0));
}

#[test]
fn the_same_seed_gives_the_same_episode() {
    let mut a = World::new(&small()).unwrap();
    let b = World::new(&small()).unwrap();
    assert_eq!(a.state().unwrap(), b.state().unwrap());
    a.reset().unwrap();
    assert_ne!(a.state().unwrap(), b.state().unwrap());
    a.reset_seeded(11).unwrap();
    assert_eq!(a.state().unwrap(), b.state().unwrap());
    assert_eq!(a.info().unwrap().episode, 0);
}

#[test]
fn a_copy_from_config_state_and_counters_continues_identically() {
    let mut a = World::new(&small().integration(Integration::Mpe2)).unwrap();
    let u: Vec<f64> = (0..8).map(|k| (0.3 * k as f64).sin()).collect();
    a.step(&u).unwrap();
    a.reset().unwrap();
    a.step(&u).unwrap();
    let mut b = World::new(&a.config().unwrap()).unwrap();
    assert_eq!(b.config().unwrap().integration, sys::DENER_INTEGRATION_MPE2);
    b.set_full_state(&a.state().unwrap()).unwrap();
    let i = a.info().unwrap();
    assert_ne!(b.info().unwrap().rng_state, i.rng_state);
    assert!(b.set_counters(-1, 0, 0).is_err());
    b.set_counters(i.steps, i.episode, i.rng_state).unwrap();
    assert_eq!(b.info().unwrap(), i);
    for _ in 0..3 {
        a.step(&u).unwrap();
        b.step(&u).unwrap();
    }
    assert_eq!(a.observe_vec().unwrap(), b.observe_vec().unwrap());
    a.reset().unwrap();
    b.reset().unwrap();
    assert_eq!(a.state().unwrap(), b.state().unwrap());
    assert_eq!(a.info().unwrap(), b.info().unwrap());
}

#[test]
fn knn_gives_every_agent_k_neighbours_and_the_stats_count_them() {
    let w = World::new(&small().protocol(Protocol::Knn).knn_k(2)).unwrap();
    let nb = w.neighbours().unwrap();
    assert_eq!(nb.offsets.len(), 5);
    for a in 0..4 {
        let n = nb.of(a);
        assert_eq!(n.len(), 2);
        assert!(!n.contains(&(a as i32)), "N_i holds i");
    }
    let s = w.network_stats().unwrap();
    assert_eq!(s.n_edges, 8);
    assert!((s.mean_degree - 2.0).abs() < 1e-12);
    let none = World::new(&small().protocol(Protocol::None)).unwrap();
    assert!(none.neighbours().unwrap().indices.is_empty());
}

#[test]
fn metrics_are_the_distances_of_the_state() {
    let mut w = World::new(&small()).unwrap();
    let pos = [0.0, 0.0, 1.0, 0.0, 0.0, 2.0, 0.0, 0.5];
    w.set_state(Some(&pos), None, Some(&[5.0, 5.0, -5.0, 5.0])).unwrap();
    let m = w.metrics().unwrap();
    // Evader at (0, 0.5): distances 0.5, hypot(1, 0.5), 1.5.
    let d = [0.5, (1.0f64 + 0.25).sqrt(), 1.5];
    assert!((m.dist_min - 0.5).abs() < 1e-12);
    assert!((m.dist_max - 1.5).abs() < 1e-12);
    assert!((m.dist_mean - d.iter().sum::<f64>() / 3.0).abs() < 1e-12);
    assert_eq!(m.captures, 0);
}

#[test]
fn config_fields_round_trip_through_the_library() {
    let mut cfg = small().arena_half_size(2.5).protocol(Protocol::Cr).d_cr(0.7);
    cfg.w_distance = 0.2; // any field by its C name, through DerefMut
    let w = World::new(&cfg).unwrap();
    let back = w.config().unwrap();
    assert_eq!(back, cfg);
    assert_eq!(back.arena_half_size, 2.5);
    assert_eq!(back.protocol, sys::DENER_PROTOCOL_CR);
    // The defaults are the library's (dener.h's documented values).
    let d = WorldConfig::default();
    assert_eq!((d.n_pursuers, d.n_evaders, d.n_obstacles, d.episode_length), (3, 1, 2, 25));
    assert_eq!(d.struct_size as usize, std::mem::size_of::<sys::dener_world_config>());
}

#[test]
fn owning_handles_are_send() {
    fn send<T: Send>(_: &T) {}
    let w = World::new(&small()).unwrap();
    send(&w);
    // Moved to another thread and used there.
    let n = std::thread::spawn(move || w.dims().n_agents).join().unwrap();
    assert_eq!(n, 4);
}
