#include "spacehil/runtime/external_torque.hpp"

#include <cmath>
#include <cstdio>

#include "spacehil/dynamics/rigid_body_dynamics.hpp"
#include "spacehil/kinematics/kinematics.hpp"

namespace spacehil {

void external_torque_gravity(const FixedBaseModel& model, Data& d, const VectorJ& theta,
                             const VectorJ& tau_measured, VectorJ& tau_ext) {
  gravity_torques(model, d, theta);
  tau_ext = d.tau.head(model.arm.n) - tau_measured;
}

void external_torque_dynamics(const FixedBaseModel& model, Data& d, const VectorJ& theta_km2,
                              const VectorJ& theta_km1, const VectorJ& theta_k,
                              const VectorJ& tau_km1, const VectorJ& tau_k, double h0, double h1,
                              VectorJ& tau_ext) {
  const VectorJ v = (theta_k - theta_km2) / (h0 + h1);
  const VectorJ a = (2.0 / (h0 + h1)) * ((theta_k - theta_km1) / h1 - (theta_km1 - theta_km2) / h0);
  rnea(model, d, theta_km1, v, a);
  tau_ext = d.tau.head(model.arm.n) - 0.5 * (tau_km1 + tau_k);
}

void external_torque_wrench(const FixedBaseModel& model, Data& d, const VectorJ& theta,
                            const Vector6d& w_flange, int ee, VectorJ& tau_ext) {
  forward_kinematics(model, d, theta);
  compute_jacobians(d);
  const EndEffectorState& e = d.ee[ee];
  Vector6d w_ine;
  w_ine.head<3>() = e.R_ine_ee * w_flange.head<3>();
  w_ine.tail<3>() = e.R_ine_ee * w_flange.tail<3>();
  tau_ext.noalias() = e.J_m.transpose() * w_ine;
}

std::string compensation_model_mismatch(const Arm& arm, const Arm& model) {
  char buf[256];
  if (model.n != arm.n) {
    std::snprintf(buf, sizeof buf, "has %d joints, the robot %d", model.n, arm.n);
    return buf;
  }
  for (int i = 0; i < arm.n; ++i)
    if (model.links[i].type != arm.links[i].type || model.links[i].parent != arm.links[i].parent) {
      std::snprintf(buf, sizeof buf, "joint %d is not the robot's (type or parent differ)", i + 1);
      return buf;
    }
  FixedBaseModel a, m;
  a.arm = arm;
  m.arm = model;
  Data da(a), dm(m);
  VectorJ q(arm.n);
  for (int k = 0; k < 5; ++k) {
    for (int j = 0; j < arm.n; ++j) q[j] = std::sin(1.7 * k + 0.9 * j);
    forward_kinematics(a, da, q);
    forward_kinematics(m, dm, q);
    const double gap = (da.ee[0].r_ee_ine - dm.ee[0].r_ee_ine).norm();
    if (gap > 1e-4) {
      std::snprintf(buf, sizeof buf,
                    "has other kinematics than the robot (its end effector %.4f m away at the same "
                    "joint angles): it must be a model of the same arm, in the same joint frames",
                    gap);
      return buf;
    }
  }
  return {};
}

}  // namespace spacehil
