// A payload attached to the plant's end effector at run time: afterwards the plant moves exactly
// like a plant whose last link carries the same body in its own inertia (merged here by the
// parallel-axis theorem, independently of update_mass_distribution); released, it moves like
// the bare plant again. Attaching and releasing do not touch the heap.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "spacehil/model/builtin.hpp"
#include "spacehil/plant/model_plant.hpp"
#include "support/allocation_counter.hpp"

namespace spacehil {
namespace {

// The payload (given in the end-effector frame) merged into the link that carries it.
RigidBodyInertia merged(const RigidBodyInertia& link, const RigidBodyInertia& p_ee,
                        const EndEffector& ee) {
  const Vector3d c_p = ee.p_link_ee + ee.R_link_ee * p_ee.com_F;
  const Matrix3d I_p = ee.R_link_ee * p_ee.I_com_F * ee.R_link_ee.transpose();
  RigidBodyInertia out;
  out.mass = link.mass + p_ee.mass;
  out.com_F = (link.mass * link.com_F + p_ee.mass * c_p) / out.mass;
  auto steiner = [](double m, const Vector3d& d) {
    return Matrix3d(m * (d.squaredNorm() * Matrix3d::Identity() - d * d.transpose()));
  };
  out.I_com_F = link.I_com_F + steiner(link.mass, link.com_F - out.com_F) + I_p +
                steiner(p_ee.mass, c_p - out.com_F);
  return out;
}

double rotation_angle(const Matrix3d& R) {
  return std::acos(std::clamp(0.5 * (R.trace() - 1.0), -1.0, 1.0));
}

VectorJ path(double t, const VectorJ& q0) {
  VectorJ q = q0;
  for (int i = 0; i < q.size(); ++i) q[i] += 0.4 * std::sin((0.6 + 0.2 * i) * t);
  return q;
}

TEST(PlantPayload, AttachedEqualsTheMergedModelAndReleasedEqualsTheBareOne) {
  const SystemModel bare = builtin::paper_system();
  RigidBodyInertia p;
  p.mass = 8.0;
  p.com_F = Vector3d(0.02, 0.01, 0.15);
  p.I_com_F = Vector3d(0.05, 0.07, 0.03).asDiagonal();
  SystemModel loaded = bare;
  const int last = bare.arm.n - 1;
  loaded.arm.links[last].inertia = merged(bare.arm.links[last].inertia, p, bare.arm.end_effectors[0]);

  const VectorJ q0 = builtin::paper_scenario().theta_initial;
  ModelPlant with(bare, {}), reference(loaded, {}), plain(bare, {});
  with.reset(SatellitePose{}, q0);
  reference.reset(SatellitePose{}, q0);
  plain.reset(SatellitePose{}, q0);
  ASSERT_TRUE(test::allocation_counter_works());
  EXPECT_EQ(test::heap_allocations_during([&] { EXPECT_TRUE(with.attach_payload(0, p)); }), 0);
  const double dt = 0.001;
  for (int k = 1; k <= 3000; ++k) {
    const VectorJ q = path(k * dt, q0);
    with.update(q, dt);
    reference.update(q, dt);
  }
  const ModelPlantOutput& a = with.output();
  const ModelPlantOutput& b = reference.output();
  EXPECT_LT((a.satellite.r_s_ine - b.satellite.r_s_ine).norm(), 1e-12);
  EXPECT_LT((a.satellite.R_ine_sat - b.satellite.R_ine_sat).norm(), 1e-12);
  EXPECT_LT((a.ee[0].J_d - b.ee[0].J_d).norm(), 1e-10);
  // The payload matters: the bare plant on the same path drifts differently.
  for (int k = 1; k <= 3000; ++k) plain.update(path(k * dt, q0), dt);
  EXPECT_GT(rotation_angle(plain.output().satellite.R_ine_sat * a.satellite.R_ine_sat.transpose()),
            1e-4);

  // Released: from here on both plants change by the same amounts as the bare model's.
  EXPECT_EQ(test::heap_allocations_during([&] { EXPECT_TRUE(with.release_payload(0)); }), 0);
  const Matrix3d R_with0 = with.output().satellite.R_ine_sat;
  const Matrix3d R_plain0 = plain.output().satellite.R_ine_sat;
  for (int k = 3001; k <= 4000; ++k) {
    const VectorJ q = path(k * dt, q0);
    with.update(q, dt);
    plain.update(q, dt);
  }
  // Increments in the satellite's own axes (eq. 7 gives body rates from the joints alone).
  const Matrix3d dR_with = R_with0.transpose() * with.output().satellite.R_ine_sat;
  const Matrix3d dR_plain = R_plain0.transpose() * plain.output().satellite.R_ine_sat;
  EXPECT_LT(rotation_angle(dR_with * dR_plain.transpose()), 1e-9);
  EXPECT_FALSE(with.attach_payload(3, p));  // no such end effector
  p.mass = std::nan("");
  EXPECT_FALSE(with.attach_payload(0, p));
}

}  // namespace
}  // namespace spacehil
