#pragma once
// The HIL loop (section 4.1): the six steps, in order, each cycle.
//   1. read the robot's measured joints (and flange pose);
//   2. joint rates by numerical derivative, satellite velocity by eq. 7;
//   3. integrate the satellite pose;
//   4. end-effector pose in the inertial frame by eq. 12;
//   5. desired joint velocities by the control law (eq. 11);
//   6. send them to the robot.
// Steps 2-5 run on preallocated state: no heap, no I/O, no locks. Logging goes through a sink
// the caller provides (the HDF5 writer's lock-free queue).
#include <atomic>
#include <cstdint>
#include <functional>
#include <random>
#include <string>

#include "spacehil/control/controller.hpp"
#include "spacehil/plant/model_plant.hpp"
#include "spacehil/robot/robot_interface.hpp"
#include "spacehil/runtime/log_record.hpp"
#include "spacehil/scenario/scenario.hpp"
#include "spacehil/util/sample_stats.hpp"

namespace spacehil {

enum class RunStatus { Completed, RobotLost, RobotFault, ControllerFault, Interrupted };
const char* to_string(RunStatus status);

struct RunSummary {
  RunStatus status = RunStatus::Completed;
  std::string message;
  std::uint64_t cycles = 0;
  double simulated_time = 0.0;  // s
  double wall_time = 0.0;       // s
  double final_position_error = 0.0;     // m
  double final_orientation_error = 0.0;  // rad (angle of R_des R_act^T)
  double satellite_drift = 0.0;          // m, |r_s(end) - r_s(0)|
  double satellite_rotation = 0.0;       // rad, angle of R_s(end) R_s(0)^T
  double compute_p50 = 0.0, compute_p99 = 0.0, compute_max = 0.0;  // s, steps 2-5
  double lateness_p50 = 0.0, lateness_p99 = 0.0, lateness_max = 0.0;  // s, real time only
  // A bare clock_nanosleep loop at the same period, run just before the experiment (real time
  // only): the machine's own wake-up jitter, to judge the loop's against.
  double bare_lateness_p50 = 0.0, bare_lateness_p99 = 0.0, bare_lateness_max = 0.0;  // s
  std::uint64_t deadline_misses = 0;
  std::uint64_t long_iterations = 0, dropped_commands = 0, delayed_commands = 0;
  std::uint64_t velocity_limited_cycles = 0;
  std::uint64_t log_records_rejected = 0;
  bool realtime_scheduling = false;  // SCHED_FIFO + mlockall obtained
};

struct LoopOptions {
  bool realtime = false;
  int bare_loop_cycles = 1000;  // real time: length of the bare reference loop (0: none)
  // Fraction done, stored each cycle (relaxed) for a display thread to read: the loop itself
  // does no I/O.
  std::atomic<double>* progress = nullptr;
  // Receives every logged record; returns false when it could not take it.
  std::function<bool(const LogRecord&)> log;
  // Polled each cycle (e.g. set by SIGINT): stop safely when it becomes true.
  const volatile bool* interrupt = nullptr;
};

class HilLoop {
 public:
  HilLoop(const Scenario& scenario, RobotInterface& robot, LoopOptions options);
  // Runs the whole experiment. For a SimulatedRobot the loop advances it (as fast as possible,
  // or paced by the wall clock with --realtime); a real robot paces itself: its read() blocks
  // until the next measurement, and the loop never sleeps (realtime then only asks for
  // SCHED_FIFO and locked memory).
  RunSummary run();

 private:
  void apply_command(const VectorJ& dtheta, std::uint32_t& faults);

  const Scenario& sc_;
  RobotInterface& robot_;
  SimulatedRobot* sim_;
  LoopOptions opt_;
  ModelPlant plant_;
  DynamicJacobianController controller_;
  ControllerOutput ctrl_;
  RobotState state_;
  RobotCommand command_;
  std::mt19937_64 rng_;
  // Fault injection: commands wait in a ring of delay slots.
  std::vector<VectorJ> delay_ring_;
  std::vector<std::int64_t> delay_due_;
  std::uint64_t cycle_ = 0;
  RunSummary summary_;
  SampleStats compute_;
  SampleStats lateness_;
};

}  // namespace spacehil
