// The C entry points of libdener_render (render.h): validation at the boundary, then drawing.
#include <cstring>
#include <memory>
#include <string>

#include "internal.hpp"
#include "options_fields.hpp"

using dener::render::fail;
using dener::render::guard;
using dener::render::require_not_null;

namespace {

const dener_render_recorder& recorder_of(const dener_render_recorder* rec) {
  require_not_null(rec, "rec");
  return *rec;
}

}  // namespace

extern "C" {

DENER_RENDER_API int32_t dener_render_abi_version(void) { return DENER_RENDER_ABI_VERSION; }

DENER_RENDER_API const char* dener_render_last_error(void) { return dener::render::LastError::get(); }

DENER_RENDER_API dener_status dener_render_options_default(dener_render_options* opts, size_t struct_size) {
  return guard(__func__, [&] {
    dener::boundary::write_default(opts, "opts", struct_size, dener::render::kOptionsV1Size,
                                   dener::render::default_options());
  });
}

DENER_RENDER_API dener_status dener_render_options_validate(const dener_render_options* opts) {
  return guard(__func__, [&] {
    require_not_null(opts, "opts");
    (void)dener::render::read_options(opts);
  });
}

DENER_RENDER_API dener_status dener_render_options_field_count(int32_t* count) {
  return guard(__func__, [&] {
    require_not_null(count, "count");
    *count = static_cast<int32_t>(dener::render::options_reflection().rows.size());
  });
}

DENER_RENDER_API dener_status dener_render_options_field_info_get(int32_t index, dener_config_field_info* info) {
  return guard(__func__, [&] {
    dener::boundary::field_info_get(dener::render::options_reflection(), index, info, "dener_render_options");
  });
}

DENER_RENDER_API dener_status dener_render_layout_get(const dener_world* world, const dener_render_options* opts,
                                                      dener_render_layout* layout) {
  return guard(__func__, [&] {
    require_not_null(world, "world");
    const size_t size = dener::boundary::output_size(layout, dener::render::kLayoutV1Size, "layout");
    const dener::render::Options o = dener::render::read_options(opts);
    const dener::render::Layout L = dener::render::make_layout(o, dener::render::read_scene_config(world));
    dener_render_layout out;
    std::memset(&out, 0, sizeof out);
    out.width = L.width;
    out.height = L.height;
    out.view_half_size = L.view_half;
    out.pixels_per_metre = L.scale;
    out.center_col = L.center_col;
    out.center_row = L.center_row;
    out.scale_bar_metres = L.bar_metres;
    out.scale_bar_pixels = L.bar_pixels;
    out.scale_bar_col = L.bar_col;
    out.scale_bar_row = L.bar_row;
    dener::boundary::write_sized(layout, out, size);
  });
}

DENER_RENDER_API dener_status dener_render_snapshot_png(const dener_world* world, const dener_render_options* opts,
                                                        const char* path) {
  return guard(__func__, [&] {
    require_not_null(world, "world");
    require_not_null(path, "path");
    const dener::render::Options o = dener::render::read_options(opts);
    const dener::render::SceneConfig cfg = dener::render::read_scene_config(world);
    const dener::render::Frame f = dener::render::read_frame(world, cfg, o.c.show_edges != 0);
    dener::render::write_png(dener::render::draw_snapshot(o, cfg, f), path);
  });
}

DENER_RENDER_API dener_status dener_render_snapshot_rgb(const dener_world* world, const dener_render_options* opts,
                                                        uint8_t* rgb, size_t n_bytes) {
  return guard(__func__, [&] {
    require_not_null(world, "world");
    require_not_null(rgb, "rgb");
    const dener::render::Options o = dener::render::read_options(opts);
    const size_t need = static_cast<size_t>(o.c.width) * static_cast<size_t>(o.c.height) * 3;
    if (n_bytes < need)
      fail(DENER_ERR_BUFFER_TOO_SMALL, "rgb holds " + std::to_string(n_bytes) + " bytes, needs " +
                                           std::to_string(need) + " (width * height * 3)");
    const dener::render::SceneConfig cfg = dener::render::read_scene_config(world);
    const dener::render::Frame f = dener::render::read_frame(world, cfg, o.c.show_edges != 0);
    dener::render::copy_rgb(dener::render::draw_snapshot(o, cfg, f), rgb, n_bytes, "rgb");
  });
}

DENER_RENDER_API dener_status dener_render_recorder_create(const dener_world* world, const dener_render_options* opts,
                                                           dener_render_recorder** out) {
  if (out) *out = nullptr;
  return guard(__func__, [&] {
    require_not_null(out, "out");
    require_not_null(world, "world");
    auto rec = std::make_unique<dener_render_recorder>();
    rec->opts = dener::render::read_options(opts);
    rec->cfg = dener::render::read_scene_config(world);
    *out = rec.release();
  });
}

DENER_RENDER_API void dener_render_recorder_destroy(dener_render_recorder* rec) { delete rec; }

DENER_RENDER_API dener_status dener_render_recorder_capture(dener_render_recorder* rec, const dener_world* world) {
  return guard(__func__, [&] {
    require_not_null(rec, "rec");
    require_not_null(world, "world");
    dener::render::Frame f = dener::render::read_frame(world, rec->cfg, rec->opts.c.show_edges != 0);
    rec->frames.push_back(std::move(f));  // strong guarantee: nothing changes if this throws
  });
}

DENER_RENDER_API dener_status dener_render_recorder_frame_count_get(const dener_render_recorder* rec, int64_t* n_frames) {
  return guard(__func__, [&] {
    const dener_render_recorder& r = recorder_of(rec);
    require_not_null(n_frames, "n_frames");
    *n_frames = static_cast<int64_t>(r.frames.size());
  });
}

DENER_RENDER_API dener_status dener_render_recorder_clear(dener_render_recorder* rec) {
  return guard(__func__, [&] {
    require_not_null(rec, "rec");
    rec->frames.clear();
    rec->frames.shrink_to_fit();
  });
}

DENER_RENDER_API dener_status dener_render_recorder_frame_rgb(const dener_render_recorder* rec, int64_t index,
                                                              uint8_t* rgb, size_t n_bytes) {
  return guard(__func__, [&] {
    const dener_render_recorder& r = recorder_of(rec);
    require_not_null(rgb, "rgb");
    if (index < 0 || index >= static_cast<int64_t>(r.frames.size()))
      fail(DENER_ERR_INVALID_ARGUMENT, "index = " + std::to_string(index) + " is outside 0 .. " +
                                           std::to_string(static_cast<int64_t>(r.frames.size()) - 1) + " (" +
                                           std::to_string(r.frames.size()) + " frames)");
    const size_t need = static_cast<size_t>(r.opts.c.width) * static_cast<size_t>(r.opts.c.height) * 3;
    if (n_bytes < need)
      fail(DENER_ERR_BUFFER_TOO_SMALL, "rgb holds " + std::to_string(n_bytes) + " bytes, needs " +
                                           std::to_string(need) + " (width * height * 3)");
    dener::render::copy_rgb(dener::render::draw_snapshot(r.opts, r.cfg, r.frames[static_cast<size_t>(index)]), rgb,
                            n_bytes, "rgb");
  });
}

DENER_RENDER_API dener_status dener_render_recorder_trajectory_png(const dener_render_recorder* rec,
                                                                   const char* path) {
  return guard(__func__, [&] {
    const dener_render_recorder& r = recorder_of(rec);
    require_not_null(path, "path");
    if (r.frames.empty()) fail(DENER_ERR_STATE, "the recorder holds no frames; capture some first");
    dener::render::write_png(dener::render::draw_trajectory(r.opts, r.cfg, r.frames), path);
  });
}

DENER_RENDER_API dener_status dener_render_recorder_trajectory_rgb(const dener_render_recorder* rec, uint8_t* rgb,
                                                                   size_t n_bytes) {
  return guard(__func__, [&] {
    const dener_render_recorder& r = recorder_of(rec);
    require_not_null(rgb, "rgb");
    const size_t need = static_cast<size_t>(r.opts.c.width) * static_cast<size_t>(r.opts.c.height) * 3;
    if (n_bytes < need)
      fail(DENER_ERR_BUFFER_TOO_SMALL, "rgb holds " + std::to_string(n_bytes) + " bytes, needs " +
                                           std::to_string(need) + " (width * height * 3)");
    if (r.frames.empty()) fail(DENER_ERR_STATE, "the recorder holds no frames; capture some first");
    dener::render::copy_rgb(dener::render::draw_trajectory(r.opts, r.cfg, r.frames), rgb, n_bytes, "rgb");
  });
}

DENER_RENDER_API dener_status dener_render_video_mp4_supported_get(int32_t* supported) {
  return guard(__func__, [&] {
    require_not_null(supported, "supported");
    *supported = dener::render::mp4_supported() ? 1 : 0;
  });
}

DENER_RENDER_API dener_status dener_render_recorder_video(const dener_render_recorder* rec, const char* path,
                                                          double fps, int32_t* format_used) {
  return guard(__func__, [&] {
    const dener_render_recorder& r = recorder_of(rec);
    require_not_null(path, "path");
    const int32_t format = dener::render::write_video(r.opts, r.cfg, r.frames, path, fps);
    if (format_used) *format_used = format;
  });
}

}  // extern "C"
