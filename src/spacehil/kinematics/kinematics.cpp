#include "spacehil/kinematics/kinematics.hpp"

#include <cmath>

#include "spacehil/model/rotations.hpp"

namespace spacehil {
namespace {

// Walks the chain from the arm base. Rz(theta) only mixes the first two columns.
void chain_kinematics(const Arm& arm, Data& d, const VectorJ& theta) {
  Matrix3d R_parent = d.R_ine_base;
  Vector3d r_parent = d.r_base_ine;
  for (int i = 0; i < arm.n; ++i) {
    const Link& L = arm.links[i];
    const Matrix3d R0 = R_parent * L.R_parent_link;
    double s, c;
    ::sincos(theta[i], &s, &c);  // glibc: one call for both
    Matrix3d& R = d.R_ine_link[i];
    R.col(0) = c * R0.col(0) + s * R0.col(1);
    R.col(1) = c * R0.col(1) - s * R0.col(0);
    R.col(2) = R0.col(2);
    d.r_link_ine[i] = r_parent + R_parent * L.p_parent_link;
    d.S_joint[i].head<3>() = R.col(2);
    d.S_joint[i].tail<3>() = (d.r_link_ine[i] - d.r_ref_ine).cross(R.col(2));
    R_parent = R;
    r_parent = d.r_link_ine[i];
  }
  d.R_ine_ee = R_parent * arm.R_last_ee;
  d.r_ee_ine = r_parent + R_parent * arm.p_last_ee;
}

}  // namespace

void forward_kinematics(const SystemModel& model, Data& d, const SatellitePose& pose,
                        const VectorJ& theta_m) {
  d.sat = pose;
  d.r_ref_ine = pose.r_s_ine;
  d.R_ine_base = pose.R_ine_sat * model.satellite.R_sat_base;
  d.r_base_ine = pose.r_s_ine + pose.R_ine_sat * model.satellite.r_q_sat;
  chain_kinematics(model.arm, d, theta_m);
}

void forward_kinematics(const FixedBaseModel& model, Data& d, const VectorJ& theta_m) {
  d.R_ine_base = model.R_ine_base;
  d.r_base_ine = model.r_base_ine;
  d.r_ref_ine = model.r_base_ine;
  chain_kinematics(model.arm, d, theta_m);
}

void compute_jacobians(Data& d) {
  for (int j = 0; j < d.n; ++j) {
    const Vector3d z = d.R_ine_link[j].col(2);
    d.J_m.col(j).head<3>() = z.cross(d.r_ee_ine - d.r_link_ine[j]);
    d.J_m.col(j).tail<3>() = z;
  }
  // v_ee = v_s + omega_s x (r_ee - r_s); omega_ee = omega_s.
  d.J_s.setIdentity();
  d.J_s.topRightCorner<3, 3>() = -skew(d.r_ee_ine - d.sat.r_s_ine);
}

void ee_in_base(const Data& d, Matrix3d& R_base_ee, Vector3d& r_ee_base) {
  R_base_ee = d.R_ine_base.transpose() * d.R_ine_ee;
  r_ee_base = d.R_ine_base.transpose() * (d.r_ee_ine - d.r_base_ine);
}

}  // namespace spacehil
