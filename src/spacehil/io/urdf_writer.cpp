#include "spacehil/io/urdf_writer.hpp"

#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

#include "spacehil/model/error.hpp"
#include "spacehil/model/rotations.hpp"

namespace spacehil::io {
namespace {

std::string num(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

std::string origin(const Matrix3d& R, const Vector3d& p) {
  const Vector3d ypr = euler_zyx_from_matrix(R);  // R = Rz(yaw) Ry(pitch) Rx(roll), URDF's rpy
  return "<origin xyz=\"" + num(p[0]) + " " + num(p[1]) + " " + num(p[2]) + "\" rpy=\"" +
         num(ypr[2]) + " " + num(ypr[1]) + " " + num(ypr[0]) + "\"/>";
}

std::string xml_comment_safe(std::string s) {
  for (std::size_t k; (k = s.find("--")) != std::string::npos;) s.replace(k, 2, "- -");
  return s;
}

}  // namespace

std::string urdf_from_arm(const Arm& arm, const UrdfWriteOptions& o) {
  std::set<std::string> names{o.base_link};
  const auto claim = [&names](const std::string& name, const std::string& what) {
    if (name.empty()) throw ModelError("URDF export: " + what + " has no name");
    if (!names.insert(name).second) throw ModelError("URDF export: duplicate link name '" + name + "'");
  };
  std::ostringstream x;
  x << "<?xml version=\"1.0\"?>\n";
  if (!o.comments.empty()) {
    x << "<!--\n";
    for (const std::string& c : o.comments) x << "  " << xml_comment_safe(c) << '\n';
    x << "-->\n";
  }
  x << "<robot name=\"" << (o.robot_name.empty() ? arm.name : o.robot_name) << "\">\n";
  x << "  <link name=\"" << o.base_link << "\"/>\n";
  for (int i = 0; i < arm.n; ++i) {
    const Link& L = arm.links[i];
    claim(L.name, "link " + std::to_string(i + 1));
    const std::string parent = L.parent < 0 ? o.base_link : arm.links[L.parent].name;
    const JointLimits& lim = L.limits;
    const bool bounded = std::isfinite(lim.position_min) && std::isfinite(lim.position_max);
    const char* type = L.type == JointType::Prismatic ? "prismatic" : bounded ? "revolute" : "continuous";
    x << "  <joint name=\"" << (L.joint_name.empty() ? L.name + "_joint" : L.joint_name) << "\" type=\""
      << type << "\">\n"
      << "    <parent link=\"" << parent << "\"/>\n    <child link=\"" << L.name << "\"/>\n"
      << "    " << origin(L.R_parent_link, L.p_parent_link) << "\n"
      << "    <axis xyz=\"0 0 1\"/>\n";
    // The loader needs positive velocity and effort limits whenever <limit> is present.
    const double v = std::isfinite(lim.velocity_max) ? lim.velocity_max : 1e6;
    const double e = std::isfinite(lim.torque_max) ? lim.torque_max : 1e6;
    x << "    <limit";
    if (bounded) x << " lower=\"" << num(lim.position_min) << "\" upper=\"" << num(lim.position_max) << "\"";
    x << " velocity=\"" << num(v) << "\" effort=\"" << num(e) << "\"/>\n";
    const auto k = static_cast<std::size_t>(i);
    if (k < o.viscous.size() && k < o.coulomb.size())
      x << "    <dynamics damping=\"" << num(o.viscous[k]) << "\" friction=\"" << num(o.coulomb[k]) << "\"/>\n";
    x << "  </joint>\n";
    const RigidBodyInertia& b = L.inertia;
    const Matrix3d& I = b.I_com_F;
    x << "  <link name=\"" << L.name << "\">\n    <inertial>\n"
      << "      " << origin(Matrix3d::Identity(), b.com_F) << "\n"
      << "      <mass value=\"" << num(b.mass) << "\"/>\n"
      << "      <inertia ixx=\"" << num(I(0, 0)) << "\" ixy=\"" << num(I(0, 1)) << "\" ixz=\"" << num(I(0, 2))
      << "\" iyy=\"" << num(I(1, 1)) << "\" iyz=\"" << num(I(1, 2)) << "\" izz=\"" << num(I(2, 2)) << "\"/>\n"
      << "    </inertial>\n  </link>\n";
  }
  for (int k = 0; k < arm.n_ee; ++k) {
    const EndEffector& ee = arm.end_effectors[k];
    const std::string name = ee.name.empty() ? "ee" + std::to_string(k) : ee.name;
    claim(name, "end effector " + std::to_string(k + 1));
    x << "  <joint name=\"" << name << "_joint\" type=\"fixed\">\n"
      << "    <parent link=\"" << arm.links[ee.link].name << "\"/>\n    <child link=\"" << name << "\"/>\n"
      << "    " << origin(ee.R_link_ee, ee.p_link_ee) << "\n  </joint>\n"
      << "  <link name=\"" << name << "\"/>\n";
  }
  x << "</robot>\n";
  return x.str();
}

}  // namespace spacehil::io
