#include "spacehil/runtime/log_record.hpp"

#include "spacehil/model/rotations.hpp"
#include "spacehil/runtime/capture.hpp"
#include "spacehil/runtime/emulation.hpp"

namespace spacehil {
namespace {

void copy3(Vec3Array& dst, const Vector3d& v) { dst = {v.x(), v.y(), v.z()}; }
void copyj(JointArray& dst, const VectorJ& v) {
  for (int i = 0; i < v.size(); ++i) dst[static_cast<std::size_t>(i)] = v[i];
}

}  // namespace

void fill_log_record(const CycleInfo& c, const RobotState& state, const ModelPlantOutput& po,
                     const ControllerOutput& ctrl, int ee, const Vector3d& r_ee_desired_ine,
                     const Vector3d& Theta_ee_desired_ine, LogRecord& rec) {
  rec.cycle = c.cycle;
  rec.t = c.t;
  rec.t_robot = state.t;
  rec.period = c.period;
  rec.compute_time = c.compute_time;
  rec.wake_lateness = c.wake_lateness;
  rec.faults = c.faults;
  rec.deadline_misses = c.deadline_misses;
  copyj(rec.theta_measured, state.theta_measured);
  copyj(rec.theta_commanded, state.theta_commanded);
  copyj(rec.dtheta_estimated, po.dtheta_estimated);
  copyj(rec.dtheta_desired, ctrl.dtheta_desired);
  copyj(rec.tau_measured, state.tau_measured);
  copy3(rec.r_s_ine, po.satellite.r_s_ine);
  copy3(rec.Theta_s_ine, euler_zyx_from_matrix(po.satellite.R_ine_sat));
  rec.q_ine_sat = {po.q_ine_sat.w(), po.q_ine_sat.x(), po.q_ine_sat.y(), po.q_ine_sat.z()};
  copy3(rec.v_s_ine, po.v_s_ine);
  copy3(rec.omega_s_ine, po.omega_s_ine);
  const EndEffectorState& e = po.ee[static_cast<std::size_t>(ee)];
  copy3(rec.r_ee_ine, e.r_ee_ine);
  copy3(rec.Theta_ee_ine, euler_zyx_from_matrix(e.R_ine_ee));
  copy3(rec.r_ee_base, state.r_flange_base);
  copy3(rec.Theta_ee_base, euler_zyx_from_matrix(state.R_base_flange));
  copy3(rec.r_ee_desired_ine, r_ee_desired_ine);
  copy3(rec.Theta_ee_desired_ine, Theta_ee_desired_ine);
  for (int i = 0; i < 6; ++i) rec.error[static_cast<std::size_t>(i)] = ctrl.error[i];
  rec.manipulability = ctrl.manipulability;
  rec.sigma_min = ctrl.sigma_min;
  rec.damping = ctrl.damping;
  rec.velocity_scale = ctrl.velocity_scale;
}

void fill_end_effector_record(const ModelPlantOutput& po, int n_ee,
                              const std::array<Vector3d, kMaxEndEffectors>& r_des,
                              const std::array<Vector3d, kMaxEndEffectors>& Theta_des,
                              LogRecord& rec) {
  for (int k = 0; k < n_ee; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    const EndEffectorState& e = po.ee[kk];
    const Vector3d Theta = euler_zyx_from_matrix(e.R_ine_ee);
    for (std::size_t c = 0; c < 3; ++c) {
      const std::size_t i = 3 * kk + c;
      const auto ci = static_cast<Eigen::Index>(c);
      rec.r_ees_ine[i] = e.r_ee_ine[ci];
      rec.Theta_ees_ine[i] = Theta[ci];
      rec.r_ees_desired_ine[i] = r_des[kk][ci];
      rec.Theta_ees_desired_ine[i] = Theta_des[kk][ci];
    }
  }
}

void fill_capture_record(const CaptureCycle& c, CaptureAbort abort, LogRecord& rec) {
  rec.capture_phase = static_cast<std::uint32_t>(c.phase);
  rec.capture_abort = static_cast<std::uint32_t>(abort);
  copy3(rec.r_target_ine, c.target.r_ine);
  const Eigen::Quaterniond& q = c.target.q_ine_body;
  rec.q_ine_target = {q.w(), q.x(), q.y(), q.z()};
  copy3(rec.v_target_ine, c.target.v_ine);
  copy3(rec.omega_target_ine, c.omega_target_ine);
  copy3(rec.r_fixture_ine, c.r_fixture_ine);
  copy3(rec.Theta_fixture_ine, euler_zyx_from_matrix(c.R_ine_fixture));
  for (int i = 0; i < 6; ++i) {
    rec.capture_pose_error[static_cast<std::size_t>(i)] = c.pose_error[i];
    rec.capture_twist_error[static_cast<std::size_t>(i)] = c.twist_error[i];
    rec.momentum[static_cast<std::size_t>(i)] = c.momentum[i];
  }
  rec.standoff = c.standoff;
  rec.kinetic_energy = c.kinetic_energy;
}

void fill_mockup_record(const MockupMotion& box_ine, LogRecord& rec) {
  copy3(rec.r_target_ine, box_ine.r);
  const Eigen::Quaterniond q(box_ine.R);
  rec.q_ine_target = {q.w(), q.x(), q.y(), q.z()};
  copy3(rec.v_target_ine, box_ine.v);
  copy3(rec.omega_target_ine, box_ine.w);
}

void fill_emulation_record(const EmulationCycle& c, LogRecord& rec) {
  copyj(rec.theta_emulated, c.theta_emulated);
  copyj(rec.tau_external, c.tau_ext);
  copyj(rec.tau_external_applied, c.tau_ext_applied);
  copyj(rec.tau_space, c.tau_space);
  copyj(rec.tau_passivity, c.tau_pc);
  rec.emulation_kinetic_energy = c.kinetic_energy;
  rec.work_environment = c.work_environment;
  rec.work_model = c.work_model;
  rec.work_space = c.work_space;
  rec.dissipated_passivity = c.dissipated_pc;
  rec.passivity_observer = c.observer;
  rec.passivity_alpha = c.alpha_pc;
  for (int i = 0; i < 6; ++i) rec.emulation_momentum[static_cast<std::size_t>(i)] = c.momentum[i];
}

}  // namespace spacehil
