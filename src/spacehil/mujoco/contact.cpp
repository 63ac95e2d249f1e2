#include "spacehil/mujoco/contact.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "spacehil/mujoco/mjcf.hpp"

namespace spacehil::mujoco {

void set_mocap_pose(mjData* d, int mocap, const Matrix3d& R, const Vector3d& r) {
  const Eigen::Quaterniond q(R);
  double* pos = d->mocap_pos + 3 * mocap;
  double* quat = d->mocap_quat + 4 * mocap;
  for (int k = 0; k < 3; ++k) pos[k] = r[k];
  quat[0] = q.w();
  quat[1] = q.x();
  quat[2] = q.y();
  quat[3] = q.z();
}

PenaltyContact::PenaltyContact(const mjModel* m, const ContactMockup& mockup)
    : tip_geom_(mj_name2id(m, mjOBJ_GEOM, "tip")), mockup_geom_(mj_name2id(m, mjOBJ_GEOM, "mockup")),
      k_(mockup.stiffness), b_(mockup.damping), mu_(mockup.friction), b_t_(mockup.friction_damping) {
  if (tip_geom_ < 0 || mockup_geom_ < 0)
    throw std::runtime_error("MuJoCo model has no geoms 'tip' and 'mockup' (the contact mock-up)");
  if (m->nv > 64) throw std::runtime_error("contact mock-up: more than 64 degrees of freedom");
  if (mockup.moving) {
    const int body = mj_name2id(m, mjOBJ_BODY, kMockupBody);
    // A mocap body (placed by its user) or, in the pure reference of a reactive target, a free
    // one (MuJoCo moves it, and mj_jac gives its velocity at the contact).
    const bool free_body = body >= 0 && m->body_jntnum[body] == 1 && m->jnt_type[m->body_jntadr[body]] == mjJNT_FREE;
    if (body < 0 || (m->body_mocapid[body] < 0 && !free_body))
      throw std::runtime_error("MuJoCo model has no mocap or free body '" + std::string(kMockupBody) +
                               "' (moving mock-up)");
    mocap_ = m->body_mocapid[body];
  }
}

void PenaltyContact::place_mockup(mjData* d, const Matrix3d& R_world_box, const Vector3d& r_box_world,
                                  const Vector3d& v_box_world, const Vector3d& w_box_world) {
  if (mocap_ < 0) return;
  set_mocap_pose(d, mocap_, R_world_box, r_box_world);
  partner_center_ = r_box_world;
  partner_R_ = R_world_box;
  partner_v_ = v_box_world;
  partner_w_ = w_box_world;
}

double PenaltyContact::apply(const mjModel* m, mjData* d, double* qfrc) {
  mj_kinematics(m, d);
  mj_comPos(m, d);
  mj_collision(m, d);
  force_tip_.setZero();
  force_mockup_.setZero();
  moment_mockup_.setZero();
  tangential_ = 0.0;
  penetration_ = 0.0;
  double total = 0.0;
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& con = d->contact[c];
    const bool tip_first = con.geom1 == tip_geom_ && con.geom2 == mockup_geom_;
    const bool tip_second = con.geom2 == tip_geom_ && con.geom1 == mockup_geom_;
    if (!(tip_first || tip_second) || con.dist >= 0.0) continue;
    const int body1 = m->geom_bodyid[con.geom1], body2 = m->geom_bodyid[con.geom2];
    // The normal points from geom1 to geom2; dp/dt = -n . (v2 - v1).
    const Vector3d n(con.frame[0], con.frame[1], con.frame[2]);
    mj_jac(m, d, jac_a_.data(), nullptr, con.pos, body1);
    mj_jac(m, d, jac_b_.data(), nullptr, con.pos, body2);
    Vector3d v_rel = Vector3d::Zero();
    for (int r = 0; r < 3; ++r)
      for (int j = 0; j < m->nv; ++j)
        v_rel[r] += (jac_b_[static_cast<std::size_t>(r * m->nv + j)] -
                     jac_a_[static_cast<std::size_t>(r * m->nv + j)]) * d->qvel[j];
    const Vector3d point(con.pos[0], con.pos[1], con.pos[2]);
    // A mocap mock-up has no degrees of freedom (zero Jacobian): its velocity is the one given.
    if (mocap_ >= 0) {
      const Vector3d v_partner = partner_v_ + partner_w_.cross(point - partner_center_);
      v_rel += (tip_first ? 1.0 : -1.0) * v_partner;  // v2 - v1 with the mock-up as 2 or 1
    }
    const double p = -con.dist;
    const double f = std::max(0.0, k_ * p - b_ * n.dot(v_rel));
    // Friction on body 2 against its sliding velocity relative to body 1 (regularised Coulomb).
    Vector3d f_t = Vector3d::Zero();
    if (mu_ > 0.0 && f > 0.0) {
      const Vector3d v_t = v_rel - n.dot(v_rel) * n;
      const double s = v_t.norm();
      if (s > 0.0) f_t = -std::min(mu_ * f, b_t_ * s) / s * v_t;
    }
    const Vector3d f2v = f * n + f_t;  // on body 2
    mjtNum f2[3] = {f2v.x(), f2v.y(), f2v.z()};
    mjtNum f1[3] = {-f2[0], -f2[1], -f2[2]};
    const mjtNum zero[3] = {0.0, 0.0, 0.0};
    mjtNum pt[3] = {con.pos[0], con.pos[1], con.pos[2]};
    mj_applyFT(m, d, f2, zero, pt, body2, qfrc);
    mj_applyFT(m, d, f1, zero, pt, body1, qfrc);
    force_tip_ += (tip_second ? 1.0 : -1.0) * f2v;
    const Vector3d f_mockup = (tip_second ? -1.0 : 1.0) * f2v;
    force_mockup_ += f_mockup;
    moment_mockup_ += (point - partner_center_).cross(f_mockup);
    normal_tip_ = (tip_second ? 1.0 : -1.0) * n;
    point_ = point;
    penetration_ = std::max(penetration_, p);
    tangential_ += f_t.norm();
    total += f;
  }
  return total;
}

Vector6d PenaltyContact::wrench_on_mockup_box() const {
  Vector6d w;
  w.head<3>().noalias() = partner_R_.transpose() * force_mockup_;
  w.tail<3>().noalias() = partner_R_.transpose() * moment_mockup_;
  return w;
}

}  // namespace spacehil::mujoco
