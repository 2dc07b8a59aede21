#pragma once
/// @file progress.hpp
/// Small helpers for progress lines on stderr (wall-clock timing and ETA formatting).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

namespace granular::compare {

using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// Seconds as h:mm:ss ("--:--:--" when unknown).
inline std::string hms(double s) {
  if (!std::isfinite(s) || s < 0) return "--:--:--";
  const auto t = static_cast<long>(s + 0.5);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  return buf;
}

}  // namespace granular::compare
