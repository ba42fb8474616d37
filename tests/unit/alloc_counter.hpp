// Counts heap allocations of the whole process (every thread) while a CountAllocations is
// alive, at the malloc level, so Eigen temporaries (std::malloc) and operator new are both
// caught. The hot paths that must allocate nothing (Policy::act, MAPPO's act/store, a vecenv
// step on a thread pool) are checked with it. How it counts is in alloc_counter.cpp.
#pragma once

#include <cstdint>

namespace dener_test {

// False where no counter can be installed (the tests that need one then skip).
bool alloc_counter_available();
// How allocations are counted here, for failure messages.
const char* alloc_counter_kind();

class CountAllocations {
 public:
  CountAllocations();  // starts counting from zero
  ~CountAllocations();
  CountAllocations(const CountAllocations&) = delete;
  CountAllocations& operator=(const CountAllocations&) = delete;
  int64_t count() const;  // allocations so far
};

// The allocations while f() runs (a CountAllocations around it).
template <class F>
int64_t allocations_during(F&& f) {
  const CountAllocations counting;
  f();
  return counting.count();
}

}  // namespace dener_test
