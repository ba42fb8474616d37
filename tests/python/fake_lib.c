/* Libraries that are not the libdener the binding was written for, to prove it refuses them:
 * with FAKE_ABI, one that claims another ABI major; without, one with no dener_abi_version. */
#include <stdint.h>

#define EXPORT __attribute__((visibility("default")))

#ifdef FAKE_ABI
EXPORT int32_t dener_abi_version(void) { return FAKE_ABI; }
EXPORT const char* dener_version(void) { return "99.0.0-fake"; }
#else
EXPORT int32_t not_dener(void) { return 0; }
#endif
