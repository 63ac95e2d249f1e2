#include "spacehil/dynamics/rigid_body_dynamics.hpp"

#include <Eigen/Cholesky>
#include <array>
#include <cmath>

#include "spacehil/dynamics/momentum.hpp"
#include "spacehil/kinematics/kinematics.hpp"

namespace spacehil {
namespace {

// Spatial vectors: motion (omega; v at r_ref), force (torque about r_ref; force), inertial axes.
inline Vector6d cross_motion(const Vector6d& V, const Vector6d& m) {
  Vector6d out;
  const Vector3d w = V.head<3>(), v = V.tail<3>();
  out.head<3>() = w.cross(m.head<3>());
  out.tail<3>() = w.cross(m.tail<3>()) + v.cross(m.head<3>());
  return out;
}

// Motion of joint j at unit rate: omega = z, v at r_ref = (p_j - r_ref) x z (from FK).
inline const Vector6d& joint_motion(const Data& d, int j) { return d.S_joint[j]; }

// Newton-Euler of one body at its CoM c (relative to r_ref), returned as a force about r_ref.
inline Vector6d body_force(double m, const Vector3d& c, const Matrix3d& I_c, const Vector6d& V,
                           const Vector6d& A) {
  const Vector3d w = V.head<3>();
  const Vector3d v_c = V.tail<3>() + w.cross(c);
  const Vector3d a_c = A.tail<3>() + A.head<3>().cross(c) + w.cross(v_c);
  Vector6d f;
  f.tail<3>() = m * a_c;
  f.head<3>() = I_c * A.head<3>() + w.cross(I_c * w) + c.cross(f.tail<3>());
  return f;
}

// Joint-space part of the CRBA, shared by both models. offset: row/col of joint 0 in M.
// M_ij = S_i . (composite momentum of subtree j at unit rate of joint j) when joint i supports
// body j, else 0 (joints on different branches do not couple).
void crba_joints(Data& d, int offset) {
  for (int j = 0; j < d.n; ++j) {
    const Vector6d& s_j = joint_motion(d, j);
    const Vector3d z = s_j.head<3>(), v_o = s_j.tail<3>();
    const Vector3d L = d.I_sub[j] * z + d.h_sub[j].cross(v_o);
    const Vector3d P = d.m_sub[j] * v_o - d.h_sub[j].cross(z);
    const std::uint32_t ancestors = d.serial ? ~0u : d.support[j];
    for (int i = 0; i <= j; ++i) {
      double Mij = 0.0;
      if (ancestors >> i & 1u) {
        const Vector6d& s_i = joint_motion(d, i);
        Mij = s_i.head<3>().dot(L) + s_i.tail<3>().dot(P);
      }
      d.M(offset + i, offset + j) = Mij;
      d.M(offset + j, offset + i) = Mij;
    }
  }
}

// RNEA over the tree given the base's spatial velocity and acceleration (gravity folded into
// A_base). Writes data.tau[offset + i] and leaves the total force on the base in f[0].
template <class VecQd, class VecQdd>
void rnea_joints(const Arm& arm, Data& d, const Vector6d& V_base, const Vector6d& A_base,
                 const VecQd& qd, const VecQdd& qdd, int offset) {
  d.V[0] = V_base;
  d.A[0] = A_base;
  for (int i = 0; i < arm.n; ++i) {
    const int p = arm.links[i].parent + 1;  // 0: the base
    const Vector6d& s = joint_motion(d, i);
    const Vector6d v_joint = s * qd[i];
    d.V[i + 1] = d.V[p] + v_joint;
    d.A[i + 1] = d.A[p] + s * qdd[i] + cross_motion(d.V[i + 1], v_joint);
    d.f[i + 1] = body_force(d.m_link[i], d.r_com_ine[i] - d.r_ref_ine, d.I_com_ine[i],
                            d.V[i + 1], d.A[i + 1]);
  }
  d.f[0].setZero();
  for (int i = arm.n - 1; i >= 0; --i) {
    d.tau[offset + i] = joint_motion(d, i).dot(d.f[i + 1]);
    d.f[arm.links[i].parent + 1] += d.f[i + 1];
  }
  // f[0]: force the arm exerts through its base, before adding the satellite's own
}

// M qdd = rhs for qdd (in place). Serial arms: Eigen's dense LLT. Trees: Featherstone's LTL
// factorisation (RBDA tables 6.3, 6.4), which only visits ancestor pairs, so the branches'
// zero blocks cost nothing and nothing fills in.
void solve_mass_matrix(Data& d, VectorV& x) {
  if (d.serial) {
    d.M_llt.compute(d.M);
    d.M_llt.solveInPlace(x);
    return;
  }
  const int nv = static_cast<int>(d.M.rows());
  MatrixVV& H = d.M_ltl;
  H = d.M;
  const auto lam = [&d](int k) { return d.lambda[static_cast<std::size_t>(k)]; };
  for (int k = nv - 1; k >= 0; --k) {
    H(k, k) = std::sqrt(H(k, k));
    for (int i = lam(k); i >= 0; i = lam(i)) H(k, i) /= H(k, k);
    for (int i = lam(k); i >= 0; i = lam(i))
      for (int j = i; j >= 0; j = lam(j)) H(i, j) -= H(k, i) * H(k, j);
  }
  for (int i = nv - 1; i >= 0; --i) {  // L^T y = x
    x[i] /= H(i, i);
    for (int j = lam(i); j >= 0; j = lam(j)) x[j] -= H(i, j) * x[i];
  }
  for (int i = 0; i < nv; ++i) {  // L z = y
    for (int j = lam(i); j >= 0; j = lam(j)) x[i] -= H(i, j) * x[j];
    x[i] /= H(i, i);
  }
}

void rnea_floating(const SystemModel& model, Data& d, const VectorV& q_v, const VectorV& dq_v) {
  const Vector3d v_s = q_v.head<3>(), w_s = q_v.segment<3>(3);
  Vector6d V0, A0;
  V0.head<3>() = w_s;
  V0.tail<3>() = v_s;  // r_ref is the satellite CoM
  // Spatial acceleration at the fixed point coinciding with r_s: a_s + v_s x omega_s.
  A0.head<3>() = dq_v.segment<3>(3);
  A0.tail<3>() = dq_v.head<3>() + v_s.cross(w_s) - model.gravity_ine;
  rnea_joints(model.arm, d, V0, A0, q_v.tail(d.n), dq_v.tail(d.n), 6);
  const Vector6d f_sat =
      body_force(model.satellite.mass, Vector3d::Zero(), d.I_sat_ine, V0, A0);
  const Vector6d F = d.f[0] + f_sat;
  d.tau.head<3>() = F.tail<3>();  // F_s
  d.tau.segment<3>(3) = F.head<3>();  // tau_s about the CoM
}

void prepare_floating(const SystemModel& model, Data& d, const SatellitePose& pose,
                      const VectorJ& theta_m) {
  forward_kinematics(model, d, pose, theta_m);
  update_mass_distribution(model.arm, &model.satellite, d);
}

// Spatial inertia about r_ref (inertial axes) of a body of mass m, CoM at c from r_ref and
// I_c about its CoM: [I_c + m [c]x [c]x^T, m [c]x; m [c]x^T, m 1].
inline void spatial_inertia(double m, const Vector3d& c, const Matrix3d& I_c, Matrix6d& I) {
  Matrix3d C;
  C << 0.0, -c.z(), c.y(), c.z(), 0.0, -c.x(), -c.y(), c.x(), 0.0;
  const Vector3d mc = m * c;
  I.topLeftCorner<3, 3>().noalias() = I_c - mc * c.transpose();  // [c]x [c]x^T = |c|^2 1 - c c^T
  I.topLeftCorner<3, 3>().diagonal().array() += mc.dot(c);
  I.topRightCorner<3, 3>() = m * C;
  I.bottomLeftCorner<3, 3>() = -m * C;
  I.bottomRightCorner<3, 3>() = m * Matrix3d::Identity();
}

// Floating-base articulated-body algorithm (RBDA table 9.6) for trees, in inertial axes about
// r_ref (the satellite CoM): every body's quantities are already in one frame, so no link-to-
// link spatial transform is applied, and each body folds into its parent only (O(n) for any
// tree). Gravity is folded into the base's acceleration as in the RNEA. Into data.qdd.
void aba_floating(const SystemModel& model, Data& d, const VectorV& q_v, const VectorV& Q) {
  const int n = d.n;
  std::array<Matrix6d, kMaxJoints + 1> IA;  // articulated inertia; [0]: the satellite
  std::array<Vector6d, kMaxJoints + 1> pA;  // articulated bias force
  std::array<Vector6d, kMaxJoints> U, c;
  std::array<double, kMaxJoints> D_inv, u;
  const Vector3d v_s = q_v.head<3>(), w_s = q_v.segment<3>(3);
  Vector6d& V0 = d.V[0];
  V0 << w_s, v_s;
  IA[0].setZero();
  IA[0].topLeftCorner<3, 3>() = d.I_sat_ine;
  IA[0].bottomRightCorner<3, 3>().diagonal().setConstant(model.satellite.mass);
  pA[0] = body_force(model.satellite.mass, Vector3d::Zero(), d.I_sat_ine, V0, Vector6d::Zero());
  pA[0].head<3>() -= Q.segment<3>(3);  // tau_s about the CoM
  pA[0].tail<3>() -= Q.head<3>();      // F_s
  for (int i = 0; i < n; ++i) {
    const Vector6d& S = joint_motion(d, i);
    const Vector6d v_joint = S * q_v[6 + i];
    d.V[i + 1] = d.V[model.arm.links[i].parent + 1] + v_joint;
    c[i] = cross_motion(d.V[i + 1], v_joint);
    const Vector3d r = d.r_com_ine[i] - d.r_ref_ine;
    spatial_inertia(d.m_link[i], r, d.I_com_ine[i], IA[i + 1]);
    pA[i + 1] = body_force(d.m_link[i], r, d.I_com_ine[i], d.V[i + 1], Vector6d::Zero());
  }
  for (int i = n - 1; i >= 0; --i) {
    const Vector6d& S = joint_motion(d, i);
    U[i].noalias() = IA[i + 1] * S;
    D_inv[i] = 1.0 / S.dot(U[i]);
    u[i] = Q[6 + i] - S.dot(pA[i + 1]);
    // Ia = IA - U U^T / D folded into the parent without forming it: pa = pA + Ia c + U u / D.
    const int p = model.arm.links[i].parent + 1;
    pA[p] += pA[i + 1];
    pA[p].noalias() += IA[i + 1] * c[i];
    pA[p] += (D_inv[i] * (u[i] - U[i].dot(c[i]))) * U[i];
    IA[p] += IA[i + 1];
    IA[p].noalias() -= (D_inv[i] * U[i]) * U[i].transpose();
  }
  Vector6d& A0 = d.A[0];
  A0 = -IA[0].llt().solve(pA[0]);
  for (int i = 0; i < n; ++i) {
    Vector6d& A = d.A[i + 1];
    A = d.A[model.arm.links[i].parent + 1] + c[i];
    const double qdd = D_inv[i] * (u[i] - U[i].dot(A));
    A += joint_motion(d, i) * qdd;
    d.qdd[6 + i] = qdd;
  }
  // Back from the spatial acceleration at the point fixed where the CoM is (gravity folded).
  d.qdd.segment<3>(3) = A0.head<3>();
  d.qdd.head<3>() = A0.tail<3>() - v_s.cross(w_s) + model.gravity_ine;
}

void prepare_fixed(const FixedBaseModel& model, Data& d, const VectorJ& theta_m) {
  forward_kinematics(model, d, theta_m);
  update_mass_distribution(model.arm, nullptr, d);
}

}  // namespace

void crba(const SystemModel& model, Data& d, const SatellitePose& pose, const VectorJ& theta_m) {
  forward_kinematics(model, d, pose, theta_m);
  compute_momentum_blocks(model, d);  // M_s = H2, M_sm = H3; also the mass distribution
  d.M.topLeftCorner<6, 6>() = d.H2;
  d.M.topRightCorner(6, d.n) = d.H3;
  d.M.bottomLeftCorner(d.n, 6) = d.H3.transpose();
  crba_joints(d, 6);
}

void rnea(const SystemModel& model, Data& d, const SatellitePose& pose, const VectorJ& theta_m,
          const VectorV& q_v, const VectorV& dq_v) {
  prepare_floating(model, d, pose, theta_m);
  rnea_floating(model, d, q_v, dq_v);
}

void nonlinear_effects(const SystemModel& model, Data& d, const SatellitePose& pose,
                       const VectorJ& theta_m, const VectorV& q_v) {
  prepare_floating(model, d, pose, theta_m);
  rnea_floating(model, d, q_v, VectorV::Zero(d.n + 6));
  d.nle = d.tau;
}

void forward_dynamics(const SystemModel& model, Data& d, const SatellitePose& pose,
                      const VectorJ& theta_m, const VectorV& q_v, const VectorV& Q) {
  if (!d.serial) {
    forward_kinematics(model, d, pose, theta_m);
    update_mass_distribution(model.arm, &model.satellite, d, false);  // ABA needs no composites
    d.qdd.resize(6 + d.n);
    aba_floating(model, d, q_v, Q);
    return;
  }
  crba(model, d, pose, theta_m);  // kinematics and mass distribution are then current
  rnea_floating(model, d, q_v, VectorV::Zero(d.n + 6));
  d.nle = d.tau;
  d.qdd = Q - d.nle;
  solve_mass_matrix(d, d.qdd);
}

void free_floating_joint_torques(const SystemModel& model, Data& d, const SatellitePose& pose,
                                 const VectorJ& theta_m, const VectorV& q_v,
                                 const VectorJ& ddtheta_m, Vector6d& a_s, VectorJ& tau_m) {
  const int n = d.n;
  crba(model, d, pose, theta_m);
  nonlinear_effects(model, d, pose, theta_m, q_v);
  Vector6d rhs = d.nle.head<6>();
  rhs.noalias() += d.M.topRightCorner(6, n) * ddtheta_m;
  a_s = -d.M.topLeftCorner<6, 6>().ldlt().solve(rhs);
  tau_m = d.nle.tail(n);
  tau_m.noalias() += d.M.bottomLeftCorner(n, 6) * a_s;
  tau_m.noalias() += d.M.bottomRightCorner(n, n) * ddtheta_m;
}

void crba(const FixedBaseModel& model, Data& d, const VectorJ& theta_m) {
  prepare_fixed(model, d, theta_m);
  crba_joints(d, 0);
}

void rnea(const FixedBaseModel& model, Data& d, const VectorJ& theta_m, const VectorJ& dtheta_m,
          const VectorJ& ddtheta_m) {
  prepare_fixed(model, d, theta_m);
  Vector6d A0 = Vector6d::Zero();
  A0.tail<3>() = -model.gravity_ine;
  rnea_joints(model.arm, d, Vector6d::Zero(), A0, dtheta_m, ddtheta_m, 0);
}

void nonlinear_effects(const FixedBaseModel& model, Data& d, const VectorJ& theta_m,
                       const VectorJ& dtheta_m) {
  rnea(model, d, theta_m, dtheta_m, VectorJ::Zero(d.n));
  d.nle = d.tau;
}

void gravity_torques(const FixedBaseModel& model, Data& d, const VectorJ& theta_m) {
  rnea(model, d, theta_m, VectorJ::Zero(d.n), VectorJ::Zero(d.n));
}

void forward_dynamics(const FixedBaseModel& model, Data& d, const VectorJ& theta_m,
                      const VectorJ& dtheta_m, const VectorJ& tau_m) {
  crba(model, d, theta_m);
  Vector6d A0 = Vector6d::Zero();
  A0.tail<3>() = -model.gravity_ine;
  rnea_joints(model.arm, d, Vector6d::Zero(), A0, dtheta_m, VectorJ::Zero(d.n), 0);
  d.nle = d.tau;
  d.qdd = tau_m - d.nle;
  solve_mass_matrix(d, d.qdd);
}

double kinetic_energy(const SystemModel& model, const Data& d, const VectorV& q_v) {
  const Vector3d w_s = q_v.segment<3>(3);
  double T = 0.5 * model.satellite.mass * q_v.head<3>().squaredNorm() +
             0.5 * w_s.dot(d.I_sat_ine * w_s);
  // Body velocities as spatial vectors about r_ref (omega; velocity field at r_ref), summed
  // from the base outwards along each branch.
  std::array<Vector6d, kMaxJoints> V;
  Vector6d V_sat;
  V_sat << w_s, q_v.head<3>();
  for (int i = 0; i < d.n; ++i) {
    const int p = model.arm.links[i].parent;
    V[i] = (p < 0 ? V_sat : V[p]) + d.S_joint[i] * q_v[6 + i];
    const Vector3d w = V[i].head<3>();
    const Vector3d v_c = V[i].tail<3>() + w.cross(d.r_com_ine[i] - d.r_ref_ine);
    T += 0.5 * d.m_link[i] * v_c.squaredNorm() + 0.5 * w.dot(d.I_com_ine[i] * w);
  }
  return T;
}

double potential_energy(const SystemModel& model, const Data& d) {
  double U = -model.satellite.mass * model.gravity_ine.dot(d.sat.r_s_ine);
  for (int i = 0; i < d.n; ++i) U -= d.m_link[i] * model.gravity_ine.dot(d.r_com_ine[i]);
  return U;
}

}  // namespace spacehil
