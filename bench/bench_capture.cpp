// The capture's cost per loop cycle (docs/performance.md): the HIL loop on the ideal robot in
// simulated time, no log, over the first 2 s of the major-axis capture (approach and
// synchronisation: the target's model, its prediction over the horizon, the momentum account
// for the log, the twist feed-forward and the target pose sent to the robot's scene), against the
// same scenario without its target (a fixed desired pose, the paper's law alone). One benchmark
// iteration is one run of kCycles cycles (the loop's set-up included, ~1 % of it).
#include <benchmark/benchmark.h>

#include <array>
#include <string>

#include "spacehil/io/scenario_yaml.hpp"
#include "spacehil/robot/ideal_robot.hpp"
#include "spacehil/runtime/hil_loop.hpp"

#ifndef SPACEHIL_SCENARIO_DIR
#define SPACEHIL_SCENARIO_DIR "scenarios"
#endif

using namespace spacehil;

namespace {

constexpr double kDuration = 2.0;  // s, inside the approach and synchronise phases

Scenario capture_scenario(bool with_target) {
  Scenario sc = io::load_scenario_file(std::string(SPACEHIL_SCENARIO_DIR) + "/capture/major_axis_spin.yaml");
  sc.duration = kDuration;
  if (!with_target) {
    sc.target_body.enabled = false;
    // The fixture's pose at the start, held: the law tracks a fixed pose instead.
    sc.r_ee_desired_ine = sc.target_body.r_ine + sc.target_body.R_ine_body * sc.target_body.r_body_fixture;
  }
  return sc;
}

void BM_LoopCycle(benchmark::State& st) {
  const Scenario sc = capture_scenario(st.range(0) != 0);
  const double cycles = static_cast<double>(loop_cycles(sc.duration, sc.control_period) + 1);
  for (auto _ : st) {
    IdealRobot robot(sc.system.arm, sc.theta_initial);
    SimulatedTimePacer pacer(robot);
    const RunSummary s = run_hil_loop(sc, robot, pacer, LoopOptions{});
    benchmark::DoNotOptimize(s.final_position_error);
  }
  st.counters["per_cycle"] =
      benchmark::Counter(cycles, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_LoopCycle)->ArgName("target")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

namespace {

// What the loop no longer does each capture cycle: copy the plant's end-effector states (every
// end effector's pose, J_s, J_m and J_d, ~16 kB) to move one pose.
void BM_CopyPlantEndEffectors(benchmark::State& st) {
  std::array<EndEffectorState, kMaxEndEffectors> a, b;
  for (auto& e : a) {
    e.J_m.setRandom(6, 7);
    e.J_d.setRandom(6, 7);
  }
  for (auto _ : st) {
    b = a;
    benchmark::DoNotOptimize(b);
    benchmark::ClobberMemory();
  }
  st.counters["bytes"] = static_cast<double>(sizeof(a));
}
BENCHMARK(BM_CopyPlantEndEffectors);

}  // namespace
