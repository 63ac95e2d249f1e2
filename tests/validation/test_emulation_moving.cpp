// Microgravity emulation with a moving contact partner and with friction (issue 15,
// docs/emulation.md), each against the same experiment as one pure MuJoCo simulation
// (validation/emulation_reference.hpp):
//  - the mock-up's motion relative to the emulated base (runtime/emulation_mockup.hpp) against
//    finite differences of its pose, and the wrench recovered from joint torques;
//  - a drifting, tumbling mock-up (scenarios/emulation/contact_moving.yaml): emulated vs pure,
//    and the satellite's reaction (without it the satellite would not feel the push);
//  - a sliding contact with friction (scenarios/emulation/contact_friction.yaml): |f_t| <= mu f_n,
//    sliding at mu f_n, emulated vs pure;
//  - a 25 ms delay: the contact predictor (runtime/emulation_predictor.hpp) against the naive
//    emulation, the passivity controller and the pure simulation;
//  - the cycles with a moving mock-up and with the predictor allocate nothing.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "spacehil/dynamics/momentum.hpp"
#include "spacehil/io/scenario_yaml.hpp"
#include "spacehil/model/rotations.hpp"
#include "spacehil/mujoco/testbed.hpp"
#include "spacehil/runtime/emulation_mockup.hpp"
#include "spacehil/runtime/hil_loop.hpp"
#include "spacehil/validation/emulation_reference.hpp"
#include "support/allocation_counter.hpp"
#include "support/logged_run.hpp"

using namespace spacehil;

namespace {

std::filesystem::path repo_root() { return std::filesystem::path(__FILE__).parent_path().parent_path().parent_path(); }

Scenario shipped(const char* name, double duration) {
  Scenario sc = io::load_scenario_file((repo_root() / "scenarios/emulation" / name).string());
  sc.duration = duration;
  return sc;
}

test::LoggedRun on_testbed(const Scenario& sc, long* allocations = nullptr) {
  MujocoTestbed robot(sc.system.arm, sc.theta_initial, sc.testbed, sc.seed);
  return test::run_logged(sc, robot, allocations);
}

Vector3d v3(const Vec3Array& a) { return Vector3d(a[0], a[1], a[2]); }

struct Agreement {
  double max_ee = 0.0;         // m, end effector, emulated vs pure (inertial)
  double max_satellite = 0.0;  // m, satellite CoM
  double peak_force = 0.0;     // N, pure
  double satellite_travel = 0.0;  // m, pure, from the start
  double t_max_ee = 0.0;          // s
  double final_ee = 0.0;          // m
};

Agreement agreement(const test::LoggedRun& r, const std::vector<EmulationReferenceSample>& ref) {
  Agreement a;
  const std::size_t m = std::min(r.log.size(), ref.size());
  for (std::size_t k = 0; k < m; ++k) {
    const double e = (v3(r.log[k].r_ee_ine) - ref[k].r_ee_ine).norm();
    if (e > a.max_ee) a.t_max_ee = r.log[k].t;
    a.max_ee = std::max(a.max_ee, e);
    a.final_ee = e;
    a.max_satellite = std::max(a.max_satellite, (v3(r.log[k].r_s_ine) - ref[k].r_s_ine).norm());
    a.peak_force = std::max(a.peak_force, ref[k].normal_force);
    a.satellite_travel = std::max(a.satellite_travel, (ref[k].r_s_ine - ref.front().r_s_ine).norm());
  }
  return a;
}

}  // namespace

// The box relative to the base: mockup_in_base's velocities are the time derivatives of its
// pose in the base frame while both the satellite and the box move (central differences of
// independently propagated poses), and the wrench comes back from its joint torques.
TEST(EmulationMockup, MotionInBaseIsTheDerivativeOfThePoseInBase) {
  const Scenario sc = shipped("contact_moving.yaml", 1.0);
  const Satellite& sat = sc.system.satellite;
  FreeBody box = mockup_free_body(sc.testbed.mockup, sat, sc.satellite_initial);
  // A satellite moving uniformly: translation v_s, rotation about a fixed axis at omega_s.
  const Vector3d v_s(0.01, -0.02, 0.005), w_s(0.05, 0.02, -0.04);
  auto satellite_at = [&](double t) {
    SatellitePose p = sc.satellite_initial;
    p.r_s_ine += v_s * t;
    p.R_ine_sat = Eigen::AngleAxisd(w_s.norm() * t, w_s.normalized()).toRotationMatrix() * p.R_ine_sat;
    return p;
  };
  Vector6d v_sat;
  v_sat << v_s, w_s;
  const double t = 0.3, h = 1e-4;
  box.advance(t - h);
  const MockupMotion before = mockup_in_base(sat, satellite_at(t - h), v_sat, mockup_in_inertial(box));
  box.advance(h);
  const MockupMotion now = mockup_in_base(sat, satellite_at(t), v_sat, mockup_in_inertial(box));
  box.advance(h);
  const MockupMotion after = mockup_in_base(sat, satellite_at(t + h), v_sat, mockup_in_inertial(box));
  const Vector3d v_fd = (after.r - before.r) / (2.0 * h);
  const Vector3d w_fd = rotation_vector(after.R * before.R.transpose()) / (2.0 * h);
  EXPECT_LT((v_fd - now.v).norm(), 1e-7) << v_fd.transpose() << " vs " << now.v.transpose();
  EXPECT_LT((w_fd - now.w).norm(), 1e-7) << w_fd.transpose() << " vs " << now.w.transpose();
  EXPECT_GT(now.v.norm(), 0.01);

  Data d(sc.system);
  compute_model_plant(sc.system, d, sc.satellite_initial, sc.theta_initial);
  Vector6d w;
  w << 3.0, -1.0, 2.0, 0.2, 0.1, -0.3;
  const VectorJ tau = d.ee[0].J_m.transpose() * w;
  EXPECT_LT((end_effector_wrench(d.ee[0].J_m, tau) - w).norm(), 1e-9);
  // The satellite's share: the same wrench at its CoM (moment arm r_ee - r_s).
  const Vector6d ws = satellite_wrench(w, d.ee[0].r_ee_ine, sc.satellite_initial.r_s_ine);
  EXPECT_LT((ws.tail<3>() - ((d.ee[0].r_ee_ine - sc.satellite_initial.r_s_ine).cross(w.head<3>()) + w.tail<3>())).norm(), 1e-12);
}

// The drifting, tumbling mock-up: the emulated run against the pure simulation with the same
// moving body. The contact pushes the whole servicer (the pure simulation's momentum changes),
// so the satellite must get the contact wrench; without it the satellite stays behind.
TEST(EmulationTestbed, MovingMockupAgreesWithThePureSimulation) {
  const Scenario sc = shipped("contact_moving.yaml", 2.0);
  const std::vector<EmulationReferenceSample> ref = simulate_emulation_reference(sc);
  const test::LoggedRun r = on_testbed(sc);
  ASSERT_EQ(r.summary.status, RunStatus::Completed) << r.summary.message;
  const Agreement a = agreement(r, ref);
  Scenario no_reaction = sc;
  no_reaction.emulation.satellite_reaction = SatelliteReaction::Off;
  const test::LoggedRun rn = on_testbed(no_reaction);
  const Agreement an = agreement(rn, ref);
  const double dP = (ref.back().momentum - ref.front().momentum).head<3>().norm();
  std::printf("moving mock-up: max ee error %.3f mm, satellite %.3f mm (pure: peak force %.1f N, "
              "satellite moved %.2f mm, momentum change %.3f N s); without the satellite's reaction: "
              "ee %.3f mm, satellite %.3f mm\n",
              a.max_ee * 1e3, a.max_satellite * 1e3, a.peak_force, a.satellite_travel * 1e3, dP, an.max_ee * 1e3,
              an.max_satellite * 1e3);
  EXPECT_GT(a.peak_force, 5.0) << "the arm should touch the mock-up";
  EXPECT_GT(dP, 0.5) << "the moving partner should push the servicer";
  // The mock-up's own motion is the same free body in both (round-off).
  EXPECT_GT((ref.back().r_mockup_ine - ref.front().r_mockup_ine).norm(), 0.03);
  EXPECT_LT(a.max_ee, 1.0e-3);
  EXPECT_LT(a.max_satellite, 0.5e-3);
  EXPECT_GT(an.max_satellite, 3.0 * a.max_satellite);
  // 5 ms on each path (the second check): the mock-up reaches the robot as late as the
  // emulated joints, so the geometry stays consistent and only the force's lag remains: as with
  // the fixed mock-up (2.3 mm) the rebound starts 10 ms later, from a harder impact here (the box
  // comes up to meet the tip): 4.1 mm measured, 0.7 mm at the end.
  Scenario delayed = sc;
  delayed.emulation.sensing_delay_cycles = delayed.emulation.command_delay_cycles = 5;
  const test::LoggedRun r5 = on_testbed(delayed);
  ASSERT_EQ(r5.summary.status, RunStatus::Completed) << r5.summary.message;
  const Agreement a5 = agreement(r5, ref);
  std::printf("moving mock-up, 5 ms on each path: max ee error %.3f mm at %.3f s (delay 0: %.3f s), final %.3f mm "
              "(delay 0: %.3f mm), satellite %.3f mm\n",
              a5.max_ee * 1e3, a5.t_max_ee, a.t_max_ee, a5.final_ee * 1e3, a.final_ee * 1e3, a5.max_satellite * 1e3);
  EXPECT_LT(a5.max_ee, 5e-3);
}

// Friction: the tip pressed onto the box and pulled sideways slides along its face. In the pure
// simulation the tangential force never exceeds mu times the normal force and reaches it while
// sliding; the emulation agrees with it, and friction changes the outcome (the frictionless
// tip slides further).
TEST(EmulationTestbed, SlidingContactWithFrictionAgreesWithThePureSimulation) {
  const Scenario sc = shipped("contact_friction.yaml", 2.0);
  const double mu = sc.testbed.mockup.friction;
  ASSERT_GT(mu, 0.0);
  const std::vector<EmulationReferenceSample> ref = simulate_emulation_reference(sc);
  double worst_ratio = 0.0, peak_t = 0.0;
  int sliding = 0, touching = 0;
  for (const EmulationReferenceSample& s : ref) {
    if (s.normal_force <= 0.5) continue;
    ++touching;
    worst_ratio = std::max(worst_ratio, s.tangential_force / s.normal_force);
    peak_t = std::max(peak_t, s.tangential_force);
    if (s.tangential_force > 0.999 * mu * s.normal_force) ++sliding;
  }
  const test::LoggedRun r = on_testbed(sc);
  ASSERT_EQ(r.summary.status, RunStatus::Completed) << r.summary.message;
  const Agreement a = agreement(r, ref);
  Scenario frictionless = sc;
  frictionless.testbed.mockup.friction = 0.0;
  const std::vector<EmulationReferenceSample> ref0 = simulate_emulation_reference(frictionless);
  const double slide = (ref.back().r_ee_ine - ref.front().r_ee_ine).y();
  const double slide0 = (ref0.back().r_ee_ine - ref0.front().r_ee_ine).y();
  std::printf("friction mu %.2f: %d samples in contact, %d sliding at mu f_n, max f_t/f_n %.4f, peak f_t "
              "%.2f N; max ee error %.3f mm; slid %.1f mm (frictionless %.1f mm)\n",
              mu, touching, sliding, worst_ratio, peak_t, a.max_ee * 1e3, slide * 1e3, slide0 * 1e3);
  EXPECT_GT(touching, 500);
  EXPECT_GT(sliding, 100);
  EXPECT_LE(worst_ratio, mu * (1.0 + 1e-9));
  EXPECT_LT(a.max_ee, 1.0e-3);
  EXPECT_LT(slide, slide0 - 2e-3);
  Scenario delayed = sc;
  delayed.emulation.sensing_delay_cycles = delayed.emulation.command_delay_cycles = 5;
  const test::LoggedRun r5 = on_testbed(delayed);
  ASSERT_EQ(r5.summary.status, RunStatus::Completed) << r5.summary.message;
  const Agreement a5 = agreement(r5, ref);
  // At 5 ms the tip comes to rest elsewhere on the face: once the controller's pull K e no longer
  // overcomes mu f_n, every point of a band of width mu f_n / K is a rest point, and where the
  // slide ends depends on its history. The tolerance is that band (a real stick-slip contact's
  // own indeterminacy), not the 1 mm of the frictionless contact.
  const double band = mu * ref.back().normal_force / sc.emulation.K_position;
  std::printf("friction, 5 ms on each path: max ee error %.3f mm at %.3f s, final %.3f mm; rest band mu f_n / K "
              "%.1f mm\n",
              a5.max_ee * 1e3, a5.t_max_ee, a5.final_ee * 1e3, band * 1e3);
  std::printf("  pure at the end: f_t %.3f N, mu f_n %.3f N, tip speed %.2e m/s\n", ref.back().tangential_force,
              mu * ref.back().normal_force, (ref.back().r_ee_ine - ref[ref.size() - 2].r_ee_ine).norm() / sc.control_period);
  EXPECT_LT(a5.max_ee, 0.5 * band);
}

// The cycles with a moving mock-up (friction, a command delay, the predictor following it) and
// with the contact predictor (online estimate, with the passivity controller): no heap use per
// cycle.
TEST(EmulationTestbed, MovingMockupAndPredictorCyclesAllocateNothing) {
  ASSERT_TRUE(test::allocation_counter_works());
  for (const char* name : {"contact_moving.yaml", "contact_delay25_predictor.yaml"}) {
    SCOPED_TRACE(name);
    std::array<long, 2> counted{};
    const std::array<double, 2> durations{0.3, 1.2};
    for (std::size_t i = 0; i < counted.size(); ++i) {
      Scenario sc = shipped(name, durations[i]);
      sc.testbed.mockup.friction = 0.3;
      sc.emulation.predictor = true;
      if (sc.testbed.mockup.moving) sc.emulation.command_delay_cycles = 5;
      else sc.emulation.passivity = PassivityMode::ObserverController;
      EXPECT_EQ(on_testbed(sc, &counted[i]).summary.status, RunStatus::Completed);
    }
    EXPECT_EQ(counted[0], counted[1]);
  }
}

namespace {

struct DelayCase {
  RunStatus status = RunStatus::Completed;
  double last_peak = 0.0;     // J, peak kinetic energy over the last 0.5 s
  double overall_peak = 0.0;  // J
  double max_ee = 0.0;        // m, vs pure
  double final_ee = 0.0;      // m, vs pure
  double rms_ee = 0.0;        // m, vs pure, over the run
  double t_max_ee = 0.0;      // s
  double pure_peak = 0.0;     // J
  double stiffness = 0.0;     // N/m, the predictor's at the end
};

DelayCase delay_case(const Scenario& sc, const std::vector<EmulationReferenceSample>& ref) {
  MujocoTestbed robot(sc.system.arm, sc.theta_initial, sc.testbed, sc.seed);
  SimulatedTimePacer pacer(robot);
  std::vector<LogRecord> log;
  log.reserve(static_cast<std::size_t>(sc.duration / sc.control_period) + 2);
  LoopOptions opt;
  opt.log = [&log](const LogRecord& r) {
    log.push_back(r);
    return true;
  };
  HilLoop loop(sc, sc.control_period, robot, pacer, opt);
  DelayCase c;
  c.status = loop.run().status;
  c.stiffness = loop.emulation().predictor().stiffness();
  const double t_end = log.empty() ? 0.0 : log.back().t;
  const std::size_t m = std::min(log.size(), ref.size());
  for (std::size_t k = 0; k < m; ++k) {
    const double e = (v3(log[k].r_ee_ine) - ref[k].r_ee_ine).norm();
    if (e > c.max_ee) c.t_max_ee = log[k].t;
    c.max_ee = std::max(c.max_ee, e);
    c.final_ee = e;
    c.rms_ee += e * e / static_cast<double>(m);
    c.overall_peak = std::max(c.overall_peak, log[k].emulation_kinetic_energy);
    if (log[k].t > t_end - 0.5) c.last_peak = std::max(c.last_peak, log[k].emulation_kinetic_energy);
    c.pure_peak = std::max(c.pure_peak, ref[k].kinetic_energy);
  }
  c.rms_ee = std::sqrt(c.rms_ee);
  return c;
}

}  // namespace

// The second stabilising scheme at 25 ms on each path: the contact predictor, with the mock-up's
// stiffness given (measured beforehand) and estimated online, against the naive emulation, the
// passivity controller and the pure simulation. The naive one keeps bouncing; the predicted one's
// kinetic energy decays, and it follows the pure simulation closer than the passivity controller
// (which buys its stability with the damping it adds); both together do best.
TEST(EmulationTestbed, ContactPredictorBoundsTheDelayedContactCloserToThePureSimulation) {
  const Scenario base = shipped("contact_delay25_naive.yaml", 3.0);
  const std::vector<EmulationReferenceSample> ref = simulate_emulation_reference(base);
  auto with = [&](PassivityMode pc, bool predictor, double k) {
    Scenario sc = base;
    sc.emulation.passivity = pc;
    sc.emulation.predictor = predictor;
    sc.emulation.predictor_stiffness = k;
    return delay_case(sc, ref);
  };
  const DelayCase naive = with(PassivityMode::Observer, false, 0.0);
  const DelayCase pc = with(PassivityMode::ObserverController, false, 0.0);
  const DelayCase given = with(PassivityMode::Observer, true, base.testbed.mockup.stiffness);
  const DelayCase online = with(PassivityMode::Observer, true, 0.0);
  const DelayCase both = with(PassivityMode::ObserverController, true, 0.0);
  for (const auto& [name, c] : {std::pair{"naive", naive}, {"passivity", pc}, {"predictor k given", given},
                                {"predictor k online", online}, {"predictor + passivity", both}})
    std::printf("25 ms %-19s: kinetic energy peak %.2e J, last 0.5 s %.2e J (pure peak %.2e J); ee vs pure "
                "max %.2f mm (t = %.3f s), rms %.3f mm, final %.3f mm; stiffness %.0f N/m\n",
                name, c.overall_peak, c.last_peak, c.pure_peak, c.max_ee * 1e3, c.t_max_ee, c.rms_ee * 1e3,
                c.final_ee * 1e3, c.stiffness);
  for (const DelayCase* c : {&naive, &pc, &given, &online, &both}) EXPECT_EQ(c->status, RunStatus::Completed);
  EXPECT_GT(naive.last_peak, 3.0 * naive.pure_peak);
  // The predictor alone: bounded and decaying (the first rebound above the pure one: no scheme
  // knows of the contact before its measurement arrives, and the arm has gone deeper by then),
  // and closer to the pure simulation than the passivity controller over the run and at rest.
  for (const DelayCase* c : {&given, &online}) {
    EXPECT_LT(c->last_peak, 0.5 * c->pure_peak);
    EXPECT_LT(c->overall_peak, 2.0 * c->pure_peak);
    EXPECT_LT(c->max_ee, 5e-3);
    EXPECT_LT(c->rms_ee, pc.rms_ee);
    EXPECT_LT(c->final_ee, 0.3 * pc.final_ee);
  }
  // Both schemes together: the passivity controller takes out what the late onset put in.
  EXPECT_LT(both.overall_peak, 1.1 * both.pure_peak);
  EXPECT_LT(both.max_ee, 0.7 * pc.max_ee);
  EXPECT_LT(both.rms_ee, 0.6 * pc.rms_ee);
  // The online estimate finds the mock-up's stiffness (the robot sees it through its servo).
  EXPECT_NEAR(online.stiffness, base.testbed.mockup.stiffness, 0.05 * base.testbed.mockup.stiffness);
}

// The predictor with the moving mock-up at 25 ms on each path: the point under the tip moves with
// the box between the measurement and now, and the prediction follows it.
TEST(EmulationTestbed, ContactPredictorFollowsAMovingMockup) {
  Scenario base = shipped("contact_moving.yaml", 3.0);
  base.emulation.sensing_delay_cycles = base.emulation.command_delay_cycles = 25;
  const std::vector<EmulationReferenceSample> ref = simulate_emulation_reference(base);
  auto with = [&](PassivityMode pc, bool predictor) {
    Scenario sc = base;
    sc.emulation.passivity = pc;
    sc.emulation.predictor = predictor;
    return delay_case(sc, ref);
  };
  const DelayCase naive = with(PassivityMode::Observer, false), pc = with(PassivityMode::ObserverController, false);
  const DelayCase predicted = with(PassivityMode::Observer, true), both = with(PassivityMode::ObserverController, true);
  for (const auto& [name, c] : {std::pair{"naive", naive}, {"passivity", pc}, {"predictor", predicted},
                                {"predictor + passivity", both}})
    std::printf("moving, 25 ms %-21s: kinetic energy peak %.2e J, last 0.5 s %.2e J (pure peak %.2e J); ee vs "
                "pure max %.2f mm, rms %.3f mm, final %.3f mm; stiffness %.0f N/m\n",
                name, c.overall_peak, c.last_peak, c.pure_peak, c.max_ee * 1e3, c.rms_ee * 1e3, c.final_ee * 1e3,
                c.stiffness);
  for (const DelayCase* c : {&naive, &pc, &predicted, &both}) EXPECT_EQ(c->status, RunStatus::Completed);
  // The naive run and the passivity controller end centimetres off (the controller's damper,
  // mass-proportional on the whole q_v, also takes out the drift the push gave the servicer: it
  // is built for zero momentum); the predictor follows the pure simulation within millimetres,
  // with its kinetic energy, and finds the stiffness in the box's own frame.
  EXPECT_GT(naive.max_ee, 0.02);
  EXPECT_GT(pc.final_ee, 0.02);
  EXPECT_LT(predicted.max_ee, 0.2 * naive.max_ee);
  EXPECT_LT(predicted.rms_ee, 0.2 * pc.rms_ee);
  EXPECT_LT(predicted.final_ee, 2e-3);
  EXPECT_LT(predicted.overall_peak, 1.1 * predicted.pure_peak);
  EXPECT_NEAR(predicted.stiffness, base.testbed.mockup.stiffness, 0.05 * base.testbed.mockup.stiffness);
}

// The new keys survive the log's scenario text (scenario_to_yaml, reloaded), and bad ones are
// named with the reason.
TEST(EmulationMockup, ScenarioKeysRoundTripAndBadOnesAreNamed) {
  Scenario sc = shipped("contact_moving.yaml", 1.0);
  sc.testbed.mockup.friction = 0.4;
  sc.emulation.predictor = true;
  sc.emulation.predictor_stiffness = 3000.0;
  sc.emulation.satellite_reaction = SatelliteReaction::Off;
  const Scenario again = io::load_scenario_string(io::scenario_to_yaml(sc), "<again>");
  const ContactMockup& m = again.testbed.mockup;
  EXPECT_TRUE(m.moving);
  EXPECT_LT((m.velocity_base - Vector3d(0, 0, 0.02)).norm(), 1e-15);
  EXPECT_LT((m.omega_base - sc.testbed.mockup.omega_base).norm(), 1e-15);
  EXPECT_LT((m.inertia_principal - Vector3d(2, 2.5, 3)).norm(), 1e-15);
  EXPECT_EQ(m.friction, 0.4);
  EXPECT_TRUE(again.emulation.predictor);
  EXPECT_EQ(again.emulation.predictor_stiffness, 3000.0);
  EXPECT_EQ(again.emulation.satellite_reaction, SatelliteReaction::Off);

  auto error_of = [](const std::string& yaml) {
    try {
      io::load_scenario_string(yaml, "<bad>");
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::string mockup = "testbed:\n  kind: mujoco\n  mockup:\n    motion: {velocity_m_s: [0, 0, 0.01]";
  EXPECT_NE(error_of(mockup + "}\n").find("mockup.motion needs an emulation"), std::string::npos);
  const std::string e1 = error_of(mockup + ", inertia_kg_m2: [1, 0, 1]}\nemulation: {controller: jt}\n");
  EXPECT_NE(e1.find("testbed.mockup.motion.inertia_kg_m2"), std::string::npos) << e1;
  const std::string e2 = error_of("emulation: {predictor: maybe}\n");
  EXPECT_NE(e2.find("emulation.predictor"), std::string::npos) << e2;
  const std::string e3 = error_of("testbed:\n  mockup: {friction_mu: -0.1}\n");
  EXPECT_NE(e3.find("testbed.mockup.friction_mu"), std::string::npos) << e3;
}
