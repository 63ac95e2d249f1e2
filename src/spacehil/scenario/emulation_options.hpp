#pragma once
// Microgravity emulation (issue 15, docs/emulation.md): the model plant integrates the
// free-floating equation of motion (eq. 4) under the space arm's own joint torques plus the
// external joint torques measured on the robot, and the robot follows the emulated joints.
// Plain data: scenario key `emulation:`.
#include <limits>

#include "spacehil/dynamics/integrators.hpp"
#include "spacehil/model/types.hpp"
#include "spacehil/scenario/robot_model_file.hpp"

namespace spacehil {

// The space manipulator's own joint torques.
enum class EmulationController {
  Passive,            // zero: a limp arm, moved only by what pushes the robot
  JacobianTranspose,  // tau = J_d^T (K e - D J_d dtheta) - D_q dtheta toward the desired pose
};

// Where the external joint torques come from.
enum class ExternalTorqueSource {
  None,     // no input: the emulated arm is the pure free-floating simulation
  Sensors,  // the robot's joint torque sensors minus the model of the arm in gravity
  WristWrench,  // a wrist force/torque sensor's wrench mapped through the ground arm's
                // Jacobian, J_m^T w (RobotState::wrench_flange; runtime/external_torque.hpp)
  Robot,    // the robot controller's own estimate (FRI's externalTorque, key value `fri`):
            // RobotState::tau_external; `compensation` does not apply
};

// What of the ground robot's own dynamics is taken out of the measured torques.
enum class GravityCompensation {
  Gravity,   // G(theta) only (the paper's gravity compensation): the robot's own inertial
             // torques then reach the emulated arm as if external (it feels heavier)
  Dynamics,  // M(theta) ddtheta + C dtheta + G along the robot's MEASURED motion (central
             // differences of the encoders, one period behind), against the mean of the last
             // two torque samples (the same span)
};

// Time-domain passivity (Hannaford & Ryu 2002) on the emulated port.
enum class PassivityMode { Off, Observer, ObserverController };

// Whether the external input also pushes the satellite: the contact wrench at the end effector,
// recovered from the external joint torques, at the satellite's CoM (runtime/emulation_mockup.hpp).
// Needed for a partner outside the servicer (a moving mock-up); wrong for one fixed to it.
enum class SatelliteReaction { Auto, On, Off };  // Auto: On with a moving mock-up

struct EmulationOptions {
  bool enabled = false;
  EmulationController controller = EmulationController::Passive;
  // Jacobian-transpose law: task stiffness (position N/m, orientation N m/rad), task damping
  // (N s/m, N m s/rad) and joint damping (N m s/rad).
  // The defaults move the paper's arm slowly (tens of deg/s at most): the wrist joints of the
  // free-floating arm are light (M_77 ~ 0.004 kg m^2), so torques must be small there.
  double K_position = 50.0, K_orientation = 2.0;
  double D_position = 40.0, D_orientation = 2.0;
  double joint_damping = 2.0;
  FixedStepMethod integrator = FixedStepMethod::Rk4;  // of eq. 4, zero-order hold per period
  int substeps = 1;  // integrator steps per loop period
  // Initial joint rates of the emulated arm [rad/s] (empty: at rest); the satellite starts with
  // the velocity eq. 7 gives them at zero momentum.
  VectorJ dtheta_initial;
  ExternalTorqueSource external = ExternalTorqueSource::Sensors;
  GravityCompensation compensation = GravityCompensation::Dynamics;
  // The ground arm's model in that compensation (emulation.compensation_model), e.g. the URDF
  // `spacehil identify` wrote for this robot, apart from the emulated arm (sc.system.arm);
  // arm.n == 0: the emulated arm's own. Same joints and joint frames as the robot (checked on
  // loading, runtime/external_torque.hpp).
  RobotModelFile compensation_model;
  // First-order low-pass on the external torque estimate [Hz] (0: off).
  double external_cutoff_hz = 0.0;
  // Delays injected in the emulation's own paths, whole loop periods: the measured torques
  // reach the model this much later, the emulated joint positions reach the robot this much
  // later.
  int sensing_delay_cycles = 0;
  int command_delay_cycles = 0;
  PassivityMode passivity = PassivityMode::Off;
  // Safety: the emulated arm must stay within these fractions of the arm's joint torque and
  // velocity limits, inside its position limits, and its end effector within workspace_radius
  // of the robot base origin; otherwise the robot is stopped and the run ends.
  double torque_limit_fraction = 1.0;
  double velocity_limit_fraction = 1.0;
  double workspace_radius = std::numeric_limits<double>::infinity();  // m
  // The robot's setpoint is pulled towards the emulated path at this bandwidth when they part
  // (a dropped or clipped command), on top of the velocity feed-forward.
  double setpoint_correction_hz = 1.0;
  SatelliteReaction satellite_reaction = SatelliteReaction::Auto;
  // Delay-compensating contact predictor (runtime/emulation_predictor.hpp): the delayed
  // measurement carried to the emulated arm's configuration now through a contact stiffness,
  // given [N/m] or (0) estimated online; no prediction below predictor_min_force [N].
  bool predictor = false;
  double predictor_stiffness = 0.0;
  double predictor_min_force = 0.5;
};

// A maximum of the delay rings (preallocated).
inline constexpr int kMaxEmulationDelayCycles = 100;

}  // namespace spacehil
