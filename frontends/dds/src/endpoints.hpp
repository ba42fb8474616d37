// What every endpoint of a node is made with: the QoS owner, the QoS rules and the take loop
// (node.cpp's topics and services.cpp's request/reply topics share them). Internal.
#pragma once

#include <dds/dds.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "internal.hpp"

namespace dener_dds {

// QoS owner (dds_create_qos / dds_delete_qos).
class Qos {
 public:
  Qos() : q_(dds_create_qos()) {
    if (!q_) throw Error(DENER_ERR_OUT_OF_MEMORY, "dds_create_qos failed");
  }
  ~Qos() { dds_delete_qos(q_); }
  Qos(const Qos&) = delete;
  Qos& operator=(const Qos&) = delete;
  dds_qos_t* get() const { return q_; }

 private:
  dds_qos_t* q_;
};

// Every endpoint: RELIABLE (or, for a reader that must also match best-effort writers,
// BEST_EFFORT), VOLATILE, KEEP_LAST depth. Writers send XCDR1 only (classic CDR,
// what rmw_cyclonedds sends and expects); readers accept XCDR1 and XCDR2 (a reader cannot
// decide what a writer sends, and XCDR2 from a non-ROS writer is still readable).
inline void endpoint_qos(dds_qos_t* q, int32_t depth, bool writer, bool best_effort = false) {
  if (best_effort)
    dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
  else
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, depth);
  if (writer) {
    const dds_data_representation_id_t xcdr1[] = {DDS_DATA_REPRESENTATION_XCDR1};
    dds_qset_data_representation(q, 1, xcdr1);
  } else {
    const dds_data_representation_id_t both[] = {DDS_DATA_REPRESENTATION_XCDR1, DDS_DATA_REPRESENTATION_XCDR2};
    dds_qset_data_representation(q, 2, both);
    // A node never reads what it wrote itself (an e-stop it sent is not news to it).
    dds_qset_ignorelocal(q, DDS_IGNORELOCAL_PARTICIPANT);
  }
}

inline constexpr uint32_t kMaxTake = 32;

// Takes the valid samples of a reader, oldest first, calling f(sample, info) for each, until
// the reader is empty or `cap` of them were handed over (the rest stay in the reader; invalid
// ones, disposals, are dropped on the way). Returns how many were handed over.
template <class T, class F>
size_t take_all(dds_entity_t reader, F&& f, size_t cap = SIZE_MAX) {
  size_t valid = 0;
  while (valid < cap) {
    const uint32_t want = static_cast<uint32_t>(std::min<size_t>(kMaxTake, cap - valid));
    void* samples[kMaxTake] = {};
    dds_sample_info_t infos[kMaxTake];
    const dds_return_t n = dds_take(reader, samples, infos, want, want);
    check_dds(n, "dds_take");
    for (dds_return_t i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      ++valid;
      f(*static_cast<const T*>(samples[i]), infos[i]);
    }
    if (n > 0) check_dds(dds_return_loan(reader, samples, n), "dds_return_loan");
    if (n < static_cast<dds_return_t>(want)) break;
  }
  return valid;
}

}  // namespace dener_dds
