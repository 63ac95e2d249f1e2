// URDF export read back by the URDF loader (urdfdom + io/urdf.cpp, which derives link frames
// from joint origins and axes on its own): the same arm, link by link, and the same torques.
#include <gtest/gtest.h>

#include <random>

#include "spacehil/dynamics/rigid_body_dynamics.hpp"
#include "spacehil/io/urdf.hpp"
#include "spacehil/io/urdf_writer.hpp"
#include "spacehil/model/builtin.hpp"

namespace spacehil {
namespace {

TEST(UrdfWriter, IiwaRoundTripsThroughTheLoader) {
  const Arm arm = builtin::iiwa14_paper();
  io::UrdfWriteOptions o;
  o.viscous.assign(7, 0.5);
  o.coulomb.assign(7, 1.5);
  o.comments = {"test -- export"};
  const std::string xml = io::urdf_from_arm(arm, o);
  const std::string tip = arm.end_effectors[0].name.empty() ? "ee0" : arm.end_effectors[0].name;
  const Arm back = io::arm_from_urdf_string(xml, "base_link", tip, "exported");
  ASSERT_EQ(back.n, arm.n);
  for (int i = 0; i < arm.n; ++i) {
    const Link &a = arm.links[i], &b = back.links[i];
    EXPECT_LT((a.R_parent_link - b.R_parent_link).norm(), 1e-12) << i;
    EXPECT_LT((a.p_parent_link - b.p_parent_link).norm(), 1e-12) << i;
    EXPECT_NEAR(a.inertia.mass, b.inertia.mass, 1e-12) << i;
    EXPECT_LT((a.inertia.com_F - b.inertia.com_F).norm(), 1e-12) << i;
    EXPECT_LT((a.inertia.I_com_F - b.inertia.I_com_F).norm(), 1e-12) << i;
    EXPECT_EQ(a.limits.position_max, b.limits.position_max) << i;
    EXPECT_EQ(a.limits.torque_max, b.limits.torque_max) << i;
  }
  EXPECT_LT((arm.end_effectors[0].p_link_ee - back.end_effectors[0].p_link_ee).norm(), 1e-12);
  EXPECT_LT((arm.end_effectors[0].R_link_ee - back.end_effectors[0].R_link_ee).norm(), 1e-12);
  FixedBaseModel m1, m2;
  m1.arm = arm;
  m2.arm = back;
  Data d1(m1), d2(m2);
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  VectorJ q(7), dq(7), ddq(7);
  for (int j = 0; j < 7; ++j) q[j] = u(rng), dq[j] = u(rng), ddq[j] = u(rng);
  rnea(m1, d1, q, dq, ddq);
  rnea(m2, d2, q, dq, ddq);
  EXPECT_LT((d1.tau - d2.tau).norm(), 1e-9);
}

}  // namespace
}  // namespace spacehil
