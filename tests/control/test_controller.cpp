// The control law's parts against independent computations: the smallest singular value
// against a full SVD along a trajectory (warm-started inverse iteration), the damping schedule,
// the pseudo-inverse against Eigen's, limits, and non-finite input.
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>

#include "spacehil/control/controller.hpp"
#include "spacehil/dynamics/momentum.hpp"
#include "spacehil/model/builtin.hpp"
#include "spacehil/model/rotations.hpp"
#include "support/test_support.hpp"

using namespace spacehil;

namespace {
Eigen::VectorXd singular_values(const Matrix6J& J) {
  return Eigen::JacobiSVD<Eigen::MatrixXd>(Eigen::MatrixXd(J)).singularValues();
}
}  // namespace

TEST(Controller, SmallestSingularValueTracksTheSvdAlongATrajectory) {
  const SystemModel m = builtin::paper_system();
  Data d(m);
  ControllerOptions opt;
  opt.velocity_limit_fraction = 1e9;
  opt.joint_limit_margin = 0.0;
  DynamicJacobianController ctrl(m.arm, opt);
  ControllerOutput out;
  VectorJ q = builtin::paper_scenario().theta_initial;
  const VectorJ dq = test::random_joint_velocities(7, 1.0);
  double worst = 0.0;
  // 2 s of a smooth path at 1 kHz through varied configurations, passing theta_6 = 0.
  for (int k = 0; k < 2000; ++k) {
    q += dq * 0.001;
    q[5] = 0.3 * std::cos(0.002 * k);
    compute_model_plant(m, d, SatellitePose{}, q);
    ctrl.update(d.ee[0].J_d, d.ee[0].r_ee_ine, d.ee[0].R_ine_ee, q, d.ee[0].r_ee_ine + Vector3d(0.01, 0, 0), d.ee[0].R_ine_ee,
                0.001, out);
    const Eigen::VectorXd s = singular_values(d.ee[0].J_d);
    worst = std::max(worst, std::fabs(out.sigma_min - s(s.size() - 1)) / s(0));
    EXPECT_NEAR(out.manipulability, s.prod(), 1e-9 * std::max(1.0, s.prod()));
  }
  std::cout << "worst |sigma_min - SVD| / sigma_max along the path: " << worst << "\n";
  // Two inverse-iteration steps per cycle: the estimate lags where the two smallest singular
  // values come close (measured 7.7e-6 of sigma_max), far below the damping threshold's scale.
  EXPECT_LT(worst, 5e-5);
}

TEST(Controller, ExactLawIsThePseudoInverseAndDampingEngagesNearSingularities) {
  const SystemModel m = builtin::paper_system();
  Data d(m);
  ControllerOptions opt;
  opt.pseudo_inverse = PseudoInverse::Exact;
  opt.velocity_limit_fraction = 1e9;
  opt.joint_limit_margin = 0.0;
  ControllerOutput out;
  for (int k = 0; k < 50; ++k) {
    const VectorJ q = test::random_joints(m.arm);
    compute_model_plant(m, d, SatellitePose{}, q);
    DynamicJacobianController ctrl(m.arm, opt);
    const Vector3d r_des = d.ee[0].r_ee_ine + test::random_vector3(0.05);
    const Matrix3d R_des = matrix_from_euler_zyx(test::random_vector3(0.1)) * d.ee[0].R_ine_ee;
    ctrl.update(d.ee[0].J_d, d.ee[0].r_ee_ine, d.ee[0].R_ine_ee, q, r_des, R_des, 0.001, out);
    const Eigen::MatrixXd pinv = Eigen::MatrixXd(d.ee[0].J_d).completeOrthogonalDecomposition().pseudoInverse();
    const Eigen::VectorXd expected = pinv * Eigen::VectorXd(out.twist_desired);
    EXPECT_LT((Eigen::VectorXd(out.dtheta_desired) - expected).norm(), 1e-8 * (1 + expected.norm()));
  }
  // Near the wrist singularity (theta_6 -> 0 with theta_4 -> 0 stretched) the damped law damps.
  opt.pseudo_inverse = PseudoInverse::Damped;
  opt.dls_epsilon = 0.05;
  opt.dls_lambda_max = 0.05;
  DynamicJacobianController damped(m.arm, opt);
  VectorJ q = VectorJ::Zero(7);
  q[1] = 0.5;
  q[3] = 1e-4;
  compute_model_plant(m, d, SatellitePose{}, q);
  damped.update(d.ee[0].J_d, d.ee[0].r_ee_ine, d.ee[0].R_ine_ee, q, d.ee[0].r_ee_ine + Vector3d(0.01, 0.01, 0.01),
                d.ee[0].R_ine_ee, 0.001, out);
  const Eigen::VectorXd s = singular_values(d.ee[0].J_d);
  EXPECT_LT(s(s.size() - 1), opt.dls_epsilon);
  const double r = s(s.size() - 1) / opt.dls_epsilon;
  EXPECT_NEAR(out.damping, std::sqrt(1 - r * r) * opt.dls_lambda_max, 1e-6);
  EXPECT_TRUE(out.dtheta_desired.allFinite());
  EXPECT_LT(out.dtheta_desired.norm(), 5.0);  // bounded despite the singularity
}

TEST(Controller, VelocityScalingKeepsDirectionAndNonFiniteInputStops) {
  const SystemModel m = builtin::paper_system();
  const auto sc = builtin::paper_scenario();
  Data d(m);
  compute_model_plant(m, d, SatellitePose{}, sc.theta_initial);
  ControllerOptions free_opt;
  free_opt.velocity_limit_fraction = 1e9;
  free_opt.joint_limit_margin = 0.0;
  ControllerOptions lim_opt = free_opt;
  lim_opt.velocity_limit_fraction = 0.5;
  DynamicJacobianController a(m.arm, free_opt), b(m.arm, lim_opt);
  ControllerOutput oa, ob;
  const Matrix3d R_des = matrix_from_euler_zyx(sc.Theta_ee_desired_ine);
  a.update(d.ee[0].J_d, d.ee[0].r_ee_ine, d.ee[0].R_ine_ee, sc.theta_initial, sc.r_ee_desired_ine, R_des, 0.001, oa);
  b.update(d.ee[0].J_d, d.ee[0].r_ee_ine, d.ee[0].R_ine_ee, sc.theta_initial, sc.r_ee_desired_ine, R_des, 0.001, ob);
  EXPECT_TRUE(ob.velocity_limited);
  EXPECT_LT((ob.dtheta_desired - oa.dtheta_desired * ob.velocity_scale).norm(), 1e-12);
  double worst_ratio = 0;
  for (int i = 0; i < 7; ++i)
    worst_ratio = std::max(worst_ratio, std::fabs(ob.dtheta_desired[i]) / m.arm.links[i].limits.velocity_max);
  EXPECT_NEAR(worst_ratio, 0.5, 1e-12);  // the binding joint sits exactly at its scaled limit
  Matrix6J J = d.ee[0].J_d;
  J(2, 3) = std::nan("");
  b.update(J, d.ee[0].r_ee_ine, d.ee[0].R_ine_ee, sc.theta_initial, sc.r_ee_desired_ine, R_des, 0.001, ob);
  EXPECT_FALSE(ob.valid);
  EXPECT_TRUE(ob.dtheta_desired.isZero());
}

TEST(Controller, IntegralActionRemovesAConstantDisturbance) {
  // A plant that loses a constant 2 mm/s of end-effector velocity in x: P alone settles at an
  // offset d/K, PI drives the error to zero.
  const SystemModel m = builtin::paper_system();
  const auto sc = builtin::paper_scenario();
  Data d(m);
  compute_model_plant(m, d, SatellitePose{}, sc.theta_initial);
  auto settle = [&](double Ki) {
    ControllerOptions opt;
    opt.K_i_v = Vector3d::Constant(Ki);
    opt.velocity_limit_fraction = 1e9;
    opt.joint_limit_margin = 0.0;
    DynamicJacobianController c(m.arm, opt);
    ControllerOutput o;
    Vector3d r = d.ee[0].r_ee_ine;
    const Vector3d r_des = r + Vector3d(0.01, 0, 0);
    for (int k = 0; k < 20000; ++k) {
      c.update(d.ee[0].J_d, r, d.ee[0].R_ine_ee, sc.theta_initial, r_des, d.ee[0].R_ine_ee, 0.001, o);
      const Vector6d twist = d.ee[0].J_d * o.dtheta_desired;  // the arm delivers the commanded twist
      r += (twist.head<3>() - Vector3d(0.002, 0, 0)) * 0.001;
    }
    return (r_des - r).x();
  };
  EXPECT_NEAR(settle(0.0), 0.002, 1e-5);  // offset d / K_v with K_v = 1
  EXPECT_LT(std::fabs(settle(1.0)), 1e-5);
}
