#pragma once
// Flat integrator states of the two systems and their right-hand sides.
//
// Free-floating system (size 13 + 2n):
//   x = [r_s_ine (3); q_ine_sat = (w, x, y, z) (4); theta_m (n); v_s (3); omega_s (3);
//        dtheta_m (n)]
// i.e. [position; unit quaternion of R_ine_sat; joints; q_v] with q_v = [v_s; omega_s;
// dtheta_m] of eq. 2 (inertial axes) stored contiguously. The paper's state (section 2.3) has
// 12 + 2n entries with ZYX Euler angles in place of the quaternion; to_paper_state converts.
// The quaternion obeys dq/dt = 1/2 [0; omega_s] (x) q (omega in inertial axes, Hamilton
// product), which keeps |q| constant in exact arithmetic; NormalizeAttitude removes the
// integration drift after each accepted step.
//
// Fixed-base arm (size 2n): x = [theta_m (n); dtheta_m (n)].
//
// Entries past these sizes (caller's extra states, e.g. accumulated work) are allowed: the
// derivative functions size dxdt like x and fill only their own part.
#include "spacehil/dynamics/integrators.hpp"
#include "spacehil/model/data.hpp"

namespace spacehil {

// ---- Free-floating system -------------------------------------------------------------------
inline constexpr int floating_state_size(int n) { return 13 + 2 * n; }
namespace floating_index {
inline constexpr int kPosition = 0;    // r_s_ine
inline constexpr int kQuaternion = 3;  // w, x, y, z
inline constexpr int kJoints = 7;      // theta_m
inline constexpr int velocity(int n) { return 7 + n; }         // q_v (6 + n): v_s first
inline constexpr int angular_velocity(int n) { return 10 + n; }  // omega_s
inline constexpr int joint_velocity(int n) { return 13 + n; }    // dtheta_m
}  // namespace floating_index

// x = [r_s; q(R_ine_sat); theta_m; q_v] with n = theta_m.size() (q_v must have 6 + n entries).
// The quaternion is taken with w >= 0.
void pack_floating_state(const SatellitePose& pose, const VectorJ& theta_m, const VectorV& q_v,
                         StateVector& x);
// Inverse of pack_floating_state. R_ine_sat comes from the normalised quaternion, so
// intermediate (stage) states with |q| != 1 still give a rotation matrix.
void unpack_floating_state(const StateVector& x, int n, SatellitePose& pose, VectorJ& theta_m,
                           VectorV& q_v);
// The stored quaternion q_ine_sat, as is (not normalised).
Eigen::Quaterniond satellite_quaternion(const StateVector& x);
// ZYX Euler angles of R_ine_sat (euler_zyx_from_matrix convention).
Vector3d satellite_euler_zyx(const StateVector& x);
// The paper's 12 + 2n state [r_s; Theta_s (ZYX); theta_m; v_s; omega_s; dtheta_m].
void to_paper_state(const StateVector& x, int n, StateVector& paper);
// q <- q / |q| (the projection after each accepted step).
void normalize_attitude(StateVector& x);

// Projection hook for the integrators.
struct NormalizeAttitude {
  void operator()(double /*t*/, StateVector& x) const { normalize_attitude(x); }
};

// Right-hand side of the free-floating system. Owns the Data workspace: allocation-free after
// construction. The model must outlive this object.
class FloatingDynamics {
 public:
  explicit FloatingDynamics(const SystemModel& model);

  const SystemModel& model() const { return *model_; }
  int n() const { return model_->arm.n; }
  int state_size() const { return floating_state_size(model_->arm.n); }

  // dx/dt for joint torques tau and the external wrench on the satellite,
  // wrench = [F_s (at the CoM); tau_s (about the CoM)], inertial axes (eq. 3).
  void derivative(const StateVector& x, const VectorJ& tau, const Vector6d& wrench,
                  StateVector& dxdt);
  void derivative(const StateVector& x, const VectorJ& tau, StateVector& dxdt) {
    derivative(x, tau, Vector6d::Zero(), dxdt);
  }

  // Inputs held constant (zero-order hold) by operator(), the integrator interface.
  VectorJ tau_m;
  Vector6d wrench_s = Vector6d::Zero();
  void operator()(double /*t*/, const StateVector& x, StateVector& dxdt) {
    derivative(x, tau_m, wrench_s, dxdt);
  }

  // Workspace of the last derivative() call: kinematics, mass distribution, H2/H3, M, qdd,
  // body velocities (Data::V) -- at the last evaluated (stage) state, not necessarily the
  // accepted one.
  const Data& data() const { return data_; }
  Data& data() { return data_; }

 private:
  const SystemModel* model_;
  Data data_;
  SatellitePose pose_;
  VectorJ theta_;
  VectorV q_v_, Q_;
};

// ---- Fixed-base arm -------------------------------------------------------------------------
inline constexpr int fixed_base_state_size(int n) { return 2 * n; }

void pack_fixed_base_state(const VectorJ& theta_m, const VectorJ& dtheta_m, StateVector& x);
void unpack_fixed_base_state(const StateVector& x, int n, VectorJ& theta_m, VectorJ& dtheta_m);

class FixedBaseDynamics {
 public:
  explicit FixedBaseDynamics(const FixedBaseModel& model);

  const FixedBaseModel& model() const { return *model_; }
  int n() const { return model_->arm.n; }
  int state_size() const { return fixed_base_state_size(model_->arm.n); }

  void derivative(const StateVector& x, const VectorJ& tau, StateVector& dxdt);

  VectorJ tau_m;  // held constant by operator()
  void operator()(double /*t*/, const StateVector& x, StateVector& dxdt) {
    derivative(x, tau_m, dxdt);
  }

  const Data& data() const { return data_; }
  Data& data() { return data_; }

 private:
  const FixedBaseModel* model_;
  Data data_;
  VectorJ theta_, dtheta_;
};

}  // namespace spacehil
