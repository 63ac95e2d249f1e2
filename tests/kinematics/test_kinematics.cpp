// Kinematics of the floating system: the paper's scenario, Euler conventions, and every
// Jacobian against central finite differences of forward kinematics.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "spacehil/dynamics/momentum.hpp"
#include "spacehil/kinematics/kinematics.hpp"
#include "spacehil/model/builtin.hpp"
#include "spacehil/model/rotations.hpp"
#include "support/test_support.hpp"

using namespace spacehil;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

Matrix3d exp_so3(const Vector3d& w) {
  const double a = w.norm();
  if (a < 1e-300) return Matrix3d::Identity();
  return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

struct EePose {
  Vector3d r;
  Matrix3d R;
};

EePose ee_pose(const SystemModel& m, const SatellitePose& pose, const VectorJ& q) {
  Data d(m);
  forward_kinematics(m, d, pose, q);
  return {d.ee[0].r_ee_ine, d.ee[0].R_ine_ee};
}

// Twist [v; omega] from central differences of two poses 2h apart.
Vector6d fd_twist(const EePose& plus, const EePose& minus, double h) {
  Vector6d t;
  t.head<3>() = (plus.r - minus.r) / (2 * h);
  t.tail<3>() = rotation_vector(plus.R * minus.R.transpose()) / (2 * h);
  return t;
}
}  // namespace

TEST(PaperScenario, InitialEndEffectorPoseMatchesThePaper) {
  const SystemModel m = builtin::paper_system();
  const auto sc = builtin::paper_scenario();
  Data d(m);
  forward_kinematics(m, d, SatellitePose{}, sc.theta_initial);
  const Vector3d Theta = euler_zyx_from_matrix(d.ee[0].R_ine_ee);
  const double pos_err = (d.ee[0].r_ee_ine - sc.r_ee_initial_stated_ine).norm();
  const Matrix3d R_stated = matrix_from_euler_zyx(sc.Theta_ee_initial_stated_ine);
  const double ang_err = rotation_vector(R_stated.transpose() * d.ee[0].R_ine_ee).norm();
  std::cout << "initial EE pose: r_ee_ine = " << d.ee[0].r_ee_ine.transpose()
            << " m, Theta_ee = " << (Theta / kDeg).transpose() << " deg; vs paper "
            << pos_err * 1e3 << " mm, " << ang_err / kDeg << " deg\n";
  EXPECT_LT(pos_err, 0.012);
  EXPECT_LT(ang_err, 7.0 * kDeg);
  // Independently checked numbers of the reference file (DH flange, +90 deg about y, r_q = 0).
  EXPECT_LT((d.ee[0].r_ee_ine - Vector3d(1.0567, 0.1630, 0.3280)).norm(), 1e-4);
  EXPECT_LT((Theta - Vector3d(-91.27, -38.38, -92.26) * kDeg).cwiseAbs().maxCoeff(), 0.01 * kDeg);
  // Flange in the robot base frame, as the robot itself would report it.
  Matrix3d R_base_ee;
  Vector3d r_ee_base;
  ee_in_base(d, R_base_ee, r_ee_base);
  EXPECT_LT((r_ee_base - Vector3d(-0.32799, 0.16297, 1.05671)).norm(), 1e-5);
}

TEST(Euler, RoundTripAndRateMatrix) {
  for (int k = 0; k < 200; ++k) {
    const Vector3d Theta(test::uniform(-3, 3), test::uniform(-1.5, 1.5), test::uniform(-3, 3));
    const Matrix3d R = matrix_from_euler_zyx(Theta);
    EXPECT_LT((euler_zyx_from_matrix(R) - Theta).norm(), 1e-12);
    // omega = E(Theta) dTheta, with omega from dR/dt R^T in inertial axes.
    const Vector3d dTheta = test::random_vector3(1.0);
    const double h = 1e-6;
    const Matrix3d dR =
        (matrix_from_euler_zyx(Theta + h * dTheta) - matrix_from_euler_zyx(Theta - h * dTheta)) /
        (2 * h);
    const Matrix3d W = dR * R.transpose();
    const Vector3d omega(W(2, 1), W(0, 2), W(1, 0));
    EXPECT_LT((euler_zyx_rate_matrix(Theta) * dTheta - omega).norm(), 1e-8);
    Matrix3d T;
    ASSERT_TRUE(T_Theta(Theta, T));
    EXPECT_LT((T * T_Theta_inverse(Theta) - Matrix3d::Identity()).norm(), 1e-10);
  }
  Matrix3d T;
  EXPECT_FALSE(T_Theta(Vector3d(0.3, std::numbers::pi / 2, 0.1), T));  // gimbal lock reported
}

TEST(Jacobians, JmAndJsMatchFiniteDifferences) {
  const SystemModel m = builtin::paper_system();
  Data d(m);
  const double h = 1e-6;
  double worst_m = 0, worst_s = 0;
  for (int k = 0; k < 100; ++k) {
    const SatellitePose pose = test::random_pose(2.0);
    const VectorJ q = test::random_joints(m.arm);
    forward_kinematics(m, d, pose, q);
    compute_jacobians(d);
    for (int j = 0; j < 7; ++j) {
      VectorJ qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      const Vector6d t = fd_twist(ee_pose(m, pose, qp), ee_pose(m, pose, qm), h);
      worst_m = std::max(worst_m, (t - d.ee[0].J_m.col(j)).cwiseAbs().maxCoeff());
    }
    for (int k2 = 0; k2 < 6; ++k2) {
      // Base twist [v_s; omega_s]: translate the CoM, or rotate about it in inertial axes.
      SatellitePose pp = pose, pm = pose;
      if (k2 < 3) {
        pp.r_s_ine[k2] += h;
        pm.r_s_ine[k2] -= h;
      } else {
        pp.R_ine_sat = exp_so3(Vector3d::Unit(k2 - 3) * h) * pose.R_ine_sat;
        pm.R_ine_sat = exp_so3(-Vector3d::Unit(k2 - 3) * h) * pose.R_ine_sat;
      }
      const Vector6d t = fd_twist(ee_pose(m, pp, q), ee_pose(m, pm, q), h);
      worst_s = std::max(worst_s, (t - d.ee[0].J_s.col(k2)).cwiseAbs().maxCoeff());
    }
  }
  std::cout << "worst |J - FD|: J_m " << worst_m << ", J_s " << worst_s << "\n";
  EXPECT_LT(worst_m, 1e-8);
  EXPECT_LT(worst_s, 1e-8);
}

// Momentum of the system summed body by body from FK alone (independent of H2/H3).
Vector6d momentum_by_bodies(const SystemModel& m, const SatellitePose& pose, const VectorJ& q,
                            const Vector6d& base, const VectorJ& qd) {
  Data d(m);
  forward_kinematics(m, d, pose, q);
  const double h = 1e-6;
  // Body velocities by differentiating FK along the motion (no Jacobians involved).
  auto pose_at = [&](double t) {
    SatellitePose p;
    p.r_s_ine = pose.r_s_ine + base.head<3>() * t;
    p.R_ine_sat = exp_so3(base.tail<3>() * t) * pose.R_ine_sat;
    return p;
  };
  Data dp(m), dm(m);
  forward_kinematics(m, dp, pose_at(h), q + qd * h);
  forward_kinematics(m, dm, pose_at(-h), q - qd * h);
  const Matrix3d Is = pose.R_ine_sat * m.satellite.I_com_sat * pose.R_ine_sat.transpose();
  Vector3d P = m.satellite.mass * base.head<3>();
  Vector3d L = Is * base.tail<3>();  // about the satellite CoM
  for (int i = 0; i < m.arm.n; ++i) {
    const auto& b = m.arm.links[i].inertia;
    auto com = [&](const Data& x) { return Vector3d(x.r_link_ine[i] + x.R_ine_link[i] * b.com_F); };
    const Vector3d v_c = (com(dp) - com(dm)) / (2 * h);
    const Vector3d w = rotation_vector(dp.R_ine_link[i] * dm.R_ine_link[i].transpose()) / (2 * h);
    const Matrix3d I_c = d.R_ine_link[i] * b.I_com_F * d.R_ine_link[i].transpose();
    P += b.mass * v_c;
    L += (com(d) - pose.r_s_ine).cross(b.mass * v_c) + I_c * w;
  }
  Vector6d out;
  out << P, L;
  return out;
}

TEST(Momentum, H2H3MatchBodyByBodyMomentum) {
  const SystemModel m = builtin::paper_system();
  Data d(m);
  double worst = 0;
  for (int k = 0; k < 50; ++k) {
    const SatellitePose pose = test::random_pose(1.0);
    const VectorJ q = test::random_joints(m.arm);
    const Vector6d base = test::random_vector_v(6, 0.5);
    const VectorJ qd = test::random_joint_velocities(7, 1.0);
    compute_model_plant(m, d, pose, q);
    VectorV qv(13);
    qv << base, qd;
    const Vector6d ref = momentum_by_bodies(m, pose, q, base, qd);
    worst = std::max(worst, (momentum(d, qv) - ref).cwiseAbs().maxCoeff() /
                                std::max(1.0, ref.cwiseAbs().maxCoeff()));
  }
  std::cout << "worst relative |[P;L] - body sum|: " << worst << "\n";
  EXPECT_LT(worst, 1e-8);
}

TEST(DynamicJacobian, Eq7VelocityConservesMomentumAndJdGivesTheTwist) {
  const SystemModel m = builtin::paper_system();
  Data d(m);
  double worst_mom = 0, worst_twist = 0, worst_fd = 0;
  for (int k = 0; k < 100; ++k) {
    const SatellitePose pose = test::random_pose(1.0);
    const VectorJ q = test::random_joints(m.arm);
    const VectorJ qd = test::random_joint_velocities(7, 1.0);
    compute_model_plant(m, d, pose, q);
    const Vector6d base = satellite_velocity(d, qd);
    // P = L = 0 for the eq. 7 base velocity, measured independently body by body.
    worst_mom = std::max(worst_mom, momentum_by_bodies(m, pose, q, base, qd).cwiseAbs().maxCoeff());
    // Eq. 8 equals eq. 5 with the eq. 7 base velocity.
    const Vector6d twist_eq5 = d.ee[0].J_s * base + d.ee[0].J_m * qd;
    worst_twist = std::max(worst_twist, (d.ee[0].J_d * qd - twist_eq5).cwiseAbs().maxCoeff());
    // And equals the finite-difference EE twist of the momentum-conserving motion: integrate
    // (theta, satellite pose) over +-h with RK4 on eq. 7 (joint rates constant).
    auto advance = [&](double hh) {
      SatellitePose p = pose;
      VectorJ qq = q;
      Data w(m);
      auto rate = [&](const SatellitePose& sp, const VectorJ& th) {
        compute_model_plant(m, w, sp, th);
        return satellite_velocity(w, qd);
      };
      auto step = [&](const SatellitePose& sp, const Vector6d& u, double dt) {
        SatellitePose o;
        o.r_s_ine = sp.r_s_ine + u.head<3>() * dt;
        o.R_ine_sat = exp_so3(u.tail<3>() * dt) * sp.R_ine_sat;
        return o;
      };
      const int steps = 4;
      const double dt = hh / steps;
      for (int s = 0; s < steps; ++s) {
        const Vector6d k1 = rate(p, qq);
        const Vector6d k2 = rate(step(p, k1, dt / 2), qq + qd * dt / 2);
        const Vector6d k3 = rate(step(p, k2, dt / 2), qq + qd * dt / 2);
        const Vector6d k4 = rate(step(p, k3, dt), qq + qd * dt);
        p = step(p, (k1 + 2 * k2 + 2 * k3 + k4) / 6, dt);
        qq += qd * dt;
      }
      return ee_pose(m, p, qq);
    };
    const double h = 1e-4;
    const Vector6d t = fd_twist(advance(h), advance(-h), h);
    worst_fd = std::max(worst_fd, (t - d.ee[0].J_d * qd).cwiseAbs().maxCoeff());
  }
  std::cout << "worst: |[P;L]| " << worst_mom << ", |J_d qd - eq5| " << worst_twist
            << ", |J_d qd - FD| " << worst_fd << "\n";
  EXPECT_LT(worst_mom, 1e-7);
  EXPECT_LT(worst_twist, 1e-12);
  EXPECT_LT(worst_fd, 1e-7);
}

TEST(DynamicJacobian, PaperLawAtTheInitialConfiguration) {
  // Reference file (independent model): the pseudo-inverse law with K = I asks for about
  // -278, 7, -191, 102, 97, 251, 201 deg/s at the initial configuration.
  const SystemModel m = builtin::paper_system();
  const auto sc = builtin::paper_scenario();
  Data d(m);
  compute_model_plant(m, d, SatellitePose{}, sc.theta_initial);
  const Vector3d Theta = euler_zyx_from_matrix(d.ee[0].R_ine_ee);
  Vector6d v_des;
  v_des << sc.r_ee_desired_ine - d.ee[0].r_ee_ine,
      T_Theta_inverse(Theta) * (sc.Theta_ee_desired_ine - Theta);  // eq. 10
  const Eigen::Matrix<double, 7, 6> pinv =
      Eigen::MatrixXd(d.ee[0].J_d).completeOrthogonalDecomposition().pseudoInverse();
  const Eigen::Matrix<double, 7, 1> qd_deg = pinv * v_des / kDeg;  // eq. 11
  Eigen::Matrix<double, 7, 1> expected;
  expected << -278, 7, -191, 102, 97, 251, 201;
  std::cout << "initial law output [deg/s]: " << qd_deg.transpose() << "\n";
  EXPECT_LT((qd_deg - expected).cwiseAbs().maxCoeff(), 1.0);
}
