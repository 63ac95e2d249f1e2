#include "spacehil/mujoco/contact.hpp"

#include <algorithm>
#include <stdexcept>

namespace spacehil::mujoco {

PenaltyContact::PenaltyContact(const mjModel* m, const ContactMockup& mockup)
    : tip_geom_(mj_name2id(m, mjOBJ_GEOM, "tip")), mockup_geom_(mj_name2id(m, mjOBJ_GEOM, "mockup")),
      k_(mockup.stiffness), b_(mockup.damping) {
  if (tip_geom_ < 0 || mockup_geom_ < 0)
    throw std::runtime_error("MuJoCo model has no geoms 'tip' and 'mockup' (the contact mock-up)");
  if (m->nv > 64) throw std::runtime_error("contact mock-up: more than 64 degrees of freedom");
}

double PenaltyContact::apply(const mjModel* m, mjData* d, double* qfrc) {
  mj_kinematics(m, d);
  mj_comPos(m, d);
  mj_collision(m, d);
  force_tip_.setZero();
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
    const double p = -con.dist;
    const double f = std::max(0.0, k_ * p - b_ * n.dot(v_rel));
    mjtNum f2[3] = {f * n.x(), f * n.y(), f * n.z()};  // on body 2
    mjtNum f1[3] = {-f2[0], -f2[1], -f2[2]};
    const mjtNum zero[3] = {0.0, 0.0, 0.0};
    mjtNum point[3] = {con.pos[0], con.pos[1], con.pos[2]};
    mj_applyFT(m, d, f2, zero, point, body2, qfrc);
    mj_applyFT(m, d, f1, zero, point, body1, qfrc);
    force_tip_ += (tip_second ? 1.0 : -1.0) * f * n;
    point_ = Vector3d(con.pos[0], con.pos[1], con.pos[2]);
    penetration_ = std::max(penetration_, p);
    total += f;
  }
  return total;
}

}  // namespace spacehil::mujoco
