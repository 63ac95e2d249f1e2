#include "support/planar_arm.hpp"

#include <sstream>

namespace spacehil::test {

std::string exact(double x) {
  std::ostringstream os;
  os.precision(17);
  os << x;
  return os.str();
}

std::string planar3_urdf() {
  std::string s = "<robot name=\"planar3\">\n  <link name=\"base\"/>\n";
  const double* l = kPlanar3Length;
  const double* m = kPlanar3Mass;
  const char* parent = "base";
  const std::string names[3] = {"l1", "l2", "l3"};
  for (int i = 0; i < 3; ++i) {
    const double x = i == 0 ? 0.0 : l[i - 1];
    s += "  <joint name=\"j" + std::to_string(i + 1) + "\" type=\"revolute\"><parent link=\"" +
         parent + "\"/><child link=\"" + names[i] + "\"/><origin xyz=\"" + exact(x) +
         " 0 0\"/><axis xyz=\"0 0 1\"/><limit lower=\"-3\" upper=\"3\" velocity=\"2\" "
         "effort=\"50\"/></joint>\n";
    const double izz = m[i] * l[i] * l[i] / 12.0;  // a rod about its centre
    s += "  <link name=\"" + names[i] + "\"><inertial><origin xyz=\"" + exact(l[i] / 2) +
         " 0 0\"/><mass value=\"" + exact(m[i]) +
         "\"/><inertia ixx=\"0.001\" ixy=\"0\" ixz=\"0\" iyy=\"" + exact(izz) +
         "\" iyz=\"0\" izz=\"" + exact(izz + kPlanar3ExtraIzz) + "\"/></inertial></link>\n";
    parent = names[i].c_str();
  }
  return s +
         "  <joint name=\"tool\" type=\"fixed\"><parent link=\"l3\"/><child link=\"ee\"/>"
         "<origin xyz=\"" +
         exact(l[2]) + " 0 0\"/></joint>\n  <link name=\"ee\"/>\n</robot>\n";
}

std::string planar3_dh_scenario() {
  return R"(robot:
  name: planar3_dh
  dh:
    convention: standard
    inertia_frame: dh_link
    rows:
      - {a_m: 0.5, alpha_deg: 0, d_m: 0, mass_kg: 3, com_m: [-0.25, 0, 0],
         inertia_kgm2: [0.001, 0.0625, 0.0635], position_limits_rad: [-3, 3],
         velocity_limit_rad_s: 2, torque_limit_Nm: 50}
      - {a_m: 0.4, alpha_rad: 0, d_m: 0, mass_kg: 2, com_m: [-0.2, 0, 0],
         inertia_kgm2: [0.001, 0.02666666666666667, 0.02766666666666667, 0, 0, 0],
         position_limits_deg: [-171.88733853924697, 171.88733853924697],
         velocity_limit_deg_s: 114.59155902616465, torque_limit_Nm: 50}
      - {a_m: 0.3, alpha_deg: 0, d_m: 0, theta_offset_deg: 0, mass_kg: 1, com_m: [-0.15, 0, 0],
         inertia_kgm2: [[0.001, 0, 0], [0, 0.0075, 0], [0, 0, 0.0085]],
         position_limits_rad: [-3, 3], velocity_limit_rad_s: 2, torque_limit_Nm: 50}
initial:
  theta_deg: [10, 20, 30]
desired:
  r_ee_m: [0.1, 0.2, 0.3]
testbed:
  kind: ideal
)";
}

std::string planar3_urdf_scenario(const std::string& urdf_path) {
  return "robot: {urdf: " + urdf_path +
         ", base_link: base, tip_link: ee}\n"
         "initial:\n  theta_deg: [10, 20, 30]\ndesired:\n  r_ee_m: [0.1, 0.2, 0.3]\n"
         "testbed:\n  kind: ideal\n";
}

}  // namespace spacehil::test
