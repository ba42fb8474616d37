//! dener-sys declares every function of the headers, and the library exports each of them:
//! taking their addresses makes the linker resolve every declaration against libdener (and
//! libdener_render), so a misspelt or missing symbol fails to link this test.
mod common;

use dener_sys::*;

macro_rules! functions {
    ($($f:ident),* $(,)?) => { vec![$((stringify!($f), $f as *const ())),*] };
}

// A table: one line per C item would bury it.
#[rustfmt::skip]
fn declared() -> Vec<(&'static str, *const ())> {
    #[allow(unused_mut)]
    let mut v = functions![
        dener_version, dener_abi_version, dener_last_error, dener_status_name,
        dener_config_field_count, dener_config_field_info_get, dener_config_kind_get,
        dener_world_config_default, dener_world_config_validate,
        dener_world_create, dener_world_destroy, dener_world_config_get, dener_world_info_get,
        dener_world_reset, dener_world_reset_seeded, dener_world_step, dener_world_observe,
        dener_world_obs_dim_get, dener_world_rewards_get, dener_world_reward_terms_get,
        dener_world_state_get, dener_world_state_set, dener_world_counters_set,
        dener_world_neighbours_get,
        dener_world_network_stats_get, dener_world_metrics_get,
        dener_vecenv_config_default, dener_vecenv_create, dener_vecenv_destroy,
        dener_vecenv_info_get, dener_vecenv_reset, dener_vecenv_step, dener_vecenv_world_get,
        dener_trainer_config_default, dener_trainer_config_validate, dener_trainer_create,
        dener_trainer_destroy, dener_trainer_train, dener_trainer_stop_callback_set, dener_trainer_progress_get, dener_trainer_act,
        dener_trainer_config_get, dener_trainer_save, dener_trainer_load,
        dener_trainer_export_policy,
        dener_policy_load, dener_policy_destroy, dener_policy_world_config_get, dener_policy_act,
        dener_eval_config_default, dener_policy_evaluate, dener_eval_report_json,
        dener_run_config_default, dener_run_config_validate, dener_run_create, dener_run_open,
        dener_run_destroy, dener_run_train, dener_run_evaluate, dener_run_info_get,
        dener_run_config_get, dener_run_trainer_get,
        dener_deploy_config_default, dener_policy_deploy_config_get, dener_deploy_create,
        dener_deploy_destroy, dener_deploy_counts_get, dener_deploy_pose_set,
        dener_deploy_obstacles_set, dener_deploy_takeoff, dener_deploy_land, dener_deploy_estop,
        dener_deploy_tick, dener_deploy_status_get,
    ];
    #[cfg(feature = "render")]
    v.extend(functions![
        dener_render_abi_version, dener_render_last_error, dener_render_options_default,
        dener_render_options_validate, dener_render_options_field_count,
        dener_render_options_field_info_get, dener_render_layout_get, dener_render_snapshot_png,
        dener_render_snapshot_rgb, dener_render_recorder_create, dener_render_recorder_destroy,
        dener_render_recorder_capture, dener_render_recorder_frame_count_get,
        dener_render_recorder_clear, dener_render_recorder_frame_rgb,
        dener_render_recorder_trajectory_png, dener_render_recorder_trajectory_rgb,
        dener_render_video_mp4_supported_get, dener_render_recorder_video,
    ]);
    v
}

#[test]
fn every_header_function_is_declared_and_links() {
    let declared = declared();
    for (name, address) in &declared {
        assert!(!address.is_null(), "{} resolved to NULL", name);
    }
    let mut rust: Vec<&str> = declared.iter().map(|d| d.0).collect();
    rust.sort_unstable();
    let mut header: Vec<String> = common::headers().iter().flat_map(|t| common::parse(t).functions).collect();
    header.sort();
    assert!(header.len() >= 40, "the header reader found too few functions: {:?}", header);
    let missing: Vec<&String> = header.iter().filter(|h| !rust.contains(&h.as_str())).collect();
    let extra: Vec<&&str> = rust.iter().filter(|r| !header.iter().any(|h| h == *r)).collect();
    assert!(
        missing.is_empty() && extra.is_empty(),
        "the headers declare {:?}, which dener-sys lacks (declare them in src/ and list them here); \
         dener-sys declares {:?}, which the headers do not",
        missing,
        extra
    );
    assert_eq!(rust.len(), header.len(), "a function is declared twice");
}

#[test]
fn the_library_has_the_abi_these_declarations_were_written_for() {
    // The safe crate refuses a mismatch at run time; this is the same fact for the raw crate.
    assert_eq!(unsafe { dener_abi_version() }, DENER_ABI_VERSION);
    #[cfg(feature = "render")]
    assert_eq!(unsafe { dener_render_abi_version() }, DENER_RENDER_ABI_VERSION);
}
