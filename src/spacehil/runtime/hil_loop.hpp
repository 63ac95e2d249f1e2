#pragma once
// The HIL loop (section 4.1): the six steps, in order, each cycle.
//   1. read the robot's measured joints (and flange pose);
//   2. joint rates by numerical derivative, satellite velocity by eq. 7;
//   3. integrate the satellite pose;
//   4. end-effector pose in the inertial frame by eq. 12;
//   5. desired joint velocities by the control law (eq. 11);
//   6. send them to the robot.
// Steps 2-5 run on preallocated state: no heap, no I/O, no locks. Logging goes through a sink
// the caller provides (the HDF5 writer's lock-free queue). How time passes between cycles is a
// Pacer's business and faults are a robot decorator's (runtime/pacing.hpp, fault_injection.hpp):
// run_hil_loop() puts the three together as a scenario asks.
#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "spacehil/control/controller.hpp"
#include "spacehil/plant/model_plant.hpp"
#include "spacehil/robot/robot_interface.hpp"
#include "spacehil/runtime/capture.hpp"
#include "spacehil/runtime/emulation.hpp"
#include "spacehil/runtime/emulation_torque.hpp"
#include "spacehil/runtime/log_record.hpp"
#include "spacehil/runtime/pacing.hpp"
#include "spacehil/scenario/scenario.hpp"
#include "spacehil/util/log_histogram.hpp"

namespace spacehil {

enum class RunStatus { Completed, RobotLost, RobotFault, ControllerFault, Interrupted, SafetyStop };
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
  // Percentiles from bounded histograms (util/log_histogram.hpp): within +2 % of the exact
  // nearest-rank value; the maxima are exact.
  double compute_p50 = 0.0, compute_p99 = 0.0, compute_max = 0.0;  // s, steps 2-5
  double lateness_p50 = 0.0, lateness_p99 = 0.0, lateness_max = 0.0;  // s, real time only
  // A bare clock_nanosleep loop at the same period, run just before the experiment (real time
  // only): the machine's own wake-up jitter, to judge the loop's against.
  double bare_lateness_p50 = 0.0, bare_lateness_p99 = 0.0, bare_lateness_max = 0.0;  // s
  std::uint64_t deadline_misses = 0;
  std::uint64_t long_iterations = 0, dropped_commands = 0, delayed_commands = 0;
  std::uint64_t velocity_limited_cycles = 0, joint_limit_cycles = 0;
  std::uint64_t log_records_rejected = 0;
  bool realtime_scheduling = false;  // SCHED_FIFO + mlockall obtained
  CaptureOutcome capture;  // a capture scenario's outcome (capture.enabled false otherwise)
  // Microgravity emulation: at the end of the run (zeros otherwise).
  bool emulation = false;
  EmulationLimit emulation_limit = EmulationLimit::None;
  double emulation_kinetic_energy = 0.0;    // J
  double emulation_observer_min = 0.0;      // J, the passivity observer's lowest value
  double emulation_dissipated = 0.0;        // J, by the passivity controller
  Vector6d emulation_momentum_change = Vector6d::Zero();  // [P; L_O](end) - [P; L_O](start)
  std::uint64_t emulation_saturated_cycles = 0;  // space controller at its torque limits
};

struct LoopOptions {
  // Ask for SCHED_FIFO and locked memory before the run (how the loop is paced is the pacer's).
  bool realtime = false;
  // Fraction done, stored each cycle (relaxed) for a display thread to read: the loop itself
  // does no I/O.
  std::atomic<double>* progress = nullptr;
  // Receives every logged record; returns false when it could not take it.
  std::function<bool(const LogRecord&)> log;
  // Polled each cycle (e.g. set by SIGINT): stop safely when it becomes true.
  const volatile bool* interrupt = nullptr;
};

// Cycles of a run of `duration` at `period` (cycle 0 .. cycles, both ends measured).
std::uint64_t loop_cycles(double duration, double period);

class HilLoop {
 public:
  // The loop at `period` on `robot`, paced by `pacer`; scenario: the model, the law, the
  // initial satellite pose, the desired pose, duration and log decimation.
  HilLoop(const Scenario& scenario, double period, RobotInterface& robot, Pacer& pacer,
          LoopOptions options);
  // Runs the whole experiment; the robot is stopped however it ends.
  RunSummary run();
  // The emulation mode's state (docs/emulation.md), e.g. after run().
  const Emulation& emulation() const { return emulation_; }

 private:
  bool read_robot();           // step 1
  bool trajectory_starts_here();  // before the first cycle; ends the run when not
  bool update_plant(double dt);  // steps 2-4
  void compute_control();      // step 5
  std::uint32_t send_command();  // step 6; the cycle's fault flags
  void log_cycle(double dt, double compute, std::uint32_t faults);
  bool interrupted() const { return opt_.interrupt != nullptr && *opt_.interrupt; }
  void store_desired_poses();  // Theta_ee_desired_ine_ and the per-end-effector targets
  void end(RunStatus status, std::string message);
  void summarise(double wall_start);

  const Scenario& sc_;
  double period_;
  std::uint64_t cycles_;
  RobotInterface& robot_;
  Pacer& pacer_;
  LoopOptions opt_;
  ModelPlant plant_;
  DynamicJacobianController controller_;
  ControllerOutput ctrl_;
  VectorJ q_now_, q_next_;  // joint-trajectory mode (inline storage: no allocation)
  RobotState state_;
  RobotCommand command_;
  LogRecord record_;
  Vector3d Theta_ee_desired_ine_;  // of the logged end effector
  // Every end effector's target for the log (systems with several), kept as ZYX angles.
  std::array<Vector3d, kMaxEndEffectors> r_ees_desired_ine_{}, Theta_ees_desired_ine_{};
  std::array<EndEffectorTarget, kMaxEndEffectors> targets_{};
  // Feed-forward twist of each end effector's target (a capture's fixture); the loop subtracts
  // the plant's momentum drift from it (the Dynamic Jacobian law's momentum term).
  std::array<Vector6d, kMaxEndEffectors> twist_ff_{};
  CaptureManoeuvre capture_;
  // A capture's predicted pose of its end effector (the plant's output is not copied: ~16 kB).
  EndEffectorPoseOverride pose_for_law_;
  Emulation emulation_;
  // An emulation on a robot in FRI's TORQUE mode: its torques on top of the joint impedance.
  std::optional<EmulationTorqueFeedforward> emulation_torque_;
  Vector6d emulation_momentum0_ = Vector6d::Zero();
  double emulation_observer_min_ = 0.0;
  int ee_logged_ = 0;  // the task's first end effector
  double t_robot_start_ = 0.0;
  std::uint64_t cycle_ = 0;
  RunSummary summary_;
  LogHistogram compute_{kLoopTimingResolution};  // bounded: runs of any length cost the same
};

// The scenario's experiment on `robot`: its faults injected between the loop and the robot
// (fault_injection.hpp), its loop period (the paper profile runs at 40 Hz), real-time scheduling
// if asked for, paced by `pacer` (make_pacer()).
RunSummary run_hil_loop(const Scenario& scenario, RobotInterface& robot, Pacer& pacer,
                        const LoopOptions& options);

}  // namespace spacehil
