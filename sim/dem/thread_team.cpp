/// @file thread_team.cpp
#include "sim/dem/thread_team.hpp"

#include <stdexcept>

namespace granular::dem {

ThreadTeam::ThreadTeam(int size) : size_(size), barrier_(size > 0 ? size : 1) {
  if (size < 1) throw std::invalid_argument("ThreadTeam: size must be >= 1");
  threads_.reserve(static_cast<std::size_t>(size - 1));
  for (int m = 1; m < size; ++m) threads_.emplace_back([this, m] { work(m); });
}

ThreadTeam::~ThreadTeam() {
  stop_.store(true, std::memory_order_relaxed);
  generation_.fetch_add(1, std::memory_order_release);
  generation_.notify_all();
  for (auto& t : threads_) t.join();
}

void ThreadTeam::work(int member) {
  std::uint64_t seen = 0;
  for (;;) {
    generation_.wait(seen, std::memory_order_acquire);  // blocks until run() or the destructor
    seen = generation_.load(std::memory_order_acquire);
    if (stop_.load(std::memory_order_relaxed)) return;
    fn_(ctx_, member);
    barrier_.arrive_and_wait();
  }
}

}  // namespace granular::dem
