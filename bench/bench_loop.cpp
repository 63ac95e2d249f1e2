// One model-plant iteration of the HIL loop (steps 2-5): numerical derivative, eq. 7,
// RK4 pose integration, eq. 12, and the control law (eq. 11) with damped least squares.
#include <benchmark/benchmark.h>

#include <Eigen/SVD>

#include "bench_states.hpp"
#include "spacehil/control/controller.hpp"
#include "spacehil/dynamics/momentum.hpp"
#include "spacehil/dynamics/rigid_body_dynamics.hpp"
#include "spacehil/model/rotations.hpp"
#include "spacehil/plant/model_plant.hpp"
#include "spacehil/runtime/emulation.hpp"
#include "spacehil/scenario/scenario.hpp"

using namespace spacehil;

namespace {

void BM_ModelPlantIteration(benchmark::State& st) {
  const SystemModel model = builtin::paper_system();
  const auto sc = builtin::paper_scenario();
  PlantOptions popt;
  ModelPlant plant(model, popt);
  ControllerOptions copt;
  DynamicJacobianController ctrl(model.arm, copt);
  ControllerOutput out;
  plant.reset(SatellitePose{}, sc.theta_initial);
  const Matrix3d R_des = matrix_from_euler_zyx(sc.Theta_ee_desired_ine);
  // A smooth joint path: small steps like a 1 kHz measurement stream.
  VectorJ theta = sc.theta_initial;
  VectorJ step(7);
  step << 1e-4, -2e-4, 1.5e-4, 1e-4, -1e-4, 2e-4, 1e-4;
  std::size_t k = 0;
  for (auto _ : st) {
    theta += ((k++ / 4000) % 2 ? -1.0 : 1.0) * step;
    plant.update(theta, 0.001);
    const ModelPlantOutput& po = plant.output();
    ctrl.update(po.ee[0].J_d, po.ee[0].r_ee_ine, po.ee[0].R_ine_ee, theta, sc.r_ee_desired_ine, R_des, 0.001, out);
    benchmark::DoNotOptimize(out.dtheta_desired);
  }
}
BENCHMARK(BM_ModelPlantIteration);

// One cycle of the microgravity emulation (runtime/emulation.hpp): the external torque from
// the measured torques (full inverse dynamics of the ground arm), the Jacobian-transpose space
// controller, eq. 4 of the free-floating system over 1 ms (RK4: four forward dynamics), the
// passivity observer and the robot's next setpoint.
Scenario emulation_bench_scenario() {
  Scenario sc = paper_scenario_default();
  sc.emulation.enabled = true;
  sc.emulation.controller = EmulationController::JacobianTranspose;
  sc.emulation.passivity = PassivityMode::ObserverController;
  return sc;
}

void emulation_cycles(benchmark::State& st, const Scenario& sc) {
  Emulation emu(sc, 0.001);
  emu.reset(sc.satellite_initial, sc.theta_initial);
  RobotState robot;
  robot.theta_measured = sc.theta_initial;
  robot.theta_commanded = sc.theta_initial;
  // The hold torque of the ground arm at the start: small external torques as the arm moves.
  FixedBaseModel ground;
  ground.arm = sc.system.arm;
  Data ground_data(ground);
  gravity_torques(ground, ground_data, sc.theta_initial);
  robot.tau_measured = ground_data.tau.head(7);
  ControllerOutput ctrl;
  const EndEffectorTarget target = sc.target(0);
  for (auto _ : st) {
    if (!emu.step(robot, target, ctrl)) {
      st.PauseTiming();
      emu.reset(sc.satellite_initial, sc.theta_initial);
      st.ResumeTiming();
    }
    robot.theta_measured = emu.theta();
    benchmark::DoNotOptimize(ctrl.dtheta_desired);
  }
}

// substeps = state.range(0).
void BM_EmulationStep(benchmark::State& st) {
  Scenario sc = emulation_bench_scenario();
  sc.emulation.substeps = static_cast<int>(st.range(0));
  emulation_cycles(st, sc);
}
BENCHMARK(BM_EmulationStep)->Arg(1)->Arg(4);

// The same cycle (one RK4 step) with what a contact adds: 1, the contact predictor estimating
// the stiffness online (its threshold at zero, so every cycle records, estimates and predicts:
// two forward kinematics and Jacobians of the ground arm, two 6x6 solves); 2, a moving mock-up
// (its free body advanced, its pose relative to the base) and the satellite's reaction (a 6x6
// solve).
void BM_EmulationContactStep(benchmark::State& st) {
  Scenario sc = emulation_bench_scenario();
  if (st.range(0) == 1) {
    sc.emulation.predictor = true;
    sc.emulation.predictor_min_force = 1e-12;
  } else {
    sc.testbed.mockup.enabled = true;
    sc.testbed.mockup.moving = true;
    sc.testbed.mockup.velocity_base = Vector3d(0.0, 0.0, 0.02);
    sc.testbed.mockup.omega_base = Vector3d(0.05, 0.0, 0.17);
  }
  emulation_cycles(st, sc);
}
BENCHMARK(BM_EmulationContactStep)->Arg(1)->Arg(2);

void BM_ControllerOnly(benchmark::State& st) {
  BenchStates s;
  Data d(s.model);
  ControllerOptions copt;
  DynamicJacobianController ctrl(s.model.arm, copt);
  ControllerOutput out;
  const auto sc = builtin::paper_scenario();
  const Matrix3d R_des = matrix_from_euler_zyx(sc.Theta_ee_desired_ine);
  compute_model_plant(s.model, d, s.states[0].pose, s.states[0].theta);
  for (auto _ : st) {
    ctrl.update(d.ee[0].J_d, d.ee[0].r_ee_ine, d.ee[0].R_ine_ee, s.states[0].theta, sc.r_ee_desired_ine, R_des, 0.001, out);
    benchmark::DoNotOptimize(out.dtheta_desired);
  }
}
BENCHMARK(BM_ControllerOnly);

// The costs the controller avoids: a full SVD of J_d for the smallest singular value.
void BM_JacobiSvd6x7(benchmark::State& st) {
  BenchStates s;
  Data d(s.model);
  compute_model_plant(s.model, d, s.states[0].pose, s.states[0].theta);
  const Eigen::Matrix<double, 6, 7> J = d.ee[0].J_d;
  for (auto _ : st) {
    Eigen::JacobiSVD<Eigen::Matrix<double, 6, 7>> svd(J);
    benchmark::DoNotOptimize(svd.singularValues());
  }
}
BENCHMARK(BM_JacobiSvd6x7);

}  // namespace
