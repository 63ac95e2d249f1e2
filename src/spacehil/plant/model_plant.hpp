#pragma once
// The model plant of the HIL experiment (section 4.1, steps 2-4): from the robot's measured
// joint angles to the drifting satellite and the end-effector pose in the inertial frame.
//
// Everything is computed in the satellite frame, where H2, H3 and J_d depend on the joint
// angles only, and then rotated by the satellite attitude (J_d_ine = diag(R, R) J_d_sat).
// Over one period the joint angles are taken as linear between the two measurements, so the
// satellite's body rates of eq. 7 are a function of time alone and the attitude and position
// are integrated with RK4 in time (joint angles at the start, the midpoint and the end: one
// extra momentum evaluation per sub-step). The result conserves the momentum of the measured
// joint path to the integration accuracy.
//
// Eq. 7 in its general form: [v_s; omega_s] = H2^-1 ([P; L_s] - H3 dtheta), with the system's
// linear momentum P and angular momentum L_O about the inertial origin held constant (no
// external force); L_s = L_O - r_s x P about the satellite CoM. The paper's case is P = L_O = 0
// (reset()); a grasp (capture()) makes them non-zero. Then the satellite velocity depends on
// its pose too, and the RK4 stages evaluate it at theirs.
#include "spacehil/model/data.hpp"

namespace spacehil {

struct PlantOptions {
  // Joint velocities by numerical derivative of the measurements (section 4.1, step 2), then an
  // optional first-order low-pass filter with this cut-off (0: off).
  double derivative_cutoff_hz = 0.0;
  // Satellite pose integration over one period (step 3): RK4 on eq. 7 with the joint angles
  // interpolated linearly between the two measurements, in this many sub-steps.
  int integration_substeps = 1;
};


struct ModelPlantOutput {
  VectorJ dtheta_estimated;  // step 2: numerical derivative (optionally low-pass filtered)
  // Step 2/3: satellite state after integration, inertial frame.
  SatellitePose satellite;
  Eigen::Quaterniond q_ine_sat = Eigen::Quaterniond::Identity();
  Vector3d v_s_ine = Vector3d::Zero();
  Vector3d omega_s_ine = Vector3d::Zero();
  // Step 4 (eq. 12): every end effector's pose, inertial frame, and its Dynamic Jacobian there
  // (R_ine_ee, r_ee_ine, J_d of each entry; J_s and J_m are not filled).
  std::array<EndEffectorState, kMaxEndEffectors> ee;
  // The twist each end effector has at zero joint rates, from the system momentum alone:
  // J_s H2^-1 [P; L_s] (inertial axes). The full twist is J_d dtheta + this: the Dynamic
  // Jacobian law subtracts it from the desired twist (zero in the paper's zero-momentum case).
  std::array<Vector6d, kMaxEndEffectors> ee_twist_drift_ine{};
  // The conserved system momentum: P and L about the inertial origin, inertial axes.
  Vector3d P_ine = Vector3d::Zero();
  Vector3d L_ine = Vector3d::Zero();
};

class ModelPlant {
 public:
  ModelPlant(const SystemModel& model, const PlantOptions& options);
  // Starts at rest (zero momentum) with the satellite at `pose` and the arm at theta.
  void reset(const SatellitePose& pose, const VectorJ& theta);
  // One iteration: new measurement theta taken dt after the previous one. Never allocates or
  // throws; returns false (and leaves the state unchanged) for non-finite input or dt <= 0.
  bool update(const VectorJ& theta_measured, double dt);
  // A rigid body (inertia in the end-effector frame) now rides on end effector `ee`, or no
  // longer does. Takes effect at once (the outputs are recomputed at the last measurement); the
  // system momentum stays zero, as eq. 7 assumes. No allocation; false for a bad index or a
  // non-finite or non-positive mass.
  bool attach_payload(int ee, const RigidBodyInertia& inertia_ee);
  bool release_payload(int ee);
  // The system now has momentum P_ine and angular momentum L_O_ine about the inertial origin
  // (eq. 7's general form), from the last measurement on: the satellite velocity is recomputed
  // at once. False (and unchanged) for non-finite input.
  bool set_momentum(const Vector3d& P_ine, const Vector3d& L_O_ine);
  // A grasp: the free body (mass, CoM and attitude in the inertial frame, momentum P_body_ine
  // and L_body_O_ine about the origin) becomes a payload of end effector `ee` where it is now,
  // and its momentum is added to the system's, so servicer + body momentum is conserved across
  // the grasp (an inelastic impact: the velocities jump). No allocation.
  bool capture(int ee, double mass, const Vector3d& r_com_ine, const Matrix3d& R_ine_body,
               const Matrix3d& I_com_body, const Vector3d& P_body_ine,
               const Vector3d& L_body_O_ine);
  // The plant's state set from outside (microgravity emulation: runtime/emulation.hpp, where
  // eq. 4 gives the joint and satellite motion): outputs at theta, joint rates dtheta and the
  // given satellite velocity (inertial axes). No allocation.
  void set_state(const SatellitePose& pose, const VectorJ& theta, const VectorJ& dtheta,
                 const Vector3d& v_s_ine, const Vector3d& omega_s_ine);
  // The joint rates the satellite velocity was last computed with (step 2's estimate).
  const VectorJ& joint_rates() const { return dtheta_filtered_; }
  const ModelPlantOutput& output() const { return out_; }
  const SystemModel& model() const { return model_; }

 private:
  // What eq. 7 needs of one joint configuration: H2^-1 in its solve_H2 form, and H3 dtheta.
  struct Eq7 {
    double m = 1.0;
    Vector3d c = Vector3d::Zero();
    Matrix3d I_inv = Matrix3d::Identity();
    Vector6d h3_rate = Vector6d::Zero();
  };
  static Eq7 eq7_of(const Data& d, const VectorJ& dtheta);
  Eq7 eq7_at(const VectorJ& theta, const VectorJ& dtheta);
  // Body-frame satellite velocity [v; omega] with the satellite at (q, r).
  Vector6d body_velocity(const Eq7& e, const Eigen::Vector4d& q, const Vector3d& r) const;
  void evaluate_at_current();

  const SystemModel& model_;
  double cutoff_hz_;
  int substeps_;
  Data data_;      // full evaluation at the current measurement (satellite frame)
  Data scratch_;   // momentum-only evaluations at intermediate joint angles
  VectorJ theta_prev_;
  VectorJ dtheta_filtered_;
  Vector6d u_body_prev_ = Vector6d::Zero();  // body velocity per unit joint rate at theta_prev
  Eigen::Quaterniond q_ine_sat_ = Eigen::Quaterniond::Identity();
  Vector3d r_s_ine_ = Vector3d::Zero();
  Vector3d P_ine_ = Vector3d::Zero();  // conserved: linear momentum, inertial axes
  Vector3d L_ine_ = Vector3d::Zero();  // conserved: angular momentum about the origin
  bool first_ = true;
  ModelPlantOutput out_;
};

}  // namespace spacehil
