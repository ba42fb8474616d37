// `dener keystore init DIR` and `dener keystore create-enclave DIR ENCLAVE --role ROLE`: a
// DDS Security keystore in SROS2's layout (ros2 security create_keystore / create_enclave),
// written with OpenSSL, so that a dener node (dds.h's `security`) and a ROS 2 node on Cyclone
// DDS use the same files:
//   DIR/public/ca.cert.pem              the CA (one for identities and permissions, as SROS2)
//   DIR/public/{identity,permissions}_ca.cert.pem -> ca.cert.pem
//   DIR/private/ca.key.pem              its key (0600); {identity,permissions}_ca.key.pem -> it
//   DIR/enclaves/governance.xml, .p7s   the domain's rules, S/MIME-signed by the CA
//   DIR/enclaves/<enclave>/             one identity: cert.pem, key.pem (0600), permissions.xml
//                                        and .p7s, links to the CA certificates and governance
// Keys are prime256v1 (DDS Security 9.3.1), certificates SHA-256, valid from a day ago for ten
// years, as SROS2 writes them. The governance is SROS2's default: no unauthenticated
// participant, join access control, discovery and liveliness encrypted, RTPS messages signed,
// every topic's data encrypted with read and write access control. What differs from SROS2 is
// the permissions: SROS2 grants every enclave every topic; here the enclave's --role grants
// only what that role of dener needs (kRoles), so that a stolen low-privilege identity cannot
// steer drones.
#include <openssl/bn.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>
#include <sys/stat.h>

#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "errors.hpp"
#include "text_file.hpp"

namespace dener_cli {

namespace {

namespace fs = std::filesystem;

// What each role may publish and subscribe: DDS topic names with fnmatch wildcards, native and
// ROS 2 wire (dds.h lists the topics; rt/poses is the default topic of --poses mocap, a
// NamedPoseArray of every body; rt/clock is --clock ros's simulated time, which the proxy, as
// the simulator, publishes and the ground station reads; both publish ros_discovery_info, the
// ROS 2 graph entry of --mode ros2; rq/all/*Request and rr/all/*Reply are Crazyswarm2's
// fleet-wide services of --use-services: the ground station, their client, sends the requests
// and reads the replies, the proxy, their server, the other way round). The ground station (dener deploy) alone may command
// drones and stop them; the proxy (dener simproxy, or the radio's owner) alone may report
// poses; an observer reads everything and publishes nothing; `any` is SROS2's default grant,
// every topic both ways (for ROS 2 nodes such as Crazyswarm2's server, which also use rosout,
// parameters and services).
struct Role {
  const char* name;
  std::vector<const char*> publish, subscribe;
  const char* help;
};

const std::vector<Role>& roles() {
  static const std::vector<Role> r = {
      {"ground",
       {"dener/*/setpoint", "dener/emergency_stop", "dener/fleet_status", "rt/*/cmd_position", "rt/*/cmd_full_state",
        "rt/dener/emergency_stop", "ros_discovery_info", "rq/all/*Request"},
       {"dener/*/pose", "dener/emergency_stop", "rt/*/pose", "rt/poses", "rt/dener/emergency_stop", "rt/clock",
        "rr/all/*Reply"},
       "dener deploy: publishes setpoints, the emergency stop, the fleet status and service requests; reads poses "
       "and service replies"},
      {"proxy",
       {"dener/*/pose", "rt/*/pose", "rt/poses", "rt/clock", "ros_discovery_info", "rr/all/*Reply"},
       {"dener/*/setpoint", "dener/emergency_stop", "dener/fleet_status", "rt/*/cmd_position", "rt/*/cmd_full_state",
        "rt/dener/emergency_stop", "rq/all/*Request"},
       "dener simproxy or the radio's owner: publishes poses and service replies; reads setpoints, the emergency "
       "stop, the fleet status and service requests"},
      {"observer", {}, {"*"}, "reads every topic, publishes none (loggers, dashboards)"},
      {"any", {"*"}, {"*"}, "every topic both ways, SROS2's default grant (ROS 2 nodes such as Crazyswarm2's server)"},
  };
  return r;
}

const Role* find_role(const std::string& name) {
  for (const Role& r : roles())
    if (name == r.name) return &r;
  return nullptr;
}

// OpenSSL's last error, for messages.
std::string ssl_error() {
  const unsigned long e = ERR_get_error();
  if (e == 0) return "no OpenSSL error recorded";
  char buf[256];
  ERR_error_string_n(e, buf, sizeof buf);
  ERR_clear_error();
  return buf;
}

template <class T, void (*Free)(T*)>
struct Deleter {
  void operator()(T* p) const { Free(p); }
};
using Key = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using Cert = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using Bio = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using Pkcs7 = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;

void ssl_check(bool ok, const std::string& what) {
  if (!ok) throw RuntimeError(what + " failed: " + ssl_error());
}

Key new_ec_key() {
  Key k(EVP_PKEY_Q_keygen(nullptr, nullptr, "EC", "P-256"));
  ssl_check(k != nullptr, "generating a prime256v1 key");
  return k;
}

// A certificate for `key` with subject CN=common_name, signed by issuer_key (issuer: its
// certificate, or nullptr for a self-signed CA).
Cert new_certificate(EVP_PKEY* key, const std::string& common_name, bool ca, X509* issuer, EVP_PKEY* issuer_key) {
  Cert c(X509_new());
  ssl_check(c != nullptr, "X509_new");
  ssl_check(X509_set_version(c.get(), 2) == 1, "X509_set_version");
  {
    std::unique_ptr<BIGNUM, Deleter<BIGNUM, BN_free>> serial(BN_new());
    ssl_check(serial && BN_rand(serial.get(), 159, BN_RAND_TOP_ANY, BN_RAND_BOTTOM_ANY) == 1, "a random serial number");
    ssl_check(BN_to_ASN1_INTEGER(serial.get(), X509_get_serialNumber(c.get())) != nullptr, "the serial number");
  }
  // From a day ago (SROS2 does the same, for peers whose clock is a little behind) for ten years.
  ssl_check(X509_gmtime_adj(X509_getm_notBefore(c.get()), -24L * 3600) != nullptr, "notBefore");
  ssl_check(X509_gmtime_adj(X509_getm_notAfter(c.get()), 3650L * 24 * 3600) != nullptr, "notAfter");
  X509_NAME* name = X509_get_subject_name(c.get());
  ssl_check(X509_NAME_add_entry_by_txt(name, "CN", MBSTRING_UTF8,
                                       reinterpret_cast<const unsigned char*>(common_name.c_str()), -1, -1, 0) == 1,
            "the subject name");
  ssl_check(X509_set_issuer_name(c.get(), issuer ? X509_get_subject_name(issuer) : name) == 1, "the issuer name");
  ssl_check(X509_set_pubkey(c.get(), key) == 1, "X509_set_pubkey");
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, issuer ? issuer : c.get(), c.get(), nullptr, nullptr, 0);
  std::unique_ptr<X509_EXTENSION, Deleter<X509_EXTENSION, X509_EXTENSION_free>> bc(
      X509V3_EXT_conf_nid(nullptr, &ctx, NID_basic_constraints, ca ? "critical,CA:TRUE,pathlen:1" : "CA:FALSE"));
  ssl_check(bc && X509_add_ext(c.get(), bc.get(), -1) == 1, "basicConstraints");
  ssl_check(X509_sign(c.get(), issuer_key, EVP_sha256()) > 0, "signing the certificate");
  return c;
}

// path opened for reading ("rb") or writing ("wb").
Bio open_file(const fs::path& path, const char* mode) {
  Bio b(BIO_new_file(path.c_str(), mode));
  if (!b) throw RuntimeError(std::string(mode[0] == 'r' ? "cannot read '" : "cannot write '") + path.string() + "': " +
                             ssl_error());
  return b;
}

void write_pem_key(const fs::path& path, EVP_PKEY* key) {
  const Bio out = open_file(path, "wb");
  ::chmod(path.c_str(), 0600);  // before anything secret is in it
  ssl_check(PEM_write_bio_PrivateKey(out.get(), key, nullptr, nullptr, 0, nullptr, nullptr) == 1,
            "writing '" + path.string() + "'");
}

void write_pem_cert(const fs::path& path, X509* cert) {
  const Bio out = open_file(path, "wb");
  ssl_check(PEM_write_bio_X509(out.get(), cert) == 1, "writing '" + path.string() + "'");
}

Key read_pem_key(const fs::path& path) {
  const Bio in = open_file(path, "rb");
  Key k(PEM_read_bio_PrivateKey(in.get(), nullptr, nullptr, nullptr));
  ssl_check(k != nullptr, "reading the key '" + path.string() + "'");
  return k;
}

Cert read_pem_cert(const fs::path& path) {
  const Bio in = open_file(path, "rb");
  Cert c(PEM_read_bio_X509(in.get(), nullptr, nullptr, nullptr));
  ssl_check(c != nullptr, "reading the certificate '" + path.string() + "'");
  return c;
}

// `document` S/MIME-signed by cert/key, cleartext with text/plain headers (PKCS7_DETACHED |
// PKCS7_TEXT), as SROS2 signs governance and permissions and Cyclone's access control reads them.
void write_signed(const fs::path& path, const std::string& document, X509* cert, EVP_PKEY* key) {
  const int flags = PKCS7_DETACHED | PKCS7_TEXT;
  Bio data(BIO_new_mem_buf(document.data(), static_cast<int>(document.size())));
  ssl_check(data != nullptr, "BIO_new_mem_buf");
  Pkcs7 p7(PKCS7_sign(cert, key, nullptr, data.get(), flags));
  ssl_check(p7 != nullptr, "signing '" + path.string() + "'");
  Bio again(BIO_new_mem_buf(document.data(), static_cast<int>(document.size())));
  const Bio out = open_file(path, "wb");
  ssl_check(SMIME_write_PKCS7(out.get(), p7.get(), again.get(), flags) == 1, "writing '" + path.string() + "'");
}

// A relative symbolic link dst -> target (SROS2 links the CA files into each enclave).
void link(const fs::path& target, const fs::path& dst) {
  std::error_code ec;
  fs::remove(dst, ec);
  // Lexically (as SROS2's os.path.relpath): links to links stay links, not their targets.
  const fs::path rel = fs::absolute(target).lexically_normal().lexically_relative(
      fs::absolute(dst.parent_path()).lexically_normal());
  fs::create_symlink(rel, dst, ec);
  if (ec) throw RuntimeError("cannot link '" + dst.string() + "': " + ec.message());
}

// --domain, else ROS_DOMAIN_ID (0 .. 232, digits only: it goes into the XML), else 0.
std::string domain_text(int64_t domain) {
  if (domain >= 0) return std::to_string(domain);
  const char* env = std::getenv("ROS_DOMAIN_ID");
  if (!env || !*env) return "0";
  const std::string v = env;
  if (v.size() > 3 || v.find_first_not_of("0123456789") != std::string::npos || std::stoi(v) > 232)
    throw UsageError("ROS_DOMAIN_ID='" + v + "' is not in 0 .. 232");
  return std::to_string(std::stoi(v));
}

std::string governance_xml(const std::string& domain) {
  return R"(<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
    xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains>
        <id>)" + domain + R"(</id>
      </domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>SIGN</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
)";
}

std::string utc(std::time_t t) {
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

std::string topics_xml(const char* verb, const std::vector<const char*>& topics) {
  if (topics.empty()) return "";
  std::string s = "        <" + std::string(verb) + ">\n          <topics>\n";
  for (const char* t : topics) s += "            <topic>" + std::string(t) + "</topic>\n";
  return s + "          </topics>\n        </" + verb + ">\n";
}

std::string permissions_xml(const std::string& enclave, const Role& role, const std::string& domain) {
  const std::time_t now = std::time(nullptr);
  return R"(<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
    xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name=")" + enclave + R"(">
      <subject_name>CN=)" + enclave + R"(</subject_name>
      <validity>
        <not_before>)" + utc(now - 24 * 3600) + R"(</not_before>
        <not_after>)" + utc(now + 3650L * 24 * 3600) + R"(</not_after>
      </validity>
      <allow_rule>
        <domains>
          <id>)" + domain + R"(</id>
        </domains>
)" + topics_xml("publish", role.publish) + topics_xml("subscribe", role.subscribe) + R"(      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
)";
}

bool is_keystore(const fs::path& dir) {
  for (const char* f : {"public/permissions_ca.cert.pem", "public/identity_ca.cert.pem", "private/permissions_ca.key.pem",
                        "private/identity_ca.key.pem", "enclaves/governance.p7s"})
    if (!fs::is_regular_file(dir / f)) return false;
  return true;
}

// SROS2's rule (a ROS namespace): "/", then segments of [A-Za-z0-9_] not starting with a
// digit, separated by single '/'; no trailing '/'.
void check_enclave_name(const std::string& e) {
  auto bad = [&](const std::string& why) {
    throw UsageError("enclave '" + e + "': " + why + " (e.g. /dener/ground)");
  };
  if (e.empty() || e[0] != '/') bad("it must start with '/'");
  if (e.size() == 1) bad("it must name at least one segment");
  if (e.back() == '/') bad("it must not end with '/'");
  if (e.size() > 200) bad("it is longer than 200 characters");
  bool segment_start = true;
  for (size_t i = 1; i < e.size(); ++i) {
    const char c = e[i];
    if (c == '/') {
      if (segment_start) bad("it has an empty segment");
      segment_start = true;
      continue;
    }
    const bool alnum = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
    if (!alnum) bad("it may hold only letters, digits, '_' and '/'");
    if (segment_start && c >= '0' && c <= '9') bad("a segment must not start with a digit");
    segment_start = false;
  }
}

void make_dirs(const fs::path& p) {
  std::error_code ec;
  fs::create_directories(p, ec);
  if (ec) throw RuntimeError("cannot create '" + p.string() + "': " + ec.message());
}

int keystore_init(const KeystoreOptions& opt) {
  const fs::path dir = opt.dir;
  if (is_keystore(dir)) throw UsageError("'" + dir.string() + "' is already a keystore (delete it to start again)");
  for (const char* sub : {"public", "private", "enclaves"}) make_dirs(dir / sub);
  ::chmod((dir / "private").c_str(), 0700);
  const Key key = new_ec_key();
  const Cert cert = new_certificate(key.get(), "sros2CA", /*ca=*/true, nullptr, key.get());
  write_pem_key(dir / "private/ca.key.pem", key.get());
  write_pem_cert(dir / "public/ca.cert.pem", cert.get());
  for (const char* role : {"identity_ca", "permissions_ca"}) {
    link(dir / "public/ca.cert.pem", dir / "public" / (std::string(role) + ".cert.pem"));
    link(dir / "private/ca.key.pem", dir / "private" / (std::string(role) + ".key.pem"));
  }
  const std::string domain = domain_text(opt.domain);
  const std::string gov = governance_xml(domain);
  write_text_file((dir / "enclaves/governance.xml").string(), gov);
  write_signed(dir / "enclaves/governance.p7s", gov, cert.get(), key.get());
  std::printf("dener keystore: %s: a CA (public/ca.cert.pem, private/ca.key.pem) and the governance of domain %s "
              "(enclaves/governance.p7s); next: dener keystore create-enclave %s /dener/ground --role ground\n",
              dir.c_str(), domain.c_str(), dir.c_str());
  return 0;
}

int keystore_create_enclave(const KeystoreOptions& opt) {
  const fs::path dir = opt.dir;
  if (!is_keystore(dir))
    throw UsageError("'" + dir.string() + "' is not a keystore (dener keystore init " + dir.string() + " makes one)");
  check_enclave_name(opt.enclave);
  const Role* role = find_role(opt.role);
  if (!role) throw UsageError("--role '" + opt.role + "' is not one of ground, proxy, observer, any");
  const fs::path key_dir = dir / "enclaves" / opt.enclave.substr(1);
  make_dirs(key_dir);
  link(dir / "public/identity_ca.cert.pem", key_dir / "identity_ca.cert.pem");
  link(dir / "public/permissions_ca.cert.pem", key_dir / "permissions_ca.cert.pem");
  link(dir / "enclaves/governance.p7s", key_dir / "governance.p7s");
  // An identity is made once (as SROS2): running again with another role re-grants it.
  if (!fs::is_regular_file(key_dir / "cert.pem") || !fs::is_regular_file(key_dir / "key.pem")) {
    const Key ca_key = read_pem_key(dir / "private/identity_ca.key.pem");
    const Cert ca = read_pem_cert(dir / "public/identity_ca.cert.pem");
    const Key key = new_ec_key();
    const Cert cert = new_certificate(key.get(), opt.enclave, /*ca=*/false, ca.get(), ca_key.get());
    write_pem_key(key_dir / "key.pem", key.get());
    write_pem_cert(key_dir / "cert.pem", cert.get());
  }
  const std::string perms = permissions_xml(opt.enclave, *role, domain_text(opt.domain));
  write_text_file((key_dir / "permissions.xml").string(), perms);
  const Key pca_key = read_pem_key(dir / "private/permissions_ca.key.pem");
  const Cert pca = read_pem_cert(dir / "public/permissions_ca.cert.pem");
  write_signed(key_dir / "permissions.p7s", perms, pca.get(), pca_key.get());
  std::printf("dener keystore: enclave %s (role %s: %s) in %s; use it with --security %s\n", opt.enclave.c_str(),
              role->name, role->help, key_dir.c_str(), key_dir.c_str());
  return 0;
}

}  // namespace

std::string keystore_roles_help() {
  std::string s;
  for (const Role& r : roles()) s += std::string(s.empty() ? "" : "; ") + r.name + ": " + r.help;
  return s;
}

int run_keystore(const KeystoreOptions& opt) {
  return opt.action == "init" ? keystore_init(opt) : keystore_create_enclave(opt);
}

}  // namespace dener_cli
