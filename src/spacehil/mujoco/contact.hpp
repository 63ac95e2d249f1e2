#pragma once
// The contact between the end effector's tip sphere and the mock-up (scenario/testbed_options.hpp
// ContactMockup, geoms "tip" and "mockup" of mjcf_from_model): MuJoCo's collision detection
// (mj_collision) gives each contact's distance, normal and point; the force is ours,
//   f = max(0, k p + b dp/dt) n,   p = -dist (penetration),
// applied to both bodies at the contact point (equal and opposite, so a mock-up on the satellite
// keeps the system's momentum). Why not MuJoCo's soft contact: its force is set by a reference
// acceleration times the effective inertia at the contact, which differs between the ground
// robot (fixed base, a servo behind every joint) and the free-floating arm; a spring of the same
// N/m in both is what makes the emulated contact and the pure simulation's the same contact.
// Allocation-free after construction.
#include <mujoco/mujoco.h>

#include <array>

#include "spacehil/model/types.hpp"
#include "spacehil/scenario/testbed_options.hpp"

namespace spacehil::mujoco {

class PenaltyContact {
 public:
  // Finds the geoms "tip" and "mockup"; throws std::runtime_error when the model lacks them.
  PenaltyContact(const mjModel* m, const ContactMockup& mockup);
  // At mjData's current qpos/qvel (runs kinematics and collision): adds the generalised
  // contact force J^T f to qfrc (nv entries). Returns the normal force magnitude [N].
  double apply(const mjModel* m, mjData* d, double* qfrc);
  // Of the latest apply(): force on the tip [N, world axes], penetration [m], contact point.
  const Vector3d& force_on_tip() const { return force_tip_; }
  double penetration() const { return penetration_; }
  const Vector3d& point() const { return point_; }

 private:
  int tip_geom_ = -1, mockup_geom_ = -1;
  double k_ = 0.0, b_ = 0.0;
  Vector3d force_tip_ = Vector3d::Zero();
  Vector3d point_ = Vector3d::Zero();
  double penetration_ = 0.0;
  std::array<double, 3 * 64> jac_a_{}, jac_b_{};  // 3 x nv (nv <= 6 + kMaxJoints)
};

}  // namespace spacehil::mujoco
