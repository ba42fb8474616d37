// Clocks, Cyclone return codes (and their messages at the boundary), and the per-process
// registry of DDS domains.
#include <ctime>
#include <map>
#include <mutex>

#include "internal.hpp"

namespace dener_dds {

int32_t check_dds(int32_t rc, const std::string& what) {
  if (rc >= 0) return rc;
  throw CycloneError(rc, what);
}

dener::boundary::Failure CycloneErrors::operator()() const {
  try {
    throw;
  } catch (const CycloneError& e) {
    return {DENER_ERR_IO, std::string(e.what()) + ": " + dds_strretcode(e.rc()) + " (Cyclone DDS return code " +
                              std::to_string(e.rc()) + ")"};
  }
}

namespace {
int64_t clock_ns(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

struct DomainEntry {
  dds_entity_t domain = 0;  // created here (deleted with the last node), or 0: not ours
  int refs = 0;
};
std::mutex g_domains_mutex;
std::map<uint32_t, DomainEntry>& domains() {
  static std::map<uint32_t, DomainEntry> m;
  return m;
}
}  // namespace

int64_t realtime_ns() { return clock_ns(CLOCK_REALTIME); }
double realtime_s() { return 1e-9 * static_cast<double>(realtime_ns()); }
double monotonic_s() { return 1e-9 * static_cast<double>(clock_ns(CLOCK_MONOTONIC)); }

void acquire_domain(uint32_t domain_id, const char* config) {
  std::lock_guard<std::mutex> lock(g_domains_mutex);
  DomainEntry& e = domains()[domain_id];
  if (e.refs == 0 && config != nullptr) {
    const dds_entity_t d = dds_create_domain(domain_id, config);
    // PRECONDITION_NOT_MET: the domain exists already in this process (made by a participant
    // outside this library); the node joins it as it is.
    if (d < 0 && d != DDS_RETCODE_PRECONDITION_NOT_MET) {
      domains().erase(domain_id);
      check_dds(d, "dds_create_domain " + std::to_string(domain_id) + " (check the Cyclone DDS configuration)");
    }
    e.domain = d > 0 ? d : 0;
  }
  ++e.refs;
}

void release_domain(uint32_t domain_id) {
  std::lock_guard<std::mutex> lock(g_domains_mutex);
  auto it = domains().find(domain_id);
  if (it == domains().end()) return;
  if (--it->second.refs > 0) return;
  if (it->second.domain > 0) dds_delete(it->second.domain);
  domains().erase(it);
}

}  // namespace dener_dds
