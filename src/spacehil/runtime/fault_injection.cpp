#include "spacehil/runtime/fault_injection.hpp"

#include "spacehil/runtime/log_record.hpp"

namespace spacehil {
namespace {

// The paper's loop (section 3.2, figure 14): ~40 Hz with occasional much longer iterations.
constexpr double kPaperPeriod = 0.025;
constexpr double kPaperLongProbability = 0.015;
constexpr double kPaperLongMin = 0.05;
constexpr double kPaperLongMax = 0.25;

}  // namespace

FaultSchedule fault_schedule(const FaultOptions& f, double control_period) {
  const bool paper = f.profile == FaultProfile::Paper;
  FaultSchedule s;
  s.loop_period = paper ? kPaperPeriod : control_period;
  s.command_delay_cycles = f.command_delay_cycles;
  s.command_delay_jitter_cycles = f.command_delay_jitter_cycles;
  s.drop_probability = f.drop_probability;
  s.long_iteration_probability = paper && f.long_iteration_probability == 0.0
                                     ? kPaperLongProbability
                                     : f.long_iteration_probability;
  s.long_iteration_min = paper ? kPaperLongMin : f.long_iteration_min;
  s.long_iteration_max = paper ? kPaperLongMax : f.long_iteration_max;
  return s;
}

FaultInjectingRobot::FaultInjectingRobot(RobotInterface& robot, const FaultSchedule& schedule,
                                         std::uint64_t seed, Pacer& pacer,
                                         std::uint64_t last_cycle)
    : robot_(robot), f_(schedule), pacer_(pacer), last_cycle_(last_cycle), rng_(seed) {
  const auto slots =
      static_cast<std::size_t>(f_.command_delay_cycles + f_.command_delay_jitter_cycles + 1);
  RobotCommand zero;
  zero.dtheta_desired.setZero(robot.n());
  ring_.assign(slots, zero);
  due_.assign(slots, -1);
}

RobotStatus FaultInjectingRobot::write(const RobotCommand& command) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto k = static_cast<std::int64_t>(cycle_);
  flags_ = 0;
  // An overrunning iteration: the robot keeps executing the previous command meanwhile.
  const bool last = cycle_ == last_cycle_;
  ++cycle_;
  if (!last && f_.long_iteration_probability > 0.0 && u(rng_) < f_.long_iteration_probability) {
    const double extra =
        f_.long_iteration_min + (f_.long_iteration_max - f_.long_iteration_min) * u(rng_);
    flags_ |= kFaultLongIteration;
    ++counts_.long_iterations;
    pacer_.stall(extra);
  }
  // Delay: the command becomes due some cycles later; the newest due command is sent.
  int delay = f_.command_delay_cycles;
  if (f_.command_delay_jitter_cycles > 0)
    delay += std::uniform_int_distribution<int>(0, f_.command_delay_jitter_cycles)(rng_);
  const std::size_t slots = ring_.size();
  const std::size_t slot_in = static_cast<std::size_t>(k + delay) % slots;
  ring_[slot_in].dtheta_desired = command.dtheta_desired;
  due_[slot_in] = k + delay;
  if (delay > 0) flags_ |= kFaultCommandDelayed;
  const std::size_t slot_out = static_cast<std::size_t>(k) % slots;
  if (due_[slot_out] != k) return RobotStatus::Ok;  // nothing due: the robot keeps the last
  if (f_.drop_probability > 0.0 && u(rng_) < f_.drop_probability) {
    flags_ |= kFaultCommandDropped;
    ++counts_.dropped_commands;
    return RobotStatus::Ok;
  }
  if (delay > 0) ++counts_.delayed_commands;
  return robot_.write(ring_[slot_out]);
}

}  // namespace spacehil
