// One model-plant iteration of the HIL loop (steps 2-5): numerical derivative, eq. 7,
// RK4 pose integration, eq. 12, and the control law (eq. 11) with damped least squares.
#include <benchmark/benchmark.h>

#include <Eigen/SVD>

#include "bench_states.hpp"
#include "spacehil/control/controller.hpp"
#include "spacehil/dynamics/momentum.hpp"
#include "spacehil/model/rotations.hpp"
#include "spacehil/plant/model_plant.hpp"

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
