//! Run through the safe API: the files of a run, a run stopped by its closure and continued with
//! Run::open equal to one trained in one go, a panic in the closure, evaluation, errors.
use dener::sys;
use dener::{Run, RunConfig, TrainerConfig, WorldConfig};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

fn world_cfg() -> WorldConfig {
    WorldConfig::new().unwrap().n_pursuers(2).n_obstacles(1).episode_length(10).seed(5)
}

fn trainer_cfg() -> TrainerConfig {
    TrainerConfig::new()
        .unwrap()
        .hidden(16)
        .batch_size(32)
        .learning_starts(40)
        .replay_capacity(1000)
        .update_every(10)
        .n_worlds(2)
        .n_threads(1)
        .seed(9)
}

fn run_cfg() -> RunConfig {
    RunConfig::new().unwrap().episodes(12).checkpoint_every(4).eval_episodes(3).eval_seed(5)
}

/// A fresh path under cargo's per-target temporary directory (not made).
fn temp_path(name: &str) -> PathBuf {
    let dir =
        PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("dener-run-{}-{}", name, std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn new_run(dir: &Path) -> Run {
    Run::create(dir, &world_cfg(), &trainer_cfg(), &run_cfg(), Some(r#"{"by": "cargo"}"#)).unwrap()
}

fn read(dir: &Path, name: &str) -> Vec<u8> {
    std::fs::read(dir.join(name)).unwrap()
}

/// metrics.csv without its last column (elapsed_seconds).
fn rows(dir: &Path) -> Vec<String> {
    let text = String::from_utf8(read(dir, "metrics.csv")).unwrap();
    text.lines().map(|l| l[..l.rfind(',').unwrap()].to_string()).collect()
}

#[test]
fn the_run_config_has_the_library_defaults() {
    let c = RunConfig::new().unwrap();
    assert_eq!((c.episodes, c.checkpoint_every, c.eval_episodes, c.eval_seed), (60000, 1000, 100, 12345));
    let e = RunConfig::new().unwrap().episodes(0).validate().unwrap_err();
    assert_eq!(e.status(), sys::DENER_ERR_INVALID_ARGUMENT);
    assert!(e.message().contains("episodes = 0"), "{}", e);
}

#[test]
fn a_stopped_and_continued_run_equals_a_straight_one() {
    let (straight, stopped) = (temp_path("straight"), temp_path("stopped"));
    let info = new_run(&straight).train(None, |_| ControlFlow::Continue(())).unwrap();
    assert_eq!((info.episodes, info.checkpoint_episode, info.checkpoint_replay), (12, 12, Some(true)));
    // Where the time went: the mirrored fields reach Rust (structural facts only).
    let times = [
        info.time_act_seconds,
        info.time_env_seconds,
        info.time_store_seconds,
        info.time_update_seconds,
        info.time_episode_seconds,
        info.time_checkpoint_seconds,
        info.time_logging_seconds,
    ];
    assert!(times.iter().all(|&t| t >= 0.0) && info.time_update_seconds > 0.0, "{:?}", times);
    assert!(times.iter().sum::<f64>() <= info.elapsed_seconds + 1e-9, "{:?}", info);
    {
        let mut run = new_run(&stopped);
        let info =
            run.train(
                None,
                |m| if m.episode == 5 { ControlFlow::Break(()) } else { ControlFlow::Continue(()) },
            );
        let info = info.unwrap();
        assert!(info.stopped);
        assert_eq!((info.episodes, info.checkpoint_episode, info.metrics_rows), (6, 6, 6));
    }
    let mut run = Run::open(&stopped, None, Some(r#"{"session": 2}"#)).unwrap();
    assert_eq!(run.info().unwrap().start_episode, 6);
    assert_eq!(run.config().unwrap().episodes, 12);
    assert_eq!(run.configs().unwrap().1.batch_size, 32);
    run.train(None, |_| ControlFlow::Continue(())).unwrap();
    assert_eq!(run.progress().unwrap().episodes, 12);
    for f in ["checkpoint.safetensors", "policy.safetensors"] {
        assert!(read(&stopped, f) == read(&straight, f), "{} differs", f);
    }
    assert_eq!(rows(&stopped), rows(&straight));
    let summary = run.evaluate(None).unwrap();
    assert_eq!((summary.episodes, summary.seed), (3, 5));
    assert!(stopped.join("eval.json").is_file());
    let other = run.evaluate(Some((2, 7))).unwrap();
    assert_eq!((other.episodes, other.seed), (2, 7));
}

#[test]
fn a_panic_in_the_closure_is_resumed_after_the_checkpoint() {
    let dir = temp_path("panic");
    let mut run = new_run(&dir);
    let caught = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let _ = run.train(None, |m| {
            if m.episode == 2 {
                panic!("stop here");
            }
            ControlFlow::Continue(())
        });
    }));
    assert!(caught.is_err());
    let info = run.info().unwrap();
    assert_eq!((info.episodes, info.checkpoint_episode, info.metrics_rows), (4, 4, 4));
}

#[test]
fn errors_name_the_argument() {
    let dir = temp_path("errors");
    let bad = WorldConfig::new().unwrap().n_pursuers(0);
    let e = Run::create(&dir, &bad, &trainer_cfg(), &run_cfg(), None).unwrap_err();
    assert!(e.message().contains("n_pursuers"), "{}", e);
    assert!(!dir.exists());
    let e = Run::create(&dir, &world_cfg(), &trainer_cfg(), &run_cfg(), Some("[1]")).unwrap_err();
    assert!(e.message().contains("note_json"), "{}", e);
    let e = Run::open(&dir, None, None).unwrap_err();
    assert_eq!(e.status(), sys::DENER_ERR_IO);
    let mut run = new_run(&dir);
    assert_eq!(run.evaluate(None).unwrap_err().status(), sys::DENER_ERR_STATE);
    let e = run.train(Some(13), |_| ControlFlow::Continue(())).unwrap_err();
    assert!(e.message().contains("until"), "{}", e);
    assert_eq!(run.info().unwrap().dir, dir);
    drop(run);
    // No checkpoint yet (a run stopped before its first): a new run starts over there.
    let mut run = new_run(&dir);
    run.train(Some(4), |_| ControlFlow::Continue(())).unwrap();
    drop(run);
    let e = Run::create(&dir, &world_cfg(), &trainer_cfg(), &run_cfg(), None).unwrap_err();
    assert_eq!(e.status(), sys::DENER_ERR_STATE);
}
