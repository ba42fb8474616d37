//! The README's Rust example, run as it is: the code between the markers below must be the
//! README's ```rust block (section "Using it from Rust") character for character, and it runs.

// README snippet: begin
use dener::{Protocol, Trainer, TrainerConfig, World, WorldConfig};
use std::ops::ControlFlow;

fn main() -> Result<(), dener::Error> {
    // Configs start from the library's defaults; builder methods set dener.h's fields.
    let world_cfg = WorldConfig::new()?.n_pursuers(3).protocol(Protocol::Knn).knn_k(2).seed(1);
    let train_cfg = TrainerConfig::new()?.learning_starts(500).batch_size(64).update_every(25);

    let mut trainer = Trainer::new(&world_cfg, &train_cfg)?;
    trainer.train(40, |m| {
        if (m.episode + 1) % 10 == 0 {
            println!("episode {}: mean distance {:.3} m", m.episode + 1, m.dist_mean);
        }
        ControlFlow::Continue(()) // Break(()) stops training
    })?;

    // The deterministic actors on a fresh world, through caller-owned slices:
    // observations [n_agents][obs_stride] in, actions [n_agents][2] out.
    let mut world = World::new(&world_cfg)?;
    let d = *world.dims();
    let mut obs = vec![0.0; d.n_agents * d.obs_stride];
    let mut actions = vec![0.0; d.n_agents * 2];
    for _ in 0..d.episode_length {
        world.observe(&mut obs)?;
        trainer.act(&obs, &mut actions, false)?;
        world.step(&actions)?;
    }
    let m = world.metrics()?;
    println!(
        "distance to the evader: min {:.3}, mean {:.3}, max {:.3} m",
        m.dist_min, m.dist_mean, m.dist_max
    );
    Ok(())
}
// README snippet: end

#[test]
fn the_readme_example_runs() {
    main().unwrap();
}

#[test]
fn the_readme_shows_this_code() {
    let this = include_str!("readme.rs");
    let begin = this.find("// README snippet: begin\n").unwrap() + "// README snippet: begin\n".len();
    let end = this.find("// README snippet: end").unwrap();
    let code = &this[begin..end];

    let readme_path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../README.md");
    let readme = std::fs::read_to_string(readme_path).expect("README.md of the source tree");
    let section =
        readme.find("\n## Using it from Rust").expect("README has no \"## Using it from Rust\" section");
    let rest = &readme[section + 1..];
    let rest = &rest[..rest[3..].find("\n## ").map_or(rest.len(), |i| i + 3)];
    let open = rest.find("```rust\n").expect("no ```rust block in the Rust section") + "```rust\n".len();
    let close = open + rest[open..].find("```").expect("unclosed ```rust block");
    assert_eq!(&rest[open..close], code, "README's Rust block differs from tests/readme.rs");
}
