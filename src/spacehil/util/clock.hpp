#pragma once
// The clocks of the robot links and the loop: CLOCK_MONOTONIC seconds for deadlines and
// latencies, CLOCK_REALTIME seconds for time stamps, and an absolute monotonic sleep: one
// definition for the FRI link, client and controller and for the loop's pacing.
#include <cerrno>
#include <cmath>
#include <ctime>
#include <string>

namespace spacehil {

inline double monotonic_seconds() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The wall-clock time now as ISO 8601 UTC, to the second ("2026-12-17T22:15:14Z"): the time
// stamps of the files we write.
inline std::string utc_timestamp() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

inline double realtime_seconds() {
  timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Sleeps until the absolute CLOCK_MONOTONIC time t [s] (restarted after a signal).
inline void sleep_until_monotonic(double t) {
  timespec ts;
  ts.tv_sec = static_cast<time_t>(std::floor(t));
  ts.tv_nsec = static_cast<long>((t - std::floor(t)) * 1e9);
  if (ts.tv_nsec >= 1000000000L) {
    ++ts.tv_sec;
    ts.tv_nsec -= 1000000000L;
  }
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

// The machine's own wake-up jitter: `cycles` absolute-deadline sleeps at `period` with no work
// in between, each one's lateness added to `stats` (any type with add(double)). Loops measure it
// just before their run, to judge their own lateness against.
template <class Stats>
void measure_sleep_lateness(double period, int cycles, Stats& stats) {
  double wake = monotonic_seconds();
  for (int i = 0; i < cycles; ++i) {
    wake += period;
    sleep_until_monotonic(wake);
    stats.add(monotonic_seconds() - wake);
  }
}

}  // namespace spacehil
