#include "spacehil/model/dh.hpp"

#include <cmath>
#include <sstream>

#include "spacehil/model/error.hpp"
#include "spacehil/model/rotations.hpp"

namespace spacehil {
namespace {

struct Transform {
  Matrix3d R = Matrix3d::Identity();
  Vector3d p = Vector3d::Zero();
  Transform operator*(const Transform& o) const { return {R * o.R, R * o.p + p}; }
};

Transform Rx(double a) { return {rot_x(a), Vector3d::Zero()}; }
Transform Rz(double a) { return {rot_z(a), Vector3d::Zero()}; }
Transform Tx(double a) { return {Matrix3d::Identity(), Vector3d(a, 0, 0)}; }
Transform Tz(double d) { return {Matrix3d::Identity(), Vector3d(0, 0, d)}; }

RigidBodyInertia expressed_in_parent(const Transform& X, const RigidBodyInertia& b) {
  return {b.mass, X.R * b.com_F + X.p, X.R * b.I_com_F * X.R.transpose()};
}

}  // namespace

Arm arm_from_dh(const DhArmSpec& spec) {
  const std::string who = "DH table of '" + spec.name + "'";
  const int n = static_cast<int>(spec.rows.size());
  if (n < 1 || n > kMaxJoints) {
    std::ostringstream os;
    os << who << ": needs 1.." << kMaxJoints << " rows, got " << n;
    throw ModelError(os.str());
  }
  if (static_cast<int>(spec.inertias.size()) != n) {
    std::ostringstream os;
    os << who << ": " << n << " rows but " << spec.inertias.size() << " link inertias";
    throw ModelError(os.str());
  }
  if (!spec.limits.empty() && static_cast<int>(spec.limits.size()) != n) {
    std::ostringstream os;
    os << who << ": " << n << " rows but " << spec.limits.size() << " joint limits";
    throw ModelError(os.str());
  }
  for (int i = 0; i < n; ++i) {
    const DhRow& r = spec.rows[i];
    if (!std::isfinite(r.alpha) || !std::isfinite(r.a) || !std::isfinite(r.d) ||
        !std::isfinite(r.theta_offset))
      throw ModelError(who + ": row " + std::to_string(i + 1) + " has a non-finite entry");
  }

  Arm arm;
  arm.name = spec.name;
  arm.n = n;
  // `post[i]`: from link frame L_i to the convention's DH frame i.
  std::vector<Transform> post(n);
  for (int i = 0; i < n; ++i) {
    const DhRow& r = spec.rows[i];
    Transform tree;
    if (spec.convention == DhConvention::Standard) {
      // L_i = DH_{i-1} Rz(offset) Rz(theta); DH_i = L_i Tz(d) Tx(a) Rx(alpha).
      tree = (i == 0 ? Transform{} : post[i - 1]) * Rz(r.theta_offset);
      post[i] = Tz(r.d) * Tx(r.a) * Rx(r.alpha);
    } else {
      // L_i = DH_i: Rx(alpha_{i-1}) Tx(a_{i-1}) Tz(d_i) Rz(offset) Rz(theta) (Tz, Rz commute).
      tree = Rx(r.alpha) * Tx(r.a) * Tz(r.d) * Rz(r.theta_offset);
      post[i] = Transform{};
    }
    Link& L = arm.links[i];
    L.name = "link_" + std::to_string(i + 1);
    L.joint_name = "joint_" + std::to_string(i + 1);
    L.R_parent_link = tree.R;
    L.p_parent_link = tree.p;
    L.inertia = spec.inertia_frame == InertiaFrame::DhLinkFrame
                    ? expressed_in_parent(post[i], spec.inertias[i])
                    : spec.inertias[i];
    if (!spec.limits.empty()) L.limits = spec.limits[i];
  }
  const Transform ee = post[n - 1] * Transform{spec.R_flange_ee, spec.p_flange_ee};
  make_serial(arm, ee.R, ee.p, "flange");
  arm.notes.push_back(std::string("built from a ") +
                      (spec.convention == DhConvention::Standard ? "standard" : "modified") +
                      " DH table");
  validate(arm);
  return arm;
}

}  // namespace spacehil
