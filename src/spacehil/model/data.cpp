#include "spacehil/model/data.hpp"

#include "spacehil/model/error.hpp"

namespace spacehil {

Data::Data(const Arm& arm, bool is_floating) : Data(arm.n, is_floating) {
  if (arm.n_ee < 1 || arm.n_ee > kMaxEndEffectors)
    throw ModelError("Data: number of end effectors out of range");
  n_ee = arm.n_ee;
  for (int b = 0; b < n; ++b) {
    const int p = arm.links[b].parent;
    if (p < -1 || p >= b) throw ModelError("Data: links must be stored parents first");
    serial = serial && p == b - 1;
    support[b] = (p < 0 ? 0u : support[p]) | (1u << b);
    if (arm.links[b].type == JointType::Prismatic) prismatic |= 1u << b;
  }
  const int base = floating ? 6 : 0;
  for (int b = 0; b < n; ++b) {
    const int p = arm.links[b].parent;
    lambda[static_cast<std::size_t>(base + b)] = p < 0 ? base - 1 : base + p;
  }
  for (int k = 0; k < n_ee; ++k) {
    ee_link[k] = arm.end_effectors[k].link;
    if (ee_link[k] < 0 || ee_link[k] >= n) throw ModelError("Data: end effector names no link");
  }
}

Data::Data(int n_joints, bool is_floating) : n(n_joints), floating(is_floating) {
  if (n < 1 || n > kMaxJoints) throw ModelError("Data: number of joints out of range");
  static_assert(kMaxJoints <= 32, "support masks are 32 bits");
  for (int b = 0; b < n; ++b) support[b] = (b == 0 ? 0u : support[b - 1]) | (1u << b);
  for (int k = 0; k < (floating ? 6 : 0) + n; ++k) lambda[static_cast<std::size_t>(k)] = k - 1;
  ee_link.fill(n - 1);
  const int nv = floating ? 6 + n : n;
  r_ref_ine.setZero();
  R_ine_base.setIdentity();
  r_base_ine.setZero();
  for (int i = 0; i < kMaxJoints; ++i) {
    R_ine_link[i].setIdentity();
    r_link_ine[i].setZero();
    S_joint[i].setZero();
    r_com_ine[i].setZero();
    I_com_ine[i].setZero();
  }
  for (auto& h : h_sub) h.setZero();
  for (auto& I : I_sub) I.setZero();
  for (EndEffectorState& e : ee) {
    e.J_m.setZero(6, n);
    e.J_d.setZero(6, n);
  }
  I_sat_ine.setZero();
  H2.setZero();
  c_sys.setZero();
  I_sys_inv.setZero();
  H3.setZero(6, n);
  H2inv_H3.setZero(6, n);
  M.setZero(nv, nv);
  tau.setZero(nv);
  nle.setZero(nv);
  qdd.setZero(nv);
  M_llt = Eigen::LLT<MatrixVV>(nv);
  M_ltl.setZero(nv, nv);
  // Velocity coordinates: the base's six as a chain, then each joint under its parent link's
  // joint (a root link under the last base coordinate).
  const int base = floating ? 6 : 0;
  for (int k = 0; k < base; ++k) lambda[static_cast<std::size_t>(k)] = k - 1;
  for (int i = 0; i <= kMaxJoints; ++i) {
    V[i].setZero();
    A[i].setZero();
    f[i].setZero();
  }
}

}  // namespace spacehil
