#include "spacehil/runtime/emulation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "spacehil/dynamics/momentum.hpp"
#include "spacehil/dynamics/rigid_body_dynamics.hpp"
#include "spacehil/kinematics/kinematics.hpp"
#include "spacehil/model/rotations.hpp"
#include "spacehil/runtime/external_torque.hpp"

namespace spacehil {
FixedBaseModel emulation_ground_model(const Scenario& sc) {
  FixedBaseModel m;
  m.arm = sc.emulation.compensation_model.arm.n > 0 ? sc.emulation.compensation_model.arm : sc.system.arm;
  m.R_ine_base = sc.testbed.R_world_base;
  m.gravity_ine = sc.testbed.gravity_world;
  return m;
}

namespace {

std::size_t slot(std::int64_t k) {
  constexpr std::int64_t n = kMaxEmulationDelayCycles + 2;
  return static_cast<std::size_t>(((k % n) + n) % n);
}

// A stop for an input the options need and the robot does not report: the option that asks
// for it and what the robot lacks (nullptr for the other limits).
struct MissingInput {
  const char* option;
  const char* lacking;
};
const MissingInput* missing_input(EmulationLimit limit) {
  static constexpr MissingInput wrench{"emulation.external_torque is wrist_wrench", "wrist force/torque sensor"};
  static constexpr MissingInput external{"emulation.external_torque is fri", "external joint torque"};
  static constexpr MissingInput mount{"testbed.mockup.motion.reactive is true",
                                      "force/torque sensor at the mock-up's mount"};
  switch (limit) {
    case EmulationLimit::NoWrench: return &wrench;
    case EmulationLimit::NoExternalTorque: return &external;
    case EmulationLimit::NoMockupWrench: return &mount;
    default: return nullptr;
  }
}

}  // namespace

const char* to_string(EmulationLimit limit) {
  switch (limit) {
    case EmulationLimit::None: return "none";
    case EmulationLimit::ExternalTorque: return "external joint torque";
    case EmulationLimit::Velocity: return "joint velocity";
    case EmulationLimit::Position: return "joint position";
    case EmulationLimit::Workspace: return "workspace";
    case EmulationLimit::NonFinite: return "non-finite state";
    case EmulationLimit::NoWrench: return "no wrist wrench";
    case EmulationLimit::NoExternalTorque: return "no external joint torque";
    case EmulationLimit::NoMockupWrench: return "no mock-up wrench";
  }
  return "?";
}

Emulation::Emulation(const Scenario& sc, double period)
    : sc_(sc), opt_(sc.emulation), period_(period), dyn_(sc.system),
      integ_(sc.emulation.integrator), ground_(emulation_ground_model(sc)), ground_data_(ground_),
      data_(sc.system), mockup_(sc, period),
      predictor_(ground_, sc.controller.task_ee[0], sc.emulation, period) {
  const int n = sc.system.arm.n;
  satellite_reaction_ = opt_.satellite_reaction == SatelliteReaction::On ||
                        (opt_.satellite_reaction == SatelliteReaction::Auto && mockup_.enabled());
  torque_max_.resize(n);
  velocity_max_.resize(n);
  for (int i = 0; i < n; ++i) {
    torque_max_[i] = opt_.torque_limit_fraction * sc.system.arm.links[i].limits.torque_max;
    velocity_max_[i] = opt_.velocity_limit_fraction * sc.system.arm.links[i].limits.velocity_max;
  }
  for (auto* ring : {&tau_ring_, &theta_ring_})
    for (VectorJ& v : *ring) v.setZero(n);
  for (VectorJ& v : theta_meas_) v.setZero(n);
  for (VectorJ& v : tau_meas_) v.setZero(n);
  for (VectorJ* v : {&tau_ext_filtered_, &cyc_.tau_ext, &cyc_.tau_ext_applied, &cyc_.tau_space, &cyc_.tau_pc,
                     &cyc_.dtheta_emulated, &cyc_.theta_emulated, &setpoint_, &theta_robot_prev_, &dtheta_before_,
                     &tau_total_, &theta_})
    v->setZero(n);
  q_v_.setZero(6 + n);
  dyn_.tau_m.setZero(n);
  reset(sc.satellite_initial, sc.theta_initial.size() == n ? sc.theta_initial : VectorJ(VectorJ::Zero(n)));
}

void Emulation::reset(const SatellitePose& pose, const VectorJ& theta) {
  const int n = sc_.system.arm.n;
  pose_ = pose;
  theta_ = theta;
  q_v_.setZero(6 + n);
  if (opt_.dtheta_initial.size() == n) {
    // Zero momentum: the satellite moves as eq. 7 says for these joint rates.
    compute_model_plant(sc_.system, data_, pose_, theta_);
    q_v_.head<6>() = satellite_velocity(data_, opt_.dtheta_initial);
    q_v_.tail(n) = opt_.dtheta_initial;
  }
  pack_floating_state(pose_, theta_, q_v_, x_);
  for (auto* ring : {&tau_ring_, &theta_ring_})
    for (VectorJ& v : *ring) v.setZero(n);
  for (VectorJ& v : theta_ring_) v = theta_;
  for (Vector6d& w : mockup_wrench_ring_) w.setZero();
  tau_ext_filtered_.setZero(n);
  k_ = 0;
  setpoint_ = theta_;
  theta_robot_prev_ = theta_;
  cyc_ = EmulationCycle{};
  for (VectorJ* v : {&cyc_.tau_ext, &cyc_.tau_ext_applied, &cyc_.tau_space, &cyc_.tau_pc})
    v->setZero(n);
  limit_ = EmulationLimit::None;
  limit_joint_ = -1;
  saturated_ = 0;
  work_environment_ = work_model_ = work_space_ = dissipated_pc_ = written_off_ = work_satellite_ = 0.0;
  mockup_.reset();
  predictor_.reset();
  evaluate_state();
  cyc_.kinetic_energy = kinetic_energy_;
  cyc_.momentum = momentum_;
  cyc_.dtheta_emulated = q_v_.tail(n);
  cyc_.theta_emulated = theta_;
}

void Emulation::evaluate_state() {
  const int n = sc_.system.arm.n;
  unpack_floating_state(x_, n, pose_, theta_, q_v_);
  compute_model_plant(sc_.system, data_, pose_, theta_);
  kinetic_energy_ = spacehil::kinetic_energy(sc_.system, data_, q_v_);
  // Eq. 6 about the satellite CoM, then about the inertial origin.
  const Vector6d h = spacehil::momentum(data_, q_v_);
  momentum_.head<3>() = h.head<3>();
  momentum_.tail<3>() = h.tail<3>() + pose_.r_s_ine.cross(h.head<3>());
}

bool space_controller_torque(const EmulationOptions& o, const Data& d, int ee,
                             const EndEffectorTarget& target, const VectorJ& dtheta,
                             const VectorJ& torque_max, VectorJ& tau) {
  const int n = static_cast<int>(dtheta.size());
  if (o.controller == EmulationController::Passive) {
    tau.setZero(n);
    return false;
  }
  const EndEffectorState& e = d.ee[ee];
  Vector6d err;
  err.head<3>() = target.r_ee_des_ine - e.r_ee_ine;
  err.tail<3>() = rotation_vector(target.R_ine_ee_des * e.R_ine_ee.transpose());
  const Vector6d twist = e.J_d * dtheta;  // zero momentum: the whole end-effector twist
  Vector6d wrench;
  wrench.head<3>() = o.K_position * err.head<3>() - o.D_position * twist.head<3>();
  wrench.tail<3>() = o.K_orientation * err.tail<3>() - o.D_orientation * twist.tail<3>();
  tau.noalias() = e.J_d.transpose() * wrench;
  tau -= o.joint_damping * dtheta;
  bool saturated = false;
  for (int i = 0; i < n; ++i) {
    const double c = std::clamp(tau[i], -torque_max[i], torque_max[i]);
    saturated = saturated || c != tau[i];
    tau[i] = c;
  }
  return saturated;
}

void Emulation::space_controller(const EndEffectorTarget& target) {
  const int n = sc_.system.arm.n;
  const VectorJ dtheta = q_v_.tail(n);
  if (space_controller_torque(opt_, data_, sc_.controller.task_ee[0], target, dtheta, torque_max_,
                              cyc_.tau_space))
    ++saturated_;
}

void Emulation::external_torque(const RobotState& robot) {
  const int n = sc_.system.arm.n;
  const auto k = static_cast<std::size_t>(k_);
  theta_meas_[k % 3] = robot.theta_measured;
  t_meas_[k % 3] = robot.t;
  tau_meas_[k % 2] = robot.tau_measured;
  if (opt_.external == ExternalTorqueSource::None) {
    cyc_.tau_ext.setZero(n);
    return;
  }
  if (opt_.external == ExternalTorqueSource::Robot) {
    // The robot's own estimate (FRI's externalTorque), of the last period like its sensors.
    // Without it a zero would emulate free space while something may push the arm: stop.
    if (robot.tau_external.size() != n) {
      limit_ = EmulationLimit::NoExternalTorque;
      cyc_.tau_ext.setZero(n);
      return;
    }
    cyc_.tau_ext = robot.tau_external;
  } else if (opt_.external == ExternalTorqueSource::WristWrench) {
    if (!robot.has_wrench) {
      limit_ = EmulationLimit::NoWrench;
      cyc_.tau_ext.setZero(n);
      return;
    }
    external_torque_wrench(ground_, ground_data_, robot.theta_measured, robot.wrench_flange,
                           sc_.controller.task_ee[0], cyc_.tau_ext);
  } else if (opt_.compensation == GravityCompensation::Gravity) {
    external_torque_gravity(ground_, ground_data_, robot.theta_measured, robot.tau_measured, cyc_.tau_ext);
  } else if (k < 2) {
    cyc_.tau_ext.setZero(n);  // no motion measured yet
  } else {
    // On the robot's time stamps: over FRI a sample can come two periods after the previous
    // one (the client answered late and skipped a message), and a second difference over the
    // wrong interval is a spurious acceleration (seen: 320 N m on joint 2 at 0.1 rad/s). Even
    // on the right interval the skipped period's torque sample is lost, while the robot's servo
    // braked in it (its setpoint stopped): 100 N m of error seen. So across a gap the last
    // estimate is held (twice: the gap is in both differences).
    double h0 = t_meas_[(k - 1) % 3] - t_meas_[(k - 2) % 3], h1 = t_meas_[k % 3] - t_meas_[(k - 1) % 3];
    if (!(h0 > 0.0) || !(h1 > 0.0)) h0 = h1 = period_;
    if (h0 > 1.5 * period_ || h1 > 1.5 * period_) return;  // cyc_.tau_ext keeps the last estimate
    external_torque_dynamics(ground_, ground_data_, theta_meas_[(k - 2) % 3], theta_meas_[(k - 1) % 3],
                             theta_meas_[k % 3], tau_meas_[(k - 1) % 2], tau_meas_[k % 2], h0, h1,
                             cyc_.tau_ext);
  }
  if (opt_.external_cutoff_hz > 0.0) {
    const double tau_f = 1.0 / (2.0 * std::numbers::pi * opt_.external_cutoff_hz);
    tau_ext_filtered_ += (period_ / (tau_f + period_)) * (cyc_.tau_ext - tau_ext_filtered_);
    cyc_.tau_ext = tau_ext_filtered_;
  }
}

bool Emulation::check_limits() {
  const Arm& arm = sc_.system.arm;
  limit_joint_ = -1;
  if (!x_.allFinite()) {
    limit_ = EmulationLimit::NonFinite;
    return false;
  }
  for (int i = 0; i < arm.n; ++i) {
    const JointLimits& l = arm.links[i].limits;
    auto hit = [&](EmulationLimit what, double value, double bound) {
      limit_ = what;
      limit_joint_ = i;
      limit_value_ = value;
      limit_bound_ = bound;
      return false;
    };
    if (std::fabs(cyc_.tau_ext[i]) > torque_max_[i])
      return hit(EmulationLimit::ExternalTorque, cyc_.tau_ext[i], torque_max_[i]);
    if (std::fabs(q_v_[6 + i]) > velocity_max_[i])
      return hit(EmulationLimit::Velocity, q_v_[6 + i], velocity_max_[i]);
    if (theta_[i] < l.position_min) return hit(EmulationLimit::Position, theta_[i], l.position_min);
    if (theta_[i] > l.position_max) return hit(EmulationLimit::Position, theta_[i], l.position_max);
  }
  if (std::isfinite(opt_.workspace_radius)) {
    forward_kinematics(ground_, ground_data_, theta_);
    const double r = ground_data_.ee[sc_.controller.task_ee[0]].r_ee_ine.norm();
    if (r > opt_.workspace_radius) {
      limit_ = EmulationLimit::Workspace;
      limit_value_ = r;
      limit_bound_ = opt_.workspace_radius;
      return false;
    }
  }
  return true;
}

bool Emulation::step(const RobotState& robot, const EndEffectorTarget& target,
                     ControllerOutput& ctrl) {
  const int n = sc_.system.arm.n;
  const auto k = static_cast<std::int64_t>(k_);
  // 1. External torque, the environment's work through the robot over the last period.
  external_torque(robot);
  if (missing_input(limit_) != nullptr) return false;
  // A reactive target moves under the wrench at its mount: without it the target would be
  // emulated as if nothing touched it while the arm pushes it.
  if (mockup_.reactive()) {
    if (!robot.has_mockup_wrench) {
      limit_ = EmulationLimit::NoMockupWrench;
      return false;
    }
    cyc_.wrench_mockup = robot.wrench_mockup;
    mockup_wrench_ring_[slot(k)] = robot.wrench_mockup;
    cyc_.wrench_mockup_applied =
        k >= opt_.sensing_delay_cycles ? mockup_wrench_ring_[slot(k - opt_.sensing_delay_cycles)] : Vector6d::Zero();
  }
  // The estimate of the Dynamics compensation is of t_{k-1}: its work over [t_{k-3/2},
  // t_{k-1/2}], half of the central difference; the Gravity one and the wrist wrench are of
  // the last period.
  const bool lagged = opt_.external == ExternalTorqueSource::Sensors &&
                      opt_.compensation == GravityCompensation::Dynamics;
  if (lagged && k >= 2)
    work_environment_ += cyc_.tau_ext.dot(0.5 * (robot.theta_measured -
                                                 theta_meas_[static_cast<std::size_t>(k - 2) % 3]));
  else if (!lagged && k > 0)
    work_environment_ += cyc_.tau_ext.dot(robot.theta_measured - theta_robot_prev_);
  theta_robot_prev_ = robot.theta_measured;
  tau_ring_[slot(k)] = cyc_.tau_ext;
  // The moving mock-up, where the robot is to see it (the state at t_k, command-delayed).
  mockup_.step(pose_, q_v_.head<6>(), cyc_.wrench_mockup_applied);
  // The robot's joints the estimate is of (Dynamics: t_{k-1}), and the mock-up it saw then, for
  // the predictor.
  const std::int64_t k_est = opt_.compensation == GravityCompensation::Dynamics && k > 0 ? k - 1 : k;
  if (predictor_.enabled())
    predictor_.record(k_, theta_meas_[static_cast<std::size_t>(k_est % 3)], cyc_.tau_ext,
                      mockup_.enabled() ? &mockup_.seen_by_robot(static_cast<std::uint64_t>(k_est)) : nullptr);
  if (k >= opt_.sensing_delay_cycles) {
    cyc_.tau_ext_applied = tau_ring_[slot(k - opt_.sensing_delay_cycles)];
    predictor_.predict(static_cast<std::uint64_t>(k - opt_.sensing_delay_cycles), theta_, cyc_.tau_ext_applied,
                       mockup_.enabled() ? &mockup_.at(k_) : nullptr);
  } else {
    cyc_.tau_ext_applied.setZero(n);
  }
  // 2. The space manipulator's own torque.
  space_controller(target);
  if (!check_limits()) return false;

  dtheta_before_ = q_v_.tail(n);
  // The log shows the state at this measurement instant, before the step.
  cyc_.dtheta_emulated = dtheta_before_;
  cyc_.theta_emulated = theta_;
  cyc_.kinetic_energy = kinetic_energy_;
  cyc_.momentum = momentum_;
  cyc_.work_environment = work_environment_;
  cyc_.work_model = work_model_;
  cyc_.work_space = work_space_;
  cyc_.dissipated_pc = dissipated_pc_;
  // Passivity observer of the port: energy in from the environment, minus energy into the
  // model, plus what the passivity controller took out. Negative: the network between the two
  // (delays, sampling, the robot's servo) generated energy.
  cyc_.observer = work_environment_ - work_model_ + dissipated_pc_ + written_off_;
  cyc_.tau_pc.setZero(n);
  cyc_.alpha_pc = 0.0;

  const Vector6d v_sat_before = q_v_.head<6>();
  cyc_.work_satellite = work_satellite_;

  // 3. Eq. 4 over the period under the held torques; a force on the satellite only from a
  // partner outside the servicer.
  tau_total_ = cyc_.tau_space + cyc_.tau_ext_applied;
  dyn_.tau_m = tau_total_;
  const int ee = sc_.controller.task_ee[0];
  cyc_.wrench_satellite =
      satellite_reaction_ ? satellite_wrench(end_effector_wrench(data_.ee[ee].J_m, cyc_.tau_ext_applied),
                                             data_.ee[ee].r_ee_ine, pose_.r_s_ine)
                          : Vector6d::Zero();
  dyn_.wrench_s = cyc_.wrench_satellite;
  const VectorJ theta_before = theta_;
  const double h = period_ / std::max(1, opt_.substeps);
  const IntegrationResult r = integ_.integrate(dyn_, 0.0, period_, x_, h, NormalizeAttitude{});
  if (!r.ok()) {
    limit_ = EmulationLimit::NonFinite;
    return false;
  }
  evaluate_state();
  // Held torques: the work of each is exactly torque . (theta_end - theta_start).
  const VectorJ dth = theta_ - theta_before;
  work_model_ += cyc_.tau_ext_applied.dot(dth);
  work_space_ += cyc_.tau_space.dot(dth);
  // The wrench is held, the satellite's velocity is not: the trapezoid (second order).
  work_satellite_ += cyc_.wrench_satellite.dot(0.5 * (v_sat_before + q_v_.head<6>())) * period_;

  // Passivity controller (Hannaford & Ryu 2002): when the observer, with this step's inflow,
  // is negative, a damper dissipates exactly that energy. Here the damper acts through the
  // inertia, tau_pc = -beta M q_v (mass-proportional, Rayleigh), integrated exactly over the
  // step: q_v <- exp(-beta T) q_v. So it is stable for any beta (a damper on the joints alone,
  // held explicitly, is not on the light wrist of the free-floating arm) and keeps the
  // momentum, which is zero in an emulation (no force on the satellite, eq. 7 at the start).
  // A deficit beyond the kinetic energy the model holds is written off once that energy is
  // removed: it has left the model (into the environment's damping or the robot), and keeping
  // it would freeze the emulated arm for good.
  const double w = work_environment_ - work_model_ + dissipated_pc_ + written_off_;
  if (opt_.passivity == PassivityMode::ObserverController && w < 0.0 && kinetic_energy_ > 0.0) {
    const double removed = std::min(-w, kinetic_energy_);
    written_off_ += -w - removed;
    const double scale = std::sqrt((kinetic_energy_ - removed) / kinetic_energy_);
    cyc_.alpha_pc = scale > 0.0 ? -std::log(scale) / period_ : std::numeric_limits<double>::infinity();
    x_.segment(floating_index::velocity(n), 6 + n) *= scale;
    evaluate_state();
    // The joint torque that would have done it over the period (for the log).
    crba(sc_.system, data_, pose_, theta_);
    if (scale > 0.0) {
      const VectorV dq = q_v_ - q_v_ / scale;
      cyc_.tau_pc = (data_.M.bottomRows(n) * dq) / period_;
    }
    dissipated_pc_ += removed;
  }

  // 4. The robot's next setpoint: the emulated joints of d_c cycles ago.
  const std::size_t s_new = slot(k + 1);
  theta_ring_[s_new] = theta_;
  const VectorJ& target_theta =
      theta_ring_[slot(std::max<std::int64_t>(0, k + 1 - opt_.command_delay_cycles))];
  const double kc = 2.0 * std::numbers::pi * opt_.setpoint_correction_hz;
  ctrl.dtheta_desired = (target_theta - setpoint_) / period_;
  if (robot.theta_commanded.size() == n)
    ctrl.dtheta_desired += kc * (setpoint_ - robot.theta_commanded);
  setpoint_ = target_theta;
  ctrl.valid = ctrl.dtheta_desired.allFinite();
  ctrl.velocity_limited = false;
  ctrl.joint_limit_active = false;
  ++k_;
  return check_limits();
}

std::string Emulation::limit_message(double t) const {
  char buf[256];
  const double deg = 180.0 / std::numbers::pi;
  if (const MissingInput* m = missing_input(limit_)) {
    std::snprintf(buf, sizeof buf, "emulation stopped at t = %.3f s: %s, but the robot reports no %s (robot stopped)",
                  t, m->option, m->lacking);
    return buf;
  }
  switch (limit_) {
    case EmulationLimit::None: return {};
    case EmulationLimit::NonFinite:
      std::snprintf(buf, sizeof buf, "emulation stopped at t = %.3f s: the emulated state became non-finite", t);
      break;
    case EmulationLimit::NoWrench:
    case EmulationLimit::NoExternalTorque:
    case EmulationLimit::NoMockupWrench: break;  // above
    case EmulationLimit::ExternalTorque:
      std::snprintf(buf, sizeof buf,
                    "emulation stopped at t = %.3f s: external torque on joint %d is %.1f N m, "
                    "beyond the limit %.1f N m (robot stopped)",
                    t, limit_joint_ + 1, limit_value_, limit_bound_);
      break;
    case EmulationLimit::Velocity:
      std::snprintf(buf, sizeof buf,
                    "emulation stopped at t = %.3f s: emulated joint %d would move at %.1f deg/s, "
                    "beyond the limit %.1f deg/s (robot stopped)",
                    t, limit_joint_ + 1, limit_value_ * deg, limit_bound_ * deg);
      break;
    case EmulationLimit::Position:
      std::snprintf(buf, sizeof buf,
                    "emulation stopped at t = %.3f s: emulated joint %d would reach %.1f deg, "
                    "beyond its limit %.1f deg (robot stopped)",
                    t, limit_joint_ + 1, limit_value_ * deg, limit_bound_ * deg);
      break;
    case EmulationLimit::Workspace:
      std::snprintf(buf, sizeof buf,
                    "emulation stopped at t = %.3f s: the emulated end effector would be %.3f m "
                    "from the robot base, beyond emulation.workspace_radius_m = %.3f m (robot stopped)",
                    t, limit_value_, limit_bound_);
      break;
  }
  return buf;
}

}  // namespace spacehil
