#include "spacehil/runtime/pacing.hpp"

#include "spacehil/util/clock.hpp"

namespace spacehil {

WallClockPacer::WallClockPacer(SimulatedRobot& robot, int bare_loop_cycles)
    : robot_(robot), bare_loop_cycles_(bare_loop_cycles) {}

void WallClockPacer::calibrate() {
  if (bare_loop_cycles_ <= 0) return;
  LogHistogram bare(kLoopTimingResolution);
  measure_sleep_lateness(period_, bare_loop_cycles_, bare);
  bare_.bare_lateness_p50 = bare.percentile(0.5);
  bare_.bare_lateness_p99 = bare.percentile(0.99);
  bare_.bare_lateness_max = bare.max();
}

void WallClockPacer::start() { next_wake_ = monotonic_seconds(); }

void WallClockPacer::wait() {
  const double iteration = period_ + stalled_;
  stalled_ = 0.0;
  next_wake_ += iteration;
  robot_.advance(iteration);
  sleep_until_monotonic(next_wake_);
  const double now = monotonic_seconds();
  last_lateness_ = now - next_wake_;
  lateness_.add(last_lateness_);
  if (last_lateness_ > period_) {
    ++deadline_misses_;
    next_wake_ = now;  // re-anchor rather than trying to catch up
  }
}

PacingStats WallClockPacer::stats() const {
  PacingStats s = bare_;
  s.lateness_p50 = lateness_.percentile(0.5);
  s.lateness_p99 = lateness_.percentile(0.99);
  s.lateness_max = lateness_.max();
  s.deadline_misses = deadline_misses_;
  return s;
}

std::unique_ptr<Pacer> make_pacer(SimulatedRobot* simulated, bool wall_clock, int bare_loop_cycles) {
  if (simulated == nullptr) return std::make_unique<RobotPacedPacer>();
  if (wall_clock) return std::make_unique<WallClockPacer>(*simulated, bare_loop_cycles);
  return std::make_unique<SimulatedTimePacer>(*simulated);
}

}  // namespace spacehil
