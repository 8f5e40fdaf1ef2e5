/**
 * @file timing.h
 * @brief Wall and thread-CPU stop watches shared by the planners, the map and the benchmarks.
 * Header-only, std and POSIX only.
 */
#pragma once

#include <chrono>
#include <ctime>

namespace aquanav {

/// Monotonic clock of every wall-time measurement in the core library.
using Clock = std::chrono::steady_clock;

/// Wall time elapsed since t0 [ms].
inline double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

/// CPU time consumed so far by the calling thread [ms]: a cost measure that other processes'
/// load on a shared machine does not inflate (CLOCK_THREAD_CPUTIME_ID, POSIX).
inline double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

}  // namespace aquanav
