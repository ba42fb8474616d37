// DDS Security for a node: the enclave folder's files as the participant's QoS properties,
// the ones rmw_cyclonedds sets for an SROS2 enclave (so a dener node and a ROS 2 node on
// Cyclone DDS secure themselves alike), with Cyclone's three plugins (authentication,
// access control, cryptography) loaded from where Cyclone's package installed them.
#include <filesystem>
#include <string>

#include "internal.hpp"

#ifndef DENER_DDS_SECURITY_PLUGIN_DIR
#define DENER_DDS_SECURITY_PLUGIN_DIR ""
#endif

namespace dener_dds {

namespace {

namespace fs = std::filesystem;

bool is_file(const std::string& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

// Cyclone dlopens a plugin by name ("dds_security_auth" -> libdds_security_auth.so on the
// loader's path); Debian installs them in a private folder (libddsc0debian/) that is not on
// it, so the folder CMake found them in at build time is tried first.
std::string plugin(const char* name) {
  const std::string dir = DENER_DDS_SECURITY_PLUGIN_DIR;
  if (!dir.empty()) {
    const std::string path = dir + "/lib" + name + ".so";
    if (is_file(path)) return path;
  }
  return name;
}

struct EnclaveFile {
  const char* property;
  const char* file;
  bool required;
};

// The files of an SROS2 enclave (rmw_dds_common's get_security_files) and the property each
// becomes.
constexpr EnclaveFile kEnclaveFiles[] = {
    {"dds.sec.auth.identity_ca", "identity_ca.cert.pem", true},
    {"dds.sec.auth.identity_certificate", "cert.pem", true},
    {"dds.sec.auth.private_key", "key.pem", true},
    {"dds.sec.access.permissions_ca", "permissions_ca.cert.pem", true},
    {"dds.sec.access.governance", "governance.p7s", true},
    {"dds.sec.access.permissions", "permissions.p7s", true},
    {"org.eclipse.cyclonedds.sec.auth.crl", "crl.pem", false},
};

// Cyclone's three plugins: dds.sec.<kind>.library.{path, init, finalize}.
struct Plugin {
  const char* kind;
  const char* library;
  const char* init;
  const char* finalize;
};

constexpr Plugin kPlugins[] = {
    {"auth", "dds_security_auth", "init_authentication", "finalize_authentication"},
    {"crypto", "dds_security_crypto", "init_crypto", "finalize_crypto"},
    {"access", "dds_security_ac", "init_access_control", "finalize_access_control"},
};

}  // namespace

void set_security_properties(dds_qos_t* qos, const std::string& enclave_dir) {
  std::error_code ec;
  if (!fs::is_directory(enclave_dir, ec))
    fail(DENER_ERR_INVALID_ARGUMENT, "security: '" + enclave_dir +
                                         "' is not a folder (an enclave folder: dener keystore create-enclave)");
  const fs::path abs = fs::absolute(enclave_dir, ec);
  if (ec) fail(DENER_ERR_IO, "security: cannot resolve '" + enclave_dir + "': " + ec.message());
  const std::string dir = abs.string();
  for (const EnclaveFile& f : kEnclaveFiles) {
    const std::string path = dir + "/" + f.file;
    if (!is_file(path)) {
      if (!f.required) continue;
      fail(DENER_ERR_INVALID_ARGUMENT, "security: '" + path + "' is missing; an enclave folder holds identity_ca.cert.pem, "
                                       "cert.pem, key.pem, permissions_ca.cert.pem, governance.p7s and permissions.p7s");
    }
    dds_qset_prop(qos, f.property, ("file:" + path).c_str());
  }
  for (const Plugin& p : kPlugins) {
    const std::string key = std::string("dds.sec.") + p.kind + ".library.";
    dds_qset_prop(qos, (key + "path").c_str(), plugin(p.library).c_str());
    dds_qset_prop(qos, (key + "init").c_str(), p.init);
    dds_qset_prop(qos, (key + "finalize").c_str(), p.finalize);
  }
}

}  // namespace dener_dds
