#pragma once
// Options of the virtual test-bed (the fixed-base robot in Earth's gravity).
#include <cstdint>

#include "spacehil/model/types.hpp"
#include "spacehil/scenario/robot_model_file.hpp"

namespace spacehil {

enum class TestbedKind {
  Ideal,   // follows the commanded joint velocities exactly (no dynamics, no delay)
  Mujoco,  // the iiwa in gravity simulated by MuJoCo with a KUKA-like joint servo
};

// A fixed contact partner in the test-bed scene (issue 15: contact in microgravity emulation):
// a box rigidly fixed to the robot base, touched by a sphere on the end effector. MuJoCo's
// collision detection finds the contact; the force is a spring-damper along its normal,
// f = max(0, k p + b dp/dt) for the penetration p (mujoco/contact.hpp says why not MuJoCo's
// own soft-contact law), with optional friction; fixed to the base or moving.
struct ContactMockup {
  bool enabled = false;
  Vector3d center_base = Vector3d(0.6, 0.0, 0.4);  // m, box centre in the robot base frame
  Matrix3d R_base_box = Matrix3d::Identity();
  Vector3d half_extents = Vector3d(0.05, 0.3, 0.3);  // m
  double tip_radius = 0.03;     // m, sphere centred on the end effector (end effector 0)
  double stiffness = 5000.0;    // N/m
  double damping = 20.0;        // N s/m
  // Friction at the contact (regularised Coulomb): the tangential force opposes the sliding
  // velocity v_t, |f_t| = min(mu f_n, b_t |v_t|): viscous below the slip speed mu f_n / b_t
  // (stiction approximated), Coulomb's mu f_n above it. mu = 0: frictionless.
  double friction = 0.0;                 // mu
  double friction_damping = 2000.0;      // N s/m, b_t
  // A moving mock-up (issue 15: "a moving one driven by a target model"): the box is a free
  // rigid body (the capture's torque-free target model, dynamics/free_body.hpp) with its CoM at
  // the box centre and its principal axes along the box's, starting at center_base/R_base_box
  // with these velocities (robot base axes at t = 0). Its motion is prescribed by the model: the
  // contact does not act back on it (a heavy target) unless `reactive` (below).
  bool moving = false;
  Vector3d velocity_base = Vector3d::Zero();  // m/s, of the box centre
  Vector3d omega_base = Vector3d::Zero();     // rad/s
  Vector3d inertia_principal = Vector3d(2.0, 2.5, 3.0);  // kg m^2, about the box axes
  // A reactive target (moving only): the contact acts back on it, as on a dual-robot facility
  // whose second robot carries the target and moves it as the target's free-body dynamics under
  // the wrench an F/T sensor at its mount measures (RobotState::wrench_mockup). Then `mass` and
  // `inertia_principal` are the target's own (the emulation's body, the pure reference's free
  // joint); without it the body's mass plays no part.
  bool reactive = false;
  double mass = 0.0;  // kg, > 0 when reactive
};

struct TestbedOptions {
  TestbedKind kind = TestbedKind::Mujoco;
  // Mounting of the robot base on the ground: base frame in the world (z up = upright).
  Matrix3d R_world_base = Matrix3d::Identity();
  Vector3d gravity_world{0.0, 0.0, -9.80665};
  double physics_step = 0.0005;  // s, MuJoCo step (<= control period)
  // Joint servo: commanded velocities are integrated into position targets, tracked by
  // tau = G(theta) + K_p (theta_cmd - theta) + K_d (dtheta_cmd - dtheta), clipped to torque limits.
  double servo_stiffness = 3000.0;   // N m / rad (scaled per joint by the link inertia in the test-bed)
  double servo_damping_ratio = 1.0;  // critical damping
  bool torque_limits = true;         // clip servo torques to the data-sheet limits
  bool velocity_limits = true;       // clip commanded joint velocities to the data-sheet limits
  // Measurement models.
  double encoder_noise_std = 0.0;        // rad, Gaussian
  double encoder_resolution = 0.0;       // rad per count (0: no quantisation)
  double torque_noise_std = 0.0;         // N m, Gaussian
  // Friction in the simulated joints (viscous [N m s/rad], static [N m]) from the reference
  // file's identification; off by default.
  bool friction = false;
  ContactMockup mockup;  // off by default
  // A wrist force/torque sensor between the flange (end effector 0) and a massless tool that
  // carries the mock-up's tip: MuJoCo force and torque sensors on a site at the flange
  // (RobotState::wrench_flange). Off by default.
  bool wrist_sensor = false;
  // The arm the test-bed simulates when it is not the scenario's robot (testbed.robot: a URDF
  // with the same joints and joint frames, other inertias: a real robot is not its data
  // sheet's model); arm.n == 0: the scenario's robot.
  RobotModelFile robot;
};

}  // namespace spacehil
