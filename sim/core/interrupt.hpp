#pragma once
/// @file interrupt.hpp
/// A process-wide stop request: set from a signal handler (SIGINT, SIGTERM) or a front end
/// (Python's Ctrl-C), polled by every loop that can run long (engines, initial states). An
/// engine that sees it returns from advance_to() early, at a point from which its restart data
/// continues exactly; a stage that cannot stop part-way (an initial state) throws Interrupted.
#include <atomic>
#include <stdexcept>
#include <string>

namespace granular::core {

namespace detail {
inline std::atomic<bool>& interrupt_flag() {
  static std::atomic<bool> flag{false};
  static_assert(std::atomic<bool>::is_always_lock_free, "set from a signal handler");
  return flag;
}
}  // namespace detail

/// Asks every polling loop to stop (async-signal-safe).
inline void request_interrupt() { detail::interrupt_flag().store(true, std::memory_order_relaxed); }
/// Withdraws the request (a front end that starts a new run).
inline void clear_interrupt() { detail::interrupt_flag().store(false, std::memory_order_relaxed); }
[[nodiscard]] inline bool interrupt_requested() {
  return detail::interrupt_flag().load(std::memory_order_relaxed);
}

/// Thrown by a stage that was interrupted before it produced anything that could be saved.
class Interrupted : public std::runtime_error {
 public:
  explicit Interrupted(const std::string& stage)
      : std::runtime_error("interrupted during " + stage) {}
};

/// Throws Interrupted(stage) when a stop was requested.
inline void throw_if_interrupted(const char* stage) {
  if (interrupt_requested()) throw Interrupted(stage);
}

}  // namespace granular::core
