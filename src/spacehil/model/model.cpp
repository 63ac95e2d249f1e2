#include "spacehil/model/model.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "spacehil/model/error.hpp"

namespace spacehil {
namespace {

bool finite(const Eigen::MatrixBase<auto>& m) { return m.allFinite(); }

[[noreturn]] void fail(const std::string& what, const std::string& msg) {
  throw ModelError(what + ": " + msg);
}

void validate_rotation(const Matrix3d& R, const std::string& what) {
  if (!finite(R)) fail(what, "rotation has non-finite entries");
  if ((R.transpose() * R - Matrix3d::Identity()).norm() > 1e-9 || R.determinant() < 0.0)
    fail(what, "is not a proper rotation matrix (R^T R != I or det R < 0)");
}

// A permutation of 0..n-1: every model joint read by exactly one controller axis.
void validate_controller_joint_order(const Arm& arm, const std::string& who) {
  std::array<int, kMaxJoints> axis_of{};
  axis_of.fill(-1);
  for (int k = 0; k < arm.n; ++k) {
    const int j = arm.controller_joint_order[static_cast<std::size_t>(k)];
    const std::string axis = "controller_joint_order: axis A" + std::to_string(k + 1);
    if (j < 0 || j >= arm.n)
      fail(who, axis + " reads joint " + std::to_string(j + 1) + ", which the arm does not have (1.." +
                    std::to_string(arm.n) + ")");
    int& seen = axis_of[static_cast<std::size_t>(j)];
    if (seen >= 0)
      fail(who, axis + " reads joint " + std::to_string(j + 1) + " ('" + arm.links[j].joint_name +
                    "'), which axis A" + std::to_string(seen + 1) + " reads already");
    seen = k;
  }
}

}  // namespace

Vector3d principal_moments(const Matrix3d& I) {
  Eigen::SelfAdjointEigenSolver<Matrix3d> es(0.5 * (I + I.transpose()), Eigen::EigenvaluesOnly);
  return es.eigenvalues();
}

bool satisfies_triangle_inequality(const Matrix3d& I, double rel_tol) {
  const Vector3d p = principal_moments(I);
  return p[0] + p[1] >= p[2] * (1.0 - rel_tol);
}

Matrix3d make_inertia_physical(Matrix3d& I, double margin) {
  Eigen::SelfAdjointEigenSolver<Matrix3d> es(0.5 * (I + I.transpose()));
  Vector3d p = es.eigenvalues();
  const double target = p[2] * (1.0 + margin);
  if (p[0] + p[1] >= target) return Matrix3d::Zero();
  const double delta = 0.5 * (target - p[0] - p[1]);
  p[0] += delta;
  p[1] += delta;
  const Matrix3d V = es.eigenvectors();
  const Matrix3d I_new = V * p.asDiagonal() * V.transpose();
  const Matrix3d change = I_new - I;
  I = I_new;
  return change;
}

void validate(const RigidBodyInertia& body, const std::string& what) {
  if (!std::isfinite(body.mass)) fail(what, "mass is not finite");
  if (body.mass <= 0.0) {
    std::ostringstream os;
    os << "mass must be positive, got " << body.mass << " kg";
    fail(what, os.str());
  }
  if (!finite(body.com_F)) fail(what, "centre of mass has non-finite entries");
  if (!finite(body.I_com_F)) fail(what, "inertia tensor has non-finite entries");
  if ((body.I_com_F - body.I_com_F.transpose()).norm() > 1e-12 * (1.0 + body.I_com_F.norm()))
    fail(what, "inertia tensor is not symmetric");
  const Vector3d p = principal_moments(body.I_com_F);
  if (!(p[0] > 0.0)) {
    std::ostringstream os;
    os << "inertia tensor is not positive definite (smallest principal moment " << p[0]
       << " kg m^2)";
    fail(what, os.str());
  }
  if (p[0] + p[1] < p[2] * (1.0 - 1e-9)) {
    std::ostringstream os;
    os << "inertia tensor violates the triangle inequality A + B >= C of a physical body "
          "(principal moments "
       << p[0] << ", " << p[1] << ", " << p[2] << " kg m^2)";
    fail(what, os.str());
  }
}

void make_serial(Arm& arm, const Matrix3d& R_last_ee, const Vector3d& p_last_ee,
                 const std::string& ee_name) {
  for (int i = 0; i < arm.n; ++i) arm.links[i].parent = i - 1;
  arm.n_ee = 1;
  arm.end_effectors[0] = EndEffector{ee_name, arm.n - 1, R_last_ee, p_last_ee};
}

Arm arm_of_end_effector(const Arm& arm, int ee, std::vector<int>& joints) {
  if (ee < 0 || ee >= arm.n_ee)
    throw ModelError("arm '" + arm.name + "': no end effector " + std::to_string(ee) + " (it has " +
                     std::to_string(arm.n_ee) + ")");
  const EndEffector& e = arm.end_effectors[static_cast<std::size_t>(ee)];
  joints.clear();
  for (int i = e.link; i >= 0; i = arm.links[i].parent) joints.insert(joints.begin(), i);
  Arm sub;
  sub.name = arm.name + ":" + e.name;
  sub.n = static_cast<int>(joints.size());
  for (int i = 0; i < sub.n; ++i) {
    const int j = joints[static_cast<std::size_t>(i)];
    sub.links[i] = arm.links[j];
    sub.links[i].parent = i - 1;  // the placement stays: it is relative to the same parent
    sub.controller_joint_sign[i] = arm.controller_joint_sign[j];
  }
  int axis = 0;
  for (int k = 0; k < arm.n; ++k) {
    const auto at = std::find(joints.begin(), joints.end(), arm.controller_joint_order[static_cast<std::size_t>(k)]);
    if (at != joints.end()) sub.controller_joint_order[static_cast<std::size_t>(axis++)] = static_cast<int>(at - joints.begin());
  }
  sub.n_ee = 1;
  sub.end_effectors[0] = EndEffector{e.name, sub.n - 1, e.R_link_ee, e.p_link_ee};
  for (const NamedFrame& f : arm.frames) {
    if (f.link < 0) {
      sub.frames.push_back(f);
      continue;
    }
    for (int i = 0; i < sub.n; ++i)
      if (joints[static_cast<std::size_t>(i)] == f.link) sub.frames.push_back({f.name, i, f.R_link_frame, f.p_link_frame});
  }
  for (const Visual& v : arm.visuals) {
    const auto at = std::find(joints.begin(), joints.end(), v.link);
    // The spacecraft's own shapes are not on the robot that plays this chain.
    if ((v.link < 0 && !arm.base_visuals_are_satellite) || at != joints.end()) {
      sub.visuals.push_back(v);
      if (v.link >= 0) sub.visuals.back().link = static_cast<int>(at - joints.begin());
    }
  }
  sub.visual_dir = arm.visual_dir;
  sub.visuals_optional = arm.visuals_optional;
  sub.notes = arm.notes;
  sub.notes.push_back("the " + std::to_string(sub.n) + " joints that move end effector '" + e.name +
                      "' of the " + std::to_string(arm.n) + "-joint tree");
  return sub;
}

void validate(const Arm& arm) {
  const std::string who = "arm '" + arm.name + "'";
  if (arm.n < 1 || arm.n > kMaxJoints) {
    std::ostringstream os;
    os << "number of joints must be 1.." << kMaxJoints << ", got " << arm.n;
    fail(who, os.str());
  }
  for (int i = 0; i < arm.n; ++i) {
    const Link& L = arm.links[i];
    const std::string w = who + " link " + std::to_string(i + 1) + " ('" + L.name + "')";
    // Depth-first order: the parent is the previous link or one of its ancestors (or the
    // base), so every subtree is a contiguous run of links, as MuJoCo numbers them too.
    if (L.parent < -1 || L.parent >= i || (L.parent >= 0 && !arm.supports(L.parent, i - 1)))
      fail(w, "parent index " + std::to_string(L.parent) +
                  " breaks the depth-first order of the links (the parent must be the previous "
                  "link, one of its ancestors, or -1 for the arm base)");
    if (L.type != JointType::Revolute && L.type != JointType::Prismatic)
      fail(w, "unknown joint type");
    validate_rotation(L.R_parent_link, w + " joint placement");
    if (!finite(L.p_parent_link)) fail(w, "joint placement has non-finite entries");
    validate(L.inertia, w);
    const JointLimits& lim = L.limits;
    if (std::isnan(lim.position_min) || std::isnan(lim.position_max) ||
        !(lim.position_min < lim.position_max))
      fail(w, "joint position limits must satisfy min < max");
    if (std::isnan(lim.velocity_max) || !(lim.velocity_max > 0.0))
      fail(w, "joint velocity limit must be positive");
    if (std::isnan(lim.torque_max) || !(lim.torque_max > 0.0))
      fail(w, "joint torque limit must be positive");
    if (arm.controller_joint_sign[i] != 1.0 && arm.controller_joint_sign[i] != -1.0)
      fail(w, "controller joint sign must be +1 or -1");
  }
  validate_controller_joint_order(arm, who);
  if (arm.n_ee < 1 || arm.n_ee > kMaxEndEffectors)
    fail(who, "number of end effectors must be 1.." + std::to_string(kMaxEndEffectors) +
                  ", got " + std::to_string(arm.n_ee));
  for (int k = 0; k < arm.n_ee; ++k) {
    const EndEffector& e = arm.end_effectors[k];
    const std::string w = who + " end effector '" + e.name + "'";
    if (e.link < 0 || e.link >= arm.n) fail(w, "names no link of the arm");
    validate_rotation(e.R_link_ee, w + " frame");
    if (!finite(e.p_link_ee)) fail(w, "offset has non-finite entries");
    for (int j = 0; j < k; ++j)
      if (arm.end_effectors[j].name == e.name) fail(w, "is named twice");
  }
}

void validate(const Satellite& s) {
  RigidBodyInertia body{s.mass, Vector3d::Zero(), s.I_com_sat};
  validate(body, "satellite");
  if (!finite(s.r_q_sat)) fail("satellite", "mounting position r_q has non-finite entries");
  validate_rotation(s.R_sat_base, "satellite mounting rotation");
}

void validate(const SystemModel& model) {
  validate(model.satellite);
  validate(model.arm);
  if (!finite(model.gravity_ine)) fail("system", "gravity has non-finite entries");
}

void validate(const FixedBaseModel& model) {
  validate(model.arm);
  validate_rotation(model.R_ine_base, "fixed base orientation");
  if (!finite(model.r_base_ine)) fail("fixed base", "base position has non-finite entries");
  if (!finite(model.gravity_ine)) fail("fixed base", "gravity has non-finite entries");
}

}  // namespace spacehil
