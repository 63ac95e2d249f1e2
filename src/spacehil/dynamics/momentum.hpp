#pragma once
// Momentum of the free-floating system and the Dynamic Jacobian (eqs. 6-8), computed from
// composite inertias (no mass matrix needed). Momentum is taken about the satellite CoM r_s,
// in inertial axes; with P = 0 it equals the angular momentum about any point.
#include "spacehil/model/data.hpp"

namespace spacehil {

// Link CoMs and inertias in inertial axes, then (composites = true) the composite bodies
// i..n-1 about data.r_ref_ine. Needs forward_kinematics.
void update_mass_distribution(const Arm& arm, const Satellite* satellite, Data& data,
                              bool composites = true);

// H2 (6x6) and H3 (6xn) of eq. 6, and what solve_H2 needs. Needs forward_kinematics.
void compute_momentum_matrices(const SystemModel& model, Data& data);
// The same without factorising H2 (the mass matrix needs only the blocks).
void compute_momentum_blocks(const SystemModel& model, Data& data);

// x = H2^-1 y for y = [P; L]. With c the system CoM relative to r_s and I_c the inertia about
// it: omega = I_c^-1 (L - c x P), v = P / m + c x omega (a 3x3 solve instead of a 6x6 one).
// Needs compute_momentum_matrices.
inline Vector6d solve_H2(const Data& d, const Vector6d& y) {
  Vector6d x;
  const Vector3d P = y.head<3>();
  x.tail<3>() = d.I_sys_inv * (y.tail<3>() - d.c_sys.cross(P));
  x.head<3>() = P / d.m_total + d.c_sys.cross(x.tail<3>());
  return x;
}

// J_d = J_m - J_s H2^-1 H3 (eq. 8). Needs compute_jacobians and compute_momentum_matrices.
void compute_dynamic_jacobian(Data& data);

// Everything the model plant needs each cycle: FK, J_s, J_m, H2, H3, J_d.
void compute_model_plant(const SystemModel& model, Data& data, const SatellitePose& pose,
                         const VectorJ& theta_m);

// [v_s; omega_s] = -H2^-1 H3 dtheta_m (eq. 7). Needs compute_momentum_matrices.
Vector6d satellite_velocity(const Data& data, const VectorJ& dtheta_m);

// [P; L] = H2 [v_s; omega_s] + H3 dtheta_m (eq. 6), L about the satellite CoM.
Vector6d momentum(const Data& data, const VectorV& q_v);

}  // namespace spacehil
