#include "policy_file.hpp"

#include <filesystem>

#include "errors.hpp"

namespace dener_cli {
namespace fs = std::filesystem;

std::string resolve_policy_path(const std::string& path) {
  std::error_code ec;
  if (!fs::is_directory(path, ec)) return path;
  const fs::path dir(path);
  if (fs::exists(dir / "policy.safetensors", ec)) return (dir / "policy.safetensors").string();
  if (fs::exists(dir / "checkpoint.safetensors", ec)) return (dir / "checkpoint.safetensors").string();
  throw RuntimeError("'" + path + "' is a directory without policy.safetensors or checkpoint.safetensors");
}

dener::Policy load_policy(const std::string& path, const std::string& role) {
  return with_context("cannot load the " + role + " '" + path + "'", [&] { return dener::Policy(path); });
}

}  // namespace dener_cli
