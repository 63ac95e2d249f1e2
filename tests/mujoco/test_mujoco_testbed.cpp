// The MuJoCo virtual test-bed (fixed-base iiwa 14 in gravity behind a KUKA-like joint servo):
// gravity compensation and torque sensing against our own dynamics core, servo tracking against
// the lag predicted from the gains, limits, measurement models, stop, determinism, allocations.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "spacehil/dynamics/rigid_body_dynamics.hpp"
#include "spacehil/kinematics/kinematics.hpp"
#include "spacehil/model/builtin.hpp"
#include "spacehil/model/rotations.hpp"
#include "spacehil/robot/ideal_robot.hpp"
#include "spacehil/experiment/make_robot.hpp"
#include "spacehil/mujoco/testbed.hpp"
#include "spacehil/runtime/log_record.hpp"
#include "support/allocation_counter.hpp"
#include "support/test_support.hpp"

namespace spacehil {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

Arm iiwa() { return builtin::iiwa14_paper(); }
VectorJ theta0() { return builtin::paper_scenario().theta_initial; }

FixedBaseModel fixed_model(const Arm& arm, const TestbedOptions& o) {
  FixedBaseModel m;
  m.arm = arm;
  m.R_ine_base = o.R_world_base;
  m.gravity_ine = o.gravity_world;
  return m;
}

RobotCommand command(const VectorJ& w) {
  RobotCommand c;
  c.dtheta_desired = w;
  return c;
}

double max_abs(const VectorJ& v) { return v.cwiseAbs().maxCoeff(); }

// Hold still for 2 s at the paper's initial configuration: no drift, and the torque sensors see
// exactly the gravity torques of our own dynamics core (MuJoCo's physics vs our RNEA).
void check_hold(const TestbedOptions& o, const char* label) {
  const Arm arm = iiwa();
  MujocoTestbed tb(arm, theta0(), o, 7);
  const FixedBaseModel model = fixed_model(arm, o);
  Data data(model);
  ASSERT_EQ(tb.write(command(VectorJ::Zero(7))), RobotStatus::Ok);
  double drift = 0.0, torque_error = 0.0;
  RobotState s;
  for (int k = 0; k < 2000; ++k) {
    tb.advance(0.001);
    ASSERT_EQ(tb.read(s), RobotStatus::Ok);
    drift = std::max(drift, max_abs(s.theta_measured - theta0()));
    gravity_torques(model, data, s.theta_measured);
    torque_error = std::max(torque_error, max_abs(s.tau_measured - data.tau));
  }
  EXPECT_NEAR(s.t, 2.0, 1e-12);
  EXPECT_LT(drift, 1e-4) << label;
  EXPECT_LT(torque_error, 0.05) << label;
  // Not trivially zero: joint 2 carries the arm (about -51 N m upright).
  gravity_torques(model, data, theta0());
  EXPECT_GT(max_abs(data.tau), 10.0) << label;
  std::printf("[testbed] hold 2 s (%s): drift %.3e rad, |tau_measured - G_ours| max %.3e N m "
              "(|G| max %.1f N m)\n", label, drift, torque_error, max_abs(data.tau));
}

TEST(MujocoTestbed, HoldsStillInGravityAndMeasuresOurGravityTorques) {
  TestbedOptions o;
  check_hold(o, "upright");
  o.R_world_base = matrix_from_euler_zyx(Vector3d(0.4, -0.9, 0.3));  // tilted mount
  check_hold(o, "tilted mount");
  o.R_world_base = rot_y(90.0 * kDeg);  // wall mount
  o.friction = true;
  check_hold(o, "wall mount, friction");
}

// The torque comparison can fail: against a core model whose base is tilted by 10 deg from the
// test-bed's mount, the measured torques disagree by far more than the tolerance.
TEST(MujocoTestbed, HoldCheckDetectsAWrongGravityModel) {
  TestbedOptions o;
  MujocoTestbed tb(iiwa(), theta0(), o, 7);
  tb.advance(0.1);
  RobotState s;
  tb.read(s);
  FixedBaseModel wrong = fixed_model(iiwa(), o);
  wrong.R_ine_base = rot_x(10.0 * kDeg);
  Data data(wrong);
  gravity_torques(wrong, data, s.theta_measured);
  EXPECT_GT(max_abs(s.tau_measured - data.tau), 0.5);
}

TEST(MujocoTestbed, MuJoCoModelHasRangesMotorsAndNoHiddenClamps) {
  MujocoTestbed tb(iiwa(), theta0(), TestbedOptions{}, 1);
  const mjModel* m = tb.mujoco().model();
  EXPECT_EQ(m->opt.integrator, mjINT_RK4);
  EXPECT_DOUBLE_EQ(m->opt.timestep, 0.0005);
  ASSERT_EQ(m->nu, 7);
  const Arm arm = iiwa();
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(m->jnt_limited[i], 1);
    EXPECT_DOUBLE_EQ(m->jnt_range[2 * i], arm.links[i].limits.position_min);
    EXPECT_DOUBLE_EQ(m->jnt_range[2 * i + 1], arm.links[i].limits.position_max);
    EXPECT_EQ(m->actuator_ctrllimited[i], 0);  // the servo clips, not MuJoCo
  }
  // Gains: same natural frequency on every joint, K_p = omega^2 M_ii, K_d = 2 zeta omega M_ii.
  const FixedBaseModel model = fixed_model(arm, TestbedOptions{});
  Data data(model);
  crba(model, data, theta0());
  const double w = tb.natural_frequency();
  EXPECT_NEAR(w, std::sqrt(3000.0 / 0.1), 1e-9);
  EXPECT_LT((tb.mass_matrix() - data.M).cwiseAbs().maxCoeff(), 1e-12);
  for (int i = 0; i < 7; ++i) {
    EXPECT_NEAR(tb.stiffness()[i], w * w * data.M(i, i), 1e-9 * tb.stiffness()[i]);
    EXPECT_NEAR(tb.damping()[i], 2.0 * w * data.M(i, i), 1e-9 * tb.damping()[i]);
  }
  std::printf("[testbed] servo: omega_n %.1f rad/s (%.1f Hz); K_p [N m/rad] at theta_0:", w,
              w / (2.0 * 3.14159265358979323846));
  for (int i = 0; i < 7; ++i) std::printf(" %.4g", tb.stiffness()[i]);
  std::printf("\n");
}

// One link turning about the vertical: the servo's transient must match the closed form of a
// critically damped PD with velocity feed-forward, e(t) = w t exp(-omega_n t).
TEST(MujocoTestbed, VelocityStepTransientMatchesTheServoDesign) {
  Arm arm;
  arm.name = "one link";
  arm.n = 1;
  arm.links[0].name = "link";
  arm.links[0].joint_name = "joint";
  arm.links[0].inertia.mass = 2.0;
  arm.links[0].inertia.com_F = Vector3d(0.2, 0.0, 0.0);
  arm.links[0].inertia.I_com_F = Vector3d(0.01, 0.01, 0.01).asDiagonal();
  make_serial(arm, Matrix3d::Identity(), Vector3d(0.4, 0.0, 0.0));
  TestbedOptions o;
  VectorJ q0 = VectorJ::Zero(1);
  MujocoTestbed tb(arm, q0, o, 1);
  const double w = 0.5, wn = tb.natural_frequency();
  EXPECT_NEAR(tb.stiffness()[0], wn * wn * 0.09, 1e-9);
  VectorJ c(1);
  c[0] = w;
  tb.write(command(c));
  // The servo is sampled: torque u_k held over each step of h. The exact sampled-data response
  // of the double integrator M theta'' = u_k (what RK4 must reproduce):
  //   theta_{k+1} = theta_k + h v_k + h^2 u_k / (2M),  v_{k+1} = v_k + h u_k / M.
  const double h = o.physics_step, M = 0.09, Kp = wn * wn * M, Kd = 2.0 * wn * M;
  double th = 0.0, v = 0.0, cmd = 0.0;
  double worst_zoh = 0.0, worst = 0.0, peak = 0.0, t_peak = 0.0, peak_zoh = 0.0;
  for (int k = 1; k <= 200; ++k) {
    const double u = Kp * (cmd - th) + Kd * (w - v);
    th += h * v + h * h * u / (2.0 * M);
    v += h * u / M;
    cmd += w * h;
    tb.advance(h);
    const double t = k * h;
    const double e = tb.theta_cmd()[0] - tb.theta_true()[0];
    worst_zoh = std::max(worst_zoh, std::fabs(e - (cmd - th)));
    worst = std::max(worst, std::fabs(e - w * t * std::exp(-wn * t)));
    peak_zoh = std::max(peak_zoh, cmd - th);
    if (e > peak) {
      peak = e;
      t_peak = t;
    }
  }
  const double peak_pred = w / (std::exp(1.0) * wn);
  std::printf("[testbed] one-link velocity step %.1f rad/s: peak lag %.4e rad at %.2f ms; "
              "sampled-servo prediction %.4e (worst deviation %.1e rad); continuous w t "
              "exp(-omega t): %.4e at %.2f ms (worst deviation %.2e rad)\n",
              w, peak, 1e3 * t_peak, peak_zoh, worst_zoh, peak_pred, 1e3 / wn, worst);
  EXPECT_LT(worst_zoh, 1e-9 * peak_pred);
  // The continuous design value, to within the effect of the sampling (omega_n h = 0.087).
  EXPECT_NEAR(peak, peak_pred, 0.08 * peak_pred);
  EXPECT_NEAR(t_peak, 1.0 / wn, 0.1 / wn);
  EXPECT_LT(worst, 0.1 * peak_pred);
  // Steady state: no lag (velocity feed-forward, no friction, no Coriolis on one link).
  EXPECT_LT(std::fabs(tb.theta_cmd()[0] - tb.theta_true()[0]), 1e-3 * peak_pred);
  EXPECT_NEAR(tb.dtheta_true()[0], w, 1e-6);
}

// Exact response of the sampled servo (torque held over each step h) of one decoupled joint to a
// velocity step w from rest: the error e_k = theta_cmd - theta after k steps. Independent of the
// inertia (the servo scales its gains with it).
std::vector<double> sampled_step_response(double w, double wn, double h, int steps) {
  std::vector<double> e;
  double th = 0.0, v = 0.0, cmd = 0.0;
  for (int k = 0; k < steps; ++k) {
    const double a = wn * wn * (cmd - th) + 2.0 * wn * (w - v);
    th += h * v + h * h * a / 2.0;
    v += h * a;
    cmd += w * h;
    e.push_back(cmd - th);
  }
  return e;
}

// The iiwa: thanks to the inertia-matrix gains, every joint, alone or all together, follows the
// one-joint design response (coupling removed; Coriolis terms are second order).
TEST(MujocoTestbed, IiwaJointsAllFollowTheDesignResponse) {
  const TestbedOptions o;
  const int steps = 100;
  for (int j = -1; j < 7; ++j) {  // j = -1: all joints at once
    MujocoTestbed tb(iiwa(), theta0(), o, 1);
    VectorJ c = VectorJ::Zero(7);
    if (j < 0) {
      c << 0.1, -0.08, 0.12, 0.1, -0.15, 0.15, 0.2;  // small enough that no joint saturates
    } else {
      c[j] = 0.2;
    }
    tb.write(command(c));
    double worst = 0.0;
    std::vector<std::vector<double>> ref(7);
    for (int i = 0; i < 7; ++i) {
      ref[i] = sampled_step_response(c[i], tb.natural_frequency(), o.physics_step, steps);
    }
    for (int k = 0; k < steps; ++k) {
      tb.advance(o.physics_step);
      const VectorJ e = tb.theta_cmd() - tb.theta_true();
      for (int i = 0; i < 7; ++i) worst = std::max(worst, std::fabs(e[i] - ref[i][k]));
    }
    const double peak = max_abs(c) / (std::exp(1.0) * tb.natural_frequency());
    EXPECT_EQ(tb.events().torque_saturated_steps, 0u) << "joint " << j + 1 << " (0: all)";
    EXPECT_LT(worst, 0.02 * peak) << "joint " << j + 1;
    if (j < 0) {
      std::printf("[testbed] iiwa, all joints stepped at once: worst deviation from the one-joint "
                  "sampled response %.2e rad (peak lag up to %.2e rad)\n", worst, peak);
    }
  }
}

// The brief's literal design, gains omega_n^2 M_ii without the coupling terms, diverges near the
// upright arm (joint axes 1-3, 3-5, 5-7 nearly aligned); the inertia-matrix servo holds there.
TEST(MujocoTestbed, DiagonalInertiaServoIsUnstableNearAlignedAxes) {
  VectorJ q(7);
  q << 0.0, 0.1, 0.0, -0.8, 0.0, 0.6, 0.0;
  for (const ServoInertia kind : {ServoInertia::Matrix, ServoInertia::Diagonal}) {
    MujocoTestbedSettings settings;
    settings.servo_inertia = kind;
    MujocoTestbed tb(iiwa(), q, TestbedOptions{}, 1, settings);
    tb.write(command(VectorJ::Constant(7, 0.05)));
    double worst = 0.0;
    for (int k = 0; k < 200; ++k) {
      tb.advance(0.001);
      const VectorJ e = tb.theta_cmd() - tb.theta_true();
      worst = std::max(worst, e.allFinite() ? max_abs(e) : 1e9);
    }
    std::printf("[testbed] servo inertia %s near aligned axes: worst tracking error %.3e rad, "
                "torque-saturated steps %llu\n", kind == ServoInertia::Matrix ? "matrix  " : "diagonal",
                worst, static_cast<unsigned long long>(tb.events().torque_saturated_steps));
    if (kind == ServoInertia::Matrix) {
      EXPECT_LT(worst, 1e-3);
      EXPECT_EQ(tb.events().torque_saturated_steps, 0u);
    } else {
      EXPECT_GT(worst, 1e-2);
    }
  }
}

// Constant joint velocities: the steady lag is M^-1 (C(theta, dtheta) dtheta + tau_friction) /
// omega_n^2 (K_p = omega_n^2 M), with M, C from our core and the friction the test-bed applied.
void check_steady_lag(bool friction) {
  TestbedOptions o;
  o.friction = friction;
  const Arm arm = iiwa();
  MujocoTestbed tb(arm, theta0(), o, 3);
  const FixedBaseModel model = fixed_model(arm, o);
  Data data(model);
  VectorJ w(7);
  w << 0.2, -0.15, 0.25, 0.2, -0.3, 0.3, 0.4;
  tb.write(command(w));
  double worst = 0.0, largest = 0.0, worst_no_ff = 0.0, worst_t = 0.0;
  int worst_joint = -1;
  VectorJ lag_end, pred_end;
  for (int k = 0; k < 1000; ++k) {
    tb.advance(0.001);
    if (k < 200) continue;  // transient (time constant 1/omega_n = 5.8 ms, plus the coupling)
    const VectorJ th = tb.theta_true(), dth = tb.dtheta_true();
    nonlinear_effects(model, data, th, dth);
    const VectorJ nle = data.nle;
    gravity_torques(model, data, th);
    const VectorJ Cdq = nle - data.tau;
    crba(model, data, th);
    const MatrixJJ M = data.M;
    const double wn = tb.natural_frequency();
    const VectorJ pred = M.llt().solve(Cdq + tb.friction_torque()) / (wn * wn);
    const VectorJ lag = tb.theta_cmd() - th;
    for (int i = 0; i < 7; ++i) {
      // 5 % plus 2e-7 rad: the formula is the leading term; the motion is not exactly steady
      // (M and C change along the path), and 2 zeta de/dt / omega_n adds up to ~1e-7 rad.
      const double r = std::fabs(lag[i] - pred[i]) / (0.05 * std::fabs(pred[i]) + 2e-7);
      if (r > worst) {
        worst = r;
        worst_joint = i;
        worst_t = 0.001 * (k + 1);
      }
      worst_no_ff = std::max(worst_no_ff,
                             std::fabs(lag[i] - 2.0 * w[i] / tb.natural_frequency()));
    }
    largest = std::max(largest, max_abs(lag));
    EXPECT_LT(max_abs(dth - w), 1e-3);
    lag_end = lag;
    pred_end = pred;
  }
  std::printf("[testbed] constant velocity, friction %s: lag (rad) at 1 s", friction ? "on" : "off");
  for (int i = 0; i < 7; ++i) std::printf(" %.3e", lag_end[i]);
  std::printf("\n          predicted M^-1 (C dq + tau_f) / w^2");
  for (int i = 0; i < 7; ++i) std::printf(" %.3e", pred_end[i]);
  std::printf("\n          worst |lag - pred| / (0.05 |pred| + 2e-7 rad) = %.3f (joint %d, t = %.3f s), "
              "largest lag %.3e rad\n", worst, worst_joint + 1, worst_t, largest);
  EXPECT_LT(worst, 1.0);
  // The velocity lag of a servo without feed-forward (2 zeta w / omega_n) is not what we see.
  EXPECT_GT(worst_no_ff, 1e-3);
}

TEST(MujocoTestbed, ConstantVelocityLagMatchesPrediction) {
  check_steady_lag(false);
  check_steady_lag(true);
}

TEST(MujocoTestbed, VelocityCommandAboveTheLimitIsClipped) {
  TestbedOptions o;
  MujocoTestbed tb(iiwa(), theta0(), o, 1);
  const double vmax0 = 85.0 * kDeg, vmax4 = 130.0 * kDeg;
  VectorJ w = VectorJ::Zero(7);
  w[0] = 2.0 * vmax0;
  w[4] = -3.0 * vmax4;
  w[2] = 0.1;
  EXPECT_EQ(tb.write(command(w)), RobotStatus::Ok);
  EXPECT_EQ(tb.events().velocity_clipped_mask, (1u << 0) | (1u << 4));
  EXPECT_EQ(tb.events().velocity_clipped_writes, 1u);
  EXPECT_NE(tb.events().log_flags() & kFaultVelocityLimited, 0u);
  EXPECT_DOUBLE_EQ(tb.dtheta_cmd()[0], vmax0);
  EXPECT_DOUBLE_EQ(tb.dtheta_cmd()[4], -vmax4);
  EXPECT_DOUBLE_EQ(tb.dtheta_cmd()[2], 0.1);
  const VectorJ c0 = tb.theta_cmd();
  for (int k = 0; k < 300; ++k) tb.advance(0.001);
  EXPECT_NEAR(tb.theta_cmd()[0] - c0[0], 0.3 * vmax0, 1e-12);
  EXPECT_NEAR(tb.dtheta_true()[0], vmax0, 1e-3);
  EXPECT_NEAR(tb.dtheta_true()[4], -vmax4, 1e-3);
  std::printf("[testbed] clipped command: joint 1 %.3f -> %.3f rad/s, joint 5 %.3f -> %.3f rad/s; "
              "torque-saturated steps during the start %llu\n", w[0], tb.dtheta_cmd()[0], w[4],
              tb.dtheta_cmd()[4], static_cast<unsigned long long>(tb.events().torque_saturated_steps));
  // A command within the limits clears the mask.
  tb.write(command(VectorJ::Zero(7)));
  EXPECT_EQ(tb.events().velocity_clipped_mask, 0u);
  EXPECT_EQ(tb.events().log_flags() & kFaultVelocityLimited, 0u);
  // Without velocity limits nothing is clipped.
  o.velocity_limits = false;
  MujocoTestbed free(iiwa(), theta0(), o, 1);
  free.write(command(w));
  EXPECT_EQ(free.events().velocity_clipped_mask, 0u);
  EXPECT_DOUBLE_EQ(free.dtheta_cmd()[0], w[0]);
}

TEST(MujocoTestbed, TorqueLimitsHoldAtEveryPhysicsStep) {
  const Arm arm = iiwa();
  for (const bool limits : {true, false}) {
    TestbedOptions o;
    o.velocity_limits = false;
    o.torque_limits = limits;
    MujocoTestbed tb(arm, theta0(), o, 1);
    VectorJ w(7);
    w << 1.5, -1.5, 2.0, 1.5, -2.5, 2.5, 2.5;  // violent steps, reversed every 40 ms
    double worst_ratio = 0.0;
    for (int k = 0; k < 1600; ++k) {
      if (k % 80 == 0) tb.write(command(((k / 80) % 2 == 0 ? 1.0 : -1.0) * w));
      tb.advance(o.physics_step);
      // What MuJoCo applied during the step (its own readout, not the servo's bookkeeping).
      const double* f = tb.mujoco().data()->actuator_force;
      for (int i = 0; i < 7; ++i) {
        worst_ratio = std::max(worst_ratio, std::fabs(f[i]) / arm.links[i].limits.torque_max);
      }
      for (int i = 0; i < 7; ++i) {
        if (limits) ASSERT_LE(std::fabs(tb.motor_torque()[i]), arm.links[i].limits.torque_max);
      }
    }
    std::printf("[testbed] violent velocity steps, torque limits %s: max |tau_motor| / limit = "
                "%.3f, saturated steps %llu of 1600\n", limits ? "on" : "off", worst_ratio,
                static_cast<unsigned long long>(tb.events().torque_saturated_steps));
    if (limits) {
      EXPECT_LE(worst_ratio, 1.0 + 1e-12);
      EXPECT_GT(tb.events().torque_saturated_steps, 0u);
    } else {
      EXPECT_GT(worst_ratio, 1.0);  // the check above would catch a missing clip
      EXPECT_EQ(tb.events().torque_saturated_steps, 0u);
    }
  }
}

TEST(MujocoTestbed, JointRangesCannotBePassed) {
  TestbedOptions o;
  const Arm arm = iiwa();
  MujocoTestbed tb(arm, theta0(), o, 1);
  VectorJ w = VectorJ::Zero(7);
  w[3] = 0.6;  // joint 4 from 67.6 deg towards its +120 deg limit (reached after ~1.5 s)
  tb.write(command(w));
  const double qmax = arm.links[3].limits.position_max;
  double highest = -1.0;
  bool flagged = false;
  for (int k = 0; k < 2500; ++k) {
    tb.advance(0.001);
    highest = std::max(highest, tb.theta_true()[3]);
    flagged = flagged || (tb.events().log_flags() & kFaultJointLimitMargin) != 0;
  }
  EXPECT_LE(highest, qmax);
  EXPECT_NEAR(tb.theta_cmd()[3], qmax - MujocoTestbed::kSoftLimitMargin, 1e-12);
  EXPECT_NEAR(tb.theta_true()[3], qmax - MujocoTestbed::kSoftLimitMargin, 1e-4);
  EXPECT_EQ(tb.events().joint_limit_mask, 1u << 3);
  EXPECT_TRUE(flagged);
  EXPECT_GT(tb.events().joint_limit_steps, 500u);
  std::printf("[testbed] joint 4 driven at 0.6 rad/s into its limit: highest %.4f deg (range end "
              "%.1f deg, soft limit %.1f deg), held for %llu steps\n", highest / kDeg, qmax / kDeg,
              (qmax - MujocoTestbed::kSoftLimitMargin) / kDeg,
              static_cast<unsigned long long>(tb.events().joint_limit_steps));
  // Moving back out releases it.
  w[3] = -0.2;
  tb.write(command(w));
  tb.advance(0.01);
  EXPECT_EQ(tb.events().joint_limit_mask, 0u);
  EXPECT_LT(tb.theta_cmd()[3], qmax - MujocoTestbed::kSoftLimitMargin);

  // MuJoCo's own end stop: from a state pushed beyond the range MuJoCo pushes back.
  MujocoTestbed stop_test(arm, theta0(), o, 1);
  mjData* d = stop_test.mujoco().data();
  d->qvel[3] = 3.0;  // fling joint 4 at 3 rad/s; the servo (saturating) and the end stop hold it
  d->qpos[3] = qmax - 0.01;
  double top = 0.0;
  for (int k = 0; k < 200; ++k) {
    stop_test.advance(0.0005);
    top = std::max(top, d->qpos[3]);
  }
  std::printf("[testbed] joint 4 flung at 3 rad/s 0.57 deg below its range end: overshoot "
              "%.3f deg beyond the end (soft constraint)\n", (top - qmax) / kDeg);
  EXPECT_LT(top, qmax + 1.0 * kDeg);
}

TEST(MujocoTestbed, MeasurementNoiseAndQuantisationMatchTheOptions) {
  struct Case {
    double noise, resolution;
  };
  const Arm arm = iiwa();
  for (const Case c : {Case{2e-4, 0.0}, Case{0.0, 1e-4}, Case{1e-4, 2e-4}}) {
    TestbedOptions o;
    o.encoder_noise_std = c.noise;
    o.encoder_resolution = c.resolution;
    o.torque_noise_std = 0.05;
    MujocoTestbed tb(arm, theta0(), o, 11);
    VectorJ w(7);
    // Sweeps through many counts at rates incommensurate with the count and the sample time.
    w << 0.0513, -0.0437, 0.0371, 0.0297, -0.0533, 0.0467, 0.0611;
    tb.write(command(w));
    const int N = 4000;
    std::vector<double> e, et;
    double worst_count = 0.0;
    RobotState s;
    for (int k = 0; k < N; ++k) {
      tb.advance(0.001);
      tb.read(s);
      const VectorJ dq = s.theta_measured - tb.theta_true();
      const VectorJ dt = s.tau_measured - tb.tau_sensed();
      for (int i = 0; i < 7; ++i) {
        e.push_back(dq[i]);
        et.push_back(dt[i]);
        if (c.resolution > 0.0) {
          const double counts = s.theta_measured[i] / c.resolution;
          worst_count = std::max(worst_count, std::fabs(counts - std::round(counts)));
        }
      }
    }
    auto mean_std = [](const std::vector<double>& v, double& mean, double& sd) {
      mean = 0.0;
      for (double x : v) mean += x;
      mean /= static_cast<double>(v.size());
      sd = 0.0;
      for (double x : v) sd += (x - mean) * (x - mean);
      sd = std::sqrt(sd / static_cast<double>(v.size() - 1));
    };
    double m, sd, mt, sdt;
    mean_std(e, m, sd);
    mean_std(et, mt, sdt);
    const double sd_pred = std::sqrt(c.noise * c.noise + c.resolution * c.resolution / 12.0);
    const double n = static_cast<double>(e.size());
    std::printf("[testbed] encoder noise %.1e rad, resolution %.1e rad: error mean %.2e, std %.4e "
                "(predicted %.4e); torque noise std %.4f (0.05), mean %.1e\n", c.noise,
                c.resolution, m, sd, sd_pred, sdt, mt);
    // Noise: independent samples, so the mean is zero to within 4 sigma / sqrt(N). Quantisation
    // alone is deterministic (a sawtooth of the swept truth): its mean is zero to a small
    // fraction of a count, not to sqrt(N).
    EXPECT_LT(std::fabs(m), c.noise > 0.0 ? 4.0 * sd_pred / std::sqrt(n) : 0.02 * c.resolution);
    EXPECT_NEAR(sd, sd_pred, 0.03 * sd_pred);
    EXPECT_LT(std::fabs(mt), 4.0 * 0.05 / std::sqrt(n));
    EXPECT_NEAR(sdt, 0.05, 0.03 * 0.05);
    if (c.resolution > 0.0) {
      EXPECT_LT(worst_count, 1e-6);  // every reading is a whole number of counts
      if (c.noise == 0.0) {
        const double worst = *std::max_element(e.begin(), e.end(), [](double a, double b) {
          return std::fabs(a) < std::fabs(b);
        });
        EXPECT_LE(std::fabs(worst), 0.5 * c.resolution * (1.0 + 1e-9));
      }
    }
  }
}

TEST(MujocoTestbed, NoNoiseMeansExactReadings) {
  MujocoTestbed tb(iiwa(), theta0(), TestbedOptions{}, 5);
  tb.advance(0.05);
  RobotState s;
  tb.read(s);
  EXPECT_EQ(s.theta_measured, tb.theta_true());
  EXPECT_EQ(s.tau_measured, tb.tau_sensed());
  EXPECT_EQ(s.theta_commanded, tb.theta_cmd());
}

TEST(MujocoTestbed, FlangePoseIsOurKinematicsInTheBaseFrame) {
  TestbedOptions o;
  o.R_world_base = matrix_from_euler_zyx(Vector3d(0.4, -0.9, 0.3));
  const Arm arm = iiwa();
  MujocoTestbed tb(arm, theta0(), o, 1);
  RobotState s;
  tb.read(s);
  EXPECT_LT((s.r_flange_base - Vector3d(-0.32799, 0.16297, 1.05671)).norm(), 1e-5);
  const FixedBaseModel model = fixed_model(arm, TestbedOptions{});
  Data data(model);
  VectorJ w(7);
  w << 0.3, -0.2, 0.25, 0.2, -0.3, 0.3, 0.4;
  tb.write(command(w));
  double worst = 0.0;
  for (int k = 0; k < 200; ++k) {
    tb.advance(0.001);
    tb.read(s);
    forward_kinematics(model, data, tb.theta_true());
    Matrix3d R;
    Vector3d r;
    ee_in_base(data, R, r);
    worst = std::max({worst, (r - s.r_flange_base).norm(), (R - s.R_base_flange).norm()});
  }
  EXPECT_LT(worst, 1e-12);
}

// Net joint torques during a smooth motion = our inverse dynamics of the fixed-base arm. Two
// routes: the torque applied from a sample on (tau_transmitted()) against RNEA with MuJoCo's
// qacc from mj_forward at that instant; and the sensed torque of the next sample (the torque
// that acted over the step in between) against RNEA with the mean acceleration of that step from
// the velocity change MuJoCo's integration produced, independent of mj_forward (advance() by
// one physics step, so the sensor's average is that step's torque). Commands change
// every 5 ms (a 200 Hz loop); since the sensor reports the torque that actually moved the arm,
// steps that start with a command change need no exception.
void check_inverse_dynamics(bool friction) {
  TestbedOptions o;
  o.friction = friction;
  o.R_world_base = rot_y(90.0 * kDeg);  // wall mount: gravity across the arm another way
  const Arm arm = iiwa();
  MujocoTestbed tb(arm, theta0(), o, 1);
  const FixedBaseModel model = fixed_model(arm, o);
  Data data(model);
  VectorJ amp(7);
  amp << 0.4, 0.3, 0.5, 0.4, 0.6, 0.6, 0.8;
  const double pi = 3.14159265358979323846, f = 0.7, h = o.physics_step;
  const int steps = static_cast<int>(std::lround(2.0 / h));
  std::vector<VectorJ> q(steps + 1), v(steps + 1), tau(steps + 1);
  std::vector<bool> written(steps + 1, false);
  double worst_qacc = 0.0, worst_fd = 0.0, largest = 0.0, largest_dyn = 0.0;
  for (int k = 0; k <= steps; ++k) {
    RobotState s;
    tb.read(s);
    mj_forward(tb.mujoco().model(), tb.mujoco().data());
    q[k] = tb.theta_true();
    v[k] = tb.dtheta_true();
    tau[k] = s.tau_measured;
    const VectorJ a = Eigen::Map<const Eigen::VectorXd>(tb.mujoco().data()->qacc, 7);
    rnea(model, data, q[k], v[k], a);
    worst_qacc = std::max(worst_qacc, max_abs(data.tau - tb.tau_transmitted()));
    largest = std::max(largest, max_abs(tau[k]));
    gravity_torques(model, data, q[k]);
    largest_dyn = std::max(largest_dyn, max_abs(tau[k] - data.tau));
    if (k % 10 == 0) {
      const double t = k * h;
      const double env = t < 0.5 ? 0.5 * (1.0 - std::cos(2.0 * pi * t)) : 1.0;
      tb.write(command(env * std::sin(2.0 * pi * f * t) * amp));
      written[k] = true;
    }
    if (k < steps) tb.advance(h);
  }
  int changes = 0;
  for (int k = 0; k < steps; ++k) {
    changes += written[k] ? 1 : 0;
    const VectorJ a_fd = (v[k + 1] - v[k]) / h;
    rnea(model, data, q[k], v[k], a_fd);
    worst_fd = std::max(worst_fd, max_abs(data.tau - tau[k + 1]));
  }
  EXPECT_GT(changes, 300);
  std::printf("[testbed] smooth motion, friction %s: |tau_measured - rnea(q, qvel, qacc)| max "
              "%.3e N m; with finite-difference accelerations %.3e N m (|tau| up to %.1f N m, "
              "|tau - G| up to %.1f N m)\n", friction ? "on " : "off", worst_qacc, worst_fd,
              largest, largest_dyn);
  EXPECT_LT(worst_qacc, 1e-6);
  EXPECT_LT(worst_fd, 0.05);
  EXPECT_GT(largest_dyn, 1.0);  // the motion is dynamic, not a sequence of static poses
}

TEST(MujocoTestbed, MeasuredTorquesAreTheInverseDynamicsOfTheMotion) {
  check_inverse_dynamics(false);
  check_inverse_dynamics(true);  // the sensor sits between friction and link: still exact
}

TEST(MujocoTestbed, StopHoldsThePosition) {
  TestbedOptions o;
  MujocoTestbed tb(iiwa(), theta0(), o, 1);
  VectorJ w(7);
  w << 0.3, -0.2, 0.3, 0.25, -0.3, 0.4, 0.5;
  tb.write(command(w));
  for (int k = 0; k < 300; ++k) tb.advance(0.001);
  const VectorJ at_stop = tb.theta_true();
  tb.stop();
  EXPECT_TRUE(tb.stopped());
  EXPECT_EQ(tb.theta_cmd(), at_stop);
  EXPECT_EQ(max_abs(tb.dtheta_cmd()), 0.0);
  VectorJ overshoot = VectorJ::Zero(7);
  for (int k = 0; k < 500; ++k) {
    tb.advance(0.001);
    overshoot = overshoot.cwiseMax((tb.theta_true() - at_stop).cwiseAbs());
  }
  const VectorJ settled = tb.theta_true();
  // Commands after the stop are refused and change nothing.
  EXPECT_EQ(tb.write(command(w)), RobotStatus::Fault);
  EXPECT_NE(tb.error().find("stop"), std::string::npos);
  for (int k = 0; k < 1000; ++k) tb.advance(0.001);
  std::printf("[testbed] stop: overshoot per joint (rad)");
  for (int i = 0; i < 7; ++i) std::printf(" %.2e", overshoot[i]);
  std::printf("\n          (uncoupled prediction w/(e omega_n):");
  for (int i = 0; i < 7; ++i) std::printf(" %.2e", w[i] / (std::exp(1.0) * tb.natural_frequency()));
  std::printf("); then drift over 1 s %.3e rad, |dtheta| %.1e rad/s\n",
              max_abs(tb.theta_true() - settled), max_abs(tb.dtheta_true()));
  // Every joint stops as designed (sampled servo: a few % under the continuous w / (e omega_n)).
  for (int i = 0; i < 7; ++i) {
    const double pred = std::fabs(w[i]) / (std::exp(1.0) * tb.natural_frequency());
    EXPECT_LT(overshoot[i], 1.05 * pred) << "joint " << i + 1;
    EXPECT_GT(overshoot[i], 0.85 * pred) << "joint " << i + 1;
  }
  EXPECT_LT(max_abs(tb.theta_true() - at_stop), 1e-5);
  EXPECT_LT(max_abs(tb.theta_true() - settled), 1e-5);
  EXPECT_LT(max_abs(tb.dtheta_true()), 1e-6);
  EXPECT_EQ(tb.events().rejected_writes, 1u);
}

std::vector<RobotState> run_noisy(std::uint64_t seed, int cycles) {
  TestbedOptions o;
  o.encoder_noise_std = 1e-4;
  o.encoder_resolution = 1e-5;
  o.torque_noise_std = 0.1;
  o.friction = true;
  MujocoTestbed tb(iiwa(), theta0(), o, seed);
  std::vector<RobotState> out;
  for (int k = 0; k < cycles; ++k) {
    RobotState s;
    tb.read(s);
    out.push_back(s);
    VectorJ w(7);
    for (int i = 0; i < 7; ++i) w[i] = 0.3 * std::sin(0.01 * k + i);
    tb.write(command(w));
    tb.advance(k % 7 == 3 ? 0.0037 : 0.001);  // an overrun now and then
  }
  return out;
}

TEST(MujocoTestbed, SameSeedSameOutputsOtherSeedOtherNoise) {
  const auto a = run_noisy(42, 400), b = run_noisy(42, 400), c = run_noisy(43, 400);
  bool noise_differs = false;
  double truth_gap = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k].t, b[k].t);
    ASSERT_EQ(a[k].theta_measured, b[k].theta_measured) << k;
    ASSERT_EQ(a[k].theta_commanded, b[k].theta_commanded) << k;
    ASSERT_EQ(a[k].tau_measured, b[k].tau_measured) << k;
    ASSERT_EQ(a[k].r_flange_base, b[k].r_flange_base) << k;
    ASSERT_EQ(a[k].R_base_flange, b[k].R_base_flange) << k;
    noise_differs = noise_differs || a[k].theta_measured != c[k].theta_measured ||
                    a[k].tau_measured != c[k].tau_measured;
    // The physics does not depend on the seed (the noise is on the measurements only).
    truth_gap = std::max(truth_gap, (a[k].r_flange_base - c[k].r_flange_base).norm());
  }
  EXPECT_TRUE(noise_differs);
  EXPECT_EQ(truth_gap, 0.0);
}

TEST(MujocoTestbed, ReadWriteAdvanceDoNotAllocate) {
  ASSERT_TRUE(test::allocation_counter_works());
  TestbedOptions o;
  o.encoder_noise_std = 1e-4;
  o.encoder_resolution = 1e-5;
  o.torque_noise_std = 0.1;
  o.friction = true;
  MujocoTestbedSettings with_target;  // a capture's target, moved every cycle
  with_target.target_half_extents = Vector3d(0.2, 0.2, 0.3);
  MujocoTestbed tb(iiwa(), theta0(), o, 1, with_target);
  ASSERT_TRUE(tb.has_target());
  RobotState s;
  RobotCommand c;
  c.dtheta_desired = VectorJ::Zero(7);
  tb.read(s);  // sizes the state's vectors (inline storage anyway)
  std::vector<double> times;
  times.reserve(3000);
  const long allocations = test::heap_allocations_during([&] {
    for (int k = 0; k < 3000; ++k) {
      tb.read(s);
      for (int i = 0; i < 7; ++i) c.dtheta_desired[i] = 4.0 * std::sin(0.002 * k + i);  // clips
      tb.show_target(Eigen::AngleAxisd(0.001 * k, Vector3d::UnitZ()).toRotationMatrix(),
                     Vector3d(0.8, 0.001 * k, 0.5));
      tb.write(c);
      const auto t0 = std::chrono::steady_clock::now();
      tb.advance(k % 100 == 7 ? 0.00123 : 0.001);  // includes a remainder step
      times.push_back(std::chrono::duration<double, std::micro>(
                          std::chrono::steady_clock::now() - t0).count());
    }
    RobotCommand bad;
    bad.dtheta_desired = VectorJ::Zero(3);
    tb.write(bad);  // rejected without allocating either
    tb.stop();
    tb.write(c);
    tb.advance(0.001);
    tb.read(s);
  });
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(tb.events().velocity_clipped_writes, 0u);
  std::sort(times.begin(), times.end());
  std::printf("[testbed] advance(1 ms) = 2 RK4 steps + servo: median %.1f us, p90 %.1f us, max "
              "%.1f us (noise, quantisation, friction on; machine shared)\n",
              times[times.size() / 2], times[times.size() * 9 / 10], times.back());
}

TEST(MujocoTestbed, AdvanceHandlesARemainderExactly) {
  TestbedOptions o;
  MujocoTestbed tb(iiwa(), theta0(), o, 1);
  VectorJ w = VectorJ::Constant(7, 0.1);
  tb.write(command(w));
  const VectorJ c0 = tb.theta_cmd();
  tb.advance(0.00123);  // 2 steps of 0.5 ms + one of 0.23 ms
  EXPECT_EQ(tb.physics_steps(), 3u);
  EXPECT_NEAR(tb.mujoco().data()->time, 0.00123, 1e-15);
  EXPECT_NEAR(tb.theta_cmd()[0] - c0[0], 0.1 * 0.00123, 1e-15);
  EXPECT_DOUBLE_EQ(tb.mujoco().model()->opt.timestep, o.physics_step);  // restored
  tb.advance(0.001);
  EXPECT_EQ(tb.physics_steps(), 5u);
  tb.advance(0.0);  // nothing
  tb.advance(-1.0);
  EXPECT_EQ(tb.physics_steps(), 5u);
  RobotState s;
  tb.read(s);
  EXPECT_NEAR(s.t, 0.00223, 1e-15);
}

TEST(MujocoTestbed, RejectsBadInputs) {
  const Arm arm = iiwa();
  EXPECT_THROW(MujocoTestbed(arm, VectorJ::Zero(6), TestbedOptions{}, 1), std::invalid_argument);
  VectorJ outside = theta0();
  outside[1] = 120.0 * kDeg;  // at the range end, outside the soft limit
  EXPECT_THROW(MujocoTestbed(arm, outside, TestbedOptions{}, 1), std::invalid_argument);
  TestbedOptions o;
  o.physics_step = 0.0;
  EXPECT_THROW(MujocoTestbed(arm, theta0(), o, 1), std::invalid_argument);
  MujocoTestbed tb(arm, theta0(), TestbedOptions{}, 1);
  EXPECT_EQ(tb.write(command(VectorJ::Zero(3))), RobotStatus::Fault);
  VectorJ nan = VectorJ::Constant(7, 0.1);
  nan[2] = std::nan("");
  EXPECT_EQ(tb.write(command(nan)), RobotStatus::Fault);
  EXPECT_EQ(max_abs(tb.dtheta_cmd()), 0.0);
  EXPECT_FALSE(tb.error().empty());
  EXPECT_EQ(tb.events().rejected_writes, 2u);
}

TEST(MakeSimulatedRobot, ReturnsTheRequestedKind) {
  TestbedOptions o;
  o.kind = TestbedKind::Ideal;
  auto ideal = make_simulated_robot(iiwa(), theta0(), o, 1);
  ASSERT_NE(ideal, nullptr);
  EXPECT_EQ(ideal->name(), "ideal");
  EXPECT_NE(dynamic_cast<IdealRobot*>(ideal.get()), nullptr);
  o.kind = TestbedKind::Mujoco;
  auto mj = make_simulated_robot(iiwa(), theta0(), o, 1);
  ASSERT_NE(mj, nullptr);
  EXPECT_EQ(mj->name(), "mujoco");
  EXPECT_EQ(mj->n(), 7);
  EXPECT_NE(dynamic_cast<MujocoTestbed*>(mj.get()), nullptr);
  // Both behind the same interface: the same command moves both the same way.
  VectorJ w = VectorJ::Constant(7, 0.1);
  for (auto* r : {ideal.get(), mj.get()}) {
    r->write(command(w));
    for (int k = 0; k < 500; ++k) r->advance(0.001);
  }
  RobotState si, sm;
  ideal->read(si);
  mj->read(sm);
  EXPECT_LT(max_abs(si.theta_measured - sm.theta_measured), 1e-3);
  EXPECT_LT((si.r_flange_base - sm.r_flange_base).norm(), 1e-3);
}

}  // namespace
}  // namespace spacehil
