// Tests of the heap-allocation guard: it sees every kind of allocation, fails the test that
// allocates, stays quiet on stack work, and counts per thread. All counts are exact (tolerance 0):
// each statement below makes a known number of calls to the allocation functions.
#include "tests/support/heap_guard.hpp"

#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <numeric>
#include <thread>
#include <vector>

namespace forgetwin::test {
namespace {

// Tells the compiler that `p` is used, so that it cannot drop a new/delete or malloc/free pair
// (GCC removes unused pairs at -O2) and the allocation really happens.
void Escape(const void* p) {
  asm volatile("" : : "g"(p) : "memory");
}

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kMallocIsCounted = false;  // ASan owns malloc; see heap_guard.cpp
#else
constexpr bool kMallocIsCounted = true;
#endif

// Skips a test of malloc-family counting in the ASan build, where malloc is ASan's own.
#define SKIP_IF_MALLOC_NOT_COUNTED()                                                           \
  if (!kMallocIsCounted)                                                                       \
  GTEST_SKIP() << "AddressSanitizer interposes malloc itself, so under ASan the guard counts " \
                  "only operator new/new[]"

TEST(HeapGuardTest, CountsOneForANewExpression) {
  HeapGuard guard;
  int* p = new int(7);
  Escape(p);
  const std::int64_t allocations = guard.Allocations();
  delete p;
  guard.Release();
  EXPECT_EQ(allocations, 1);  // exact
}

TEST(HeapGuardTest, CountsEveryFormOfOperatorNew) {
  struct alignas(64) Aligned {
    double x[8];
  };
  HeapGuard guard;
  std::array<void*, 8> blocks = {
      ::operator new(16),
      ::operator new[](16),
      ::operator new(16, std::nothrow),
      ::operator new[](16, std::nothrow),
      ::operator new (sizeof(Aligned), std::align_val_t{alignof(Aligned)}),
      ::operator new[](sizeof(Aligned), std::align_val_t{alignof(Aligned)}),
      ::operator new (sizeof(Aligned), std::align_val_t{alignof(Aligned)}, std::nothrow),
      ::operator new[](sizeof(Aligned), std::align_val_t{alignof(Aligned)}, std::nothrow)};
  const std::int64_t allocations = guard.Allocations();
  guard.Release();
  for (void* p : blocks)
    Escape(p);
  ::operator delete(blocks[0]);
  ::operator delete[](blocks[1]);
  ::operator delete(blocks[2], std::nothrow);
  ::operator delete[](blocks[3], std::nothrow);
  ::operator delete (blocks[4], std::align_val_t{alignof(Aligned)});
  ::operator delete[](blocks[5], std::align_val_t{alignof(Aligned)});
  ::operator delete (blocks[6], std::align_val_t{alignof(Aligned)}, std::nothrow);
  ::operator delete[](blocks[7], std::align_val_t{alignof(Aligned)}, std::nothrow);
  EXPECT_EQ(allocations, 8);  // exact: one per call
  for (std::size_t i = 4; i < blocks.size(); ++i) {
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(blocks[i]) % alignof(Aligned), 0u) << "block " << i;
  }
}

TEST(HeapGuardTest, CountsEveryFunctionOfTheMallocFamily) {
  SKIP_IF_MALLOC_NOT_COUNTED();
  HeapGuard guard;
  void* a = std::malloc(32);
  void* b = std::calloc(4, 8);
  a = std::realloc(a, 4096);
  void* c = std::aligned_alloc(64, 128);
  void* d = nullptr;
  const int status = posix_memalign(&d, 64, 128);
  const std::int64_t allocations = guard.Allocations();
  guard.Release();
  Escape(a);
  Escape(b);
  Escape(c);
  Escape(d);
  std::free(a);
  std::free(b);
  std::free(c);
  std::free(d);
  EXPECT_EQ(status, 0);
  EXPECT_EQ(allocations, 5);  // exact: one per call
}

TEST(HeapGuardTest, FailsWhenAVectorGrows) {
  std::vector<double> v;
  EXPECT_NONFATAL_FAILURE(EXPECT_NO_HEAP_ALLOCATION(v.push_back(1.0); Escape(v.data())),
                          "1 heap allocation(s) on this thread in v.push_back(1.0)");
}

TEST(HeapGuardTest, FailsOnANewExpression) {
  int* p = nullptr;
  EXPECT_NONFATAL_FAILURE(EXPECT_NO_HEAP_ALLOCATION(p = new int(3); Escape(p)),
                          "1 heap allocation(s)");
  delete p;
}

TEST(HeapGuardTest, FailsOnMalloc) {
  SKIP_IF_MALLOC_NOT_COUNTED();
  void* p = nullptr;
  EXPECT_NONFATAL_FAILURE(EXPECT_NO_HEAP_ALLOCATION(p = std::malloc(64); Escape(p)),
                          "1 heap allocation(s)");
  std::free(p);
}

TEST(HeapGuardTest, ReportsHowManyAllocationsItSaw) {
  std::array<int*, 3> p{};
  EXPECT_NONFATAL_FAILURE(EXPECT_NO_HEAP_ALLOCATION(for (int*& q
                                                         : p) {
                            q = new int(1);
                            Escape(q);
                          }),
                          "3 heap allocation(s)");
  for (int* q : p)
    delete q;
}

TEST(HeapGuardTest, ReleaseStopsTheFailure) {
  int* p = nullptr;
  {
    HeapGuard guard;
    p = new int(5);
    Escape(p);
    guard.Release();
  }  // a failure here would fail this test
  delete p;
}

TEST(HeapGuardTest, IsQuietOnStdArrayWork) {
  std::array<double, 64> values{};
  double sum = 0.0;
  EXPECT_NO_HEAP_ALLOCATION({
    std::iota(values.begin(), values.end(), 1.0);
    std::reverse(values.begin(), values.end());
    std::sort(values.begin(), values.end());
    sum = std::accumulate(values.begin(), values.end(), 0.0);
  });
  EXPECT_EQ(sum, 2080.0);  // 64 * 65 / 2, exact in binary floating point
}

TEST(HeapGuardTest, IsQuietOnScalarArithmetic) {
  double x = 0.5;
  EXPECT_NO_HEAP_ALLOCATION(for (int i = 0; i < 1000; ++i) { x = std::sqrt(x * x + 1.0) - 0.5; });
  // Fixed point of x = sqrt(x^2 + 1) - 1/2 is x = 3/4; 1000 iterations reach it to 1e-12.
  EXPECT_NEAR(x, 0.75, 1e-12);
}

TEST(HeapGuardTest, IsQuietOnEigenFixedSizeMatrices) {
  Eigen::Matrix3d a;
  a << 4.0, 1.0, 0.5, 1.0, 3.0, 0.25, 0.5, 0.25, 2.0;
  Eigen::Matrix3d product;
  Eigen::Vector3d solution;
  EXPECT_NO_HEAP_ALLOCATION({
    const Eigen::Matrix3d inverse = a.inverse();
    product = a * inverse + a.transpose() - a;
    solution = a.partialPivLu().solve(Eigen::Vector3d(1.0, 2.0, 3.0));
  });
  // A * A^-1 = I (A symmetric, so A^T - A = 0), to round-off: 1e-12 on entries of order 1.
  EXPECT_TRUE(product.isApprox(Eigen::Matrix3d::Identity(), 1e-12)) << product;
  EXPECT_LT((a * solution - Eigen::Vector3d(1.0, 2.0, 3.0)).norm(), 1e-12);
}

TEST(HeapGuardTest, DoesNotCountAllocationsOfAnotherThread) {
  constexpr int kWorkerAllocations = 100;
  std::atomic<int> stage{0};  // 0: wait, 1: allocate, 2: done
  std::int64_t worker_count = 0;
  // The thread is made before the guard: making it allocates on this thread.
  std::thread worker([&stage, &worker_count] {
    while (stage.load(std::memory_order_acquire) != 1)
      std::this_thread::yield();
    const std::int64_t before = AllocationCount();
    for (int i = 0; i < kWorkerAllocations; ++i) {
      int* p = new int(i);
      Escape(p);
      delete p;
    }
    worker_count = AllocationCount() - before;
    stage.store(2, std::memory_order_release);
  });
  std::int64_t main_count = -1;
  {
    HeapGuard guard;
    stage.store(1, std::memory_order_release);
    while (stage.load(std::memory_order_acquire) != 2)
      std::this_thread::yield();
    main_count = guard.Allocations();
  }
  worker.join();
  EXPECT_EQ(main_count, 0);                     // exact
  EXPECT_EQ(worker_count, kWorkerAllocations);  // exact: the worker's own counter saw them
}

}  // namespace
}  // namespace forgetwin::test
