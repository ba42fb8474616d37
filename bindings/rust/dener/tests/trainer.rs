//! Trainer and Policy through the safe API: the per-episode closure (stop, panic), checkpoints,
//! exported policies, file errors.
use dener::sys;
use dener::{Algorithm, Policy, Trainer, TrainerConfig, World, WorldConfig};
use std::ops::ControlFlow;
use std::path::PathBuf;

fn world_cfg() -> WorldConfig {
    WorldConfig::new().unwrap().n_pursuers(2).n_obstacles(1).episode_length(10).seed(3)
}

/// Small networks and an early start, so that a few episodes include update rounds.
fn trainer_cfg(n_worlds: i32) -> TrainerConfig {
    TrainerConfig::new()
        .unwrap()
        .hidden(16)
        .batch_size(32)
        .learning_starts(60)
        .update_every(10)
        .replay_capacity(2000)
        .n_worlds(n_worlds)
        .seed(1)
}

/// A fresh directory under cargo's per-target temporary directory.
fn temp_dir(name: &str) -> PathBuf {
    let dir =
        PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("dener-{}-{}", name, std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn train_calls_the_closure_once_per_episode() {
    let mut t = Trainer::new(&world_cfg(), &trainer_cfg(1)).unwrap();
    let mut seen = Vec::new();
    t.train(8, |m| {
        seen.push((m.episode, m.env_steps));
        ControlFlow::Continue(())
    })
    .unwrap();
    let expected: Vec<(i64, i64)> = (0..8).map(|e| (e, 10 * (e + 1))).collect();
    assert_eq!(seen, expected);
    let p = t.progress().unwrap();
    assert_eq!((p.episodes, p.env_steps), (8, 80));
    assert!(p.update_rounds > 0, "no update round ran: {:?}", p);
}

#[test]
fn break_stops_training_after_that_step() {
    // Two worlds finish their episodes at the same step: both are reported, then it stops.
    let mut t = Trainer::new(&world_cfg(), &trainer_cfg(2)).unwrap();
    let mut calls = 0;
    t.train(100, |m| {
        calls += 1;
        if m.episode >= 3 {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    })
    .unwrap();
    assert_eq!(calls, 4);
    assert_eq!(t.progress().unwrap().episodes, 4);
}

#[test]
fn a_panic_in_the_closure_stops_training_and_is_resumed_after_the_c_call() {
    let mut t = Trainer::new(&world_cfg(), &trainer_cfg(2)).unwrap();
    let mut calls = 0;
    let caught = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        t.train(100, |_| {
            calls += 1;
            panic!("stop here");
        })
    }));
    let payload = caught.expect_err("the panic was swallowed");
    assert_eq!(payload.downcast_ref::<&str>(), Some(&"stop here"));
    assert_eq!(calls, 1, "the closure ran again after panicking");
    // The library stopped at the end of that step, and the trainer still works.
    assert_eq!(t.progress().unwrap().episodes, 2);
    t.train(2, |_| ControlFlow::Continue(())).unwrap();
    assert_eq!(t.progress().unwrap().episodes, 4);
}

#[test]
fn zero_episodes_is_an_error() {
    let mut t = Trainer::new(&world_cfg(), &trainer_cfg(1)).unwrap();
    let e = t.train(0, |_| ControlFlow::Continue(())).unwrap_err();
    assert_eq!(e.status(), sys::DENER_ERR_INVALID_ARGUMENT);
    assert!(e.message().contains("episodes"), "{}", e);
}

#[test]
fn bad_trainer_configs_name_the_field() {
    let bad = trainer_cfg(1).layers(9);
    assert!(bad.validate().unwrap_err().message().contains("layers"));
    let e = Trainer::new(&world_cfg(), &bad).unwrap_err();
    assert_eq!(e.status(), sys::DENER_ERR_INVALID_ARGUMENT);
}

#[test]
fn checkpoint_policy_and_act_agree() {
    let dir = temp_dir("ckpt");
    let mut t = Trainer::new(&world_cfg(), &trainer_cfg(1)).unwrap();
    t.train(8, |_| ControlFlow::Continue(())).unwrap();
    let (w_cfg, t_cfg) = t.configs().unwrap();
    assert_eq!(w_cfg, world_cfg());
    assert_eq!(t_cfg.hidden, 16);

    let world = World::new(&w_cfg).unwrap();
    let d = *world.dims();
    let obs = world.observe_vec().unwrap();
    let mut actions = vec![0.0; 2 * d.n_agents];
    t.act(&obs, &mut actions, false).unwrap();
    assert!(actions.iter().all(|u| u.abs() <= 1.0));

    // A reloaded checkpoint continues with the same counters and deterministic actions.
    let ckpt = dir.join("checkpoint.safetensors");
    t.save(&ckpt, true).unwrap();
    let mut back = Trainer::load(&ckpt).unwrap();
    assert_eq!(back.progress().unwrap(), t.progress().unwrap());
    let mut again = vec![0.0; 2 * d.n_agents];
    back.act(&obs, &mut again, false).unwrap();
    assert_eq!(again, actions);

    // The exported policy gives each agent the trainer's deterministic action from its own row.
    let path = dir.join("policy.safetensors");
    t.export_policy(&path).unwrap();
    let mut p = Policy::load(&path).unwrap();
    assert_eq!(p.world_config().unwrap(), w_cfg);
    for a in 0..d.n_agents {
        let row = &obs[a * d.obs_stride..(a + 1) * d.obs_stride];
        let u = p.act(a, row).unwrap();
        for k in 0..2 {
            assert!(
                (u[k] - actions[2 * a + k]).abs() < 1e-6,
                "agent {}: {:?} vs {:?}",
                a,
                u,
                &actions[2 * a..]
            );
        }
    }
    assert_eq!(p.act(d.n_agents, &obs).unwrap_err().status(), sys::DENER_ERR_INVALID_ARGUMENT);
    assert_eq!(p.act(0, &obs[..1]).unwrap_err().status(), sys::DENER_ERR_BUFFER_TOO_SMALL);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn mappo_trains_and_exports_a_policy() {
    let dir = temp_dir("mappo");
    let cfg = trainer_cfg(2).algorithm(Algorithm::Mappo).ppo_rollout_length(15).ppo_epochs(2).ppo_share(true);
    let mut t = Trainer::new(&world_cfg(), &cfg).unwrap();
    t.train(4, |_| ControlFlow::Continue(())).unwrap();
    assert_eq!(t.progress().unwrap().update_rounds, 2);
    let world = World::new(&world_cfg()).unwrap();
    let d = *world.dims();
    let obs = world.observe_vec().unwrap();
    let mut actions = vec![0.0; 2 * d.n_agents];
    t.act(&obs, &mut actions, false).unwrap();
    let path = dir.join("policy.safetensors");
    t.export_policy(&path).unwrap();
    let mut p = Policy::load(&path).unwrap();
    for a in 0..d.n_agents {
        let u = p.act(a, &obs[a * d.obs_stride..(a + 1) * d.obs_stride]).unwrap();
        assert!((u[0] - actions[2 * a]).abs() < 1e-6 && (u[1] - actions[2 * a + 1]).abs() < 1e-6);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn file_errors_carry_the_library_status() {
    let dir = temp_dir("files");
    let missing = Policy::load(dir.join("nothing.safetensors")).unwrap_err();
    assert_eq!(missing.status(), sys::DENER_ERR_IO, "{}", missing);
    let junk = dir.join("junk.safetensors");
    std::fs::write(&junk, b"not a safetensors file at all").unwrap();
    assert_eq!(Policy::load(&junk).unwrap_err().status(), sys::DENER_ERR_FORMAT);
    assert_eq!(Trainer::load(&junk).unwrap_err().status(), sys::DENER_ERR_FORMAT);
    // A NUL byte cannot reach C: refused by the binding.
    let nul = Policy::load("bad\0name").unwrap_err();
    assert_eq!(nul.status(), sys::DENER_ERR_INVALID_ARGUMENT);
    let t = Trainer::new(&world_cfg(), &trainer_cfg(1)).unwrap();
    let e = t.save(dir.join("no/such/dir/ckpt.safetensors"), false).unwrap_err();
    assert_eq!(e.status(), sys::DENER_ERR_IO);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_trainer_can_train_on_another_thread() {
    fn send<T: Send>() {}
    send::<Policy>();
    let mut t = Trainer::new(&world_cfg(), &trainer_cfg(1)).unwrap();
    let t = std::thread::spawn(move || {
        t.train(2, |_| ControlFlow::Continue(())).unwrap();
        t
    })
    .join()
    .unwrap();
    assert_eq!(t.progress().unwrap().episodes, 2);
}
