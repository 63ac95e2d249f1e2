// The motion after a grasp (issue 14, docs/capture.md) against MuJoCo: the servicer with the
// target attached, integrated by our model plant (eq. 7 in its general form with the grasp's
// momentum, the target as a payload merged by the parallel-axis theorem), against a MuJoCo
// free-floating model of the same system (free joint at the satellite, the target a body welded
// to the end effector, merged by MuJoCo's own rules), both along the same joint trajectory.
//
// MuJoCo's side uses MuJoCo's dynamics only: the joints follow the plant's path (linear between
// the samples, as the plant assumes), the satellite accelerates as the first six rows of
// M ddq + c = 0 say with MuJoCo's M and bias forces, and at each sample, where the joint rates
// jump, the satellite's velocity jumps so that those rows' generalised momentum is kept
// (M_ss dv_s = -M_sm d(dtheta)). RK4 on the configuration manifold (mj_integratePos).
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

#include "spacehil/model/builtin.hpp"
#include "spacehil/model/rotations.hpp"
#include "spacehil/mujoco/mujoco_model.hpp"
#include "spacehil/plant/model_plant.hpp"

using namespace spacehil;

namespace {

VectorJ joints_at(const VectorJ& theta0, double t) {
  VectorJ th = theta0;
  for (int j = 0; j < th.size(); ++j) {
    const double A = 0.25 / (1 + j), w = 0.7 + 0.25 * j, phi = 0.3 * j;
    th[j] += A * (std::sin(w * t + phi) - std::sin(phi));
  }
  return th;
}

// MuJoCo's free-floating system with the joints prescribed: the satellite integrated alone.
class PrescribedJoints {
 public:
  PrescribedJoints(mujoco::MujocoModel& mj) : mj_(mj), m_(mj.model()), d_(mj.data()) {
    nv_ = m_->nv;
    M_.resize(nv_, nv_);
  }
  // Satellite accelerations (6) at the state in d_ with zero joint accelerations.
  Vector6d satellite_acceleration() {
    mj_forward(m_, d_);
    full_mass_matrix();
    Vector6d bias;
    for (int i = 0; i < 6; ++i) bias[i] = d_->qfrc_bias[i];
    return -M_.topLeftCorner<6, 6>().ldlt().solve(bias);
  }
  // Joint rates change by `jump`: the satellite's velocity changes to keep the free rows'
  // generalised momentum (an impulse on the joints only).
  void jump_joint_rates(const VectorJ& jump) {
    mj_forward(m_, d_);
    full_mass_matrix();
    const int n = nv_ - 6;
    const Vector6d dv = -M_.topLeftCorner<6, 6>().ldlt().solve(M_.topRightCorner(6, n) * jump);
    for (int i = 0; i < 6; ++i) d_->qvel[i] += dv[i];
    for (int j = 0; j < n; ++j) d_->qvel[6 + j] += jump[j];
  }
  // One RK4 step of h with the joint rates held (their accelerations zero).
  void step(double h) {
    const int nq = m_->nq;
    std::vector<double> q0(d_->qpos, d_->qpos + nq), v0(d_->qvel, d_->qvel + nv_);
    std::vector<double> kv[4], ka[4];
    const double c[4] = {0.0, 0.5, 0.5, 1.0}, b[4] = {1.0 / 6, 1.0 / 3, 1.0 / 3, 1.0 / 6};
    for (int s = 0; s < 4; ++s) {
      if (s > 0) {
        std::vector<double> dq(static_cast<std::size_t>(nv_));
        for (int i = 0; i < nv_; ++i) {
          dq[static_cast<std::size_t>(i)] = kv[s - 1][static_cast<std::size_t>(i)];
          d_->qvel[i] = v0[static_cast<std::size_t>(i)] + c[s] * h * ka[s - 1][static_cast<std::size_t>(i)];
        }
        mju_copy(d_->qpos, q0.data(), nq);
        mj_integratePos(m_, d_->qpos, dq.data(), c[s] * h);
      }
      const Vector6d a = satellite_acceleration();
      kv[s].assign(d_->qvel, d_->qvel + nv_);
      ka[s].assign(static_cast<std::size_t>(nv_), 0.0);
      for (int i = 0; i < 6; ++i) ka[s][static_cast<std::size_t>(i)] = a[i];
    }
    std::vector<double> dq(static_cast<std::size_t>(nv_));
    for (int i = 0; i < nv_; ++i) {
      double v = 0.0, acc = 0.0;
      for (int s = 0; s < 4; ++s) {
        v += b[s] * kv[s][static_cast<std::size_t>(i)];
        acc += b[s] * ka[s][static_cast<std::size_t>(i)];
      }
      dq[static_cast<std::size_t>(i)] = v;
      d_->qvel[i] = v0[static_cast<std::size_t>(i)] + h * acc;
    }
    mju_copy(d_->qpos, q0.data(), nq);
    mj_integratePos(m_, d_->qpos, dq.data(), h);
    mju_normalize4(d_->qpos + 3);
  }

 private:
  void full_mass_matrix() {
    std::vector<mjtNum> dense(static_cast<std::size_t>(nv_ * nv_));
    mj_fullM(m_, dense.data(), d_->qM);
    for (int i = 0; i < nv_; ++i)
      for (int j = 0; j < nv_; ++j) M_(i, j) = dense[static_cast<std::size_t>(i * nv_ + j)];
  }
  mujoco::MujocoModel& mj_;
  mjModel* m_;
  mjData* d_;
  int nv_ = 0;
  Eigen::MatrixXd M_;
};

// From the quaternion (atan2): accurate near zero, where acos of the trace bottoms out at
// ~2e-8 rad of round-off.
double rotation_angle(const Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return 2.0 * std::atan2(q.vec().norm(), std::abs(q.w()));
}

}  // namespace

struct Agreement {
  double position = 0.0, attitude = 0.0, turned = 0.0;  // m, rad, rad
};

// The plant at period dt against MuJoCo along the same joint samples, from the grasp at 0.5 s
// to 6 s.
Agreement post_grasp_agreement(double dt) {
  Agreement out;
  const SystemModel model = builtin::paper_system();
  const VectorJ theta0 = builtin::paper_scenario().theta_initial;
  const double t_grasp = 0.5, t_end = 6.0;
  ModelPlant plant(model, PlantOptions{});
  SatellitePose pose0;
  pose0.r_s_ine = Vector3d(0.1, -0.2, 0.05);
  pose0.R_ine_sat = rot_z(0.4) * rot_y(-0.3);
  plant.reset(pose0, theta0);
  int k = 0;
  for (; (k + 1) * dt <= t_grasp + 1e-12; ++k) EXPECT_TRUE(plant.update(joints_at(theta0, (k + 1) * dt), dt));

  // The target: 60 kg, tumbling, its CoM 0.35 m beyond the flange.
  const EndEffectorState& e = plant.output().ee[0];
  const double mass = 60.0;
  const Matrix3d I_body = Vector3d(2.0, 2.5, 3.5).asDiagonal();
  const Matrix3d R_t = e.R_ine_ee * rot_x(0.3) * rot_z(-0.7);
  const Vector3d r_t = e.r_ee_ine + e.R_ine_ee * Vector3d(0.03, -0.02, 0.35);
  const Vector3d v_t(0.01, -0.02, 0.005), w_t(0.02, -0.05, 0.08);
  const Vector3d P_t = mass * v_t;
  const Vector3d L_t = R_t * I_body * R_t.transpose() * w_t + r_t.cross(P_t);
  EXPECT_TRUE(plant.capture(0, mass, r_t, R_t, I_body, P_t, L_t));
  const Vector3d P = plant.output().P_ine, L = plant.output().L_ine;

  // MuJoCo: the target welded to the flange where it was grasped.
  mujoco::MjcfOptions mo;
  mo.motors = false;
  mo.payload_ee = 0;
  mo.payload.mass = mass;
  mo.payload.com_F = e.R_ine_ee.transpose() * (r_t - e.r_ee_ine);
  const Matrix3d R_ee_t = e.R_ine_ee.transpose() * R_t;
  mo.payload.I_com_F = R_ee_t * I_body * R_ee_t.transpose();
  mujoco::MujocoModel mj(model, mo);
  VectorV q_v(6 + model.arm.n);
  q_v << plant.output().v_s_ine, plant.output().omega_s_ine, plant.joint_rates();
  mj.set_state(plant.output().satellite, joints_at(theta0, k * dt), q_v);
  // MuJoCo's own momentum of that state (subtree of the satellite) is the plant's after the grasp.
  mj_forward(mj.model(), mj.data());
  mj_subtreeVel(mj.model(), mj.data());
  const mjData* d = mj.data();
  const double m_sys = mj.model()->body_subtreemass[1];
  const Vector3d c(d->subtree_com[3], d->subtree_com[4], d->subtree_com[5]);
  const Vector3d P_mj = m_sys * Vector3d(d->subtree_linvel[3], d->subtree_linvel[4], d->subtree_linvel[5]);
  const Vector3d L_mj = Vector3d(d->subtree_angmom[3], d->subtree_angmom[4], d->subtree_angmom[5]) + c.cross(P_mj);
  EXPECT_LT((P_mj - P).norm(), 1e-9 * P.norm());
  EXPECT_LT((L_mj - L).norm(), 1e-9 * L.norm());

  PrescribedJoints sim(mj);
  VectorJ rate_prev = plant.joint_rates();
  for (; (k + 1) * dt <= t_end + 1e-12; ++k) {
    const VectorJ th0 = joints_at(theta0, k * dt), th1 = joints_at(theta0, (k + 1) * dt);
    const VectorJ rate = (th1 - th0) / dt;
    sim.jump_joint_rates(rate - rate_prev);
    sim.step(dt);
    rate_prev = rate;
    EXPECT_TRUE(plant.update(th1, dt));
    const SatellitePose ps = plant.output().satellite, ms = mj.satellite_pose();
    out.position = std::max(out.position, (ps.r_s_ine - ms.r_s_ine).norm());
    out.attitude = std::max(out.attitude, rotation_angle(ps.R_ine_sat.transpose() * ms.R_ine_sat));
    out.turned = std::max(out.turned, rotation_angle(pose0.R_ine_sat.transpose() * ms.R_ine_sat));
  }
  std::printf("[post-grasp] dt %.4f s, %.1f s after the grasp: satellite position within %.2e m, "
              "attitude within %.2e rad (it turned by %.3f rad)\n",
              dt, t_end - t_grasp, out.position, out.attitude, out.turned);
  return out;
}

TEST(PostGraspMotion, PlantAgreesWithAMujocoModelOfServicerAndWeldedTarget) {
  const Agreement a = post_grasp_agreement(0.005), b = post_grasp_agreement(0.0025);
  EXPECT_GT(a.turned, 0.05);  // the momentum turns the stack: a real test of the general form
  EXPECT_LT(a.position, 1e-9);
  EXPECT_LT(a.attitude, 5e-8);
  // What is left is the integration's: halving the period divides both by ~4 (second order:
  // the attitude updates on the rotation group of the two RK4s differ at that order).
  EXPECT_GT(a.position / b.position, 3.0);
  EXPECT_GT(a.attitude / b.attitude, 3.0);
}
