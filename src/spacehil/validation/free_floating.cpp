#include "spacehil/validation/free_floating.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <stdexcept>

#include "spacehil/dynamics/integrators.hpp"
#include "spacehil/dynamics/momentum.hpp"
#include "spacehil/dynamics/rigid_body_dynamics.hpp"
#include "spacehil/mujoco/mujoco_model.hpp"
#include "spacehil/kinematics/kinematics.hpp"
#include "spacehil/model/rotations.hpp"

namespace spacehil::validation {

FreeFloatingInverseDynamics::FreeFloatingInverseDynamics(const SystemModel& model,
                                                         const FreeFloatingSystem& system)
    : model_(model), system_(system), data_(model) {
  if (system.payload_ee >= 0) {
    if (system.payload_ee >= model.arm.n_ee)
      throw std::invalid_argument("free-floating inverse dynamics: no end effector " +
                                  std::to_string(system.payload_ee) + " for the payload");
    data_.payload[static_cast<std::size_t>(system.payload_ee)] = {true, system.payload};
  }
}

const VectorJ& FreeFloatingInverseDynamics::torques(const VectorJ& theta, const VectorJ& dtheta,
                                                    const VectorJ& ddtheta) {
  if (!system_.zero_momentum())
    throw std::logic_error("free-floating inverse dynamics: with momentum the satellite pose is an input");
  return torques(SatellitePose{}, theta, dtheta, ddtheta);
}

const VectorJ& FreeFloatingInverseDynamics::torques(const SatellitePose& pose, const VectorJ& theta,
                                                    const VectorJ& dtheta, const VectorJ& ddtheta) {
  const int n = model_.arm.n;
  forward_kinematics(model_, data_, pose, theta);
  compute_momentum_matrices(model_, data_);
  if (system_.zero_momentum()) {
    v_sat_ = spacehil::satellite_velocity(data_, dtheta);  // eq. 7, zero momentum
  } else {
    // Eq. 7, general form (inertial axes at this pose; H2, H3 about the satellite CoM).
    Vector6d y;
    y.head<3>() = system_.P_ine;
    y.tail<3>() = system_.L_O_ine - pose.r_s_ine.cross(system_.P_ine);
    y.noalias() -= data_.H3 * dtheta;
    v_sat_ = solve_H2(data_, y);
  }
  VectorV q_v(6 + n);
  q_v << v_sat_, dtheta;
  free_floating_joint_torques(model_, data_, pose, theta, q_v, ddtheta, a_sat_, tau_);
  return tau_;
}

void FreeFloatingSeries::resize(Eigen::Index k, int n, int n_ee) {
  ees.assign(n_ee > 1 ? static_cast<std::size_t>(n_ee) : 0, {});
  for (EndEffectorPoses& e : ees) {
    e.r_ee_ine.setZero(k, 3);
    e.q_ine_ee.setZero(k, 4);
    e.Theta_ee_ine.setZero(k, 3);
  }
  t.assign(static_cast<std::size_t>(k), 0.0);
  theta.setZero(k, n);
  r_s_ine.setZero(k, 3);
  q_ine_sat.setZero(k, 4);
  Theta_s_ine.setZero(k, 3);
  r_ee_ine.setZero(k, 3);
  q_ine_ee.setZero(k, 4);
  Theta_ee_ine.setZero(k, 3);
}

namespace {

void put_quaternion(Eigen::MatrixXd& m, Eigen::Index row, const Eigen::Quaterniond& q) {
  m(row, 0) = q.w();
  m(row, 1) = q.x();
  m(row, 2) = q.y();
  m(row, 3) = q.z();
}

}  // namespace

FreeFloatingSimResult simulate_free_floating(const SystemModel& model,
                                             const TrajectoryApproximation& trajectory,
                                             const SatellitePose& initial, double t0, double t1,
                                             const FreeFloatingSimOptions& options,
                                             const FreeFloatingSystem& system) {
  const int n = model.arm.n;
  if (trajectory.n() != n) throw std::invalid_argument("free-floating simulation: the trajectory has " +
                                                       std::to_string(trajectory.n()) + " joints, the model " +
                                                       std::to_string(n));
  const double h = options.step;
  if (!(h > 0.0) || !std::isfinite(h)) throw std::invalid_argument("free-floating simulation: step must be > 0");
  if (!(t1 > t0)) throw std::invalid_argument("free-floating simulation: empty time span");
  auto steps = static_cast<Eigen::Index>(std::floor((t1 - t0) / h + 1e-9));
  const double rest = (t1 - t0) - static_cast<double>(steps) * h;
  const bool partial = options.end_at_t1 && rest > 1e-9 * h;
  if (partial) ++steps;

  mujoco::MjcfOptions mo;
  mo.motors = false;
  mo.joint_limits = false;  // the model plant has no end stops either
  mo.visual_geoms = false;
  mo.timestep = h;
  mo.model_name = "spacehil_validation_free_floating";
  mo.payload_ee = system.payload_ee;
  mo.payload = system.payload;
  mujoco::MujocoModel mj(model, mo);
  mjModel* m = mj.model();
  mjData* d = mj.data();
  const int nq = m->nq, nv = m->nv;
  const int n_ee = model.arm.n_ee;
  if (options.ee < 0 || options.ee >= n_ee)
    throw std::invalid_argument("free-floating simulation: no end effector " + std::to_string(options.ee));
  std::vector<int> ee_sites;
  for (const std::string& name : mujoco::mjcf_names(model).ee_sites) ee_sites.push_back(mj.id(mjOBJ_SITE, name));
  const int ee = ee_sites[static_cast<std::size_t>(options.ee)];

  FreeFloatingInverseDynamics id(model, system);
  const bool general = !system.zero_momentum();
  VectorJ th, dth, ddth;
  trajectory.evaluate(t0, th, dth, ddth);
  VectorV q_v(6 + n);
  if (general) {  // the system's momentum: eq. 7 at the initial pose, inertial axes
    id.torques(initial, th, dth, ddth);
    q_v.head<6>() = id.satellite_velocity();
  } else {
    // Zero momentum: id's satellite velocity is in satellite axes = inertial axes turned by
    // R_ine_sat.
    id.torques(th, dth, ddth);
    q_v.head<3>() = initial.R_ine_sat * id.satellite_velocity().head<3>();
    q_v.segment<3>(3) = initial.R_ine_sat * id.satellite_velocity().tail<3>();
  }
  q_v.tail(n) = dth;
  mj.set_state(initial, th, q_v);

  // Bogacki-Shampine 3 on MuJoCo's state: positions advance on the configuration manifold with
  // mj_integratePos (the free joint's quaternion), as MuJoCo's own RK4 does.
  using Tableau = BogackiShampine3Tableau;
  constexpr int S = Tableau::kStages;
  std::vector<double> qpos0(static_cast<std::size_t>(nq)), qvel0(static_cast<std::size_t>(nv));
  std::vector<std::vector<double>> kv(S, std::vector<double>(static_cast<std::size_t>(nv)));
  std::vector<std::vector<double>> ka(S, std::vector<double>(static_cast<std::size_t>(nv)));
  std::vector<double> comb(static_cast<std::size_t>(nv));

  FreeFloatingSimResult r;
  r.sim.resize(steps + 1, n, n_ee);
  r.tau_drive.setZero(steps + 1, n);
  r.momentum.setZero(steps + 1, 6);
  Data core(model);
  if (system.payload_ee >= 0) core.payload[static_cast<std::size_t>(system.payload_ee)] = {true, system.payload};

  auto accelerate = [&](double t) {  // qacc at the state in d, torques of time t
    trajectory.evaluate(t, th, dth, ddth);
    // With momentum the torques depend on the satellite's pose: the simulated one.
    const VectorJ& tau = general ? id.torques(mj.satellite_pose(), th, dth, ddth) : id.torques(th, dth, ddth);
    mju_zero(d->qfrc_applied, nv);
    for (int j = 0; j < n; ++j) d->qfrc_applied[6 + j] = tau[j];
    mj_forward(m, d);
    return tau;
  };
  auto record = [&](Eigen::Index k, double t) {
    const VectorJ tau = accelerate(t);  // also refreshes kinematics at this state
    r.sim.t[static_cast<std::size_t>(k)] = t;
    r.tau_drive.row(k) = tau.transpose();
    const SatellitePose pose = mj.satellite_pose();
    const VectorJ theta = mj.joint_positions();
    r.sim.theta.row(k) = theta.transpose();
    r.sim.r_s_ine.row(k) = pose.r_s_ine.transpose();
    put_quaternion(r.sim.q_ine_sat, k, Eigen::Quaterniond(pose.R_ine_sat));
    r.sim.Theta_s_ine.row(k) = euler_zyx_from_matrix(pose.R_ine_sat).transpose();
    Matrix3d R_ee;
    Vector3d r_ee;
    mj.site_pose(ee, R_ee, r_ee);
    r.sim.r_ee_ine.row(k) = r_ee.transpose();
    put_quaternion(r.sim.q_ine_ee, k, Eigen::Quaterniond(R_ee));
    r.sim.Theta_ee_ine.row(k) = euler_zyx_from_matrix(R_ee).transpose();
    for (std::size_t e = 0; e < r.sim.ees.size(); ++e) {
      FreeFloatingSeries::EndEffectorPoses& p = r.sim.ees[e];
      mj.site_pose(ee_sites[e], R_ee, r_ee);
      p.r_ee_ine.row(k) = r_ee.transpose();
      put_quaternion(p.q_ine_ee, k, Eigen::Quaterniond(R_ee));
      p.Theta_ee_ine.row(k) = euler_zyx_from_matrix(R_ee).transpose();
    }
    // Momentum of the simulated state by our core, about the origin, less the system's
    // (conservation check: stays zero).
    forward_kinematics(model, core, pose, theta);
    compute_momentum_matrices(model, core);
    Vector6d hk = momentum(core, mj.velocity());
    hk.tail<3>() += pose.r_s_ine.cross(hk.head<3>());
    hk.head<3>() -= system.P_ine;
    hk.tail<3>() -= system.L_O_ine;
    r.momentum.row(k) = hk.transpose();
  };

  record(0, t0);
  int last_percent = -1;
  for (Eigen::Index k = 0; k < steps; ++k) {
    const double t = t0 + static_cast<double>(k) * h;
    const bool last_partial = partial && k + 1 == steps;
    const double hk = last_partial ? rest : h;
    mju_copy(qpos0.data(), d->qpos, nq);
    mju_copy(qvel0.data(), d->qvel, nv);
    for (int s = 0; s < S; ++s) {
      if (s > 0) {  // stage state x0 + h sum_j a_sj k_j
        for (int i = 0; i < nv; ++i) {
          double v = 0.0, a = 0.0;
          for (int j = 0; j < s; ++j) {
            v += Tableau::a[s][j] * kv[j][static_cast<std::size_t>(i)];
            a += Tableau::a[s][j] * ka[j][static_cast<std::size_t>(i)];
          }
          comb[static_cast<std::size_t>(i)] = v;
          d->qvel[i] = qvel0[static_cast<std::size_t>(i)] + hk * a;
        }
        mju_copy(d->qpos, qpos0.data(), nq);
        mj_integratePos(m, d->qpos, comb.data(), hk);
        accelerate(t + Tableau::c[s] * hk);
      } else if (k == 0) {
        accelerate(t);
      }  // stage 0 of later steps: d already holds f(t, x) from record()
      mju_copy(kv[static_cast<std::size_t>(s)].data(), d->qvel, nv);
      mju_copy(ka[static_cast<std::size_t>(s)].data(), d->qacc, nv);
    }
    for (int i = 0; i < nv; ++i) {
      double v = 0.0, a = 0.0;
      for (int j = 0; j < S; ++j) {
        v += Tableau::b[j] * kv[static_cast<std::size_t>(j)][static_cast<std::size_t>(i)];
        a += Tableau::b[j] * ka[static_cast<std::size_t>(j)][static_cast<std::size_t>(i)];
      }
      comb[static_cast<std::size_t>(i)] = v;
      d->qvel[i] = qvel0[static_cast<std::size_t>(i)] + hk * a;
    }
    mju_copy(d->qpos, qpos0.data(), nq);
    mj_integratePos(m, d->qpos, comb.data(), hk);
    mju_normalize4(d->qpos + 3);
    for (int i = 0; i < nq; ++i)
      if (!std::isfinite(d->qpos[i]))
        throw std::runtime_error("free-floating simulation: MuJoCo state not finite at t = " +
                                 std::to_string(t + hk) + " s");
    record(k + 1, t + hk);
    if (options.progress) {
      const int percent = static_cast<int>(100 * (k + 1) / steps);
      if (percent != last_percent) {
        last_percent = percent;
        options.progress(static_cast<double>(k + 1) / static_cast<double>(steps));
      }
    }
  }
  return r;
}

}  // namespace spacehil::validation
