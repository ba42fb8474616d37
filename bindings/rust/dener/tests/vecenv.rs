//! VecEnv through the safe API: bulk slices, done flags, borrowed worlds.
use dener::sys;
use dener::{StepOutputs, VecEnv, VecEnvConfig, WorldConfig};

fn cfg() -> WorldConfig {
    WorldConfig::new().unwrap().n_pursuers(2).n_obstacles(1).episode_length(3).seed(5)
}

fn env(n_worlds: i32, n_threads: i32) -> VecEnv {
    VecEnv::new(&cfg(), &VecEnvConfig::new().unwrap().n_worlds(n_worlds).n_threads(n_threads)).unwrap()
}

#[test]
fn step_fills_every_slice_and_reports_done_at_episode_length() {
    let mut e = env(4, 2);
    assert_eq!(e.n_worlds(), 4);
    let d = *e.dims();
    let (b, n, stride) = (4, d.n_agents, d.obs_stride);
    let mut obs = vec![f64::NAN; b * n * stride];
    e.reset(9, Some(&mut obs)).unwrap();
    assert!(obs.iter().all(|x| x.is_finite()));
    let actions = vec![0.1; b * n * 2];
    let mut rewards = vec![f64::NAN; b * n];
    let mut terms = vec![f64::NAN; b * n * 5];
    let mut final_obs = vec![f64::NAN; b * n * stride];
    for step in 1..=3 {
        let mut done = vec![7u8; b];
        e.step(
            &actions,
            StepOutputs {
                obs: Some(&mut obs),
                rewards: Some(&mut rewards),
                terms: Some(&mut terms),
                done: Some(&mut done),
                final_obs: Some(&mut final_obs),
            },
        )
        .unwrap();
        let expected = if step == 3 { 1 } else { 0 };
        assert_eq!(done, vec![expected; b], "step {}", step);
        if step < 3 {
            assert_eq!(obs, final_obs, "no reset before the episode ends");
        } else {
            assert_ne!(obs, final_obs, "auto-reset: obs is the new episode's first");
        }
    }
    assert!(rewards.iter().chain(terms.iter()).all(|x| x.is_finite()));
    // Nothing requested: a bare step.
    e.step(&actions, StepOutputs::default()).unwrap();
    let short = e.step(&actions[1..], StepOutputs::default()).unwrap_err();
    assert_eq!(short.status(), sys::DENER_ERR_BUFFER_TOO_SMALL);
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let mut obs = Vec::new();
    for threads in [1, 2] {
        let mut e = env(3, threads);
        let d = *e.dims();
        let mut o = vec![0.0; 3 * d.n_agents * d.obs_stride];
        e.reset(1, None).unwrap();
        e.step(&vec![0.4; 3 * d.n_agents * 2], StepOutputs { obs: Some(&mut o), ..Default::default() })
            .unwrap();
        obs.push(o);
    }
    assert_eq!(obs[0], obs[1]);
}

#[test]
fn a_borrowed_world_reads_the_vecenvs_state() {
    let mut e = env(2, 1);
    let d = *e.dims();
    let mut obs = vec![0.0; 2 * d.n_agents * d.obs_stride];
    e.reset(3, Some(&mut obs)).unwrap();
    for b in 0..2 {
        let w = e.world(b).unwrap();
        assert_eq!(*w.dims(), d);
        let row = b * d.n_agents * d.obs_stride;
        assert_eq!(w.observe_vec().unwrap(), obs[row..row + d.n_agents * d.obs_stride].to_vec());
    }
    assert_eq!(e.world(2).unwrap_err().status(), sys::DENER_ERR_INVALID_ARGUMENT);

    // Inject a state into world 1 through a mutable borrow; the next step starts from it.
    let pos = vec![0.25; 2 * d.n_agents];
    {
        let mut w = e.world_mut(1).unwrap();
        w.set_state(Some(&pos), Some(&vec![0.0; 2 * d.n_agents]), None).unwrap();
        assert_eq!(w.state().unwrap().agent_pos, pos);
    }
    assert_eq!(e.world(1).unwrap().state().unwrap().agent_pos, pos);
    assert_ne!(e.world(0).unwrap().state().unwrap().agent_pos, pos);
}

#[test]
fn vecenv_is_send() {
    let e = env(2, 1);
    let n = std::thread::spawn(move || e.n_worlds()).join().unwrap();
    assert_eq!(n, 2);
}
