//! The Rust mirrors in dener-sys have the C compiler's layout: every struct's size and alignment,
//! every field's offset and size, and every constant's value, as printed by layout_probe.c
//! compiled from the headers. A third test reads the headers to prove that the Rust side (and
//! so the probe, whose lines must all match) leaves no struct, field or constant out.
//!
//! The probe is the program in `DENER_LAYOUT_PROBE` (CMake builds it with the project's C
//! compiler), else it is compiled here with `$CC` (default cc) against the headers.
mod common;

use dener_sys::*;
use std::collections::BTreeMap;
use std::mem::{align_of, size_of, MaybeUninit};
use std::path::PathBuf;
use std::process::Command;

struct Layout {
    name: &'static str,
    size: usize,
    align: usize,
    fields: Vec<(&'static str, usize, usize)>,
}

fn size_of_pointee<F>(_: *const F) -> usize {
    size_of::<F>()
}

// offset_of! is newer than Debian 12's rustc 1.63: take the field's address in an uninitialised
// value instead (addr_of! makes no reference, so nothing uninitialised is read).
macro_rules! layout {
    ($t:ident { $($f:ident),* $(,)? }) => {{
        let value = MaybeUninit::<$t>::uninit();
        let base = value.as_ptr();
        let fields = vec![$({
            let field = unsafe { std::ptr::addr_of!((*base).$f) };
            (stringify!($f), field as usize - base as usize, size_of_pointee(field))
        }),*];
        Layout { name: stringify!($t), size: size_of::<$t>(), align: align_of::<$t>(), fields }
    }};
}

// A reflected struct's layout from the member list its reflected_struct! (or config_struct!)
// definition keeps.
macro_rules! config_layout {
    ($t:ident) => {{
        let mut fields = vec![("struct_size", 0, size_of::<u32>())];
        fields.extend($t::field_layout());
        Layout { name: stringify!($t), size: size_of::<$t>(), align: align_of::<$t>(), fields }
    }};
}

/// The config structs: the probe leaves them out, config_structs_match_the_library checks them.
const CONFIG_STRUCTS: [&str; 5] = [
    "dener_world_config",
    "dener_vecenv_config",
    "dener_trainer_config",
    "dener_deploy_config",
    "dener_run_config",
];

// A table: one line per C item would bury it.
#[rustfmt::skip]
fn rust_layouts() -> Vec<Layout> {
    #[allow(unused_mut)]
    let mut v = vec![
        config_layout!(dener_world_config),
        config_layout!(dener_vecenv_config),
        config_layout!(dener_trainer_config),
        config_layout!(dener_deploy_config),
        config_layout!(dener_run_config),
        layout!(dener_config_field_info {
            struct_size, name, doc, value_type, count, offset, size, range, min, max, default_value,
            n_names, names,
        }),
        layout!(dener_world_info {
            struct_size, n_agents, n_pursuers, n_evaders, n_obstacles, action_dim, obs_stride,
            obs_dim_pursuer, obs_dim_evader, n_reward_terms, episode_length, steps, episode,
            rng_state,
        }),
        layout!(dener_network_stats { struct_size, n_edges, mean_degree, reach_share, mean_r_np }),
        layout!(dener_step_metrics { struct_size, dist_min, dist_mean, dist_max, captures }),
        layout!(dener_episode_metrics {
            struct_size, episode, env_steps, update_rounds, pursuer_reward, evader_reward,
            pursuer_terms, evader_terms, dist_min, dist_mean, dist_max, captures, mean_degree,
            reach_share, critic_loss, actor_loss, noise_std, elapsed_seconds,
        }),
        layout!(dener_eval_config { struct_size, episodes, seed }),
        layout!(dener_eval_episode { dist_min, dist_mean, dist_max, captures, mean_degree, reach_share }),
        layout!(dener_eval_report {
            struct_size, episodes, seed, steps_per_episode, dist_min_mean, dist_min_std,
            dist_mean_mean, dist_mean_std, dist_max_mean, dist_max_std, capture_rate,
            captures_mean, captures_std, mean_degree_mean, mean_degree_std, reach_share_mean,
            reach_share_std, seconds,
        }),
        layout!(dener_deploy_pose { t, x, y, z, yaw }),
        layout!(dener_deploy_setpoint { drone, mode, x, y, z, yaw, vx, vy }),
        layout!(dener_deploy_status {
            struct_size, ticks, poses_accepted, poses_rejected, estop, n_mode, setpoints_rejected,
            tracking_failures,
        }),
        layout!(dener_run_info {
            struct_size, dir, episodes, start_episode, metrics_rows, checkpoint_episode,
            checkpoint_replay, stopped, elapsed_seconds, checkpoint_seconds, time_act_seconds,
            time_env_seconds, time_store_seconds, time_update_seconds, time_episode_seconds,
            time_checkpoint_seconds, time_logging_seconds,
        }),
    ];
    #[cfg(feature = "render")]
    v.extend(vec![
        config_layout!(dener_render_options),
        layout!(dener_render_layout {
            struct_size, width, height, view_half_size, pixels_per_metre, center_col,
            center_row, scale_bar_metres, scale_bar_pixels, scale_bar_col, scale_bar_row,
        }),
    ]);
    v
}

macro_rules! constants {
    ($($c:ident),* $(,)?) => { vec![$((stringify!($c), $c as i64)),*] };
}

// A table: one line per C item would bury it.
#[rustfmt::skip]
fn rust_constants() -> Vec<(&'static str, i64)> {
    #[allow(unused_mut)]
    let mut v = constants![
        DENER_VERSION_MAJOR, DENER_VERSION_MINOR, DENER_VERSION_PATCH, DENER_ABI_VERSION,
        DENER_OK, DENER_ERR_INVALID_ARGUMENT, DENER_ERR_NULL_POINTER, DENER_ERR_BUFFER_TOO_SMALL,
        DENER_ERR_STRUCT_SIZE, DENER_ERR_OUT_OF_MEMORY, DENER_ERR_IO, DENER_ERR_FORMAT,
        DENER_ERR_STATE, DENER_ERR_INTERNAL,
        DENER_OBS_MPE, DENER_OBS_LOCAL, DENER_REWARD_MPE, DENER_REWARD_DENER,
        DENER_PROTOCOL_NONE, DENER_PROTOCOL_CR, DENER_PROTOCOL_KNN,
        DENER_NP_WALKS, DENER_NP_SHORTEST, DENER_BOUND_EXP, DENER_BOUND_MPE_SCALED,
        DENER_CAPTURE_SHARED, DENER_CAPTURE_INDIVIDUAL, DENER_INTEGRATION_OPENAI, DENER_INTEGRATION_MPE2,
        DENER_TERM_BOUND, DENER_TERM_COLLISION, DENER_TERM_CAPTURE, DENER_TERM_DISTANCE,
        DENER_TERM_NETWORK, DENER_TERM_COUNT,
        DENER_CRITIC_STATE, DENER_CRITIC_OBS, DENER_ALGORITHM_MADDPG, DENER_ALGORITHM_MAPPO,
        DENER_CONFIG_WORLD, DENER_CONFIG_VECENV, DENER_CONFIG_TRAINER, DENER_CONFIG_DEPLOY,
        DENER_CONFIG_RUN, DENER_CONFIG_KIND_COUNT, DENER_FIELD_INT32, DENER_FIELD_INT64, DENER_FIELD_UINT64,
        DENER_FIELD_DOUBLE, DENER_FIELD_BOOL, DENER_FIELD_ENUM, DENER_FIELD_UINT8, DENER_FIELD_UINT32,
        DENER_FIELD_STRING, DENER_FIELD_STRING_LIST,
        DENER_RANGE_ANY, DENER_RANGE_CLOSED, DENER_RANGE_ABOVE,
        DENER_DEPLOY_WAITING, DENER_DEPLOY_TAKEOFF, DENER_DEPLOY_CHASE, DENER_DEPLOY_HOLD,
        DENER_DEPLOY_LAND, DENER_DEPLOY_LANDED, DENER_DEPLOY_ESTOP, DENER_DEPLOY_MODE_COUNT,
    ];
    #[cfg(feature = "render")]
    v.extend(constants![DENER_RENDER_ABI_VERSION, DENER_VIDEO_MP4, DENER_VIDEO_AVI_MJPG]);
    v
}

/// Names that belong to render.h: ignored when the "render" feature is off.
fn is_render(name: &str) -> bool {
    name.starts_with("dener_render") || name.starts_with("DENER_RENDER") || name.starts_with("DENER_VIDEO")
}

/// The probe's output, made once per process: the tests run in parallel threads.
fn probe_output() -> String {
    static OUTPUT: std::sync::Mutex<Option<String>> = std::sync::Mutex::new(None);
    let mut cached = OUTPUT.lock().unwrap_or_else(|e| e.into_inner());
    cached.get_or_insert_with(run_probe).clone()
}

fn run_probe() -> String {
    let (program, compiled_here) = match std::env::var_os("DENER_LAYOUT_PROBE").filter(|p| !p.is_empty()) {
        Some(p) => (PathBuf::from(p), false),
        None => (compile_probe(), true),
    };
    let out = Command::new(&program)
        .output()
        .unwrap_or_else(|e| panic!("cannot run the layout probe {}: {}", program.display(), e));
    if compiled_here {
        let _ = std::fs::remove_file(&program);
    }
    assert!(out.status.success(), "{} failed: {:?}", program.display(), out);
    String::from_utf8(out.stdout).expect("probe output is ASCII")
}

fn compile_probe() -> PathBuf {
    let source = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/layout_probe.c");
    let program =
        PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("dener_layout_probe.{}", std::process::id()));
    let cc = std::env::var_os("CC").filter(|c| !c.is_empty()).unwrap_or_else(|| "cc".into());
    let mut cmd = Command::new(&cc);
    cmd.arg("-std=c99").arg("-Wall").arg("-Werror");
    for dir in common::include_dirs() {
        cmd.arg("-I").arg(dir);
    }
    cmd.arg(&source).arg("-o").arg(&program);
    let status =
        cmd.status().unwrap_or_else(|e| panic!("cannot run {:?} (set CC or DENER_LAYOUT_PROBE): {}", cc, e));
    assert!(status.success(), "compiling {} failed", source.display());
    program
}

struct Probe {
    structs: BTreeMap<String, (usize, usize)>,
    fields: BTreeMap<String, Vec<(String, usize, usize)>>,
    constants: BTreeMap<String, i64>,
}

fn probe() -> Probe {
    let mut p = Probe { structs: BTreeMap::new(), fields: BTreeMap::new(), constants: BTreeMap::new() };
    for line in probe_output().lines() {
        let w: Vec<&str> = line.split(' ').collect();
        let num = |i: usize| w[i].parse::<usize>().unwrap_or_else(|_| panic!("bad probe line {:?}", line));
        match (w[0], w.len()) {
            ("struct", 4) => {
                p.structs.insert(w[1].to_string(), (num(2), num(3)));
            }
            ("field", 4) => {
                let (s, f) = w[1].split_once('.').expect("field line without '.'");
                p.fields.entry(s.to_string()).or_default().push((f.to_string(), num(2), num(3)));
            }
            ("const", 3) => {
                p.constants.insert(w[1].to_string(), w[2].parse().expect("integer constant"));
            }
            _ => panic!("bad probe line {:?}", line),
        }
    }
    if !cfg!(feature = "render") {
        p.structs.retain(|k, _| !is_render(k));
        p.fields.retain(|k, _| !is_render(k));
        p.constants.retain(|k, _| !is_render(k));
    }
    p
}

#[test]
fn struct_layouts_match_the_c_compiler() {
    let p = probe();
    let rust: Vec<Layout> = rust_layouts().into_iter().filter(|l| !CONFIG_STRUCTS.contains(&l.name)).collect();
    let rust_names: Vec<&str> = rust.iter().map(|l| l.name).collect();
    let c_names: Vec<&str> = p.structs.keys().map(String::as_str).collect();
    let mut sorted = rust_names.clone();
    sorted.sort_unstable();
    assert_eq!(sorted, c_names, "structs in Rust vs in the probe");
    for l in &rust {
        assert_eq!((l.size, l.align), p.structs[l.name], "{}: (size, align) Rust vs C", l.name);
        let c_fields = &p.fields[l.name];
        let rust_fields: Vec<(String, usize, usize)> =
            l.fields.iter().map(|&(f, o, s)| (f.to_string(), o, s)).collect();
        assert_eq!(&rust_fields, c_fields, "{}: (field, offset, size) Rust vs C", l.name);
    }
}

/// Every config struct has the library's layout: its size, and each member's name, offset and
/// size as dener_config_field_info_get reports them, in order.
#[test]
fn config_structs_match_the_library() {
    let rust = rust_layouts();
    let kinds = [
        dener_world_config::CONFIG_KIND,
        dener_vecenv_config::CONFIG_KIND,
        dener_trainer_config::CONFIG_KIND,
        dener_deploy_config::CONFIG_KIND,
        dener_run_config::CONFIG_KIND,
    ];
    for (name, kind) in CONFIG_STRUCTS.iter().zip(kinds) {
        let l = rust.iter().find(|l| l.name == *name).expect("a config struct missing from rust_layouts");
        let mut size = 0usize;
        assert_eq!(unsafe { dener_config_kind_get(kind, std::ptr::null_mut(), &mut size) }, DENER_OK);
        assert_eq!(l.size, size, "{}: size Rust vs the library", name);
        let mut n = 0i32;
        assert_eq!(unsafe { dener_config_field_count(kind, &mut n) }, DENER_OK);
        let library = library_fields(n, |i, f| unsafe { dener_config_field_info_get(kind, i, f) });
        let rust_fields: Vec<(String, usize, usize)> =
            l.fields.iter().map(|&(f, o, s)| (f.to_string(), o, s)).collect();
        assert_eq!(rust_fields, library, "{}: (field, offset, size) Rust vs the library", name);
    }
}

/// (name, offset, size) of every member as a library's reflection reports it, struct_size first.
fn library_fields(
    count: i32,
    info: impl Fn(i32, &mut dener_config_field_info) -> dener_status,
) -> Vec<(String, usize, usize)> {
    let mut out = vec![("struct_size".to_string(), 0usize, 4usize)];
    for i in 0..count {
        let mut f: dener_config_field_info = unsafe { std::mem::zeroed() };
        f.struct_size = size_of::<dener_config_field_info>() as u32;
        assert_eq!(info(i, &mut f), DENER_OK);
        let field = unsafe { std::ffi::CStr::from_ptr(f.name) }.to_str().unwrap().to_string();
        out.push((field, f.offset as usize, f.size as usize));
    }
    out
}

/// dener_render_options has the renderer's layout: each member's name, offset and size as
/// dener_render_options_field_info_get reports them, in order, and a size the library accepts.
/// (struct_layouts_match_the_c_compiler checks it against the C compiler too.)
#[cfg(feature = "render")]
#[test]
fn render_options_match_the_library() {
    let rust = rust_layouts();
    let l =
        rust.iter().find(|l| l.name == "dener_render_options").expect("dener_render_options in rust_layouts");
    let mut n = 0i32;
    assert_eq!(unsafe { dener_render_options_field_count(&mut n) }, DENER_OK);
    let library = library_fields(n, |i, f| unsafe { dener_render_options_field_info_get(i, f) });
    let rust_fields: Vec<(String, usize, usize)> =
        l.fields.iter().map(|&(f, o, s)| (f.to_string(), o, s)).collect();
    assert_eq!(rust_fields, library, "dener_render_options: (field, offset, size) Rust vs the library");
    let mut opts = MaybeUninit::<dener_render_options>::zeroed();
    assert_eq!(
        unsafe { dener_render_options_default(opts.as_mut_ptr(), l.size) },
        DENER_OK,
        "size Rust vs the library"
    );
}

#[test]
fn constants_match_the_c_compiler() {
    let p = probe();
    let rust: BTreeMap<String, i64> = rust_constants().into_iter().map(|(n, v)| (n.to_string(), v)).collect();
    assert_eq!(rust, p.constants, "constants Rust vs C");
    assert_eq!(DENER_TERM_COUNT_USIZE as i64, p.constants["DENER_TERM_COUNT"]);
    assert_eq!(DENER_DEPLOY_MODE_COUNT_USIZE as i64, p.constants["DENER_DEPLOY_MODE_COUNT"]);
}

#[test]
fn nothing_in_the_headers_is_left_out() {
    let mut structs = Vec::new();
    let mut constants = Vec::new();
    let mut version = None;
    for text in common::headers() {
        let h = common::parse(&text);
        structs.extend(h.structs);
        constants.extend(h.constants);
        for line in text.lines() {
            if let Some(v) = line.trim().strip_prefix("#define DENER_VERSION \"") {
                version = Some(v.trim_end_matches('"').to_string());
            }
        }
    }
    assert!(structs.len() >= 7 && constants.len() >= 30, "the header reader found too little: {:?}", structs);

    let rust: Vec<(String, Vec<String>)> = rust_layouts()
        .iter()
        .map(|l| (l.name.to_string(), l.fields.iter().map(|f| f.0.to_string()).collect()))
        .collect();
    for s in &structs {
        assert!(rust.contains(s), "the header's struct {} {:?} is not mirrored field for field in dener-sys (src/ and this test's list)", s.0, s.1);
    }
    assert_eq!(rust.len(), structs.len(), "dener-sys has structs the headers do not");

    let mut header_constants = constants.clone();
    header_constants.sort();
    let mut rust_constants: Vec<String> = rust_constants().iter().map(|c| c.0.to_string()).collect();
    rust_constants.sort();
    let missing: Vec<&String> = header_constants.iter().filter(|c| !rust_constants.contains(c)).collect();
    let extra: Vec<&String> = rust_constants.iter().filter(|c| !header_constants.contains(c)).collect();
    assert!(
        missing.is_empty() && extra.is_empty(),
        "the headers define {:?}, which dener-sys lacks (and this test's list); dener-sys has {:?}, \
         which the headers do not",
        missing,
        extra
    );

    let version = version.expect("#define DENER_VERSION not found");
    assert_eq!(DENER_VERSION, format!("{}\0", version).as_bytes());
}
