#include "spacehil/runtime/capture.hpp"

#include <algorithm>
#include <cmath>

#include "spacehil/dynamics/momentum.hpp"
#include "spacehil/dynamics/rigid_body_dynamics.hpp"
#include "spacehil/kinematics/kinematics.hpp"
#include "spacehil/model/rotations.hpp"

namespace spacehil {
namespace {

double rotation_angle(const Matrix3d& R) {
  return std::acos(std::clamp(0.5 * (R.trace() - 1.0), -1.0, 1.0));
}

FreeBody make_body(const TargetOptions& o) {
  FreeBodyParameters p;
  p.mass = o.mass;
  p.I_com_body = o.I_com_body;
  p.max_step = o.max_step;
  FreeBodyState s;
  s.r_ine = o.r_ine;
  s.v_ine = o.v_ine;
  s.q_ine_body = Eigen::Quaterniond(o.R_ine_body).normalized();
  s.omega_body = o.omega_body;
  return FreeBody(p, s);
}

}  // namespace

const char* to_string(CapturePhase p) {
  switch (p) {
    case CapturePhase::Off: return "off";
    case CapturePhase::Approach: return "approach";
    case CapturePhase::Synchronise: return "synchronise";
    case CapturePhase::FinalApproach: return "final_approach";
    case CapturePhase::Grasp: return "grasp";
    case CapturePhase::Detumble: return "detumble";
    case CapturePhase::Done: return "done";
    case CapturePhase::Retreat: return "retreat";
    case CapturePhase::Aborted: return "aborted";
  }
  return "unknown";
}

const char* to_string(CaptureAbort r) {
  switch (r) {
    case CaptureAbort::None: return "none";
    case CaptureAbort::Timeout: return "timeout before the grasp";
    case CaptureAbort::LostTracking: return "lost tracking of the fixture";
    case CaptureAbort::Limits: return "velocity or joint limits engaged too long";
    case CaptureAbort::GraspRejected: return "the model plant rejected the grasp";
  }
  return "unknown";
}

void target_in_base(const Satellite& satellite, const SatellitePose& sat, const Vector3d& r_t_ine,
                    const Matrix3d& R_ine_t, Matrix3d& R_base_t, Vector3d& r_t_base) {
  const Matrix3d R_ine_base = sat.R_ine_sat * satellite.R_sat_base;
  const Vector3d r_base_ine = sat.r_s_ine + sat.R_ine_sat * satellite.r_q_sat;
  R_base_t.noalias() = R_ine_base.transpose() * R_ine_t;
  r_t_base.noalias() = R_ine_base.transpose() * (r_t_ine - r_base_ine);
}

CaptureManoeuvre::CaptureManoeuvre(const Scenario& sc, double period, double command_delay)
    : sc_(sc), opt_(sc.target_body), co_(sc.capture), ee_(sc.controller.task_ee[0]),
      period_(period), data_(sc.system) {
  horizon_ = !co_.predict ? 0.0 : co_.prediction >= 0.0 ? co_.prediction : 0.5 * period + command_delay;
  out_.enabled = opt_.enabled;
  const int n = sc.system.arm.n;
  theta_ = sc.theta_initial;
  for (VectorJ* v : {&tau_, &tau_rest_, &ddtheta_, &dtheta_stop_}) v->setZero(n);
}

void CaptureManoeuvre::reset(const SatellitePose& sat0) {
  body_ = make_body(opt_);
  predicted_ = body_;
  R_sat0_ = sat0.R_ine_sat;
  phase_ = opt_.enabled ? CapturePhase::Approach : CapturePhase::Off;
  reason_ = CaptureAbort::None;
  t_phase_ = t_ = t_in_tolerance_ = t_limited_ = 0.0;
  standoff_ = co_.standoff;
  sum_sq_error_ = 0.0;
  n_tracked_ = 0;
  for (Payload& p : data_.payload) p.attached = false;
  cyc_ = CaptureCycle{};
  out_ = CaptureOutcome{};
  out_.enabled = opt_.enabled;
}

void CaptureManoeuvre::fixture_at(const FreeBody& body, Vector3d& r_f, Matrix3d& R_f,
                                  Vector3d& v_t, Vector3d& w_t, Vector3d& r_t) const {
  const Matrix3d R_t = body.R_ine_body();
  r_t = body.state().r_ine;
  v_t = body.state().v_ine;
  w_t = body.omega_ine();
  r_f = r_t + R_t * opt_.r_body_fixture;
  R_f = R_t * opt_.R_body_fixture;
}

void CaptureManoeuvre::enter(CapturePhase p, double t) {
  phase_ = p;
  t_phase_ = t;
}

void CaptureManoeuvre::abort(CaptureAbort reason, double t) {
  reason_ = reason;
  enter(CapturePhase::Retreat, t);
}

// Servicer + target momentum and energy from an evaluation of eq. 6 of our own at the plant's
// state (not the plant's conserved values): the log shows conservation, it does not assume it.
void CaptureManoeuvre::account(const ModelPlant& plant) {
  const ModelPlantOutput& po = plant.output();
  const int n = sc_.system.arm.n;
  forward_kinematics(sc_.system, data_, po.satellite, theta_);
  compute_momentum_matrices(sc_.system, data_);
  VectorV qv(6 + n);
  qv << po.v_s_ine, po.omega_s_ine, plant.joint_rates();
  Vector6d h = momentum(data_, qv);
  h.tail<3>() += po.satellite.r_s_ine.cross(h.head<3>());
  double T = kinetic_energy(sc_.system, data_, qv);
  if (!out_.grasped) {
    h.head<3>() += body_.P_ine();
    h.tail<3>() += body_.L_ine();
    T += body_.kinetic_energy();
  }
  cyc_.momentum = h;
  cyc_.kinetic_energy = T;
}

bool CaptureManoeuvre::before_control(double t, const VectorJ& theta, ModelPlant& plant,
                                      EndEffectorTarget& target, Vector6d& twist_ff,
                                      EndEffectorPoseOverride& ee_predicted) {
  if (phase_ == CapturePhase::Off) return true;
  const double dt = std::max(0.0, t - t_);
  t_ = t;
  theta_ = theta;
  const ModelPlantOutput& po = plant.output();
  out_.attitude_excursion =
      std::max(out_.attitude_excursion, rotation_angle(po.satellite.R_ine_sat * R_sat0_.transpose()));
  const EndEffectorState& e = po.ee[static_cast<std::size_t>(ee_)];
  Vector6d ee_twist;
  ee_twist.noalias() = e.J_d * plant.joint_rates();
  ee_twist += po.ee_twist_drift_ine[static_cast<std::size_t>(ee_)];

  // The target now: free, or riding on the end effector since the grasp.
  Vector3d r_f, v_t, w_t, r_t;
  Matrix3d R_f;
  if (!out_.grasped) {
    body_.advance(t - body_.state().t);
    fixture_at(body_, r_f, R_f, v_t, w_t, r_t);
    cyc_.target = body_.state();
  } else {
    const Matrix3d R_t = e.R_ine_ee * R_ee_body_;
    r_t = e.r_ee_ine + e.R_ine_ee * r_rel_ee_;
    w_t = ee_twist.tail<3>();
    v_t = ee_twist.head<3>() + w_t.cross(r_t - e.r_ee_ine);
    r_f = r_t + R_t * opt_.r_body_fixture;
    R_f = R_t * opt_.R_body_fixture;
    cyc_.target.r_ine = r_t;
    cyc_.target.v_ine = v_t;
    cyc_.target.q_ine_body = Eigen::Quaterniond(R_t);
    cyc_.target.omega_body = R_t.transpose() * w_t;
    cyc_.target.t = t;
  }
  cyc_.omega_target_ine = w_t;
  cyc_.r_fixture_ine = r_f;
  cyc_.R_ine_fixture = R_f;
  cyc_.pose_error.head<3>() = r_f - e.r_ee_ine;
  cyc_.pose_error.tail<3>() = rotation_vector(R_f * e.R_ine_ee.transpose());
  cyc_.twist_error.head<3>() = v_t + w_t.cross(e.r_ee_ine - r_t) - ee_twist.head<3>();
  cyc_.twist_error.tail<3>() = w_t - ee_twist.tail<3>();
  account(plant);

  const bool tracking = phase_ == CapturePhase::Approach ||
                        phase_ == CapturePhase::Synchronise ||
                        phase_ == CapturePhase::FinalApproach;
  if (tracking) {
    // Error to the stand-off pose now (not the predicted one): what the tolerances judge.
    const Vector3d z_f = R_f.col(2);
    const double e_pos = (r_f - standoff_ * z_f - e.r_ee_ine).norm();
    const double e_rot = cyc_.pose_error.tail<3>().norm();
    const bool in_sync = e_pos <= co_.sync_position_tolerance &&
                         e_rot <= co_.sync_orientation_tolerance;
    if (phase_ != CapturePhase::Approach) {
      out_.max_tracking_error = std::max(out_.max_tracking_error, e_pos);
      sum_sq_error_ += e_pos * e_pos;
      ++n_tracked_;
    }
    if (t > co_.timeout) {
      abort(CaptureAbort::Timeout, t);
    } else if (phase_ != CapturePhase::Approach &&
               (e_pos > co_.lost_position || e_rot > co_.lost_orientation)) {
      abort(CaptureAbort::LostTracking, t);
    } else if (t_limited_ > co_.limit_time) {
      abort(CaptureAbort::Limits, t);
    } else if (phase_ == CapturePhase::Approach) {
      if (in_sync) enter(CapturePhase::Synchronise, t);
    } else if (phase_ == CapturePhase::Synchronise) {
      if (!in_sync) enter(CapturePhase::Approach, t);
      else if (t - t_phase_ >= co_.sync_time) enter(CapturePhase::FinalApproach, t);
    } else {
      standoff_ = std::max(0.0, standoff_ - co_.approach_speed * dt);
      const bool grasp_ok =
          standoff_ == 0.0 && cyc_.pose_error.head<3>().norm() <= co_.grasp_position_tolerance &&
          e_rot <= co_.grasp_orientation_tolerance &&
          cyc_.twist_error.head<3>().norm() <= co_.grasp_velocity_tolerance &&
          cyc_.twist_error.tail<3>().norm() <= co_.grasp_rate_tolerance;
      if (grasp_ok) {
        out_.momentum_before = cyc_.momentum;
        out_.energy_before = cyc_.kinetic_energy;
        const Matrix3d R_t = body_.R_ine_body();
        if (!plant.capture(ee_, opt_.mass, r_t, R_t, opt_.I_com_body, body_.P_ine(),
                           body_.L_ine())) {
          abort(CaptureAbort::GraspRejected, t);
        } else {
          out_.grasped = true;
          out_.time_to_grasp = t;
          r_rel_ee_ = e.R_ine_ee.transpose() * (r_t - e.r_ee_ine);
          R_ee_body_ = e.R_ine_ee.transpose() * R_t;
          Payload& p = data_.payload[static_cast<std::size_t>(ee_)];
          p.attached = true;
          p.inertia.mass = opt_.mass;
          p.inertia.com_F = r_rel_ee_;
          p.inertia.I_com_F = R_ee_body_ * opt_.I_com_body * R_ee_body_.transpose();
          account(plant);
          out_.momentum_after = cyc_.momentum;
          out_.energy_after = cyc_.kinetic_energy;
          enter(CapturePhase::Grasp, t);
        }
      }
    }
  } else if (phase_ == CapturePhase::Grasp) {
    enter(CapturePhase::Detumble, t);
  } else if (phase_ == CapturePhase::Detumble || phase_ == CapturePhase::Retreat) {
    if (last_command_norm_ == 0.0 && plant.joint_rates().norm() < 1e-3) {
      if (phase_ == CapturePhase::Detumble) out_.time_to_done = t;
      enter(phase_ == CapturePhase::Detumble ? CapturePhase::Done : CapturePhase::Aborted, t);
    }
  }
  cyc_.phase = phase_;
  cyc_.standoff = standoff_;
  const bool track_now = phase_ == CapturePhase::Approach ||
                         phase_ == CapturePhase::Synchronise ||
                         phase_ == CapturePhase::FinalApproach;
  if (!track_now) return false;

  // The desired pose and feed-forward: the stand-off point's, predicted over the loop's delay.
  Vector3d rp_f = r_f, vp_t = v_t, wp_t = w_t, rp_t = r_t;
  Matrix3d Rp_f = R_f;
  double d = standoff_;
  const bool closing = phase_ == CapturePhase::FinalApproach;
  ee_predicted.ee = ee_;
  ee_predicted.r_ee_ine = e.r_ee_ine;
  ee_predicted.R_ine_ee = e.R_ine_ee;
  if (horizon_ > 0.0) {
    ee_predicted.r_ee_ine += horizon_ * ee_twist.head<3>();
    const Vector3d dphi = horizon_ * ee_twist.tail<3>();
    const double a = dphi.norm();
    if (a > 0.0) ee_predicted.R_ine_ee = Eigen::AngleAxisd(a, dphi / a).toRotationMatrix() * e.R_ine_ee;
    predicted_ = body_;
    predicted_.advance(horizon_);
    fixture_at(predicted_, rp_f, Rp_f, vp_t, wp_t, rp_t);
    if (closing) d = std::max(0.0, d - co_.approach_speed * horizon_);
  }
  const Vector3d z_f = Rp_f.col(2);
  target.r_ee_des_ine = rp_f - d * z_f;
  target.R_ine_ee_des = Rp_f;
  twist_ff.head<3>() = vp_t + wp_t.cross(target.r_ee_des_ine - rp_t);
  if (closing && d > 0.0) twist_ff.head<3>() += co_.approach_speed * z_f;
  twist_ff.tail<3>() = wp_t;
  return true;
}

void CaptureManoeuvre::after_control(const ControllerOutput& ctrl, double dt) {
  if (ctrl.velocity_limited || ctrl.joint_limit_active) t_limited_ += dt;
  else t_limited_ = 0.0;
  last_command_norm_ = ctrl.dtheta_desired.norm();
}

const VectorJ& CaptureManoeuvre::joint_torques(const ModelPlant& plant, const VectorJ& ddtheta) {
  const ModelPlantOutput& po = plant.output();
  VectorV qv(6 + sc_.system.arm.n);
  qv << po.v_s_ine, po.omega_s_ine, plant.joint_rates();
  Vector6d a_s;
  free_floating_joint_torques(sc_.system, data_, po.satellite, theta_, qv, ddtheta, a_s, tau_);
  return tau_;
}

void CaptureManoeuvre::stop_command(double dt, const ModelPlant& plant, ControllerOutput& ctrl) {
  const double step = co_.joint_deceleration * dt;
  const int n = static_cast<int>(ctrl.dtheta_desired.size());
  for (int i = 0; i < n; ++i) {
    const double v = ctrl.dtheta_desired[i];
    dtheta_stop_[i] = v - std::clamp(v, -step, step);
  }
  // The grasp's own cycle already stops with the target on (the plant has it).
  const bool detumbling = phase_ == CapturePhase::Grasp || phase_ == CapturePhase::Detumble;
  if (out_.grasped && detumbling && dt > 0.0) {
    // Torques are affine in the joint accelerations: tau(s) = tau_rest + s (tau_full - tau_rest)
    // for the fraction s of this cycle's rate change. The largest s that keeps every joint
    // within its share of the limit (a joint over it at s = 0 cannot be helped by the ramp).
    ddtheta_.setZero();
    tau_rest_ = joint_torques(plant, ddtheta_);
    ddtheta_ = (dtheta_stop_ - ctrl.dtheta_desired) / dt;
    joint_torques(plant, ddtheta_);
    double s = 1.0;
    if (co_.detumble_torque_fraction > 0.0) {
      for (int i = 0; i < n; ++i) {
        const double limit = co_.detumble_torque_fraction * sc_.system.arm.links[i].limits.torque_max;
        const double b = tau_rest_[i], d = tau_[i] - tau_rest_[i];
        if (!std::isfinite(limit) || std::abs(b) >= limit || std::abs(b + d) <= limit) continue;
        s = std::min(s, ((d > 0.0 ? limit : -limit) - b) / d);
      }
      s = std::clamp(s, 0.0, 1.0);
    }
    if (s < 1.0) {
      ++out_.detumble_limited_cycles;
      dtheta_stop_ = ctrl.dtheta_desired + s * (dtheta_stop_ - ctrl.dtheta_desired);
      tau_ = tau_rest_ + s * (tau_ - tau_rest_);
    }
    for (int i = 0; i < n; ++i) {
      const double tmax = sc_.system.arm.links[i].limits.torque_max;
      if (std::isfinite(tmax) && tmax > 0.0)
        out_.detumble_torque_ratio = std::max(out_.detumble_torque_ratio, std::abs(tau_[i]) / tmax);
    }
  }
  ctrl.dtheta_desired = dtheta_stop_;
  ctrl.valid = true;
  ctrl.velocity_limited = false;
  ctrl.joint_limit_active = false;
  ctrl.velocity_scale = 1.0;
  last_command_norm_ = ctrl.dtheta_desired.norm();
}

CaptureOutcome CaptureManoeuvre::finish(const ModelPlant& plant) {
  out_.final_phase = phase_;
  out_.abort_reason = reason_;
  if (n_tracked_ > 0) out_.rms_tracking_error = std::sqrt(sum_sq_error_ / static_cast<double>(n_tracked_));
  const ModelPlantOutput& po = plant.output();
  out_.residual_stack_rate = po.omega_s_ine.norm();
  if (out_.grasped) {
    Vector6d tw;
    tw.noalias() = po.ee[static_cast<std::size_t>(ee_)].J_d * plant.joint_rates();
    tw += po.ee_twist_drift_ine[static_cast<std::size_t>(ee_)];
    out_.residual_relative_rate = (tw.tail<3>() - po.omega_s_ine).norm();
  }
  out_.success = phase_ == CapturePhase::Done &&
                 out_.attitude_excursion <= co_.attitude_excursion_limit;
  return out_;
}

}  // namespace spacehil
