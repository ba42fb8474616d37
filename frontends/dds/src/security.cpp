// DDS Security for a node: the enclave folder's files as the participant's QoS properties,
// the ones rmw_cyclonedds sets for an SROS2 enclave (so a dener node and a ROS 2 node on
// Cyclone DDS secure themselves alike), with Cyclone's three plugins (authentication,
// access control, cryptography) loaded from where Cyclone's package installed them.
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>

#include <string>

#include "internal.hpp"

#ifndef DENER_DDS_SECURITY_PLUGIN_DIR
#define DENER_DDS_SECURITY_PLUGIN_DIR ""
#endif

namespace dener_dds {

namespace {

bool is_file(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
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

std::string absolute(const std::string& dir) {
  if (!dir.empty() && dir[0] == '/') return dir;
  char* cwd = ::getcwd(nullptr, 0);
  if (!cwd) fail(DENER_ERR_IO, "security: cannot resolve '" + dir + "' (getcwd failed)");
  std::string out = std::string(cwd) + "/" + dir;
  ::free(cwd);
  return out;
}

}  // namespace

void set_security_properties(dds_qos_t* qos, const std::string& enclave_dir) {
  struct stat st {};
  if (::stat(enclave_dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
    fail(DENER_ERR_INVALID_ARGUMENT, "security: '" + enclave_dir +
                                         "' is not a folder (an enclave folder: dener keystore create-enclave)");
  const std::string dir = absolute(enclave_dir);
  for (const EnclaveFile& f : kEnclaveFiles) {
    const std::string path = dir + "/" + f.file;
    if (!is_file(path)) {
      if (!f.required) continue;
      fail(DENER_ERR_INVALID_ARGUMENT, "security: '" + path + "' is missing; an enclave folder holds identity_ca.cert.pem, "
                                       "cert.pem, key.pem, permissions_ca.cert.pem, governance.p7s and permissions.p7s");
    }
    dds_qset_prop(qos, f.property, ("file:" + path).c_str());
  }
  dds_qset_prop(qos, "dds.sec.auth.library.path", plugin("dds_security_auth").c_str());
  dds_qset_prop(qos, "dds.sec.auth.library.init", "init_authentication");
  dds_qset_prop(qos, "dds.sec.auth.library.finalize", "finalize_authentication");
  dds_qset_prop(qos, "dds.sec.crypto.library.path", plugin("dds_security_crypto").c_str());
  dds_qset_prop(qos, "dds.sec.crypto.library.init", "init_crypto");
  dds_qset_prop(qos, "dds.sec.crypto.library.finalize", "finalize_crypto");
  dds_qset_prop(qos, "dds.sec.access.library.path", plugin("dds_security_ac").c_str());
  dds_qset_prop(qos, "dds.sec.access.library.init", "init_access_control");
  dds_qset_prop(qos, "dds.sec.access.library.finalize", "finalize_access_control");
}

}  // namespace dener_dds
