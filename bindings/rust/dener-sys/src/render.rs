//! libdener_render's C ABI (dener/render.h). Its errors are in dener_render_last_error(), not
//! dener_last_error().
use crate::{c_char, dener_config_field_info, dener_status, dener_world};
use std::marker::{PhantomData, PhantomPinned};

/// The ABI major these declarations were written for (`DENER_RENDER_ABI_VERSION`).
pub const DENER_RENDER_ABI_VERSION: i32 = 2;

pub type dener_video_format = i32;
pub const DENER_VIDEO_MP4: dener_video_format = 1;
pub const DENER_VIDEO_AVI_MJPG: dener_video_format = 2;

/// An episode's states, drawn as a trajectory image or a video.
#[repr(C)]
pub struct dener_render_recorder {
    _data: [u8; 0],
    _marker: PhantomData<(*mut u8, PhantomPinned)>,
}

reflected_struct! {
    /// The renderer describes it itself (dener_render_options_field_info_get); tests/layout.rs
    /// checks this mirror against that description and against the C compiler.
    #[derive(Clone, Copy, Debug, PartialEq)]
    dener_render_options => {
        pub width: i32,
        pub height: i32,
        pub margin: i32,
        pub view_half_size: f64,
        pub view_center: [f64; 2],
        pub show_edges: i32,
        pub show_cr_circles: i32,
        pub show_scale_bar: i32,
        pub show_legend: i32,
        pub show_arena: i32,
        pub show_time: i32,
        pub highlight_evader: i32,
        pub line_thickness: i32,
        pub font_scale: f64,
        /// NUL-terminated ASCII or NULL; copied by every call that takes the options.
        pub title: *const c_char,
        pub pursuer_rgb: [u8; 3],
        pub evader_rgb: [u8; 3],
        pub obstacle_rgb: [u8; 3],
        pub edge_rgb: [u8; 3],
        pub background_rgb: [u8; 3],
        pub text_rgb: [u8; 3],
    }
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct dener_render_layout {
    pub struct_size: u32,
    pub width: i32,
    pub height: i32,
    pub view_half_size: f64,
    pub pixels_per_metre: f64,
    pub center_col: f64,
    pub center_row: f64,
    pub scale_bar_metres: f64,
    pub scale_bar_pixels: i32,
    pub scale_bar_col: i32,
    pub scale_bar_row: i32,
}

extern "C" {
    pub fn dener_render_abi_version() -> i32;
    pub fn dener_render_last_error() -> *const c_char;

    pub fn dener_render_options_default(opts: *mut dener_render_options, struct_size: usize) -> dener_status;
    pub fn dener_render_options_validate(opts: *const dener_render_options) -> dener_status;
    pub fn dener_render_options_field_count(count: *mut i32) -> dener_status;
    pub fn dener_render_options_field_info_get(
        index: i32,
        info: *mut dener_config_field_info,
    ) -> dener_status;
    pub fn dener_render_layout_get(
        world: *const dener_world,
        opts: *const dener_render_options,
        layout: *mut dener_render_layout,
    ) -> dener_status;

    pub fn dener_render_snapshot_png(
        world: *const dener_world,
        opts: *const dener_render_options,
        path: *const c_char,
    ) -> dener_status;
    pub fn dener_render_snapshot_rgb(
        world: *const dener_world,
        opts: *const dener_render_options,
        rgb: *mut u8,
        n_bytes: usize,
    ) -> dener_status;

    pub fn dener_render_recorder_create(
        world: *const dener_world,
        opts: *const dener_render_options,
        out: *mut *mut dener_render_recorder,
    ) -> dener_status;
    pub fn dener_render_recorder_destroy(rec: *mut dener_render_recorder);
    pub fn dener_render_recorder_capture(
        rec: *mut dener_render_recorder,
        world: *const dener_world,
    ) -> dener_status;
    pub fn dener_render_recorder_frame_count_get(
        rec: *const dener_render_recorder,
        n_frames: *mut i64,
    ) -> dener_status;
    pub fn dener_render_recorder_clear(rec: *mut dener_render_recorder) -> dener_status;
    pub fn dener_render_recorder_frame_rgb(
        rec: *const dener_render_recorder,
        index: i64,
        rgb: *mut u8,
        n_bytes: usize,
    ) -> dener_status;
    pub fn dener_render_recorder_trajectory_png(
        rec: *const dener_render_recorder,
        path: *const c_char,
    ) -> dener_status;
    pub fn dener_render_recorder_trajectory_rgb(
        rec: *const dener_render_recorder,
        rgb: *mut u8,
        n_bytes: usize,
    ) -> dener_status;
    pub fn dener_render_video_mp4_supported_get(supported: *mut i32) -> dener_status;
    pub fn dener_render_recorder_video(
        rec: *const dener_render_recorder,
        path: *const c_char,
        fps: f64,
        format_used: *mut i32,
    ) -> dener_status;
}
