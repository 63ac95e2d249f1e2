#pragma once
// The virtual test-bed: the fixed-base arm on the ground in Earth's gravity, simulated by MuJoCo
// 2.2.2, behind a KUKA-like joint position servo driven by joint velocity commands (the paper's
// sections 3-4: the robot follows the joint velocities the model plant commands; its torque
// sensors measure net joint torques; FRI reports measured and commanded joint positions).
//
// Model. The MuJoCo model is generated from the same Arm (mujoco::mjcf_from_model on a
// FixedBaseModel): base at the world origin with rotation TestbedOptions::R_world_base, gravity
// TestbedOptions::gravity_world, integrator RK4 at TestbedOptions::physics_step, joint ranges on
// (MuJoCo's limit constraints are the robot's mechanical end stops), one gear-1 motor per joint
// (ctrl = motor torque; MuJoCo does NOT clamp it, the servo below does), contacts off.
// The same FixedBaseModel serves our own dynamics core (gravity compensation, mass matrix).
//
// Why RK4: the arm itself has no stiff element inside MuJoCo (no joint springs or dampers; the
// servo is a digital controller outside MuJoCo whose torque is held over each physics step), so
// what an implicit integrator buys (implicit joint damping / actuator velocity gains) does not
// apply; RK4 integrates the rigid-body motion under the held torque to 4th order, so the only
// discretisation left is the servo's own sample-and-hold at physics_step, like a real digital
// joint controller (tested: RK4 reproduces the exact sampled-data response to 1e-17 rad).
// The sampled loop is far inside its stability region: omega_n h = 0.087 and damping
// 2 zeta omega_n h = 0.17 per step at the defaults (the limit is ~2).
//
// Joint servo (evaluated once per physics step h, zero-order hold over the step):
//   theta_cmd    += dtheta_cmd * h                         (after each step; exact for constant
//                                                            dtheta_cmd)
//   tau_motor     = G(theta) + K_p(theta) (theta_cmd - theta) + K_d(theta) (dtheta_cmd - dtheta)
//                   clipped per joint to +-torque_max if TestbedOptions::torque_limits,
//   K_p(theta)    = omega_n^2 M(theta),  K_d(theta) = 2 zeta omega_n M(theta),
//   omega_n       = sqrt(servo_stiffness / kReferenceInertia),  zeta = servo_damping_ratio,
// with M the arm's joint-space mass matrix (our CRBA, every step). The per-joint gains are the
// diagonal, K_p,ii = omega_n^2 M_ii (stiffness()); the off-diagonal terms carry the inertial
// coupling, so that every joint responds as an independent critically damped second-order system
// of natural frequency omega_n over the whole workspace (what a stiff geared joint servo that
// rejects the coupling torques looks like from the link side).
// Why not the diagonal alone (ServoInertia::Diagonal, kept for comparison): with
// K = omega_n^2 diag(M) the closed loop's modes have omega_n^2 * eig(M^-1 diag(M)), and those
// eigenvalues blow up where two joint axes align (theta_2, theta_4 or theta_6 near 0, the
// iiwa's home pose): 77 at theta = 0, up to ~2400 over random configurations. The sampled loop
// needs 2 zeta omega_n h lambda < ~2, i.e. lambda < ~12: the diagonal servo diverges near the
// upright arm (tested). A real robot is saved by its large reflected rotor inertias, which our
// (and the paper's) link-only model does not have.
// servo_stiffness is the stiffness of a joint of effective inertia kReferenceInertia = 0.1 kg m^2;
// the default 3000 N m/rad gives omega_n = 173.2 rad/s (f_n = 27.6 Hz; with the velocity
// feed-forward the position response (2 zeta omega_n s + omega_n^2) / (s^2 + 2 zeta omega_n s +
// omega_n^2) has its -3 dB point at 2.48 omega_n = 68 Hz for zeta = 1). At the paper's initial
// configuration the per-joint stiffnesses K_p,ii range from 1.1e5 N m/rad (joint 2,
// M_22 = 3.79 kg m^2) down to 108 N m/rad (joint 7, M_77 = 0.0036 kg m^2).
// G(theta) is computed by OUR gravity_torques on the FixedBaseModel (not MuJoCo's qfrc_bias): it
// is what a robot controller does (gravity compensation from its own model, independent of the
// physical plant), it costs ~0.5 us without touching mjData, and a mismatch between our model and
// MuJoCo's physics then shows as a hold drift (Delta G / K_p) instead of being hidden.
//
// Predicted tracking of a constant velocity command (after the transient): with the velocity
// feed-forward there is no gain-dependent velocity lag; the steady error is what the servo's
// stiffness must push against,
//   theta_cmd - theta = K_p^-1 (C(theta, dtheta) dtheta + tau_friction(dtheta))
//                     = M^-1 (C dtheta + tau_friction) / omega_n^2
// (C dtheta = nonlinear_effects - gravity_torques). From rest, a velocity step w gives
// e(t) = w t exp(-omega_n t) for zeta = 1 (continuous servo): a peak lag w / (e omega_n) at
// t = 1 / omega_n (1.06 mrad at 0.5 rad/s); the servo sampled at h = 0.5 ms peaks 6 % lower and
// 0.3 ms earlier (exact sampled-data recursion in the tests).
//
// Command changes: the velocity feed-forward makes a jump Dw of the commanded velocity a torque
// step 2 zeta omega_n M Dw (66 N m on joint 2 for Dw = 0.05 rad/s at the paper's start): the
// sensed torques spike at every command change of a slow loop (the paper's ~40 Hz), much as the
// paper's own simulated torques do; KUKA's controller interpolates its setpoints.
//
// Joint position limits: theta_cmd is kept kSoftLimitMargin inside MuJoCo's joint ranges (the
// data-sheet ranges): a command that would drive a joint past it is held there, with zero
// commanded velocity for that joint, and reported (events(): joint_limit_*). Should the joint
// still reach the range end (servo overshoot, torque saturation), MuJoCo's limit constraint stops
// it (tested: the robot cannot pass its ranges; the constraint is soft, with time constant
// max(kEndStopTimeConstant, 4 h) instead of MuJoCo's default 0.02 s: a joint flung at 3 rad/s
// sinks 0.26 deg into its stop instead of 2.3 deg).
// Velocity limits: write() clips each joint's commanded velocity to +-velocity_max if
// TestbedOptions::velocity_limits (per joint, not a common scale) and reports it.
//
// Position setpoints (write_position(), what an FRI overlay sends: absolute joint positions, in
// the MODEL's convention here; the FRI controller maps KUKA's signs at its wire): the servo's
// setpoint moves to the target along a straight line over the given interpolation time (the
// time until the next setpoint is due, i.e. one FRI command period), with the line's slope as
// the velocity feed-forward, and stops exactly at the target (theta_cmd := target, dtheta_cmd
// := 0 in the step that reaches it) if no new setpoint comes: a KUKA-like interpolation of
// the commanded positions instead of a step that the servo would chase without feed-forward.
// The slope is clipped to the velocity limits (reported as for write(): the setpoint then arrives
// late) and the target to the soft limits (reported as joint_limit). A later write() switches
// back to velocity input.
//
// Contact mock-up (TestbedOptions::mockup, mujoco/contact.hpp): a box fixed to the base (or
// moving, placed by move_mockup()) and a sphere on the end effector; the penalty force is evaluated with the servo, once per physics
// step and held over it, and enters MuJoCo as qfrc_applied (and the friction's implicit step).
// A moving mock-up has a force/torque sensor at its mount (the carrying robot's, on a dual-robot
// facility): the contact's wrench on the box about its centre in box axes, averaged over each
// advance() like the joint torques (RobotState::wrench_mockup; a reactive target's input).
//
// Friction (TestbedOptions::friction): tau_friction = b .* dtheta + s .* tanh(dtheta / eps)
// (viscous b, static s: JointFriction, default the Stuerz 2017 identification of the iiwa 14;
// eps = kFrictionSmoothing), applied to MuJoCo as qfrc_applied = -tau_friction, held over each
// step like the servo torque. Near zero velocity the smoothed static friction is a damper of
// slope s/eps (32 N m s/rad on joint 1, 8.7 on joint 7 against M_77 = 0.0036 kg m^2): held over
// a step explicitly it makes the light joints chatter (tested by sabotage: the hold test fails), so it is evaluated linearly implicitly
// (Rosenbrock/backward Euler, as MuJoCo's implicit integrator treats joint damping):
//   tau_friction = f(v) + F'(v) dv,  (M + h F'(v)) dv = h (tau_motor - C(theta, v) v - G - f(v)),
// F' = diag(b + s/eps sech^2(v/eps)): the friction of the velocity the step will end with.
//
// Measurements (one sample per advance(), at its end; read() returns the newest sample and its
// noise is drawn once, so repeated reads agree):
//   t                time since construction (sum of the dt passed to advance) [s];
//   theta_measured   theta_true + N(0, encoder_noise_std), then quantised to the nearest integer
//                    multiple of encoder_resolution (if > 0): the error is uniform in +-res/2;
//   theta_commanded  theta_cmd (the servo's position setpoint, as FRI reports it);
//   tau_measured     what the joint torque sensor between drive and link sees: the torque
//                    transmitted through the joint's axis to the outboard links,
//                      tau_transmitted = tau_motor - tau_friction  (= M ddtheta + C dtheta + G
//                      away from the end stops; an end stop's torque is not seen by the sensor),
//                    averaged over the advance() that ended at the sample instant (the sensor
//                    integrates over its sample period, as a filtered torque sensor read once per
//                    cycle does; it reports the torque that moved the arm up to now, not the one
//                    applied from now on, which still depends on the command the loop writes next
//                    and differs by 2 zeta omega_n M dw when it changes: tau_transmitted() is
//                    that one; at construction: the hold torque), + N(0, torque_noise_std);
//   R_base_flange, r_flange_base  the flange (MuJoCo site "ee") in the base frame, true state
//                    (no encoder noise).
// The servo itself uses the true joint state (its motor encoders), not the noisy FRI values.
//
// Impedance laws (set_servo_law(); what KUKA's robot application selects as the motion's
// control mode: JointImpedanceControlMode, CartesianImpedanceControlMode), instead of the
// position servo above. theta_cmd / dtheta_cmd (write_position's interpolated setpoint) is the
// impedance's equilibrium, G(theta) our gravity model as above:
//   joint:      tau = K_j (theta_cmd - theta) + D_j (dtheta_cmd - dtheta) + G + tau_add,
//               K_j = diag(joint_stiffness), D_j,ii = 2 xi sqrt(K_j,ii M_ii(theta))
//               (xi = joint_damping, Lehr's damping ratio, as Sunrise parametrises it);
//   Cartesian:  tau = J^T (K_x e + D_x J (dtheta_cmd - dtheta) + w) + N^T tau_0 + G,
//               e = [r_d - r; log(R_d R^T)] (world axes; flange pose r, R of theta, r_d, R_d of
//               theta_cmd, both by our forward kinematics), J = J_m at the flange origin,
//               K_x = T diag(cartesian_stiffness) T^T with T = blockdiag(R, R) (stiffness given
//               in the flange frame), D_x likewise from D_f,ii = 2 xi sqrt(K_f,ii Lambda_f,ii),
//               Lambda = (J M^-1 J^T)^-1 the flange's Cartesian inertia (in flange axes: _f),
//               w = T [f; m] the commanded wrench (flange axes, at the flange origin);
//               the 7th (redundant) degree of freedom: tau_0 = K_n (theta_cmd - theta) +
//               D_n (dtheta_cmd - dtheta) per joint (nullspace_stiffness, D_n,ii =
//               2 xi_n sqrt(K_n M_ii)) through the dynamically consistent null-space projector
//               N^T = I - J^T Lambda J M^-1.
// Both are clipped to the torque limits as the position servo is. tau_add (write_joint_torque)
// and w (write_wrench) are held until the next write (FRI's TORQUE and WRENCH client command
// modes write them each command period); both are zero in the position law. Friction applies
// in every law. The same sampled-data hold: the law is evaluated once per physics step.
//
// stop(): theta_cmd := current (true) joint position, dtheta_cmd := 0, latched: later write()
// calls return RobotStatus::Fault and are ignored. Everything is allocation-free after
// construction (read, write, advance, stop; tested with the allocation counter).
#include <Eigen/Cholesky>
#include <cstdint>
#include <optional>
#include <random>

#include "spacehil/mujoco/contact.hpp"
#include "spacehil/mujoco/mujoco_model.hpp"
#include "spacehil/model/data.hpp"
#include "spacehil/robot/robot_interface.hpp"
#include "spacehil/scenario/testbed_options.hpp"

namespace spacehil {

// Joint friction: tau_f = viscous .* dtheta + coulomb .* tanh(dtheta ./ eps).
struct JointFriction {
  VectorJ viscous;  // N m s/rad
  VectorJ coulomb;  // N m (static friction)
};
// Stuerz, Affolter, Smith 2017 (reference file iiwa14_r820.md), 7 joints.
JointFriction iiwa14_friction();

// What the test-bed clipped or held; cumulative counters plus the latest masks (bit i = joint i).
// Servo inertia (see above): the full mass matrix (default) or its diagonal only.
enum class ServoInertia { Matrix, Diagonal };

// Settings of the MuJoCo test-bed beyond TestbedOptions.
struct MujocoTestbedSettings {
  ServoInertia servo_inertia = ServoInertia::Matrix;
  // Friction coefficients when TestbedOptions::friction; empty: iiwa14_friction() (7 joints).
  std::optional<JointFriction> friction;
  // A capture's target box (half extents, all > 0): a kinematic mocap body in the scene, moved
  // by show_target() to where the model says the target is relative to the arm base. Zero: none.
  Vector3d target_half_extents = Vector3d::Zero();
};

// The law the servo follows (see above).
enum class ServoLaw { Position, JointImpedance, CartesianImpedance };
const char* to_string(ServoLaw law);

// Parameters of the impedance laws (Sunrise's JointImpedanceControlMode /
// CartesianImpedanceControlMode parameters; SI units, the stiffness of the Cartesian law in the
// flange frame: [x, y, z in N/m, rotations about x, y, z in N m/rad]).
struct ImpedanceSettings {
  VectorJ joint_stiffness;    // N m/rad, one per joint; empty: kDefaultJointStiffness each
  double joint_damping = 0.7;  // Lehr's damping ratio, 0..1
  Vector6d cartesian_stiffness = (Vector6d() << 2000.0, 2000.0, 2000.0, 200.0, 200.0, 200.0).finished();
  double cartesian_damping = 0.7;
  double nullspace_stiffness = 50.0;  // N m/rad, every joint
  double nullspace_damping = 0.7;
};

struct TestbedEvents {
  std::uint64_t velocity_clipped_writes = 0;  // write() calls that clipped >= 1 joint
  std::uint32_t velocity_clipped_mask = 0;    // joints clipped by the latest write()
  std::uint64_t torque_saturated_steps = 0;   // physics steps with >= 1 joint at its torque limit
  std::uint32_t torque_saturated_mask = 0;    // joints saturated in the latest servo evaluation
  std::uint64_t joint_limit_steps = 0;        // physics steps with theta_cmd held at a soft limit
  std::uint32_t joint_limit_mask = 0;         // joints held at a soft limit in the latest step
  std::uint32_t joint_limit_ever_mask = 0;    // joints ever held at a soft limit
  std::uint64_t rejected_writes = 0;          // wrong size, non-finite, or after stop()
  // LogRecord fault flags (kFaultVelocityLimited, kFaultJointLimitMargin) of the latest state.
  std::uint32_t log_flags() const;
};

class MujocoTestbed final : public SimulatedRobot {
 public:
  static constexpr double kReferenceInertia = 0.1;        // kg m^2 (see servo design above)
  static constexpr double kSoftLimitMargin = 0.5 * 3.14159265358979323846 / 180.0;  // rad
  static constexpr double kFrictionSmoothing = 0.01;     // rad/s, tanh width
  static constexpr double kEndStopTimeConstant = 0.002;  // s, MuJoCo solref of the joint ranges
  static constexpr double kDefaultJointStiffness = 1000.0;  // N m/rad (ImpedanceSettings)

  // Throws std::invalid_argument on bad options, a theta_initial of the wrong size or outside
  // the soft limits, or friction requested for a non-7-joint arm without settings.friction;
  // std::runtime_error if MuJoCo rejects the generated model.
  MujocoTestbed(const Arm& arm, const VectorJ& theta_initial, const TestbedOptions& options,
                std::uint64_t seed, const MujocoTestbedSettings& settings = {});

  int n() const override { return n_; }
  std::string name() const override { return "mujoco"; }
  RobotStatus read(RobotState& state) override;
  RobotStatus write(const RobotCommand& command) override;
  // Absolute joint position setpoint [rad, model convention], reached by linear interpolation
  // over `interpolation_time` s (> 0; see above). Fault (ignored, reason in error()) for a wrong
  // size, non-finite values or time, or after stop().
  RobotStatus write_position(const VectorJ& theta_target, double interpolation_time);
  void stop() override;
  // Places the target's mocap body (MujocoTestbedSettings::target_half_extents) at this pose of
  // the arm base frame, i.e. at (R_world_base r, R_world_base R) in MuJoCo's world; it shows from
  // the next kinematics pass on (every advance()). Ignored without a target or for non-finite
  // input. No allocation.
  void show_target(const Matrix3d& R_base_target, const Vector3d& r_target_base) override;
  bool has_target() const { return target_mocap_ >= 0; }
  // A moving mock-up (ContactMockup::moving): its pose and twist relative to the base now; each
  // physics step places it where that motion carries it (constant twist: r + v t, exp(w t) R),
  // and the contact's damping and friction see its velocity. Ignored for a fixed mock-up or
  // non-finite input. No allocation.
  void move_mockup(const Matrix3d& R_base_box, const Vector3d& r_box_base, const Vector3d& v_box_base,
                   const Vector3d& w_box_base) override;
  // The mocap body's pose in MuJoCo's world as last placed (mjData::mocap_pos / mocap_quat).
  void target_pose_world(Matrix3d& R_world_target, Vector3d& r_target_world) const;
  // Selects the servo's law (setup time; allocation-free afterwards). Throws
  // std::invalid_argument for a wrong-sized or negative stiffness or a damping outside 0..1.
  void set_servo_law(ServoLaw law, const ImpedanceSettings& settings = {});
  ServoLaw servo_law() const { return law_; }
  const ImpedanceSettings& impedance() const { return imp_; }
  // Additional joint torque [N m, model convention] of the joint impedance law, held until the
  // next call (zeroed by stop()). Fault for a wrong size or non-finite values.
  RobotStatus write_joint_torque(const VectorJ& tau_add);
  // Wrench [f (N); m (N m)] at the flange origin in flange axes, of the Cartesian law.
  RobotStatus write_wrench(const Vector6d& wrench_flange);
  const VectorJ& additional_torque() const { return tau_add_; }
  const Vector6d& wrench() const { return wrench_; }
  // Simulates dt seconds: floor(dt / h) physics steps of h plus, if dt is not a multiple of h,
  // one shorter step of the exact remainder (dt <= 0: nothing). Then takes a measurement sample.
  void advance(double dt) override;
  std::string error() const override { return error_; }

  // ---- Diagnostics (tests, logging) ----
  const TestbedEvents& events() const { return events_; }
  std::uint32_t flags() const override { return events_.log_flags(); }
  bool stopped() const { return stopped_; }
  double natural_frequency() const { return omega_n_; }  // rad/s
  const FixedBaseModel& model() const { return model_; }
  const TestbedOptions& options() const { return options_; }
  // The MuJoCo model and data (state = the true robot state). After advance(), ctrl and
  // qfrc_applied hold the servo torque and friction of the current instant, so mj_forward gives
  // the accelerations that go with tau_transmitted().
  const mujoco::MujocoModel& mujoco() const { return mj_; }
  mujoco::MujocoModel& mujoco() { return mj_; }
  VectorJ theta_true() const;
  VectorJ dtheta_true() const;
  const VectorJ& theta_cmd() const { return theta_cmd_; }
  const VectorJ& dtheta_cmd() const { return dtheta_cmd_; }  // after clipping
  // Position input: the target of the latest write_position() (after the soft-limit clamp).
  bool position_input() const { return position_mode_; }
  const VectorJ& theta_target() const { return theta_target_; }
  // Servo quantities of the current instant (the newest sample), noise-free.
  const VectorJ& motor_torque() const { return tau_motor_; }
  const VectorJ& friction_torque() const { return tau_friction_; }
  const VectorJ& tau_transmitted() const { return tau_transmitted_; }
  // The transmitted torque averaged over the advance() that ended at the newest sample (what
  // tau_measured reports, before noise).
  const VectorJ& tau_sensed() const { return tau_sensed_; }
  const VectorJ& gravity_compensation() const { return tau_gravity_; }
  // Per-joint gains: the diagonals of K_p and K_d [N m/rad, N m s/rad] (full matrices:
  // omega_n^2 M and 2 zeta omega_n M with M = mass_matrix(), ServoInertia::Matrix).
  const VectorJ& stiffness() const { return K_p_; }
  const VectorJ& damping() const { return K_d_; }
  const MatrixJJ& mass_matrix() const { return M_; }  // M(theta) used by the servo
  ServoInertia servo_inertia() const { return servo_inertia_; }
  std::uint64_t physics_steps() const { return steps_; }
  // The contact mock-up (TestbedOptions::mockup): the generalised contact force of the current
  // instant (in qfrc_applied with the friction; the torque sensors do not see it directly), and
  // the contact itself; nullptr without a mock-up.
  const VectorJ& contact_torque() const { return tau_contact_; }
  const mujoco::PenaltyContact* contact() const { return contact_ ? &*contact_ : nullptr; }
  // The wrist sensor (TestbedOptions::wrist_sensor): the wrench the tool exerts on the flange,
  // mean over the advance() that ended at the newest sample (what read() reports).
  bool has_wrist_sensor() const { return tool_body_ >= 0; }
  const Vector6d& wrench_sensed() const { return wrench_sensed_; }
  // A moving mock-up's mount sensor: the contact's wrench on the box about its centre, box axes,
  // mean over the advance() that ended at the newest sample (RobotState::wrench_mockup).
  const Vector6d& mockup_wrench_sensed() const { return wrench_mockup_sensed_; }

 private:
  void init(const VectorJ& theta_initial, const JointFriction* friction);
  // Servo torque, friction (for a step of length h) and transmitted torque for the current
  // MuJoCo state and command; writes ctrl and qfrc_applied.
  void evaluate_servo(double h);
  // The Cartesian impedance law's torque (without gravity) into tau_motor_.
  void cartesian_impedance(const VectorJ& theta);
  void step(double h);
  void sample_measurement();
  // Adds weight x the wrist sensor's reading of the step just taken to wrench_sensed_.
  void accumulate_wrench(double weight);
  void set_error(const char* fmt, int a = 0, int b = 0);
  // Counts a rejected write, keeps the reason, returns Fault.
  RobotStatus reject(const char* fmt, int a = 0, int b = 0);
  // v clipped to joint i's velocity limit; sets bit i of `clipped` when it was.
  double clip_velocity(int i, double v, std::uint32_t& clipped) const;

  FixedBaseModel model_;
  TestbedOptions options_;
  mujoco::MujocoModel mj_;
  Data data_;
  int n_ = 0;
  double h_ = 0.0;
  double omega_n_ = 0.0;
  double zeta_ = 1.0;
  bool friction_on_ = false;
  bool stopped_ = false;
  bool position_mode_ = false;  // theta_cmd_ interpolates towards theta_target_
  ServoInertia servo_inertia_ = ServoInertia::Matrix;
  ServoLaw law_ = ServoLaw::Position;
  ImpedanceSettings imp_;
  VectorJ tau_add_, tau0_;
  Vector6d wrench_ = Vector6d::Zero();
  Eigen::LLT<MatrixJJ> m_llt_;
  Matrix6J minv_jt_t_;  // (M^-1 J^T)^T
  Matrix6d lambda_;
  Eigen::LDLT<Matrix6d> lambda_ldlt_;
  bool servo_valid_ = false;  // evaluate_servo() matches the current state and command
  double servo_h_ = 0.0;      // step length the friction was linearised for
  double t_ = 0.0;
  std::uint64_t steps_ = 0;

  VectorJ theta_cmd_, dtheta_cmd_, theta_target_;
  VectorJ soft_min_, soft_max_, velocity_max_, torque_max_;
  VectorJ friction_b_, friction_s_;
  VectorJ K_p_, K_d_;
  MatrixJJ M_, A_;
  Eigen::LLT<MatrixJJ> llt_;
  VectorJ accel_ref_, nle_, f0_, dfdv_, dv_;
  VectorJ tau_gravity_, tau_motor_, tau_friction_, tau_transmitted_, tau_sensed_;
  std::uint32_t joint_limit_mask_step_ = 0;
  int target_mocap_ = -1;  // mocap index of the target body, -1: none
  std::optional<mujoco::PenaltyContact> contact_;
  // The moving mock-up's motion in the base frame as of mockup_t0_ (physics time).
  Matrix3d mockup_R_ = Matrix3d::Identity();
  Vector3d mockup_r_ = Vector3d::Zero(), mockup_v_ = Vector3d::Zero(), mockup_w_ = Vector3d::Zero();
  double mockup_t0_ = 0.0;
  double t_physics_ = 0.0;  // sum of the physics steps taken
  void place_mockup();
  VectorJ tau_contact_;
  // Wrist sensor: the tool body and the sensors' slots in sensordata (-1: none).
  int tool_body_ = -1, force_adr_ = -1, torque_adr_ = -1;
  Vector6d wrench_sensed_ = Vector6d::Zero();
  Vector6d wrench_mockup_sensed_ = Vector6d::Zero();  // the moving mock-up's mount sensor
  std::array<double, kMaxJoints> qfrc_contact_{};

  // Newest measurement sample.
  RobotState sample_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};

  std::string error_;  // reserved at construction; written without reallocation
  TestbedEvents events_;
};

}  // namespace spacehil
