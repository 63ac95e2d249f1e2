#pragma once
// One logged loop iteration: plain, fixed-size, trivially copyable (it travels through a
// lock-free queue to the writer thread). Joint arrays hold n <= kMaxJoints valid entries.
#include <array>
#include <cstdint>
#include <type_traits>

#include "spacehil/control/controller.hpp"
#include "spacehil/model/types.hpp"
#include "spacehil/plant/model_plant.hpp"
#include "spacehil/robot/robot_interface.hpp"

namespace spacehil {

using JointArray = std::array<double, kMaxJoints>;
using Vec3Array = std::array<double, 3>;

enum FaultFlags : std::uint32_t {
  kFaultNone = 0,
  kFaultCommandDropped = 1u << 0,
  kFaultCommandDelayed = 1u << 1,
  kFaultLongIteration = 1u << 2,
  kFaultDeadlineMiss = 1u << 3,
  kFaultVelocityLimited = 1u << 4,
  kFaultJointLimitMargin = 1u << 5,
};

struct LogRecord {
  std::uint64_t cycle = 0;
  double t = 0.0;                 // simulated (or wall) time of the measurement [s]
  double t_robot = 0.0;           // robot time stamp [s]
  double period = 0.0;            // time since the previous iteration [s]
  double compute_time = 0.0;      // model plant iteration (steps 2-5) [s]
  double wake_lateness = 0.0;     // real-time mode: how late the loop woke [s]
  std::uint32_t faults = 0;       // FaultFlags
  std::uint32_t deadline_misses = 0;  // cumulative

  JointArray theta_measured{};    // rad
  JointArray theta_commanded{};   // rad (robot's servo setpoint)
  JointArray dtheta_estimated{};  // rad/s (step 2)
  JointArray dtheta_desired{};    // rad/s (step 5, sent in step 6)
  JointArray tau_measured{};      // N m

  Vec3Array r_s_ine{};            // m
  Vec3Array Theta_s_ine{};        // rad, ZYX
  std::array<double, 4> q_ine_sat{};  // w, x, y, z
  Vec3Array v_s_ine{};            // m/s
  Vec3Array omega_s_ine{};        // rad/s

  Vec3Array r_ee_ine{};           // eq. 12
  Vec3Array Theta_ee_ine{};
  Vec3Array r_ee_base{};          // measured by the robot, base frame
  Vec3Array Theta_ee_base{};
  Vec3Array r_ee_desired_ine{};
  Vec3Array Theta_ee_desired_ine{};
  std::array<double, 6> error{};  // [position m; orientation rad]
  double manipulability = 0.0;
  double sigma_min = 0.0;
  double damping = 0.0;
  double velocity_scale = 1.0;

  // Every end effector of a system with several (block k of 3 columns: end effector k in the
  // model's order; the run log's end_effectors attribute names them). The fields above hold the
  // controller task's first end effector only; a single-end-effector run leaves these unused.
  using EeVec3Array = std::array<double, 3 * kMaxEndEffectors>;
  EeVec3Array r_ees_ine{};             // eq. 12, per end effector
  EeVec3Array Theta_ees_ine{};         // rad, ZYX
  EeVec3Array r_ees_desired_ine{};
  EeVec3Array Theta_ees_desired_ine{};

  // Capture of a tumbling target (runtime/capture.hpp); zeros when the scenario has none.
  std::uint32_t capture_phase = 0;     // CapturePhase
  std::uint32_t capture_abort = 0;     // CaptureAbort
  Vec3Array r_target_ine{};            // target CoM, inertial
  std::array<double, 4> q_ine_target{};  // w, x, y, z
  Vec3Array v_target_ine{};
  Vec3Array omega_target_ine{};
  Vec3Array r_fixture_ine{};
  Vec3Array Theta_fixture_ine{};       // ZYX
  std::array<double, 6> capture_pose_error{};   // fixture - end effector [m; rad]
  std::array<double, 6> capture_twist_error{};  // fixture twist - end-effector twist
  double standoff = 0.0;               // m
  std::array<double, 6> momentum{};    // servicer + target [P; L about the origin]
  double kinetic_energy = 0.0;         // J

  // Microgravity emulation (runtime/emulation.hpp); zeros without one.
  JointArray theta_emulated{};         // rad, the emulated arm's joints (eq. 4)
  JointArray tau_external{};           // N m, measured minus the ground arm's model
  JointArray tau_external_applied{};   // N m, after the sensing delay
  JointArray tau_space{};              // N m, the space manipulator's own torque
  JointArray tau_passivity{};          // N m, the passivity controller's damping
  double emulation_kinetic_energy = 0.0;  // J
  double work_environment = 0.0;       // J, into the robot from its environment
  double work_model = 0.0;             // J, into the emulated arm from the port (external)
  double work_space = 0.0;             // J, of the space controller
  double dissipated_passivity = 0.0;   // J
  double passivity_observer = 0.0;     // J
  double passivity_alpha = 0.0;        // 1/s
  std::array<double, 6> emulation_momentum{};  // [P; L about the origin]
};

static_assert(std::is_trivially_copyable_v<LogRecord>);

// What the loop itself knows of one cycle (not the robot, the plant or the law).
struct CycleInfo {
  std::uint64_t cycle = 0;
  double t = 0.0;                  // since the robot's first time stamp [s]
  double period = 0.0;             // since the previous measurement [s]
  double compute_time = 0.0;       // steps 2-5 [s]
  double wake_lateness = 0.0;      // the latest wake-up's lateness [s]
  std::uint32_t faults = 0;        // FaultFlags
  std::uint32_t deadline_misses = 0;
};

// One record from one cycle's parts: the robot's state (step 1), the model plant's output
// (steps 2-4), the law's output (step 5) and the desired pose.
// ee: the end effector whose pose the record holds (the controller task's first).
void fill_log_record(const CycleInfo& cycle, const RobotState& state, const ModelPlantOutput& plant,
                     const ControllerOutput& control, int ee, const Vector3d& r_ee_desired_ine,
                     const Vector3d& Theta_ee_desired_ine, LogRecord& record);

// The part of a record for every end effector (r_ees_ine, ...): n_ee of `plant`'s end
// effectors and their targets (Theta_desired_ine: the targets' ZYX angles, which the caller
// keeps, so that no conversion runs per record for targets that do not move).
void fill_end_effector_record(const ModelPlantOutput& plant, int n_ee,
                              const std::array<Vector3d, kMaxEndEffectors>& r_desired_ine,
                              const std::array<Vector3d, kMaxEndEffectors>& Theta_desired_ine,
                              LogRecord& record);

struct CaptureCycle;
enum class CaptureAbort : std::uint32_t;
// The capture's part of a record (runtime/capture.hpp).
void fill_capture_record(const CaptureCycle& capture, CaptureAbort abort, LogRecord& record);

struct EmulationCycle;
struct MockupMotion;
// The emulation's part of a record (runtime/emulation.hpp).
void fill_emulation_record(const EmulationCycle& emulation, LogRecord& record);
// A moving mock-up's box (centre and axes, inertial frame) into r_target_ine / q_ine_target.
void fill_mockup_record(const MockupMotion& box_ine, LogRecord& record);

}  // namespace spacehil
