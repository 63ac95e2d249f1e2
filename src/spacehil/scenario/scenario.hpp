#pragma once
// Everything one HIL experiment needs, as plain data (loaded from YAML by io/scenario_yaml).
// SI units and radians; the YAML file may use degrees in keys that say so.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "spacehil/control/controller.hpp"
#include "spacehil/model/data.hpp"
#include "spacehil/model/dh.hpp"
#include "spacehil/model/model.hpp"
#include "spacehil/plant/model_plant.hpp"
#include "spacehil/scenario/capture_options.hpp"
#include "spacehil/scenario/emulation_options.hpp"
#include "spacehil/scenario/fri_options.hpp"
#include "spacehil/scenario/joint_trajectory.hpp"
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

// Where the arm of a scenario comes from. A file arm keeps its whole description (the URDF text,
// not its path; the DH table in SI units), so that a scenario written out (every run log holds
// one) loads again without the files it was first read from.
enum class ArmSourceKind {
  Builtin,  // Scenario::robot is one of io::robot_names()
  Urdf,     // the chain base_link -> tip_link of urdf_text
  Dh,       // dh
  UrdfTree, // urdf_text whose root link is the spacecraft (satellite from the file too)
  Mjcf,     // mjcf_text read by MuJoCo's parser: a tree on the world (an arm for the scenario's
            // satellite) or, with root_is_spacecraft, on its top-level body (satellite too)
};

// What `spacehil render` draws of a URDF robot: its links' <visual> or <collision> geometry, or
// capsules along the links (robot.render_shapes); of an MJCF robot its geoms (Visual) or capsules.
enum class RenderShapes { Visual, Collision, Capsules };

struct ArmSource {
  // Whether the satellite (mass, inertia, mounting) is the file's, not the scenario's.
  bool satellite_from_file() const {
    return kind == ArmSourceKind::UrdfTree || (kind == ArmSourceKind::Mjcf && root_is_spacecraft);
  }

  ArmSourceKind kind = ArmSourceKind::Builtin;
  std::string urdf_text;
  std::string base_link, tip_link;
  std::string mjcf_text;
  // URDF and MJCF: raise inertia tensors that break A + B >= C minimally (noted in Arm::notes)
  // instead of refusing the file.
  bool make_inertia_physical = false;
  bool root_is_spacecraft = false;         // Mjcf: the satellite comes from the file
  std::vector<std::string> end_effectors;  // UrdfTree, Mjcf: as named (empty: the tree's leaves)
  DhArmSpec dh;
  // URDF: the shapes drawn and the folder their mesh names resolve against (the URDF file's
  // folder, absolute; robot.mesh_dir, so that a logged urdf_text still finds its meshes).
  RenderShapes render_shapes = RenderShapes::Visual;
  std::string mesh_dir;
  // One +1/-1 per joint (Arm::controller_joint_sign); file arms only, empty: all +1.
  std::vector<double> controller_joint_sign;
  // The model joint (0-based) of each controller axis (Arm::controller_joint_order); file arms
  // only, empty: not given (identity).
  std::vector<int> controller_joint_order;
};

struct Scenario {
  std::string name = "paper";
  std::string description;
  std::string source;  // file it came from ("<builtin>" for the embedded default)

  SystemModel system;  // satellite + arm (built from arm_source) + mounting; gravity zero
  // The robot's name: a built-in robot, or the label of a file arm (its URDF robot name or the
  // name the scenario gives it).
  std::string robot = "iiwa14";
  ArmSource arm_source;

  // Initial state (the satellite starts at rest, total momentum zero).
  VectorJ theta_initial;
  SatellitePose satellite_initial;

  // Desired end-effector pose in the inertial frame (constant, section 4.1): of the arm's end
  // effector 0 here, of end effectors 1.. in more_targets[k - 1] (see target()).
  Vector3d r_ee_desired_ine = Vector3d::Zero();
  Matrix3d R_ine_ee_desired = Matrix3d::Identity();
  std::array<EndEffectorTarget, kMaxEndEffectors - 1> more_targets{};
  EndEffectorTarget target(int ee) const {
    return ee == 0 ? EndEffectorTarget{r_ee_desired_ine, R_ine_ee_desired}
                   : more_targets[static_cast<std::size_t>(ee - 1)];
  }

  ControllerOptions controller;
  // The end effector whose chain of joints the robot (test-bed or FRI) moves, the others
  // following their commands ideally (CompositeRobot); -1: the robot moves every joint.
  int hardware_ee = -1;
  PlantOptions plant;
  TestbedOptions testbed;
  FriOptions fri;  // the KUKA FRI client (`spacehil run --robot fri`)
  FaultOptions faults;
  OutputOptions output;
  // Joint-trajectory mode (key `trajectory`): when enabled the loop commands this trajectory's
  // velocities instead of the control law's.
  JointTrajectory trajectory;
  // A capture (target.enabled): the desired pose follows the target's fixture (the `desired`
  // pose is then unused) through the phases of runtime/capture.hpp.
  TargetOptions target_body;
  CaptureOptions capture;
  // Microgravity emulation (emulation.enabled): the plant integrates eq. 4 under the space
  // arm's torques and the robot's measured external torques; the robot follows it
  // (runtime/emulation.hpp). The control law is then the emulation's space controller.
  EmulationOptions emulation;

  double duration = 20.0;         // s
  double control_period = 0.001;  // s (1 kHz, KUKA FRI's fastest rate)
  std::uint64_t seed = 1;
};

// The paper's experiment (section 4.2) as the embedded default, on the MuJoCo test-bed.
Scenario paper_scenario_default();

}  // namespace spacehil
