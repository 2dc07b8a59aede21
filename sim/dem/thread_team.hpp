#pragma once
/// @file thread_team.hpp
/// A fixed team of threads for the DEM force loop. run(job) calls job(member) on members
/// 0..size()-1, member 0 being the calling thread, and returns when all have finished; inside a
/// job, sync() is a barrier of all members. Waiting members block in the kernel (std::barrier
/// and std::atomic::wait: a short spin, then a futex) rather than spinning, so a team that
/// shares a core with another process keeps most of its pace: with OpenMP's default
/// spin-waiting, a 2-thread run beside one busy process slowed down up to 30-fold.
#include <atomic>
#include <barrier>
#include <cstdint>
#include <thread>
#include <vector>

namespace granular::dem {

class ThreadTeam {
 public:
  /// @param size members including the calling thread (>= 1); size - 1 threads are started
  explicit ThreadTeam(int size);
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
    generation_.fetch_add(1, std::memory_order_release);
    generation_.notify_all();
    job(0);
    barrier_.arrive_and_wait();  // the end of the job on every member
  }

  /// Barrier of all members, inside a job.
  void sync() {
    if (size_ > 1) barrier_.arrive_and_wait();
  }

 private:
  void work(int member);

  int size_;
  std::barrier<> barrier_;
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<bool> stop_{false};
  void (*fn_)(void*, int) = nullptr;
  void* ctx_ = nullptr;
  std::vector<std::thread> threads_;
};

}  // namespace granular::dem
