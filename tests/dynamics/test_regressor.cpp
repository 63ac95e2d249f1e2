// The joint-torque regressor against the RNEA of the same parameters (an independent
// recursion: body wrenches about the CoM, not the parameter map about the link origin), on the
// iiwa and on a tree with a prismatic joint, in a tilted gravity field and a rotated base; the
// base-parameter reduction against the full regressor on states it was not built from.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/QR>
#include <random>

#include "spacehil/dynamics/regressor.hpp"
#include "spacehil/dynamics/rigid_body_dynamics.hpp"
#include "spacehil/model/builtin.hpp"
#include "spacehil/model/error.hpp"
#include "spacehil/model/rotations.hpp"
#include "support/allocation_counter.hpp"

namespace spacehil {
namespace {

FixedBaseModel iiwa_tilted() {
  FixedBaseModel m;
  m.arm = builtin::iiwa14_paper();
  m.R_ine_base = rot_z(0.3) * rot_x(0.2);
  m.r_base_ine = Vector3d(0.1, -0.2, 0.5);
  m.gravity_ine = Vector3d(0.4, -0.3, -9.7);
  return m;
}

Link body(int parent, const Vector3d& p, const Matrix3d& R, double m, JointType type,
          const Vector3d& c) {
  Link L;
  L.name = "b" + std::to_string(parent + 1);
  L.joint_name = L.name + "_joint";
  L.parent = parent;
  L.type = type;
  L.p_parent_link = p;
  L.R_parent_link = R;
  L.inertia.mass = m;
  L.inertia.com_F = c;
  L.inertia.I_com_F << 0.05, 0.004, -0.002, 0.004, 0.06, 0.001, -0.002, 0.001, 0.03;
  L.inertia.I_com_F *= m;
  L.limits.position_min = -1.0;
  L.limits.position_max = 1.0;
  L.limits.velocity_max = 2.0;
  return L;
}

FixedBaseModel tree() {
  FixedBaseModel m;
  Arm& a = m.arm;
  a.name = "tree";
  a.n = 5;
  a.links[0] = body(-1, Vector3d(0, 0, 0.2), rot_x(0.3), 3.0, JointType::Revolute, Vector3d(0.01, 0.02, 0.1));
  a.links[1] = body(0, Vector3d(0.1, 0, 0.3), rot_y(1.2), 2.0, JointType::Prismatic, Vector3d(0.0, 0.05, 0.1));
  a.links[2] = body(1, Vector3d(0, 0.1, 0.2), rot_x(-0.7), 1.5, JointType::Revolute, Vector3d(0.03, 0.0, 0.08));
  a.links[3] = body(0, Vector3d(-0.1, 0.05, 0.1), rot_y(-0.9), 1.0, JointType::Revolute, Vector3d(0.0, -0.02, 0.12));
  a.links[4] = body(3, Vector3d(0, 0, 0.25), rot_x(1.1), 0.7, JointType::Revolute, Vector3d(0.02, 0.02, 0.05));
  a.n_ee = 2;
  a.end_effectors[0].link = 2;
  a.end_effectors[1].link = 4;
  m.gravity_ine = Vector3d(1.0, 0.5, -9.5);
  m.R_ine_base = rot_y(0.4);
  return m;
}

struct State {
  VectorJ q, dq, ddq;
};
State random_state(int n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  State s{VectorJ(n), VectorJ(n), VectorJ(n)};
  for (int j = 0; j < n; ++j) {
    s.q[j] = 2.0 * u(rng);
    s.dq[j] = 2.0 * u(rng);
    s.ddq[j] = 5.0 * u(rng);
  }
  return s;
}

void expect_regressor_matches_rnea(const FixedBaseModel& m) {
  const int n = m.arm.n;
  Data d_rnea(m), d_y(m);
  RegressorOptions no_friction;
  no_friction.friction = false;
  Eigen::MatrixXd Y(n, regressor_columns(n, no_friction));
  const Eigen::VectorXd pi = inertial_parameters(m.arm);
  std::mt19937_64 rng(7);
  for (int k = 0; k < 200; ++k) {
    const State s = random_state(n, rng);
    rnea(m, d_rnea, s.q, s.dq, s.ddq);
    joint_torque_regressor(m, d_y, s.q, s.dq, s.ddq, Y, no_friction);
    const Eigen::VectorXd tau_y = Y * pi;
    for (int j = 0; j < n; ++j)
      ASSERT_NEAR(tau_y[j], d_rnea.tau[j], 1e-10 * std::max(1.0, std::abs(d_rnea.tau[j])))
          << "state " << k << " joint " << j;
  }
}

TEST(Regressor, TimesParametersIsRneaOnTheIiwa) { expect_regressor_matches_rnea(iiwa_tilted()); }

TEST(Regressor, TimesParametersIsRneaOnATreeWithAPrismaticJoint) { expect_regressor_matches_rnea(tree()); }

TEST(Regressor, FrictionColumnsAreViscousSmoothCoulombAndOffset) {
  const FixedBaseModel m = iiwa_tilted();
  const int n = m.arm.n;
  RegressorOptions o;
  o.friction_smoothing = 0.05;
  Eigen::MatrixXd Y(n, regressor_columns(n, o));
  ASSERT_EQ(Y.cols(), 13 * n);
  Eigen::VectorXd theta(Y.cols());
  theta.head(10 * n) = inertial_parameters(m.arm);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.1, 2.0);
  for (int j = 0; j < n; ++j) theta.segment<3>(10 * n + 3 * j) << u(rng), u(rng), u(rng) - 1.0;
  Data d(m), d2(m);
  for (int k = 0; k < 20; ++k) {
    const State s = random_state(n, rng);
    joint_torque_regressor(m, d, s.q, s.dq, s.ddq, Y, o);
    rnea(m, d2, s.q, s.dq, s.ddq);
    const Eigen::VectorXd tau = Y * theta;
    for (int j = 0; j < n; ++j) {
      const double* f = &theta[10 * n + 3 * j];
      const double expected = d2.tau[j] + f[0] * s.dq[j] + f[1] * std::tanh(s.dq[j] / 0.05) + f[2];
      ASSERT_NEAR(tau[j], expected, 1e-10 * std::max(1.0, std::abs(expected)));
    }
  }
}

TEST(Regressor, ParametersRoundTripAndPseudoInertiaDetectsUnphysicalBodies) {
  RigidBodyInertia b;
  b.mass = 2.5;
  b.com_F = Vector3d(0.1, -0.05, 0.2);
  b.I_com_F << 0.03, 0.001, 0.002, 0.001, 0.04, -0.003, 0.002, -0.003, 0.02;
  const RigidBodyInertia back = inertia_from_parameters(link_parameters(b));
  EXPECT_NEAR(back.mass, b.mass, 1e-14);
  EXPECT_LT((back.com_F - b.com_F).norm(), 1e-14);
  EXPECT_LT((back.I_com_F - b.I_com_F).norm(), 1e-14);
  const Vector10d pi = link_parameters(b);
  EXPECT_LT((parameters_from_pseudo_inertia(pseudo_inertia(pi)) - pi).norm(), 1e-14);
  EXPECT_GT(pseudo_inertia_min_eigenvalue(pi), 0.0);
  // A tensor that breaks the triangle inequality (principal moments 0.01, 0.01, 0.05): no mass
  // distribution has it, and the pseudo-inertia says so although I_c itself is positive definite.
  RigidBodyInertia bad = b;
  bad.I_com_F = Vector3d(0.01, 0.01, 0.05).asDiagonal();
  EXPECT_LT(pseudo_inertia_min_eigenvalue(link_parameters(bad)), 0.0);
  EXPECT_THROW(inertia_from_parameters(Vector10d::Zero()), ModelError);
}

void expect_base_parameters_reproduce_torques(const FixedBaseModel& m, const RegressorOptions& o) {
  const int n = m.arm.n;
  const BaseParameters base = base_parameters(m, o, 60, 11);
  const int p = regressor_columns(n, o);
  ASSERT_EQ(base.columns, p);
  EXPECT_LT(base.rank, p);  // the first joint's unobservable parameters at least
  EXPECT_GT(base.rank, n);
  Eigen::VectorXd theta = Eigen::VectorXd::Zero(p);
  theta.head(10 * n) = inertial_parameters(m.arm);
  for (int j = 10 * n; j < p; ++j) theta[j] = 0.3 + 0.01 * j;
  const Eigen::VectorXd theta_b = base.base(theta);
  Data d(m);
  Eigen::MatrixXd Y(n, p), Yb(n, base.rank);
  Eigen::MatrixXd stacked(100 * n, base.rank);
  std::mt19937_64 rng(99);  // not the states the reduction saw
  for (int k = 0; k < 100; ++k) {
    const State s = random_state(n, rng);
    joint_torque_regressor(m, d, s.q, s.dq, s.ddq, Y, o);
    base.reduce(Y, Yb);
    stacked.middleRows(k * n, n) = Yb;
    const Eigen::VectorXd full = Y * theta, reduced = Yb * theta_b;
    for (int j = 0; j < n; ++j)
      ASSERT_NEAR(reduced[j], full[j], 1e-9 * std::max(1.0, std::abs(full[j])));
  }
  // The base columns are independent on fresh states too (full column rank).
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(stacked);
  qr.setThreshold(1e-10);
  EXPECT_EQ(qr.rank(), base.rank);
}

TEST(BaseParameters, ReproduceFullTorquesOnTheIiwa) {
  expect_base_parameters_reproduce_torques(iiwa_tilted(), RegressorOptions{});
}

TEST(BaseParameters, ReproduceFullTorquesOnTheTree) {
  RegressorOptions o;
  o.friction = false;
  expect_base_parameters_reproduce_torques(tree(), o);
}

TEST(BaseParameters, UprightIiwaHasTheKnownStructure) {
  // Base upright, gravity along -z: joint 1 turns about gravity, so link 1's mass, first moments
  // and all its moments but I_zz never appear alone. Its I_xx, I_xy, I_xz, I_yy, I_yz and
  // m, m c_x, m c_y, m c_z are dependent columns or zero: at most 1 of link 1's 10 is kept.
  FixedBaseModel m;
  m.arm = builtin::iiwa14_paper();
  RegressorOptions o;
  o.friction = false;
  const BaseParameters base = base_parameters(m, o, 60, 5);
  int kept_link1 = 0;
  for (int c : base.independent) kept_link1 += c < 10;
  EXPECT_LE(kept_link1, 1);
}

TEST(Regressor, DoesNotAllocate) {
  const FixedBaseModel m = iiwa_tilted();
  Data d(m);
  Eigen::MatrixXd Y(m.arm.n, regressor_columns(m.arm.n));
  std::mt19937_64 rng(1);
  const State s = random_state(m.arm.n, rng);
  ASSERT_TRUE(test::allocation_counter_works());
  EXPECT_EQ(test::heap_allocations_during([&] {
              for (int k = 0; k < 10; ++k) joint_torque_regressor(m, d, s.q, s.dq, s.ddq, Y);
            }),
            0);
}

}  // namespace
}  // namespace spacehil
