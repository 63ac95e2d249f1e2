// One robot playing one arm of a tree (robot/composite_robot.hpp, Arm arm_of_end_effector):
// - the chain of an end effector, as a serial arm, has the tree's kinematics for that end
//   effector (frame and Jacobian columns), on the shipped trees;
// - a composite whose robot is an ideal robot of that chain is the ideal robot of the whole
//   tree, step by step and exactly; its read/write allocate nothing;
// - the robot's faults and stop reach the loop, the other joints stop too.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "spacehil/io/urdf.hpp"
#include "spacehil/kinematics/kinematics.hpp"
#include "spacehil/model/error.hpp"
#include "spacehil/robot/composite_robot.hpp"
#include "support/allocation_counter.hpp"
#include "support/test_support.hpp"

namespace spacehil {
namespace {

Arm tree(const std::string& file) {
  std::filesystem::path root(__FILE__);
  if (root.is_relative()) root = std::filesystem::current_path() / root;
  return io::system_from_urdf_file(
             (root.parent_path().parent_path().parent_path() / "scenarios/robots" / file).string())
      .arm;
}

TEST(ArmOfEndEffector, ChainHasTheTreesKinematicsForThatEndEffector) {
  for (const char* file : {"two_arm_servicer.urdf", "large_spacecraft.urdf"}) {
    FixedBaseModel full;
    full.arm = tree(file);
    Data d_full(full);
    for (int k = 0; k < full.arm.n_ee; ++k) {
      std::vector<int> joints;
      FixedBaseModel sub;
      sub.arm = arm_of_end_effector(full.arm, k, joints);
      ASSERT_NO_THROW(validate(sub.arm));
      EXPECT_TRUE(sub.arm.is_serial());
      EXPECT_EQ(sub.arm.end_effectors[0].name, full.arm.end_effectors[k].name);
      // The chain is exactly the joints that move the end effector.
      int moving = 0;
      for (int i = 0; i < full.arm.n; ++i)
        moving += full.arm.supports(i, full.arm.end_effectors[k].link) ? 1 : 0;
      ASSERT_EQ(sub.arm.n, moving) << file << " ee " << k;
      Data d_sub(sub);
      for (int s = 0; s < 10; ++s) {
        const VectorJ theta = test::random_joints(full.arm);
        VectorJ theta_sub(sub.arm.n);
        for (int i = 0; i < sub.arm.n; ++i) theta_sub[i] = theta[joints[static_cast<std::size_t>(i)]];
        forward_kinematics(full, d_full, theta);
        compute_jacobians(d_full);
        forward_kinematics(sub, d_sub, theta_sub);
        compute_jacobians(d_sub);
        EXPECT_LT((d_sub.ee[0].r_ee_ine - d_full.ee[k].r_ee_ine).norm(), 1e-12);
        EXPECT_LT((d_sub.ee[0].R_ine_ee - d_full.ee[k].R_ine_ee).norm(), 1e-12);
        for (int i = 0; i < sub.arm.n; ++i)
          EXPECT_LT((d_sub.ee[0].J_m.col(i) - d_full.ee[k].J_m.col(joints[static_cast<std::size_t>(i)]))
                        .norm(),
                    1e-12);
      }
    }
  }
  std::vector<int> joints;
  EXPECT_THROW(arm_of_end_effector(tree("two_arm_servicer.urdf"), 7, joints), ModelError);
}

TEST(ArmOfEndEffector, ControllerMapIsTheTreesRestrictedToTheChain) {
  // A tree controller's axes as a random signed permutation of the tree's joints: the chain's
  // robot reads, axis by axis, what the tree's controller reads on the axes of chain joints, in
  // their order.
  Arm arm = tree("two_arm_servicer.urdf");
  std::vector<int> order(static_cast<std::size_t>(arm.n));
  for (int k = 0; k < arm.n; ++k) order[static_cast<std::size_t>(k)] = (5 * k + 3) % arm.n;  // 5 is prime to n
  test::rng().seed(3);
  for (int k = 0; k < arm.n; ++k) {
    arm.controller_joint_order[static_cast<std::size_t>(k)] = order[static_cast<std::size_t>(k)];
    arm.controller_joint_sign[static_cast<std::size_t>(k)] = test::uniform(-1.0, 1.0) < 0.0 ? -1.0 : 1.0;
  }
  ASSERT_NO_THROW(validate(arm));
  ASSERT_FALSE(arm.controller_order_is_identity());
  for (int e = 0; e < arm.n_ee; ++e) {
    std::vector<int> joints;
    const Arm sub = arm_of_end_effector(arm, e, joints);
    ASSERT_NO_THROW(validate(sub));
    const VectorJ theta = test::random_joints(arm);
    VectorJ theta_sub(sub.n), reading(arm.n), reading_sub(sub.n);
    for (int i = 0; i < sub.n; ++i) theta_sub[i] = theta[joints[static_cast<std::size_t>(i)]];
    model_to_controller(arm, theta, reading);
    model_to_controller(sub, theta_sub, reading_sub);
    std::vector<double> expected;
    for (int k = 0; k < arm.n; ++k)
      if (std::find(joints.begin(), joints.end(), order[static_cast<std::size_t>(k)]) != joints.end())
        expected.push_back(reading[k]);
    ASSERT_EQ(expected.size(), static_cast<std::size_t>(sub.n));
    for (int k = 0; k < sub.n; ++k) EXPECT_EQ(reading_sub[k], expected[static_cast<std::size_t>(k)]) << "ee " << e << " axis " << k;
  }
}

TEST(CompositeRobot, WithAnIdealChainItIsTheIdealTree) {
  ASSERT_TRUE(test::allocation_counter_works());
  const Arm arm = tree("two_arm_servicer.urdf");
  std::vector<int> joints;
  const Arm left = arm_of_end_effector(arm, 0, joints);
  const VectorJ theta0 = test::random_joints(arm);
  VectorJ theta0_left(left.n);
  for (int i = 0; i < left.n; ++i) theta0_left[i] = theta0[joints[static_cast<std::size_t>(i)]];
  CompositeRobot composite(arm, theta0, std::make_unique<IdealRobot>(left, theta0_left), joints);
  IdealRobot reference(arm, theta0);
  EXPECT_EQ(composite.n(), arm.n);
  EXPECT_EQ(composite.name(), "ideal+ideal");
  RobotState a, b;
  a.theta_measured = a.theta_commanded = a.tau_measured = VectorJ::Zero(arm.n);
  b = a;
  RobotCommand cmd;
  long allocations = 0;
  for (int step = 0; step < 50; ++step) {
    cmd.dtheta_desired = test::random_joint_velocities(arm.n, 0.5);
    allocations += test::heap_allocations_during([&] {
      composite.read(a);
      composite.write(cmd);
      composite.advance(0.001);
    });
    reference.read(b);
    reference.write(cmd);
    reference.advance(0.001);
    ASSERT_EQ(a.t, b.t);
    // The chain's joints come from its robot, the others from the ideal part: same numbers.
    EXPECT_LT((a.theta_measured - b.theta_measured).cwiseAbs().maxCoeff(), 1e-15) << step;
  }
  EXPECT_EQ(allocations, 0);
  // The robot's own flange is the chain's end effector, in the robot's base frame.
  FixedBaseModel fb;
  fb.arm = arm;
  Data d(fb);
  forward_kinematics(fb, d, a.theta_measured);
  EXPECT_LT((a.r_flange_base - d.ee[0].r_ee_ine).norm(), 1e-12);
  // A wrong-sized command is refused; stop() stops both parts.
  RobotCommand bad;
  bad.dtheta_desired = VectorJ::Zero(3);
  EXPECT_EQ(composite.write(bad), RobotStatus::Fault);
  composite.stop();
  composite.read(a);
  const VectorJ before = a.theta_measured;
  composite.advance(0.1);
  composite.read(a);
  EXPECT_EQ(a.theta_measured, before);
}

// A robot that loses its link after a few reads.
class FlakyRobot final : public RobotInterface {
 public:
  explicit FlakyRobot(int n) : n_(n) {}
  int n() const override { return n_; }
  std::string name() const override { return "flaky"; }
  RobotStatus read(RobotState& s) override {
    s.theta_measured = s.theta_commanded = s.tau_measured = VectorJ::Zero(n_);
    s.t = 0.001 * reads_;
    return ++reads_ > 3 ? RobotStatus::ConnectionLost : RobotStatus::Ok;
  }
  RobotStatus write(const RobotCommand&) override { return RobotStatus::Ok; }
  void stop() override { stopped = true; }
  std::string error() const override { return "no message for 5 ms"; }
  bool stopped = false;

 private:
  int n_;
  int reads_ = 0;
};

TEST(CompositeRobot, TheRobotsFaultsReachTheLoop) {
  const Arm arm = tree("two_arm_servicer.urdf");
  std::vector<int> joints;
  const Arm right = arm_of_end_effector(arm, 1, joints);
  auto flaky = std::make_unique<FlakyRobot>(right.n);
  FlakyRobot* raw = flaky.get();
  CompositeRobot composite(arm, VectorJ::Zero(arm.n), std::move(flaky), joints);
  RobotState s;
  for (int i = 0; i < 3; ++i) EXPECT_EQ(composite.read(s), RobotStatus::Ok);
  EXPECT_EQ(composite.read(s), RobotStatus::ConnectionLost);
  EXPECT_EQ(composite.error(), "no message for 5 ms");
  composite.stop();
  EXPECT_TRUE(raw->stopped);
  EXPECT_THROW(CompositeRobot(arm, VectorJ::Zero(arm.n), std::make_unique<FlakyRobot>(3), joints),
               std::invalid_argument);
}

}  // namespace
}  // namespace spacehil
