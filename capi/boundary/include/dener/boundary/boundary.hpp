// The C ABI boundary, written once for libdener, libdener_render and libdener_dds (internal,
// header-only; never installed). Each library:
//   - declares a tag and keeps its own last error:  struct Tag {}; using Last = LastError<Tag>;
//     and returns Last::get() from its dener_*_last_error();
//   - runs every entry point's body in guard<Last>(__func__, body, translate), where translate
//     (optional) turns the exceptions only that library knows (core::Error, cv::Exception,
//     Cyclone's return codes) into a Failure;
//   - checks arguments with require_not_null / require_capacity and struct_size with
//     read_sized / output_size / write_default, so every struct of every library follows one
//     rule (struct_size.hpp).
#pragma once

#include "dener/boundary/error.hpp"
#include "dener/boundary/guard.hpp"
#include "dener/boundary/last_error.hpp"
#include "dener/boundary/struct_size.hpp"
