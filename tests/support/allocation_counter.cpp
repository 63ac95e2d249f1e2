#include "support/allocation_counter.hpp"

#include <cstddef>
#include <cstdlib>

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
inline void note_allocation() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t n, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* malloc(std::size_t size) {
  note_allocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  note_allocation();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  note_allocation();
  return __libc_realloc(p, size);
}
}

namespace spacehil::test {

void begin_counting_allocations() {
  g_allocations.store(0);
  g_counting.store(true);
}

long end_counting_allocations() {
  g_counting.store(false);
  return g_allocations.load();
}

bool allocation_counter_works() {
  static void* (*volatile probe)(std::size_t) = std::malloc;
  const long n = heap_allocations_during([] { std::free(probe(64)); });
  return n == 1;
}

}  // namespace spacehil::test
