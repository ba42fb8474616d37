/*
 * render.h - the stable C ABI of libdener_render, dener's offscreen OpenCV renderer.
 *
 * It draws a dener_world (from dener.h) as the paper's figures do: pursuers red, the evader
 * green, obstacles grey, bodies as discs of their true radius, optionally the network edges
 * (the world's CR or kNN graph) and the CR coverage circles, a scale bar in metres, a legend
 * and a title. It draws snapshots of the current state (PNG file or caller-owned RGB buffer)
 * and, through a recorder that stores an episode's states, trajectory images (fading tails,
 * hollow start markers, filled end markers) and videos. It never opens a window and needs no
 * display. It reads worlds only through dener.h's functions.
 *
 * Conventions: those of dener.h, with one difference for errors.
 *  - Every function returns a dener_status (DENER_OK or a negative DENER_ERR_* of dener.h).
 *    On error the message is in dener_render_last_error() - NOT dener_last_error(), which
 *    belongs to libdener - for the calling thread, and nothing was changed (no file is left
 *    half-written by a snapshot; a recorder is unchanged by a failed capture).
 *    When a libdener call fails inside a dener_render_* call, its message is included.
 *  - Handles are opaque, made by dener_render_<noun>_create and freed by
 *    dener_render_<noun>_destroy; destroy(NULL) does nothing.
 *  - The options and layout structs begin with uint32_t struct_size; fill the options with
 *    dener_render_options_default (which sets struct_size), then change fields. Fields are only
 *    ever appended; the library reads and writes only the bytes struct_size covers. The rule
 *    is dener.h's, for every struct of the three libraries: a struct_size is accepted if it is
 *    a size this library has published for that struct (the first one or today's; so far each
 *    struct has one, its sizeof in this header), anything else is DENER_ERR_STRUCT_SIZE.
 *  - Every pointer, size and enum is checked; nothing throws or aborts across the boundary.
 *    As in dener.h, DENER_ERR_NULL_POINTER (a NULL handle, world or required pointer),
 *    DENER_ERR_OUT_OF_MEMORY and DENER_ERR_INTERNAL are not repeated at each function; an
 *    `opts` argument that is not NULL is checked as dener_render_options_validate does
 *    (DENER_ERR_INVALID_ARGUMENT naming the field, DENER_ERR_STRUCT_SIZE).
 *  - Thread safety: distinct handles (and distinct worlds) may be used from distinct threads
 *    at once; one handle must be used by one thread at a time.
 *  - Output is deterministic: the same state and options give byte-identical pixels and PNG
 *    files (for the same libdener_render and OpenCV build).
 *
 * Geometry. With an image of W x H pixels and margin m, the view (view_half_size h metres, or
 * 1.1 times the world's arena_half_size when that is 0, around view_center (cx, cy)) fills
 * the shorter side inside the margins:
 *     s = (min(W, H) - 2 m) / (2 h)                 pixels per metre
 * and the world point (x, y) has pixel (column u, row v), pixel centres at integers:
 *     u = (W - 1) / 2 + s (x - cx),    v = (H - 1) / 2 - s (y - cy)
 * (world y points up, image rows down). The world is drawn inside the margins (a wider than
 * high image shows more of it left and right); the margins are background and hold the
 * title and the time (top band) and the scale bar and the legend (bottom band). Bodies are
 * discs of radius (body radius) * s pixels, at least 1 pixel, with a thin darker rim; their
 * interiors are exactly the configured colour. Shapes and text are anti-aliased.
 * dener_render_layout_get reports these numbers.
 *
 * Scale bar: its length is the largest 1, 2 or 5 times a power of ten metres not above a
 * quarter of the view's width 2h; it is n = round(s * length) pixels long, covering the
 * columns u0 .. u0 + n - 1 with u0 = m, centred on row v0 = H - 1 - floor(m / 2) (the middle
 * of the bottom band), in the text colour, not anti-aliased. Its label ("0.5 m") is to its
 * right. The legend is right-aligned in the same band, on one row or, if that would run into
 * the scale bar and the band is tall enough, two; it shrinks only as a last resort.
 *
 * Text is drawn with OpenCV's built-in Hershey fonts: printable ASCII only (other bytes are
 * drawn as '?'). Its size follows min(W, H) / 800 * font_scale, with a floor that keeps it
 * legible; the defaults (800 x 800, margin 56) are laid out for a paper figure. For much
 * smaller images, scale the margin too (about 7% of the shorter side).
 */
#ifndef DENER_RENDER_H
#define DENER_RENDER_H

#include <stddef.h>
#include <stdint.h>

#include "dener/dener.h"

#if defined(_WIN32)
#  if defined(DENER_RENDER_BUILDING_LIBRARY)
#    define DENER_RENDER_API __declspec(dllexport)
#  else
#    define DENER_RENDER_API __declspec(dllimport)
#  endif
#elif defined(__GNUC__)
#  define DENER_RENDER_API __attribute__((visibility("default")))
#else
#  define DENER_RENDER_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------------------------------------
 * Versions and errors
 * ------------------------------------------------------------------------------------------- */

/* The ABI major of libdener_render: its SOVERSION. A binding compares
 * dener_render_abi_version() with the value it was written for. */
#define DENER_RENDER_ABI_VERSION 2

/* The loaded library's ABI major (DENER_RENDER_ABI_VERSION of the library that was built). */
DENER_RENDER_API int32_t dener_render_abi_version(void);

/* The message of the last failed dener_render_* call on this thread ("" if none). Valid until
 * the next dener_render_* call on this thread. Never NULL. Status names come from dener.h's
 * dener_status_name(). */
DENER_RENDER_API const char* dener_render_last_error(void);

/* ---------------------------------------------------------------------------------------------
 * Options
 * ------------------------------------------------------------------------------------------- */

typedef struct dener_render_options {
  uint32_t struct_size; /* set by dener_render_options_default */

  int32_t width;  /* image width in pixels, 16 .. 8192; default 800 */
  int32_t height; /* image height in pixels, 16 .. 8192; default 800 */
  int32_t margin; /* pixels around the view, 0 .. (min(width, height) - 8) / 2; default 56 */

  /* The view: half-size in metres (>= 0, finite; 0 = the world's arena_half_size * 1.1) and
   * centre in metres (finite). Defaults 0 and (0, 0). */
  double view_half_size;
  double view_center[2];

  /* What to draw (0 = off, 1 = on; other values are invalid). */
  int32_t show_edges;       /* network edges, one line per connected pair; default 1 */
  int32_t show_cr_circles;  /* circles of radius d_cr around pursuers when the world's
                             * protocol is DENER_PROTOCOL_CR; default 1 */
  int32_t show_scale_bar;   /* default 1 */
  int32_t show_legend;      /* swatches of what is drawn; default 1 */
  int32_t show_arena;       /* a thin outline of the arena [-L, L]^2; default 1 */
  int32_t show_time;        /* "t = 1.2 s" (steps * dt) at the top right; default 1 */
  int32_t highlight_evader; /* a green ring around each evader, as the paper's Fig. 8;
                             * default 1 */

  int32_t line_thickness; /* pixels, 1 .. 64, of edges; tails run from a third of twice
                           * this (oldest) to twice this (newest); default 2 */
  double font_scale;      /* > 0 and <= 16: text size relative to the automatic size;
                           * default 1 */

  /* A title (ASCII, NUL-terminated, at most 1023 bytes), or NULL / "" for none. The string is
   * copied by every call that takes the options; it need not outlive the call. Default NULL. */
  const char* title;

  /* Colours, RGB bytes. */
  uint8_t pursuer_rgb[3];    /* default 214, 39, 40 (red) */
  uint8_t evader_rgb[3];     /* default 44, 160, 44 (green) */
  uint8_t obstacle_rgb[3];   /* default 128, 128, 128 (grey) */
  uint8_t edge_rgb[3];       /* default 70, 90, 180 (blue-grey) */
  uint8_t background_rgb[3]; /* default 255, 255, 255 (white) */
  uint8_t text_rgb[3];       /* text, scale bar, frame; default 30, 30, 30 */
} dener_render_options;

/* Fill *opts with the defaults. struct_size must be sizeof(dener_render_options) as the caller
 * compiled it (a published size); opts->struct_size is set to it. Errors: DENER_ERR_STRUCT_SIZE (*opts is not
 * written). */
DENER_RENDER_API dener_status dener_render_options_default(dener_render_options* opts, size_t struct_size);

/* Check options without drawing. Errors: DENER_ERR_INVALID_ARGUMENT for a value outside its
 * documented range, a non-finite number, a flag other than 0 / 1 or a bad title (the message
 * names the first offending field), DENER_ERR_STRUCT_SIZE. */
DENER_RENDER_API dener_status dener_render_options_validate(const dener_render_options* opts);

/* Reflection: the library describes every field of dener_render_options itself (name, type,
 * offset, size, range, default and a one-line doc, in the struct's order), with dener.h's
 * dener_config_field_info, as libdener describes its config structs. Bindings build their
 * options classes from it. Its fields' types: INT32, DOUBLE (view_center: count 2), BOOL with
 * DENER_RANGE_CLOSED (the flags take 0 or 1 only), STRING (title: min and max bound its
 * length) and UINT8 (the colours: count 3). Strings it returns are static. */

/* *count receives the number of fields of dener_render_options (struct_size not counted). */
DENER_RENDER_API dener_status dener_render_options_field_count(int32_t* count);

/* Field `index` (0 .. count-1, in the struct's order) into *info; the caller sets
 * info->struct_size to sizeof(dener_config_field_info). Its default_value is what
 * dener_render_options_default writes. Errors: DENER_ERR_INVALID_ARGUMENT for an index out of
 * range, DENER_ERR_STRUCT_SIZE. */
DENER_RENDER_API dener_status dener_render_options_field_info_get(int32_t index, dener_config_field_info* info);

/* The pixel geometry the options give for a world (see "Geometry" above). */
typedef struct dener_render_layout {
  uint32_t struct_size;    /* set by the caller to sizeof(dener_render_layout) */
  int32_t width;           /* W */
  int32_t height;          /* H */
  double view_half_size;   /* h in metres, resolved (never 0) */
  double pixels_per_metre; /* s */
  double center_col;       /* (W - 1) / 2: the column of view_center */
  double center_row;       /* (H - 1) / 2: the row of view_center */
  double scale_bar_metres; /* the scale bar's length in metres */
  int32_t scale_bar_pixels; /* n = round(s * scale_bar_metres) */
  int32_t scale_bar_col;    /* u0: its first column */
  int32_t scale_bar_row;    /* v0: its centre row */
} dener_render_layout;

/* The geometry `opts` (NULL: the defaults) gives for `world` into *layout; the caller sets
 * layout->struct_size. Draws nothing. Errors: DENER_ERR_STRUCT_SIZE. */
DENER_RENDER_API dener_status dener_render_layout_get(const dener_world* world, const dener_render_options* opts,
                                                      dener_render_layout* layout);

/* ---------------------------------------------------------------------------------------------
 * Snapshots of a world's current state
 * ------------------------------------------------------------------------------------------- */

/* Draw the current state into a PNG file at `path` (always PNG, whatever the extension). The
 * file is written whole or not at all (DENER_ERR_IO with the system's reason, e.g. a missing
 * directory). opts may be NULL for the defaults. Errors: DENER_ERR_IO, DENER_ERR_INVALID_ARGUMENT
 * for an empty path. */
DENER_RENDER_API dener_status dener_render_snapshot_png(const dener_world* world, const dener_render_options* opts,
                                                        const char* path);

/* Draw the current state into rgb: row-major, top row first, 3 bytes (R, G, B) per pixel,
 * n_bytes >= width * height * 3 (else DENER_ERR_BUFFER_TOO_SMALL). opts may be NULL. */
DENER_RENDER_API dener_status dener_render_snapshot_rgb(const dener_world* world, const dener_render_options* opts,
                                                        uint8_t* rgb, size_t n_bytes);

/* ---------------------------------------------------------------------------------------------
 * Recorder: an episode's states, drawn as a trajectory image or a video
 * ------------------------------------------------------------------------------------------- */

typedef struct dener_render_recorder dener_render_recorder;

/* Make a recorder for worlds shaped like `world` (its counts, radii, protocol, d_cr, dt and
 * arena are taken from it now) drawing with `opts` (copied, title included; NULL for the
 * defaults). It holds no frames yet. On error *out is set to NULL. */
DENER_RENDER_API dener_status dener_render_recorder_create(const dener_world* world, const dener_render_options* opts,
                                                           dener_render_recorder** out);
/* Free a recorder and its frames (NULL is ignored). */
DENER_RENDER_API void dener_render_recorder_destroy(dener_render_recorder* rec);

/* Store the world's current state as the next frame: agent and obstacle positions, the step
 * counter and episode, and (when edges are shown) the network. The world must have the
 * recorder's numbers of pursuers, evaders and obstacles (else DENER_ERR_INVALID_ARGUMENT).
 * Frames from different episodes are kept, but tails are not drawn across an episode change. */
DENER_RENDER_API dener_status dener_render_recorder_capture(dener_render_recorder* rec, const dener_world* world);

/* The number of stored frames. */
DENER_RENDER_API dener_status dener_render_recorder_frame_count_get(const dener_render_recorder* rec, int64_t* n_frames);

/* Forget every stored frame (the options stay). */
DENER_RENDER_API dener_status dener_render_recorder_clear(dener_render_recorder* rec);

/* Frame `index` (0 .. n_frames-1) drawn as a snapshot into rgb (as dener_render_snapshot_rgb).
 * Errors: DENER_ERR_INVALID_ARGUMENT for an index out of range, DENER_ERR_BUFFER_TOO_SMALL. */
DENER_RENDER_API dener_status dener_render_recorder_frame_rgb(const dener_render_recorder* rec, int64_t index,
                                                              uint8_t* rgb, size_t n_bytes);

/* The trajectory image of the stored frames: every agent's path as a tail that fades from
 * light and thin (oldest) to full colour and thick (newest), a hollow ring of the body's
 * radius at its first position, a filled disc at its last, and the obstacles of the last
 * frame. No edges or CR circles. At least one frame is needed (else DENER_ERR_STATE). The PNG
 * is written whole or not at all. Errors: DENER_ERR_STATE, DENER_ERR_IO. */
DENER_RENDER_API dener_status dener_render_recorder_trajectory_png(const dener_render_recorder* rec,
                                                                   const char* path);

/* The same trajectory image into rgb, as dener_render_snapshot_rgb lays it out.
 * Errors: DENER_ERR_STATE (no frames), DENER_ERR_BUFFER_TOO_SMALL. */
DENER_RENDER_API dener_status dener_render_recorder_trajectory_rgb(const dener_render_recorder* rec, uint8_t* rgb,
                                                                   size_t n_bytes);

/* Video containers. */
typedef enum dener_video_format {
  DENER_VIDEO_MP4 = 1,     /* MPEG-4 part 2 ("mp4v") in MP4, through OpenCV's FFmpeg backend */
  DENER_VIDEO_AVI_MJPG = 2 /* Motion-JPEG in AVI, through OpenCV's built-in writer (always) */
} dener_video_format;

/* Whether this OpenCV can write MP4 (it tries once per process, on a temporary file):
 * *supported = 1 or 0. */
DENER_RENDER_API dener_status dener_render_video_mp4_supported_get(int32_t* supported);

/* Write the stored frames as a video at `fps` frames per second (finite, 0 < fps <= 1000),
 * one video frame per stored frame, each drawn as a snapshot. The format follows the path's
 * extension (case-insensitive):
 *   ".avi" -> DENER_VIDEO_AVI_MJPG at `path`.
 *   ".mp4" -> DENER_VIDEO_MP4 at `path` when OpenCV's FFmpeg backend can write it; otherwise
 *             DENER_VIDEO_AVI_MJPG at the path with ".mp4" replaced by ".avi" (the call still
 *             succeeds; *format_used says which; no new file is left at the ".mp4" path).
 *             dener_render_video_mp4_supported_get tells beforehand which it will be.
 *   anything else -> DENER_ERR_INVALID_ARGUMENT.
 * Odd widths or heights are padded by one column / row of background (codecs need even
 * sizes). format_used may be NULL; it is set only on success. At least one frame is needed
 * (else DENER_ERR_STATE). An unwritable path is DENER_ERR_IO (and a failed write removes the
 * partial file). */
DENER_RENDER_API dener_status dener_render_recorder_video(const dener_render_recorder* rec, const char* path,
                                                          double fps, int32_t* format_used);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* DENER_RENDER_H */
