#pragma once
// Proof of "no heap allocation": counts every operator new in the process (std::vector, std::string, …)
// and lets a test forbid Eigen allocations as well. Include in exactly one test file per test binary
// via FRUGAL_DEFINE_ALLOCATION_COUNTER.
#include <Eigen/Core>
#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace frugal::testing {
inline std::atomic<long> g_allocations{0};
// RAII: inside the scope Eigen asserts on allocation and operator new calls are counted.
struct NoMallocScope {
  long start;
  NoMallocScope() : start(g_allocations.load()) { Eigen::internal::set_is_malloc_allowed(false); }
  ~NoMallocScope() { Eigen::internal::set_is_malloc_allowed(true); }
  long allocations() const { return g_allocations.load() - start; }
};
}  // namespace frugal::testing

#define FRUGAL_DEFINE_ALLOCATION_COUNTER                                                       \
  void* operator new(std::size_t n) {                                                           \
    frugal::testing::g_allocations.fetch_add(1, std::memory_order_relaxed);                    \
    if (void* p = std::malloc(n ? n : 1)) return p;                                             \
    throw std::bad_alloc();                                                                     \
  }                                                                                             \
  void operator delete(void* p) noexcept { std::free(p); }                                      \
  void operator delete(void* p, std::size_t) noexcept { std::free(p); }
