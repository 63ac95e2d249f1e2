// Scenario files: the shipped paper.yaml is the embedded default, scenario_to_yaml round-trips
// exactly, every shipped scenario loads, and every class of mistake gives a ScenarioError that
// names the file, the key path and the reason.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "spacehil/io/scenario_yaml.hpp"
#include "spacehil/io/urdf.hpp"
#include "spacehil/kinematics/kinematics.hpp"
#include "spacehil/model/rotations.hpp"
#include "spacehil/scenario/scenario.hpp"
#include "support/planar_arm.hpp"
#include "support/test_support.hpp"

namespace spacehil {
namespace {

namespace fs = std::filesystem;
using io::ScenarioError;
using io::load_scenario_file;
using io::load_scenario_string;
using io::scenario_to_yaml;

constexpr double kDeg = std::numbers::pi / 180.0;

// Repository root from this file's path: <root>/tests/io/test_scenario_yaml.cpp.
fs::path repo_root() {
  fs::path p(__FILE__);
  if (p.is_relative()) p = fs::current_path() / p;
  return p.parent_path().parent_path().parent_path();
}
fs::path scenario_dir() { return repo_root() / "scenarios"; }
std::string scenario_path(const std::string& name) { return (scenario_dir() / name).string(); }

// ---- Field-by-field comparison; returns the names of the fields that differ. ----------------

struct Diff {
  double tol;
  std::vector<std::string> fields;
  template <class A, class B>
  void mat(const std::string& name, const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
    if (a.rows() != b.rows() || a.cols() != b.cols()) {
      fields.push_back(name + " (size)");
      return;
    }
    for (Eigen::Index i = 0; i < a.size(); ++i) {
      const double x = a.derived().data()[i], y = b.derived().data()[i];
      if (!(std::fabs(x - y) <= tol)) {
        std::ostringstream os;
        os.precision(17);
        os << name << " [" << i << "]: " << x << " vs " << y;
        fields.push_back(os.str());
        return;
      }
    }
  }
  void num(const std::string& name, double a, double b) {
    if (!(a == b || std::fabs(a - b) <= tol)) {  // a == b: equal infinite limits
      std::ostringstream os;
      os.precision(17);
      os << name << ": " << a << " vs " << b;
      fields.push_back(os.str());
    }
  }
  template <class T>
  void same(const std::string& name, const T& a, const T& b) {
    if (!(a == b)) fields.push_back(name);
  }
};

std::vector<std::string> differences(const Scenario& a, const Scenario& b, double tol,
                                     bool labels) {
  Diff d{tol, {}};
  if (labels) {
    d.same("name", a.name, b.name);
    d.same("description", a.description, b.description);
  }
  d.same("robot", a.robot, b.robot);
  const Satellite &sa = a.system.satellite, &sb = b.system.satellite;
  d.num("satellite.mass", sa.mass, sb.mass);
  d.mat("satellite.I_com_sat", sa.I_com_sat, sb.I_com_sat);
  d.mat("satellite.r_q_sat", sa.r_q_sat, sb.r_q_sat);
  d.mat("satellite.R_sat_base", sa.R_sat_base, sb.R_sat_base);
  d.mat("system.gravity_ine", a.system.gravity_ine, b.system.gravity_ine);
  const Arm &aa = a.system.arm, &ab = b.system.arm;
  d.same("arm.name", aa.name, ab.name);
  d.same("arm.n", aa.n, ab.n);
  d.same("arm.controller_joint_sign", aa.controller_joint_sign, ab.controller_joint_sign);
  d.same("arm.controller_joint_order", aa.controller_joint_order, ab.controller_joint_order);
  const ArmSource &xa = a.arm_source, &xb = b.arm_source;
  d.same("arm_source.kind", xa.kind, xb.kind);
  d.same("arm_source.urdf_text", xa.urdf_text, xb.urdf_text);
  d.same("arm_source.base_link", xa.base_link, xb.base_link);
  d.same("arm_source.tip_link", xa.tip_link, xb.tip_link);
  d.same("arm_source.controller_joint_sign", xa.controller_joint_sign, xb.controller_joint_sign);
  d.same("arm_source.controller_joint_order", xa.controller_joint_order, xb.controller_joint_order);
  if (aa.n == ab.n) {
    for (int i = 0; i < aa.n; ++i) {
      const std::string li = "arm.links[" + std::to_string(i) + "].";
      d.same(li + "name", aa.links[i].name, ab.links[i].name);
      d.same(li + "joint_name", aa.links[i].joint_name, ab.links[i].joint_name);
      d.mat(li + "com_F", aa.links[i].inertia.com_F, ab.links[i].inertia.com_F);
      d.num(li + "position_min", aa.links[i].limits.position_min, ab.links[i].limits.position_min);
      d.num(li + "torque_max", aa.links[i].limits.torque_max, ab.links[i].limits.torque_max);
      d.mat(li + "p_parent_link", aa.links[i].p_parent_link, ab.links[i].p_parent_link);
      d.mat(li + "R_parent_link", aa.links[i].R_parent_link, ab.links[i].R_parent_link);
      d.num(li + "mass", aa.links[i].inertia.mass, ab.links[i].inertia.mass);
      d.mat(li + "I_com_F", aa.links[i].inertia.I_com_F, ab.links[i].inertia.I_com_F);
      d.num(li + "position_max", aa.links[i].limits.position_max, ab.links[i].limits.position_max);
      d.num(li + "velocity_max", aa.links[i].limits.velocity_max, ab.links[i].limits.velocity_max);
    }
    d.mat("arm.end_effectors[0].p_link_ee", aa.end_effectors[0].p_link_ee, ab.end_effectors[0].p_link_ee);
    d.mat("arm.end_effectors[0].R_link_ee", aa.end_effectors[0].R_link_ee, ab.end_effectors[0].R_link_ee);
  }
  d.mat("theta_initial", a.theta_initial, b.theta_initial);
  d.mat("satellite_initial.r_s_ine", a.satellite_initial.r_s_ine, b.satellite_initial.r_s_ine);
  d.mat("satellite_initial.R_ine_sat", a.satellite_initial.R_ine_sat,
        b.satellite_initial.R_ine_sat);
  d.mat("r_ee_desired_ine", a.r_ee_desired_ine, b.r_ee_desired_ine);
  d.mat("R_ine_ee_desired", a.R_ine_ee_desired, b.R_ine_ee_desired);

  const ControllerOptions &ca = a.controller, &cb = b.controller;
  d.mat("controller.K_v", ca.K_v, cb.K_v);
  d.mat("controller.K_omega", ca.K_omega, cb.K_omega);
  d.mat("controller.K_i_v", ca.K_i_v, cb.K_i_v);
  d.mat("controller.K_i_omega", ca.K_i_omega, cb.K_i_omega);
  d.mat("controller.K_d_v", ca.K_d_v, cb.K_d_v);
  d.mat("controller.K_d_omega", ca.K_d_omega, cb.K_d_omega);
  d.num("controller.integral_limit", ca.integral_limit, cb.integral_limit);
  d.same("controller.orientation_error", ca.orientation_error, cb.orientation_error);
  d.same("controller.pseudo_inverse", ca.pseudo_inverse, cb.pseudo_inverse);
  d.num("controller.dls_epsilon", ca.dls_epsilon, cb.dls_epsilon);
  d.num("controller.dls_lambda_max", ca.dls_lambda_max, cb.dls_lambda_max);
  d.num("controller.velocity_limit_fraction", ca.velocity_limit_fraction,
        cb.velocity_limit_fraction);
  d.num("controller.joint_limit_margin", ca.joint_limit_margin, cb.joint_limit_margin);

  d.num("plant.derivative_cutoff_hz", a.plant.derivative_cutoff_hz, b.plant.derivative_cutoff_hz);
  d.same("plant.integration_substeps", a.plant.integration_substeps, b.plant.integration_substeps);

  const TestbedOptions &ta = a.testbed, &tb = b.testbed;
  d.same("testbed.kind", ta.kind, tb.kind);
  d.mat("testbed.R_world_base", ta.R_world_base, tb.R_world_base);
  d.mat("testbed.gravity_world", ta.gravity_world, tb.gravity_world);
  d.num("testbed.physics_step", ta.physics_step, tb.physics_step);
  d.num("testbed.servo_stiffness", ta.servo_stiffness, tb.servo_stiffness);
  d.num("testbed.servo_damping_ratio", ta.servo_damping_ratio, tb.servo_damping_ratio);
  d.same("testbed.torque_limits", ta.torque_limits, tb.torque_limits);
  d.same("testbed.velocity_limits", ta.velocity_limits, tb.velocity_limits);
  d.num("testbed.encoder_noise_std", ta.encoder_noise_std, tb.encoder_noise_std);
  d.num("testbed.encoder_resolution", ta.encoder_resolution, tb.encoder_resolution);
  d.num("testbed.torque_noise_std", ta.torque_noise_std, tb.torque_noise_std);
  d.same("testbed.friction", ta.friction, tb.friction);

  const FriOptions &ra = a.fri, &rb = b.fri;
  d.same("fri.send_period_ms", ra.send_period_ms, rb.send_period_ms);
  d.same("fri.receive_multiplier", ra.receive_multiplier, rb.receive_multiplier);
  d.same("fri.client_port", ra.client_port, rb.client_port);
  d.num("fri.receive_timeout", ra.receive_timeout, rb.receive_timeout);
  d.num("fri.connect_timeout", ra.connect_timeout, rb.connect_timeout);
  d.num("fri.max_step", ra.max_step, rb.max_step);
  d.num("fri.joint_limit_margin", ra.joint_limit_margin, rb.joint_limit_margin);

  const FaultOptions &fa = a.faults, &fb = b.faults;
  d.same("faults.profile", fa.profile, fb.profile);
  d.same("faults.command_delay_cycles", fa.command_delay_cycles, fb.command_delay_cycles);
  d.same("faults.command_delay_jitter_cycles", fa.command_delay_jitter_cycles,
         fb.command_delay_jitter_cycles);
  d.num("faults.drop_probability", fa.drop_probability, fb.drop_probability);
  d.num("faults.long_iteration_probability", fa.long_iteration_probability,
        fb.long_iteration_probability);
  d.num("faults.long_iteration_min", fa.long_iteration_min, fb.long_iteration_min);
  d.num("faults.long_iteration_max", fa.long_iteration_max, fb.long_iteration_max);

  d.same("output.directory", a.output.directory, b.output.directory);
  d.same("output.log_every", a.output.log_every, b.output.log_every);
  d.num("duration", a.duration, b.duration);
  d.num("control_period", a.control_period, b.control_period);
  d.same("seed", a.seed, b.seed);
  return d.fields;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += "\n  " + x;
  return s;
}

// A scenario with every option away from its default (and a different robot).
Scenario everything_changed() {
  Scenario s = load_scenario_string(R"(
name: "all: changed \"quoted\""
description: "line one\nline two"
robot: iiwa14_urdf
satellite:
  mass_kg: 250.5
  inertia_kgm2: [[10, 0.1, -0.2], [0.1, 12, 0.3], [-0.2, 0.3, 15]]
  r_q_m: [0.1, -0.2, 0.3]
  mount_axis_angle: {axis: [1, 2, 3], angle_deg: 33.3}
initial:
  theta_rad: [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7]
  r_s_m: [0.01, 0.02, -0.03]
  Theta_s_deg: [10, 20, 30]
desired:
  r_ee_m: [0.6, 0.2, 0.3]
  Theta_ee_rad: [0.3, -0.2, 0.1]
controller:
  K_v: [1.5, 2.5, 3.5]
  K_omega: 0.7
  K_i_v: [0.1, 0.2, 0.3]
  K_i_omega: 0.05
  K_d_v: 0.01
  K_d_omega: [0.02, 0.03, 0.04]
  orientation_error: rotation_matrix
  pseudo_inverse: exact
  dls_epsilon: 0.123
  dls_lambda_max: 0.0456
  velocity_limit_fraction: 0.8
  joint_limit_margin_deg: 7.5
  integral_limit: 0.25
plant:
  derivative_cutoff_hz: 45.5
  integration_substeps: 4
testbed:
  kind: ideal
  physics_step_s: 0.00025
  servo_stiffness: 1234.5
  servo_damping_ratio: 0.7
  torque_limits: false
  velocity_limits: false
  encoder_noise_std_deg: 0.001
  encoder_resolution_deg: 0.0001
  torque_noise_std_Nm: 0.3
  friction: true
  gravity_m_s2: [0.1, 0, -9.81]
  base_rotation_deg: [5, -10, 15]
fri:
  send_period_ms: 2
  receive_multiplier: 3
  client_port: 30201
  receive_timeout_ms: 25
  connect_timeout_s: 12
  max_step_deg: 0.25
  joint_limit_margin_rad: 0.03
faults:
  profile: paper
  command_delay_cycles: 2
  command_delay_jitter_cycles: 3
  drop_probability: 0.01
  long_iteration_probability: 0.02
  long_iteration_min_s: 0.04
  long_iteration_max_s: 0.5
output:
  directory: "some dir/with: colon"
  log_every: 10
duration_s: 12.5
control_period_s: 0.002
seed: 18446744073709551615
)",
                                    "everything.yaml");
  return s;
}

// ---- Equality with the embedded default ---------------------------------------------------

TEST(ScenarioYaml, PaperYamlEqualsEmbeddedDefault) {
  const Scenario file = load_scenario_file(scenario_path("paper.yaml"));
  const Scenario builtin = paper_scenario_default();
  const auto diff = differences(file, builtin, 1e-14, /*labels=*/true);
  EXPECT_TRUE(diff.empty()) << "paper.yaml differs from paper_scenario_default() in:"
                            << joined(diff);
  EXPECT_EQ(file.source, scenario_path("paper.yaml"));
  EXPECT_EQ(builtin.source, "<builtin>");
}

TEST(ScenarioYaml, EmbeddedDefaultHasThePaperNumbers) {
  // Section 4.2, independent of builtin.cpp's spelling of them.
  const Scenario s = paper_scenario_default();
  EXPECT_EQ(s.system.satellite.mass, 100.0);
  EXPECT_EQ(s.system.satellite.I_com_sat.diagonal(), Vector3d(2.83, 6.08, 7.42));
  EXPECT_TRUE((s.system.satellite.I_com_sat - Matrix3d(s.system.satellite.I_com_sat.diagonal().asDiagonal())).isZero(0.0));
  EXPECT_TRUE(s.system.satellite.r_q_sat.isZero(0.0));
  EXPECT_TRUE(s.system.satellite.R_sat_base.isApprox(rot_y(std::numbers::pi / 2), 1e-15));
  ASSERT_EQ(s.theta_initial.size(), 7);
  const double theta_deg[7] = {-26.25, 65.96, 0.72, 67.57, -63.15, -2.56, 140.79};
  for (int i = 0; i < 7; ++i) EXPECT_NEAR(s.theta_initial[i], theta_deg[i] * kDeg, 1e-15);
  EXPECT_TRUE(s.r_ee_desired_ine.isApprox(Vector3d(0.948, -0.225, 0.094), 1e-15));
  EXPECT_TRUE(euler_zyx_from_matrix(s.R_ine_ee_desired)
                  .isApprox(Vector3d(-88.38, -37.27, -56.99) * kDeg, 1e-12));
  EXPECT_EQ(s.controller.K_v, Vector3d::Ones());
  EXPECT_EQ(s.controller.K_omega, Vector3d::Ones());
  EXPECT_EQ(s.duration, 20.0);
  EXPECT_EQ(s.control_period, 0.001);
  EXPECT_EQ(s.testbed.kind, TestbedKind::Mujoco);
  EXPECT_EQ(s.seed, 1u);
  EXPECT_EQ(s.output.directory, "out");
  EXPECT_EQ(s.robot, "iiwa14");
  EXPECT_EQ(s.system.arm.n, 7);
  EXPECT_TRUE(s.system.gravity_ine.isZero(0.0));
}

TEST(ScenarioYaml, EmptyDocumentTakesEveryPaperDefault) {
  for (const std::string text : {"", "{}", "# only a comment\n", "controller:\n", "testbed: {}\n"}) {
    const Scenario s = load_scenario_string(text, "paper");
    const auto diff = differences(s, paper_scenario_default(), 0.0, /*labels=*/false);
    EXPECT_TRUE(diff.empty()) << "'" << text << "' differs in:" << joined(diff);
    EXPECT_EQ(s.name, "paper");  // the stem of the source name
    EXPECT_EQ(s.description, "");
  }
  EXPECT_EQ(load_scenario_string("", "dir/my_test.yaml").name, "my_test");
}

// ---- Round trip -----------------------------------------------------------------------------

void expect_round_trip(const Scenario& s, const std::string& what) {
  const std::string yaml = scenario_to_yaml(s);
  Scenario back;
  try {
    back = load_scenario_string(yaml, "round_trip.yaml");
  } catch (const std::exception& e) {
    FAIL() << what << ": scenario_to_yaml output does not load: " << e.what() << "\n" << yaml;
  }
  const auto diff = differences(back, s, 0.0, /*labels=*/true);
  EXPECT_TRUE(diff.empty()) << what << ": round trip changed:" << joined(diff) << "\n" << yaml;
  // Same text again, except the second line (the source comment).
  const auto body = [](const std::string& t) { return t.substr(t.find('\n', t.find('\n') + 1)); };
  EXPECT_EQ(body(scenario_to_yaml(back)), body(yaml)) << what;
  EXPECT_NE(yaml.find("# source: " + s.source), std::string::npos);
}

TEST(ScenarioYaml, RoundTripIsExact) {
  expect_round_trip(paper_scenario_default(), "paper_scenario_default()");
  expect_round_trip(everything_changed(), "everything_changed()");
  for (const auto& entry : fs::directory_iterator(scenario_dir()))
    if (entry.path().extension() == ".yaml")
      expect_round_trip(load_scenario_file(entry.path().string()), entry.path().string());
}

TEST(ScenarioYaml, EveryOptionIsRead) {
  const Scenario s = everything_changed();
  const Scenario p = paper_scenario_default();
  // Every field must differ from the default, otherwise its key was not read.
  const auto diff = differences(s, p, 0.0, true);
  for (const char* f :
       {"name", "description", "robot", "satellite.mass", "satellite.I_com_sat",
        "satellite.r_q_sat", "satellite.R_sat_base", "theta_initial", "satellite_initial.r_s_ine",
        "satellite_initial.R_ine_sat", "r_ee_desired_ine", "R_ine_ee_desired", "controller.K_v",
        "controller.K_omega", "controller.K_i_v", "controller.K_i_omega", "controller.K_d_v",
        "controller.K_d_omega", "controller.integral_limit", "controller.orientation_error",
        "controller.pseudo_inverse", "controller.dls_epsilon", "controller.dls_lambda_max",
        "controller.velocity_limit_fraction", "controller.joint_limit_margin",
        "plant.derivative_cutoff_hz", "plant.integration_substeps", "testbed.kind",
        "testbed.R_world_base", "testbed.gravity_world", "testbed.physics_step",
        "testbed.servo_stiffness", "testbed.servo_damping_ratio", "testbed.torque_limits",
        "testbed.velocity_limits", "testbed.encoder_noise_std", "testbed.encoder_resolution",
        "testbed.torque_noise_std", "testbed.friction", "fri.send_period_ms",
        "fri.receive_multiplier", "fri.client_port", "fri.receive_timeout", "fri.connect_timeout",
        "fri.max_step", "fri.joint_limit_margin", "faults.profile",
        "faults.command_delay_cycles", "faults.command_delay_jitter_cycles",
        "faults.drop_probability", "faults.long_iteration_probability",
        "faults.long_iteration_min", "faults.long_iteration_max", "output.directory",
        "output.log_every", "duration", "control_period", "seed"}) {
    bool found = false;
    for (const auto& d : diff) found = found || d.rfind(f, 0) == 0;
    EXPECT_TRUE(found) << f << " was not changed by its key";
  }
  EXPECT_EQ(s.name, "all: changed \"quoted\"");
  EXPECT_EQ(s.description, "line one\nline two");
  EXPECT_EQ(s.seed, 18446744073709551615ull);
  EXPECT_NEAR(s.controller.joint_limit_margin, 7.5 * kDeg, 1e-15);
  EXPECT_NEAR(s.testbed.encoder_noise_std, 0.001 * kDeg, 1e-18);
  EXPECT_TRUE(s.satellite_initial.R_ine_sat.isApprox(
      matrix_from_euler_zyx(Vector3d(10, 20, 30) * kDeg), 1e-15));
  const Eigen::AngleAxisd aa(s.system.satellite.R_sat_base);
  EXPECT_NEAR(aa.angle(), 33.3 * kDeg, 1e-12);
  EXPECT_TRUE(aa.axis().isApprox(Vector3d(1, 2, 3).normalized(), 1e-12));
  EXPECT_EQ(s.controller.K_omega, Vector3d::Constant(0.7));
  EXPECT_NEAR(s.fri.receive_timeout, 0.025, 1e-18);
  EXPECT_NEAR(s.fri.max_step, 0.25 * kDeg, 1e-18);
  EXPECT_DOUBLE_EQ(s.fri.answer_period(), 0.006);
}

TEST(ScenarioYaml, FriReceiveTimeoutDefaultsToFiveSendPeriods) {
  EXPECT_EQ(paper_scenario_default().fri.receive_timeout, 0.005);
  EXPECT_EQ(load_scenario_string("fri:\n  send_period_ms: 4\n", "x.yaml").fri.receive_timeout, 0.02);
  EXPECT_EQ(load_scenario_string("fri:\n  send_period_ms: 4\n  receive_timeout_s: 0.3\n", "x.yaml").fri.receive_timeout, 0.3);
}

// ---- Shipped scenarios ----------------------------------------------------------------------

TEST(ScenarioYaml, EveryShippedScenarioLoads) {
  ASSERT_TRUE(fs::is_directory(scenario_dir())) << scenario_dir();
  int count = 0;
  for (const auto& entry : fs::directory_iterator(scenario_dir())) {
    if (entry.path().extension() != ".yaml") continue;
    ++count;
    try {
      const Scenario s = load_scenario_file(entry.path().string());
      EXPECT_EQ(s.name, entry.path().stem().string()) << "name should match the file name";
      EXPECT_FALSE(s.description.empty()) << entry.path();
    } catch (const std::exception& e) {
      ADD_FAILURE() << entry.path() << ": " << e.what();
    }
  }
  for (const char* f : {"paper.yaml", "paper_hard_target.yaml", "near_singular.yaml",
                        "paper_latency.yaml", "ideal.yaml"})
    EXPECT_TRUE(fs::exists(scenario_dir() / f)) << f;
  EXPECT_GE(count, 5);
}

// End-effector pose at the scenario's start, and distance/rotation to its target.
void start_to_target(const Scenario& s, double& distance, double& rotation, double& sigma_min) {
  Data data(s.system);
  forward_kinematics(s.system, data, s.satellite_initial, s.theta_initial);
  compute_jacobians(data);
  distance = (s.r_ee_desired_ine - data.ee[0].r_ee_ine).norm();
  rotation = Eigen::AngleAxisd(data.ee[0].R_ine_ee.transpose() * s.R_ine_ee_desired).angle();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(Eigen::MatrixXd(data.ee[0].J_m));
  sigma_min = svd.singularValues()(svd.singularValues().size() - 1);
}

TEST(ScenarioYaml, ShippedScenariosAreWhatTheySay) {
  const Scenario paper = load_scenario_file(scenario_path("paper.yaml"));
  double d_paper, r_paper, s_paper;
  start_to_target(paper, d_paper, r_paper, s_paper);
  EXPECT_NEAR(d_paper, 0.466, 0.002);  // |r_ee_des - r_ee(0)| of section 4.2

  const Scenario hard = load_scenario_file(scenario_path("paper_hard_target.yaml"));
  double d_hard, r_hard, s_hard;
  start_to_target(hard, d_hard, r_hard, s_hard);
  EXPECT_GT(d_hard, d_paper + 0.15);
  EXPECT_GT(r_hard, r_paper + 30 * kDeg);

  const Scenario sing = load_scenario_file(scenario_path("near_singular.yaml"));
  double d_sing, r_sing, s_sing;
  start_to_target(sing, d_sing, r_sing, s_sing);
  EXPECT_LT(s_sing, 0.01);  // next to a singularity
  EXPECT_LT(s_sing, sing.controller.dls_epsilon);  // so the damping is active at the start
  EXPECT_EQ(sing.controller.pseudo_inverse, PseudoInverse::Damped);
  EXPECT_LT(std::fabs(sing.theta_initial[3]), 5 * kDeg);

  const Scenario lat = load_scenario_file(scenario_path("paper_latency.yaml"));
  EXPECT_EQ(lat.faults.profile, FaultProfile::Paper);
  EXPECT_EQ(lat.control_period, 0.025);
  EXPECT_GT(lat.faults.long_iteration_probability, 0.0);
  EXPECT_GT(lat.faults.long_iteration_min, lat.control_period);

  const Scenario ideal = load_scenario_file(scenario_path("ideal.yaml"));
  EXPECT_EQ(ideal.testbed.kind, TestbedKind::Ideal);
  // The three variants of the paper keep its initial state and (but hard target) its target.
  for (const Scenario* s : {&hard, &lat, &ideal}) {
    EXPECT_EQ(s->theta_initial, paper.theta_initial) << s->name;
    EXPECT_EQ(s->system.satellite.mass, 100.0) << s->name;
  }
  EXPECT_EQ(lat.r_ee_desired_ine, paper.r_ee_desired_ine);
  EXPECT_EQ(ideal.R_ine_ee_desired, paper.R_ine_ee_desired);
}

// ---- Errors ---------------------------------------------------------------------------------

// Loads `yaml` (named `source`) and expects a ScenarioError whose message contains the source,
// `key` and every one of `reasons`.
void expect_error(const std::string& yaml, const std::string& key,
                  const std::vector<std::string>& reasons, const std::string& source = "bad.yaml") {
  try {
    (void)load_scenario_string(yaml, source);
    ADD_FAILURE() << "no error for:\n" << yaml;
  } catch (const ScenarioError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(source), std::string::npos) << "no source in: " << msg;
    EXPECT_NE(msg.find(key + ": "), std::string::npos) << "no key '" << key << "' in: " << msg;
    EXPECT_EQ(e.key(), key) << msg;
    for (const auto& r : reasons)
      EXPECT_NE(msg.find(r), std::string::npos) << "no '" << r << "' in: " << msg;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
  }
}

TEST(ScenarioYamlErrors, UnknownKeysSuggestTheClosestOne) {
  expect_error("controller:\n  K_vv: 1\n", "controller.K_vv", {"unknown key", "'K_v'"});
  expect_error("duraton_s: 5\n", "duraton_s", {"unknown key", "'duration_s'"});
  expect_error("satellite:\n  mass: 5\n", "satellite.mass", {"unknown key", "'mass_kg'"});
  expect_error("K_omega: 1\n", "K_omega", {"unknown key", "'controller.K_omega'"});
  expect_error("testbed:\n  zzzzzzzzzz: 1\n", "testbed.zzzzzzzzzz",
               {"unknown key", "known keys here", "physics_step_s"});
  expect_error("satellite:\n  mount_axis_angle: {axis: [0, 0, 1], angel_deg: 5}\n",
               "satellite.mount_axis_angle.angel_deg", {"unknown key", "'angle_deg'"});
  expect_error("seed: 1\nseed: 2\n", "seed", {"duplicate key"});
}

TEST(ScenarioYamlErrors, WrongTypes) {
  expect_error("duration_s: abc\n", "duration_s", {"must be a number", "'abc'"});
  expect_error("duration_s: \"20\"\n", "duration_s", {"must be a number", "quoted"});
  expect_error("controller: 5\n", "controller", {"must be a mapping"});
  expect_error("controller:\n  K_v: {a: 1}\n", "controller.K_v", {"must be a number"});
  expect_error("testbed:\n  friction: 3\n", "testbed.friction", {"true or false"});
  expect_error("plant:\n  integration_substeps: 1.5\n", "plant.integration_substeps",
               {"must be an integer"});
  expect_error("seed: -1\n", "seed", {"negative"});
  expect_error("duration_s:\n", "duration_s", {"has no value"});
  expect_error("testbed:\n  kind: mujoko\n", "testbed.kind",
               {"unknown value 'mujoko'", "ideal, mujoco", "did you mean 'mujoco'"});
  expect_error("controller:\n  pseudo_inverse: pinv\n", "controller.pseudo_inverse",
               {"unknown value 'pinv'", "exact, damped"});
  expect_error("faults:\n  profile: 3\n", "faults.profile", {"unknown value '3'"});
}

TEST(ScenarioYamlErrors, WrongSizes) {
  expect_error("controller:\n  K_v: [1, 2]\n", "controller.K_v", {"must have 3 entries", "got 2"});
  expect_error("initial:\n  theta_deg: [1, 2, 3, 4, 5, 6]\n", "initial.theta_deg",
               {"must have 7 entries", "got 6", "iiwa14"});
  expect_error("satellite:\n  inertia_kgm2: [1, 2]\n", "satellite.inertia_kgm2",
               {"[Ixx, Iyy, Izz] or a 3x3 matrix"});
  expect_error("satellite:\n  inertia_kgm2: [[1, 0, 0], [0, 1, 0], [0, 0]]\n",
               "satellite.inertia_kgm2[2]", {"must have 3 entries"});
  expect_error("desired:\n  r_ee_m: 0.5\n", "desired.r_ee_m", {"must be a list"});
}

TEST(ScenarioYamlErrors, NonFiniteNumbers) {
  expect_error("controller:\n  K_v: [1, 1, .nan]\n", "controller.K_v[2]", {"must be finite"});
  expect_error("duration_s: .inf\n", "duration_s", {"must be finite"});
  expect_error("desired:\n  r_ee_m: [0.9, -.inf, 0]\n", "desired.r_ee_m[1]", {"must be finite"});
  expect_error("initial:\n  theta_rad: [0, 0, nan, 0, 0, 0, 0]\n", "initial.theta_rad[2]",
               {"must be finite"});
  expect_error("satellite:\n  mass_kg: 1e400\n", "satellite.mass_kg", {"out of the range"});
}

TEST(ScenarioYamlErrors, NegativeOrZeroWherePositiveIsRequired) {
  expect_error("satellite:\n  mass_kg: 0\n", "satellite.mass_kg", {"must be positive", "got 0"});
  expect_error("control_period_s: -0.001\n", "control_period_s", {"must be positive"});
  expect_error("controller:\n  K_v: [1, -1, 1]\n", "controller.K_v[1]", {"must not be negative"});
  expect_error("controller:\n  K_omega: -2\n", "controller.K_omega", {"must not be negative"});
  expect_error("controller:\n  dls_epsilon: 0\n", "controller.dls_epsilon", {"must be positive"});
  expect_error("controller:\n  velocity_limit_fraction: 1.5\n",
               "controller.velocity_limit_fraction", {"(0, 1]"});
  expect_error("controller:\n  joint_limit_margin_deg: -1\n", "controller.joint_limit_margin_deg",
               {"must not be negative"});
  expect_error("plant:\n  integration_substeps: 0\n", "plant.integration_substeps",
               {"must be >= 1"});
  expect_error("testbed:\n  encoder_noise_std_deg: -0.1\n", "testbed.encoder_noise_std_deg",
               {"must not be negative"});
  expect_error("output:\n  log_every: 0\n", "output.log_every", {"must be >= 1"});
  expect_error("faults:\n  command_delay_cycles: -1\n", "faults.command_delay_cycles",
               {"must be >= 0"});
  expect_error("faults:\n  long_iteration_min_s: 0.5\n  long_iteration_max_s: 0.1\n",
               "faults.long_iteration_max_s", {"must not be shorter"});
  expect_error("satellite:\n  inertia_kgm2: [1, 1, 5]\n", "satellite.inertia_kgm2",
               {"triangle inequality"});
  expect_error("satellite:\n  inertia_kgm2: [1, -1, 1]\n", "satellite.inertia_kgm2",
               {"positive definite"});
}

TEST(ScenarioYamlErrors, TwoFormsOfOneKey) {
  expect_error("initial:\n  theta_deg: [0, 0, 0, 0, 0, 0, 0]\n  theta_rad: [0, 0, 0, 0, 0, 0, 0]\n",
               "initial.theta_rad", {"conflicts with initial.theta_deg"});
  expect_error("desired:\n  Theta_ee_deg: [0, 0, 0]\n  R_ee_matrix: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n",
               "desired.R_ee_matrix", {"conflicts with desired.Theta_ee_deg"});
  expect_error(
      "satellite:\n  mount_rotation_deg: [0, 90, 0]\n  mount_axis_angle: {axis: [0, 1, 0], "
      "angle_deg: 90}\n",
      "satellite.mount_axis_angle", {"conflicts with satellite.mount_rotation_deg"});
}

TEST(ScenarioYamlErrors, JointsOutsideTheirLimits) {
  expect_error("initial:\n  theta_deg: [-26.25, 65.96, 0.72, 125, -63.15, -2.56, 140.79]\n",
               "initial.theta_deg[3]", {"125 deg", "joint 4", "'A4'", "[-120, 120] deg"});
  expect_error("initial:\n  theta_rad: [0, 0, 0, 0, 0, 0, -3.1]\n", "initial.theta_rad[6]",
               {"-3.1 rad", "joint 7", "'A7'"});
}

TEST(ScenarioYamlErrors, DesiredPositionOutsideTheWorkspace) {
  // Shoulder (joint 2) at [0.36, 0, 0] (base turned +90 deg about y); reach 0.42 + 0.40 + 0.126.
  expect_error("desired:\n  r_ee_m: [1.4, 0, 0]\n", "desired.r_ee_m",
               {"out of the workspace", "1.0400 m from the shoulder", "[0.3600, 0.0000, 0.0000]",
                "reaches at most 0.9460 m"});
  // Just inside the reach loads.
  EXPECT_NO_THROW(load_scenario_string("desired:\n  r_ee_m: [1.30, 0, 0]\n", "ok.yaml"));
  // The shoulder moves with the satellite's initial position.
  expect_error("initial:\n  r_s_m: [-0.5, 0, 0]\ndesired:\n  r_ee_m: [1.30, 0, 0]\n",
               "desired.r_ee_m", {"out of the workspace", "[-0.1400, 0.0000, 0.0000]"});
}

TEST(ScenarioYamlErrors, RobotsAndTiming) {
  expect_error("robot: iiwa15\n", "robot", {"unknown value 'iiwa15'", "iiwa14_urdf",
                                           "did you mean 'iiwa14'"});
  expect_error("robot: iiwa14_urdf\n", "initial.theta_deg", {"is required for robot"});
  EXPECT_NO_THROW(load_scenario_string(
      "robot: iiwa14_urdf\ninitial:\n  theta_deg: [0, 30, 0, -60, 0, 30, 0]\n", "urdf.yaml"));
  expect_error("duration_s: 0.5\ncontrol_period_s: 1\n", "control_period_s",
               {"longer than the duration"});
  expect_error("duration_s: 0.0005\n", "duration_s", {"longer than the duration"});
  expect_error("control_period_s: 0.0002\n", "testbed.physics_step_s",
               {"must not be longer than the control period"});
  EXPECT_NO_THROW(
      load_scenario_string("control_period_s: 0.0002\ntestbed:\n  kind: ideal\n", "ok.yaml"));
  expect_error("control_period_s: 0.025\nplant:\n  derivative_cutoff_hz: 25\n",
               "plant.derivative_cutoff_hz", {"Nyquist", "20 Hz"});
}

TEST(ScenarioYamlErrors, FriKeys) {
  expect_error("fri:\n  send_period_ms: 0\n", "fri.send_period_ms", {"must be >= 1"});
  expect_error("fri:\n  send_period_ms: 1.5\n", "fri.send_period_ms", {"must be an integer"});
  expect_error("fri:\n  send_period_ms: 5000\n", "fri.send_period_ms", {"<= 1000 ms"});
  expect_error("fri:\n  receive_multiplier: 0\n", "fri.receive_multiplier", {"must be >= 1"});
  expect_error("fri:\n  client_port: 70000\n", "fri.client_port", {"UDP port", "65535"});
  expect_error("fri:\n  send_period_ms: 10\n  receive_timeout_ms: 10\n", "fri.receive_timeout_ms",
               {"longer than the send period"});
  expect_error("fri:\n  receive_timeout_ms: 5\n  receive_timeout_s: 0.005\n", "fri.receive_timeout_s",
               {"conflicts with fri.receive_timeout_ms"});
  expect_error("fri:\n  connect_timeout_s: 0\n", "fri.connect_timeout_s", {"must be positive"});
  expect_error("fri:\n  max_step_deg: -1\n", "fri.max_step_deg", {"must be positive"});
  expect_error("fri:\n  joint_limit_margin_deg: -1\n", "fri.joint_limit_margin_deg", {"must not be negative"});
  expect_error("fri:\n  send_period: 1\n", "fri.send_period", {"unknown key", "'send_period_ms'"});
}

TEST(ScenarioYamlErrors, Probabilities) {
  expect_error("faults:\n  drop_probability: 1.5\n", "faults.drop_probability",
               {"[0, 1]", "1.5"});
  expect_error("faults:\n  long_iteration_probability: -0.1\n",
               "faults.long_iteration_probability", {"[0, 1]"});
  EXPECT_NO_THROW(load_scenario_string("faults:\n  drop_probability: 1\n", "ok.yaml"));
}

TEST(ScenarioYamlErrors, RotationsAndSyntax) {
  expect_error("desired:\n  R_ee_matrix: [[1, 0, 0], [0, 1, 0], [0, 0, 2]]\n",
               "desired.R_ee_matrix", {"not a proper rotation matrix"});
  expect_error("testbed:\n  base_rotation_matrix: [[1, 0, 0], [0, 1, 0], [0, 0, -1]]\n",
               "testbed.base_rotation_matrix", {"not a proper rotation matrix"});
  expect_error("satellite:\n  mount_axis_angle: {axis: [0, 0, 0], angle_deg: 5}\n",
               "satellite.mount_axis_angle.axis", {"must not be zero"});
  // A rotation written to 7 digits is accepted (projected onto the nearest rotation).
  const Scenario s = load_scenario_string(
      "satellite:\n  mount_rotation_matrix: [[0.7071068, 0, 0.7071068], [0, 1, 0], "
      "[-0.7071068, 0, 0.7071068]]\n",
      "ok.yaml");
  EXPECT_LT((s.system.satellite.R_sat_base.transpose() * s.system.satellite.R_sat_base -
             Matrix3d::Identity())
                .norm(),
            1e-14);
  try {
    (void)load_scenario_string("controller:\n  K_v: [1, 2\n", "syntax.yaml");
    ADD_FAILURE() << "no error for a YAML syntax error";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("syntax.yaml:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("YAML syntax error"), std::string::npos) << e.what();
  }
  expect_error("- 1\n- 2\n", "<document>", {"must be a mapping"});
}

TEST(ScenarioYamlErrors, FileErrorsNameTheFileAndLine) {
  const fs::path dir = fs::temp_directory_path() / ("spacehil_scenario_test_" +
                                                    std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  fs::create_directories(dir);
  const fs::path file = dir / "broken.yaml";
  {
    std::ofstream out(file);
    out << "name: broken\ncontroller:\n  K_v: [1, 1, -3]\n";
  }
  try {
    (void)load_scenario_file(file.string());
    ADD_FAILURE() << "no error";
  } catch (const ScenarioError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(file.string() + ":3:", 0), 0u) << msg;  // path:line:column first
    EXPECT_NE(msg.find("controller.K_v[2]: gain must not be negative"), std::string::npos) << msg;
    EXPECT_EQ(e.line(), 3);
    EXPECT_EQ(e.source(), file.string());
  }
  try {
    (void)load_scenario_file((dir / "missing.yaml").string());
    ADD_FAILURE() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.yaml"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
  fs::remove_all(dir);
}

// ---- Robots from files ----------------------------------------------------------------------

// A scenario file in a fresh temporary folder, removed with the object.
struct TempScenario {
  fs::path dir;
  explicit TempScenario(const std::string& tag)
      : dir(fs::temp_directory_path() /
            ("spacehil_file_arm_" + tag + "_" + std::to_string(::getpid()) + "_" +
             std::to_string(::testing::UnitTest::GetInstance()->random_seed()))) {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~TempScenario() { fs::remove_all(dir); }
  fs::path write(const std::string& name, const std::string& text) const {
    std::ofstream(dir / name) << text;
    return dir / name;
  }
};

const std::string kIiwaTheta = "initial:\n  theta_deg: [0, 30, 0, -60, 0, 30, 0]\n";

void expect_same_arm(const Arm& a, const Arm& b) {
  ASSERT_EQ(a.n, b.n);
  for (int i = 0; i < a.n; ++i) {
    const Link &x = a.links[i], &y = b.links[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.joint_name, y.joint_name);
    EXPECT_EQ(x.R_parent_link, y.R_parent_link) << i;
    EXPECT_EQ(x.p_parent_link, y.p_parent_link) << i;
    EXPECT_EQ(x.inertia.mass, y.inertia.mass) << i;
    EXPECT_EQ(x.inertia.com_F, y.inertia.com_F) << i;
    EXPECT_EQ(x.inertia.I_com_F, y.inertia.I_com_F) << i;
    EXPECT_EQ(x.limits.position_min, y.limits.position_min) << i;
    EXPECT_EQ(x.limits.position_max, y.limits.position_max) << i;
    EXPECT_EQ(x.limits.velocity_max, y.limits.velocity_max) << i;
    EXPECT_EQ(x.limits.torque_max, y.limits.torque_max) << i;
  }
  EXPECT_EQ(a.end_effectors[0].R_link_ee, b.end_effectors[0].R_link_ee);
  EXPECT_EQ(a.end_effectors[0].p_link_ee, b.end_effectors[0].p_link_ee);
  EXPECT_EQ(a.controller_joint_sign, b.controller_joint_sign);
}

TEST(ScenarioYamlFileRobots, IiwaUrdfFileIsTheBuiltInIiwa14Urdf) {
  const Arm builtin_arm = io::iiwa14_urdf();
  const std::string data = test::test_data_path("lbr_iiwa14.urdf");
  // Relative to the scenario's folder (here: a scenario named in tests/io next to tests/data),
  // and absolute.
  const std::string here = (fs::path(data).parent_path().parent_path() / "io" / "s.yaml").string();
  for (const std::string& path : {std::string("../data/lbr_iiwa14.urdf"), data}) {
    const Scenario s = load_scenario_string(
        "robot: {urdf: " + path + ", base_link: link_0, tip_link: link_ee}\n" + kIiwaTheta, here);
    EXPECT_EQ(s.arm_source.kind, ArmSourceKind::Urdf);
    EXPECT_EQ(s.robot, "iiwa14");  // the URDF's robot name
    expect_same_arm(s.system.arm, builtin_arm);
    EXPECT_EQ(s.arm_source.urdf_text, std::string(io::iiwa14_urdf_text()));
  }
}

TEST(ScenarioYamlFileRobots, DhTableAndUrdfOfOnePlanarArmAgree) {
  const TempScenario t("planar");
  t.write("planar3.urdf", test::planar3_urdf());
  const Scenario u = load_scenario_file(
      t.write("u.yaml",
              test::planar3_urdf_scenario("planar3.urdf"))
          .string());
  const Scenario d = load_scenario_file(t.write("d.yaml", test::planar3_dh_scenario()).string());
  EXPECT_EQ(d.arm_source.kind, ArmSourceKind::Dh);
  EXPECT_EQ(d.robot, "planar3_dh");
  EXPECT_EQ(u.robot, "planar3");
  const Arm &a = u.system.arm, &b = d.system.arm;
  ASSERT_EQ(a.n, 3);
  ASSERT_EQ(b.n, 3);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT((a.links[i].p_parent_link - b.links[i].p_parent_link).norm(), 1e-15) << i;
    EXPECT_LT((a.links[i].R_parent_link - b.links[i].R_parent_link).norm(), 1e-15) << i;
    EXPECT_NEAR(a.links[i].inertia.mass, b.links[i].inertia.mass, 1e-15) << i;
    EXPECT_LT((a.links[i].inertia.com_F - b.links[i].inertia.com_F).norm(), 1e-15) << i;
    EXPECT_LT((a.links[i].inertia.I_com_F - b.links[i].inertia.I_com_F).norm(), 1e-15) << i;
    EXPECT_NEAR(a.links[i].limits.position_max, b.links[i].limits.position_max, 1e-14) << i;
    EXPECT_NEAR(a.links[i].limits.velocity_max, b.links[i].limits.velocity_max, 1e-14) << i;
    EXPECT_EQ(a.links[i].limits.torque_max, b.links[i].limits.torque_max) << i;
  }
  EXPECT_LT((a.end_effectors[0].p_link_ee - b.end_effectors[0].p_link_ee).norm(), 1e-15);
}

TEST(ScenarioYamlFileRobots, TestbedRobotIsBehindTheSameControllerMap) {
  // testbed.robot is the same robot with other parameters, behind the same controller: the FRI
  // test-bed playing it must speak the scenario's wire (axis order and signs).
  const std::string data = test::test_data_path("lbr_iiwa14.urdf");
  const std::string file = "{urdf: " + data + ", base_link: link_0, tip_link: link_ee}";
  const Scenario sc = load_scenario_string(
      "robot:\n  urdf: " + data + "\n  base_link: link_0\n  tip_link: link_ee\n"
      "  controller_joint_order: [A7, A6, A5, A4, A3, A2, A1]\n  controller_joint_sign: [1, -1, 1, -1, 1, -1, 1]\n" +
          kIiwaTheta + "testbed:\n  kind: mujoco\n  friction: false\n  robot: " + file + "\n",
      "dir/s.yaml");
  const Arm &arm = sc.system.arm, &tb = sc.testbed.robot.arm;
  ASSERT_EQ(tb.n, 7);
  for (std::size_t k = 0; k < 7; ++k) {
    EXPECT_EQ(arm.controller_joint_order[k], static_cast<int>(6 - k));
    EXPECT_EQ(tb.controller_joint_order[k], arm.controller_joint_order[k]) << k;
    EXPECT_EQ(tb.controller_joint_sign[k], arm.controller_joint_sign[k]) << k;
  }
}

TEST(ScenarioYamlFileRobots, RoundTripNeedsNoFile) {
  const TempScenario t("round_trip");
  t.write("planar3.urdf", test::planar3_urdf());
  const Scenario u = load_scenario_file(
      t.write("u.yaml",
              "robot: {urdf: planar3.urdf, base_link: base, tip_link: ee, "
              "controller_joint_sign: [1, -1, 1]}\n"
              "initial:\n  theta_deg: [10, 20, 30]\ndesired:\n  r_ee_m: [0.1, 0.2, 0.3]\n")
          .string());
  EXPECT_EQ(u.system.arm.controller_joint_sign[1], -1.0);
  // Names and numbers mixed (the planar arm's joints are j1, j2, j3): axis A1 reads joint 3.
  const Scenario o = load_scenario_file(
      t.write("o.yaml",
              "robot: {urdf: planar3.urdf, base_link: base, tip_link: ee, "
              "controller_joint_sign: [1, -1, 1], controller_joint_order: [3, j1, \"j2\"]}\n"
              "initial:\n  theta_deg: [10, 20, 30]\ndesired:\n  r_ee_m: [0.1, 0.2, 0.3]\n")
          .string());
  EXPECT_EQ((std::vector<int>(o.system.arm.controller_joint_order.begin(), o.system.arm.controller_joint_order.begin() + 3)),
            (std::vector<int>{2, 0, 1}));
  const Scenario d = load_scenario_file(t.write("d.yaml", test::planar3_dh_scenario()).string());
  const std::string iiwa = "robot: {urdf: " + test::test_data_path("lbr_iiwa14.urdf") +
                           ", base_link: link_0, tip_link: link_ee, name: my_iiwa}\n" + kIiwaTheta;
  const Scenario k = load_scenario_string(iiwa, "iiwa_file.yaml");
  const std::string u_yaml = scenario_to_yaml(u), d_yaml = scenario_to_yaml(d);
  fs::remove_all(t.dir);  // the written scenarios must not need the URDF any more
  expect_round_trip(u, "URDF arm");
  expect_round_trip(o, "URDF arm with a controller joint order");
  // A DH table's joints by number (its names are generated: joint_1..).
  std::string dh_text = test::planar3_dh_scenario();
  dh_text.replace(dh_text.find("  name: planar3_dh\n"), 19, "  name: planar3_dh\n  controller_joint_order: [2, joint_3, 1]\n");
  const Scenario dh_order = load_scenario_string(dh_text, "dh_order.yaml");
  EXPECT_EQ(dh_order.arm_source.controller_joint_order, (std::vector<int>{1, 2, 0}));
  expect_round_trip(dh_order, "DH arm with a controller joint order");
  expect_round_trip(d, "DH arm");
  expect_round_trip(k, "iiwa URDF file");
  EXPECT_EQ(u_yaml.find("planar3.urdf"), std::string::npos) << u_yaml;
  EXPECT_NE(u_yaml.find("urdf_text: |"), std::string::npos) << "not a readable block:\n" << u_yaml;
  EXPECT_NE(scenario_to_yaml(k).find("urdf_text: |"), std::string::npos);
  EXPECT_EQ(k.robot, "my_iiwa");
  // A URDF a literal block cannot carry exactly (trailing blanks, CR LF) goes quoted.
  std::string crlf = test::planar3_urdf();
  crlf.replace(crlf.find('\n'), 1, " \r\n");
  Scenario q = u;
  q.arm_source.urdf_text = crlf;
  const Scenario back = load_scenario_string(scenario_to_yaml(q), "q.yaml");
  EXPECT_EQ(back.arm_source.urdf_text, crlf);
  EXPECT_NE(d_yaml.find("alpha_rad"), std::string::npos);
}

// The error names the source, its line and the key.
void expect_error_at(const std::string& yaml, const std::string& key, int line,
                     const std::vector<std::string>& reasons,
                     const std::string& source = "dir/bad.yaml") {
  expect_error(yaml, key, reasons, source);
  try {
    (void)load_scenario_string(yaml, source);
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind(source + ":" + std::to_string(line) + ":", 0), 0u)
        << e.what();
  }
}

// A one-joint DH arm with `row`.
std::string dh_with_row(const std::string& row) {
  std::string s = "robot:\n  dh:\n    convention: standard\n    inertia_frame: joint\n    rows:\n";
  s += "      - " + row + "\n";
  return s + "initial:\n  theta_deg: [0]\n";
}

const std::string kRow =
    "{a_m: 0.3, alpha_deg: 0, d_m: 0, mass_kg: 1, com_m: [0.1, 0, 0], inertia_kgm2: [1, 1, 1]";

TEST(ScenarioYamlErrors, MountAxisAngleNamesItsLine) {
  expect_error_at("name: x\nsatellite:\n  mount_axis_angle: {angle_deg: 5}\n",
                  "satellite.mount_axis_angle", 3, {"needs 'axis'"});
  expect_error_at("name: x\nsatellite:\n  mount_axis_angle: {axis: [0, 0, 1]}\n",
                  "satellite.mount_axis_angle", 3, {"needs 'angle_deg' or 'angle_rad'"});
  // An empty value: yaml-cpp marks it on the next line; the message names the key's.
  expect_error_at("name: x\nsatellite:\n  mount_axis_angle:\nduration_s: 3\n",
                  "satellite.mount_axis_angle", 3, {"has no value"});
  expect_error_at("name: x\nsatellite:\n  mount_axis_angle: {axis: [0, 0, 0], angle_deg: 5}\n",
                  "satellite.mount_axis_angle.axis", 3, {"must not be zero"});
}

TEST(ScenarioYamlErrors, FileRobots) {
  const std::string data = test::test_data_path("lbr_iiwa14.urdf");
  expect_error_at("name: x\nrobot: {urdf: nowhere.urdf, base_link: a, tip_link: b}\n", "robot.urdf",
                  2, {"cannot open the URDF file", "dir/nowhere.urdf"});
  expect_error_at("robot:\n  urdf: " + data + "\n  base_link: link_9\n  tip_link: link_ee\n",
                  "robot.base_link", 3, {"base link 'link_9' not found"});
  expect_error_at("robot:\n  urdf: " + data + "\n  base_link: link_0\n  tip_link: link_x\n",
                  "robot.tip_link", 4, {"tip link 'link_x' not found"});
  expect_error_at("robot:\n  urdf: " + data + "\n  tip_link: link_ee\n", "robot.base_link", 2,
                  {"is required"});
  expect_error_at("robot:\n  urdf_text: \"<robot name='r'>\"\n  base_link: a\n  tip_link: b\n",
                  "robot.urdf_text", 2, {"malformed URDF"});
  expect_error_at("robot:\n  name: r\n", "robot", 2, {"needs one of: urdf"});
  expect_error_at("robot:\n  urdf: a.urdf\n  dh: {}\n", "robot.dh", 3,
                  {"conflicts with robot.urdf"});
  expect_error_at("robot: [iiwa14]\n", "robot", 1, {"built-in robot name or a mapping"});
  // Sign maps: entries and count.
  expect_error_at("robot:\n  urdf: " + data +
                      "\n  base_link: link_0\n  tip_link: link_ee\n  controller_joint_sign: "
                      "[1, 1, 1, 0.5, 1, 1, 1]\n" +
                      kIiwaTheta,
                  "robot.controller_joint_sign[3]", 5, {"must be +1 or -1", "0.5"});
  expect_error_at("robot:\n  urdf: " + data +
                      "\n  base_link: link_0\n  tip_link: link_ee\n  controller_joint_sign: "
                      "[1, 1, 1]\n" +
                      kIiwaTheta,
                  "robot.controller_joint_sign", 5, {"must have 7 entries", "got 3"});
  // Order maps: a joint twice, a name the file does not have, a number beyond the arm, the count.
  const std::string iiwa_file = "robot:\n  urdf: " + data + "\n  base_link: link_0\n  tip_link: link_ee\n";
  expect_error_at(iiwa_file + "  controller_joint_order: [A1, A2, A3, 4, A5, A4, A7]\n" + kIiwaTheta,
                  "robot.controller_joint_order[5]", 5,
                  {"joint 4 ('A4') is named twice", "axis A4 reads it already"});
  expect_error_at(iiwa_file + "  controller_joint_order: [A1, A2, A3, A4, A5, A6, joint_7]\n" + kIiwaTheta,
                  "robot.controller_joint_order[6]", 5,
                  {"unknown joint 'joint_7'", "A1, A2, A3, A4, A5, A6, A7"});
  expect_error_at(iiwa_file + "  controller_joint_order: [1, 2, 3, 4, 5, 6, 8]\n" + kIiwaTheta,
                  "robot.controller_joint_order[6]", 5, {"joint number 8 is beyond the arm's 7 joints"});
  expect_error_at(iiwa_file + "  controller_joint_order: [0, 2, 3, 4, 5, 6, 7]\n" + kIiwaTheta,
                  "robot.controller_joint_order[0]", 5, {"must be >= 1"});
  expect_error_at(iiwa_file + "  controller_joint_order: [A2, A1]\n" + kIiwaTheta,
                  "robot.controller_joint_order", 5, {"must have 7 entries", "got 2"});
  // DH tables.
  expect_error_at(dh_with_row("{a_m: 0.3, alpha_deg: 0, d_m: 0, com_m: [0, 0, 0], "
                              "inertia_kgm2: [1, 1, 1]}"),
                  "robot.dh.rows[0].mass_kg", 6, {"is required", "mass"});
  expect_error_at(dh_with_row("{a_m: 0.3, d_m: 0, mass_kg: 1, com_m: [0, 0, 0], "
                              "inertia_kgm2: [1, 1, 1]}"),
                  "robot.dh.rows[0].alpha_deg", 6, {"is required", "alpha_rad"});
  expect_error_at(dh_with_row(kRow + ", inertia_kgm2: [1, 1, 1]}"), "robot.dh.rows[0].inertia_kgm2",
                  6, {"duplicate key"});
  expect_error_at(dh_with_row("{a_m: 0.3, alpha_deg: 0, d_m: 0, mass_kg: 1, com_m: [0, 0, 0],\n"
                              "         inertia_kgm2: [1, 1, 5]}"),
                  "robot.dh.rows[0].inertia_kgm2", 7, {"triangle inequality"});
  expect_error_at(dh_with_row("{a_m: 0.3, alpha_deg: 0, d_m: 0, mass_kg: 1, com_m: [0, 0, 0], "
                              "inertia_kgm2: [1, 1, 1, 0, 0, 2]}"),
                  "robot.dh.rows[0].inertia_kgm2", 6, {"positive definite"});
  expect_error_at(dh_with_row(kRow + ", position_limits_deg: [90, -90]}"),
                  "robot.dh.rows[0].position_limits_deg", 6,
                  {"lower limit 90 must be below the upper limit -90"});
  expect_error_at(dh_with_row(kRow + ", velocity_limit_deg_s: 0}"),
                  "robot.dh.rows[0].velocity_limit_deg_s", 6, {"must be positive"});
  expect_error_at(dh_with_row(kRow + ", masss_kg: 1}"), "robot.dh.rows[0].masss_kg", 6,
                  {"unknown key", "'mass_kg'"});
  expect_error_at("robot:\n  dh:\n    inertia_frame: joint\n    rows: []\n", "robot.dh.convention",
                  3, {"is required", "standard or modified"});
  expect_error_at("robot:\n  dh:\n    convention: craig\n    inertia_frame: joint\n    rows: []\n",
                  "robot.dh.convention", 3, {"unknown value 'craig'", "standard, modified"});
  expect_error_at(
      "robot:\n  dh:\n    convention: modified\n    inertia_frame: joint\n    rows: []\n",
      "robot.dh.rows", 5, {"1..20 rows"});
  expect_error_at(dh_with_row(kRow + "}")
                      .replace(dh_with_row(kRow + "}").find("initial"), std::string::npos,
                               "initial:\n  theta_deg: [0, 0]\n"),
                  "initial.theta_deg", 8, {"must have 1 entries", "dh_arm"});
  // A file arm named like a built-in one still needs its initial joints.
  expect_error(
      "robot:\n  name: iiwa14\n  urdf: " + data + "\n  base_link: link_0\n  tip_link: link_ee\n",
      "initial.theta_deg", {"is required for robot 'iiwa14'"}, "dir/bad.yaml");
  // The MuJoCo test-bed's friction is the iiwa's.
  expect_error_at(dh_with_row(kRow + "}") +
                      "desired:\n  r_ee_m: [0.3, 0, 0]\n"
                      "testbed:\n  kind: mujoco\n  friction: true\n",
                  "testbed.friction", 13,
                  {"built-in iiwa 14 robots only", "is from a file", "friction: false"});
  // So is a 7-joint file arm's, even when the file is the iiwa's own URDF.
  expect_error("robot:\n  urdf: " + data + "\n  base_link: link_0\n  tip_link: link_ee\n"
               "initial:\n  theta_deg: [0, 30, 0, -60, 0, 30, 0]\n"
               "testbed:\n  kind: mujoco\n  friction: true\n",
               "testbed.friction", {"built-in iiwa 14 robots only", "from a file"}, "dir/bad.yaml");
  EXPECT_NO_THROW(load_scenario_string(
      dh_with_row(kRow + "}") + "desired:\n  r_ee_m: [0.3, 0, 0]\ntestbed:\n  kind: mujoco\n",
      "ok.yaml"));
}

}  // namespace
}  // namespace spacehil

namespace spacehil {
namespace {

// controller.joints and hold_joints on the two-arm tree: the task's joints by default, every
// joint with `joints: all`, less the ones held; the mask survives the scenario's round trip.
TEST(ScenarioYamlTree, ControllerJointsSelectTheMovingJoints) {
  const std::string base = (scenario_dir() / "two_arm_servicer.yaml").string();
  const Scenario task = io::load_scenario_file(base);
  EXPECT_EQ(task.controller.active_joints, (1u << 14) - 1u);  // both arms, not the appendages
  std::ifstream in(base);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string yaml = ss.str();
  const std::string key = "  joints: task";
  const std::size_t at = yaml.find(key);
  ASSERT_NE(at, std::string::npos);
  yaml.replace(at, key.size(), "  joints: all\n  hold_joints: [antenna_elevation]");
  const Scenario all = io::load_scenario_string(yaml, base);
  EXPECT_EQ(all.controller.active_joints, ((1u << 17) - 1u) & ~(1u << 16));
  const Scenario again =
      io::load_scenario_string(io::scenario_to_yaml(all), (scenario_dir() / "again.yaml").string());
  EXPECT_EQ(again.controller.active_joints, all.controller.active_joints);
}

// A tree URDF with a CAD tensor that breaks A + B >= C: refused by default, repaired on request
// (noted, physical, and kept through the scenario's round trip).
TEST(ScenarioYamlTree, MakeInertiaPhysicalRepairsAFileTensor) {
  const std::string urdf =
      "<robot name=\"bad_cad\">"
      "<link name=\"bus\"><inertial><mass value=\"100\"/><inertia ixx=\"10\" iyy=\"10\" "
      "izz=\"10\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>"
      "<link name=\"boom\"><inertial><origin xyz=\"0 0 0.5\"/><mass value=\"5\"/><inertia "
      "ixx=\"0.1\" iyy=\"0.1\" izz=\"0.3\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>"
      "<joint name=\"j\" type=\"continuous\"><parent link=\"bus\"/><child link=\"boom\"/>"
      "<origin xyz=\"1 0 0\"/><axis xyz=\"0 1 0\"/></joint><link name=\"tip\"/>"
      "<joint name=\"t\" type=\"fixed\"><parent link=\"boom\"/><child link=\"tip\"/>"
      "<origin xyz=\"0 0 1\"/></joint></robot>";
  const std::string yaml = "robot:\n  root_is_spacecraft: true\n  urdf_text: '" + urdf +
                           "'\ninitial:\n  theta_rad: [0.2]\ndesired:\n  r_ee_m: [1.3, 0, 0.9]\n";
  try {
    io::load_scenario_string(yaml, "bad.yaml");
    ADD_FAILURE() << "a non-physical tensor was accepted";
  } catch (const io::ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("triangle"), std::string::npos) << e.what();
  }
  const std::string fixed = std::string(yaml).insert(yaml.find("  urdf_text"),
                                                      "  make_inertia_physical: true\n");
  const Scenario sc = io::load_scenario_string(fixed, "fixed.yaml");
  EXPECT_TRUE(satisfies_triangle_inequality(sc.system.arm.links[0].inertia.I_com_F, 1e-12));
  bool noted = false;
  for (const std::string& n : sc.system.arm.notes) noted |= n.find("A + B >= C") != std::string::npos;
  EXPECT_TRUE(noted);
  const Scenario again = io::load_scenario_string(io::scenario_to_yaml(sc), "again.yaml");
  EXPECT_EQ(again.system.arm.links[0].inertia.I_com_F, sc.system.arm.links[0].inertia.I_com_F);
}

TEST(ScenarioYamlTree, HardwareArmNamesAnEndEffector) {
  const std::string base = (scenario_dir() / "two_arm_hil.yaml").string();
  const Scenario sc = io::load_scenario_file(base);
  EXPECT_EQ(sc.hardware_ee, 0);  // left_tcp
  const Scenario again =
      io::load_scenario_string(io::scenario_to_yaml(sc), (scenario_dir() / "again.yaml").string());
  EXPECT_EQ(again.hardware_ee, 0);
  std::ifstream in(base);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string yaml = ss.str();
  const std::string key = "\nhardware_arm: left_tcp";
  const std::size_t at = yaml.find(key);
  ASSERT_NE(at, std::string::npos);
  yaml.replace(at, key.size(), "\nhardware_arm: left_hand");
  try {
    io::load_scenario_string(yaml, base);
    ADD_FAILURE() << "an unknown hardware_arm was accepted";
  } catch (const io::ScenarioError& e) {
    EXPECT_EQ(e.key(), "hardware_arm");
    EXPECT_NE(std::string(e.what()).find("names no end effector of robot 'two_arm_servicer' (it has "
                                         "left_tcp, right_tcp)"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace spacehil
