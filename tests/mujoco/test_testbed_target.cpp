// A capture's target in the MuJoCo test-bed's scene (issue 14): a kinematic mocap body that the
// loop moves, each cycle, to where the model says the target is relative to the robot base.
// Checked against an independent composition: MuJoCo's own flange pose in its world, times the
// model's end-effector pose inverted, times the model's target pose (inertial), all as logged;
// no satellite pose or mounting enters it, so a wrong mounting, a swapped frame or a cycle's lag
// in the loop's composition shows. And the body is invisible to the physics.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <vector>

#include "spacehil/io/scenario_yaml.hpp"
#include "spacehil/model/rotations.hpp"
#include "spacehil/mujoco/testbed.hpp"
#include "spacehil/runtime/hil_loop.hpp"

using namespace spacehil;
namespace fs = std::filesystem;

namespace {

fs::path repo_root() { return fs::path(__FILE__).parent_path().parent_path().parent_path(); }

// Records, at each write (after the loop has placed the target), the mocap pose and MuJoCo's
// flange pose in its world: both belong to the measurement of this cycle.
class RecordingRobot final : public SimulatedRobot {
 public:
  explicit RecordingRobot(MujocoTestbed& tb) : tb_(tb) {}
  int n() const override { return tb_.n(); }
  std::string name() const override { return tb_.name(); }
  RobotStatus read(RobotState& s) override { return tb_.read(s); }
  RobotStatus write(const RobotCommand& c) override {
    Sample s;
    tb_.target_pose_world(s.R_world_target, s.r_target_world);
    tb_.mujoco().site_pose(tb_.mujoco().ee_site(), s.R_world_flange, s.r_flange_world);
    samples.push_back(s);
    return tb_.write(c);
  }
  void stop() override { tb_.stop(); }
  void show_target(const Matrix3d& R, const Vector3d& r) override { tb_.show_target(R, r); }
  void advance(double dt) override { tb_.advance(dt); }
  struct Sample {
    Matrix3d R_world_target, R_world_flange;
    Vector3d r_target_world, r_flange_world;
  };
  std::vector<Sample> samples;

 private:
  MujocoTestbed& tb_;
};

Scenario capture_scenario() {
  Scenario sc = io::load_scenario_file(
      (repo_root() / "scenarios/capture/major_axis_spin_mujoco.yaml").string());
  // A mounting with an offset as well as the iiwa's rotation, and a satellite that starts away
  // from the origin turned: every term of the composition matters.
  sc.system.satellite.r_q_sat = Vector3d(0.12, -0.05, 0.2);
  sc.satellite_initial.r_s_ine = Vector3d(0.3, -0.2, 0.1);
  sc.satellite_initial.R_ine_sat = rot_z(0.3) * rot_x(-0.2);
  sc.target_body.r_ine += Vector3d(0.3, -0.2, 0.1);
  sc.duration = 1.0;
  return sc;
}

MujocoTestbedSettings with_target(const Scenario& sc) {
  MujocoTestbedSettings s;
  s.target_half_extents = sc.target_body.half_extents;
  return s;
}

}  // namespace

TEST(TestbedTarget, MocapBodyIsWhereTheModelSaysRelativeToTheRobotBase) {
  const Scenario sc = capture_scenario();
  ASSERT_TRUE(sc.target_body.enabled);
  ASSERT_EQ(sc.testbed.encoder_noise_std, 0.0);  // theta_measured = MuJoCo's qpos
  MujocoTestbed tb(sc.system.arm, sc.theta_initial, sc.testbed, sc.seed, with_target(sc));
  ASSERT_TRUE(tb.has_target());
  RecordingRobot robot(tb);
  SimulatedTimePacer pacer(robot);
  std::vector<LogRecord> log;
  LoopOptions opt;
  opt.log = [&](const LogRecord& r) {
    log.push_back(r);
    return true;
  };
  const RunSummary s = run_hil_loop(sc, robot, pacer, opt);
  ASSERT_EQ(s.status, RunStatus::Completed) << s.message;
  ASSERT_EQ(log.size(), robot.samples.size());
  ASSERT_GT(log.size(), 100u);
  double worst_r = 0.0, worst_R = 0.0, moved = 0.0;
  for (std::size_t k = 0; k < log.size(); ++k) {
    const LogRecord& rec = log[k];
    const RecordingRobot::Sample& m = robot.samples[k];
    const Vector3d r_ee(rec.r_ee_ine[0], rec.r_ee_ine[1], rec.r_ee_ine[2]);
    const Matrix3d R_ee = matrix_from_euler_zyx(
        Vector3d(rec.Theta_ee_ine[0], rec.Theta_ee_ine[1], rec.Theta_ee_ine[2]));
    const Vector3d r_t(rec.r_target_ine[0], rec.r_target_ine[1], rec.r_target_ine[2]);
    const Matrix3d R_t = Eigen::Quaterniond(rec.q_ine_target[0], rec.q_ine_target[1],
                                            rec.q_ine_target[2], rec.q_ine_target[3])
                             .normalized()
                             .toRotationMatrix();
    // world <- flange (MuJoCo) <- inertial (the model's end effector, inverted) <- target.
    const Matrix3d R_expect = m.R_world_flange * R_ee.transpose() * R_t;
    const Vector3d r_expect = m.r_flange_world + m.R_world_flange * R_ee.transpose() * (r_t - r_ee);
    worst_r = std::max(worst_r, (m.r_target_world - r_expect).norm());
    worst_R = std::max(worst_R, (m.R_world_target - R_expect).norm());
    moved = std::max(moved, (m.r_target_world - robot.samples[0].r_target_world).norm());
  }
  EXPECT_LT(worst_r, 1e-9);
  EXPECT_LT(worst_R, 1e-9);
  EXPECT_GT(moved, 1e-3);  // the target did move in the scene (its velocity and the arm's pull)

  // MuJoCo's kinematics carry the mocap pose into the body's world pose (what a render draws).
  mjData* d = tb.mujoco().data();
  mj_kinematics(tb.mujoco().model(), d);
  const int body = tb.mujoco().id(mjOBJ_BODY, mujoco::kTargetBody);
  Matrix3d R;
  Vector3d r;
  tb.target_pose_world(R, r);
  EXPECT_LT((Vector3d(d->xpos[3 * body], d->xpos[3 * body + 1], d->xpos[3 * body + 2]) - r).norm(),
            1e-12);
}

TEST(TestbedTarget, TheBodyIsInvisibleToThePhysicsAndAbsentWithoutATarget) {
  const Scenario sc = capture_scenario();
  MujocoTestbed with(sc.system.arm, sc.theta_initial, sc.testbed, sc.seed, with_target(sc));
  MujocoTestbed without(sc.system.arm, sc.theta_initial, sc.testbed, sc.seed);
  EXPECT_FALSE(without.has_target());
  RobotCommand c;
  c.dtheta_desired = VectorJ::Constant(sc.system.arm.n, 0.05);
  for (int k = 0; k < 200; ++k) {
    // The box sweeps through the arm: contacts are off and it has no joint, so nothing changes.
    const Vector3d r_t_base(0.4 * std::sin(0.05 * k), 0.0, 0.6);
    with.show_target(rot_y(0.01 * k), r_t_base);
    without.show_target(rot_y(0.01 * k), r_t_base);  // ignored
    ASSERT_EQ(with.write(c), RobotStatus::Ok);
    ASSERT_EQ(without.write(c), RobotStatus::Ok);
    with.advance(0.005);
    without.advance(0.005);
  }
  EXPECT_EQ((with.theta_true() - without.theta_true()).norm(), 0.0);
  RobotState a, b;
  with.read(a);
  without.read(b);
  EXPECT_EQ((a.tau_measured - b.tau_measured).norm(), 0.0);
  Matrix3d R;
  Vector3d r;
  with.target_pose_world(R, r);
  const Matrix3d& R_wb = sc.testbed.R_world_base;
  EXPECT_LT((r - R_wb * Vector3d(0.4 * std::sin(0.05 * 199), 0.0, 0.6)).norm(), 1e-15);
  EXPECT_LT((R - R_wb * rot_y(0.01 * 199)).norm(), 1e-12);
}
