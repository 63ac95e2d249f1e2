// The stacked task (two end effectors driven at once, eq. 9 with J_d stacked) on the shipped
// two-arm servicer: every cycle of the control law runs without touching the heap, and the
// commanded joint rates produce the desired twists of both end effectors through the Dynamic
// Jacobian (J_d dtheta = twist, checked outside the controller with a dense solve).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <filesystem>

#include "spacehil/control/controller.hpp"
#include "spacehil/dynamics/momentum.hpp"
#include "spacehil/io/urdf.hpp"
#include "support/allocation_counter.hpp"
#include "support/test_support.hpp"

namespace spacehil {
namespace {

std::string servicer_urdf() {
  std::filesystem::path root(__FILE__);
  if (root.is_relative()) root = std::filesystem::current_path() / root;
  return (root.parent_path().parent_path().parent_path() / "scenarios/robots/two_arm_servicer.urdf")
      .string();
}

TEST(StackedTask, NoAllocationAndBothTwistsReached) {
  ASSERT_TRUE(test::allocation_counter_works());
  const io::UrdfSystem sys = io::system_from_urdf_file(servicer_urdf());
  SystemModel model;
  model.satellite = sys.satellite;
  model.arm = sys.arm;
  const int n = model.arm.n;
  ControllerOptions o;
  o.task_n_ee = 2;
  o.task_ee = {0, 1, 2, 3};
  o.active_joints = (1u << 14) - 1u;  // the two 7-joint arms; the appendages hold
  o.velocity_limit_fraction = 1.0;
  DynamicJacobianController c(model.arm, o);
  Data d(model);
  // The shipped scenario's start (scenarios/two_arm_servicer.yaml), away from singularities.
  const double theta_deg[17] = {10, 40, 0, -70, 0, 50, 0, -10, 40, 0, -70, 0, 50, 0, 0, 20, 10};
  ASSERT_EQ(n, 17);
  VectorJ theta = VectorJ::Zero(n);
  for (int i = 0; i < n; ++i) theta[i] = theta_deg[i] * 3.14159265358979323846 / 180.0;
  const SatellitePose pose = test::random_pose(0.5);
  compute_model_plant(model, d, pose, theta);
  std::array<EndEffectorTarget, kMaxEndEffectors> targets{};
  for (int k = 0; k < 2; ++k) {
    targets[k].r_ee_des_ine = d.ee[k].r_ee_ine + Vector3d(0.01, -0.02, 0.015);
    targets[k].R_ine_ee_des = d.ee[k].R_ine_ee;
  }
  ControllerOutput out;
  out.dtheta_desired = VectorJ::Zero(n);
  const long allocations = test::heap_allocations_during([&] {
    for (int cycle = 0; cycle < 200; ++cycle) c.update(d.ee, theta, targets, 0.001, out);
  });
  EXPECT_EQ(allocations, 0);
  ASSERT_TRUE(out.valid);
  ASSERT_FALSE(out.velocity_limited);
  // Held joints do not move; the arms' rates give both desired twists.
  for (int i = 14; i < n; ++i) EXPECT_EQ(out.dtheta_desired[i], 0.0) << "joint " << i;
  Eigen::MatrixXd J(12, 14);
  Eigen::VectorXd twist(12);
  for (int k = 0; k < 2; ++k) {
    J.middleRows(6 * k, 6) = Eigen::MatrixXd(d.ee[k].J_d).leftCols(14);
    twist.segment(6 * k, 6) = out.task_twist_desired[k];
  }
  EXPECT_GT((twist).norm(), 1e-3);
  const Eigen::VectorXd dtheta = Eigen::VectorXd(out.dtheta_desired).head(14);
  if (out.damping == 0.0) {
    EXPECT_LT((J * dtheta - twist).norm(), 1e-9 * twist.norm());
    // Minimum norm: dtheta lies in the row space of J (the exact pseudo-inverse).
    const Eigen::VectorXd dtheta_pinv = J.completeOrthogonalDecomposition().solve(twist);
    EXPECT_LT((dtheta - dtheta_pinv).norm(), 1e-9 * dtheta_pinv.norm());
  } else {
    ADD_FAILURE() << "the configuration is near a singularity (damping " << out.damping
                  << "): pick one where the check is exact";
  }
}

}  // namespace
}  // namespace spacehil
