#include "spacehil/model/data.hpp"

#include "spacehil/model/error.hpp"

namespace spacehil {

Data::Data(int n_joints, bool is_floating) : n(n_joints), floating(is_floating) {
  if (n < 1 || n > kMaxJoints) throw ModelError("Data: number of joints out of range");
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
  R_ine_ee.setIdentity();
  r_ee_ine.setZero();
  I_sat_ine.setZero();
  J_s.setIdentity();
  J_m.setZero(6, n);
  H2.setZero();
  c_sys.setZero();
  I_sys_inv.setZero();
  H3.setZero(6, n);
  H2inv_H3.setZero(6, n);
  J_d.setZero(6, n);
  M.setZero(nv, nv);
  tau.setZero(nv);
  nle.setZero(nv);
  qdd.setZero(nv);
  M_llt = Eigen::LLT<MatrixVV>(nv);
  for (int i = 0; i <= kMaxJoints; ++i) {
    V[i].setZero();
    A[i].setZero();
    f[i].setZero();
  }
}

}  // namespace spacehil
