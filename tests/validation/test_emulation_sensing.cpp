// The sensing side of the microgravity emulation (docs/emulation.md, issue 15):
//  - a compensation model apart from the emulated arm (emulation.compensation_model): on a
//    test-bed whose arm is heavier than the nominal model, the nominal model's residual is the
//    gravity difference of the two models (large), the matching model's the sensor noise;
//  - a wrist force/torque sensor (testbed.wrist_sensor, MuJoCo's force and torque sensors):
//    its wrench is the contact's force, mapped through J^T it is the contact's generalised force
//    and the joint-torque residual; emulation driven by it agrees with the pure simulation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <Eigen/QR>

#include "spacehil/dynamics/momentum.hpp"
#include "spacehil/dynamics/rigid_body_dynamics.hpp"
#include "spacehil/kinematics/kinematics.hpp"
#include "spacehil/runtime/external_torque.hpp"
#include "spacehil/validation/emulation_reference.hpp"
#include "spacehil/experiment/make_robot.hpp"
#include "spacehil/io/scenario_yaml.hpp"
#include "spacehil/io/urdf_writer.hpp"
#include "spacehil/mujoco/testbed.hpp"
#include "spacehil/runtime/hil_loop.hpp"
#include "support/allocation_counter.hpp"
#include "support/logged_run.hpp"

using namespace spacehil;

namespace {

// The paper's arm held at its start pose by the Jacobian-transpose space controller, on the
// MuJoCo test-bed with torque-sensor noise sigma; `extra` adds emulation keys.
Scenario holding_scenario(double sigma, const std::string& extra, double duration) {
  Scenario sc = test::emulation_test_scenario("kind: mujoco, torque_noise_std_Nm: " + std::to_string(sigma),
                                              "  controller: jt\n" + extra, duration);
  Data d(sc.system);
  compute_model_plant(sc.system, d, sc.satellite_initial, sc.theta_initial);
  sc.r_ee_desired_ine = d.ee[0].r_ee_ine;
  sc.R_ine_ee_desired = d.ee[0].R_ine_ee;
  return sc;
}

// The robot the test-bed plays: the nominal arm with links 2..7 10 % heavier (inertia too), as a
// real robot differs from its data-sheet model.
Arm heavier_arm(const Arm& nominal) {
  Arm a = nominal;
  for (int i = 1; i < a.n; ++i) {
    a.links[i].inertia.mass *= 1.1;
    a.links[i].inertia.I_com_F *= 1.1;
  }
  return a;
}

std::string write_urdf(const Arm& arm, const std::string& name) {
  const std::string path = (std::filesystem::path(testing::TempDir()) / name).string();
  std::ofstream(path) << io::urdf_from_arm(arm);
  return path;
}

struct Residual {
  double worst = 0.0;         // N m, over joints and samples
  std::vector<double> first;  // N m per joint: the first estimate (of t_1, cycle 2), before the
                              // robot has moved (the emulated arm takes it from this cycle on)
  std::vector<double> mean;   // N m per joint, over the run
};

Residual residual_of(const test::LoggedRun& r, int n) {
  Residual res;
  res.mean.assign(static_cast<std::size_t>(n), 0.0);
  for (const LogRecord& rec : r.log) {
    for (int i = 0; i < n; ++i) {
      const double x = rec.tau_external[static_cast<std::size_t>(i)];
      res.worst = std::max(res.worst, std::fabs(x));
      res.mean[static_cast<std::size_t>(i)] += x / static_cast<double>(r.log.size());
    }
    if (res.first.empty() && std::fabs(rec.t - 0.002) < 1e-9)
      res.first.assign(rec.tau_external.begin(), rec.tau_external.begin() + n);
  }
  return res;
}

}  // namespace

TEST(EmulationSensing, CompensationModelApartFromTheEmulatedArm) {
  const double sigma = 0.05;
  const Scenario nominal = holding_scenario(sigma, "", 0.3);
  const int n = nominal.system.arm.n;
  const Arm truth = heavier_arm(nominal.system.arm);
  // What the nominal model must leave at rest, independently of the loop: G_nominal - G_truth.
  FixedBaseModel m_nom, m_true;
  m_nom.arm = nominal.system.arm;
  m_true.arm = truth;
  m_nom.R_ine_base = m_true.R_ine_base = nominal.testbed.R_world_base;
  m_nom.gravity_ine = m_true.gravity_ine = nominal.testbed.gravity_world;
  Data d_nom(m_nom), d_true(m_true);
  gravity_torques(m_nom, d_nom, nominal.theta_initial);
  gravity_torques(m_true, d_true, nominal.theta_initial);
  const VectorJ dG = d_nom.tau.head(n) - d_true.tau.head(n);

  auto run = [&](const Scenario& sc) {
    MujocoTestbed robot(truth, sc.theta_initial, sc.testbed, sc.seed);
    return test::run_logged(sc, robot);
  };
  // The nominal model (the emulated arm's own).
  const test::LoggedRun wrong = run(nominal);
  const Residual rw = residual_of(wrong, n);
  // The model of the test-bed's arm, loaded from a URDF file as an identified one would be.
  const Scenario matched = holding_scenario(sigma, "  compensation_model: " + write_urdf(truth, "truth.urdf") + "\n", 0.3);
  ASSERT_EQ(matched.emulation.compensation_model.arm.n, n);
  const test::LoggedRun right = run(matched);
  ASSERT_EQ(right.summary.status, RunStatus::Completed) << right.summary.message;
  const Residual rr = residual_of(right, n);
  std::printf("nominal model: worst residual %.3f N m (largest |G_nom - G_true| %.3f); matching model: %.4f N m "
              "(sigma %.2f)\n", rw.worst, dG.cwiseAbs().maxCoeff(), rr.worst, sigma);
  // The first estimate: the model difference at rest plus the noise of two averaged samples
  // (sigma / sqrt(2)); later ones add (M_nom - M_true) times the acceleration the bias causes.
  ASSERT_EQ(rw.first.size(), static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    EXPECT_NEAR(rw.first[static_cast<std::size_t>(i)], dG[i], 5.0 * sigma / std::sqrt(2.0)) << "joint " << i + 1;
  EXPECT_GT(rw.worst, 20.0 * sigma);
  // The matching model: the noise only (bounds of the at-rest test in test_emulation_contact).
  const double samples = static_cast<double>(right.log.size());
  EXPECT_LT(rr.worst, 4.5 * sigma);
  for (int i = 0; i < n; ++i)
    EXPECT_LT(std::fabs(rr.mean[static_cast<std::size_t>(i)]), 4.0 * sigma / std::sqrt(samples)) << "joint " << i + 1;

  // The logged scenario keeps the model's URDF: it reloads without the file.
  const Scenario again = io::load_scenario_string(io::scenario_to_yaml(matched), "<logged>");
  ASSERT_EQ(again.emulation.compensation_model.arm.n, n);
  for (int i = 0; i < n; ++i)
    EXPECT_DOUBLE_EQ(again.emulation.compensation_model.arm.links[i].inertia.mass, truth.links[i].inertia.mass);
}

TEST(EmulationSensing, CompensationModelOfAnotherArmIsRefused) {
  Arm other = test::emulation_test_scenario("kind: mujoco", "  controller: jt\n", 0.1).system.arm;
  other.links[3].p_parent_link.z() += 0.01;
  const std::string path = write_urdf(other, "other.urdf");
  try {
    holding_scenario(0.0, "  compensation_model: " + path + "\n", 0.1);
    FAIL() << "a model of another arm was accepted";
  } catch (const io::ScenarioError& e) {
    EXPECT_EQ(e.key(), "emulation.compensation_model");
    EXPECT_NE(e.reason().find("other kinematics"), std::string::npos) << e.reason();
  }
  try {
    holding_scenario(0.0, "  compensation_model: no_such.urdf\n", 0.1);
    FAIL() << "a missing file was accepted";
  } catch (const io::ScenarioError& e) {
    EXPECT_NE(e.reason().find("cannot open"), std::string::npos) << e.reason();
  }
}

namespace {

// A box fixed to the robot base whose top face is `gap` below the tip sphere (radius 3 cm) of
// the arm at its start; the Jacobian-transpose target 8 cm down (base z), the start orientation.
void put_mockup_below(Scenario& sc, double gap) {
  Data d(sc.system);
  compute_model_plant(sc.system, d, sc.satellite_initial, sc.theta_initial);
  const SatellitePose& s = sc.satellite_initial;
  const Matrix3d R_ine_base = s.R_ine_sat * sc.system.satellite.R_sat_base;
  const Vector3d r_base_ine = s.r_s_ine + s.R_ine_sat * sc.system.satellite.r_q_sat;
  const Vector3d down_ine = R_ine_base.col(2) * -1.0;
  sc.r_ee_desired_ine = d.ee[0].r_ee_ine + 0.08 * down_ine;
  sc.R_ine_ee_desired = d.ee[0].R_ine_ee;
  ContactMockup& m = sc.testbed.mockup;
  m.enabled = true;
  m.tip_radius = 0.03;
  m.half_extents = Vector3d(0.3, 0.3, 0.05);
  m.center_base = R_ine_base.transpose() * (d.ee[0].r_ee_ine - r_base_ine) -
                  Vector3d(0.0, 0.0, m.tip_radius + gap + m.half_extents.z());
}

}  // namespace

// The test-bed with the wrist sensor, its flange driven 3 cm down at 5 cm/s into a box 2 cm
// below the tip, then held: each cycle the sensor's wrench against MuJoCo's contact (the
// penalty force on the tip, and its generalised force J^T f as mj_applyFT computes it: sources
// independent of the sensor), and J^T w against the joint-torque sensors' residual with the
// full model (runtime/external_torque.hpp), which sees the contact only through the servo.
TEST(EmulationSensing, WristWrenchIsTheContactAndMapsToTheJointTorqueResidual) {
  Scenario sc = test::emulation_test_scenario("kind: mujoco, wrist_sensor: true", "  controller: jt\n", 1.0);
  put_mockup_below(sc, 0.02);
  const int n = sc.system.arm.n;
  MujocoTestbed robot(sc.system.arm, sc.theta_initial, sc.testbed, sc.seed);
  ASSERT_TRUE(robot.has_wrist_sensor());
  const FixedBaseModel& model = robot.model();
  Data d(model);
  const double T = 0.001;
  RobotState st;
  std::vector<RobotState> states;
  std::vector<VectorJ> contact_torque;
  double worst_force = 0.0, worst_map = 0.0, worst_residual = 0.0, worst_static = 0.0, worst_smooth = 0.0,
         peak_force = 0.0,
         peak_tau = 0.0;
  VectorJ tau_w(n), tau_w_prev(n), tau_r(n);
  for (int k = 0; k <= 1000; ++k) {
    robot.read(st);
    ASSERT_TRUE(st.has_wrench);
    states.push_back(st);
    external_torque_wrench(model, d, st.theta_measured, st.wrench_flange, 0, tau_w);
    const mujoco::PenaltyContact& c = *robot.contact();
    // After 0.6 s the flange is held: the sample's mean equals the instantaneous contact.
    if (k > 800) {
      forward_kinematics(model, d, st.theta_measured);
      const Vector3d f_world = d.ee[0].R_ine_ee * st.wrench_flange.head<3>();
      worst_force = std::max(worst_force, (f_world - c.force_on_tip()).norm());
      worst_map = std::max(worst_map, (tau_w - robot.contact_torque()).cwiseAbs().maxCoeff());
      peak_force = std::max(peak_force, c.force_on_tip().norm());
    }
    // The joint-torque residual of t_{k-1} spans the wrench samples of t_{k-1} and t_k.
    if (k >= 2) {
      const RobotState& a = states[static_cast<std::size_t>(k - 2)];
      const RobotState& b = states[static_cast<std::size_t>(k - 1)];
      external_torque_dynamics(model, d, a.theta_measured, b.theta_measured, st.theta_measured, b.tau_measured,
                               st.tau_measured, T, T, tau_r);
      const double e = (tau_r - 0.5 * (tau_w + tau_w_prev)).cwiseAbs().maxCoeff();
      worst_residual = std::max(worst_residual, e);
      if (k > 800) worst_static = std::max(worst_static, e);
      // The command's velocity steps (at 0 and 0.6 s) jolt the servo: its acceleration over the
      // next periods is not the central difference's (it decays with the servo's 5.8 ms).
      const bool after_step = k < 12 || (k > 600 && k < 612);
      if (!after_step) worst_smooth = std::max(worst_smooth, e);
      peak_tau = std::max(peak_tau, tau_r.cwiseAbs().maxCoeff());
    }
    tau_w_prev = tau_w;
    // 5 cm/s down (base z) for 0.6 s; then hold.
    test::drive_flange(robot, d, st.theta_measured, k < 600 ? Vector3d(0.0, 0.0, -0.05) : Vector3d::Zero(), T);
  }
  std::printf("wrist sensor: static contact %.2f N, force vs contact %.2e N, J^T w vs contact's J^T f %.2e N m; "
              "J^T w vs joint-torque residual %.3e N m over the run, %.3e N m away from the command's steps, %.3e N m held "
              "(peak residual %.2f N m)\n",
              peak_force, worst_force, worst_map, worst_residual, worst_smooth, worst_static, peak_tau);
  EXPECT_GT(peak_force, 20.0) << "the tip should press into the mock-up";
  EXPECT_LT(worst_force, 1e-6 * peak_force);
  EXPECT_LT(worst_map, 1e-6 * peak_tau);
  EXPECT_LT(worst_smooth, 0.003 * peak_tau);
  EXPECT_LT(worst_static, 1e-9 * peak_tau);
}

// The contact experiment (docs/emulation.md: the Jacobian-transpose controller drives the tip
// into a box 2 cm below it) emulated from the joint torques and from the wrist wrench, against
// the same experiment as one pure MuJoCo simulation: the end effector's largest distance from
// the pure run's. Tolerances: the joint-torque one's of the contact tests (0.5 mm at delay 0:
// two periods of loop delay and the servo's lag during the impact, docs/emulation.md); the
// wrench is the last period's mean, not of t_{k-1} as the dynamics compensation's estimate:
// one period less of delay, so no looser.
TEST(EmulationSensing, WristWrenchEmulationAgreesWithThePureSimulation) {
  auto max_ee_error = [](const std::string& source, int delay_ms) {
    Scenario sc = test::emulation_test_scenario(
        "kind: mujoco, wrist_sensor: true",
        "  controller: jt\n  external_torque: " + source + "\n  sensing_delay_ms: " + std::to_string(delay_ms) +
            "\n  command_delay_ms: " + std::to_string(delay_ms) + "\n",
        1.5);
    put_mockup_below(sc, 0.02);
    const std::vector<EmulationReferenceSample> ref = simulate_emulation_reference(sc);
    MujocoTestbed robot(sc.system.arm, sc.theta_initial, sc.testbed, sc.seed);
    const test::LoggedRun r = test::run_logged(sc, robot);
    EXPECT_EQ(r.summary.status, RunStatus::Completed) << r.summary.message;
    double e = 0.0, f = 0.0;
    for (std::size_t k = 0; k < std::min(r.log.size(), ref.size()); ++k) {
      const auto& p = r.log[k].r_ee_ine;
      e = std::max(e, (Vector3d(p[0], p[1], p[2]) - ref[k].r_ee_ine).norm());
      f = std::max(f, ref[k].contact_force_tip.norm());
    }
    std::printf("%s, delay %d ms: max ee error vs pure %.3f mm (pure peak force %.1f N)\n", source.c_str(), delay_ms,
                e * 1e3, f);
    EXPECT_GT(f, 5.0) << "the arm should touch the mock-up";
    return e;
  };
  EXPECT_LT(max_ee_error("joint_torque", 0), 0.5e-3);
  EXPECT_LT(max_ee_error("wrist_wrench", 0), 0.5e-3);
  EXPECT_LT(max_ee_error("wrist_wrench", 5), 3.5e-3);
}

// The ideal test-bed has no wrist sensor: the scenario is refused, naming the key.
TEST(EmulationSensing, WristWrenchWithoutASensorIsRefused) {
  try {
    test::emulation_test_scenario("kind: ideal", "  controller: jt\n  external_torque: wrist_wrench\n", 0.1);
    FAIL() << "accepted";
  } catch (const io::ScenarioError& e) {
    EXPECT_EQ(e.key(), "emulation.external_torque");
    EXPECT_NE(e.reason().find("wrist_sensor"), std::string::npos) << e.reason();
  }
}

// The cycles with the wrist wrench as input and a compensation model apart: no heap use per
// cycle (the run's setup allocates the same for any duration).
TEST(EmulationSensing, TheCyclesAllocateNothing) {
  ASSERT_TRUE(test::allocation_counter_works());
  const Arm truth = heavier_arm(holding_scenario(0.0, "", 0.1).system.arm);
  const std::string model = write_urdf(truth, "truth_alloc.urdf");
  auto allocations = [&](double duration) {
    Scenario sc = test::emulation_test_scenario(
        "kind: mujoco, wrist_sensor: true",
        "  controller: jt\n  external_torque: wrist_wrench\n  compensation_model: " + model + "\n", duration);
    put_mockup_below(sc, 0.02);
    MujocoTestbed robot(truth, sc.theta_initial, sc.testbed, sc.seed);
    long n = 0;
    const test::LoggedRun r = test::run_logged(sc, robot, &n);
    EXPECT_EQ(r.summary.status, RunStatus::Completed) << r.summary.message;
    return n;
  };
  EXPECT_EQ(allocations(0.3), allocations(1.2));
}

// testbed.robot: the shipped example's test-bed plays another arm than the emulated one (the
// robot made for the run is that arm), and the logged scenario keeps it.
TEST(EmulationSensing, TestbedRobotApartFromTheEmulatedArm) {
  const std::string file = std::string(SPACEHIL_TEST_DATA_DIR) + "/../../scenarios/emulation/identified_compensation.yaml";
  const Scenario sc = io::load_scenario_file(file);
  const Arm& tb = sc.testbed.robot.arm;
  ASSERT_EQ(tb.n, sc.system.arm.n);
  EXPECT_GT(std::fabs(tb.links[6].inertia.mass - sc.system.arm.links[6].inertia.mass), 0.5) << "the payload";
  const RobotUnderTest r = make_robot(sc, RobotSpec{}, false, nullptr);
  const auto* testbed = dynamic_cast<const MujocoTestbed*>(r.robot.get());
  ASSERT_NE(testbed, nullptr);
  for (int i = 0; i < tb.n; ++i) EXPECT_DOUBLE_EQ(testbed->model().arm.links[i].inertia.mass, tb.links[i].inertia.mass);
  const Scenario again = io::load_scenario_string(io::scenario_to_yaml(sc), "<logged>");
  ASSERT_EQ(again.testbed.robot.arm.n, tb.n);
  for (int i = 0; i < tb.n; ++i) EXPECT_DOUBLE_EQ(again.testbed.robot.arm.links[i].inertia.mass, tb.links[i].inertia.mass);
  EXPECT_EQ(again.emulation.compensation_model.urdf_text, sc.emulation.compensation_model.urdf_text);
}
