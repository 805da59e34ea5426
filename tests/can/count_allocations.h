// Replaces the global operator new of a test executable to count every heap
// allocation, for the "steady state allocates nothing" tests. Include it in
// exactly one file of an executable (the replacement functions are global).
#ifndef REFLO_TESTS_CAN_COUNT_ALLOCATIONS_H_
#define REFLO_TESTS_CAN_COUNT_ALLOCATIONS_H_

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<long> g_allocations{0};
}

void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

#endif  // REFLO_TESTS_CAN_COUNT_ALLOCATIONS_H_
