//! The deployment controller through the safe API: defaults from the policy, a simulated flight
//! from takeoff to chase with the documented safety rules, estop, rejected poses.
use dener::sys;
use dener::{Deploy, DeployConfig, DeployMode, Policy, Pose, Setpoint, Trainer, TrainerConfig, WorldConfig};
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

/// An (untrained) exported policy: 3 pursuers, 1 evader, 2 obstacles in a 2 m x 2 m arena.
fn policy() -> Policy {
    // One directory per call: the tests run in parallel threads of one process.
    static CALLS: AtomicUsize = AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, Ordering::Relaxed);
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!(
        "dener-deploy-{}-{}",
        std::process::id(),
        call
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("policy.safetensors");
    let world = WorldConfig::new().unwrap().n_pursuers(3).n_obstacles(2);
    let trainer = Trainer::new(&world, &TrainerConfig::new().unwrap().hidden(16)).unwrap();
    trainer.export_policy(&path).unwrap();
    let p = Policy::load(&path).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    p
}

fn pose(t: f64, x: f64, y: f64, z: f64) -> Pose {
    Pose { t, x, y, z, yaw: 0.0 }
}

#[test]
fn a_simulated_flight_takes_off_then_chases_inside_the_fence() {
    let mut policy = policy();
    let cfg = DeployConfig::new(Some(&policy)).unwrap();
    // dener.h's defaults for arena half size L = 1.
    assert_eq!((cfg.fence_min, cfg.fence_max), ([-1.0, -1.0, 0.0], [1.0, 1.0, 1.5]));
    let (altitude, max_step, rate) = (cfg.altitude, cfg.max_step, cfg.rate_hz);

    let mut d = Deploy::new(&mut policy, &cfg).unwrap();
    assert_eq!(d.counts(), (3, 1, 2));
    assert_eq!(d.status().unwrap().n_mode[sys::DENER_DEPLOY_WAITING as usize], 3);
    d.set_obstacles(&[0.5, 0.5, -0.5, 0.5]).unwrap();

    // Drones on the ground; the evader stays put.
    let mut at = [[-0.6, -0.6, 0.0], [0.0, -0.6, 0.0], [0.6, -0.6, 0.0], [0.0, 0.7, 0.0]];
    d.takeoff().unwrap();
    let mut sp = [Setpoint::default(); 3];
    let mut previous: Option<[[f64; 3]; 3]> = None;
    let mut chasing_at = None;
    for tick in 1..=200 {
        let t = tick as f64 / rate;
        for (drone, p) in at.iter().enumerate() {
            d.set_pose(drone, &pose(t, p[0], p[1], p[2])).unwrap();
        }
        d.tick(t, &mut sp).unwrap();
        let mut now = [[0.0; 3]; 3];
        for (i, s) in sp.iter().enumerate() {
            assert_eq!(s.drone, i as i32);
            let mode = DeployMode::from_raw(s.mode).expect("a known mode");
            assert!(mode == DeployMode::Takeoff || mode == DeployMode::Chase, "tick {}: {:?}", tick, mode);
            now[i] = [s.x, s.y, s.z];
            for k in 0..3 {
                assert!(now[i][k] >= cfg.fence_min[k] - 1e-12 && now[i][k] <= cfg.fence_max[k] + 1e-12);
            }
            if let Some(prev) = previous {
                let step: f64 = (0..3).map(|k| (now[i][k] - prev[i][k]).powi(2)).sum::<f64>().sqrt();
                assert!(step <= max_step + 1e-12, "tick {}: pursuer {} moved {}", tick, i, step);
            }
            at[i] = now[i]; // a perfect drone flies to its setpoint
        }
        previous = Some(now);
        if sp.iter().all(|s| s.mode == sys::DENER_DEPLOY_CHASE) {
            chasing_at = Some(tick);
            break;
        }
    }
    // The z ramp climbs at takeoff_speed: altitude / (takeoff_speed / rate) ticks, about 34.
    let ticks = chasing_at.expect("never reached CHASE");
    assert!(ticks as f64 >= altitude / (cfg.takeoff_speed / rate) - 1.0, "CHASE after {} ticks", ticks);
    assert!(sp.iter().all(|s| (s.z - altitude).abs() < 1e-9));
    let status = d.status().unwrap();
    assert_eq!(status.ticks, ticks as i64);
    assert_eq!(status.n_mode[sys::DENER_DEPLOY_CHASE as usize], 3);

    // Emergency stop: everyone ESTOP at once, takeoff refused while engaged.
    d.estop(true).unwrap();
    let s = d.status().unwrap();
    assert!(s.estop != 0);
    assert_eq!(s.n_mode[sys::DENER_DEPLOY_ESTOP as usize], 3);
    assert_eq!(d.takeoff().unwrap_err().status(), sys::DENER_ERR_STATE);
    d.estop(false).unwrap();
    d.takeoff().unwrap();
}

#[test]
fn bad_input_is_rejected_and_counted() {
    let mut policy = policy();
    let cfg = DeployConfig::new(Some(&policy)).unwrap();
    let mut d = Deploy::new(&mut policy, &cfg).unwrap();
    d.set_pose(0, &pose(1.0, 0.0, 0.0, 0.0)).unwrap();
    let e = d.set_pose(1, &pose(1.0, f64::NAN, 0.0, 0.0)).unwrap_err();
    assert_eq!(e.status(), sys::DENER_ERR_INVALID_ARGUMENT);
    assert_eq!(
        d.set_pose(0, &pose(0.5, 0.0, 0.0, 0.0)).unwrap_err().status(),
        sys::DENER_ERR_INVALID_ARGUMENT
    );
    assert_eq!(
        d.set_pose(4, &pose(2.0, 0.0, 0.0, 0.0)).unwrap_err().status(),
        sys::DENER_ERR_INVALID_ARGUMENT
    );
    let s = d.status().unwrap();
    assert_eq!((s.poses_accepted, s.poses_rejected), (1, 3));
    let mut short = [Setpoint::default(); 2];
    assert_eq!(d.tick(2.0, &mut short).unwrap_err().status(), sys::DENER_ERR_BUFFER_TOO_SMALL);
    // dener.h: n = 2 * n_obstacles exactly.
    assert_eq!(d.set_obstacles(&[0.0; 3]).unwrap_err().status(), sys::DENER_ERR_INVALID_ARGUMENT);

    let bad = DeployConfig::new(None).unwrap().rate_hz(0.0);
    drop(d);
    assert_eq!(Deploy::new(&mut policy, &bad).unwrap_err().status(), sys::DENER_ERR_INVALID_ARGUMENT);
}
