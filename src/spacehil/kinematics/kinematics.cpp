#include "spacehil/kinematics/kinematics.hpp"

#include <cmath>

#include "spacehil/model/rotations.hpp"

namespace spacehil {
namespace {

// One forward sweep from the arm base: parents are stored before their children. Rz(theta) only
// mixes the first two columns.
void tree_kinematics(const Arm& arm, Data& d, const VectorJ& theta) {
  for (int i = 0; i < arm.n; ++i) {
    const Link& L = arm.links[i];
    const bool on_base = L.parent < 0;
    const Matrix3d& R_parent = on_base ? d.R_ine_base : d.R_ine_link[L.parent];
    const Vector3d& r_parent = on_base ? d.r_base_ine : d.r_link_ine[L.parent];
    const Matrix3d R0 = R_parent * L.R_parent_link;
    Matrix3d& R = d.R_ine_link[i];
    Vector3d& r = d.r_link_ine[i];
    r = r_parent + R_parent * L.p_parent_link;
    if (L.type == JointType::Revolute) {
      double s, c;
      ::sincos(theta[i], &s, &c);  // glibc: one call for both
      R.col(0) = c * R0.col(0) + s * R0.col(1);
      R.col(1) = c * R0.col(1) - s * R0.col(0);
      R.col(2) = R0.col(2);
      d.S_joint[i].head<3>() = R.col(2);
      d.S_joint[i].tail<3>() = (r - d.r_ref_ine).cross(R.col(2));
    } else {
      R = R0;
      r += R.col(2) * theta[i];
      d.S_joint[i].head<3>().setZero();
      d.S_joint[i].tail<3>() = R.col(2);
    }
  }
  for (int k = 0; k < arm.n_ee; ++k) {
    const EndEffector& e = arm.end_effectors[k];
    const Matrix3d& R = d.R_ine_link[e.link];
    d.ee[k].R_ine_ee = R * e.R_link_ee;
    d.ee[k].r_ee_ine = d.r_link_ine[e.link] + R * e.p_link_ee;
  }
}

}  // namespace

void forward_kinematics(const SystemModel& model, Data& d, const SatellitePose& pose,
                        const VectorJ& theta_m) {
  d.sat = pose;
  d.r_ref_ine = pose.r_s_ine;
  d.R_ine_base = pose.R_ine_sat * model.satellite.R_sat_base;
  d.r_base_ine = pose.r_s_ine + pose.R_ine_sat * model.satellite.r_q_sat;
  tree_kinematics(model.arm, d, theta_m);
}

void forward_kinematics(const FixedBaseModel& model, Data& d, const VectorJ& theta_m) {
  d.R_ine_base = model.R_ine_base;
  d.r_base_ine = model.r_base_ine;
  d.r_ref_ine = model.r_base_ine;
  tree_kinematics(model.arm, d, theta_m);
}

void compute_jacobians(Data& d) {
  for (int k = 0; k < d.n_ee; ++k) {
    EndEffectorState& e = d.ee[k];
    const std::uint32_t moves = d.support[d.ee_link[k]];
    for (int j = 0; j < d.n; ++j) {
      if (!(moves >> j & 1u)) {
        e.J_m.col(j).setZero();
        continue;
      }
      const Vector3d z = d.R_ine_link[j].col(2);
      if (d.prismatic >> j & 1u) {  // translation along z only
        e.J_m.col(j).head<3>() = z;
        e.J_m.col(j).tail<3>().setZero();
      } else {
        e.J_m.col(j).head<3>() = z.cross(e.r_ee_ine - d.r_link_ine[j]);
        e.J_m.col(j).tail<3>() = z;
      }
    }
    // v_ee = v_s + omega_s x (r_ee - r_s); omega_ee = omega_s.
    e.J_s.setIdentity();
    e.J_s.topRightCorner<3, 3>() = -skew(e.r_ee_ine - d.sat.r_s_ine);
  }
}

void ee_in_base(const Data& d, Matrix3d& R_base_ee, Vector3d& r_ee_base, int ee) {
  R_base_ee = d.R_ine_base.transpose() * d.ee[ee].R_ine_ee;
  r_ee_base = d.R_ine_base.transpose() * (d.ee[ee].r_ee_ine - d.r_base_ine);
}

}  // namespace spacehil
