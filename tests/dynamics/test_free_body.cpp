// The torque-free target body (dynamics/free_body.hpp): against the closed form of an
// axisymmetric body, and energy / angular momentum conservation of asymmetric ones, including
// a spin started next to the (unstable) intermediate axis, where errors grow fastest.
#include <gtest/gtest.h>

#include <cmath>

#include "spacehil/dynamics/free_body.hpp"
#include "spacehil/model/rotations.hpp"

namespace spacehil {
namespace {

double angle_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.angularDistance(b);
}

FreeBodyState start(const Vector3d& omega_body) {
  FreeBodyState s;
  s.r_ine = Vector3d(1.5, -0.3, 0.2);
  s.v_ine = Vector3d(0.01, 0.02, -0.005);
  s.q_ine_body = Eigen::Quaterniond(matrix_from_euler_zyx(Vector3d(0.3, -0.2, 0.7)));
  s.omega_body = omega_body;
  return s;
}

TEST(FreeBody, AxisymmetricMatchesClosedForm) {
  const double I_t = 2.0, I_a = 3.5;  // an oblate body: spin about its major axis
  FreeBodyParameters p;
  p.mass = 40.0;
  p.I_com_body = Vector3d(I_t, I_t, I_a).asDiagonal();
  const FreeBodyState s0 = start(Vector3d(0.15, -0.1, 0.6));
  FreeBody body(p, s0);
  ASSERT_TRUE(body.valid());
  double worst_angle = 0.0, worst_rate = 0.0;
  for (int k = 1; k <= 600; ++k) {  // 60 s in loop-sized steps of 0.1 s
    body.advance(0.1);
    const FreeBodyState ref = free_body_axisymmetric(I_t, I_a, s0, 0.1 * k);
    worst_angle = std::max(worst_angle, angle_between(body.state().q_ine_body, ref.q_ine_body));
    worst_rate = std::max(worst_rate, (body.state().omega_body - ref.omega_body).norm());
    EXPECT_LT((body.state().r_ine - ref.r_ine).norm(), 1e-12);
  }
  // The precession makes the body nutate by ~0.5 rad: the closed form is not trivially near.
  EXPECT_GT(angle_between(free_body_axisymmetric(I_t, I_a, s0, 5.0).q_ine_body,
                          Eigen::Quaterniond(Eigen::AngleAxisd(3.0, Vector3d::UnitZ())) *
                              s0.q_ine_body), 0.05);
  EXPECT_LT(worst_angle, 1e-11);
  EXPECT_LT(worst_rate, 1e-12);
}

// The closed form itself obeys the kinematics: a central difference of its attitude gives its
// own angular velocity (so the check above compares against a solution of the right equations).
TEST(FreeBody, ClosedFormSatisfiesKinematics) {
  const double I_t = 1.2, I_a = 0.4;  // prolate
  const FreeBodyState s0 = start(Vector3d(0.3, 0.2, -0.8));
  const double t = 2.7, h = 1e-5;
  const FreeBodyState a = free_body_axisymmetric(I_t, I_a, s0, t - h);
  const FreeBodyState c = free_body_axisymmetric(I_t, I_a, s0, t);
  const FreeBodyState b = free_body_axisymmetric(I_t, I_a, s0, t + h);
  const Eigen::AngleAxisd d(a.q_ine_body.conjugate() * b.q_ine_body);
  const Vector3d omega_fd = d.axis() * d.angle() / (2 * h);
  EXPECT_LT((omega_fd - c.omega_body).norm(), 1e-7);
  // Euler's equation: I dw/dt = -w x I w.
  const Matrix3d I = Vector3d(I_t, I_t, I_a).asDiagonal();
  const Vector3d wdot_fd = (b.omega_body - a.omega_body) / (2 * h);
  EXPECT_LT((I * wdot_fd + c.omega_body.cross(I * c.omega_body)).norm(), 1e-8);
}

struct Case {
  const char* name;
  Vector3d omega_body;
};

class Asymmetric : public ::testing::TestWithParam<int> {};

TEST_P(Asymmetric, ConservesEnergyAndAngularMomentum) {
  // Principal moments 1 < 2 < 3 on a rotated principal frame (full inertia tensor).
  const Matrix3d R_pb = matrix_from_euler_zyx(Vector3d(0.4, 0.1, -0.3));
  FreeBodyParameters p;
  p.mass = 25.0;
  p.I_com_body = R_pb * Vector3d(1.0, 2.0, 3.0).asDiagonal() * R_pb.transpose();
  const Case cases[] = {
      {"major axis", R_pb * Vector3d(0.02, 0.01, 0.5)},
      {"intermediate axis neighbourhood", R_pb * Vector3d(1e-3, 0.6, 1e-3)},
      {"general tumble", R_pb * Vector3d(0.4, -0.3, 0.35)},
  };
  const Case& c = cases[GetParam()];
  FreeBody body(p, start(c.omega_body));
  ASSERT_TRUE(body.valid());
  const double E0 = body.kinetic_energy();
  const Vector3d L0 = body.L_ine();
  double worst_E = 0.0, worst_L = 0.0;
  for (int k = 0; k < 1200; ++k) {  // 120 s
    body.advance(0.1);
    worst_E = std::max(worst_E, std::fabs(body.kinetic_energy() - E0) / E0);
    worst_L = std::max(worst_L, (body.L_ine() - L0).norm() / L0.norm());
  }
  SCOPED_TRACE(c.name);
  EXPECT_LT(worst_E, 1e-11);
  EXPECT_LT(worst_L, 1e-11);
  if (GetParam() == 1) {
    // Next to the intermediate axis the spin flips over (the tennis-racket effect): the body
    // really left the neighbourhood, so the run was a hard one.
    const Vector3d w_p = R_pb.transpose() * body.state().omega_body;
    bool flipped = false;
    FreeBody probe(p, start(c.omega_body));
    for (int k = 0; k < 1200 && !flipped; ++k) {
      probe.advance(0.1);
      flipped = (R_pb.transpose() * probe.state().omega_body).y() < 0.0;
    }
    EXPECT_TRUE(flipped) << w_p.transpose();
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, Asymmetric, ::testing::Values(0, 1, 2));

TEST(FreeBody, RejectsBadParameters) {
  FreeBodyParameters p;
  p.mass = -1.0;
  EXPECT_FALSE(FreeBody(p, FreeBodyState{}).valid());
  p.mass = 1.0;
  p.I_com_body = Vector3d(1.0, -2.0, 1.0).asDiagonal();
  EXPECT_FALSE(FreeBody(p, FreeBodyState{}).valid());
  p.I_com_body = Matrix3d::Identity();
  FreeBodyState s;
  s.omega_body.x() = std::nan("");
  EXPECT_FALSE(FreeBody(p, s).valid());
}

// Under a wrench held constant in the inertial frame (a reactive mock-up's contact): the CoM
// follows the parabola r0 + v0 t + f t^2 / (2 m) and the angular momentum about the CoM grows
// linearly, L(t) = L0 + tau t (Euler's law, whatever the tumbling), while the same body without
// the wrench keeps L0. Asymmetric inertia, 1 s in periods of 1 ms as the emulation steps it.
TEST(FreeBody, HeldWrenchChangesTheMomentaByItsImpulse) {
  FreeBodyParameters p;
  p.mass = 5.0;
  p.I_com_body = Vector3d(0.2, 0.35, 0.5).asDiagonal();
  FreeBodyState s0;
  s0.r_ine = Vector3d(0.3, -0.1, 0.9);
  s0.v_ine = Vector3d(0.0, 0.01, 0.02);
  s0.q_ine_body = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Vector3d(1, 2, 3).normalized()));
  s0.omega_body = Vector3d(0.3, -0.2, 0.5);
  FreeBody body(p, s0), free(p, s0);
  ASSERT_TRUE(body.valid());
  const Vector3d f(1.5, -0.5, 2.0), tau(0.05, 0.02, -0.03);
  auto L_com = [&](const FreeBody& b) { return Vector3d(b.state().q_ine_body * (p.I_com_body * b.state().omega_body)); };
  const Vector3d L0 = L_com(body);
  for (int k = 0; k < 1000; ++k) {
    body.advance(1e-3, f, tau);
    free.advance(1e-3);
  }
  const double t = 1.0;
  const Vector3d r = s0.r_ine + s0.v_ine * t + 0.5 * f / p.mass * t * t;
  EXPECT_LT((body.state().r_ine - r).norm(), 1e-12);
  EXPECT_LT((body.state().v_ine - (s0.v_ine + f / p.mass * t)).norm(), 1e-12);
  EXPECT_LT((L_com(body) - (L0 + tau * t)).norm(), 1e-9 * tau.norm());
  EXPECT_LT((L_com(free) - L0).norm(), 1e-12);
  EXPECT_GT((L_com(body) - L_com(free)).norm(), 0.9 * tau.norm() * t);
}

}  // namespace
}  // namespace spacehil
