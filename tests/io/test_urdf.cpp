// URDF import: the public iiwa14 URDF against the paper's DH model, an independent URDF forward
// kinematics, a hand-computed two-link arm, and the error cases.
#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <numbers>
#include <regex>
#include <sstream>

#include "spacehil/io/robots.hpp"
#include "spacehil/io/urdf.hpp"
#include "spacehil/kinematics/kinematics.hpp"
#include "spacehil/model/builtin.hpp"
#include "spacehil/model/error.hpp"
#include "spacehil/model/rotations.hpp"
#include "support/test_support.hpp"

namespace spacehil {
namespace {

using io::arm_from_urdf_file;
using io::arm_from_urdf_string;
using test::test_data_path;

const std::string kIiwaFile = test_data_path("lbr_iiwa14.urdf");

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Arm iiwa_from_file() { return arm_from_urdf_file(kIiwaFile, "link_0", "link_ee"); }

// ---- Independent URDF forward kinematics on urdfdom's own model (no spacehil conversion) ----
Eigen::Isometry3d iso(const urdf::Pose& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() =
      Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).toRotationMatrix();
  T.translation() = Vector3d(p.position.x, p.position.y, p.position.z);
  return T;
}

void urdf_fk(const urdf::Link& link, const Eigen::Isometry3d& T_link,
             const std::map<std::string, double>& q, std::map<std::string, Eigen::Isometry3d>& out) {
  out[link.name] = T_link;
  for (const auto& j : link.child_joints) {
    Eigen::Isometry3d T = T_link * iso(j->parent_to_joint_origin_transform);
    if (j->type == urdf::Joint::REVOLUTE || j->type == urdf::Joint::CONTINUOUS) {
      const Vector3d a = Vector3d(j->axis.x, j->axis.y, j->axis.z).normalized();
      T = T * Eigen::AngleAxisd(q.at(j->name), a);
    }
    for (const auto& c : link.child_links)
      if (c->name == j->child_link_name) urdf_fk(*c, T, q, out);
  }
}

// ---- The iiwa14 URDF against the paper's DH model ----

TEST(Urdf, Iiwa14FlangeMatchesPaperDhWithKukaJointSigns) {
  const Arm urdf_arm = iiwa_from_file();
  ASSERT_EQ(urdf_arm.n, 7);
  const FixedBaseModel mu{urdf_arm};
  const FixedBaseModel md{builtin::iiwa14_paper()};
  Data du(mu), dd(md);
  VectorJ S(7);
  S << 1, -1, 1, -1, 1, -1, 1;
  const Matrix3d Rz180 = rot_z(std::numbers::pi);
  double max_pos = 0.0, max_rot = 0.0, min_pos_unsigned = 1e9;
  for (int k = 0; k < 200; ++k) {
    const VectorJ q = test::random_joints(urdf_arm);
    forward_kinematics(mu, du, q);
    forward_kinematics(md, dd, VectorJ(S.cwiseProduct(q)));
    max_pos = std::max(max_pos, (du.ee[0].r_ee_ine - dd.ee[0].r_ee_ine).norm());
    max_rot = std::max(max_rot, (du.ee[0].R_ine_ee - dd.ee[0].R_ine_ee * Rz180).norm());
    // Without the sign map the two models disagree: the comparison can fail.
    forward_kinematics(md, dd, q);
    min_pos_unsigned = std::min(min_pos_unsigned, (du.ee[0].r_ee_ine - dd.ee[0].r_ee_ine).norm());
  }
  std::cout << "[ iiwa14 URDF vs DH ] max flange position error " << max_pos
            << " m, max |R_urdf - R_dh Rz(180)|_F " << max_rot << "\n";
  EXPECT_LT(max_pos, 1e-12);
  EXPECT_LT(max_rot, 1e-12);
  EXPECT_GT(min_pos_unsigned, 1e-3);

  // And the flange frame is not the DH flange frame itself.
  forward_kinematics(mu, du, VectorJ::Zero(7));
  forward_kinematics(md, dd, VectorJ::Zero(7));
  EXPECT_GT((du.ee[0].R_ine_ee - dd.ee[0].R_ine_ee).norm(), 1.0);
  EXPECT_NEAR(du.ee[0].r_ee_ine.z(), 0.36 + 0.42 + 0.40 + 0.126, 1e-12);
}

TEST(Urdf, Iiwa14AgreesWithIndependentUrdfKinematicsAndInertials) {
  const Arm arm = iiwa_from_file();
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(kIiwaFile);
  ASSERT_TRUE(model);
  const FixedBaseModel fb{arm};
  Data d(fb);
  double max_frame = 0.0, max_com = 0.0, max_I = 0.0, max_axis = 0.0;
  for (int k = 0; k < 100; ++k) {
    const VectorJ q = test::random_joints(arm);
    std::map<std::string, double> qm;
    for (int i = 0; i < arm.n; ++i) qm[arm.links[i].joint_name] = q[i];
    std::map<std::string, Eigen::Isometry3d> T;
    urdf_fk(*model->getLink("link_0"), Eigen::Isometry3d::Identity(), qm, T);
    forward_kinematics(fb, d, q);
    const Eigen::Isometry3d& Tee = T.at("link_ee");
    max_frame = std::max(max_frame, (d.ee[0].r_ee_ine - Tee.translation()).norm());
    max_frame = std::max(max_frame, (d.ee[0].R_ine_ee - Tee.linear()).norm());
    for (int i = 0; i < arm.n; ++i) {
      const Link& L = arm.links[i];
      const Eigen::Isometry3d& Tc = T.at(L.name);
      const urdf::Joint& j = *model->getJoint(L.joint_name);
      const Vector3d axis_w = Tc.linear() * Vector3d(j.axis.x, j.axis.y, j.axis.z);
      max_axis = std::max(max_axis, (d.R_ine_link[i].col(2) - axis_w).norm());
      max_axis = std::max(max_axis, (d.r_link_ine[i] - Tc.translation()).norm());
      const urdf::Inertial& in = *model->getLink(L.name)->inertial;
      const Eigen::Isometry3d Ti = Tc * iso(in.origin);
      Matrix3d I;
      I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      const Vector3d com_ours = d.R_ine_link[i] * L.inertia.com_F + d.r_link_ine[i];
      const Matrix3d I_ours = d.R_ine_link[i] * L.inertia.I_com_F * d.R_ine_link[i].transpose();
      max_com = std::max(max_com, (com_ours - Ti.translation()).norm());
      max_I = std::max(max_I, (I_ours - Ti.linear() * I * Ti.linear().transpose()).norm());
      EXPECT_EQ(L.inertia.mass, in.mass);
    }
  }
  std::cout << "[ iiwa14 URDF vs urdfdom FK ] ee " << max_frame << ", joint axes/origins "
            << max_axis << ", CoM " << max_com << " m, inertia " << max_I << " kg m^2\n";
  EXPECT_LT(max_frame, 1e-12);
  EXPECT_LT(max_axis, 1e-12);
  EXPECT_LT(max_com, 1e-12);
  EXPECT_LT(max_I, 1e-15);
}

TEST(Urdf, Iiwa14NamesLimitsAndSigns) {
  const Arm arm = iiwa_from_file();
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(arm.links[i].name, "link_" + std::to_string(i + 1));
    EXPECT_EQ(arm.links[i].joint_name, "A" + std::to_string(i + 1));
    EXPECT_EQ(arm.controller_joint_sign[i], 1.0);
    EXPECT_EQ(arm.links[i].limits.torque_max, 200.0);
  }
  // Facts of the file: A1 +-170 deg at 85 deg/s, A4 +-120 deg at 75 deg/s, A7 +-175 deg.
  constexpr double deg = std::numbers::pi / 180.0;
  EXPECT_NEAR(arm.links[0].limits.position_max, 170 * deg, 1e-12);
  EXPECT_NEAR(arm.links[0].limits.velocity_max, 85 * deg, 1e-12);
  EXPECT_NEAR(arm.links[3].limits.position_min, -120 * deg, 1e-12);
  EXPECT_NEAR(arm.links[3].limits.velocity_max, 75 * deg, 1e-12);
  EXPECT_NEAR(arm.links[6].limits.position_max, 175 * deg, 1e-12);
}

TEST(Urdf, Iiwa14MassesEqualTheFile) {
  const std::string text = read_text(kIiwaFile);
  ASSERT_FALSE(text.empty());
  // Independent parse: <link name="X"> ... <mass value="M"/> within the same link element.
  const std::regex re(R"re(<link name="([^"]+)">((?:(?!</link>)[\s\S])*?)<mass value="([^"]+)")re");
  std::map<std::string, double> mass;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator();
       ++it)
    mass[(*it)[1]] = std::stod((*it)[3]);
  ASSERT_EQ(mass.size(), 8u);  // link_0 .. link_7
  const Arm arm = io::iiwa14_urdf();
  double total = 0.0;
  for (int i = 0; i < arm.n; ++i) {
    EXPECT_EQ(arm.links[i].inertia.mass, mass.at(arm.links[i].name)) << arm.links[i].name;
    total += arm.links[i].inertia.mass;
  }
  double total_file = 0.0;
  for (const auto& [name, m] : mass)
    if (name != "link_0") total_file += m;
  EXPECT_NEAR(total, total_file, 1e-12);
  EXPECT_NEAR(total, 22.849622, 1e-9);  // hand sum of link_1..link_7 in the file
  EXPECT_EQ(mass.at("link_0"), 7.050378);  // the static base, not part of the arm
}

TEST(Urdf, EmbeddedBuiltinEqualsTheFile) {
  EXPECT_EQ(std::string(io::iiwa14_urdf_text()), read_text(kIiwaFile));
  const Arm a = io::iiwa14_urdf();
  const Arm b = iiwa_from_file();
  const Arm c = io::robot_by_name("iiwa14_urdf");
  ASSERT_EQ(a.n, b.n);
  ASSERT_EQ(c.n, b.n);
  for (int i = 0; i < a.n; ++i) {
    for (const Arm* x : {&a, &c}) {
      const Link &la = x->links[i], &lb = b.links[i];
      EXPECT_EQ(la.name, lb.name);
      EXPECT_EQ(la.joint_name, lb.joint_name);
      EXPECT_EQ(la.R_parent_link, lb.R_parent_link);
      EXPECT_EQ(la.p_parent_link, lb.p_parent_link);
      EXPECT_EQ(la.inertia.mass, lb.inertia.mass);
      EXPECT_EQ(la.inertia.com_F, lb.inertia.com_F);
      EXPECT_EQ(la.inertia.I_com_F, lb.inertia.I_com_F);
      EXPECT_EQ(la.limits.position_min, lb.limits.position_min);
      EXPECT_EQ(la.limits.position_max, lb.limits.position_max);
      EXPECT_EQ(la.limits.velocity_max, lb.limits.velocity_max);
      EXPECT_EQ(la.limits.torque_max, lb.limits.torque_max);
      EXPECT_EQ(x->controller_joint_sign[i], b.controller_joint_sign[i]);
    }
  }
  EXPECT_EQ(a.end_effectors[0].R_link_ee, b.end_effectors[0].R_link_ee);
  EXPECT_EQ(a.end_effectors[0].p_link_ee, b.end_effectors[0].p_link_ee);
  const auto names = io::robot_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "iiwa14_urdf"), names.end());
  for (const auto& note : a.notes) std::cout << "[ iiwa14_urdf note ] " << note << "\n";
}

// ---- Hand-written two-link arm: fixed joint in the middle, tilted second axis ----

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size()))
    s.replace(p, from.size(), to);
  return s;
}

const char* kTwoLink = R"(<?xml version="1.0"?>
<robot name="hand">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/>
    <axis xyz="{A1}"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/>
  </joint>
  <link name="l1">
    <inertial><origin xyz="0.1 0 0" rpy="0 0 0"/><mass value="1.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.025"/></inertial>
  </link>
  <joint name="f1" type="fixed">
    <parent link="l1"/><child link="mid"/>
    <origin xyz="0.3 0 0" rpy="0 0 1.5707963267948966"/>
  </joint>
  <link name="mid">
    <inertial><origin xyz="0 0 0.05" rpy="0.3 0 0"/><mass value="2.0"/>
      <inertia ixx="0.03" ixy="0.001" ixz="0" iyy="0.04" iyz="0" izz="0.05"/></inertial>
  </link>
  <joint name="j2" type="{J2TYPE}">
    <parent link="mid"/><child link="l2"/>
    <origin xyz="0 0.2 0" rpy="0.1 0.2 0.3"/>
    <axis xyz="0 1 1"/>
    <limit lower="-2" upper="2" effort="5" velocity="3"/>
  </joint>
  <link name="l2">
    <inertial><origin xyz="0.05 0.02 -0.01" rpy="0 0.4 0"/><mass value="{M2}"/>
      <inertia ixx="{IXX2}" ixy="0" ixz="0" iyy="0.006" iyz="0" izz="0.007"/></inertial>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="l2"/><child link="tool"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tool">{TOOL_INERTIAL}</link>
</robot>
)";

std::string two_link(std::map<std::string, std::string> subst = {}) {
  const std::map<std::string, std::string> defaults = {
      {"{A1}", "0 0 1"}, {"{J2TYPE}", "revolute"}, {"{M2}", "0.8"}, {"{IXX2}", "0.005"},
      {"{TOOL_INERTIAL}", ""}};
  std::string s = kTwoLink;
  for (const auto& [k, v] : defaults) s = replace_all(s, k, subst.count(k) ? subst.at(k) : v);
  return s;
}

Matrix3d rpy(double r, double p, double y) { return rot_z(y) * rot_y(p) * rot_x(r); }
Matrix3d about(const Vector3d& axis, double q) {
  return Eigen::AngleAxisd(q, axis.normalized()).toRotationMatrix();
}
// Inertia about point o of a body with CoM c: parallel-axis shift by d = c - o.
Matrix3d shift(double m, const Vector3d& d) {
  return m * (d.squaredNorm() * Matrix3d::Identity() - d * d.transpose());
}

TEST(Urdf, TwoLinkForwardKinematicsByHand) {
  for (const double s1 : {1.0, -1.0}) {  // joint 1 axis +z, then -z
    const Arm arm = arm_from_urdf_string(two_link({{"{A1}", s1 > 0 ? "0 0 1" : "0 0 -1"}}),
                                         "base", "tool", "two_link.urdf");
    ASSERT_EQ(arm.n, 2);
    EXPECT_EQ(arm.links[0].name, "l1");
    EXPECT_EQ(arm.links[1].name, "l2");
    EXPECT_EQ(arm.links[1].joint_name, "j2");
    const FixedBaseModel fb{arm};
    Data d(fb);
    const Vector3d a2 = Vector3d(0, 1, 1).normalized();
    double max_err = 0.0;
    for (int k = 0; k < 50; ++k) {
      const double q1 = test::uniform(-3, 3), q2 = test::uniform(-2, 2);
      VectorJ q(2);
      q << q1, q2;
      forward_kinematics(fb, d, q);
      // By hand: base -> j1 -> l1 -> f1 -> mid -> j2 -> l2 -> tool.
      const Matrix3d R1 = rot_z(s1 * q1);
      const Vector3d p1(0, 0, 0.5);
      const Matrix3d Rmid = R1 * rot_z(std::numbers::pi / 2);
      const Vector3d pmid = p1 + R1 * Vector3d(0.3, 0, 0);
      const Matrix3d R2 = Rmid * rpy(0.1, 0.2, 0.3) * about(a2, q2);
      const Vector3d p2 = pmid + Rmid * Vector3d(0, 0.2, 0);
      const Vector3d ptool = p2 + R2 * Vector3d(0.1, 0, 0);
      max_err = std::max(max_err, (d.ee[0].r_ee_ine - ptool).norm());
      max_err = std::max(max_err, (d.ee[0].R_ine_ee - R2).norm());
      // Joint axes in the world and joint origins.
      max_err = std::max(max_err, (d.R_ine_link[0].col(2) - Vector3d(0, 0, s1)).norm());
      max_err = std::max(max_err, (d.R_ine_link[1].col(2) - R2 * a2).norm());
      max_err = std::max(max_err, (d.r_link_ine[1] - p2).norm());
      // Link 2's mass properties in the world (its frame is not the URDF frame: tilted axis).
      const Matrix3d Ri2 = R2 * rot_y(0.4);
      const Vector3d c2 = p2 + R2 * Vector3d(0.05, 0.02, -0.01);
      const Matrix3d I2 = Ri2 * Vector3d(0.005, 0.006, 0.007).asDiagonal() * Ri2.transpose();
      const Link& L2 = arm.links[1];
      max_err = std::max(max_err, (d.R_ine_link[1] * L2.inertia.com_F + d.r_link_ine[1] - c2).norm());
      max_err = std::max(
          max_err, (d.R_ine_link[1] * L2.inertia.I_com_F * d.R_ine_link[1].transpose() - I2).norm());
    }
    std::cout << "[ two-link, axis 1 = " << s1 << " z ] max error " << max_err << "\n";
    EXPECT_LT(max_err, 1e-14);

    // Link 1 = l1 + mid merged, in l1's frame (axis +z: L_1 = l1; axis -z: L_1 = l1 * Rx(180)).
    const Matrix3d R_L1_l1 = s1 > 0 ? Matrix3d::Identity() : rot_x(std::numbers::pi);
    const Vector3d c_l1(0.1, 0, 0);
    const Matrix3d I_l1 = Vector3d(0.01, 0.02, 0.025).asDiagonal();
    const Matrix3d R_l1_mid_i = rot_z(std::numbers::pi / 2) * rot_x(0.3);
    const Vector3d c_mid = Vector3d(0.3, 0, 0) + rot_z(std::numbers::pi / 2) * Vector3d(0, 0, 0.05);
    Matrix3d I_mid;
    I_mid << 0.03, 0.001, 0, 0.001, 0.04, 0, 0, 0, 0.05;
    const double m = 3.0;
    const Vector3d c = (1.0 * c_l1 + 2.0 * c_mid) / m;
    EXPECT_NEAR((c - Vector3d(0.7 / 3, 0, 0.1 / 3)).norm(), 0.0, 1e-15);
    const Matrix3d I = I_l1 + shift(1.0, c_l1 - c) + R_l1_mid_i * I_mid * R_l1_mid_i.transpose() +
                       shift(2.0, c_mid - c);
    const RigidBodyInertia& b1 = arm.links[0].inertia;
    EXPECT_DOUBLE_EQ(b1.mass, m);
    EXPECT_LT((b1.com_F - R_L1_l1 * c).norm(), 1e-15);
    EXPECT_LT((b1.I_com_F - R_L1_l1 * I * R_L1_l1.transpose()).norm(), 1e-15);
    // Limits.
    EXPECT_EQ(arm.links[0].limits.position_min, -3.0);
    EXPECT_EQ(arm.links[0].limits.position_max, 3.0);
    EXPECT_EQ(arm.links[0].limits.velocity_max, 2.0);
    EXPECT_EQ(arm.links[0].limits.torque_max, 10.0);
    EXPECT_EQ(arm.links[1].limits.velocity_max, 3.0);
  }
}

TEST(Urdf, FixedLinksAfterTheLastJointMergeAndContinuousIsUnlimited) {
  const Arm arm = arm_from_urdf_string(
      two_link({{"{J2TYPE}", "continuous"},
                {"{TOOL_INERTIAL}",
                 R"(<inertial><mass value="0.5"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>)"}}),
      "base", "tool");
  EXPECT_DOUBLE_EQ(arm.links[1].inertia.mass, 1.3);
  EXPECT_TRUE(std::isinf(arm.links[1].limits.position_min));
  EXPECT_TRUE(std::isinf(arm.links[1].limits.position_max));
  EXPECT_EQ(arm.links[1].limits.velocity_max, 3.0);
  // CoM of l2 + tool in the world at q = 0 is the mass-weighted mean.
  const FixedBaseModel fb{arm};
  Data d(fb);
  forward_kinematics(fb, d, VectorJ::Zero(2));
  const Vector3d com = d.R_ine_link[1] * arm.links[1].inertia.com_F + d.r_link_ine[1];
  const Matrix3d R2 = rot_z(std::numbers::pi / 2) * rpy(0.1, 0.2, 0.3);
  const Vector3d p2 = Vector3d(0, 0, 0.5) + Vector3d(0.3, 0, 0) +
                      rot_z(std::numbers::pi / 2) * Vector3d(0, 0.2, 0);
  const Vector3d expected =
      (0.8 * (p2 + R2 * Vector3d(0.05, 0.02, -0.01)) + 0.5 * (p2 + R2 * Vector3d(0.1, 0, 0))) / 1.3;
  EXPECT_LT((com - expected).norm(), 1e-15);
}

TEST(Urdf, SubChainAndBaseOffset) {
  // Chain from l1 to l2: one joint; its placement includes the fixed joint f1 before it.
  const Arm arm = arm_from_urdf_string(two_link(), "l1", "l2");
  ASSERT_EQ(arm.n, 1);
  EXPECT_EQ(arm.links[0].joint_name, "j2");
  const Matrix3d R = rot_z(std::numbers::pi / 2) * rpy(0.1, 0.2, 0.3);
  EXPECT_LT((arm.links[0].R_parent_link.col(2) - R * Vector3d(0, 1, 1).normalized()).norm(), 1e-15);
  EXPECT_LT((arm.links[0].p_parent_link - Vector3d(0.3, 0, 0) -
             rot_z(std::numbers::pi / 2) * Vector3d(0, 0.2, 0))
                .norm(),
            1e-15);
  // The tip frame l2 is L_1 rotated back from the axis alignment.
  EXPECT_LT((arm.links[0].R_parent_link * arm.end_effectors[0].R_link_ee - R).norm(), 1e-15);
}

// ---- Error cases ----

// Expects a ModelError whose message contains every string of `needles`.
void expect_model_error(const std::function<void()>& f, const std::vector<std::string>& needles) {
  try {
    f();
    ADD_FAILURE() << "no ModelError thrown (expected one mentioning '" << needles.front() << "')";
  } catch (const ModelError& e) {
    const std::string msg = e.what();
    for (const auto& n : needles)
      EXPECT_NE(msg.find(n), std::string::npos) << "message '" << msg << "' lacks '" << n << "'";
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
  }
}

TEST(UrdfErrors, MalformedXml) {
  expect_model_error([] { arm_from_urdf_string("<robot name='r'><link name='a'>", "a", "b", "broken.urdf"); },
                     {"broken.urdf", "malformed"});
  expect_model_error([] { arm_from_urdf_string("not xml at all", "a", "b", "junk.urdf"); },
                     {"junk.urdf"});
}

TEST(UrdfErrors, MissingFile) {
  expect_model_error([] { arm_from_urdf_file("/nonexistent/dir/robot.urdf", "a", "b"); },
                     {"/nonexistent/dir/robot.urdf"});
}

TEST(UrdfErrors, UnknownLinksAndNoChain) {
  expect_model_error([] { arm_from_urdf_string(two_link(), "base", "nope_tip", "t.urdf"); },
                     {"t.urdf", "nope_tip", "not found"});
  expect_model_error([] { arm_from_urdf_string(two_link(), "nope_base", "tool", "t.urdf"); },
                     {"nope_base", "not found"});
  expect_model_error([] { arm_from_urdf_string(two_link(), "tool", "base", "t.urdf"); },
                     {"no chain", "tool", "base"});
  expect_model_error([] { arm_from_urdf_string(two_link(), "l2", "tool", "t.urdf"); },
                     {"no revolute"});
}

TEST(UrdfErrors, UnsupportedJointTypes) {
  for (const std::string type : {"prismatic", "floating", "planar"})
    expect_model_error(
        [&] { arm_from_urdf_string(two_link({{"{J2TYPE}", type}}), "base", "tool", "t.urdf"); },
        {"t.urdf", "'j2'", type});
}

TEST(UrdfErrors, BadMassProperties) {
  expect_model_error([] { arm_from_urdf_string(two_link({{"{M2}", "-1"}}), "base", "tool", "m.urdf"); },
                     {"m.urdf", "'l2'", "mass"});
  expect_model_error([] { arm_from_urdf_string(two_link({{"{M2}", "0"}}), "base", "tool", "m.urdf"); },
                     {"'l2'", "mass"});
  expect_model_error(
      [] { arm_from_urdf_string(two_link({{"{IXX2}", "nan"}}), "base", "tool", "n.urdf"); },
      {"n.urdf", "l2"});
  expect_model_error(
      [] { arm_from_urdf_string(two_link({{"{IXX2}", "-0.005"}}), "base", "tool", "p.urdf"); },
      {"p.urdf", "'l2'", "positive definite"});
  // Positive definite but not a physical body (A + B < C): rejected unless asked to fix it.
  const std::string thin = two_link({{"{IXX2}", "0.0005"}});
  expect_model_error([&] { arm_from_urdf_string(thin, "base", "tool", "tri.urdf"); },
                     {"tri.urdf", "l2", "triangle"});
  io::UrdfOptions fix;
  fix.make_inertia_physical = true;
  const Arm arm = arm_from_urdf_string(thin, "base", "tool", "tri.urdf", fix);
  EXPECT_TRUE(satisfies_triangle_inequality(arm.links[1].inertia.I_com_F, 1e-12));
  bool noted = false;
  for (const auto& n : arm.notes) noted = noted || n.find("'l2'") != std::string::npos;
  EXPECT_TRUE(noted);
}

TEST(UrdfErrors, BadAxisAndLimits) {
  expect_model_error(
      [] { arm_from_urdf_string(two_link({{"{A1}", "0 0 0"}}), "base", "tool", "a.urdf"); },
      {"'j1'", "axis"});
  std::string s = replace_all(two_link(), R"(lower="-3" upper="3")", R"(lower="3" upper="-3")");
  expect_model_error([&] { arm_from_urdf_string(s, "base", "tool", "l.urdf"); },
                     {"'j1'", "limit"});
}

}  // namespace
}  // namespace spacehil
