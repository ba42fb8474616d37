// render.hpp - a header-only C++20 wrapper over libdener_render's C ABI (dener/render.h).
//
// RAII for the recorder, std::span / std::vector image buffers and exceptions, in the manner
// of dener.hpp. Link dener::render (and dener::cpp for dener.hpp); every call goes through the
// exported dener_render_* functions.
//
// Errors: a failing call throws dener::Error with the status and the message of
// dener_render_last_error() (libdener_render's own thread-local message, not libdener's).
//
// Worlds are passed as dener::WorldView, so an owned dener::World (an lvalue), a view of one, or
// a world borrowed from a VecEnv all work. Thread safety is the C API's.
#ifndef DENER_RENDER_HPP
#define DENER_RENDER_HPP

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "dener/dener.hpp"
#include "dener/render.h"

namespace dener::render {

inline constexpr int32_t kWrapperAbiVersion = 2;
static_assert(DENER_RENDER_ABI_VERSION == kWrapperAbiVersion,
              "render.hpp was written for DENER_RENDER_ABI_VERSION 2; review it for the new ABI");

// Throws dener::Error for any status other than DENER_OK, with libdener_render's message.
inline void check(dener_status status) {
  if (status == DENER_OK) return;
  std::string message = dener_render_last_error();  // copied before another call replaces it
  if (message.empty()) message = dener_status_name(status);
  throw Error(status, message);
}

// The loaded libdener_render's ABI major.
inline int32_t abi_version() noexcept { return dener_render_abi_version(); }

// Throws unless the loaded libdener_render has the ABI this program was compiled against.
inline void check_abi(int32_t expected = DENER_RENDER_ABI_VERSION) {
  const int32_t actual = dener_render_abi_version();
  if (actual != expected)
    throw Error(DENER_ERR_STATE, "libdener_render has ABI version " + std::to_string(actual) +
                                     ", but this program needs ABI version " + std::to_string(expected));
}

// dener_render_options with the library's defaults. The title is kept as a std::string owned
// by this object (the C struct points into it); everything else is set through c() / -> or the
// chained set(), e.g. Options{}.set(&dener_render_options::width, 640).title("kNN-DeNeR").
class Options {
 public:
  Options() { check(dener_render_options_default(&c_, sizeof c_)); }

  Options(const Options& other) : c_(other.c_), title_(other.title_) { repoint(); }
  Options& operator=(const Options& other) {
    if (this != &other) {
      c_ = other.c_;
      title_ = other.title_;
      repoint();
    }
    return *this;
  }
  Options(Options&& other) noexcept : c_(other.c_), title_(std::move(other.title_)) { repoint(); }
  Options& operator=(Options&& other) noexcept {
    if (this != &other) {
      c_ = other.c_;
      title_ = std::move(other.title_);
      repoint();
    }
    return *this;
  }
  ~Options() = default;

  // The C struct. Its title points into this object; set the title with title(), not here.
  dener_render_options& c() noexcept { return c_; }
  const dener_render_options& c() const noexcept { return c_; }
  dener_render_options* operator->() noexcept { return &c_; }
  const dener_render_options* operator->() const noexcept { return &c_; }

  template <class T>
    requires std::is_arithmetic_v<T>
  Options& set(T dener_render_options::*field, std::type_identity_t<T> value) noexcept {
    c_.*field = value;
    return *this;
  }

  // The title drawn at the top ("" for none). The library checks it (ASCII, <= 1023 bytes).
  Options& title(std::string text) {
    title_ = std::move(text);
    repoint();
    return *this;
  }
  const std::string& title() const noexcept { return title_; }

  // Throws Error naming the first offending field.
  void validate() const { check(dener_render_options_validate(&c_)); }

 private:
  void repoint() noexcept { c_.title = title_.empty() ? nullptr : title_.c_str(); }

  dener_render_options c_{};
  std::string title_;
};

// The pixel geometry of `opts` for `world` (see "Geometry" in render.h).
inline dener_render_layout layout(WorldView world, const Options& opts = Options{}) {
  dener_render_layout l{};
  l.struct_size = sizeof l;
  check(dener_render_layout_get(world.get(), &opts.c(), &l));
  return l;
}

// The world's current state as a PNG file, written whole or not at all.
inline void snapshot_png(WorldView world, const std::filesystem::path& path, const Options& opts = Options{}) {
  check(dener_render_snapshot_png(world.get(), &opts.c(), path.string().c_str()));
}

// The world's current state as RGB bytes, row-major, top row first: width * height * 3.
inline void snapshot_rgb(WorldView world, std::span<uint8_t> rgb, const Options& opts = Options{}) {
  check(dener_render_snapshot_rgb(world.get(), &opts.c(), detail::required(rgb), rgb.size()));
}
inline std::vector<uint8_t> snapshot_rgb(WorldView world, const Options& opts = Options{}) {
  std::vector<uint8_t> rgb(detail::to_size(opts->width) * detail::to_size(opts->height) * 3);
  snapshot_rgb(world, rgb, opts);
  return rgb;
}

// Whether this OpenCV build can write MP4 (else videos fall back to MJPG AVI).
inline bool mp4_supported() {
  int32_t supported = 0;
  check(dener_render_video_mp4_supported_get(&supported));
  return supported != 0;
}

// Owns a dener_render_recorder: an episode's frames, drawn as a trajectory image or a video.
// Move-only. The options (title included) are copied at construction.
class Recorder {
 public:
  explicit Recorder(WorldView world, const Options& opts = Options{}) {
    check(dener_render_recorder_create(world.get(), &opts.c(), &r_));
    width_ = opts->width;
    height_ = opts->height;
  }
  ~Recorder() { dener_render_recorder_destroy(r_); }
  Recorder(Recorder&& other) noexcept
      : r_(std::exchange(other.r_, nullptr)), width_(other.width_), height_(other.height_) {}
  Recorder& operator=(Recorder&& other) noexcept {
    if (this != &other) {
      dener_render_recorder_destroy(r_);
      r_ = std::exchange(other.r_, nullptr);
      width_ = other.width_;
      height_ = other.height_;
    }
    return *this;
  }
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  dener_render_recorder* get() const noexcept { return r_; }

  // Stores the world's current state as the next frame.
  void capture(WorldView world) { check(dener_render_recorder_capture(r_, world.get())); }

  int64_t frame_count() const {
    int64_t n = 0;
    check(dener_render_recorder_frame_count_get(r_, &n));
    return n;
  }

  void clear() { check(dener_render_recorder_clear(r_)); }

  // Frame `index` as a snapshot.
  void frame_rgb(int64_t index, std::span<uint8_t> rgb) const {
    check(dener_render_recorder_frame_rgb(r_, index, detail::required(rgb), rgb.size()));
  }
  std::vector<uint8_t> frame_rgb(int64_t index) const {
    std::vector<uint8_t> rgb(image_bytes());
    frame_rgb(index, rgb);
    return rgb;
  }

  // The trajectory image of the stored frames (at least one, else DENER_ERR_STATE).
  void trajectory_png(const std::filesystem::path& path) const {
    check(dener_render_recorder_trajectory_png(r_, path.string().c_str()));
  }
  void trajectory_rgb(std::span<uint8_t> rgb) const {
    check(dener_render_recorder_trajectory_rgb(r_, detail::required(rgb), rgb.size()));
  }
  std::vector<uint8_t> trajectory_rgb() const {
    std::vector<uint8_t> rgb(image_bytes());
    trajectory_rgb(rgb);
    return rgb;
  }

  // The stored frames as a video; the format follows the extension (".mp4" may fall back to an
  // MJPG ".avi" next to it: see render.h). Returns the format written.
  dener_video_format video(const std::filesystem::path& path, double fps) const {
    int32_t used = 0;
    check(dener_render_recorder_video(r_, path.string().c_str(), fps, &used));
    return static_cast<dener_video_format>(used);
  }

 private:
  size_t image_bytes() const noexcept { return detail::to_size(width_) * detail::to_size(height_) * 3; }

  dener_render_recorder* r_ = nullptr;
  int32_t width_ = 0;
  int32_t height_ = 0;
};

}  // namespace dener::render

#endif  // DENER_RENDER_HPP
