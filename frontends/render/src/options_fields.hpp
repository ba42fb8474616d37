// dener_render_options described once: DENER_RENDER_OPTIONS_FIELDS (the columns are
// dener/boundary/field.hpp's). From it come the defaults (dener_render_options_default), the
// checks of each field and their messages (read_options), the reflection
// (dener_render_options_field_count / _field_info_get) and, through it, the Python class; the
// build fails if a member of render.h's struct is missing from it, has another type or another
// place (options.cpp). The fields' meaning is documented at dener_render_options in render.h.
// Rules that relate two fields (margin against width and height) and the title's characters
// stay in read_options, after the table's checks.
#pragma once

#include <cstdint>

#include "dener/boundary/field.hpp"
#include "dener/boundary/field_reflect.hpp"

namespace dener::render {

using boundary::kNoNames;
using boundary::Real2;
using boundary::Rgb;
using boundary::String;

inline constexpr int32_t kMinSide = 16;
inline constexpr int32_t kMaxSide = 8192;
inline constexpr double kMaxMetres = 1e9;  // |view_center|, view_half_size
inline constexpr int32_t kMaxTitleBytes = 1023;

// clang-format off
#define DENER_RENDER_OPTIONS_FIELDS(X) \
  X(int32_t, width, 800, kMinSide, kMaxSide, closed, kNoNames, "image width in pixels") \
  X(int32_t, height, 800, kMinSide, kMaxSide, closed, kNoNames, "image height in pixels") \
  X(int32_t, margin, 56, 0, (kMaxSide - 8) / 2, closed, kNoNames, "pixels around the view, at most (min(width, height) - 8) / 2") \
  X(double, view_half_size, 0.0, 0, kMaxMetres, closed, kNoNames, "half-size of the view in metres; 0: 1.1 times the world's arena_half_size") \
  X(Real2, view_center, (Real2{0.0, 0.0}), -kMaxMetres, kMaxMetres, closed, kNoNames, "centre of the view in metres") \
  X(bool, show_edges, true, 0, 1, closed, kNoNames, "network edges, one line per connected pair") \
  X(bool, show_cr_circles, true, 0, 1, closed, kNoNames, "circles of radius d_cr around pursuers (CR protocol)") \
  X(bool, show_scale_bar, true, 0, 1, closed, kNoNames, "a scale bar in metres in the bottom band") \
  X(bool, show_legend, true, 0, 1, closed, kNoNames, "swatches of what is drawn in the bottom band") \
  X(bool, show_arena, true, 0, 1, closed, kNoNames, "a thin outline of the arena [-L, L]^2") \
  X(bool, show_time, true, 0, 1, closed, kNoNames, "\"t = 1.2 s\" (steps * dt) at the top right") \
  X(bool, highlight_evader, true, 0, 1, closed, kNoNames, "a green ring around each evader") \
  X(int32_t, line_thickness, 2, 1, 64, closed, kNoNames, "pixels of edges; tails run from a third of twice this to twice this") \
  X(double, font_scale, 1.0, 0, 16, above, kNoNames, "text size relative to the automatic size") \
  X(String, title, nullptr, 0, kMaxTitleBytes, closed, kNoNames, "a title (printable ASCII; other bytes are drawn as '?'), or NULL / \"\" for none") \
  X(Rgb, pursuer_rgb, (Rgb{214, 39, 40}), 0, 255, closed, kNoNames, "pursuers, RGB") \
  X(Rgb, evader_rgb, (Rgb{44, 160, 44}), 0, 255, closed, kNoNames, "evaders, RGB") \
  X(Rgb, obstacle_rgb, (Rgb{128, 128, 128}), 0, 255, closed, kNoNames, "obstacles, RGB") \
  X(Rgb, edge_rgb, (Rgb{70, 90, 180}), 0, 255, closed, kNoNames, "network edges, RGB") \
  X(Rgb, background_rgb, (Rgb{255, 255, 255}), 0, 255, closed, kNoNames, "background and margins, RGB") \
  X(Rgb, text_rgb, (Rgb{30, 30, 30}), 0, 255, closed, kNoNames, "text, scale bar and frame, RGB")
// clang-format on

// The table's values as C++ members with their defaults.
struct OptionValues {
  DENER_RENDER_OPTIONS_FIELDS(DENER_FIELD_MEMBER)
};

// The reflection of the table (static; built on first use).
const boundary::ReflectedTable& options_reflection();

}  // namespace dener::render
