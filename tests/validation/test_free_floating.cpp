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

}  // namespace
}  // namespace spacehil::validation
