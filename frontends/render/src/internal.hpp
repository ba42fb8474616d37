// libdener_render internals. A front end: it reads worlds only through dener.h, never core/.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "dener/boundary/boundary.hpp"
#include "dener/dener.h"
#include "dener/render.h"

namespace dener::render {

// ----- errors --------------------------------------------------------------------------------
// The boundary is dener/boundary/boundary.hpp's; render adds its own last error and OpenCV's
// exceptions.

using boundary::Error;
using boundary::fail;
using boundary::require_not_null;

struct LastErrorTag {};
using LastError = boundary::LastError<LastErrorTag>;  // dener_render_last_error()

// Throws with libdener's message when a dener.h call failed.
void check_dener(dener_status status, const char* call);

// cv::Exception (a std::exception) would otherwise be an anonymous "internal error".
struct OpenCvErrors {
  boundary::Failure operator()() const {
    try {
      throw;
    } catch (const cv::Exception& e) {
      return {DENER_ERR_INTERNAL, std::string("OpenCV error: ") + e.what()};
    }
  }
};

// Runs body; any exception becomes a status and a message prefixed with the function name.
template <class F>
dener_status guard(const char* function, F&& body) noexcept {
  return boundary::guard<LastError>(function, std::forward<F>(body), OpenCvErrors{});
}

// The first published sizes of render.h's structs (the smallest struct_size accepted).
inline constexpr size_t kOptionsV1Size = sizeof(dener_render_options);
inline constexpr size_t kLayoutV1Size = sizeof(dener_render_layout);

// ----- options -------------------------------------------------------------------------------

struct Options {
  dener_render_options c{};  // validated; c.title is not used (see title)
  std::string title;
};

// From the options' table (options_fields.hpp, options.cpp).
dener_render_options default_options();
// Reads and validates the caller's options (NULL = defaults).
Options read_options(const dener_render_options* user);

// ----- what is drawn -------------------------------------------------------------------------

// The parts of a world's config the drawing needs.
struct SceneConfig {
  int32_t n_pursuers = 0;
  int32_t n_evaders = 0;
  int32_t n_obstacles = 0;
  double pursuer_radius = 0;
  double evader_radius = 0;
  double obstacle_radius = 0;
  double arena_half_size = 1;
  double dt = 0.1;
  double d_cr = 1;
  int32_t protocol = DENER_PROTOCOL_NONE;
  int32_t n_agents() const { return n_pursuers + n_evaders; }
};

// One stored state.
struct Frame {
  std::vector<double> agents;     // [n_agents][2]
  std::vector<double> obstacles;  // [n_obstacles][2]
  std::vector<int32_t> offsets;   // CSR neighbour sets (empty when edges were not read)
  std::vector<int32_t> indices;
  int64_t steps = 0;
  int64_t episode = 0;
};

SceneConfig read_scene_config(const dener_world* world);
Frame read_frame(const dener_world* world, const SceneConfig& cfg, bool with_edges);

// ----- geometry and drawing ------------------------------------------------------------------

struct Layout {
  int width = 0;
  int height = 0;
  int margin = 0;
  double view_half = 1;  // h
  double cx = 0, cy = 0; // view centre, metres
  double scale = 1;      // s, pixels per metre
  double center_col = 0, center_row = 0;
  double bar_metres = 1;
  int bar_pixels = 0;
  int bar_col = 0;
  int bar_row = 0;
  double ui = 1;         // size of text and decorations relative to an 800-pixel image
};

Layout make_layout(const Options& opts, const SceneConfig& cfg);

// Images are CV_8UC3 in R, G, B channel order.
cv::Mat draw_snapshot(const Options& opts, const SceneConfig& cfg, const Frame& frame);
cv::Mat draw_trajectory(const Options& opts, const SceneConfig& cfg, const std::vector<Frame>& frames);

// ----- output --------------------------------------------------------------------------------

void copy_rgb(const cv::Mat& rgb, uint8_t* out, size_t n_bytes, const char* name);
// Encodes as PNG and writes the file whole (temporary file, then rename) or not at all.
void write_png(const cv::Mat& rgb, const char* path);

bool mp4_supported();
int32_t write_video(const Options& opts, const SceneConfig& cfg, const std::vector<Frame>& frames,
                    const char* path, double fps);

}  // namespace dener::render

// The opaque recorder handle.
struct dener_render_recorder {
  dener::render::Options opts;
  dener::render::SceneConfig cfg;
  std::vector<dener::render::Frame> frames;
};
