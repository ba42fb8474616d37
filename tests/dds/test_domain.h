/* A DDS domain id of this test process's own: the first of lo .. hi, starting from one picked
 * by the PID, whose lock file (in /tmp) this process can lock exclusively. The lock is held
 * until the process exits (the kernel drops it even after a crash), so concurrent test
 * processes - other test cases, other build directories - never share a domain, and never see
 * each other's emergency stops. C99 and C++. */
#ifndef DENER_TESTS_DDS_TEST_DOMAIN_H
#define DENER_TESTS_DDS_TEST_DOMAIN_H

#include <fcntl.h>
#include <stdint.h>
#include <stdio.h>
#include <sys/file.h>
#include <unistd.h>

static inline uint32_t dener_test_domain(uint32_t lo, uint32_t hi) {
  static uint32_t chosen = 0;
  uint32_t n = hi - lo + 1, k;
  if (chosen) return chosen;
  for (k = 0; k < n; ++k) {
    const uint32_t d = lo + ((uint32_t)getpid() + k) % n;
    char path[64];
    int fd;
    snprintf(path, sizeof path, "/tmp/dener-dds-test-domain-%u.lock", (unsigned)d);
    fd = open(path, O_RDWR | O_CREAT, 0666);
    if (fd < 0) continue;
    if (flock(fd, LOCK_EX | LOCK_NB) == 0) {
      chosen = d; /* fd stays open: the lock lasts as long as the process */
      return d;
    }
    close(fd);
  }
  chosen = lo + (uint32_t)getpid() % n; /* every domain busy: share one rather than fail */
  return chosen;
}

#endif
