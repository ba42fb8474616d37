// The policy a command line names: `dener eval`, `render`, `deploy` and `simproxy` take a run
// directory or a file (a policy, or a checkpoint whose actors load as one).
#pragma once

#include <dener/dener.hpp>

#include <string>

namespace dener_cli {

// The policy file a path names: a run directory means DIR/policy.safetensors (or, if the run
// has no policy yet, DIR/checkpoint.safetensors); a file is itself.
std::string resolve_policy_path(const std::string& path);

// Loads the policy file at `path`; a failure is the library's error after "cannot load the
// <role> '<path>'" (role: "policy", "evader policy").
dener::Policy load_policy(const std::string& path, const std::string& role = "policy");

}  // namespace dener_cli
