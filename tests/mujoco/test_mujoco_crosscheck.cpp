// Cross-check of our rigid-body algorithms against MuJoCo 2.2.2 on the same (MJCF-exported)
// model: mass matrix, bias forces, site Jacobians, momentum matrices, Dynamic Jacobian,
// forward and inverse dynamics of the free-floating system, and the fixed-base arm in gravity.
// MuJoCo recomputes everything from scratch at every state (mj_forward / mj_inverse).
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>

#include "spacehil/dynamics/momentum.hpp"
#include "spacehil/dynamics/rigid_body_dynamics.hpp"
#include "spacehil/io/scenario_yaml.hpp"
#include "spacehil/mujoco/mjcf.hpp"
#include "spacehil/mujoco/mujoco_model.hpp"
#include "spacehil/kinematics/kinematics.hpp"
#include "spacehil/model/builtin.hpp"
#include "spacehil/model/rotations.hpp"
#include "support/test_support.hpp"

namespace spacehil {
namespace {

using mujoco::Matrix6V;
using mujoco::MujocoModel;
using test::rel_error;

constexpr int kStates = 200;
constexpr double kTol = 1e-9;

// Worst relative error (rel_error: max |a - b| / max(1, max |b|), b = MuJoCo) per quantity.
class ErrorLog {
 public:
  explicit ErrorLog(std::string title) : title_(std::move(title)) {}
  void add(const std::string& what, const Eigen::MatrixXd& ours, const Eigen::MatrixXd& mj) {
    ASSERT_EQ(ours.rows(), mj.rows()) << what;
    ASSERT_EQ(ours.cols(), mj.cols()) << what;
    const double e = rel_error(ours, mj);
    Entry& w = worst_[what];
    if (e >= w.rel) {
      w.rel = e;
      w.abs = (ours - mj).cwiseAbs().maxCoeff();
      w.scale = mj.cwiseAbs().maxCoeff();
    }
    EXPECT_LT(e, kTol) << title_ << ": " << what << "\nours:\n" << ours << "\nMuJoCo:\n" << mj;
  }
  ~ErrorLog() {
    std::printf("[MuJoCo cross-check] %s (%d states): worst relative error per quantity\n",
                title_.c_str(), kStates);
    for (const auto& [what, w] : worst_) {
      std::printf("  %-44s rel %.3e  (abs %.3e, |MuJoCo| max %.3e)\n", what.c_str(), w.rel,
                  w.abs, w.scale);
    }
  }

 private:
  struct Entry {
    double rel = 0.0, abs = 0.0, scale = 0.0;
  };
  std::string title_;
  std::map<std::string, Entry> worst_;
};

Eigen::MatrixXd dense(const auto& m) { return Eigen::MatrixXd(m); }

// Non-trivial mount, non-zero gravity and a non-diagonal satellite inertia.
SystemModel mounted_system_in_gravity() {
  SystemModel model = builtin::paper_system();
  model.satellite.r_q_sat = Vector3d(0.35, -0.2, 0.6);
  model.satellite.R_sat_base = matrix_from_euler_zyx(Vector3d(0.3, -0.7, 1.1));
  const Matrix3d R = matrix_from_euler_zyx(Vector3d(-0.4, 0.25, 0.9));
  model.satellite.I_com_sat = R * model.satellite.I_com_sat * R.transpose();
  model.gravity_ine = Vector3d(0.4, -0.3, -9.80665);
  return model;
}

// The 6-joint arm of the shipped example scenarios/file_arm.yaml (a URDF file), mounted and in
// gravity as above: a file arm whose joint axes are not all z.
SystemModel file_arm_system() {
  std::filesystem::path root(__FILE__);
  if (root.is_relative()) root = std::filesystem::current_path() / root;
  root = root.parent_path().parent_path().parent_path();
  SystemModel model = mounted_system_in_gravity();
  model.arm = io::load_scenario_file((root / "scenarios/file_arm.yaml").string()).system.arm;
  return model;
}

FixedBaseModel fixed_arm() {
  FixedBaseModel model;
  model.arm = builtin::iiwa14_paper();
  model.R_ine_base = matrix_from_euler_zyx(Vector3d(0.5, 0.2, -0.1));
  model.r_base_ine = Vector3d(0.1, -0.3, 0.8);
  return model;
}

// Full inertia tensor about the CoM, in body axes, as MuJoCo compiled it.
Matrix3d mujoco_body_inertia(const mjModel* m, int body) {
  const double* q = m->body_iquat + 4 * body;
  const Matrix3d R = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  const Vector3d d = Eigen::Map<const Vector3d>(m->body_inertia + 3 * body);
  return R * d.asDiagonal() * R.transpose();
}

TEST(MuJoCoCrossCheck, MjcfCarriesOurMassPropertiesExactly) {
  for (const SystemModel& model :
       {builtin::paper_system(), mounted_system_in_gravity(), file_arm_system()}) {
    MujocoModel mj(model);
    const mjModel* m = mj.model();
    ASSERT_TRUE(mj.floating());
    ASSERT_EQ(mj.n(), model.arm.n);
    ASSERT_EQ(m->nv, model.nv());
    ASSERT_GE(mj.ee_site(), 0);
    const mujoco::MjcfNames names = mujoco::mjcf_names(model);
    const int sat = mj.id(mjOBJ_BODY, names.satellite_body);
    EXPECT_EQ(m->body_mass[sat], model.satellite.mass);
    double worst = rel_error(mujoco_body_inertia(m, sat), model.satellite.I_com_sat);
    for (int i = 0; i < model.arm.n; ++i) {
      const Link& L = model.arm.links[i];
      const int b = mj.id(mjOBJ_BODY, names.link_bodies[i]);
      EXPECT_EQ(m->body_mass[b], L.inertia.mass) << L.name;
      // body_ipos is com_F as long as MuJoCo's principal frame shares the body origin.
      EXPECT_LT((Eigen::Map<const Vector3d>(m->body_ipos + 3 * b) - L.inertia.com_F).norm(),
                1e-15)
          << L.name;
      const Matrix3d I_mj = mujoco_body_inertia(m, b);
      // Relative to the tensor's own size (the link tensors are ~1e-3 kg m^2).
      const double e = (I_mj - L.inertia.I_com_F).cwiseAbs().maxCoeff() /
                       L.inertia.I_com_F.cwiseAbs().maxCoeff();
      worst = std::max(worst, e);
      EXPECT_LT(e, 1e-12) << L.name << "\nours:\n" << L.inertia.I_com_F << "\nMuJoCo:\n" << I_mj;
    }
    std::printf("[MuJoCo cross-check] compiled inertia tensors vs ours: worst rel %.3e\n", worst);
    // Gravity and disabled contacts.
    for (int k = 0; k < 3; ++k) EXPECT_EQ(m->opt.gravity[k], model.gravity_ine[k]);
    EXPECT_TRUE((m->opt.disableflags & mjDSBL_CONTACT) != 0);
    for (int j = 0; j < m->njnt; ++j) EXPECT_EQ(m->jnt_limited[j], 0);
    for (int k = 0; k < m->nv; ++k) {
      EXPECT_EQ(m->dof_damping[k], 0.0);
      EXPECT_EQ(m->dof_armature[k], 0.0);
      EXPECT_EQ(m->dof_frictionloss[k], 0.0);
    }
  }
}

// Why mjcf_from_model writes principal axes by default: MuJoCo 2.2.2's own diagonalisation of a
// `fullinertia` is accurate to about 1e-8 relative only. Informative; loose bound.
TEST(MuJoCoCrossCheck, FullInertiaAttributeLosesPrecisionInMuJoCo) {
  const SystemModel model = builtin::paper_system();
  mujoco::MjcfOptions opt;
  opt.full_inertia = true;
  MujocoModel mj(mujoco::mjcf_from_model(model, opt));
  const mujoco::MjcfNames names = mujoco::mjcf_names(model);
  double worst = 0.0;
  for (int i = 0; i < model.arm.n; ++i) {
    const Matrix3d& I = model.arm.links[i].inertia.I_com_F;
    const Matrix3d I_mj = mujoco_body_inertia(mj.model(), mj.id(mjOBJ_BODY, names.link_bodies[i]));
    worst = std::max(worst, (I_mj - I).cwiseAbs().maxCoeff() / I.cwiseAbs().maxCoeff());
  }
  std::printf("[MuJoCo cross-check] with fullinertia, MuJoCo's compiled link tensors differ from "
              "ours by up to %.3e relative\n", worst);
  EXPECT_LT(worst, 1e-6);
}

TEST(MuJoCoCrossCheck, SanitisedNames) {
  EXPECT_EQ(mujoco::sanitize_mjcf_name("kuka lbr (iiwa) 14", "x"), "kuka_lbr_iiwa_14");
  EXPECT_EQ(mujoco::sanitize_mjcf_name("<&\">", "fallback"), "fallback");
  SystemModel model = builtin::paper_system();
  model.arm.links[1].name = model.arm.links[0].name;  // duplicates stay distinct
  model.arm.links[2].joint_name = "";
  const mujoco::MjcfNames names = mujoco::mjcf_names(model);
  EXPECT_NE(names.link_bodies[0], names.link_bodies[1]);
  EXPECT_EQ(names.joints[2], "joint_3");
  EXPECT_NO_THROW(MujocoModel{model});
}

TEST(MuJoCoCrossCheck, RejectedMjcfThrowsWithMuJoCosMessage) {
  try {
    MujocoModel bad("<mujoco><worldbody><body><joint type=\"hinge\"/><inertial mass=\"1\" "
                    "pos=\"0 0 0\" diaginertia=\"1 1 5\"/></body></worldbody></mujoco>");
    FAIL() << "MuJoCo accepted an inertia that breaks A + B >= C";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("MuJoCo: "), std::string::npos) << msg;
    EXPECT_NE(msg.find("inertia"), std::string::npos) << msg;
  }
  EXPECT_THROW(MujocoModel("<mujoco><worldbody></wrong></mujoco>"), std::runtime_error);
}

TEST(MuJoCoCrossCheck, StateConversionsRoundTrip) {
  const SystemModel model = mounted_system_in_gravity();
  MujocoModel mj(model);
  for (int s = 0; s < 20; ++s) {
    const SatellitePose pose = test::random_pose();
    const VectorJ theta = test::random_joints(model.arm);
    const VectorV q_v = test::random_vector_v(model.nv());
    mj.set_state(pose, theta, q_v);
    const SatellitePose back = mj.satellite_pose();
    EXPECT_LT(rel_error(back.R_ine_sat, pose.R_ine_sat), 1e-15);
    EXPECT_LT(rel_error(back.r_s_ine, pose.r_s_ine), 1e-15);
    EXPECT_LT(rel_error(mj.joint_positions(), theta), 1e-15);
    EXPECT_LT(rel_error(mj.velocity(), q_v), 1e-15);
    // qvel angular part is the body-frame angular velocity.
    const Vector3d w_body = Eigen::Map<const Vector3d>(mj.data()->qvel + 3);
    EXPECT_LT(rel_error(w_body, pose.R_ine_sat.transpose() * q_v.segment<3>(3)), 1e-15);
    const MatrixVV T = mujoco::velocity_basis(pose.R_ine_sat, model.arm.n);
    EXPECT_LT(rel_error(T * Eigen::Map<const Eigen::VectorXd>(mj.data()->qvel, model.nv()), q_v),
              1e-15);
  }
}

class MuJoCoFloatingCrossCheck : public ::testing::TestWithParam<int> {};

TEST_P(MuJoCoFloatingCrossCheck, AgreesWithOurAlgorithms) {
  const bool mounted = GetParam() == 1;
  const bool file_arm = GetParam() == 2;
  const SystemModel model = file_arm  ? file_arm_system()
                            : mounted ? mounted_system_in_gravity()
                                      : builtin::paper_system();
  const int n = model.arm.n, nv = model.nv();
  MujocoModel mj(model);
  const mjModel* m = mj.model();
  mjData* d = mj.data();
  const int site = mj.ee_site();
  const int sat_body = mj.id(mjOBJ_BODY, mujoco::mjcf_names(model).satellite_body);
  Data data(model);
  ErrorLog log(file_arm  ? "satellite + URDF arm of scenarios/file_arm.yaml, mounted, gravity"
               : mounted ? "satellite + iiwa14, mount r_q=(0.35,-0.2,0.6) rotated, gravity"
                         : "paper_system() (zero gravity, r_q = 0, base Ry(90 deg))");

  double worst_cond = 0.0;
  for (int s = 0; s < kStates; ++s) {
    const SatellitePose pose = test::random_pose(1.0);
    const VectorJ theta = test::random_joints(model.arm);
    const VectorV q_v = test::random_vector_v(nv, 1.0);
    const VectorV Q = test::random_vector_v(nv, 10.0);
    const VectorV dq_v = test::random_vector_v(nv, 2.0);

    // ---- MuJoCo, from scratch ----
    mj.clear_inputs();
    mj.set_state(pose, theta, q_v);
    mj.set_generalized_force(Q);
    mj.forward();
    MatrixVV M_mj;
    mj.mass_matrix(M_mj);
    Matrix6V J_mj;
    mj.site_jacobian(site, J_mj);
    const VectorV bias_mj = mj.bias_force();
    const VectorV qdd_mj = mj.acceleration();
    Matrix3d R_ee_mj;
    Vector3d r_ee_mj;
    mj.site_pose(site, R_ee_mj, r_ee_mj);
    mj_subtreeVel(m, d);
    const Vector3d c_mj = Eigen::Map<const Vector3d>(d->subtree_com + 3 * sat_body);
    const Vector3d P_mj = m->body_subtreemass[sat_body] *
                          Eigen::Map<const Vector3d>(d->subtree_linvel + 3 * sat_body);
    const Vector3d L_mj = Eigen::Map<const Vector3d>(d->subtree_angmom + 3 * sat_body) +
                          (c_mj - pose.r_s_ine).cross(P_mj);  // about the satellite CoM
    mj.set_acceleration(dq_v);
    mj.inverse();
    const VectorV Q_inv_mj = mj.inverse_force();

    // ---- Ours ----
    crba(model, data, pose, theta);
    log.add("mass matrix M (crba vs mj_fullM)", dense(data.M), dense(M_mj));
    {
      const Eigen::JacobiSVD<Eigen::MatrixXd> svd(dense(M_mj));
      worst_cond = std::max(worst_cond, svd.singularValues()(0) /
                                            svd.singularValues()(svd.singularValues().size() - 1));
    }
    nonlinear_effects(model, data, pose, theta, q_v);
    log.add("bias C q_v + G (nle vs qfrc_bias)", dense(data.nle), dense(bias_mj));
    compute_model_plant(model, data, pose, theta);
    log.add("ee position (fk vs site_xpos)", dense(data.ee[0].r_ee_ine), dense(r_ee_mj));
    log.add("ee rotation (fk vs site_xmat)", dense(data.ee[0].R_ine_ee), dense(R_ee_mj));
    log.add("J_s (vs mj_jacSite cols 0..5)", dense(data.ee[0].J_s), dense(J_mj.leftCols<6>()));
    log.add("J_m (vs mj_jacSite cols 6..)", dense(data.ee[0].J_m), dense(J_mj.rightCols(n)));
    log.add("H2 (vs M_mj[0:6,0:6])", dense(data.H2), dense(M_mj.topLeftCorner<6, 6>()));
    log.add("H3 (vs M_mj[0:6,6:])", dense(data.H3), dense(M_mj.topRightCorner(6, n)));
    const Matrix6d M_s = M_mj.topLeftCorner<6, 6>();
    const Eigen::MatrixXd J_d_mj =
        J_mj.rightCols(n) - J_mj.leftCols<6>() * M_s.llt().solve(M_mj.topRightCorner(6, n));
    log.add("J_d (vs J_m - J_s M_s^-1 M_sm, MuJoCo)", dense(data.ee[0].J_d), J_d_mj);
    Vector6d PL_mj;
    PL_mj << P_mj, L_mj;
    log.add("momentum [P; L] (vs mj_subtreeVel)", dense(momentum(data, q_v)), dense(PL_mj));
    forward_dynamics(model, data, pose, theta, q_v, Q);
    log.add("forward dynamics dq_v (vs mj_forward qacc)", dense(data.qdd), dense(qdd_mj));
    rnea(model, data, pose, theta, q_v, dq_v);
    log.add("inverse dynamics Q (rnea vs mj_inverse)", dense(data.tau), dense(Q_inv_mj));
  }
  // Forward dynamics is the only quantity that needs M^-1; its error follows cond(M) * eps.
  std::printf("[MuJoCo cross-check] largest cond(M) over the states: %.3e\n", worst_cond);
}

INSTANTIATE_TEST_SUITE_P(Systems, MuJoCoFloatingCrossCheck, ::testing::Values(0, 1, 2),
                         [](const auto& info) {
                           return info.param == 0   ? std::string("PaperSystem")
                                  : info.param == 1 ? std::string("MountedInGravity")
                                                    : std::string("FileArmInGravity");
                         });

TEST(MuJoCoCrossCheck, FixedBaseArmInGravity) {
  const FixedBaseModel model = fixed_arm();
  const int n = model.arm.n;
  MujocoModel mj(model);
  ASSERT_FALSE(mj.floating());
  ASSERT_EQ(mj.nv(), n);
  const int site = mj.ee_site();
  Data data(model);
  ErrorLog log("fixed-base iiwa14, base rotated/offset, g = 9.80665");
  for (int s = 0; s < kStates; ++s) {
    const VectorJ theta = test::random_joints(model.arm);
    const VectorJ dtheta = test::random_joint_velocities(n, 1.0);
    const VectorJ tau = test::random_joint_velocities(n, 20.0);
    const VectorJ ddtheta = test::random_joint_velocities(n, 2.0);

    // Gravity torques: qfrc_bias at zero velocity.
    mj.clear_inputs();
    mj.set_state(theta, VectorJ::Zero(n));
    mj.forward();
    const VectorV G_mj = mj.bias_force();
    gravity_torques(model, data, theta);
    log.add("gravity torques G (vs qfrc_bias, qvel=0)", dense(data.tau), dense(G_mj));

    // Mass matrix, bias, Jacobian, forward dynamics at a non-zero velocity.
    mj.set_state(theta, dtheta);
    VectorV tau_v(n);
    tau_v = tau;
    mj.set_generalized_force(tau_v);
    mj.forward();
    MatrixVV M_mj;
    mj.mass_matrix(M_mj);
    Matrix6V J_mj;
    mj.site_jacobian(site, J_mj);
    const VectorV bias_mj = mj.bias_force();
    const VectorV qdd_mj = mj.acceleration();
    Matrix3d R_ee_mj;
    Vector3d r_ee_mj;
    mj.site_pose(site, R_ee_mj, r_ee_mj);
    VectorV ddq(n);
    ddq = ddtheta;
    mj.set_acceleration(ddq);
    mj.inverse();
    const VectorV tau_inv_mj = mj.inverse_force();

    crba(model, data, theta);
    log.add("mass matrix M_m (crba vs mj_fullM)", dense(data.M.topLeftCorner(n, n)), dense(M_mj));
    nonlinear_effects(model, data, theta, dtheta);
    log.add("bias C dq + G (nle vs qfrc_bias)", dense(data.nle.head(n)), dense(bias_mj));
    forward_kinematics(model, data, theta);
    compute_jacobians(data);
    log.add("ee position (fk vs site_xpos)", dense(data.ee[0].r_ee_ine), dense(r_ee_mj));
    log.add("ee rotation (fk vs site_xmat)", dense(data.ee[0].R_ine_ee), dense(R_ee_mj));
    log.add("J_m (vs mj_jacSite)", dense(data.ee[0].J_m), dense(J_mj));
    forward_dynamics(model, data, theta, dtheta, tau);
    log.add("forward dynamics ddtheta (vs qacc)", dense(data.qdd.head(n)), dense(qdd_mj));
    rnea(model, data, theta, dtheta, ddtheta);
    log.add("inverse dynamics tau (rnea vs mj_inverse)", dense(data.tau.head(n)),
            dense(tau_inv_mj));
  }
}

}  // namespace
}  // namespace spacehil
