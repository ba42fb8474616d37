//! The offscreen renderer (libdener_render, `dener/render.h`): snapshots of a world as PNG files
//! or RGB buffers, and a [`Recorder`] for trajectory images and videos. Errors carry
//! dener_render_last_error()'s message. Needs no display.
use crate::error::{check_render, Error, Result};
use crate::world::WorldView;
use crate::{c_path, count, sys};
use std::ffi::CString;
use std::mem::size_of;
use std::ops::Deref;
use std::path::Path;
use std::ptr::NonNull;
use std::sync::atomic::{AtomicBool, Ordering};

/// `dener_render_layout`: the pixel geometry options give for a world.
pub type RenderLayout = sys::dener_render_layout;

/// `dener_video_format`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(i32)]
pub enum VideoFormat {
    /// MPEG-4 part 2 in MP4 (OpenCV's FFmpeg backend).
    Mp4 = sys::DENER_VIDEO_MP4,
    /// Motion-JPEG in AVI (always available).
    AviMjpg = sys::DENER_VIDEO_AVI_MJPG,
}

static RENDER_ABI_CHECKED: AtomicBool = AtomicBool::new(false);

/// `Ok` if the loaded libdener_render has the ABI this crate was written for
/// (`DENER_RENDER_ABI_VERSION`); called by every function of this module that makes something.
pub fn check_render_abi() -> Result<()> {
    if RENDER_ABI_CHECKED.load(Ordering::Relaxed) {
        return Ok(());
    }
    crate::check_abi()?;
    let actual = unsafe { sys::dener_render_abi_version() };
    if actual != sys::DENER_RENDER_ABI_VERSION {
        return Err(Error::new(
            sys::DENER_ERR_STATE,
            format!(
                "libdener_render has ABI version {}, but this binding was written for ABI version {}",
                actual,
                sys::DENER_RENDER_ABI_VERSION
            ),
        ));
    }
    RENDER_ABI_CHECKED.store(true, Ordering::Relaxed);
    Ok(())
}

/// `dener_render_options` from `dener_render_options_default`, with builder methods. The
/// title is kept as a Rust string and handed to the library (which copies it) at each call.
/// Read the C fields through `Deref`.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderOptions {
    raw: sys::dener_render_options,
    title: Option<String>,
}

// Safety: the stored C struct's only pointer, `title`, is always NULL (the title lives in the
// String and is lent to the library during a call only), so nothing is shared.
unsafe impl Send for RenderOptions {}
unsafe impl Sync for RenderOptions {}

macro_rules! setters {
    ($($field:ident: $ty:ty),* $(,)?) => {$(
        #[doc = concat!("Sets `", stringify!($field), "` (see render.h).")]
        pub fn $field(mut self, value: $ty) -> Self {
            self.raw.$field = value;
            self
        }
    )*};
}

macro_rules! flags {
    ($($field:ident),* $(,)?) => {$(
        #[doc = concat!("Sets `", stringify!($field), "` (see render.h).")]
        pub fn $field(mut self, on: bool) -> Self {
            self.raw.$field = on as i32;
            self
        }
    )*};
}

impl RenderOptions {
    /// The library's defaults (800 x 800, every layer shown, the paper's colours).
    pub fn new() -> Result<RenderOptions> {
        check_render_abi()?;
        // Zeroed (numbers, and a NULL title), then filled by the library.
        let mut raw: sys::dener_render_options = unsafe { std::mem::zeroed() };
        check_render(unsafe {
            sys::dener_render_options_default(&mut raw, size_of::<sys::dener_render_options>())
        })?;
        raw.title = std::ptr::null();
        Ok(RenderOptions { raw, title: None })
    }

    setters! {
        width: i32, height: i32, margin: i32, view_half_size: f64, view_center: [f64; 2],
        line_thickness: i32, font_scale: f64, pursuer_rgb: [u8; 3], evader_rgb: [u8; 3],
        obstacle_rgb: [u8; 3], edge_rgb: [u8; 3], background_rgb: [u8; 3], text_rgb: [u8; 3],
    }

    flags! {
        show_edges, show_cr_circles, show_scale_bar, show_legend, show_arena, show_time,
        highlight_evader,
    }

    /// A title (printable ASCII, at most 1023 bytes; the library checks it), or "" for none.
    pub fn title(mut self, title: &str) -> Self {
        self.title = if title.is_empty() { None } else { Some(title.to_string()) };
        self
    }

    /// Checks the options without drawing; the error names the first offending field.
    pub fn validate(&self) -> Result<()> {
        self.with_raw(|o| check_render(unsafe { sys::dener_render_options_validate(o) }))
    }

    /// Calls `f` with the C options, title pointer included, valid for the call only.
    fn with_raw<R>(&self, f: impl FnOnce(*const sys::dener_render_options) -> Result<R>) -> Result<R> {
        let title = match &self.title {
            Some(t) => Some(CString::new(t.as_bytes()).map_err(|_| {
                Error::new(sys::DENER_ERR_INVALID_ARGUMENT, "RenderOptions: the title contains a NUL byte")
            })?),
            None => None,
        };
        let mut raw = self.raw;
        raw.title = title.as_ref().map_or(std::ptr::null(), |t| t.as_ptr());
        f(&raw)
    }

    /// The image size these options draw, in bytes (width * height * 3).
    pub fn rgb_len(&self) -> usize {
        count(self.raw.width) * count(self.raw.height) * 3
    }
}

impl Default for RenderOptions {
    /// The library's defaults.
    ///
    /// # Panics
    /// If the library refuses them (another ABI); use `new()` to get that as an `Error`.
    fn default() -> Self {
        match RenderOptions::new() {
            Ok(o) => o,
            Err(e) => panic!("RenderOptions::default: {}", e),
        }
    }
}

impl Deref for RenderOptions {
    type Target = sys::dener_render_options;
    /// The C struct (its `title` is always NULL here; see [`RenderOptions::title`]).
    fn deref(&self) -> &sys::dener_render_options {
        &self.raw
    }
}

/// Runs `f` with the options' C pointer, or NULL (the library's defaults) for `None`.
fn with_opts<R>(
    opts: Option<&RenderOptions>,
    f: impl FnOnce(*const sys::dener_render_options) -> Result<R>,
) -> Result<R> {
    check_render_abi()?;
    match opts {
        Some(o) => o.with_raw(f),
        None => f(std::ptr::null()),
    }
}

/// An RGB image: row-major, top row first, 3 bytes per pixel.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Image {
    pub width: usize,
    pub height: usize,
    /// width * height * 3 bytes.
    pub rgb: Vec<u8>,
}

impl Image {
    fn for_options(opts: Option<&RenderOptions>) -> Result<Image> {
        let (w, h) = match opts {
            Some(o) => (o.raw.width, o.raw.height),
            None => {
                let d = RenderOptions::new()?;
                (d.raw.width, d.raw.height)
            }
        };
        let (width, height) = (count(w), count(h));
        Ok(Image { width, height, rgb: vec![0; width * height * 3] })
    }

    /// The (r, g, b) of pixel (column `x`, row `y`). Panics outside the image.
    pub fn pixel(&self, x: usize, y: usize) -> [u8; 3] {
        assert!(
            x < self.width && y < self.height,
            "pixel ({}, {}) outside {}x{}",
            x,
            y,
            self.width,
            self.height
        );
        let i = 3 * (y * self.width + x);
        [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
    }
}

/// The pixel geometry `opts` (None: the defaults) give for `world`.
pub fn layout<'a>(world: impl Into<WorldView<'a>>, opts: Option<&RenderOptions>) -> Result<RenderLayout> {
    let world = world.into();
    with_opts(opts, |o| {
        let mut l = RenderLayout { struct_size: size_of::<RenderLayout>() as u32, ..Default::default() };
        check_render(unsafe { sys::dener_render_layout_get(world.as_ptr(), o, &mut l) })?;
        Ok(l)
    })
}

/// Draws the world's current state into a PNG file (written whole or not at all).
pub fn snapshot_png<'a>(
    world: impl Into<WorldView<'a>>,
    opts: Option<&RenderOptions>,
    path: impl AsRef<Path>,
) -> Result<()> {
    let world = world.into();
    let path = c_path(path.as_ref())?;
    with_opts(opts, |o| {
        check_render(unsafe { sys::dener_render_snapshot_png(world.as_ptr(), o, path.as_ptr()) })
    })
}

/// Draws the world's current state into `rgb` (at least width * height * 3 bytes).
pub fn snapshot_rgb<'a>(
    world: impl Into<WorldView<'a>>,
    opts: Option<&RenderOptions>,
    rgb: &mut [u8],
) -> Result<()> {
    let world = world.into();
    with_opts(opts, |o| {
        check_render(unsafe {
            sys::dener_render_snapshot_rgb(world.as_ptr(), o, rgb.as_mut_ptr(), rgb.len())
        })
    })
}

/// Draws the world's current state into a new [`Image`].
pub fn snapshot_image<'a>(world: impl Into<WorldView<'a>>, opts: Option<&RenderOptions>) -> Result<Image> {
    let world = world.into();
    let mut image = Image::for_options(opts)?;
    snapshot_rgb(world, opts, &mut image.rgb)?;
    Ok(image)
}

/// Whether this OpenCV can write MP4 (else `.mp4` videos fall back to MJPG AVI).
pub fn mp4_supported() -> Result<bool> {
    check_render_abi()?;
    let mut s = 0i32;
    check_render(unsafe { sys::dener_render_video_mp4_supported_get(&mut s) })?;
    Ok(s != 0)
}

/// An episode's states (frames), drawn as a trajectory image or a video (owns its
/// dener_render_recorder; destroyed on drop). `Send`, not `Sync`.
#[derive(Debug)]
pub struct Recorder {
    raw: NonNull<sys::dener_render_recorder>,
    width: usize,
    height: usize,
}

// Safety: render.h: distinct handles may be used from distinct threads, one thread at a time.
unsafe impl Send for Recorder {}

impl Recorder {
    /// A recorder for worlds shaped like `world`, drawing with `opts` (copied; None: defaults).
    pub fn new<'a>(world: impl Into<WorldView<'a>>, opts: Option<&RenderOptions>) -> Result<Recorder> {
        let world = world.into();
        let size = Image::for_options(opts)?;
        let raw = with_opts(opts, |o| {
            let mut raw = std::ptr::null_mut();
            check_render(unsafe { sys::dener_render_recorder_create(world.as_ptr(), o, &mut raw) })?;
            Ok(raw)
        })?;
        let raw = NonNull::new(raw).expect("dener_render_recorder_create returned DENER_OK and NULL");
        Ok(Recorder { raw, width: size.width, height: size.height })
    }

    /// Stores the world's current state as the next frame.
    pub fn capture<'a>(&mut self, world: impl Into<WorldView<'a>>) -> Result<()> {
        let world = world.into();
        check_render(unsafe { sys::dener_render_recorder_capture(self.raw.as_ptr(), world.as_ptr()) })
    }

    /// The number of stored frames.
    pub fn frame_count(&self) -> Result<usize> {
        let mut n = 0i64;
        check_render(unsafe { sys::dener_render_recorder_frame_count_get(self.raw.as_ptr(), &mut n) })?;
        Ok(count(n))
    }

    /// Forgets every stored frame.
    pub fn clear(&mut self) -> Result<()> {
        check_render(unsafe { sys::dener_render_recorder_clear(self.raw.as_ptr()) })
    }

    fn blank(&self) -> Image {
        Image { width: self.width, height: self.height, rgb: vec![0; self.width * self.height * 3] }
    }

    /// Frame `index` drawn as a snapshot.
    pub fn frame_image(&self, index: usize) -> Result<Image> {
        let mut image = self.blank();
        let index = if index > i64::MAX as usize { i64::MAX } else { index as i64 };
        check_render(unsafe {
            sys::dener_render_recorder_frame_rgb(
                self.raw.as_ptr(),
                index,
                image.rgb.as_mut_ptr(),
                image.rgb.len(),
            )
        })?;
        Ok(image)
    }

    /// The trajectory image of the stored frames (at least one is needed).
    pub fn trajectory_image(&self) -> Result<Image> {
        let mut image = self.blank();
        check_render(unsafe {
            sys::dener_render_recorder_trajectory_rgb(
                self.raw.as_ptr(),
                image.rgb.as_mut_ptr(),
                image.rgb.len(),
            )
        })?;
        Ok(image)
    }

    /// The trajectory image as a PNG file.
    pub fn trajectory_png(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = c_path(path.as_ref())?;
        check_render(unsafe { sys::dener_render_recorder_trajectory_png(self.raw.as_ptr(), path.as_ptr()) })
    }

    /// The stored frames as a video at `fps`; `.avi` is MJPG, `.mp4` is MP4 when OpenCV can
    /// write it, else MJPG AVI at the path with `.avi` instead. Returns the format written.
    pub fn video(&self, path: impl AsRef<Path>, fps: f64) -> Result<VideoFormat> {
        let path = c_path(path.as_ref())?;
        let mut used = 0i32;
        check_render(unsafe {
            sys::dener_render_recorder_video(self.raw.as_ptr(), path.as_ptr(), fps, &mut used)
        })?;
        match used {
            sys::DENER_VIDEO_MP4 => Ok(VideoFormat::Mp4),
            sys::DENER_VIDEO_AVI_MJPG => Ok(VideoFormat::AviMjpg),
            other => {
                Err(Error::new(sys::DENER_ERR_INTERNAL, format!("unknown video format {} reported", other)))
            }
        }
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        unsafe { sys::dener_render_recorder_destroy(self.raw.as_ptr()) }
    }
}
