// dener_render_options: its defaults, checks and reflection, all from DENER_RENDER_OPTIONS_FIELDS
// (options_fields.hpp), and the build-time tie of that table to render.h's struct.
#include <algorithm>
#include <cstring>
#include <string>

#include "dener/boundary/field_c.hpp"
#include "internal.hpp"
#include "options_fields.hpp"

namespace dener::render {
namespace {

DENER_TABLE_MATCHES(DENER_RENDER_OPTIONS_FIELDS, dener_render_options)

// The table's checks, in the struct's order; the message names the first offending field.
void check_fields(const dener_render_options& c) {
  static constexpr const char* kPrefix = "opts->";
  DENER_RENDER_OPTIONS_FIELDS(DENER_FIELD_CHECK_C)
}

// What the table cannot say: the margin leaves at least 8 pixels of view on the shorter side.
void check_margin(const dener_render_options& o) {
  const int32_t max_margin = (std::min(o.width, o.height) - 8) / 2;
  if (o.margin > max_margin)
    fail(DENER_ERR_INVALID_ARGUMENT, "opts->margin = " + std::to_string(o.margin) + " is outside [0, " +
                                         std::to_string(max_margin) + "] for a " + std::to_string(o.width) +
                                         " x " + std::to_string(o.height) + " image");
}

}  // namespace

dener_render_options default_options() {
  const OptionValues c{};
  dener_render_options o;
  std::memset(&o, 0, sizeof o);  // the padding too: the struct is copied byte by byte
  o.struct_size = sizeof o;
  DENER_RENDER_OPTIONS_FIELDS(DENER_FIELD_TO_C)
  return o;
}

Options read_options(const dener_render_options* user) {
  Options out;
  out.c = default_options();
  if (user) out.c = boundary::read_sized(user, kOptionsV1Size, out.c, "opts");
  check_fields(out.c);
  check_margin(out.c);
  if (out.c.title) {
    out.title.assign(out.c.title);  // its length was checked by the table
    for (char& ch : out.title)
      if (static_cast<unsigned char>(ch) < 32 || static_cast<unsigned char>(ch) > 126) ch = '?';
  }
  out.c.title = nullptr;  // never kept: the caller's string need not outlive the call
  return out;
}

const boundary::ReflectedTable& options_reflection() {
  static const boundary::ReflectedTable t =
      DENER_REFLECT_TABLE(DENER_RENDER_OPTIONS_FIELDS, "render options", OptionValues, dener_render_options);
  return t;
}

}  // namespace dener::render
