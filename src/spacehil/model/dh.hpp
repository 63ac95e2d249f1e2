#pragma once
// Serial arms from Denavit-Hartenberg tables, standard or modified (Craig) convention.
#include <string>
#include <vector>

#include "spacehil/model/model.hpp"

namespace spacehil {

enum class DhConvention {
  Standard,  // T_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)
  Modified,  // T_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i)
};

struct DhRow {
  double alpha = 0.0;         // rad
  double a = 0.0;             // m
  double d = 0.0;             // m
  double theta_offset = 0.0;  // rad; the DH angle is theta_model + theta_offset
};

// Frame in which a link's mass properties are given.
enum class InertiaFrame {
  DhLinkFrame,  // the convention's own link frame i (standard: at the distal end of link i)
  JointFrame,   // spacehil's link frame L_i (on joint i's axis, z along it, after the offset)
};

struct DhArmSpec {
  std::string name;
  DhConvention convention = DhConvention::Standard;
  std::vector<DhRow> rows;                   // one per joint
  std::vector<RigidBodyInertia> inertias;    // one per link, in `inertia_frame`
  InertiaFrame inertia_frame = InertiaFrame::DhLinkFrame;
  std::vector<JointLimits> limits;           // one per joint (empty: unlimited)
  // End-effector frame relative to the DH flange frame (standard: frame n; modified: frame n).
  Matrix3d R_flange_ee = Matrix3d::Identity();
  Vector3d p_flange_ee = Vector3d::Zero();
};

// Builds and validates the arm. Throws ModelError naming the row or link that is wrong.
Arm arm_from_dh(const DhArmSpec& spec);

}  // namespace spacehil
