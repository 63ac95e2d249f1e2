// Equation of motion (eq. 4) checked by routes that share no code with CRBA/RNEA:
// kinetic energy summed body by body, Newton-Euler per body with finite-difference momentum
// rates (principle of virtual power), and the potential energy gradient.
#include <gtest/gtest.h>

#include <numbers>

#include "spacehil/dynamics/momentum.hpp"
#include "spacehil/dynamics/rigid_body_dynamics.hpp"
#include "spacehil/kinematics/kinematics.hpp"
#include "spacehil/model/builtin.hpp"
#include "spacehil/model/rotations.hpp"
#include "support/test_support.hpp"

using namespace spacehil;

namespace {

Matrix3d exp_so3(const Vector3d& w) {
  const double a = w.norm();
  if (a < 1e-300) return Matrix3d::Identity();
  return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

// Configuration reached from (pose, q) after time t at constant generalised velocity q_v.
void drift(const SatellitePose& pose, const VectorJ& q, const VectorV& qv, double t,
           SatellitePose& out_pose, VectorJ& out_q) {
  out_pose.r_s_ine = pose.r_s_ine + qv.head<3>() * t;
  out_pose.R_ine_sat = exp_so3(qv.segment<3>(3) * t) * pose.R_ine_sat;
  out_q = q + qv.tail(q.size()) * t;
}

// Per-body CoM-velocity and angular-velocity Jacobians (3 x nv each), from FK geometry.
struct BodyJacobians {
  std::vector<Eigen::MatrixXd> Jv, Jw;
};
BodyJacobians body_jacobians(const SystemModel& m, const Data& d) {
  const int n = m.arm.n, nv = 6 + n;
  BodyJacobians J;
  // Index 0: satellite; i+1: link i.
  for (int b = 0; b <= n; ++b) {
    Eigen::MatrixXd Jv = Eigen::MatrixXd::Zero(3, nv), Jw = Eigen::MatrixXd::Zero(3, nv);
    const Vector3d c = b == 0 ? d.sat.r_s_ine
                              : Vector3d(d.r_link_ine[b - 1] +
                                         d.R_ine_link[b - 1] * m.arm.links[b - 1].inertia.com_F);
    Jv.leftCols<3>().setIdentity();
    Jv.middleCols<3>(3) = -skew(c - d.sat.r_s_ine);
    Jw.middleCols<3>(3).setIdentity();
    for (int j = 0; j < b; ++j) {
      const Vector3d z = d.R_ine_link[j].col(2);
      Jv.col(6 + j) = z.cross(c - d.r_link_ine[j]);
      Jw.col(6 + j) = z;
    }
    J.Jv.push_back(Jv);
    J.Jw.push_back(Jw);
  }
  return J;
}

// Linear momentum and angular momentum about the CoM of every body.
void body_momenta(const SystemModel& m, const SatellitePose& pose, const VectorJ& q,
                  const VectorV& qv, std::vector<Vector3d>& p, std::vector<Vector3d>& l) {
  Data d(m);
  forward_kinematics(m, d, pose, q);
  const BodyJacobians J = body_jacobians(m, d);
  const Eigen::VectorXd u = qv;
  p.clear();
  l.clear();
  for (int b = 0; b <= m.arm.n; ++b) {
    const double mass = b == 0 ? m.satellite.mass : m.arm.links[b - 1].inertia.mass;
    const Matrix3d R = b == 0 ? pose.R_ine_sat : d.R_ine_link[b - 1];
    const Matrix3d I_F = b == 0 ? m.satellite.I_com_sat : m.arm.links[b - 1].inertia.I_com_F;
    p.push_back(mass * (J.Jv[b] * u));
    l.push_back(R * I_F * R.transpose() * (J.Jw[b] * u));
  }
}

// Q = sum_b Jv_b^T dp_b/dt + Jw_b^T dl_b/dt along the motion with dq_v = 0.
Eigen::VectorXd bias_by_virtual_power(const SystemModel& m, const SatellitePose& pose,
                                      const VectorJ& q, const VectorV& qv) {
  const double h = 1e-5;
  SatellitePose pp, pm;
  VectorJ qp, qm;
  drift(pose, q, qv, h, pp, qp);
  drift(pose, q, qv, -h, pm, qm);
  std::vector<Vector3d> p_plus, l_plus, p_minus, l_minus;
  body_momenta(m, pp, qp, qv, p_plus, l_plus);
  body_momenta(m, pm, qm, qv, p_minus, l_minus);
  Data d(m);
  forward_kinematics(m, d, pose, q);
  const BodyJacobians J = body_jacobians(m, d);
  Eigen::VectorXd Q = Eigen::VectorXd::Zero(6 + m.arm.n);
  for (int b = 0; b <= m.arm.n; ++b) {
    const double mass = b == 0 ? m.satellite.mass : m.arm.links[b - 1].inertia.mass;
    const Vector3d F = (p_plus[b] - p_minus[b]) / (2 * h) - mass * m.gravity_ine;
    const Vector3d N = (l_plus[b] - l_minus[b]) / (2 * h);
    Q += J.Jv[b].transpose() * F + J.Jw[b].transpose() * N;
  }
  return Q;
}

}  // namespace

TEST(MassMatrix, SymmetricPositiveDefiniteAndMatchesKineticEnergy) {
  const SystemModel m = builtin::paper_system();
  Data d(m);
  double worst = 0;
  for (int k = 0; k < 100; ++k) {
    const SatellitePose pose = test::random_pose(1.0);
    const VectorJ q = test::random_joints(m.arm);
    crba(m, d, pose, q);
    EXPECT_LT((d.M - d.M.transpose()).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_EQ(Eigen::LLT<Eigen::MatrixXd>(d.M).info(), Eigen::Success);
    EXPECT_LT((d.M.topLeftCorner<6, 6>() - d.H2).norm(), 1e-15);
    EXPECT_LT((d.M.topRightCorner(6, 7) - d.H3).norm(), 1e-15);
    // 1/2 u^T M u = kinetic energy summed body by body, for 13 + random directions:
    // the polarisation identity then pins down every entry of M.
    for (int t = 0; t < 13 + 5; ++t) {
      VectorV u = t < 13 ? VectorV(VectorV::Unit(13, t)) : test::random_vector_v(13, 1.0);
      const double T_body = kinetic_energy(m, d, u);
      const double T_M = 0.5 * u.dot(d.M * u);
      worst = std::max(worst, std::abs(T_M - T_body) / std::max(1e-3, T_body));
    }
  }
  std::cout << "worst relative |1/2 u'Mu - T_bodies|: " << worst << "\n";
  EXPECT_LT(worst, 1e-12);
}

TEST(NonlinearTerms, RneaMatchesVirtualPowerRoute) {
  SystemModel m = builtin::paper_system();
  Data d(m);
  double worst = 0;
  for (int k = 0; k < 100; ++k) {
    m.gravity_ine = k % 2 ? test::random_vector3(10.0) : Vector3d::Zero();
    const SatellitePose pose = test::random_pose(1.0);
    const VectorJ q = test::random_joints(m.arm);
    const VectorV qv = test::random_vector_v(13, 1.0);
    nonlinear_effects(m, d, pose, q, qv);
    const Eigen::VectorXd ref = bias_by_virtual_power(m, pose, q, qv);
    worst = std::max(worst, test::rel_error(d.nle, ref));
  }
  std::cout << "worst relative |C q_v + G (RNEA) - virtual power FD|: " << worst << "\n";
  EXPECT_LT(worst, 1e-7);
}

TEST(NonlinearTerms, PowerIdentityHalfMdot) {
  // q_v^T (C q_v) = 1/2 q_v^T dM/dt q_v in zero gravity.
  const SystemModel m = builtin::paper_system();
  Data d(m), dp(m), dm(m);
  for (int k = 0; k < 50; ++k) {
    const SatellitePose pose = test::random_pose(1.0);
    const VectorJ q = test::random_joints(m.arm);
    const VectorV qv = test::random_vector_v(13, 1.0);
    const double h = 1e-5;
    SatellitePose pp, pm;
    VectorJ qp, qm;
    drift(pose, q, qv, h, pp, qp);
    drift(pose, q, qv, -h, pm, qm);
    crba(m, dp, pp, qp);
    crba(m, dm, pm, qm);
    const double half_Mdot = 0.5 * qv.dot((dp.M - dm.M) / (2 * h) * qv);
    nonlinear_effects(m, d, pose, q, qv);
    EXPECT_NEAR(qv.dot(d.nle), half_Mdot, 1e-7 * std::max(1.0, std::abs(half_Mdot)));
  }
}

TEST(InverseDynamics, RneaEqualsCrbaPlusBias) {
  SystemModel m = builtin::paper_system();
  m.gravity_ine = Vector3d(0.1, -0.2, 0.3);
  Data d(m);
  for (int k = 0; k < 100; ++k) {
    const SatellitePose pose = test::random_pose(1.0);
    const VectorJ q = test::random_joints(m.arm);
    const VectorV qv = test::random_vector_v(13, 1.0), dqv = test::random_vector_v(13, 2.0);
    crba(m, d, pose, q);
    const MatrixVV M = d.M;
    nonlinear_effects(m, d, pose, q, qv);
    const VectorV nle = d.nle;
    rnea(m, d, pose, q, qv, dqv);
    EXPECT_LT(test::rel_error(d.tau, M * dqv + nle), 1e-12);
    // Forward dynamics inverts it.
    const VectorV Q = d.tau;
    forward_dynamics(m, d, pose, q, qv, Q);
    EXPECT_LT(test::rel_error(d.qdd, dqv), 1e-9);
  }
}

TEST(FreeFloating, UnactuatedBaseKeepsMomentumRate) {
  // With Q_base = 0 the forward dynamics must give d/dt [P; L] = 0: the base rows of eq. 4.
  const SystemModel m = builtin::paper_system();
  Data d(m), dp(m), dm(m);
  for (int k = 0; k < 30; ++k) {
    const SatellitePose pose = test::random_pose(1.0);
    const VectorJ q = test::random_joints(m.arm);
    VectorV qv = test::random_vector_v(13, 1.0);
    VectorV Q = VectorV::Zero(13);
    Q.tail(7) = test::random_joint_velocities(7, 20.0);
    forward_dynamics(m, d, pose, q, qv, Q);
    const VectorV qdd = d.qdd;
    // Momentum about a FIXED point (inertial origin) at t +- h along the motion. The joint
    // accelerations reach ~1e3 rad/s^2, so the O(h^2) truncation of the central difference is
    // removed by Richardson extrapolation (h and h/2).
    const double h = 1e-4;
    auto momentum_about_origin = [&](double t, Data& w) {
      SatellitePose p;
      VectorJ qq;
      VectorV qv_t = qv + qdd * t;
      SatellitePose p0 = pose;
      // Second-order accurate configuration update.
      p.r_s_ine = p0.r_s_ine + qv.head<3>() * t + 0.5 * qdd.head<3>() * t * t;
      p.R_ine_sat = exp_so3(qv.segment<3>(3) * t + 0.5 * qdd.segment<3>(3) * t * t) * p0.R_ine_sat;
      qq = q + qv.tail(7) * t + 0.5 * qdd.tail(7) * t * t;
      compute_model_plant(m, w, p, qq);
      Vector6d PL = momentum(w, qv_t);
      PL.tail<3>() += p.r_s_ine.cross(PL.head<3>());
      return PL;
    };
    const Vector6d rate_h = (momentum_about_origin(h, dp) - momentum_about_origin(-h, dm)) / (2 * h);
    const Vector6d rate_h2 =
        (momentum_about_origin(h / 2, dp) - momentum_about_origin(-h / 2, dm)) / h;
    const Vector6d rate = (4 * rate_h2 - rate_h) / 3;
    // The single bodies' momentum rates are ~ (kg) x |qdd| (m/s^2): zero relative to that.
    EXPECT_LT(rate.cwiseAbs().maxCoeff(), 1e-9 * (1.0 + qdd.cwiseAbs().maxCoeff()))
        << rate.transpose();
  }
}

TEST(FixedBase, GravityTorquesAreThePotentialGradient) {
  FixedBaseModel m;
  m.arm = builtin::iiwa14_paper();
  Data d(m);
  auto potential = [&](const VectorJ& q) {
    Data w(m);
    forward_kinematics(m, w, q);
    double U = 0;
    for (int i = 0; i < 7; ++i) {
      const auto& b = m.arm.links[i].inertia;
      U -= b.mass * m.gravity_ine.dot(w.r_link_ine[i] + w.R_ine_link[i] * b.com_F);
    }
    return U;
  };
  for (int k = 0; k < 100; ++k) {
    const VectorJ q = test::random_joints(m.arm);
    gravity_torques(m, d, q);
    const double h = 1e-6;
    for (int j = 0; j < 7; ++j) {
      VectorJ qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      EXPECT_NEAR(d.tau[j], (potential(qp) - potential(qm)) / (2 * h), 1e-6);
    }
  }
  // Arm upright: near zero everywhere; stretched horizontally: largest on joints 2 and 4.
  gravity_torques(m, d, VectorJ::Zero(7));
  EXPECT_LT(d.tau.cwiseAbs().maxCoeff(), 1.0);
  VectorJ q = VectorJ::Zero(7);
  q[1] = std::numbers::pi / 2;
  gravity_torques(m, d, q);
  std::cout << "G_m, arm horizontal: " << d.tau.transpose() << " N m\n";
  EXPECT_GT(std::abs(d.tau[1]), 60.0);
  EXPECT_GT(std::abs(d.tau[3]), 15.0);
  for (int j : {0, 2, 4, 5, 6}) EXPECT_LT(std::abs(d.tau[j]), std::abs(d.tau[3]));
}

TEST(FixedBase, DynamicsConsistency) {
  FixedBaseModel m;
  m.arm = builtin::iiwa14_paper();
  m.R_ine_base = test::random_rotation();
  m.r_base_ine = test::random_vector3(1.0);
  Data d(m);
  SystemModel floating = builtin::paper_system();
  Data df(floating);
  for (int k = 0; k < 50; ++k) {
    const VectorJ q = test::random_joints(m.arm);
    const VectorJ qd = test::random_joint_velocities(7, 1.0), qdd = test::random_joint_velocities(7, 2.0);
    crba(m, d, q);
    const MatrixVV M = d.M;
    // M_m of the arm does not depend on the base: it equals the floating system's joint block.
    crba(floating, df, test::random_pose(1.0), q);
    EXPECT_LT((df.M.bottomRightCorner(7, 7) - M).cwiseAbs().maxCoeff(), 1e-13);
    nonlinear_effects(m, d, q, qd);
    const VectorV nle = d.nle;
    rnea(m, d, q, qd, qdd);
    EXPECT_LT(test::rel_error(d.tau, M * qdd + nle), 1e-12);
    const VectorJ tau = d.tau;
    forward_dynamics(m, d, q, qd, tau);
    EXPECT_LT(test::rel_error(d.qdd, qdd), 1e-9);
  }
}
