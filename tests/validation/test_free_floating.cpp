// The post-test free-floating simulation: eq. 4 torques (our core) against MuJoCo's forward
// dynamics, momentum conservation, and the open-loop simulation against a known trajectory.
#include <gtest/gtest.h>

#include <cmath>

#include "spacehil/dynamics/momentum.hpp"
#include "spacehil/mujoco/mujoco_model.hpp"
#include "spacehil/kinematics/kinematics.hpp"
#include "spacehil/model/builtin.hpp"
#include "spacehil/validation/free_floating.hpp"
#include "support/test_support.hpp"

namespace spacehil::validation {
namespace {

// theta(t) = theta0 + A sin(w t + phi): smooth, known derivatives.
class SineTrajectory final : public TrajectoryApproximation {
 public:
  explicit SineTrajectory(const VectorJ& theta0) : theta0_(theta0) { n_ = static_cast<int>(theta0.size()); }
  void evaluate(double t, VectorJ& th, VectorJ& dth, VectorJ& ddth) const override {
    th.resize(n_);
    dth.resize(n_);
    ddth.resize(n_);
    for (int j = 0; j < n_; ++j) {
      const double A = 0.3 / (1 + j), w = 0.8 + 0.3 * j, phi = 0.4 * j;
      th[j] = theta0_[j] + A * (std::sin(w * t + phi) - std::sin(phi));
      dth[j] = A * w * std::cos(w * t + phi);
      ddth[j] = -A * w * w * std::sin(w * t + phi);
    }
  }
  std::string name() const override { return "sine"; }

 private:
  VectorJ theta0_;
};

TEST(FreeFloatingInverseDynamics, MujocoForwardDynamicsReturnsTheRequestedJointAccelerations) {
  const SystemModel model = builtin::paper_system();
  FreeFloatingInverseDynamics id(model);
  mujoco::MjcfOptions mo;
  mo.motors = false;
  mujoco::MujocoModel mj(model, mo);
  for (int trial = 0; trial < 50; ++trial) {
    const VectorJ th = test::random_joints(model.arm);
    const VectorJ dth = test::random_joint_velocities(7, 1.0);
    const VectorJ ddth = test::random_joint_velocities(7, 3.0);
    const VectorJ tau = id.torques(th, dth, ddth);
    // The same state at a random pose: torques must not depend on it.
    const SatellitePose pose = test::random_pose(2.0);
    VectorV q_v(13), Q = VectorV::Zero(13);
    q_v << pose.R_ine_sat * id.satellite_velocity().head<3>(),
        pose.R_ine_sat * id.satellite_velocity().tail<3>(), dth;
    Q.tail(7) = tau;
    mj.clear_inputs();
    mj.set_state(pose, th, q_v);
    mj.set_generalized_force(Q);
    mj.forward();
    const VectorV acc = mj.acceleration();
    EXPECT_LT((acc.tail(7) - ddth).cwiseAbs().maxCoeff(), 1e-9 * (1 + ddth.cwiseAbs().maxCoeff()))
        << "trial " << trial;
    Vector6d a_ine;
    a_ine << pose.R_ine_sat * id.satellite_acceleration().head<3>(),
        pose.R_ine_sat * id.satellite_acceleration().tail<3>();
    EXPECT_LT((acc.head<6>() - a_ine).cwiseAbs().maxCoeff(), 1e-9 * (1 + a_ine.cwiseAbs().maxCoeff()));
  }
}

// Open loop: the simulated joints follow the trajectory whose torques drive them, to the
// integrator's accuracy (3rd order: halving the step divides the error by ~8), and the
// momentum stays zero.
TEST(FreeFloatingSimulation, FollowsAKnownTrajectoryToThirdOrder) {
  const SystemModel model = builtin::paper_system();
  const SineTrajectory traj(builtin::paper_scenario().theta_initial);
  SatellitePose initial;
  double err[2], mom[2];
  for (int k = 0; k < 2; ++k) {
    FreeFloatingSimOptions o;
    o.step = k == 0 ? 0.01 : 0.005;
    const auto r = simulate_free_floating(model, traj, initial, 0.0, 4.0, o);
    double e = 0.0;
    VectorJ th, dth, ddth;
    for (std::size_t i = 0; i < r.sim.t.size(); ++i) {
      traj.evaluate(r.sim.t[i], th, dth, ddth);
      e = std::max(e, (r.sim.theta.row(static_cast<Eigen::Index>(i)).transpose() - th).cwiseAbs().maxCoeff());
    }
    err[k] = e;
    mom[k] = r.momentum.cwiseAbs().maxCoeff();
  }
  EXPECT_LT(err[1], 1e-5);
  EXPECT_GT(err[0] / err[1], 6.0);
  EXPECT_LT(err[0] / err[1], 10.0);
  // Momentum is conserved up to the integration error, which shrinks with the step.
  EXPECT_LT(mom[1], 1e-7);
  EXPECT_GT(mom[0] / mom[1], 3.0);
}

// A grasped target (docs/capture.md): a payload on the end effector, in MuJoCo a body welded to
// the flange that MuJoCo merges by its own rules.
FreeFloatingSystem grasped_system(double momentum_scale) {
  FreeFloatingSystem s;
  s.payload_ee = 0;
  s.payload.mass = 60.0;
  s.payload.com_F = Vector3d(0.02, -0.03, 0.33);
  const Matrix3d R = test::random_rotation();
  s.payload.I_com_F = R * Vector3d(2.0, 2.5, 3.5).asDiagonal() * R.transpose();
  s.P_ine = test::random_vector3(momentum_scale);
  s.L_O_ine = test::random_vector3(momentum_scale);
  return s;
}

// Momentum [P; L about the origin] of MuJoCo's state from MuJoCo alone (mj_subtreeVel of the
// satellite body, the root of the whole system).
Vector6d mujoco_momentum(mujoco::MujocoModel& mj) {
  const mjModel* m = mj.model();
  mjData* d = mj.data();
  mj_forward(m, d);
  mj_subtreeVel(m, d);
  const int b = 1;  // the satellite: the world's only child body that moves
  const double mass = m->body_subtreemass[b];
  const Vector3d c(d->subtree_com[3 * b], d->subtree_com[3 * b + 1], d->subtree_com[3 * b + 2]);
  const Vector3d P = mass * Vector3d(d->subtree_linvel[3 * b], d->subtree_linvel[3 * b + 1],
                                     d->subtree_linvel[3 * b + 2]);
  const Vector3d L_c(d->subtree_angmom[3 * b], d->subtree_angmom[3 * b + 1], d->subtree_angmom[3 * b + 2]);
  return (Vector6d() << P, L_c + c.cross(P)).finished();
}

// Eq. 4 and eq. 7 in their general form with a payload: the satellite velocity carries the
// system's momentum (MuJoCo's own subtree momentum says so) and MuJoCo's forward dynamics of
// the welded model, driven by our torques, returns the requested joint accelerations and our
// satellite acceleration.
TEST(FreeFloatingInverseDynamics, WithPayloadAndMomentumAgreesWithMujoco) {
  const SystemModel model = builtin::paper_system();
  for (int trial = 0; trial < 20; ++trial) {
    const FreeFloatingSystem sys = grasped_system(5.0);
    FreeFloatingInverseDynamics id(model, sys);
    mujoco::MjcfOptions mo;
    mo.motors = false;
    mo.payload_ee = sys.payload_ee;
    mo.payload = sys.payload;
    mujoco::MujocoModel mj(model, mo);
    const VectorJ th = test::random_joints(model.arm);
    const VectorJ dth = test::random_joint_velocities(7, 0.5);
    const VectorJ ddth = test::random_joint_velocities(7, 2.0);
    const SatellitePose pose = test::random_pose(2.0);
    const VectorJ tau = id.torques(pose, th, dth, ddth);
    VectorV q_v(13), Q = VectorV::Zero(13);
    q_v << id.satellite_velocity(), dth;
    mj.clear_inputs();
    mj.set_state(pose, th, q_v);
    const Vector6d h = mujoco_momentum(mj);
    const Vector6d h_sys = (Vector6d() << sys.P_ine, sys.L_O_ine).finished();
    EXPECT_LT((h - h_sys).norm(), 1e-9 * h_sys.norm()) << "trial " << trial;
    Q.tail(7) = tau;
    mj.set_generalized_force(Q);
    mj.forward();
    const VectorV acc = mj.acceleration();
    EXPECT_LT((acc.tail(7) - ddth).cwiseAbs().maxCoeff(), 1e-9 * (1 + ddth.cwiseAbs().maxCoeff()))
        << "trial " << trial;
    EXPECT_LT((acc.head<6>() - id.satellite_acceleration()).cwiseAbs().maxCoeff(),
              1e-9 * (1 + id.satellite_acceleration().cwiseAbs().maxCoeff()));
  }
  // Without the payload in our model the torques differ by far more: the check sees it.
  const FreeFloatingSystem sys = grasped_system(5.0);
  FreeFloatingSystem bare = sys;
  bare.payload_ee = -1;
  FreeFloatingInverseDynamics with(model, sys), without(model, bare);
  const VectorJ th = test::random_joints(model.arm), dth = test::random_joint_velocities(7, 0.5),
                ddth = test::random_joint_velocities(7, 2.0);
  const SatellitePose pose = test::random_pose(2.0);
  EXPECT_GT((with.torques(pose, th, dth, ddth) - without.torques(pose, th, dth, ddth)).norm(), 1.0);
}

// The open-loop simulation with a payload and momentum: the simulated state keeps the system's
// momentum (our eq. 6 of MuJoCo's state) and the joints follow the trajectory.
TEST(FreeFloatingSimulation, KeepsTheMomentumOfAGraspedSystem) {
  const SystemModel model = builtin::paper_system();
  const SineTrajectory traj(builtin::paper_scenario().theta_initial);
  const FreeFloatingSystem sys = grasped_system(3.0);
  FreeFloatingSimOptions o;
  o.step = 0.005;
  o.end_at_t1 = true;
  const auto r = simulate_free_floating(model, traj, test::random_pose(1.0), 0.0, 2.0031, o, sys);
  EXPECT_NEAR(r.sim.t.back(), 2.0031, 1e-12);  // the shorter last step
  EXPECT_LT(r.momentum.cwiseAbs().maxCoeff(), 1e-6 * (sys.P_ine.norm() + sys.L_O_ine.norm()));
  VectorJ th, dth, ddth;
  double e = 0.0;
  for (std::size_t i = 0; i < r.sim.t.size(); ++i) {
    traj.evaluate(r.sim.t[i], th, dth, ddth);
    e = std::max(e, (r.sim.theta.row(static_cast<Eigen::Index>(i)).transpose() - th).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(e, 1e-5);
}

}  // namespace
}  // namespace spacehil::validation
