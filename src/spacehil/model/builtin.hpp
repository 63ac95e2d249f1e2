#pragma once
// Built-in models: the KUKA LBR iiwa 14 R820 of the paper (Table 1 kinematics, Stuerz et al.
// 2017 dynamics) and the paper's satellite and scenario (section 4.2).
#include <string>

#include "spacehil/model/dh.hpp"
#include "spacehil/model/model.hpp"

namespace spacehil::builtin {

// DH table of the paper (Table 1) with the Stuerz 2017 mass properties converted into
// spacehil link frames, data-sheet joint limits. Inertias that break the triangle inequality
// are raised minimally (make_inertia_physical); arm.notes says by how much.
DhArmSpec iiwa14_paper_spec();
Arm iiwa14_paper();

// Satellite of section 4.2: 100 kg, principal moments 2.83, 6.08, 7.42 kg m^2, arm base at the
// CoM (r_q = 0) rotated +90 deg about the satellite's y axis (the mounting the reference
// notes infer from the paper's initial end-effector pose).
Satellite paper_satellite();
SystemModel paper_system();

// The paper's experiment (section 4.2); angles in rad.
struct PaperScenario {
  VectorJ theta_initial;
  Vector3d r_ee_initial_stated_ine;      // as stated by the paper
  Vector3d Theta_ee_initial_stated_ine;  // ZYX Euler, as stated by the paper
  Vector3d r_ee_desired_ine;
  Vector3d Theta_ee_desired_ine;  // ZYX Euler
  double K_v = 1.0, K_omega = 1.0;
  double duration = 20.0;  // s
};
PaperScenario paper_scenario();

// Names accepted by `robot_by_name` (the URDF-based set lives in spacehil_io).
inline constexpr const char* kIiwa14Paper = "iiwa14";

}  // namespace spacehil::builtin
