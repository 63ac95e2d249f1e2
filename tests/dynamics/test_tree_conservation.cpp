// A kinematic tree (two arms, one with a prismatic joint, and a jointed appendage) driven by
// joint torques from rest in zero gravity: momentum stays zero and kinetic energy equals the
// joint work, to the integrator's order (RK4: the error falls by 5^4 from h = 5 ms to 1 ms).
// The algorithms on the tree meet a conservation law, not our own earlier numbers.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "spacehil/dynamics/floating_state.hpp"
#include "spacehil/dynamics/integrators.hpp"
#include "spacehil/dynamics/momentum.hpp"
#include "spacehil/dynamics/rigid_body_dynamics.hpp"
#include "spacehil/kinematics/kinematics.hpp"
#include "spacehil/model/rotations.hpp"
#include "support/allocation_counter.hpp"

#include <Eigen/Cholesky>
#include <iostream>
#include <random>

namespace spacehil {
namespace {

Link body(const std::string& name, int parent, const Vector3d& p, const Matrix3d& R, double m,
          JointType type = JointType::Revolute) {
  Link L;
  L.name = name;
  L.joint_name = name + "_joint";
  L.parent = parent;
  L.type = type;
  L.p_parent_link = p;
  L.R_parent_link = R;
  L.inertia.mass = m;
  L.inertia.com_F = Vector3d(0.02, -0.01, 0.15);
  L.inertia.I_com_F = Vector3d(0.05, 0.06, 0.02).asDiagonal() * m;
  return L;
}

SystemModel tree_system() {
  SystemModel s;
  s.satellite.mass = 150.0;
  s.satellite.I_com_sat << 12.0, 0.4, -0.2, 0.4, 15.0, 0.3, -0.2, 0.3, 10.0;
  s.satellite.r_q_sat = Vector3d(0.3, 0.1, -0.2);
  Arm& a = s.arm;
  a.name = "tree";
  const Matrix3d Rx = rot_x(1.5707963267948966), Ry = rot_y(-1.2);
  a.links[0] = body("a1", -1, Vector3d(0.5, 0.3, 0.0), Ry, 5.0);
  a.links[1] = body("a2", 0, Vector3d(0.0, 0.0, 0.3), Rx, 4.0);
  a.links[2] = body("a3", 1, Vector3d(0.4, 0.0, 0.0), Matrix3d::Identity(), 3.0);
  a.links[3] = body("b1", -1, Vector3d(0.5, -0.3, 0.0), Ry.transpose(), 5.0);
  a.links[4] = body("b2", 3, Vector3d(0.0, 0.0, 0.3), Rx, 4.0, JointType::Prismatic);
  a.links[5] = body("b3", 4, Vector3d(0.0, 0.0, 0.4), Rx.transpose(), 3.0);
  a.links[6] = body("panel", -1, Vector3d(-0.6, 0.0, 0.2), Rx, 8.0);
  a.n = 7;
  a.n_ee = 2;
  a.end_effectors[0] = {"a_tip", 2, Matrix3d::Identity(), Vector3d(0.3, 0.0, 0.0)};
  a.end_effectors[1] = {"b_tip", 5, Matrix3d::Identity(), Vector3d(0.0, 0.0, 0.3)};
  validate(s);
  return s;
}

struct Figures {
  double momentum = 0.0;  // max |[P; L]| over the run
  double energy = 0.0;    // max |T - W| / max W
  double moved = 0.0;     // max |dtheta|
};

Figures run(const SystemModel& m, double h) {
  const int n = m.arm.n;
  FloatingDynamics dyn(m);
  const int ns = dyn.state_size();
  StateVector x(ns + 1);  // + the work of the joint torques
  VectorJ theta = VectorJ::Zero(n);
  theta << 0.2, -0.4, 0.7, -0.3, 0.1, 0.5, 0.3;
  StateVector xs(ns);
  pack_floating_state(SatellitePose{}, theta, VectorV::Zero(6 + n), xs);
  x.head(ns) = xs;
  x[ns] = 0.0;
  auto torque = [&](double t) {
    VectorJ tau(n);
    for (int i = 0; i < n; ++i) tau[i] = 0.1 * (1.0 + 0.3 * i) * std::sin((0.7 + 0.37 * i) * t);
    return tau;
  };
  auto f = [&](double t, const StateVector& y, StateVector& dy) {
    const VectorJ tau = torque(t);
    StateVector ys = y.head(ns), dys(ns);
    dyn.derivative(ys, tau, dys);
    dy.resize(ns + 1);
    dy.head(ns) = dys;
    dy[ns] = tau.dot(y.segment(floating_index::joint_velocity(n), n));
  };
  FixedStepIntegrator rk4(FixedStepMethod::Rk4);
  Data d(m);
  Figures fig;
  double W_max = 0.0;
  const int steps = static_cast<int>(std::lround(2.0 / h));
  for (int k = 0; k <= steps; ++k) {
    SatellitePose pose;
    VectorV q_v;
    unpack_floating_state(x.head(ns), n, pose, theta, q_v);
    compute_model_plant(m, d, pose, theta);
    fig.momentum = std::max(fig.momentum, momentum(d, q_v).norm());
    const double T = kinetic_energy(m, d, q_v);
    fig.energy = std::max(fig.energy, std::fabs(T - x[ns]));
    W_max = std::max(W_max, std::fabs(x[ns]));
    fig.moved = std::max(fig.moved, q_v.tail(n).cwiseAbs().maxCoeff());
    if (k < steps) {
      rk4.step(f, k * h, x, h);
      normalize_attitude(x);
    }
  }
  fig.energy /= W_max;
  return fig;
}

TEST(TreeConservation, MomentumAndEnergyToTheIntegratorsOrder) {
  const SystemModel m = tree_system();
  const Figures coarse = run(m, 0.005), fine = run(m, 0.001);
  std::printf("[tree, RK4] max |P;L| %.3e (5 ms) %.3e (1 ms); max |T-W|/W %.3e %.3e; max "
              "|dtheta| %.3f\n",
              coarse.momentum, fine.momentum, coarse.energy, fine.energy, coarse.moved);
  EXPECT_GT(coarse.moved, 0.3);  // the tree really moves
  EXPECT_LT(coarse.momentum, 1e-6);
  EXPECT_LT(coarse.energy, 1e-6);
  const double order4 = std::pow(5.0, 4) / 3.0;
  EXPECT_GT(coarse.momentum / fine.momentum, order4);
  EXPECT_GT(coarse.energy / fine.energy, order4);
}

}  // namespace
// Trees take the articulated-body algorithm: it must equal M^-1 (Q - C q_v - G) from the CRBA
// and the RNEA (an independent route), with gravity, a satellite wrench and a payload, and use
// no heap.
TEST(TreeConservation, ArticulatedBodyEqualsMassMatrixRouteWithoutAllocation) {
  SystemModel m = tree_system();
  m.gravity_ine = Vector3d(0.3, -9.0, 1.2);
  Data d(m);
  d.payload[1].attached = true;
  d.payload[1].inertia = {2.5, Vector3d(0.05, 0.0, 0.1), Vector3d(0.02, 0.03, 0.01).asDiagonal()};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    const int n = m.arm.n;
    SatellitePose pose;
    pose.r_s_ine = Vector3d(u(rng), u(rng), u(rng));
    pose.R_ine_sat = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
    VectorJ theta(n);
    VectorV q_v(6 + n), Q(6 + n);
    for (int i = 0; i < n; ++i) theta[i] = u(rng);
    for (int i = 0; i < 6 + n; ++i) q_v[i] = u(rng), Q[i] = 5.0 * u(rng);
    EXPECT_EQ(test::heap_allocations_during([&] { forward_dynamics(m, d, pose, theta, q_v, Q); }), 0);
    const VectorV qdd = d.qdd;
    crba(m, d, pose, theta);
    const MatrixVV M = d.M;
    nonlinear_effects(m, d, pose, theta, q_v);
    const VectorV ref = M.llt().solve(Q - d.nle);
    worst = std::max(worst, (qdd - ref).norm() / ref.norm());
  }
  std::cout << "[ tree ABA vs CRBA + RNEA ] worst relative difference " << worst << "\n";
  EXPECT_LT(worst, 1e-12);
}

}  // namespace spacehil
