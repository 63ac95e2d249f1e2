// Our two FRI implementations, written independently from the same facts sheet, against each
// other over loopback: the FRI client robot (fri_robot.hpp, what `spacehil run --robot fri`
// uses) drives the virtual test-bed's FRI controller (fri_controller.hpp, `spacehil testbed`)
// through a whole session. The client commands joint velocities; the MuJoCo robot must move
// by their integral, in the model's joint convention on both sides (the sign map applied at
// each wire and undone at the other).
#include <gtest/gtest.h>

#include <pthread.h>
#include <sched.h>

#include <cmath>
#include <thread>

#include <mujoco/mujoco.h>

#include "spacehil/model/builtin.hpp"
#include "spacehil/fri/fri_controller.hpp"
#include "spacehil/fri/fri_robot.hpp"

namespace spacehil {
namespace {

// MuJoCo's own reading of the arm's joint j, by the joint's name in MuJoCo's model.
double mujoco_joint(const MujocoTestbed& bed, int j) {
  const mjModel* m = bed.mujoco().model();
  const int id = mj_name2id(m, mjOBJ_JOINT, bed.model().arm.links[j].joint_name.c_str());
  return id < 0 ? std::nan("") : bed.mujoco().data()->qpos[m->jnt_qposadr[id]];
}

void drive_testbed_over_fri(const Arm& arm) {
  const VectorJ theta0 = builtin::paper_scenario().theta_initial;
  MujocoTestbed bed(arm, theta0, TestbedOptions{}, 5);
  // The client binds a free port and keeps to the first controller it hears (no host given);
  // the controller sends to that port from another free one.
  FriOptions fo;
  fo.client_port = 0;
  fo.connect_timeout = 3.0;
  // What is tested is the interplay, not the timeout: a 5 ms stall of this shared machine under
  // a parallel ctest must not end the session (the README's advice for shared VMs).
  fo.receive_timeout = 0.1;
  FriRobot client(arm, fo, FriEndpoint{});
  fri::FriControllerOptions co;
  co.client_port = client.local_port();
  co.local_port = 0;
  fri::RobotApplicationOptions app;
  app.overlay_after = 0.0;  // the robot application starts the overlay as soon as it can
  app.retry_after_abort = true;  // and again should a quality dip abort it before the client commands
  fri::FriController controller(bed, co, app);
  std::atomic<bool> stop{false};
  fri::FriRunOptions ro;
  std::thread loop([&] { fri::run_fri_controller(controller, ro, stop); });
  struct Join {  // a failed ASSERT must not leave the loop thread running
    std::atomic<bool>& stop;
    std::thread& t;
    ~Join() {
      stop.store(true);
      if (t.joinable()) t.join();
    }
  } join{stop, loop};
  // The client side runs as a real-time HIL loop would (SCHED_FIFO below the controller): at
  // normal priority, on a loaded machine, its answers miss the 1 ms deadline and the
  // controller rightly aborts the overlay.
  sched_param sp{};
  sp.sched_priority = 70;
  const bool fifo = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0;
  struct Restore {
    bool on;
    ~Restore() {
      sched_param normal{};
      if (on) pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal);
    }
  } restore{fifo};

  RobotState s;
  const RobotStatus first = client.read(s);  // returns in COMMANDING_ACTIVE
  if (first != RobotStatus::Ok) {
    stop.store(true);
    loop.join();
    fri::FriEvent e;
    while (controller.next_event(e)) std::printf("  %s\n", fri::describe(e).c_str());
    FAIL() << client.error();
  }
  const VectorJ start = s.theta_measured;
  EXPECT_LT((start - theta0).cwiseAbs().maxCoeff(), 1e-3) << "the model-convention state arrived";
  RobotCommand cmd;
  cmd.dtheta_desired = VectorJ::Zero(7);
  cmd.dtheta_desired[1] = 0.1;   // A2 (sign-flipped at the wire)
  cmd.dtheta_desired[5] = -0.2;  // A6 (sign-flipped)
  const int cycles = 500;        // 0.5 s at 1 ms
  for (int k = 0; k < cycles; ++k) {
    ASSERT_EQ(client.write(cmd), RobotStatus::Ok) << client.error();
    ASSERT_EQ(client.read(s), RobotStatus::Ok) << client.error();
  }
  cmd.dtheta_desired.setZero();
  for (int k = 0; k < 100; ++k) {
    ASSERT_EQ(client.write(cmd), RobotStatus::Ok) << client.error();
    ASSERT_EQ(client.read(s), RobotStatus::Ok) << client.error();
  }
  const VectorJ moved = s.theta_measured - start;
  // 0.1 rad/s and -0.2 rad/s for 0.5 s: 0.05 and -0.1 rad, within a few command periods; in
  // MuJoCo's joints of those names too.
  EXPECT_NEAR(moved[1], 0.05, 2e-3);
  EXPECT_NEAR(moved[5], -0.10, 2e-3);
  for (int j : {0, 2, 3, 4, 6}) EXPECT_LT(std::abs(moved[j]), 5e-4) << j;
  EXPECT_NEAR(mujoco_joint(bed, 1) - theta0[1], 0.05, 2e-3);
  EXPECT_NEAR(mujoco_joint(bed, 5) - theta0[5], -0.10, 2e-3);
  for (int j : {0, 2, 3, 4, 6}) EXPECT_LT(std::abs(mujoco_joint(bed, j) - theta0[j]), 5e-4) << j;
  EXPECT_EQ(controller.state(), fri::COMMANDING_ACTIVE);
  EXPECT_EQ(controller.counters().commands_clamped.load(), 0u);
  EXPECT_EQ(controller.counters().foreign.load() + controller.counters().invalid.load(), 0u);
  EXPECT_EQ(client.stats().foreign_dropped + client.stats().invalid_dropped, 0u);
  // The controller closes the session: the client sees IDLE and ends its run.
  stop.store(true);
  RobotStatus last = RobotStatus::Ok;
  for (int k = 0; k < 20 && last == RobotStatus::Ok; ++k) {
    client.write(cmd);
    last = client.read(s);
  }
  loop.join();
  EXPECT_EQ(last, RobotStatus::ConnectionLost) << client.error();
  EXPECT_NE(client.error().find("IDLE"), std::string::npos) << client.error();
  std::printf("[fri interop] client -> test-bed: A2 moved %.4f rad, A6 %.4f rad; client ended "
              "with: %s\n", moved[1], moved[5], client.error().c_str());
}

TEST(FriInterop, ClientRobotDrivesTheTestbedController) { drive_testbed_over_fri(builtin::iiwa14_paper()); }

// A controller that numbers and orients its axes its own way (Arm::controller_joint_order and
// _sign), the same map on both sides: the model's joints move as commanded all the same.
TEST(FriInterop, ClientRobotDrivesTheTestbedControllerThroughASignedPermutation) {
  Arm arm = builtin::iiwa14_paper();
  arm.controller_joint_order = {5, 0, 6, 1, 4, 2, 3};
  arm.controller_joint_sign = {-1, 1, 1, -1, -1, 1, -1};
  drive_testbed_over_fri(arm);
}

}  // namespace
}  // namespace spacehil
