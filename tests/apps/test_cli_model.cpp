// `spacehil model` run as a user runs it: the built binary through popen, its JSON parsed back.
#include <gtest/gtest.h>

#include "support/cli.hpp"
#include <sys/wait.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

#include "spacehil/dynamics/rigid_body_dynamics.hpp"
#include "spacehil/io/json.hpp"
#include "spacehil/model/builtin.hpp"
#include "spacehil/model/rotations.hpp"
#include "support/planar_arm.hpp"

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using nlohmann::json;
constexpr double kDeg = std::numbers::pi / 180.0;

using spacehil::test::CliRun;
using spacehil::test::run_cli;

// Runs `spacehil model <args>`, expects success and one JSON object on stdout.
json model(const std::string& args = "") {
  const CliRun r = run_cli("model " + args);
  EXPECT_EQ(r.exit_code, 0) << "args: " << args << "\nstderr: " << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  json j;
  try {
    j = json::parse(r.out);
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not JSON (" << e.what() << "): " << r.out;
  }
  EXPECT_TRUE(j.is_object());
  return j;
}

MatrixXd mat(const json& j, const std::string& key) {
  EXPECT_TRUE(j.contains(key)) << "missing key " << key;
  if (!j.contains(key)) return MatrixXd();
  return spacehil::io::matrix_from_json(j.at(key), key);
}

std::string csv(const std::vector<double>& v) {
  std::ostringstream os;
  os.precision(17);
  for (std::size_t i = 0; i < v.size(); ++i) os << (i ? "," : "") << v[i];
  return os.str();
}

double max_abs(const MatrixXd& m) { return m.size() ? m.cwiseAbs().maxCoeff() : 0.0; }

// Every number in a and b (same structure) agrees to tol * max(1, |b|); strings are skipped.
void expect_numbers_equal(const json& a, const json& b, double tol, const std::string& path) {
  ASSERT_EQ(a.type(), b.type()) << path;
  if (a.is_object()) {
    for (const auto& item : b.items()) {
      ASSERT_TRUE(a.contains(item.key())) << path << "/" << item.key();
      expect_numbers_equal(a.at(item.key()), item.value(), tol, path + "/" + item.key());
    }
  } else if (a.is_array()) {
    ASSERT_EQ(a.size(), b.size()) << path;
    for (std::size_t i = 0; i < a.size(); ++i)
      expect_numbers_equal(a[i], b[i], tol, path + "[" + std::to_string(i) + "]");
  } else if (a.is_number()) {
    const double x = a.get<double>(), y = b.get<double>();
    EXPECT_LE(std::fabs(x - y), tol * std::fmax(1.0, std::fabs(y))) << path;
  }
}

const std::vector<double> kThetaDeg{10.0, -35.0, 25.0, 80.0, -40.0, 60.0, -120.0};
const std::vector<double> kDthetaDegS{20.0, -15.0, 30.0, 10.0, -25.0, 40.0, 50.0};

std::vector<double> to_rad(const std::vector<double>& deg) {
  std::vector<double> rad;
  for (double d : deg) rad.push_back(d * kDeg);
  return rad;
}

}  // namespace

TEST(CliModel, DefaultIsThePaperInitialPose) {
  const json j = model();
  EXPECT_EQ(j.at("robot"), "iiwa14");
  const auto paper = spacehil::builtin::paper_scenario();
  const MatrixXd theta_deg = mat(j, "theta_m_deg");
  ASSERT_EQ(theta_deg.rows(), 7);
  const std::array<double, 7> stated{-26.25, 65.96, 0.72, 67.57, -63.15, -2.56, 140.79};
  for (int i = 0; i < 7; ++i) EXPECT_NEAR(theta_deg(i), stated[static_cast<std::size_t>(i)], 1e-9);
  EXPECT_NEAR((mat(j, "theta_m_rad") - MatrixXd(paper.theta_initial)).norm(), 0.0, 1e-15);

  const MatrixXd r = mat(j, "r_ee_ine");
  const Eigen::Vector3d r_stated(1.057, 0.174, 0.328);
  ASSERT_EQ(r.rows(), 3);
  EXPECT_LT((r - r_stated).norm(), 0.012) << r.transpose();
  const MatrixXd Theta = mat(j, "Theta_ee_ine_deg");
  const Eigen::Vector3d Theta_stated(-92.15, -38.26, -86.22);
  ASSERT_EQ(Theta.rows(), 3);
  for (int k = 0; k < 3; ++k) {
    const double diff = std::remainder(Theta(k) - Theta_stated[k], 360.0);
    EXPECT_LT(std::fabs(diff), 7.0) << "angle " << k << ": " << Theta.transpose();
  }
  // The satellite starts at the origin, aligned with Pi_ine, at rest.
  EXPECT_EQ(max_abs(mat(j, "r_s_ine")), 0.0);
  EXPECT_EQ(max_abs(mat(j, "Theta_s_ine_deg")), 0.0);
  EXPECT_EQ(max_abs(mat(j, "v_s_omega_s")), 0.0);
  // Shapes of the main matrices.
  EXPECT_EQ(mat(j, "J_d").rows(), 6);
  EXPECT_EQ(mat(j, "J_d").cols(), 7);
  EXPECT_EQ(mat(j, "J_s").cols(), 6);
  EXPECT_EQ(mat(j, "H3").cols(), 7);
  EXPECT_EQ(mat(j, "M").rows(), 13);
  EXPECT_EQ(mat(j, "M").cols(), 13);
  EXPECT_EQ(mat(j, "C_qv").rows(), 13);
  EXPECT_EQ(mat(j, "G_fixed_base").rows(), 7);
  EXPECT_TRUE(j.at("notes").is_array());
  EXPECT_TRUE(j.at("units").is_object());
  EXPECT_GT(j.at("manipulability").get<double>(), 0.0);
}

TEST(CliModel, DegreesAndRadiansGiveTheSameNumbers) {
  const std::string common = " --r-s 0.1,-0.2,0.3";
  const json deg = model("--theta-deg=" + csv(kThetaDeg) + " --dtheta-deg-s=" + csv(kDthetaDegS) +
                         " --Theta-s-deg=10,-20,30 --omega-s-deg-s=1,-2,3" + common);
  const json rad = model("--theta-rad=" + csv(to_rad(kThetaDeg)) + " --dtheta-rad-s=" +
                         csv(to_rad(kDthetaDegS)) + " --Theta-s-rad=" +
                         csv(to_rad({10, -20, 30})) + " --omega-s-rad-s=" + csv(to_rad({1, -2, 3})) +
                         common);
  expect_numbers_equal(deg, rad, 1e-12, "");
  // And the input really was used.
  EXPECT_NEAR(mat(deg, "theta_m_deg")(3), 80.0, 1e-12);
  EXPECT_NEAR(mat(rad, "theta_m_rad")(3), 80.0 * kDeg, 1e-15);
  EXPECT_NEAR(mat(rad, "Theta_s_ine_deg")(2), 30.0, 1e-12);
}

TEST(CliModel, DynamicJacobianMatchesTheEndEffectorTwist) {
  const json j = model("--theta-deg=" + csv(kThetaDeg) + " --dtheta-deg-s=" + csv(kDthetaDegS) +
                       " --r-s=0.5,-1,2 --Theta-s-deg=40,-25,70");
  const MatrixXd J_d = mat(j, "J_d"), J_s = mat(j, "J_s"), J_m = mat(j, "J_m");
  const MatrixXd H2 = mat(j, "H2"), H3 = mat(j, "H3");
  const MatrixXd v_sat = mat(j, "v_s_omega_s"), dtheta = mat(j, "dtheta_m_rad_s");
  ASSERT_EQ(dtheta.rows(), 7);
  EXPECT_NEAR((dtheta - MatrixXd(Eigen::Map<const VectorXd>(to_rad(kDthetaDegS).data(), 7))).norm(),
              0.0, 1e-15);
  // eq. 7 from the printed momentum matrices.
  const MatrixXd v_eq7 = -H2.llt().solve(H3 * dtheta);
  EXPECT_LT(max_abs(v_sat - v_eq7), 1e-12);
  EXPECT_GT(v_sat.norm(), 1e-3);  // the satellite does react
  // eq. 8 vs eq. 5.
  const MatrixXd twist = J_s * v_sat + J_m * dtheta;
  EXPECT_LT(max_abs(J_d * dtheta - twist), 1e-12 * std::fmax(1.0, max_abs(twist)));
  EXPECT_GT(max_abs(J_d - J_m), 1e-3);  // J_d is not just J_m
  // manipulability = sqrt(det(J_d J_d^T)).
  EXPECT_NEAR(j.at("manipulability").get<double>(), std::sqrt((J_d * J_d.transpose()).determinant()),
              1e-12);
}

TEST(CliModel, MomentumIsZeroWithTheEq7VelocityAndNotOtherwise) {
  const json j = model("--theta-deg=" + csv(kThetaDeg) + " --dtheta-deg-s=" + csv(kDthetaDegS));
  const MatrixXd P_L = mat(j, "P_L");
  ASSERT_EQ(P_L.rows(), 6);
  const double scale = max_abs(mat(j, "H3") * mat(j, "dtheta_m_rad_s"));
  EXPECT_GT(scale, 1e-2);
  EXPECT_LT(max_abs(P_L), 1e-12 * scale);

  // A given satellite velocity is used as is (missing omega_s: zero); momentum is then eq. 6.
  const json g = model("--theta-deg=" + csv(kThetaDeg) + " --dtheta-deg-s=" + csv(kDthetaDegS) +
                       " --v-s=0.01,0.02,-0.03");
  const MatrixXd v = mat(g, "v_s_omega_s");
  EXPECT_EQ(v(0), 0.01);
  EXPECT_EQ(v(2), -0.03);
  EXPECT_EQ(v.bottomRows(3).norm(), 0.0);
  const MatrixXd P_L_given = mat(g, "P_L");
  EXPECT_GT(max_abs(P_L_given), 1e-3);
  EXPECT_LT(max_abs(P_L_given - (mat(g, "H2") * v + mat(g, "H3") * mat(g, "dtheta_m_rad_s"))),
            1e-12);
}

TEST(CliModel, MassMatrixIsSymmetricPositiveDefiniteWithH2AndH3Blocks) {
  const json j = model("--theta-deg=" + csv(kThetaDeg) + " --Theta-s-deg=30,20,-10");
  const MatrixXd M = mat(j, "M");
  ASSERT_EQ(M.rows(), 13);
  ASSERT_EQ(M.cols(), 13);
  EXPECT_LT(max_abs(M - M.transpose()), 1e-12 * max_abs(M));
  const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(M);
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
  EXPECT_LT(max_abs(M.topLeftCorner(6, 6) - mat(j, "H2")), 1e-12);
  EXPECT_LT(max_abs(M.topRightCorner(6, 7) - mat(j, "H3")), 1e-12);
  EXPECT_EQ(max_abs(M.topLeftCorner(6, 6) - mat(j, "M_s")), 0.0);
  EXPECT_EQ(max_abs(M.topRightCorner(6, 7) - mat(j, "M_sm")), 0.0);
  EXPECT_EQ(max_abs(M.bottomRightCorner(7, 7) - mat(j, "M_m")), 0.0);
  // Total mass: satellite 100 kg plus the arm.
  EXPECT_GT(M(0, 0), 100.0);
  EXPECT_LT(M(0, 0), 150.0);
}

TEST(CliModel, FramesFollowEquation12) {
  const json a = model("--theta-deg=" + csv(kThetaDeg));
  const json b = model("--theta-deg=" + csv(kThetaDeg) + " --r-s=1,-2,0.5 --Theta-s-deg=40,-25,70");
  // What the robot measures in its own base frame does not depend on the satellite pose.
  EXPECT_LT(max_abs(mat(a, "r_ee_base") - mat(b, "r_ee_base")), 1e-14);
  EXPECT_LT(max_abs(mat(a, "R_base_ee") - mat(b, "R_base_ee")), 1e-14);
  // r_ee = r_s + R_ine_sat (r_q + R_sat_base r_1_ee); R_ine_ee = R_ine_sat R_sat_base R_base_ee.
  const auto sat = spacehil::builtin::paper_satellite();
  const Eigen::Matrix3d R_ine_sat = spacehil::matrix_from_euler_zyx(Eigen::Vector3d(40, -25, 70) * kDeg);
  const Eigen::Vector3d r_s(1, -2, 0.5);
  const MatrixXd r_ee = r_s + R_ine_sat * (sat.r_q_sat + sat.R_sat_base * mat(b, "r_ee_base"));
  EXPECT_LT(max_abs(mat(b, "r_ee_ine") - r_ee), 1e-12);
  const MatrixXd R_ine_ee = R_ine_sat * sat.R_sat_base * mat(b, "R_base_ee");
  EXPECT_LT(max_abs(mat(b, "R_ine_ee") - R_ine_ee), 1e-12);
  // Euler angles and T_Theta^-1 = E(Theta_ee) of the printed orientation.
  const Eigen::Vector3d Theta = mat(b, "Theta_ee_ine_deg") * kDeg;
  EXPECT_LT(max_abs(spacehil::matrix_from_euler_zyx(Theta) - mat(b, "R_ine_ee")), 1e-12);
  EXPECT_LT(max_abs(spacehil::euler_zyx_rate_matrix(Theta) - mat(b, "T_Theta_inverse")), 1e-12);
  // A pure satellite translation moves the end effector by the same amount, J_d unchanged.
  const json c = model("--theta-deg=" + csv(kThetaDeg) + " --r-s=1,-2,0.5");
  EXPECT_LT(max_abs(mat(c, "r_ee_ine") - mat(a, "r_ee_ine") - MatrixXd(r_s)), 1e-12);
  EXPECT_LT(max_abs(mat(c, "J_d") - mat(a, "J_d")), 1e-12);
}

TEST(CliModel, NonlinearTermsAndGravityMatchTheLibrary) {
  using namespace spacehil;
  const json j = model("--theta-deg=" + csv(kThetaDeg) + " --dtheta-deg-s=" + csv(kDthetaDegS) +
                       " --Theta-s-deg=10,20,30");
  const SystemModel sys = builtin::paper_system();
  const VectorJ theta = Eigen::Map<const VectorXd>(to_rad(kThetaDeg).data(), 7);
  SatellitePose pose;
  pose.R_ine_sat = matrix_from_euler_zyx(Vector3d(10, 20, 30) * kDeg);
  const MatrixXd qv = mat(j, "v_s_omega_s");
  VectorV q_v(13);
  q_v << qv, mat(j, "dtheta_m_rad_s");
  Data d(sys);
  nonlinear_effects(sys, d, pose, theta, q_v);
  const MatrixXd C = mat(j, "C_qv");
  EXPECT_GT(max_abs(C), 1e-3);
  EXPECT_LT(max_abs(C - MatrixXd(d.nle)), 1e-12 * std::fmax(1.0, max_abs(C)));

  FixedBaseModel ground;
  ground.arm = sys.arm;
  Data dg(ground);
  gravity_torques(ground, dg, theta);
  const MatrixXd G = mat(j, "G_fixed_base");
  EXPECT_LT(max_abs(G - MatrixXd(dg.tau)), 1e-12 * std::fmax(1.0, max_abs(G)));
  EXPECT_GT(max_abs(G), 1.0);          // tilted arm in gravity: real torques
  EXPECT_NEAR(G(0), 0.0, 1e-9);        // joint 1 is vertical with the base upright
  // Arm stretched horizontally (joint 2 at 90 deg): joints 2 and 4 carry it, tens of N m.
  const MatrixXd G_flat = mat(model("--theta-deg=0,90,0,0,0,0,0"), "G_fixed_base");
  EXPECT_GT(std::fabs(G_flat(1)), 50.0);
  EXPECT_GT(std::fabs(G_flat(3)), 10.0);
  for (int i : {0, 2, 4, 5, 6}) EXPECT_LT(std::fabs(G_flat(i)), std::fabs(G_flat(3))) << i;
  // Upright arm (all joints zero): near zero (the identified CoMs sit a few mm off the axes).
  const MatrixXd G_up = mat(model("--theta-deg=0,0,0,0,0,0,0"), "G_fixed_base");
  EXPECT_LT(max_abs(G_up), 0.01 * std::fabs(G_flat(1)));
}

TEST(CliModel, OnlyAndPretty) {
  const CliRun compact = run_cli("model --only r_ee_ine,J_d");
  const CliRun pretty = run_cli("model --pretty --only r_ee_ine,J_d");
  ASSERT_EQ(compact.exit_code, 0) << compact.err;
  ASSERT_EQ(pretty.exit_code, 0) << pretty.err;
  EXPECT_EQ(std::count(compact.out.begin(), compact.out.end(), '\n'), 1);
  EXPECT_GT(std::count(pretty.out.begin(), pretty.out.end(), '\n'), 10);
  const json a = json::parse(compact.out), b = json::parse(pretty.out);
  EXPECT_EQ(a, b);
  EXPECT_EQ(a.size(), 2u);
  EXPECT_TRUE(a.contains("r_ee_ine"));
  EXPECT_TRUE(a.contains("J_d"));
  EXPECT_EQ(a.at("J_d"), model().at("J_d"));
}

TEST(CliModel, HelpAndMissingSubcommand) {
  const CliRun help = run_cli("model --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("--theta-deg"), std::string::npos);
  const CliRun none = run_cli("");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_FALSE(none.err.empty());
  EXPECT_NE(none.err.find("Run 'spacehil --help'"), std::string::npos) << none.err;
  // An option error points at the subcommand's help, where its options are (the top level's
  // lists only the subcommands).
  const CliRun both = run_cli("model --theta-deg=0,0,0,0,0,0,0 --theta-rad=0,0,0,0,0,0,0");
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_NE(both.err.find("Run 'spacehil model --help'"), std::string::npos) << both.err;
  const CliRun merge = run_cli("campaign merge --no-such-option");
  EXPECT_EQ(merge.exit_code, 2);
  EXPECT_NE(merge.err.find("Run 'spacehil campaign merge --help'"), std::string::npos) << merge.err;
}

TEST(CliModel, BadInputExitsWithCode2NamingTheOption) {
  struct Case {
    std::string args, option, also;  // `also`: a further word the message must contain
  };
  const std::vector<Case> cases{
      {"--theta-deg 1,2,3", "--theta-deg", "7"},
      {"--theta-deg 1,2,3,4,5,6,7,8", "--theta-deg", "8"},
      {"--theta-deg 1,2,3,4,5,6,nan", "--theta-deg", "finite"},
      {"--theta-deg 1,2,3,4,5,6,NaN", "--theta-deg", "finite"},
      {"--theta-deg 1,2,3,4,5,6,inf", "--theta-deg", "finite"},
      {"--theta-deg 1,2,3,4,5,6,-inf", "--theta-deg", "finite"},
      {"--theta-deg 1e999,2,3,4,5,6,7", "--theta-deg", "range"},
      {"--theta-deg 1,2,abc,4,5,6,7", "--theta-deg", "abc"},
      {"--theta-deg 1,2,3x,4,5,6,7", "--theta-deg", "3x"},
      {"--theta-deg 1,,3,4,5,6,7", "--theta-deg", "empty"},
      {"--theta-deg ''", "--theta-deg", "empty"},
      {"--theta-deg=", "--theta-deg", ""},
      {"--theta-deg 0,130,0,0,0,0,0", "--theta-deg", "limits"},
      {"--theta-deg 0,0,0,0,0,0,-176", "--theta-deg", "limits"},
      {"--theta-rad 3,0,0,0,0,0,0", "--theta-rad", "limits"},
      {"--theta-rad 1,2", "--theta-rad", "7"},
      {"--theta-deg 0,0,0,0,0,0,0 --theta-rad 0,0,0,0,0,0,0", "--theta-deg", "--theta-rad"},
      {"--Theta-s-deg 0,0,0 --Theta-s-rad 0,0,0", "--Theta-s", "exclude"},
      {"--dtheta-deg-s 0,0,0,0,0,0,0 --dtheta-rad-s 0,0,0,0,0,0,0", "--dtheta", "exclude"},
      {"--omega-s-deg-s 0,0,0 --omega-s-rad-s 0,0,0", "--omega-s", "exclude"},
      {"--robot no_such_robot", "--robot", "no_such_robot"},
      {"--r-s 1,2", "--r-s", "3"},
      {"--r-s 1,2,nan", "--r-s", "finite"},
      {"--v-s 1,2,x", "--v-s", "x"},
      {"--Theta-s-deg 1,2,3,4", "--Theta-s-deg", "3"},
      {"--Theta-s-rad 1,inf,3", "--Theta-s-rad", "finite"},
      {"--omega-s-deg-s a,b,c", "--omega-s-deg-s", "number"},
      {"--omega-s-rad-s 1", "--omega-s-rad-s", "3"},
      {"--dtheta-deg-s 1,2", "--dtheta-deg-s", "7"},
      {"--dtheta-rad-s 1,2,3,4,5,6,nan", "--dtheta-rad-s", "finite"},
      {"--only no_such_key", "--only", "no_such_key"},
      {"--no-such-option", "--no-such-option", ""},
  };
  for (const Case& c : cases) {
    const CliRun r = run_cli("model " + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\nstdout: " << r.out << "\nstderr: " << r.err;
    EXPECT_TRUE(r.out.empty()) << c.args << ": " << r.out;
    EXPECT_NE(r.err.find(c.option), std::string::npos) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.also), std::string::npos) << c.args << ": " << r.err;
  }
}

// ---- --scenario: the system and state of a scenario file ------------------------------------

namespace {

namespace fs = std::filesystem;

// The planar arm's scenarios (URDF and DH) in a fresh temporary folder.
struct PlanarScenarios {
  // One folder per process and test: ctest runs the tests of this file in parallel processes,
  // and other checkouts' tests may run on the same machine.
  fs::path dir = fs::temp_directory_path() /
                 ("spacehil_cli_model_scenario_" + std::to_string(::getpid()) + "_" +
                  ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::path urdf, dh;
  PlanarScenarios() {
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::ofstream(dir / "planar3.urdf") << spacehil::test::planar3_urdf();
    urdf = dir / "urdf.yaml";
    dh = dir / "dh.yaml";
    std::ofstream(urdf) << spacehil::test::planar3_urdf_scenario("planar3.urdf");
    std::ofstream(dh) << spacehil::test::planar3_dh_scenario();
  }
  ~PlanarScenarios() { fs::remove_all(dir); }
};

// Joint-space mass matrix of the planar arm on a fixed base, from its definition
// M = sum_k m_k Jv_k^T Jv_k + Izz_k 1_k 1_k^T (links along x, joints about z).
MatrixXd planar_mass_matrix(const std::vector<double>& theta) {
  using spacehil::test::kPlanar3Length;
  using spacehil::test::kPlanar3Mass;
  MatrixXd M = MatrixXd::Zero(3, 3);
  for (int k = 0; k < 3; ++k) {
    // Joint origins and the CoM of link k in the base plane.
    std::vector<Eigen::Vector2d> o(3);
    Eigen::Vector2d p = Eigen::Vector2d::Zero();
    double angle = 0.0;
    for (int j = 0; j <= k; ++j) {
      o[j] = p;
      angle += theta[j];
      const Eigen::Vector2d e(std::cos(angle), std::sin(angle));
      p += (j == k ? 0.5 : 1.0) * kPlanar3Length[j] * e;
    }
    MatrixXd Jv = MatrixXd::Zero(2, 3);
    for (int j = 0; j <= k; ++j) Jv.col(j) << -(p - o[j]).y(), (p - o[j]).x();  // z x (p - o_j)
    const double izz = kPlanar3Mass[k] * kPlanar3Length[k] * kPlanar3Length[k] / 12.0 +
                       spacehil::test::kPlanar3ExtraIzz;
    VectorXd ones = VectorXd::Zero(3);
    ones.head(k + 1).setOnes();
    M += kPlanar3Mass[k] * Jv.transpose() * Jv + izz * ones * ones.transpose();
  }
  return M;
}

}  // namespace

TEST(CliModel, ScenarioArmAsUrdfAndAsDhTableGiveTheClosedForm) {
  const PlanarScenarios files;
  const json u = model("--scenario " + files.urdf.string());
  const json d = model("--scenario " + files.dh.string());
  EXPECT_EQ(u.at("robot"), "planar3");
  EXPECT_EQ(d.at("robot"), "planar3_dh");
  EXPECT_EQ(d.at("theta_m_source").get<std::string>().find("scenario"), 0u);
  for (const char* key : {"r_ee_ine", "R_ine_ee", "r_ee_base", "R_base_ee", "J_s", "J_m", "H2",
                          "H3", "J_d", "M", "C_qv", "G_fixed_base"}) {
    const MatrixXd a = mat(u, key), b = mat(d, key);
    ASSERT_EQ(a.rows(), b.rows()) << key;
    ASSERT_EQ(a.cols(), b.cols()) << key;
    EXPECT_LE(max_abs(a - b), 1e-12 * std::fmax(1.0, max_abs(b))) << key << "\n" << a << "\n" << b;
  }
  // Closed form at the scenario's initial joints (10, 20, 30 deg).
  const std::vector<double> theta = to_rad({10.0, 20.0, 30.0});
  const double* l = spacehil::test::kPlanar3Length;
  const double a1 = theta[0], a12 = a1 + theta[1], a123 = a12 + theta[2];
  const Eigen::Vector3d r(l[0] * std::cos(a1) + l[1] * std::cos(a12) + l[2] * std::cos(a123),
                          l[0] * std::sin(a1) + l[1] * std::sin(a12) + l[2] * std::sin(a123), 0.0);
  for (const json* j : {&u, &d}) {
    EXPECT_LE(max_abs(mat(*j, "r_ee_base") - r), 1e-15) << mat(*j, "r_ee_base");
    EXPECT_LE(max_abs(mat(*j, "R_base_ee") - spacehil::rot_z(a123)), 1e-15);
    const MatrixXd M = mat(*j, "M_m");
    EXPECT_LE(max_abs(M - planar_mass_matrix(theta)), 1e-12) << M;
    // The scenario's satellite (the paper's 100 kg) carries the 6 kg arm.
    EXPECT_NEAR(mat(*j, "M")(0, 0), 106.0, 1e-12);
  }
}

TEST(CliModel, OptionsOverrideTheScenario) {
  const PlanarScenarios files;
  const std::string sc = "--scenario " + files.dh.string();
  const json at_zero = model(sc + " --theta-deg=0,0,0 --only r_ee_base,r_ee_ine,theta_m_source");
  EXPECT_LE(max_abs(mat(at_zero, "r_ee_base") - Eigen::Vector3d(1.2, 0, 0)), 1e-15);
  EXPECT_EQ(at_zero.at("theta_m_source"), "--theta-deg");
  const json moved = model(sc + " --theta-deg=0,0,0 --r-s 0.1,0,0 --only r_ee_ine");
  EXPECT_LE(max_abs(mat(moved, "r_ee_ine") - mat(at_zero, "r_ee_ine") - Eigen::Vector3d(0.1, 0, 0)),
            1e-15);
  // A 3-joint arm takes three angles; --robot and --scenario exclude each other; a bad file is
  // named with its line.
  for (const auto& [args, words] : std::vector<std::pair<std::string, std::vector<std::string>>>{
           {sc + " --theta-deg=0,0,0,0,0,0,0", {"--theta-deg", "3"}},
           {sc + " --robot iiwa14", {"--robot", "--scenario"}},
           {"--scenario " + (files.dir / "missing.yaml").string(), {"--scenario", "missing.yaml"}},
       }) {
    const CliRun r = run_cli("model " + args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    for (const std::string& w : words) EXPECT_NE(r.err.find(w), std::string::npos) << r.err;
  }
  std::ofstream(files.dir / "bad.yaml") << "robot:\n  urdf: planar3.urdf\n  base_link: nope\n"
                                           "  tip_link: ee\n";
  const CliRun bad = run_cli("model --scenario " + (files.dir / "bad.yaml").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("bad.yaml:3:"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("robot.base_link"), std::string::npos) << bad.err;
}
