// A per-thread heap-allocation counter and a GoogleTest guard built on it, so that a test can
// prove a hot loop (Step(), the twin's receive-step-publish cycle) allocation-free instead of
// promising it (STYLE.md, example 5; after Drake's common/test_utilities/limit_malloc.h).
//
// heap_guard.cpp replaces the global operator new/delete (every standard form) and, except under
// AddressSanitizer, malloc/calloc/realloc/free/aligned_alloc/posix_memalign/memalign/valloc/
// pvalloc. Each call that asks for memory adds one to a counter of the calling thread; freeing is
// not counted. Under AddressSanitizer only operator new/new[] are counted, because ASan supplies
// malloc itself: a bare malloc() in the code under test is then not seen.
//
// Usage:
//   EXPECT_NO_HEAP_ALLOCATION(solver.Step(state, dt_s));
// or, for a block:
//   {
//     forgetwin::test::HeapGuard guard;
//     for (int i = 0; i < 100; ++i) solver.Step(state, dt_s);
//   }  // adds a test failure here if anything in the block allocated
#pragma once

#include <cstdint>
#include <source_location>

namespace forgetwin::test {

// Number of heap allocations (calls to operator new/new[] and the malloc family; see above) made
// by the calling thread since it started. Allocation-free and lock-free.
std::int64_t AllocationCount();

// The same over every thread of the process: for code that hands work to threads of its own.
std::int64_t ProcessAllocationCount();

// Records the calling thread's AllocationCount() when made; when destroyed, adds a non-fatal
// GoogleTest failure, reported at the place where the guard was made, if the thread allocated in
// between. Allocations by other threads are not counted. Use it on one thread only.
class HeapGuard {
 public:
  // `what` names the guarded code in the failure message; it must outlive the guard.
  explicit HeapGuard(const char* what = "the guarded scope",
                     std::source_location where = std::source_location::current());
  ~HeapGuard();

  HeapGuard(const HeapGuard&) = delete;
  HeapGuard& operator=(const HeapGuard&) = delete;
  HeapGuard(HeapGuard&&) = delete;
  HeapGuard& operator=(HeapGuard&&) = delete;

  // Allocations made by this thread since the guard was made.
  [[nodiscard]] std::int64_t Allocations() const;

  // Stops the guard from failing the test when it is destroyed (for tests that expect, and
  // themselves check, allocations).
  void Release() { released_ = true; }

 private:
  std::int64_t start_count_;
  const char* what_;
  std::source_location where_;
  bool released_ = false;
};

}  // namespace forgetwin::test

// Runs `...` (a statement, or a braced block; commas are allowed) under a HeapGuard: a non-fatal
// test failure naming the statement and the number of allocations if it allocated on this thread.
#define EXPECT_NO_HEAP_ALLOCATION(...)                                      \
  do {                                                                      \
    const ::forgetwin::test::HeapGuard forgetwin_heap_guard_(#__VA_ARGS__); \
    __VA_ARGS__;                                                            \
  } while (false)
