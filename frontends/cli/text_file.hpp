// Reports the program writes (eval.json, deploy and simproxy summaries), all or nothing.
#pragma once

#include <string>

namespace dener_cli {

// Writes text to path atomically: a temporary file next to it (`<path>.tmp.<pid>`), fsync,
// then rename over path. On any failure (a full disk, a file size limit) the temporary file is
// removed and the old path, if any, is left as it was; the error says why. "-" is stdout.
void write_text_file(const std::string& path, const std::string& text);

}  // namespace dener_cli
