#pragma once
// Everything one HIL experiment needs, as plain data (loaded from YAML by io/scenario_yaml).
// SI units and radians; the YAML file may use degrees in keys that say so.
#include <cstdint>
#include <string>

#include "spacehil/control/controller.hpp"
#include "spacehil/model/data.hpp"
#include "spacehil/model/model.hpp"
#include "spacehil/plant/model_plant.hpp"
#include "spacehil/scenario/fri_options.hpp"
#include "spacehil/scenario/testbed_options.hpp"

namespace spacehil {

enum class FaultProfile { None, Paper };

struct FaultOptions {
  FaultProfile profile = FaultProfile::None;
  int command_delay_cycles = 0;         // fixed delay of every command
  int command_delay_jitter_cycles = 0;  // plus a uniform random 0..jitter cycles
  double drop_probability = 0.0;        // a command is lost (the robot keeps the previous one)
  double long_iteration_probability = 0.0;  // an iteration takes much longer than the period
  double long_iteration_min = 0.05;     // s
  double long_iteration_max = 0.3;      // s
};

struct OutputOptions {
  std::string directory = "out";
  int log_every = 1;  // log every k-th cycle
};

struct Scenario {
  std::string name = "paper";
  std::string description;
  std::string source;  // file it came from ("<builtin>" for the embedded default)

  SystemModel system;  // satellite + arm (robot by name) + mounting; gravity zero
  std::string robot = "iiwa14";

  // Initial state (the satellite starts at rest, total momentum zero).
  VectorJ theta_initial;
  SatellitePose satellite_initial;

  // Desired end-effector pose in the inertial frame (constant, section 4.1).
  Vector3d r_ee_desired_ine = Vector3d::Zero();
  Matrix3d R_ine_ee_desired = Matrix3d::Identity();

  ControllerOptions controller;
  PlantOptions plant;
  TestbedOptions testbed;
  FriOptions fri;  // the KUKA FRI client (`spacehil run --robot fri`)
  FaultOptions faults;
  OutputOptions output;

  double duration = 20.0;         // s
  double control_period = 0.001;  // s (1 kHz, KUKA FRI's fastest rate)
  std::uint64_t seed = 1;
};

// The paper's experiment (section 4.2) as the embedded default, on the MuJoCo test-bed.
Scenario paper_scenario_default();

}  // namespace spacehil
