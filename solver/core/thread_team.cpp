#include "solver/core/thread_team.hpp"

#include <stdexcept>
#include <string>

namespace forgetwin::solver {
namespace {

// How long a member spins on a hand-over before it sleeps in the kernel: some 50-200 us.
// The loops of one step follow each other within microseconds, and waking a sleeping thread
// costs far more than that on a virtual machine (measured here: ~1 ms a wake-up, which made two
// threads 3x slower than one); a team idle between steps for longer goes to sleep.
constexpr int kSpinsBeforeSleep = 1 << 14;

inline void CpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield");
#endif
}

// Returns once `value` differs from `old`: spinning first, then the futex.
template <typename T>
T WaitWhileEqual(const std::atomic<T>& value, T old) {
  for (int spin = 0; spin < kSpinsBeforeSleep; ++spin) {
    const T now = value.load(std::memory_order_acquire);
    if (now != old) return now;
    CpuRelax();
  }
  for (T now = value.load(std::memory_order_acquire);;
       now = value.load(std::memory_order_acquire)) {
    if (now != old) return now;
    value.wait(old, std::memory_order_acquire);
  }
}

}  // namespace

ThreadTeam::ThreadTeam(int threads) {
  if (threads < 1) {
    throw std::invalid_argument("solver: threads must be >= 1, got " + std::to_string(threads));
  }
  workers_.reserve(static_cast<std::size_t>(threads - 1));
  for (int member = 1; member < threads; ++member) {
    workers_.emplace_back([this, member] { WorkerLoop(member); });
  }
}

ThreadTeam::~ThreadTeam() {
  stop_.store(true, std::memory_order_relaxed);
  generation_.fetch_add(1, std::memory_order_release);
  generation_.notify_all();
  for (auto& w : workers_)
    w.join();
}

void ThreadTeam::RunErased(Erased task, void* context) {
  if (workers_.empty()) {
    task(context, 0);
    return;
  }
  task_ = task;
  context_ = context;
  running_.store(static_cast<int>(workers_.size()), std::memory_order_relaxed);
  // The release publishes task_, context_ and everything the caller wrote before this Run().
  generation_.fetch_add(1, std::memory_order_release);
  generation_.notify_all();
  task(context, 0);
  // The acquire makes the workers' writes visible to the caller.
  for (int left = running_.load(std::memory_order_acquire); left != 0;) {
    left = WaitWhileEqual(running_, left);
  }
}

void ThreadTeam::WorkerLoop(int member) {
  std::uint64_t seen = 0;
  for (;;) {
    seen = WaitWhileEqual(generation_, seen);
    if (stop_.load(std::memory_order_relaxed)) return;
    task_(context_, member);
    if (running_.fetch_sub(1, std::memory_order_acq_rel) == 1) running_.notify_one();
  }
}

}  // namespace forgetwin::solver
