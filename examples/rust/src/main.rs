//! examples/rust - train a tiny swarm with dener from Rust, then evaluate it.
//!
//! 3 pursuers chase 1 evader among 2 obstacles (2 m x 2 m, kNN-DeNeR with k = 2). MADDPG trains
//! for a few hundred episodes (a few seconds), the actors are exported to a policy file and loaded
//! back, and the untrained and the trained actors are evaluated on the same episodes: every agent
//! acts on its own observation alone, as a deployed drone would. Prints the paper's Table II
//! distances (per step the min / mean / max over pursuers of the distance to the evader, averaged
//! over the episode, then over the episodes) and the capture rate, from the library's evaluation
//! (`Policy::evaluate`, i.e. dener_policy_evaluate: the numbers `dener eval` prints).
//!
//! Usage:  dener-example [EPISODES] [--snapshot PATH]
//! Run:    DENER_LIB_DIR=<directory of libdener.so> cargo run --offline -- 300
use dener::render::{self, RenderOptions};
use dener::{EvalOptions, Policy, Protocol, Trainer, TrainerConfig, World, WorldConfig};
use std::error::Error;
use std::ops::ControlFlow;
use std::path::PathBuf;

const EVAL_EPISODES: u64 = 20;
const EVAL_SEED: u64 = 12345;

/// Table II of one policy.
struct Eval {
    dist: [f64; 3],
    capture_rate: f64,
}

fn main() -> Result<(), Box<dyn Error>> {
    let mut episodes: u64 = 300;
    let mut snapshot: Option<PathBuf> = None;
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        if arg == "--snapshot" {
            snapshot = Some(args.next().ok_or("--snapshot needs a path")?.into());
        } else {
            episodes = arg.parse().map_err(|_| format!("not a number of episodes: {}", arg))?;
        }
    }
    println!("dener {} (ABI {})", dener::version(), dener::abi_version());

    let world_cfg = WorldConfig::new()?.n_pursuers(3).n_obstacles(2).protocol(Protocol::Knn).knn_k(2).seed(1);
    let train_cfg = TrainerConfig::new()?
        .batch_size(256)
        .learning_starts(2500)
        .update_every(25)
        .noise_decay_episodes(episodes as i64)
        .n_worlds(2)
        .seed(7);
    let mut trainer = Trainer::new(&world_cfg, &train_cfg)?;

    let dir = std::env::temp_dir().join(format!("dener-example-rust-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let untrained_path = dir.join("untrained.safetensors");
    trainer.export_policy(&untrained_path)?;

    trainer.train(episodes, |m| {
        if (m.episode + 1) % 100 == 0 {
            println!(
                "episode {:5}: pursuer reward {:8.2}, distance min/mean/max {:.3} / {:.3} / {:.3} m, {} update rounds",
                m.episode + 1,
                m.pursuer_reward,
                m.dist_min,
                m.dist_mean,
                m.dist_max,
                m.update_rounds
            );
        }
        ControlFlow::Continue(())
    })?;
    let trained_path = dir.join("policy.safetensors");
    trainer.export_policy(&trained_path)?;

    let untrained = evaluate(&mut Policy::load(&untrained_path)?)?;
    let mut policy = Policy::load(&trained_path)?;
    let trained = evaluate(&mut policy)?;
    std::fs::remove_dir_all(&dir)?;

    println!("{} evaluation episodes from seed {}, deterministic actors:", EVAL_EPISODES, EVAL_SEED);
    println!("  distance to the evader (m)   trained   untrained");
    for (k, name) in ["Min", "Ave", "Max"].iter().enumerate() {
        println!("  {:<27} {:8.3}   {:9.3}", name, trained.dist[k], untrained.dist[k]);
    }
    println!(
        "  {:<27} {:7.0} %   {:7.0} %",
        "capture rate",
        100.0 * trained.capture_rate,
        100.0 * untrained.capture_rate
    );

    if let Some(path) = snapshot {
        let world = last_episode(&mut policy)?;
        let opts = RenderOptions::new()?.title("examples/rust: the last evaluation episode");
        render::snapshot_png(&world, Some(&opts), &path)?;
        println!("snapshot: {}", path.display());
    }
    Ok(())
}

/// The library's Table II evaluation of EVAL_EPISODES episodes from EVAL_SEED in the policy's
/// own world config.
fn evaluate(policy: &mut Policy) -> Result<Eval, dener::Error> {
    let r = policy.evaluate(&EvalOptions { episodes: EVAL_EPISODES, seed: EVAL_SEED, world: None })?;
    let s = &r.summary;
    Ok(Eval { dist: [s.dist_min_mean, s.dist_mean_mean, s.dist_max_mean], capture_rate: s.capture_rate })
}

/// The last evaluation episode played again, step by step, for the snapshot: every agent on its
/// own observation row, as the evaluation plays it. Returns the world at its last step.
fn last_episode(policy: &mut Policy) -> Result<World, dener::Error> {
    let mut world = World::new(&policy.world_config()?)?;
    let d = *world.dims();
    let mut obs = vec![0.0; d.n_agents * d.obs_stride];
    let mut actions = vec![0.0; 2 * d.n_agents];
    world.reset_seeded(EVAL_SEED + EVAL_EPISODES - 1)?;
    for _ in 0..d.episode_length {
        world.observe(&mut obs)?;
        for a in 0..d.n_agents {
            let u = policy.act(a, &obs[a * d.obs_stride..(a + 1) * d.obs_stride])?;
            actions[2 * a..2 * a + 2].copy_from_slice(&u);
        }
        world.step(&actions)?;
    }
    Ok(world)
}
