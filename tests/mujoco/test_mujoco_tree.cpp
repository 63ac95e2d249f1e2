// Kinematic trees (several arms, appendages, a prismatic joint) against MuJoCo 2.2.2:
// - the free-floating systems of the shipped URDFs, exported by our MJCF writer: every end
//   effector's frame and Jacobians, H2, H3, J_d, M, bias, FD and ID;
// - the same URDFs loaded by MuJoCo's own URDF importer (an independent parser: its fixed-joint
//   links stay separate bodies), fixed base in gravity: M, bias, ID and every end-effector
//   frame and forward dynamics, joints matched by name;
// - a payload on an end effector against the same body written into MuJoCo's model.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "spacehil/dynamics/momentum.hpp"
#include "spacehil/dynamics/rigid_body_dynamics.hpp"
#include "spacehil/io/urdf.hpp"
#include "spacehil/kinematics/kinematics.hpp"
#include "spacehil/model/error.hpp"
#include "spacehil/model/rotations.hpp"
#include "spacehil/mujoco/mjcf.hpp"
#include "spacehil/mujoco/mujoco_model.hpp"
#include "support/test_support.hpp"

namespace spacehil {
namespace {

using mujoco::Matrix6V;
using mujoco::MujocoModel;
using test::rel_error;

constexpr double kTol = 1e-9;

std::filesystem::path repo_root() {
  std::filesystem::path root(__FILE__);
  if (root.is_relative()) root = std::filesystem::current_path() / root;
  return root.parent_path().parent_path().parent_path();
}

std::string robot_file(const std::string& name) {
  return (repo_root() / "scenarios/robots" / name).string();
}

SystemModel system_from(const std::string& urdf, const Vector3d& gravity) {
  const io::UrdfSystem s = io::system_from_urdf_file(robot_file(urdf));
  SystemModel m;
  m.satellite = s.satellite;
  m.arm = s.arm;
  m.gravity_ine = gravity;
  return m;
}

Eigen::MatrixXd dense(const auto& m) { return Eigen::MatrixXd(m); }

double worst = 0.0;
void expect_close(const std::string& what, const Eigen::MatrixXd& ours, const Eigen::MatrixXd& mj) {
  ASSERT_EQ(ours.rows(), mj.rows()) << what;
  ASSERT_EQ(ours.cols(), mj.cols()) << what;
  const double e = rel_error(ours, mj);
  worst = std::max(worst, e);
  EXPECT_LT(e, kTol) << what << "\nours:\n" << ours << "\nMuJoCo:\n" << mj;
}

TEST(UrdfTree, TwoArmServicerStructure) {
  const io::UrdfSystem s = io::system_from_urdf_file(robot_file("two_arm_servicer.urdf"));
  const Arm& arm = s.arm;
  ASSERT_EQ(arm.n, 17);  // 2 x 7 arm joints + solar array drive + antenna azimuth/elevation
  // None named: every leaf below a moving joint, in link order.
  ASSERT_EQ(arm.n_ee, 4);
  EXPECT_EQ(arm.end_effectors[0].name, "left_tcp");
  EXPECT_EQ(arm.end_effectors[1].name, "right_tcp");
  EXPECT_EQ(arm.end_effectors[2].name, "solar_array");
  EXPECT_EQ(arm.end_effectors[3].name, "antenna_dish");
  EXPECT_EQ(arm.links[7].parent, -1);  // the right arm starts on the bus
  EXPECT_FALSE(arm.is_serial());
  // Spacecraft = bus + camera + two arm bases (fixed joints), 600 + 2 + 5 + 5 kg.
  EXPECT_DOUBLE_EQ(s.satellite.mass, 612.0);
  // Last link of each arm: link_7 (0.3 kg) + tool (1.2 kg, fixed joint).
  EXPECT_DOUBLE_EQ(arm.links[6].inertia.mass, 1.5);
  bool camera_kept = false;
  for (const NamedFrame& f : arm.frames) camera_kept |= f.name == "camera" && f.link == -1;
  EXPECT_TRUE(camera_kept);
}

TEST(UrdfTree, Errors) {
  const std::string head = "<robot name=\"r\"><link name=\"root\"><inertial><mass value=\"10\"/>"
                           "<inertia ixx=\"1\" iyy=\"1\" izz=\"1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/>"
                           "</inertial></link>";
  const std::string body = "<link name=\"b\"><inertial><mass value=\"1\"/><inertia ixx=\"0.1\" "
                           "iyy=\"0.1\" izz=\"0.1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>";
  auto msg = [](const std::string& xml, io::UrdfTreeOptions o = {}) {
    try {
      io::system_from_urdf_string(xml, "t.urdf", o);
    } catch (const ModelError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(msg(head + body +
                "<joint name=\"j\" type=\"floating\"><parent link=\"root\"/><child link=\"b\"/>"
                "</joint></robot>")
                .find("joint 'j' is floating; only revolute, continuous, prismatic and fixed"),
            std::string::npos);
  EXPECT_NE(msg(head + body +
                "<joint name=\"j\" type=\"prismatic\"><parent link=\"root\"/><child link=\"b\"/>"
                "<limit lower=\"1\" upper=\"0\" velocity=\"1\" effort=\"1\"/></joint></robot>")
                .find("joint 'j': lower limit 1 must be below upper limit 0"),
            std::string::npos);
  io::UrdfTreeOptions o;
  o.end_effectors = {"nope"};
  EXPECT_NE(msg(head + body +
                    "<joint name=\"j\" type=\"continuous\"><parent link=\"root\"/><child "
                    "link=\"b\"/></joint></robot>",
                o)
                .find("end effector 'nope' names no link"),
            std::string::npos);
  o.end_effectors = {"root"};
  EXPECT_NE(msg(head + body +
                    "<joint name=\"j\" type=\"continuous\"><parent link=\"root\"/><child "
                    "link=\"b\"/></joint></robot>",
                o)
                .find("'root' is fixed to the spacecraft"),
            std::string::npos);
  EXPECT_NE(msg("<robot name=\"r\"><link name=\"root\"/>" + body +
                "<joint name=\"j\" type=\"continuous\"><parent link=\"root\"/><child link=\"b\"/>"
                "</joint></robot>")
                .find("root link 'root' is the spacecraft and needs an <inertial>"),
            std::string::npos);
  EXPECT_NE(msg(head + "<link name=\"b\"/><joint name=\"j\" type=\"continuous\"><parent "
                       "link=\"root\"/><child link=\"b\"/></joint></robot>")
                .find("link 'b' (moved by joint 'j', with the links fixed to it) has no mass"),
            std::string::npos);
  // A loop: root -> b -> c -> b.
  const std::string link_c = "<link name=\"c\"><inertial><mass value=\"1\"/><inertia ixx=\"0.1\" "
                             "iyy=\"0.1\" izz=\"0.1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>";
  const std::string loop = msg(head + body + link_c +
                               "<joint name=\"j1\" type=\"continuous\"><parent link=\"root\"/><child "
                               "link=\"b\"/></joint><joint name=\"j2\" type=\"continuous\"><parent "
                               "link=\"b\"/><child link=\"c\"/></joint><joint name=\"j3\" "
                               "type=\"continuous\"><parent link=\"c\"/><child link=\"b\"/></joint></robot>");
  EXPECT_NE(loop.find("URDF 't.urdf': a loop in the tree: link 'b' is reached twice"),
            std::string::npos)
      << loop;
}

class FloatingTree : public ::testing::TestWithParam<std::string> {};

// Our algorithms on the tree against MuJoCo on our MJCF export of it.
TEST_P(FloatingTree, AgreesWithMujocoOnOurMjcf) {
  const SystemModel model = system_from(GetParam(), Vector3d(0.3, -0.2, -1.5));
  const int n = model.arm.n, nv = model.nv();
  MujocoModel mj(model);
  const mujoco::MjcfNames names = mujoco::mjcf_names(model);
  Data data(model);
  worst = 0.0;
  for (int s = 0; s < 60; ++s) {
    const SatellitePose pose = test::random_pose(1.0);
    const VectorJ theta = test::random_joints(model.arm);
    const VectorV q_v = test::random_vector_v(nv, 0.5);
    const VectorV Q = test::random_vector_v(nv, 10.0);
    const VectorV dq_v = test::random_vector_v(nv, 1.0);
    mj.clear_inputs();
    mj.set_state(pose, theta, q_v);
    mj.set_generalized_force(Q);
    mj.forward();
    MatrixVV M_mj;
    mj.mass_matrix(M_mj);
    const VectorV bias_mj = mj.bias_force();
    const VectorV qdd_mj = mj.acceleration();

    crba(model, data, pose, theta);
    expect_close("M", dense(data.M), dense(M_mj));
    nonlinear_effects(model, data, pose, theta, q_v);
    expect_close("C q_v + G", dense(data.nle), dense(bias_mj));
    compute_model_plant(model, data, pose, theta);
    expect_close("H2", dense(data.H2), dense(M_mj.topLeftCorner<6, 6>()));
    expect_close("H3", dense(data.H3), dense(M_mj.topRightCorner(6, n)));
    const Matrix6d M_s = M_mj.topLeftCorner<6, 6>();
    for (int k = 0; k < model.arm.n_ee; ++k) {
      const int site = mj.id(mjOBJ_SITE, names.ee_sites[static_cast<std::size_t>(k)]);
      Matrix6V J_mj;
      mj.site_jacobian(site, J_mj);
      Matrix3d R_mj;
      Vector3d r_mj;
      mj.site_pose(site, R_mj, r_mj);
      const std::string e = " of end effector " + model.arm.end_effectors[k].name;
      expect_close("r_ee" + e, dense(data.ee[k].r_ee_ine), dense(r_mj));
      expect_close("R_ee" + e, dense(data.ee[k].R_ine_ee), dense(R_mj));
      expect_close("J_s" + e, dense(data.ee[k].J_s), dense(J_mj.leftCols<6>()));
      expect_close("J_m" + e, dense(data.ee[k].J_m), dense(J_mj.rightCols(n)));
      const Eigen::MatrixXd J_d_mj =
          J_mj.rightCols(n) - J_mj.leftCols<6>() * M_s.llt().solve(M_mj.topRightCorner(6, n));
      expect_close("J_d" + e, dense(data.ee[k].J_d), J_d_mj);
    }
    forward_dynamics(model, data, pose, theta, q_v, Q);
    expect_close("forward dynamics", dense(data.qdd), dense(qdd_mj));
    mj.set_acceleration(dq_v);
    mj.inverse();
    rnea(model, data, pose, theta, q_v, dq_v);
    expect_close("inverse dynamics", dense(data.tau), dense(mj.inverse_force()));
  }
  std::printf("[tree vs MuJoCo] %s: %d joints, %d end effectors, worst relative error %.3e\n",
              GetParam().c_str(), n, model.arm.n_ee, worst);
}

INSTANTIATE_TEST_SUITE_P(Urdfs, FloatingTree,
                         ::testing::Values("two_arm_servicer.urdf", "large_spacecraft.urdf"),
                         [](const auto& info) {
                           return info.param == "two_arm_servicer.urdf" ? std::string("TwoArms")
                                                                        : std::string("LongArm");
                         });

// MuJoCo's own URDF importer reads the same file (fixed-joint links kept as separate bodies,
// joint axes as written): the spacecraft is fixed to the world, gravity on.
class UrdfImport : public ::testing::TestWithParam<std::string> {};

// The shipped URDF with MuJoCo's extension element: keep every static body (no fusing) and
// ignore visuals.
std::string urdf_for_mujoco(const std::string& name) {
  std::ifstream in(robot_file(name));
  std::stringstream ss;
  ss << in.rdbuf();
  std::string xml = ss.str();
  const std::size_t at = xml.find('>', xml.find("<robot")) + 1;
  xml.insert(at, "<mujoco><compiler fusestatic=\"false\" discardvisual=\"true\" "
                 "balanceinertia=\"false\" boundmass=\"0\" boundinertia=\"0\"/></mujoco>");
  return xml;
}

TEST_P(UrdfImport, FixedBaseAgreesWithMujocosUrdfParser) {
  const std::string xml = urdf_for_mujoco(GetParam());
  const std::filesystem::path tmp =
      std::filesystem::temp_directory_path() / ("spacehil_tree_" + GetParam());
  std::ofstream(tmp) << xml;
  char err[1000] = "";
  mjModel* m = mj_loadXML(tmp.c_str(), nullptr, err, sizeof err);
  std::filesystem::remove(tmp);
  ASSERT_NE(m, nullptr) << err;
  mjData* d = mj_makeData(m);
  m->opt.gravity[0] = 0.0;
  m->opt.gravity[1] = 0.0;
  m->opt.gravity[2] = -9.80665;

  const io::UrdfSystem sys = io::system_from_urdf_file(robot_file(GetParam()));
  FixedBaseModel model;
  model.arm = sys.arm;
  const int n = model.arm.n;
  ASSERT_EQ(m->nv, n);
  std::vector<int> adr(static_cast<std::size_t>(n));  // our joint i -> MuJoCo dof
  for (int i = 0; i < n; ++i) {
    const int j = mj_name2id(m, mjOBJ_JOINT, model.arm.links[i].joint_name.c_str());
    ASSERT_GE(j, 0) << model.arm.links[i].joint_name;
    adr[static_cast<std::size_t>(i)] = m->jnt_dofadr[j];
  }
  // The spacecraft's mass and CoM from MuJoCo's static bodies (no joint above them).
  double m_static = 0.0;
  Vector3d h_static = Vector3d::Zero();
  mj_forward(m, d);
  for (int b = 1; b < m->nbody; ++b) {
    bool moving = false;
    for (int a = b; a > 0; a = m->body_parentid[a]) moving |= m->body_jntnum[a] > 0;
    if (moving) continue;
    m_static += m->body_mass[b];
    h_static += m->body_mass[b] * Eigen::Map<const Vector3d>(d->xipos + 3 * b);
  }
  EXPECT_NEAR(sys.satellite.mass, m_static, 1e-12 * m_static);
  EXPECT_LT((-sys.satellite.r_q_sat - h_static / m_static).norm(), 1e-12);

  Data data(model);
  worst = 0.0;
  for (int s = 0; s < 60; ++s) {
    const VectorJ theta = test::random_joints(model.arm);
    const VectorJ dtheta = test::random_joint_velocities(n, 0.5);
    const VectorJ ddtheta = test::random_joint_velocities(n, 1.0);
    for (int i = 0; i < n; ++i) {
      const int j = m->dof_jntid[adr[static_cast<std::size_t>(i)]];
      d->qpos[m->jnt_qposadr[j]] = theta[i];
      d->qvel[adr[static_cast<std::size_t>(i)]] = dtheta[i];
    }
    mj_forward(m, d);
    Eigen::MatrixXd M_full(n, n);
    mj_fullM(m, M_full.data(), d->qM);  // symmetric: row/column order does not matter
    Eigen::MatrixXd M_mj(n, n);
    VectorJ bias_mj(n);
    for (int a = 0; a < n; ++a) {
      bias_mj[a] = d->qfrc_bias[adr[static_cast<std::size_t>(a)]];
      for (int b = 0; b < n; ++b)
        M_mj(a, b) = M_full(adr[static_cast<std::size_t>(a)], adr[static_cast<std::size_t>(b)]);
    }
    crba(model, data, theta);
    expect_close("M_m", dense(data.M.topLeftCorner(n, n)), M_mj);
    nonlinear_effects(model, data, theta, dtheta);
    expect_close("C dq + G", dense(data.nle.head(n)), dense(bias_mj));
    // Forward dynamics under joint torques (LTL factorisation on the tree).
    const VectorJ tau_in = test::random_joint_velocities(n, 20.0);
    for (int i = 0; i < n; ++i) d->qfrc_applied[adr[static_cast<std::size_t>(i)]] = tau_in[i];
    mj_forward(m, d);
    VectorJ qacc_mj(n);
    for (int i = 0; i < n; ++i) qacc_mj[i] = d->qacc[adr[static_cast<std::size_t>(i)]];
    forward_dynamics(model, data, theta, dtheta, tau_in);
    expect_close("FD", dense(data.qdd.head(n)), dense(qacc_mj));
    for (int i = 0; i < n; ++i) d->qfrc_applied[adr[static_cast<std::size_t>(i)]] = 0.0;
    for (int i = 0; i < n; ++i) d->qacc[adr[static_cast<std::size_t>(i)]] = ddtheta[i];
    mj_inverse(m, d);
    VectorJ tau_mj(n);
    for (int a = 0; a < n; ++a) tau_mj[a] = d->qfrc_inverse[adr[static_cast<std::size_t>(a)]];
    rnea(model, data, theta, dtheta, ddtheta);
    expect_close("ID", dense(data.tau.head(n)), dense(tau_mj));
    forward_kinematics(model, data, theta);
    for (int k = 0; k < model.arm.n_ee; ++k) {
      const int b = mj_name2id(m, mjOBJ_BODY, model.arm.end_effectors[k].name.c_str());
      ASSERT_GE(b, 0);
      expect_close("r_ee " + model.arm.end_effectors[k].name, dense(data.ee[k].r_ee_ine),
                   dense(Eigen::Map<const Vector3d>(d->xpos + 3 * b)));
      const Matrix3d R_mj = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(
          d->xmat + 9 * b);
      expect_close("R_ee " + model.arm.end_effectors[k].name, dense(data.ee[k].R_ine_ee),
                   dense(R_mj));
    }
  }
  std::printf("[tree vs MuJoCo's URDF import] %s: worst relative error %.3e\n",
              GetParam().c_str(), worst);
  mj_deleteData(d);
  mj_deleteModel(m);
}

// The same file loaded by MuJoCo's URDF importer with a free joint added to the root link (the
// importer fixes the root to the world; its model is saved as MJCF and the joint inserted): the
// free-floating quantities that do not depend on how the base velocity is parametrised (MuJoCo's
// free joint moves the root link's origin, ours the spacecraft's CoM): every end effector's
// frame and Dynamic Jacobian J_d (zero momentum: the base velocity -M_bb^-1 M_bm dtheta in
// MuJoCo's coordinates), the kinetic energy (the whole mass matrix) and the joint accelerations
// of forward dynamics under joint torques.
TEST_P(UrdfImport, FreeFloatingAgreesWithMujocosUrdfParserWithAFreeJointAtTheRoot) {
  const std::string xml = urdf_for_mujoco(GetParam());
  const std::filesystem::path dir = std::filesystem::temp_directory_path();
  const std::filesystem::path urdf_tmp = dir / ("spacehil_free_" + GetParam());
  const std::filesystem::path mjcf_tmp = dir / ("spacehil_free_" + GetParam() + ".xml");
  std::ofstream(urdf_tmp) << xml;
  char err[1000] = "";
  mjModel* fixed = mj_loadXML(urdf_tmp.c_str(), nullptr, err, sizeof err);
  ASSERT_NE(fixed, nullptr) << err;
  ASSERT_EQ(mj_saveLastXML(mjcf_tmp.c_str(), fixed, err, sizeof err), 1) << err;
  mj_deleteModel(fixed);
  std::filesystem::remove(urdf_tmp);
  std::ifstream saved(mjcf_tmp);
  std::stringstream ms;
  ms << saved.rdbuf();
  std::string mjcf = ms.str();
  const io::UrdfSystem sys = io::system_from_urdf_file(robot_file(GetParam()));
  SystemModel model;
  model.satellite = sys.satellite;
  model.arm = sys.arm;
  model.gravity_ine.setZero();
  const std::string root_link = [&] {
    const std::size_t c = xml.find("<link name=\"") + 12;
    return xml.substr(c, xml.find('"', c) - c);
  }();
  const std::size_t body = mjcf.find("<body name=\"" + root_link + "\"");
  ASSERT_NE(body, std::string::npos) << "MuJoCo's model has no body for the root link " << root_link;
  mjcf.insert(mjcf.find('>', body) + 1, "<freejoint name=\"spacehil_root_free\"/>");
  std::ofstream(mjcf_tmp) << mjcf;
  mjModel* m = mj_loadXML(mjcf_tmp.c_str(), nullptr, err, sizeof err);
  std::filesystem::remove(mjcf_tmp);
  ASSERT_NE(m, nullptr) << err;
  mjData* d = mj_makeData(m);
  mju_zero(m->opt.gravity, 3);
  const int n = model.arm.n, nv = m->nv;
  ASSERT_EQ(nv, 6 + n);
  ASSERT_EQ(m->jnt_type[0], mjJNT_FREE);
  std::vector<int> adr(static_cast<std::size_t>(n));  // our joint i -> MuJoCo dof
  for (int i = 0; i < n; ++i) {
    const int j = mj_name2id(m, mjOBJ_JOINT, model.arm.links[i].joint_name.c_str());
    ASSERT_GE(j, 0) << model.arm.links[i].joint_name;
    adr[static_cast<std::size_t>(i)] = m->jnt_dofadr[j];
  }
  Data data(model);
  worst = 0.0;
  for (int s = 0; s < 40; ++s) {
    const SatellitePose pose = test::random_pose(1.0);
    const VectorJ theta = test::random_joints(model.arm);
    const VectorJ dtheta = test::random_joint_velocities(n, 0.5);
    const VectorJ tau = test::random_joint_velocities(n, 20.0);
    // Any base twist: what is compared does not depend on it (J_d assumes zero momentum).
    const Vector3d v_s = 0.1 * Vector3d::Random(), w_s = 0.1 * Vector3d::Random();
    const Vector3d r_root = pose.r_s_ine + pose.R_ine_sat * model.satellite.r_q_sat;
    const Eigen::Quaterniond q(pose.R_ine_sat);
    const double qpos0[7] = {r_root.x(), r_root.y(), r_root.z(), q.w(), q.x(), q.y(), q.z()};
    mju_copy(d->qpos, qpos0, 7);
    const Vector3d v_root = v_s + w_s.cross(r_root - pose.r_s_ine);
    const Vector3d w_local = pose.R_ine_sat.transpose() * w_s;
    for (int c = 0; c < 3; ++c) {
      d->qvel[c] = v_root[c];
      d->qvel[3 + c] = w_local[c];
    }
    mju_zero(d->qfrc_applied, nv);
    for (int i = 0; i < n; ++i) {
      const auto a = static_cast<std::size_t>(i);
      d->qpos[m->jnt_qposadr[m->dof_jntid[adr[a]]]] = theta[i];
      d->qvel[adr[a]] = dtheta[i];
      d->qfrc_applied[adr[a]] = tau[i];
    }
    mj_forward(m, d);
    VectorV q_v(6 + n);
    q_v << v_s, w_s, dtheta;
    // Kinetic energy: the whole mass matrix in either parametrisation.
    std::vector<double> Mq(static_cast<std::size_t>(nv));
    mj_mulM(m, d, Mq.data(), d->qvel);
    const double T_mj = 0.5 * mju_dot(Mq.data(), d->qvel, nv);
    crba(model, data, pose, theta);
    const double T_ours = 0.5 * q_v.dot(data.M * q_v);
    EXPECT_NEAR(T_ours, T_mj, 1e-9 * std::abs(T_mj)) << "kinetic energy";
    // Forward dynamics: the joint accelerations (no force on the spacecraft).
    VectorV Q = VectorV::Zero(6 + n);
    Q.tail(n) = tau;
    forward_dynamics(model, data, pose, theta, q_v, Q);
    VectorJ qacc_mj(n);
    for (int i = 0; i < n; ++i) qacc_mj[i] = d->qacc[adr[static_cast<std::size_t>(i)]];
    expect_close("FD joint accelerations", dense(data.qdd.tail(n)), dense(qacc_mj));
    // J_d: MuJoCo's Jacobian with the base velocity of zero momentum.
    Eigen::MatrixXd M_full(nv, nv);
    mj_fullM(m, M_full.data(), d->qM);
    Eigen::MatrixXd M_bm(6, n);
    for (int i = 0; i < n; ++i) M_bm.col(i) = M_full.block(0, adr[static_cast<std::size_t>(i)], 6, 1);
    const Eigen::MatrixXd base_of_joints = -M_full.topLeftCorner(6, 6).llt().solve(M_bm);
    compute_model_plant(model, data, pose, theta);
    for (int k = 0; k < model.arm.n_ee; ++k) {
      const std::string& e = model.arm.end_effectors[k].name;
      const int b = mj_name2id(m, mjOBJ_BODY, e.c_str());
      ASSERT_GE(b, 0) << e;
      expect_close("r_ee " + e, dense(data.ee[k].r_ee_ine), dense(Eigen::Map<const Vector3d>(d->xpos + 3 * b)));
      expect_close("R_ee " + e, dense(data.ee[k].R_ine_ee),
                   dense(Matrix3d(Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d->xmat + 9 * b))));
      Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor> jp(3, nv), jr(3, nv);
      mj_jacBody(m, d, jp.data(), jr.data(), b);
      Eigen::MatrixXd J(6, nv);
      J << jp, jr;
      Eigen::MatrixXd J_d_mj(6, n);
      for (int i = 0; i < n; ++i)
        J_d_mj.col(i) = J.col(adr[static_cast<std::size_t>(i)]) + J.leftCols(6) * base_of_joints.col(i);
      expect_close("J_d " + e, dense(data.ee[k].J_d), J_d_mj);
    }
  }
  std::printf("[free-floating tree vs MuJoCo's URDF import + free joint] %s: worst relative error %.3e\n",
              GetParam().c_str(), worst);
  mj_deleteData(d);
  mj_deleteModel(m);
}

INSTANTIATE_TEST_SUITE_P(Urdfs, UrdfImport,
                         ::testing::Values("two_arm_servicer.urdf", "large_spacecraft.urdf"),
                         [](const auto& info) {
                           return info.param == "two_arm_servicer.urdf" ? std::string("TwoArms")
                                                                        : std::string("LongArm");
                         });

// A payload on an end effector equals the same body written into MuJoCo's model as a child
// body at the end-effector frame.
TEST(Payload, AttachedBodyAgreesWithMujoco) {
  SystemModel model = system_from("two_arm_servicer.urdf", Vector3d::Zero());
  RigidBodyInertia p;
  p.mass = 35.0;
  p.com_F = Vector3d(0.05, -0.02, 0.3);
  p.I_com_F = Vector3d(0.9, 1.1, 0.6).asDiagonal();
  const Matrix3d R = matrix_from_euler_zyx(Vector3d(0.3, -0.2, 0.5));
  p.I_com_F = R * p.I_com_F * R.transpose();
  std::string xml = mujoco::mjcf_from_model(model);
  // The site of end effector 1 (right_tcp) sits in its link's body: put the payload beside it.
  ASSERT_EQ(model.arm.end_effectors[1].name, "right_tcp");
  const EndEffector& e = model.arm.end_effectors[1];
  const std::size_t site = xml.find("<site name=\"right_tcp\"");
  ASSERT_NE(site, std::string::npos);
  std::ostringstream body;
  body.precision(17);
  const Eigen::Quaterniond q(e.R_link_ee);
  const Eigen::SelfAdjointEigenSolver<Matrix3d> es(p.I_com_F);
  Matrix3d V = es.eigenvectors();
  if (V.determinant() < 0) V.col(2) *= -1.0;
  const Eigen::Quaterniond qi(V);
  body << "<body name=\"payload\" pos=\"" << e.p_link_ee.transpose() << "\" quat=\"" << q.w()
       << " " << q.x() << " " << q.y() << " " << q.z() << "\"><inertial pos=\""
       << p.com_F.transpose() << "\" mass=\"" << p.mass << "\" quat=\"" << qi.w() << " " << qi.x()
       << " " << qi.y() << " " << qi.z() << "\" diaginertia=\"" << es.eigenvalues().transpose()
       << "\"/></body>";
  xml.insert(site, body.str());
  MujocoModel mj(xml);
  Data data(model);
  data.payload[1] = {true, p};
  for (int s = 0; s < 20; ++s) {
    const SatellitePose pose = test::random_pose(1.0);
    const VectorJ theta = test::random_joints(model.arm);
    const VectorV q_v = test::random_vector_v(model.nv(), 0.5);
    mj.clear_inputs();
    mj.set_state(pose, theta, q_v);
    mj.forward();
    MatrixVV M_mj;
    mj.mass_matrix(M_mj);
    crba(model, data, pose, theta);
    expect_close("M with payload", dense(data.M), dense(M_mj));
    nonlinear_effects(model, data, pose, theta, q_v);
    expect_close("bias with payload", dense(data.nle), dense(mj.bias_force()));
  }
  // Released: back to the bare model (M differs from the loaded one by the payload's share).
  data.payload[1].attached = false;
  const VectorJ theta = test::random_joints(model.arm);
  crba(model, data, SatellitePose{}, theta);
  EXPECT_NEAR(data.M(0, 0), model.satellite.mass + [&] {
    double m = 0.0;
    for (int i = 0; i < model.arm.n; ++i) m += model.arm.links[i].inertia.mass;
    return m;
  }(), 1e-9);
}

}  // namespace
}  // namespace spacehil
