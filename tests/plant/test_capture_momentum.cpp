// Eq. 7 with non-zero system momentum, and a grasp (ModelPlant::capture): checked against
// conservation laws computed here independently of the plant's own bookkeeping:
//  - the momentum of servicer + body is the same just before and just after the grasp, with the
//    body's post-grasp motion taken as the end effector's rigid motion (not through the payload);
//  - after the grasp the system CoM moves in a straight line at P / m while the arm moves;
//  - with the arm frozen the whole system is one torque-free rigid body: its attitude follows
//    the FreeBody integrator started with the composite inertia.
#include <gtest/gtest.h>

#include <cmath>

#include "spacehil/dynamics/free_body.hpp"
#include "spacehil/dynamics/momentum.hpp"
#include "spacehil/kinematics/kinematics.hpp"
#include "spacehil/model/builtin.hpp"
#include "spacehil/model/rotations.hpp"
#include "spacehil/plant/model_plant.hpp"
#include "support/allocation_counter.hpp"

namespace spacehil {
namespace {

VectorJ path(double t, const VectorJ& q0) {
  VectorJ q = q0;
  for (int i = 0; i < q.size(); ++i) q[i] += 0.3 * std::sin((0.5 + 0.15 * i) * t);
  return q;
}

// [P; L about the origin] of the bare servicer at the plant's output state, from an
// independent evaluation in inertial axes (eq. 6).
Vector6d servicer_momentum(const SystemModel& m, const ModelPlant& plant, const VectorJ& theta) {
  Data d(m);
  compute_model_plant(m, d, plant.output().satellite, theta);
  VectorV qv(6 + m.arm.n);
  qv << plant.output().v_s_ine, plant.output().omega_s_ine, plant.joint_rates();
  Vector6d h = momentum(d, qv);
  h.tail<3>() += plant.output().satellite.r_s_ine.cross(h.head<3>());
  return h;
}

// The end effector's twist from the servicer's state: J_s [v_s; w_s] + J_m dtheta (eq. 5).
Vector6d ee_twist(const SystemModel& m, const ModelPlant& plant, const VectorJ& theta) {
  Data d(m);
  forward_kinematics(m, d, plant.output().satellite, theta);
  compute_jacobians(d);
  Vector6d u;
  u << plant.output().v_s_ine, plant.output().omega_s_ine;
  return d.ee[0].J_s * u + d.ee[0].J_m * plant.joint_rates();
}

struct Body {
  double mass = 30.0;
  Matrix3d I = Vector3d(1.2, 2.1, 2.9).asDiagonal();
  Vector3d r, v, w;  // CoM, velocity, angular velocity (inertial)
  Matrix3d R;
  Vector6d momentum() const {
    Vector6d h;
    h.head<3>() = mass * v;
    h.tail<3>() = R * I * R.transpose() * w + r.cross(mass * v);
    return h;
  }
};

TEST(CaptureMomentum, ConservedAcrossTheGraspAndAfter) {
  const SystemModel m = builtin::paper_system();
  const VectorJ q0 = builtin::paper_scenario().theta_initial;
  ModelPlant plant(m, {});
  plant.reset(SatellitePose{}, q0);
  // The servicer already drifts (a previous manoeuvre): eq. 7's general form from the start.
  const Vector3d P0(0.4, -0.2, 0.1), L0(0.3, 0.5, -0.8);
  ASSERT_TRUE(plant.set_momentum(P0, L0));
  const double dt = 0.002;
  int k = 1;
  for (; k <= 1000; ++k) ASSERT_TRUE(plant.update(path(k * dt, q0), dt));
  const VectorJ theta_g = path((k - 1) * dt, q0);
  // Momentum is what the plant was given (independent evaluation of eq. 6 at its state).
  const Vector6d h_before = servicer_momentum(m, plant, theta_g);
  Vector6d given;
  given << P0, L0;
  EXPECT_LT((h_before - given).norm(), 1e-9 * given.norm());

  // The body sits 0.3 m ahead of the end effector, moving and spinning.
  const EndEffectorState& e = plant.output().ee[0];
  Body b;
  b.R = e.R_ine_ee * matrix_from_euler_zyx(Vector3d(0.3, 0.2, -0.1));
  b.r = e.r_ee_ine + e.R_ine_ee * Vector3d(0.05, -0.02, 0.3);
  b.v = Vector3d(0.02, -0.01, 0.03);
  b.w = Vector3d(0.1, -0.2, 0.15);
  const Vector6d h_body = b.momentum();
  const Vector6d total = h_before + h_body;
  const Vector3d r_rel_ee = e.R_ine_ee.transpose() * (b.r - e.r_ee_ine);
  const Matrix3d R_ee_body = e.R_ine_ee.transpose() * b.R;
  ASSERT_TRUE(test::allocation_counter_works());
  EXPECT_EQ(test::heap_allocations_during([&] {
              EXPECT_TRUE(plant.capture(0, b.mass, b.r, b.R, b.I, h_body.head<3>(),
                                        h_body.tail<3>()));
            }),
            0);

  // After: bare servicer + the body riding rigidly on the end effector.
  auto after = [&](const VectorJ& theta) {
    const Vector6d tw = ee_twist(m, plant, theta);
    const EndEffectorState& ea = plant.output().ee[0];
    Body c = b;
    c.R = ea.R_ine_ee * R_ee_body;
    c.r = ea.r_ee_ine + ea.R_ine_ee * r_rel_ee;
    c.w = tw.tail<3>();
    c.v = tw.head<3>() + c.w.cross(c.r - ea.r_ee_ine);
    return std::pair<Vector6d, Body>(servicer_momentum(m, plant, theta) + c.momentum(), c);
  };
  const Vector6d h_after = after(theta_g).first;
  EXPECT_LT((h_after - total).norm(), 1e-9 * total.norm());
  // The grasp changed the servicer's velocity (it is an impact, not a no-op).
  EXPECT_GT((servicer_momentum(m, plant, theta_g) - h_before).norm(), 1e-3);

  // The system CoM after the grasp: straight line at P / m while the arm keeps moving.
  const double m_tot = m.satellite.mass + [&] {
    double s = 0.0;
    for (int i = 0; i < m.arm.n; ++i) s += m.arm.links[i].inertia.mass;
    return s;
  }() + b.mass;
  auto com = [&](const VectorJ& theta) {
    Data d(m);
    forward_kinematics(m, d, plant.output().satellite, theta);
    update_mass_distribution(m.arm, &m.satellite, d);
    const Body c = after(theta).second;
    return Vector3d((m.satellite.mass * plant.output().satellite.r_s_ine +
                     (d.h_sub[m.arm.n] + d.m_sub[m.arm.n] * d.r_ref_ine) + b.mass * c.r) /
                    m_tot);
  };
  const Vector3d c0 = com(theta_g);
  const Vector3d P = total.head<3>();
  double worst_h = 0.0;
  const int k0 = k - 1;
  for (; k <= 3000; ++k) {
    ASSERT_TRUE(plant.update(path(k * dt, q0), dt));
    if (k % 250 == 0)
      worst_h = std::max(worst_h, (after(path(k * dt, q0)).first - total).norm() / total.norm());
  }
  const double T = (k - 1 - k0) * dt;
  EXPECT_LT((com(path((k - 1) * dt, q0)) - (c0 + P / m_tot * T)).norm(), 1e-7);
  EXPECT_LT(worst_h, 1e-9);
}

TEST(CaptureMomentum, FrozenArmTumblesAsOneRigidBody) {
  const SystemModel m = builtin::paper_system();
  const VectorJ q0 = builtin::paper_scenario().theta_initial;
  ModelPlant plant(m, {});
  SatellitePose pose;
  pose.R_ine_sat = matrix_from_euler_zyx(Vector3d(0.2, -0.1, 0.3));
  pose.r_s_ine = Vector3d(0.1, 0.2, -0.3);
  plant.reset(pose, q0);
  // The composite body about the system CoM, in satellite axes.
  Data d(m);
  compute_model_plant(m, d, SatellitePose{}, q0);
  const Matrix3d I_c = d.I_sys_inv.inverse();
  const Vector3d w_sat(0.05, 0.2, -0.1);  // body rates of the whole, satellite axes
  const Vector3d v_com(0.01, 0.0, -0.02);
  const Vector3d c_ine = pose.r_s_ine + pose.R_ine_sat * d.c_sys;
  const Vector3d P = d.m_total * v_com;
  const Vector3d L = pose.R_ine_sat * (I_c * w_sat) + c_ine.cross(P);
  ASSERT_TRUE(plant.set_momentum(P, L));
  FreeBodyParameters fp;
  fp.mass = d.m_total;
  fp.I_com_body = 0.5 * (I_c + I_c.transpose());
  fp.max_step = 1e-3;
  FreeBodyState fs;
  fs.q_ine_body = Eigen::Quaterniond(pose.R_ine_sat);
  fs.omega_body = w_sat;
  fs.r_ine = c_ine;
  fs.v_ine = v_com;
  FreeBody ref(fp, fs);
  const double dt = 0.01;
  double worst = 0.0;
  for (int k = 1; k <= 3000; ++k) {  // 30 s
    ASSERT_TRUE(plant.update(q0, dt));
    ref.advance(dt);
    worst = std::max(worst, Eigen::Quaterniond(plant.output().satellite.R_ine_sat)
                                .angularDistance(ref.state().q_ine_body));
  }
  EXPECT_GT(worst, 0.0);
  EXPECT_LT(worst, 1e-8);
  const Vector3d c_end =
      plant.output().satellite.r_s_ine + plant.output().satellite.R_ine_sat * d.c_sys;
  EXPECT_LT((c_end - ref.state().r_ine).norm(), 1e-8);
}

}  // namespace
}  // namespace spacehil
