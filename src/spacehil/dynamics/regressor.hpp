#pragma once
// Joint-torque regressor of the fixed-base arm in gravity, linear in the inertial parameters:
//   tau = Y(theta, dtheta, ddtheta) pi,
// with ten parameters per link in its own frame L_i (Atkeson, An, Hollerbach 1986; the
// Newton-Euler form of Khalil & Dombre 2002, ch. 14):
//   pi_i = [m, m c_x, m c_y, m c_z, I_xx, I_xy, I_xz, I_yy, I_yz, I_zz]
// where c is the centre of mass and I the inertia tensor about the link ORIGIN (not the CoM),
// both in L_i; the parallel-axis term m (c.c 1 - c c^T) is what makes the torques linear in pi.
// Optionally three friction parameters per joint follow all link parameters:
//   tau_f,j = f_v,j dtheta_j + f_c,j tanh(dtheta_j / eps) + f_o,j
// (viscous, smooth Coulomb, offset: the offset absorbs a torque sensor's bias).
// Computed recursively: the forward sweep of the RNEA (velocities and accelerations of every
// link), then each link's 6 x 10 map from its parameters to its Newton-Euler wrench, projected
// onto the axes of the joints that support it. No symbolic expansion; trees work as in rnea().
// Payloads in Data are NOT part of Y: a payload is identified as part of the link carrying it.
//
// Base parameters: many columns of Y are zero or linear combinations of others for every state
// (the first links' unobservable moments, the mass of a link that only translates along a joint
// axis, ...). A numerical reduction (Gautier 1991): Y stacked over random states, QR with column
// pivoting; the first r pivoted columns are independent, the others satisfy Y_d = Y_i beta, so
//   Y pi = Y_i (pi_i + beta pi_d) = Y_b pi_b,   pi_b = K pi,  K = [I beta] (permuted).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "spacehil/model/data.hpp"

namespace spacehil {

inline constexpr int kLinkParameters = 10;
inline constexpr int kFrictionParameters = 3;

using Vector10d = Eigen::Matrix<double, 10, 1>;
using Matrix4d = Eigen::Matrix4d;

struct RegressorOptions {
  bool friction = true;           // append the 3 n friction columns
  double friction_smoothing = 0.01;  // eps [rad/s] of tanh(dtheta / eps) (the test-bed's value)
};

// Columns of Y: 10 n (+ 3 n with friction).
int regressor_columns(int n, const RegressorOptions& options = {});

// Y (n x regressor_columns) at one state. Y must already have that size (no allocation: the
// control loop may call it). Overwrites data's kinematics and RNEA workspace (V, A).
void joint_torque_regressor(const FixedBaseModel& model, Data& data, const VectorJ& theta,
                            const VectorJ& dtheta, const VectorJ& ddtheta,
                            Eigen::Ref<Eigen::MatrixXd> Y, const RegressorOptions& options = {});

// ---- Parameters <-> mass properties ----
Vector10d link_parameters(const RigidBodyInertia& body);
// Inverse of link_parameters; mass must be > 0 (throws ModelError otherwise).
RigidBodyInertia inertia_from_parameters(const Vector10d& pi);
// The arm's 10 n parameters, link by link.
Eigen::VectorXd inertial_parameters(const Arm& arm);
// Writes 10 n parameters back into the links (throws ModelError for a non-positive mass).
void set_inertial_parameters(Arm& arm, const Eigen::VectorXd& pi);
// Pseudo-inertia J = [0.5 tr(I) 1 - I, h; h^T, m] (Wensing, Kim, Slotine 2017): the body is
// physical (a non-negative mass density can produce it) iff J is positive semi-definite; this
// implies m > 0, a positive-definite I_c and the triangle inequality.
Matrix4d pseudo_inertia(const Vector10d& pi);
Vector10d parameters_from_pseudo_inertia(const Matrix4d& J);
// Smallest eigenvalue of the pseudo-inertia (> 0: physically consistent).
double pseudo_inertia_min_eigenvalue(const Vector10d& pi);

// ---- Base parameters ----
struct BaseParameters {
  int columns = 0;            // of the full regressor
  int rank = 0;               // number of base parameters r
  std::vector<int> independent;  // full-regressor columns kept, in base-parameter order
  std::vector<int> dependent;    // the others
  Eigen::MatrixXd beta;          // r x (columns - r): pi_b = pi[independent] + beta pi[dependent]
  Eigen::MatrixXd K;             // r x columns: pi_b = K pi
  double tolerance = 0.0;        // |R_kk| below tolerance * |R_00| counts as zero
  // Y_b (n x r) from a full Y (n x columns).
  void reduce(const Eigen::Ref<const Eigen::MatrixXd>& Y, Eigen::Ref<Eigen::MatrixXd> Y_b) const;
  Eigen::VectorXd base(const Eigen::VectorXd& pi) const { return K * pi; }
};

// Numerical reduction on `samples` random states (joint angles uniform inside the position
// limits, or +-pi where unlimited; rates uniform in +-velocity_max capped to 3 rad/s;
// accelerations in +-10 rad/s^2), deterministic in `seed`.
BaseParameters base_parameters(const FixedBaseModel& model, const RegressorOptions& options = {},
                               int samples = 60, std::uint64_t seed = 1, double tolerance = 1e-8);

}  // namespace spacehil
