// The tests' one way to count heap allocations. allocation_counter.cpp defines malloc, calloc,
// realloc, aligned_alloc, posix_memalign and memalign for the executable it is linked into:
// glibc lets a program replace them, so operator new, Eigen's aligned allocations, MuJoCo and
// every shared library of the process allocate through them. An allocation is counted while a
// CountAllocations is alive, from any thread.
//
// Link the object library poise_test_allocation_counter (tests/common/CMakeLists.txt) into a
// test executable of its own (the replacement holds for the whole process). It also adds the test
// AllocationCounter.SeesEveryKindOfAllocation to that executable, so a counter that stopped seeing
// allocations fails there.
#pragma once

namespace poise::test {

class CountAllocations {
 public:
  // Counts from zero until destruction; one alive at a time. With `exempt_caller`, an allocation
  // whose call stack holds a function whose mangled name contains it is counted apart (exempt()),
  // not in count(): for the allocations of another module, reported rather than asserted. Names
  // come from backtrace_symbols: the executable needs -rdynamic.
  explicit CountAllocations(const char* exempt_caller = nullptr);
  ~CountAllocations();
  CountAllocations(const CountAllocations&) = delete;
  CountAllocations& operator=(const CountAllocations&) = delete;

  long count() const;   // allocations so far, the exempt ones left out
  long exempt() const;  // allocations so far from an exempt caller
};

// Allocations made by f().
template <class F>
long allocations_in(F&& f) {
  const CountAllocations counted;
  f();
  return counted.count();
}

}  // namespace poise::test
