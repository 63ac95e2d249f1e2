#pragma once
// Heap-allocation counter for the tests: malloc/calloc/realloc of the test executable are
// interposed (glibc) and counted while a measurement runs. Eigen allocates through malloc and
// operator new ends in malloc, so both are seen.
#include <atomic>

namespace spacehil::test {

void begin_counting_allocations();
long end_counting_allocations();

// True when the interposition is active (checked by allocating once).
bool allocation_counter_works();

template <class F>
long heap_allocations_during(F&& f) {
  begin_counting_allocations();
  f();
  return end_counting_allocations();
}

}  // namespace spacehil::test
