#pragma once
// The virtual test-bed's arm made different from the prior (masses and CoMs and inertias off by
// up to 20 %, a payload on the flange), driven along a Fourier trajectory by position setpoints
// at 1 kHz with joint friction on and torque-sensor noise: what a user's robot looks like to
// `spacehil identify`, with the true parameters known.
#include <random>
#include <vector>

#include "spacehil/dynamics/regressor.hpp"
#include "spacehil/identification/excitation.hpp"
#include "spacehil/model/builtin.hpp"
#include "spacehil/mujoco/testbed.hpp"

namespace spacehil::test {

inline FixedBaseModel prior_iiwa() {
  FixedBaseModel m;
  m.arm = builtin::iiwa14_paper();
  return m;
}

// Payload on the flange: 1.5 kg, CoM 6 cm out along the flange z, a 5 cm solid sphere.
inline RigidBodyInertia payload_in_link(const Arm& arm, double mass = 1.5) {
  const EndEffector& ee = arm.end_effectors[0];
  RigidBodyInertia b;
  b.mass = mass;
  b.com_F = ee.p_link_ee + ee.R_link_ee * Vector3d(0.0, 0.0, 0.06);
  b.I_com_F = Matrix3d::Identity() * (0.4 * mass * 0.05 * 0.05);
  return b;
}

inline Arm true_arm(const Arm& prior, std::uint64_t seed = 5, double payload = 1.5) {
  Arm a = prior;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < a.n; ++i) {
    RigidBodyInertia& b = a.links[i].inertia;
    b.mass *= 1.0 + 0.2 * u(rng);
    b.com_F += 0.02 * Vector3d(u(rng), u(rng), u(rng));
    b.I_com_F = (1.0 + 0.2 * u(rng)) * b.I_com_F + 0.0005 * b.mass * Matrix3d::Identity();
  }
  if (payload > 0.0) {
    Vector10d pi = link_parameters(a.links[a.n - 1].inertia) + link_parameters(payload_in_link(a, payload));
    a.links[a.n - 1].inertia = inertia_from_parameters(pi);
  }
  return a;
}

struct Recording {
  std::vector<double> t, period;
  Eigen::MatrixXd theta, tau;
  VectorJ peak_dq, peak_tau;
};

// Plays `periods` periods of the trajectory on the test-bed with the arm `arm`.
inline Recording record(const Arm& arm, const identification::FourierTrajectory& tr, double periods,
                        double torque_noise, std::uint64_t seed, double dt = 0.001) {
  TestbedOptions o;
  o.torque_noise_std = torque_noise;
  o.friction = true;
  VectorJ q, dq, ddq;
  tr.evaluate(0.0, q, dq, ddq);
  MujocoTestbed tb(arm, q, o, seed);
  const auto N = static_cast<Eigen::Index>(periods * tr.period / dt + 0.5);
  Recording r;
  r.theta.resize(N, arm.n);
  r.tau.resize(N, arm.n);
  r.peak_dq = VectorJ::Zero(arm.n);
  r.peak_tau = VectorJ::Zero(arm.n);
  RobotState s;
  for (Eigen::Index k = 0; k < N; ++k) {
    const double t = static_cast<double>(k + 1) * dt;
    tr.evaluate(t, q, dq, ddq);
    tb.write_position(q, dt);
    tb.advance(dt);
    tb.read(s);
    r.t.push_back(s.t);
    r.period.push_back(dt);
    r.theta.row(k) = s.theta_measured.transpose();
    r.tau.row(k) = s.tau_measured.transpose();
    r.peak_dq = r.peak_dq.cwiseMax(tb.dtheta_true().cwiseAbs());
    r.peak_tau = r.peak_tau.cwiseMax(tb.motor_torque().cwiseAbs());
  }
  return r;
}

}  // namespace spacehil::test
