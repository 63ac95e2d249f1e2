#pragma once
// Position and velocity kinematics of the satellite-manipulator system (section 2.2), for a
// serial arm or a kinematic tree with several end effectors.
#include "spacehil/model/data.hpp"

namespace spacehil {

// Frames of every link and of every end effector in the inertial frame, for the floating
// system (arm base = satellite pose * mount) or the fixed-base arm.
void forward_kinematics(const SystemModel& model, Data& data, const SatellitePose& pose,
                        const VectorJ& theta_m);
void forward_kinematics(const FixedBaseModel& model, Data& data, const VectorJ& theta_m);

// J_s (6x6) and J_m (6xn) of eq. 5 for every end effector, inertial frame, twist =
// [v_ee; omega_ee] of the end-effector origin; columns of joints that do not move an end
// effector are zero. Needs forward_kinematics. For a fixed base only J_m is meaningful.
void compute_jacobians(Data& data);

// End-effector pose relative to the arm base frame (what the robot itself measures,
// (r_1_ee)_test of eq. 12).
void ee_in_base(const Data& data, Matrix3d& R_base_ee, Vector3d& r_ee_base, int ee = 0);

}  // namespace spacehil
