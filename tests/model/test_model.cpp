// Model construction: DH conventions against a direct product of the textbook transforms,
// physical-inertia repair, and clear errors for bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>

#include "spacehil/kinematics/kinematics.hpp"
#include "spacehil/model/builtin.hpp"
#include "spacehil/model/dh.hpp"
#include "spacehil/model/error.hpp"
#include "spacehil/model/rotations.hpp"
#include "support/test_support.hpp"

using namespace spacehil;

namespace {

Eigen::Isometry3d Rz(double a) { return Eigen::Isometry3d(Eigen::AngleAxisd(a, Vector3d::UnitZ())); }
Eigen::Isometry3d Rx(double a) { return Eigen::Isometry3d(Eigen::AngleAxisd(a, Vector3d::UnitX())); }
Eigen::Isometry3d Tz(double d) { return Eigen::Isometry3d(Eigen::Translation3d(0, 0, d)); }
Eigen::Isometry3d Tx(double a) { return Eigen::Isometry3d(Eigen::Translation3d(a, 0, 0)); }

RigidBodyInertia unit_body() { return {1.0, Vector3d(0.01, 0.02, 0.03), Matrix3d::Identity() * 0.01}; }

DhArmSpec random_spec(DhConvention conv, int n) {
  DhArmSpec s;
  s.name = "random";
  s.convention = conv;
  for (int i = 0; i < n; ++i) {
    s.rows.push_back({test::uniform(-3, 3), test::uniform(-0.5, 0.5), test::uniform(-0.5, 0.5),
                      test::uniform(-3, 3)});
    s.inertias.push_back(unit_body());
  }
  return s;
}

void expect_error_containing(const std::function<void()>& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "expected ModelError containing '" << needle << "'";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(DhModel, StandardConventionMatchesTextbookProduct) {
  for (int trial = 0; trial < 50; ++trial) {
    const DhArmSpec spec = random_spec(DhConvention::Standard, 6);
    FixedBaseModel m;
    m.arm = arm_from_dh(spec);
    Data d(m);
    const VectorJ q = test::random_joint_velocities(6, 3.0);
    forward_kinematics(m, d, q);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (int i = 0; i < 6; ++i) {
      const DhRow& r = spec.rows[i];
      T = T * Rz(q[i] + r.theta_offset) * Tz(r.d) * Tx(r.a) * Rx(r.alpha);
    }
    EXPECT_LT((d.ee[0].r_ee_ine - T.translation()).norm(), 1e-13);
    EXPECT_LT((d.ee[0].R_ine_ee - T.linear()).norm(), 1e-13);
  }
}

TEST(DhModel, ModifiedConventionMatchesTextbookProduct) {
  for (int trial = 0; trial < 50; ++trial) {
    const DhArmSpec spec = random_spec(DhConvention::Modified, 7);
    FixedBaseModel m;
    m.arm = arm_from_dh(spec);
    Data d(m);
    const VectorJ q = test::random_joint_velocities(7, 3.0);
    forward_kinematics(m, d, q);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (int i = 0; i < 7; ++i) {
      const DhRow& r = spec.rows[i];
      T = T * Rx(r.alpha) * Tx(r.a) * Rz(q[i] + r.theta_offset) * Tz(r.d);
      // Modified DH: the link frame is the DH frame itself, so every link origin must agree.
      EXPECT_LT((d.r_link_ine[i] - T.translation()).norm(), 1e-13);
    }
    EXPECT_LT((d.ee[0].r_ee_ine - T.translation()).norm(), 1e-13);
  }
}

TEST(DhModel, StuerzFramesArePlausible) {
  // Reference file's check of the frame reading: link 2's CoM lies up the upper arm, link 5's
  // between elbow and wrist, link 7's between wrist and flange (arm upright, theta = 0).
  FixedBaseModel m;
  m.arm = builtin::iiwa14_paper();
  Data d(m);
  forward_kinematics(m, d, VectorJ::Zero(7));
  auto com_z = [&](int i) {
    return (d.r_link_ine[i] + d.R_ine_link[i] * m.arm.links[i].inertia.com_F).z();
  };
  EXPECT_GT(com_z(1), 0.36 + 0.1);
  EXPECT_LT(com_z(1), 0.78);
  EXPECT_GT(com_z(4), 0.78);
  EXPECT_LT(com_z(4), 1.18);
  EXPECT_GT(com_z(6), 1.18);
  EXPECT_LT(com_z(6), 1.306);
}

TEST(Inertia, PhysicalRepairIsMinimalAndOnlyWhenNeeded) {
  Matrix3d ok = Vector3d(1.0, 2.0, 2.5).asDiagonal();
  EXPECT_TRUE(make_inertia_physical(ok).isZero());
  Matrix3d bad = Vector3d(0.1, 0.2, 0.5).asDiagonal();
  const Matrix3d R = test::random_rotation();
  bad = R * bad * R.transpose();
  const Matrix3d before = bad;
  const Matrix3d change = make_inertia_physical(bad, 0.0);
  const Vector3d p = principal_moments(bad);
  EXPECT_NEAR(p[0] + p[1], p[2], 1e-12);
  EXPECT_NEAR(p[2], 0.5, 1e-12);          // largest moment untouched
  EXPECT_NEAR(p[0], 0.2, 1e-12);          // each smaller one raised by (0.5-0.3)/2
  EXPECT_NEAR(p[1], 0.3, 1e-12);
  EXPECT_NEAR((bad - before - change).norm(), 0.0, 1e-15);
}

TEST(Inertia, BuiltinIiwaRepairsAreSmallAndRecorded) {
  const Arm arm = builtin::iiwa14_paper();
  const DhArmSpec raw = builtin::iiwa14_paper_spec();
  int repaired = 0;
  for (int i = 0; i < 7; ++i) {
    const Matrix3d dI = arm.links[i].inertia.I_com_F - raw.inertias[i].I_com_F;
    EXPECT_LT(dI.norm(), 0.01 * raw.inertias[i].I_com_F.norm()) << "link " << i + 1;
    if (!dI.isZero()) ++repaired;
    EXPECT_TRUE(satisfies_triangle_inequality(arm.links[i].inertia.I_com_F));
  }
  EXPECT_GE(repaired, 1);  // link 4 is known to break A + B >= C
  int noted = 0;
  for (const auto& note : arm.notes) noted += note.find("A + B >= C") != std::string::npos;
  EXPECT_EQ(noted, repaired);
}

TEST(ModelErrors, BadInputNamesWhatIsWrong) {
  DhArmSpec s = random_spec(DhConvention::Standard, 3);
  s.rows[1].d = std::nan("");
  expect_error_containing([&] { arm_from_dh(s); }, "row 2");

  s = random_spec(DhConvention::Standard, 3);
  s.inertias.pop_back();
  expect_error_containing([&] { arm_from_dh(s); }, "link inertias");

  s = random_spec(DhConvention::Standard, 3);
  s.inertias[2].mass = -1.0;
  expect_error_containing([&] { arm_from_dh(s); }, "link 3");
  expect_error_containing([&] { arm_from_dh(s); }, "mass must be positive");

  s = random_spec(DhConvention::Standard, 3);
  s.inertias[0].I_com_F(1, 1) = -0.5;
  expect_error_containing([&] { arm_from_dh(s); }, "not positive definite");

  s = random_spec(DhConvention::Standard, 3);
  s.inertias[0].I_com_F = Vector3d(0.1, 0.1, 0.5).asDiagonal();
  expect_error_containing([&] { arm_from_dh(s); }, "triangle inequality");

  s = random_spec(DhConvention::Standard, 3);
  s.inertias[1].I_com_F(0, 2) = std::numeric_limits<double>::infinity();
  expect_error_containing([&] { arm_from_dh(s); }, "non-finite");

  s = random_spec(DhConvention::Standard, 3);
  s.limits.assign(3, JointLimits{});
  s.limits[2].position_min = 1.0;
  s.limits[2].position_max = -1.0;
  expect_error_containing([&] { arm_from_dh(s); }, "position limits");

  s = random_spec(DhConvention::Standard, 0);
  expect_error_containing([&] { arm_from_dh(s); }, "rows");

  // The controller's axis order must be a permutation of the joints.
  Arm arm = builtin::iiwa14_paper();
  arm.controller_joint_order[3] = 1;
  expect_error_containing([&] { validate(arm); }, "axis A4 reads joint 2 ('A2'), which axis A2 reads already");
  arm.controller_joint_order[3] = 7;
  expect_error_containing([&] { validate(arm); }, "axis A4 reads joint 8, which the arm does not have (1..7)");

  Satellite sat = builtin::paper_satellite();
  sat.mass = 0.0;
  expect_error_containing([&] { validate(sat); }, "satellite");
  sat = builtin::paper_satellite();
  sat.R_sat_base(0, 0) = 2.0;
  expect_error_containing([&] { validate(sat); }, "rotation");
}
