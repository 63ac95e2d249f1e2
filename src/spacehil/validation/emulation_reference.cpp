#include "spacehil/validation/emulation_reference.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

#include "spacehil/dynamics/momentum.hpp"
#include "spacehil/dynamics/rigid_body_dynamics.hpp"
#include "spacehil/mujoco/contact.hpp"
#include "spacehil/mujoco/mujoco_model.hpp"
#include "spacehil/runtime/emulation.hpp"
#include "spacehil/runtime/emulation_mockup.hpp"
#include "spacehil/runtime/hil_loop.hpp"

namespace spacehil {

std::vector<EmulationReferenceSample> simulate_emulation_reference(const Scenario& sc) {
  if (!sc.emulation.enabled) throw std::invalid_argument("the scenario has no emulation: section");
  const SystemModel& model = sc.system;
  const int n = model.arm.n;
  mujoco::MjcfOptions mo;
  mo.timestep = sc.testbed.physics_step;
  mo.integrator = "RK4";
  mo.motors = false;
  mo.visual_geoms = false;
  mo.mockup = sc.testbed.mockup;
  // A reactive target is a body of the model (a free joint): the contact acts on it as on the
  // arm, so servicer + target keep their momentum.
  const bool reactive = sc.testbed.mockup.enabled && sc.testbed.mockup.moving && sc.testbed.mockup.reactive;
  mo.mockup_free_body = reactive;
  mujoco::MujocoModel mj(model, mo);
  std::optional<mujoco::PenaltyContact> contact;
  if (sc.testbed.mockup.enabled) contact.emplace(mj.model(), sc.testbed.mockup);
  // A kinematic moving mock-up: the same free body as the emulation's, moved each physics step.
  std::optional<FreeBody> partner;
  if (contact && contact->moving())
    partner.emplace(mockup_free_body(sc.testbed.mockup, model.satellite, sc.satellite_initial));
  auto place = [&] {
    if (!partner) return;
    const MockupMotion b = mockup_in_inertial(*partner);
    contact->place_mockup(mj.data(), b.R, b.r, b.v, b.w);
  };

  Data d(model);
  VectorV q_v = VectorV::Zero(6 + n);
  if (sc.emulation.dtheta_initial.size() == n) {
    compute_model_plant(model, d, sc.satellite_initial, sc.theta_initial);
    q_v.head<6>() = satellite_velocity(d, sc.emulation.dtheta_initial);
    q_v.tail(n) = sc.emulation.dtheta_initial;
  }
  mj.set_state(sc.satellite_initial, sc.theta_initial, q_v);
  // The reactive target's free joint: qpos [r; q(R_ine_box)], qvel [v (inertial); omega (box axes)].
  int target_qpos = -1, target_dof = -1;
  if (reactive) {
    const int body = mj.id(mjOBJ_BODY, mujoco::kMockupBody);
    const int joint = mj.model()->body_jntadr[body];
    target_qpos = mj.model()->jnt_qposadr[joint];
    target_dof = mj.model()->jnt_dofadr[joint];
    const FreeBodyState x0 = mockup_free_body(sc.testbed.mockup, model.satellite, sc.satellite_initial).state();
    double* qp = mj.data()->qpos + target_qpos;
    double* qv = mj.data()->qvel + target_dof;
    for (int r = 0; r < 3; ++r) {
      qp[r] = x0.r_ine[r];
      qv[r] = x0.v_ine[r];
      qv[3 + r] = x0.omega_body[r];
    }
    qp[3] = x0.q_ine_body.w();
    qp[4] = x0.q_ine_body.x();
    qp[5] = x0.q_ine_body.y();
    qp[6] = x0.q_ine_body.z();
  }
  mj.clear_inputs();
  VectorJ torque_max(n);
  for (int i = 0; i < n; ++i)
    torque_max[i] = sc.emulation.torque_limit_fraction * model.arm.links[i].limits.torque_max;
  const EndEffectorTarget target = sc.target(sc.controller.task_ee[0]);

  const double T = sc.control_period, h = sc.testbed.physics_step;
  const auto cycles = loop_cycles(sc.duration, T);
  const auto steps = static_cast<long>(std::llround(T / h));
  if (std::fabs(static_cast<double>(steps) * h - T) > 1e-9 * T)
    throw std::invalid_argument("the control period must be a whole number of physics steps");
  std::vector<EmulationReferenceSample> out;
  out.reserve(static_cast<std::size_t>(cycles) + 1);
  VectorJ tau(n);
  const int nv_all = mj.model()->nv;  // with the reactive target's six
  std::vector<double> qfrc(static_cast<std::size_t>(nv_all));
  auto sample = [&](double t) {
    EmulationReferenceSample s;
    s.t = t;
    const SatellitePose pose = mj.satellite_pose();
    s.theta = mj.joint_positions();
    const VectorV v = mj.velocity();
    s.dtheta = v.tail(n);
    s.r_s_ine = pose.r_s_ine;
    compute_model_plant(model, d, pose, s.theta);
    s.r_ee_ine = d.ee[0].r_ee_ine;
    s.kinetic_energy = kinetic_energy(model, d, v);
    const Vector6d hm = momentum(d, v);
    s.momentum << hm.head<3>(), hm.tail<3>() + pose.r_s_ine.cross(hm.head<3>());
    if (contact) {
      place();
      std::fill(qfrc.begin(), qfrc.end(), 0.0);
      s.normal_force = contact->apply(mj.model(), mj.data(), qfrc.data());
      s.tangential_force = contact->tangential_force();
      s.contact_force_tip = contact->force_on_tip();
      s.penetration = contact->penetration();
      if (partner) s.r_mockup_ine = partner->state().r_ine;
    }
    if (reactive) {
      const mjtNum* qp = mj.data()->qpos + target_qpos;
      const mjtNum* qv = mj.data()->qvel + target_dof;
      const ContactMockup& mk = sc.testbed.mockup;
      const Eigen::Quaterniond q(qp[3], qp[4], qp[5], qp[6]);
      const Vector3d r(qp[0], qp[1], qp[2]), v(qv[0], qv[1], qv[2]), w_box(qv[3], qv[4], qv[5]);
      s.r_mockup_ine = r;
      s.momentum_target.head<3>() = mk.mass * v;
      s.momentum_target.tail<3>() = q.normalized() * (mk.inertia_principal.cwiseProduct(w_box)) + r.cross(mk.mass * v);
      s.kinetic_energy_target = 0.5 * mk.mass * v.squaredNorm() + 0.5 * w_box.dot(mk.inertia_principal.cwiseProduct(w_box));
    }
    return s;
  };
  for (std::uint64_t k = 0;; ++k) {
    out.push_back(sample(static_cast<double>(k) * T));  // leaves d at the state
    if (k == cycles) break;
    space_controller_torque(sc.emulation, d, sc.controller.task_ee[0], target, out.back().dtheta,
                            torque_max, tau);
    for (long s = 0; s < steps; ++s) {
      std::fill(qfrc.begin(), qfrc.end(), 0.0);
      place();
      if (contact) contact->apply(mj.model(), mj.data(), qfrc.data());
      mjData* md = mj.data();
      for (int j = 0; j < nv_all; ++j) md->qfrc_applied[j] = qfrc[static_cast<std::size_t>(j)];
      for (int i = 0; i < n; ++i) md->qfrc_applied[6 + i] += tau[i];
      mj.step();
      if (partner) partner->advance(h);
    }
  }
  return out;
}

EmulationComparison compare_emulation_with_reference(const io::RunLog& log, const Scenario& sc) {
  if (!sc.emulation.enabled) throw std::invalid_argument(log.path + ": the run's scenario has no emulation: section");
  for (const char* name : {"cycle", "theta_emulated", "r_ee_ine", "r_s_ine", "emulation_kinetic_energy"})
    if (!log.has(name)) throw std::invalid_argument(log.path + ": dataset '" + std::string(name) + "' missing");
  const int n = sc.system.arm.n;
  const Eigen::MatrixXd& theta = log.array("theta_emulated");
  if (theta.cols() != n)
    throw std::invalid_argument(log.path + ": theta_emulated has " + std::to_string(theta.cols()) +
                                " columns, the scenario's arm " + std::to_string(n) + " joints");
  const std::vector<EmulationReferenceSample> ref = simulate_emulation_reference(sc);
  const std::vector<double>& cycle = log.scalar("cycle");
  const Eigen::MatrixXd& r_ee = log.array("r_ee_ine");
  const Eigen::MatrixXd& r_s = log.array("r_s_ine");
  const std::vector<double>& ke = log.scalar("emulation_kinetic_energy");
  const double T = sc.control_period;
  // Each loop cycle advances the emulated system by one control period, whatever the robot's
  // clock (`t`) did: over FRI its stamps jitter and a skipped message puts it a period ahead.
  // So a record belongs to the reference sample of its cycle.
  std::vector<std::pair<Eigen::Index, std::size_t>> match;
  for (std::size_t i = 0; i < cycle.size(); ++i) {
    if (!(cycle[i] >= 0.0) || cycle[i] >= static_cast<double>(ref.size())) continue;
    match.emplace_back(static_cast<Eigen::Index>(i), static_cast<std::size_t>(cycle[i]));
  }
  if (match.empty()) throw std::invalid_argument(log.path + ": no record's cycle lies within the scenario's duration");
  EmulationComparison c;
  c.mockup = sc.testbed.mockup.enabled;
  const auto m = static_cast<Eigen::Index>(match.size());
  c.theta_emulated.resize(m, n);
  c.theta_pure.resize(m, n);
  c.r_ee_emulated_ine.resize(m, 3);
  c.r_ee_pure_ine.resize(m, 3);
  for (Eigen::Index j = 0; j < m; ++j) {
    const auto [i, k] = match[static_cast<std::size_t>(j)];
    const EmulationReferenceSample& p = ref[k];
    c.t.push_back(static_cast<double>(k) * T);
    c.theta_emulated.row(j) = theta.row(i);
    c.theta_pure.row(j) = p.theta.transpose();
    c.r_ee_emulated_ine.row(j) = r_ee.row(i);
    c.r_ee_pure_ine.row(j) = p.r_ee_ine.transpose();
    c.ee_distance.push_back((r_ee.row(i).transpose() - p.r_ee_ine).norm());
    c.joint_error.push_back((theta.row(i).transpose() - p.theta).cwiseAbs().maxCoeff());
    c.satellite_distance.push_back((r_s.row(i).transpose() - p.r_s_ine).norm());
    c.normal_force_pure.push_back(p.normal_force);
    c.penetration_pure.push_back(p.penetration);
    c.kinetic_energy_emulated.push_back(ke[static_cast<std::size_t>(i)]);
    c.kinetic_energy_pure.push_back(p.kinetic_energy);
  }
  c.reactive = c.mockup && sc.testbed.mockup.moving && sc.testbed.mockup.reactive;
  if (c.reactive) {  // over the records compared (a run that stopped early: up to its stop)
    const EmulationReferenceSample& a = ref.front();
    const EmulationReferenceSample& b = ref[match.back().second];
    c.target_travel_pure = (b.r_mockup_ine - a.r_mockup_ine).norm();
    c.target_momentum_change_pure = (b.momentum_target - a.momentum_target).head<3>().norm();
    for (std::size_t k = 0; k <= match.back().second; ++k) {
      const Vector6d d = ref[k].momentum + ref[k].momentum_target - a.momentum - a.momentum_target;
      c.total_linear_momentum_drift_pure = std::max(c.total_linear_momentum_drift_pure, d.head<3>().norm());
      c.total_angular_momentum_drift_pure = std::max(c.total_angular_momentum_drift_pure, d.tail<3>().norm());
    }
  }
  auto vmax = [](const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); };
  c.ee_distance_max = vmax(c.ee_distance);
  c.ee_distance_final = c.ee_distance.back();
  c.joint_error_max = vmax(c.joint_error);
  c.peak_force_pure = vmax(c.normal_force_pure);
  c.penetration_max_pure = vmax(c.penetration_pure);
  return c;
}

}  // namespace spacehil
