//! The renderer through the safe API (feature "render"): pixels where render.h's geometry puts
//! the bodies, PNG files, the recorder, and its own error messages.
#![cfg(feature = "render")]

use dener::render::{self, Recorder, RenderOptions, VideoFormat};
use dener::sys;
use dener::{StepOutputs, VecEnv, VecEnvConfig, World, WorldConfig};
use std::path::PathBuf;

fn temp_dir(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!(
        "dener-render-{}-{}",
        name,
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Two pursuers, the evader and one obstacle at known places, nothing overlapping.
fn placed_world() -> World {
    let cfg = WorldConfig::new().unwrap().n_pursuers(2).n_obstacles(1).seed(1);
    let mut w = World::new(&cfg).unwrap();
    let pos = [-0.5, 0.5, 0.5, 0.5, 0.3, -0.2];
    w.set_state(Some(&pos), None, Some(&[-0.4, -0.5])).unwrap();
    w
}

/// The pixel of world point (x, y) by render.h's formulas, with the default view
/// (h = 1.1 L around (0, 0)).
fn pixel_of(opts: &RenderOptions, arena: f64, x: f64, y: f64) -> (usize, usize) {
    let (w, h, m) = (opts.width as f64, opts.height as f64, opts.margin as f64);
    let s = (w.min(h) - 2.0 * m) / (2.0 * 1.1 * arena);
    (((w - 1.0) / 2.0 + s * x).round() as usize, ((h - 1.0) / 2.0 - s * y).round() as usize)
}

#[test]
fn bodies_are_drawn_in_their_colours_where_the_geometry_says() {
    let w = placed_world();
    let opts = RenderOptions::new().unwrap().width(400).height(300).margin(28).show_edges(false);
    let img = render::snapshot_image(&w, Some(&opts)).unwrap();
    assert_eq!((img.width, img.height, img.rgb.len()), (400, 300, 400 * 300 * 3));
    let at = |x: f64, y: f64| {
        let (u, v) = pixel_of(&opts, 1.0, x, y);
        img.pixel(u, v)
    };
    assert_eq!(at(-0.5, 0.5), opts.pursuer_rgb);
    assert_eq!(at(0.5, 0.5), opts.pursuer_rgb);
    assert_eq!(at(0.3, -0.2), opts.evader_rgb);
    assert_eq!(at(-0.4, -0.5), opts.obstacle_rgb);
    assert_eq!(at(0.0, 0.0), opts.background_rgb);
    assert_eq!(opts.evader_rgb, [44, 160, 44], "render.h's default evader colour");

    let l = render::layout(&w, Some(&opts)).unwrap();
    assert_eq!((l.width, l.height), (400, 300));
    assert!((l.pixels_per_metre - (300.0 - 56.0) / 2.2).abs() < 1e-9);
}

#[test]
fn the_same_state_gives_the_same_pixels_through_a_view_and_a_png() {
    let dir = temp_dir("png");
    let w = placed_world();
    let opts = RenderOptions::new().unwrap().width(120).height(100).margin(8).title("dener from Rust");
    let a = render::snapshot_image(&w, Some(&opts)).unwrap();
    let b = render::snapshot_image(w.view(), Some(&opts)).unwrap();
    assert_eq!(a, b);
    let untitled = render::snapshot_image(&w, Some(&opts.clone().title(""))).unwrap();
    assert_ne!(a, untitled, "the title was not drawn");

    let path = dir.join("snap.png");
    render::snapshot_png(&w, Some(&opts), &path).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn render_errors_carry_the_renderers_message() {
    let w = placed_world();
    let bad = RenderOptions::new().unwrap().width(3);
    let e = render::snapshot_image(&w, Some(&bad)).unwrap_err();
    assert_eq!(e.status(), sys::DENER_ERR_INVALID_ARGUMENT);
    assert!(e.message().contains("width"), "{}", e);
    assert!(bad.validate().is_err());
    let e = render::snapshot_rgb(&w, None, &mut [0u8; 10]).unwrap_err();
    assert_eq!(e.status(), sys::DENER_ERR_BUFFER_TOO_SMALL);
    let e = render::snapshot_png(&w, None, "/nonexistent-dir/x.png").unwrap_err();
    assert_eq!(e.status(), sys::DENER_ERR_IO);
    let nul = RenderOptions::new().unwrap().title("a\0b");
    assert_eq!(nul.validate().unwrap_err().status(), sys::DENER_ERR_INVALID_ARGUMENT);
}

#[test]
fn a_recorder_draws_a_vecenv_episode() {
    let dir = temp_dir("rec");
    let cfg = WorldConfig::new().unwrap().n_pursuers(2).n_obstacles(1).episode_length(4);
    let mut env = VecEnv::new(&cfg, &VecEnvConfig::new().unwrap().n_worlds(2)).unwrap();
    env.reset(2, None).unwrap();
    let opts = RenderOptions::new().unwrap().width(64).height(64).margin(4);
    let mut rec = Recorder::new(env.world(1).unwrap(), Some(&opts)).unwrap();
    assert_eq!(rec.trajectory_image().unwrap_err().status(), sys::DENER_ERR_STATE);
    let actions = vec![0.5; 2 * env.dims().n_agents * 2];
    let start = render::snapshot_image(env.world(1).unwrap(), Some(&opts)).unwrap();
    for _ in 0..3 {
        rec.capture(env.world(1).unwrap()).unwrap();
        env.step(&actions, StepOutputs::default()).unwrap();
    }
    assert_eq!(rec.frame_count().unwrap(), 3);
    assert_eq!(rec.frame_image(0).unwrap(), start, "a frame is drawn as a snapshot of its state");
    assert_ne!(rec.frame_image(0).unwrap(), rec.frame_image(2).unwrap(), "the agents did not move");
    assert_eq!(rec.frame_image(3).unwrap_err().status(), sys::DENER_ERR_INVALID_ARGUMENT);
    let traj = rec.trajectory_image().unwrap();
    assert_eq!(traj.rgb.len(), 64 * 64 * 3);
    assert_eq!(rec.video(dir.join("episode.avi"), 10.0).unwrap(), VideoFormat::AviMjpg);
    assert!(dir.join("episode.avi").exists());
    rec.clear().unwrap();
    assert_eq!(rec.frame_count().unwrap(), 0);
    let _ = std::fs::remove_dir_all(&dir);
}
