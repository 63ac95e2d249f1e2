// Every core algorithm runs without touching the heap: a counting global allocator proves it.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "spacehil/dynamics/momentum.hpp"
#include "spacehil/dynamics/rigid_body_dynamics.hpp"
#include "spacehil/kinematics/kinematics.hpp"
#include "spacehil/model/builtin.hpp"
#include "support/allocation_counter.hpp"
#include "support/test_support.hpp"

using namespace spacehil;

namespace {
template <class F>
long allocations_in(F&& f) {
  return test::heap_allocations_during(std::forward<F>(f));
}
}  // namespace

TEST(NoAllocation, CountingAllocatorSeesAllocations) {
  // The counter itself must work, or the zeros below prove nothing: it must see operator new
  // and Eigen's dynamic storage (which calls malloc directly).
  ASSERT_TRUE(test::allocation_counter_works());
  EXPECT_GE(allocations_in([] {
              auto* v = new std::vector<double>(100);
              delete v;
            }),
            2);
  static volatile double sink = 0.0;
  EXPECT_GE(allocations_in([] {
              const Eigen::MatrixXd M = Eigen::MatrixXd::Constant(13, 13, sink + 1.0);
              sink = M.sum();
            }),
            1);
}

TEST(NoAllocation, FloatingSystemAlgorithms) {
  const SystemModel m = builtin::paper_system();
  Data d(m);
  const SatellitePose pose = test::random_pose(1.0);
  const VectorJ q = test::random_joints(m.arm);
  const VectorJ qd = test::random_joint_velocities(7, 1.0);
  const VectorV qv = test::random_vector_v(13, 1.0), dqv = test::random_vector_v(13, 1.0);
  Vector6d sink = Vector6d::Zero();
  EXPECT_EQ(allocations_in([&] { forward_kinematics(m, d, pose, q); }), 0);
  EXPECT_EQ(allocations_in([&] { compute_jacobians(d); }), 0);
  EXPECT_EQ(allocations_in([&] { compute_model_plant(m, d, pose, q); }), 0);
  EXPECT_EQ(allocations_in([&] { sink += satellite_velocity(d, qd); }), 0);
  EXPECT_EQ(allocations_in([&] { sink += momentum(d, qv); }), 0);
  EXPECT_EQ(allocations_in([&] { crba(m, d, pose, q); }), 0);
  EXPECT_EQ(allocations_in([&] { rnea(m, d, pose, q, qv, dqv); }), 0);
  EXPECT_EQ(allocations_in([&] { nonlinear_effects(m, d, pose, q, qv); }), 0);
  EXPECT_EQ(allocations_in([&] { forward_dynamics(m, d, pose, q, qv, dqv); }), 0);
  EXPECT_EQ(allocations_in([&] { sink[0] += kinetic_energy(m, d, qv); }), 0);
  EXPECT_TRUE(sink.allFinite());
}

TEST(NoAllocation, FixedBaseAlgorithms) {
  FixedBaseModel m;
  m.arm = builtin::iiwa14_paper();
  Data d(m);
  const VectorJ q = test::random_joints(m.arm);
  const VectorJ qd = test::random_joint_velocities(7, 1.0), qdd = test::random_joint_velocities(7, 1.0);
  EXPECT_EQ(allocations_in([&] { forward_kinematics(m, d, q); }), 0);
  EXPECT_EQ(allocations_in([&] { crba(m, d, q); }), 0);
  EXPECT_EQ(allocations_in([&] { rnea(m, d, q, qd, qdd); }), 0);
  EXPECT_EQ(allocations_in([&] { gravity_torques(m, d, q); }), 0);
  EXPECT_EQ(allocations_in([&] { nonlinear_effects(m, d, q, qd); }), 0);
  EXPECT_EQ(allocations_in([&] { forward_dynamics(m, d, q, qd, qdd); }), 0);
}
