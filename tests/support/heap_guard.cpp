// Counting replacements of the global allocation functions (see heap_guard.hpp).
//
// Everything lives in this one translation unit on purpose: ft_heap_guard is a static library, and
// the linker takes an archive member only to resolve an undefined symbol. A test that uses the
// guard needs AllocationCount(), which pulls in this object and with it every replacement below;
// a test that does not use the guard still pulls it in through operator new (libstdc++ comes later
// on the link line), and if not, nothing is lost because nobody reads the count.
//
// The counting path allocates nothing and takes no lock: one increment of an initial-exec
// thread_local (a fixed offset from the thread pointer, so no call into the dynamic loader).
#include "tests/support/heap_guard.hpp"

#include <gtest/gtest.h>
#include <malloc.h>

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace {

// Constant-initialised and trivially destructible: no TLS init guard, no TLS wrapper call.
__attribute__((tls_model("initial-exec"))) thread_local std::int64_t t_allocation_count = 0;
// Every thread's, for code that runs on threads of its own (the solver's thread team).
constinit std::atomic<std::int64_t> g_process_allocation_count{0};

void CountAllocation() noexcept {
  ++t_allocation_count;
  g_process_allocation_count.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace

#if defined(__SANITIZE_ADDRESS__)

// AddressSanitizer interposes malloc/free and the rest of the family itself (that is how it finds
// overflows and leaks), so this build must not define them: only operator new/delete are replaced
// and counted, and they forward to ASan's malloc/posix_memalign/free. A bare malloc() in code under
// test is not counted in this build.
namespace {
void* RawMalloc(std::size_t size) noexcept {
  return std::malloc(size);
}
void* RawAlignedMalloc(std::size_t alignment, std::size_t size) noexcept {
  void* p = nullptr;
  // posix_memalign, not aligned_alloc: ASan's aligned_alloc rejects sizes that are not a multiple
  // of the alignment, which operator new(size, align_val_t) does not promise.
  return posix_memalign(&p, alignment, size) == 0 ? p : nullptr;
}
void RawFree(void* p) noexcept {
  std::free(p);
}
}  // namespace

#else

// glibc's own entry points (exported by libc.so.6 since GLIBC_2.2.5): the replacements below
// forward to them, so all memory still comes from, and goes back to, the one glibc heap.
extern "C" {
void* __libc_malloc(std::size_t size) noexcept;
void* __libc_calloc(std::size_t count, std::size_t size) noexcept;
void* __libc_realloc(void* p, std::size_t size) noexcept;
void __libc_free(void* p) noexcept;
void* __libc_memalign(std::size_t alignment, std::size_t size) noexcept;
void* __libc_valloc(std::size_t size) noexcept;
void* __libc_pvalloc(std::size_t size) noexcept;
}

namespace {
void* RawMalloc(std::size_t size) noexcept {
  return __libc_malloc(size);
}
void* RawAlignedMalloc(std::size_t alignment, std::size_t size) noexcept {
  return __libc_memalign(alignment, size);
}
void RawFree(void* p) noexcept {
  __libc_free(p);
}
bool IsPowerOfTwo(std::size_t n) {
  return n != 0 && (n & (n - 1)) == 0;
}
}  // namespace

// The malloc family: each call that asks for memory counts one, whether or not it succeeds and
// whether or not realloc() moves the block (any of them in a hot loop is a finding). glibc's
// internal callers (strdup, fopen, the loader's TLS set-up) go through these too.
extern "C" {

void* malloc(std::size_t size) noexcept {
  CountAllocation();
  return __libc_malloc(size);
}

void* calloc(std::size_t count, std::size_t size) noexcept {
  CountAllocation();
  return __libc_calloc(count, size);
}

void* realloc(void* p, std::size_t size) noexcept {
  CountAllocation();
  return __libc_realloc(p, size);
}

void free(void* p) noexcept {
  __libc_free(p);
}

// glibc 2.36 makes aligned_alloc an alias of memalign; keep that behaviour.
void* aligned_alloc(std::size_t alignment, std::size_t size) noexcept {
  CountAllocation();
  return __libc_memalign(alignment, size);
}

int posix_memalign(void** result, std::size_t alignment, std::size_t size) noexcept {
  CountAllocation();
  // POSIX: the alignment must be a power of two multiple of sizeof(void*), else EINVAL.
  if (alignment % sizeof(void*) != 0 || !IsPowerOfTwo(alignment)) return EINVAL;
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return ENOMEM;
  *result = p;
  return 0;
}

void* memalign(std::size_t alignment, std::size_t size) noexcept {
  CountAllocation();
  return __libc_memalign(alignment, size);
}

void* valloc(std::size_t size) noexcept {
  CountAllocation();
  return __libc_valloc(size);
}

void* pvalloc(std::size_t size) noexcept {
  CountAllocation();
  return __libc_pvalloc(size);
}

}  // extern "C"

#endif  // __SANITIZE_ADDRESS__

namespace {

// [new.delete.single]: retry through the new-handler until it gives up, then throw bad_alloc.
// Counted once per call, however many retries.
void* NewOrThrow(std::size_t size) {
  CountAllocation();
  if (size == 0) size = 1;  // a zero-size request still returns a unique pointer
  for (;;) {
    if (void* p = RawMalloc(size)) return p;
    const std::new_handler handler = std::get_new_handler();
    if (handler == nullptr) throw std::bad_alloc();
    handler();
  }
}

void* AlignedNewOrThrow(std::size_t size, std::align_val_t alignment) {
  CountAllocation();
  if (size == 0) size = 1;
  for (;;) {
    if (void* p = RawAlignedMalloc(static_cast<std::size_t>(alignment), size)) return p;
    const std::new_handler handler = std::get_new_handler();
    if (handler == nullptr) throw std::bad_alloc();
    handler();
  }
}

// The nothrow forms behave as the throwing ones but return null where those throw.
void* NewOrNull(std::size_t size) noexcept {
  try {
    return NewOrThrow(size);
  } catch (...) {
    return nullptr;
  }
}

void* AlignedNewOrNull(std::size_t size, std::align_val_t alignment) noexcept {
  try {
    return AlignedNewOrThrow(size, alignment);
  } catch (...) {
    return nullptr;
  }
}

}  // namespace

// The replaceable global allocation functions ([new.delete]), every form of C++20.
void* operator new(std::size_t size) {
  return NewOrThrow(size);
}
void* operator new[](std::size_t size) {
  return NewOrThrow(size);
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  return NewOrNull(size);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  return NewOrNull(size);
}
void* operator new(std::size_t size, std::align_val_t alignment) {
  return AlignedNewOrThrow(size, alignment);
}
void* operator new[](std::size_t size, std::align_val_t alignment) {
  return AlignedNewOrThrow(size, alignment);
}
void* operator new(std::size_t size, std::align_val_t alignment, const std::nothrow_t&) noexcept {
  return AlignedNewOrNull(size, alignment);
}
void* operator new[](std::size_t size, std::align_val_t alignment, const std::nothrow_t&) noexcept {
  return AlignedNewOrNull(size, alignment);
}

// Every deallocation form goes back to free(): memalign'd blocks are freed the same way.
void operator delete(void* p) noexcept {
  RawFree(p);
}
void operator delete[](void* p) noexcept {
  RawFree(p);
}
void operator delete(void* p, std::size_t) noexcept {
  RawFree(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  RawFree(p);
}
void operator delete(void* p, const std::nothrow_t&) noexcept {
  RawFree(p);
}
void operator delete[](void* p, const std::nothrow_t&) noexcept {
  RawFree(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  RawFree(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  RawFree(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  RawFree(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  RawFree(p);
}
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  RawFree(p);
}
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  RawFree(p);
}

namespace forgetwin::test {

std::int64_t ProcessAllocationCount() {
  return g_process_allocation_count.load(std::memory_order_relaxed);
}

std::int64_t AllocationCount() {
  return t_allocation_count;
}

HeapGuard::HeapGuard(const char* what, std::source_location where)
    : start_count_(AllocationCount()), what_(what), where_(where) {}

HeapGuard::~HeapGuard() {
  const std::int64_t allocations = Allocations();  // read first: reporting allocates
  if (released_ || allocations == 0) return;
  ADD_FAILURE_AT(where_.file_name(), static_cast<int>(where_.line()))
      << allocations << " heap allocation(s) on this thread in " << what_
      << ", which must allocate nothing.\n"
      << "Hint: size every buffer at set-up (reserve(), fixed-size Eigen types, raw-bytes LCM "
         "publish into a preallocated buffer). To find the caller, run the test in gdb and, once "
         "past the guard's construction, `break malloc` and `break operator new`.";
}

std::int64_t HeapGuard::Allocations() const {
  return AllocationCount() - start_count_;
}

}  // namespace forgetwin::test
