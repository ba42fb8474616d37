// The allocation counter of alloc_counter.hpp:
// - under AddressSanitizer: the sanitizer allocator's malloc hook;
// - with glibc otherwise: malloc/calloc/realloc defined here, forwarding to glibc's __libc_*
//   entry points (the executable's definitions interpose libc's for every caller);
// - elsewhere no counter (the tests that need one skip).
// Only one CountAllocations may be alive at a time (the tests run one after another).
#include "alloc_counter.hpp"

#include <atomic>
#include <cstddef>

#if defined(__SANITIZE_ADDRESS__)
#define DENER_TEST_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define DENER_TEST_SANITIZED 1
#endif
#endif

namespace {
std::atomic<bool> g_counting{false};
std::atomic<int64_t> g_allocations{0};
inline void note_allocation() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

#if defined(DENER_TEST_SANITIZED)
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, size_t),
                                                         void (*free_hook)(const volatile void*));
namespace {
void count_malloc_hook(const volatile void*, size_t) { note_allocation(); }
void count_free_hook(const volatile void*) {}
bool install_counter() {
  static const bool installed = __sanitizer_install_malloc_and_free_hooks(count_malloc_hook, count_free_hook) != 0;
  return installed;
}
constexpr const char* kCounterKind = "sanitizer malloc hook";
}  // namespace
#elif defined(__GLIBC__)
extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void __libc_free(void*);
__attribute__((visibility("default"))) void* malloc(size_t n) noexcept {
  note_allocation();
  return __libc_malloc(n);
}
__attribute__((visibility("default"))) void* calloc(size_t n, size_t m) noexcept {
  note_allocation();
  return __libc_calloc(n, m);
}
__attribute__((visibility("default"))) void* realloc(void* p, size_t n) noexcept {
  note_allocation();
  return __libc_realloc(p, n);
}
__attribute__((visibility("default"))) void free(void* p) noexcept { __libc_free(p); }
}
namespace {
bool install_counter() { return true; }
constexpr const char* kCounterKind = "glibc malloc interposition";
}  // namespace
#else
namespace {
bool install_counter() { return false; }
constexpr const char* kCounterKind = "none";
}  // namespace
#endif

namespace dener_test {

bool alloc_counter_available() { return install_counter(); }
const char* alloc_counter_kind() { return kCounterKind; }

CountAllocations::CountAllocations() {
  g_allocations.store(0);
  g_counting.store(true);
}
CountAllocations::~CountAllocations() { g_counting.store(false); }
int64_t CountAllocations::count() const { return g_allocations.load(); }

}  // namespace dener_test
