#pragma once
// Proof of "no heap allocation": counts every operator new in the process (std::vector, std::string, …)
// and lets a test forbid Eigen allocations as well. Include in exactly one test file per test binary
// via FRUGAL_DEFINE_ALLOCATION_COUNTER.
//
// Under a sanitizer (ASan, TSan, MSan) the sanitizer owns malloc and operator new: replacing them
// here would bypass its allocator (ASan then crashes in its own start-up, before main). There the
// counters are fed by the sanitizer's allocation hook instead, which sees every allocation of the
// process (malloc, calloc, realloc, operator new), so the same tests count the same thing.
#include <Eigen/Core>
#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define FRUGAL_SANITIZER_ALLOCATOR 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define FRUGAL_SANITIZER_ALLOCATOR 1
#endif
#endif
#ifdef FRUGAL_SANITIZER_ALLOCATOR
#include <sanitizer/allocator_interface.h>
#endif

namespace frugal::testing {
inline std::atomic<long> g_allocations{0};  // operator new calls
inline std::atomic<long> g_mallocs{0};      // malloc/calloc/realloc calls (FRUGAL_DEFINE_MALLOC_COUNTER;
                                            // under a sanitizer: every allocation, operator new included)
// RAII: inside the scope Eigen asserts on allocation (Debug builds only: eigen_assert is compiled
// out under NDEBUG) and every operator new, and with FRUGAL_DEFINE_MALLOC_COUNTER every malloc
// (Eigen allocates with std::malloc), is counted.
struct NoMallocScope {
  long start;
  NoMallocScope() : start(total()) { Eigen::internal::set_is_malloc_allowed(false); }
  ~NoMallocScope() { Eigen::internal::set_is_malloc_allowed(true); }
  long allocations() const { return total() - start; }
  static long total() { return g_allocations.load() + g_mallocs.load(); }
};

#ifdef FRUGAL_SANITIZER_ALLOCATOR
inline void count_sanitizer_allocation(const volatile void*, std::size_t) {
  g_mallocs.fetch_add(1, std::memory_order_relaxed);
}
inline void ignore_sanitizer_free(const volatile void*) {}
inline bool install_sanitizer_hook() {
  return __sanitizer_install_malloc_and_free_hooks(count_sanitizer_allocation, ignore_sanitizer_free) != 0;
}
#endif
}  // namespace frugal::testing

#ifdef FRUGAL_SANITIZER_ALLOCATOR

// Installed by a static initializer: allocations before it (the runtime's own start-up) are not
// counted, which no test needs.
#define FRUGAL_DEFINE_ALLOCATION_COUNTER                                                        \
  namespace {                                                                                    \
  [[maybe_unused]] const bool frugal_sanitizer_hook_installed = frugal::testing::install_sanitizer_hook(); \
  }
// The hook above already counts malloc, calloc and realloc.
#define FRUGAL_DEFINE_MALLOC_COUNTER static_assert(true, "counted by the sanitizer's allocation hook");

#else

#define FRUGAL_DEFINE_ALLOCATION_COUNTER                                                       \
  void* operator new(std::size_t n) {                                                           \
    frugal::testing::g_allocations.fetch_add(1, std::memory_order_relaxed);                    \
    if (void* p = std::malloc(n ? n : 1)) return p;                                             \
    throw std::bad_alloc();                                                                     \
  }                                                                                             \
  void operator delete(void* p) noexcept { std::free(p); }                                      \
  void operator delete(void* p, std::size_t) noexcept { std::free(p); }

// Interposes malloc/calloc/realloc (glibc: __libc_* do the work) so that Eigen's allocations are
// counted in Release builds too. At most once per test binary, and not where a test file
// interposes malloc itself.
#define FRUGAL_DEFINE_MALLOC_COUNTER                                                              \
  extern "C" {                                                                                    \
  void* __libc_malloc(std::size_t);                                                               \
  void* __libc_calloc(std::size_t, std::size_t);                                                  \
  void* __libc_realloc(void*, std::size_t);                                                       \
  void* malloc(std::size_t n) {                                                                   \
    frugal::testing::g_mallocs.fetch_add(1, std::memory_order_relaxed);                          \
    return __libc_malloc(n);                                                                      \
  }                                                                                               \
  void* calloc(std::size_t n, std::size_t s) {                                                    \
    frugal::testing::g_mallocs.fetch_add(1, std::memory_order_relaxed);                          \
    return __libc_calloc(n, s);                                                                   \
  }                                                                                               \
  void* realloc(void* p, std::size_t n) {                                                         \
    frugal::testing::g_mallocs.fetch_add(1, std::memory_order_relaxed);                          \
    return __libc_realloc(p, n);                                                                  \
  }                                                                                               \
  }

#endif
