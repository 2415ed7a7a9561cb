// A fixed team of threads for the solver's particle loops (issue 18).
//
// The team is made at set-up (it starts its worker threads then) and Run() hands every member
// the same task with the member's index: thread 0 is the caller, 1..size-1 the workers. Run()
// returns when every member has finished, so a task sees all writes of the previous one.
// Which particles a member takes is the caller's static partition (TlsphSolver splits by pair
// count once at start-up); the team only starts and joins. Nothing here allocates after the
// constructor: the task is a function pointer and a context pointer, and the hand-over is two
// atomics with C++20 wait/notify (a futex on Linux after a short spin).
//
// Determinism is the caller's part: the solver's loops are gathers (each particle writes only
// its own values), so the result does not depend on which thread did which particle.
#pragma once

#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

namespace forgetwin::solver {

class ThreadTeam {
 public:
  // threads >= 1 members, the caller included.
  explicit ThreadTeam(int threads);
  ~ThreadTeam();
  ThreadTeam(const ThreadTeam&) = delete;
  ThreadTeam& operator=(const ThreadTeam&) = delete;

  int size() const { return static_cast<int>(workers_.size()) + 1; }

  // Runs task(member) on every member, the caller as member 0, and waits for all of them. The
  // task must not throw.
  template <typename Task>
  void Run(Task& task) {
    RunErased([](void* context, int member) { (*static_cast<Task*>(context))(member); }, &task);
  }

 private:
  using Erased = void (*)(void* context, int member);
  void RunErased(Erased task, void* context);
  void WorkerLoop(int member);

  Erased task_ = nullptr;
  void* context_ = nullptr;
  std::atomic<std::uint64_t> generation_{0};  // bumped once per Run(); workers wait on it
  std::atomic<int> running_{0};               // workers still busy with this Run()
  std::atomic<bool> stop_{false};
  std::vector<std::thread> workers_;
};

}  // namespace forgetwin::solver
