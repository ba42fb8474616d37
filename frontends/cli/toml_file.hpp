// Reading a TOML file the dener program was given (a run config, a sweep spec): only a regular
// file, at most 16 MiB, checked by toml_guard before toml++ sees its text.
#pragma once

#include <toml++/toml.h>

#include <string>

namespace dener_cli {

// The parsed document. Throws UsageError("<what>: FILE[:LINE:COL]: <why>") for a file that is
// missing, a directory, too large, refused by the guard or not TOML.
toml::table read_toml_file(const std::string& path, const std::string& what);

// "FILE:LINE:COL" of a node of such a file, or `origin` when the node has no position.
std::string toml_where(const std::string& origin, const toml::source_region& src);

}  // namespace dener_cli
