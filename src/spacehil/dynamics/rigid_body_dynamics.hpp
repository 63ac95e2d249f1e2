#pragma once
// Equation of motion (eq. 4) of the free-floating system and of the fixed-base arm.
// Generalised velocities of the floating system: q_v = [v_s; omega_s; dtheta_m] (eq. 2), v_s of
// the satellite CoM and omega_s, both in inertial axes. Generalised forces: Q = [F_s; tau_s;
// tau_m] (eq. 3), F_s at the CoM and tau_s about it, inertial axes.
#include "spacehil/model/data.hpp"

namespace spacehil {

// ---- Free-floating system (nv = 6 + n) ----
// Mass matrix M = [M_s M_sm; M_sm^T M_m] (composite rigid-body algorithm). M_s = H2, M_sm = H3.
void crba(const SystemModel& model, Data& data, const SatellitePose& pose, const VectorJ& theta_m);
// Inverse dynamics Q = M dq_v + C q_v + G (recursive Newton-Euler), into data.tau.
void rnea(const SystemModel& model, Data& data, const SatellitePose& pose, const VectorJ& theta_m,
          const VectorV& q_v, const VectorV& dq_v);
// C(q) q_v + G (rnea with dq_v = 0), into data.nle.
void nonlinear_effects(const SystemModel& model, Data& data, const SatellitePose& pose,
                       const VectorJ& theta_m, const VectorV& q_v);
// dq_v = M^-1 (Q - C q_v - G), into data.qdd. Serial arms: CRBA (data.M), RNEA (data.nle) and
// a dense LLT; trees: the floating-base articulated-body algorithm (O(n); data.M and data.nle
// are then not updated).
void forward_dynamics(const SystemModel& model, Data& data, const SatellitePose& pose,
                      const VectorJ& theta_m, const VectorV& q_v, const VectorV& Q);

// Eq. 4 with no force on the satellite (a free-floating servicer's motors only): the joint
// torques that give the joints ddtheta_m at (pose, theta_m, q_v). Rows 1-6, M_s a_s + M_sm
// ddtheta + c_s = 0, give the satellite's acceleration a_s (inertial axes); rows 7.., tau_m =
// M_sm^T a_s + M_m ddtheta + c_m. A payload in data is part of the system. No allocation.
void free_floating_joint_torques(const SystemModel& model, Data& data, const SatellitePose& pose,
                                 const VectorJ& theta_m, const VectorV& q_v,
                                 const VectorJ& ddtheta_m, Vector6d& a_s, VectorJ& tau_m);

// ---- Fixed-base arm in gravity (nv = n) ----
void crba(const FixedBaseModel& model, Data& data, const VectorJ& theta_m);
void rnea(const FixedBaseModel& model, Data& data, const VectorJ& theta_m,
          const VectorJ& dtheta_m, const VectorJ& ddtheta_m);
void nonlinear_effects(const FixedBaseModel& model, Data& data, const VectorJ& theta_m,
                       const VectorJ& dtheta_m);
// Gravity torques G_m (joint torques that hold the arm still), into data.tau.
void gravity_torques(const FixedBaseModel& model, Data& data, const VectorJ& theta_m);
void forward_dynamics(const FixedBaseModel& model, Data& data, const VectorJ& theta_m,
                      const VectorJ& dtheta_m, const VectorJ& tau_m);

// ---- Energy (for conservation checks) ----
// Kinetic energy 1/2 q_v^T M q_v from body velocities (no mass matrix); needs
// forward_kinematics and update_mass_distribution (or any dynamics call) at the same state.
double kinetic_energy(const SystemModel& model, const Data& data, const VectorV& q_v);
// Potential energy -sum m_i g . r_com_i (zero when gravity is zero).
double potential_energy(const SystemModel& model, const Data& data);

}  // namespace spacehil
