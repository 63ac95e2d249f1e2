#pragma once
// Model quantities of the satellite-manipulator system (paper section 2, eqs. 1-12) at one
// state, as one ordered JSON object: the work behind `spacehil model`. The keys, their order and
// their units are the ones README.md documents for that command.
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>

#include "spacehil/model/model.hpp"
#include "spacehil/model/types.hpp"
#include "spacehil/scenario/scenario.hpp"

namespace spacehil::io {

// A state the report cannot be computed at: joints outside their limits, a vector of the wrong
// size or not finite. The message starts with the name of what is wrong (the caller's name for
// it where the caller gives one, e.g. a command-line option).
class ModelReportError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// The state to report, SI units and radians. The *_source strings are reported as they are.
struct ModelReportRequest {
  std::string robot = "iiwa14";  // a built-in robot (io::robot_names()), or the label of `system`
  // Satellite, mounting and arm; none: the built-in `robot` on the paper's satellite. Gravity is
  // taken as zero either way (the free-floating system in orbit).
  std::optional<SystemModel> system;
  VectorJ theta_m;               // one per joint, inside the joint limits
  std::string theta_m_source;
  // The same angles in deg as the caller has them (e.g. as typed), reported as they are, so
  // that they read back exactly; none: theta_m converted.
  std::optional<VectorJ> theta_m_deg;
  Vector3d r_s_ine = Vector3d::Zero();      // satellite CoM in Pi_ine
  Vector3d Theta_s_ine = Vector3d::Zero();  // attitude of Pi_sat, ZYX [psi_z, theta_y, phi_x]
  std::optional<Vector3d> Theta_s_ine_deg;  // as theta_m_deg
  VectorJ dtheta_m;                         // rad/s, one per joint
  // [v_s; omega_s], inertial (omega_s in inertial axes); none: eq. 7 (zero momentum).
  std::optional<Vector6d> v_s_omega_s;
  std::string v_s_omega_s_source = "given";  // reported only when v_s_omega_s is given
};

// The state the report starts from before a caller changes it: the paper's satellite at the
// origin, aligned with Pi_ine, carrying `robot` at the paper's initial configuration (section
// 4.2), everything at rest. The paper's angles follow its Table 1 (the built-in iiwa14); for
// another 7-joint model they are mapped through controller_joint_sign to the same physical pose,
// for another number of joints they are zero. Throws ModelError for an unknown robot.
ModelReportRequest default_model_report_request(const std::string& robot);

// The state a scenario starts from: its system (arm, satellite, mounting), initial joint angles
// and satellite pose, everything at rest (`spacehil model --scenario FILE`).
ModelReportRequest model_report_request(const Scenario& scenario);

enum class AngleUnit { rad, deg };

// Throws ModelReportError "<name>: joint i (joint name) = x unit is outside its limits [min, max]
// unit" for the first joint of theta_m (rad) outside arm's position limits, the numbers in
// `unit`. `name` says where theta_m came from (e.g. the option that gave it).
void check_joint_limits(const std::string& name, const Arm& arm, const VectorJ& theta_m,
                        AngleUnit unit);

// Every key of the report, in order. Throws ModelReportError for a request of the wrong sizes,
// not finite or outside the joint limits (named by the request's fields), ModelError for an
// unknown robot.
nlohmann::ordered_json model_report(const ModelReportRequest& request);

}  // namespace spacehil::io
