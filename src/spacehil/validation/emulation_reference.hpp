#pragma once
// The reference of a microgravity emulation with contact (issue 15, docs/emulation.md): the same
// experiment as ONE MuJoCo simulation, no robot and no loop: the free-floating system (free
// joint at the satellite CoM, zero gravity) with the scenario's contact mock-up fixed to the arm
// base (so on the satellite: the contact is internal and the momentum stays) or moving with its
// free body (runtime/emulation_mockup.hpp; a mocap body: the momentum changes by the contact's
// impulse; a reactive one is a body of the model with a free joint, its mass and inertia, and
// servicer + target keep their momentum), the same penalty
// contact (mujoco/contact.hpp) at the test-bed's physics step, and the space controller's torque
// (runtime/emulation.hpp, space_controller_torque) held over each control period as in the loop.
// MuJoCo's RK4 at the test-bed's physics step integrates it.
#include <Eigen/Core>
#include <vector>

#include "spacehil/io/run_log_reader.hpp"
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
  double kinetic_energy = 0.0; // J, of the servicer
  Vector6d momentum = Vector6d::Zero();  // [P; L about the origin], of the servicer
  // A reactive target's: [P; L about the origin] and kinetic energy (zero otherwise).
  Vector6d momentum_target = Vector6d::Zero();
  double kinetic_energy_target = 0.0;  // J
};

// One sample per control period from t = 0 to the scenario's duration (cycles + 1 samples).
// The scenario's emulation options give the controller and the initial joint rates, its
// testbed options the mock-up and the physics step. Throws std::invalid_argument without a
// mock-up or an emulation.
std::vector<EmulationReferenceSample> simulate_emulation_reference(const Scenario& sc);

// An emulation run's log against that reference, record by record through the log's `cycle`
// (every record; a run that stopped early up to its stop): what
// `spacehil validate` reports for an emulation run, since an emulation is right when it
// behaves as the same system in microgravity would.
struct EmulationComparison {
  std::vector<double> t;            // s, cycle x period of the compared records (emulated time)
  Eigen::MatrixXd theta_emulated;   // rad [records x n], the log's theta_emulated
  Eigen::MatrixXd theta_pure;       // rad, the reference
  Eigen::MatrixXd r_ee_emulated_ine;  // m [records x 3], the log's r_ee_ine (end effector 0)
  Eigen::MatrixXd r_ee_pure_ine;
  std::vector<double> ee_distance;  // m, |r_ee_emulated - r_ee_pure|
  std::vector<double> joint_error;  // rad, max over the joints
  std::vector<double> satellite_distance;  // m, |r_s emulated - pure|
  std::vector<double> normal_force_pure;   // N (0 without a mock-up)
  std::vector<double> penetration_pure;    // m
  std::vector<double> kinetic_energy_emulated, kinetic_energy_pure;  // J
  bool mockup = false;
  // A reactive target in the pure simulation: how far it went, its momentum change, and the
  // largest departure of servicer + target's momentum from its start (conserved: round-off).
  bool reactive = false;
  double target_travel_pure = 0.0;           // m
  double target_momentum_change_pure = 0.0;  // N s, |P_target(end) - P_target(0)|
  double total_linear_momentum_drift_pure = 0.0;   // N s, max |P(t) - P(0)| of both bodies
  double total_angular_momentum_drift_pure = 0.0;  // N m s, the same of L about the origin
  double ee_distance_max = 0.0, ee_distance_final = 0.0, joint_error_max = 0.0;
  double peak_force_pure = 0.0, penetration_max_pure = 0.0;
};

// Throws std::invalid_argument when the scenario has no emulation or the log lacks its columns.
EmulationComparison compare_emulation_with_reference(const io::RunLog& log, const Scenario& sc);

}  // namespace spacehil
