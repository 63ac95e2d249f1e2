#pragma once
// Fault injection as a robot decorator: the scenario's faults (delayed, jittered and dropped
// commands, iterations that overrun the period, the paper's ~40 Hz loop) happen between the loop
// and the robot, behind the same RobotInterface, so the loop does not know faults exist.
// Deterministic: one generator seeded by the scenario's seed, drawn in a fixed order each cycle
// (overrun, then delay jitter, then drop).
#include <cstdint>
#include <random>
#include <vector>

#include "spacehil/robot/robot_interface.hpp"
#include "spacehil/runtime/pacing.hpp"
#include "spacehil/scenario/scenario.hpp"

namespace spacehil {

// The scenario's faults with the paper profile resolved.
struct FaultSchedule {
  double loop_period = 0.001;  // s: the scenario's control period, or the paper's 25 ms
  int command_delay_cycles = 0;
  int command_delay_jitter_cycles = 0;
  double drop_probability = 0.0;
  double long_iteration_probability = 0.0;
  double long_iteration_min = 0.0, long_iteration_max = 0.0;  // s
  bool any() const {
    return command_delay_cycles > 0 || command_delay_jitter_cycles > 0 || drop_probability > 0.0 ||
           long_iteration_probability > 0.0;
  }
};

// FaultProfile::Paper: the paper's loop (section 3.2, figure 14), ~40 Hz with occasional much
// longer iterations, unless the scenario sets its own long-iteration probability.
FaultSchedule fault_schedule(const FaultOptions& faults, double control_period);

struct FaultCounts {
  std::uint64_t long_iterations = 0, dropped_commands = 0, delayed_commands = 0;
};

class FaultInjectingRobot final : public RobotInterface {
 public:
  // `pacer` lets an overrunning iteration take its time; `last_cycle`: the loop's last cycle,
  // after which nothing can overrun (the run ends). Writes are counted as cycles (the loop writes
  // once per cycle).
  FaultInjectingRobot(RobotInterface& robot, const FaultSchedule& schedule, std::uint64_t seed,
                      Pacer& pacer, std::uint64_t last_cycle);
  int n() const override { return robot_.n(); }
  std::string name() const override { return robot_.name(); }
  RobotStatus read(RobotState& state) override { return robot_.read(state); }
  // Overrun, delay, drop, then (when a command is due) the robot's write; Ok when the robot keeps
  // its previous command.
  RobotStatus write(const RobotCommand& command) override;
  void stop() override { robot_.stop(); }
  void show_target(const Matrix3d& R, const Vector3d& r) override { robot_.show_target(R, r); }
  void move_mockup(const Matrix3d& R, const Vector3d& r, const Vector3d& v, const Vector3d& w) override {
    robot_.move_mockup(R, r, v, w);
  }
  std::string error() const override { return robot_.error(); }
  // This cycle's injected faults and the robot's own flags.
  std::uint32_t flags() const override { return flags_ | robot_.flags(); }
  const FaultCounts& counts() const { return counts_; }

 private:
  RobotInterface& robot_;
  FaultSchedule f_;
  Pacer& pacer_;
  std::uint64_t last_cycle_;
  std::mt19937_64 rng_;
  std::uint64_t cycle_ = 0;
  std::uint32_t flags_ = 0;
  FaultCounts counts_;
  // Commands wait in a ring of delay slots; the newest one due is sent.
  std::vector<RobotCommand> ring_;
  std::vector<std::int64_t> due_;
};

}  // namespace spacehil
