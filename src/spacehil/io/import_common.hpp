#pragma once
// What the URDF and MJCF importers share: their error messages, rigid transforms between body
// frames, the link-frame alignment rule (z onto the joint axis) and the merging of mass
// properties.
#include <Eigen/Geometry>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "spacehil/model/error.hpp"
#include "spacehil/model/model.hpp"
#include "spacehil/model/rotations.hpp"

namespace spacehil::io::detail {

// Throws ModelError("<FORMAT> '<source>': <message>").
class ImportError {
 public:
  ImportError(std::string format, std::string source)
      : prefix_(std::move(format) + " '" + std::move(source) + "': ") {}
  [[noreturn]] void operator()(const std::string& msg) const { throw ModelError(prefix_ + msg); }

 private:
  std::string prefix_;
};

// A number in a message (10 significant digits).
inline std::string fmt(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

// Rigid transform (R, p): x_parent = R * x_child + p.
struct Frame {
  Matrix3d R = Matrix3d::Identity();
  Vector3d p = Vector3d::Zero();
  Frame operator*(const Frame& o) const { return {R * o.R, R * o.p + p}; }
  Frame inverse() const { return {R.transpose(), -(R.transpose() * p)}; }
};

// Smallest rotation taking z onto the unit vector a (a spacehil link frame's z is its joint
// axis).
inline Matrix3d align_z_to(const Vector3d& a) {
  const Vector3d z = Vector3d::UnitZ();
  if (a.dot(z) < -1.0 + 1e-12) return rot_x(std::numbers::pi);
  return Eigen::Quaterniond::FromTwoVectors(z, a).normalized().toRotationMatrix();
}

// Mass properties given in frame B, expressed in frame A (T_A_B).
inline RigidBodyInertia expressed_in(const Frame& T_A_B, const RigidBodyInertia& b) {
  return {b.mass, T_A_B.R * b.com_F + T_A_B.p, T_A_B.R * b.I_com_F * T_A_B.R.transpose()};
}

// Sum of mass properties expressed in one frame (parallel-axis theorem).
inline RigidBodyInertia combine(const std::vector<RigidBodyInertia>& parts) {
  RigidBodyInertia out;
  Vector3d first_moment = Vector3d::Zero();
  for (const auto& b : parts) {
    out.mass += b.mass;
    first_moment += b.mass * b.com_F;
  }
  if (!(out.mass > 0.0)) return out;
  out.com_F = first_moment / out.mass;
  for (const auto& b : parts) {
    const Vector3d d = b.com_F - out.com_F;
    out.I_com_F += b.I_com_F + b.mass * (d.squaredNorm() * Matrix3d::Identity() - d * d.transpose());
  }
  out.I_com_F = 0.5 * (out.I_com_F + out.I_com_F.transpose());
  return out;
}

}  // namespace spacehil::io::detail
