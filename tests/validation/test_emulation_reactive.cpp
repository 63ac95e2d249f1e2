// A reactive contact partner in microgravity emulation (docs/emulation.md "A reactive target",
// scenarios/emulation/contact_reactive.yaml): the moving mock-up's free body is pushed by the
// contact, as a dual-robot facility moves its target under the wrench measured at its mount.
//  - the test-bed's mount sensor against MuJoCo's own wrist force/torque sensor on the other
//    side of the same contact;
//  - the pure reference: servicer + target (a free joint in the one MuJoCo model) keep their
//    momentum while the target's own changes by the contact's impulse;
//  - the emulation: the target's momentum change is minus the servicer's (two independent
//    measurements of one contact: the mount sensor and the joint torques), it agrees with the
//    pure reference, a light target is pushed away, a heavy one reproduces the kinematic result;
//  - a robot without the mount sensor stops the run; the keys' errors; no heap use per cycle.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "spacehil/dynamics/momentum.hpp"
#include "spacehil/io/scenario_yaml.hpp"
#include "spacehil/mujoco/testbed.hpp"
#include "spacehil/robot/ideal_robot.hpp"
#include "spacehil/runtime/emulation_mockup.hpp"
#include "spacehil/runtime/hil_loop.hpp"
#include "spacehil/validation/emulation_reference.hpp"
#include "support/allocation_counter.hpp"
#include "support/logged_run.hpp"

using namespace spacehil;

namespace {

Scenario reactive_scenario(double duration) {
  const auto root = std::filesystem::path(__FILE__).parent_path().parent_path().parent_path();
  Scenario sc = io::load_scenario_file((root / "scenarios/emulation/contact_reactive.yaml").string());
  sc.duration = duration;
  return sc;
}

// The servicer's momentum is the emulation's [P; L about the origin]; the target's its body's.
Vector6d body_momentum(const FreeBody& b) {
  Vector6d h;
  h << b.P_ine(), b.L_ine();
  return h;
}

struct ReactiveRun {
  RunSummary summary;
  std::vector<LogRecord> log;
  Vector6d servicer0 = Vector6d::Zero(), servicer1 = Vector6d::Zero();
  Vector6d target0 = Vector6d::Zero(), target1 = Vector6d::Zero();
  Vector3d r_target1 = Vector3d::Zero();  // m, the target's centre at the end
  double mass = 0.0;                      // kg, the target's
};

ReactiveRun run_reactive(const Scenario& sc) {
  MujocoTestbed robot(sc.system.arm, sc.theta_initial, sc.testbed, sc.seed);
  SimulatedTimePacer pacer(robot);
  ReactiveRun r;
  r.log.reserve(static_cast<std::size_t>(sc.duration / sc.control_period) + 2);
  LoopOptions opt;
  opt.log = [&r](const LogRecord& rec) {
    r.log.push_back(rec);
    return true;
  };
  HilLoop loop(sc, sc.control_period, robot, pacer, opt);
  r.servicer0 = loop.emulation().momentum();
  r.target0 = body_momentum(loop.emulation().mockup().body());
  r.summary = loop.run();
  r.servicer1 = loop.emulation().momentum();
  r.target1 = body_momentum(loop.emulation().mockup().body());
  r.r_target1 = loop.emulation().mockup().body().state().r_ine;
  r.mass = loop.emulation().mockup().body().parameters().mass;
  return r;
}

Vector3d v3(const Vec3Array& a) { return Vector3d(a[0], a[1], a[2]); }

double max_ee_distance(const std::vector<LogRecord>& log, const std::vector<EmulationReferenceSample>& ref) {
  double e = 0.0;
  for (std::size_t k = 0; k < std::min(log.size(), ref.size()); ++k)
    e = std::max(e, (v3(log[k].r_ee_ine) - ref[k].r_ee_ine).norm());
  return e;
}

// The same target 2000 times heavier: mass and inertia scaled alike, so its torque-free motion
// (Euler's equations are homogeneous in I) is the kinematic mock-up's.
Scenario heavy(Scenario sc) {
  const double s = 1e4 / sc.testbed.mockup.mass;
  sc.testbed.mockup.mass *= s;
  sc.testbed.mockup.inertia_principal *= s;
  return sc;
}

}  // namespace

// The mount sensor (the contact's wrench on a moving mock-up about its centre, box axes) against
// MuJoCo's force/torque sensor at the wrist, on the other side of the same contact: with the
// massless tool, the mount's force is minus the wrist's, and its moment carried to the flange
// origin minus the wrist's moment. The box stands still (motion at rest), turned 30 deg about its
// normal so that box axes are not base axes; the flange is pressed 3 cm in and held.
TEST(EmulationReactive, MountSensorIsMinusTheWristSensorAcrossTheContact) {
  Scenario sc = test::emulation_test_scenario("kind: mujoco, wrist_sensor: true", "  controller: jt\n", 1.0);
  Data d0(sc.system);
  compute_model_plant(sc.system, d0, sc.satellite_initial, sc.theta_initial);
  const Matrix3d R_ine_base = sc.satellite_initial.R_ine_sat * sc.system.satellite.R_sat_base;
  const Vector3d r_base_ine = sc.satellite_initial.r_s_ine + sc.satellite_initial.R_ine_sat * sc.system.satellite.r_q_sat;
  ContactMockup& m = sc.testbed.mockup;
  m.enabled = m.moving = m.reactive = true;
  m.mass = 5.0;
  m.half_extents = Vector3d(0.3, 0.3, 0.05);
  m.R_base_box = Eigen::AngleAxisd(0.5236, Vector3d::UnitZ()).toRotationMatrix();
  // The box's centre 6 cm off the tip's axis, so its moment is not zero.
  m.center_base = R_ine_base.transpose() * (d0.ee[0].r_ee_ine - r_base_ine) - Vector3d(0.06, 0.0, 0.03 + 0.02 + 0.05);
  MujocoTestbed robot(sc.system.arm, sc.theta_initial, sc.testbed, sc.seed);
  robot.move_mockup(m.R_base_box, m.center_base, Vector3d::Zero(), Vector3d::Zero());
  Data d(robot.model());
  RobotState st;
  double worst_f = 0.0, worst_m = 0.0, peak_f = 0.0, peak_m = 0.0;
  for (int k = 0; k <= 1000; ++k) {
    robot.read(st);
    ASSERT_TRUE(st.has_mockup_wrench);
    ASSERT_TRUE(st.has_wrench);
    if (k > 800) {
      const Vector3d f_mount = m.R_base_box * st.wrench_mockup.head<3>();  // base axes
      const Vector3d m_mount = m.R_base_box * st.wrench_mockup.tail<3>();
      const Vector3d f_wrist = st.R_base_flange * st.wrench_flange.head<3>();
      const Vector3d m_wrist = st.R_base_flange * st.wrench_flange.tail<3>();
      const Vector3d m_mount_at_flange = m_mount + (m.center_base - st.r_flange_base).cross(f_mount);
      worst_f = std::max(worst_f, (f_mount + f_wrist).norm());
      worst_m = std::max(worst_m, (m_mount_at_flange + m_wrist).norm());
      peak_f = std::max(peak_f, f_mount.norm());
      peak_m = std::max(peak_m, m_mount.norm());
    }
    test::drive_flange(robot, d, st.theta_measured, k < 600 ? Vector3d(0.0, 0.0, -0.05) : Vector3d::Zero(), 0.001);
  }
  std::printf("mount sensor: held %.2f N, %.3f N m about the box centre; vs wrist sensor %.2e N, %.2e N m\n", peak_f,
              peak_m, worst_f, worst_m);
  EXPECT_GT(peak_f, 20.0);
  EXPECT_GT(peak_m, 1.0);
  EXPECT_LT(worst_f, 1e-6 * peak_f);
  EXPECT_LT(worst_m, 1e-6 * peak_m);
}

// The pure reference with the target as a free body of the model: servicer + target keep their
// momentum through the contact (equal and opposite forces at one point; MuJoCo's RK4), while the
// target's own momentum changes by the contact's impulse, and the light target is pushed away.
struct MomentumDrift {
  double linear = 0.0, angular = 0.0;  // of servicer + target, max over the run
  Vector6d target_change = Vector6d::Zero();
  double peak_force = 0.0;
  double target_travel = 0.0;
};

MomentumDrift momentum_drift(const std::vector<EmulationReferenceSample>& ref) {
  MomentumDrift m;
  const Vector6d h0 = ref.front().momentum + ref.front().momentum_target;
  for (const EmulationReferenceSample& s : ref) {
    const Vector6d dh = s.momentum + s.momentum_target - h0;
    m.linear = std::max(m.linear, dh.head<3>().norm());
    m.angular = std::max(m.angular, dh.tail<3>().norm());
    m.peak_force = std::max(m.peak_force, s.normal_force);
  }
  m.target_change = ref.back().momentum_target - ref.front().momentum_target;
  m.target_travel = (ref.back().r_mockup_ine - ref.front().r_mockup_ine).norm();
  return m;
}

TEST(EmulationReactive, PureReferenceKeepsTheMomentumOfServicerPlusTarget) {
  Scenario sc = reactive_scenario(2.0);
  const std::vector<EmulationReferenceSample> ref = simulate_emulation_reference(sc);
  const MomentumDrift m = momentum_drift(ref);
  sc.testbed.physics_step /= 2.0;
  const MomentumDrift half = momentum_drift(simulate_emulation_reference(sc));
  const Vector6d dS = ref.back().momentum - ref.front().momentum;
  std::printf("pure reactive target: peak force %.1f N, target momentum change |dP| %.4f N s, |dL| %.4f N m s, "
              "moved %.1f mm; servicer |dP| %.4f N s; servicer + target drift: P %.2e N s, L %.2e N m s (half the "
              "physics step: %.2e, %.2e)\n",
              m.peak_force, m.target_change.head<3>().norm(), m.target_change.tail<3>().norm(), m.target_travel * 1e3,
              dS.head<3>().norm(), m.linear, m.angular, half.linear, half.angular);
  EXPECT_GT(m.peak_force, 2.0);
  EXPECT_GT(m.target_change.head<3>().norm(), 0.1);
  EXPECT_GT(m.target_travel, 0.05);
  // Equal and opposite forces at one point: the linear momentum stays to round-off. The angular
  // momentum to the order of the contact force's hold: MuJoCo holds each generalised force over
  // the physics step in the bodies' local axes while they turn and move (first order).
  EXPECT_LT(m.linear, 1e-12 * m.target_change.head<3>().norm());
  EXPECT_LT(m.angular, 1e-5 * m.target_change.tail<3>().norm());
  EXPECT_NEAR(m.angular / half.angular, 2.0, 0.3);
  // The kinematic mock-up of the same motion: the target's momentum is not the contact's business
  // there (a mocap body), so the servicer's alone changes.
  Scenario kinematic = sc;
  kinematic.testbed.mockup.reactive = false;
  const std::vector<EmulationReferenceSample> kin = simulate_emulation_reference(kinematic);
  EXPECT_EQ(kin.back().momentum_target.norm(), 0.0);
  EXPECT_GT((kin.back().momentum - kin.front().momentum).head<3>().norm(), 0.5);
}

// The emulated reactive target on the MuJoCo test-bed, delay 0: the emulation against the pure
// reference (the kinematic moving mock-up's tolerance, 1 mm; 0.37 mm measured there), the
// momentum exchange between the emulated target (mount sensor) and the emulated servicer (joint
// torques, satellite_reaction), and the light target against a heavy one and the kinematic one.
TEST(EmulationReactive, EmulatedTargetTakesTheServicersImpulseAndFollowsThePureSimulation) {
  const Scenario sc = reactive_scenario(2.0);
  const std::vector<EmulationReferenceSample> ref = simulate_emulation_reference(sc);
  const ReactiveRun r = run_reactive(sc);
  ASSERT_EQ(r.summary.status, RunStatus::Completed) << r.summary.message;
  const double ee = max_ee_distance(r.log, ref);
  const double target_error = (r.r_target1 - ref.back().r_mockup_ine).norm();
  const Vector6d dT = r.target1 - r.target0, dS = r.servicer1 - r.servicer0;
  const Vector6d dT_pure = ref.back().momentum_target - ref.front().momentum_target;
  std::printf("emulated reactive target (5 kg): ee vs pure max %.3f mm, target at the end %.3f mm from pure; "
              "target dP %.4f N s (pure %.4f), servicer dP %.4f N s, |dP_t + dP_s| %.2e N s, |dL_t + dL_s| %.2e N m s\n",
              ee * 1e3, target_error * 1e3, dT.head<3>().norm(), dT_pure.head<3>().norm(), dS.head<3>().norm(),
              (dT + dS).head<3>().norm(), (dT + dS).tail<3>().norm());
  EXPECT_LT(ee, 1e-3);
  EXPECT_GT(dT.head<3>().norm(), 0.1);
  EXPECT_LT((dT + dS).head<3>().norm(), 1e-3 * dT.head<3>().norm());
  EXPECT_LT((dT + dS).tail<3>().norm(), 1e-3 * dT.tail<3>().norm());
  // The target reacts a period late (its wrench is the last period's mean, as the joint torques
  // are), so the arm pushes a little longer on it than in the pure simulation: a few per cent more
  // impulse, millimetres at the end of its 78 mm.
  EXPECT_LT((dT - dT_pure).head<3>().norm(), 0.05 * dT_pure.head<3>().norm());
  EXPECT_LT(target_error, 5e-3);

  // The heavy target reproduces the kinematic mock-up (the same motion, a push it barely feels);
  // the light one is pushed visibly away from where the kinematic one goes.
  Scenario kinematic = sc;
  kinematic.testbed.mockup.reactive = false;
  const ReactiveRun k = run_reactive(kinematic);
  const ReactiveRun h = run_reactive(heavy(sc));
  ASSERT_EQ(k.summary.status, RunStatus::Completed) << k.summary.message;
  ASSERT_EQ(h.summary.status, RunStatus::Completed) << h.summary.message;
  double heavy_vs_kinematic = 0.0, light_vs_kinematic = 0.0;
  for (std::size_t i = 0; i < std::min({k.log.size(), h.log.size(), r.log.size()}); ++i) {
    heavy_vs_kinematic = std::max(heavy_vs_kinematic, (v3(h.log[i].r_ee_ine) - v3(k.log[i].r_ee_ine)).norm());
    light_vs_kinematic = std::max(light_vs_kinematic, (v3(r.log[i].r_ee_ine) - v3(k.log[i].r_ee_ine)).norm());
  }
  const double pushed = (r.r_target1 - k.r_target1).norm(), heavy_pushed = (h.r_target1 - k.r_target1).norm();
  // The heavy target's own impulse moves it at most J / m over the run.
  const double heavy_drift_bound = (h.target1 - h.target0).head<3>().norm() / h.mass * sc.duration;
  std::printf("light target ends %.1f mm from the kinematic one (ee up to %.1f mm apart); the 1e4 kg one %.4f mm "
              "(ee %.4f mm)\n",
              pushed * 1e3, light_vs_kinematic * 1e3, heavy_pushed * 1e3, heavy_vs_kinematic * 1e3);
  EXPECT_GT(pushed, 0.05);
  EXPECT_GT(light_vs_kinematic, 0.02);
  std::printf("  heavy target's impulse %.3f N s: at most %.3f mm of drift\n", (h.target1 - h.target0).head<3>().norm(),
              heavy_drift_bound * 1e3);
  EXPECT_LT(heavy_pushed, heavy_drift_bound);
  EXPECT_LT(heavy_vs_kinematic, heavy_drift_bound);

  // The log keeps the box where the emulation had it (r_target_ine, q_ine_target: render draws
  // it from them): the reactive one along the pure simulation's free body, the kinematic one on
  // the torque-free body propagated here from the scenario.
  double logged_vs_pure = 0.0, kinematic_vs_model = 0.0;
  for (std::size_t i = 0; i < std::min(r.log.size(), ref.size()); ++i)
    logged_vs_pure = std::max(logged_vs_pure, (v3(r.log[i].r_target_ine) - ref[i].r_mockup_ine).norm());
  FreeBody body = mockup_free_body(kinematic.testbed.mockup, kinematic.system.satellite, kinematic.satellite_initial);
  for (std::size_t i = 0; i < k.log.size(); ++i) {
    const MockupMotion m = mockup_in_inertial(body);
    const Eigen::Quaterniond q(m.R);
    const auto& ql = k.log[i].q_ine_target;
    kinematic_vs_model = std::max({kinematic_vs_model, (v3(k.log[i].r_target_ine) - m.r).norm(),
                                   std::min(Eigen::Vector4d(ql[0] - q.w(), ql[1] - q.x(), ql[2] - q.y(), ql[3] - q.z()).norm(),
                                            Eigen::Vector4d(ql[0] + q.w(), ql[1] + q.x(), ql[2] + q.y(), ql[3] + q.z()).norm())});
    body.advance(sc.control_period);
  }
  std::printf("logged box: reactive vs pure %.3f mm at most; kinematic vs its model %.2e\n", logged_vs_pure * 1e3,
              kinematic_vs_model);
  EXPECT_LT(logged_vs_pure, 5e-3);
  EXPECT_GT((v3(r.log.back().r_target_ine) - v3(k.log.back().r_target_ine)).norm(), 0.05);  // pushed away
  EXPECT_LT(kinematic_vs_model, 1e-12);
}

// A robot without the mount sensor (the ideal robot here; over FRI likewise): a reactive target
// would be emulated as untouched while the arm pushes it, so the run stops at once.
TEST(EmulationReactive, ARobotWithoutTheMountSensorStopsTheRun) {
  Scenario sc = reactive_scenario(0.1);
  sc.emulation.external = ExternalTorqueSource::None;
  IdealRobot robot(sc.system.arm, sc.theta_initial);
  const test::LoggedRun r = test::run_logged(sc, robot);
  EXPECT_EQ(r.summary.status, RunStatus::SafetyStop);
  EXPECT_NE(r.summary.message.find("testbed.mockup.motion.reactive"), std::string::npos) << r.summary.message;
  EXPECT_NE(r.summary.message.find("robot stopped"), std::string::npos) << r.summary.message;
}

// The keys survive the log's scenario text, and bad ones are named with the reason.
TEST(EmulationReactive, KeysRoundTripAndBadOnesAreNamed) {
  const Scenario sc = reactive_scenario(1.0);
  const Scenario again = io::load_scenario_string(io::scenario_to_yaml(sc), "<again>");
  EXPECT_TRUE(again.testbed.mockup.reactive);
  EXPECT_EQ(again.testbed.mockup.mass, 5.0);
  auto error_of = [](const std::string& motion) {
    try {
      io::load_scenario_string("testbed:\n  kind: mujoco\n  mockup:\n    motion: {" + motion + "}\nemulation: {controller: jt}\n",
                               "<bad>");
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(error_of("reactive: true, mass_kg: 3"), "accepted");
  const std::string e1 = error_of("reactive: true");
  EXPECT_NE(e1.find("testbed.mockup.motion.reactive"), std::string::npos) << e1;
  EXPECT_NE(e1.find("mass_kg"), std::string::npos) << e1;
  const std::string e2 = error_of("mass_kg: 3");
  EXPECT_NE(e2.find("testbed.mockup.motion.mass_kg"), std::string::npos) << e2;
  const std::string e3 = error_of("reactive: true, mass_kg: -1");
  EXPECT_NE(e3.find("testbed.mockup.motion.mass_kg"), std::string::npos) << e3;
  const std::string e4 = error_of("reactive: perhaps, mass_kg: 1");
  EXPECT_NE(e4.find("testbed.mockup.motion.reactive"), std::string::npos) << e4;
}

// The reactive cycles (the mount wrench through a command and a sensing delay) allocate nothing.
TEST(EmulationReactive, TheCyclesAllocateNothing) {
  ASSERT_TRUE(test::allocation_counter_works());
  std::array<long, 2> counted{};
  const std::array<double, 2> durations{0.3, 1.2};
  for (std::size_t i = 0; i < counted.size(); ++i) {
    Scenario sc = reactive_scenario(durations[i]);
    sc.emulation.command_delay_cycles = sc.emulation.sensing_delay_cycles = 5;
    MujocoTestbed robot(sc.system.arm, sc.theta_initial, sc.testbed, sc.seed);
    EXPECT_EQ(test::run_logged(sc, robot, &counted[i]).summary.status, RunStatus::Completed);
  }
  EXPECT_EQ(counted[0], counted[1]);
}
