// fuzz_run_config_toml: the dener program's TOML run config (frontends/cli/config_file.cpp:
// load_config_file, with toml_guard before toml++, then apply_override and validate_config).
// The input is the file; its first line is also tried as a `--set table.key=value` override.
// toml++ 3.3.0 is compiled into this target from its headers (TOML_HEADER_ONLY=1, NDEBUG as in
// Debian's library), instrumented like the rest, so its TOML_UNREACHABLE (UBSan) is a finding
// here: the guard must keep every such text away from it.
// Asserts: the loader, the override and the check fail only with UsageError (the program's
// exit status 2) and a message; a config they accept passes the C ABI's validation.
#include <exception>
#include <string>

#include "config_file.hpp"
#include "errors.hpp"
#include "fuzz_common.hpp"

using namespace dener_fuzz;

namespace {

template <class F>
bool usage_errors_only(const char* what, F&& f) {
  try {
    f();
    return true;
  } catch (const dener_cli::UsageError& e) {
    if (e.what()[0] == '\0') finding(what, "threw a UsageError without a message");
    return false;
  } catch (const std::exception& e) {
    finding(what, (std::string("threw something other than UsageError: ") + e.what()).c_str());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = write_file("config.toml", data, size);
  dener_cli::Config cfg = dener_cli::default_config();
  const bool loaded = usage_errors_only("load_config_file", [&] { dener_cli::load_config_file(path, cfg); });
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const std::string first_line(text.substr(0, text.find('\n')));
  (void)usage_errors_only("apply_override", [&] { dener_cli::apply_override(first_line, cfg); });
  if (loaded && usage_errors_only("validate_config", [&] { dener_cli::validate_config(cfg, "fuzz"); })) {
    if (dener_world_config_validate(&cfg.world) != DENER_OK || dener_trainer_config_validate(&cfg.trainer) != DENER_OK ||
        dener_run_config_validate(&cfg.run) != DENER_OK)
      finding("validate_config accepted a config the library refuses", dener_last_error());
  }
  return 0;
}
