#pragma once
// The capture of a tumbling target in the loop (issue 14, docs/capture.md): a small state
// machine run each cycle before the control law.
//
//   approach -> synchronise -> final approach -> grasp -> detumble -> done
//        \_____________\______________\_____ abort: retreat (the arm brought to rest) -> aborted
//
// Approach: the law tracks a stand-off pose `standoff` metres back along the fixture's z axis,
// moving with the fixture. Synchronise: within the sync tolerances for sync_time. Final
// approach: the stand-off distance shrinks at approach_speed to zero. Grasp: when the relative
// pose and twist are within the grasp tolerances the target becomes a payload of the end
// effector with the momentum of both bodies conserved (ModelPlant::capture). Detumble: the arm's
// joint rates, and so the target's rotation relative to the servicer, are brought to rest at
// a bounded deceleration. Abort (timeout, lost tracking, a limit engaged too long): the same
// stop, without the target.
//
// Tracking a moving pose: eq. 10's twist plus the fixture's twist as feed-forward; with
// prediction, the desired pose and the feed-forward are the fixture's at t + prediction (the
// target's own torque-free model run ahead), which removes the lag of the loop's period and of
// the command delay. Everything is preallocated: no heap use per cycle.
#include <cstdint>
#include <limits>

#include "spacehil/control/controller.hpp"
#include "spacehil/dynamics/free_body.hpp"
#include "spacehil/plant/model_plant.hpp"
#include "spacehil/scenario/scenario.hpp"

namespace spacehil {

enum class CapturePhase : std::uint32_t {
  Off = 0,  // no target in the scenario
  Approach = 1,
  Synchronise = 2,
  FinalApproach = 3,
  Grasp = 4,
  Detumble = 5,
  Done = 6,
  Retreat = 7,
  Aborted = 8,
};
const char* to_string(CapturePhase phase);

enum class CaptureAbort : std::uint32_t { None = 0, Timeout, LostTracking, Limits, GraspRejected };
const char* to_string(CaptureAbort reason);

// What a cycle logs of the capture.
struct CaptureCycle {
  CapturePhase phase = CapturePhase::Off;
  FreeBodyState target;                 // CoM pose and rates (after the grasp: riding on the EE)
  Vector3d omega_target_ine = Vector3d::Zero();
  Vector3d r_fixture_ine = Vector3d::Zero();
  Matrix3d R_ine_fixture = Matrix3d::Identity();
  // Fixture relative to the end effector now (not predicted): [r_f - r_ee; rot. vector of
  // R_f R_ee^T], and the fixture's twist at the end-effector point minus the end effector's.
  Vector6d pose_error = Vector6d::Zero();
  Vector6d twist_error = Vector6d::Zero();
  double standoff = 0.0;                // m, the current stand-off distance
  Vector6d momentum = Vector6d::Zero(); // servicer + target [P; L about the origin]
  double kinetic_energy = 0.0;          // servicer + target, J
};

struct CaptureOutcome {
  bool enabled = false;
  bool grasped = false;
  bool success = false;   // done, and the attitude excursion within its limit
  CapturePhase final_phase = CapturePhase::Off;
  CaptureAbort abort_reason = CaptureAbort::None;
  double time_to_grasp = std::numeric_limits<double>::infinity();  // s
  double time_to_done = std::numeric_limits<double>::infinity();   // s
  // At the end of the run: the target's angular velocity relative to the servicer (zero is a
  // finished detumble), and the whole stack's (what is left for the servicer's attitude control).
  double residual_relative_rate = std::numeric_limits<double>::quiet_NaN();  // rad/s
  double residual_stack_rate = std::numeric_limits<double>::quiet_NaN();     // rad/s
  double attitude_excursion = 0.0;  // rad, largest satellite rotation from its initial attitude
  double max_tracking_error = 0.0;  // m, largest position error once synchronised, before grasp
  double rms_tracking_error = 0.0;  // m, over the synchronised phases
  Vector6d momentum_before = Vector6d::Zero(), momentum_after = Vector6d::Zero();  // at grasp
  double energy_before = 0.0, energy_after = 0.0;  // J, at the grasp
  // Detumbling: the largest joint torque it demanded (eq. 4 of servicer + target) over the
  // joint's torque limit, and the cycles whose deceleration was scaled down to stay within
  // detumble_torque_fraction of the limits.
  double detumble_torque_ratio = 0.0;
  std::uint64_t detumble_limited_cycles = 0;
};

// A target's pose (CoM frame) in the arm base frame from its inertial pose and the satellite's:
// eq. 12's mounting read backwards. What the virtual test-bed shows and the render draws.
void target_in_base(const Satellite& satellite, const SatellitePose& sat, const Vector3d& r_t_ine,
                    const Matrix3d& R_ine_t, Matrix3d& R_base_t, Vector3d& r_t_base);

class CaptureManoeuvre {
 public:
  // period: the loop's; command_delay: the scenario's fixed command delay [s] (for the
  // automatic prediction horizon).
  CaptureManoeuvre(const Scenario& sc, double period, double command_delay);
  bool enabled() const { return opt_.enabled; }
  void reset(const SatellitePose& satellite0);
  // Before the control law. t: time of this measurement since the start. Advances the target,
  // moves between phases (a grasp attaches the target to `plant`) and sets the desired pose and
  // the feed-forward twist of end effector `ee_` (targets[ee]). Returns true when the law is to
  // run, false when the command is the stop ramp (stop_command()).
  // ee_predicted: the end-effector pose the law is to compare with the desired one (its ee set
  // to the manoeuvre's); with prediction it is the measured pose carried forward by the end
  // effector's own twist over the same horizon (both sides of the error at t + prediction:
  // aiming only the fixture ahead would leave the arm a constant v * prediction in front of it).
  bool before_control(double t, const VectorJ& theta, ModelPlant& plant,
                      EndEffectorTarget& target, Vector6d& twist_ff,
                      EndEffectorPoseOverride& ee_predicted);
  // After the law (tracking phases): its limit flags count towards the limits abort.
  void after_control(const ControllerOutput& ctrl, double dt);
  // The stop ramp: each joint's rate towards zero by at most joint_deceleration * dt; while
  // detumbling, scaled down so that the joint torques it demands of the servicer + target
  // (eq. 4 at the plant's state) stay within detumble_torque_fraction of the limits.
  void stop_command(double dt, const ModelPlant& plant, ControllerOutput& ctrl);
  // Eq. 4 of the system the capture knows (servicer, + target once grasped) with no force on the
  // satellite: the joint torques that give the joints ddtheta at the plant's state (its pose,
  // satellite velocity and joint rates). Into detumble_torques(). No allocation.
  const VectorJ& joint_torques(const ModelPlant& plant, const VectorJ& ddtheta);
  const VectorJ& detumble_torques() const { return tau_; }
  // End of run: the outcome (residual rates from the plant's last state).
  CaptureOutcome finish(const ModelPlant& plant);
  const CaptureCycle& cycle() const { return cyc_; }
  CapturePhase phase() const { return phase_; }
  CaptureAbort abort_reason() const { return reason_; }
  bool finished() const { return phase_ == CapturePhase::Done || phase_ == CapturePhase::Aborted; }
  double prediction_horizon() const { return horizon_; }

 private:
  void fixture_at(const FreeBody& body, Vector3d& r_f, Matrix3d& R_f, Vector3d& v_t,
                  Vector3d& w_t, Vector3d& r_t) const;
  void enter(CapturePhase p, double t);
  void abort(CaptureAbort reason, double t);
  void account(const ModelPlant& plant);

  const Scenario& sc_;
  TargetOptions opt_;
  CaptureOptions co_;
  int ee_ = 0;
  double period_;
  double horizon_ = 0.0;
  FreeBody body_;
  FreeBody predicted_;
  Data data_;  // servicer momentum and energy for the log (the plant's are its own business)
  CapturePhase phase_ = CapturePhase::Off;
  CaptureAbort reason_ = CaptureAbort::None;
  double t_phase_ = 0.0, t_ = 0.0, t_in_tolerance_ = 0.0, t_limited_ = 0.0;
  double standoff_ = 0.0;
  double last_command_norm_ = 0.0;
  VectorJ theta_;
  VectorJ tau_, tau_rest_, ddtheta_, dtheta_stop_;  // detumble torque check
  Vector3d r_rel_ee_ = Vector3d::Zero();  // after the grasp: target CoM in the EE frame
  Matrix3d R_ee_body_ = Matrix3d::Identity();
  Matrix3d R_sat0_ = Matrix3d::Identity();
  double sum_sq_error_ = 0.0;
  std::uint64_t n_tracked_ = 0;
  CaptureCycle cyc_;
  CaptureOutcome out_;
};

}  // namespace spacehil
