#pragma once
// Microgravity emulation in the loop (issue 15, docs/emulation.md). Each cycle:
//   1. external joint torques: the robot's measured joint torques against the model of the
//      ground arm in gravity (the paper's gravity compensation, or the full inverse dynamics
//      along the robot's measured motion): tau_ext = tau_model(theta, dtheta, ddtheta) -
//      tau_measured, since the link side of a joint-torque sensor obeys
//      tau_sensor + tau_ext = M ddtheta + C dtheta + G. Why the measured motion and not the
//      commanded one: the robot's servo lags its setpoint, and the difference of the two
//      accelerations, times the ground arm's inertia (larger than the free-floating arm's),
//      fed back as an external torque makes the loop unstable (seen: 350 N m in 20 ms at rest);
//      with the measured motion the robot's own inertia cancels whatever its servo does;
//   2. the space manipulator's own torque (EmulationController);
//   3. eq. 4 of the free-floating system (satellite + arm, no force on the satellite, so the
//      momentum is conserved) integrated over one period under the sum, zero-order hold;
//   4. the emulated joint positions are the robot's next setpoint: a velocity command that
//      brings the robot's setpoint there in one period.
// The sensing and command paths can be delayed by whole periods. The energy the environment
// puts in through the robot and the energy the model receives are both accounted; their
// difference is the time-domain passivity observer of the port (Hannaford & Ryu 2002), and
// its controller adds a variable damper on the emulated joints that dissipates exactly the
// energy the network (delays, sampling, the robot's servo) generated.
// Everything is preallocated: no heap use per cycle.
#include <array>
#include <cstdint>
#include <string>

#include "spacehil/dynamics/floating_state.hpp"
#include "spacehil/dynamics/integrators.hpp"
#include "spacehil/model/data.hpp"
#include "spacehil/robot/robot_interface.hpp"
#include "spacehil/runtime/emulation_mockup.hpp"
#include "spacehil/runtime/emulation_predictor.hpp"
#include "spacehil/scenario/scenario.hpp"

namespace spacehil {

enum class EmulationLimit : std::uint32_t {
  None = 0,
  ExternalTorque,  // |tau_ext| above the joint's torque limit
  Velocity,        // emulated joint rate above its limit
  Position,        // emulated joint outside its range
  Workspace,       // emulated end effector beyond workspace_radius of the robot base
  NonFinite,       // the integration failed
  NoWrench,        // external_torque: wrist_wrench, and the robot reports no wrist wrench
  NoExternalTorque,  // external_torque: fri, and the robot reports no external joint torque
  NoMockupWrench,    // a reactive mock-up, and the robot reports no wrench at its mount
};
const char* to_string(EmulationLimit limit);

// The robot on the ground whose torques the emulation compensates: the scenario's arm on the
// test-bed's base mounting, in its gravity.
FixedBaseModel emulation_ground_model(const Scenario& sc);

// What a cycle logs of the emulation (at the measurement instant t_k, before the step).
struct EmulationCycle {
  VectorJ tau_ext;          // N m, from this cycle's measurement (before the sensing delay)
  VectorJ tau_ext_applied;  // N m, what the model gets this step (after the delay)
  VectorJ tau_space;        // N m, the space manipulator's own torque
  VectorJ tau_pc;           // N m, joint part of the passivity controller's -beta M q_v
  VectorJ theta_emulated;   // rad, at t_k
  VectorJ dtheta_emulated;  // rad/s, at t_k
  double kinetic_energy = 0.0;  // J, of the emulated system at t_k
  double work_environment = 0.0;  // J, sum of tau_ext . dtheta_robot dt so far
  double work_model = 0.0;        // J, sum of tau_ext_applied . dtheta_emulated dt
  double work_space = 0.0;        // J, of the space controller
  double dissipated_pc = 0.0;     // J, taken out by the passivity controller (>= 0)
  double observer = 0.0;          // J, work_environment - work_model + dissipated_pc: < 0
                                  // means the port generated energy
  double alpha_pc = 0.0;          // 1/s, the damper's rate beta this step
  Vector6d wrench_satellite = Vector6d::Zero();  // [F; tau about the CoM], inertial, applied this step
  double work_satellite = 0.0;    // J, of that wrench so far (outside the observer's joint port)
  Vector6d momentum = Vector6d::Zero();  // [P; L about the inertial origin]
  // A reactive mock-up: the mount sensor's wrench this cycle and what its body gets this step
  // (after the sensing delay), [f; m about its CoM], box axes.
  Vector6d wrench_mockup = Vector6d::Zero();
  Vector6d wrench_mockup_applied = Vector6d::Zero();
};

// The space manipulator's own joint torques (EmulationController) at a state of the
// free-floating system: d holds compute_model_plant there (inertial frame). Jacobian transpose:
// the generalised Jacobian J_d (eq. 8) maps joint rates to the end effector's twist of the
// free-floating arm, so J_d^T maps a task wrench to joint torques (Umetani & Yoshida 1989):
//   tau = J_d^T (K e - D J_d dtheta) - D_q dtheta,  clipped to +-torque_max.
// Returns true when the clip acted.
bool space_controller_torque(const EmulationOptions& options, const Data& d, int ee,
                             const EndEffectorTarget& target, const VectorJ& dtheta,
                             const VectorJ& torque_max, VectorJ& tau);

class Emulation {
 public:
  // period: the loop's. The models (eq. 4 on sc.system; the ground arm on the test-bed's
  // gravity and base mounting) are built here.
  Emulation(const Scenario& sc, double period);
  bool enabled() const { return opt_.enabled; }
  // Emulated arm at theta with the scenario's initial joint rates, satellite at `pose`.
  void reset(const SatellitePose& pose, const VectorJ& theta);
  // One cycle (steps 1-4) from the robot's state at this cycle; ctrl.dtheta_desired gets the
  // robot's command. Returns false when a safety limit stops the emulation (limit()).
  bool step(const RobotState& robot, const EndEffectorTarget& target, ControllerOutput& ctrl);
  // The emulated state after the latest step (at the next measurement instant).
  const SatellitePose& satellite() const { return pose_; }
  const VectorJ& theta() const { return theta_; }
  const VectorV& q_v() const { return q_v_; }
  const StateVector& state() const { return x_; }
  const EmulationCycle& cycle() const { return cyc_; }  // of the latest step, at its start
  const VectorJ& torque_limits() const { return torque_max_; }
  double kinetic_energy() const { return kinetic_energy_; }  // J, at the state
  const Vector6d& momentum() const { return momentum_; }     // [P; L_O], at the state
  EmulationLimit limit() const { return limit_; }
  int limit_joint() const { return limit_joint_; }
  double limit_value() const { return limit_value_; }
  double limit_bound() const { return limit_bound_; }
  // A sentence for the run's message (allocates: call once, at the end).
  std::string limit_message(double t) const;
  std::uint64_t saturated_cycles() const { return saturated_; }
  // A moving mock-up: its motion the robot is to see (relative to its base) after each step.
  const EmulatedMockup& mockup() const { return mockup_; }
  bool satellite_reaction() const { return satellite_reaction_; }
  const ContactPredictor& predictor() const { return predictor_; }

 private:
  void evaluate_state();  // kinematics, M, momentum, energy at x_
  void space_controller(const EndEffectorTarget& target);
  void external_torque(const RobotState& robot);
  bool check_limits();

  const Scenario& sc_;
  EmulationOptions opt_;
  double period_;
  FloatingDynamics dyn_;
  FixedStepIntegrator integ_;
  FixedBaseModel ground_;  // the robot on the ground (its torque model)
  Data ground_data_;
  Data data_;              // the emulated system at x_
  StateVector x_;
  SatellitePose pose_;
  VectorJ theta_;
  VectorV q_v_;
  VectorJ torque_max_, velocity_max_;
  // Rings of the delays (slot k % size): measured external torques, and the emulated joints
  // the robot is sent.
  static constexpr int kRing = kMaxEmulationDelayCycles + 2;
  std::array<VectorJ, kRing> tau_ring_{};
  std::array<VectorJ, kRing> theta_ring_{};
  std::array<Vector6d, kRing> mockup_wrench_ring_{};  // a reactive mock-up's mount wrench
  std::uint64_t k_ = 0;
  std::array<VectorJ, 3> theta_meas_{};  // the robot's joints at k, k-1, k-2 (slot k % 3)
  std::array<double, 3> t_meas_{};        // and their time stamps [s]
  std::array<VectorJ, 2> tau_meas_{};    // its torque samples at k, k-1 (slot k % 2)
  VectorJ tau_ext_filtered_;
  VectorJ setpoint_;       // where the robot's setpoint is after the previous command
  VectorJ theta_robot_prev_;
  VectorJ dtheta_before_;  // emulated rates at the start of the step
  VectorJ tau_total_;
  EmulationCycle cyc_;
  EmulationLimit limit_ = EmulationLimit::None;
  int limit_joint_ = -1;
  double limit_value_ = 0.0, limit_bound_ = 0.0;
  std::uint64_t saturated_ = 0;
  // At x_ (after the latest step) and the running sums; cyc_ keeps the values at t_k.
  double kinetic_energy_ = 0.0;
  Vector6d momentum_ = Vector6d::Zero();
  double work_environment_ = 0.0, work_model_ = 0.0, work_space_ = 0.0, dissipated_pc_ = 0.0;
  double written_off_ = 0.0;  // J, a deficit the model no longer held
  EmulatedMockup mockup_;
  ContactPredictor predictor_;
  bool satellite_reaction_ = false;
  double work_satellite_ = 0.0;
};

}  // namespace spacehil
