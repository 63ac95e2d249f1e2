#include "spacehil/dynamics/momentum.hpp"

#include "spacehil/kinematics/kinematics.hpp"
#include "spacehil/model/rotations.hpp"

namespace spacehil {
namespace {

// Adds body b (mass m, CoM c, inertia I_c about c, inertial axes) to body a: the combined
// CoM and the inertia about it (parallel-axis theorem on both).
void merge_body(double& m_a, Vector3d& c_a, Matrix3d& I_a, double m_b, const Vector3d& c_b,
                const Matrix3d& I_b) {
  const double m = m_a + m_b;
  const Vector3d c = (m_a * c_a + m_b * c_b) / m;
  auto shift = [](double mass, const Vector3d& d) {
    Matrix3d S = -mass * d * d.transpose();
    S.diagonal().array() += mass * d.squaredNorm();
    return S;
  };
  I_a = I_a + shift(m_a, c_a - c) + I_b + shift(m_b, c_b - c);
  m_a = m;
  c_a = c;
}

}  // namespace

void update_mass_distribution(const Arm& arm, const Satellite* satellite, Data& d,
                              bool composites) {
  const int n = arm.n;
  for (int i = 0; composites && i <= n; ++i) {
    d.m_sub[i] = 0.0;
    d.h_sub[i].setZero();
    d.I_sub[i].setZero();
  }
  bool carrying = false;
  for (int k = 0; k < d.n_ee; ++k) carrying = carrying || d.payload[k].attached;
  // Children after parents: one backward sweep finishes every subtree (own body plus the
  // children already added) before adding it to its parent; the roots go to index n.
  for (int i = n - 1; i >= 0; --i) {
    const RigidBodyInertia& b = arm.links[i].inertia;
    const Matrix3d& R = d.R_ine_link[i];
    double m = b.mass;
    d.r_com_ine[i] = d.r_link_ine[i] + R * b.com_F;
    d.I_com_ine[i] = R * b.I_com_F * R.transpose();
    if (carrying) {
      for (int k = 0; k < d.n_ee; ++k) {
        const Payload& p = d.payload[k];
        if (!p.attached || d.ee_link[k] != i) continue;
        const Matrix3d& Re = d.ee[k].R_ine_ee;
        merge_body(m, d.r_com_ine[i], d.I_com_ine[i], p.inertia.mass,
                   d.ee[k].r_ee_ine + Re * p.inertia.com_F, Re * p.inertia.I_com_F * Re.transpose());
      }
    }
    d.m_link[i] = m;
    if (!composites) continue;
    const Vector3d c = d.r_com_ine[i] - d.r_ref_ine;
    // Parallel-axis theorem: I_o = I_c + m (|c|^2 1 - c c^T).
    Matrix3d I_o = d.I_com_ine[i] - m * c * c.transpose();
    I_o.diagonal().array() += m * c.squaredNorm();
    d.m_sub[i] += m;
    d.h_sub[i] += m * c;
    d.I_sub[i] += I_o;
    const int p = arm.links[i].parent < 0 ? n : arm.links[i].parent;
    d.m_sub[p] += d.m_sub[i];
    d.h_sub[p] += d.h_sub[i];
    d.I_sub[p] += d.I_sub[i];
  }
  if (satellite != nullptr) {
    d.I_sat_ine = d.sat.R_ine_sat * satellite->I_com_sat * d.sat.R_ine_sat.transpose();
  }
}

void compute_momentum_blocks(const SystemModel& model, Data& d) {
  update_mass_distribution(model.arm, &model.satellite, d);
  const int n = d.n;
  const double m_tot = model.satellite.mass + d.m_sub[n];
  const Vector3d& h = d.h_sub[n];  // satellite CoM is the reference point: adds nothing
  d.H2.topLeftCorner<3, 3>() = m_tot * Matrix3d::Identity();
  d.H2.topRightCorner<3, 3>() = -skew(h);
  d.H2.bottomLeftCorner<3, 3>() = skew(h);
  d.H2.bottomRightCorner<3, 3>() = d.I_sat_ine + d.I_sub[n];
  // Column j: momentum of the subtree moved by joint j at unit rate (eq. 6).
  for (int j = 0; j < n; ++j) {
    const Vector3d z = d.S_joint[j].head<3>();
    const Vector3d v_o = d.S_joint[j].tail<3>();
    d.H3.col(j).head<3>() = d.m_sub[j] * v_o - d.h_sub[j].cross(z);  // P
    d.H3.col(j).tail<3>() = d.I_sub[j] * z + d.h_sub[j].cross(v_o);  // L about r_s
  }
}

void compute_momentum_matrices(const SystemModel& model, Data& d) {
  compute_momentum_blocks(model, d);
  d.m_total = d.H2(0, 0);
  d.c_sys = d.h_sub[d.n] / d.m_total;
  // Parallel-axis theorem back to the system CoM: I_c = I_rs - m (|c|^2 1 - c c^T).
  Matrix3d I_c = d.H2.bottomRightCorner<3, 3>() + d.m_total * d.c_sys * d.c_sys.transpose();
  I_c.diagonal().array() -= d.m_total * d.c_sys.squaredNorm();
  d.I_sys_inv = I_c.inverse();
}

void compute_dynamic_jacobian(Data& d) {
  for (int j = 0; j < d.n; ++j) d.H2inv_H3.col(j) = solve_H2(d, d.H3.col(j));
  for (int k = 0; k < d.n_ee; ++k) {
    EndEffectorState& e = d.ee[k];
    const Vector3d r = e.r_ee_ine - d.sat.r_s_ine;
    for (int j = 0; j < d.n; ++j) {
      const Vector3d X_v = d.H2inv_H3.col(j).head<3>();
      const Vector3d X_w = d.H2inv_H3.col(j).tail<3>();
      // J_s X = [X_v + X_w x r; X_w].
      e.J_d.col(j).head<3>() = e.J_m.col(j).head<3>() - X_v - X_w.cross(r);
      e.J_d.col(j).tail<3>() = e.J_m.col(j).tail<3>() - X_w;
    }
  }
}

void compute_model_plant(const SystemModel& model, Data& d, const SatellitePose& pose,
                         const VectorJ& theta_m) {
  forward_kinematics(model, d, pose, theta_m);
  compute_jacobians(d);
  compute_momentum_matrices(model, d);
  compute_dynamic_jacobian(d);
}

Vector6d satellite_velocity(const Data& d, const VectorJ& dtheta_m) {
  return -solve_H2(d, d.H3 * dtheta_m);
}

Vector6d momentum(const Data& d, const VectorV& q_v) {
  return d.H2 * q_v.head<6>() + d.H3 * q_v.tail(d.n);
}

}  // namespace spacehil
