#pragma once
// A moving contact mock-up in microgravity emulation (issue 15, docs/emulation.md): the box of
// TestbedOptions::mockup rides on a free rigid body (the capture's torque-free target model,
// dynamics/free_body.hpp) that moves in the inertial frame. The emulated satellite moves too,
// so the robot (whose base stands for the satellite's arm base) sees the box move relative to
// its base: the emulation tells the test-bed where it is each cycle
// (RobotInterface::move_mockup), delayed like the emulated joints it sends the robot, and the
// pure reference (validation/emulation_reference.hpp) moves the same body in its one model.
//
// A partner outside the servicer pushes the whole free-floating system: the tip's contact
// wrench reaches the satellite through the arm's base. The joint torque sensors see only
// J_m^T w; the wrench itself is recovered from them, w = (J_m J_m^T)^-1 J_m tau_ext (the contact
// is on the end effector's tip, and 7 joints over-determine its 6 components), and the
// satellite gets its share [f; (r_ee - r_s) x f + m] (eq. 3's wrench at the CoM). With a mock-up
// fixed to the base the contact is internal and the satellite must get nothing.
// A reactive target (ContactMockup::reactive; a dual-robot facility such as DLR's OOS-SIM, whose
// second robot moves the target as its free-body dynamics under the wrench measured at its
// mount): the body is advanced under the mount sensor's wrench (RobotState::wrench_mockup, box
// axes), applied like the joint torques in the body's present axes, held over the period, so
// the target takes the impulse the servicer gives it.
// Everything is preallocated: no heap use per cycle.
#include <array>
#include <cstdint>

#include "spacehil/dynamics/free_body.hpp"
#include "spacehil/model/data.hpp"
#include "spacehil/scenario/scenario.hpp"

namespace spacehil {

// The box's pose and twist: centre r, axes R, the centre's velocity v and the angular velocity
// w, all in one frame's axes (named where used).
struct MockupMotion {
  Matrix3d R = Matrix3d::Identity();
  Vector3d r = Vector3d::Zero();
  Vector3d v = Vector3d::Zero();
  Vector3d w = Vector3d::Zero();
};

// The free body of a moving mock-up at t = 0: its initial pose and velocities (robot base axes)
// carried to the inertial frame by the satellite's initial pose and mounting; a reactive one
// has its mass. Throws std::invalid_argument for an inertia or (reactive) a mass that is not
// positive.
FreeBody mockup_free_body(const ContactMockup& mockup, const Satellite& satellite,
                          const SatellitePose& satellite0);

// The body's motion in the inertial frame.
MockupMotion mockup_in_inertial(const FreeBody& body);

// The body's motion relative to the arm base (base axes) of a satellite at `pose` moving with
// [v_s; omega_s] (inertial axes): what the robot, standing for that base, must see.
MockupMotion mockup_in_base(const Satellite& satellite, const SatellitePose& pose,
                            const Vector6d& v_satellite, const MockupMotion& in_inertial);

// The contact wrench at the end effector [f; m] (inertial axes) whose joint torques J_m^T w are
// closest to tau (least squares), and the satellite's share of it at its CoM. No allocation.
Vector6d end_effector_wrench(const Matrix6J& J_m, const VectorJ& tau);
Vector6d satellite_wrench(const Vector6d& wrench_ee, const Vector3d& r_ee_ine, const Vector3d& r_s_ine);

// The moving mock-up of an emulation: advances the body each period and keeps its motion
// relative to the emulated base for the command delay.
class EmulatedMockup {
 public:
  EmulatedMockup(const Scenario& sc, double period);
  bool enabled() const { return enabled_; }
  void reset();
  // At measurement k (emulated satellite at `pose` with [v_s; omega_s]): records the box
  // relative to the base, advances the body by one period. sent(): the motion the robot is to
  // see from now on, `command_delay_cycles` behind, as the emulated joints it is sent.
  // wrench_box: a reactive target's [f; m about its CoM] in its own axes, held over the period
  // (ignored by a kinematic one).
  void step(const SatellitePose& pose, const Vector6d& v_satellite, const Vector6d& wrench_box = Vector6d::Zero());
  bool reactive() const { return enabled_ && sc_.testbed.mockup.reactive; }
  const MockupMotion& sent() const { return sent_; }
  // The motion relative to the emulated base recorded at measurement i (<= the latest step's,
  // and within the delay ring), and the one the robot saw at its own time t_i (i minus the
  // command delay).
  const MockupMotion& at(std::uint64_t i) const { return ring_[static_cast<std::size_t>(i % kRing)]; }
  const MockupMotion& seen_by_robot(std::uint64_t i) const;
  std::uint64_t steps() const { return k_; }
  const FreeBody& body() const { return body_; }
  // The box in the inertial frame at the latest step's measurement (before it advanced): what
  // the log keeps (r_target_ine, q_ine_target), since a reactive one's path is in no model.
  const MockupMotion& inertial() const { return inertial_; }

 private:
  static constexpr int kRing = kMaxEmulationDelayCycles + 2;
  const Scenario& sc_;
  bool enabled_ = false;
  double period_ = 0.0;
  FreeBody body0_, body_;
  std::array<MockupMotion, kRing> ring_{};
  MockupMotion inertial_;
  std::uint64_t k_ = 0;
  MockupMotion sent_;
};

}  // namespace spacehil
