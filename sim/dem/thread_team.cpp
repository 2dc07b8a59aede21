/// @file thread_team.cpp
#include "sim/dem/thread_team.hpp"

#include <algorithm>
#include <stdexcept>

namespace granular::dem {
namespace {

/// A hint to the core that this is a spin loop (x86 PAUSE; nothing elsewhere).
inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

}  // namespace

ThreadTeam::ThreadTeam(int size, std::chrono::nanoseconds spin) : size_(size), spin_(spin) {
  if (size < 1) throw std::invalid_argument("ThreadTeam: size must be >= 1");
  threads_.reserve(static_cast<std::size_t>(size - 1));
  for (int m = 1; m < size; ++m) threads_.emplace_back([this, m] { work(m); });
}

ThreadTeam::~ThreadTeam() {
  stop_.store(true, std::memory_order_relaxed);
  release(job_);
  for (auto& t : threads_) t.join();
}

void ThreadTeam::release(Signal& s) {
  // seq_cst on both sides (here: the increment, then the load of sleepers; in await: the
  // sleepers increment, then the load of value) so that a member never blocks on a value that
  // has already moved on without being woken.
  s.value.fetch_add(1, std::memory_order_seq_cst);
  if (s.sleepers.load(std::memory_order_seq_cst) > 0) s.value.notify_all();
}

void ThreadTeam::await(Signal& s, std::uint32_t seen) {
  // The spin budget adapts per thread: it grows while the waits end within it and halves when
  // one blocks (a partner without a core), so that beside a busy process the members block
  // almost at once instead of spinning on a core that the partner needs.
  thread_local std::int64_t budget = 0;
  const std::int64_t most = spin_.count();
  if (budget > most) budget = most;
  if (budget > 0) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::nanoseconds(budget);
    for (unsigned k = 1;; ++k) {
      if (s.value.load(std::memory_order_acquire) != seen) {
        budget = std::min(most, 2 * budget + 1000);
        return;
      }
      cpu_relax();
      if (k % 64 == 0 && std::chrono::steady_clock::now() >= until) break;
    }
  }
  budget = std::max<std::int64_t>(std::min<std::int64_t>(most, 1000), budget / 2);
  s.sleepers.fetch_add(1, std::memory_order_seq_cst);
  if (s.value.load(std::memory_order_seq_cst) == seen) {
    blocked_.fetch_add(1, std::memory_order_relaxed);
    while (s.value.load(std::memory_order_acquire) == seen)
      s.value.wait(seen, std::memory_order_acquire);
  }
  s.sleepers.fetch_sub(1, std::memory_order_relaxed);
}

void ThreadTeam::sync() {
  if (size_ == 1) return;
  // The generation is read before arriving: it cannot advance before every member has arrived.
  const std::uint32_t seen = phase_.value.load(std::memory_order_acquire);
  if (arrived_.fetch_add(1, std::memory_order_acq_rel) == size_ - 1) {
    // The last to arrive resets the count (visible to every member that sees the new
    // generation) and opens the barrier.
    arrived_.store(0, std::memory_order_relaxed);
    release(phase_);
    return;
  }
  await(phase_, seen);
}

void ThreadTeam::work(int member) {
  std::uint32_t seen = 0;
  for (;;) {
    await(job_, seen);
    seen = job_.value.load(std::memory_order_acquire);
    if (stop_.load(std::memory_order_relaxed)) return;
    fn_(ctx_, member);
    sync();
  }
}

}  // namespace granular::dem
