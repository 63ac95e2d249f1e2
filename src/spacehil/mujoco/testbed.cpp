#include "spacehil/mujoco/testbed.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "spacehil/dynamics/rigid_body_dynamics.hpp"
#include "spacehil/kinematics/kinematics.hpp"
#include "spacehil/runtime/log_record.hpp"

namespace spacehil {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("MujocoTestbed: " + what);
}

// Options are checked before MuJoCo sees them (the FixedBaseModel is built in the initialiser
// list, so this runs first).
FixedBaseModel testbed_model(const Arm& arm, const TestbedOptions& o) {
  require(std::isfinite(o.physics_step) && o.physics_step > 0.0, "physics_step must be > 0");
  require(std::isfinite(o.servo_stiffness) && o.servo_stiffness > 0.0,
          "servo_stiffness must be > 0");
  require(std::isfinite(o.servo_damping_ratio) && o.servo_damping_ratio >= 0.0,
          "servo_damping_ratio must be >= 0");
  require(std::isfinite(o.encoder_noise_std) && o.encoder_noise_std >= 0.0,
          "encoder_noise_std must be >= 0");
  require(std::isfinite(o.encoder_resolution) && o.encoder_resolution >= 0.0,
          "encoder_resolution must be >= 0");
  require(std::isfinite(o.torque_noise_std) && o.torque_noise_std >= 0.0,
          "torque_noise_std must be >= 0");
  FixedBaseModel m;
  m.arm = arm;
  m.R_ine_base = o.R_world_base;
  m.r_base_ine.setZero();
  m.gravity_ine = o.gravity_world;
  validate(m);  // ModelError on a non-rotation mount, non-finite gravity, bad arm
  return m;
}

mujoco::MjcfOptions testbed_mjcf_options(const TestbedOptions& o, const MujocoTestbedSettings& s) {
  mujoco::MjcfOptions mo;
  mo.timestep = o.physics_step;
  mo.integrator = "RK4";
  mo.joint_limits = true;          // MuJoCo's limit constraints = the mechanical end stops
  mo.motors = true;                // ctrl = motor torque (gear 1)
  mo.motor_torque_limits = false;  // the servo clips; MuJoCo must not hide a missed clip
  mo.visual_geoms = false;
  mo.model_name = "spacehil_testbed";
  mo.target_half_extents = s.target_half_extents;
  mo.mockup = o.mockup;
  mo.wrist_sensor = o.wrist_sensor;
  return mo;
}

}  // namespace

const char* to_string(ServoLaw law) {
  switch (law) {
    case ServoLaw::Position: return "position";
    case ServoLaw::JointImpedance: return "joint impedance";
    case ServoLaw::CartesianImpedance: return "Cartesian impedance";
  }
  return "?";
}

JointFriction iiwa14_friction() {
  JointFriction f;
  f.viscous.resize(7);
  f.coulomb.resize(7);
  f.viscous << 0.24150, 0.37328, 0.11025, 0.1, 0.1, 0.12484, 0.1;
  f.coulomb << 0.31909, 0.18130, 0.07302, 0.17671, 0.03463, 0.13391, 0.08710;
  return f;
}

std::uint32_t TestbedEvents::log_flags() const {
  std::uint32_t f = kFaultNone;
  if (velocity_clipped_mask != 0) f |= kFaultVelocityLimited;
  if (joint_limit_mask != 0) f |= kFaultJointLimitMargin;
  return f;
}

MujocoTestbed::MujocoTestbed(const Arm& arm, const VectorJ& theta_initial,
                             const TestbedOptions& options, std::uint64_t seed,
                             const MujocoTestbedSettings& settings)
    : model_(testbed_model(arm, options)),
      options_(options),
      mj_(model_, testbed_mjcf_options(options, settings)),
      data_(model_),
      servo_inertia_(settings.servo_inertia),
      rng_(seed) {
  if (!options.friction) {
    init(theta_initial, nullptr);
  } else if (settings.friction) {
    init(theta_initial, &*settings.friction);
  } else {
    require(arm.n == 7, "friction data exist for the 7-joint iiwa 14 only; pass "
                        "MujocoTestbedSettings::friction");
    const JointFriction f = iiwa14_friction();
    init(theta_initial, &f);
  }
}

void MujocoTestbed::init(const VectorJ& theta0, const JointFriction* friction) {
  n_ = model_.arm.n;
  h_ = options_.physics_step;
  omega_n_ = std::sqrt(options_.servo_stiffness / kReferenceInertia);
  zeta_ = options_.servo_damping_ratio;
  require(theta0.size() == n_, "theta_initial has " + std::to_string(theta0.size()) +
                                   " entries, the arm " + std::to_string(n_) + " joints");
  require(theta0.allFinite(), "theta_initial has non-finite entries");

  const mjModel* m = mj_.model();
  if (mj_.n() != n_ || m->nu != n_) throw std::runtime_error("MujocoTestbed: MuJoCo layout");
  for (int i = 0; i < n_; ++i) {
    if (m->actuator_trnid[2 * i] != i || m->actuator_gear[6 * i] != 1.0) {
      throw std::runtime_error("MujocoTestbed: motor " + std::to_string(i) +
                               " does not drive joint " + std::to_string(i) + " with gear 1");
    }
  }

  // End stops: MuJoCo's default limit constraint (solref time constant 0.02 s) lets a joint at
  // speed sink deg into its stop; a stiffer one, 4 physics steps (>= MuJoCo's advised 2).
  mjModel* mm = mj_.model();
  for (int i = 0; i < n_; ++i) {
    mm->jnt_solref[mjNREF * i] = std::max(kEndStopTimeConstant, 4.0 * h_);
    mm->jnt_solref[mjNREF * i + 1] = 1.0;
  }

  soft_min_.resize(n_);
  soft_max_.resize(n_);
  velocity_max_.resize(n_);
  torque_max_.resize(n_);
  for (int i = 0; i < n_; ++i) {
    const JointLimits& L = model_.arm.links[i].limits;
    soft_min_[i] = std::isfinite(L.position_min) ? L.position_min + kSoftLimitMargin : -kInf;
    soft_max_[i] = std::isfinite(L.position_max) ? L.position_max - kSoftLimitMargin : kInf;
    require(soft_min_[i] <= soft_max_[i], "joint " + std::to_string(i + 1) +
                                              " range is narrower than twice the soft margin");
    require(theta0[i] >= soft_min_[i] && theta0[i] <= soft_max_[i],
            "theta_initial[" + std::to_string(i) + "] = " + std::to_string(theta0[i]) +
                " rad is outside the joint range (less the soft-limit margin)");
    velocity_max_[i] = options_.velocity_limits ? L.velocity_max : kInf;
    torque_max_[i] = options_.torque_limits ? L.torque_max : kInf;
  }

  friction_on_ = friction != nullptr;
  friction_b_ = VectorJ::Zero(n_);
  friction_s_ = VectorJ::Zero(n_);
  if (friction_on_) {
    require(friction->viscous.size() == n_ && friction->coulomb.size() == n_,
            "JointFriction must have one viscous and one static value per joint");
    require((friction->viscous.array() >= 0.0).all() && (friction->coulomb.array() >= 0.0).all(),
            "friction coefficients must be >= 0");
    friction_b_ = friction->viscous;
    friction_s_ = friction->coulomb;
  }

  theta_cmd_ = theta0;
  dtheta_cmd_ = VectorJ::Zero(n_);
  theta_target_ = theta0;
  K_p_ = VectorJ::Zero(n_);
  K_d_ = VectorJ::Zero(n_);
  M_ = MatrixJJ::Identity(n_, n_);
  A_ = MatrixJJ::Identity(n_, n_);
  llt_.compute(A_);  // sizes the factorisation's storage (inline anyway)
  accel_ref_ = VectorJ::Zero(n_);
  nle_ = VectorJ::Zero(n_);
  f0_ = VectorJ::Zero(n_);
  dfdv_ = VectorJ::Zero(n_);
  dv_ = VectorJ::Zero(n_);
  tau_gravity_ = VectorJ::Zero(n_);
  tau_motor_ = VectorJ::Zero(n_);
  tau_friction_ = VectorJ::Zero(n_);
  tau_transmitted_ = VectorJ::Zero(n_);
  tau_sensed_ = VectorJ::Zero(n_);
  tau_contact_ = VectorJ::Zero(n_);
  if (options_.mockup.enabled) {
    contact_.emplace(mj_.model(), options_.mockup);
    mockup_R_ = options_.mockup.R_base_box;
    mockup_r_ = options_.mockup.center_base;
    mockup_v_ = options_.mockup.velocity_base;
    mockup_w_ = options_.mockup.omega_base;
  }
  if (options_.wrist_sensor) {
    tool_body_ = mj_name2id(m, mjOBJ_BODY, mujoco::kWristToolBody);
    const int f = mj_name2id(m, mjOBJ_SENSOR, mujoco::kWristForceSensor);
    const int t = mj_name2id(m, mjOBJ_SENSOR, mujoco::kWristTorqueSensor);
    require(tool_body_ >= 0 && f >= 0 && t >= 0, "the MuJoCo model lacks the wrist sensor's tool body or sensors");
    force_adr_ = m->sensor_adr[f];
    torque_adr_ = m->sensor_adr[t];
  }
  sample_.theta_measured = VectorJ::Zero(n_);
  sample_.theta_commanded = VectorJ::Zero(n_);
  sample_.tau_measured = VectorJ::Zero(n_);
  tau_add_ = VectorJ::Zero(n_);
  tau0_ = VectorJ::Zero(n_);
  imp_.joint_stiffness = VectorJ::Constant(n_, kDefaultJointStiffness);
  m_llt_.compute(MatrixJJ::Identity(n_, n_));
  minv_jt_t_ = Matrix6J::Zero(6, n_);
  lambda_.setIdentity();
  error_.reserve(256);

  if (const int body = mj_name2id(m, mjOBJ_BODY, mujoco::kTargetBody); body >= 0)
    target_mocap_ = m->body_mocapid[body];
  mj_.clear_inputs();
  mj_.set_state(theta0, VectorJ::Zero(n_));
  mj_.forward();
  evaluate_servo(h_);
  tau_sensed_ = tau_transmitted_;  // nothing has moved yet: the hold torque
  sample_measurement();
}

VectorJ MujocoTestbed::theta_true() const {
  return Eigen::Map<const Eigen::VectorXd>(mj_.data()->qpos, n_);
}

VectorJ MujocoTestbed::dtheta_true() const {
  return Eigen::Map<const Eigen::VectorXd>(mj_.data()->qvel, n_);
}

void MujocoTestbed::set_error(const char* fmt, int a, int b) {
  char buf[200];
  std::snprintf(buf, sizeof buf, fmt, a, b);
  error_.assign(buf);  // within the reserved capacity: no allocation
}

void MujocoTestbed::evaluate_servo(double h) {
  mjData* d = mj_.data();
  const Eigen::Map<const Eigen::VectorXd> theta(d->qpos, n_);
  const Eigen::Map<const Eigen::VectorXd> dtheta(d->qvel, n_);
  const VectorJ th = theta, dth = dtheta;
  crba(model_, data_, th);
  M_ = data_.M;
  const double w2 = omega_n_ * omega_n_, c = 2.0 * zeta_ * omega_n_;
  for (int i = 0; i < n_; ++i) {
    K_p_[i] = w2 * M_(i, i);
    K_d_[i] = c * M_(i, i);
  }
  if (friction_on_) {
    nonlinear_effects(model_, data_, th, dth);
    nle_ = data_.nle;
  }
  gravity_torques(model_, data_, th);
  tau_gravity_ = data_.tau;

  // Reference acceleration of the servo, omega_n^2 e + 2 zeta omega_n de/dt, per joint
  // (position law); the impedance laws reuse dv_-free slots: accel_ref_ holds the velocity
  // error there.
  std::uint32_t saturated = 0, held = 0;
  for (int i = 0; i < n_; ++i) {
    // A joint whose setpoint sits at a soft limit with the command pointing outwards is held
    // there with zero commanded velocity.
    double w = dtheta_cmd_[i];
    if ((theta_cmd_[i] >= soft_max_[i] && w > 0.0) || (theta_cmd_[i] <= soft_min_[i] && w < 0.0)) {
      w = 0.0;
      held |= 1u << i;
    }
    accel_ref_[i] = law_ == ServoLaw::Position ? w2 * (theta_cmd_[i] - th[i]) + c * (w - dth[i]) : w - dth[i];
  }
  if (law_ == ServoLaw::JointImpedance) {
    for (int i = 0; i < n_; ++i) {
      const double k = imp_.joint_stiffness[i];
      const double damping = 2.0 * imp_.joint_damping * std::sqrt(k * M_(i, i));
      tau_motor_[i] = k * (theta_cmd_[i] - th[i]) + damping * accel_ref_[i] + tau_add_[i];
    }
  } else if (law_ == ServoLaw::CartesianImpedance) {
    cartesian_impedance(th);
  } else if (servo_inertia_ == ServoInertia::Matrix) {
    tau_motor_.noalias() = M_ * accel_ref_;
  } else {
    tau_motor_ = M_.diagonal().cwiseProduct(accel_ref_);
  }
  tau_motor_ += tau_gravity_;
  for (int i = 0; i < n_; ++i) {
    if (tau_motor_[i] > torque_max_[i]) {
      tau_motor_[i] = torque_max_[i];
      saturated |= 1u << i;
    } else if (tau_motor_[i] < -torque_max_[i]) {
      tau_motor_[i] = -torque_max_[i];
      saturated |= 1u << i;
    }
  }

  if (contact_) {
    place_mockup();
    std::fill(qfrc_contact_.begin(), qfrc_contact_.end(), 0.0);
    contact_->apply(mj_.model(), d, qfrc_contact_.data());
    for (int i = 0; i < n_; ++i) tau_contact_[i] = qfrc_contact_[static_cast<std::size_t>(i)];
  }
  // Friction, linearly implicit over the step: the friction of the velocity the step ends with.
  if (friction_on_) {
    for (int i = 0; i < n_; ++i) {
      const double eps = kFrictionSmoothing, th_v = std::tanh(dth[i] / eps);
      f0_[i] = friction_b_[i] * dth[i] + friction_s_[i] * th_v;
      dfdv_[i] = friction_b_[i] + friction_s_[i] / eps * (1.0 - th_v * th_v);
    }
    A_ = M_;
    A_.diagonal() += h * dfdv_;
    llt_.compute(A_);
    dv_ = h * (tau_motor_ + tau_contact_ - nle_ - f0_);
    llt_.solveInPlace(dv_);
    tau_friction_ = f0_ + dfdv_.cwiseProduct(dv_);
  } else {
    tau_friction_.setZero();
  }
  tau_transmitted_ = tau_motor_ - tau_friction_;
  // With the wrist sensor the contact acts on the tool body (xfrc_applied: at its CoM, world
  // axes), where MuJoCo's sensors see it; the same generalised force as J^T f on the joints.
  const bool on_tool = contact_ && tool_body_ >= 0;
  for (int i = 0; i < n_; ++i) {
    d->ctrl[i] = tau_motor_[i];
    d->qfrc_applied[i] = (on_tool ? 0.0 : tau_contact_[i]) - tau_friction_[i];
  }
  if (on_tool) {
    const Vector3d& f = contact_->force_on_tip();
    const Vector3d c(d->xipos[3 * tool_body_], d->xipos[3 * tool_body_ + 1], d->xipos[3 * tool_body_ + 2]);
    const Vector3d torque = (contact_->point() - c).cross(f);
    for (int r = 0; r < 3; ++r) {
      d->xfrc_applied[6 * tool_body_ + r] = f[r];
      d->xfrc_applied[6 * tool_body_ + 3 + r] = torque[r];
    }
  }
  events_.torque_saturated_mask = saturated;
  joint_limit_mask_step_ = held;
  servo_valid_ = true;
  servo_h_ = h;
}

void MujocoTestbed::step(double h) {
  if (!servo_valid_ || h != servo_h_) evaluate_servo(h);
  if (events_.torque_saturated_mask != 0) ++events_.torque_saturated_steps;
  events_.joint_limit_mask = joint_limit_mask_step_;
  if (joint_limit_mask_step_ != 0) {
    ++events_.joint_limit_steps;
    events_.joint_limit_ever_mask |= joint_limit_mask_step_;
  }
  mjModel* m = mj_.model();
  if (h != h_) {
    m->opt.timestep = h;
    mj_step(m, mj_.data());
    m->opt.timestep = h_;
  } else {
    mj_step(m, mj_.data());
  }
  ++steps_;
  t_physics_ += h;
  for (int i = 0; i < n_; ++i) {
    const double before = theta_cmd_[i];
    theta_cmd_[i] += dtheta_cmd_[i] * h;
    // Position input: stop exactly at the target (it lies inside the soft limits).
    if (position_mode_ && (theta_target_[i] - before) * (theta_target_[i] - theta_cmd_[i]) <= 0.0) {
      theta_cmd_[i] = theta_target_[i];
      dtheta_cmd_[i] = 0.0;
    }
    if (theta_cmd_[i] > soft_max_[i]) theta_cmd_[i] = soft_max_[i];
    if (theta_cmd_[i] < soft_min_[i]) theta_cmd_[i] = soft_min_[i];
  }
  servo_valid_ = false;
}

void MujocoTestbed::accumulate_wrench(double weight) {
  // The moving mock-up's mount sensor: the contact force of the step just taken, in the box's
  // axes of that step (the sensor turns with the box).
  if (contact_ && contact_->moving()) wrench_mockup_sensed_ += weight * contact_->wrench_on_mockup_box();
  if (tool_body_ < 0) return;
  // mj_step evaluated the sensors at the step's start, under the forces held over it. MuJoCo's
  // force and torque sensors give what the flange exerts on the tool (its cfrc_int, in the
  // site frame): the tool's on the flange is the opposite (tested against the contact force).
  const mjtNum* s = mj_.data()->sensordata;
  for (int r = 0; r < 3; ++r) {
    wrench_sensed_[r] -= weight * s[force_adr_ + r];
    wrench_sensed_[3 + r] -= weight * s[torque_adr_ + r];
  }
}

void MujocoTestbed::advance(double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt)) return;
  const double k = std::floor(dt / h_ + 1e-9);
  const long steps = static_cast<long>(k);
  tau_sensed_.setZero();
  wrench_sensed_.setZero();
  wrench_mockup_sensed_.setZero();
  for (long s = 0; s < steps; ++s) {
    step(h_);
    tau_sensed_ += (h_ / dt) * tau_transmitted_;  // each step's torque, held over the step
    accumulate_wrench(h_ / dt);
  }
  const double rest = dt - k * h_;
  if (rest > 1e-9 * h_) {
    step(rest);
    tau_sensed_ += (rest / dt) * tau_transmitted_;
    accumulate_wrench(rest / dt);
  }
  t_ += dt;
  mj_kinematics(mj_.model(), mj_.data());  // site pose of the new state (mj_step leaves stages)
  evaluate_servo(h_);  // the torque applied from now on (until the next command)
  sample_measurement();
}

void MujocoTestbed::sample_measurement() {
  const mjData* d = mj_.data();
  sample_.t = t_;
  const double sn = options_.encoder_noise_std, res = options_.encoder_resolution;
  const double st = options_.torque_noise_std;
  for (int i = 0; i < n_; ++i) {
    double th = d->qpos[i];
    if (sn > 0.0) th += sn * normal_(rng_);
    if (res > 0.0) th = res * std::nearbyint(th / res);
    sample_.theta_measured[i] = th;
    double tau = tau_sensed_[i];
    if (st > 0.0) tau += st * normal_(rng_);
    sample_.tau_measured[i] = tau;
  }
  sample_.has_wrench = tool_body_ >= 0;
  sample_.wrench_flange = wrench_sensed_;
  sample_.has_mockup_wrench = contact_ && contact_->moving();
  sample_.wrench_mockup = wrench_mockup_sensed_;
  Matrix3d R_world_site;
  Vector3d r_site_world;
  mj_.site_pose(mj_.ee_site(), R_world_site, r_site_world);
  const Matrix3d& R_wb = model_.R_ine_base;
  sample_.R_base_flange = R_wb.transpose() * R_world_site;
  sample_.r_flange_base = R_wb.transpose() * (r_site_world - model_.r_base_ine);
}

RobotStatus MujocoTestbed::read(RobotState& state) {
  state.t = sample_.t;
  state.theta_measured = sample_.theta_measured;
  state.theta_commanded = theta_cmd_;
  state.tau_measured = sample_.tau_measured;
  state.R_base_flange = sample_.R_base_flange;
  state.r_flange_base = sample_.r_flange_base;
  state.has_wrench = sample_.has_wrench;
  state.wrench_flange = sample_.wrench_flange;
  state.has_mockup_wrench = sample_.has_mockup_wrench;
  state.wrench_mockup = sample_.wrench_mockup;
  return RobotStatus::Ok;
}

RobotStatus MujocoTestbed::reject(const char* fmt, int a, int b) {
  ++events_.rejected_writes;
  set_error(fmt, a, b);
  return RobotStatus::Fault;
}

RobotStatus MujocoTestbed::write(const RobotCommand& command) {
  const VectorJ& w = command.dtheta_desired;
  if (stopped_) return reject("stopped: commands are ignored after stop()");
  if (w.size() != n_)
    return reject("command has %d joint velocities, the robot %d joints", static_cast<int>(w.size()), n_);
  if (!w.allFinite()) {
    ++events_.rejected_writes;
    dtheta_cmd_.setZero();  // hold: the setpoint stops where it is
    servo_valid_ = false;
    set_error("non-finite joint velocity command: holding position");
    return RobotStatus::Fault;
  }
  position_mode_ = false;
  std::uint32_t clipped = 0;
  for (int i = 0; i < n_; ++i) dtheta_cmd_[i] = clip_velocity(i, w[i], clipped);
  events_.velocity_clipped_mask = clipped;
  if (clipped != 0) ++events_.velocity_clipped_writes;
  servo_valid_ = false;
  return RobotStatus::Ok;
}

double MujocoTestbed::clip_velocity(int i, double v, std::uint32_t& clipped) const {
  if (v > velocity_max_[i] || v < -velocity_max_[i]) {
    clipped |= 1u << i;
    return v > 0.0 ? velocity_max_[i] : -velocity_max_[i];
  }
  return v;
}

RobotStatus MujocoTestbed::write_position(const VectorJ& target, double interpolation_time) {
  if (stopped_) return reject("stopped: commands are ignored after stop()");
  if (target.size() != n_)
    return reject("position setpoint has %d joints, the robot %d", static_cast<int>(target.size()), n_);
  if (!target.allFinite() || !std::isfinite(interpolation_time) || !(interpolation_time > 0.0))
    return reject("non-finite position setpoint or interpolation time <= 0: ignored");
  std::uint32_t clipped = 0, held = 0;
  for (int i = 0; i < n_; ++i) {
    const double q = std::clamp(target[i], soft_min_[i], soft_max_[i]);
    if (q != target[i]) held |= 1u << i;
    theta_target_[i] = q;
    dtheta_cmd_[i] = clip_velocity(i, (q - theta_cmd_[i]) / interpolation_time, clipped);
  }
  position_mode_ = true;
  events_.velocity_clipped_mask = clipped;
  if (clipped != 0) ++events_.velocity_clipped_writes;
  if (held != 0) {
    events_.joint_limit_mask = held;
    events_.joint_limit_ever_mask |= held;
  }
  servo_valid_ = false;
  return RobotStatus::Ok;
}

void MujocoTestbed::cartesian_impedance(const VectorJ& th) {
  // The equilibrium: the flange pose of the commanded joints.
  forward_kinematics(model_, data_, theta_cmd_);
  const Matrix3d R_d = data_.ee[0].R_ine_ee;
  const Vector3d r_d = data_.ee[0].r_ee_ine;
  forward_kinematics(model_, data_, th);
  compute_jacobians(data_);
  const Matrix3d& R = data_.ee[0].R_ine_ee;
  Vector6d e;
  e.head<3>() = r_d - data_.ee[0].r_ee_ine;
  const Eigen::AngleAxisd aa(R_d * R.transpose());
  e.tail<3>() = aa.angle() * aa.axis();
  // Lambda = (J M^-1 J^T)^-1, in flange axes for the per-axis damping.
  m_llt_.compute(M_);
  minv_jt_t_ = m_llt_.solve(data_.ee[0].J_m.transpose()).transpose();  // (M^-1 J^T)^T = J M^-1
  Matrix6d lambda_inv = data_.ee[0].J_m * minv_jt_t_.transpose();
  lambda_ldlt_.compute(lambda_inv);
  lambda_ = lambda_ldlt_.solve(Matrix6d::Identity());
  Matrix6d T = Matrix6d::Zero();
  T.topLeftCorner<3, 3>() = R;
  T.bottomRightCorner<3, 3>() = R;
  const Matrix6d lambda_f = T.transpose() * lambda_ * T;
  Vector6d d_f;
  for (int k = 0; k < 6; ++k)
    d_f[k] = 2.0 * imp_.cartesian_damping * std::sqrt(imp_.cartesian_stiffness[k] * std::max(0.0, lambda_f(k, k)));
  const Vector6d e_f = T.transpose() * e;
  const Vector6d v_f = T.transpose() * (data_.ee[0].J_m * accel_ref_);  // commanded minus actual twist
  const Vector6d F = T * (imp_.cartesian_stiffness.cwiseProduct(e_f) + d_f.cwiseProduct(v_f) + wrench_);
  tau_motor_.noalias() = data_.ee[0].J_m.transpose() * F;
  // Null space: joint stiffness and damping towards theta_cmd, projected (N^T = I - J^T Lambda J M^-1).
  for (int i = 0; i < n_; ++i) {
    const double k = imp_.nullspace_stiffness;
    tau0_[i] = k * (theta_cmd_[i] - th[i]) + 2.0 * imp_.nullspace_damping * std::sqrt(k * M_(i, i)) * accel_ref_[i];
  }
  const Vector6d y = lambda_ * (minv_jt_t_ * tau0_);
  tau_motor_ += tau0_;
  tau_motor_.noalias() -= data_.ee[0].J_m.transpose() * y;
}

void MujocoTestbed::set_servo_law(ServoLaw law, const ImpedanceSettings& s) {
  ImpedanceSettings v = s;
  if (v.joint_stiffness.size() == 0) v.joint_stiffness = VectorJ::Constant(n_, kDefaultJointStiffness);
  require(v.joint_stiffness.size() == n_, "joint stiffness has " + std::to_string(v.joint_stiffness.size()) +
                                              " values, the arm " + std::to_string(n_) + " joints");
  require(v.joint_stiffness.allFinite() && (v.joint_stiffness.array() >= 0.0).all(),
          "joint stiffness must be finite and >= 0 N m/rad");
  require(v.cartesian_stiffness.allFinite() && (v.cartesian_stiffness.array() >= 0.0).all(),
          "Cartesian stiffness must be finite and >= 0");
  require(std::isfinite(v.nullspace_stiffness) && v.nullspace_stiffness >= 0.0,
          "null-space stiffness must be >= 0 N m/rad");
  for (double d : {v.joint_damping, v.cartesian_damping, v.nullspace_damping})
    require(d >= 0.0 && d <= 1.0, "damping ratios must lie in 0..1 (Lehr's damping), got " + std::to_string(d));
  law_ = law;
  imp_ = v;
  tau_add_.setZero();
  wrench_.setZero();
  servo_valid_ = false;
}

RobotStatus MujocoTestbed::write_joint_torque(const VectorJ& tau) {
  if (stopped_) return reject("stopped: commands are ignored after stop()");
  if (tau.size() != n_) return reject("additional torque has %d joints, the robot %d", static_cast<int>(tau.size()), n_);
  if (!tau.allFinite()) return reject("non-finite additional joint torque: ignored");
  tau_add_ = tau;
  servo_valid_ = false;
  return RobotStatus::Ok;
}

RobotStatus MujocoTestbed::write_wrench(const Vector6d& w) {
  if (stopped_) return reject("stopped: commands are ignored after stop()");
  if (!w.allFinite()) return reject("non-finite wrench: ignored");
  wrench_ = w;
  servo_valid_ = false;
  return RobotStatus::Ok;
}

void MujocoTestbed::show_target(const Matrix3d& R_base_target, const Vector3d& r_target_base) {
  if (target_mocap_ < 0 || !R_base_target.allFinite() || !r_target_base.allFinite()) return;
  const Matrix3d& R_wb = model_.R_ine_base;
  const Vector3d r = model_.r_base_ine + R_wb * r_target_base;
  mujoco::set_mocap_pose(mj_.data(), target_mocap_, R_wb * R_base_target, r);
}

void MujocoTestbed::move_mockup(const Matrix3d& R, const Vector3d& r, const Vector3d& v, const Vector3d& w) {
  if (!contact_ || !contact_->moving() || !R.allFinite() || !r.allFinite() || !v.allFinite() ||
      !w.allFinite())
    return;
  mockup_R_ = R;
  mockup_r_ = r;
  mockup_v_ = v;
  mockup_w_ = w;
  mockup_t0_ = t_physics_;
  servo_valid_ = false;  // the contact force changes with it
}

void MujocoTestbed::place_mockup() {
  if (!contact_->moving()) return;
  const double dt = t_physics_ - mockup_t0_;
  const double angle = mockup_w_.norm() * dt;
  const Matrix3d R_base_box =
      angle > 0.0 ? Matrix3d(Eigen::AngleAxisd(angle, mockup_w_.normalized()) * mockup_R_) : mockup_R_;
  const Vector3d r_box_base = mockup_r_ + dt * mockup_v_;
  const Matrix3d& R_wb = model_.R_ine_base;
  contact_->place_mockup(mj_.data(), R_wb * R_base_box, model_.r_base_ine + R_wb * r_box_base, R_wb * mockup_v_,
                         R_wb * mockup_w_);
}

void MujocoTestbed::target_pose_world(Matrix3d& R_world_target, Vector3d& r_target_world) const {
  if (target_mocap_ < 0) {
    R_world_target.setIdentity();
    r_target_world.setZero();
    return;
  }
  const mjData* d = mj_.data();
  const double* pos = d->mocap_pos + 3 * target_mocap_;
  const double* quat = d->mocap_quat + 4 * target_mocap_;
  r_target_world = Vector3d(pos[0], pos[1], pos[2]);
  R_world_target = Eigen::Quaterniond(quat[0], quat[1], quat[2], quat[3]).normalized().toRotationMatrix();
}

void MujocoTestbed::stop() {
  tau_add_.setZero();
  wrench_.setZero();
  const mjData* d = mj_.data();
  for (int i = 0; i < n_; ++i) {
    theta_cmd_[i] = std::min(std::max(d->qpos[i], soft_min_[i]), soft_max_[i]);
  }
  dtheta_cmd_.setZero();
  position_mode_ = false;
  stopped_ = true;
  servo_valid_ = false;
}

}  // namespace spacehil
