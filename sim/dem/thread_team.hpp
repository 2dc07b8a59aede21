#pragma once
/// @file thread_team.hpp
/// A fixed team of threads for the DEM force loop. run(job) calls job(member) on members
/// 0..size()-1, member 0 being the calling thread, and returns when all have finished; inside a
/// job, sync() is a barrier of all members.
///
/// Waiting members spin for a bounded, adaptive time, then block in the kernel (a futex
/// through std::atomic::wait). The spin catches the short waits of a balanced step without the
/// scheduler's wake-up latency (tens of microseconds on a virtual machine, more than a Verlet
/// step of 10^4 beads takes on one core). Each thread's budget doubles while its waits end
/// within it (up to the team's limit, kSpin by default) and halves when one blocks, so a team
/// that shares a core with another process soon blocks almost at once and leaves the core to
/// its partner. (With OpenMP's default unbounded spin-waiting, a 2-thread run beside one busy
/// process slowed down up to 30-fold.)
#include <atomic>
#include <chrono>
#include <cstdint>
#include <thread>
#include <vector>

namespace granular::dem {

class ThreadTeam {
 public:
  /// Longest spin of a waiting member before it blocks (the budget's upper limit).
  static constexpr std::chrono::microseconds kSpin{50};

  /// @param size members including the calling thread (>= 1); size - 1 threads are started
  /// @param spin upper limit of the spin before blocking (0: block at once)
  explicit ThreadTeam(int size, std::chrono::nanoseconds spin = kSpin);
  ~ThreadTeam();
  ThreadTeam(const ThreadTeam&) = delete;
  ThreadTeam& operator=(const ThreadTeam&) = delete;

  [[nodiscard]] int size() const { return size_; }

  /// Runs job(member) on every member and waits for all. The job must not throw, and must call
  /// sync() the same number of times on every member.
  template <class Job>
  void run(Job& job) {
    if (size_ == 1) {
      job(0);
      return;
    }
    fn_ = [](void* ctx, int member) { (*static_cast<Job*>(ctx))(member); };
    ctx_ = &job;
    release(job_);
    job(0);
    sync();  // the end of the job on every member
  }

  /// Barrier of all members, inside a job.
  void sync();

  /// Times a waiting member blocked in the kernel (after its spin ran out), since the start.
  [[nodiscard]] std::uint64_t blocked_waits() const {
    return blocked_.load(std::memory_order_relaxed);
  }

 private:
  /// A counter that waiting members watch: they spin, then block, until it changes.
  struct alignas(64) Signal {
    std::atomic<std::uint32_t> value{0};
    std::atomic<int> sleepers{0};
  };
  void work(int member);
  /// Advances s and wakes the members that block on it.
  static void release(Signal& s);
  /// Returns once s differs from `seen`.
  void await(Signal& s, std::uint32_t seen);

  int size_;
  std::chrono::nanoseconds spin_;
  alignas(64) std::atomic<int> arrived_{0};
  Signal phase_;  ///< barrier generations
  Signal job_;    ///< job generations (run() and the destructor)
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> blocked_{0};
  void (*fn_)(void*, int) = nullptr;
  void* ctx_ = nullptr;
  std::vector<std::thread> threads_;
};

}  // namespace granular::dem
