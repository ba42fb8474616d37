//! Policy::evaluate (dener_policy_evaluate) through the safe API: sane values, one row per
//! episode, the same numbers as the C call made directly through dener-sys, other worlds, the
//! progress closure (stop, panic) and the errors.
use dener::sys;
use dener::{EvalOptions, ObsMode, Policy, Trainer, TrainerConfig, WorldConfig};
use std::mem::size_of;
use std::ops::ControlFlow;
use std::path::PathBuf;

fn world_cfg(obs: ObsMode) -> WorldConfig {
    WorldConfig::new().unwrap().n_pursuers(3).n_obstacles(2).episode_length(12).obs_mode(obs).seed(2)
}

/// A briefly trained policy, exported and loaded back.
fn policy(name: &str, obs: ObsMode) -> Policy {
    let cfg = TrainerConfig::new()
        .unwrap()
        .hidden(16)
        .batch_size(32)
        .learning_starts(40)
        .update_every(10)
        .replay_capacity(2000)
        .n_threads(1)
        .seed(4);
    let mut t = Trainer::new(&world_cfg(obs), &cfg).unwrap();
    t.train(10, |_| ControlFlow::Continue(())).unwrap();
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!(
        "dener-eval-{}-{}",
        name,
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("policy.safetensors");
    t.export_policy(&path).unwrap();
    let p = Policy::load(&path).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    p
}

fn opts(episodes: u64, seed: u64) -> EvalOptions<'static> {
    EvalOptions { episodes, seed, world: None }
}

#[test]
fn values_are_sane_and_there_is_a_row_per_episode() {
    for (name, obs) in [("mpe", ObsMode::Mpe), ("local", ObsMode::Local)] {
        let mut p = policy(name, obs);
        let r = p.evaluate(&opts(7, 100)).unwrap();
        let s = &r.summary;
        assert_eq!((s.episodes, s.seed, s.steps_per_episode), (7, 100, 12));
        for v in
            [s.dist_min_mean, s.dist_mean_mean, s.dist_max_mean, s.dist_mean_std, s.captures_mean, s.seconds]
        {
            assert!(v.is_finite(), "{:?}", s);
        }
        assert!(
            0.0 < s.dist_min_mean
                && s.dist_min_mean <= s.dist_mean_mean
                && s.dist_mean_mean <= s.dist_max_mean
        );
        assert!((0.0..=1.0).contains(&s.capture_rate) && (0.0..=1.0).contains(&s.reach_share_mean));
        assert_eq!(r.episodes.len(), 7);
        for e in &r.episodes {
            assert!(0.0 < e.dist_min && e.dist_min <= e.dist_mean && e.dist_mean <= e.dist_max, "{:?}", e);
        }
        let captured = r.episodes.iter().filter(|e| e.captures > 0.0).count();
        assert_eq!(s.capture_rate, captured as f64 / 7.0);
        let mean = r.episodes.iter().map(|e| e.dist_mean).sum::<f64>() / 7.0;
        assert_eq!(s.dist_mean_mean, mean); // a left fold over episodes, divided by their count
    }
}

#[test]
fn equals_the_c_call() {
    let mut p = policy("c", ObsMode::Mpe);
    let r = p.evaluate(&opts(6, 31)).unwrap();

    let mut cfg = sys::dener_eval_config::default();
    let mut report = sys::dener_eval_report {
        struct_size: size_of::<sys::dener_eval_report>() as u32,
        ..Default::default()
    };
    let mut rows = vec![sys::dener_eval_episode::default(); 6];
    unsafe {
        assert_eq!(
            sys::dener_eval_config_default(&mut cfg, size_of::<sys::dener_eval_config>()),
            sys::DENER_OK
        );
        cfg.episodes = 6;
        cfg.seed = 31;
        let st = sys::dener_policy_evaluate(
            p.as_ptr(),
            std::ptr::null(),
            &cfg,
            &mut report,
            rows.as_mut_ptr(),
            rows.len(),
            None,
            std::ptr::null_mut(),
        );
        assert_eq!(st, sys::DENER_OK);
    }
    report.seconds = r.summary.seconds;
    assert_eq!(r.summary, report);
    assert_eq!(r.episodes, rows);
}

#[test]
fn episode_k_is_seed_plus_k_and_other_worlds_work() {
    let mut p = policy("seeds", ObsMode::Local);
    let four = p.evaluate(&opts(4, 50)).unwrap();
    let one = p.evaluate(&opts(1, 53)).unwrap();
    assert_eq!(one.episodes[0], four.episodes[3]);
    assert_eq!(one.summary.dist_mean_std, 0.0);

    let mut other = p.world_config().unwrap().arena_half_size(1.5).episode_length(5);
    let r = p.evaluate(&EvalOptions { episodes: 3, seed: 1, world: Some(&other) }).unwrap();
    assert_eq!(r.summary.steps_per_episode, 5);

    other = other.n_pursuers(4);
    let e = p.evaluate(&EvalOptions { episodes: 3, seed: 1, world: Some(&other) }).unwrap_err();
    assert_eq!(e.status(), sys::DENER_ERR_INVALID_ARGUMENT);
    assert!(e.message().contains("world_cfg"), "{}", e);
}

#[test]
fn the_closure_sees_every_episode_and_can_stop() {
    let mut p = policy("stop", ObsMode::Mpe);
    let mut seen = Vec::new();
    p.evaluate_with(&opts(3, 1), |k, n| {
        seen.push((k, n));
        ControlFlow::Continue(())
    })
    .unwrap();
    assert_eq!(seen, vec![(0, 3), (1, 3), (2, 3)]);

    seen.clear();
    let e = p
        .evaluate_with(&opts(5, 1), |k, n| {
            seen.push((k, n));
            if k == 2 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        })
        .unwrap_err();
    assert_eq!(e.status(), sys::DENER_ERR_STATE);
    assert!(e.message().contains("callback"), "{}", e);
    assert_eq!(seen.len(), 3);
}

#[test]
fn a_panic_in_the_closure_is_resumed_after_the_c_call() {
    let mut p = policy("panic", ObsMode::Mpe);
    let mut calls = 0;
    let caught = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let _ = p.evaluate_with(&opts(5, 1), |k, _| {
            calls += 1;
            if k == 1 {
                panic!("from the closure");
            }
            ControlFlow::Continue(())
        });
    }));
    assert!(caught.is_err());
    assert_eq!(calls, 2);
    assert_eq!(p.evaluate(&opts(2, 1)).unwrap().episodes.len(), 2); // still usable
}

#[test]
fn bad_episode_counts_are_the_librarys_errors() {
    let mut p = policy("bad", ObsMode::Mpe);
    for n in [0, 100_000_001, u64::MAX] {
        let e = p.evaluate(&opts(n, 1)).unwrap_err();
        assert_eq!(e.status(), sys::DENER_ERR_INVALID_ARGUMENT, "{} episodes: {}", n, e);
        assert!(e.message().contains("episodes"), "{}", e);
    }
    assert_eq!(EvalOptions::default().episodes, 100);
    assert_eq!(EvalOptions::default().seed, 12345);
}
