#pragma once
// How time passes between two cycles of the HIL loop. One object, chosen when the loop is put
// together (by who knows what robot it made), so the loop never asks what kind of robot it has:
//   SimulatedTimePacer  the simulated robot is advanced by one period, no waiting: as fast as
//                       the machine goes, bit for bit reproducible;
//   WallClockPacer      the simulated robot is advanced by one period and the loop sleeps to the
//                       next absolute CLOCK_MONOTONIC deadline (`spacehil run --realtime`);
//   RobotPacedPacer     a real robot's read() blocks until its next message (FRI): nothing to do.
// stall(dt) is an iteration that overran by dt (fault injection): the robot keeps executing the
// previous command meanwhile.
#include <cstdint>
#include <memory>

#include "spacehil/robot/robot_interface.hpp"
#include "spacehil/util/log_histogram.hpp"

namespace spacehil {

// Loop timings are kept in histograms whose first bin ends at 1 ns: the loop's compute time is
// around a microsecond.
inline constexpr double kLoopTimingResolution = 1e-9;  // s

struct PacingStats {
  // How late the loop woke after each sleep [s] (wall clock only).
  double lateness_p50 = 0.0, lateness_p99 = 0.0, lateness_max = 0.0;
  // A bare sleep loop at the same period just before the run: the machine's own jitter [s].
  double bare_lateness_p50 = 0.0, bare_lateness_p99 = 0.0, bare_lateness_max = 0.0;
  std::uint64_t deadline_misses = 0;  // wakes later than one period
};

class Pacer {
 public:
  virtual ~Pacer() = default;
  // Before the run: the loop's period.
  virtual void set_period(double period) = 0;
  // Once before the robot's first read (the wall clock measures its bare sleep loop here).
  virtual void calibrate() {}
  // Just before the first cycle.
  virtual void start() {}
  // Between two cycles: one period (plus any stall) passes.
  virtual void wait() = 0;
  // The current iteration overran by dt [s].
  virtual void stall(double dt) = 0;
  // How late the latest wait() woke [s]; 0 unless paced by the wall clock.
  virtual double last_lateness() const { return 0.0; }
  virtual std::uint64_t deadline_misses() const { return 0; }
  virtual PacingStats stats() const { return {}; }
};

class SimulatedTimePacer final : public Pacer {
 public:
  explicit SimulatedTimePacer(SimulatedRobot& robot) : robot_(robot) {}
  void set_period(double period) override { period_ = period; }
  void wait() override { robot_.advance(period_); }
  void stall(double dt) override { robot_.advance(dt); }

 private:
  SimulatedRobot& robot_;
  double period_ = 0.0;
};

class WallClockPacer final : public Pacer {
 public:
  // bare_loop_cycles: length of the reference sleep loop measured by calibrate() (0: none).
  WallClockPacer(SimulatedRobot& robot, int bare_loop_cycles);
  void set_period(double period) override { period_ = period; }
  void calibrate() override;
  void start() override;
  void wait() override;
  // The simulated robot catches up with the overrun at the next wait(), whose deadline moves by
  // it: the loop's period is unchanged afterwards.
  void stall(double dt) override { stalled_ += dt; }
  double last_lateness() const override { return last_lateness_; }
  std::uint64_t deadline_misses() const override { return deadline_misses_; }
  PacingStats stats() const override;

 private:
  SimulatedRobot& robot_;
  int bare_loop_cycles_;
  double period_ = 0.0;
  double next_wake_ = 0.0;  // CLOCK_MONOTONIC [s]
  double stalled_ = 0.0;
  double last_lateness_ = 0.0;
  std::uint64_t deadline_misses_ = 0;
  LogHistogram lateness_{kLoopTimingResolution};
  PacingStats bare_;
};

class RobotPacedPacer final : public Pacer {
 public:
  void set_period(double) override {}
  void wait() override {}
  void stall(double) override {}
};

// The pacer for a robot: a simulated one in simulated time, or on the wall clock when
// `wall_clock`; nullptr `simulated` (a real robot): paced by the robot.
std::unique_ptr<Pacer> make_pacer(SimulatedRobot* simulated, bool wall_clock,
                                  int bare_loop_cycles = 1000);

}  // namespace spacehil
