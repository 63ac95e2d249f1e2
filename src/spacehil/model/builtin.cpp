#include "spacehil/model/builtin.hpp"

#include <cmath>
#include <numbers>
#include <sstream>

#include "spacehil/model/rotations.hpp"

namespace spacehil::builtin {
namespace {

constexpr double deg = std::numbers::pi / 180.0;

struct StuerzLink {
  double m, cx, cy, cz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz;
};
// Stuerz, Affolter, Smith (2017), in the modified-DH frames of Table 1 (reference file).
constexpr StuerzLink kStuerz[7] = {
    {3.9781, -0.00351, 0.00016, -0.03139, 0.00455, 0, 0, 0.00454, 0.00001, 0.00029},
    {4.50275, -0.00767, 0.16669, -0.00355, 0.00032, 0, 0, 0.0001, 0, 0.00042},
    {2.4552, -0.00225, -0.03492, -0.02652, 0.00223, -0.00005, 0.00007, 0.00219, 0.00007, 0.00073},
    {2.61155, 0.0002, -0.05268, 0.03818, 0.03844, 0.00088, -0.00112, 0.01144, -0.00111, 0.04988},
    {3.41, 0.0005, -0.00237, -0.21134, 0.00277, -0.00001, 0.00001, 0.00284, 0, 0.00012},
    {3.38795, 0.00049, 0.02019, -0.0275, 0.0005, -0.00005, -0.00003, 0.00281, -0.00004, 0.00232},
    {0.35432, -0.03466, -0.02324, 0.07138, 0.00795, 0.00022, -0.00029, 0.01089, -0.00029, 0.00294},
};
constexpr double kD[7] = {0.360, 0.0, 0.420, 0.0, 0.400, 0.0, 0.126};
constexpr double kAlphaDeg[7] = {90, -90, -90, 90, 90, -90, 0};
constexpr double kRangeDeg[7] = {170, 120, 170, 120, 170, 120, 175};
constexpr double kSpeedDeg[7] = {85, 85, 100, 75, 130, 135, 135};
constexpr double kTorque[7] = {320, 320, 176, 176, 110, 40, 40};

}  // namespace

DhArmSpec iiwa14_paper_spec() {
  DhArmSpec spec;
  spec.name = "kuka_lbr_iiwa14_r820 (paper Table 1, Stuerz 2017)";
  spec.convention = DhConvention::Standard;
  spec.inertia_frame = InertiaFrame::JointFrame;
  for (int i = 0; i < 7; ++i) {
    spec.rows.push_back({kAlphaDeg[i] * deg, 0.0, kD[i], i == 6 ? 180.0 * deg : 0.0});
    const StuerzLink& s = kStuerz[i];
    RigidBodyInertia b;
    b.mass = s.m;
    b.I_com_F << s.Ixx, s.Ixy, s.Ixz, s.Ixy, s.Iyy, s.Iyz, s.Ixz, s.Iyz, s.Izz;
    const Vector3d c(s.cx, s.cy, s.cz);
    if (i < 6) {
      // Modified-DH frame i = L_i * Tz(d_i): same axes, origin d_i further along the axis.
      b.com_F = c + Vector3d(0, 0, kD[i]);
    } else {
      // Link 7: frame at the wrist centre (d_7 not applied) and without Table 1's 180 deg
      // offset, which belongs to the flange; L_7 = that frame * Rz(180 deg).
      const Matrix3d R = rot_z(std::numbers::pi).transpose();
      b.com_F = R * c;
      b.I_com_F = R * b.I_com_F * R.transpose();
    }
    spec.inertias.push_back(b);
    spec.limits.push_back({-kRangeDeg[i] * deg, kRangeDeg[i] * deg, kSpeedDeg[i] * deg, kTorque[i]});
  }
  return spec;
}

Arm iiwa14_paper() {
  DhArmSpec spec = iiwa14_paper_spec();
  std::vector<std::string> notes;
  for (int i = 0; i < 7; ++i) {
    Matrix3d& I = spec.inertias[i].I_com_F;
    const Vector3d before = principal_moments(I);
    const Matrix3d change = make_inertia_physical(I);
    if (!change.isZero()) {
      const Vector3d after = principal_moments(I);
      std::ostringstream os;
      os.precision(6);
      os << "link " << i + 1 << ": Stuerz 2017 inertia breaks A + B >= C (principal moments "
         << before.transpose() << " kg m^2); the two smaller moments were raised by "
         << (after[0] - before[0]) << " kg m^2 each (|dI|_F = " << change.norm() << ")";
      notes.push_back(os.str());
    }
  }
  Arm arm = arm_from_dh(spec);
  arm.controller_joint_sign = {1, -1, 1, -1, 1, -1, 1, 1, 1, 1};
  for (int i = 0; i < 7; ++i) arm.links[i].name = "iiwa_link_" + std::to_string(i + 1);
  for (int i = 0; i < 7; ++i) arm.links[i].joint_name = "A" + std::to_string(i + 1);
  arm.notes.insert(arm.notes.end(), notes.begin(), notes.end());
  return arm;
}

Satellite paper_satellite() {
  Satellite s;
  s.mass = 100.0;
  s.I_com_sat = Vector3d(2.83, 6.08, 7.42).asDiagonal();
  s.r_q_sat.setZero();
  s.R_sat_base = rot_y(90.0 * deg);
  return s;
}

SystemModel paper_system() {
  SystemModel m;
  m.satellite = paper_satellite();
  m.arm = iiwa14_paper();
  m.gravity_ine.setZero();
  validate(m);
  return m;
}

PaperScenario paper_scenario() {
  PaperScenario s;
  s.theta_initial.resize(7);
  s.theta_initial << -26.25, 65.96, 0.72, 67.57, -63.15, -2.56, 140.79;
  s.theta_initial *= deg;
  s.r_ee_initial_stated_ine = {1.057, 0.174, 0.328};
  s.Theta_ee_initial_stated_ine = Vector3d(-92.15, -38.26, -86.22) * deg;
  s.r_ee_desired_ine = {0.948, -0.225, 0.094};
  s.Theta_ee_desired_ine = Vector3d(-88.38, -37.27, -56.99) * deg;
  return s;
}

}  // namespace spacehil::builtin
