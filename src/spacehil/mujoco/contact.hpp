#pragma once
// The contact between the end effector's tip sphere and the mock-up (scenario/testbed_options.hpp
// ContactMockup, geoms "tip" and "mockup" of mjcf_from_model): MuJoCo's collision detection
// (mj_collision) gives each contact's distance, normal and point; the force is ours,
//   f = max(0, k p + b dp/dt) n,   p = -dist (penetration),
// applied to both bodies at the contact point (equal and opposite, so a mock-up on the satellite
// keeps the system's momentum), with friction (ContactMockup::friction) along the sliding
// velocity v_t in the tangent plane: f_t = -min(mu f, b_t |v_t|) v_t / |v_t| (regularised
// Coulomb: |f_t| <= mu f always, = mu f when sliding faster than mu f / b_t). A moving mock-up
// is a mocap body (no degrees of freedom: the force on it is lost, as on a body of infinite
// mass, but measured: wrench_on_mockup_box(), what an F/T sensor at its mount reads); its
// velocity enters dp/dt and v_t as place_mockup() gives it. In the pure reference of a reactive
// target the mock-up's body has a free joint instead, and the force acts on it. Why not MuJoCo's soft contact: its force is set by a reference
// acceleration times the effective inertia at the contact, which differs between the ground
// robot (fixed base, a servo behind every joint) and the free-floating arm; a spring of the same
// N/m in both is what makes the emulated contact and the pure simulation's the same contact.
// Allocation-free after construction.
#include <mujoco/mujoco.h>

#include <array>

#include "spacehil/model/types.hpp"
#include "spacehil/scenario/testbed_options.hpp"

namespace spacehil::mujoco {

// mjData's mocap body `mocap` placed at (R, r) in MuJoCo's world. No allocation.
void set_mocap_pose(mjData* d, int mocap, const Matrix3d& R_world_body, const Vector3d& r_body_world);

class PenaltyContact {
 public:
  // Finds the geoms "tip" and "mockup"; throws std::runtime_error when the model lacks them.
  PenaltyContact(const mjModel* m, const ContactMockup& mockup);
  // At mjData's current qpos/qvel (runs kinematics and collision): adds the generalised
  // contact force J^T f to qfrc (nv entries). Returns the normal force magnitude [N].
  double apply(const mjModel* m, mjData* d, double* qfrc);
  // A moving mock-up (ContactMockup::moving): sets its mocap body's pose (MuJoCo's world) and
  // the velocity of its centre and its angular velocity (world axes), used by apply().
  void place_mockup(mjData* d, const Matrix3d& R_world_box, const Vector3d& r_box_world,
                    const Vector3d& v_box_world, const Vector3d& w_box_world);
  bool moving() const { return mocap_ >= 0; }
  // Of the latest apply(): the sum of the tangential (friction) force magnitudes [N], and the
  // contact normal pointing into the tip (world axes).
  double tangential_force() const { return tangential_; }
  const Vector3d& normal_on_tip() const { return normal_tip_; }
  // Of the latest apply(): force on the tip [N, world axes], penetration [m], contact point.
  const Vector3d& force_on_tip() const { return force_tip_; }
  double penetration() const { return penetration_; }
  const Vector3d& point() const { return point_; }
  // Of the latest apply(), a moving mock-up placed by place_mockup(): the contact's wrench on the
  // mock-up, [f; m about its centre], in the box axes it was placed with (a reactive target's
  // mount sensor, docs/conventions.md).
  Vector6d wrench_on_mockup_box() const;

 private:
  int tip_geom_ = -1, mockup_geom_ = -1;
  double k_ = 0.0, b_ = 0.0, mu_ = 0.0, b_t_ = 0.0;
  int mocap_ = -1;  // the moving mock-up's mocap index
  Vector3d partner_center_ = Vector3d::Zero(), partner_v_ = Vector3d::Zero(), partner_w_ = Vector3d::Zero();
  Matrix3d partner_R_ = Matrix3d::Identity();
  Vector3d force_mockup_ = Vector3d::Zero(), moment_mockup_ = Vector3d::Zero();  // world axes
  Vector3d normal_tip_ = Vector3d::Zero();
  double tangential_ = 0.0;
  Vector3d force_tip_ = Vector3d::Zero();
  Vector3d point_ = Vector3d::Zero();
  double penetration_ = 0.0;
  std::array<double, 3 * 64> jac_a_{}, jac_b_{};  // 3 x nv (nv <= 6 + kMaxJoints)
};

}  // namespace spacehil::mujoco
