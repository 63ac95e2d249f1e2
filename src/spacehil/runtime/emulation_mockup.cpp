#include "spacehil/runtime/emulation_mockup.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace spacehil {

FreeBody mockup_free_body(const ContactMockup& m, const Satellite& satellite, const SatellitePose& s0) {
  if (!(m.inertia_principal.minCoeff() > 0.0) || !m.inertia_principal.allFinite())
    throw std::invalid_argument("testbed.mockup.motion.inertia_kg_m2: must be three positive moments");
  const Matrix3d R_ine_base = s0.R_ine_sat * satellite.R_sat_base;
  const Vector3d r_base_ine = s0.r_s_ine + s0.R_ine_sat * satellite.r_q_sat;
  if (m.reactive && !(m.mass > 0.0 && std::isfinite(m.mass)))
    throw std::invalid_argument("testbed.mockup.motion.mass_kg: must be positive for a reactive target");
  FreeBodyParameters p;
  p.mass = m.reactive ? m.mass : 1.0;  // a kinematic body is free of force: its mass plays no part
  p.I_com_body = m.inertia_principal.asDiagonal();
  FreeBodyState x;
  x.r_ine = r_base_ine + R_ine_base * m.center_base;
  const Matrix3d R_ine_box = R_ine_base * m.R_base_box;
  x.q_ine_body = Eigen::Quaterniond(R_ine_box).normalized();
  x.v_ine = R_ine_base * m.velocity_base;
  x.omega_body = m.R_base_box.transpose() * m.omega_base;
  return FreeBody(p, x);
}

MockupMotion mockup_in_inertial(const FreeBody& body) {
  MockupMotion o;
  o.R = body.R_ine_body();
  o.r = body.state().r_ine;
  o.v = body.state().v_ine;
  o.w = body.omega_ine();
  return o;
}

MockupMotion mockup_in_base(const Satellite& satellite, const SatellitePose& pose,
                            const Vector6d& v_sat, const MockupMotion& b) {
  const Matrix3d R_ine_base = pose.R_ine_sat * satellite.R_sat_base;
  const Vector3d r_base_ine = pose.r_s_ine + pose.R_ine_sat * satellite.r_q_sat;
  const Vector3d v_s = v_sat.head<3>(), w_s = v_sat.tail<3>();
  MockupMotion o;
  o.R.noalias() = R_ine_base.transpose() * b.R;
  o.r.noalias() = R_ine_base.transpose() * (b.r - r_base_ine);
  // d/dt of the base-frame coordinates of the centre: R^T (v_c - v_s - w_s x (r_c - r_s)).
  o.v.noalias() = R_ine_base.transpose() * (b.v - v_s - w_s.cross(b.r - pose.r_s_ine));
  o.w.noalias() = R_ine_base.transpose() * (b.w - w_s);
  return o;
}

Vector6d end_effector_wrench(const Matrix6J& J_m, const VectorJ& tau) {
  const Matrix6d A = J_m * J_m.transpose();
  const Vector6d b = J_m * tau;
  return Eigen::LDLT<Matrix6d>(A).solve(b);
}

Vector6d satellite_wrench(const Vector6d& w_ee, const Vector3d& r_ee_ine, const Vector3d& r_s_ine) {
  Vector6d w;
  w.head<3>() = w_ee.head<3>();
  w.tail<3>() = (r_ee_ine - r_s_ine).cross(w_ee.head<3>()) + w_ee.tail<3>();
  return w;
}

EmulatedMockup::EmulatedMockup(const Scenario& sc, double period)
    : sc_(sc), enabled_(sc.emulation.enabled && sc.testbed.mockup.enabled && sc.testbed.mockup.moving),
      period_(period) {
  if (!enabled_) return;
  body0_ = mockup_free_body(sc.testbed.mockup, sc.system.satellite, sc.satellite_initial);
  if (!body0_.valid()) throw std::invalid_argument("testbed.mockup.motion: not a valid rigid body");
  reset();
}

void EmulatedMockup::reset() {
  body_ = body0_;
  inertial_ = mockup_in_inertial(body_);
  k_ = 0;
}

const MockupMotion& EmulatedMockup::seen_by_robot(std::uint64_t i) const {
  const auto d = static_cast<std::uint64_t>(std::max(0, sc_.emulation.command_delay_cycles));
  return at(i >= d ? i - d : 0);
}

void EmulatedMockup::step(const SatellitePose& pose, const Vector6d& v_satellite, const Vector6d& wrench_box) {
  if (!enabled_) return;
  const auto slot = [](std::uint64_t k) { return static_cast<std::size_t>(k % kRing); };
  inertial_ = mockup_in_inertial(body_);
  ring_[slot(k_)] = mockup_in_base(sc_.system.satellite, pose, v_satellite, inertial_);
  const auto d = static_cast<std::uint64_t>(std::max(0, sc_.emulation.command_delay_cycles));
  sent_ = ring_[slot(k_ >= d ? k_ - d : 0)];
  if (sc_.testbed.mockup.reactive) {
    const Matrix3d R_ine_box = body_.R_ine_body();
    body_.advance(period_, R_ine_box * wrench_box.head<3>(), R_ine_box * wrench_box.tail<3>());
  } else {
    body_.advance(period_);
  }
  ++k_;
}

}  // namespace spacehil
