// Microgravity emulation on the MuJoCo test-bed (runtime/emulation.hpp, docs/emulation.md):
//  - gravity compensation: with the arm at rest and in slow motion (no contact) the external
//    torque estimate (the ground arm's model minus the test-bed's torque sensors) stays within
//    the sensors' noise when the model matches;
//  - contact with a fixed mock-up: the emulated run against the same experiment as one pure
//    MuJoCo simulation (validation/emulation_reference.hpp), at delay 0 and 5 ms;
//  - delay 25 ms: the naive emulation's energy grows in contact, the passivity controller's
//    does not.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "spacehil/dynamics/momentum.hpp"
#include "spacehil/io/scenario_yaml.hpp"
#include "spacehil/kinematics/kinematics.hpp"
#include "spacehil/model/rotations.hpp"
#include "spacehil/mujoco/testbed.hpp"
#include "spacehil/runtime/hil_loop.hpp"
#include "spacehil/validation/emulation_reference.hpp"
#include "support/allocation_counter.hpp"
#include "support/logged_run.hpp"

using namespace spacehil;

namespace {

using EmuRun = test::LoggedRun;

EmuRun run_on_testbed(const Scenario& sc, long* allocations = nullptr) {
  MujocoTestbed robot(sc.system.arm, sc.theta_initial, sc.testbed, sc.seed);
  return test::run_logged(sc, robot, allocations);
}

Vector3d v3(const Vec3Array& a) { return Vector3d(a[0], a[1], a[2]); }

// The paper's arm on the MuJoCo test-bed, emulated with the given keys (no contact).
Scenario testbed_scenario(const std::string& emulation_yaml, double duration,
                          const std::string& testbed_yaml = "") {
  return test::emulation_test_scenario("kind: mujoco" + testbed_yaml, emulation_yaml, duration);
}

double max_abs_joint(const LogRecord& r, const JointArray LogRecord::*field, int n) {
  double m = 0.0;
  for (int i = 0; i < n; ++i) m = std::max(m, std::fabs((r.*field)[static_cast<std::size_t>(i)]));
  return m;
}

}  // namespace

// The arm at rest: the space controller holds the start pose (a limp arm would random-walk
// under the noise: its wrist is light), and the robot's torque sensors (noise 0.05 N m) minus the
// model of the arm in gravity leave only the noise (the estimate averages two samples:
// sigma / sqrt(2)): every joint's residual within 4.5 sigma, its mean within 4 sigma /
// sqrt(samples) (the samples overlap in pairs: a looser bound than it looks).
TEST(EmulationTestbed, GravityCompensationResidualAtRestIsTheSensorNoise) {
  const double sigma = 0.05;
  Scenario sc = testbed_scenario("  controller: jt\n", 1.0,
                                 ", torque_noise_std_Nm: " + std::to_string(sigma));
  Data d(sc.system);
  compute_model_plant(sc.system, d, sc.satellite_initial, sc.theta_initial);
  sc.r_ee_desired_ine = d.ee[0].r_ee_ine;
  sc.R_ine_ee_desired = d.ee[0].R_ine_ee;
  const EmuRun r = run_on_testbed(sc);
  ASSERT_EQ(r.summary.status, RunStatus::Completed) << r.summary.message;
  const int n = sc.system.arm.n;
  std::vector<double> mean(static_cast<std::size_t>(n), 0.0);
  double worst = 0.0;
  for (const LogRecord& rec : r.log) {
    worst = std::max(worst, max_abs_joint(rec, &LogRecord::tau_external, n));
    for (int i = 0; i < n; ++i)
      mean[static_cast<std::size_t>(i)] += rec.tau_external[static_cast<std::size_t>(i)] / static_cast<double>(r.log.size());
  }
  EXPECT_LT(worst, 4.5 * sigma);
  for (int i = 0; i < n; ++i)
    EXPECT_LT(std::fabs(mean[static_cast<std::size_t>(i)]), 4.0 * sigma / std::sqrt(static_cast<double>(r.log.size())))
        << "joint " << i + 1;
  double drift = 0.0;
  for (int i = 0; i < n; ++i)
    drift = std::max(drift, std::fabs(r.log.back().theta_emulated[static_cast<std::size_t>(i)] - sc.theta_initial[i]));
  std::printf("at rest: worst residual %.4f N m (sigma %.3f), emulated joints within %.2e rad\n", worst, sigma, drift);
}

// Slow motion: the Jacobian-transpose space controller moves the emulated arm toward the
// paper's desired pose (the robot follows it); the residual with the full model along the
// commanded motion stays within the noise-free bound found here, and the residual with the
// gravity model alone is larger by the robot's own inertial torques.
TEST(EmulationTestbed, GravityCompensationResidualInSlowMotion) {
  const int n = 7;
  auto residual = [&](const char* compensation) {
    Scenario sc = testbed_scenario(std::string("  controller: jt\n  compensation: ") + compensation + "\n", 2.0);
    const EmuRun r = run_on_testbed(sc);
    EXPECT_EQ(r.summary.status, RunStatus::Completed) << r.summary.message;
    double worst = 0.0, moved = 0.0;
    for (const LogRecord& rec : r.log) {
      worst = std::max(worst, max_abs_joint(rec, &LogRecord::tau_external, n));
      moved = std::max(moved, max_abs_joint(rec, &LogRecord::dtheta_estimated, n));
    }
    std::printf("slow motion (%s): worst residual %.4f N m, fastest joint %.3f rad/s\n", compensation, worst, moved);
    return worst;
  };
  const double full = residual("dynamics"), gravity_only = residual("gravity");
  EXPECT_LT(full, 0.5);
  EXPECT_GT(gravity_only, full);
}

namespace {

// The contact experiment: the Jacobian-transpose space controller drives the end effector
// toward a point 8 cm along the base's -z axis (down), and a box fixed to the base stands in the
// way: its top face 2 cm below the tip sphere (radius 3 cm). Delays in ms on both paths.
Scenario contact_scenario(int delay_ms, const std::string& passivity, double duration) {
  Scenario sc = testbed_scenario("  controller: jt\n  sensing_delay_ms: " + std::to_string(delay_ms) +
                                     "\n  command_delay_ms: " + std::to_string(delay_ms) +
                                     "\n  passivity: " + passivity + "\n",
                                 duration);
  Data d(sc.system);
  compute_model_plant(sc.system, d, sc.satellite_initial, sc.theta_initial);
  const SatellitePose& s = sc.satellite_initial;
  const Matrix3d R_ine_base = s.R_ine_sat * sc.system.satellite.R_sat_base;
  const Vector3d r_base_ine = s.r_s_ine + s.R_ine_sat * sc.system.satellite.r_q_sat;
  const Vector3d u_base(0.0, 0.0, -1.0);
  sc.r_ee_desired_ine = d.ee[0].r_ee_ine + 0.08 * (R_ine_base * u_base);
  sc.R_ine_ee_desired = d.ee[0].R_ine_ee;
  ContactMockup& m = sc.testbed.mockup;
  m.enabled = true;
  m.tip_radius = 0.03;
  m.half_extents = Vector3d(0.3, 0.3, 0.05);
  m.R_base_box.setIdentity();
  const Vector3d p0_base = R_ine_base.transpose() * (d.ee[0].r_ee_ine - r_base_ine);
  m.center_base = p0_base + (m.tip_radius + 0.02 + m.half_extents.z()) * u_base;
  if (std::getenv("SPACEHIL_PRINT_CONTACT_SCENARIO") != nullptr)
    std::printf("desired r_ee_m %.6f %.6f %.6f, Theta_ee_deg %.6f %.6f %.6f; mockup center_m "
                "%.6f %.6f %.6f\n",
                sc.r_ee_desired_ine.x(), sc.r_ee_desired_ine.y(), sc.r_ee_desired_ine.z(),
                euler_zyx_from_matrix(sc.R_ine_ee_desired).x() * 180.0 / 3.14159265358979323846,
                euler_zyx_from_matrix(sc.R_ine_ee_desired).y() * 180.0 / 3.14159265358979323846,
                euler_zyx_from_matrix(sc.R_ine_ee_desired).z() * 180.0 / 3.14159265358979323846,
                m.center_base.x(), m.center_base.y(), m.center_base.z());
  return sc;
}

struct Comparison {
  double max_ee_error = 0.0;      // m, emulated vs pure, inertial end-effector position
  double max_joint_error = 0.0;   // rad
  double peak_force_pure = 0.0;   // N
  double max_penetration_pure = 0.0;  // m
  double final_ee_error = 0.0;    // m
};

Comparison compare(const EmuRun& r, const std::vector<EmulationReferenceSample>& ref, int n) {
  Comparison c;
  const std::size_t m = std::min(r.log.size(), ref.size());
  for (std::size_t k = 0; k < m; ++k) {
    const double e = (v3(r.log[k].r_ee_ine) - ref[k].r_ee_ine).norm();
    c.max_ee_error = std::max(c.max_ee_error, e);
    for (int i = 0; i < n; ++i)
      c.max_joint_error = std::max(c.max_joint_error, std::fabs(r.log[k].theta_emulated[static_cast<std::size_t>(i)] - ref[k].theta[i]));
    c.peak_force_pure = std::max(c.peak_force_pure, ref[k].contact_force_tip.norm());
    c.max_penetration_pure = std::max(c.max_penetration_pure, ref[k].penetration);
    c.final_ee_error = e;
  }
  return c;
}

}  // namespace

TEST(EmulationTestbed, ContactAgreesWithThePureSimulation) {
  for (const int delay : {0, 5}) {
    const Scenario sc = contact_scenario(delay, "off", 1.5);
    const std::vector<EmulationReferenceSample> ref = simulate_emulation_reference(sc);
    const EmuRun r = run_on_testbed(sc);
    ASSERT_EQ(r.summary.status, RunStatus::Completed) << r.summary.message;
    const Comparison c = compare(r, ref, sc.system.arm.n);
    std::printf("delay %d ms: max ee error %.3f mm, final %.3f mm, max joint error %.2e rad, "
                "pure: peak force %.1f N, penetration %.2f mm; momentum change %.2e\n",
                delay, c.max_ee_error * 1e3, c.final_ee_error * 1e3, c.max_joint_error,
                c.peak_force_pure, c.max_penetration_pure * 1e3,
                (ref.back().momentum - ref.front().momentum).norm());
    EXPECT_GT(c.peak_force_pure, 5.0) << "the arm should touch the mock-up";
    // The contact is internal to the pure system: momentum stays (MuJoCo's RK4, round-off).
    EXPECT_LT((ref.back().momentum - ref.front().momentum).norm(), 1e-9);
    // Tolerances (docs/emulation.md): at delay 0 the loop itself delays the contact by about
    // two periods (the torque sampled over the last one, the command reaching the robot's
    // setpoint over the next) and the robot's servo lags its setpoint: 0.20 mm measured, for
    // 2.3 mm of penetration; a 5 ms delay on each path adds 10 ms to the round trip, and the
    // rebound differs by about that time at the approach speed: 2.3 mm measured.
    if (delay == 0) EXPECT_LT(c.max_ee_error, 0.5e-3);
    if (delay == 5) EXPECT_LT(c.max_ee_error, 3.5e-3);
  }
}

// The cycles on the MuJoCo test-bed, with the full inverse dynamics, the delays, the passivity
// controller and the contact: no heap use per cycle.
TEST(EmulationTestbed, TheCyclesAllocateNothing) {
  ASSERT_TRUE(test::allocation_counter_works());
  auto allocations = [](double duration) {
    long n = 0;
    const EmuRun r = run_on_testbed(contact_scenario(5, "controller", duration), &n);
    EXPECT_EQ(r.summary.status, RunStatus::Completed) << r.summary.message;
    return n;
  };
  EXPECT_EQ(allocations(0.3), allocations(1.2));
}

namespace {

struct EnergyStats {
  RunStatus status = RunStatus::Completed;
  double t_end = 0.0;
  double observer_min = 0.0;              // J
  std::vector<double> window_peak;        // J, peak kinetic energy per 0.5 s window
  double dissipated = 0.0;                // J
};

EnergyStats energy_stats(const EmuRun& r) {
  EnergyStats e;
  e.status = r.summary.status;
  e.t_end = r.log.empty() ? 0.0 : r.log.back().t;
  for (const LogRecord& rec : r.log) {
    e.observer_min = std::min(e.observer_min, rec.passivity_observer);
    const auto w = static_cast<std::size_t>(rec.t / 0.5);
    if (e.window_peak.size() <= w) e.window_peak.resize(w + 1, 0.0);
    e.window_peak[w] = std::max(e.window_peak[w], rec.emulation_kinetic_energy);
    e.dissipated = rec.dissipated_passivity;
  }
  return e;
}

std::string windows(const EnergyStats& e) {
  std::string s;
  char buf[32];
  for (const double p : e.window_peak) {
    std::snprintf(buf, sizeof buf, " %.2e", p);
    s += buf;
  }
  return s;
}

}  // namespace

// 25 ms on each path (the paper's loop): the naive emulation's contact gains energy (the
// passivity observer goes strongly negative, the arm keeps bouncing with ten times the kinetic
// energy of the pure simulation); with the passivity controller the observer stays near zero,
// the kinetic energy decays, and the end effector stays within a few mm of the pure simulation.
// At 5 ms the controller costs no fidelity (it even removes the delay's extra bounce).
TEST(EmulationTestbed, DelayMakesTheNaiveContactGainEnergyAndThePassivityControllerBoundsIt) {
  struct Case {
    EnergyStats e;
    Comparison c;
    double pure_peak = 0.0;
  };
  auto run_case = [](int delay, const char* pc) {
    const Scenario sc = contact_scenario(delay, pc, 3.0);
    const EmuRun r = run_on_testbed(sc);
    const std::vector<EmulationReferenceSample> ref = simulate_emulation_reference(sc);
    Case k{energy_stats(r), compare(r, ref, sc.system.arm.n), 0.0};
    for (const EmulationReferenceSample& s : ref) k.pure_peak = std::max(k.pure_peak, s.kinetic_energy);
    std::printf("delay %2d ms, passivity %-10s: %s at %.2f s; observer min %.3e J, dissipated "
                "%.3e J; peak kinetic energy per 0.5 s:%s (pure: %.2e); max ee error vs pure %.2f mm\n",
                delay, pc, to_string(k.e.status), k.e.t_end, k.e.observer_min, k.e.dissipated,
                windows(k.e).c_str(), k.pure_peak, k.c.max_ee_error * 1e3);
    EXPECT_EQ(k.e.status, RunStatus::Completed);
    return k;
  };
  const Case naive25 = run_case(25, "off"), pc25 = run_case(25, "controller");
  const Case naive5 = run_case(5, "off"), pc5 = run_case(5, "controller");
  // Naive at 25 ms: energy generated and the bouncing sustained to the end.
  EXPECT_LT(naive25.e.observer_min, -0.1);
  EXPECT_GT(naive25.e.window_peak.back(), 3.0 * naive25.pure_peak);
  // Stabilised: the observer bounded near zero, the energy decaying below the pure peak.
  EXPECT_GT(pc25.e.observer_min, -0.01);
  EXPECT_LT(pc25.e.window_peak.back(), 0.5 * pc25.pure_peak);
  EXPECT_LT(pc25.c.max_ee_error, 5e-3);
  EXPECT_LT(pc25.c.max_ee_error, 0.3 * naive25.c.max_ee_error);
  EXPECT_LT(pc5.c.max_ee_error, 1.5 * naive5.c.max_ee_error);
}
