#pragma once
// The reference of a microgravity emulation with contact (issue 15, docs/emulation.md): the same
// experiment as ONE MuJoCo simulation, no robot and no loop: the free-floating system (free
// joint at the satellite CoM, zero gravity) with the scenario's contact mock-up fixed to the arm
// base (so on the satellite: the contact is internal and the momentum stays) or moving with its
// free body (runtime/emulation_mockup.hpp; a mocap body: the momentum changes by the contact's
// impulse), the same penalty
// contact (mujoco/contact.hpp) at the test-bed's physics step, and the space controller's torque
// (runtime/emulation.hpp, space_controller_torque) held over each control period as in the loop.
// MuJoCo's RK4 at the test-bed's physics step integrates it.
#include <vector>

#include "spacehil/model/types.hpp"
#include "spacehil/scenario/scenario.hpp"

namespace spacehil {

struct EmulationReferenceSample {
  double t = 0.0;
  VectorJ theta;               // rad
  VectorJ dtheta;              // rad/s
  Vector3d r_s_ine = Vector3d::Zero();
  Vector3d r_ee_ine = Vector3d::Zero();  // end effector 0
  Vector3d contact_force_tip = Vector3d::Zero();  // N, on the tip, inertial axes
  double penetration = 0.0;    // m
  double normal_force = 0.0;   // N, magnitude
  double tangential_force = 0.0;  // N, magnitude (friction)
  Vector3d r_mockup_ine = Vector3d::Zero();  // a moving mock-up's centre
  double kinetic_energy = 0.0; // J
  Vector6d momentum = Vector6d::Zero();  // [P; L about the origin]
};

// One sample per control period from t = 0 to the scenario's duration (cycles + 1 samples).
// The scenario's emulation options give the controller and the initial joint rates, its
// testbed options the mock-up and the physics step. Throws std::invalid_argument without a
// mock-up or an emulation.
std::vector<EmulationReferenceSample> simulate_emulation_reference(const Scenario& sc);

}  // namespace spacehil
