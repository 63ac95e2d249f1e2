#pragma once
// The robot as the HIL loop sees it (ros2_control style): read the state, write a command.
// The virtual test-bed, the ideal robot and a real robot link are interchangeable behind it.
// Joint quantities are in the MODEL's convention and order (the paper's DH signs); a driver
// applies Arm::controller_joint_sign and _order at its wire.
#include <cstdint>
#include <string>

#include "spacehil/model/types.hpp"

namespace spacehil {

struct RobotState {
  double t = 0.0;              // robot time stamp [s]
  VectorJ theta_measured;      // encoder joint angles [rad]
  VectorJ theta_commanded;     // position setpoint the robot's servo tracks [rad]
  VectorJ tau_measured;        // net joint torques from the joint torque sensors [N m]
  // The robot controller's own estimate of the external joint torques [N m]: the torque the
  // environment applies to the joints (its model of the arm minus its sensors; FRI's
  // externalTorque). Empty when the robot reports none.
  VectorJ tau_external;
  Matrix3d R_base_flange = Matrix3d::Identity();  // the robot's own flange pose, base frame
  Vector3d r_flange_base = Vector3d::Zero();
  // A wrist force/torque sensor, when the robot has one (has_wrench): the wrench the tool
  // exerts on the flange, [f (N); m (N m)] at the flange origin in flange axes
  // (docs/conventions.md), the mean over the last period as the joint torques are.
  bool has_wrench = false;
  Vector6d wrench_flange = Vector6d::Zero();
  // A force/torque sensor at the mount of a moving contact mock-up, when the robot has one
  // (has_mockup_wrench; a reactive target, docs/emulation.md): the wrench the contact exerts on
  // the mock-up, [f (N); m (N m)] about the box centre (the target's CoM) in box axes
  // (docs/conventions.md), the mean over the last period as the joint torques are.
  bool has_mockup_wrench = false;
  Vector6d wrench_mockup = Vector6d::Zero();
};

struct RobotCommand {
  VectorJ dtheta_desired;  // desired joint velocities [rad/s] (eq. 11)
  // Additional joint torques [N m] for a robot in a torque command mode (FRI TORQUE: on top of
  // its joint impedance; the emulation's, runtime/emulation_torque.hpp). Empty: none; robots
  // without such a mode ignore it.
  VectorJ tau_feedforward;
};

enum class RobotStatus { Ok, ConnectionLost, Fault };

class RobotInterface {
 public:
  virtual ~RobotInterface() = default;
  virtual int n() const = 0;
  virtual std::string name() const = 0;
  // The robot's current state (a real robot: the newest message; blocks until one arrives).
  virtual RobotStatus read(RobotState& state) = 0;
  virtual RobotStatus write(const RobotCommand& command) = 0;
  // Safe stop: hold the current position from now on.
  virtual void stop() = 0;
  // Human-readable reason after a non-Ok status.
  virtual std::string error() const { return {}; }
  // What the robot itself did to the latest command (LogRecord FaultFlags bits: velocity
  // clipped, held at a joint limit); 0 when it executed it as sent.
  virtual std::uint32_t flags() const { return 0; }
  // A capture's target as the model says it is, in the robot's base frame, once per cycle: the
  // virtual test-bed moves a kinematic body there (its render and video show the approach and
  // the grasp); a robot without a scene ignores it. Allocation-free.
  virtual void show_target(const Matrix3d& R_base_target, const Vector3d& r_target_base) {
    (void)R_base_target;
    (void)r_target_base;
  }
  // A moving contact mock-up (microgravity emulation, runtime/emulation_mockup.hpp) as the
  // emulation says it is relative to the robot base, once per cycle: centre r and axes R in the
  // base frame, the centre's velocity v and the angular velocity w (base axes), from which the
  // virtual test-bed carries it on between calls. A robot without a scene ignores it.
  virtual void move_mockup(const Matrix3d& R_base_box, const Vector3d& r_box_base,
                           const Vector3d& v_box_base, const Vector3d& w_box_base) {
    (void)R_base_box;
    (void)r_box_base;
    (void)v_box_base;
    (void)w_box_base;
  }
};

// A robot whose time is simulated: the runtime advances it by the simulated duration of each
// loop iteration (one control period, or longer when an iteration overruns).
class SimulatedRobot : public RobotInterface {
 public:
  virtual void advance(double dt) = 0;
};

}  // namespace spacehil
