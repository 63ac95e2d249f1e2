// MJCF input (io/mjcf_import.hpp): MuJoCo's parser reads the file, we convert its compiled model.
// Checked against independent descriptions of the same systems:
// - the shipped URDF trees read by MuJoCo's URDF importer and converted, against our urdfdom
//   reader of the same files;
// - the paper's system (DH, Table 1) written as MJCF and read back, against the DH model;
// - the public iiwa 14 URDF read by MuJoCo as a fixed-base arm on the paper's satellite, against
//   the built-in iiwa14_urdf;
// and every quantity of `spacehil model` on random configurations, to 1e-9 relative.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "spacehil/dynamics/momentum.hpp"
#include "spacehil/dynamics/rigid_body_dynamics.hpp"
#include "spacehil/io/mjcf_import.hpp"
#include "spacehil/io/scenario_yaml.hpp"
#include "spacehil/io/urdf.hpp"
#include "spacehil/kinematics/kinematics.hpp"
#include "spacehil/model/builtin.hpp"
#include "spacehil/model/error.hpp"
#include "spacehil/mujoco/mjcf.hpp"
#include "support/test_support.hpp"

namespace spacehil {
namespace {

using test::rel_error;

std::filesystem::path repo_root() {
  std::filesystem::path root(__FILE__);
  if (root.is_relative()) root = std::filesystem::current_path() / root;
  return root.parent_path().parent_path().parent_path();
}

std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A URDF for MuJoCo's importer: keep every body (no fusing, so fixed links keep their names),
// take the inertias as written, and drop geometry (meshes would need their files).
std::string urdf_for_mujoco(std::string xml) {
  xml = std::regex_replace(xml, std::regex("<visual>[\\s\\S]*?</visual>"), "");
  xml = std::regex_replace(xml, std::regex("<collision>[\\s\\S]*?</collision>"), "");
  const std::size_t at = xml.find('>', xml.find("<robot")) + 1;
  xml.insert(at, "<mujoco><compiler fusestatic=\"false\" discardvisual=\"true\" "
                 "balanceinertia=\"false\" boundmass=\"0\" boundinertia=\"0\"/></mujoco>");
  return xml;
}

Eigen::MatrixXd dense(const auto& m) { return Eigen::MatrixXd(m); }

// Every quantity of `spacehil model` for two descriptions of one system, joints in one order.
void expect_same_system(const SystemModel& a, const SystemModel& b, const std::string& label,
                        double tol = 1e-9) {
  ASSERT_EQ(a.arm.n, b.arm.n) << label;
  ASSERT_EQ(a.arm.n_ee, b.arm.n_ee) << label;
  EXPECT_NEAR(a.satellite.mass, b.satellite.mass, 1e-12 * a.satellite.mass) << label;
  for (int i = 0; i < a.arm.n; ++i) {
    EXPECT_EQ(a.arm.links[i].joint_name, b.arm.links[i].joint_name) << label;
    EXPECT_EQ(a.arm.links[i].parent, b.arm.links[i].parent) << label;
    EXPECT_EQ(a.arm.links[i].type, b.arm.links[i].type) << label;
  }
  Data da(a), db(b);
  double worst = 0.0;
  auto close = [&](const std::string& what, const Eigen::MatrixXd& x, const Eigen::MatrixXd& y) {
    const double e = rel_error(x, y);
    worst = std::max(worst, e);
    EXPECT_LT(e, tol) << label << ": " << what << "\nfirst:\n" << x << "\nsecond:\n" << y;
  };
  const int n = a.arm.n;
  for (int s = 0; s < 40; ++s) {
    const SatellitePose pose = test::random_pose(1.0);
    const VectorJ theta = test::random_joints(a.arm);
    const VectorV q_v = test::random_vector_v(a.nv(), 0.5);
    const VectorV Q = test::random_vector_v(a.nv(), 10.0);
    compute_model_plant(a, da, pose, theta);
    compute_model_plant(b, db, pose, theta);
    close("H2", dense(da.H2), dense(db.H2));
    close("H3", dense(da.H3.leftCols(n)), dense(db.H3.leftCols(n)));
    for (int k = 0; k < a.arm.n_ee; ++k) {
      const std::string e = " of end effector " + a.arm.end_effectors[k].name;
      close("r_ee" + e, dense(da.ee[k].r_ee_ine), dense(db.ee[k].r_ee_ine));
      close("R_ee" + e, dense(da.ee[k].R_ine_ee), dense(db.ee[k].R_ine_ee));
      close("J_s" + e, dense(da.ee[k].J_s), dense(db.ee[k].J_s));
      close("J_m" + e, dense(da.ee[k].J_m.leftCols(n)), dense(db.ee[k].J_m.leftCols(n)));
      close("J_d" + e, dense(da.ee[k].J_d.leftCols(n)), dense(db.ee[k].J_d.leftCols(n)));
    }
    crba(a, da, pose, theta);
    crba(b, db, pose, theta);
    close("M", dense(da.M.topLeftCorner(6 + n, 6 + n)), dense(db.M.topLeftCorner(6 + n, 6 + n)));
    nonlinear_effects(a, da, pose, theta, q_v);
    nonlinear_effects(b, db, pose, theta, q_v);
    close("C q_v + G", dense(da.nle.head(6 + n)), dense(db.nle.head(6 + n)));
    forward_dynamics(a, da, pose, theta, q_v, Q);
    forward_dynamics(b, db, pose, theta, q_v, Q);
    close("FD", dense(da.qdd.head(6 + n)), dense(db.qdd.head(6 + n)));
  }
  std::printf("[MJCF import] %s: %d joints, %d end effectors, worst relative error %.3e\n",
              label.c_str(), n, a.arm.n_ee, worst);
}

SystemModel with_gravity(const Satellite& s, const Arm& arm) {
  SystemModel m;
  m.satellite = s;
  m.arm = arm;
  m.gravity_ine = Vector3d(0.4, -0.3, -1.2);  // exercises the potential terms too
  return m;
}

class MujocoUrdfTree : public ::testing::TestWithParam<std::string> {};

// MuJoCo's URDF importer and our conversion against urdfdom and our URDF reader: two parsers,
// two conversions, one system.
TEST_P(MujocoUrdfTree, EqualsOurUrdfReader) {
  const std::filesystem::path file = repo_root() / "scenarios/robots" / GetParam();
  const io::UrdfSystem u = io::system_from_urdf_file(file.string());
  io::MjcfOptions o;
  o.root_is_spacecraft = true;
  for (int k = 0; k < u.arm.n_ee; ++k) o.end_effectors.push_back(u.arm.end_effectors[k].name);
  const io::MjcfSystem m = io::system_from_mjcf_string(urdf_for_mujoco(read_file(file)), GetParam(), o);
  EXPECT_LT(rel_error(dense(m.satellite.I_com_sat), dense(u.satellite.I_com_sat)), 1e-12);
  EXPECT_LT((m.satellite.r_q_sat - u.satellite.r_q_sat).norm(), 1e-12);
  for (int i = 0; i < u.arm.n; ++i) {
    EXPECT_EQ(m.arm.links[i].limits.position_min, u.arm.links[i].limits.position_min);
    EXPECT_EQ(m.arm.links[i].limits.position_max, u.arm.links[i].limits.position_max);
  }
  expect_same_system(with_gravity(u.satellite, u.arm), with_gravity(m.satellite, m.arm), GetParam());
}

INSTANTIATE_TEST_SUITE_P(Urdfs, MujocoUrdfTree,
                         ::testing::Values("two_arm_servicer.urdf", "large_spacecraft.urdf"),
                         [](const auto& info) {
                           return info.param == "two_arm_servicer.urdf" ? std::string("TwoArms")
                                                                        : std::string("LongArm");
                         });

// The paper's system (DH, Table 1) as MJCF and back: same numbers as the DH model.
TEST(MjcfImport, PaperSystemRoundTripEqualsDh) {
  SystemModel paper = builtin::paper_system();
  const std::string xml = mujoco::mjcf_from_model(paper);
  io::MjcfOptions o;
  o.root_is_spacecraft = true;
  o.end_effectors = {"ee"};
  const io::MjcfSystem m = io::system_from_mjcf_string(xml, "paper.xml", o);
  ASSERT_EQ(m.arm.n, 7);
  EXPECT_TRUE(m.arm.is_serial());
  // Our writer puts the satellite body at its CoM and the arm base in a welded body: the
  // converted arm base is the satellite frame, so r_q and the mounting move into link 1.
  EXPECT_LT(m.satellite.r_q_sat.norm(), 1e-12);
  expect_same_system(with_gravity(paper.satellite, paper.arm), with_gravity(m.satellite, m.arm),
                     "paper system via MJCF");
}

// An arm on the world (root_is_spacecraft false), mounted on the scenario's satellite: the public
// iiwa 14 URDF read by MuJoCo equals the built-in iiwa14_urdf on the paper's satellite.
TEST(MjcfImport, FixedBaseArmOnTheScenariosSatellite) {
  io::MjcfOptions o;
  o.root_is_spacecraft = false;
  o.end_effectors = {io::kIiwa14UrdfTipLink};
  const io::MjcfSystem m = io::system_from_mjcf_string(
      urdf_for_mujoco(std::string(io::iiwa14_urdf_text())), "iiwa14.urdf", o);
  ASSERT_EQ(m.arm.n, 7);
  // MuJoCo 2.2.2 diagonalises a URDF's full inertia tensor (body_inertia + body_iquat) to only
  // ~1e-8 relative: its Jacobi iteration stops with an off-diagonal left in link 2's principal
  // frame. Masses and centres of mass come through exactly.
  const Arm ref = io::iiwa14_urdf();
  double worst_I = 0.0;
  double worst_offdiag = 0.0;
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(m.arm.links[i].inertia.mass, ref.links[i].inertia.mass);
    EXPECT_LT((m.arm.links[i].inertia.com_F - ref.links[i].inertia.com_F).norm(), 1e-15);
    const Matrix3d& I_file = ref.links[i].inertia.I_com_F;
    const Matrix3d& I_mj = m.arm.links[i].inertia.I_com_F;
    worst_I = std::max(worst_I, rel_error(dense(I_mj), dense(I_file)));
    // MuJoCo's principal axes (the eigenvectors of its own reconstruction, exact to round-off)
    // applied to the file's tensor: what they leave off the diagonal is MuJoCo's error alone.
    const Eigen::SelfAdjointEigenSolver<Matrix3d> principal_mj(I_mj);
    Matrix3d D = principal_mj.eigenvectors().transpose() * I_file * principal_mj.eigenvectors();
    D.diagonal().setZero();
    worst_offdiag = std::max(worst_offdiag, D.norm() / I_file.norm());
  }
  EXPECT_LT(worst_I, 5e-8);
  // The tensor error is the residual off-diagonal (both ~2.5e-8 on MuJoCo 2.2.2), so it is the
  // diagonalisation and not a conversion of ours; were MuJoCo exact, both would be round-off.
  EXPECT_GT(worst_offdiag, 0.5 * worst_I);
  std::printf("[MJCF import] iiwa14 URDF: MuJoCo's inertia diagonalisation, worst %.2e "
              "(off-diagonal it leaves in its principal frame %.2e)\n", worst_I, worst_offdiag);
  const SystemModel paper = builtin::paper_system();
  expect_same_system(with_gravity(paper.satellite, ref), with_gravity(paper.satellite, m.arm),
                     "iiwa14 URDF via MuJoCo", 5e-8);
  // Everything else MuJoCo read from the file (joint frames and axes, limits, masses, centres of
  // mass) agrees to 1e-9: the reference with MuJoCo's inertia tensors is the same system.
  Arm ref_mj_inertia = ref;
  for (int i = 0; i < 7; ++i) ref_mj_inertia.links[i].inertia.I_com_F = m.arm.links[i].inertia.I_com_F;
  expect_same_system(with_gravity(paper.satellite, ref_mj_inertia),
                     with_gravity(paper.satellite, m.arm), "iiwa14 URDF via MuJoCo, its tensors");
}

std::string error_of(const std::string& xml, io::MjcfOptions o = {}) {
  try {
    io::system_from_mjcf_string(xml, "t.xml", o);
  } catch (const ModelError& e) {
    return e.what();
  }
  return "no error";
}

TEST(MjcfImport, BadInputNamesWhatIsWrong) {
  const std::string sat = "<body name=\"sat\"><freejoint/><inertial pos=\"0 0 0\" mass=\"100\" "
                          "diaginertia=\"10 10 10\"/>";
  const std::string link = "<inertial pos=\"0 0 0.1\" mass=\"2\" diaginertia=\"0.1 0.1 0.1\"/>";
  auto doc = [](const std::string& body) {
    return "<mujoco model=\"m\"><worldbody>" + body + "</worldbody></mujoco>";
  };
  io::MjcfOptions sc;
  sc.root_is_spacecraft = true;
  // MuJoCo's own parser message, with the line.
  const std::string parse = error_of("<mujoco><worldbody><body><joint type=\"hingex\"/>"
                                     "</body></worldbody></mujoco>", sc);
  EXPECT_NE(parse.find("MJCF 't.xml': MuJoCo cannot load it"), std::string::npos) << parse;
  EXPECT_NE(parse.find("line"), std::string::npos) << parse;
  EXPECT_NE(error_of(doc(sat + "<body name=\"b\"><joint name=\"j\" type=\"ball\"/>" + link +
                         "</body></body>"), sc)
                .find("body 'b': ball joint 'j' is not supported"),
            std::string::npos);
  EXPECT_NE(error_of(doc(sat + "<body name=\"b\"><joint name=\"j1\"/><joint name=\"j2\" "
                               "axis=\"1 0 0\"/>" + link + "</body></body>"), sc)
                .find("body 'b' has 2 joints"),
            std::string::npos);
  EXPECT_NE(error_of(doc(sat + "<body name=\"b\"><joint name=\"j\" ref=\"0.5\"/>" + link +
                         "</body></body>"), sc)
                .find("joint 'j' has ref = 0.0087266"),  // MJCF angles are in degrees by default
            std::string::npos);
  io::MjcfOptions ee = sc;
  ee.end_effectors = {"nope"};
  EXPECT_NE(error_of(doc(sat + "<body name=\"b\"><joint name=\"j\"/>" + link + "</body></body>"), ee)
                .find("end effector 'nope' names no site or body"),
            std::string::npos);
  ee.end_effectors = {"sat"};
  EXPECT_NE(error_of(doc(sat + "<body name=\"b\"><joint name=\"j\"/>" + link + "</body></body>"), ee)
                .find("end effector 'sat' is fixed to the spacecraft"),
            std::string::npos);
  EXPECT_NE(error_of(doc(sat + "<body name=\"b\"><joint name=\"j\"/>" + link + "</body></body>" +
                         "<body name=\"other\">" + link + "</body>"), sc)
                .find("2 top-level bodies ('sat', 'other')"),
            std::string::npos);
  // Without root_is_spacecraft the world is the base: a floating body is refused with the hint.
  const std::string floating = error_of(doc(sat + "<body name=\"b\"><joint name=\"j\"/>" + link +
                                            "</body></body>"));
  EXPECT_NE(floating.find("only the spacecraft may float (root_is_spacecraft: true)"),
            std::string::npos)
      << floating;
  EXPECT_NE(error_of(doc(sat + "</body>"), sc).find("no hinge or slide joint below the spacecraft"),
            std::string::npos);
  EXPECT_NE(error_of(doc(sat + "<body name=\"b\"><joint name=\"j\" limited=\"true\" "
                               "range=\"10 -10\"/>" + link + "</body></body>"), sc)
                .find("range[0] should be smaller than range[1] in joint 'j'"),
            std::string::npos);
}

// robot: {mjcf: ...} in a scenario, and the scenario written out loads again without the file.
TEST(MjcfImport, ScenarioKeyAndRoundTrip) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "spacehil_mjcf_scenario";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "paper.xml") << mujoco::mjcf_from_model(builtin::paper_system());
  const std::string yaml =
      "robot:\n  mjcf: paper.xml\n  root_is_spacecraft: true\n  end_effectors: [ee]\n"
      "  name: paper_mjcf\n"
      "initial:\n  theta_deg: [0, 60, 0, -60, 0, 60, 0]\n";
  std::ofstream(dir / "s.yaml") << yaml;
  const Scenario s = io::load_scenario_file((dir / "s.yaml").string());
  EXPECT_EQ(s.robot, "paper_mjcf");
  EXPECT_EQ(s.arm_source.kind, ArmSourceKind::Mjcf);
  EXPECT_EQ(s.system.arm.n, 7);
  const Scenario again = io::load_scenario_string(io::scenario_to_yaml(s), "again");
  // Equal but for the "# source:" comment line.
  auto body = [](const std::string& y) { return y.substr(y.find("\nname:")); };
  EXPECT_EQ(body(io::scenario_to_yaml(again)), body(io::scenario_to_yaml(s)));
  expect_same_system(s.system, again.system, "scenario round trip");
  // The satellite is the file's: scenario keys for it are refused with the reason.
  std::ofstream(dir / "bad.yaml") << yaml << "satellite:\n  mass_kg: 10\n";
  try {
    io::load_scenario_file((dir / "bad.yaml").string());
    ADD_FAILURE() << "satellite.mass_kg accepted";
  } catch (const io::ScenarioError& e) {
    EXPECT_EQ(e.key(), "satellite.mass_kg");
    EXPECT_NE(std::string(e.what()).find("comes from the MJCF"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "missing.yaml") << "robot:\n  mjcf: nope.xml\n";
  try {
    io::load_scenario_file((dir / "missing.yaml").string());
    ADD_FAILURE() << "a missing MJCF file accepted";
  } catch (const io::ScenarioError& e) {
    EXPECT_EQ(e.key(), "robot.mjcf");
    EXPECT_EQ(e.line(), 2);
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace spacehil
