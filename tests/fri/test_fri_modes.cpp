// Issue 12 on the FRI test-bed: the TORQUE and WRENCH client command modes (joint and Cartesian
// impedance), transformation requests, and the diagnosis when nothing (good) answers.
//
// The impedance checks drive the test-bed's controller with our own FRI client over loopback
// and compare the MuJoCo robot's motion with (a) a direct MuJoCo simulation of the same law
// written here, from MuJoCo's own mass matrix, gravity and Jacobian on a copy of the test-bed's
// model (the test-bed uses our dynamics and kinematics core), and (b) the closed-form static
// equilibrium: joint impedance deflects by tau_add / K, Cartesian impedance by K^-1 w at the
// flange, whatever the gravity (it is compensated).
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <pthread.h>
#include <sched.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <mujoco/mujoco.h>

#include "spacehil/fri/fri_controller.hpp"
#include "spacehil/fri/fri_robot.hpp"
#include "spacehil/model/builtin.hpp"
#include "support/fake_fri_client.hpp"

namespace spacehil {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// The data-sheet torques of the reference file (iiwa14_r820.md), independently of the model.
const double kTorqueMax[7] = {320, 320, 176, 176, 110, 40, 40};

// The controller's real-time loop in a thread, stopped and joined on scope exit.
struct Loop {
  fri::FriController& c;
  std::atomic<bool> stop{false};
  std::thread t;
  explicit Loop(fri::FriController& controller) : c(controller) {
    t = std::thread([this] { fri::run_fri_controller(c, fri::FriRunOptions{}, stop); });
  }
  ~Loop() { join(); }
  void join() {
    stop.store(true);
    if (t.joinable()) t.join();
  }
  std::vector<std::string> events() {
    std::vector<std::string> out;
    fri::FriEvent e;
    while (c.next_event(e)) out.push_back(fri::describe(e));
    return out;
  }
};

struct Fifo {  // the client side as a real-time HIL loop would run (below the controller)
  bool on = false;
  Fifo() {
    sched_param sp{};
    sp.sched_priority = 70;
    on = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0;
  }
  ~Fifo() {
    sched_param normal{};
    if (on) pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal);
  }
};

// Tolerant of this shared machine's stalls: what is tested is the law, not the timing.
fri::FriControllerOptions robust_options(int client_port) {
  fri::FriControllerOptions co;
  co.client_port = client_port;
  co.local_port = 0;
  co.quality.window = 1.0;
  co.quality.answer_deadline = 0.004;
  return co;
}

FriOptions client_options() {
  FriOptions fo;
  fo.client_port = 0;
  fo.connect_timeout = 3.0;
  fo.receive_timeout = 0.2;
  return fo;
}

// MuJoCo on a copy of the test-bed's model: the same MJCF (and end stops), our own law.
struct DirectSim {
  mjModel* m;
  mjData* d;
  mjData* g;  // for gravity: the same positions at rest
  int n, site;
  DirectSim(const mjModel* source, int ee_site) : m(mj_copyModel(nullptr, source)), d(mj_makeData(m)), g(mj_makeData(m)), n(m->nv), site(ee_site) {}
  ~DirectSim() {
    mj_deleteData(g);
    mj_deleteData(d);
    mj_deleteModel(m);
  }
  void reset(const VectorJ& q) {
    for (int i = 0; i < n; ++i) {
      d->qpos[i] = q[i];
      d->qvel[i] = 0.0;
    }
    mj_forward(m, d);
  }
  VectorXd q() const { return Eigen::Map<const VectorXd>(d->qpos, n); }
  VectorXd qd() const { return Eigen::Map<const VectorXd>(d->qvel, n); }
  VectorXd gravity() {
    for (int i = 0; i < n; ++i) {
      g->qpos[i] = d->qpos[i];
      g->qvel[i] = 0.0;
    }
    mj_forward(m, g);
    return Eigen::Map<const VectorXd>(g->qfrc_bias, n);
  }
  MatrixXd mass() const {
    std::vector<mjtNum> M(static_cast<std::size_t>(n * n));
    mj_fullM(m, M.data(), d->qM);
    return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(M.data(), n, n);
  }
  // World-frame Jacobian [v; omega] of the flange site, its position and rotation.
  void site_state(Eigen::Matrix<double, 6, Eigen::Dynamic>& J, Vector3d& r, Matrix3d& R) const {
    std::vector<mjtNum> jp(static_cast<std::size_t>(3 * n)), jr(static_cast<std::size_t>(3 * n));
    mj_jacSite(m, d, jp.data(), jr.data(), site);
    J.resize(6, n);
    for (int k = 0; k < 3; ++k)
      for (int i = 0; i < n; ++i) {
        J(k, i) = jp[static_cast<std::size_t>(k * n + i)];
        J(k + 3, i) = jr[static_cast<std::size_t>(k * n + i)];
      }
    r = Eigen::Map<const Vector3d>(d->site_xpos + 3 * site);
    R = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d->site_xmat + 9 * site);
  }
  void step(const VectorXd& tau) {
    for (int i = 0; i < n; ++i) d->ctrl[i] = std::clamp(tau[i], -kTorqueMax[i], kTorqueMax[i]);
    mj_step(m, d);
    mj_forward(m, d);  // qM, site frames of the new state for the next law evaluation
  }
};

// Joint impedance around q0 with an additional torque (the law of the issue, written from it).
VectorXd joint_law(DirectSim& s, const VectorJ& q0, double K, double xi, const VectorXd& tau_add) {
  const MatrixXd M = s.mass();
  const VectorXd q = s.q(), qd = s.qd();
  VectorXd tau = s.gravity() + tau_add;
  for (int i = 0; i < s.n; ++i) tau[i] += K * (q0[i] - q[i]) - 2.0 * xi * std::sqrt(K * M(i, i)) * qd[i];
  return tau;
}

// Cartesian impedance at the flange around the pose of q0, stiffness in flange axes, the
// commanded wrench [f; m] in flange axes, null-space joint impedance through N^T.
struct CartesianLaw {
  Vector3d r_d;
  Matrix3d R_d;
  Vector6d K;
  double xi, K_n, xi_n;
  Vector6d w;
  VectorJ q0;
  VectorXd operator()(DirectSim& s) const {
    Eigen::Matrix<double, 6, Eigen::Dynamic> J;
    Vector3d r;
    Matrix3d R;
    s.site_state(J, r, R);
    const MatrixXd M = s.mass();
    const MatrixXd Minv = M.inverse();
    const Matrix6d Lambda = (J * Minv * J.transpose()).inverse();
    Matrix6d T = Matrix6d::Zero();
    T.topLeftCorner<3, 3>() = R;
    T.bottomRightCorner<3, 3>() = R;
    const Matrix6d Lf = T.transpose() * Lambda * T;
    Vector6d e;
    e.head<3>() = r_d - r;
    const Eigen::AngleAxisd aa(R_d * R.transpose());
    e.tail<3>() = aa.angle() * aa.axis();
    const Vector6d v = T.transpose() * (J * s.qd());
    Vector6d F_f;
    for (int k = 0; k < 6; ++k)
      F_f[k] = K[k] * (T.transpose() * e)[k] - 2.0 * xi * std::sqrt(K[k] * Lf(k, k)) * v[k] + w[k];
    VectorXd tau0(s.n);
    const VectorXd q = s.q(), qd = s.qd();
    for (int i = 0; i < s.n; ++i) tau0[i] = K_n * (q0[i] - q[i]) - 2.0 * xi_n * std::sqrt(K_n * M(i, i)) * qd[i];
    const MatrixXd Nt = MatrixXd::Identity(s.n, s.n) - J.transpose() * Lambda * J * Minv;
    return VectorXd(J.transpose() * (T * F_f) + Nt * tau0 + s.gravity());
  }
};

struct Sample {
  double t;
  VectorJ q;
  Vector3d r_flange;
  Matrix3d R_flange;
};

// Our client through a whole overlay: holds the IPO position (zero velocity) for `cycles` answers
// in COMMANDING_ACTIVE, with the mode's values set from the start; returns what it read.
std::vector<Sample> run_overlay(FriRobot& client, fri::FriController& controller, int cycles, std::string& failure) {
  std::vector<Sample> out;
  Fifo fifo;
  RobotState s;
  if (client.read(s) != RobotStatus::Ok) {
    failure = client.error();
    return out;
  }
  RobotCommand cmd;
  cmd.dtheta_desired = VectorJ::Zero(7);
  for (int k = 0; k < cycles; ++k) {
    out.push_back({s.t, s.theta_measured, s.r_flange_base, s.R_base_flange});
    if (client.write(cmd) != RobotStatus::Ok || client.read(s) != RobotStatus::Ok) {
      failure = client.error();
      return out;
    }
  }
  if (controller.state() != fri::COMMANDING_ACTIVE) failure = "the overlay did not stay active";
  return out;
}

// The largest deviation of the test-bed's samples from the direct simulation, after the first
// sample, over the start times t_ca + k * period (the torque reaches the test-bed with the
// first CA answer, in the cycle after the one it answers: which one depends on the answer's
// arrival). The best alignment is taken; a wrong law is off by far more than one period's motion.
template <class Law>
double best_aligned_deviation(const std::vector<Sample>& run, const MujocoTestbed& bed, const VectorJ& q0, Law law,
                              int* best_shift = nullptr) {
  const double h = bed.options().physics_step;
  double best = 1e9;
  for (int shift = 0; shift <= 3; ++shift) {
    DirectSim sim(bed.mujoco().model(), bed.mujoco().ee_site());
    sim.reset(q0);
    const double t0 = run.front().t + 1e-3 * shift;
    double worst = 0.0, t_sim = t0;
    for (const Sample& smp : run) {
      // Sample times come from the monitoring time stamps (seconds since 1970 in a double:
      // ~0.2 us of rounding), so compare on the physics-step grid.
      if (smp.t < t0 - 0.5 * h) continue;
      while (t_sim < smp.t - 0.5 * h) {
        sim.step(law(sim));
        t_sim += h;
      }
      const double dq = (smp.q - VectorJ(sim.q())).cwiseAbs().maxCoeff();
      worst = std::max(worst, dq);
    }
    if (worst < best) {
      best = worst;
      if (best_shift) *best_shift = shift;
    }
  }
  return best;
}

TEST(FriModes, TorqueModeMovesTheArmAsTheJointImpedanceLawPredictsWithinTheTorqueLimits) {
  const Arm arm = builtin::iiwa14_paper();
  const VectorJ q0 = builtin::paper_scenario().theta_initial;
  MujocoTestbed bed(arm, q0, TestbedOptions{}, 5);
  const double K = 200.0, xi = 0.7;
  FriOptions fo = client_options();
  fo.command_mode = FriCommandMode::Torque;
  fo.joint_torque = {0.0, 0.0, 0.0, 10.0, 0.0, 60.0, 0.0};  // A6: over its 40 N m
  FriRobot client(arm, fo, FriEndpoint{});
  fri::FriControllerOptions co = robust_options(client.local_port());
  co.command_mode = fri::TORQUE;
  co.control_mode = fri::JOINT_IMPEDANCE_CONTROLMODE;
  co.impedance.joint_stiffness = VectorJ::Constant(7, K);
  co.impedance.joint_damping = xi;
  fri::RobotApplicationOptions app;
  app.overlay_after = 0.0;
  fri::FriController controller(bed, co, app);
  EXPECT_EQ(bed.servo_law(), ServoLaw::JointImpedance);
  Loop loop(controller);
  std::string failure;
  const std::vector<Sample> run = run_overlay(client, controller, 1200, failure);
  loop.join();
  const std::vector<std::string> events = loop.events();
  ASSERT_TRUE(failure.empty()) << failure;

  // The torque limit: A6's 60 N m arrives as 40 N m (data sheet), reported once.
  EXPECT_GT(controller.counters().torques_clamped.load(), 0u);
  bool reported = false;
  for (const auto& e : events) reported = reported || e.find("commanded joint torque clamped") != std::string::npos;
  EXPECT_TRUE(reported);
  VectorXd tau_add = VectorXd::Zero(7);
  tau_add[3] = 10.0;
  tau_add[5] = 40.0;  // as the controller limits it

  // (a) the direct MuJoCo simulation of the law, sample by sample over 1.2 s.
  int shift = -1;
  const double dev = best_aligned_deviation(run, bed, q0,
                                            [&](DirectSim& s) { return joint_law(s, q0, K, xi, tau_add); }, &shift);
  // Normally ~1e-15: the same law, the same engine. On a loaded machine one answer may miss its
  // cycle over loopback (the test-bed then holds the last command for a step), which has shown
  // 1.5e-6 rad; a wrong law or limit is off by more than 1e-3 rad.
  EXPECT_LT(dev, 2e-5) << "rad, best start shift " << shift << " ms";
  // (b) the static equilibrium q - q0 = tau_add / K (gravity compensated), after settling.
  const VectorJ moved = run.back().q - q0;
  for (int i = 0; i < 7; ++i) EXPECT_NEAR(moved[i], tau_add[i] / K, 3e-3) << "joint " << i + 1;
  // Not what an unlimited 60 N m would give (0.3 rad).
  EXPECT_LT(moved[5], 0.25);
  std::printf("[fri modes] TORQUE: A4 %.4f rad (10/K = %.4f), A6 %.4f rad (40/K = %.4f); deviation from "
              "the direct simulation %.2e rad\n", moved[3], 10.0 / K, moved[5], 40.0 / K, dev);
}

TEST(FriModes, WrenchModeMovesTheFlangeAsTheCartesianImpedanceLawPredicts) {
  const Arm arm = builtin::iiwa14_paper();
  const VectorJ q0 = builtin::paper_scenario().theta_initial;
  MujocoTestbed bed(arm, q0, TestbedOptions{}, 5);
  FriOptions fo = client_options();
  fo.command_mode = FriCommandMode::Wrench;
  fo.wrench = {0.0, 0.0, 20.0, 0.0, 0.0, 1.0};  // 20 N along flange z, tau_C = 1 N m about flange x
  FriRobot client(arm, fo, FriEndpoint{});
  fri::FriControllerOptions co = robust_options(client.local_port());
  co.command_mode = fri::WRENCH;
  co.control_mode = fri::CARTESIAN_IMPEDANCE_CONTROLMODE;
  co.impedance.cartesian_stiffness << 1000, 1000, 1000, 50, 50, 50;
  fri::RobotApplicationOptions app;
  app.overlay_after = 0.0;
  fri::FriController controller(bed, co, app);
  CartesianLaw law;
  {
    DirectSim at_rest(bed.mujoco().model(), bed.mujoco().ee_site());
    at_rest.reset(q0);
    Eigen::Matrix<double, 6, Eigen::Dynamic> J;
    at_rest.site_state(J, law.r_d, law.R_d);
  }
  law.K = co.impedance.cartesian_stiffness;
  law.xi = co.impedance.cartesian_damping;
  law.K_n = co.impedance.nullspace_stiffness;
  law.xi_n = co.impedance.nullspace_damping;
  law.w << 0.0, 0.0, 20.0, 1.0, 0.0, 0.0;  // [f; m about x, y, z]: tau_C is about x
  law.q0 = q0;
  Loop loop(controller);
  std::string failure;
  const std::vector<Sample> run = run_overlay(client, controller, 1500, failure);
  loop.join();
  ASSERT_TRUE(failure.empty()) << failure;
  EXPECT_EQ(controller.counters().mode_refused.load(), 0u);

  int shift = -1;
  const double dev = best_aligned_deviation(run, bed, q0, law, &shift);
  // Normally ~1e-15: the same law, the same engine. On a loaded machine one answer may miss its
  // cycle over loopback (the test-bed then holds the last command for a step), which has shown
  // 1.5e-6 rad; a wrong law or limit is off by more than 1e-3 rad.
  EXPECT_LT(dev, 2e-5) << "rad, best start shift " << shift << " ms";
  // The flange's static displacement, in its own axes: K^-1 f = 20 mm along z, K^-1 m = 0.02 rad
  // about x (MuJoCo's site pose, as the test-bed measures it; base = world).
  const Sample& last = run.back();
  const Vector3d dr_flange = last.R_flange.transpose() * (last.r_flange - law.r_d);
  const Eigen::AngleAxisd rot(law.R_d.transpose() * last.R_flange);
  const Vector3d dphi = rot.angle() * rot.axis();  // in the flange axes of q0 (small rotation)
  EXPECT_NEAR(dr_flange.z(), 0.020, 3e-4);
  EXPECT_NEAR(dr_flange.x(), 0.0, 1e-3);
  EXPECT_NEAR(dr_flange.y(), 0.0, 1e-3);
  EXPECT_NEAR(dphi.x(), 0.020, 5e-4);
  EXPECT_NEAR(dphi.y(), 0.0, 1.5e-3);
  EXPECT_NEAR(dphi.z(), 0.0, 1.5e-3);
  std::printf("[fri modes] WRENCH: flange moved %.2f mm along its z (K^-1 f = 20 mm), turned %.4f rad "
              "about x (0.02); deviation from the direct simulation %.2e rad\n",
              1e3 * dr_flange.z(), dphi.x(), dev);
}

TEST(FriModes, ATorqueModeClientThatSendsPositionsOnlyIsRefusedLoudly) {
  // The first-day case: the SDK's default LBRClient (positions only) against TORQUE.
  const Arm arm = builtin::iiwa14_paper();
  MujocoTestbed bed(arm, builtin::paper_scenario().theta_initial, TestbedOptions{}, 5);
  test::FakeFriClient client;
  fri::FriControllerOptions co = robust_options(client.port());
  co.command_mode = fri::TORQUE;
  co.control_mode = fri::JOINT_IMPEDANCE_CONTROLMODE;
  fri::RobotApplicationOptions app;
  app.overlay_after = 0.0;
  fri::FriController controller(bed, co, app);
  client.start();
  Loop loop(controller);
  // COMMANDING_WAIT lasts until the first (refused) answer: often one cycle.
  ASSERT_TRUE(client.wait_until_seen_state(fri::COMMANDING_WAIT, 3.0));
  ASSERT_TRUE(client.wait_for_state(fri::MONITORING_READY, 3.0));
  loop.join();
  client.stop();
  std::string all;
  for (const auto& e : loop.events()) all += e + "\n";
  EXPECT_NE(all.find("does not fit clientCommandMode TORQUE: jointTorque is missing"), std::string::npos) << all;
  EXPECT_EQ(controller.counters().overlays_started.load(), 0u);
  EXPECT_GT(controller.counters().mode_refused.load(), 0u);
}

TEST(FriModes, WhatTheTestbedCannotDoIsRefusedAtStart) {
  const Arm arm = builtin::iiwa14_paper();
  MujocoTestbed bed(arm, builtin::paper_scenario().theta_initial, TestbedOptions{}, 5);
  const auto refused = [&](fri::FriControllerOptions co, const std::string& text) {
    co.local_port = 0;
    try {
      fri::FriController c(bed, co);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  };
  fri::FriControllerOptions co;
  co.command_mode = fri::TORQUE;  // under position control
  refused(co, "TORQUE needs joint impedance control");
  co.command_mode = fri::WRENCH;
  co.control_mode = fri::JOINT_IMPEDANCE_CONTROLMODE;
  refused(co, "WRENCH needs Cartesian impedance control");
  co.command_mode = fri::TORQUE;
  co.send_period_ms = 10;
  refused(co, "at least every 5 ms");
  co = fri::FriControllerOptions{};
  co.control_mode = fri::NO_CONTROLMODE;
  refused(co, "is not emulated");
  co = fri::FriControllerOptions{};
  co.transformations = {"a", "b", "c", "d", "e", "f"};
  refused(co, "at most 5 requested transformations");
  co.transformations = {"a", "a"};
  refused(co, "requested twice");
}

TEST(FriModes, RequestedTransformationsReachTheClientAndTheReturnedFramesAreLogged) {
  const Arm arm = builtin::iiwa14_paper();
  MujocoTestbed bed(arm, builtin::paper_scenario().theta_initial, TestbedOptions{}, 5);
  FriOptions fo = client_options();
  FriFrame base;
  base.name = "PBase";
  base.translation = Vector3d(0.01, 0.02, 0.03);
  FriFrame tool;
  tool.name = "Tool";
  tool.rotation = Eigen::AngleAxisd(0.5, Vector3d::UnitY()).toRotationMatrix();
  tool.translation = Vector3d(0.0, 0.0, 0.126);
  fo.transformations = {base, tool};
  FriRobot client(arm, fo, FriEndpoint{});
  fri::FriControllerOptions co = robust_options(client.local_port());
  co.transformations = {"Tool", "PBase"};
  fri::RobotApplicationOptions app;
  app.overlay_after = 0.0;
  fri::FriController controller(bed, co, app);
  Loop loop(controller);
  std::string failure;
  const std::vector<Sample> run = run_overlay(client, controller, 200, failure);
  loop.join();
  ASSERT_TRUE(failure.empty()) << failure;
  // Every answer carried both (the client answers the requested names only).
  EXPECT_EQ(client.stats().transformations_sent, 2 * client.stats().commands_sent);
  EXPECT_EQ(controller.counters().transformations_rejected.load(), 0u);
  std::vector<fri::FriTransformationRecord> log;
  fri::FriTransformationRecord r;
  while (controller.next_transformation(r)) log.push_back(r);
  ASSERT_GT(log.size(), 100u);
  EXPECT_EQ(log.size(), controller.transformation_count(0) + controller.transformation_count(1));
  for (const auto& rec : log) {
    const FriFrame& f = co.transformations[static_cast<std::size_t>(rec.index)] == "Tool" ? tool : base;
    for (int row = 0; row < 3; ++row) {
      for (int col = 0; col < 3; ++col) ASSERT_DOUBLE_EQ(rec.matrix[4 * row + col], f.rotation(row, col));
      ASSERT_DOUBLE_EQ(rec.matrix[4 * row + 3], 1e3 * f.translation[row]);
    }
    // The client stamps each with the monitoring sample it answers: the session's clock, later
    // than 2020 and not in the future.
    ASSERT_TRUE(rec.has_timestamp);
    ASSERT_GT(rec.sec, 1577836800u);
    ASSERT_LE(rec.sec, static_cast<std::uint32_t>(time(nullptr)) + 1);
  }
  // The stamps advance with the monitoring messages (1 ms apart), not all the same.
  EXPECT_GT(log.back().sec * 1e9 + log.back().nanosec, log.front().sec * 1e9 + log.front().nanosec + 0.05e9);
  std::string all;
  for (const auto& e : loop.events()) all += e + "\n";
  EXPECT_NE(all.find("transformation 'Tool' provided by the client (translation 0.000, 0.000, 126.000 mm)"),
            std::string::npos) << all;
  EXPECT_NE(all.find("transformation 'PBase' provided"), std::string::npos) << all;
}

// ---- Diagnosis: each failure situation gives its own line, once and then periodically.

fri::FriControllerOptions diagnosis_options(int client_port) {
  fri::FriControllerOptions co;
  co.client_port = client_port;
  co.local_port = 0;
  co.diagnosis_after = 0.3;
  co.diagnosis_interval = 0.4;
  return co;
}

std::vector<std::string> diagnose_for(fri::FriControllerOptions co, double seconds,
                                      const std::function<void()>& meanwhile = {}) {
  const Arm arm = builtin::iiwa14_paper();
  MujocoTestbed bed(arm, builtin::paper_scenario().theta_initial, TestbedOptions{}, 5);
  fri::FriController controller(bed, co);
  Loop loop(controller);
  const double end = test::mono_seconds() + seconds;
  if (meanwhile) meanwhile();
  while (test::mono_seconds() < end) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  loop.join();
  return loop.events();
}

int count(const std::vector<std::string>& lines, const std::string& text) {
  int n = 0;
  for (const auto& l : lines) n += l.find(text) != std::string::npos;
  return n;
}
std::string joined(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

TEST(FriDiagnosis, AnAbsentClient) {
  const int port = test::free_udp_port();
  const auto lines = diagnose_for(diagnosis_options(port), 1.3);
  EXPECT_GE(count(lines, "no datagram from the client since the session opened"), 2) << joined(lines);
  EXPECT_GE(count(lines, "nothing accepts our datagrams at 127.0.0.1:" + std::to_string(port) +
                             " (ICMP port unreachable"), 1) << joined(lines);
  EXPECT_GE(count(lines, "nothing is bound to that port on this host"), 1) << joined(lines);
  // Rate-limited: about one per interval, not one per cycle.
  EXPECT_LE(count(lines, "no datagram from the client"), 4) << joined(lines);
}

TEST(FriDiagnosis, AClientThatCrashed) {
  auto client = std::make_unique<test::FakeFriClient>();
  client->start();
  const int port = client->port();
  const auto lines = diagnose_for(diagnosis_options(port), 1.3, [&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    client.reset();  // its process ends: the socket closes
  });
  EXPECT_GE(count(lines, "answers before): has it stopped or crashed?"), 1) << joined(lines);
  EXPECT_GE(count(lines, "ICMP port unreachable"), 1) << joined(lines);
  EXPECT_EQ(count(lines, "since the session opened"), 0) << joined(lines);
}

TEST(FriDiagnosis, AClientThatAnswersFromAnotherPort) {
  // The controller sends to P; what it sends reaches an SDK-like client through a relay whose
  // answers leave from another port Q (a client bound to another port than it answers from,
  // a NAT, a second socket).
  test::FakeFriClient client;
  client.start();
  const int in_fd = ::socket(AF_INET, SOCK_DGRAM, 0), out_fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(in_fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  ASSERT_EQ(::bind(out_fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  socklen_t len = sizeof a;
  ::getsockname(in_fd, reinterpret_cast<sockaddr*>(&a), &len);
  const int p = ntohs(a.sin_port);
  ::getsockname(out_fd, reinterpret_cast<sockaddr*>(&a), &len);
  const int q = ntohs(a.sin_port);
  std::atomic<bool> done{false};
  sockaddr_in controller{};
  std::thread relay([&] {
    timeval tv{0, 2000};
    ::setsockopt(in_fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    ::setsockopt(out_fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    sockaddr_in fake{};
    fake.sin_family = AF_INET;
    fake.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    fake.sin_port = htons(static_cast<std::uint16_t>(client.port()));
    std::uint8_t buf[2048];
    while (!done.load()) {
      sockaddr_in from{};
      socklen_t fl = sizeof from;
      ssize_t n = ::recvfrom(in_fd, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&from), &fl);
      if (n > 0) {
        controller = from;
        ::sendto(out_fd, buf, static_cast<std::size_t>(n), 0, reinterpret_cast<sockaddr*>(&fake), sizeof fake);
      }
      n = ::recvfrom(out_fd, buf, sizeof buf, 0, nullptr, nullptr);
      if (n > 0 && controller.sin_port != 0)
        ::sendto(out_fd, buf, static_cast<std::size_t>(n), 0, reinterpret_cast<sockaddr*>(&controller), sizeof controller);
    }
  });
  const auto lines = diagnose_for(diagnosis_options(p), 1.0);
  done.store(true);
  relay.join();
  client.stop();
  ::close(in_fd);
  ::close(out_fd);
  EXPECT_GE(count(lines, "datagrams arrive from 127.0.0.1:" + std::to_string(q) +
                             " but the client is configured as 127.0.0.1:" + std::to_string(p)), 1) << joined(lines);
  EXPECT_GE(count(lines, "valid FRI command messages"), 1) << joined(lines);
}

TEST(FriDiagnosis, AClientThatFiltersOnTheControllersAddress) {
  // A client given a host connect()s to <host>:<its own port> (facts sheet section 1): our
  // datagrams from another port are refused by the kernel although the port is held.
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_ANY);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  const int port = ntohs(a.sin_port);
  sockaddr_in peer{};
  peer.sin_family = AF_INET;
  peer.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  peer.sin_port = a.sin_port;  // <host>:<its own port>
  ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&peer), sizeof peer), 0);
  const auto lines = diagnose_for(diagnosis_options(port), 1.0);
  ::close(fd);
  EXPECT_GE(count(lines, "yet UDP port " + std::to_string(port) +
                             " is held on this host: the client filters on the controller's address"), 1)
      << joined(lines);
  EXPECT_GE(count(lines, "no datagram from the client since the session opened"), 1) << joined(lines);
}

TEST(FriDiagnosis, AnswersThatArriveLate) {
  test::FakeFriClient client;
  client.start();
  fri::FriControllerOptions co = diagnosis_options(client.port());
  co.faults.from_client.delay = 0.003;  // every answer 3 ms on its way: 2 ms past the 1 ms deadline
  const auto lines = diagnose_for(co, 1.0);
  client.stop();
  EXPECT_GE(count(lines, "answers arrive but late by "), 1) << joined(lines);
  EXPECT_GE(count(lines, "(window 1.00 ms)"), 1) << joined(lines);
  EXPECT_EQ(count(lines, "no datagram"), 0) << joined(lines);
  for (const auto& l : lines) {
    const auto at = l.find("late by ");
    if (at == std::string::npos) continue;
    const double late = std::stod(l.substr(at + 8));
    EXPECT_GT(late, 1.8) << l;  // 3 ms of delay less the 1 ms deadline, plus loopback time
    EXPECT_LT(late, 3.0) << l;
  }
}

}  // namespace
}  // namespace spacehil
